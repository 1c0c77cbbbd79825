"""The page's callbacks without a browser: a clicked cell returns its gait and numbers, a
design without a gait returns its reason, bad control values give the library's message,
downloads parse back into a spec, and the command is registered without loading Panel."""

from __future__ import annotations

import html
import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import segslip
from segslip.explore import DesignControls, design_json, design_toml, solve_design

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

NO_GAIT = DesignControls(stiffness=3.0)  # too soft for the default apex: every stride collapses


def test_solved_design_is_a_periodic_gait_with_its_numbers():
    """Route: the stride from the reported apex at the reported touchdown angle returns to
    the same apex (the fixed-point identity), and e* = (leg + ground loss)/stride length
    (eq. 17) from the stride's own losses."""
    result = solve_design(DesignControls(), 1.2, 120.0)
    assert result.ok and result.reason == ""
    numbers = result.numbers
    leg, ground = result.leg, result.ground
    again = segslip.stride(leg, numbers["apex_height"], numbers["apex_speed"], numbers["touchdown_angle_deg"],
                           ground)
    # the solver's fixed-point residual bound is 1e-9 l0 (Newton at the leg's tolerances); 1e-7 leaves room
    assert abs(again.apex_height - numbers["apex_height"]) < 1e-7
    cost = (again.leg_loss + again.ground_loss) / again.stride_length
    # same stride recomputed: only integration round-off separates them
    assert numbers["cost_of_locomotion"] == pytest.approx(cost, rel=1e-9)
    for key in ("eigenvalue", "mobility", "peak_knee_torque", "peak_leg_force"):
        assert numbers[key] is not None and math.isfinite(numbers[key])
    assert result.stride.trajectory is not None
    # SI: stiffness k = r m g / l0 (eq. 8) with the default robot
    assert result.si["leg_stiffness_n_per_m"] == pytest.approx(20.0 * 30.0 * 9.81 / 0.5, rel=1e-15)


def test_design_without_a_gait_returns_its_reason():
    """Route: strides over the whole range of touchdown angles, none of which completes
    (so no fixed point can exist), computed here with segslip.stride."""
    result = solve_design(NO_GAIT, 1.0, 110.0)
    assert not result.ok
    assert "no periodic gait" in result.reason and "no stride" in result.reason
    leg = NO_GAIT.leg(1.0, 110.0)
    statuses = {segslip.stride(leg, 1.05, 1.6, angle, NO_GAIT.ground()).status
                for angle in np.linspace(1.0, 89.0, 45)}
    assert "ok" not in statuses


def test_session_click_returns_gait_and_reason():
    """The session's click handler (as the tap calls it): a cell with a gait shows the
    touchdown angle of segslip.fixed_point (route: called here); a cell without shows the reason."""
    from segslip.explore import ExploreSession, compute_plane

    axes = {"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 130.0]}
    session = ExploreSession(compute_plane(DesignControls(), axes=axes))
    result = session.click(1, 0).result(timeout=60)
    ratio, angle = 0.8, 130.0
    assert (result.segment_ratio, result.knee_angle) == (ratio, angle)
    gait = segslip.fixed_point(DesignControls().leg(ratio, angle), speed=1.6, height=1.05)
    assert f"data-value='{gait.touchdown_angle_deg!r}'" in session.numbers.object
    # the gait view holds the clicked stride's hip path (route: segslip.stride from that fixed point)
    drawn = segslip.stride(DesignControls().leg(ratio, angle), gait.apex_height, gait.apex_speed,
                           gait.touchdown_angle_deg, trajectory=True)
    assert session.gait_pane.visible
    # the same stride integrated again from the same doubles: exact
    assert session.gait_view.sources["path"].data["x"] == drawn.trajectory["x"].tolist()

    failing = ExploreSession(compute_plane(NO_GAIT, axes=axes))
    failing.click(0, 0).result(timeout=60)
    assert "No periodic gait" in failing.numbers.object and "no stride" in failing.numbers.object
    assert not failing.gait_pane.visible


@pytest.mark.parametrize("name, value, flag", [("stiffness", -1.0, "--stiffness"),
                                               ("damping_ratio", -0.5, "--damping-ratio"),
                                               ("p1", 1.5, "--p1"), ("height", 0.0, "--height")])
def test_bad_control_value_shows_the_cli_message(name, value, flag):
    """A bad control value shows the message the CLI prints for the same value, with the
    setting's name where the CLI names its flag (route: segslip fixedpoint run here)."""
    from segslip.explore import ExploreSession

    session = ExploreSession(live=False)
    session.widgets[name].value = value
    assert session.message.visible
    shown = html.unescape(session.message.object)
    done = subprocess.run([sys.executable, "-m", "segslip", "fixedpoint", flag, str(value)], capture_output=True,
                          text=True)
    assert done.returncode == 2
    rule = shown.split(name, 1)[1]  # "must be ..., got ..." after the name
    assert shown.startswith(name) and rule.strip() and done.stderr.strip().endswith(rule)


def test_downloads_parse_back_into_the_same_design():
    """TOML: tomllib and SweepSpec.from_dict read it back to the same values (route: the
    library's spec parser); JSON: json.loads gives the same numbers."""
    from segslip.sweep import SweepSpec

    result = solve_design(DesignControls(p1=0.25, p2=0.7), 1.5, 95.0)
    spec = SweepSpec.from_dict(tomllib.loads(design_toml(result)))
    fixed = spec.fixed_values
    assert (fixed["segment_ratio"], fixed["knee_angle"], fixed["p1"], fixed["p2"]) == (1.5, 95.0, 0.25, 0.7)
    data = json.loads(design_json(result))
    assert data["numbers"]["touchdown_angle_deg"] == result.numbers["touchdown_angle_deg"]
    assert data["design"]["leg"]["attachment"] == [0.25, 0.7]


def test_command_is_registered_without_loading_panel():
    """segslip --help lists explore, and registering it imports no Panel, Bokeh or numba
    (route: sys.modules of a fresh interpreter)."""
    code = ("import sys, segslip.cli._app as a; print(sorted(m for m in ('panel', 'bokeh', 'numba') "
            "if m in sys.modules)); print('explore' in [c.name for c in a.app.registered_commands])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split("\n")[:2] == ["[]", "True"]


@pytest.mark.parametrize("arguments, message", [(["--port", "70000"], "--port must be in 1..65535"),
                                                (["/no/such/store"], "does not exist")])
def test_bad_command_input_exits_2_with_one_line(arguments, message):
    """Bad input: exit 2, one line on stderr (the CLI's convention)."""
    done = subprocess.run([sys.executable, "-m", "segslip", "explore", *arguments], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and message in done.stderr


def test_store_is_shown_and_its_cells_solved_with_its_settings(tmp_path):
    """segslip explore STORE: the page's plane is the store's (route: open_store read
    here), and a click solves with the store's settings (route: fixed_point here)."""
    from segslip.explore import ExploreSession
    from segslip.explore._plane import open_plane
    from segslip.sweep import SweepSpec, open_store, run_sweep

    spec = SweepSpec.create("linear-knee", fixed={"stiffness": 25.0, "speed": 1.4},
                            axes={"segment_ratio": [0.9, 1.1, 1.4], "knee_angle": [100.0, 125.0]})
    run_sweep(spec, tmp_path / "plane.zarr", workers=1, progress=False)
    plane = open_plane(tmp_path / "plane.zarr")
    stored = open_store(tmp_path / "plane.zarr")["cost_of_locomotion"].transpose("knee_angle", "segment_ratio")
    # read back from the same store: exact
    np.testing.assert_array_equal(plane.values["e*"], np.asarray(stored.values, float))
    session = ExploreSession(plane)
    assert session.widgets["stiffness"].disabled and session.controls().stiffness == 25.0
    result = session.click(1, 2).result(timeout=60)
    gait = segslip.fixed_point(segslip.LinearKneeLeg(25.0, 1.4, 125.0), speed=1.4, height=1.05)
    assert result.numbers["touchdown_angle_deg"] == gait.touchdown_angle_deg


def test_store_without_the_plane_exits_2_naming_what_is_missing(tmp_path):
    """A store that does not sweep knee_angle: one line naming the missing axis, exit 2
    (route: the store's own axes, chosen here)."""
    from segslip.sweep import SweepSpec, run_sweep

    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.9, 1.1]})
    run_sweep(spec, tmp_path / "line.zarr", workers=1, progress=False)
    done = subprocess.run([sys.executable, "-m", "segslip", "explore", str(tmp_path / "line.zarr")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "does not sweep knee_angle" in done.stderr


def test_result_for_a_closed_tab_is_dropped_without_error():
    """A plane that arrives after its tab was closed (Bokeh destroyed the document) is
    dropped quietly: no exception, no error counted (route: a document that refuses
    callbacks, as a destroyed one does)."""
    from segslip.explore import ExploreSession

    class DestroyedDocument:
        def add_next_tick_callback(self, callback):
            raise AttributeError("'DocumentCallbackManager' object has no attribute '_change_callbacks'")

    session = ExploreSession(live=False)
    session._doc = DestroyedDocument()
    session._ui(session._say, "late")
    assert session.closed and session.counts["errors"] == 0


def test_store_with_a_robot_shows_si_values_for_that_robot(tmp_path):
    """segslip explore STORE of the issue's designer robot (12 kg, 0.45 m, 9000 N/m): the
    robot controls show it and a clicked design's SI values are for it, not the page's
    default robot. Route: the SI units written here from their definitions (force m g,
    torque m g l0, stiffness k = r m g / l0), with the store's recorded robot."""
    from segslip.explore import ExploreSession
    from segslip.explore._plane import open_plane
    from segslip.sweep import SweepSpec, run_sweep

    mass, leg_length, stiffness, gravity = 12.0, 0.45, 9000.0, 9.81
    spec = SweepSpec.create("linear-knee", fixed={"speed_mps": 2.5, "height_m": 0.4725, "p1": 0.3, "p2": 0.6},
                            axes={"segment_ratio": [0.9, 1.2], "knee_angle": [110.0, 130.0]},
                            robot={"mass": mass, "leg_length": leg_length, "leg_stiffness": stiffness})
    run_sweep(spec, tmp_path / "robot.zarr", workers=1, progress=False)
    session = ExploreSession(open_plane(tmp_path / "robot.zarr"))
    assert (session.widgets["robot_mass"].value, session.widgets["robot_leg_length"].value) == (mass, leg_length)
    result = session.click(1, 1).result(timeout=60)
    assert result.ok
    si, numbers = result.si, result.numbers
    assert (si["mass_kg"], si["leg_length_m"]) == (mass, leg_length)
    # r was derived from k and back again: two roundings of a double
    assert si["leg_stiffness_n_per_m"] == pytest.approx(stiffness, rel=1e-14)
    # one multiplication by the unit on each side (same operands): equal up to one rounding
    assert si["peak_knee_torque_nm"] == pytest.approx(numbers["peak_knee_torque"] * mass * gravity * leg_length,
                                                      rel=1e-15)
    assert si["peak_leg_force_n"] == pytest.approx(numbers["peak_leg_force"] * mass * gravity, rel=1e-15)
    assert si["apex_speed_mps"] == pytest.approx(2.5, rel=1e-12)  # the store's gait, given in m/s


def test_map_axes_follow_the_store_and_the_legend_is_outside_the_frame(tmp_path):
    """A store's axes are drawn with the scale it records on each coordinate (log knee
    angles too); the legend is laid out below the plot, not over its cells. Route: the
    store's coordinate attributes, read here with open_store."""
    from bokeh.models import Legend, LinearScale, LogScale

    from segslip.explore import ExploreSession
    from segslip.explore._plane import open_plane
    from segslip.sweep import SweepSpec, open_store, run_sweep

    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": {"start": 0.8, "stop": 1.25, "num": 2},
                                                 "knee_angle": {"start": 100.0, "stop": 130.0, "num": 2,
                                                                "scale": "log"}})
    run_sweep(spec, tmp_path / "scales.zarr", workers=1, progress=False)
    stored = open_store(tmp_path / "scales.zarr")
    assert (stored["segment_ratio"].attrs["scale"], stored["knee_angle"].attrs["scale"]) == ("linear", "log")
    fig = ExploreSession(open_plane(tmp_path / "scales.zarr")).figure
    assert isinstance(fig.x_scale, LinearScale) and isinstance(fig.y_scale, LogScale)
    assert not any(isinstance(item, Legend) for item in fig.center)
    assert any(isinstance(item, Legend) for item in fig.below)
    live = ExploreSession(live=False, live_axes={"segment_ratio": [0.8, 1.2], "knee_angle": [100.0, 120.0]}).figure
    assert isinstance(live.x_scale, LinearScale)  # listed values: no spacing to draw as log


def test_every_optional_output_of_a_store_can_be_mapped(tmp_path):
    """A store holding the stable window and the internal loads: each of its optional
    outputs (the declared ones, sweep._outputs; SI companions aside, as the map is
    dimensionless) is a map quantity, and choosing the stable window maps the store's
    stable_window_deg. Route: the store's own array, read here with open_store."""
    from segslip.explore import ExploreSession
    from segslip.explore._plane import open_plane
    from segslip.sweep import SweepSpec, open_store, run_sweep
    from segslip.explore import MAP_QUANTITIES
    from segslip.sweep._outputs import OPTIONAL_OUTPUTS, SI_OUTPUTS

    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [1.0, 1.2], "knee_angle": [110.0]},
                            options={"stable_window": True, "internal_loads": True})
    run_sweep(spec, tmp_path / "window.zarr", workers=1, progress=False)
    stored = open_store(tmp_path / "window.zarr")
    optional = [name for name in stored.data_vars if name in OPTIONAL_OUTPUTS and name not in SI_OUTPUTS]
    assert "stable_window_deg" in optional and "peak_knee_torque" in optional
    session = ExploreSession(open_plane(tmp_path / "window.zarr"))
    mapped = {MAP_QUANTITIES[key][0] for key in session.quantity.options}
    assert set(optional) <= mapped
    key = next(k for k in session.quantity.options if MAP_QUANTITIES[k][0] == "stable_window_deg")
    session.quantity.value = key
    expected = stored["stable_window_deg"].transpose("knee_angle", "segment_ratio").values.ravel()
    # read back from the same store: exact
    np.testing.assert_array_equal(np.asarray(session.source.data["value"], float), expected)


def test_every_optional_output_a_store_can_hold_can_be_chosen(tmp_path):
    """A store swept with every optional output switched on (stable window, internal
    loads, the actuated gait, robustness): each declared optional output it holds that is
    a number or a yes/no (sweep._outputs; status codes and the SI companions aside) is a
    map quantity, and choosing it maps the store's own array, NaN where the gait (and, for
    an actuated output, the actuated gait) is not ok. Route: the store read here with
    open_store."""
    from segslip.explore import MAP_QUANTITIES, ExploreSession
    from segslip.explore._plane import ACTUATED_OUTPUTS, open_plane
    from segslip.model import Status
    from segslip.sweep import SweepSpec, open_store, run_sweep
    from segslip.sweep._outputs import OPTIONAL_OUTPUTS, SI_OUTPUTS

    mappable = {name for name, output in OPTIONAL_OUTPUTS.items()
                if name not in SI_OUTPUTS and (output.dtype.startswith("float") or output.dtype == "bool")}
    # every declared one has its quantity, whether or not this store holds it
    assert mappable <= {variable for variable, _, _ in MAP_QUANTITIES.values()}
    # a coarse viability grid: the outputs exist, their accuracy is not what is tested
    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [1.0, 1.2], "knee_angle": [110.0]},
                            options={"stable_window": True, "internal_loads": True, "actuated": True,
                                     "robustness": True, "robustness_heights": 5, "robustness_angles": 5})
    run_sweep(spec, tmp_path / "all.zarr", workers=1, progress=False)
    stored = open_store(tmp_path / "all.zarr").transpose("knee_angle", "segment_ratio")
    held = mappable & set(stored.data_vars)
    assert held == mappable  # this store holds them all
    session = ExploreSession(open_plane(tmp_path / "all.zarr"))
    by_variable = {MAP_QUANTITIES[key][0]: key for key in session.quantity.options}
    ok = stored["status"].values == Status.OK.code
    for variable in sorted(held):
        session.quantity.value = by_variable[variable]
        valid = ok & (stored["actuated_status"].values == Status.OK.code) if variable in ACTUATED_OUTPUTS else ok
        expected = np.where(valid, stored[variable].values.astype(float), np.nan).ravel()
        # read back from the same store: exact
        np.testing.assert_array_equal(np.asarray(session.source.data["value"], float), expected,
                                      err_msg=variable)


def _wait(condition, timeout=60.0):
    import time

    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    raise AssertionError("timed out")


def test_a_click_on_the_selected_cell_solves_it_again():
    """The page forwards every tap as a new click (a counter in the clicks source): the
    same cell twice is solved twice (route: the session's own click count and generation)."""
    from segslip.explore import ExploreSession, compute_plane

    axes = {"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 130.0]}
    session = ExploreSession(compute_plane(DesignControls(), axes=axes))
    for n in (1, 2):  # what the page's tap forwarder writes: the tap's map coordinates and a counter
        session.click_source.data = {"x": [1.25], "y": [130.0], "n": [n]}
        _wait(lambda: f"data-generation='{n}'" in session.numbers.object)
    assert session.counts["clicks"] == 2 and session._generation["design"] == 2
    assert (session.design.segment_ratio, session.design.knee_angle) == (1.25, 130.0)


def test_a_control_change_re_solves_the_shown_design():
    """Click a cell at r = 20, set r = 15: the shown design becomes the r = 15 gait of the
    same cell (route: segslip.fixed_point at r = 15, called here), its PI relative to the
    new plane, and it is marked stale until then."""
    from segslip.explore import ExploreSession

    axes = {"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 130.0]}
    session = ExploreSession(live_axes=axes)
    _wait(lambda: session.plane is not None)
    session.click(1, 1).result(timeout=60)
    assert session.design.controls.stiffness == 20.0 and not session.stale.visible
    session.widgets["stiffness"].value = 15.0
    assert session.stale.visible  # marked at once: the new plane and the re-solve take a moment
    _wait(lambda: session.plane.controls.stiffness == 15.0 and session.design.controls.stiffness == 15.0
          and not session.stale.visible)
    gait = segslip.fixed_point(DesignControls(stiffness=15.0).leg(1.25, 130.0), speed=1.6, height=1.05)
    assert session.design.numbers["touchdown_angle_deg"] == gait.touchdown_angle_deg
    assert session.design.numbers["eigenvalue"] == gait.eigenvalue
    reference = session.plane.pi_reference
    expected_pi = (reference["w_omega"] * session.design.numbers["mobility"] / reference["max_omega"]
                   + reference["w_e"] * session.design.numbers["cost_of_locomotion"] / reference["min_cost"])
    assert session.design.numbers["performance_index"] == expected_pi  # eq. 19, the same operations


def test_the_map_reads_without_help():
    """The colour bar names the quantity and its unit; each legend icon has a point to draw;
    the yes/no map has two colours with named ticks; a grey cell's hover gives the reason,
    not NaN; p1/p2 are disabled for the rotational knee, which has no attachment (route:
    leg_class(kind).settings)."""
    from bokeh.models import HoverTool

    from segslip.explore import ExploreSession, compute_plane
    from segslip.model import leg_class

    axes = {"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 130.0]}
    session = ExploreSession(compute_plane(NO_GAIT.replace(stiffness=20.0), axes=axes))
    assert session.color_bar.title == "e* (no unit)"
    hover = session.figure.select_one({"type": HoverTool})
    assert dict(hover.tooltips)["shown"] == "@shown"
    # Bokeh draws a legend icon from its renderer's first point: none, no icon
    legend = session.figure.below[-1]
    assert [item.label.value for item in legend.items] == ["pinned", "optimum"]
    assert all(len(item.renderers[0].data_source.data["x"]) >= 1 for item in legend.items)
    session.quantity.value = "stable"
    assert session.color_bar.title == "self-stable" and len(session.mapper.palette) == 2
    assert session.color_bar.major_label_overrides == {0: "no", 1: "yes"}
    session.quantity.value = "peak knee torque"
    assert session.color_bar.title == "peak knee torque [m g l0]"

    grey = ExploreSession(compute_plane(NO_GAIT, axes=axes))
    assert all(math.isnan(v) for v in grey.source.data["value"])
    assert set(grey.source.data["shown"]) == {"no gait (see status)"}
    assert all(reason != "gait found" for reason in grey.source.data["reason"])

    live = ExploreSession(live=False)
    live.widgets["kind"].value = "rotational-knee"
    assert "p1" not in leg_class("rotational-knee").settings
    assert live.widgets["p1"].disabled and live.widgets["p2"].disabled
    live.widgets["kind"].value = "linear-knee"
    assert not live.widgets["p1"].disabled


def test_the_design_is_named_and_its_numbers_hovered_at_full_precision():
    """A log-spaced cell's name gives its lambda and phi0 to 1e-6 (3 figures were 6e-4
    off), and each number's hover text is the full double (route: the name parsed back
    here, the numbers' repr)."""
    from segslip.explore._app import numbers_html

    ratio, angle = float(np.geomspace(0.5, 2.0, 12)[2]), float(np.linspace(60.0, 170.0, 45)[20])
    result = solve_design(DesignControls(), ratio, angle)
    words = result.label.split()
    assert float(words[1].rstrip(",")) == pytest.approx(ratio, rel=1e-6)
    assert float(words[3]) == pytest.approx(angle, rel=1e-6)
    table = numbers_html(result, 1)
    assert f"title='{result.numbers['touchdown_angle_deg']!r}'" in table


def test_arrow_keys_move_over_the_map_and_enter_solves():
    """Keyboard: from the shown design, Up and Right move the cursor one cell each, Enter
    solves that cell (route: the plane's own axes; its gait from segslip.fixed_point)."""
    from segslip.explore import ExploreSession, compute_plane

    axes = {"segment_ratio": [0.8, 1.0, 1.25], "knee_angle": [100.0, 115.0, 130.0]}
    session = ExploreSession(compute_plane(DesignControls(), axes=axes))
    session.click(0, 0).result(timeout=60)
    for name in ("ArrowUp", "ArrowUp", "ArrowRight", "ArrowUp"):  # the third Up stays on the top row
        assert session.key(name) is None
    assert session.cursor == (2, 1)
    result = session.key("Enter").result(timeout=60)
    assert (result.segment_ratio, result.knee_angle) == (1.0, 130.0)
    gait = segslip.fixed_point(DesignControls().leg(1.0, 130.0), speed=1.6, height=1.05)
    assert result.numbers["touchdown_angle_deg"] == gait.touchdown_angle_deg


def test_a_cold_numba_cache_is_said_while_the_first_plane_waits():
    """On an empty numba cache (SharedPlanes.cold, looked up before the worker starts),
    a plane that has no cell done yet is shown as the one-time compile, with the seconds
    it has run; on a warm cache as the plane's progress. Route: the status line's text."""
    from concurrent.futures import Future

    from segslip.explore import ExploreSession
    from segslip.explore._plane import SharedPlanes, _Job

    for cold, words in ((True, "One-time compile"), (False, "computing the plane: 0 of 1800 cells")):
        session = ExploreSession(live=False, planes=SharedPlanes(cold=cold))
        job = _Job(1800)
        job.future = Future()  # still running
        generation = session._next("plane")
        session._plane_progress(job, generation)
        assert words in session.status.object
        job.done = 600
        session._plane_progress(job, generation)
        assert "600 of 1800" in session.status.object and session.progress.value == 33
