"""Figures (matplotlib, imported only when a figure is drawn): gaits, leg force laws,
families, sweep maps and animations, in one shared style."""

from ._plots import (
    FAILURE_COLOR,
    KNEE_SIDES,
    LABELS,
    PALETTE,
    STABLE_COLOR,
    UNSTABLE_COLOR,
    animate,
    animation_frames,
    family_markers,
    family_parameter,
    family_stability,
    knee_position,
    leg_drawing,
    new_figure,
    plot_family,
    plot_gait,
    plot_legs,
    plot_sweep,
    read_family,
    save,
    stance_instants,
    style,
    sweep_slice,
)

__all__ = ["FAILURE_COLOR", "KNEE_SIDES", "LABELS", "PALETTE", "STABLE_COLOR", "UNSTABLE_COLOR", "animate",
           "animation_frames", "family_markers", "family_parameter", "family_stability", "knee_position",
           "leg_drawing", "new_figure", "plot_family", "plot_gait", "plot_legs", "plot_sweep", "read_family",
           "save", "stance_instants", "style", "sweep_slice"]
