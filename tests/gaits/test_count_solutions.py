"""``count_solutions`` (decision 1 of issue 30): the search stops at the first gait unless
the count is asked for, and the count, when asked for, is the one the route before it
gave.

Independent route: ``solve_first_reference`` (tests/gaits/first_reference.py), the
search as it was before the setting: every scan point evaluated first, the intervals
searched to the grid's end, every bracket counted; row by row on the three default
planes of the study (``segslip.studies.paper.plane_definitions``, the default grid).
"""

import itertools
import json

import numpy as np
import pytest
from first_reference import solve_first_reference

import segslip
from segslip import gaits
from segslip._core import fixedpoint as fpc
from segslip._core import stance as st
from segslip.gaits._fixed_point import FIRST_BOUNDARY_STEPS, FIRST_SCAN_POINTS
from segslip.studies.paper import DEFAULT_OPTIONS, GRIDS, plane_definitions
from segslip.sweep import OUTPUTS, SweepSpec, load_spec, outputs_for, run_sweep
from segslip.sweep._evaluate import point_rows


def _plane_rows(name):
    kind, fixed, axes = plane_definitions(GRIDS["default"], DEFAULT_OPTIONS["damping"],
                                          DEFAULT_OPTIONS["normalization"])[name]
    spec = SweepSpec.create(kind, fixed=fixed, axes=axes)
    points = [spec.point(index) for index in itertools.product(*(range(n) for n in spec.shape))]
    rows, speeds, heights, _ = point_rows(spec, points)
    return rows, speeds, heights


def _reference_counts(rows, speeds, heights):
    status = np.empty(len(rows), dtype=np.int64)
    counts = np.zeros(len(rows), dtype=np.int64)
    summary = np.empty(fpc.N_SUMMARY)
    out = np.empty(st.N_OUT)
    for i in range(len(rows)):
        lower, upper = fpc.angle_range(heights[i])
        status[i] = solve_first_reference(rows[i], fpc.MODE_ANGLE, heights[i], speeds[i], lower, upper,
                                          FIRST_SCAN_POINTS, FIRST_BOUNDARY_STEPS, summary, out)[0]
        counts[i] = int(summary[fpc.S_N_BRACKETS]) if status[i] != fpc.NO_FIXED_POINT else 0
    return status, counts


@pytest.mark.parametrize("plane", ["linear_lambda_phi0", "linear_p1_p2", "rotational_lambda_phi0"])
def test_counts_equal_the_route_before_on_the_default_planes(plane):
    """Cell for cell: the first-gait search with ``count_solutions`` counts what the
    reference counted (no fallback: the thorough search is unchanged), and without it
    gives the same gaits bit for bit and no count."""
    rows, speeds, heights = _plane_rows(plane)
    status, counts = _reference_counts(rows, speeds, heights)
    counted = gaits.fixed_point_batch(rows, speeds, heights, fallback=False, count_solutions=True)
    raw = counted["status"]
    # the batch's status also carries the physical checks (losses_exceed_energy, ...):
    # compare where the search itself decided
    searched = np.isin(raw, [st.OK, fpc.NO_FIXED_POINT, fpc.NOT_CONVERGED])
    assert searched.mean() > 0.9
    np.testing.assert_array_equal(raw[searched], status[searched])
    np.testing.assert_array_equal(counted["n_solutions"], counts)
    # premise: cells with a gait (every cell of the linear planes has one root, the rotational
    # plane has cells with none; two roots in one request: tests/gaits/test_first_gait_on_demand.py)
    assert (counts >= 1).any()
    first = gaits.fixed_point_batch(rows, speeds, heights, fallback=False)
    assert "n_solutions" not in first
    for key in ("status", "touchdown_angle", "eigenvalue", "residual", "iterations", "stride_out"):
        np.testing.assert_array_equal(first[key], counted[key], err_msg=key)
    assert np.all(first["evaluations"] <= counted["evaluations"])  # it stops at the first gait


def test_a_sweep_stores_n_solutions_only_when_asked(tmp_path):
    """The optional output: ``[options] count_solutions = true`` adds ``n_solutions``
    (the batch's count, the same numbers as ``fixed_point(..., count_solutions=True)``),
    records the setting among the store's options, and changes no other output but the
    strides spent."""
    text = ('[leg]\nkind = "straight"\n[gait]\nheight = 1.05\n[axes]\nspeed = [1.2, 1.6, 3.21]\n'
            'stiffness = [12.0, 20.0]\n')
    plain = load_spec_text(tmp_path, "plain.toml", text)
    asked = load_spec_text(tmp_path, "asked.toml", text + "[options]\ncount_solutions = true\n")
    assert "n_solutions" not in outputs_for(plain) and "n_solutions" not in OUTPUTS
    assert "n_solutions" in outputs_for(asked) and asked.spec_hash() != plain.spec_hash()
    without = run_sweep(plain, None, workers=1, progress=False).dataset
    counted = run_sweep(asked, str(tmp_path / "asked.zarr"), workers=1, progress=False).dataset
    assert "n_solutions" not in without.data_vars
    assert json.loads(counted.attrs["options"])["count_solutions"] is True
    assert json.loads(without.attrs["options"])["count_solutions"] is False
    for name in without.data_vars:
        if name == "evaluations":  # the count scans on past the first gait: more strides, never fewer
            assert np.all(without[name].values <= counted[name].values)
            continue
        np.testing.assert_array_equal(without[name].values, counted[name].values, err_msg=name)
    for i, speed in enumerate([1.2, 1.6, 3.21]):
        for j, stiffness in enumerate([12.0, 20.0]):
            single = segslip.fixed_point(segslip.StraightLeg(stiffness), speed=speed, height=1.05,
                                         count_solutions=True)
            assert int(counted.n_solutions.values[i, j]) == single.n_solutions


def load_spec_text(folder, name, text):
    path = folder / name
    path.write_text(text)
    return load_spec(str(path))


def test_count_solutions_is_checked_by_name():
    with pytest.raises(ValueError, match="count_solutions must be true or false"):
        segslip.fixed_point(segslip.StraightLeg(20.0), speed=1.6, height=1.05, count_solutions="yes")
    with pytest.raises(ValueError, match="count_solutions must be true or false"):
        segslip.fixed_point_grid(segslip.StraightLeg(20.0), speed=[1.6], height=1.05, count_solutions=1)
