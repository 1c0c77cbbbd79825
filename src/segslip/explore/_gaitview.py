"""The clicked design's gait and animation as Bokeh figures, drawn in the browser.

The server sends the data (``_figures.gait_view_data``, ``_figures.animation_view_data``)
and the browser draws it: a click costs the page a few kilobytes instead of a
matplotlib PNG rendered on the server (about 0.5 s), and the animation is played by the
browser from its frames (a timer in JavaScript) instead of a GIF rendered in seconds.
The sources the animation's timer writes are not synced back (``syncable=False``): the
server never needs them, and 25 updates a second would otherwise travel to it.
"""

from __future__ import annotations

from bokeh.layouts import column, row
from bokeh.models import BoxAnnotation, ColumnDataSource, CustomJS, LabelSet, Range1d, Span
from bokeh.plotting import figure

BLUE, ORANGE, GREEN = "#1f77b4", "#ff7f0e", "#2ca02c"
FPS = 25  # frames a second, as segslip.plots.animate


class GaitView:
    """The gait view (``layout``: the hip path with three legs over three time series)
    and the animation (``animation``), with ``show(data)``, ``play(frames)`` and ``clear()``.

    Examples
    --------
    >>> from segslip.explore import DesignControls, solve_design
    >>> from segslip.explore._figures import gait_view_data
    >>> view = GaitView()
    >>> view.show(gait_view_data(solve_design(DesignControls(), 1.0, 110.0)), generation=3)
    >>> view.sources["path"].data["generation"][0], len(view.sources["path"].data["x"]) > 100
    (3, True)
    """

    def __init__(self, width: int = 600) -> None:
        self.sources = {name: ColumnDataSource(name=f"segslip-gait-source-{name}", data=dict.fromkeys(keys, []))
                        for name, keys in (
            ("path", ("x", "y", "generation")), ("stance", ("x", "y")), ("legs", ("xs", "ys", "color", "width")),
            ("labels", ("x", "y", "text")), ("series", ("t", "force", "knee", "torque")))}
        path = figure(name="segslip-gait-path", width=width, height=230, match_aspect=True, toolbar_location=None,
                      x_axis_label="x [l0]", y_axis_label="y [l0]", title="hip path; the leg at touchdown, "
                      "mid-stance and liftoff")
        # renderers[0] is the hip path; its source's "generation" names the design drawn
        # (the numbers' data-generation), so a test or benchmark knows which design it is
        path.line("x", "y", source=self.sources["path"], color=BLUE, line_width=1.2)
        path.line("x", "y", source=self.sources["stance"], color=BLUE, line_width=2.8)
        path.multi_line("xs", "ys", source=self.sources["legs"], color="color", line_width="width")
        path.add_layout(LabelSet(x="x", y="y", text="text", source=self.sources["labels"], text_font_size="8pt",
                                 text_align="center", y_offset=2))
        path.add_layout(Span(location=0.0, dimension="width", line_color="#4d4d4d", line_width=1))
        self.path = path
        self.stance_boxes = []
        plots = []
        for key, label, color in (("force", "leg force F [m g]", BLUE), ("knee", "knee angle phi [deg]", GREEN),
                                  ("torque", "knee torque tau [m g l0]", ORANGE)):
            plot = figure(name=f"segslip-gait-{key}", width=width // 3, height=180, toolbar_location=None,
                          x_axis_label="t [sqrt(l0/g)]", title=label)
            plot.title.text_font_size = "9pt"
            box = BoxAnnotation(fill_color="#d9d9d9", fill_alpha=0.5, line_alpha=0)  # the stance
            plot.add_layout(box)
            self.stance_boxes.append(box)
            plot.line("t", key, source=self.sources["series"], color=color, line_width=1.5)
            plots.append(plot)
        self.series_plots = plots
        self.layout = column(path, row(*plots))
        self._build_animation(width)

    def _build_animation(self, width: int) -> None:
        self.frames = ColumnDataSource(name="segslip-frames", data=dict.fromkeys(
            ("t", "bars_x", "bars_y", "spring_x", "spring_y", "hip_x", "hip_y", "knee_x", "knee_y"), []))
        drawn = {name: ColumnDataSource(data={"x": [], "y": []}, syncable=False)
                 for name in ("bars", "spring", "joints", "trail")}
        self.x_range, self.y_range = Range1d(-0.5, 2.5), Range1d(-0.2, 1.4)
        plot = figure(name="segslip-animation", width=width, height=200, x_range=self.x_range, y_range=self.y_range,
                      match_aspect=True, toolbar_location=None, x_axis_label="x [l0]",
                      title="a few strides (the periodic gait repeated)")
        plot.line("x", "y", source=drawn["trail"], color=BLUE, line_width=1, alpha=0.7)
        plot.line("x", "y", source=drawn["bars"], color="#262626", line_width=2.6, name="bars")
        plot.line("x", "y", source=drawn["spring"], color=ORANGE, line_width=1.1)
        plot.scatter("x", "y", source=drawn["joints"], color="#262626", size=7)
        plot.add_layout(Span(location=0.0, dimension="width", line_color="#4d4d4d", line_width=1))
        # a renderer never drawn: it puts the frames in the page's document (a source that no
        # model of the page refers to is not sent to the browser)
        plot.scatter("hip_x", "hip_y", source=self.frames, visible=False)
        # plays the frames whenever the server sends new ones; an empty set stops and clears
        play = CustomJS(args={"frames": self.frames, "fps": FPS, **drawn}, code="""
            if (frames._segslip_timer) { clearInterval(frames._segslip_timer); frames._segslip_timer = null; }
            const f = frames.data;
            const n = f.t ? f.t.length : 0;
            if (!n) { for (const s of [bars, spring, joints, trail]) s.data = {x: [], y: []}; return; }
            let i = 0;
            const step = () => {
              if (i == 0) trail.data = {x: [], y: []};
              bars.data = {x: Array.from(f.bars_x[i]), y: Array.from(f.bars_y[i])};
              spring.data = {x: Array.from(f.spring_x[i]), y: Array.from(f.spring_y[i])};
              joints.data = {x: [f.hip_x[i], f.knee_x[i]], y: [f.hip_y[i], f.knee_y[i]]};
              trail.data = {x: Array.from(f.hip_x).slice(0, i + 1), y: Array.from(f.hip_y).slice(0, i + 1)};
              i = (i + 1) % n;
            };
            step();
            frames._segslip_timer = setInterval(step, 1000 / fps);""")
        self.frames.js_on_change("data", play)
        self.animation = plot

    def show(self, data: dict, generation: int) -> None:
        """Draw a design's gait (``_figures.gait_view_data``); tagged with its generation."""
        for name, source in self.sources.items():
            source.data = {**data[name], "generation": [generation] * len(data["path"]["x"])} if name == "path" \
                else data[name]
        for box in self.stance_boxes:
            box.left, box.right = data["stance_span"]
        self.frames.data = {key: [] for key in self.frames.data}

    def play(self, frames: dict) -> None:
        """Play an animation's frames (``_figures.animation_view_data``) in the browser."""
        xs = [v for line in frames["bars_x"] for v in line if v == v] + frames["hip_x"]
        ys = [v for line in frames["bars_y"] for v in line if v == v] + frames["hip_y"]
        self.x_range.start, self.x_range.end = min(xs) - 0.3, max(xs) + 0.3
        self.y_range.start, self.y_range.end = min(min(ys), 0.0) - 0.15, max(ys) + 0.2
        self.frames.data = frames

    def clear(self) -> None:
        """No design: empty figures, no animation."""
        for source in self.sources.values():
            source.data = {key: [] for key in source.data}
        self.frames.data = {key: [] for key in self.frames.data}
