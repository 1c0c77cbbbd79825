"""Helpers shared by the explore tests (paths of the system browser, the test plane, polling)."""

from __future__ import annotations

import shutil
import time

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
#: a small plane keeps the browser tests short; the page's default is the paper's 40 x 45
TEST_AXES = {"segment_ratio": {"start": 0.5, "stop": 2.0, "num": 12, "scale": "log"},
             "knee_angle": {"start": 80.0, "stop": 160.0, "num": 11}}

# JS: every element matching a CSS selector, searched through every shadow root
DEEP_QUERY = """
function deepAll(root, selector, out) {
  out.push(...root.querySelectorAll(selector));
  for (const el of root.querySelectorAll('*')) { if (el.shadowRoot) deepAll(el.shadowRoot, selector, out); }
  return out;
}
"""


def wait_for(condition, timeout: float = 30.0, interval: float = 0.02, what: str = "condition"):
    """Poll ``condition()`` until it is truthy; its value, or AssertionError after ``timeout`` s."""
    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
