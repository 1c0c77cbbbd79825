"""Pictures of a clicked design, drawn by ``segslip.plots`` (matplotlib, Agg) as bytes the
page shows on a pinned design's card: the gait figure (hip path with the leg at
touchdown, mid-stance and liftoff; force, knee angle and knee torque over the stride);
and the data of the gait figure and of an animation of a few strides for Bokeh in the
browser (``gait_view_data``, ``animation_view_data``), which the page draws: sending a
few hundred numbers takes milliseconds where rendering the PNG took about half a second
and a GIF of the strides several seconds."""

from __future__ import annotations

import io
import math

import numpy as np

from ._design import DesignResult

GAIT_SIZE = (7.0, 4.6)  # inches: fills the gait column at 96 dpi without rescaling
ANIMATION_STRIDES = 3


def _agg() -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)


def gait_png(result: DesignResult, *, dpi: int = 96) -> bytes:
    """The gait figure of a design with a gait (``segslip.plots.plot_gait``) as PNG bytes.

    Examples
    --------
    >>> from segslip.explore import DesignControls, solve_design
    >>> gait_png(solve_design(DesignControls(), 1.0, 110.0))[:4]
    b'\\x89PNG'
    """
    _agg()
    import matplotlib.pyplot as plt

    from ..plots import plot_gait

    if not result.ok:
        raise ValueError(f"no gait to draw: {result.reason}")
    title = f"{result.label}: touchdown {result.numbers['touchdown_angle_deg']:.3f} deg"
    fig = plot_gait(result.leg, result.stride, title=title)
    fig.set_size_inches(*GAIT_SIZE)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    return buffer.getvalue()


def _broken(*polylines) -> tuple[list[float], list[float]]:
    """Polylines ((n, 2) arrays) as one x list and one y list, NaN between them (a Bokeh
    line is broken at a NaN), so a frame's leg is one glyph."""
    xs: list[float] = []
    ys: list[float] = []
    for line in polylines:
        if xs:
            xs.append(math.nan)
            ys.append(math.nan)
        xs.extend(float(v) for v in line[:, 0])
        ys.extend(float(v) for v in line[:, 1])
    return xs, ys


def _leg_lines(leg, hip, foot) -> tuple[tuple[list, list], tuple[list, list], tuple[float, float]]:
    """The leg from hip to foot as drawn by ``segslip.plots.leg_drawing``: the bars (thigh
    and shank), the spring, and the knee point."""
    from ..plots import leg_drawing

    parts = leg_drawing(leg, hip, foot)
    bars = [parts[name] for name in ("thigh", "shank", "leg") if name in parts]
    knee = parts["knee"][0] if "knee" in parts else np.asarray(hip, float)
    return _broken(*bars), _broken(parts["spring"]), (float(knee[0]), float(knee[1]))


def gait_view_data(result: DesignResult) -> dict[str, dict[str, list]]:
    """The data of the page's gait view (drawn by Bokeh in the browser, as
    ``segslip.plots.plot_gait`` draws it): the hip path and its stance part, the leg at
    touchdown, mid-stance and liftoff, and leg force, knee angle and knee torque over the
    stride. Keys: the view's sources (``path``, ``stance``, ``legs``, ``labels``,
    ``series``) and ``stance_span`` (touchdown and liftoff times).

    Examples
    --------
    >>> from segslip.explore import DesignControls, solve_design
    >>> view = gait_view_data(solve_design(DesignControls(), 1.0, 110.0))
    >>> sorted(view), len(view["legs"]["xs"])
    (['labels', 'legs', 'path', 'series', 'stance', 'stance_span'], 6)
    """
    from ..plots import stance_instants

    if not result.ok:
        raise ValueError(f"no gait to draw: {result.reason}")
    trajectory = result.stride.trajectory
    t = np.asarray(trajectory["t"], float)
    x, y = np.asarray(trajectory["x"], float), np.asarray(trajectory["y"], float)
    stance = np.asarray(trajectory["stance"], bool)
    legs: dict[str, list] = {"xs": [], "ys": [], "color": [], "width": []}
    labels: dict[str, list] = {"x": [], "y": [], "text": []}
    shades = {"touchdown": "#8c8c8c", "mid-stance": "#262626", "liftoff": "#8c8c8c"}
    for name, index in stance_instants(trajectory).items():
        hip = np.array([x[index], y[index]])
        bars, spring, _ = _leg_lines(result.leg, hip, np.array([float(trajectory["foot_x"][index]), 0.0]))
        legs["xs"] += [bars[0], spring[0]]
        legs["ys"] += [bars[1], spring[1]]
        legs["color"] += [shades[name], "#ff7f0e"]
        legs["width"] += [2.4, 1.0]
        labels["x"].append(float(hip[0]))
        labels["y"].append(float(hip[1]) + 0.04)
        labels["text"].append(name)
    knee = trajectory.get("knee_angle_deg", trajectory["leg_length"])
    return {"path": {"x": x.tolist(), "y": y.tolist()},
            "stance": {"x": np.where(stance, x, np.nan).tolist(), "y": np.where(stance, y, np.nan).tolist()},
            "legs": legs, "labels": labels,
            "series": {"t": t.tolist(), "force": np.asarray(trajectory["leg_force"], float).tolist(),
                       "knee": np.asarray(knee, float).tolist(),
                       "torque": np.asarray(trajectory["knee_torque"], float).tolist()},
            "stance_span": (float(t[stance][0]), float(t[stance][-1]))}


def animation_view_data(result: DesignResult, *, strides: int = ANIMATION_STRIDES,
                        frames_per_stride: int = 40) -> dict[str, list]:
    """Every frame of the page's animation (``segslip.plots.animation_frames``, the leg
    as ``segslip.plots.animate`` draws it), one row per frame: the leg's bars and
    spring as broken lines, the hip and the knee. The browser plays them itself (25
    frames a second), so an animation costs the server one computation of its frames.

    Examples
    --------
    >>> from segslip.explore import DesignControls, solve_design
    >>> frames = animation_view_data(solve_design(DesignControls(), 1.0, 110.0))
    >>> len(frames["t"]), sorted(frames)[:3]
    (120, ['bars_x', 'bars_y', 'hip_x'])
    """
    from ..plots import animation_frames

    if not result.ok:
        raise ValueError(f"no gait to animate: {result.reason}")
    frames = animation_frames(result.stride, strides=strides, frames_per_stride=frames_per_stride)
    out: dict[str, list] = {key: [] for key in ("t", "bars_x", "bars_y", "spring_x", "spring_y", "hip_x", "hip_y",
                                                "knee_x", "knee_y")}
    for i in range(frames["t"].size):
        hip = np.array([frames["x"][i], frames["y"][i]])
        angle = float(frames["leg_angle"][i])
        # in flight the foot is a rest length from the hip at the swing angle (as animate draws it)
        foot = (np.array([frames["foot_x"][i], 0.0]) if frames["stance"][i]
                else hip + np.array([math.sin(angle), -math.cos(angle)]))
        bars, spring, knee = _leg_lines(result.leg, hip, foot)
        out["t"].append(float(frames["t"][i]))
        out["bars_x"].append(bars[0])
        out["bars_y"].append(bars[1])
        out["spring_x"].append(spring[0])
        out["spring_y"].append(spring[1])
        out["hip_x"].append(float(hip[0]))
        out["hip_y"].append(float(hip[1]))
        out["knee_x"].append(knee[0])
        out["knee_y"].append(knee[1])
    return out
