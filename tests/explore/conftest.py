"""Fixtures of the explore tests: a small live plane served on 127.0.0.1, and headless
Chromium (Debian's) driven by selenium through the system chromedriver: no browser or
driver is ever downloaded (selenium-manager is not asked: both paths are given)."""

from __future__ import annotations

import logging
import os

import pytest

from .explore_helpers import CHROMEDRIVER, CHROMIUM, TEST_AXES


class ErrorLog(logging.Handler):
    """Collects every log record at ``level`` or above (ERROR: tornado, bokeh, panel,
    segslip; or only from ``names``)."""

    def __init__(self, level: int = logging.ERROR, names: tuple[str, ...] = ()) -> None:
        super().__init__(level)
        self.names = names
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        if not self.names or record.name.split(".")[0] in self.names:
            self.records.append(record)


#: the server's warnings while the browser tests ran (``pytest_warning_recorded``): a
#: Python warning raised in the server's threads during a test (BokehUserWarning
#: "reference already known" was one)
SERVER_WARNINGS: list[str] = []


def pytest_warning_recorded(warning_message, when, nodeid, location):
    if "test_browser.py" in nodeid:
        SERVER_WARNINGS.append(f"{nodeid}: {warning_message.category.__name__}: {warning_message.message} "
                               f"({warning_message.filename}:{warning_message.lineno})")


@pytest.fixture(scope="package")
def error_log():
    handler = ErrorLog()
    logging.getLogger().addHandler(handler)
    yield handler
    logging.getLogger().removeHandler(handler)


@pytest.fixture(scope="package")
def warning_log():
    """Log records at WARNING or above from the server's libraries (not the test's client)."""
    handler = ErrorLog(logging.WARNING, ("tornado", "bokeh", "panel", "param", "segslip", "py"))
    logging.getLogger().addHandler(handler)
    yield handler
    logging.getLogger().removeHandler(handler)


@pytest.fixture(scope="package")
def server(error_log, warning_log):
    """The page on a free port of 127.0.0.1, live plane over ``TEST_AXES``."""
    from segslip.explore import DesignControls, compute_plane, solve_design
    from segslip.explore._server import start

    # compile (or load) the numba kernels here once, so the page's worker process loads
    # them from the cache instead of compiling them while the browser waits
    compute_plane(DesignControls(), axes={"segment_ratio": [1.0], "knee_angle": [110.0]})
    solve_design(DesignControls(), 1.0, 110.0)
    running = start(None, live_axes=TEST_AXES)
    yield running
    running.stop()


def _chrome():
    if not (os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)):
        pytest.skip(f"no headless browser: chromium ({CHROMIUM}) or chromedriver ({CHROMEDRIVER}) is not "
                    "installed (apt-get install chromium chromium-driver; .ci/run does)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError as error:
        pytest.skip(f"selenium is not installed ({error}): pip install -e '.[test]'")
    os.environ["SE_OFFLINE"] = "true"  # selenium-manager must never download anything
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1600,1500", "--hide-scrollbars"):
        options.add_argument(argument)
    # the network and console logs, read by the offline test
    options.set_capability("goog:loggingPrefs", {"performance": "ALL", "browser": "ALL"})
    try:
        return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    except Exception as error:  # a broken install: say so instead of failing every test
        pytest.skip(f"headless chromium did not start: {error}")


@pytest.fixture(scope="package")
def browser():
    driver = _chrome()
    yield driver
    driver.quit()
