"""Commands of segslip.plots: ``plot gait|legs|family|sweep`` (one image each, the
format from the suffix of --out: png, pdf, svg) and ``animate`` (GIF, or MP4 where
ffmpeg exists). Always the headless Agg renderer: no window ever opens.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..model.options import LEG_KINDS
from ._given import with_options
from ._group import add_command, command_group
from ._io import check_input_file, check_output_file
from ._options import GROUND, LEG

_IMAGE_SUFFIXES = (".png", ".pdf", ".svg")
_ANIMATION_SUFFIXES = (".gif", ".mp4")
_KNEE_SIDES = ("forward", "backward")
_CMAPS = ("viridis", "cividis")
_OPTIMA = ("auto", "min", "max", "none")
#: leg settings a --design may set (besides its kind); "ratio" is the old spelling
_DESIGN_NAMES = ("stiffness", "segment_ratio", "knee_angle", "p1", "p2", "normalization", "damping_ratio")
_DESIGN_ALIASES = {"ratio": "segment_ratio", "zeta": "damping_ratio"}
_FIGURE = ("width", "fig_height", "dpi")
#: pixels per inch of an animation's frames when --dpi is not given (a figure's is 150)
ANIMATION_DPI = 100


def _out_option(default: str, kinds: str) -> object:
    return Annotated[str, typer.Option("--out", "--output", "-o", metavar="PATH",
                                       help=f"File to write ({kinds}). Default: {default}.", show_default=False)]


GaitOut = _out_option("gait.png", ".png, .pdf, .svg")
LegsOut = _out_option("legs.png", ".png, .pdf, .svg")
FamilyOut = _out_option("family.png", ".png, .pdf, .svg")
SweepOut = _out_option("sweep.png", ".png, .pdf, .svg")
AnimationOut = _out_option("gait.gif", ".gif with Pillow, or .mp4 with ffmpeg")

KneeSideOpt = Annotated[str, typer.Option("--knee-side", metavar="[forward|backward]",
                                          help="Which side of the hip-foot line the knee is drawn: forward "
                                               "(running direction, paper Fig. 1) or backward. Default: forward.",
                                          show_default=False)]


def _agg() -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)


def _check_knee_side(knee_side: str) -> None:
    if knee_side not in _KNEE_SIDES:
        raise ValueError(f"--knee-side must be one of {', '.join(_KNEE_SIDES)}, got {knee_side!r}")


def _write(fig, output: Path, given) -> None:
    """Resize (--width, --fig-height) and save the figure at --dpi; print its path."""
    from ..plots import save

    width, height = given.values.get("width"), given.values.get("fig_height")
    if width is not None or height is not None:
        current = fig.get_size_inches()
        fig.set_size_inches(width or current[0], height or current[1])
    save(fig, output, dpi=given.get("dpi"))
    typer.echo(str(output))


def _gait_stride(given):
    """The stride to draw: at --touchdown-angle, or at the fixed point of --speed and
    --height (defaults filled in)."""
    from ..gaits import fixed_point
    from ..stride_map import stride

    leg, ground = given.leg(), given.ground()
    height, speed = given.get("height"), given.get("speed")
    angle = given.values.get("touchdown_angle")
    if angle is None:
        point = fixed_point(leg, speed=speed, height=height, ground=ground)
        if point.status != "ok":
            raise ValueError(f"no periodic gait at --speed {speed:g} --height {height:g}: {point.reason}; "
                             "give --touchdown-angle to draw one stride")
        height, speed, angle = point.apex_height, point.apex_speed, point.touchdown_angle_deg
    result = stride(leg, height, speed, angle, ground, trajectory=True)
    if not result.ok:
        raise ValueError(f"the stride failed: {result.status}: {result.reason}")
    return leg, result


@with_options(*LEG, *GROUND, "height", "speed", "touchdown_angle", *_FIGURE)
def plot_gait_command(given, knee_side: KneeSideOpt = "forward",
                      out: GaitOut = "gait.png") -> None:
    """Hip path over one stride with the leg at touchdown, mid-stance and liftoff; leg
    force, knee angle and knee torque against time. Without --touchdown-angle: the
    periodic gait at --speed and --height.

    \f
    Parameters
    ----------
    given : Given
        Leg, ground, apex and figure options.
    knee_side : str
        forward or backward.
    out : str
        The image to write.

    Examples
    --------
    ``segslip plot gait --touchdown-angle 25 --out gait.png``
    """
    path = check_output_file("--out", out, _IMAGE_SUFFIXES)
    _check_knee_side(knee_side)
    _agg()
    from ..plots import plot_gait

    leg, result = _gait_stride(given)
    _write(plot_gait(leg, result, knee_side=knee_side), path, given)


def parse_design(spec: str, base: dict):
    """``KIND[:name=value,...]`` -> a leg, built by ``segslip.model.build_leg``.

    Parameters
    ----------
    spec : str
        What was typed after ``--design``, e.g. ``linear-knee:p1=0.3,p2=0.6``.
    base : dict
        Settings every design starts from (the command's --stiffness etc.).

    Returns
    -------
    StraightLeg or LinearKneeLeg or RotationalKneeLeg

    Raises
    ------
    ValueError
        Naming ``--design``, the entry and what is valid.

    Examples
    --------
    >>> parse_design("rotational-knee:knee_angle=120", {}).knee_angle
    120.0
    """
    from ..model import build_leg, options

    kind, _, rest = spec.partition(":")
    kind = kind.strip()
    if kind not in options.LEG_KINDS:
        raise ValueError(f"--design {spec!r}: kind must be one of {', '.join(options.LEG_KINDS)}, got {kind!r}")
    values, typed = {**base, "leg": kind}, {}
    for item in filter(None, (part.strip() for part in rest.split(","))):
        name, sep, text = item.partition("=")
        name = name.strip().replace("-", "_")
        name = _DESIGN_ALIASES.get(name, name)
        if not sep or name not in _DESIGN_NAMES:
            raise ValueError(f"--design {spec!r}: expected name=value with name one of {', '.join(_DESIGN_NAMES)}")
        typed[name] = f"--design {spec!r}: {name}"
        if options.SETTINGS[name].kind == "choice":
            values[name] = text.strip()
        else:
            try:
                values[name] = float(text)
            except ValueError:
                raise ValueError(f"--design {spec!r}: {name}={text!r} is not a number") from None
    return build_leg(values, typed=typed)


@with_options("stiffness", "segment_ratio", "knee_angle", "p1", "p2", *_FIGURE)
def plot_legs_command(
    given,
    design: Annotated[Optional[list[str]], typer.Option(
        "--design", metavar="KIND[:name=value,...]",
        help=f"A leg design, repeatable: KIND {', '.join(LEG_KINDS[:-1])} or {LEG_KINDS[-1]}, names "
             + ", ".join(_DESIGN_NAMES) + ". Default: one of each kind.")] = None,
    out: LegsOut = "legs.png",
) -> None:
    """Force-length and stiffness-length curves of several leg designs on one figure.

    \f
    Parameters
    ----------
    given : Given
        Settings every design starts from, figure options.
    design : list of str, optional
        The designs.
    out : str
        The image to write.

    Examples
    --------
    ``segslip plot legs --design straight --design linear-knee:p1=0.3,p2=0.6 --out legs.png``
    """
    path = check_output_file("--out", out, _IMAGE_SUFFIXES)
    base = {name: given.values[name] for name in ("stiffness", "segment_ratio", "knee_angle", "p1", "p2")
            if name in given.values}
    legs = [parse_design(spec, base) for spec in design or LEG_KINDS]
    _agg()
    from ..plots import plot_legs

    _write(plot_legs(legs), path, given)


@with_options(*_FIGURE)
def plot_family_command(
    given,
    file: Annotated[str, typer.Argument(metavar="FILE", help="A family written by `segslip family` (CSV or JSON).")],
    y: Annotated[str, typer.Option("--y", help="What to plot against the varied parameter: apex_height or "
                                              "touchdown_angle_deg (any column works).")] = "apex_height",
    parameter: Annotated[Optional[str], typer.Option("--parameter", help="The varied parameter's column "
                                                     "(default: value, the varied parameter).")] = None,
    no_eigenvalues: Annotated[bool, typer.Option("--no-eigenvalues", help="Leave out the eigenvalue panel.")]
    = False,
    out: FamilyOut = "family.png",
) -> None:
    """Bifurcation diagram of a family: stable and unstable branches, folds and period
    doublings marked.

    \f
    Parameters
    ----------
    given : Given
        Figure options.
    file : str
        The family table.
    y, parameter, no_eigenvalues
        What is drawn.
    out : str
        The image to write.

    Examples
    --------
    ``segslip plot family family.csv --out family.png``
    """
    path = check_output_file("--out", out, _IMAGE_SUFFIXES)
    source = check_input_file("FILE", file)
    _agg()
    from ..plots import plot_family, read_family

    try:
        rows = read_family(source)
    except UnicodeDecodeError as error:
        raise ValueError(f"FILE {file!r} is not a text table: {error}") from None
    columns = list(rows.columns)
    for flag, column in (("--y", y), ("--parameter", parameter)):
        if column is not None and column not in columns:
            raise ValueError(f"{flag} {column!r} is not a column of FILE {file!r} (columns: {', '.join(columns)})")
    _write(plot_family(rows, parameter=parameter, y=y, eigenvalues=not no_eigenvalues), path, given)


def _fixed_axes(at: list[str]) -> dict:
    fixed = {}
    for item in at:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--at {item!r}: expected name=value")
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"--at {item!r}: value {value!r} is not a number") from None
        if not math.isfinite(number):
            raise ValueError(f"--at {item!r}: value must be a finite number, got {value!r}")
        fixed[name.strip()] = number
    return fixed


def _open_store(store: str):
    """The sweep store through the verifying reader (``segslip.sweep.open_store``): a
    store that is unfinished, damaged or not segslip's is refused in one line, never
    drawn with uncomputed or wrong cells."""
    from ..sweep import open_store

    path = Path(store)
    if not path.exists():
        raise ValueError(f"STORE {store!r} does not exist")
    return open_store(path)


@with_options(*_FIGURE)
def plot_sweep_command(
    given,
    store: Annotated[str, typer.Argument(metavar="STORE", help="A sweep store (Zarr).")],
    variable: Annotated[str, typer.Argument(metavar="VARIABLE", help="Variable to map, e.g. cost_of_locomotion.")],
    at: Annotated[Optional[list[str]], typer.Option("--at", metavar="NAME=VALUE",
                                                    help="Fix another axis: name=value (nearest grid value), "
                                                         "repeatable.")] = None,
    x: Annotated[Optional[str], typer.Option("--x", help="Axis along x (default: the first free axis).")] = None,
    y: Annotated[Optional[str], typer.Option("--y", help="Axis along y (default: the second free axis).")] = None,
    contour: Annotated[bool, typer.Option("--contour", help="Filled contours instead of a heat map.")] = False,
    optimum: Annotated[str, typer.Option("--optimum", metavar="[" + "|".join(_OPTIMA) + "]",
                                         help="Mark the optimum: auto (max for mobility, else min), min, max or "
                                              "none.")] = "auto",
    cmap: Annotated[str, typer.Option("--cmap", metavar="[viridis|cividis]", help="Colour map.")] = "viridis",
    out: SweepOut = "sweep.png",
) -> None:
    """Heat map or contours of a sweep variable over two axes (others fixed by --at),
    failures in their own colour, the optimum marked.

    \f
    Parameters
    ----------
    given : Given
        Figure options.
    store, variable : str
        The store and the variable mapped.
    at, x, y, contour, optimum, cmap
        What is drawn.
    out : str
        The image to write.

    Examples
    --------
    ``segslip plot sweep sweep.zarr cost_of_locomotion --at speed=1.6 --out map.png``
    """
    path = check_output_file("--out", out, _IMAGE_SUFFIXES)
    if cmap not in _CMAPS:
        raise ValueError(f"--cmap must be viridis or cividis (colour-blind safe), got {cmap!r}")
    if optimum not in _OPTIMA:
        raise ValueError(f"--optimum must be auto, min, max or none, got {optimum!r}")
    fixed = _fixed_axes(at or [])
    _agg()
    from ..plots import plot_sweep

    dataset = _open_store(store)
    for flag, axis in (("--x", x), ("--y", y)):
        if axis is not None and axis not in dataset.dims:
            axes = ", ".join(map(str, dataset.dims))
            raise ValueError(f"{flag} {axis!r} is not an axis of STORE {store!r} (axes: {axes})")
    fig = plot_sweep(dataset, variable, x=x, y=y, at=fixed, kind="contour" if contour else "heatmap",
                     optimum=None if optimum == "none" else optimum, cmap=cmap)
    _write(fig, path, given)


@with_options(*LEG, *GROUND, "height", "speed", "touchdown_angle", "strides", "frames_per_stride", "fps",
              "deflection_scale", "dpi", defaults={"dpi": ANIMATION_DPI})
def animate_command(given, knee_side: KneeSideOpt = "forward",
                    out: AnimationOut = "gait.gif") -> None:
    """Stick-figure animation of several strides: thigh, shank and spring drawn.
    Without --touchdown-angle: the periodic gait at --speed and --height.

    \f
    Parameters
    ----------
    given : Given
        Leg, ground, apex and animation options.
    knee_side : str
        forward or backward.
    out : str
        The animation to write.

    Examples
    --------
    ``segslip animate --strides 2 --out run.gif``
    """
    path = check_output_file("--out", out, _ANIMATION_SUFFIXES)
    _check_knee_side(knee_side)
    _agg()
    from ..plots import animate

    leg, result = _gait_stride(given)
    animate(leg, result, path, strides=given.get("strides"), frames_per_stride=given.get("frames_per_stride"),
            fps=given.get("fps"), deflection_scale=given.get("deflection_scale"), knee_side=knee_side,
            dpi=given.values.get("dpi", ANIMATION_DPI))
    typer.echo(str(path))


def register(app: typer.Typer) -> None:
    """Add ``plot gait|legs|family|sweep`` and ``animate`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    plot_app = command_group("Figures: gaits, leg force laws, families, sweep maps.")
    add_command(plot_app, "gait", plot_gait_command)
    add_command(plot_app, "legs", plot_legs_command)
    add_command(plot_app, "family", plot_family_command)
    add_command(plot_app, "sweep", plot_sweep_command)
    app.add_typer(plot_app, name="plot")
    add_command(app, "animate", animate_command)
