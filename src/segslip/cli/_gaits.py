"""Commands of segslip.gaits: ``fixedpoint``, ``family``, ``stability``.

No fixed point: the result is still printed (status ``no_fixed_point`` and the reason)
and the exit code is 3. The gait options fill in the documented defaults for what is
not given (``_given.fill_gait``): ``segslip fixedpoint --height 50`` asks for the gait
at speed 1.6 and height 50.
"""

from __future__ import annotations

import json
from typing import Annotated

import typer

from ._given import with_options
from ._group import EXIT_NO_FIXED_POINT, add_command
from ._io import check_output_file, print_json, print_table
from ._options import GAIT, GROUND, LEG, MAX_SCANNED_ANGLES, ROBOT, SI_GAIT, JsonOpt

_FAMILY_VARY = ("touchdown_angle", "speed", "height", "energy", "stiffness", "knee_angle", "segment_ratio")


def _point_json(point, leg, given=None) -> dict:
    """A fixed point as the CLI shows it: stride and gait keys plus the cost keys (leg
    and ground losses, e*, mobility at stance_min in reach units, peak knee torque),
    and their SI values when ``given`` has a robot."""
    from ..cost import gait_extras

    data = point.to_dict()
    data.pop("options", None)
    data.update(gait_extras(leg, point))
    return data if given is None else given.si_output(data, leg)


def _show_points(search, leg, as_json: bool, given=None) -> None:
    points = search.points
    data = {"fixed_points": [_point_json(point, leg, given) for point in points]}
    if not points:
        none = search.best
        data.update(status=none.status, reason=none.reason)
    if as_json:
        typer.echo(json.dumps(data, indent=2, default=float))
        return
    for k, point in enumerate(points):
        typer.echo(f"# fixed point {k + 1} of {len(points)}")
        print_table(_point_json(point, leg, given))
    if not points:
        print_table({"status": data["status"], "reason": data["reason"]})


@with_options(*LEG, *GROUND, *GAIT, "root", "root_near", "count_solutions", *ROBOT, *SI_GAIT,
              helps={"count_solutions": "Every fixed point, counted (n_solutions) and printed, as "
                                             "{\"fixed_points\": [...]} (the setting count_solutions)."})
def fixedpoint_command(
    given,
    as_json: JsonOpt = False,
) -> None:
    """A periodic gait: give --speed and --height (or one with --energy) to solve the
    touchdown angle, or --touchdown-angle with one of --energy, --speed, --height. What
    is not given is filled in from the default apex (--speed 1.6 --height 1.05; with
    only --touchdown-angle, its energy 2.33). Exit 3 when no fixed point exists. With
    a robot (--mass --leg-length --leg-stiffness, optional --gravity) the apex may be
    given in SI (--speed-mps, --height-m), r follows from the robot, and the output adds
    SI values (keys ending _m, _s, _mps, _n, _j, _w, _mm, _n_per_m, ...). Of several
    gaits, --root picks the smallest touchdown angle (the default), the first
    self-stable one, or the one closest to --root-near DEG; "roots" lists them all.
    n_solutions is counted with --all (--count-solutions) only.

    \f
    Parameters
    ----------
    given : Given
        The leg, ground and gait options; ``count_solutions`` (``--all``) prints every
        fixed point, counted, not only the best.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip fixedpoint --height 50 --json`` (speed 1.6: no fixed point, exit 3)
    """
    from ..gaits import search_fixed_points

    root, near = given.get("root"), given.get("root_near")
    if root == "closest" and near is None:
        raise ValueError("--root closest needs --root-near DEG, the touchdown angle to pick the gait nearest to")
    if root != "closest" and near is not None:
        raise ValueError(f"--root-near applies only with --root closest (--root is {root})")
    gait = given.gait()
    if root == "closest" and "touchdown_angle" in gait:
        raise ValueError("--root closest picks by touchdown angle, which --touchdown-angle gives: every gait of "
                         "this request has it")
    leg = given.leg()
    search = search_fixed_points(leg, ground=given.ground(), **gait)
    all_points = bool(given.get("count_solutions"))
    if all_points:
        _show_points(search, leg, as_json, given)
    else:
        point = search.pick(root, near)
        shown = _point_json(point, leg, given)
        shown["n_solutions"] = None  # not counted without --all (count_solutions), as fixed_point reports it
        if not as_json:
            shown["roots"] = ", ".join(f"{r['touchdown_angle_deg']:.6g} deg (eigenvalue {r['eigenvalue']:.4g})"
                                       for r in shown["roots"]) or "-"
        (print_json if as_json else print_table)(shown)
        if not point.ok:
            raise typer.Exit(EXIT_NO_FIXED_POINT)
    if not search.points:
        raise typer.Exit(EXIT_NO_FIXED_POINT)


def _vary_name(vary: str) -> str:
    name = vary.strip().replace("-", "_")
    if name not in _FAMILY_VARY:
        raise ValueError(f"--vary must be one of {', '.join(_FAMILY_VARY)}, got {vary!r}")
    return name


def _family_in_si(table, robot):
    """The family's table with each row's SI companions after its own columns
    (``segslip.model.units.si_companions``: apex height and speed, times, stride length,
    mean speed, peak force) and the robot in its ``meta``."""
    from dataclasses import replace

    from ..model.units import si_companions

    rows = [{**row, **si_companions(robot, row)} for row in table.rows]
    added = [key for key in (rows[0] if rows else si_companions(robot, dict.fromkeys(table.columns)))
             if key not in table.columns]
    return replace(table, columns=(*table.columns, *added), rows=tuple(rows),
                   meta={**table.meta, "robot": robot.si_record()})


@with_options(*LEG, *GROUND, *GAIT, "start", "stop", "max_points", *ROBOT, *SI_GAIT)
def family_command(
    given,
    vary: Annotated[str, typer.Option("--vary", metavar="[" + "|".join(_FAMILY_VARY) + "]",
                                      help="The parameter continued (required).")],
    out: Annotated[str, typer.Option("--out", "--output", metavar="PATH",
                                     help="Output file: .csv or .json (required).")],
) -> None:
    """Continue the gaits along one parameter (--vary, --from, --to); write the table
    (CSV or JSON by the extension of --out) and print the folds and period-doubling
    points found. The other gait options fix the request as in `segslip fixedpoint`
    (defaults filled in the same way); the varied one is not given as an option. With a
    robot (--mass --leg-length --leg-stiffness, optional --gravity) the fixed apex may
    be given in SI (--speed-mps, --height-m), r follows from the robot, and the table
    adds each row's SI values (columns ending _m, _s, _mps, _n); --from and --to stay in
    the model's units.

    \f
    Parameters
    ----------
    given : Given
        Leg, ground and gait options, ``--from``/``--to``/``--max-points``.
    vary : str
        The continued parameter.
    out : str
        The table to write.

    Examples
    --------
    ``segslip family --vary touchdown_angle --from 24 --to 30 --energy 2.33 --out f.csv``
    """
    from ..gaits import GAIT_PARAMETERS, family

    name = _vary_name(vary)
    for needed in ("start", "stop"):
        if needed not in given.values:
            raise ValueError(f"{'--from' if needed == 'start' else '--to'} is required (the range of --vary)")
    path = check_output_file("--out", out, (".csv", ".json"))
    leg, ground = given.leg(), given.ground()
    solved = (name,) if name in GAIT_PARAMETERS else ()
    table = family(leg, name, given.values["start"], given.values["stop"], ground=ground,
                   max_points=given.get("max_points"), **given.gait(solved))
    robot = given.robot()
    if robot is not None:
        table = _family_in_si(table, robot)
    if path.suffix.lower() == ".csv":
        table.to_csv(path)
    else:
        table.to_json(path)
    typer.echo(f"{len(table)} rows on {len(table.meta['branches'])} branch(es) written to {out}")
    for row in table.folds + table.period_doublings:
        typer.echo(f"{row['point']}: {name} = {row['value']:.10g}, touchdown angle {row['touchdown_angle_deg']:.8g} "
                   f"deg, apex height {row['apex_height']:.8g}, speed {row['apex_speed']:.8g}, "
                   f"eigenvalue {row['eigenvalue']:.6g}")
    if not len(table):
        typer.echo(f"status no_fixed_point: {table.meta.get('reason', '')}")
        raise typer.Exit(EXIT_NO_FIXED_POINT)


def _stability_gait(given) -> dict:
    """The gait energy of a stability scan: --energy, or --speed and --height (or their
    SI forms, converted) with the default apex filling in the one not given."""
    values = given.model_values()
    gait = {name: values[name] for name in ("speed", "height", "energy") if name in values}
    if "energy" in gait:
        return gait
    return {"speed": given.model_value("speed"), "height": given.model_value("height")}


@with_options(*LEG, *GROUND, "speed", "height", "energy", "angle_from", "angle_to", "step", *ROBOT, *SI_GAIT)
def stability_command(given, as_json: JsonOpt = False) -> None:
    """Touchdown-angle windows of self-stable running (|eig| < 1) at one gait energy
    (--energy, or --speed and --height; defaults --speed 1.6 --height 1.05). With a
    robot (--mass --leg-length --leg-stiffness, optional --gravity) the apex may be
    given in SI (--speed-mps, --height-m) and r follows from the robot.

    \f
    Parameters
    ----------
    given : Given
        Leg, ground and gait options, the scanned angles.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip stability --leg straight --stiffness 25.5 --energy 2.274 --from 10 --to 40 --step 1``
    """
    from ..gaits import stability_windows

    start, stop, step = given.get("angle_from"), given.get("angle_to"), given.get("step")
    count = (stop - start) / step + 1
    if count > MAX_SCANNED_ANGLES:
        raise ValueError(f"--from {start:g} --to {stop:g} --step {step:g} scans {count:.3g} angles; the command "
                         f"line's limit is {MAX_SCANNED_ANGLES:,} (give a larger --step)")
    leg = given.leg()
    report = stability_windows(leg, angles=(start, stop), step=step, ground=given.ground(),
                               **_stability_gait(given))
    robot = given.robot()
    if as_json:
        data = report.to_dict()
        data.pop("options")
        if robot is not None:  # the energy per unit mass and the robot it is for
            data.update(robot.si_record(), energy_j=robot.to_si(report.energy, "energy"))
        typer.echo(json.dumps(data, indent=2))
        return
    typer.echo(f"# {leg.kind} leg, r = {leg.stiffness:g}, energy {report.energy:.8g}: self-stable touchdown angles")
    if robot is not None:
        typer.echo(f"# robot: mass {robot.mass:g} kg, leg length {robot.leg_length:g} m, leg stiffness "
                   f"{robot.stiffness:g} N/m; energy {robot.to_si(report.energy, 'energy'):.6g} J")
    if not report.windows:
        typer.echo("no self-stable window in the scanned range")
    for (lower, upper), apexes in zip(report.windows, report.apexes):
        heights = [apex["apex_height"] for apex in apexes]
        speeds = [apex["apex_speed"] for apex in apexes]
        if robot is None:
            apex = (f"apex height {heights[0]:.4f} - {heights[1]:.4f} l0, speed {speeds[0]:.4f} - {speeds[1]:.4f} "
                    "sqrt(g l0)")
        else:
            h, v = ([robot.to_si(x, quantity) for x in values]
                    for values, quantity in ((heights, "length"), (speeds, "speed")))
            apex = f"apex height {h[0]:.4g} - {h[1]:.4g} m, speed {v[0]:.4g} - {v[1]:.4g} m/s"
        typer.echo(f"{lower:.4f} - {upper:.4f} deg from the vertical "
                   f"({90.0 - upper:.4f} - {90.0 - lower:.4f} deg from the horizontal); at its edges the "
                   f"gait's {apex}")


def register(app: typer.Typer) -> None:
    """Add ``fixedpoint``, ``family`` and ``stability`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "fixedpoint", fixedpoint_command)
    add_command(app, "family", family_command)
    add_command(app, "stability", stability_command)
