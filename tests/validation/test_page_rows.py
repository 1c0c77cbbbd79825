"""Every row of docs/validation.md names a test of tests/validation that exists and that
asserts that row's numbers.

Independent route: the page's text and the test files' source, read as text."""

import re
from pathlib import Path

from _page import PAGE

HERE = Path(__file__).resolve().parent


def test_every_row_names_an_existing_test_that_checks_it():
    rows = re.findall(r"^\| ([A-Z]\d+) \|.*`(test_\w+\.py)::(test_\w+)` \|$", PAGE.read_text(), flags=re.M)
    assert len(rows) >= 15
    for row, filename, function in rows:
        source = (HERE / filename).read_text()
        body = source.split(f"def {function}(", 1)
        assert len(body) == 2, (row, filename, function)
        own = body[1].split("\ndef ", 1)[0]  # that function's own body
        assert f'check_row("{row}"' in own, (row, function)
