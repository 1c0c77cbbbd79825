"""CLI commands of segslip.plots (registered on the main app by ``segslip.cli``).

``segslip plot gait|legs|family|sweep`` write one image (format from the file suffix:
png, pdf, svg); ``segslip animate`` writes a GIF (MP4 where ffmpeg exists). Always the
headless Agg renderer: no window ever opens.
"""


from pathlib import Path
from typing import Annotated, Optional

import typer

plot_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                       help="Figures: gaits, leg force laws, families, sweep maps.")

OutputOpt = Annotated[Path, typer.Option("--output", "-o", help="Image file to write (.png, .pdf, .svg).")]
WidthOpt = Annotated[Optional[float], typer.Option("--width", help="Figure width [in] (default: the plot's own).")]
FigHeightOpt = Annotated[Optional[float], typer.Option("--fig-height", help="Figure height [in] (default: the plot's own).")]
DpiOpt = Annotated[int, typer.Option("--dpi", help="Pixels per inch of raster output.")]
KneeSideOpt = Annotated[str, typer.Option("--knee-side", help="Which side of the hip-foot line the knee is drawn: forward (running direction, paper Fig. 1) or backward.")]
HeightOpt = Annotated[float, typer.Option("--height", help="Apex height [l0], > 0.")]
SpeedOpt = Annotated[float, typer.Option("--speed", help="Apex forward speed [sqrt(g l0)], >= 0.")]
AngleOpt = Annotated[Optional[float], typer.Option("--angle", help="Touchdown angle [deg]; default: the periodic gait (fixed point) at --speed and --height.")]

_SUFFIXES = (".png", ".pdf", ".svg")


def _agg() -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)


def _check_output(path: Path, suffixes=_SUFFIXES) -> None:
    from ._app import fail

    if path.suffix.lower() not in suffixes:
        fail(f"--output {str(path)!r}: the file must end in one of {', '.join(suffixes)}")
    if not path.parent.exists():
        fail(f"--output {str(path)!r}: folder {str(path.parent)!r} does not exist")


def _write(fig, output: Path, width, fig_height, dpi: int) -> None:
    from ._app import fail
    from ..plots import save

    if dpi <= 0:
        fail(f"--dpi must be > 0, got {dpi}")
    if width is not None or fig_height is not None:
        current = fig.get_size_inches()
        new = (width or current[0], fig_height or current[1])
        if min(new) <= 0:
            fail(f"--width/--fig-height must be > 0, got {new}")
        fig.set_size_inches(*new)
    save(fig, output, dpi=dpi)
    typer.echo(str(output))


def _gait_stride(leg, ground, height: float, speed: float, angle):
    """The stride to draw: at ``angle``, or at the fixed point of (speed, height)."""
    from ._app import fail
    from ..stride_map import stride

    if angle is None:
        try:
            from ..gaits import fixed_point
        except ImportError:
            fail("--angle is required (segslip.gaits, which finds the periodic gait, is not available)")
        point = fixed_point(leg, speed=speed, height=height, ground=ground)
        status = getattr(point, "status", "ok")
        if str(status) != "ok":
            fail(f"no periodic gait at --speed {speed:g} --height {height:g}: "
                 f"{getattr(point, 'reason', status)}; give --angle to draw one stride")
        height, speed, angle = point.apex_height, point.apex_speed, point.touchdown_angle_deg
    result = stride(leg, height, speed, angle, ground, trajectory=True)
    if not result.ok:
        fail(f"the stride failed: {result.status}: {result.reason}")
    return result


def _check_knee_side(knee_side: str) -> None:
    from ._app import fail
    from ..plots import KNEE_SIDES

    if knee_side not in KNEE_SIDES:
        fail(f"--knee-side must be one of {', '.join(KNEE_SIDES)}, got {knee_side!r}")


def register(app: typer.Typer) -> None:
    """Add this module's commands to the app."""
    from ._app import (KneeAngleOpt, LegKind, P1Opt, P2Opt, RatioOpt, StiffnessOpt, fail,  # noqa: F401
                      with_leg_and_ground)

    @plot_app.command("gait")
    @with_leg_and_ground(leg=LegKind.linear_knee)
    def plot_gait_command(
        leg,
        ground,
        height: HeightOpt = 1.05,
        speed: SpeedOpt = 1.6,
        angle: AngleOpt = None,
        knee_side: KneeSideOpt = "forward",
        output: OutputOpt = Path("gait.png"),
        width: WidthOpt = None,
        fig_height: FigHeightOpt = None,
        dpi: DpiOpt = 150,
    ) -> None:
        """Hip path over one stride with the leg at touchdown, mid-stance and liftoff;
        leg force, knee angle and knee torque against time."""
        _agg()
        from ..plots import plot_gait

        _check_output(output)
        _check_knee_side(knee_side)
        try:
            result = _gait_stride(leg, ground, height, speed, angle)
        except ValueError as error:
            fail(str(error))
        _write(plot_gait(leg, result, knee_side=knee_side), output, width, fig_height, dpi)

    @plot_app.command("legs")
    def plot_legs_command(
        design: Annotated[Optional[list[str]], typer.Option(
            "--design", help="A leg design, repeatable: KIND[:name=value,...] with KIND straight, linear-knee or "
                             "rotational-knee and names stiffness, ratio, knee_angle, p1, p2, normalization. "
                             "Default: one of each kind.")] = None,
        stiffness: StiffnessOpt = 20.0,
        ratio: RatioOpt = 1.0,
        knee_angle: KneeAngleOpt = 110.0,
        p1: P1Opt = 0.3,
        p2: P2Opt = 0.6,
        output: OutputOpt = Path("legs.png"),
        width: WidthOpt = None,
        fig_height: FigHeightOpt = None,
        dpi: DpiOpt = 150,
    ) -> None:
        """Force-length and stiffness-length curves of several leg designs on one figure."""
        _agg()
        from ..plots import plot_legs

        _check_output(output)
        defaults = {"stiffness": stiffness, "ratio": ratio, "knee_angle": knee_angle, "p1": p1, "p2": p2,
                    "normalization": "touchdown"}
        specs = design or ["straight", "linear-knee", "rotational-knee"]
        try:
            legs = [_parse_design(spec, defaults) for spec in specs]
        except ValueError as error:
            fail(str(error))
        _write(plot_legs(legs), output, width, fig_height, dpi)

    @plot_app.command("family")
    def plot_family_command(
        file: Annotated[Path, typer.Argument(help="A family written by the family command (CSV or JSON).")],
        y: Annotated[str, typer.Option("--y", help="What to plot against the varied parameter: apex_height or "
                                                    "touchdown_angle_deg (any column works).")] = "apex_height",
        parameter: Annotated[Optional[str], typer.Option("--parameter", help="The varied parameter's column "
                                                         "(default: value, the varied parameter).")] = None,
        no_eigenvalues: Annotated[bool, typer.Option("--no-eigenvalues", help="Leave out the eigenvalue panel.")] = False,
        output: OutputOpt = Path("family.png"),
        width: WidthOpt = None,
        fig_height: FigHeightOpt = None,
        dpi: DpiOpt = 150,
    ) -> None:
        """Bifurcation diagram of a family: stable and unstable branches, folds and
        period doublings marked."""
        _agg()
        from ..plots import plot_family, read_family

        _check_output(output)
        if not file.is_file():
            fail(f"FILE {str(file)!r} does not exist")
        try:
            rows = read_family(file)
            fig = plot_family(rows, parameter=parameter, y=y, eigenvalues=not no_eigenvalues)
        except (ValueError, UnicodeDecodeError) as error:
            fail(str(error))
        _write(fig, output, width, fig_height, dpi)

    @plot_app.command("sweep")
    def plot_sweep_command(
        store: Annotated[Path, typer.Argument(help="A sweep store (Zarr).")],
        variable: Annotated[str, typer.Argument(help="Variable to map, e.g. cost_of_locomotion.")],
        at: Annotated[Optional[list[str]], typer.Option("--at", help="Fix another axis: name=value (nearest grid "
                                                        "value), repeatable.")] = None,
        x: Annotated[Optional[str], typer.Option("--x", help="Axis along x (default: the first free axis).")] = None,
        y: Annotated[Optional[str], typer.Option("--y", help="Axis along y (default: the second free axis).")] = None,
        contour: Annotated[bool, typer.Option("--contour", help="Filled contours instead of a heat map.")] = False,
        optimum: Annotated[str, typer.Option("--optimum", help="Mark the optimum: auto (max for mobility, else "
                                             "min), min, max or none.")] = "auto",
        cmap: Annotated[str, typer.Option("--cmap", help="Colour map: viridis or cividis.")] = "viridis",
        output: OutputOpt = Path("sweep.png"),
        width: WidthOpt = None,
        fig_height: FigHeightOpt = None,
        dpi: DpiOpt = 150,
    ) -> None:
        """Heat map or contours of a sweep variable over two axes (others fixed by --at),
        failures in their own colour, the optimum marked."""
        _agg()
        import xarray

        from ..plots import plot_sweep

        _check_output(output)
        if cmap not in ("viridis", "cividis"):
            fail(f"--cmap must be viridis or cividis (colour-blind safe), got {cmap!r}")
        if optimum not in ("auto", "min", "max", "none"):
            fail(f"--optimum must be auto, min, max or none, got {optimum!r}")
        if not store.exists():
            fail(f"STORE {str(store)!r} does not exist")
        try:
            dataset = xarray.open_zarr(store, consolidated=False)  # plain metadata: always present
        except Exception as error:  # noqa: BLE001 - any reason the store cannot be read is bad input
            fail(f"STORE {str(store)!r} is not a readable Zarr store: {error}")
        fixed = {}
        for item in at or []:
            name, sep, value = item.partition("=")
            if not sep or not name.strip():
                fail(f"--at {item!r}: expected name=value")
            try:
                fixed[name.strip()] = float(value)
            except ValueError:
                fail(f"--at {item!r}: value {value!r} is not a number")
        try:
            fig = plot_sweep(dataset, variable, x=x, y=y, at=fixed, kind="contour" if contour else "heatmap",
                             optimum=None if optimum == "none" else optimum, cmap=cmap)
        except ValueError as error:
            fail(str(error))
        _write(fig, output, width, fig_height, dpi)

    app.add_typer(plot_app, name="plot")

    @app.command("animate")
    @with_leg_and_ground(leg=LegKind.linear_knee)
    def animate_command(
        leg,
        ground,
        height: HeightOpt = 1.05,
        speed: SpeedOpt = 1.6,
        angle: AngleOpt = None,
        strides: Annotated[int, typer.Option("--strides", help="Strides to show (the stride repeated, shifted by "
                                             "its length), >= 1.")] = 3,
        frames_per_stride: Annotated[int, typer.Option("--frames-per-stride", help="Frames per stride, >= 2.")] = 40,
        fps: Annotated[float, typer.Option("--fps", help="Frames per second, > 0.")] = 25.0,
        deflection_scale: Annotated[float, typer.Option("--deflection-scale", help="Exaggerate the drawn ground "
                                                        "deflection by this factor, >= 0.")] = 1.0,
        knee_side: KneeSideOpt = "forward",
        output: Annotated[Path, typer.Option("--output", "-o", help="Animation file: .gif (Pillow) or .mp4 "
                                             "(needs ffmpeg).")] = Path("gait.gif"),
        dpi: Annotated[int, typer.Option("--dpi", help="Pixels per inch of the frames.")] = 100,
    ) -> None:
        """Stick-figure animation of several strides: thigh, shank and spring drawn."""
        _agg()
        from ..plots import animate

        _check_output(output, (".gif", ".mp4"))
        _check_knee_side(knee_side)
        if strides < 1:
            fail(f"--strides must be >= 1, got {strides}")
        if frames_per_stride < 2:
            fail(f"--frames-per-stride must be >= 2, got {frames_per_stride}")
        if dpi <= 0:
            fail(f"--dpi must be > 0, got {dpi}")
        try:
            result = _gait_stride(leg, ground, height, speed, angle)
            animate(leg, result, output, strides=strides, frames_per_stride=frames_per_stride, fps=fps,
                    deflection_scale=deflection_scale, knee_side=knee_side, dpi=dpi)
        except ValueError as error:
            fail(str(error))
        typer.echo(str(output))


_DESIGN_NAMES = ("stiffness", "ratio", "knee_angle", "p1", "p2", "normalization")


def _parse_design(spec: str, defaults: dict):
    """``KIND[:name=value,...]`` -> a leg (``ValueError`` naming what is wrong)."""
    from ..model import LEG_KINDS, make_leg

    kind, _, rest = spec.partition(":")
    kind = kind.strip()
    if kind not in LEG_KINDS:
        raise ValueError(f"--design {spec!r}: kind must be one of {', '.join(LEG_KINDS)}, got {kind!r}")
    values = dict(defaults)
    for item in filter(None, (part.strip() for part in rest.split(","))):
        name, sep, value = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or name not in _DESIGN_NAMES:
            raise ValueError(f"--design {spec!r}: expected name=value with name one of {', '.join(_DESIGN_NAMES)}")
        if name == "normalization":
            values[name] = value.strip()
            continue
        try:
            values[name] = float(value)
        except ValueError:
            raise ValueError(f"--design {spec!r}: {name}={value!r} is not a number") from None
    if kind == "straight":
        return make_leg(kind, stiffness=values["stiffness"])
    common = dict(stiffness=values["stiffness"], segment_ratio=values["ratio"], knee_angle=values["knee_angle"],
                  normalization=values["normalization"])
    if kind == "linear-knee":
        return make_leg(kind, attachment=(values["p1"], values["p2"]), **common)
    return make_leg(kind, **common)
