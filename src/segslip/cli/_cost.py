"""Commands of segslip.cost: ``check-passive``."""

from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from typing import Annotated, Iterator

import typer

from ._given import number_list, with_options
from ._group import add_command
from ._options import ROBOT, SI_GAIT, JsonOpt

_LEG_OPTIONS = ("leg", "stiffness", "segment_ratio", "knee_angle", "p1", "p2", "normalization", "damping")
_DEFAULT_ZETAS = "0.02,0.05,0.1,0.2"
_DEFAULT_GROUND_RATIOS = "20,100,1000"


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
    header = ("zeta", "rg/r", "status", "e*_passive", "e_actuated", "rel_error", "d_angle_deg", "work", "power")
    typer.echo("  ".join(f"{h:>12}" for h in header))
    work, power = ("actuator_work_j", "mean_actuator_power_w") if robot is not None else ("actuator_work",
                                                                                          "mean_actuator_power")
    for row in rows:
        values = (row["zeta"], row["ground_stiffness_ratio"], row["status"], row["passive_cost"],
                  row["actuated_cost"], row["relative_error"], row["touchdown_angle_shift_deg"], row[work],
                  row[power])
        typer.echo("  ".join(f"{_shown(v):>12}" for v in values))
    failed = [row for row in rows if row["status"] != "ok"]
    for row in failed:
        typer.echo(f"# zeta {row['zeta']:g}, rg/r {row['ground_stiffness_ratio']:g}: {row['status']}: {row['reason']}")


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
        bar.update(task, completed=done, description=f"zeta {row['zeta']:g}, rg/r {row['ground_stiffness_ratio']:g}: "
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
    as_json: JsonOpt = False,
) -> None:
    """Passive estimate e* vs the actuator work per distance of the real lossy gait
    (damper and ground in the dynamics): relative error by damping ratio and ground
    stiffness, each row's actuator work per stride and mean actuator power, and the
    reason of every row that is not ok. With a robot (--mass --leg-length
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
    ground_ratios : str
        Comma-separated ground stiffness ratios.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip check-passive --leg straight --zetas 0.05 --ground-stiffness-ratios 100``
    """
    from ..cost import passive_check_table

    damping_ratios = number_list("--zetas", zetas, "damping_ratio", limit="zetas")
    ground_stiffness_ratios = number_list("--ground-stiffness-ratios", ground_ratios, "ground_stiffness_ratio")
    leg = given.leg()  # validates every leg option; the table rebuilds it at each damping ratio
    options = {key: tuple(value) if isinstance(value, list) else value for key, value in leg.to_dict().items()
               if key not in ("kind", "stiffness", "damping_ratio", "damper")}
    speed, height = given.model_value("speed"), given.model_value("height")  # --speed-mps/--height-m converted
    robot = given.robot()
    with case_progress(len(damping_ratios) * len(ground_stiffness_ratios)) as progress:
        rows = passive_check_table(leg.kind, leg.stiffness, damping_ratios, ground_stiffness_ratios,
                                   given.get("ground_damping_ratio"), speed, height, progress=progress, **options)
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


def register(app: typer.Typer) -> None:
    """Add ``check-passive`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "check-passive", check_passive_command)
