"""Every flag of every segslip command, given a bad value, exits 2 with one line that
names the flag as typed.

Independent route: the flags come from the click command tree itself
(``typer.main.get_command``), not from segslip's declarations, so a flag added without
validation shows up here as a failing case; the bad value of each comes from the flag's
kind as shown in ``--help`` (its metavar), chosen by this file.
"""

from __future__ import annotations

import typer
import pytest
from typer.testing import CliRunner

from segslip.cli import app

runner = CliRunner()
#: commands registered by other layers through the "segslip.commands" entry points are
#: tested with their own package (segslip explore starts a server once its options pass)
PLUGINS = {("explore",)}
MISSING_FOLDER = "/nonexistent-segslip-folder"


def _walk(command, path=()):
    subcommands = getattr(command, "commands", None)
    if subcommands:
        yield path, command
        for name, sub in sorted(subcommands.items()):
            yield from _walk(sub, path + (name,))
    else:
        yield path, command


def _options():
    root = typer.main.get_command(app)
    cases = []
    for path, command in _walk(root):
        if path in PLUGINS:
            continue
        for param in command.params:
            if param.param_type_name != "option":
                continue
            for spelling in (*param.opts, *param.secondary_opts):
                if spelling != "--help":
                    cases.append((path, param, spelling))
    return cases


CASES = _options()


def _bad_value(param, spelling: str) -> list[str]:
    """A value each kind of flag must refuse."""
    if param.is_flag:
        return [f"{spelling}=yes"]  # a switch takes no value
    metavar = param.metavar or ""
    if metavar == "FLOAT":
        return [spelling, "nan"]
    if metavar == "INTEGER":
        return [spelling, "2.5"]
    if metavar.startswith("["):
        return [spelling, "no-such-choice"]
    if metavar == "PATH":
        return [spelling, f"{MISSING_FOLDER}/file.png"]
    if metavar == "LIST":
        return [spelling, "0.1,,0.2"]
    if metavar == "NAME=VALUE":
        return [spelling, "knee_angle=nan"]
    if metavar.startswith("KIND"):
        return [spelling, "pogo"]
    if metavar == "ADDRESS":
        return [spelling, "nowhere"]
    return [spelling, "no-such-name"]  # a column or axis name (--x, --y, --parameter)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """What commands with required arguments need: a spec, a family table, a store."""
    import segslip
    from segslip.gaits import family
    from segslip.sweep import load_spec, run_sweep

    folder = tmp_path_factory.mktemp("inputs")
    spec = folder / "spec.toml"
    spec.write_text('[leg]\nkind = "straight"\n[axes]\nstiffness = [18.0, 20.0]\n')
    table = family(segslip.StraightLeg(20.0), "touchdown_angle", 26.0, 26.4, energy=2.33, max_points=20)
    table.to_csv(folder / "family.csv")
    # a real sweep store: every reader verifies a store before its flags are read
    plane = folder / "plane.toml"
    plane.write_text('[leg]\nkind = "linear-knee"\n[axes]\nsegment_ratio = [0.5, 1.0]\nknee_angle = [100.0, 120.0]\n')
    run_sweep(load_spec(plane), folder / "store.zarr", workers=1, progress=False)
    return folder


def _base(path: tuple, folder) -> list[str]:
    """The arguments that make a call of ``path`` otherwise valid."""
    bases = {
        ("family",): ["--vary", "touchdown_angle", "--from", "24", "--to", "30", "--out", str(folder / "f.csv")],
        ("sweep",): [str(folder / "spec.toml"), "--out", str(folder / "new.zarr")],
        ("optimize",): [str(folder / "spec.toml")],
        ("front",): [str(folder / "spec.toml"), "--out", str(folder / "front-out")],
        ("plot", "family"): [str(folder / "family.csv")],
        ("plot", "sweep"): [str(folder / "store.zarr"), "cost_of_locomotion"],
    }
    return bases.get(path, [])


@pytest.mark.parametrize("path, param, spelling", CASES,
                         ids=[" ".join(path) + " " + spelling for path, _, spelling in CASES])
def test_a_bad_value_exits_2_naming_the_flag(path, param, spelling, inputs):
    """Each flag's bad value: exit 2, one line, the flag as typed in it, no traceback."""
    arguments = [*path, *_base(path, inputs), *_bad_value(param, spelling)]
    result = runner.invoke(app, arguments)
    assert result.exit_code == 2, (arguments, result.output)
    message = result.output.strip()
    assert spelling in message, (arguments, message)
    assert "\n" not in message and "Traceback" not in message, (arguments, message)


def test_the_tree_has_the_flags_of_issue_9():
    """The renamed flags and their old spellings are all there (the walk sees them)."""
    spellings = {(path, spelling) for path, _, spelling in CASES}
    for new, old in (("--segment-ratio", "--ratio"), ("--damping-ratio", "--zeta"),
                     ("--touchdown-angle", "--angle"), ("--ground-damping-ratio", "--ground-zeta")):
        assert (("fixedpoint",), new) in spellings and (("fixedpoint",), old) in spellings
    for path in (("family",), ("sweep",), ("paper",), ("plot", "gait"), ("animate",)):
        assert (path, "--out") in spellings and (path, "--output") in spellings


def test_every_setting_flag_shows_the_declared_range_and_default():
    """Each option of a model setting (matched by its flag in the click tree) shows the
    range and the default declared in segslip.model.options, read here directly; only
    `stride`'s touchdown angle has its own documented default (25 deg) and range
    (segslip.stride's, which takes negative angles)."""
    from segslip.model import options

    by_flag = {setting.flag: setting for setting in options.SETTINGS.values()}
    seen = set()
    for path, param, spelling in CASES:
        setting = by_flag.get(spelling)
        if setting is None:
            continue
        seen.add(setting.name)
        assert set(param.opts) | set(param.secondary_opts) >= {setting.flag, *setting.aliases}
        if path == ("stride",) and setting.name == "touchdown_angle":
            # segslip.stride's own range: the foot may be behind the hip (issue 24)
            from segslip.stride_map import TOUCHDOWN_ANGLE_RANGE

            assert f"Valid: ({TOUCHDOWN_ANGLE_RANGE[0]:g}, {TOUCHDOWN_ANGLE_RANGE[1]:g})." in param.help
            assert "Default: 25." in param.help
            continue
        assert f"Valid: {setting.range_text}." in param.help, (path, spelling, param.help)
        if setting.default is not None:
            default = f"{setting.default:g}" if isinstance(setting.default, float) else str(setting.default)
            assert f"Default: {default}." in param.help, (path, spelling, param.help)
    leg_gait_ground = {s.name for s in options.SETTINGS.values()
                       if s.group in ("leg", "gait", "ground", "robot", "simulator")}
    # every leg, gait, ground, robot and simulator setting is on the command line, and the spec
    # options that segslip sweep/optimize take over a spec's [options]
    stability = {"require_stable", "stability_margin", "stable_window", "internal_loads", "robustness",
                 "robustness_heights", "robustness_angles"}
    # every constraint (segslip sweep, optimize, front)
    stability |= {s.name for s in options.SETTINGS.values() if s.group == "constraints"}
    # and the actuated gait's settings (segslip actuated, check-passive, sweep, optimize)
    actuated = {s.name for s in options.SETTINGS.values() if s.group == "actuator"} | {"actuated", "cost"}
    # and the count of every gait (segslip fixedpoint --all, segslip sweep --count-solutions)
    assert seen == leg_gait_ground | stability | actuated | {"count_solutions"}
