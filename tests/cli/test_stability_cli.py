"""``segslip optimize`` and ``segslip sweep`` with ``--require-stable``,
``--stability-margin`` and ``--stable-window`` (docs/cli.md, docs/model.md "Stability in
design").

Independent routes: the optimum's gait solved again by ``segslip.fixed_point`` on a leg
built in the test; the p1 = p2 identity of the linear knee leg (one straight spring on
the whole diagonal); the declared ranges of ``segslip.model.options``.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.sweep import open_store, verify_store

runner = CliRunner()

# a 3 x 3 piece of the tutorial's 20 kg robot plane (docs/tutorial.md) around its
# unconstrained optimum, whose best cell here is not self-stable
ROBOT_SPEC = """
[leg]
kind = "linear-knee"
stiffness = 20.0
attachment = [0.3, 0.6]
damping_ratio = 0.1
[gait]
speed = 1.5803
height = 1.05
[axes]
segment_ratio = [1.0, 1.077, 1.15]
knee_angle = [100.0, 105.6, 111.0]
"""

PLACEMENT_SPEC = """
[leg]
kind = "linear-knee"
knee_angle = 110.0
[axes]
p1 = [0.3, 0.6, 0.9]
p2 = [0.3, 0.6, 0.9]
"""


def _spec(tmp_path, text, name="spec.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _eigenvalue(parameters):
    leg = segslip.LinearKneeLeg(stiffness=20.0, segment_ratio=parameters["segment_ratio"],
                                knee_angle=parameters["knee_angle"], attachment=(0.3, 0.6), damping_ratio=0.1)
    return segslip.fixed_point(leg, speed=1.5803, height=1.05).eigenvalue


def test_optimize_json_reports_eigenvalue_stability_options_and_ties(tmp_path):
    """Route: ``segslip.fixed_point`` at the reported optimum: without the requirement
    the optimum is unstable and says so; with ``--require-stable`` its |eig| < 1, the
    unstable best cell is not the best cell, and the options used are in the JSON."""
    spec = _spec(tmp_path, ROBOT_SPEC)
    free = runner.invoke(app, ["optimize", spec, "--json", "--processes", "1"])
    assert free.exit_code == 0, free.output
    free = json.loads(free.output)
    assert free["stable"] is False and abs(_eigenvalue(free["parameters"])) > 1.0
    assert free["options"]["require_stable"] is False and free["ties"]["count"] == 1
    stable = runner.invoke(app, ["optimize", spec, "--json", "--processes", "1", "--require-stable"])
    assert stable.exit_code == 0, stable.output
    stable = json.loads(stable.output)
    assert stable["stable"] is True and abs(_eigenvalue(stable["parameters"])) < 1.0
    # the same solver at the same design: the reported eigenvalue is the gait's to round-off
    assert stable["eigenvalue"] == pytest.approx(_eigenvalue(stable["parameters"]), abs=1e-9)
    assert stable["grid_parameters"] != free["grid_parameters"] and stable["excluded_cells"] > 0
    # fixedpoint at the optimiser's design, given to full precision, is the optimiser's gait
    # (both solve the smallest root by default): the same eigenvalue to the solve's round-off
    given = stable["parameters"]
    point = runner.invoke(app, ["fixedpoint", "--leg", "linear-knee", "--stiffness", "20", "--p1", "0.3", "--p2", "0.6",
                                "--damping-ratio", "0.1", "--segment-ratio", repr(given["segment_ratio"]),
                                "--knee-angle", repr(given["knee_angle"]), "--speed", "1.5803", "--height", "1.05",
                                "--json"])
    assert point.exit_code == 0, point.output
    assert json.loads(point.stdout)["eigenvalue"] == pytest.approx(stable["eigenvalue"], abs=1e-9)
    assert stable["options"]["require_stable"] is True and stable["options"]["stability_margin"] == 0.0


def test_optimize_text_names_the_ties_of_the_placement_plane(tmp_path):
    """Route: p1 = p2 is one straight spring whatever p, so on a p1 x p2 plane the whole
    diagonal is one design: the text says so and does not claim convergence."""
    result = runner.invoke(app, ["optimize", _spec(tmp_path, PLACEMENT_SPEC), "--objective", "cost_of_locomotion",
                                 "--processes", "1"])
    assert result.exit_code == 0, result.output
    lines = {line.split("  ")[0]: line for line in result.output.splitlines()}
    assert "the whole p1 = p2 diagonal ties (3 cells" in lines["ties"]
    assert lines["converged"].split()[-1] == "False"
    assert lines["stable"].split()[-1] in ("True", "False") and "eigenvalue" in lines


@pytest.mark.parametrize("args, toml, named", [
    (["--stability-margin", "1.5"], "", "--stability-margin"),
    (["--stability-margin", "-0.1", "--require-stable"], "", "--stability-margin"),
    ([], "[options]\nrequire_stable = true\nstability_margin = -1\n", "[options] stability_margin"),
    ([], "[options]\nrequire_stable = 1\n", "[options] require_stable"),
    (["--stability-margin", "0.1"], "", "stability_margin 0.1 applies only with --require-stable"),
])
def test_bad_stability_values_are_one_line_errors(tmp_path, args, toml, named):
    """Route: the declared ranges (margin in [0, 1); require_stable true or false; a
    margin only with the requirement): exit 2, one line naming what was typed."""
    spec = _spec(tmp_path, PLACEMENT_SPEC + toml if toml else ROBOT_SPEC)
    for command in (["optimize", spec, "--processes", "1"],
                    ["sweep", spec, "--out", str(tmp_path / "s.zarr"), "--processes", "1"]):
        result = runner.invoke(app, [*command, *args])
        assert result.exit_code == 2, (command, args, result.output)
        message = result.output.strip()
        assert named in message and "\n" not in message and "Traceback" not in message
    assert not (tmp_path / "s.zarr").exists()


def test_sweep_with_stable_window_and_require_stable_resumes_and_refuses_other_outputs(tmp_path):
    """Route: the store's bookkeeping read back: the flags reach the store (its
    attributes and the optional array), the store verifies, the same command resumes,
    and the command without --stable-window is refused (other outputs, another spec)."""
    spec = _spec(tmp_path, """
[leg]
kind = "straight"
[axes]
stiffness = [18.0, 22.0]
""")
    out = str(tmp_path / "w.zarr")
    command = ["sweep", spec, "--out", out, "--processes", "1", "--chunk-size", "1", "--stable-window",
               "--require-stable", "--stability-margin", "0.01"]
    assert runner.invoke(app, command).exit_code == 0
    assert verify_store(out).ok
    data = open_store(out)
    assert "stable_window_deg" in data.data_vars and (data.stable_window_deg.values > 0).all()
    options = json.loads(data.attrs["options"])
    assert options["stable_window"] is True and options["require_stable"] is True
    assert options["stability_margin"] == 0.01
    again = runner.invoke(app, [*command, "--resume"])
    assert again.exit_code == 0, again.output
    assert "0 chunks computed, 2 already done" in again.output
    other = runner.invoke(app, ["sweep", spec, "--out", out, "--processes", "1", "--resume"])
    assert other.exit_code == 2 and "outputs" in other.output and "refusing to resume" in other.output


# the designer's case of issue 28 on a 2 x 2 piece of the tutorial's plane: a 12 kg robot
# with a 0.45 m, 9,000 N/m leg at 2.5 m/s and a 0.4725 m apex, where no cell is self-stable
NOTHING_SPEC = """
[robot]
mass = 12.0
leg_length = 0.45
leg_stiffness = 9000.0
[leg]
kind = "linear-knee"
attachment = [0.3, 0.6]
damping_ratio = 0.1
[gait]
speed_mps = 2.5
height_m = 0.4725
[axes]
segment_ratio = [0.5, 1.0]
knee_angle = [80.0, 100.0]
"""


def test_nothing_admissible_is_one_line_with_what_to_change_and_exit_3(tmp_path):
    """Route: ``segslip.fixed_point`` on the closest design, built here from the robot's
    r = k l0 / (m g): the |eigenvalue| the line reports is that gait's, and the speed
    and the apex height it names as the edges of self-stability are edges (|eig| < 1
    just inside; > 1, or no gait, just outside)."""
    spec = _spec(tmp_path, NOTHING_SPEC)
    result = runner.invoke(app, ["optimize", spec, "--processes", "1", "--require-stable"])
    assert result.exit_code == 3, result.output
    assert result.stdout == "" and result.stderr.count("\n") == 1, result.output
    line = result.stderr
    assert line.startswith("segslip optimize: nothing admissible: all 4 cells with a gait of 4 are excluded by "
                           "--require-stable (|eigenvalue| < 1)")
    assert "--speed-mps" in line and "--height-m" in line and "drop --require-stable" in line
    data = runner.invoke(app, ["optimize", spec, "--processes", "1", "--require-stable", "--json"])
    assert data.exit_code == 3
    why = json.loads(data.stdout)["nothing_admissible"]
    assert why["cells"] == 4 and why["with_gait"] == 4 and why["excluded"] == 4 and why["failed"] == {}
    robot = segslip.Robot(12.0, 0.45, 9000.0)
    closest = why["closest"]["parameters"]
    leg = segslip.LinearKneeLeg(stiffness=9000.0 * 0.45 / (12.0 * 9.81), attachment=(0.3, 0.6),
                                damping_ratio=0.1, **closest)
    speed, height = 2.5 / (9.81 * 0.45) ** 0.5, 0.4725 / 0.45
    # the closest design is the one of least |eigenvalue| among the four
    sizes = [abs(segslip.fixed_point(segslip.LinearKneeLeg(stiffness=leg.stiffness, attachment=(0.3, 0.6),
                                                           damping_ratio=0.1, segment_ratio=s, knee_angle=a),
                                     speed=speed, height=height).eigenvalue)
             for s in (0.5, 1.0) for a in (80.0, 100.0)]
    # the same solver on the same gait: equal to the solve's round-off
    assert why["closest"]["abs_eigenvalue"] == pytest.approx(min(sizes), rel=1e-9)
    probes = {probe["setting"]: probe for probe in why["advice"]}
    assert set(probes) == {"speed", "height"}
    for name, probe in probes.items():
        assert probe["given"] == pytest.approx(speed if name == "speed" else height, rel=1e-12)
        for edge, inward in (("low", 1.0), ("high", -1.0)):
            if probe[edge] is None:
                continue
            at = {"speed": speed, "height": height}
            # the bisection narrows the edge to ~2e-5 of the value: 1e-3 either side is clearly in and out
            inside = segslip.fixed_point(leg, **{**at, name: probe[edge] * (1 + inward * 1e-3)})
            outside = segslip.fixed_point(leg, **{**at, name: probe[edge] * (1 - inward * 1e-3)})
            # outside the edge the gait is not self-stable, or there is none
            assert abs(inside.eigenvalue) < 1.0, (name, edge, inside)
            assert not outside.ok or abs(outside.eigenvalue) > 1.0, (name, edge, outside)
    # the SI the line quotes is the robot's conversion of the edge
    low = probes["speed"]["low"]
    assert f"{robot.to_si(low, 'speed'):.4g} " in line


def test_an_index_without_mobility_says_why_and_what_to_optimise(tmp_path):
    """Route: docs/model.md's mobility is defined by the knee (eq. 18): a straight leg has
    none, so its index is undefined on every gait; the line says so and names the
    objective that is defined, which then gives an optimum."""
    spec = _spec(tmp_path, '[leg]\nkind = "straight"\n[axes]\ndamping_ratio = [0.1, 0.2]\n')
    result = runner.invoke(app, ["optimize", spec, "--processes", "1"])
    assert result.exit_code == 3 and result.stdout == ""
    assert "2 of 2 cells have a gait but no finite performance_index (mobility undefined on every gait)" in \
        result.stderr and "--objective cost_of_locomotion" in result.stderr
    cost = runner.invoke(app, ["optimize", spec, "--processes", "1", "--objective", "cost_of_locomotion", "--json"])
    assert cost.exit_code == 0 and json.loads(cost.stdout)["value"] is not None
