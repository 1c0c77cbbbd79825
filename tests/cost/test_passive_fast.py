"""The compiled route of the passive check (issue 11 item 6: check-passive in seconds)
against the route it replaced, scipy's Radau on the same right-hand side, kept as the
reference ``integrator="radau"``."""

import pytest

import segslip
from segslip import cost

CASES = [(segslip.StraightLeg(20.0, damping_ratio=0.1), segslip.Ground(stiffness_ratio=100.0)),
         (segslip.LinearKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.2), segslip.Ground(stiffness_ratio=1000.0)),
         (segslip.RotationalKneeLeg(20.0, 1.2, 120.0, damping_ratio=0.05), segslip.Ground(stiffness_ratio=20.0))]
IDS = ["straight-0.1-100", "linear-0.2-1000", "rotational-0.05-20"]


MAGNITUDES = {"hip_torque": 0.1, "leg_thrust": 0.1, "rest_length": 0.02}


@pytest.mark.parametrize("actuator", sorted(MAGNITUDES))
@pytest.mark.parametrize("leg,ground", CASES, ids=IDS)
def test_compiled_stride_equals_radau(leg, ground, actuator):
    """Independent route: scipy's Radau (an implicit method, another step sequence and
    event locator) at the same rtol 1e-10, atol 1e-12."""
    angle = 30.0  # a stride that completes for every leg and actuator here
    fast = cost.actuated_stride(leg, 1.05, 1.6, angle, MAGNITUDES[actuator], ground, actuator=actuator).to_dict()
    reference = cost.actuated_stride(leg, 1.05, 1.6, angle, MAGNITUDES[actuator], ground, integrator="radau",
                                     actuator=actuator).to_dict()
    assert fast["status"] == reference["status"] == "ok"
    for name, value in reference.items():
        if name in ("peak_actuator", "peak_actuator_power"):
            # sampled maxima: 16 Hermite points a step against 2,001 points of Radau's dense
            # output a phase; both within ~2e-5 of a 200,001-point scan of DOP853 at rtol 1e-13
            assert fast[name] == pytest.approx(value, rel=1e-4), name
        elif isinstance(value, float):
            # both integrate to atol 1e-12 / rtol 1e-10 over ~100 steps: measured differences
            # are <= 1e-10 absolute (against Radau at rtol 1e-13); 1e-9 leaves a factor 10
            assert fast[name] == pytest.approx(value, rel=1e-8, abs=1e-9), name


@pytest.mark.parametrize("leg,ground", CASES, ids=IDS)
def test_passive_check_compiled_equals_radau(leg, ground):
    """Independent route: the whole check (passive gait, periodic actuated gait by
    hybrid Powell) on the Radau strides, the route check-passive took before."""
    fast = cost.passive_check(leg, ground=ground)
    reference = cost.passive_check(leg, ground=ground, integrator="radau")
    assert fast.status == reference.status == "ok"
    assert fast.passive_cost == reference.passive_cost  # the same passive gait, same code
    # periodic to 1e-8 on strides accurate to 1e-10: costs agree to ~1e-9 (measured <= 1.2e-9
    # over the 12 default cases of check-passive)
    assert fast.actuated_cost == pytest.approx(reference.actuated_cost, rel=1e-8)
    assert fast.relative_error == pytest.approx(reference.relative_error, rel=1e-7, abs=1e-9)
    assert fast.actuated_touchdown_angle_deg == pytest.approx(reference.actuated_touchdown_angle_deg, abs=1e-7)


def test_failures_match_radau():
    """Independent route: Radau's failure statuses (a stride that never touches down,
    one whose hip reaches the ground at a flat angle)."""
    leg = segslip.LinearKneeLeg(20.0, 1.0, 110.0)
    for height, angle in ((0.5, 10.0), (1.05, 85.0)):
        fast = cost.actuated_stride(leg, height, 1.6, angle, 0.0)
        reference = cost.actuated_stride(leg, height, 1.6, angle, 0.0, integrator="radau")
        assert fast.status == reference.status and fast.status != "ok"


def test_table_reports_progress_per_case():
    """Independent route: the contract, one call per case with done counting up to the total."""
    calls = []
    rows = cost.passive_check_table(damping_ratios=(0.05, 0.1), ground_stiffness_ratios=(100.0,),
                                    progress=lambda done, total, row: calls.append((done, total, row["zeta"])),
                                    actuators=("hip_torque", "rest_length"))
    assert calls == [(1, 4, 0.05), (2, 4, 0.1), (3, 4, 0.05), (4, 4, 0.1)] and len(rows) == 4
    assert [row["actuator"] for row in rows] == ["hip_torque", "hip_torque", "rest_length", "rest_length"]


def test_unknown_integrator_is_refused_by_name():
    """Independent route: the documented choices."""
    with pytest.raises(ValueError, match="integrator"):
        cost.actuated_stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0, 0.0, integrator="euler")
