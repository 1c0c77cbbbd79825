"""``segslip export`` and ``segslip mujoco``: the CLI writes and runs what the library
does, and bad input is one line.

Independent route: the library called directly (``to_mjcf``, ``simulate_mujoco``) on the
same design, as docs/extending-cli.md asks of a command's test; MuJoCo is deterministic,
so the numbers are equal, not close.
"""

from __future__ import annotations

import json
import sys

import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.export import require_mujoco, simulate_mujoco, to_mjcf
from segslip.model import Ground, build_leg

runner = CliRunner()
ROBOT_FLAGS = ["--mass", "20", "--leg-length", "0.5", "--leg-stiffness", "7848"]
ROBOT = segslip.Robot(20.0, 0.5, 7848.0)


def test_export_writes_the_model_of_the_library(tmp_path):
    out = tmp_path / "robot.xml"
    result = runner.invoke(app, ["export", *ROBOT_FLAGS, "--speed-mps", "3.5", "--height-m", "0.525",
                                 "--out", str(out)])
    assert result.exit_code == 0, result.output
    leg = build_leg({"leg": "linear-knee", "stiffness": ROBOT.relative_stiffness})
    gait = segslip.fixed_point(leg, speed=ROBOT.from_si(3.5, "speed"), height=0.525 / 0.5)
    assert out.read_text() == to_mjcf(leg, ROBOT, gait)
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_string(out.read_text())
    assert model.key("apex").qpos[1] == pytest.approx(0.525, rel=1e-12)


def test_mujoco_json_is_the_librarys_run():
    pytest.importorskip("mujoco")
    flags = ["--leg", "straight", "--damping-ratio", "0", "--speed", "2.4", "--height", "1.05",
             "--ground-stiffness-ratio", "1e4", "--segment-mass-ratio", "1e-3", "--strides", "2"]
    result = runner.invoke(app, ["mujoco", *ROBOT_FLAGS, *flags, "--json"])
    assert result.exit_code == 0, result.output
    cli = json.loads(result.output)
    leg = build_leg({"leg": "straight", "stiffness": ROBOT.relative_stiffness, "damping_ratio": 0.0})
    ground = Ground(stiffness_ratio=1e4)
    gait = segslip.fixed_point(leg, speed=2.4, height=1.05, ground=ground)
    api = simulate_mujoco(leg, ROBOT, gait, ground, segment_mass_ratio=1e-3, strides=2).to_dict()
    assert cli["mujoco_strides"] == api["mujoco_strides"] and len(api["mujoco_strides"]) == 2
    assert cli["segslip_fixed_point"] == api["segslip_fixed_point"]
    assert cli["options"]["segment_mass_ratio"] == 1e-3


def test_a_design_without_a_gait_names_its_reason():
    """No fixed point: exit 3 (the CLI's code for no gait, as fixedpoint), with the status
    and the solver's reason, and no file written."""
    result = runner.invoke(app, ["export", *ROBOT_FLAGS, "--height", "0.5", "--out", "never.xml"])
    assert result.exit_code == 3, result.output
    assert "no_fixed_point" in result.output and "the design has no gait to export" in result.output


def test_an_output_in_a_missing_folder_is_one_line():
    result = runner.invoke(app, ["export", *ROBOT_FLAGS, "--out", "/nonexistent-segslip-folder/robot.xml"])
    assert result.exit_code == 2
    assert result.output.strip() == ("segslip: error: --out '/nonexistent-segslip-folder/robot.xml': folder "
                                     "'/nonexistent-segslip-folder' does not exist")


def test_no_robot_is_one_line():
    result = runner.invoke(app, ["export", "--out", "robot.xml"])
    assert result.exit_code == 2
    assert "--mass, --leg-length and --leg-stiffness are needed" in result.output.strip()
    assert "\n" not in result.output.strip()


def test_mujoco_not_installed_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now raises ImportError
    with pytest.raises(ModuleNotFoundError, match=r"pip install 'segslip\[mujoco\]'"):
        require_mujoco()
    result = runner.invoke(app, ["mujoco", *ROBOT_FLAGS])
    assert result.exit_code == 2
    message = result.output.strip()
    assert "segslip[mujoco]" in message and "\n" not in message and "Traceback" not in message
    # exporting needs no MuJoCo
    assert runner.invoke(app, ["export", "--help"]).exit_code == 0


def test_from_optimize_to_mujoco_in_two_commands(tmp_path):
    """`segslip optimize SPEC --json` then `segslip export --spec SPEC --optimum OPT`: the
    model of the optimum's design (the spec's leg with the optimum's axis values), at the
    spec's gait, written as the library writes it."""
    spec = tmp_path / "spec.toml"
    spec.write_text('[leg]\nkind = "linear-knee"\n[robot]\nmass = 20.0\nleg_length = 0.5\nleg_stiffness = 7848.0\n'
                    '[gait]\nspeed_mps = 3.5\nheight_m = 0.525\n[axes]\nknee_angle = [100.0, 110.0, 120.0]\n')
    optimized = runner.invoke(app, ["optimize", str(spec), "--json"])
    assert optimized.exit_code == 0, optimized.output
    optimum = json.loads(optimized.output)
    (tmp_path / "opt.json").write_text(optimized.output)
    out = tmp_path / "robot.xml"
    result = runner.invoke(app, ["export", "--spec", str(spec), "--optimum", str(tmp_path / "opt.json"),
                                 "--out", str(out)])
    assert result.exit_code == 0, result.output
    leg = build_leg({"leg": "linear-knee", "stiffness": ROBOT.relative_stiffness,
                     "knee_angle": optimum["parameters"]["knee_angle"]})
    gait = segslip.fixed_point(leg, speed=ROBOT.from_si(3.5, "speed"), height=0.525 / 0.5)
    assert out.read_text() == to_mjcf(leg, ROBOT, gait)
    # the optimum's gait, as optimize reported it in SI
    assert gait.touchdown_angle_deg == pytest.approx(optimum["si"]["touchdown_angle_deg"], rel=1e-12)


def test_spec_without_optimum_is_one_line():
    result = runner.invoke(app, ["export", "--spec", "spec.toml", "--out", "robot.xml"])
    assert result.exit_code == 2
    assert result.output.strip() == ("segslip: error: --spec and --optimum go together: the optimised spec and its "
                                     "`segslip optimize --json`")


def test_export_takes_a_design_pinned_in_explore(tmp_path):
    """Independent route: the explorer's design download (``design_toml`` of a solved
    design) exported with the robot flags is the model the library writes for that leg
    and gait; a robot of another r, or none, is one line naming --design."""
    from segslip.explore._design import DesignControls, design_toml, solve_design

    design = tmp_path / "design.toml"
    design.write_text(design_toml(solve_design(DesignControls(), 0.956, 105.9)))
    out = tmp_path / "pinned.xml"
    result = runner.invoke(app, ["export", "--design", str(design), *ROBOT_FLAGS, "--out", str(out)])
    assert result.exit_code == 0, result.output
    leg = segslip.LinearKneeLeg(20.0, 0.956, 105.9, attachment=(0.3, 0.6), damping_ratio=0.1)
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
    assert out.read_text() == to_mjcf(leg, ROBOT, gait, Ground())
    for flags, message in ((["--mass", "20", "--leg-length", "0.5", "--leg-stiffness", "5000"], "give a robot of"),
                           ([], "has no [robot]"), ([*ROBOT_FLAGS, "--knee-angle", "100"], "--design gives the design")):
        bad = runner.invoke(app, ["export", "--design", str(design), *flags, "--out", str(tmp_path / "x.xml")])
        assert bad.exit_code == 2 and message in bad.stderr and "Traceback" not in bad.output
