"""The ``segslip explore`` page (Panel): controls, the map, the clicked design, pins.

One ``ExploreSession`` per browser tab. Nothing slow runs on the server's event loop:
planes run in the shared process pool (the compiled core holds the GIL), gaits and
pictures in a thread pool, and every page update is handed back to the event loop with
``add_next_tick_callback``. A request is tagged with a generation number, so a result
that a newer click or control change has overtaken is dropped (and counted) instead of
shown; the old map stays until the new one arrives.
"""

from __future__ import annotations

import dataclasses
import html
import io
import logging
import math
import threading
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any, Callable

import numpy as np
import panel as pn
import param
from bokeh import events
from bokeh.models import BasicTicker, ColorBar, ColumnDataSource, CustomJS, FixedTicker, HoverTool, Legend, \
    LinearColorMapper, Range1d
from bokeh.palettes import Viridis256
from bokeh.plotting import figure
from panel.reactive import ReactiveHTML

from ..model import leg_class
from ._design import BOOLEAN_QUANTITIES, MAP_QUANTITIES, PLANE_KINDS, DesignControls, DesignResult, design_json, design_toml, \
    solve_design
from ._figures import animation_view_data, gait_png, gait_view_data
from ._front import front_plot
from ._gaitview import GaitView
from ._plane import PAPER_AXES, Plane, SharedPlanes, compiled_functions, describe

LOG = logging.getLogger("segslip.explore")
FAILURE_COLOR = "#bdbdbd"  # grey: a cell without a gait
#: the colours of a yes/no map (the "stable" quantity): two colours, not a continuous bar
BOOLEAN_PALETTE = ("#e66101", "#5e3c99")
MAX_PINS = 3
MAP_WIDTH = 640  # px: the map figure and its title above it
RESOLUTIONS = {"paper plane 40 x 45": (40, 45), "coarse 20 x 23": (20, 23)}
#: controls: name -> (label, widget kind, choices); the label is the setting's name (as the errors say)
CONTROLS: dict[str, tuple[str, str, tuple]] = {
    "kind": ("leg kind", "select", PLANE_KINDS),
    "stiffness": ("stiffness r", "float", ()),
    "speed": ("apex speed [sqrt(g l0)]", "float", ()),
    "height": ("apex height [l0]", "float", ()),
    "damping_ratio": ("damping_ratio zeta", "float", ()),
    "p1": ("attachment p1", "float", ()),
    "p2": ("attachment p2", "float", ()),
    "normalization": ("normalization", "select", ("touchdown", "knee")),
    "damping": ("damping rule", "select", ("reflected", "knee")),
    "ground_stiffness_ratio": ("ground stiffness_ratio", "float", ()),
    "ground_damping_ratio": ("ground damping_ratio", "float", ()),
    "ground_storage": ("ground storage", "select", ("lost", "returned")),
    "omega_at": ("omega_at", "select", ("stance_min", "touchdown", "stance_mean")),
    "omega_units": ("omega_units", "select", ("reach", "leg_length")),
    "robot_mass": ("robot mass [kg]", "float", ()),
    "robot_leg_length": ("robot leg length [m]", "float", ()),
}
ROBOT_CONTROLS = ("robot_mass", "robot_leg_length")


def _fmt(value: Any, digits: int = 5) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if math.isfinite(value) else "-"
    return html.escape(str(value))


def _cell_edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell boundaries halfway between grid values (geometric halfway on a log axis)."""
    v = np.log(values) if log else np.asarray(values, float)
    if v.size == 1:
        edges = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        middle = 0.5 * (v[1:] + v[:-1])
        edges = np.concatenate([[2 * v[0] - middle[0]], middle, [2 * v[-1] - middle[-1]]])
    return np.exp(edges) if log else edges


class CellKeys(ReactiveHTML):
    """A focusable strip under the map: arrow keys move a cursor over the cells, Enter
    (or Space) solves the cell under it. ``pressed`` lists every key pressed: the page
    sends the changes of a burst of keys as one event, so a single "last key" would lose
    all but the last."""

    pressed = param.List(default=[])

    _template = ("""<div id="pad" class="segslip-keys" tabindex="0" onkeydown="${script('press')}" """
                 """style="padding:4px 8px; border:1px dashed #888; border-radius:3px; font-size:90%; """
                 """outline-offset:2px">Keyboard: focus here, arrow keys move over the map, Enter solves</div>""")
    _scripts = {"press": """
        const keys = ['ArrowUp', 'ArrowDown', 'ArrowLeft', 'ArrowRight', 'Enter', ' '];
        if (!keys.includes(event.key)) return;
        event.preventDefault();
        data.pressed = [...data.pressed, event.key];"""}


#: a ring round the focused quantity button (the default one was invisible on the filled button)
FOCUS_RING = ".bk-btn:focus-visible { outline: 3px solid #d62728; outline-offset: 2px; z-index: 2; }"


class SkipLink(ReactiveHTML):
    """The page's first stop for the Tab key: "Skip to the map" moves the focus to the
    map's keyboard strip, past the sidebar's controls (without it, 38 Tab presses)."""

    _template = ("""<a id="link" class="segslip-skip" href="#" onclick="${script('go')}" """
                 """style="font-size:90%">Skip to the map (keyboard)</a>""")
    _scripts = {"go": """
        event.preventDefault();
        const find = (root) => {
          const hit = root.querySelector('.segslip-keys');
          if (hit) return hit;
          for (const el of root.querySelectorAll('*')) {
            if (el.shadowRoot) { const inner = find(el.shadowRoot); if (inner) return inner; }
          }
          return null;
        };
        const pad = find(document);
        if (pad) pad.focus();"""}


def _local_fast_design():
    """Panel's Fast design without its web font: the page loads nothing from outside
    127.0.0.1 (offline, Open Sans from Google failed and logged errors in the browser);
    the browser's own sans-serif is used instead. Its components are bundled with Panel."""
    from panel.theme.fast import Fast

    # named Fast: Panel finds a design's own files under its lower-cased class name
    return type("Fast", (Fast,), {"_resources": {**Fast._resources, "font": {}}})


def color_bar_title(quantity: str) -> str:
    """The colour bar's label: the quantity and its unit, short enough not to squeeze the
    map beside it ("e* (no unit)", "stable window [deg]"); the map's title has the long name."""
    label = MAP_QUANTITIES[quantity][1]
    unit = label[label.rindex("[") + 1:label.rindex("]")].split(",")[0] if "[" in label else ""
    if MAP_QUANTITIES[quantity][0] in BOOLEAN_QUANTITIES:
        return "self-stable" if quantity == "stable" else quantity
    return f"{quantity} (no unit)" if unit in ("", "dimensionless") else f"{quantity} [{unit}]"


def map_columns(plane: Plane, quantity: str) -> dict[str, list]:
    """The map's ColumnDataSource data: one quad per cell, row-major (row = knee angle)."""
    xe = _cell_edges(plane.segment_ratios, plane.x_scale == "log")
    ye = _cell_edges(plane.knee_angles, plane.y_scale == "log")
    rows, cols = np.meshgrid(np.arange(plane.knee_angles.size), np.arange(plane.segment_ratios.size), indexing="ij")
    rows, cols = rows.ravel(), cols.ravel()
    value = np.asarray(plane.values[quantity], float).ravel()
    data = {"row": rows.tolist(), "col": cols.tolist(), "left": xe[cols].tolist(), "right": xe[cols + 1].tolist(),
            "bottom": ye[rows].tolist(), "top": ye[rows + 1].tolist(),
            "ratio": plane.segment_ratios[cols].tolist(), "angle": plane.knee_angles[rows].tolist(),
            "value": [v if math.isfinite(v) else float("nan") for v in value],
            "reason": [r or "gait found" for r in plane.reasons.ravel().tolist()]}
    # the hover's text of the shown value: a grey cell says why instead of NaN
    undefined = f"undefined for this gait ({quantity})"
    data["shown"] = [_fmt(v) if math.isfinite(v) else ("no gait (see status)" if r != "gait found" else undefined)
                     for v, r in zip(data["value"], data["reason"])]
    for key, name in (("e*", "cost"), ("mobility", "omega"), ("PI", "pi"), ("eigenvalue", "eig")):
        column = np.asarray(plane.values[key], float).ravel()
        data[name] = [_fmt(float(v)) for v in column]
    return data


class ExploreSession:
    """One tab of the page: its controls, map, clicked design and pins.

    Parameters
    ----------
    plane : Plane, optional
        A stored plane (``segslip explore STORE``): shown as it is, controls fixed to the
        store's settings. None: the plane is computed live from the controls.
    process_pool : concurrent.futures.Executor, optional
        Where live planes run (shared by all tabs); None runs them in a worker thread.
    workers : ThreadPoolExecutor, optional
        Where gaits and pictures are computed (shared); None makes one of two threads.
    live_axes : dict, optional
        Axes of the live plane (default: the paper's 40 x 45).
    document : bokeh.document.Document, optional
        The tab's page (the app factory passes it); without one, updates apply at once.
    stopping : threading.Event, optional
        Set when the server stops: work failing after it is dropped without a traceback.
    planes : SharedPlanes, optional
        Live planes shared by every tab (default: this session's own, in ``process_pool``).

    Examples
    --------
    >>> session = ExploreSession(live=False)  # no plane yet, nothing computed
    >>> session.controls().kind
    'linear-knee'
    """

    def __init__(self, plane: Plane | None = None, *, process_pool=None, workers: ThreadPoolExecutor | None = None,
                 live: bool = True, live_axes: dict | None = None, document=None,
                 stopping: threading.Event | None = None, planes: SharedPlanes | None = None) -> None:
        # the page's document only when the server made this session for a tab: taken from
        # pn.state here, a session built outside a tab could pick up a running server's
        # document and send its updates to that page instead of its own panels
        self._doc = document if document is not None and document.session_context else None
        self._pool = process_pool
        self._stopping = stopping  # set by the server when it stops (``Running.stop``)
        self._workers = workers or ThreadPoolExecutor(2, thread_name_prefix="segslip-explore")
        # animations take seconds: their own thread, so clicks never queue behind them
        self._painter = ThreadPoolExecutor(1, thread_name_prefix="segslip-explore-animation")
        self._stored = plane is not None
        self._live_axes = live_axes
        self._lock = threading.Lock()
        self._generation = {"plane": 0, "design": 0}
        self.counts = {"clicks": 0, "clicks_answered": 0, "clicks_superseded": 0, "resolves": 0,
                       "resolves_superseded": 0, "control_changes": 0,
                       "planes_shown": 0, "errors": 0}
        self.plane: Plane | None = plane
        self.design: DesignResult | None = None
        self.pins: list[DesignResult] = []
        self._plane_job: Future | None = None
        # live planes, shared by every tab when the server passes them
        self._planes = planes if planes is not None else SharedPlanes(process_pool)
        self._design_plane: Plane | None = None  # the plane the shown design's PI is relative to
        self._pin_pictures: dict[int, bytes | None] = {}
        self.closed = False  # set when the tab's document is gone
        self._build_widgets(plane.controls if plane is not None else DesignControls())
        self._build_map()
        self.front = front_plot(self._on_front_pick)  # the trade-off front, under the map
        self._build_design_panel()
        if plane is not None:
            self._show_plane(plane)
        elif live:
            self.request_plane()

    # ------------------------------------------------------------------ building
    def _build_widgets(self, controls: DesignControls) -> None:
        self.widgets: dict[str, Any] = {}
        for name, (label, kind, choices) in CONTROLS.items():
            value = getattr(controls, name)
            if kind == "select":
                widget = pn.widgets.Select(label=label, options=list(choices), value=value, width=200)
            else:
                widget = pn.widgets.FloatInput(label=label, value=float(value), width=200)
            widget.css_classes = [f"segslip-control-{name}"]
            widget.disabled = self._stored and name not in ROBOT_CONTROLS
            widget.param.watch(lambda event, n=name: self._on_control(n), "value")
            self.widgets[name] = widget
        self._enable_kind_controls()
        if self._stored:
            grid = ["axes of the store"]
        elif self._live_axes is not None:
            counts = [len(a) if isinstance(a, (list, tuple)) else int(a["num"]) for a in
                      (self._live_axes["segment_ratio"], self._live_axes["knee_angle"])]
            grid = [f"given axes {counts[0]} x {counts[1]}"]
        else:
            grid = list(RESOLUTIONS)
        self.resolution = pn.widgets.Select(label="live plane", options=grid, width=200,
                                            disabled=self._stored or self._live_axes is not None)
        self.resolution.param.watch(lambda event: self._on_control("resolution"), "value")
        # outlined buttons, the chosen one filled: the choice reads at a glance
        self.quantity = pn.widgets.RadioButtonGroup(options=list(MAP_QUANTITIES)[:1], value="e*",
                                                    color="primary", variant="outline",
                                                    css_classes=["segslip-quantity"], stylesheets=[FOCUS_RING])
        self.quantity.param.watch(lambda event: self._redraw_map(), "value")
        self.message = pn.pane.Alert("", alert_type="danger", visible=False, css_classes=["segslip-message"])
        self.progress = pn.indicators.Progress(value=0, max=100, width=320, visible=False, bar_color="primary")
        self.status = pn.pane.HTML("", css_classes=["segslip-status"])

    def _build_map(self) -> None:
        self.source = ColumnDataSource(data={k: [] for k in ("row", "col", "left", "right", "bottom", "top",
                                                             "ratio", "angle", "value", "shown", "reason", "cost",
                                                             "omega", "pi", "eig")})
        self.optimum_source = ColumnDataSource(data={"x": [], "y": [], "label": []})
        self.picked_source = ColumnDataSource(data={"left": [], "right": [], "bottom": [], "top": []})
        self.cursor_source = ColumnDataSource(data={"left": [], "right": [], "bottom": [], "top": []})
        self.cursor: tuple[int, int] | None = None  # (row, column) of the keyboard cursor
        self.keys = CellKeys(width=MAP_WIDTH)
        self._keys_handled = 0
        self.keys.param.watch(self._on_keys, "pressed")
        self.pinned_source = ColumnDataSource(data={"x": [], "y": [], "label": []})
        self.mapper = LinearColorMapper(palette=Viridis256, nan_color=FAILURE_COLOR, low=0, high=1)
        x_scale, y_scale = self._axis_scales()
        # no title inside the figure: Bokeh draws it on the toolbar's row and clips it at the
        # canvas, so a store's long title ran under the toolbar; the title is a wrapping line
        # of text above the figure instead (``map_title``)
        self.map_title = pn.pane.HTML("", css_classes=["segslip-map-title"], width=MAP_WIDTH,
                                      styles={"font-weight": "bold", "font-size": "95%"})
        fig = figure(name="segslip-map", width=MAP_WIDTH, height=520, x_axis_type=x_scale, y_axis_type=y_scale,
                     tools="pan,wheel_zoom,reset,save", toolbar_location="above", title=None,
                     x_axis_label="segment ratio lambda = thigh / shank", y_axis_label="rest knee angle phi0 [deg]")
        cells = fig.quad(left="left", right="right", bottom="bottom", top="top", source=self.source,
                         fill_color={"field": "value", "transform": self.mapper},
                         # outlined in their own colour: unoutlined quads show white antialiasing seams
                         line_color={"field": "value", "transform": self.mapper}, line_width=1,
                         selection_fill_alpha=1.0, nonselection_fill_alpha=1.0, name="cells")
        fig.quad(left="left", right="right", bottom="bottom", top="top", source=self.cursor_source,
                 fill_color=None, line_color="white", line_width=2, line_dash="dashed")
        fig.quad(left="left", right="right", bottom="bottom", top="top", source=self.picked_source,
                 fill_color=None, line_color="#d62728", line_width=2.5)
        # filled dark, ringed white: seen on every colour of the map
        pinned_style = dict(marker="circle", size=10, fill_color="black", line_color="white", line_width=1.5)
        optimum_style = dict(marker="star", size=18, fill_color="#d62728", line_color="white", line_width=1.2)
        fig.scatter("x", "y", source=self.pinned_source, **pinned_style)
        fig.scatter("x", "y", source=self.optimum_source, **optimum_style)
        # the legend draws an item from its renderer's first point: a renderer with no point
        # (no pin yet, no optimum of the eigenvalue) gives a blank icon, so the legend has
        # its own renderers of one point off every axis (NaN is drawn nowhere)
        pinned = fig.scatter([math.nan], [math.nan], **pinned_style)
        optimum = fig.scatter([math.nan], [math.nan], **optimum_style)
        fig.grid.visible = False  # grid lines would stripe the cells
        # below the axes, outside the frame: inside it a legend hides cells and swallows their clicks
        fig.add_layout(Legend(items=[("pinned", [pinned]), ("optimum", [optimum])], orientation="horizontal",
                              location="center", label_text_font_size="9pt", border_line_color=None,
                              # Bokeh draws a marker at a fraction of the glyph box: the default
                              # 20 px box leaves the pinned circle and the star a dot
                              glyph_width=32, glyph_height=32), "below")
        hover = HoverTool(renderers=[cells], tooltips=[("lambda", "@ratio{0.000}"), ("phi0", "@angle{0.0} deg"),
                                                      ("shown", "@shown"), ("e*", "@cost"),
                                                      ("omega", "@omega"), ("PI", "@pi"), ("eigenvalue", "@eig"),
                                                      ("status", "@reason")])
        fig.add_tools(hover)
        # every click reaches the server: Bokeh reports a tap within 300 ms of the previous
        # one as a DoubleTap (and the tap tool ignores it), and a selection that does not
        # change (the same cell again) fires nothing; a counter makes each click a change
        self.click_source = ColumnDataSource(data={"x": [], "y": [], "n": []}, name="segslip-clicks")
        forward = CustomJS(args={"clicks": self.click_source}, code="""
            const n = (clicks.data.n.length ? clicks.data.n[0] : 0) + 1;
            clicks.data = {x: [cb_obj.x], y: [cb_obj.y], n: [n]};""")
        fig.js_on_event(events.Tap, forward)
        fig.js_on_event(events.DoubleTap, forward)
        self.click_source.on_change("data", self._on_click_data)
        self.color_bar = ColorBar(color_mapper=self.mapper, width=12, title="", title_text_font_size="9pt",
                                  title_standoff=6)
        fig.add_layout(self.color_bar, "right")
        self.figure = fig

    def _axis_scales(self) -> tuple[str, str]:
        """Bokeh axis types of the map (x: segment ratio, y: knee angle): a stored plane's
        recorded scales, or the live axes' ``scale`` (a list of values is drawn linear)."""
        if self.plane is not None:
            return self.plane.x_scale, self.plane.y_scale
        axes = self._axes()
        return tuple("log" if isinstance(axes[name], dict) and axes[name].get("scale") == "log" else "linear"
                     for name in ("segment_ratio", "knee_angle"))  # type: ignore[return-value]

    def _build_design_panel(self) -> None:
        self.design_title = pn.pane.Markdown("### Click a cell of the map to solve its gait",
                                             css_classes=["segslip-design-title"])
        self.stale = pn.pane.Alert("", alert_type="warning", visible=False, css_classes=["segslip-stale"])
        self.numbers = pn.pane.HTML("", css_classes=["segslip-numbers"], width=300)
        self.si_numbers = pn.pane.HTML("", css_classes=["segslip-si"], width=300)
        # drawn by Bokeh in the browser from the design's data: a click sends a few
        # kilobytes instead of a PNG rendered on the server (about 0.5 s a click)
        self.gait_view = GaitView()
        # shown and hidden through a column around each: Panel's Bokeh pane fails when its
        # own visibility changes over a Bokeh layout (it copies the layout's style sheets)
        self.gait_pane = pn.Column(pn.pane.Bokeh(self.gait_view.layout), visible=False, css_classes=["segslip-gait"])
        self.animation = pn.Column(pn.pane.Bokeh(self.gait_view.animation), visible=False,
                                   css_classes=["segslip-animation"])
        self.animation_note = pn.pane.Markdown("", css_classes=["segslip-animation-note"])
        self.pin_button = pn.widgets.Button(label="Pin this design", color="primary", disabled=True,
                                            css_classes=["segslip-pin"])
        self.pin_button.on_click(lambda event: self.pin())
        self.animate_button = pn.widgets.Button(label="Animate a few strides", color="light", disabled=True,
                                                css_classes=["segslip-animate"])
        self.animate_button.on_click(lambda event: self.animate())
        self.toml_download = pn.widgets.FileDownload(callback=lambda: self._download("toml"), filename="design.toml",
                                                     label="TOML spec", disabled=True, color="light")
        self.json_download = pn.widgets.FileDownload(callback=lambda: self._download("json"), filename="design.json",
                                                     label="JSON", disabled=True, color="light")
        self.pins_row = pn.Row(css_classes=["segslip-pins"])

    def layout(self):
        """The page (a Panel template)."""
        template = pn.template.FastListTemplate(title="segslip explore: the design plane", sidebar_width=250,
                                                accent="#1f77b4", theme_toggle=False, design=_local_fast_design())
        template.sidebar.append(SkipLink())
        template.sidebar.append(pn.pane.Markdown("**Design**" if not self._stored else
                                                 "**Design** (fixed by the store)"))
        template.sidebar.extend(self.widgets[name] for name in CONTROLS if name not in ROBOT_CONTROLS)
        template.sidebar.append(self.resolution)
        template.sidebar.append(pn.pane.Markdown("**Robot (SI)**"))
        template.sidebar.extend(self.widgets[name] for name in ROBOT_CONTROLS)
        left = pn.Column(self.quantity, self.progress, self.message, self.map_title,
                         pn.pane.Bokeh(self.figure, sizing_mode="fixed"), self.keys,
                         self.status, pn.pane.Bokeh(self.front.figure, sizing_mode="fixed"))
        right = pn.Column(self.design_title, self.stale, pn.Row(self.numbers, self.si_numbers),
                          pn.Row(self.pin_button, self.animate_button, self.toml_download, self.json_download),
                          self.gait_pane,
                          self.animation_note, self.animation)
        # wraps: the design column goes under the map when the window is too narrow for both
        template.main.append(pn.FlexBox(left, right, flex_wrap="wrap", align_content="flex-start"))
        template.main.append(pn.pane.Markdown("### Pinned designs"))
        template.main.append(self.pins_row)
        return template

    # ------------------------------------------------------------------ threads
    def _ui(self, function: Callable, *args) -> None:
        """Run ``function(*args)`` on the page's event loop (directly when there is no page)."""
        def guarded():
            try:
                function(*args)
            except Exception:  # a bug must not kill the session: log it, count it, say it
                self.counts["errors"] += 1
                LOG.exception("segslip explore: page update failed")
                self._say("internal error while updating the page (see the server log)")

        if self._doc is None:
            guarded()
            return
        if self.closed:
            return
        try:
            self._doc.add_next_tick_callback(guarded)
        except Exception:  # the tab was closed and Bokeh destroyed its document: nobody to show it to
            self.closed = True
            LOG.debug("segslip explore: result for a closed tab dropped")

    def _failed_on_stop(self, what: str) -> bool:
        """Whether the server is stopping: its pools are shut down under running work, whose
        failure then is no error, and a traceback after the stop line would be noise."""
        if self._stopping is not None and self._stopping.is_set():
            LOG.debug("segslip explore: %s while the server stopped", what)
            return True
        return False

    def _next(self, what: str) -> int:
        with self._lock:
            self._generation[what] += 1
            return self._generation[what]

    def _current(self, what: str, generation: int) -> bool:
        with self._lock:
            return self._generation[what] == generation

    def _say(self, text: str) -> None:
        self.message.object = html.escape(text)
        self.message.visible = bool(text)

    # ------------------------------------------------------------------ controls and planes
    def controls(self) -> DesignControls:
        """The controls' values (not yet validated)."""
        values = {name: widget.value for name, widget in self.widgets.items()}
        base = self.plane.controls if self._stored and self.plane is not None else DesignControls()
        if self._stored:
            values = {name: values[name] for name in ROBOT_CONTROLS}
        return base.replace(**values)

    def _on_control(self, name: str) -> None:
        self.counts["control_changes"] += 1
        if name == "kind":
            self._enable_kind_controls()
        if name in ROBOT_CONTROLS and self.design is not None:
            self._mark_stale("The robot changed: solving this design for it...")
            self.solve(self.design.segment_ratio, self.design.knee_angle)
        if not self._stored and name not in ROBOT_CONTROLS:
            # the shown design is re-solved when the new plane arrives: its PI is relative to that plane
            if self.design is not None:
                self._mark_stale("The controls changed: this design is re-solved when the new map arrives.")
            if self.request_plane() is None and self.design is not None:
                self._mark_stale("Shown for the previous controls: a control value is not valid (see above).")
        if self.pins:
            self._redraw_pins()

    def _enable_kind_controls(self) -> None:
        """Disable the controls the chosen leg kind ignores (p1, p2 of the rotational knee)."""
        if self._stored:
            return
        takes = leg_class(self.widgets["kind"].value).settings
        for name in ("p1", "p2"):
            self.widgets[name].disabled = name not in takes

    def _mark_stale(self, text: str) -> None:
        """Say that the shown design is not (yet) the one of the current controls."""
        self.stale.object = html.escape(text)
        self.stale.visible = bool(text)

    def _axes(self) -> dict:
        if self._live_axes is not None:
            return self._live_axes
        n_ratio, n_angle = RESOLUTIONS[self.resolution.value]
        return {"segment_ratio": {**PAPER_AXES["segment_ratio"], "num": n_ratio},
                "knee_angle": {**PAPER_AXES["knee_angle"], "num": n_angle}}

    def request_plane(self) -> Future | None:
        """Compute the live plane of the current controls in the background (shared by
        every tab: ``SharedPlanes``); the old map stays until the new one arrives. A bad
        control value is shown, nothing computed. The future is done once the plane is
        handed to the page (or dropped as overtaken)."""
        controls = self.controls()
        try:
            controls.validate()
            job = self._planes.get(controls, self._axes())
        except ValueError as error:
            self._say(str(error))
            return None
        self._say("")
        generation = self._next("plane")
        self.progress.value, self.progress.visible = int(100 * job.done / max(job.total, 1)), True
        self.status.object = "computing the plane..."
        handed = Future()
        job.listen(lambda job: self._current("plane", generation) and self._ui(self._plane_progress, job,
                                                                                  generation))
        job.future.add_done_callback(lambda future: self._plane_done(future, generation, handed))
        self._plane_job = handed
        return handed

    def _plane_progress(self, job, generation: int) -> None:
        if not self._current("plane", generation) or job.future.done():
            return
        self.progress.value = int(100 * job.done / max(job.total, 1))
        if self._planes.cold and job.done == 0:
            # nothing else moves while numba compiles: say what runs, and how far it is
            self.status.object = (f"<span class='segslip-compiling'><b>One-time compile</b> of segslip's numba "
                                  f"core (a fresh install or an updated core): {compiled_functions()} compiled "
                                  f"functions cached so far, {job.seconds:.0f} s. Later starts load them in "
                                  f"seconds.</span>")
        else:
            self.status.object = f"computing the plane: {job.done} of {job.total} cells, {job.seconds:.0f} s"

    def _plane_done(self, future: Future, generation: int, handed: Future) -> None:
        try:
            if not self._current("plane", generation):  # overtaken: the newer request shows its own
                return
            try:
                plane = future.result()
            except ValueError as error:
                self._ui(self._say, str(error))
                return
            except Exception:
                if self._failed_on_stop("the plane failed"):
                    return
                self.counts["errors"] += 1
                LOG.error("segslip explore: the plane failed", exc_info=future.exception())
                self._ui(self._say, "the plane could not be computed (see the server log)")
                return
            # a copy: the plane is shared with other tabs, the generation is this tab's
            self._ui(self._show_plane, dataclasses.replace(plane, generation=generation))
        finally:
            handed.set_result(None)

    def _set_progress(self, percent: int) -> None:
        self.progress.value = percent

    def _show_plane(self, plane: Plane) -> None:
        self.plane = plane
        self.counts["planes_shown"] += 1
        self.progress.visible = False
        self.quantity.options = plane.quantities
        if self.quantity.value not in plane.quantities:
            self.quantity.value = plane.quantities[0]
        self._redraw_map()
        self.front.show(plane)
        counts = describe(plane)
        if self.design is not None and plane is not self._design_plane:
            self.solve(self.design.segment_ratio, self.design.knee_angle)
        self.status.object = (f"<span class='segslip-plane-generation' data-generation='{plane.generation}'>"
                              f"{html.escape(plane.title)}</span>: {counts['with_gait']} of {counts['cells']} cells "
                              f"have a gait, {counts['without']} grey (hover for the reason); "
                              f"{plane.seconds:.1f} s")

    def _redraw_map(self) -> None:
        plane = self.plane
        if plane is None:
            return
        quantity = self.quantity.value
        data = map_columns(plane, quantity)
        finite = [v for v in data["value"] if math.isfinite(v)]
        if MAP_QUANTITIES[quantity][0] in BOOLEAN_QUANTITIES:  # yes/no: two colours, ticks named
            self.mapper.palette, self.mapper.low, self.mapper.high = list(BOOLEAN_PALETTE), -0.5, 1.5
            self.color_bar.ticker = FixedTicker(ticks=[0, 1])
            self.color_bar.major_label_overrides = {0: "no", 1: "yes"}
        else:
            low, high = (min(finite), max(finite)) if finite else (0.0, 1.0)
            self.mapper.palette = Viridis256
            self.mapper.low, self.mapper.high = (low, high) if high > low else (low - 0.5, high + 0.5)
            self.color_bar.ticker = BasicTicker()
            self.color_bar.major_label_overrides = {}
        self.color_bar.title = color_bar_title(quantity)
        self.source.data = data
        best = plane.optimum(quantity)
        if best is None:
            self.optimum_source.data = {"x": [], "y": [], "label": []}
        else:
            ratio, angle = plane.cell(*best)
            self.optimum_source.data = {"x": [ratio], "y": [angle], "label": [quantity]}
        self.map_title.object = html.escape(f"{MAP_QUANTITIES[quantity][1]}: {plane.title}")
        self.figure.x_range = Range1d(data["left"][0], data["right"][len(plane.segment_ratios) - 1])
        self.figure.y_range = Range1d(min(data["bottom"]), max(data["top"]))

    # ------------------------------------------------------------------ designs
    def _on_click_data(self, attr, old, new) -> None:
        if new.get("x") and new.get("y"):
            self.click_at(float(new["x"][0]), float(new["y"][0]))

    def _on_keys(self, event) -> None:
        fresh, self._keys_handled = event.new[self._keys_handled:], len(event.new)
        for name in fresh:
            self.key(name)

    def key(self, name: str) -> Future | None:
        """A key on the map's keyboard strip: an arrow moves the cursor one cell (it starts
        on the shown design, else the middle), Enter or Space solves the cell under it."""
        plane = self.plane
        if plane is None:
            return None
        rows, columns = len(plane.knee_angles), len(plane.segment_ratios)
        if self.cursor is None:
            self.cursor = self._cell_of_design() or (rows // 2, columns // 2)
        row, column = self.cursor
        moves = {"ArrowUp": (1, 0), "ArrowDown": (-1, 0), "ArrowLeft": (0, -1), "ArrowRight": (0, 1)}
        if name in moves:
            self.cursor = (min(max(row + moves[name][0], 0), rows - 1),
                           min(max(column + moves[name][1], 0), columns - 1))
            self._draw_cursor()
            return None
        if name in ("Enter", " "):
            return self.click(row, column)
        return None

    def _cell_of_design(self) -> tuple[int, int] | None:
        plane, design = self.plane, self.design
        if plane is None or design is None:
            return None
        rows = np.flatnonzero(plane.knee_angles == design.knee_angle)
        columns = np.flatnonzero(plane.segment_ratios == design.segment_ratio)
        return (int(rows[0]), int(columns[0])) if rows.size and columns.size else None

    def _draw_cursor(self) -> None:
        data = self.source.data
        for i, (row, column) in enumerate(zip(data["row"], data["col"])):
            if (row, column) == self.cursor:
                self.cursor_source.data = {"left": [data["left"][i]], "right": [data["right"][i]],
                                           "bottom": [data["bottom"][i]], "top": [data["top"][i]]}
                return

    def click_at(self, x: float, y: float) -> Future | None:
        """A click at map coordinates (segment ratio x, knee angle y): solve the cell under
        it; None outside the cells."""
        if self.plane is None or not (math.isfinite(x) and math.isfinite(y)):
            return None
        data = self.source.data  # the quads drawn: the cell is the one the user saw under the pointer
        left, right = np.asarray(data["left"], float), np.asarray(data["right"], float)
        bottom, top = np.asarray(data["bottom"], float), np.asarray(data["top"], float)
        inside = np.flatnonzero((np.minimum(left, right) <= x) & (x < np.maximum(left, right))
                                & (np.minimum(bottom, top) <= y) & (y < np.maximum(bottom, top)))
        if inside.size == 0:
            return None
        index = int(inside[0])
        return self.click(int(data["row"][index]), int(data["col"][index]))

    def _on_front_pick(self, index: int) -> Future | None:
        """A click on the front plot: solve that design, as a click on its cell does."""
        data = self.front.source.data
        if self.plane is None or not 0 <= index < len(data["row"]):
            return None
        return self.click(int(data["row"][index]), int(data["column"][index]))

    def click(self, row: int, column: int) -> Future | None:
        """A click on cell (row, column): solve that design in the background."""
        if self.plane is None:
            return None
        self.counts["clicks"] += 1
        ratio, angle = self.plane.cell(row, column)
        return self.solve(ratio, angle, click=True)

    def solve(self, segment_ratio: float, knee_angle: float, *, click: bool = False) -> Future | None:
        """Solve one design (``solve_design``) off the event loop and show it (``click``:
        counted as a click answered; a re-solve after a control change is not)."""
        controls = self.controls()
        plane = self.plane
        generation = self._next("design")
        self.design_title.object = f"### Solving lambda {segment_ratio:.6g}, phi0 {knee_angle:.6g} deg..."
        return self._workers.submit(self._design_task, controls, segment_ratio, knee_angle, plane, generation, click)

    def _design_task(self, controls, segment_ratio, knee_angle, plane, generation, click=False) -> DesignResult | None:
        answered = "clicks_answered" if click else "resolves"
        if not self._current("design", generation):  # a newer click came while this one queued
            self.counts[answered] += 1
            self.counts["clicks_superseded" if click else "resolves_superseded"] += 1
            return None
        reference = plane.pi_reference if plane is not None else None
        try:
            result = solve_design(controls, segment_ratio, knee_angle, pi_reference=reference)
        except ValueError as error:
            self._ui(self._say, str(error))
            if self.design is not None:
                self._ui(self._mark_stale, "Shown for the previous controls: a control value is not valid "
                                           "(see above).")
            self.counts[answered] += 1
            return None
        except Exception:
            if self._failed_on_stop("solving a design failed"):
                return None
            self.counts["errors"] += 1
            LOG.exception("segslip explore: solving a design failed")
            self._ui(self._say, "the design could not be solved (see the server log)")
            return None
        self.counts[answered] += 1
        if not self._current("design", generation):
            self.counts["clicks_superseded" if click else "resolves_superseded"] += 1
            return result
        try:
            self._draw_design(result, generation, plane)
        except Exception:
            if self._failed_on_stop("drawing a design failed"):
                return None
            self.counts["errors"] += 1
            LOG.exception("segslip explore: drawing a design failed")
            self._ui(self._say, "the design could not be drawn (see the server log)")
        return result

    def _draw_design(self, result: DesignResult, generation: int, plane: Plane | None = None) -> None:
        view = gait_view_data(result) if result.ok else None
        if self._current("design", generation):
            self._ui(self._show_design, result, view, generation, plane)

    def animate(self) -> Future | None:
        """Draw the shown design's animation (a GIF of a few strides) in the background."""
        result = self.design
        if result is None or not result.ok:
            return None
        self.animate_button.disabled = True
        self.animation_note.object = "*computing the frames...*"
        generation = self._generation["design"]
        return self._painter.submit(self._animation_task, result, generation)

    def _animation_task(self, result: DesignResult, generation: int) -> None:
        try:
            frames = animation_view_data(result)
        except Exception:
            if self._failed_on_stop("the animation failed"):
                return None
            self.counts["errors"] += 1
            LOG.exception("segslip explore: the animation failed")
            self._ui(self._say, "the animation could not be drawn (see the server log)")
            return
        if self._current("design", generation):
            self._ui(self._show_animation, frames, generation)

    def _show_design(self, result: DesignResult, view: dict | None, generation: int,
                     plane: Plane | None = None) -> None:
        if not self._current("design", generation):  # a newer solve was asked for while this one was queued
            return
        self.design = result
        self._design_plane = plane
        self._say("")
        if plane is not self.plane:  # solved on a plane since replaced: its PI is of the old one
            self._mark_stale("The map changed while this design was solved: solving it again...")
            self.solve(result.segment_ratio, result.knee_angle)
        elif result.controls != self.controls():
            self._mark_stale("Shown for other controls than the current ones.")
        else:
            self._mark_stale("")
        self.design_title.object = (f"### {result.label}" if result.ok else
                                    f"### {result.label}: no gait")
        self.numbers.object = numbers_html(result, generation)
        self.si_numbers.object = si_html(result)
        if view is not None:
            self.gait_view.show(view, generation)
        else:
            self.gait_view.clear()
        self.gait_pane.visible = view is not None
        self.animation.visible = False
        self.animation_note.object = ""
        for button in (self.pin_button, self.toml_download, self.json_download):
            button.disabled = False
        self.animate_button.disabled = not result.ok
        self.picked_source.data = self._cell_box(result)

    def _show_animation(self, frames: dict, generation: int) -> None:
        if not self._current("design", generation):  # another design was shown meanwhile
            return
        self.gait_view.play(frames)
        self.animation.visible = True
        self.animate_button.disabled = False
        self.animation_note.object = "**A few strides** (the periodic gait repeated):"

    def _cell_box(self, result: DesignResult) -> dict:
        data = self.source.data
        for i, (ratio, angle) in enumerate(zip(data["ratio"], data["angle"])):
            if ratio == result.segment_ratio and angle == result.knee_angle:
                return {"left": [data["left"][i]], "right": [data["right"][i]], "bottom": [data["bottom"][i]],
                        "top": [data["top"][i]]}
        return {"left": [], "right": [], "bottom": [], "top": []}

    def _download(self, form: str):
        if self.design is None:
            return io.StringIO("")
        return io.StringIO(design_toml(self.design) if form == "toml" else design_json(self.design))

    # ------------------------------------------------------------------ pins
    def pin(self) -> None:
        """Pin the shown design (at most three; the oldest leaves first)."""
        if self.design is None:
            return
        if any(p.segment_ratio == self.design.segment_ratio and p.knee_angle == self.design.knee_angle
               and p.controls == self.design.controls for p in self.pins):
            return
        self.pins = (self.pins + [self.design])[-MAX_PINS:]
        self._redraw_pins()

    def unpin(self, index: int) -> None:
        """Remove pin ``index``."""
        if 0 <= index < len(self.pins):
            del self.pins[index]
            self._redraw_pins()

    def _redraw_pins(self) -> None:
        kept = {id(p) for p in self.pins}
        self._pin_pictures = {key: png for key, png in self._pin_pictures.items() if key in kept}
        self.pins_row.objects = [self._pin_card(i, result) for i, result in enumerate(self.pins)]
        self.pinned_source.data = {"x": [p.segment_ratio for p in self.pins], "y": [p.knee_angle for p in self.pins],
                                   "label": [p.label for p in self.pins]}

    def _pin_card(self, index: int, result: DesignResult):
        remove = pn.widgets.Button(label="Unpin", color="light", width=80)
        remove.on_click(lambda event, i=index: self.unpin(i))
        toml = pn.widgets.FileDownload(callback=lambda r=result: io.StringIO(design_toml(r)),
                                       filename=f"design-{index + 1}.toml", label="TOML", color="light",
                                       width=90)
        data = pn.widgets.FileDownload(callback=lambda r=result: io.StringIO(design_json(r)),
                                       filename=f"design-{index + 1}.json", label="JSON", color="light",
                                       width=90)
        if result.ok and id(result) not in self._pin_pictures:  # drawn once: cards are rebuilt on control changes
            self._pin_pictures[id(result)] = gait_png(result)
        picture = pn.pane.PNG(self._pin_pictures[id(result)], width=440) if result.ok else pn.pane.Markdown(
            f"**No gait:** {html.escape(result.reason)}")
        changed = controls_changed(result.controls, self.controls())
        note = pn.pane.HTML(f"<p class='segslip-pin-stale'><b>Solved for other controls:</b> {html.escape(changed)}</p>"
                            if changed else "")
        return pn.Card(note, pn.pane.HTML(numbers_html(result, None, compact=True)), picture,
                       pn.Row(toml, data, remove), title=f"{index + 1}: {result.label}", collapsible=False,
                       width=470, css_classes=["segslip-pin-card"])


def controls_changed(old: DesignControls, new: DesignControls) -> str:
    """The controls that differ, as "stiffness r 20 (now 15), ..." (empty when none do)."""
    labels = {name: label for name, (label, _, _) in CONTROLS.items()}
    return ", ".join(f"{labels.get(name, name)} {_fmt(getattr(old, name))} (now {_fmt(getattr(new, name))})"
                     for name in DesignControls.__dataclass_fields__ if getattr(old, name) != getattr(new, name))


# ---------------------------------------------------------------------- tables
NUMBER_ROWS = (("touchdown_angle_deg", "touchdown angle [deg]"), ("eigenvalue", "eigenvalue"),
               ("stable", "self-stable"), ("cost_of_locomotion", "e*"), ("mobility", "omega"),
               ("performance_index", "PI (vs the plane)"), ("peak_leg_force", "peak leg force [m g]"),
               ("peak_knee_torque", "peak knee torque [m g l0]"), ("peak_knee_joint_force", "peak knee joint force [m g]"),
               ("peak_spring_force", "peak spring force [m g]"), ("stride_length", "stride length [l0]"),
               ("stride_time", "stride time [sqrt(l0/g)]"))
COMPACT_ROWS = ("touchdown_angle_deg", "eigenvalue", "cost_of_locomotion", "mobility", "performance_index",
                "peak_knee_torque")
SI_ROWS = (("leg_stiffness_n_per_m", "leg stiffness k [N/m]"), ("thigh_m", "thigh [m]"), ("shank_m", "shank [m]"),
           ("knee_spring_constant", "knee spring"), ("apex_speed_mps", "apex speed [m/s]"),
           ("stride_length_m", "stride length [m]"), ("stride_time_s", "stride time [s]"),
           ("peak_leg_force_n", "peak leg force [N]"), ("peak_knee_torque_nm", "peak knee torque [N m]"),
           ("energy_per_stride_j", "energy per stride [J]"), ("mean_power_w", "mean power [W]"))


def _row(key: str, label: str, value: Any) -> str:
    shown = _fmt(value)
    exact = repr(value) if isinstance(value, float) else shown
    # the hover (title) gives the full double: what a copy or a recomputation needs
    return (f"<tr><td>{label}</td><td class='segslip-value' data-key='{key}' data-value='{exact}' "
            f"title='{exact}' style='text-align:right'>{shown}</td></tr>")


def numbers_html(result: DesignResult, generation: int | None, *, compact: bool = False) -> str:
    """The numbers of a design as an HTML table (full precision in ``data-value``)."""
    marker = f" data-generation='{generation}'" if generation is not None else ""
    head = (f"<div class='segslip-design' data-ok='{str(result.ok).lower()}' data-ratio='{result.segment_ratio!r}' "
            f"data-angle='{result.knee_angle!r}'{marker}>")
    if not result.ok:
        return (head + f"<p class='segslip-reason'><b>No periodic gait.</b> {html.escape(result.reason)}</p>"
                "<p>The map's cell may differ: the map scans 16 touchdown angles per cell, the click 181.</p></div>")
    keys = [row for row in NUMBER_ROWS if not compact or row[0] in COMPACT_ROWS]
    rows = "".join(_row(key, label, result.numbers.get(key)) for key, label in keys)
    return head + f"<table style='font-size:90%'>{rows}</table></div>"


def si_html(result: DesignResult) -> str:
    """The design for the robot of the controls, in SI."""
    si = result.si
    title = (f"<b>Robot</b> {si['mass_kg']:g} kg, leg {si['leg_length_m']:g} m, k = "
             f"{si['leg_stiffness_n_per_m']:.4g} N/m (r = {si['relative_stiffness']:g})")
    rows = "".join(_row(key, label + (f" [{si['knee_spring_unit']}]" if key == "knee_spring_constant" else ""),
                        si.get(key)) for key, label in SI_ROWS if key in si)
    return f"<div class='segslip-si-table'>{title}<table style='font-size:90%'>{rows}</table></div>"


def create_app(plane: Plane | None = None, *, process_pool=None, workers=None, sessions: list | None = None,
               live_axes: dict | None = None, stopping: threading.Event | None = None,
               planes: SharedPlanes | None = None):
    """A Panel app factory for ``pn.serve``: a new ``ExploreSession`` per tab.

    Parameters
    ----------
    plane : Plane, optional
        A stored plane; None computes planes live.
    process_pool, workers : executors, optional
        Shared by every tab (see ``ExploreSession``).
    sessions : list, optional
        Collects the sessions (the tests and the load check read them).
    live_axes : dict, optional
        Axes of live planes (default: the paper's).
    stopping : threading.Event, optional
        Set when the server stops (see ``ExploreSession``).
    planes : SharedPlanes, optional
        Live planes shared by every tab (default: one set for this app, in ``process_pool``).

    Returns
    -------
    callable
        Makes one tab's page.
    """
    shared = planes if planes is not None or plane is not None else SharedPlanes(process_pool)

    def app():
        session = ExploreSession(plane, process_pool=process_pool, workers=workers, live_axes=live_axes,
                                 document=pn.state.curdoc, stopping=stopping, planes=shared)
        if sessions is not None:
            sessions.append(session)
        return session.layout()

    return app
