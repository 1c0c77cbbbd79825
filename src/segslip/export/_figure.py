"""A figure of a MuJoCo run: MuJoCo's strides beside segslip's fixed point."""

from __future__ import annotations

from ._simulate import MujocoRun

_PANELS = (("apex_height_m", "apex height [m]"), ("apex_speed_mps", "apex speed [m/s]"),
           ("stance_time_s", "stance time [s]"), ("peak_force_n", "peak ground force [N]"))


def run_figure(run: MujocoRun):
    """MuJoCo's apex height, apex speed, stance time and peak force per stride (points),
    segslip's fixed point as a dashed line, and the hip's path in MuJoCo.

    Parameters
    ----------
    run : MujocoRun

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from segslip.export._simulate import MujocoRun
    >>> figure = run_figure(MujocoRun("no_fixed_point", "no gait", (), {}, {}, {}))
    >>> len(figure.axes)
    5
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(10, 6.5), layout="constrained")
    grid = figure.add_gridspec(3, 2)
    strides = [row["stride"] for row in run.strides]
    for k, (key, label) in enumerate(_PANELS):
        ax = figure.add_subplot(grid[k // 2, k % 2])
        ax.plot(strides, [row[key] for row in run.strides], "o-", label="MuJoCo")
        if run.segslip.get(key) is not None:
            ax.axhline(run.segslip[key], ls="--", color="k", label="segslip fixed point")
        ax.set_xlabel("stride")
        ax.set_ylabel(label)
        if k == 0:
            ax.legend(loc="best", fontsize="small")
    path = figure.add_subplot(grid[2, :])
    path.plot(run.trajectory.get("x_m", []), run.trajectory.get("z_m", []), lw=1)
    path.set_xlabel("hip x [m] (MuJoCo)")
    path.set_ylabel("hip z [m]")
    figure.suptitle(f"MuJoCo run: {run.status}" + (f" ({run.reason})" if run.reason else ""), fontsize="medium")
    return figure
