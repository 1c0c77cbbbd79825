"""CLI commands of segslip.gaits (registered on the main app by ``segslip.cli``):
``fixedpoint``, ``family``, ``stability``.

No fixed point: the result is still printed (status ``no_fixed_point`` and the reason)
and the exit code is 3. Bad input: ``fail`` (one line on stderr, exit 2).
"""

from typing import Annotated, Optional

import typer

EXIT_NO_FIXED_POINT = 3
SpeedOpt = Annotated[Optional[float], typer.Option("--speed", help="Apex forward speed [sqrt(g l0)], >= 0.")]
HeightOpt = Annotated[Optional[float], typer.Option("--height", help="Apex height [l0], > 0.")]
AngleOpt = Annotated[Optional[float], typer.Option("--angle", help="Touchdown angle from the vertical [deg], in [0, 90).")]
EnergyOpt = Annotated[Optional[float], typer.Option("--energy", help="Gait energy speed^2/2 + height [m g l0], > 0.")]


def _gait_keywords(speed, height, angle, energy) -> dict:
    keywords = dict(speed=speed, height=height, touchdown_angle=angle, energy=energy)
    if all(value is None for value in keywords.values()):
        keywords.update(speed=1.6, height=1.05)  # the stride command's default apex
    return keywords


def _point_json(point, leg) -> dict:
    """A fixed point as the CLI shows it: stride and gait keys plus the cost keys of
    issue 4 (leg and ground losses, e*, mobility at stance_min in reach units, peak
    knee torque)."""
    from ..cost import gait_extras

    data = point.to_dict()
    data.pop("options", None)
    data.update(gait_extras(leg, point))
    return data


def register(app: typer.Typer) -> None:
    """Add this module's commands to the app."""
    from ._app import JsonOpt, LegKind, with_leg_and_ground  # noqa: F401 (LegKind: decorator defaults)

    @app.command("fixedpoint")
    @with_leg_and_ground
    def fixedpoint_command(
        leg,
        ground,
        speed: SpeedOpt = None,
        height: HeightOpt = None,
        angle: AngleOpt = None,
        energy: EnergyOpt = None,
        all_points: Annotated[bool, typer.Option("--all", help="Every fixed point, as {\"fixed_points\": [...]}.")] = False,
        as_json: JsonOpt = False,
    ) -> None:
        """A periodic gait: give --speed and --height (or one with --energy) to solve the
        touchdown angle, or --angle with one of --energy, --speed, --height. Default:
        --speed 1.6 --height 1.05. Exit 3 when no fixed point exists."""
        import json

        from ._app import fail, print_json, print_table
        from ..gaits import search_fixed_points

        try:
            search = search_fixed_points(leg, ground=ground, **_gait_keywords(speed, height, angle, energy))
        except ValueError as error:
            fail(str(error))
        points = search.points
        if all_points:
            data = {"fixed_points": [_point_json(point, leg) for point in points]}
            if not points:
                none = search.best
                data.update(status=none.status, reason=none.reason)
            if as_json:
                typer.echo(json.dumps(data, indent=2, default=float))
            else:
                for k, point in enumerate(points):
                    typer.echo(f"# fixed point {k + 1} of {len(points)}")
                    print_table(_point_json(point, leg))
                if not points:
                    print_table({"status": data["status"], "reason": data["reason"]})
            if not points:
                raise typer.Exit(EXIT_NO_FIXED_POINT)
            return
        point = search.best
        shown = _point_json(point, leg)
        if as_json:
            print_json(shown)
        else:
            print_table(shown)
        if not points:
            raise typer.Exit(EXIT_NO_FIXED_POINT)

    @app.command("family")
    @with_leg_and_ground
    def family_command(
        vary: Annotated[str, typer.Option("--vary", help="touchdown_angle, speed, height, energy, stiffness, "
                                                         "knee_angle or segment_ratio.")],
        start: Annotated[float, typer.Option("--from", help="First value of the varied parameter.")],
        stop: Annotated[float, typer.Option("--to", help="Last value of the varied parameter.")],
        out: Annotated[str, typer.Option("--out", help="Output file: .csv or .json.")],
        leg,
        ground,
        speed: SpeedOpt = None,
        height: HeightOpt = None,
        angle: AngleOpt = None,
        energy: EnergyOpt = None,
        max_points: Annotated[int, typer.Option("--max-points", help="Continuation steps per branch.")] = 400,
    ) -> None:
        """Continue the gaits along one parameter; write the table (CSV or JSON by the
        extension of --out) and print the folds and period-doubling points found. The
        other gait options fix the request as in `segslip fixedpoint`; the varied one
        is not given as an option."""
        from ._app import fail
        from ..gaits import family

        if not out.lower().endswith((".csv", ".json")):
            fail(f"--out must end in .csv or .json, got {out!r}")
        vary = vary.replace("-", "_")
        keywords = dict(speed=speed, height=height, touchdown_angle=angle, energy=energy)
        try:
            table = family(leg, vary, start, stop, ground=ground, max_points=max_points, **keywords)
        except ValueError as error:
            fail(str(error))
        try:
            if out.lower().endswith(".csv"):
                table.to_csv(out)
            else:
                table.to_json(out)
        except OSError as error:
            fail(f"cannot write --out {out!r}: {error}")
        typer.echo(f"{len(table)} rows on {len(table.meta['branches'])} branch(es) written to {out}")
        for row in table.folds + table.period_doublings:
            typer.echo(f"{row['point']}: {vary} = {row['value']:.10g}, touchdown angle {row['touchdown_angle_deg']:.8g} deg, "
                       f"apex height {row['apex_height']:.8g}, speed {row['apex_speed']:.8g}, "
                       f"eigenvalue {row['eigenvalue']:.6g}")
        if not len(table):
            typer.echo(f"status no_fixed_point: {table.meta.get('reason', '')}")
            raise typer.Exit(EXIT_NO_FIXED_POINT)

    @app.command("stability")
    @with_leg_and_ground
    def stability_command(
        leg,
        ground,
        speed: SpeedOpt = None,
        height: HeightOpt = None,
        energy: EnergyOpt = None,
        angle_from: Annotated[float, typer.Option("--from", help="First touchdown angle scanned [deg].")] = 1.0,
        angle_to: Annotated[float, typer.Option("--to", help="Last touchdown angle scanned [deg].")] = 89.0,
        step: Annotated[float, typer.Option("--step", help="Angle grid step [deg].")] = 0.5,
        as_json: JsonOpt = False,
    ) -> None:
        """Touchdown-angle windows of self-stable running (|eig| < 1) at one gait energy
        (--energy, or --speed and --height; default --speed 1.6 --height 1.05)."""
        import json

        from ._app import fail
        from ..gaits import stability_windows

        if energy is None and speed is None and height is None:
            speed, height = 1.6, 1.05
        try:
            report = stability_windows(leg, energy=energy, speed=speed, height=height,
                                       angles=(angle_from, angle_to), step=step, ground=ground)
        except ValueError as error:
            fail(str(error))
        if as_json:
            data = report.to_dict()
            data.pop("options")
            typer.echo(json.dumps(data, indent=2))
            return
        typer.echo(f"# {leg.kind} leg, r = {leg.stiffness:g}, energy {report.energy:.8g}: self-stable touchdown angles")
        if not report.windows:
            typer.echo("no self-stable window in the scanned range")
        for lower, upper in report.windows:
            typer.echo(f"{lower:.4f} - {upper:.4f} deg from the vertical "
                       f"({90.0 - upper:.4f} - {90.0 - lower:.4f} deg from the horizontal)")
