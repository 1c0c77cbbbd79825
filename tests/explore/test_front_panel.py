"""The page's trade-off front without a browser: its points are the plane's cells that no
other cell beats in e*, mobility and knee torque (an O(n^2) check written here), and a
click on a point solves that cell's design, the same as ``solve_design`` for it."""

from __future__ import annotations

import numpy as np
import pytest

from segslip.explore import solve_design
from segslip.explore._app import ExploreSession
from segslip.explore._front import nearest
from segslip.explore._plane import plane_from_dataset
from segslip.sweep import SweepSpec, run_sweep

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture(scope="module")
def plane():
    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.6, 0.8, 1.0, 1.3, 1.7],
                                                 "knee_angle": [90.0, 110.0, 130.0, 150.0]})
    return plane_from_dataset(run_sweep(spec, workers=1, progress=False).dataset)


def test_front_points_are_the_undominated_cells(plane):
    session = ExploreSession(plane)
    data = session.front.source.data
    shown = set(zip(data["row"], data["column"]))
    cells = [(r, c) for r in range(len(plane.knee_angles)) for c in range(len(plane.segment_ratios))
             if all(np.isfinite(plane.values[k][r, c]) for k in ("e*", "mobility", "peak knee torque"))]

    def key(cell):
        r, c = cell
        return (plane.values["e*"][r, c], -plane.values["mobility"][r, c], plane.values["peak knee torque"][r, c])

    expected = {a for a in cells if not any(all(x <= y for x, y in zip(key(b), key(a))) and key(b) != key(a)
                                            for b in cells if b != a)}
    assert 1 < len(expected) < len(cells) and shown == expected
    for i, (r, c) in enumerate(zip(data["row"], data["column"])):  # each point sits at its cell's numbers
        assert (data["cost"][i], data["mobility"][i]) == (plane.values["e*"][r, c], plane.values["mobility"][r, c])


def test_a_click_on_a_front_point_solves_its_design(plane):
    session = ExploreSession(plane)
    data = session.front.source.data
    index = len(data["cost"]) // 2
    picked = nearest(data, [data["cost"][index]], [data["mobility"][index]])
    assert picked == index  # a click on a point picks that point
    result = session._on_front_pick(picked).result()
    direct = solve_design(plane.controls, data["segment_ratio"][index], data["knee_angle"][index])
    # the same design and solver: the same numbers (the page's PI is relative to its plane, the call's to none)
    same = {k: v for k, v in result.numbers.items() if k != "performance_index"}
    assert result.ok and same == {k: v for k, v in direct.numbers.items() if k != "performance_index"}
    assert session.counts["clicks_answered"] == 1
