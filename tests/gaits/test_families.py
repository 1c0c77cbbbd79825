"""Families of gaits: continuation, folds, period doubling, tables.

Independent routes: the root counts of the scanning solver on each side of a fold, the
stride itself (every family point maps to itself), and the stride's own 1-D map slope
on the energy level by central differences: +1 at a fold (the map touches the diagonal),
-1 at a period-doubling point. (The family's reported eigenvalue at a fold is 1 by
construction, so it is not used as a check.)
"""

import csv
import json
import math

import pytest

from segslip import LinearKneeLeg, StraightLeg, stride
from segslip import gaits

ENERGY = 2.33
ANGLE = 27.0


def _map_slope(leg, row, step=1e-5):
    """dh'/dh of the stride map at fixed energy and angle, by central differences of the
    stride (independent of the family's own eigenvalue). The fold is located to ~1e-9 in
    the parameter; the slope there moves by ~|d2h'/dh2| times that, and the difference has
    truncation ~step^2 |d3h'/dh3| ~1e-8 and noise 1e-13/step ~1e-8: 1e-4 is a wide margin."""
    energy = row["energy"]
    heights = []
    for h in (row["apex_height"] + step, row["apex_height"] - step):
        heights.append(stride(leg, h, math.sqrt(2 * (energy - h)), row["touchdown_angle_deg"]).apex_height)
    return (heights[0] - heights[1]) / (2 * step)


def test_two_gaits_then_none_and_the_fold_lies_between():
    soft, stiff = StraightLeg(20.0), StraightLeg(20.5)
    both = gaits.fixed_points(soft, touchdown_angle=ANGLE, energy=ENERGY)
    assert len(both) == 2 and both[1].apex_height - both[0].apex_height > 0.05
    assert gaits.fixed_points(stiff, touchdown_angle=ANGLE, energy=ENERGY) == []
    table = gaits.family(soft, "stiffness", 20.0, 20.5, touchdown_angle=ANGLE, energy=ENERGY)
    folds = table.folds
    assert len(folds) == 1
    fold = folds[0]
    assert 20.0 < fold["value"] < 20.5
    assert both[0].apex_height < fold["apex_height"] < both[1].apex_height
    # one branch: from the first gait through the fold back to the second
    assert len(table.meta["branches"]) == 1
    # at a fold the 1-D map h -> h' on the energy level touches the diagonal: its slope,
    # by central differences of the stride itself, is +1
    assert _map_slope(StraightLeg(fold["value"]), fold) == pytest.approx(1.0, abs=1e-4)
    ends = table.where("point", "end")
    assert ends and all(row["value"] == pytest.approx(20.0, abs=1e-12) for row in ends)
    assert ends[0]["apex_height"] == pytest.approx(both[1].apex_height, abs=1e-9)  # Newton to 1e-13


def test_family_points_map_to_themselves():
    table = gaits.family(StraightLeg(20.0), "touchdown_angle", 24.0, 30.0, energy=ENERGY)
    assert len(table) > 10
    for row in list(table.rows[::7]) + table.folds:
        result = stride(StraightLeg(20.0), row["apex_height"], row["apex_speed"], row["touchdown_angle_deg"])
        assert result.ok
        # the corrector converges to |G| <= 1e-13; integrator noise is ~1e-14
        assert abs(result.apex_height - row["apex_height"]) <= 1e-11
        assert abs(result.apex_speed - row["apex_speed"]) <= 1e-11
        assert row["energy"] == pytest.approx(ENERGY, abs=1e-12)  # the energy is held on this family


def test_fold_in_angle_has_unit_map_slope_and_bounds_existence():
    table = gaits.family(StraightLeg(20.0), "touchdown_angle", 24.0, 30.0, energy=ENERGY)
    (fold,) = table.folds
    # past the fold (in the angle) the scanning solver finds no gait, before it two
    assert len(gaits.fixed_points(StraightLeg(20.0), touchdown_angle=fold["value"] - 0.05, energy=ENERGY)) == 2
    assert gaits.fixed_points(StraightLeg(20.0), touchdown_angle=fold["value"] + 0.05, energy=ENERGY) == []
    assert _map_slope(StraightLeg(20.0), fold) == pytest.approx(1.0, abs=1e-4)


def test_period_doubling_has_map_slope_minus_one():
    leg = StraightLeg(20.0)
    table = gaits.family(leg, "touchdown_angle", 24.0, 30.0, energy=ENERGY)
    (pd,) = table.period_doublings
    # independent: the slope of the 1-D map at fixed energy by central differences
    step = 1e-6
    heights = []
    for h in (pd["apex_height"] + step, pd["apex_height"] - step):
        heights.append(stride(leg, h, math.sqrt(2 * (ENERGY - h)), pd["touchdown_angle_deg"]).apex_height)
    slope = (heights[0] - heights[1]) / (2 * step)
    assert slope == pytest.approx(-1.0, abs=1e-5)  # FD truncation ~1e-10, noise ~1e-7


def test_speed_family_at_fixed_height_and_knee_geometry_family():
    table = gaits.family(StraightLeg(20.0), "speed", 1.4, 1.8, height=1.05)
    angles = table.column("touchdown_angle_deg")
    speeds = table.column("value")
    assert len(table) > 5 and speeds.min() >= 1.4 - 1e-12 and speeds.max() <= 1.8 + 1e-12
    for row in table.rows[::5]:
        point = gaits.fixed_point(StraightLeg(20.0), speed=row["value"], height=1.05)
        # the scanning solver and the continuation converge to the same root (|r| ~ 1e-13)
        assert point.touchdown_angle_deg == pytest.approx(row["touchdown_angle_deg"], abs=1e-8)
    assert angles.size == speeds.size
    leg = LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6))
    knee = gaits.family(leg, "knee_angle", 110.0, 120.0, speed=1.6, height=1.05)
    assert len(knee) > 3
    last = knee.rows[-1]
    again = gaits.fixed_point(LinearKneeLeg(20.0, 1.0, last["value"], attachment=(0.3, 0.6)), speed=1.6, height=1.05)
    assert again.touchdown_angle_deg == pytest.approx(last["touchdown_angle_deg"], abs=1e-8)  # same root


def test_table_round_trips_csv_and_json(tmp_path):
    table = gaits.family(StraightLeg(20.0), "energy", 2.3, 2.4, touchdown_angle=24.0)
    rows = table.to_rows()
    assert rows and set(rows[0]) == set(gaits.FAMILY_COLUMNS)
    table.to_csv(tmp_path / "f.csv")
    with open(tmp_path / "f.csv") as handle:
        read = list(csv.DictReader(handle))
    assert len(read) == len(rows)
    assert float(read[0]["apex_height"]) == rows[0]["apex_height"]  # repr round trip is exact
    table.to_json(tmp_path / "f.json")
    data = json.loads((tmp_path / "f.json").read_text())
    assert data["columns"] == list(gaits.FAMILY_COLUMNS) and len(data["rows"]) == len(rows)


def test_family_bad_input():
    leg = StraightLeg(20.0)
    with pytest.raises(ValueError, match="vary must be one of"):
        gaits.family(leg, "colour", 1.0, 2.0, energy=2.0)
    with pytest.raises(ValueError, match="varied parameter"):
        gaits.family(leg, "energy", 2.0, 2.5, energy=2.0, touchdown_angle=24.0)
    with pytest.raises(ValueError, match="needs a knee leg"):
        gaits.family(leg, "knee_angle", 100.0, 120.0, speed=1.6, height=1.05)
    with pytest.raises(ValueError, match="start and stop must differ"):
        gaits.family(leg, "stiffness", 20.0, 20.0, speed=1.6, height=1.05)
    empty = gaits.family(leg, "stiffness", 20.5, 21.0, touchdown_angle=ANGLE, energy=ENERGY)
    assert len(empty) == 0 and "no periodic gait" in empty.meta["reason"]


@pytest.mark.parametrize("scan_points", [61, 121, 181])
def test_close_pair_next_to_the_fold_is_resolved_on_any_grid(scan_points):
    leg = StraightLeg(20.0)
    (fold,) = gaits.family(leg, "touchdown_angle", 24.0, 30.0, energy=ENERGY).folds
    angle = fold["value"] - 1e-4  # the two gaits are ~1e-2 apart in height, far below a grid step
    points = gaits.fixed_points(leg, touchdown_angle=angle, energy=ENERGY, scan_points=scan_points)
    assert len(points) == 2
    low, high = points[0].apex_height, points[1].apex_height
    assert low < fold["apex_height"] < high
    # independent: the map's residual between the two roots has the other sign
    middle = 0.5 * (low + high)
    inside = stride(leg, middle, math.sqrt(2 * (ENERGY - middle)), angle).apex_height - middle
    outside = stride(leg, high + 0.05, math.sqrt(2 * (ENERGY - high - 0.05)), angle).apex_height - high - 0.05
    assert (inside < 0) != (outside < 0)


@pytest.mark.parametrize("vary,value,given", [
    ("stiffness", 20.0, dict(touchdown_angle=24.0, energy=ENERGY)),
    ("energy", ENERGY, dict(touchdown_angle=24.0)),
    ("touchdown_angle", 24.0, dict(energy=ENERGY)),
    ("speed", 1.6, dict(height=1.05)),
    ("height", 1.05, dict(speed=1.6)),
])
def test_continuation_partials_match_central_differences(vary, value, given):
    # dG/dmu from the exact Jacobian (stiffness column: the core's d/d ln k) vs central
    # differences of G itself; dG/dx likewise
    from segslip.gaits._family import _Branch
    from segslip.model import Ground
    from segslip.stride_map import DEFAULT_TOLERANCES

    branch = _Branch(StraightLeg(20.0), Ground(), DEFAULT_TOLERANCES, vary, given)
    request = branch.request(value)
    x = 0.5 * (request.lower + min(request.upper, request.lower + 0.3))
    if request.mode == 0:
        x = math.radians(26.0)
    code, g, g_x, g_mu, _eig, _out = branch.evaluate(x, value)
    assert code == 0
    step = 1e-5 * max(1.0, abs(value))
    central_mu = (branch.residual(x, value + step)[1] - branch.residual(x, value - step)[1]) / (2 * step)
    central_x = (branch.residual(x + 1e-6, value)[1] - branch.residual(x - 1e-6, value)[1]) / 2e-6
    # truncation ~step^2 and integrator noise ~1e-13/step: 1e-6 relative, 1e-7 absolute
    assert g_mu == pytest.approx(central_mu, rel=1e-6, abs=1e-7)
    assert g_x == pytest.approx(central_x, rel=1e-6, abs=1e-7)
