"""Peak internal loads against the rest knee angle (docs/model.md "Internal forces"):
the figure of ``segslip loads``."""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ._style import LABELS, PALETTE, new_figure, style

#: the loads drawn, left panel (moments) and right panel (forces)
TORQUE_KEYS = ("peak_knee_torque",)
FORCE_KEYS = ("peak_leg_force", "peak_thigh_axial", "peak_shank_axial")


def plot_knee_angle_loads(rows: Sequence[Mapping], title: str | None = None):
    """Peak knee torque (left) and peak leg and segment axial forces (right) against the
    rest knee angle, from ``segslip.cost.knee_angle_load_table`` rows; rest angles with
    no gait are left out. Lines carry gids named by their key.

    Parameters
    ----------
    rows : sequence of mapping
        ``knee_angle``, ``status`` and ``peak_*`` per rest knee angle.
    title : str, optional
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from segslip.cost import knee_angle_load_table
    >>> fig = plot_knee_angle_loads(knee_angle_load_table(knee_angles=(40.0, 90.0)))
    >>> sorted(line.get_gid() for ax in fig.axes for line in ax.lines)[:2]
    ['peak_knee_torque', 'peak_leg_force']
    """
    ok = [row for row in rows if row.get("status") == "ok"]
    if not ok:
        raise ValueError("no rest knee angle of the table has a gait to draw")
    angles = np.array([row["knee_angle"] for row in ok], dtype=float)
    with style():
        fig = new_figure((7.0, 3.2))
        torque_ax, force_ax = fig.subplots(1, 2)
        for ax, keys in ((torque_ax, TORQUE_KEYS), (force_ax, FORCE_KEYS)):
            for colour, dash, key in zip(PALETTE, ("-", "-", "--"), keys):  # dashed: visible on equal segments
                values = np.array([row[key] for row in ok], dtype=float)
                line, = ax.plot(angles, values, dash, marker="o", ms=3, color=colour,
                                label=LABELS[key].split(" [")[0])
                line.set_gid(key)
            ax.set_xlabel(LABELS["knee_angle"])
            ax.set_xlim(0.0, 180.0)
        torque_ax.set_yscale("log")
        torque_ax.set_ylabel(LABELS["peak_knee_torque"])
        force_ax.set_ylabel("peak force [m g]")
        force_ax.legend(fontsize=7)
        if title:
            fig.suptitle(title, fontsize=9)
    return fig
