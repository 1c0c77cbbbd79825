"""The batch and the grid equal ``fixed_point`` where it falls back on the thorough search.

``fixed_point`` runs the first-gait search and, where that converges on no gait, the
thorough search of ``search_fixed_points``. ``fixed_point_batch`` (the sweeps' kernel)
and ``fixed_point_grid`` must give every row that same answer.

Independent route: the single ``segslip.fixed_point`` call at each row, whose result is
built by the per-point Python route (``resolve_request``, ``search_fixed_points``,
``FixedPoint``), not by the batch's array code; for the hidden pair, brentq on the public
stride's residual (tests/gaits/test_hidden_pairs_and_counts.py) says which root is right.
Equality is bit for bit: both run the same compiled searches with the same arguments.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as hs
from test_fast_fixed_point import LEGS
from test_fixed_point_grid import _assert_point_equals_single

import segslip
from segslip import gaits
from segslip._core import stance as st
from segslip.model import build_ground, build_leg
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

#: the linear knee plane of the study with the knee normalisation (segslip.studies.paper), at
#: lambda = 1.7329 (a cell of its 21 x 23 grid): the first-gait search finds no gait at
#: phi0 = 115 deg, the thorough one does; at 140 deg the thorough one ends not_converged
KNEE_PLANE = {"leg": "linear-knee", "stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1,
              "normalization": "knee", "segment_ratio": 1.732862107887866}
ROTATIONAL_PLANE = {"leg": "rotational-knee", "stiffness": 20.0, "damping_ratio": 0.1}

# (leg settings, speed, height): rows that fall back on the thorough search, with what it finds
FALLBACK_CASES = [
    # the hidden pair at 63.27/65.82 deg next to a failure boundary (test_hidden_pairs_and_counts.py)
    ({"leg": "straight", "stiffness": 12.0}, 3.21, 1.05, "ok"),
    # above the fold: no gait (the thorough search says why)
    ({"leg": "straight", "stiffness": 12.0}, 4.0, 1.05, "no_fixed_point"),
    # two drawn rotational knees (the draws of test_fast_fixed_point.py) where only the thorough search finds the gait
    ({"leg": "rotational-knee", "stiffness": 12.256333354432133, "segment_ratio": 1.3740052049102593,
      "knee_angle": 113.20089640771754}, 2.457346314119547, 1.135227982670626, "ok"),
    ({"leg": "rotational-knee", "stiffness": 10.767012968873894, "segment_ratio": 0.8175870296705904,
      "knee_angle": 129.95686609856463}, 0.8016114426642592, 1.0594274737458225, "ok"),
    ({**KNEE_PLANE, "knee_angle": 115.0}, 1.6, 1.05, "ok"),
    # the study's rotational knee plane near collapse: every scan point beside the gait fails
    # (liftoff_descending below, hip_hits_ground above), the window of completing strides is
    # narrower than the 6 deg step of the 16-point scan; the 181-point scan sees it
    ({**ROTATIONAL_PLANE, "segment_ratio": 1.0, "knee_angle": 135.0}, 1.6, 1.05, "ok"),
    ({**KNEE_PLANE, "knee_angle": 140.0}, 1.6, 1.05, "not_converged"),
]
# a row the first-gait search answers itself, beside them in the batch
FIRST_CASE = ({"leg": "straight", "stiffness": 20.0}, 1.6, 1.05, "ok")


def _assert_row_equals_single(result: dict, i: int, leg, ground, speed: float, height: float):
    """Row ``i`` of a ``fixed_point_batch`` result equals ``fixed_point`` there, bit for bit."""
    counted = "n_solutions" in result  # the batch counts the roots with count_solutions only
    single = segslip.fixed_point(leg, ground=ground, speed=speed, height=height, count_solutions=counted)
    assert segslip.Status.from_code(int(result["status"][i])).value == single.status
    assert result["n_solutions"][i] == single.n_solutions if counted else single.n_solutions is None
    assert result["iterations"][i] == single.iterations
    if single.touchdown_angle_deg is None:
        assert math.isnan(result["touchdown_angle"][i]) and np.all(np.isnan(result["stride_out"][i]))
        return
    # math.degrees: the operation fixed_point applies to the same radians
    assert math.degrees(result["touchdown_angle"][i]) == single.touchdown_angle_deg
    for name in ("eigenvalue", "residual"):
        value = getattr(single, name)
        assert math.isnan(result[name][i]) if value is None else result[name][i] == value, name
    out = result["stride_out"][i]
    assert segslip.Status.from_code(int(out[st.O_STATUS])).value == single.stride.status
    for slot, name in ((st.O_APEX_HEIGHT, "apex_height"), (st.O_APEX_SPEED, "apex_speed"),
                       (st.O_STRIDE_TIME, "stride_time"), (st.O_LEG_LOSS, "leg_loss"), (st.O_PEAK_FORCE, "peak_force")):
        value = getattr(single.stride, name)  # None where the stride at an unconverged root fails
        assert math.isnan(out[slot]) if value is None else out[slot] == value, name


def _batch_of(cases, parallel: bool):
    legs = [build_leg(values) for values, *_ in cases]
    grounds = [build_ground(values) for values, *_ in cases]
    params = np.array([core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=True)
                       for leg, ground in zip(legs, grounds)])
    speeds = np.array([case[1] for case in cases])
    heights = np.array([case[2] for case in cases])
    return legs, grounds, params, speeds, heights


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_rows_equal_fixed_point_on_fallback_cases(parallel):
    """Every row, in one batch with a first-gait row among them, equals fixed_point
    (status, angle, eigenvalue, residual, counts, the stride at the gait) and each row
    alone gives the same bits (row independence). Independent route: the single call."""
    cases = [FIRST_CASE, *FALLBACK_CASES]
    legs, grounds, params, speeds, heights = _batch_of(cases, parallel)
    result = gaits.fixed_point_batch(params, speeds, heights, parallel=parallel, count_solutions=True)
    first_only = gaits.fixed_point_batch(params, speeds, heights, parallel=parallel, fallback=False)
    # premise: the first row is the first-gait search's, the others need the fallback
    assert first_only["status"][0] == 0 and np.all(first_only["status"][1:] != 0)
    assert list(result["fallback"]) == [False] + [True] * len(FALLBACK_CASES)
    assert [segslip.Status.from_code(int(c)).value for c in result["status"]] == [case[3] for case in cases]
    for i, (leg, ground) in enumerate(zip(legs, grounds)):
        _assert_row_equals_single(result, i, leg, ground, speeds[i], heights[i])
        alone = gaits.fixed_point_batch(params[i:i + 1], speeds[i:i + 1], heights[i:i + 1], parallel=parallel,
                                        count_solutions=True)
        for key, values in result.items():
            assert np.array_equal(values[i:i + 1], alone[key], equal_nan=True), key


def test_batch_fallback_on_the_hidden_pair_returns_brentq_lower_root():
    """The hidden pair of the straight leg r = 12 at apex (1.05, 3.21): the batch row is the
    lower root, 63.257 deg. Independent route: brentq on the public stride's residual
    over a 0.01 deg scan (``_peak_roots`` of test_hidden_pairs_and_counts.py)."""
    from test_hidden_pairs_and_counts import THOROUGH, _peak_roots

    low, _high = _peak_roots(*THOROUGH)
    _, _, params, speeds, heights = _batch_of([FALLBACK_CASES[0]], False)
    result = gaits.fixed_point_batch(params, speeds, heights)
    # slope ~0.08 per deg, both resolve |h' - h| to ~1e-12: ~1e-10 deg; 1e-7 deg leaves a margin
    assert math.degrees(result["touchdown_angle"][0]) == pytest.approx(low, abs=1e-7)


@pytest.mark.parametrize("values,speed,height,expected", FALLBACK_CASES)
def test_grid_points_equal_fixed_point_on_fallback_cases(values, speed, height, expected):
    """fixed_point_grid over speeds around each fallback case: every point equals
    fixed_point, field by field, reason included. Independent route: the single call."""
    leg, ground = build_leg(values), build_ground(values)
    data = gaits.fixed_point_grid(leg, ground=ground, speed=[speed, speed + 0.01], height=height)
    assert data.status.values[0] == segslip.Status.from_name(expected).code  # premise: the case's outcome
    for j in range(2):
        _assert_point_equals_single(data, {"speed": j}, leg, height=height, ground=ground)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(leg=LEGS, speed=hs.floats(0.6, 3.0), height=hs.floats(0.95, 1.3))
def test_batch_row_equals_fixed_point_over_drawn_legs_and_gaits(leg, speed, height):
    """Drawn legs and gaits (those of test_fast_fixed_point.py): the batch row equals
    fixed_point whichever search answers. Independent route: the single call."""
    ground = segslip.Ground()
    p = core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=True)
    result = gaits.fixed_point_batch(p[None, :], np.array([speed]), np.array([height]), parallel=False)
    event("thorough fallback" if result["fallback"][0] else "first-gait search")
    _assert_row_equals_single(result, 0, leg, ground, speed, height)


def test_batch_fallback_gaits_of_the_rotational_knee_are_symmetric_in_the_segment_ratio():
    """Cells of the study's rotational knee plane (lambda = 0.4 and 1/0.4, phi0 = 142.5 and
    145 deg) where only the thorough search finds the gait: the rotational leg is
    unchanged under lambda -> 1/lambda (docs/model.md "What an independent check found",
    Symmetries), so the touchdown angles agree. Independent route: that identity of the
    model."""
    cases = [({**ROTATIONAL_PLANE, "segment_ratio": ratio, "knee_angle": knee}, 1.6, 1.05, "ok")
             for knee in (142.5, 145.0) for ratio in (0.4, 2.5)]
    _, _, params, speeds, heights = _batch_of(cases, False)
    result = gaits.fixed_point_batch(params, speeds, heights)
    assert np.all(result["fallback"]) and np.all(result["status"] == 0)  # premise: the fallback answers
    angles = np.degrees(result["touchdown_angle"])
    # the two legs differ only by the rounding of l1, l2 (~1e-16); |h' - h| <= 1e-12 with a
    # slope of order 0.1 per deg puts each root within ~1e-11 deg: 1e-9 deg is a margin
    assert angles[0] == pytest.approx(angles[1], abs=1e-9) and angles[2] == pytest.approx(angles[3], abs=1e-9)
