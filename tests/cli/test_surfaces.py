"""One leg and one gait on every surface, and the gait options' fill-in of defaults.

Independent routes: the API, the CLI and a TOML spec are three separate ways in, each
given no options; besides agreeing with each other, the gait they find is checked
against the definition of a fixed point (one stride maps the apex to itself, docs/model.md
"Return map and fixed points") and the leg against the declared defaults read directly
from ``segslip.model.options``.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.model import build_leg, options
from segslip.model.options import DEFAULT_GAIT

runner = CliRunner()


def _cli_json(*args):
    result = runner.invoke(app, list(args))
    return result, json.loads(result.output)


def test_api_cli_and_spec_build_the_same_leg_and_find_the_same_gait():
    """No options anywhere: the same leg (equal to_dict) and the same fixed point
    (bit-equal touchdown angle), which one stride maps to itself."""
    from segslip.sweep import SweepSpec

    api_leg = build_leg()
    api_point = segslip.fixed_point(api_leg, **DEFAULT_GAIT)
    assert api_point.status == "ok", api_point.reason
    # the declared defaults, read directly: the knee leg with p1 = 0.3, p2 = 0.6, zeta = 0.1
    assert api_leg.to_dict()["kind"] == options.SETTINGS["leg"].default == "linear-knee"
    assert tuple(api_leg.to_dict()["attachment"]) == (options.SETTINGS["p1"].default,
                                                       options.SETTINGS["p2"].default) == (0.3, 0.6)
    assert api_leg.to_dict()["damping_ratio"] == options.SETTINGS["damping_ratio"].default == 0.1

    spec = SweepSpec.from_dict({})
    values = {"leg": spec.kind, **spec.point(())}
    spec_leg = build_leg(values)
    assert spec_leg.to_dict() == api_leg.to_dict()
    assert {name: values[name] for name in DEFAULT_GAIT} == DEFAULT_GAIT
    spec_point = segslip.fixed_point(spec_leg, speed=values["speed"], height=values["height"],
                                     ground=segslip.model.build_ground(values))

    result, cli = _cli_json("fixedpoint", "--json")
    assert result.exit_code == 0, result.output
    # the same computation on the same inputs: equal to the last bit (JSON round-trips floats)
    assert cli["touchdown_angle_deg"] == api_point.touchdown_angle_deg == spec_point.touchdown_angle_deg
    assert cli["apex_height"] == DEFAULT_GAIT["height"] and cli["apex_speed"] == DEFAULT_GAIT["speed"]
    # a fixed point: one stride from its apex returns to it (the solver's residual, <= 1e-10)
    check = segslip.stride(api_leg, DEFAULT_GAIT["height"], DEFAULT_GAIT["speed"], cli["touchdown_angle_deg"])
    assert check.apex_height == pytest.approx(DEFAULT_GAIT["height"], abs=1e-10)
    assert check.apex_speed == pytest.approx(DEFAULT_GAIT["speed"], abs=1e-10)


def test_stride_with_no_options_uses_the_declared_leg():
    """`segslip stride` with no options is the API's stride of build_leg() at the default
    apex and 25 deg (the CLI's documented stride angle)."""
    result, cli = _cli_json("stride", "--json")
    assert result.exit_code == 0, result.output
    api = segslip.stride(build_leg(), DEFAULT_GAIT["height"], DEFAULT_GAIT["speed"], 25.0)
    assert cli["apex_height"] == api.apex_height and cli["cost_of_locomotion"] == api.cost_of_locomotion


def test_height_alone_keeps_the_default_speed_and_says_why_there_is_no_gait():
    """`fixedpoint --height 50`: speed 1.6 and height 50, no fixed point (exit 3) with the
    same reason as the API's request at (1.6, 50); not 'give exactly two of ...'."""
    from segslip.gaits import search_fixed_points

    result, cli = _cli_json("fixedpoint", "--height", "50", "--json")
    assert result.exit_code == 3, result.output
    api = search_fixed_points(build_leg(), speed=DEFAULT_GAIT["speed"], height=50.0).best
    assert cli["status"] == api.status == "no_fixed_point"
    assert cli["reason"] == api.reason and cli["reason"]


def test_speed_alone_keeps_the_default_height():
    """`fixedpoint --speed 1.7`: a gait whose apex is (1.7, 1.05) by definition of the
    request, mapped to itself by one stride."""
    result, cli = _cli_json("fixedpoint", "--speed", "1.7", "--json")
    assert result.exit_code == 0, result.output
    assert cli["apex_speed"] == 1.7 and cli["apex_height"] == DEFAULT_GAIT["height"]
    check = segslip.stride(build_leg(), 1.05, 1.7, cli["touchdown_angle_deg"])
    assert check.apex_height == pytest.approx(1.05, abs=1e-10)  # the solver's residual scale


def test_touchdown_angle_alone_keeps_the_default_apex_energy():
    """`fixedpoint --touchdown-angle 26`: the gait at 26 deg at the energy of the default
    apex, E = 1.6^2/2 + 1.05 = 2.33 (energy is conserved by the passive map)."""
    result, cli = _cli_json("fixedpoint", "--leg", "straight", "--touchdown-angle", "26", "--json")
    assert result.exit_code == 0, result.output
    energy = 0.5 * cli["apex_speed"] ** 2 + cli["apex_height"]
    assert energy == pytest.approx(2.33, abs=1e-12)  # E rebuilt from the printed apex: rounding only
    assert cli["touchdown_angle_deg"] == 26.0


def test_an_overdetermined_request_is_still_refused():
    """Fill-in never overrides what was typed: three apex values are one too many."""
    result = runner.invoke(app, ["fixedpoint", "--speed", "1.6", "--height", "1.05", "--energy", "3"])
    assert result.exit_code == 2 and "exactly two of speed, height, energy" in result.output


def test_old_and_new_flags_are_one_option():
    """`--zeta` and `--damping-ratio` (and the other renamed pairs) give the same result."""
    new = runner.invoke(app, ["stride", "--json", "--damping-ratio", "0.2", "--segment-ratio", "1.2",
                              "--touchdown-angle", "24", "--ground-damping-ratio", "0.3"])
    old = runner.invoke(app, ["stride", "--json", "--zeta", "0.2", "--ratio", "1.2", "--angle", "24",
                              "--ground-zeta", "0.3"])
    assert new.exit_code == old.exit_code == 0, (new.output, old.output)
    assert json.loads(new.output) == json.loads(old.output)
