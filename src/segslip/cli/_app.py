"""The ``segslip`` command line (typer).

Bad input: one line on stderr naming the parameter and the valid range, exit code 2,
no traceback. Numerical failures are results (a status and a reason), not errors.
"""

from __future__ import annotations

import functools
import inspect
import json
import math
import sys
from enum import Enum
from typing import Annotated, Optional

import typer

from .._version import __version__

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="Periodic running gaits of spring-legged robots and their energetic cost.")

EXIT_BAD_INPUT = 2


class LegKind(str, Enum):
    straight = "straight"
    linear_knee = "linear-knee"
    rotational_knee = "rotational-knee"


class Normalization(str, Enum):
    touchdown = "touchdown"
    knee = "knee"


class DampingRule(str, Enum):
    reflected = "reflected"
    knee = "knee"


class Storage(str, Enum):
    lost = "lost"
    returned = "returned"


# ---- options shared by every command that builds a leg and a ground ----
LegOpt = Annotated[LegKind, typer.Option("--leg", help="Leg model.")]
StiffnessOpt = Annotated[float, typer.Option("--stiffness", help="Relative stiffness r = k l0/(m g) (knee spring constant with --normalization knee).")]
RatioOpt = Annotated[float, typer.Option("--ratio", help="Segment ratio lambda = thigh/shank (knee legs).")]
KneeAngleOpt = Annotated[float, typer.Option("--knee-angle", help="Rest internal knee angle phi0 [deg], in (0, 180).")]
P1Opt = Annotated[float, typer.Option("--p1", help="Spring attachment on the thigh, fraction of l1 from the knee, in (0, 1].")]
P2Opt = Annotated[float, typer.Option("--p2", help="Spring attachment on the shank, fraction of l2 from the knee, in (0, 1].")]
NormalizationOpt = Annotated[Normalization, typer.Option("--normalization", help="What is held equal across designs (docs/model.md).")]
DampingOpt = Annotated[DampingRule, typer.Option("--damping", help="How the damper is sized from --zeta (docs/model.md).")]
ZetaOpt = Annotated[float, typer.Option("--zeta", help="Leg damping ratio zeta >= 0.")]
GroundStiffnessOpt = Annotated[float, typer.Option("--ground-stiffness-ratio", help="Ground stiffness rg / r > 0.")]
GroundZetaOpt = Annotated[float, typer.Option("--ground-zeta", help="Ground damping ratio zeta_g >= 0.")]
GroundStorageOpt = Annotated[Storage, typer.Option("--ground-storage", help="Energy left in the ground at liftoff: lost or returned.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]


# (name, option, default) of the leg and ground options every gait command shares
LEG_AND_GROUND_OPTIONS = (
    ("leg", LegOpt, LegKind.straight),
    ("stiffness", StiffnessOpt, 20.0),
    ("ratio", RatioOpt, 1.0),
    ("knee_angle", KneeAngleOpt, 110.0),
    ("p1", P1Opt, 0.5),
    ("p2", P2Opt, 0.5),
    ("normalization", NormalizationOpt, Normalization.touchdown),
    ("damping", DampingOpt, DampingRule.reflected),
    ("zeta", ZetaOpt, 0.1),
    ("ground_stiffness_ratio", GroundStiffnessOpt, 100.0),
    ("ground_zeta", GroundZetaOpt, 0.5),
    ("ground_storage", GroundStorageOpt, Storage.lost),
)


def with_leg_and_ground(command=None, **defaults):
    """Give a command the shared leg and ground options (``--leg --stiffness --ratio
    --knee-angle --p1 --p2 --normalization --damping --zeta --ground-stiffness-ratio
    --ground-zeta --ground-storage``). The command declares ``leg`` and ``ground``
    parameters and receives the built, validated objects; a bad value exits 2.
    ``@with_leg_and_ground(leg=LegKind.linear_knee)`` changes a default."""
    if command is None:
        return functools.partial(with_leg_and_ground, **defaults)
    unknown = set(defaults) - {name for name, _, _ in LEG_AND_GROUND_OPTIONS}
    if unknown:
        raise TypeError(f"unknown shared option(s) {sorted(unknown)}")
    own = inspect.signature(command, eval_str=True)
    kept = [parameter.replace(kind=inspect.Parameter.KEYWORD_ONLY)
            for name, parameter in own.parameters.items() if name not in ("leg", "ground")]
    shared = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=defaults.get(name, default),
                                annotation=option)
              for name, option, default in LEG_AND_GROUND_OPTIONS]

    @functools.wraps(command)
    def wrapper(**values):
        chosen = {name: values.pop(name) for name, _, _ in LEG_AND_GROUND_OPTIONS}
        try:
            leg = build_leg(*(chosen[name] for name in ("leg", "stiffness", "ratio", "knee_angle", "p1", "p2",
                                                         "normalization", "damping", "zeta")))
            ground = build_ground(chosen["ground_stiffness_ratio"], chosen["ground_zeta"], chosen["ground_storage"])
        except ValueError as error:
            fail(str(error))
        return command(leg=leg, ground=ground, **values)

    parameters = [*shared, *kept]
    wrapper.__signature__ = own.replace(parameters=parameters)
    wrapper.__annotations__ = {parameter.name: parameter.annotation for parameter in parameters}
    del wrapper.__wrapped__  # typer must read the new signature, not the command's own
    return wrapper


def fail(message: str) -> None:
    """Bad input: one line on stderr, exit 2."""
    typer.echo(f"segslip: error: {message}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def build_leg(leg: LegKind, stiffness: float, ratio: float, knee_angle: float, p1: float, p2: float,
              normalization: Normalization, damping: DampingRule, zeta: float):
    """The leg the options describe. Every given geometry option is checked, even those a
    straight leg does not use: ``--p1 0`` is an error whatever the leg."""
    from ..model import validate as check
    from ..model import LinearKneeLeg, RotationalKneeLeg, StraightLeg

    check.positive("segment_ratio (--ratio)", ratio)
    check.in_range("knee_angle (--knee-angle)", knee_angle, 0.0, 180.0)
    check.in_range("attachment p1 (--p1)", p1, 0.0, 1.0, high_open=False)
    check.in_range("attachment p2 (--p2)", p2, 0.0, 1.0, high_open=False)
    if leg is LegKind.straight:
        return StraightLeg(stiffness, damping_ratio=zeta)
    if leg is LegKind.linear_knee:
        return LinearKneeLeg(stiffness, ratio, knee_angle, attachment=(p1, p2), damping_ratio=zeta,
                             normalization=normalization.value, damping=damping.value)
    return RotationalKneeLeg(stiffness, ratio, knee_angle, damping_ratio=zeta,
                             normalization=normalization.value, damping=damping.value)


def build_ground(ratio: float, zeta: float, storage: Storage):
    from ..model import Ground

    return Ground(stiffness_ratio=ratio, damping_ratio=zeta, storage=storage.value)


def _json_number(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(data: dict) -> None:
    typer.echo(json.dumps({k: _json_number(v) for k, v in data.items()}, indent=2))


def print_table(data: dict) -> None:
    width = max(len(k) for k in data)
    for key, value in data.items():
        shown = f"{value:.10g}" if isinstance(value, float) else ("-" if value is None else str(value))
        typer.echo(f"{key:<{width}}  {shown}")




def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"segslip {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[Optional[bool], typer.Option("--version", callback=_version_callback, is_eager=True,
                                                          help="Print the version and exit.")] = None) -> None:
    """segslip: SLIP running gaits, straight and segmented legs, cost of locomotion."""


@app.command("stride")
@with_leg_and_ground
def stride_command(
    leg,
    ground,
    height: Annotated[float, typer.Option("--height", help="Apex height [l0], > 0.")] = 1.05,
    speed: Annotated[float, typer.Option("--speed", help="Apex forward speed [sqrt(g l0)], >= 0.")] = 1.6,
    angle: Annotated[float, typer.Option("--angle", help="Touchdown angle from the vertical [deg], in [0, 90).")] = 25.0,
    as_json: JsonOpt = False,
) -> None:
    """One stride from an apex state: next apex, times, losses, cost of locomotion."""
    from ..stride_map import STRIDE_KEYS, stride

    try:
        result = stride(leg, height, speed, angle, ground)
    except ValueError as error:
        fail(str(error))
    data = result.to_dict()
    shown = {key: data[key] for key in STRIDE_KEYS}
    if as_json:
        print_json(shown)
    else:
        print_table(shown)


def _register_command_modules() -> None:
    # each concept's commands live beside it; this module owns only the shared options
    from . import _cost, _gaits, _plots, _sweep

    for module in (_gaits, _cost, _sweep, _plots):
        module.register(app)
    _register_plugins()


def _register_plugins() -> None:
    # commands of layers the CLI must not import (segslip explore) arrive as entry points
    # of group "segslip.commands"; each is a register(app) function that imports only typer
    from importlib.metadata import entry_points

    for entry in entry_points(group="segslip.commands"):
        entry.load()(app)


_register_command_modules()


def main() -> None:
    """Entry point of the ``segslip`` script."""
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("segslip: interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
