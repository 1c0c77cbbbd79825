"""Pictures of a clicked design, drawn by ``segslip.plots`` (matplotlib, Agg) as bytes the
page shows: the gait figure (hip path with the leg at touchdown, mid-stance and liftoff;
force, knee angle and knee torque over the stride) and a GIF of a few strides."""

from __future__ import annotations

import io
import os
import tempfile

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


def animation_gif(result: DesignResult, *, strides: int = ANIMATION_STRIDES, frames_per_stride: int = 24) -> bytes:
    """A GIF of ``strides`` strides of the gait (``segslip.plots.animate``), as bytes."""
    _agg()
    import matplotlib.pyplot as plt

    from ..plots import animate

    if not result.ok:
        raise ValueError(f"no gait to animate: {result.reason}")
    handle, path = tempfile.mkstemp(suffix=".gif", prefix="segslip-explore-")
    os.close(handle)
    try:
        fig = animate(result.leg, result.stride, path, strides=strides, frames_per_stride=frames_per_stride,
                      size=(5.0, 1.9), dpi=72)
        plt.close(fig)
        with open(path, "rb") as stream:
            return stream.read()
    finally:
        os.unlink(path)
