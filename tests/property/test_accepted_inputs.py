"""Every value the validation accepts runs: a result or a named status, never an
exception other than the documented ValueError (issue: values that passed validation
then crashed with ZeroDivisionError or OverflowError).

Independent route: the draws span each setting's whole declared range in
``segslip.model.options`` (log-uniform over many decades, both ends included), not
values the code was tuned on; the only assertion is the contract itself.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

import segslip
from segslip.model import Status

STATUS_NAMES = {status.value for status in Status}


def _log_uniform(low_exp: float, high_exp: float):
    return st.floats(low_exp, high_exp).map(lambda e: 10.0**e)


def _typical_or_extreme(typical, extreme):
    """Mostly the region designs live in (so most draws are accepted and run), a
    quarter from the far ends of the declared range (where the crashes were)."""
    return st.one_of(typical, typical, typical, extreme)


leg_values = st.fixed_dictionaries({
    "leg": st.sampled_from(["straight", "linear-knee", "rotational-knee"]),
    "stiffness": _typical_or_extreme(_log_uniform(0, 3), _log_uniform(-12, 12)),
    "segment_ratio": _typical_or_extreme(_log_uniform(-1, 1), _log_uniform(-300, 300)),
    "knee_angle": _typical_or_extreme(st.floats(5.0, 175.0),
                                      st.sampled_from([1e-300, 1e-10, 0.01, 0.5, 179.5, 179.9999999999])),
    "p1": _typical_or_extreme(st.floats(0.05, 1.0), st.floats(1e-300, 1.0)),
    "p2": _typical_or_extreme(st.floats(0.05, 1.0), st.floats(1e-300, 1.0)),
    "damping_ratio": _typical_or_extreme(st.floats(0.0, 1.0), _log_uniform(-300, 6)),
    "normalization": st.sampled_from(["touchdown", "knee"]),
    "damping": st.sampled_from(["reflected", "knee"]),
    "ground_stiffness_ratio": _typical_or_extreme(_log_uniform(0, 4), _log_uniform(-300, 12)),
    "ground_damping_ratio": _typical_or_extreme(st.floats(0.0, 2.0), _log_uniform(-300, 6)),
})
apex = st.tuples(_typical_or_extreme(st.floats(0.9, 1.5), _log_uniform(-6, 3)),
                 _typical_or_extreme(st.floats(0.5, 4.0), st.floats(0.0, 50.0)),
                 _typical_or_extreme(st.floats(10.0, 40.0), st.floats(-89.999, 89.999)))


def _accepted(values):
    """The leg and ground, or None where validation refuses them (a ValueError is the
    documented refusal)."""
    try:
        return segslip.build_leg(values), segslip.build_ground(values)
    except ValueError:
        return None


@settings(max_examples=150, deadline=None)
@given(leg_values, apex)
def test_every_accepted_stride_gives_a_result_or_a_named_status(values, state):
    """A stride from any accepted leg, ground and apex returns a status the Status table
    names; an ok stride has finite numbers."""
    built = _accepted(values)
    if built is None:
        return
    leg, ground = built
    height, speed, angle = state
    try:
        result = segslip.stride(leg, height, speed, angle, ground)
    except ValueError:
        return  # refused with a message: the documented outcome
    assert result.status in STATUS_NAMES
    if result.status == Status.OK.value:
        assert all(math.isfinite(x) for x in (result.apex_height, result.apex_speed, result.leg_loss,
                                               result.ground_loss, result.cost_of_locomotion))


@settings(max_examples=40, deadline=None)
@given(leg_values, st.floats(0.0, 10.0), _log_uniform(-3, 1.5))
def test_every_accepted_gait_request_gives_a_gait_or_a_reason(values, speed, height):
    """A fixed-point search from any accepted leg returns a gait or no_fixed_point with
    a reason; never another exception."""
    built = _accepted(values)
    if built is None:
        return
    leg, ground = built
    try:
        gait = segslip.fixed_point(leg, speed=speed, height=height, ground=ground)
    except ValueError:
        return
    assert gait.status in STATUS_NAMES
    assert gait.ok or gait.reason
