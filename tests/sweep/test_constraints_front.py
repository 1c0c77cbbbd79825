"""Design under a robot's limits (docs/model.md "Constraints in design"): constraints on
the stored quantities, and the trade-off front.

Independent routes:
- the front: an O(n^2) dominance check written here over every cell of a stored plane;
- a constraint: the store filtered here by its own numbers, and eq. 19 recomputed here
  over the cells that pass (the index's normalisers are the admissible cells' own);
- the refined optimum's knee torque: ``segslip.cost.peak_knee_torque`` of the gait
  ``segslip.fixed_point`` solves for a leg built here;
- SI: a robot whose every unit is a power of two, so dividing a limit by the unit and
  multiplying a value by it are both exact.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.sweep import SweepSpec, open_store, optimize, pareto_front, run_sweep

FIXED = {"stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1, "speed": 1.5803, "height": 1.05}
AXES = {"segment_ratio": [0.6, 0.85, 1.1, 1.4, 1.8], "knee_angle": [95.0, 110.0, 125.0, 140.0, 155.0]}
#: every unit a power of two: m g l0 = 2 * 8 * 0.5 = 8 N m, m g = 16 N; r = k l0/(m g) = 640 * 0.5 / 16 = 20
ROBOT = {"mass": 2.0, "leg_length": 0.5, "leg_stiffness": 640.0, "gravity": 8.0}
runner = CliRunner()


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("front") / "plane.zarr"
    spec = SweepSpec.create(fixed=FIXED, axes=AXES, options={"internal_loads": True})
    run_sweep(spec, path, workers=1, progress=False)
    return path


@pytest.fixture(scope="module")
def data(store):
    return open_store(store)


def _index(cost, omega, keep):
    """eq. 19, signed form with the default weights, over the admissible cells only."""
    cost = np.where(keep, cost, np.nan)
    omega = np.where(keep, omega, np.nan)
    return -1.0 * omega / np.nanmax(omega) + 1.0 * cost / np.nanmin(cost)


def _brute_front(columns):
    """Indices of the rows no other row dominates (every column minimised), pair by pair."""
    n = len(columns)
    out = []
    for i in range(n):
        dominated = False
        for j in range(n):
            if j != i and all(columns[j][k] <= columns[i][k] for k in range(len(columns[i]))) and \
                    any(columns[j][k] < columns[i][k] for k in range(len(columns[i]))):
                dominated = True
                break
        if not dominated:
            out.append(i)
    return out


def _cell_key(row):
    return (row["segment_ratio"], row["knee_angle"])


def test_front_equals_brute_force_dominance(store, data):
    cost = data.cost_of_locomotion.values
    omega = data.mobility.values
    torque = data.peak_knee_torque.values
    cells, columns = [], []
    for i, lam in enumerate(AXES["segment_ratio"]):
        for j, phi in enumerate(AXES["knee_angle"]):
            if np.isfinite(cost[i, j]) and np.isfinite(omega[i, j]) and np.isfinite(torque[i, j]):
                cells.append((lam, phi))
                columns.append((cost[i, j], -omega[i, j], torque[i, j]))  # mobility: higher is better
    expected = {cells[k] for k in _brute_front(columns)}
    assert 1 < len(expected) < len(cells)  # premise: the front is a proper subset here
    front = pareto_front(store, "cost,mobility,knee_torque")
    assert {_cell_key(row) for row in front.rows} == expected
    # the command's table and JSON: the same cells
    shown = runner.invoke(app, ["front", str(store), "--out", str(store.parent / "out"), "--json"])
    assert shown.exit_code == 0, shown.output
    assert {_cell_key(row) for row in json.loads(shown.output)["front"]} == expected
    assert all((store.parent / "out" / name).stat().st_size > 0 for name in ("front.csv", "front.json", "front.png"))
    # two objectives: the same brute force on the pair
    pair = {cells[k] for k in _brute_front([c[:2] for c in columns])}
    assert {_cell_key(row) for row in pareto_front(store, ["cost", "mobility"]).rows} == pair


def test_front_recommends_the_index_optimum_and_marks_the_straight_leg(store, data):
    front = pareto_front(store, "cost,mobility")
    keep = np.isfinite(data.cost_of_locomotion.values) & np.isfinite(data.mobility.values)
    index = _index(data.cost_of_locomotion.values, data.mobility.values, keep)
    i, j = np.unravel_index(int(np.nanargmin(index)), index.shape)
    assert (front.recommended["segment_ratio"], front.recommended["knee_angle"]) == (AXES["segment_ratio"][i],
                                                                                     AXES["knee_angle"][j])
    assert front.recommended["on_front"]  # a strictly monotone scalarisation's optimum is non-dominated
    straight = segslip.fixed_point(segslip.StraightLeg(20.0, damping_ratio=0.1), speed=FIXED["speed"],
                                   height=FIXED["height"])
    assert front.straight["cost_of_locomotion"] == pytest.approx(straight.stride.cost_of_locomotion, rel=1e-12)  # same solve
    assert front.straight["mobility"] is None  # no knee


def _linear_leg(segment_ratio, knee_angle):
    return segslip.LinearKneeLeg(20.0, segment_ratio=segment_ratio, knee_angle=knee_angle, attachment=(0.3, 0.6),
                                 damping_ratio=0.1)


def test_constrained_optimum_is_the_best_cell_that_passes_then_refined_inside(data):
    torque = data.peak_knee_torque.values
    limit = float(np.nanmedian(torque))
    keep = torque <= limit
    index = _index(data.cost_of_locomotion.values, data.mobility.values, keep)
    i, j = np.unravel_index(int(np.nanargmin(index)), index.shape)
    spec = SweepSpec.create(fixed=FIXED, axes=AXES)
    found = optimize(spec, workers=1, max_knee_torque=limit)
    assert found.grid_parameters == {"segment_ratio": AXES["segment_ratio"][i], "knee_angle": AXES["knee_angle"][j]}
    assert found.excluded_cells == int((~keep & np.isfinite(torque)).sum())
    assert found.value <= found.grid_value  # the refinement never reports worse than its start
    leg = _linear_leg(found.parameters["segment_ratio"], found.parameters["knee_angle"])
    gait = segslip.fixed_point(leg, speed=FIXED["speed"], height=FIXED["height"])
    peak = segslip.cost.peak_knee_torque(leg, gait)
    # the gait is solved to ~1e-12 and the peak located to ~1e-10 relative: 1e-8 is far above both
    assert peak <= limit * (1 + 1e-8)
    assert found.quantities["peak_knee_torque"] == pytest.approx(peak, rel=1e-8)
    (entry,) = found.constraints
    assert entry["setting"] == "max_knee_torque" and entry["slack"] >= 0.0
    # active: the optimum sits on the limit (the ACTIVE_RTOL of the code: 1e-3 of it)
    assert entry["active"] == (entry["slack"] <= 1e-3 * limit)
    unconstrained = optimize(spec, workers=1)
    best_torque = torque[tuple(AXES[a].index(v) for a, v in unconstrained.grid_parameters.items())]
    assert best_torque > limit  # premise: the limit changes the grid's answer here
    assert entry["without_it"]["parameters"] == unconstrained.grid_parameters
    assert entry["without_it"]["peak_knee_torque"] == best_torque


def test_an_inactive_constraint_changes_nothing_bit_for_bit(data):
    spec = SweepSpec.create(fixed=FIXED, axes=AXES)
    plain = optimize(spec, workers=1).to_dict()
    loose = optimize(spec, workers=1, max_knee_torque=2.0 * float(np.nanmax(data.peak_knee_torque.values)),
                     max_leg_force=1e3).to_dict()
    assert [(entry["active"], entry["without_it"]) for entry in loose["constraints"]] == [(False, None)] * 2
    for name in ("parameters", "value", "cost_of_locomotion", "mobility", "grid_parameters", "grid_value",
                 "eigenvalue", "excluded_cells", "converged", "fixed_points"):
        assert loose[name] == plain[name], name


def test_si_limit_excludes_exactly_the_cells_over_it(data):
    torque = data.peak_knee_torque.values
    unit = ROBOT["mass"] * ROBOT["gravity"] * ROBOT["leg_length"]
    assert unit == 8.0
    limit_nm = float(np.nanmedian(torque)) * unit
    robot = segslip.Robot(**ROBOT)
    assert robot.unit("torque") == 8.0
    spec = SweepSpec.create(fixed={k: v for k, v in FIXED.items() if k != "stiffness"}, axes=AXES, robot=robot,
                            options={"max_knee_torque_nm": limit_nm})
    swept = run_sweep(spec, workers=1, progress=False).dataset
    np.testing.assert_array_equal(swept.peak_knee_torque.values, torque)  # r = 20 both ways: the same designs
    over = torque * unit > limit_nm  # exact products: powers of two
    assert over.any() and (~over & np.isfinite(torque)).any()
    assert np.all(np.isnan(swept.performance_index.values[over]))
    assert np.all(np.isfinite(swept.performance_index.values[~over & np.isfinite(torque)]))
    np.testing.assert_array_equal(swept.peak_knee_torque_nm.values, torque * unit)


def test_mean_power_is_the_stored_companion(data):
    robot = segslip.Robot(**ROBOT)
    spec = SweepSpec.create(fixed={k: v for k, v in FIXED.items() if k != "stiffness"}, axes=AXES, robot=robot,
                            options={"max_mean_power_w": 1e9})
    swept = run_sweep(spec, workers=1, progress=False).dataset
    quantity = segslip.sweep.QUANTITIES["mean_power"].values(swept)
    # the same quotient times a power-of-two unit (m g sqrt(g l0) = 16 * 2): equal to rounding of one product
    np.testing.assert_allclose(quantity * robot.unit("power"), swept.mean_power_w.values, rtol=1e-15)


def test_viability_and_actuated_limits_exclude_by_their_stored_numbers():
    axes = {"segment_ratio": [0.8, 1.2], "knee_angle": [110.0, 140.0]}
    probe = SweepSpec.create(fixed=FIXED, axes=axes, options={"robustness": True, "robustness_heights": 10,
                                                              "robustness_angles": 9, "actuated": True})
    stored = run_sweep(probe, workers=1, progress=False).dataset
    measure, cost = stored.viability_measure.values, stored.actuated_cost.values
    for options, values, keep in (({"min_viability_measure": float(np.nanmedian(measure))}, measure,
                                   measure >= np.nanmedian(measure)),
                                  ({"max_actuated_cost": float(np.nanmedian(cost))}, cost, cost <= np.nanmedian(cost))):
        spec = probe.replace(options={"robustness": False, "actuated": False, **options,
                                      **({"robustness_heights": 10, "robustness_angles": 9}
                                         if "min_viability_measure" in options else
                                         {"robustness_heights": 60, "robustness_angles": 81})})
        swept = run_sweep(spec, workers=1, progress=False).dataset
        name = "viability_measure" if "min_viability_measure" in options else "actuated_cost"
        np.testing.assert_array_equal(swept[name].values, values)  # stored because the limit asks for it
        np.testing.assert_array_equal(np.isfinite(swept.performance_index.values), keep)


def test_refined_front_is_admissible_and_undominated(store, data):
    pytest.importorskip("pymoo")
    limit = float(np.nanpercentile(data.peak_knee_torque.values, 70))
    front = pareto_front(SweepSpec.create(fixed=FIXED, axes=AXES), "cost,mobility,knee_torque", workers=1,
                         refine=True, population=8, generations=3, max_knee_torque=limit)
    refined = [row for row in front.rows if row["source"] == "refined"]
    assert front.refined["evaluations"] == 8 * 3  # NSGA-II: one population per generation
    assert all(row["peak_knee_torque"] <= limit for row in front.rows)
    signs = np.array([1.0, -1.0, 1.0])
    rows = np.array([[r["cost_of_locomotion"], r["mobility"], r["peak_knee_torque"]] for r in front.rows]) * signs
    for a in range(len(rows)):
        assert not np.any(np.all(rows <= rows[a], axis=1) & np.any(rows < rows[a], axis=1))
    for row in refined[:2]:  # a refined design's numbers by the public calls, on a leg built here
        leg = _linear_leg(row["segment_ratio"], row["knee_angle"])
        gait = segslip.fixed_point(leg, speed=FIXED["speed"], height=FIXED["height"])
        # the same solver on the same inputs; 1e-9 allows the peak search's own tolerance
        assert row["cost_of_locomotion"] == pytest.approx(gait.stride.cost_of_locomotion, rel=1e-9)
        assert row["peak_knee_torque"] == pytest.approx(segslip.cost.peak_knee_torque(leg, gait), rel=1e-9)


@pytest.fixture()
def spec_file(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text("[leg]\nstiffness = 20.0\np1 = 0.3\np2 = 0.6\ndamping_ratio = 0.1\n[gait]\nspeed = 1.5803\n"
                    "height = 1.05\n[axes]\nsegment_ratio = [0.7, 1.0, 1.4]\nknee_angle = [100.0, 120.0, 140.0]\n")
    return path


def _one_line(result, code, words):
    assert result.exit_code == code, result.output
    text = result.output.strip()
    assert len(text.splitlines()) == 1 and "Traceback" not in text, text
    for word in words:
        assert word in text, text


def test_bad_input_is_one_clear_line(spec_file, store, tmp_path):
    out = str(tmp_path / "o")
    _one_line(runner.invoke(app, ["front", str(spec_file), "--objectives", "cost,speed", "--out", out]), 2,
              ["--objectives", "unknown objective 'speed'", "knee_torque"])
    _one_line(runner.invoke(app, ["front", str(spec_file), "--objectives", "cost", "--out", out]), 2,
              ["at least two"])
    _one_line(runner.invoke(app, ["optimize", str(spec_file), "--processes", "1", "--max-knee-torque-nm", "40"]), 2,
              ["--max-knee-torque-nm", "needs the robot"])
    _one_line(runner.invoke(app, ["front", str(spec_file), "--max-leg-force-n", "400", "--out", out]), 2,
              ["--max-leg-force-n", "needs the robot"])
    # a limit on an output the store does not hold: the sweep option that adds it
    _one_line(runner.invoke(app, ["front", str(store), "--min-step-down", "0.1", "--out", out]), 2,
              ["min_step_down", "max_step_down", "robustness = true"])
    _one_line(runner.invoke(app, ["front", str(store), "--objectives", "cost,robustness", "--out", out]), 2,
              ["robustness", "robustness = true"])


def test_a_limit_no_design_meets_names_itself_and_the_best_value(spec_file, tmp_path):
    nothing = runner.invoke(app, ["optimize", str(spec_file), "--processes", "1", "--max-knee-torque", "0.01"])
    _one_line(nothing, 3, ["nothing admissible", "max_knee_torque = 0.01", "the lowest peak_knee_torque",
                           "raise max_knee_torque to at least"])
    found = optimize(segslip.sweep.load_spec(spec_file), workers=1, max_knee_torque=0.01)
    best = found.nothing_admissible["limits"][0]
    leg = _linear_leg(best["parameters"]["segment_ratio"], best["parameters"]["knee_angle"])
    gait = segslip.fixed_point(leg, speed=1.5803, height=1.05)
    # the cell's stored peak and the public call: the same route and inputs
    assert best["best"] == pytest.approx(segslip.cost.peak_knee_torque(leg, gait), rel=1e-12)
    assert f"{best['best']:.4g}" in found.message
    front = runner.invoke(app, ["front", str(spec_file), "--max-knee-torque", "0.01", "--out", str(tmp_path / "o")])
    _one_line(front, 3, ["nothing admissible", "max_knee_torque = 0.01"])
    assert not (tmp_path / "o").exists()  # no empty table is written


def test_optimize_json_reports_every_limitable_quantity(spec_file):
    shown = runner.invoke(app, ["optimize", str(spec_file), "--processes", "1", "--json"])
    assert shown.exit_code == 0, shown.output
    quantities = json.loads(shown.output)["quantities"]
    assert set(quantities) == set(segslip.sweep.QUANTITIES)
    assert all(quantities[name] is not None and math.isfinite(quantities[name]) for name in quantities)


def test_a_limit_over_a_stored_sweep_is_the_limit_swept_with(store, data):
    """``with_options`` under a limit (no new sweep) gives the index a sweep run with the
    limit stores, bit for bit; and ``segslip sweep --max-knee-torque`` stores the loads
    the limit reads, by itself."""
    limit = float(np.nanmedian(data.peak_knee_torque.values))
    spec = SweepSpec.create(fixed=FIXED, axes=AXES, options={"internal_loads": True})
    _, again = segslip.sweep.with_options(spec, data, max_knee_torque=limit)
    limited = run_sweep(SweepSpec.create(fixed=FIXED, axes=AXES, options={"max_knee_torque": limit}), workers=1,
                        progress=False).dataset
    np.testing.assert_array_equal(again.performance_index.values, limited.performance_index.values)
    np.testing.assert_array_equal(limited.peak_knee_torque.values, data.peak_knee_torque.values)
    assert json.loads(limited.attrs["options"])["max_knee_torque"] == limit  # the store records the limit


def test_cheapest_robust_design_within_two_limits(data):
    """A step and a torque limit together: the optimum meets both by the public calls."""
    spec = SweepSpec.create(fixed=FIXED, axes=AXES)
    limit = float(np.nanpercentile(data.peak_knee_torque.values, 60))
    found = optimize(spec, "cost_of_locomotion", workers=1, max_knee_torque=limit, min_step_down=0.5)
    assert found.nothing_admissible is None
    leg = _linear_leg(found.parameters["segment_ratio"], found.parameters["knee_angle"])
    gait = segslip.fixed_point(leg, speed=FIXED["speed"], height=FIXED["height"])
    # tolerances as in the single-limit test: the solve and the peak search are far finer
    assert segslip.cost.peak_knee_torque(leg, gait) <= limit * (1 + 1e-8)
    step = segslip.robustness(leg, speed=FIXED["speed"], height=FIXED["height"], viability=False).max_step_down
    assert step == found.quantities["max_step_down"] and step >= 0.5
    assert [entry["setting"] for entry in found.constraints] == ["max_knee_torque", "min_step_down"]
