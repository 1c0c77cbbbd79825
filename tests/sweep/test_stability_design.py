"""Stability in design (docs/model.md "Stability in design"): ``require_stable`` and
``stability_margin`` in the index and the optimiser, the optional output
``stable_window_deg``, the ties of ``optimize``, and the optional-output mechanism of the
store (verify, resume, refusal of other outputs).

Independent routes: each design's gait solved again by ``segslip.fixed_point`` on a leg
built here (not the sweep's packed rows); the self-stable window scanned by a plain loop
of ``segslip.fixed_point`` over touchdown angles at fixed energy; the p1 = p2 identity of
the linear knee leg (the spring is then a straight spring whatever p); the published
straight-leg window of Seyfarth et al. (2002) / Rummel & Seyfarth (2008).
"""

import math

import numpy as np
import pytest

import segslip
from segslip.sweep import (OPTIONAL_OUTPUTS, OUTPUTS, SweepSpec, open_store, optimize, outputs_for, run_sweep,
                           verify_store, with_options)

# the tutorial's 20 kg robot (docs/tutorial.md): r = 20, p = (0.3, 0.6), zeta = 0.1, 3.5 m/s, 0.525 m
ROBOT_FIXED = {"stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1, "speed": 1.5803, "height": 1.05}
# a 3 x 3 piece of the tutorial's lambda x phi0 plane around its unconstrained optimum
# (lambda = 1.077, phi0 = 105.6 deg, eigenvalue 1.0027 in the tutorial)
ROBOT_AXES = {"segment_ratio": [1.0, 1.077, 1.15], "knee_angle": [100.0, 105.6, 111.0]}


def _robot_leg(segment_ratio, knee_angle):
    return segslip.LinearKneeLeg(stiffness=20.0, segment_ratio=segment_ratio, knee_angle=knee_angle,
                                 attachment=(0.3, 0.6), damping_ratio=0.1)


def _eigenvalue(parameters):
    gait = segslip.fixed_point(_robot_leg(parameters["segment_ratio"], parameters["knee_angle"]),
                               speed=ROBOT_FIXED["speed"], height=ROBOT_FIXED["height"])
    assert gait.status == "ok"
    return gait.eigenvalue


@pytest.fixture(scope="module")
def robot_optima():
    found = {}
    for label, options in (("free", {}), ("stable", {"require_stable": True}),
                           ("margin", {"require_stable": True, "stability_margin": 0.01})):
        found[label] = optimize(SweepSpec.create(fixed=ROBOT_FIXED, axes=ROBOT_AXES, options=options), workers=1)
    return found


def test_unconstrained_best_cell_of_the_robot_plane_is_unstable(robot_optima):
    """Route: ``segslip.fixed_point`` on the leg built here at the best cell and at the
    refined optimum: both have |eig| > 1, so this plane is the issue's case (the
    optimum a robot built to it would fall)."""
    free = robot_optima["free"]
    assert free.grid_parameters == {"segment_ratio": 1.077, "knee_angle": 105.6}
    assert abs(_eigenvalue(free.grid_parameters)) > 1.0
    assert free.stable is False and abs(_eigenvalue(free.parameters)) > 1.0
    # the reported eigenvalue is the gait's: the same solver, so only round-off apart (1e-9)
    assert free.eigenvalue == pytest.approx(_eigenvalue(free.parameters), abs=1e-9)


def test_require_stable_optimum_is_self_stable(robot_optima):
    """Route: the optimum's gait solved again by ``segslip.fixed_point``: |eig| < 1; the
    unstable best cell of the free optimum is excluded (another cell is the best), and
    every cell the requirement excluded is unstable by ``fixed_point`` too."""
    stable, free = robot_optima["stable"], robot_optima["free"]
    assert stable.stable is True and stable.options["require_stable"] is True
    assert abs(_eigenvalue(stable.parameters)) < 1.0
    assert abs(_eigenvalue(stable.grid_parameters)) < 1.0
    assert stable.grid_parameters != free.grid_parameters
    unstable_cells = sum(abs(_eigenvalue({"segment_ratio": s, "knee_angle": k})) >= 1.0
                         for s in ROBOT_AXES["segment_ratio"] for k in ROBOT_AXES["knee_angle"])
    assert stable.excluded_cells == unstable_cells > 0


def test_stability_margin_is_kept(robot_optima):
    """Route: ``segslip.fixed_point`` at the optimum under margin 0.01: |eig| <= 0.99
    (1e-9: the eigenvalue's round-off between two calls of the same solver)."""
    found = robot_optima["margin"]
    assert found.stable is True and abs(_eigenvalue(found.parameters)) <= 0.99 + 1e-9


def test_index_treats_unstable_cells_like_failed_ones():
    """Route: eq. 19 recomputed here over the admissible cells only (|eig| < 1 by the
    stored eigenvalue): NaN elsewhere, normalisers taken over the admissible cells."""
    spec = SweepSpec.create(fixed=ROBOT_FIXED, axes=ROBOT_AXES)
    data = run_sweep(spec, workers=1, progress=False).dataset
    _, stable_data = with_options(spec, data, require_stable=True)
    keep = np.abs(data.eigenvalue.values) < 1.0
    cost = np.where(keep, data.cost_of_locomotion.values, np.nan)
    omega = np.where(keep, data.mobility.values, np.nan)
    expected = -omega / np.nanmax(omega) + cost / np.nanmin(cost)
    # the same arithmetic in another order: a few ulps
    np.testing.assert_allclose(stable_data.performance_index.values, expected, rtol=1e-12, equal_nan=True)
    assert np.isnan(stable_data.performance_index.values[~keep]).all() and (~keep).any()


def _window_by_loop(leg, energy, angles):
    """Distance [deg] between the first and last touchdown angle of a plain loop at fixed
    energy where a gait has |eig| < 1: every gait of each angle (``segslip.fixed_points``,
    the plural of ``fixed_point``: an angle counts when any of its gaits is stable, as a
    window's definition says)."""
    stable = np.array([any(gait.status == "ok" and abs(gait.eigenvalue) < 1.0
                           for gait in segslip.fixed_points(leg, touchdown_angle=float(angle), energy=energy))
                       for angle in angles])
    inside = np.flatnonzero(stable)
    assert inside.size and np.all(np.diff(inside) == 1)  # one window
    return float(angles[inside[-1]] - angles[inside[0]])


@pytest.mark.parametrize("knee_angle", [100.0, 130.0])
def test_stable_window_deg_equals_an_independent_scan(knee_angle):
    """Route: a plain loop of ``segslip.fixed_points`` over touchdown angles (0.1 deg
    apart) at the gait's energy. The loop's first and last stable angles bracket the
    window: its width lies in [d, d + 2 step] for their distance d, i.e. within one step
    of d + step. ``segslip.stability_windows`` (the same scan as the output, one design
    at a time) agrees to round-off."""
    spec = SweepSpec.create(fixed={"segment_ratio": 1.0}, axes={"knee_angle": [knee_angle]},
                            options={"stable_window": True})
    width = float(run_sweep(spec, workers=1, progress=False).dataset.stable_window_deg.values[0])
    leg = segslip.LinearKneeLeg(knee_angle=knee_angle)
    energy = 0.5 * 1.6**2 + 1.05
    step = 0.1
    distance = _window_by_loop(leg, energy, np.arange(20.0, 32.0 + step / 2, step))
    assert abs(width - (distance + step)) <= step
    windows = segslip.stability_windows(leg, energy=energy).windows
    # the same rows of the same solver: equal up to the sum's round-off
    assert width == pytest.approx(sum(high - low for low, high in windows), abs=1e-12)


def test_straight_leg_window_reproduces_the_published_runner():
    """Route: the published runner of Seyfarth et al. (2002), also Rummel & Seyfarth's
    (2008) telescopic reference: 80 kg, 1 m leg, 20 kN/m, 5 m/s at an apex of 1 m. Its
    self-stable window is a band of about 2-3 deg of angle of attack (read from the
    papers' figures: 'roughly 65-70 deg from the horizontal'); the output is checked
    against that band, and within one scan step against a plain loop of fixed_point."""
    r = 20000.0 / (80.0 * 9.81)
    speed = 5.0 / math.sqrt(9.81)
    spec = SweepSpec.create("straight", fixed={"height": 1.0, "speed": speed}, axes={"stiffness": [r]},
                            options={"stable_window": True})
    data = run_sweep(spec, workers=1, progress=False).dataset
    width = float(data.stable_window_deg.values[0])
    # the published band, read from a figure: a width of about 2 deg, 1.5-3 deg
    assert 1.5 < width < 3.0
    step = 0.1
    distance = _window_by_loop(segslip.StraightLeg(r), 1.0 + 0.5 * speed**2, np.arange(18.0, 26.0 + step / 2, step))
    assert abs(width - (distance + step)) <= step


def test_ties_on_the_p1_p2_plane():
    """Route: at p1 = p2 = p the spring joins points p l1 and p l2 from the knee, so it
    is parallel to the hip-foot line and p times as long: with the touchdown stiffness
    held, every diagonal cell is one straight spring, one gait, one objective. The best
    cell is on the diagonal; the whole diagonal must be reported as tying, and the
    result must not claim convergence to a unique answer."""
    values = [0.3, 0.6, 0.9]
    spec = SweepSpec.create(fixed={"knee_angle": 110.0}, axes={"p1": values, "p2": values})
    found = optimize(spec, "cost_of_locomotion", workers=1)
    assert found.grid_parameters["p1"] == found.grid_parameters["p2"]
    assert found.ties["count"] == len(values)
    assert {(c["p1"], c["p2"]) for c in found.ties["cells"]} == {(v, v) for v in values}
    assert "the whole p1 = p2 diagonal ties (3 cells" in found.ties["description"]
    assert found.converged is False and "not a unique optimum" in found.message


def test_optional_outputs_follow_the_spec():
    """Route: the table itself: a spec without requests stores exactly OUTPUTS; with
    ``stable_window`` also stable_window_deg, and the request changes the spec hash."""
    plain = SweepSpec.create(axes={"knee_angle": [100.0]})
    asked = plain.replace(options={"stable_window": True})
    assert plain.outputs == tuple(OUTPUTS)
    assert asked.outputs == (*OUTPUTS, "stable_window_deg") == tuple(outputs_for(asked))
    assert OPTIONAL_OUTPUTS["stable_window_deg"].enabled_by == "stable_window"
    assert plain.spec_hash() != asked.spec_hash()


def test_store_with_an_optional_output_verifies_resumes_and_refuses_other_outputs(tmp_path):
    """Route: the store's own bookkeeping read back: it verifies and lists the optional
    output, a resume of the same spec computes nothing, a damaged optional chunk is
    caught by verify_store (it checks the outputs the store records), and a resume
    without the optional output is refused, naming the difference."""
    spec = SweepSpec.create("straight", axes={"stiffness": [18.0, 22.0]}, options={"stable_window": True})
    out = tmp_path / "windows.zarr"
    first = run_sweep(spec, out, workers=1, progress=False, chunk_size=1)
    assert verify_store(out).ok
    stored = open_store(out)
    assert "stable_window_deg" in stored.data_vars and "stable_window_deg" in stored.attrs["outputs"]
    np.testing.assert_array_equal(stored.stable_window_deg.values, first.dataset.stable_window_deg.values)
    again = run_sweep(spec, out, workers=1, progress=False, resume=True)
    assert again.chunks_computed == 0 and again.chunks_skipped == 2
    with pytest.raises(ValueError, match="different spec.*outputs"):
        run_sweep(spec.replace(options={"stable_window": False}), out, workers=1, progress=False, resume=True)
    chunk = out / "stable_window_deg" / "c" / "1"
    chunk.write_bytes(chunk.read_bytes()[:-1])
    report = verify_store(out)
    assert not report.ok and any("stable_window_deg" in bad for bad in report.bad_chunks)


def test_bad_stability_options_name_the_key():
    """Route: the declared ranges (segslip.model.options): margin in [0, 1), and a margin
    only with require_stable."""
    with pytest.raises(ValueError, match=r"\[options\] stability_margin must be in \[0, 1\), got -1"):
        SweepSpec.from_dict({"options": {"require_stable": True, "stability_margin": -1}})
    with pytest.raises(ValueError, match=r"\[options\] require_stable must be true or false"):
        SweepSpec.from_dict({"options": {"require_stable": "yes"}})
    with pytest.raises(ValueError, match=r"applies only with \[options\] require_stable = true"):
        SweepSpec.from_dict({"options": {"stability_margin": 0.1}})


def test_a_store_without_an_outputs_list_reads_as_the_standard_outputs(tmp_path):
    """Route: a store as segslip wrote it before specs listed their outputs (the list
    removed from its recorded spec, here): it verifies and reads with exactly OUTPUTS."""
    import json

    spec = SweepSpec.create("straight", axes={"stiffness": [18.0, 22.0]})
    out = tmp_path / "old.zarr"
    run_sweep(spec, out, workers=1, progress=False)
    spec_file = out / "_segslip" / "spec.json"
    info = json.loads(spec_file.read_text())
    del info["spec"]["outputs"]
    spec_file.write_text(json.dumps(info))
    assert verify_store(out).ok
    assert set(open_store(out).data_vars) == set(OUTPUTS)


def test_refine_optimum_applies_the_spec_requirement_to_an_unconstrained_dataset():
    """Route: the same answer from two datasets: one swept without the requirement and
    one with it (the index is recomputed under the spec's options in both), so the best
    cell and the optimum agree exactly."""
    from segslip.sweep import refine_optimum

    free_spec = SweepSpec.create(fixed=ROBOT_FIXED, axes=ROBOT_AXES)
    stable_spec = free_spec.replace(options={"require_stable": True})
    free_data = run_sweep(free_spec, workers=1, progress=False).dataset
    stable_data = run_sweep(stable_spec, workers=1, progress=False).dataset
    a, b = refine_optimum(stable_spec, free_data), refine_optimum(stable_spec, stable_data)
    assert a.grid_parameters == b.grid_parameters and a.parameters == b.parameters and a.stable is True
