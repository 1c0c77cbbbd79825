"""The viability map of ``segslip.viability`` (docs/model.md "Viability"), drawn as
vibly's figures are: the next apex height over the (touchdown angle, apex height) grid,
the failure set in grey and the viability kernel outlined; beside it the measure of
each height."""

from __future__ import annotations

import numpy as np

from ._style import FAILURE_COLOR, PALETTE, new_figure, style

KERNEL_COLOR = PALETTE[1]


def plot_viability(data, title: str | None = None, length_unit: float | None = None):
    """The next apex height over the grid (colour; the failure set grey), the viable
    pairs outlined, and the measure of each height (right panel).

    Parameters
    ----------
    data : xarray.Dataset
        What ``segslip.viability`` returns.
    title : str, optional
        The figure's title.
    length_unit : float, optional
        A robot's leg length [m]: heights are then drawn in metres.

    Returns
    -------
    matplotlib.figure.Figure
        Artists carry gids: ``next_height`` (the map), ``kernel`` (its outline),
        ``measure`` (the right panel's line).

    Examples
    --------
    >>> import segslip
    >>> data = segslip.viability(segslip.StraightLeg(20.0), energy=2.33, heights=20, touchdown_angles=17)
    >>> fig = plot_viability(data)
    >>> sorted(a.get_gid() for ax in fig.axes for a in ax.get_children() if a.get_gid())
    ['kernel', 'measure', 'next_height']
    """
    import matplotlib as mpl

    scale = 1.0 if length_unit is None else float(length_unit)
    unit = "l0" if length_unit is None else "m"
    heights = data.height.values * scale
    angles = data.touchdown_angle.values
    next_height = np.ma.masked_invalid(data.next_height.values * scale)
    viable = data.viable.values
    with style():
        fig = new_figure((7.0, 3.8))
        grid = fig.add_gridspec(1, 2, width_ratios=(4, 1))
        ax = fig.add_subplot(grid[0])
        side = fig.add_subplot(grid[1], sharey=ax)
        cmap = mpl.colormaps["viridis"].with_extremes(bad=FAILURE_COLOR)
        mesh = ax.pcolormesh(angles, heights, next_height, cmap=cmap, shading="nearest",
                             vmin=float(heights[0]), vmax=float(heights[-1]))
        mesh.set_gid("next_height")
        fig.colorbar(mesh, ax=ax, label=f"next apex height [{unit}]", pad=0.01)
        if viable.any() and not viable.all() and min(viable.shape) > 1:
            outline = ax.contour(angles, heights, viable.astype(float), levels=[0.5], colors=[KERNEL_COLOR],
                                 linewidths=1.2)
            outline.set_gid("kernel")
        else:  # a contour needs both sides on a 2-D grid: mark the viable cells instead
            rows, cols = np.nonzero(viable)
            marks = ax.scatter(angles[cols], heights[rows], s=4, color=KERNEL_COLOR)
            marks.set_gid("kernel")
        ax.set_xlabel("touchdown angle [deg]")
        ax.set_ylabel(f"apex height [{unit}]")
        ax.set_title("grey: failure set; orange outline: viability kernel",
                     fontsize=8)
        line, = side.plot(data.measure.values, heights, color=PALETTE[0])
        line.set_gid("measure")
        side.fill_betweenx(heights, 0.0, data.measure.values, color=PALETTE[0], alpha=0.25)
        side.set_xlim(0.0, max(0.05, float(data.measure.max()) * 1.1))
        side.set_xlabel("measure")
        side.tick_params(labelleft=False)
        if title:
            fig.suptitle(title, fontsize=9)
    return fig
