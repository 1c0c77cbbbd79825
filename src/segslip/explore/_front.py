"""The page's trade-off front: the plane's designs that no other beats in cost,
mobility and peak knee torque at once (``segslip.sweep.non_dominated``, the filter
``segslip front`` uses), drawn beside the map as e* against mobility, coloured by the
knee torque; a click on a front point solves that design as a click on its cell does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..sweep import non_dominated
from ._plane import Plane

#: the plane's map quantities the front trades, and which way is better
FRONT_QUANTITIES = (("e*", "lower"), ("mobility", "higher"), ("peak knee torque", "lower"))


def front_columns(plane: Plane | None) -> dict[str, list]:
    """The front of a plane as the columns of the page's front plot: ``cost``,
    ``mobility``, ``torque``, each cell's ``segment_ratio``, ``knee_angle``, ``row`` and
    ``column``; empty lists without a plane or a design with all three numbers.

    Examples
    --------
    >>> front_columns(None)["cost"]
    []
    """
    names = ("cost", "mobility", "torque", "segment_ratio", "knee_angle", "row", "column")
    if plane is None or any(key not in plane.values for key, _ in FRONT_QUANTITIES):
        return {name: [] for name in names}
    stack = np.stack([np.asarray(plane.values[key], dtype=float).ravel() for key, _ in FRONT_QUANTITIES], axis=1)
    signs = np.array([1.0 if better == "lower" else -1.0 for _, better in FRONT_QUANTITIES])
    cells = np.flatnonzero(np.all(np.isfinite(stack), axis=1))
    chosen = cells[non_dominated(stack[cells] * signs)]
    chosen = chosen[np.argsort(stack[chosen, 0], kind="stable")]  # along the cost, for the eye
    rows, columns = np.unravel_index(chosen, plane.values["e*"].shape)
    return {"cost": stack[chosen, 0].tolist(), "mobility": stack[chosen, 1].tolist(),
            "torque": stack[chosen, 2].tolist(),
            "segment_ratio": [float(plane.segment_ratios[c]) for c in columns],
            "knee_angle": [float(plane.knee_angles[r]) for r in rows],
            "row": [int(r) for r in rows], "column": [int(c) for c in columns]}


@dataclass
class FrontPlot:
    """The page's front plot: its Bokeh figure, points and colour mapper."""

    figure: Any
    source: Any
    mapper: Any

    def show(self, plane: Plane | None) -> None:
        """Put the plane's front into the plot (its colour range from its torques)."""
        columns = front_columns(plane)
        self.source.data = columns
        torques = np.asarray(columns["torque"], dtype=float)
        if torques.size:
            low, high = float(torques.min()), float(torques.max())
            self.mapper.update(low=low, high=high if high > low else low + 1e-9)


def front_plot(on_pick) -> FrontPlot:
    """The page's front plot: e* (x) against mobility (y) of the plane's front, coloured
    by the peak knee torque; a click sends ``on_pick(index)`` the point of
    ``front_columns`` nearest it, in the plot's own scale.

    Examples
    --------
    >>> plot = front_plot(lambda index: None)
    >>> plot.figure.name, sorted(plot.source.data)[:3]
    ('segslip-front', ['column', 'cost', 'knee_angle'])
    """
    from bokeh import events
    from bokeh.models import ColorBar, ColumnDataSource, CustomJS, HoverTool, LinearColorMapper
    from bokeh.palettes import Cividis256
    from bokeh.plotting import figure

    source = ColumnDataSource(data=front_columns(None), name="segslip-front-points")
    mapper = LinearColorMapper(palette=Cividis256, low=0.0, high=1.0)
    fig = figure(name="segslip-front", width=640, height=300, tools="pan,wheel_zoom,reset,save",
                 toolbar_location="above", x_axis_label="cost of locomotion e* (lower is better)",
                 y_axis_label="mobility omega (higher is better)",
                 title="Trade-off front: designs no other beats in e*, mobility and knee torque; click one")
    points = fig.scatter("cost", "mobility", source=source, size=9, line_color="black", line_width=0.5,
                         fill_color={"field": "torque", "transform": mapper})
    fig.add_tools(HoverTool(renderers=[points], tooltips=[("lambda", "@segment_ratio{0.000}"),
                                                          ("phi0", "@knee_angle{0.0} deg"), ("e*", "@cost"),
                                                          ("omega", "@mobility"), ("knee torque", "@torque")]))
    fig.add_layout(ColorBar(color_mapper=mapper, width=10, title="peak knee torque [m g l0]",
                            title_text_font_size="9pt"), "right")
    # every click reaches the server (as on the map): a counter makes each one a change
    clicks = ColumnDataSource(data={"x": [], "y": [], "n": []}, name="segslip-front-clicks")
    forward = CustomJS(args={"clicks": clicks}, code="""
        const n = (clicks.data.n.length ? clicks.data.n[0] : 0) + 1;
        clicks.data = {x: [cb_obj.x], y: [cb_obj.y], n: [n]};""")
    fig.js_on_event(events.Tap, forward)
    fig.js_on_event(events.DoubleTap, forward)

    def clicked(attr, old, new) -> None:
        index = nearest(source.data, new.get("x"), new.get("y"))
        if index is not None:
            on_pick(index)

    clicks.on_change("data", clicked)
    return FrontPlot(fig, source, mapper)


def nearest(data: dict, xs, ys) -> int | None:
    """The index of the front point nearest (x, y), distances in units of each axis's
    span (e* and mobility differ by orders of magnitude); None without a point or a
    position.

    Examples
    --------
    >>> nearest({"cost": [0.1, 0.2], "mobility": [0.5, 0.9]}, [0.19], [0.8])
    1
    """
    if not xs or not ys or not data.get("cost"):
        return None
    cost, mobility = np.asarray(data["cost"], float), np.asarray(data["mobility"], float)
    span_x = max(float(np.ptp(cost)), 1e-12)
    span_y = max(float(np.ptp(mobility)), 1e-12)
    distance = ((cost - float(xs[0])) / span_x) ** 2 + ((mobility - float(ys[0])) / span_y) ** 2
    return int(np.argmin(distance))
