"""The cost tables' defaults are the project's one default of each setting (docs/model.md
settings table; the command line's own lists for the table grids).

Independent route: the other surfaces' declarations, read at run time: the settings
declared once in ``segslip.model.options`` and the ``check-passive`` command's option
defaults from the click tree of the ``segslip`` app (what a user gets typing nothing).
"""

from __future__ import annotations

import inspect

import pytest
import typer

from segslip import cost
from segslip.cli import app
from segslip.model import options


def _defaults(function) -> dict:
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def _check_passive_option_defaults() -> dict:
    command = typer.main.get_command(app).commands["check-passive"]
    return {param.name: param.default for param in command.params}


def _numbers(text: str) -> tuple[float, ...]:
    return tuple(float(item) for item in text.split(","))


def test_passive_check_table_grid_is_the_command_lines_default_grid():
    """The damping ratios and ground stiffness ratios of ``passive_check_table()`` are
    those of ``segslip check-passive`` typed without ``--zetas`` and
    ``--ground-stiffness-ratios``; each is a valid setting value (a negative damping
    ratio would not be)."""
    table = _defaults(cost.passive_check_table)
    cli = _check_passive_option_defaults()
    assert tuple(table["damping_ratios"]) == _numbers(cli["zetas"])
    assert tuple(table["ground_stiffness_ratios"]) == _numbers(cli["ground_ratios"])
    for zeta in table["damping_ratios"]:
        options.check("damping_ratio", zeta)  # raises ValueError outside the setting's range
    for ratio in table["ground_stiffness_ratios"]:
        options.check("ground_stiffness_ratio", ratio)


def test_passive_check_table_apex_and_leg_defaults_are_the_settings():
    """Stiffness, apex and ground damping defaults equal ``model.options``'s."""
    table = _defaults(cost.passive_check_table)
    for name in ("stiffness", "speed", "height", "ground_damping_ratio"):
        assert table[name] == options.SETTINGS[name].default, name


def test_knee_angle_load_table_defaults():
    """Leg kind, stiffness, segment ratio and apex equal ``model.options``'s; the default
    rest knee angles rise strictly inside (0, 180) deg and reach within 10 deg of both
    ends, as the docstring promises ("phi0 approaching 0 and 180 deg"), each a valid
    knee_angle setting."""
    table = _defaults(cost.knee_angle_load_table)
    assert table["kind"] == options.SETTINGS["leg"].default
    for name in ("stiffness", "segment_ratio", "speed", "height"):
        assert table[name] == options.SETTINGS[name].default, name
    angles = list(table["knee_angles"])
    assert all(a < b for a, b in zip(angles, angles[1:]))
    assert 0.0 < angles[0] <= 10.0 and 170.0 <= angles[-1] < 180.0
    for angle in angles:
        options.check("knee_angle", float(angle))


def test_a_passive_check_table_row_is_its_own_case():
    """One row of the table (a knee leg with non-default options, zeta 0.1, rg/r 100):
    its passive e* is that of the passive fixed point of the same leg and ground
    (``cost_of``), its relative error and touchdown-angle shift follow from its own
    costs and from ``passive_check``'s two angles by their definitions (written here),
    so the leg options, the damping ratio and the ground reach each case."""
    import segslip

    knee = {"segment_ratio": 1.2, "knee_angle": 100.0, "attachment": (0.3, 0.6)}
    (row,) = cost.passive_check_table("linear-knee", 20.0, (0.1,), (100.0,), 0.5, 1.6, 1.05, actuators=("hip_torque",),
                                      **knee)
    leg = segslip.LinearKneeLeg(20.0, damping_ratio=0.1, **knee)
    ground = segslip.Ground(stiffness_ratio=100.0, damping_ratio=0.5)
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05, ground=ground)
    assert row["status"] == "ok" and row["zeta"] == 0.1 and row["ground_stiffness_ratio"] == 100.0
    # the same deterministic fixed point and quadratures: equal to rounding
    assert row["passive_cost"] == pytest.approx(cost.cost_of(gait).cost_of_locomotion, rel=1e-12)
    expected_error = (row["passive_cost"] - row["actuated_cost"]) / row["actuated_cost"]
    assert row["relative_error"] == pytest.approx(expected_error, rel=1e-12)  # its definition, rounding
    check = cost.passive_check(leg, 1.6, 1.05, ground)
    shift = check.actuated_touchdown_angle_deg - check.passive_touchdown_angle_deg
    assert row["touchdown_angle_shift_deg"] == pytest.approx(shift, rel=1e-9, abs=1e-12)  # same solve, rounding
    assert check.passive_touchdown_angle_deg == pytest.approx(gait.touchdown_angle_deg, abs=1e-12)
