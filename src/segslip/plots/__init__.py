"""Figures (matplotlib, imported only when a figure is drawn): gaits, leg force laws,
families, sweep maps and animations, in one shared style.

Modules: ``_style`` (palette, rc style, labels, figure creation, saving: ``save``, and
``save_all`` with one layout for several formats, size ``LIMITS``), ``_leg`` (the leg as
drawn), ``_gait`` (``plot_gait``), ``_legs`` (``plot_legs``), ``_loads``
(``plot_knee_angle_loads``), ``_family`` (``plot_family``, ``read_family``), ``_sweep``
(``sweep_slice``, ``plot_sweep``), ``_animate`` (``animate``), ``_viability`` (``plot_viability``).
"""

from ._animate import animate, animation_frames
from ._front import front_figure, plot_front
from ._family import family_markers, family_stability, plot_family, read_family
from ._gait import plot_gait, stance_instants
from ._leg import knee_position, leg_drawing
from ._legs import plot_legs
from ._loads import plot_knee_angle_loads
from ._style import (FAILURE_COLOR, KNEE_SIDES, LABELS, LIMITS, PALETTE, STABLE_COLOR, UNSTABLE_COLOR, new_figure,
                     save, save_all, style)
from ._sweep import colour_note, field_spread, plot_sweep, robust_range, sweep_slice
from ._viability import plot_viability

__all__ = ["FAILURE_COLOR", "KNEE_SIDES", "LABELS", "LIMITS", "PALETTE", "STABLE_COLOR", "UNSTABLE_COLOR", "animate",
           "animation_frames", "colour_note", "family_markers", "family_stability", "field_spread", "front_figure", "knee_position",
           "leg_drawing", "new_figure", "plot_family", "plot_front", "plot_gait", "plot_knee_angle_loads", "plot_legs", "plot_sweep",
           "plot_viability", "read_family", "robust_range", "save",
           "save_all", "stance_instants", "style",
           "sweep_slice"]
