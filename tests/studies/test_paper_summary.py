"""summary.md of ``segslip paper`` (reduced grid) answers a designer on its first screen,
with numbers equal to what the study's own data and independent calls give; every
optimum has one PI; the figures put each marker only on the panel it belongs to."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import segslip
from segslip.studies import paper


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper-summary")
    summary = paper.run_paper(out, grid="small", workers=2)
    return out, summary


def _first_screen(out) -> str:
    text = (out / "summary.md").read_text()
    return text.split("\n## ", 1)[0]


def _answer_and_caveats(out) -> str:
    """The first screen, the default table and the caveats (before the detail sections)."""
    return (out / "summary.md").read_text().split("\n## Headline and why", 1)[0]


def _store(out, name):
    import xarray as xr

    return xr.open_zarr(out / "stores" / f"{name}.zarr")


def test_first_screen_is_short_and_in_words(study):
    """The answer comes before the first heading, in at most 8 lines of words after the
    title, and names the modelling choices in words, not option codes (route: the text
    itself)."""
    out, _ = study
    screen = _first_screen(out)
    assert len([line for line in screen.splitlines()[1:] if line.strip()]) <= 8
    for code in ("omega_at", "omega_units", "stance_min", "leg_length", "normalization=", "damping=", "segment_ratio",
                 "knee_angle"):
        assert code not in screen
    for words in ("thigh", "shank", "knee angle", "straight spring leg", "Passive premise", "headline"):
        assert words in screen


def test_first_screen_optimum_and_cost_spread_come_from_the_store(study):
    """Route: the default plane's store read with xarray in the test: its least e*, its
    largest e* and their relative spread, and the refined optimum of summary.json,
    each appear in the first screen as printed numbers."""
    out, summary = study
    screen = _first_screen(out)
    best = summary["default_optimum"]["linear_lambda_phi0"]
    assert f"lambda = {best['optimum']['segment_ratio']:.4g}" in screen
    assert f"rest knee angle {best['optimum']['knee_angle']:.4g} deg" in screen
    assert f"PI = {best['performance_index']:.4g}" in screen
    with _store(out, "linear_lambda_phi0") as data:
        cost = data["cost_of_locomotion"].values
        ok = (data["status"].values == segslip.Status.OK.code) & np.isfinite(cost)
        low, high = float(cost[ok].min()), float(cost[ok].max())
        i, j = np.unravel_index(int(np.nanargmin(np.where(ok, cost, np.nan))), cost.shape)
        corner = float(data["segment_ratio"][i]), float(data["knee_angle"][j])
    assert f"e* spans {low:.4g} to {high:.4g}, only {100 * (high / low - 1):.2g} %" in screen
    # the cost-only optimum starts from the least-e* cell numpy finds and is never worse
    cost_only = summary["cost_only_optimum"]["linear_lambda_phi0"]
    assert (cost_only["grid_optimum"]["segment_ratio"], cost_only["grid_optimum"]["knee_angle"]) == \
        pytest.approx(corner, rel=1e-12)  # grid values read back from the store: rounding only
    assert cost_only["cost_of_locomotion"] <= low * (1 + 1e-12)  # refinement never reports worse than the cell


def test_straight_baseline_is_the_straight_legs_fixed_point(study):
    """Route: ``segslip.fixed_point(StraightLeg(...))`` at the default gait, called in the
    test with the defaults written out (r = 20, zeta = 0.1, speed 1.6, height 1.05), and
    its e* from ``segslip.cost.cost_of``."""
    from segslip.cost import cost_of

    out, summary = study
    point = segslip.fixed_point(segslip.StraightLeg(20.0, damping_ratio=0.1), speed=1.6, height=1.05)
    expected = cost_of(point).cost_of_locomotion
    # the same deterministic solver on the same inputs: equal to rounding
    assert summary["straight_baseline"]["cost_of_locomotion"] == pytest.approx(expected, rel=1e-12)
    assert f"at the same gait has e* = {expected:.4g}" in _first_screen(out)


def test_passive_error_is_passive_check_of_the_optimum(study):
    """Route: ``segslip.cost.passive_check`` run in the test on the default optimum's
    leg (p1 = 0.3, p2 = 0.6) at the default gait; its relative error is printed."""
    from segslip.cost import passive_check

    out, summary = study
    point = summary["default_optimum"]["linear_lambda_phi0"]["optimum"]
    leg = segslip.LinearKneeLeg(20.0, segment_ratio=point["segment_ratio"], knee_angle=point["knee_angle"],
                                attachment=(0.3, 0.6), damping_ratio=0.1)
    check = passive_check(leg, speed=1.6, height=1.05)
    assert check.status == "ok"
    # a root solve to 1e-12 on the same inputs: agreement to 1e-9 relative
    assert summary["passive_check"]["relative_error"] == pytest.approx(check.relative_error, rel=1e-9)
    assert f"by {abs(100 * check.relative_error):.2g} %" in _first_screen(out)
    straight = passive_check(segslip.StraightLeg(20.0, damping_ratio=0.1), speed=1.6, height=1.05)
    assert summary["passive_check_straight"]["relative_error"] == pytest.approx(straight.relative_error, rel=1e-9)
    assert f"(the straight leg's by {abs(100 * straight.relative_error):.2g} %)" in (out / "summary.md").read_text()


def test_one_pi_per_optimum(study):
    """Route: ``segslip optimize``'s function run in the test on the spec the study wrote
    (``specs/linear_lambda_phi0.toml``, loaded by the TOML reader): the same spec, hence
    the same optimum and PI as the table and the sensitivity's default row."""
    from segslip.sweep import load_spec, optimize

    out, summary = study
    spec = load_spec(out / "specs" / "linear_lambda_phi0.toml")
    assert spec.to_dict() == summary["planes"]["linear_lambda_phi0"]["spec"]
    table = summary["default_optimum"]["linear_lambda_phi0"]
    default_row = next(r for r in summary["sensitivity"] if r["varied"] == "default")
    found = optimize(spec, workers=1)
    # one deterministic sweep and one deterministic Nelder-Mead: identical numbers
    assert found.value == table["performance_index"] == default_row["performance_index"]
    assert found.parameters == table["optimum"] == default_row["optimum"]


def test_holds_and_fails_follow_the_emergence_criterion(study):
    """Route: the emergence criterion (lambda in [0.9, 1.1], phi0 in [100, 120] deg)
    applied in the test to each optimum that differs from the defaults in one choice;
    each such choice is listed under 'holds' or under 'fails' accordingly."""
    from segslip.studies._words import WORDS

    out, summary = study
    screen = _answer_and_caveats(out)
    line = next(text for text in screen.splitlines() if text.startswith("- **The paper's headline:**"))
    holds, _, fails = line.partition("It fails when one choice changes to:")
    defaults = summary["default_options"]
    checked = 0
    for combo in summary["optima"]:
        changed = [k for k in defaults if combo["plane"] == "linear_lambda_phi0" and combo[k] != defaults[k]]
        if len(changed) != 1:
            continue
        point = combo["optimum"]
        near = 0.9 <= point["segment_ratio"] <= 1.1 and 100.0 <= point["knee_angle"] <= 120.0
        words = WORDS[changed[0]][combo[changed[0]]]
        assert words in (holds if near else fails), words
        checked += 1
    assert checked == 6  # omega_at has 2 other values, each of the other four choices 1


def test_plane_figure_markers_sit_on_their_own_panel(study):
    """Route: the matplotlib artists of the figure, by gid: the refined PI optimum only
    on the PI map; each map's own best cell (numpy's argmin/argmax of the store) only
    on that map."""
    out, summary = study
    with _store(out, "linear_lambda_phi0") as data:
        data = data.load()
    default = summary["default_optimum"]["linear_lambda_phi0"]
    baseline = summary["straight_baseline"]["cost_of_locomotion"]
    fig = paper.plane_figure(data, default, "t", baseline)
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(axes) == 3
    for ax, variable in zip(axes, paper.PANELS):
        gids = [line.get_gid() for line in ax.get_lines()]
        assert ("refined_optimum" in gids) == (variable == "performance_index")
        values = np.where(data["status"].values == segslip.Status.OK.code, data[variable].values, np.nan)
        i, j = np.unravel_index(int(np.nanargmax(values) if variable == "mobility" else np.nanargmin(values)),
                                values.shape)
        star = next(line for line in ax.get_lines() if line.get_gid() == "optimum")
        np.testing.assert_array_equal(star.get_xydata(), [[float(data["segment_ratio"][i]),
                                                           float(data["knee_angle"][j])]])
        assert ax.get_xscale() == "log"  # lambda is log-spaced in the spec
    # the straight-leg baseline: one bar, on the e* colour bar only, at the baseline's e*
    bars = [(ax, line) for ax in fig.axes for line in ax.get_lines() if line.get_gid() == "straight_baseline"]
    cost_low, cost_high = np.nanmin(data["cost_of_locomotion"].values), np.nanmax(data["cost_of_locomotion"].values)
    if cost_low <= baseline <= cost_high:
        assert len(bars) == 1
        bar_ax, bar = bars[0]
        cost_mesh = next(c for c in axes[0].collections if c.get_gid() == "values")
        assert bar_ax is cost_mesh.colorbar.ax
        np.testing.assert_array_equal(bar.get_ydata(), [baseline, baseline])
    else:
        assert not bars
    circle = next(line for line in axes[2].get_lines() if line.get_gid() == "refined_optimum")
    np.testing.assert_array_equal(circle.get_xydata(), [[default["optimum"]["segment_ratio"],
                                                         default["optimum"]["knee_angle"]]])


def test_p1_p2_figure_says_ties_not_max(study):
    """Route: on the placement plane the diagonal p1 = p2 is one straight spring
    (docs/model.md identity), so e* ties there: the figure dots the ties, stars none."""
    out, summary = study
    with _store(out, "linear_p1_p2") as data:
        data = data.load()
    fig = paper.plane_figure(data, summary["default_optimum"]["linear_p1_p2"], "t")
    cost_ax = fig.axes[0]
    gids = [line.get_gid() for line in cost_ax.get_lines()]
    assert "optimum" not in gids and "ties" in gids
    ties = next(line for line in cost_ax.get_lines() if line.get_gid() == "ties").get_xydata()
    assert all(math.isclose(p1, p2, abs_tol=1e-12) for p1, p2 in ties)  # grid values: exact up to rounding
    legend = " ".join(t.get_text() for t in cost_ax.get_legend().get_texts())
    assert "ties" in legend


def test_option_figure_has_one_title_and_one_colour_scale(study):
    """Route: the artists: every panel's colour mesh shares one (vmin, vmax), equal to
    the least and largest ok e* over the four option sweeps read from summary.json's
    spreads; one colour bar; one figure title; grey cells named in a legend."""
    from segslip.sweep import SweepSpec, run_sweep

    out, summary = study
    spreads = [c for c in summary["facts"]["cost_spread"] if c["plane"] == "linear_lambda_phi0"]
    low = min(c["min"] for c in spreads)
    high = max(c["max"] for c in spreads)
    datasets = {}
    for damping in paper.DAMPING:
        for normalization in paper.NORMALIZATION:
            kind, fixed, axes = paper.plane_definitions(paper.GRIDS["small"], damping, normalization)[
                "linear_lambda_phi0"]
            spec = SweepSpec.create(kind, fixed=fixed, axes=axes)
            run = run_sweep(spec, None, workers=1, progress=False)
            datasets[("linear_lambda_phi0", damping, normalization)] = (spec, run.dataset, run.counts)
    fig = paper.dynamics_figure(datasets, "title")
    assert fig.get_suptitle() == "title"
    meshes = [c for ax in fig.axes for c in ax.collections if c.get_gid() == "values"]
    assert len(meshes) == 4
    for mesh in meshes:
        assert (mesh.norm.vmin, mesh.norm.vmax) == pytest.approx((low, high), rel=1e-12)  # same data, rounding
    colorbars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(colorbars) == 1
    grey = [ax for ax in fig.axes if ax.get_legend() is not None
            and any("grey" in t.get_text() for t in ax.get_legend().get_texts())]
    failed = [key for key, (_s, _d, counts) in datasets.items() if sum(n for k, n in counts.items() if k != "ok")]
    assert len(grey) == len(failed)


def test_summary_json_is_the_markdown_data(study):
    """Route: summary.json read back equals the returned summary (one source for both)."""
    out, summary = study
    assert json.loads((out / "summary.json").read_text())["default_optimum"] == summary["default_optimum"]


def _row(summary, varied, value):
    return next(r for r in summary["sensitivity"] if r["varied"] == varied and r["value"] == value)


@pytest.mark.parametrize(("varied", "value"), [("stiffness", 30.0), ("p2", 0.9)])
def test_r_and_placement_rows_are_the_optimum_of_their_own_spec(study, varied, value):
    """Route: ``segslip.sweep.optimize`` (sweep + refinement, in this process) on the
    row's spec gives the row's optimum and PI; and ``segslip.fixed_point`` of the leg built
    here with r or p2 changed (not the sweep's batch solver) gives the row's e* at that
    optimum, so the changed value reached the legs."""
    from segslip.cost import cost_of
    from segslip.sweep import optimize

    out, summary = study
    row = _row(summary, varied, value)
    spec = paper.sensitivity_spec(paper.GRIDS["small"], varied, value)
    found = optimize(spec, workers=1)
    # one deterministic sweep and one deterministic Nelder-Mead: identical numbers
    assert found.parameters == row["optimum"] and found.value == row["performance_index"]
    r, p2 = (value, 0.6) if varied == "stiffness" else (20.0, value)
    leg = segslip.LinearKneeLeg(r, segment_ratio=row["optimum"]["segment_ratio"],
                                knee_angle=row["optimum"]["knee_angle"], attachment=(0.3, p2), damping_ratio=0.1)
    point = segslip.fixed_point(leg, speed=1.6, height=1.05)
    # the same root by two solvers at 1e-10 apex tolerance; e* agrees to 1e-8 relative
    assert cost_of(point).cost_of_locomotion == pytest.approx(row["cost_of_locomotion"], rel=1e-8)
    label = "r (leg stiffness, eq. 8)" if varied == "stiffness" else "p2 (spring end on the shank)"
    assert f"| {label} | {value:.4g} |" in (out / "summary.md").read_text()


def test_passive_map_cells_are_passive_check_calls(study):
    """Route: ``segslip.cost.passive_check`` called in the test on two cells' legs (p1 = 0.3,
    p2 = 0.6, default gait); the map's range is the min and max over its cells; the best
    cells are the argmin of PI (eq. 19) recomputed here from the cells' costs and mobility."""
    from segslip.cost import passive_check

    out, summary = study
    cells = summary["passive_map"]["cells"]
    assert len(cells) == paper.GRIDS["small"]["passive"] ** 2
    for cell in (cells[0], cells[-1]):
        leg = segslip.LinearKneeLeg(20.0, segment_ratio=cell["segment_ratio"], knee_angle=cell["knee_angle"],
                                    attachment=(0.3, 0.6), damping_ratio=0.1)
        check = passive_check(leg, speed=1.6, height=1.05)
        # the same deterministic root solve on the same inputs: equal to rounding
        assert cell["relative_error"] == pytest.approx(check.relative_error, rel=1e-12)
    errors = [c["relative_error"] for c in cells if c["relative_error"] is not None]
    assert summary["passive_map"]["relative_error_min"] == min(errors)
    assert summary["passive_map"]["relative_error_max"] == max(errors)
    for cost, key in (("passive_cost", "passive_pi"), ("actuated_cost", "actuated_pi")):
        values = [c[cost] for c in cells]
        index = [c[cost] / min(values) - c["mobility"] / max(c["mobility"] for c in cells) for c in cells]
        best = cells[int(np.argmin(index))]
        assert summary["passive_map"]["best_cells"][key] == {"segment_ratio": best["segment_ratio"],
                                                             "knee_angle": best["knee_angle"]}
    survives = summary["passive_map"]["best_cells"]["passive_pi"] == summary["passive_map"]["best_cells"]["actuated_pi"]
    assert summary["passive_map"]["pi_answer_survives"] == survives
    screen = _answer_and_caveats(out)
    assert f"error lies between {100 * min(errors):.3g} % and {100 * max(errors):.3g} %" in screen
    assert ("the design answer survives" if survives else "the design answer moves") in screen


def test_stable_optimum_eigenvalue_is_an_independent_fixed_point(study):
    """Route: ``segslip.fixed_point`` called in the test at the reported self-stable and
    unconstrained optima (leg built here); its eigenvalue equals the reported one and the
    self-stable one has |eigenvalue| < 1."""
    out, summary = study
    stability = summary["stability"]
    for what in ("unconstrained", "stable"):
        row = stability[what]
        leg = segslip.LinearKneeLeg(20.0, segment_ratio=row["optimum"]["segment_ratio"],
                                    knee_angle=row["optimum"]["knee_angle"], attachment=(0.3, 0.6), damping_ratio=0.1)
        point = segslip.fixed_point(leg, speed=1.6, height=1.05)
        # the same public solver on the same inputs: equal to rounding
        assert row["eigenvalue"] == pytest.approx(point.eigenvalue, rel=1e-12)
        assert row["stable"] == (abs(point.eigenvalue) < 1.0)
    assert abs(stability["stable"]["eigenvalue"]) < 1.0
    assert f"eigenvalue {stability['unconstrained']['eigenvalue']:.4f}" in _first_screen(out)


def test_passive_figure_marks_both_best_cells_on_the_index_panel(study):
    """Route: the figure's artists by gid: the star is the least actuated PI of the map
    (numpy argmin here), the circle the least passive PI; nothing is starred on the error
    panel (an error is not ranked)."""
    _out, summary = study
    result = paper.passive_map_task({"fixed": {**paper.DEFAULT_GAIT, "p1": 0.3, "p2": 0.6},
                                     "axes": {"segment_ratio": {"start": 0.4, "stop": 2.5, "num": 3, "scale": "log"},
                                              "knee_angle": {"start": 60.0, "stop": 170.0, "num": 3}},
                                     "gait": paper.DEFAULT_GAIT})
    data = result["dataset"]
    fig = paper.passive_map_figure(data, "t")
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    actuators = segslip.model.options.ACTUATORS
    assert len(panels) == 2 * len(actuators)  # the error row, then the index row
    for column, name in enumerate(actuators):
        error_ax, index_ax = panels[column], panels[len(actuators) + column]
        assert not [line for line in error_ax.get_lines() if line.get_gid() in ("optimum", "passive_optimum")]
        for gid, variable in (("optimum", f"{name}_performance_index"), ("passive_optimum", "performance_index")):
            values = data[variable].values
            i, j = np.unravel_index(int(np.nanargmin(values)), values.shape)
            marker = next(line for line in index_ax.get_lines() if line.get_gid() == gid)
            np.testing.assert_array_equal(marker.get_xydata(), [[float(data["segment_ratio"][i]),
                                                                 float(data["knee_angle"][j])]])
    assert summary["passive_map"]["cells"] == result["cells"]


def test_first_screen_gives_the_design_in_si_its_stability_and_its_cost(study):
    """Route: the recommended design rebuilt in the test and its gait solved by
    ``segslip.fixed_point``; the SI values from the unit definitions written here (length
    l0 = 0.5 m, force m g, power m g sqrt(g l0) for the 20 kg, 7848 N/m robot); the PI
    of the first screen names the cells it is normalised over, and the placement bullet
    never recommends p1 = p2."""
    from segslip.cost import cost_of

    out, summary = study
    screen = _first_screen(out)
    rec = summary["recommendation"]
    point = rec["point"]
    leg = segslip.LinearKneeLeg(20.0, point["segment_ratio"], point["knee_angle"], attachment=(0.3, 0.6),
                                damping_ratio=0.1)
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
    mass, length, g = 20.0, 0.5, 9.81
    l1, l2 = (1000 * length * x for x in leg.segment_lengths)
    a, c = (1000 * length * x for x in leg.attachment_lengths)
    spring = leg.spring_constant * mass * g / length
    assert f"thigh {l1:.0f} mm, shank {l2:.0f} mm, spring ends {a:.0f} mm and {c:.0f} mm from the knee" in screen
    assert f"knee spring {spring:,.0f} N/m".replace(",", " ") in screen
    assert f"eigenvalue {gait.eigenvalue:.4f}" in screen and ("self-stable" in screen) == gait.stable
    record = cost_of(gait)
    power = record.total_loss / record.stride_time * mass * g * math.sqrt(g * length)
    # the same solve and one multiplication by the power unit: equal to the printed digits
    assert f"{power:.1f} W on average" in screen
    for at in [m.start() for m in __import__("re").finditer(r"\bPI = ", screen)]:
        assert "normalised over" in screen[at:at + 80]
    placement = next(line for line in (out / "summary.md").read_text().splitlines()
                     if line.startswith("- **Spring placement:**"))
    assert "so it names no placement" in placement and "best placement" not in placement


def test_every_actuator_at_the_recommended_leg_is_its_own_passive_check(study):
    """Route: ``segslip.cost.passive_check`` with each actuator, called in the test on the
    default optimum's leg; the first screen names the cheapest of them and by how much."""
    from segslip.cost import passive_check

    out, summary = study
    rows = summary["passive_check"]["actuators"]
    optimum = summary["default_optimum"]["linear_lambda_phi0"]["optimum"]
    leg = segslip.LinearKneeLeg(20.0, segment_ratio=optimum["segment_ratio"], knee_angle=optimum["knee_angle"],
                                attachment=(0.3, 0.6), damping_ratio=0.1)
    costs = {}
    for name in segslip.model.options.ACTUATORS:
        check = passive_check(leg, speed=1.6, height=1.05, actuator=name)
        # the same deterministic solve on the same inputs: equal to rounding
        assert rows[name]["actuated_cost"] == pytest.approx(check.actuated_cost, rel=1e-12)
        costs[name] = check.actuated_cost
    cheapest = min(costs, key=costs.get)
    assert f"the cheapest actuator is {cheapest}" in _first_screen(out)
    for name, row in summary["passive_map"]["actuators"].items():
        errors = [c["actuators"][name]["relative_error"] for c in summary["passive_map"]["cells"]
                  if c["actuators"][name]["relative_error"] is not None and c["mobility"] is not None]
        assert row["relative_error_min"] == pytest.approx(min(errors), rel=1e-12)  # min over the cells, rounding
        assert row["relative_error_max"] == pytest.approx(max(errors), rel=1e-12)


def test_front_section_against_brute_force_over_the_store(study):
    """The study's front (cost, mobility, peak knee torque over the default plane) is
    the set of stored cells no other stored cell beats in all three (an O(n^2) check
    here), and the best PI cell of the store is on it, as the first screen says."""
    out, summary = study
    data = _store(out, "linear_lambda_phi0")
    cost = data.cost_of_locomotion.values.ravel()
    omega = data.mobility.values.ravel()
    torque = data.peak_knee_torque.values.ravel()
    rows = [(c, -w, t) for c, w, t in zip(cost, omega, torque) if np.isfinite([c, w, t]).all()]
    size = sum(1 for a in rows if not any(all(b[k] <= a[k] for k in range(3)) and any(b[k] < a[k] for k in range(3))
                                          for b in rows if b is not a))
    front = summary["front"]
    assert front["size"] == size and front["admissible"] == len(rows)
    best = np.unravel_index(int(np.nanargmin(data.performance_index.values)), data.performance_index.shape)
    cell = {name: float(data[name].values[i]) for name, i in zip(data.performance_index.dims, best)}
    assert {k: front["recommended"][k] for k in cell} == cell
    assert front["recommended"]["on_front"]
    assert f"The index's best grid cell is on the trade-off front: {size} of the plane's {len(rows)} designs" \
        in _first_screen(out)
    manifest = json.loads((out / "paper-manifest.json").read_text())
    assert {"fig_front.png", "fig_front.pdf"} <= set(manifest["files"])
