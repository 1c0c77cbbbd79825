"""One stride drawn: the hip path with the leg at touchdown, mid-stance and liftoff, and
leg force, knee angle and knee torque against time (docs/model.md "Bodies and phases")."""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ._leg import draw_leg
from ._style import PALETTE, flatten_axes, new_figure, style


def check_trajectory(result) -> dict:
    """The trajectory of a stride computed with ``trajectory=True`` that has a stance
    phase, or a ValueError saying what is missing."""
    trajectory = getattr(result, "trajectory", None)
    if trajectory is None:
        raise ValueError("result has no trajectory: call segslip.stride(..., trajectory=True)")
    if not np.any(trajectory["stance"]):
        raise ValueError(f"result has no stance phase to draw (status {result.status})")
    return trajectory


def stance_instants(trajectory: Mapping) -> dict[str, int]:
    """Sample indices of touchdown, mid-stance (hip above the foot) and liftoff.

    Parameters
    ----------
    trajectory : mapping
        A stride's trajectory (``stance``, ``x``, ``foot_x`` arrays).

    Returns
    -------
    dict
        ``{"touchdown": i, "mid-stance": j, "liftoff": k}``.
    """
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
    ``knee_torque``, ``leg_length`` so their data can be read back.

    Parameters
    ----------
    leg : Leg
        The leg drawn.
    result : StrideResult
        Its stride, with ``trajectory=True``.
    axes : Axes or sequence of Axes, optional
        None, one Axes or four.
    knee_side : {"forward", "backward"}
        Which knee position is drawn.
    title : str, optional
        Default: the leg kind, touchdown angle and apex.

    Returns
    -------
    matplotlib.figure.Figure
    """
    trajectory = check_trajectory(result)
    with style():
        if axes is None:
            fig = new_figure((7.0, 5.0))
            grid = fig.add_gridspec(2, 3, height_ratios=[1.25, 1.0])
            path_ax = fig.add_subplot(grid[0, :])
            time_axes = [fig.add_subplot(grid[1, i]) for i in range(3)]
        else:
            flat = flatten_axes(axes, (1, 4), "plot_gait")
            path_ax, time_axes = flat[0], flat[1:4]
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
            draw_leg(path_ax, leg, hip, _leg_angle_foot(trajectory, index), knee_side,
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

