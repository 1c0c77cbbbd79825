"""Command ``segslip loads``: how the internal loads of the passive gait grow as the rest
knee angle approaches 0 deg or 180 deg (docs/model.md "Internal forces";
``segslip.cost.knee_angle_load_table``)."""

from __future__ import annotations

import csv
import json
from typing import Annotated, Optional

import typer

from ._given import number_list, with_options
from ._group import add_command
from ._io import check_output_file, json_number
from ._options import GROUND, LEG, ROBOT, SI_GAIT, JsonOpt

_DEFAULT_ANGLES = "5,10,20,40,60,90,110,130,150,165,175,179"
_COLUMNS = ("knee_angle", "status", "peak_leg_force", "peak_knee_torque", "peak_thigh_axial", "peak_shank_axial",
            "peak_spring_force", "peak_knee_joint_force")
_UNITS = {"knee_angle": "deg", "peak_knee_torque": "m g l0"}  # the others: m g


def _torque(kind: str) -> bool:
    """Whether the kind's spring load is a torque (its ``spring_load``): in m g l0, N m."""
    from ..model import leg_class

    return leg_class(kind).spring_load == "torque"


def _units(kind: str, robot=None) -> dict:
    """Column -> unit; the rotational knee spring's own load is a torque. With a robot,
    the SI columns (``_si_columns``) too."""
    units = {key: _UNITS.get(key, "m g") for key in _COLUMNS if key != "status"}
    if _torque(kind):
        units["peak_spring_force"] = "m g l0"
    if robot is not None:
        from ..model.units import SI_UNITS

        units.update({si: SI_UNITS[quantity] for si, quantity in _si_columns(kind).values()})
    return units


def _si_columns(kind: str) -> dict:
    """Load column -> (its SI column, the quantity of ``Robot.unit``): forces in N, the
    knee torque (and a rotational knee spring's own load) in N m."""
    from ..model.units import SI_COMPANIONS

    spring = ("peak_spring_torque_nm", "torque") if _torque(kind) else ("peak_spring_force_n", "force")
    return {key: spring if key == "peak_spring_force" else SI_COMPANIONS[key]
            for key in _COLUMNS if key == "peak_spring_force" or key in SI_COMPANIONS}  # in _COLUMNS order


def _with_si(rows: list[dict], robot, kind: str) -> list[dict]:
    """Each row with its loads in SI after them (``robot.to_si``; None stays None)."""
    columns = _si_columns(kind)
    return [{**row, **{si: None if row[key] is None else robot.to_si(row[key], quantity)
                       for key, (si, quantity) in columns.items()}} for row in rows]


_SUFFIXES = (".csv", ".png", ".pdf", ".svg")
#: the leg settings besides the varied rest knee angle
_LEG_OPTIONS = tuple(name for name in LEG if name != "knee_angle")


def _shown(value) -> str:
    return "-" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))


def _print_rows(rows: list[dict], leg, speed: float, height: float) -> None:
    typer.echo(f"# leg {leg.kind}, r = {leg.stiffness:g}, lambda = {leg.segment_ratio:g}, passive gait at apex "
               f"speed {speed:g}, height {height:g}; peaks of |load| over the stance")
    spring = "torque [m g l0]" if leg.spring_load == "torque" else "force [m g]"
    typer.echo(f"# knee torque [m g l0], forces [m g], spring {spring}; '-' where no gait exists at that rest "
               "knee angle")
    header = ("phi0_deg", "status", "leg_force", "knee_torque", "thigh_axial", "shank_axial", "spring_force",
              "knee_joint")
    typer.echo("  ".join(f"{h:>14}" for h in header))
    for row in rows:
        typer.echo("  ".join(f"{_shown(row[key]):>14}" for key in _COLUMNS))


def _print_si_rows(rows: list[dict], robot, kind: str) -> None:
    typer.echo(f"# in SI for the robot: mass {robot.mass:g} kg, leg length {robot.leg_length:g} m, leg stiffness "
               f"{robot.stiffness:g} N/m, gravity {robot.gravity:g} m/s^2")
    spring = "spring_Nm" if _torque(kind) else "spring_N"
    header = ("phi0_deg", "leg_force_N", "knee_torque_Nm", "thigh_axial_N", "shank_axial_N", spring, "knee_joint_N")
    typer.echo("  ".join(f"{h:>14}" for h in header))
    columns = ["knee_angle"] + [si for si, _quantity in _si_columns(kind).values()]
    for row in rows:
        typer.echo("  ".join(f"{_shown(row[key]):>14}" for key in columns))


def _write_csv(rows: list[dict], path, kind: str, robot=None) -> None:
    units = _units(kind, robot)
    columns = list(_COLUMNS)
    if robot is not None:  # the SI columns after the dimensionless ones
        columns += [si for si, _quantity in _si_columns(kind).values()]
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([f"{key} [{units[key]}]" if key in units else key for key in columns])
        for row in rows:
            writer.writerow(["" if row[key] is None else row[key] for key in columns])


def _write_figure(rows: list[dict], path, leg) -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)
    from ..plots import plot_knee_angle_loads, save

    title = f"{leg.kind}, r = {leg.stiffness:g}, $\\lambda$ = {leg.segment_ratio:g}"
    save(plot_knee_angle_loads(rows, title=title), path)


@with_options(*_LEG_OPTIONS, *GROUND, "speed", "height", *ROBOT, *SI_GAIT)
def loads_command(
    given,
    knee_angles: Annotated[str, typer.Option("--knee-angles", metavar="LIST",
                                             help="Rest knee angles phi0 [deg], comma-separated, each in (0, 180). "
                                                  "Default: " + _DEFAULT_ANGLES + ".", show_default=False)]
    = _DEFAULT_ANGLES,
    out: Annotated[Optional[str], typer.Option("--out", "--output", "-o", metavar="PATH",
                                               help="Also write the table (.csv) or its figure (.png, .pdf, .svg).",
                                               show_default=False)] = None,
    as_json: JsonOpt = False,
) -> None:
    """Peak knee torque, leg force and segment axial forces of the passive gait at
    --speed and --height, by rest knee angle: how the loads grow as the knee nears its
    folded (0 deg) or straight (180 deg) position. The other leg options hold for every
    row; the knee spring is re-normalised at each rest angle (--normalization). With a
    robot (--mass --leg-length --leg-stiffness, optional --gravity) the apex may be given
    in SI (--speed-mps, --height-m), r follows from the robot, and the loads are also
    given in N and N m (columns ending _n and _nm).

    \f
    Parameters
    ----------
    given : Given
        The leg (a knee leg), the ground and the apex.
    knee_angles : str
        Comma-separated rest knee angles [deg].
    out : str, optional
        A CSV file or a figure.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip loads --leg rotational-knee --knee-angles 10,90,170 --json``
    """
    from ..cost import knee_angle_load_table

    angles = number_list("--knee-angles", knee_angles, "knee_angle")
    path = None if out is None else check_output_file("--out", out, _SUFFIXES)
    leg = given.leg()  # validates every leg option
    if not leg.segmented:
        from ..model import LEGS

        knees = " or ".join(kind for kind, cls in LEGS.items() if cls.segmented)
        raise ValueError(f"--leg {leg.kind}: the loads command needs a knee leg ({knees})")
    options = {key: tuple(value) if isinstance(value, list) else value for key, value in leg.to_dict().items()
               if key not in ("kind", "stiffness", "segment_ratio", "knee_angle")}
    speed, height = given.model_value("speed"), given.model_value("height")  # --speed-mps/--height-m converted
    robot = given.robot()
    rows = knee_angle_load_table(leg.kind, leg.stiffness, leg.segment_ratio, angles, speed, height, given.ground(),
                                 **options)
    rows = [{key: row[key] for key in _COLUMNS} for row in rows]
    if robot is not None:
        rows = _with_si(rows, robot, leg.kind)
    if path is not None:
        if path.suffix.lower() == ".csv":
            _write_csv(rows, path, leg.kind, robot)
        else:
            _write_figure(rows, path, leg)
    if as_json:
        data = {"rows": [{k: json_number(v) for k, v in row.items()} for row in rows],
                "units": _units(leg.kind, robot),
                "options": {"leg": leg.kind, "stiffness": leg.stiffness, "segment_ratio": leg.segment_ratio,
                            "speed": speed, "height": height, **options}}
        if robot is not None:
            data["robot"] = robot.si_record()
        typer.echo(json.dumps(data, indent=2))
    else:
        _print_rows(rows, leg, speed, height)
        if robot is not None:
            _print_si_rows(rows, robot, leg.kind)


def register(app: typer.Typer) -> None:
    """Add ``loads`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "loads", loads_command)
