"""The leg as drawn: the knee of a two-segment leg from hip to foot, the spring symbol,
and the polylines of a leg (docs/model.md "Legs", the paper's Fig. 1)."""

from __future__ import annotations

import math

import numpy as np

from ._style import KNEE_SIDES, PALETTE


def knee_position(hip, foot, thigh: float, shank: float, side: str = "forward") -> np.ndarray:
    """The knee of a two-segment leg from hip to foot (docs/model.md "Legs" 2 geometry).

    The knee lies where the circle of radius ``thigh`` about the hip meets the circle of
    radius ``shank`` about the foot. Of the two intersections, ``side="forward"`` takes
    the one ahead of the hip-foot line in the running direction (+x), as in the paper's
    Fig. 1; ``"backward"`` the other.

    Parameters
    ----------
    hip, foot : array_like, shape (..., 2)
        End points of the leg.
    thigh, shank : float
        Segment lengths [l0].
    side : {"forward", "backward"}
        Which intersection.

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        The knee.
    """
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
    for the linear knee leg; a coil about the knee for the rotational knee leg).

    Parameters
    ----------
    leg : Leg
        The leg drawn.
    hip, foot : array_like, shape (2,)
        End points.
    side : {"forward", "backward"}
        Which knee position.

    Returns
    -------
    dict of numpy.ndarray
    """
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


def draw_leg(ax, leg, hip, foot, side, color="0.15", alpha=1.0, spring_color=PALETTE[1], gid=None):
    """Draw ``leg_drawing`` on ``ax``; each line's gid is ``<gid>:<part>`` (or the part).

    Returns
    -------
    list of matplotlib.lines.Line2D
        The lines drawn (segments, spring, knee, hip).
    """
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

