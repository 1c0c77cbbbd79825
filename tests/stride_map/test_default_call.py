"""``stride()`` with its default options takes a shorter route through the Python layer
(one remembered design, the record built in place); it must give the same record, field
by field and bit for bit, and the same errors as the general route, which any explicit
``tolerances=`` takes (``result_from_core``, itself checked against the scipy reference
and the model's identities in the other tests of this folder)."""

import math

import numpy as np
import pytest

from segslip import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, Status, Tolerances, stride

LEGS = [
    StraightLeg(20.0, damping_ratio=0.1),
    StraightLeg(2.0),
    LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
    LinearKneeLeg(2.0, 2.0, 110.0, attachment=(0.5, 0.5)),
    RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1),
]
GROUNDS = [None, Ground(), Ground(50.0, 0.3, "returned")]
# completed strides, and apexes that end in each failure status a passive leg reaches
APEXES = [(1.05, 1.6, 25.0), (1.2, 0.9, 15.0), (1.1, 2.0, 28.0), (0.8, 1.6, 30.0), (1.05, 1.6, 60.0),
          (3.0, 0.0, 0.0), (1.05, 0.2, 30.0), (1.02, 0.5, 10.0)]


def general(leg, height, speed, angle, ground):
    """The general route: an explicit (default-valued) tolerances object."""
    return stride(leg, height, speed, angle, ground, tolerances=Tolerances())


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: leg.kind)
@pytest.mark.parametrize("ground", GROUNDS, ids=["none", "default", "returned"])
def test_default_call_equals_general_route(leg, ground):
    """Route: the general route's record (``result_from_core``), compared field by field
    with ``==`` (bit for bit for floats; None where a failure left a number undefined)."""
    statuses = set()
    for height, speed, angle in APEXES:
        fast = stride(leg, height, speed, angle, ground)
        slow = general(leg, height, speed, angle, ground)
        assert vars(fast) == vars(slow), (height, speed, angle)
        assert fast.to_dict() == slow.to_dict()
        statuses.add(fast.status)
    assert len(statuses) >= 3  # the failure branches were compared, and the completed one on stiff legs:
    assert Status.OK.value in statuses or leg.stiffness < 10.0  # the soft legs fold or hit the ground


def test_default_call_takes_numpy_and_integer_apexes():
    """Route: the same apex as Python floats through the general route; numpy scalars of
    any float width and integers are converted to the same Python floats."""
    leg = LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6))
    reference = vars(general(leg, 1.25, 2.0, 25.0, None))
    for apex in [(np.float64(1.25), np.float64(2.0), np.float64(25.0)), (np.float32(1.25), 2, 25),
                 (np.array([1.25])[0], np.int64(2), 25.0)]:
        result = vars(stride(leg, *apex))
        assert result == reference
        assert all(type(value) is float for value in result["inputs"].values())


def test_default_call_records_are_independent():
    """Route: two records of one design must not share their mutable parts: editing one
    result's options and state dicts leaves the next result's equal to a fresh general-route
    record."""
    leg = LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6))
    first = stride(leg, 1.05, 1.6, 25.0)
    first.options["leg"]["attachment"].append(9.0)
    first.options["ground"]["storage"] = "returned"
    first.options["tolerances"]["rtol"] = 1.0
    first.options["backend"] = "scipy"
    first.touchdown["x"] = 5.0
    first.inputs["height"] = 2.0
    assert vars(stride(leg, 1.05, 1.6, 25.0)) == vars(general(leg, 1.05, 1.6, 25.0, None))


def test_default_call_refuses_what_the_general_route_refuses():
    """Route: the general route's ValueError for the same bad input, message for message
    (the leg is checked first, then the ground, then the apex, on both routes)."""
    leg = StraightLeg(20.0)
    cases = [("straight", 1.05, 1.6, 25.0, None), (leg, 1.05, 1.6, 25.0, 100.0), ("straight", 0.0, 1.6, 25.0, 100.0),
             (leg, 0.0, 1.6, 25.0, None), (leg, math.nan, 1.6, 25.0, None), (leg, 1.05, -1.0, 25.0, None),
             (leg, 1.05, 1.6, 90.0, None), (leg, 1.05, 1.6, -90.0, None), (leg, True, 1.6, 25.0, None),
             (leg, "1.05", 1.6, 25.0, None), (leg, 1.05, np.array([1.6, 1.7]), 25.0, None),
             (leg, 1.05, 1.6, math.inf, Ground()), (leg, math.inf, 1.6, 25.0, None),
             (leg, np.float64(0.0), 1.6, 25.0, None), (leg, 1.05, np.float64(-1.0), 25.0, None),
             (leg, 1.05, 1.6, np.float64(90.0), None), (leg, 1.05, 1.6, np.float64(-90.0), None),
             (leg, 1.05, 1.6, np.float64(math.nan), None),
             (leg, np.float32(-1.0), 1.6, 25.0, None)]
    for case in cases:
        with pytest.raises(ValueError) as fast:
            stride(*case)
        with pytest.raises(ValueError) as slow:
            general(*case)
        assert str(fast.value) == str(slow.value), case


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: leg.kind)
def test_default_apex_map_equals_general_route(leg):
    """Route: ``stride(..., losses=False)`` through the general route (explicit tolerances):
    the same ``ApexMap``, compared as a tuple with ``==``, and the same errors."""
    for ground in GROUNDS:
        for height, speed, angle in APEXES:
            fast = stride(leg, height, speed, angle, ground, losses=False)
            assert fast == stride(leg, height, speed, angle, ground, losses=False, tolerances=Tolerances())
    for case in [("straight", 1.05, 1.6, 25.0, None), (leg, 1.05, 1.6, 25.0, 100.0), (leg, 0.0, 1.6, 25.0, None),
                 (leg, 1.05, 1.6, 90.0, None)]:
        with pytest.raises(ValueError) as fast:
            stride(*case, losses=False)
        with pytest.raises(ValueError) as slow:
            stride(*case, losses=False, tolerances=Tolerances())
        assert str(fast.value) == str(slow.value), case


def test_angle_conversions_equal_math_module():
    """Route: ``math.radians`` / ``math.degrees``, which the general route calls; the
    default route multiplies by the same constants (pi / 180, 180 / pi), which must give
    the same doubles over the whole range of touchdown angles and knee angles."""
    from segslip.stride_map._stride import _TO_DEGREES, _TO_RADIANS

    for angle in np.random.default_rng(3).uniform(0.0, 180.0, 100_000).tolist() + [0.0, 25.0, 89.999]:
        assert angle * _TO_RADIANS == math.radians(angle)
        assert angle * _TO_DEGREES == math.degrees(angle)


def test_default_calls_from_threads_equal_serial_general_route():
    """Route: the general route, called serially; default calls from four threads at once
    (sharing the remembered designs and the spare output vectors) give the same records."""
    from concurrent.futures import ThreadPoolExecutor

    cases = [(leg, *apex) for leg in LEGS for apex in APEXES] * 5
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda case: vars(stride(*case)), cases))
    assert threaded == [vars(general(*case, None)) for case in cases]
