"""The shared look of every segslip figure: palette, rc style, axis labels, figure
creation and saving, and the size limits checked before anything is drawn.

matplotlib is imported inside the functions, so ``import segslip.plots`` never imports
it; figures are built on ``matplotlib.figure.Figure`` directly (no pyplot), so no window
ever opens and no GUI backend is needed.

Units on every axis are the model's dimensionless units (docs/model.md "Units"):
lengths in the free leg length ``l0``, time in ``sqrt(l0/g)``, force in body weight
``m g``, torque in ``m g l0``, angles in degrees. Colour maps are viridis/cividis; lines
use the Okabe-Ito colour-blind-safe palette; failed cells of a sweep get their own grey.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import numpy as np

from ..model.files import written_whole

#: Okabe-Ito palette (colour-blind safe), in the order lines are drawn
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
STABLE_COLOR = "#0072B2"
UNSTABLE_COLOR = "#D55E00"
FAILURE_COLOR = "#c8c8c8"  # outside viridis/cividis in hue and lightness at both ends
KNEE_SIDES = ("forward", "backward")

#: Size limits of figures and animations, checked before any allocation. They keep a
#: mistyped option (``--dpi 5000``, ``--strides 200``) from running for minutes or
#: exhausting memory; raise one by assigning to this dict, e.g.
#: ``segslip.plots.LIMITS["frames"] = 5000``.
LIMITS = {
    "strides": 50,             # strides of one animation
    "frames_per_stride": 500,  # frames of one stride
    "frames": 2000,            # strides x frames_per_stride
    "pixels": 40_000_000,      # width x height of one image or frame, in pixels (dpi x inches)
}

RC_STYLE = {
    "font.size": 9,
    "axes.labelsize": 9,
    "axes.titlesize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "lines.linewidth": 1.4,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "savefig.dpi": 150,
    "image.cmap": "viridis",
}

#: axis labels of sweep coordinates and variables (name -> label with units)
LABELS = {
    "segment_ratio": r"segment ratio $\lambda = l_1/l_2$ [-]",
    "knee_angle": r"rest knee angle $\varphi_0$ [deg]",
    "knee_angle_deg": r"knee angle $\varphi$ [deg]",
    "p1": r"thigh attachment $p_1$ [-]",
    "p2": r"shank attachment $p_2$ [-]",
    "stiffness": r"relative stiffness $r$ [mg/l0]",
    "speed": r"apex speed [$\sqrt{g l_0}$]",
    "apex_speed": r"apex speed [$\sqrt{g l_0}$]",
    "height": r"apex height [l0]",
    "apex_height": r"apex height [l0]",
    "energy": r"energy [m g l0]",
    "damping_ratio": r"damping ratio $\zeta$ [-]",
    "zeta": r"damping ratio $\zeta$ [-]",
    "touchdown_angle_deg": r"touchdown angle $\theta_{td}$ [deg]",
    "touchdown_angle": r"touchdown angle $\theta_{td}$ [deg]",
    "cost_of_locomotion": r"cost of locomotion $e^*$ [-]",
    "eigenvalue": r"eigenvalue of the return map [-]",
    "mobility": r"mobility $\omega$ [-]",
    "performance_index": r"performance index PI [-]",
    "peak_force": r"peak force [mg]",
    "stride_length": r"stride length [l0]",
    "leg_loss": r"leg loss [m g l0]",
    "ground_loss": r"ground loss [m g l0]",
    # the internal loads (docs/model.md "Internal forces"): peaks of |value| over the stance
    "peak_knee_torque": r"peak knee torque $|\tau|_{max}$ [m g l0]",
    "peak_thigh_axial": r"peak thigh axial force [m g]",
    "peak_shank_axial": r"peak shank axial force [m g]",
    "peak_leg_force": r"peak leg force [m g]",
}


def label(name: str, attrs: Mapping | None = None) -> str:
    """The axis label of a variable or coordinate: ``LABELS``, else its attributes.

    Parameters
    ----------
    name : str
        Variable or coordinate name.
    attrs : mapping, optional
        Its attributes (``long_name``, ``units``), used when ``name`` is not in ``LABELS``.

    Returns
    -------
    str
        The label with its unit in brackets.

    Examples
    --------
    >>> label("knee_angle")
    'rest knee angle $\\\\varphi_0$ [deg]'
    >>> label("thing", {"long_name": "a thing", "units": "l0"})
    'a thing [l0]'
    """
    attrs = attrs or {}
    if name in LABELS:
        return LABELS[name]
    long_name = attrs.get("long_name", name.replace("_", " "))
    units = attrs.get("units")
    return f"{long_name} [{units}]" if units else long_name


def style():
    """A context manager applying segslip's rc style (``RC_STYLE``).

    Returns
    -------
    contextlib.AbstractContextManager
        ``matplotlib.rc_context(RC_STYLE)``.
    """
    import matplotlib

    return matplotlib.rc_context(RC_STYLE)


def check_limit(name: str, value: float, typed: str | None = None) -> None:
    """Refuse ``value`` above ``LIMITS[name]`` with a ValueError naming the parameter,
    the limit and how to raise it.

    Parameters
    ----------
    name : str
        Key of ``LIMITS``.
    value : float
        The requested amount.
    typed : str, optional
        What the caller typed (a parameter or an expression of parameters).

    Examples
    --------
    >>> check_limit("strides", 3)
    >>> check_limit("strides", 500)
    Traceback (most recent call last):
        ...
    ValueError: strides = 500 exceeds the limit of 50 strides (raise segslip.plots.LIMITS['strides'] to allow more)
    """
    limit = LIMITS[name]
    if value > limit:
        shown = f"{value:.4g}" if isinstance(value, float) else str(value)
        raise ValueError(f"{typed or name} = {shown} exceeds the limit of {limit:,} {name.replace('_', ' ')} "
                         f"(raise segslip.plots.LIMITS[{name!r}] to allow more)")


def check_pixels(size_inches, dpi: float) -> None:
    """Refuse a figure of more than ``LIMITS["pixels"]`` pixels (width x height x dpi^2),
    and a non-positive or non-finite size or dpi, before anything is rendered.

    Parameters
    ----------
    size_inches : (float, float)
        Figure width and height [in].
    dpi : float
        Pixels per inch.
    """
    width, height = (float(v) for v in size_inches)
    if not (math.isfinite(dpi) and dpi > 0):
        raise ValueError(f"dpi must be a finite number > 0, got {dpi!r}")
    if not (math.isfinite(width) and math.isfinite(height) and width > 0 and height > 0):
        raise ValueError(f"figure size must be finite and > 0 inches, got {width:g} x {height:g}")
    pixels = round(width * dpi) * round(height * dpi)
    check_limit("pixels", pixels, f"pixels = width x height x dpi^2 = {width:g} in x {height:g} in x {dpi:g}^2")


def new_figure(figsize: tuple[float, float]):
    """A constrained-layout ``matplotlib.figure.Figure`` (no pyplot, no window).

    Parameters
    ----------
    figsize : (float, float)
        Width and height [in].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def save(fig, path, *, dpi: int = 150) -> Path:
    """Save a figure at a fixed pixel size (figure size x dpi; no tight cropping).

    The pixel count is checked against ``LIMITS["pixels"]`` before rendering. A PNG is
    drawn once (``save_all``), not laid out in a draw of its own first.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or Path
        Output file; the suffix picks the format (.png, .pdf, .svg).
    dpi : int
        Pixels per inch.

    Returns
    -------
    Path
        ``path``.
    """
    return save_all(fig, [path], dpi=dpi)[0]


def save_all(fig, paths, *, dpi: int = 150) -> list[Path]:
    """Save one figure to several files (e.g. .png and .pdf) with one layout.

    ``Figure.savefig`` draws a figure with a layout engine twice: once without output
    to lay it out, then again to write the file, and does both again for every format.
    Here a first PNG is drawn once by Agg, the constrained layout running inside that
    draw as it does on screen, and written from the canvas's buffer as ``savefig``
    writes it (the same pixels); the layout engine is then switched off, so each later
    file is drawn once at the positions already found (figure fractions and points:
    the same in every format, where ``savefig`` alone would lay a PDF out again from
    text extents at 72 dpi, equal up to rounding), and switched back on at the end.
    ``benchmarks/bench_figures.py`` measures the saving.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    paths : sequence of str or Path
        Output files; each suffix picks its format (.png, .pdf, .svg).
    dpi : int
        Pixels per inch (of the PNG, and of any rasterised artist in a vector file).

    Returns
    -------
    list of Path
        ``paths``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> fig = new_figure((2.0, 1.0))
    >>> _ = fig.subplots().plot([0, 1], [1, 0])
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     files = save_all(fig, [pathlib.Path(folder) / "a.png", pathlib.Path(folder) / "a.pdf"], dpi=100)
    ...     [(p.name, p.stat().st_size > 0) for p in files]
    [('a.png', True), ('a.pdf', True)]
    """
    check_pixels(fig.get_size_inches(), dpi)
    paths = [Path(p) for p in paths]
    _agg_canvas(fig)
    engine = fig.get_layout_engine()
    try:
        for index, path in enumerate(paths):
            with written_whole(path) as tmp:  # a failed write (a full disk) leaves no truncated figure
                if index == 0 and _one_draw_png(fig, path):
                    _write_png(fig, tmp, dpi)
                else:
                    fig.savefig(tmp, dpi=dpi)
            if index == 0 and engine is not None:
                _without_layout_engine(fig)
    finally:
        if engine is not None and fig.get_layout_engine() is not engine:
            fig.set_layout_engine(engine)
    return paths


def _agg_canvas(fig):
    """The figure's canvas, an Agg one when it had none that can draw."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if fig.canvas is None or type(fig.canvas).__name__ == "FigureCanvasBase":
        FigureCanvasAgg(fig)
    return fig.canvas


def _one_draw_png(fig, path: Path) -> bool:
    """Whether ``path`` can be written from one Agg draw exactly as ``savefig`` would
    write it: a PNG, an Agg canvas, and no savefig setting that changes the draw."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    rc = matplotlib.rcParams
    return (path.suffix.lower() == ".png" and isinstance(fig.canvas, FigureCanvasAgg)
            and rc["savefig.facecolor"] == "auto" and rc["savefig.edgecolor"] == "auto"
            and not rc["savefig.transparent"] and rc["savefig.bbox"] in (None, "standard"))


def _write_png(fig, path: Path, dpi: float) -> None:
    """One Agg draw at ``dpi`` (the layout engine runs inside it), written as
    ``FigureCanvasAgg.print_png`` writes its buffer."""
    import matplotlib.image

    canvas, figure_dpi = fig.canvas, fig.dpi
    fig.dpi = dpi
    canvas._is_saving = True  # as savefig marks it (``canvas.is_saving()``): animated artists are drawn too
    try:
        canvas.draw()
        matplotlib.image.imsave(path, canvas.buffer_rgba(), format="png", origin="upper", dpi=dpi)
    finally:
        canvas._is_saving = False
        fig.dpi = figure_dpi


def _without_layout_engine(fig) -> None:
    """Remove the figure's layout engine, keeping the positions it found.
    (``set_layout_engine("none")`` leaves a placeholder engine, for which ``savefig``
    still draws the figure once without output before drawing it for the file.)"""
    import matplotlib

    with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
        fig.set_layout_engine(None)


def flatten_axes(axes, counts: tuple[int, ...], what: str) -> list:
    """The given Axes as a flat list, refused unless their number is one of ``counts``."""

    flat = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(flat) not in counts:
        allowed = " or ".join(str(c) for c in counts)
        raise ValueError(f"axes must be {allowed} Axes for {what}, got {len(flat)}")
    return flat
