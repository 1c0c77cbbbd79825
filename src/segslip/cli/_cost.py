"""Commands of segslip.cost: ``actuated`` (the actuated gait and what its motors pay)
and ``check-passive`` (the passive estimate against it, for every actuator)."""

from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from typing import Annotated, Iterator

import typer

from ..model import options as settings
from ..model.options import ACTUATORS
from ._given import number_list, with_options
from ._group import EXIT_NO_FIXED_POINT, add_command
from ._io import print_table
from ._options import GROUND, LEG, ROBOT, SI_GAIT, JsonOpt

_LEG_OPTIONS = ("leg", "stiffness", "segment_ratio", "knee_angle", "p1", "p2", "normalization", "damping")
_DEFAULT_ZETAS = "0.02,0.05,0.1,0.2"
_DEFAULT_GROUND_RATIOS = "20,100,1000"
_ACTUATED_SETTINGS = ("actuator", "regeneration_efficiency", "thrust_time")


def _shown(value) -> str:
    return "-" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))


def _si(robot, value, quantity):
    return None if value is None else robot.to_si(value, quantity)


def _print_rows(rows: list[dict], leg, given, speed: float, height: float, robot=None) -> None:
    typer.echo(f"# leg {leg.kind}, r = {leg.stiffness:g}, apex height {height:g}, speed {speed:g}, "
               f"ground zeta {given.get('ground_damping_ratio'):g}")
    if robot is not None:
        typer.echo(f"# robot: mass {robot.mass:g} kg, leg length {robot.leg_length:g} m, leg stiffness "
                   f"{robot.leg_stiffness:g} N/m; apex {robot.to_si(height, 'length'):.4g} m, "
                   f"{robot.to_si(speed, 'speed'):.4g} m/s")
    typer.echo("# relative_error = (e*_passive - e_actuated) / e_actuated; work per stride and mean power of "
               "the actuator" + (" [J], [W]" if robot is not None else " [m g l0], [m g sqrt(g l0)]"))
    header = ("actuator", "zeta", "rg/r", "status", "e*_passive", "e_actuated", "rel_error", "d_angle_deg", "work",
              "power")
    typer.echo("  ".join(f"{h:>12}" for h in header))
    work, power = ("actuator_work_j", "mean_actuator_power_w") if robot is not None else ("actuator_work",
                                                                                          "mean_actuator_power")
    for row in rows:
        values = (row["actuator"], row["zeta"], row["ground_stiffness_ratio"], row["status"], row["passive_cost"],
                  row["actuated_cost"], row["relative_error"], row["touchdown_angle_shift_deg"], row[work],
                  row[power])
        typer.echo("  ".join(f"{_shown(v):>12}" for v in values))
    failed = [row for row in rows if row["status"] != "ok"]
    for row in failed:
        typer.echo(f"# {row['actuator']}, zeta {row['zeta']:g}, rg/r {row['ground_stiffness_ratio']:g}: "
                   f"{row['status']}: {row['reason']}")


@contextmanager
def case_progress(total: int, enabled: bool | None = None) -> Iterator:
    """A rich progress bar of the check's cases on stderr (only when stderr is a
    terminal, so neither piped output nor ``--json`` carries it).

    Parameters
    ----------
    total : int
        Number of cases.
    enabled : bool, optional
        Force the bar on or off (default: whether stderr is a terminal).

    Yields
    ------
    callable or None
        ``progress(done, total, row)`` for ``passive_check_table``, or None when off.

    Examples
    --------
    >>> with case_progress(3, enabled=False) as progress:
    ...     progress is None
    True
    """
    if not (sys.stderr.isatty() if enabled is None else enabled):
        yield None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("check-passive"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.description}"),
                   TimeElapsedColumn(), console=Console(stderr=True), transient=True)
    task = bar.add_task("solving", total=total)

    def progress(done: int, total: int, row: dict) -> None:
        bar.update(task, completed=done, description=f"{row['actuator']}, zeta {row['zeta']:g}, rg/r {row['ground_stiffness_ratio']:g}: "
                   f"{row['status']}")

    with bar:
        yield progress


@with_options(*_LEG_OPTIONS, "ground_damping_ratio", "height", "speed", *ROBOT, *SI_GAIT)
def check_passive_command(
    given,
    zetas: Annotated[str, typer.Option("--zetas", metavar="LIST", help="Leg damping ratios, comma-separated, each "
                                       "in [0, 2] (the command line's limit). Default: " + _DEFAULT_ZETAS + ".",
                                       show_default=False)] = _DEFAULT_ZETAS,
    ground_ratios: Annotated[str, typer.Option("--ground-stiffness-ratios", metavar="LIST",
                                               help="Ground stiffness ratios rg/r, comma-separated.")]
    = _DEFAULT_GROUND_RATIOS,
    actuators: Annotated[str, typer.Option("--actuators", metavar="LIST", help="Actuators, comma-separated, each one "
                                           "of the actuator setting's: " + ", ".join(ACTUATORS) + ". Default: all.",
                                           show_default=False)] = ",".join(ACTUATORS),
    as_json: JsonOpt = False,
) -> None:
    """Passive estimate e* vs what the motors pay in the actuated gait (damper and ground
    acting on the motion; see segslip actuated), for every actuator: relative error by
    actuator, damping ratio and ground stiffness, each row's positive actuator work per
    stride and mean actuator power, and the reason of every row that is not ok. With a robot (--mass --leg-length
    --leg-stiffness, optional --gravity) the apex may be given in SI (--speed-mps,
    --height-m), r follows from the robot, and the work [J] and power [W] are in SI. A
    progress bar on stderr when it is a terminal.

    \f
    Parameters
    ----------
    given : Given
        The leg (its damping ratio comes from --zetas), the ground damping, the apex.
    zetas : str
        Comma-separated leg damping ratios.
    actuators : str
        Comma-separated actuators.
    ground_ratios : str
        Comma-separated ground stiffness ratios.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip check-passive --leg straight --zetas 0.05 --ground-stiffness-ratios 100``
    """
    from ..cost import passive_check_table

    names = [name.strip() for name in actuators.split(",") if name.strip()]
    if not names:
        raise ValueError(f"--actuators must name at least one of {', '.join(ACTUATORS)}, got {actuators!r}")
    chosen = [settings.check("actuator", name, "--actuators") for name in names]
    _need_ground_damper(given)
    damping_ratios = number_list("--zetas", zetas, "damping_ratio", limit="zetas")
    ground_stiffness_ratios = number_list("--ground-stiffness-ratios", ground_ratios, "ground_stiffness_ratio")
    leg = given.leg()  # validates every leg option; the table rebuilds it at each damping ratio
    options = {key: tuple(value) if isinstance(value, list) else value for key, value in leg.to_dict().items()
               if key not in ("kind", "stiffness", "damping_ratio", "damper")}
    speed, height = given.model_value("speed"), given.model_value("height")  # --speed-mps/--height-m converted
    robot = given.robot()
    with case_progress(len(chosen) * len(damping_ratios) * len(ground_stiffness_ratios)) as progress:
        rows = passive_check_table(leg.kind, leg.stiffness, damping_ratios, ground_stiffness_ratios,
                                   given.get("ground_damping_ratio"), speed, height, progress=progress,
                                   actuators=chosen, **options)
    if robot is not None:
        rows = [{**row, "actuator_work_j": _si(robot, row["actuator_work"], "energy"),
                 "mean_actuator_power_w": _si(robot, row["mean_actuator_power"], "power")} for row in rows]
    if as_json:
        data = {"rows": rows, "options": {"leg": leg.kind, "stiffness": leg.stiffness,
                                          "ground_damping_ratio": given.get("ground_damping_ratio"), "speed": speed,
                                          "height": height, **options}}
        if robot is not None:
            data["robot"] = robot.settings()
        typer.echo(json.dumps(data, indent=2))
        return
    _print_rows(rows, leg, given, speed, height, robot)


def _need_ground_damper(given) -> None:
    """Refuse a ground without damper by the flag typed: the actuated gait's massless
    junction of leg and ground needs one (docs/model.md "Actuated gait")."""
    if not given.get("ground_damping_ratio") > 0.0:
        named = given.typed.get("ground_damping_ratio", "--ground-damping-ratio")
        raise ValueError(f"{named} must be > 0 for the actuated gait (the massless junction of leg and ground needs "
                         f"a ground damper), got {given.get('ground_damping_ratio'):g}")


def actuated_report(gait) -> dict:
    """The actuated gait as ``segslip actuated`` prints it: ``to_dict`` without the
    options and inputs, the eigenvalues as text, the SI companions inline.

    Parameters
    ----------
    gait : segslip.cost.ActuatedGait

    Returns
    -------
    dict
    """
    data = gait.to_dict()
    for key in ("options", "inputs", "si"):
        data.pop(key)
    data.update(gait.inputs)
    if gait.si:
        data.update(gait.si)
    return data


@with_options(*LEG, *GROUND, "speed", "height", *_ACTUATED_SETTINGS, *ROBOT, *SI_GAIT)
def actuated_command(given, as_json: JsonOpt = False) -> None:
    """The actuated gait: the lossy runner (its leg damper and the ground acting on the
    motion) made periodic at the apex by solving its touchdown angle and the actuator's
    magnitude together, and what the motors pay: the actuator's positive and negative
    work per stride, each loss, the peak torque or force and power, actuated_cost
    (positive work / stride length) and actuated_cost_regen (with
    --regeneration-efficiency), the eigenvalues of the 2-D return map, and the passive
    estimate e* beside it. --actuator: hip_torque (a constant hip torque in stance, the
    paper's eq. 1), leg_thrust or rest_length. With a robot (--mass --leg-length
    --leg-stiffness) the apex may be given in SI and the work, torque, force and power are
    also in J, N m, N and W. Exit 3 when there is no actuated gait (its status and reason
    are printed).

    \f
    Parameters
    ----------
    given : Given
        Leg, ground, apex, actuator and robot options.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip actuated --leg linear-knee --actuator hip_torque``
    """
    from ..cost import actuated_gait

    _need_ground_damper(given)
    gait = actuated_gait(given.leg(), given.model_value("speed"), given.model_value("height"),
                         given.get("actuator"), given.ground(), given.get("regeneration_efficiency"),
                         given.get("thrust_time"), robot=given.robot())
    data = actuated_report(gait)
    if as_json:
        typer.echo(json.dumps(data, indent=2))
    else:
        if data["eigenvalues"] is not None:
            data["eigenvalues"] = ", ".join(f"{complex(re, im):.6g}" if im else f"{re:.6g}"
                                            for re, im in data["eigenvalues"])
        print_table(data)
    if not gait.ok:
        raise typer.Exit(EXIT_NO_FIXED_POINT)


def register(app: typer.Typer) -> None:
    """Add ``actuated`` and ``check-passive`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "actuated", actuated_command)
    add_command(app, "check-passive", check_passive_command)
