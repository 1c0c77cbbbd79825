"""Numbers quoted on docs/validation.md, by row id, so each test asserts what the page says.

A row of a table on that page starts with its id (``| S1 | ...``). Its last-but-one cell,
"segslip", quotes what segslip computes: a plain number is a rounded value (the test's
value must round to it), ``< x`` is a bound (the test's value must be below it).
"""

import math
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[2] / "docs" / "validation.md"
_NUMBER = re.compile(r"(<\s*)?(\d+(?:\.\d+)?(?:e-?\d+)?)")  # no signs: "21.15-23.69" is a range


def _rows() -> dict[str, list[str]]:
    rows = {}
    for line in PAGE.read_text().splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) >= 4 and re.fullmatch(r"[A-Z]\d+[a-z]?", cells[0]):
            rows[cells[0]] = cells
    return rows


def quoted(row: str) -> list[tuple[bool, str]]:
    """(is_bound, number text) of each number in the row's "segslip" cell."""
    cell = _rows()[row][-2]
    return [(bool(bound), text) for bound, text in _NUMBER.findall(cell.replace("\\<", "<"))]


def check_row(row: str, *values: float) -> None:
    """Assert the row quotes exactly ``values``: each rounds to its quoted digits, or is
    below its quoted bound."""
    numbers = quoted(row)
    assert len(numbers) == len(values), (row, numbers, values)
    for (bound, text), value in zip(numbers, values):
        if bound:
            assert value < float(text), (row, text, value)
        else:
            digits = len(text.split(".")[1]) if "." in text and "e" not in text else 0
            half = 0.5 * 10.0 ** (-digits) if "e" not in text else abs(float(text)) * 0.05
            assert math.isclose(value, float(text), rel_tol=0, abs_tol=half * (1 + 1e-9)), (row, text, value)
