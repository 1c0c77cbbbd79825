"""Force-length and stiffness-length curves of leg designs side by side
(docs/model.md "Legs")."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ._style import PALETTE, flatten_axes, new_figure, style


def leg_label(leg) -> str:
    """A short description of a leg design (kind and its geometry) for legends and titles."""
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
    two (force, stiffness). Lines carry gids ``force:<i>`` and ``stiffness:<i>``.

    Parameters
    ----------
    legs : sequence of Leg
        The designs.
    labels : sequence of str, optional
        One per leg (default: kind and geometry).
    axes : Axes or sequence of Axes, optional
        None, one or two Axes.
    num : int
        Samples per curve.

    Returns
    -------
    matplotlib.figure.Figure
    """
    legs = list(legs)
    if not legs:
        raise ValueError("plot_legs needs at least one leg")
    labels = [leg_label(leg) for leg in legs] if labels is None else list(labels)
    if len(labels) != len(legs):
        raise ValueError(f"labels: {len(labels)} given for {len(legs)} legs")
    styles = ("-", "--", "-.", ":")
    with style():
        if axes is None:
            fig = new_figure((7.0, 3.6))
            force_ax, stiff_ax = fig.subplots(1, 2)
        else:
            flat = flatten_axes(axes, (1, 2), "plot_legs")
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

