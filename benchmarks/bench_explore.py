"""``segslip explore`` in a real browser (headless Chromium, the tests' system
chromedriver): what a user waits for, timed from outside the server.

- **first map**: from starting ``segslip explore`` (a subprocess, as a user runs it) to
  the default 40 x 45 plane drawn in the page;
- **click to gait**: from a real mouse click on a cell to that design's numbers and gait
  figure drawn in the page (each click a new cell), after the server's warm-up;
- **animation**: from pressing "Animate a few strides" to its first frame drawn;
- **leg kind change**: from choosing the rotational knee to its plane drawn.

With ``--cold`` the server's numba cache is an empty directory (``NUMBA_CACHE_DIR``), so
the compiled core is compiled first; the benchmark then records what the page says while
it waits (it must say that a one-time compile runs, and show its progress).

The server-side split of a click (solve, figure data, page update) is printed by
``--profile``: ``solve_design`` and the gait view's data timed in this process.

    python benchmarks/bench_explore.py [--clicks 8] [--cold] [--profile]
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"

DEEP = """
function deepAll(root, selector, out) {
  out.push(...root.querySelectorAll(selector));
  for (const el of root.querySelectorAll('*')) { if (el.shadowRoot) deepAll(el.shadowRoot, selector, out); }
  return out;
}
"""
#: the map's cell count and the viewport pixel of cells [(ratio, angle)]
MAP = """
const v = (window.Bokeh && Bokeh.index) ? Bokeh.index.query_one(v => v.model.name == 'segslip-map') : null;
if (!v) return null;
const cells = v.model.renderers.find(r => r.name == 'cells');
const data = cells.data_source.data;
const box = v.canvas_view.el.getBoundingClientRect();
const points = (arguments[0] || []).map(([x, y]) => [box.left + v.frame.x_scale.compute(x),
                                                       box.top + v.frame.y_scale.compute(y)]);
return {n: data.value.length, ratio: Array.from(data.ratio), angle: Array.from(data.angle), points: points,
        value0: data.value.length ? data.value.slice(0, 50).join(',') : ''};
"""
#: marks in the browser's own clock (performance.now), so polling costs nothing measured:
#: each pointer release, and each time the gait view's hip path (or the old page's PNG)
#: is drawn after its data arrived (the next animation frame), with the design's generation
MARKS = DEEP + """
window.segslipMarks = {up: [], drawn: []};
document.addEventListener('pointerup', () => window.segslipMarks.up.push(performance.now()), true);
const path = Bokeh.documents[0].get_model_by_name('segslip-gait-source-path');
if (path) {
  path.properties.data.change.connect(() => requestAnimationFrame(() =>
      window.segslipMarks.drawn.push(performance.now())));
} else {  // the page before the Bokeh gait view: the PNG's load
  document.addEventListener('load', e => { if (e.target.alt == 'gait figure') window.segslipMarks.drawn.push(performance.now()); }, true);
  window.segslipPng = setInterval(() => {
    const img = deepAll(document, 'img[alt="gait figure"]', []).find(i => i.naturalWidth > 0);
    if (img && img.src != window.segslipLastSrc) { window.segslipLastSrc = img.src; window.segslipMarks.drawn.push(performance.now()); }
  }, 5);
}
return Boolean(path);
"""
ANIMATED = DEEP + """
if (deepAll(document, 'img[alt="animation of a few strides"]', []).some(i => i.naturalWidth > 0)) return true;
if (!(window.Bokeh && Bokeh.index)) return false;
const a = Bokeh.index.query_one(v => v.model.name == 'segslip-animation');
return Boolean(a) && a.model.renderers.some(r => r.name == 'bars' && r.data_source.data.x.length > 0);
"""
PRESS = DEEP + """
const host = deepAll(document, '.' + arguments[0], [])[0];
deepAll(host.shadowRoot || host, 'button', [])[0].click();"""
CHOOSE = DEEP + """
const host = deepAll(document, '.segslip-control-' + arguments[0], [])[0];
const select = deepAll(host.shadowRoot || host, 'select', [])[0];
select.value = arguments[1];
select.dispatchEvent(new Event('change', {bubbles: true}));"""
STATUS = DEEP + """
return deepAll(document, '.segslip-compiling', []).map(e => e.textContent).join(' | ');"""


def wait(condition, timeout: float, what: str):
    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        try:
            value = condition()
        except Exception:  # the page's scripts are still loading
            value = None
        if value:
            return value
        time.sleep(0.01)
    raise SystemExit(f"timed out after {timeout:g} s waiting for {what} (last: {value!r})")


def chrome():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    os.environ["SE_OFFLINE"] = "true"  # selenium-manager must never download anything
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1600,1500", "--hide-scrollbars"):
        options.add_argument(argument)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def click(driver, point) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    actions = ActionBuilder(driver, duration=0)
    actions.pointer_action.move_to_location(int(round(point[0])), int(round(point[1])))
    actions.pointer_action.click()
    actions.perform()


def profile() -> None:
    """Where a click's server time goes, in this process (warm)."""
    from segslip.explore import DesignControls, solve_design
    from segslip.explore import _figures

    controls = DesignControls()
    solve_design(controls, 1.0, 110.0)
    cells = [(0.8, 100.0), (1.3, 130.0), (0.6, 150.0), (2.0, 90.0)]
    solve, png, view = [], [], []
    for ratio, angle in cells:
        start = time.perf_counter()
        result = solve_design(controls, ratio, angle)
        solve.append(time.perf_counter() - start)
        start = time.perf_counter()
        _figures.gait_png(result)
        png.append(time.perf_counter() - start)
        if hasattr(_figures, "gait_view_data"):
            start = time.perf_counter()
            _figures.gait_view_data(result)
            _figures.animation_view_data(result)
            view.append(time.perf_counter() - start)
    print(f"server, per click (median of {len(cells)}): solve_design {statistics.median(solve) * 1e3:.0f} ms, "
          f"matplotlib gait PNG {statistics.median(png) * 1e3:.0f} ms"
          + (f", Bokeh gait view and animation data {statistics.median(view) * 1e3:.1f} ms" if view else ""))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clicks", type=int, default=8)
    parser.add_argument("--cold", action="store_true", help="an empty numba cache for the server")
    parser.add_argument("--profile", action="store_true", help="also time a click's server work in this process")
    args = parser.parse_args()
    if args.profile:
        profile()
    env = dict(os.environ)
    cache = None
    if args.cold:
        cache = tempfile.mkdtemp(prefix="segslip-bench-numba-")
        env["NUMBA_CACHE_DIR"] = cache
    segslip = [os.path.join(os.path.dirname(sys.executable), "segslip")]  # the installed command
    driver = chrome()
    start = time.perf_counter()
    server = subprocess.Popen([*segslip, "explore"], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, start_new_session=True)
    try:
        line = server.stdout.readline()
        served = time.perf_counter() - start
        if "serving" not in line:
            raise SystemExit(f"segslip explore did not start: {line}{server.stdout.read()}")
        url = line.split("serving ")[1].split()[0]
        driver.get(url)
        notes = []
        if args.cold:  # what the page says while the core compiles (twice: its count moves on)
            for _ in range(2):
                notes.append(wait(lambda: driver.execute_script(STATUS), 120, "the compile note"))
                time.sleep(10.0)
        state = wait(lambda: (s := driver.execute_script(MAP)) and s["n"] == 40 * 45 and s, 900, "the first map")
        first_map = time.perf_counter() - start
        print(f"command to serving line {served:.2f} s; command to first map (40 x 45) {first_map:.2f} s"
              + (" (cold numba cache)" if args.cold else ""))
        for note in notes:
            print(f"page while compiling: {note!r}")
        time.sleep(2.0)  # the warm-up of the first click
        cells = [(float(state["ratio"][i]), float(state["angle"][i])) for i in range(37, 1800, 1800 // args.clicks)][:args.clicks]
        bokeh_view = driver.execute_script(MARKS)
        times = []
        for ratio, angle in cells:
            point = driver.execute_script(MAP, [[ratio, angle]])["points"][0]
            drawn = len(driver.execute_script("return window.segslipMarks.drawn;"))
            click(driver, point)
            marks = wait(lambda: (m := driver.execute_script("return window.segslipMarks;"))
                         and len(m["drawn"]) > drawn and m, 60, f"the gait of {ratio!r}, {angle!r} drawn")
            times.append((marks["drawn"][drawn] - marks["up"][-1]) / 1e3)
            time.sleep(0.5)  # a single tap each, and the page idle again
        print("gait view: " + ("Bokeh, drawn in the browser" if bokeh_view else "PNG drawn on the server"))
        print(f"click to gait drawn: median {statistics.median(times):.3f} s, max {max(times):.3f} s "
              f"({', '.join(f'{t:.2f}' for t in times)})")
        t0 = time.perf_counter()
        driver.execute_script(PRESS, "segslip-animate")
        wait(lambda: driver.execute_script(ANIMATED), 120, "the animation")
        print(f"animation: {time.perf_counter() - t0:.2f} s to its first frame")
        before = driver.execute_script(MAP)["value0"]
        t0 = time.perf_counter()
        driver.execute_script(CHOOSE, "kind", "rotational-knee")
        wait(lambda: (s := driver.execute_script(MAP)) and s["n"] == 1800 and s["value0"] != before, 120,
             "the rotational-knee plane")
        print(f"leg kind change to the plane drawn: {time.perf_counter() - t0:.2f} s")
    finally:
        driver.quit()
        if server.poll() is None:
            os.killpg(server.pid, signal.SIGINT)
            try:
                server.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(server.pid, signal.SIGKILL)
        if cache:
            shutil.rmtree(cache, ignore_errors=True)


if __name__ == "__main__":
    main()
