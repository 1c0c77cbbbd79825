"""The robustness outputs of a sweep (docs/model.md "Robustness in design"):
``[options] robustness = true`` / ``--robustness`` stores ``max_step_down``,
``max_step_up``, ``viability_measure`` and ``viable_fraction``, on the viability grid set
by ``robustness_heights`` x ``robustness_angles``.

Independent route: the public ``segslip.robustness`` on a leg built in the test from the
design's settings, its gait solved again by ``segslip.fixed_point`` (not the sweep's
solution), asked for the same viability grid. Both routes run the same compiled strides
on the same inputs (``fixed_point_batch`` equals ``fixed_point`` bit for bit,
tests/gaits/test_batch_fallback.py), so the numbers are equal exactly, not approximately.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.sweep import OPTIONAL_OUTPUTS, OUTPUTS, SweepSpec, load_spec, open_store, run_sweep, verify_store

ROBUST = ("max_step_down", "max_step_up", "viability_measure", "viable_fraction")
# a coarse grid keeps the test quick; the identity holds on any grid
GRID = {"robustness_heights": 24, "robustness_angles": 17}
CASES = [
    ("straight", {"stiffness": [15.0, 25.0]}, lambda v: segslip.StraightLeg(v["stiffness"])),
    ("linear-knee", {"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 140.0]},
     lambda v: segslip.LinearKneeLeg(20.0, segment_ratio=v["segment_ratio"], knee_angle=v["knee_angle"])),
    ("rotational-knee", {"knee_angle": [100.0, 130.0]},
     lambda v: segslip.RotationalKneeLeg(20.0, knee_angle=v["knee_angle"])),
]
runner = CliRunner()


@pytest.mark.parametrize("kind, axes, make_leg", CASES, ids=[case[0] for case in CASES])
def test_sweep_equals_the_public_robustness_cell_for_cell(kind, axes, make_leg):
    spec = SweepSpec.create(kind, axes=axes, options={"robustness": True, **GRID})
    data = run_sweep(spec, workers=1, progress=False).dataset
    assert set(ROBUST) <= set(data.data_vars)
    for index in np.ndindex(spec.shape):
        values = {a.name: a.values[i] for a, i in zip(spec.axes, index)}
        found = segslip.robustness(make_leg(values), speed=1.6, height=1.05,
                                   viability_heights=GRID["robustness_heights"],
                                   viability_angles=GRID["robustness_angles"])
        assert found.ok and int(data.status.values[index]) == 0
        assert data.max_step_down.values[index] == found.max_step_down
        assert data.max_step_up.values[index] == found.max_step_up
        assert data.viability_measure.values[index] == found.measure
        assert data.viable_fraction.values[index] == found.viable_fraction
    # premise: the plane has a real bound, not only the empty one of a gait that fails by itself
    assert np.nanmax(data.max_step_down.values) > 0.0 and np.nanmax(data.viability_measure.values) > 0.0


def test_robot_store_has_the_steps_in_metres_equal_to_the_api():
    robot = segslip.Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)
    spec = SweepSpec.from_dict({"robot": {"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0},
                                "axes": {"knee_angle": [100.0, 120.0]},
                                "options": {"robustness": True, **GRID}})
    data = run_sweep(spec, workers=1, progress=False).dataset
    for i, phi in enumerate((100.0, 120.0)):
        found = segslip.robustness(segslip.LinearKneeLeg(20.0, knee_angle=phi), speed=1.6, height=1.05,
                                   robot=robot, viability=False)
        assert data.max_step_down_m.values[i] == found.max_step_down_m
        assert data.max_step_up_m.values[i] == found.max_step_up_m
        assert data.max_step_down_m.attrs["units"] == "m"


def test_a_design_without_a_gait_has_no_robustness():
    """Route: the status itself: a cell that is not ok has NaN robustness outputs (its
    fill value), never a number of a gait it does not have."""
    spec = SweepSpec.create("straight", fixed={"speed": 1.6, "height": 0.6}, axes={"stiffness": [20.0]},
                            options={"robustness": True, **GRID})
    data = run_sweep(spec, workers=1, progress=False).dataset
    assert int(data.status.values[0]) != 0
    assert all(math.isnan(float(data[name].values[0])) for name in ROBUST)


def test_outputs_grid_and_its_record_follow_the_spec(tmp_path):
    """Route: the output table and the spec's record read back: the request adds the
    four outputs; the grid is recorded under its option names in the store's options
    and the fixed settings in the solver record; the store verifies."""
    plain = SweepSpec.create(axes={"knee_angle": [100.0]})
    asked = plain.replace(options={"robustness": True, "robustness_heights": 12})
    assert plain.outputs == tuple(OUTPUTS)
    assert asked.outputs == (*OUTPUTS, *ROBUST)
    assert all(OPTIONAL_OUTPUTS[name].enabled(asked) and not OPTIONAL_OUTPUTS[name].enabled(plain) for name in ROBUST)
    # a minimum step down in the index stores the steps it reads, and not the kernel's numbers
    assert plain.replace(options={"min_step_down": 0.1}).outputs == (*OUTPUTS, "max_step_down", "max_step_up")
    assert plain.spec_hash() != asked.spec_hash() != asked.replace(options={"robustness_heights": 13}).spec_hash()
    record = asked.to_dict()["solver"]["robustness"]
    assert record == {"strides": 50, "step_tolerance": 1e-4, "step_down_limit": 5.0, "angles": [-10.0, 70.0]}
    assert (record["strides"], record["step_tolerance"], record["step_down_limit"]) == (
        segslip.gaits._robustness.STRIDES, segslip.gaits._robustness.STEP_TOLERANCE,
        segslip.gaits._robustness.STEP_DOWN_LIMIT)  # the sweep's fixed settings are robustness()'s defaults
    out = tmp_path / "robust.zarr"
    run_sweep(asked, out, workers=1, progress=False)
    assert verify_store(out).ok
    stored = open_store(out)
    options = json.loads(stored.attrs["options"])
    assert options["robustness"] is True and options["robustness_heights"] == 12
    assert options["robustness_angles"] == 81  # the default, recorded too
    assert set(ROBUST) <= set(stored.data_vars)


def test_toml_keys_and_their_errors(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text("[axes]\nknee_angle = [100.0]\n[options]\nrobustness = true\nrobustness_angles = 41\n")
    spec = load_spec(path)
    assert spec.option_values["robustness_angles"] == 41 and "viable_fraction" in spec.outputs
    for text, message in (
            ("robustness_heights = 30", r"\[options\] robustness_heights = 30 applies only with \[options\] "
                                        r"robustness = true"),
            ("robustness = true\nrobustness_heights = 30.5",
             r"\[options\] robustness_heights must be a whole number in \[2, 1000\], got 30.5"),
            ("robustness = true\nrobustness_angles = 1", r"\[options\] robustness_angles must be in \[2, 1000\]"),
            ("robustness = true\nrobustness_angles = 100000", r"robustness_angles must be in \[2, 1000\]"),
            ("robustness = 1", r"\[options\] robustness must be true or false")):
        path.write_text(f"[axes]\nknee_angle = [100.0]\n[options]\n{text}\n")
        with pytest.raises(ValueError, match=message):
            load_spec(path)


def test_cli_flags_and_bad_input(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text('[leg]\nkind = "straight"\n[axes]\nstiffness = [20.0]\n')
    store = tmp_path / "s.zarr"
    result = runner.invoke(app, ["sweep", str(spec), "--out", str(store), "--processes", "1", "--robustness",
                                 "--robustness-heights", "20", "--robustness-angles", "21"])
    assert result.exit_code == 0, result.output
    stored = open_store(store)
    found = segslip.robustness(segslip.StraightLeg(20.0), speed=1.6, height=1.05, viability_heights=20,
                               viability_angles=21)
    assert float(stored.viability_measure.values[0]) == found.measure
    assert float(stored.max_step_down.values[0]) == found.max_step_down
    for flags, words in ((["--robustness-heights", "20"], "applies only with --robustness"),
                         (["--robustness", "--robustness-angles", "0"], "--robustness-angles"),
                         (["--robustness", "--robustness-heights", "2.5"], "whole number")):
        bad = runner.invoke(app, ["sweep", str(spec), "--out", str(tmp_path / "b.zarr"), "--processes", "1",
                                  *flags])
        assert bad.exit_code == 2 and words in bad.output, bad.output
        assert len(bad.output.strip().splitlines()) == 1 and "Traceback" not in bad.output


def test_explore_offers_the_robustness_maps_of_a_store():
    """Route: the stored outputs themselves: ``segslip explore``'s plane from a sweep with
    the robustness outputs holds each of them as a map (its optimum the largest), cell for
    cell the stored values (NaN where there is no gait)."""
    from segslip.explore import plane_from_dataset
    from segslip.explore._design import MAP_QUANTITIES

    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 140.0]},
                            options={"robustness": True, **GRID})
    data = run_sweep(spec, workers=1, progress=False).dataset
    plane = plane_from_dataset(data)
    for name in ROBUST:
        key = name.replace("_", " ")
        assert MAP_QUANTITIES[key][0] == name and MAP_QUANTITIES[key][2] == "max"
        np.testing.assert_array_equal(plane.values[key], data[name].transpose("knee_angle", "segment_ratio").values)
