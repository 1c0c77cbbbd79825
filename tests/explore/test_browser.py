"""The page in a real browser (headless Chromium from Debian, selenium, system chromedriver):
the map appears, a clicked cell shows the gait of that design, a control change redraws the
map, two pinned designs are shown side by side. Skipped, saying why, without a browser.

Independent routes: the gait numbers on the page are compared with ``segslip.fixed_point``
called here for the same design; the redrawn map with ``segslip.sweep.run_sweep`` called
here for the changed controls."""

from __future__ import annotations

import json
import math
import os
import time
import urllib.request

import numpy as np
import pytest

import segslip

from .explore_helpers import DEEP_QUERY, TEST_AXES, wait_for

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

MAP_JS = """
const v = (window.Bokeh && Bokeh.index) ? Bokeh.index.query_one(v => v.model.name == 'segslip-map') : null;
if (!v) return null;
const cells = v.model.renderers.find(r => r.name == 'cells');
const box = v.canvas_view.el.getBoundingClientRect();
const data = cells.data_source.data;
const out = {n: data.value.length, value: Array.from(data.value), ratio: Array.from(data.ratio),
             angle: Array.from(data.angle), points: []};
for (const [x, y] of arguments[0] || []) {
  out.points.push([box.left + v.frame.x_scale.compute(x), box.top + v.frame.y_scale.compute(y)]);
}
return out;
"""


def map_state(driver, cells=()):
    """The map's cell data and the viewport pixels of ``cells`` [(ratio, angle), ...]."""
    try:
        return driver.execute_script(MAP_JS, [list(c) for c in cells])
    except Exception:  # the page's scripts are still loading
        return None


def deep(driver, selector: str):
    return driver.execute_script(DEEP_QUERY + "return deepAll(document, arguments[0], []);", selector)


def control_input(driver, name: str):
    """The <input> of control ``name`` (inside its widget's shadow root)."""
    return driver.execute_script(DEEP_QUERY + """
    const host = deepAll(document, '.segslip-control-' + arguments[0], [])[0];
    return host ? deepAll(host.shadowRoot || host, 'input', [])[0] : null;""", name)


def type_value(field, value) -> None:
    """Replace the text of an input and commit it with Enter (no empty value in between)."""
    from selenium.webdriver.common.keys import Keys

    field.send_keys(Keys.END, *([Keys.BACKSPACE] * 12), f"{value}", Keys.ENTER)


def press(driver, css_class: str) -> None:
    """Click the button of the widget with ``css_class``."""
    driver.execute_script(DEEP_QUERY + """
    const host = deepAll(document, '.' + arguments[0], [])[0];
    deepAll(host.shadowRoot || host, 'button', [])[0].click();""", css_class)


def design_shown(driver) -> dict | None:
    """The shown design's data attributes and values, and whether its gait image is drawn."""
    script = DEEP_QUERY + """
    const d = deepAll(document, '.segslip-design', [])[0];
    if (!d) return null;
    const values = {};
    for (const el of d.querySelectorAll('.segslip-value')) values[el.dataset.key] = el.dataset.value;
    // the gait view (Bokeh) holds the path of the design shown: tagged with its generation
    const view = (window.Bokeh && Bokeh.index) ? Bokeh.index.query_one(v => v.model.name == 'segslip-gait-path') : null;
    const path = view ? view.model.renderers[0].data_source : null;
    const drawn = path && path.data.x.length > 0 && String(path.data.generation[0]) == d.dataset.generation && view.el.offsetParent !== null;
    return {ratio: d.dataset.ratio, angle: d.dataset.angle, ok: d.dataset.ok, generation: d.dataset.generation,
            values: values, image: drawn ? path.data.x.length : 0};
    """
    return driver.execute_script(script)


def click_at(driver, point) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    actions = ActionBuilder(driver)
    actions.pointer_action.move_to_location(int(round(point[0])), int(round(point[1])))
    actions.pointer_action.click()
    actions.perform()


def open_page(driver, server):
    driver.get(server.url)
    # 180 s: on a cold numba cache (a fresh clone) the plane's worker compiles the core first
    state = wait_for(lambda: (s := map_state(driver)) and s["n"] == 12 * 11 and s, timeout=180,
                     what="the map's 12 x 11 cells")
    return state


def cell_values(row: int, column: int) -> tuple[float, float]:
    ratios = np.geomspace(0.5, 2.0, 12)
    angles = np.linspace(80.0, 160.0, 11)
    return float(ratios[column]), float(angles[row])


def click_cell(driver, session, row: int, column: int, timeout: float = 30.0) -> tuple[dict, float]:
    """Click a cell; wait until its gait is shown. Returns what is shown and the seconds it took."""
    ratio, angle = cell_values(row, column)
    point = map_state(driver, [(ratio, angle)])["points"][0]
    start = time.perf_counter()
    click_at(driver, point)
    shown = wait_for(lambda: (d := design_shown(driver)) and d["ratio"] == repr(ratio)
                     and d["angle"] == repr(angle) and (d["image"] or d["ok"] == "false") and d,
                     timeout=timeout, what=f"the gait of cell ({ratio:.4g}, {angle:.4g})")
    return shown, time.perf_counter() - start


_PAGE_FAILURE: list[str] = []
_PAGE_SESSION: list = []


def page_session(server):
    """The session of the browser's tab (recorded when it opened: a plain GET of the page,
    as the load test makes, adds a session of its own to ``server.sessions``)."""
    return _PAGE_SESSION[0] if _PAGE_SESSION else page_session(server)


@pytest.fixture(scope="module")
def page(browser, server):
    """The page with its map; a page that never showed its map fails every test at once."""
    if _PAGE_FAILURE:
        pytest.fail(f"the page did not open (first attempt: {_PAGE_FAILURE[0]})")
    try:
        open_page(browser, server)
        _PAGE_SESSION[:] = [server.sessions[-1]]
    except AssertionError as error:
        _PAGE_FAILURE.append(str(error))
        raise
    return browser


def test_page_opens_and_shows_the_map(page, server):
    """The map's cells arrive in the browser, and their e* equal the session's plane (no
    colour is invented client-side). Route: the plane the server computed with run_sweep."""
    state = map_state(page)
    plane = page_session(server).plane
    expected = np.asarray(plane.values["e*"], float).ravel()
    shown = np.array([math.nan if v is None else v for v in state["value"]], float)
    # same floats serialised to JSON and back: exact
    np.testing.assert_array_equal(shown, expected)


def test_clicked_cell_shows_the_gait_of_fixed_point(page, server, tmp_path):
    """Click a cell: the page's touchdown angle and eigenvalue equal segslip.fixed_point
    for that design, called here. Also measures click-to-gait-shown time."""
    session = page_session(server)
    times = []
    for row, column in ((5, 6), (3, 8), (7, 2)):
        shown, seconds = click_cell(page, session, row, column)
        times.append(seconds)
    ratio, angle = cell_values(7, 2)
    controls = session.controls()
    gait = segslip.fixed_point(controls.leg(ratio, angle), speed=controls.speed, height=controls.height,
                               ground=controls.ground())
    assert shown["ok"] == "true" and gait.ok
    # the page prints repr() of the same double: equal to the last bit
    assert float(shown["values"]["touchdown_angle_deg"]) == gait.touchdown_angle_deg
    assert float(shown["values"]["eigenvalue"]) == gait.eigenvalue
    (tmp_path / "click_to_gait_seconds.json").write_text(json.dumps(times))
    print(f"click to gait shown: {', '.join(f'{t:.3f}' for t in times)} s")


def test_control_change_redraws_the_map(page, server):
    """Type a new stiffness: the map shows the plane of the new controls. Route:
    segslip.sweep.run_sweep of that spec, called here."""
    from segslip.sweep import SweepSpec, run_sweep

    session = page_session(server)
    before = map_state(page)["value"]
    field = control_input(page, "stiffness")
    type_value(field, 15)
    state = wait_for(lambda: (s := map_state(page)) and s["value"] != before and s, timeout=60,
                     what="the map of r = 15")
    controls = session.controls()
    assert controls.stiffness == 15.0
    spec = SweepSpec.create(controls.kind, fixed=controls.fixed(), axes=TEST_AXES, options=controls.options())
    expected = run_sweep(spec, workers=1, progress=False).dataset["cost_of_locomotion"]
    expected = np.asarray(expected.transpose("knee_angle", "segment_ratio").values, float).ravel()
    shown = np.array([math.nan if v is None else v for v in state["value"]], float)
    # every sweep point depends only on its own inputs, bit for bit (segslip.sweep): exact
    np.testing.assert_array_equal(shown, expected)


#: the animation plays: the leg drawn in the browser moves between two looks 0.2 s apart
ANIMATION_PLAYS = """
const v = Bokeh.index.query_one(v => v.model.name == 'segslip-animation');
if (!v || v.el.offsetParent === null) return false;
const bars = v.model.renderers.find(r => r.name == 'bars').data_source;
if (!bars.data.x.length) return false;
const first = Array.from(bars.data.x).join(',');
return new Promise(done => setTimeout(() => done(Array.from(bars.data.x).join(',') != first), 200));
"""


def test_two_pinned_designs_are_shown_side_by_side(page, server, tmp_path):
    """Pin two designs: both cards are on the page with their own numbers; a screenshot is
    saved (test artefact; SEGSLIP_EXPLORE_SCREENSHOT=path also writes the docs' one)."""
    session = page_session(server)
    for row, column in ((4, 3), (8, 9)):
        click_cell(page, session, row, column)
        press(page, "segslip-pin")
        wait_for(lambda: len(session.pins) and session.pins[-1].knee_angle == cell_values(row, column)[1],
                 what="the pin")
    cards = wait_for(lambda: len(deep(page, ".segslip-pin-card")) == 2 and deep(page, ".segslip-pin-card"),
                     what="two pinned cards")
    text = " ".join(card.text for card in cards)
    for row, column in ((4, 3), (8, 9)):
        ratio, angle = cell_values(row, column)
        assert f"lambda {ratio:.6g}, phi0 {angle:.6g} deg" in text
    press(page, "segslip-animate")
    wait_for(lambda: page.execute_script(ANIMATION_PLAYS), timeout=60, what="the animation playing")
    time.sleep(0.5)
    page.save_screenshot(str(tmp_path / "explore.png"))
    docs_path = os.environ.get("SEGSLIP_EXPLORE_SCREENSHOT")
    if docs_path:  # tall enough for the pinned cards
        page.set_window_size(1600, 2150)
        time.sleep(1.0)
        page.save_screenshot(docs_path)
        page.set_window_size(1600, 1500)
    assert (tmp_path / "explore.png").stat().st_size > 10_000


CLICK_JS = """
const v = Bokeh.index.query_one(v => v.model.name == 'segslip-map');
const clicks = v.model.document.get_model_by_name('segslip-clicks');
const n = (clicks.data.n.length ? clicks.data.n[0] : 0) + 1;
clicks.data = {x: [arguments[0]], y: [arguments[1]], n: [n]};
return n;
"""


def test_rapid_clicks_and_control_changes(page, server, error_log):
    """Load: 50 rapid clicks on distinct cells and 10 control changes, on 127.0.0.1. Every
    click is answered, the server still serves the page, and nothing is logged at ERROR.
    The clicks are written into the page's clicks source 20 ms apart, as its tap
    forwarder does (real clicks: test_twenty_real_clicks_100_ms_apart_are_all_answered)."""
    session = page_session(server)
    clicks_before = session.counts["clicks"]
    answered_before = session.counts["clicks_answered"]
    cells = [(row, column) for row in range(11) for column in range(12)][::2][:50]
    start = time.perf_counter()
    for row, column in cells:
        assert page.execute_script(CLICK_JS, *cell_values(row, column)) >= 1
        time.sleep(0.02)
    field = control_input(page, "damping_ratio")
    for value in (0.05, 0.2, 0.1, -1.0, 0.15, 0.3, 0.12, 0.08, 0.1, 0.101):
        type_value(field, value)
    wait_for(lambda: session.counts["clicks"] - clicks_before == 50, timeout=60, what="50 clicks received")
    wait_for(lambda: session.counts["clicks_answered"] - answered_before == 50, timeout=60,
             what="50 clicks answered")
    wait_for(lambda: session.controls().damping_ratio == 0.101 and session.plane.controls.damping_ratio == 0.101,
             timeout=60, what="the plane of the last control value")
    seconds = time.perf_counter() - start
    assert seconds < 120  # bounded: 50 gait solves and a few planes take seconds; 120 s means a hang
    with urllib.request.urlopen(server.url, timeout=10) as response:
        assert response.status == 200
    assert session.counts["errors"] == 0
    assert not error_log.records, [r.getMessage() for r in error_log.records]
    print(f"load: 50 clicks and 10 control changes answered in {seconds:.1f} s")


def test_a_click_where_the_legend_used_to_be_solves_that_cell(page, server):
    """The bottom-left cell, which the legend covered inside the frame, answers a real
    click with its own gait (route: segslip.fixed_point of that cell, called here)."""
    session = page_session(server)
    shown, _ = click_cell(page, session, 0, 0)
    ratio, angle = cell_values(0, 0)
    controls = session.controls()
    gait = segslip.fixed_point(controls.leg(ratio, angle), speed=controls.speed, height=controls.height,
                               ground=controls.ground())
    assert shown["ok"] == str(gait.ok).lower()
    if gait.ok:  # the page prints repr() of the same double
        assert float(shown["values"]["touchdown_angle_deg"]) == gait.touchdown_angle_deg


def test_a_second_click_on_the_same_cell_solves_it_again(page, server):
    """Click a cell, then the same cell again (0.5 s later: a single tap each): the design
    is solved a second time, a new generation on the page."""
    session = page_session(server)
    first, _ = click_cell(page, session, 6, 5)
    time.sleep(0.5)
    point = map_state(page, [cell_values(6, 5)])["points"][0]
    click_at(page, point)
    wait_for(lambda: (d := design_shown(page)) and int(d["generation"]) > int(first["generation"]) and d["image"],
             timeout=30, what="the same cell solved again")


def test_twenty_real_clicks_100_ms_apart_are_all_answered(page, server):
    """20 real mouse clicks on distinct cells, 100 ms apart (inside Bokeh's 300 ms double
    tap): every click reaches the session, and the design shown is the last one clicked."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    session = page_session(server)
    before = session.counts["clicks"]
    cells = [(row, column) for row in range(1, 11) for column in (3, 8)]
    points = map_state(page, [cell_values(*cell) for cell in cells])["points"]
    page.execute_script("window.segslipUps = []; document.addEventListener('pointerup', "
                        "e => window.segslipUps.push(e.timeStamp), true);")
    actions = ActionBuilder(page, duration=0)  # the pointer jumps: selenium's default move takes 250 ms
    for x, y in points:
        actions.pointer_action.move_to_location(int(round(x)), int(round(y)))
        actions.pointer_action.click()
        actions.pointer_action.pause(0.1)
    actions.perform()
    ups = page.execute_script("return window.segslipUps;")
    gaps = np.diff(ups)
    print(f"20 clicks: gaps between releases {gaps.min():.0f}-{gaps.max():.0f} ms")
    # the case of the issue: most clicks within Bokeh's 300 ms double-tap interval
    assert len(ups) == 20 and np.median(gaps) < 300
    wait_for(lambda: session.counts["clicks"] - before == 20, timeout=30,
             what=f"20 clicks received (got {session.counts['clicks'] - before})")
    ratio, angle = cell_values(*cells[-1])
    wait_for(lambda: (d := design_shown(page)) and d["ratio"] == repr(ratio) and d["angle"] == repr(angle)
             and (d["image"] or d["ok"] == "false"), timeout=60, what="the last clicked design shown")
    time.sleep(1.0)  # nothing older arrives later and replaces it
    shown = design_shown(page)
    assert (shown["ratio"], shown["angle"]) == (repr(ratio), repr(angle))


def stale_note(driver) -> str:
    notes = deep(driver, ".segslip-stale")
    return " ".join(n.text for n in notes if n.is_displayed())


def test_a_control_change_re_solves_the_shown_design(page, server):
    """Click a cell, type a new stiffness: the design panel says the design is stale, then
    shows the gait of the same cell at the new stiffness (route: segslip.fixed_point at
    that stiffness, called here)."""
    session = page_session(server)
    click_cell(page, session, 5, 6)
    new = 18.0 if session.controls().stiffness != 18.0 else 22.0
    type_value(control_input(page, "stiffness"), new)
    ratio, angle = cell_values(5, 6)
    controls = session.controls().replace(stiffness=new)
    gait = segslip.fixed_point(controls.leg(ratio, angle), speed=controls.speed, height=controls.height,
                               ground=controls.ground())
    shown = wait_for(lambda: (d := design_shown(page)) and gait.ok and
                     d["values"].get("touchdown_angle_deg") == repr(gait.touchdown_angle_deg) and d,
                     timeout=60, what=f"the design re-solved at r = {new:g}")
    assert float(shown["values"]["eigenvalue"]) == gait.eigenvalue
    wait_for(lambda: not stale_note(page), timeout=10, what="the stale note cleared")


def quantity_buttons(driver):
    """The buttons of the map's quantity choice (inside its widget's shadow root)."""
    return driver.execute_script(DEEP_QUERY + """
    const host = deepAll(document, '.segslip-quantity', [])[0];
    return host ? deepAll(host.shadowRoot || host, 'button', []) : [];""")


def test_a_cell_is_chosen_and_solved_by_keyboard(page, server):
    """Focus the keyboard strip under the map, press Left and Down from the shown design,
    then Enter: that cell's gait is shown (route: segslip.fixed_point of the cell)."""
    from selenium.webdriver.common.keys import Keys

    session = page_session(server)
    click_cell(page, session, 5, 5)
    pad = wait_for(lambda: deep(page, ".segslip-keys"), what="the keyboard strip")[0]
    pad.click()  # focus
    pad.send_keys(Keys.ARROW_LEFT, Keys.ARROW_DOWN, Keys.ENTER)
    ratio, angle = cell_values(4, 4)
    shown = wait_for(lambda: (d := design_shown(page)) and d["ratio"] == repr(ratio) and d["angle"] == repr(angle)
                     and (d["image"] or d["ok"] == "false") and d, timeout=30, what="the keyboard's cell")
    controls = session.controls()
    gait = segslip.fixed_point(controls.leg(ratio, angle), speed=controls.speed, height=controls.height,
                               ground=controls.ground())
    if gait.ok:  # the page prints repr() of the same double
        assert float(shown["values"]["touchdown_angle_deg"]) == gait.touchdown_angle_deg


@pytest.fixture(scope="module")
def window_store(tmp_path_factory):
    """A served store holding the stable window (a small plane with stable_window)."""
    from segslip.explore._server import start
    from segslip.sweep import SweepSpec, run_sweep

    path = tmp_path_factory.mktemp("explore") / "window.zarr"
    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": {"start": 0.8, "stop": 1.4, "num": 3},
                                                 "knee_angle": [105.0, 120.0]}, options={"stable_window": True})
    run_sweep(spec, path, workers=1, progress=False)
    running = start(path)
    yield path, running
    running.stop()


def test_the_stable_window_map_of_a_store_can_be_chosen(browser, window_store):
    """segslip explore STORE of a store with stable_window_deg: its button is there, and
    pressing it maps the stored widths (route: the store's array, read with open_store)."""
    from segslip.sweep import open_store

    path, running = window_store
    browser.get(running.url)
    wait_for(lambda: (s := map_state(browser)) and s["n"] == 6, timeout=60, what="the store's 6 cells")
    buttons = wait_for(lambda: [b for b in quantity_buttons(browser) if b.text == "stable window"],
                       what="the stable window button")
    buttons[0].click()
    expected = open_store(path)["stable_window_deg"].transpose("knee_angle", "segment_ratio").values.ravel()
    state = wait_for(lambda: (s := map_state(browser)) and np.array_equal(
        np.array([math.nan if v is None else v for v in s["value"]], float), expected, equal_nan=True) and s,
        timeout=20, what="the stable-window map")
    assert state["n"] == 6


OVERFLOW_JS = """
const inner = window.innerWidth;
const beyond = deepAll(document, '*', []).filter(e => {
  const b = e.getBoundingClientRect(); return b.width > 0 && b.height > 0 && b.right > inner + 1; });
const si = deepAll(document, '.segslip-si', [])[0];
return {inner: inner, beyond: beyond.map(e => e.tagName + ' ' + (typeof e.className == 'string' ? e.className : '')),
        si_right: si ? si.getBoundingClientRect().right : null};
"""


@pytest.mark.parametrize("size", [(1400, 1000), (1024, 768)], ids=["1400x1000", "1024x768"])
def test_the_page_fits_the_window_without_horizontal_overflow(browser, server, size):
    """At 1400 x 1000 and 1024 x 768 no element of the page reaches past the window's right
    edge (the design column and its SI values were cut off at 1568 px), after a click."""
    browser.set_window_size(*size)
    try:
        open_page(browser, server)
        session = server.sessions[-1]
        click_cell(browser, session, 5, 5)
        time.sleep(0.5)
        state = browser.execute_script(DEEP_QUERY + OVERFLOW_JS)
    finally:
        browser.set_window_size(1600, 1500)
    assert state["beyond"] == [], state
    assert state["si_right"] is not None and state["si_right"] <= state["inner"]


LOCAL = ("http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:http://127.0.0.1:")


def test_the_page_requests_nothing_beyond_127_0_0_1(browser, server):
    """A fresh load of the page, its map drawn: every request the browser made (Chrome's
    network log) is to 127.0.0.1 or inline, and its console has no error (a web font
    from Google failed offline and logged one)."""
    browser.get_log("performance")  # drop what the earlier tests logged
    browser.get_log("browser")
    open_page(browser, server)
    time.sleep(1.0)  # stylesheets and fonts after the map
    urls = set()
    for entry in browser.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] in ("Network.requestWillBeSent", "Network.webSocketCreated"):
            urls.add(message["params"].get("request", {}).get("url") or message["params"].get("url"))
    assert urls and any(url.startswith("http://127.0.0.1:") for url in urls)
    assert [url for url in urls if not url.startswith(LOCAL)] == []
    severe = [entry["message"] for entry in browser.get_log("browser") if entry["level"] == "SEVERE"]
    assert severe == []


TITLE_JS = """
function box(e) { const b = e.getBoundingClientRect(); return {left: b.left, top: b.top, right: b.right,
                                                            bottom: b.bottom}; }
const host = deepAll(document, '.segslip-map-title', [])[0];
const text = host ? deepAll(host.shadowRoot || host, 'div', []).map(e => e.innerText).join(' ') : '';
const inner = host ? (deepAll(host.shadowRoot || host, 'div', []).pop() || host) : null;
const bars = deepAll(document, '.bk-Toolbar', []).filter(e => e.getBoundingClientRect().width > 0);
return {title: host ? box(host) : null, text: text, clipped: inner ? inner.scrollWidth > inner.clientWidth + 1 : null,
        toolbars: bars.map(box),
        map_title: Bokeh.index.query_one(v => v.model.name == 'segslip-map').model.title};
"""


def _overlap(a: dict, b: dict) -> bool:
    return a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] and b["top"] < a["bottom"]


@pytest.mark.parametrize("size", [(1400, 1000), (1024, 768)], ids=["1400x1000", "1024x768"])
def test_the_store_title_and_the_toolbar_do_not_overlap(browser, window_store, size):
    """segslip explore STORE at 1400 x 1000 and 1024 x 768: the map's title (the store's
    path and settings, the longest title the page shows) and the map's toolbar are
    boxes that do not overlap, the title is all visible (wrapped, not clipped), and the
    figure draws no title of its own on the toolbar's row (where it collided)."""
    path, running = window_store
    browser.set_window_size(*size)
    try:
        browser.get(running.url)
        wait_for(lambda: (s := map_state(browser)) and s["n"] == 6, timeout=60, what="the store's 6 cells")
        state = wait_for(lambda: (s := browser.execute_script(DEEP_QUERY + TITLE_JS)) and s["toolbars"]
                         and str(path) in s["text"] and s, what="the map's title and toolbar")
    finally:
        browser.set_window_size(1600, 1500)
    assert state["map_title"] is None
    assert not state["clipped"], state
    assert not any(_overlap(state["title"], bar) for bar in state["toolbars"]), state


#: the element with the keyboard's focus, through the shadow roots
FOCUSED_JS = """
let a = document.activeElement;
while (a && a.shadowRoot && a.shadowRoot.activeElement) a = a.shadowRoot.activeElement;
if (!a) return null;
const style = getComputedStyle(a);
return {tag: a.tagName, cls: typeof a.className == 'string' ? a.className : '', text: (a.innerText || '').trim(),
        outline: style.outlineStyle, outline_width: parseFloat(style.outlineWidth)};
"""


def _press_until(driver, key, wanted, most: int) -> int:
    """Press ``key`` until the focused element is ``wanted(focused)``; how many presses."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    seen = []
    for count in range(1, most + 1):
        if key.startswith(Keys.SHIFT):  # held while the key is pressed
            ActionChains(driver).key_down(Keys.SHIFT).send_keys(key[1:]).key_up(Keys.SHIFT).perform()
        else:
            ActionChains(driver).send_keys(key).perform()
        focused = driver.execute_script(FOCUSED_JS)
        seen.append(focused and (focused["tag"], focused["cls"][:30], focused["text"][:20]))
        if focused and wanted(focused):
            return count
    raise AssertionError(f"{key!r} {most} times never reached it: {seen}")


def test_the_keyboard_skips_the_sidebar_and_the_quantity_shows_its_focus(browser, server):
    """From a fresh page, a few Tab presses reach "Skip to the map" (the sidebar's controls
    took 38), Enter puts the focus on the map's keyboard strip, and the quantity buttons,
    reached from there with Shift+Tab, draw a visible focus ring (outline at least 2 px)."""
    from selenium.webdriver.common.keys import Keys

    open_page(browser, server)
    browser.execute_script("document.activeElement && document.activeElement.blur(); window.focus();")
    tabs = _press_until(browser, Keys.TAB, lambda f: "segslip-skip" in f["cls"], most=6)
    assert tabs <= 3, tabs
    from selenium.webdriver.common.action_chains import ActionChains

    ActionChains(browser).send_keys(Keys.ENTER).perform()
    wait_for(lambda: "segslip-keys" in (browser.execute_script(FOCUSED_JS) or {}).get("cls", ""),
             timeout=5, what="the focus on the map's keyboard strip")
    names = set(page_session(server).quantity.options) if _PAGE_SESSION else {"e*", "mobility", "PI"}
    _press_until(browser, Keys.SHIFT + Keys.TAB, lambda f: f["tag"] == "BUTTON" and f["text"] in names, most=20)
    focused = browser.execute_script(FOCUSED_JS)
    assert focused["outline"] != "none" and focused["outline_width"] >= 2, focused


def test_the_server_logged_no_warning(page, server, warning_log):
    """Last of this module: while every browser test above ran (clicks, pins, animation,
    control changes, stores, both window sizes), the server raised no Python warning
    (BokehUserWarning 'reference already known' was logged during pinning and animation)
    and logged nothing at WARNING or above."""
    from .conftest import SERVER_WARNINGS

    assert SERVER_WARNINGS == []
    assert [f"{r.name}: {r.getMessage()}" for r in warning_log.records] == []
