"""Figures: gaits, legs, families, sweeps and stick-figure animations.

Every function returns the matplotlib ``Figure`` it drew on and accepts an optional
Axes (or a sequence of Axes) to draw into. matplotlib is imported inside the functions,
so ``import segslip`` never imports it; figures are built on ``matplotlib.figure.Figure``
directly (no pyplot), so no window ever opens and no GUI backend is needed.

Units on every axis are the model's dimensionless units (docs/model.md "Units"): lengths in
the free leg length ``l0``, time in ``sqrt(l0/g)``, force in body weight ``m g``,
torque in ``m g l0``, angles in degrees. Colour maps are viridis/cividis; lines use the
Okabe-Ito colour-blind-safe palette; failed cells of a sweep get their own grey.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

#: Okabe-Ito palette (colour-blind safe), in the order lines are drawn
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
STABLE_COLOR = "#0072B2"
UNSTABLE_COLOR = "#D55E00"
FAILURE_COLOR = "#c8c8c8"  # outside viridis/cividis in hue and lightness at both ends
KNEE_SIDES = ("forward", "backward")

_STYLE = {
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
}

#: variables whose best value is the largest one (all others: the smallest)
MAXIMISED = ("mobility",)


def _label(name: str, attrs: Mapping | None = None) -> str:
    attrs = attrs or {}
    if name in LABELS:
        return LABELS[name]
    long_name = attrs.get("long_name", name.replace("_", " "))
    units = attrs.get("units")
    return f"{long_name} [{units}]" if units else long_name


def style():
    import matplotlib

    return matplotlib.rc_context(_STYLE)


def new_figure(figsize: tuple[float, float]):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


# ---------------------------------------------------------------------------
# geometry of the leg drawing
# ---------------------------------------------------------------------------

def knee_position(hip, foot, thigh: float, shank: float, side: str = "forward") -> np.ndarray:
    """The knee of a two-segment leg from hip to foot (docs/model.md "Legs" 2 geometry).

    The knee lies where the circle of radius ``thigh`` about the hip meets the circle of
    radius ``shank`` about the foot. Of the two intersections, ``side="forward"`` takes
    the one ahead of the hip-foot line in the running direction (+x), as in the paper's
    Fig. 1; ``"backward"`` the other. ``hip`` and ``foot`` are (..., 2) arrays."""
    if side not in KNEE_SIDES:
        raise ValueError(f"knee side must be one of {KNEE_SIDES}, got {side!r}")
    hip = np.asarray(hip, dtype=float)
    foot = np.asarray(foot, dtype=float)
    along = foot - hip
    distance = np.linalg.norm(along, axis=-1, keepdims=True)
    unit = along / distance
    # distance from the hip, along hip->foot, to the chord through both intersections
    to_chord = (thigh**2 - shank**2 + distance**2) / (2.0 * distance)
    # clip: at full extension rounding can make the radicand slightly negative
    half_chord = np.sqrt(np.clip(thigh**2 - to_chord**2, 0.0, None))
    normal = np.stack([-unit[..., 1], unit[..., 0]], axis=-1)  # unit rotated +90 deg
    # "forward" is +x whichever way the leg points: flip normals that point backwards
    normal = normal * np.where(normal[..., 0:1] < 0.0, -1.0, 1.0)
    sign = 1.0 if side == "forward" else -1.0
    return hip + unit * to_chord + sign * normal * half_chord


def _zigzag(start, end, coils: int = 6, width: float = 0.035) -> np.ndarray:
    """A spring symbol from ``start`` to ``end`` (straight leads, zigzag middle)."""
    start = np.asarray(start, float)
    end = np.asarray(end, float)
    along = end - start
    length = float(np.hypot(*along))
    if length == 0.0:
        return np.array([start, end])
    unit = along / length
    normal = np.array([-unit[1], unit[0]])
    fractions = np.concatenate([[0.0, 0.15], np.linspace(0.15, 0.85, 2 * coils + 1)[1:-1], [0.85, 1.0]])
    offsets = np.zeros_like(fractions)
    offsets[2:-2] = width * np.where(np.arange(fractions.size - 4) % 2 == 0, 1.0, -1.0)
    return start + np.outer(fractions * length, unit) + np.outer(offsets, normal)


def leg_drawing(leg, hip, foot, side: str = "forward") -> dict[str, np.ndarray]:
    """Polylines of the leg from ``hip`` to ``foot`` (each an (n, 2) array).

    Keys: ``thigh`` and ``shank`` (knee legs; ``leg`` for the straight leg), ``knee``
    (a point), ``spring`` (the spring symbol: along the straight leg; between the
    attachment points ``p1 l1`` up the thigh and ``p2 l2`` down the shank from the knee
    for the linear knee leg; a coil about the knee for the rotational knee leg)."""
    hip = np.asarray(hip, float)
    foot = np.asarray(foot, float)
    segments = leg.segment_lengths
    if segments is None:
        middle = hip + 0.25 * (foot - hip), hip + 0.75 * (foot - hip)
        return {"leg": np.array([hip, foot]), "spring": _zigzag(*middle)}
    thigh, shank = segments
    knee = knee_position(hip, foot, thigh, shank, side)
    out = {"thigh": np.array([hip, knee]), "shank": np.array([knee, foot]), "knee": knee[None, :]}
    if hasattr(leg, "attachment_lengths"):
        a, c = leg.attachment_lengths
        on_thigh = knee + (hip - knee) * (a / thigh)
        on_shank = knee + (foot - knee) * (c / shank)
        out["spring"] = _zigzag(on_thigh, on_shank, coils=5, width=0.025)
    else:
        turns = np.linspace(0.0, 4.0 * math.pi, 80)
        radius = 0.012 + 0.006 * turns / (2.0 * math.pi)
        out["spring"] = knee + np.stack([radius * np.cos(turns), radius * np.sin(turns)], axis=-1)
    return out


def _draw_leg(ax, leg, hip, foot, side, color="0.15", alpha=1.0, spring_color=PALETTE[1], gid=None):
    parts = leg_drawing(leg, hip, foot, side)
    artists = []
    for name in ("leg", "thigh", "shank"):
        if name in parts:
            (line,) = ax.plot(*parts[name].T, color=color, lw=2.4, alpha=alpha, solid_capstyle="round",
                              zorder=3)
            line.set_gid(f"{gid}:{name}" if gid else name)
            artists.append(line)
    (spring,) = ax.plot(*parts["spring"].T, color=spring_color, lw=1.0, alpha=alpha, zorder=4)
    spring.set_gid(f"{gid}:spring" if gid else "spring")
    artists.append(spring)
    if "knee" in parts:
        (knee,) = ax.plot(*parts["knee"].T, "o", color=color, ms=3.5, alpha=alpha, zorder=5)
        knee.set_gid(f"{gid}:knee" if gid else "knee")
        artists.append(knee)
    (hip_dot,) = ax.plot([hip[0]], [hip[1]], "o", color=color, ms=6, alpha=alpha, zorder=5)
    hip_dot.set_gid(f"{gid}:hip" if gid else "hip")
    artists.append(hip_dot)
    return artists


# ---------------------------------------------------------------------------
# gait
# ---------------------------------------------------------------------------

def _check_trajectory(result) -> dict:
    trajectory = getattr(result, "trajectory", None)
    if trajectory is None:
        raise ValueError("result has no trajectory: call segslip.stride(..., trajectory=True)")
    if not np.any(trajectory["stance"]):
        raise ValueError(f"result has no stance phase to draw (status {result.status})")
    return trajectory


def stance_instants(trajectory: Mapping) -> dict[str, int]:
    """Sample indices of touchdown, mid-stance (hip above the foot) and liftoff."""
    stance = np.flatnonzero(np.asarray(trajectory["stance"]))
    x = np.asarray(trajectory["x"])[stance]
    foot = np.asarray(trajectory["foot_x"])[stance]
    return {"touchdown": int(stance[0]), "mid-stance": int(stance[np.argmin(np.abs(x - foot))]),
            "liftoff": int(stance[-1])}


def _leg_angle_foot(trajectory: Mapping, index: int) -> np.ndarray:
    return np.array([float(trajectory["foot_x"][index]), 0.0])


def plot_gait(leg, result, *, axes=None, knee_side: str = "forward", title: str | None = None):
    """One stride: hip path with the leg at touchdown, mid-stance and liftoff; leg force,
    knee angle and knee torque against time (docs/model.md "Bodies and phases").

    ``result`` is a ``StrideResult`` computed with ``trajectory=True``. ``axes``: None (a
    new 7 x 5 in figure), one Axes (the hip path only) or four Axes (path, force, knee
    angle, torque). Lines carry gids ``hip_path``, ``leg_force``, ``knee_angle``,
    ``knee_torque``, ``leg_length`` so their data can be read back."""
    trajectory = _check_trajectory(result)
    with style():
        if axes is None:
            fig = new_figure((7.0, 5.0))
            grid = fig.add_gridspec(2, 3, height_ratios=[1.25, 1.0])
            path_ax = fig.add_subplot(grid[0, :])
            time_axes = [fig.add_subplot(grid[1, i]) for i in range(3)]
        else:
            flat = list(np.ravel(np.asarray(axes, dtype=object)))
            path_ax, time_axes = flat[0], flat[1:4]
            if len(flat) not in (1, 4):
                raise ValueError(f"axes must be one Axes or four, got {len(flat)}")
            fig = path_ax.figure
        t = np.asarray(trajectory["t"])
        x = np.asarray(trajectory["x"])
        y = np.asarray(trajectory["y"])
        stance = np.asarray(trajectory["stance"], bool)
        (path,) = path_ax.plot(x, y, color=PALETTE[0], lw=1.2, label="hip path")
        path.set_gid("hip_path")
        stance_x = np.where(stance, x, np.nan)
        (stance_line,) = path_ax.plot(stance_x, np.where(stance, y, np.nan), color=PALETTE[0], lw=2.6,
                                      label="stance")
        stance_line.set_gid("hip_path_stance")
        shades = {"touchdown": 0.55, "mid-stance": 0.15, "liftoff": 0.55}
        for name, index in stance_instants(trajectory).items():
            hip = np.array([x[index], y[index]])
            _draw_leg(path_ax, leg, hip, _leg_angle_foot(trajectory, index), knee_side,
                      color=str(shades[name]), gid=f"leg_{name}")
            path_ax.annotate(name, hip, xytext=(0, 7), textcoords="offset points", ha="center", fontsize=7)
        low = min(float(np.min(x)), float(trajectory["foot_x"][0])) - 0.15
        high = float(np.max(x)) + 0.15
        path_ax.axhline(0.0, color="0.3", lw=0.8)
        path_ax.fill_between([low, high], [-0.06, -0.06], [0.0, 0.0], color="0.85", lw=0)
        path_ax.set_xlim(low, high)
        path_ax.set_ylim(-0.06, float(np.max(y)) + 0.12)
        path_ax.set_aspect("equal")
        path_ax.set_xlabel("x [l0]")
        path_ax.set_ylabel("y [l0]")
        path_ax.legend(loc="lower right", frameon=False)
        if title is None:
            inputs = result.inputs
            title = (f"{leg.kind} leg, touchdown angle {inputs['touchdown_angle_deg']:.3g} deg, apex "
                     f"{inputs['height']:.3g} l0 at {inputs['speed']:.3g} sqrt(g l0)")
        path_ax.set_title(title)
        if time_axes:
            force_ax, knee_ax, torque_ax = time_axes
            t_touchdown, t_liftoff = t[stance][0], t[stance][-1]
            for ax in time_axes:
                ax.axvspan(t_touchdown, t_liftoff, color="0.92", lw=0, zorder=0)
                ax.set_xlabel(r"t [$\sqrt{l_0/g}$]")
            (force,) = force_ax.plot(t, trajectory["leg_force"], color=PALETTE[0])
            force.set_gid("leg_force")
            force_ax.set_ylabel("leg force F [mg]")
            if "knee_angle_deg" in trajectory:
                (knee,) = knee_ax.plot(t, trajectory["knee_angle_deg"], color=PALETTE[2])
                knee.set_gid("knee_angle")
                knee_ax.set_ylabel(r"knee angle $\varphi$ [deg]")
            else:  # a straight leg has no knee: show what it does instead
                (length,) = knee_ax.plot(t, trajectory["leg_length"], color=PALETTE[2])
                length.set_gid("leg_length")
                knee_ax.set_ylabel("leg length l [l0] (no knee)")
            (torque,) = torque_ax.plot(t, trajectory["knee_torque"], color=PALETTE[1])
            torque.set_gid("knee_torque")
            torque_ax.set_ylabel(r"knee torque $\tau$ [m g l0]")
    return fig


# ---------------------------------------------------------------------------
# legs
# ---------------------------------------------------------------------------

def _leg_label(leg) -> str:
    if leg.segment_lengths is None:
        return f"straight, r = {leg.stiffness:g}"
    text = (f"{leg.kind.replace('-', ' ')}, $\\lambda$ = {leg.segment_ratio:g}, "
            f"$\\varphi_0$ = {leg.knee_angle:g} deg")
    if hasattr(leg, "attachment"):
        text += f", $p_1, p_2$ = {leg.attachment[0]:g}, {leg.attachment[1]:g}"
    return text


def plot_legs(legs: Sequence, labels: Sequence[str] | None = None, *, axes=None, num: int = 300):
    """Force-length and stiffness-length curves of several leg designs (docs/model.md "Legs").

    Each leg's curves run over ``force_length_curve`` (from its shortest feasible length,
    or 0.3, to the free length 1). ``axes``: None (new figure), one Axes (force only) or
    two (force, stiffness). Lines carry gids ``force:<i>`` and ``stiffness:<i>``."""
    legs = list(legs)
    if not legs:
        raise ValueError("plot_legs needs at least one leg")
    labels = [_leg_label(leg) for leg in legs] if labels is None else list(labels)
    if len(labels) != len(legs):
        raise ValueError(f"labels: {len(labels)} given for {len(legs)} legs")
    styles = ("-", "--", "-.", ":")
    with style():
        if axes is None:
            fig = new_figure((7.0, 3.6))
            force_ax, stiff_ax = fig.subplots(1, 2)
        else:
            flat = list(np.ravel(np.asarray(axes, dtype=object)))
            if len(flat) not in (1, 2):
                raise ValueError(f"axes must be one Axes or two, got {len(flat)}")
            force_ax, stiff_ax = flat[0], (flat[1] if len(flat) == 2 else None)
            fig = force_ax.figure
        stiff_top = 0.0
        for i, (leg, label) in enumerate(zip(legs, labels)):
            lengths, forces = leg.force_length_curve(num)
            color, line_style = PALETTE[i % len(PALETTE)], styles[i % len(styles)]
            (line,) = force_ax.plot(lengths, forces, color=color, ls=line_style, label=label)
            line.set_gid(f"force:{i}")
            if stiff_ax is not None:
                stiffness = np.asarray(leg.stiffness_at(lengths))
                (line,) = stiff_ax.plot(lengths, stiffness, color=color, ls=line_style, label=label)
                line.set_gid(f"stiffness:{i}")
                # near a singular knee the stiffness diverges: frame the useful range
                cap = 4.0 * abs(float(leg.touchdown_stiffness))
                finite = stiffness[np.isfinite(stiffness)]
                stiff_top = max(stiff_top, min(cap, 1.15 * float(finite.max())) if finite.size else cap)
        force_ax.set_xlabel("leg length l [l0]")
        force_ax.set_ylabel("leg force F [mg]")
        if axes is None:
            fig.legend(*force_ax.get_legend_handles_labels(), loc="outside lower center", frameon=False,
                       ncols=1)
        else:
            force_ax.legend(frameon=False)
        if stiff_ax is not None:
            stiff_ax.set_xlabel("leg length l [l0]")
            stiff_ax.set_ylabel(r"leg stiffness $-dF/dl$ [mg/l0]")
            stiff_ax.set_ylim(bottom=min(0.0, stiff_ax.get_ylim()[0]), top=stiff_top)
    return fig


# ---------------------------------------------------------------------------
# families (bifurcation diagrams)
# ---------------------------------------------------------------------------

_FAMILY_KNOWN = {"apex_height", "apex_speed", "touchdown_angle_deg", "eigenvalue", "stable", "status", "reason",
                 "bifurcation", "marker", "event", "kind", "point_type", "special", "fold", "period_doubling",
                 "residual", "iterations", "eigenvalue_abs", "stance_time", "stride_time", "stride_length",
                 "mean_speed", "peak_force", "min_knee_angle_deg", "energy", "branch", "point", "value",
                 "cost_of_locomotion"}
_MARKER_KEYS = ("point", "bifurcation", "marker", "event", "point_type", "special", "kind")
_PARAMETER_GUESSES = ("speed", "apex_speed", "energy", "stiffness", "touchdown_angle_deg", "apex_height",
                      "height")


def _number_or_nan(value) -> float:
    if value is None:
        return math.nan
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, (int, float, np.floating, np.integer)):
        return float(value)
    text = str(value).strip()
    if text.lower() in ("", "none", "nan", "null", "-"):
        return math.nan
    try:
        return float(text)
    except ValueError:
        try:
            return complex(text.replace(" ", "")).real
        except ValueError:
            return math.nan


def _eigen_abs(value) -> float:
    if value is None:
        return math.nan
    if isinstance(value, (list, tuple)):  # several eigenvalues: the largest modulus
        return max((_eigen_abs(v) for v in value), default=math.nan)
    if isinstance(value, complex):
        return abs(value)
    text = str(value).strip()
    try:
        return abs(complex(text.replace(" ", "")))
    except ValueError:
        return math.nan


def _truthy(value) -> bool | None:
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, float)):
        return None if math.isnan(float(value)) else bool(value)
    text = str(value).strip().lower()
    if text in ("true", "1", "yes", "y", "stable"):
        return True
    if text in ("false", "0", "no", "n", "unstable"):
        return False
    return None


def family_parameter(rows: Sequence[Mapping], parameter: str | None = None) -> str:
    """The name of the varied parameter of a family: given, or guessed leniently."""
    if not rows:
        raise ValueError("the family has no rows")
    keys = list(rows[0].keys())
    if parameter is not None:
        if parameter not in keys:
            raise ValueError(f"parameter {parameter!r} is not a column of the family (columns: {keys})")
        return parameter
    for key in ("parameter", "varied", "varied_parameter"):
        if key in keys and isinstance(rows[0][key], str) and rows[0][key] in keys:
            return rows[0][key]
    # segslip.gaits.family: "parameter" names the varied parameter, "value" holds it
    if "value" in keys and "parameter" in keys:
        return "value"
    unknown = [k for k in keys if k not in _FAMILY_KNOWN and k not in ("parameter", "varied", "varied_parameter")]
    numeric = [k for k in unknown if np.isfinite(_number_or_nan(rows[0][k]))]
    varying = [k for k in numeric if len({_number_or_nan(r.get(k)) for r in rows}) > 1]
    if varying:
        return varying[0]
    for key in _PARAMETER_GUESSES:
        if key in keys and len({_number_or_nan(r.get(key)) for r in rows}) > 1:
            return key
    raise ValueError(f"cannot tell the varied parameter of the family (columns: {keys}); pass parameter=")


def family_markers(rows: Sequence[Mapping], parameter: str) -> dict[str, list[int]]:
    """Row indices of folds and period-doubling points.

    Taken from a marker column when the family has one (``bifurcation``, ``marker``,
    ``event``, ... holding "fold" / "period_doubling"; or boolean ``fold`` and
    ``period_doubling`` columns); otherwise inferred: a fold where the varied parameter
    turns back along the branch, a period doubling where the eigenvalue crosses -1."""
    folds: list[int] = []
    doublings: list[int] = []
    explicit = False
    for i, row in enumerate(rows):
        for key in _MARKER_KEYS:
            if key in row and row[key] not in (None, ""):
                text = str(row[key]).lower().replace("-", "_").replace(" ", "_")
                explicit = True
                if "fold" in text or "saddle" in text or text in ("lp", "limit_point", "turning_point"):
                    folds.append(i)
                elif "period" in text or text in ("pd", "flip"):
                    doublings.append(i)
        if _truthy(row.get("fold")):
            explicit = True
            folds.append(i)
        if _truthy(row.get("period_doubling")):
            explicit = True
            doublings.append(i)
        if "fold" in row or "period_doubling" in row:
            explicit = True
    if explicit:
        return {"fold": sorted(set(folds)), "period_doubling": sorted(set(doublings))}
    values = np.array([_number_or_nan(r.get(parameter)) for r in rows])
    steps = np.diff(values)
    for i in range(1, len(steps)):
        if np.isfinite(steps[i - 1]) and np.isfinite(steps[i]) and steps[i - 1] * steps[i] < 0:
            folds.append(i)
    # period doubling: eig + 1 changes sign; a row exactly at -1 is the point itself
    offset = np.array([_number_or_nan(r.get("eigenvalue")) for r in rows]) + 1.0
    signed = [i for i in range(len(offset)) if np.isfinite(offset[i]) and offset[i] != 0.0]
    for i, j in zip(signed, signed[1:]):
        if offset[i] * offset[j] < 0:
            between = range(i, j + 1)
            doublings.append(min(between, key=lambda k: abs(offset[k]) if np.isfinite(offset[k]) else math.inf))
    return {"fold": folds, "period_doubling": sorted(set(doublings))}


def family_stability(rows: Sequence[Mapping]) -> np.ndarray:
    """Per row: True stable, False unstable (``stable`` column, else |eigenvalue| < 1)."""
    out = []
    for row in rows:
        flag = _truthy(row.get("stable"))
        if flag is None:
            modulus = _eigen_abs(row.get("eigenvalue"))
            flag = bool(modulus < 1.0) if np.isfinite(modulus) else False
        out.append(flag)
    return np.array(out, dtype=bool)


def _runs(flags: np.ndarray, valid: np.ndarray) -> list[tuple[bool, np.ndarray]]:
    """Consecutive runs of equal stability over valid rows; neighbouring runs share
    their boundary row so the branch is drawn without gaps."""
    runs: list[tuple[bool, list[int]]] = []
    for i in range(len(flags)):
        if not valid[i]:
            runs.append((None, []))  # type: ignore[arg-type]
            continue
        if runs and runs[-1][0] == flags[i] and runs[-1][1]:
            runs[-1][1].append(i)
        else:
            if runs and runs[-1][1] and runs[-1][0] is not None:
                runs.append((bool(flags[i]), [runs[-1][1][-1], i]))
            else:
                runs.append((bool(flags[i]), [i]))
    return [(flag, np.array(indices)) for flag, indices in runs if flag is not None and indices]


def plot_family(rows: Sequence[Mapping], *, parameter: str | None = None, y: str = "apex_height",
                eigenvalues: bool = True, axes=None, title: str | None = None):
    """Bifurcation diagram of a family of fixed points (docs/model.md "Return map").

    ``rows``: a list of dicts (a family's ``to_rows()``, or a CSV/JSON read back) with the
    varied parameter, ``apex_height``, ``touchdown_angle_deg``, ``eigenvalue`` and
    ``stable``. Stable branches are solid blue, unstable dashed vermillion; folds are
    black squares, period doublings orange diamonds (see ``family_markers``). With
    ``eigenvalues`` a second panel shows the eigenvalue against the parameter, with the
    band |eig| < 1 shaded. Line gids: ``branch:stable:<k>`` / ``branch:unstable:<k>``,
    ``fold``, ``period_doubling``, ``eigenvalue``."""
    rows = [dict(r) for r in rows]
    name = family_parameter(rows, parameter)
    label_name = name
    if name == "value" and isinstance(rows[0].get("parameter"), str) and rows[0]["parameter"]:
        label_name = rows[0]["parameter"]
        label_name = "touchdown_angle_deg" if label_name == "touchdown_angle" else label_name
    if y not in rows[0]:
        raise ValueError(f"y {y!r} is not a column of the family (columns: {list(rows[0])})")
    xs = np.array([_number_or_nan(r.get(name)) for r in rows])
    ys = np.array([_number_or_nan(r.get(y)) for r in rows])
    stable = family_stability(rows)
    markers = family_markers(rows, name)
    with style():
        if axes is None:
            fig = new_figure((7.0, 3.0) if eigenvalues else (4.0, 3.0))
            if eigenvalues:
                main_ax, eig_ax = fig.subplots(1, 2)
            else:
                main_ax, eig_ax = fig.subplots(1, 1), None
        else:
            flat = list(np.ravel(np.asarray(axes, dtype=object)))
            main_ax, eig_ax = flat[0], (flat[1] if len(flat) > 1 and eigenvalues else None)
            fig = main_ax.figure
        valid = np.isfinite(xs) & np.isfinite(ys)
        seen = {True: False, False: False}
        branches = [r.get("branch") for r in rows]
        runs = []
        for branch in dict.fromkeys(branches):  # branches in order of appearance, drawn apart
            on_branch = np.array([b == branch for b in branches])
            runs += _runs(stable, valid & on_branch)
        for k, (flag, indices) in enumerate(runs):
            label = None if seen[flag] else ("stable" if flag else "unstable")
            seen[flag] = True
            (line,) = main_ax.plot(xs[indices], ys[indices], color=STABLE_COLOR if flag else UNSTABLE_COLOR,
                                   ls="-" if flag else "--", lw=1.8 if flag else 1.4, label=label)
            line.set_gid(f"branch:{'stable' if flag else 'unstable'}:{k}")
        for kind, marker_style in (("fold", dict(marker="s", color="black", label="fold")),
                            ("period_doubling", dict(marker="D", color=PALETTE[4], label="period doubling"))):
            indices = [i for i in markers[kind] if valid[i]]
            if indices:
                (points,) = main_ax.plot(xs[indices], ys[indices], ls="none", ms=6, mec="white", mew=0.8,
                                         zorder=5, **marker_style)
                points.set_gid(kind)
        main_ax.set_xlabel(_label(label_name))
        main_ax.set_ylabel(_label(y))
        main_ax.legend(frameon=False)
        if title:
            main_ax.set_title(title)
        if eig_ax is not None:
            eigen = np.array([_number_or_nan(r.get("eigenvalue")) for r in rows])
            eig_ax.axhspan(-1.0, 1.0, color="0.93", lw=0, zorder=0)
            for level in (-1.0, 1.0):
                eig_ax.axhline(level, color="0.5", lw=0.7, ls=":")
            (line,) = eig_ax.plot(xs, eigen, color=PALETTE[2], marker=".", ms=3, lw=0.8)
            line.set_gid("eigenvalue")
            finite = eigen[np.isfinite(eigen)]
            if finite.size and np.max(np.abs(finite)) > 10.0:
                # eigenvalues blow up near singular gaits: linear inside |eig| <= 1, log outside
                eig_ax.set_yscale("symlog", linthresh=1.0)
            eig_ax.set_xlabel(_label(label_name))
            eig_ax.set_ylabel("eigenvalue (real part) [-]")
            eig_ax.set_title("|eig| < 1: self-stable", fontsize=8)
    return fig


def read_family(path) -> list[dict]:
    """Rows of a family written as CSV or JSON (a list of objects, or an object holding
    one under ``rows``/``points``/``family``/``fixed_points``); lenient about extras."""
    path = Path(path)
    text = path.read_text()
    stripped = text.lstrip()
    if path.suffix.lower() == ".json" or stripped.startswith(("[", "{")):
        import json

        data = json.loads(text)
        if isinstance(data, dict):
            for key in ("rows", "points", "family", "fixed_points", "data"):
                if isinstance(data.get(key), list):
                    data = data[key]
                    break
            else:
                # a dict of columns
                if all(isinstance(v, list) for v in data.values()):
                    n = len(next(iter(data.values())))
                    data = [{k: v[i] for k, v in data.items()} for i in range(n)]
        if not isinstance(data, list) or not all(isinstance(r, dict) for r in data):
            raise ValueError(f"{path}: expected a list of rows (objects) in the JSON")
        return data
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(text)))
    if not rows:
        raise ValueError(f"{path}: no rows in the CSV")
    return rows


# ---------------------------------------------------------------------------
# sweeps
# ---------------------------------------------------------------------------

def _ok_code() -> int:
    from ..model import Status

    return Status.OK.code


def sweep_slice(dataset, variable: str, *, x: str | None = None, y: str | None = None,
                at: Mapping[str, Any] | None = None):
    """The 2-D slice of ``dataset[variable]`` over axes (x, y), other axes fixed by
    ``at`` (nearest grid value). Returns (values DataArray with dims (y, x), failed
    boolean DataArray with dims (y, x), x name, y name)."""
    if variable not in dataset.data_vars:
        raise ValueError(f"variable {variable!r} is not in the store (variables: {sorted(dataset.data_vars)})")
    at = dict(at or {})
    for name in at:
        if name not in dataset[variable].dims:
            raise ValueError(f"--at {name}: not an axis of {variable} (axes: {list(dataset[variable].dims)})")
    data = dataset[variable]
    if at:
        data = data.sel({k: v for k, v in at.items()}, method="nearest")
    free = [d for d in data.dims if data.sizes[d] > 1 or d in (x, y)]
    if x is None or y is None:
        rest = [d for d in free if d not in (x, y)]
        if x is None:
            x = rest.pop(0) if rest else None
        if y is None:
            y = rest.pop(0) if rest else None
    if x is None or y is None or x == y:
        raise ValueError(f"need two different axes to map {variable} (free axes: {free})")
    for axis in (x, y):
        if axis not in data.dims:
            raise ValueError(f"axis {axis!r} is not an axis of {variable} (axes: {list(dataset[variable].dims)})")
    extra = [d for d in data.dims if d not in (x, y)]
    if any(data.sizes[d] > 1 for d in extra):
        raise ValueError(f"fix the other axes with --at name=value: {[d for d in extra if data.sizes[d] > 1]}")
    data = data.squeeze([d for d in extra], drop=False).transpose(y, x)
    failed = ~np.isfinite(data.astype(float))
    if "status" in dataset.data_vars and variable != "status":
        status = dataset["status"]
        if at:
            status = status.sel({k: v for k, v in at.items() if k in status.dims}, method="nearest")
        status = status.squeeze([d for d in extra if d in status.dims], drop=False)
        status = status.broadcast_like(data).transpose(y, x)
        failed = failed | (status != _ok_code())
    return data, failed, x, y


def plot_sweep(dataset, variable: str, *, x: str | None = None, y: str | None = None,
               at: Mapping[str, Any] | None = None, kind: str = "heatmap", optimum: str | None = "auto",
               cmap: str = "viridis", ax=None, title: str | None = None):
    """Map of one variable of a sweep over two axes (docs/model.md "Mobility and
    performance index"; the paper's Fig. 2).

    ``dataset``: an ``xarray.Dataset`` (one variable per output, coordinates = sweep
    axes, optional int ``status``). Other axes are fixed by ``at={name: value}``
    (nearest grid value). ``kind``: ``"heatmap"`` (cell colours, gid ``values``) or
    ``"contour"`` (filled contours). Failed cells (``status`` not ok, or a non-finite
    value) are drawn in their own grey (gid ``failures``), named in the legend with
    their reasons. ``optimum``: ``"min"``, ``"max"``, None, or ``"auto"`` (max for
    mobility, min otherwise), marked with a white-edged star (gid ``optimum``) over
    the cells that did not fail."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    if kind not in ("heatmap", "contour"):
        raise ValueError(f"kind must be 'heatmap' or 'contour', got {kind!r}")
    if optimum not in ("auto", "min", "max", None):
        raise ValueError(f"optimum must be 'auto', 'min', 'max' or None, got {optimum!r}")
    data, failed, x, y = sweep_slice(dataset, variable, x=x, y=y, at=at)
    values = np.asarray(data.values, dtype=float)
    bad = np.asarray(failed.values, dtype=bool)
    masked = np.ma.masked_array(values, mask=bad)
    xs = np.asarray(data[x].values, dtype=float)
    ys = np.asarray(data[y].values, dtype=float)
    with style():
        if ax is None:
            fig = new_figure((4.8, 3.8))
            ax = fig.subplots(1, 1)
        else:
            fig = ax.figure
        if kind == "heatmap" or masked.count() < 4:
            mesh = ax.pcolormesh(xs, ys, masked, shading="nearest", cmap=cmap)
            mesh.set_gid("values")
        else:
            mesh = ax.contourf(xs, ys, masked, levels=12, cmap=cmap)
            mesh.set_gid("values")
            lines = ax.contour(xs, ys, masked, levels=mesh.levels, colors="white", linewidths=0.4, alpha=0.6)
            lines.set_gid("contours")
        colorbar = fig.colorbar(mesh, ax=ax)
        colorbar.set_label(_label(variable, dataset[variable].attrs))
        handles = []
        if bad.any():
            failure = ax.pcolormesh(xs, ys, np.ma.masked_array(np.ones_like(values), mask=~bad),
                                    shading="nearest", cmap=ListedColormap([FAILURE_COLOR]), vmin=0, vmax=2)
            failure.set_gid("failures")
            reasons = _failure_reasons(dataset, data, bad, x, y, at)
            handles.append(Patch(color=FAILURE_COLOR, label="failed" + (f": {reasons}" if reasons else "")))
        if optimum == "auto":
            optimum = "max" if variable in MAXIMISED else "min"
        if optimum is not None and masked.count():
            flat = np.ma.argmax(masked) if optimum == "max" else np.ma.argmin(masked)
            row, col = np.unravel_index(flat, values.shape)
            (star,) = ax.plot([xs[col]], [ys[row]], marker="*", ms=13, color="black", mec="white", mew=1.0,
                              ls="none", zorder=6,
                              label=f"{optimum} {values[row, col]:.4g} at ({xs[col]:.3g}, {ys[row]:.3g})")
            star.set_gid("optimum")
            handles.append(star)
        if handles:
            ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False,
                      fontsize=7)
        ax.set_xlabel(_label(x, dataset[x].attrs if x in dataset.coords else None))
        ax.set_ylabel(_label(y, dataset[y].attrs if y in dataset.coords else None))
        fixed = {d: float(data[d].values) for d in data.coords if d not in (x, y) and data[d].ndim == 0
                 and np.issubdtype(data[d].dtype, np.number)}
        if title is None and fixed:
            title = ", ".join(f"{k} = {v:g}" for k, v in fixed.items())
        if title:
            ax.set_title(title)
    return fig


def _failure_reasons(dataset, data, bad, x, y, at) -> str:
    if "status" not in dataset.data_vars:
        return "non-finite value"
    from ..model import Status

    table = {int(k): v for k, v in Status.table().items()}
    status = dataset["status"]
    if at:
        status = status.sel({k: v for k, v in at.items() if k in status.dims}, method="nearest")
    extra = [d for d in status.dims if d not in (x, y)]
    status = status.squeeze(extra, drop=False).broadcast_like(data).transpose(y, x)
    codes = np.asarray(status.values)[bad]
    names = sorted({table.get(int(c), f"code {int(c)}") for c in codes if int(c) != _ok_code()})
    if (codes == _ok_code()).any():
        names.append("non-finite value")
    return ", ".join(names)


# ---------------------------------------------------------------------------
# animation
# ---------------------------------------------------------------------------

def animation_frames(result, *, strides: int = 3, frames_per_stride: int = 40) -> dict[str, np.ndarray]:
    """Uniform-in-time samples of several strides for the animation.

    The stride in ``result`` (apex to apex) is repeated ``strides`` times, each copy
    shifted by the stride length in x (exact for a periodic gait; for any other stride
    the apex heights do not match and the picture says nothing about the next stride).
    Returns arrays ``t, x, y, foot_x, stance, ground_deflection, leg_angle`` of length
    ``strides * frames_per_stride``. In flight the leg swings, linearly in time over the
    rising flight, from its liftoff angle back to the touchdown angle and is held there
    while falling (docs/model.md: the leg is at the touchdown angle at touchdown)."""
    trajectory = _check_trajectory(result)
    if not result.ok:
        raise ValueError(f"cannot animate a failed stride (status {result.status}: {result.reason})")
    strides = int(strides)
    frames_per_stride = int(frames_per_stride)
    if strides < 1:
        raise ValueError(f"strides must be >= 1, got {strides}")
    if frames_per_stride < 2:
        raise ValueError(f"frames_per_stride must be >= 2, got {frames_per_stride}")
    t = np.asarray(trajectory["t"])
    period = float(t[-1])
    local = np.linspace(0.0, period, frames_per_stride, endpoint=False)
    stance = np.asarray(trajectory["stance"], bool)
    t_touchdown, t_liftoff = float(t[stance][0]), float(t[stance][-1])
    x = np.interp(local, t, trajectory["x"])
    y = np.interp(local, t, trajectory["y"])
    deflection = np.interp(local, t, trajectory["ground_deflection"])
    in_stance = (local >= t_touchdown) & (local <= t_liftoff)
    angle_td = math.radians(result.inputs["touchdown_angle_deg"])
    lo = result.liftoff
    foot_x = float(trajectory["foot_x"][0])
    angle_lo = math.atan2(foot_x - lo["x"], lo["y"])  # negative: foot behind the hip
    angle = np.where(local < t_touchdown, angle_td, np.nan)
    rising = local > t_liftoff
    fraction = (local[rising] - t_liftoff) / max(period - t_liftoff, 1e-12)
    angle[rising] = angle_lo + (angle_td - angle_lo) * fraction
    in_stance_angle = np.arctan2(foot_x - x, y)
    angle = np.where(in_stance, in_stance_angle, angle)
    shift = float(result.stride_length)
    out = {"t": [], "x": [], "y": [], "foot_x": [], "stance": [], "ground_deflection": [], "leg_angle": []}
    for k in range(strides):
        out["t"].append(local + k * period)
        out["x"].append(x + k * shift)
        out["y"].append(y)
        out["foot_x"].append(np.full_like(local, foot_x + k * shift))
        out["stance"].append(in_stance)
        out["ground_deflection"].append(np.where(in_stance, deflection, 0.0))
        out["leg_angle"].append(angle)
    return {key: np.concatenate(value) for key, value in out.items()}


def animate(leg, result, path, *, strides: int = 3, frames_per_stride: int = 40, fps: float = 25.0,
            deflection_scale: float = 1.0, knee_side: str = "forward", size: tuple[float, float] | None = None,
            dpi: int = 100):
    """Write a stick-figure animation of several strides (GIF via Pillow; ``.mp4`` via
    ffmpeg, only where ``ffmpeg`` is on the PATH). Returns the Figure of the last frame.

    Thigh and shank are drawn (straight leg: one bar), the spring between its attachment
    points, the hip path traced, and the ground dented under the foot by the ground
    deflection times ``deflection_scale`` (docs/model.md "Losses": the ground spring acts in
    series along the leg; it does not act back on the hip, so the dent is a picture of
    the ground state only). Frames: ``strides * frames_per_stride``, uniform in time."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"animation path must end in .gif or .mp4, got {path.name!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("writing .mp4 needs ffmpeg on the PATH (not found); write a .gif instead")
    if not (deflection_scale >= 0.0 and math.isfinite(deflection_scale)):
        raise ValueError(f"deflection_scale must be >= 0, got {deflection_scale}")
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    if knee_side not in KNEE_SIDES:
        raise ValueError(f"knee side must be one of {KNEE_SIDES}, got {knee_side!r}")
    frames = animation_frames(result, strides=strides, frames_per_stride=frames_per_stride)
    n = frames["t"].size
    low = float(min(frames["x"].min(), frames["foot_x"].min())) - 0.4
    high = float(max(frames["x"].max(), frames["foot_x"].max())) + 0.4
    top = float(frames["y"].max()) + 0.25
    if size is None:
        width = min(max(4.0, (high - low) * 1.0), 10.0)
        # equal aspect: the axes box is (high - low) by (top + 0.2); leave room for labels
        size = (width, max(2.0, (width - 0.8) * (top + 0.2) / (high - low) + 0.9))
    # whole pixels, so the frame size is exactly round(size * dpi)
    size = (round(size[0] * dpi) / dpi, round(size[1] * dpi) / dpi)
    with style():
        fig = new_figure(size)
        fig.set_dpi(dpi)  # frames are grabbed from the canvas at the figure's own dpi
        FigureCanvasAgg(fig)
        ax = fig.subplots(1, 1)
        ax.set_xlim(low, high)
        ax.set_ylim(-0.2, top)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [l0]")
        ax.set_ylabel("y [l0]")
        (trace,) = ax.plot([], [], color=PALETTE[0], lw=1.0, alpha=0.7)
        ground_x = np.linspace(low, high, 400)
        (ground,) = ax.plot(ground_x, np.zeros_like(ground_x), color="0.3", lw=1.0)
        ground.set_gid("ground")
        parts_artists = {}
        for name, artist_style in (("thigh", dict(color="0.15", lw=2.6)), ("shank", dict(color="0.15", lw=2.6)),
                            ("leg", dict(color="0.15", lw=2.6)), ("spring", dict(color=PALETTE[1], lw=1.1)),
                            ("knee", dict(color="0.15", marker="o", ms=4, ls="none")),
                            ("hip", dict(color="0.15", marker="o", ms=8, ls="none"))):
            (artist,) = ax.plot([], [], solid_capstyle="round", zorder=4, **artist_style)
            artist.set_gid(name)
            parts_artists[name] = artist
        clock = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)
        title = f"{leg.kind} leg"
        if deflection_scale != 1.0:
            title += f"; ground deflection x{deflection_scale:g}"
        ax.set_title(title)
        writer = None
        images = []
        if suffix == ".mp4":
            from matplotlib.animation import FFMpegWriter

            writer = FFMpegWriter(fps=fps)
            context = writer.saving(fig, str(path), dpi)
            context.__enter__()
        try:
            for i in range(n):
                hip = np.array([frames["x"][i], frames["y"][i]])
                angle = frames["leg_angle"][i]
                if frames["stance"][i]:
                    foot = np.array([frames["foot_x"][i], 0.0])
                else:
                    foot = hip + np.array([math.sin(angle), -math.cos(angle)])
                parts = leg_drawing(leg, hip, foot, knee_side)
                for name, artist in parts_artists.items():
                    if name == "hip":
                        artist.set_data([hip[0]], [hip[1]])
                    elif name in parts:
                        artist.set_data(parts[name][:, 0], parts[name][:, 1])
                    else:
                        artist.set_data([], [])
                trace.set_data(frames["x"][: i + 1], frames["y"][: i + 1])
                dent = frames["ground_deflection"][i] * deflection_scale
                if dent > 0.0:
                    # the ground spring is compressed along the leg; show its vertical part
                    # as a smooth dent of width ~0.15 l0 centred under the foot
                    depth = dent * math.cos(angle)
                    shape = np.exp(-(((ground_x - foot[0]) / 0.06) ** 2))
                    ground.set_ydata(-depth * shape)
                    parts_artists["shank" if "shank" in parts else "leg"].set_data(
                        *np.vstack([parts["shank" if "shank" in parts else "leg"][:-1],
                                    [foot[0], foot[1] - depth]]).T)
                else:
                    ground.set_ydata(np.zeros_like(ground_x))
                clock.set_text(f"t = {frames['t'][i]:.2f} sqrt(l0/g)")
                if writer is not None:
                    writer.grab_frame()
                else:
                    fig.canvas.draw()
                    buffer = np.asarray(fig.canvas.buffer_rgba())
                    images.append(Image.fromarray(buffer[..., :3].copy()))
        finally:
            if writer is not None:
                context.__exit__(None, None, None)
        if images:
            duration = int(round(1000.0 / fps))
            # a shared palette keeps the file small and avoids flicker between frames
            palette = images[len(images) // 2].quantize(colors=96, method=Image.Quantize.MEDIANCUT)
            quantized = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
            quantized[0].save(path, save_all=True, append_images=quantized[1:], duration=duration, loop=0,
                              disposal=1, optimize=False)
    return fig


def save(fig, path, *, dpi: int = 150) -> Path:
    """Save a figure at a fixed pixel size (figure size x dpi; no tight cropping)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    path = Path(path)
    if fig.canvas is None or type(fig.canvas).__name__ == "FigureCanvasBase":
        FigureCanvasAgg(fig)
    fig.savefig(path, dpi=dpi)
    return path
