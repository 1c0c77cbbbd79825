"""One stride: conservation laws, docs/model.md identities and symmetries, failure statuses."""

import dataclasses
import math

import numpy as np
import pytest
from conftest import RUNNING_APEX, total_energy

import segslip
from segslip import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, Status, stride
from segslip._core import legforce as core
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters


def apex_map(leg, height=1.05, speed=1.6, angle=25.0, **kw):
    result = stride(leg, height, speed, angle, **kw)
    assert result.ok, result.reason
    return np.array([result.apex_height, result.apex_speed])


# the passive map conserves E exactly; the integrator at rtol 1e-11 keeps it to ~1e-13,
# and the issue sets the bar at 1e-10
ENERGY_TOL = 1e-10


@pytest.mark.parametrize("height,speed,angle", [(1.05, 1.6, 25.0), (1.2, 0.9, 15.0), (1.1, 2.0, 28.0), (1.3, 2.5, 32.0), (1.02, 0.5, 10.0)])
def test_passive_stride_conserves_energy(any_leg, height, speed, angle):
    result = stride(any_leg, height, speed, angle)
    assert result.ok, result.reason
    assert abs(total_energy(result.apex_height, result.apex_speed) - total_energy(height, speed)) <= ENERGY_TOL


def test_energy_along_the_stance_is_constant(any_leg):
    # kinetic + potential + spring energy at every dense-output sample; the spring
    # energy from its closed form on the spring's own coordinate (docs/model.md "Legs")
    result = stride(any_leg, **RUNNING_APEX, trajectory=True)
    traj = result.trajectory
    stance = traj["stance"]
    p = any_leg._p
    rest = core.spring_coordinate(p, 1.0)
    if any_leg.kind == "rotational-knee":
        rest = any_leg.rest_knee_angle
    spring = np.array([0.5 * p[core.P_SPRING] * (core.spring_coordinate(p, l) - rest) ** 2 for l in traj["leg_length"][stance]])
    t = traj["t"][stance]
    # speeds by differentiating the sampled path would be inexact: use energy at apex and
    # the height/length samples instead: E - y - U must equal the kinetic energy >= 0,
    # and match v^2/2 from a spline of the sampled positions to spline accuracy
    from scipy.interpolate import CubicSpline

    x_spline = CubicSpline(t, traj["x"][stance])
    y_spline = CubicSpline(t, traj["y"][stance])
    inner = slice(3, -3)  # spline end effects
    kinetic = 0.5 * (x_spline(t, 1) ** 2 + y_spline(t, 1) ** 2)
    energy = kinetic + traj["y"][stance] + spring
    expected = total_energy(RUNNING_APEX["height"], RUNNING_APEX["speed"])
    # cubic-spline derivatives of ~300 samples over a stance are accurate to ~1e-6
    assert np.max(np.abs(energy[inner] - expected)) < 1e-5


def test_liftoff_is_at_free_length_and_touchdown_at_cos_angle(any_leg):
    result = stride(any_leg, **RUNNING_APEX)
    foot = result.touchdown["x"] + math.sin(math.radians(25.0))
    lift = result.liftoff
    # event location on the dense output is converged to double precision; the state
    # there carries the integrator's ~1e-12 error
    assert math.hypot(lift["x"] - foot, lift["y"]) == pytest.approx(1.0, abs=1e-11)
    assert result.touchdown["y"] == pytest.approx(math.cos(math.radians(25.0)), abs=1e-15)
    # ballistic flight: apex height from the liftoff state in closed form
    assert result.apex_height == pytest.approx(lift["y"] + lift["yd"] ** 2 / 2, abs=1e-15)


def test_stride_bookkeeping_closed_forms(any_leg):
    """Route: ballistic flight in closed form: the fall from the apex to y = cos(theta)
    takes sqrt(2 (h - cos theta)), and the rise from liftoff to the next apex takes yd at
    liftoff (g = 1). (The sums and ratios built from these are checked against the
    independent model in test_stride_independent.py.)"""
    r = stride(any_leg, **RUNNING_APEX)
    fall = math.sqrt(2 * (1.05 - math.cos(math.radians(25.0))))
    assert r.fall_time == pytest.approx(fall, rel=1e-15)
    assert r.rise_time == pytest.approx(r.liftoff["yd"], rel=1e-15)
    assert r.touchdown["yd"] == pytest.approx(-fall, rel=1e-15)


def test_ground_energy_balance(any_leg):
    # work done on the ground = damping loss + energy stored at liftoff (eq. 14-15)
    r = stride(any_leg, **RUNNING_APEX)
    # the three integrals are controlled at loss_rtol = 1e-9
    assert r.ground_work == pytest.approx(r.ground_damping_loss + r.ground_stored, rel=1e-8)


def test_ground_storage_option():
    leg = StraightLeg(20.0, damping_ratio=0.1)
    lost = stride(leg, **RUNNING_APEX, ground=Ground(storage="lost"))
    returned = stride(leg, **RUNNING_APEX, ground=Ground(storage="returned"))
    assert returned.ground_loss == pytest.approx(lost.ground_damping_loss, rel=1e-15)
    assert lost.ground_loss - returned.ground_loss == pytest.approx(lost.ground_stored, rel=1e-12)
    assert returned.options["ground"]["storage"] == "returned"


def test_leg_loss_is_linear_in_damper_and_leaves_motion_unchanged():
    # passive premise: the damper does not act on the motion, so Em* is linear in zeta
    a = stride(StraightLeg(20.0, damping_ratio=0.1), **RUNNING_APEX)
    b = stride(StraightLeg(20.0, damping_ratio=0.3), **RUNNING_APEX)
    # the loss states share the error control, so the step sequences (not the motion) differ
    assert b.leg_loss == pytest.approx(3.0 * a.leg_loss, rel=1e-8)
    assert b.apex_height == pytest.approx(a.apex_height, abs=1e-10)


# different legs integrate to the same ODE on different step sequences: ~1e-11
MAP_TOL = 1e-9


@pytest.mark.parametrize("p,rk", [(0.5, 80.0), (0.8, 25.0), (1.0, 17.0)])
def test_linear_knee_with_equal_attachments_is_a_straight_leg(p, rk):
    # docs/model.md identity: p1 = p2 = p is exactly a straight leg of stiffness p^2 rk
    for ratio, angle in ((1.0, 110.0), (0.5, 80.0), (2.0, 150.0)):
        knee = LinearKneeLeg(rk, ratio, angle, attachment=(p, p), normalization="knee")
        straight = StraightLeg(p * p * rk)
        assert np.allclose(apex_map(knee), apex_map(straight), rtol=0, atol=MAP_TOL)


def test_rotational_leg_symmetry_under_inverse_ratio():
    # docs/model.md: the rotational leg is unchanged under lambda -> 1/lambda
    for ratio in (0.5, 0.8, 1.7):
        a = RotationalKneeLeg(20.0, ratio, 100.0)
        b = RotationalKneeLeg(20.0, 1.0 / ratio, 100.0)
        assert np.allclose(apex_map(a), apex_map(b), rtol=0, atol=MAP_TOL)


def test_linear_leg_symmetry_under_inverse_ratio_and_swapped_attachments():
    # docs/model.md: the linear leg is unchanged under (lambda, p1, p2) -> (1/lambda, p2, p1)
    for ratio, (p1, p2) in ((0.6, (0.3, 0.9)), (1.8, (0.7, 0.2))):
        a = LinearKneeLeg(20.0, ratio, 105.0, attachment=(p1, p2), damping_ratio=0.1)
        b = LinearKneeLeg(20.0, 1.0 / ratio, 105.0, attachment=(p2, p1), damping_ratio=0.1)
        ra, rb = stride(a, **RUNNING_APEX), stride(b, **RUNNING_APEX)
        assert ra.apex_height == pytest.approx(rb.apex_height, abs=MAP_TOL)
        assert ra.apex_speed == pytest.approx(rb.apex_speed, abs=MAP_TOL)
        assert ra.leg_loss == pytest.approx(rb.leg_loss, rel=1e-8)  # loss_rtol 1e-9 on each


def test_vertical_hopping_has_closed_form_stance_time():
    # theta = 0, no forward speed: the stance is half a period of a linear oscillator
    # about the static deflection, offset by gravity: y'' = r (1 - y) - 1.
    r, height = 20.0, 1.2
    result = stride(StraightLeg(r), height, 0.0, 0.0)
    assert result.status == "bounces_backward"  # zero forward speed is not running
    # solve the same oscillator in closed form: y = 1 - 1/r + A cos(w t + phase)
    w = math.sqrt(r)
    v0 = -math.sqrt(2 * (height - 1.0))
    offset = 1.0 / r  # y - (1 - 1/r) at touchdown
    # time to return to y = 1 with positive speed: by symmetry 2 (pi - atan2(|v0|/w, offset)) / w
    expected = 2.0 * (math.pi - math.atan2(-v0 / w, offset)) / w
    assert result.reason.endswith(")")
    p = core_parameters(StraightLeg(r), Ground(), DEFAULT_TOLERANCES)
    out = np.empty(st.N_OUT)
    st.stride_kernel(p, height, 0.0, 0.0, out, np.empty((0, st.N_TRAJ_COLS)), 0)
    # the stride ended at liftoff (then flagged for zero speed): its time is the stance
    assert out[st.O_EVENT_TIME] == pytest.approx(expected, rel=1e-10)  # integrator rtol 1e-11


# ---- every failure status from a constructed case ----


def test_status_no_touchdown():
    """Route: the apex 0.8 is below the touchdown height cos 30 deg = 0.866, so the foot
    never lands and no stance step is integrated (steps = 0, nothing to report)."""
    r = stride(StraightLeg(20.0), 0.8, 1.6, 30.0)
    assert r.status == Status.NO_TOUCHDOWN.value
    assert "never lands" in r.reason and r.apex_height is None
    assert r.steps == 0 and r.stance_time is None and r.fall_time is None


def test_status_hip_hits_ground():
    # a soft straight leg dropped from high: r/2 (1 - 0)^2 = 1 < fall energy 3
    r = stride(StraightLeg(2.0), 3.0, 0.0, 0.0)
    assert r.status == Status.HIP_HITS_GROUND.value


def test_status_leg_folded():
    # a soft linear knee leg with unequal segments folds (l -> |l1 - l2| > 0) first
    r = stride(LinearKneeLeg(2.0, 2.0, 110.0, attachment=(0.5, 0.5)), 3.0, 0.0, 0.0)
    assert r.status == Status.LEG_FOLDED.value


def test_status_leg_overextended_at_core_level():
    # unreachable with the passive legs (l <= 1 < l1 + l2 in stance); the event itself
    # is checked on a leg whose straight length is cut to 0.99 l0
    p = core_parameters(RotationalKneeLeg(20.0, 1.0, 110.0), Ground(), DEFAULT_TOLERANCES)
    p[core.P_L_MAX] = 0.99
    out = np.empty(st.N_OUT)
    st.stride_kernel(p, 1.05, 1.6, math.radians(25.0), out, np.empty((0, st.N_TRAJ_COLS)), 0)
    assert out[st.O_STATUS] == st.LEG_OVEREXTENDED


def test_status_liftoff_descending():
    r = stride(StraightLeg(20.0), 1.05, 1.6, 60.0)
    assert r.status == Status.LIFTOFF_DESCENDING.value
    assert r.cost_of_locomotion is None and r.apex_speed is None


def test_status_bounces_backward():
    r = stride(StraightLeg(20.0), 1.05, 0.2, 30.0)
    assert r.status == Status.BOUNCES_BACKWARD.value


def test_status_no_liftoff_and_step_size_underflow_at_core_level():
    p = core_parameters(StraightLeg(20.0), Ground(), DEFAULT_TOLERANCES)
    bad = p.copy()
    bad[core.P_SPRING] = np.nan  # a force law that is NaN everywhere
    out = np.empty(st.N_OUT)
    st.stride_kernel(bad, 1.05, 1.6, math.radians(25.0), out, np.empty((0, st.N_TRAJ_COLS)), 0)
    assert out[st.O_STATUS] == st.STEP_SIZE_UNDERFLOW
    # a stance that outlasts its time bound (cut to 0.05 here; a stance is ~0.6)
    short = p.copy()
    short[core.P_MAX_STANCE_TIME] = 0.05
    st.stride_kernel(short, 1.05, 1.6, math.radians(25.0), out, np.empty((0, st.N_TRAJ_COLS)), 0)
    assert out[st.O_STATUS] == st.NO_LIFTOFF
    reference = np.empty(st.N_OUT)
    from segslip.stride_map import stride_reference

    stride_reference(short, 1.05, 1.6, math.radians(25.0), reference)
    assert reference[st.O_STATUS] == st.NO_LIFTOFF


def test_failures_never_report_nan_numbers():
    for args in ((0.8, 1.6, 30.0), (1.05, 1.6, 60.0), (3.0, 0.0, 0.0)):
        r = stride(StraightLeg(2.0), *args)
        assert not r.ok
        for key, value in r.to_dict().items():
            assert not (isinstance(value, float) and math.isnan(value)), key


def test_result_records_inputs_and_options():
    """Route: the stride is re-run from nothing but its own record (leg rebuilt by
    its kind's class (``segslip.model.leg_class``) from ``options["leg"]``, ground from ``options["ground"]``, apex from
    ``inputs``) and must come out bit-for-bit the same: the record names every input and
    option that changes the result."""
    leg = RotationalKneeLeg(20.0, 0.8, 100.0, damping_ratio=0.2, normalization="knee", damping="knee")
    r = stride(leg, **RUNNING_APEX, ground=Ground(50.0, 0.3, "returned"))
    record = dict(r.options["leg"])
    rebuilt = segslip.model.leg_class(record.pop("kind"))(**record)
    again = stride(rebuilt, r.inputs["height"], r.inputs["speed"], r.inputs["touchdown_angle_deg"],
                   ground=Ground(**r.options["ground"]))
    for key in ("apex_height", "apex_speed", "leg_loss", "ground_loss", "peak_force", "min_leg_length"):
        assert getattr(again, key) == getattr(r, key), key
    assert r.options["backend"] == "compiled"
    assert set(r.options["tolerances"]) == {"rtol", "atol", "loss_rtol", "loss_atol"}


def test_jacobian_against_central_differences(any_leg):
    r = stride(any_leg, **RUNNING_APEX, jacobian=True)
    jac = np.array(r.jacobian)
    x0 = np.array([1.05, 1.6, math.radians(25.0), any_leg.stiffness])

    def apex(x):
        leg = dataclasses.replace(any_leg, stiffness=x[3])
        out = stride(leg, x[0], x[1], math.degrees(x[2]))
        return np.array([out.apex_height, out.apex_speed])

    for j in range(4):
        step = 1e-5 * max(1.0, abs(x0[j]))
        e = np.zeros(4)
        e[j] = step
        fd = (apex(x0 + e) - apex(x0 - e)) / (2 * step)
        # central differences: truncation ~step^2 ~1e-10, integrator noise 1e-11/step ~1e-6
        assert np.allclose(jac[:, j], fd, rtol=1e-6, atol=1e-7), j


def test_trajectory_samples(any_leg):
    r = stride(any_leg, **RUNNING_APEX, trajectory=True)
    traj = r.trajectory
    n = traj["t"].size
    for key in ("x", "y", "leg_length", "leg_force", "knee_torque", "stance", "ground_deflection"):
        assert traj[key].shape == (n,)
    assert np.all(np.diff(traj["t"]) > 0)
    assert traj["t"][-1] == pytest.approx(r.stride_time, rel=1e-14)
    assert traj["y"][-1] == pytest.approx(r.apex_height, rel=1e-12)
    assert np.max(traj["leg_force"]) <= r.peak_force * (1 + 1e-9)  # peak is the max over [l_min, 1]
    if any_leg.kind != "straight":
        assert np.min(traj["knee_angle_deg"]) >= r.min_knee_angle_deg - 1e-6


def test_bad_stride_inputs():
    leg = StraightLeg(20.0)
    cases = [
        (dict(height=0.0), "height"),
        (dict(height=float("nan")), "height"),
        (dict(speed=-1.0), "speed"),
        (dict(touchdown_angle=90.0), "touchdown_angle"),
        (dict(touchdown_angle=-90.0), "touchdown_angle"),
        (dict(touchdown_angle=float("nan")), "touchdown_angle"),
    ]
    for change, name in cases:
        args = {**RUNNING_APEX, **change}
        with pytest.raises(ValueError, match=name):
            stride(leg, **args)
    with pytest.raises(ValueError, match="leg"):
        stride("straight", **RUNNING_APEX)
    with pytest.raises(ValueError, match="ground"):
        stride(leg, **RUNNING_APEX, ground=100.0)
    with pytest.raises(ValueError, match="backend"):
        stride(leg, **RUNNING_APEX, backend="fortran")
    with pytest.raises(ValueError, match="rtol"):
        segslip.Tolerances(rtol=0.0)


def test_negative_touchdown_angles_give_statuses():
    """The foot behind the hip (a negative angle) is a stride like any other: it completes
    or ends with a failure status. Where the hip moves away from the foot at touchdown
    (l_dot > 0) the leg unloads at once and the hip still descends: liftoff_descending."""
    leg = StraightLeg(20.0)
    # l_dot at touchdown = speed sin|angle| - cos(angle) fall_time > 0 here
    unloading = stride(leg, 0.99, 3.0, -10.0)
    assert unloading.status == "liftoff_descending" and unloading.apex_height is None
    # a slow runner with the foot behind: the spring pushes the hip forward and up
    behind = stride(leg, 1.1, 0.3, -3.0)
    assert behind.status == "ok" and behind.apex_speed > 0.3
    assert behind.apex_height + 0.5 * behind.apex_speed ** 2 == pytest.approx(1.1 + 0.5 * 0.3 ** 2, abs=1e-9)
    # the scipy reference route agrees
    reference = stride(leg, 1.1, 0.3, -3.0, backend="scipy")
    assert reference.status == "ok" and reference.apex_height == pytest.approx(behind.apex_height, abs=1e-8)
    assert stride(leg, 0.99, 3.0, -10.0, backend="scipy").status == "liftoff_descending"
