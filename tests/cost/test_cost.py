"""Cost of locomotion, mobility and performance index (docs/model.md eqs. 13-19).

Expectations come from the independent model of tests/conftest.py (its own constants,
scipy solve_ivp and quadratures of damper power), from conservation identities, from
closed forms, from a finite-difference foot Jacobian and from plain per-design loops."""

import math

import numpy as np
import pytest
from conftest import independent_stride
from scipy.integrate import trapezoid

import segslip
from segslip import cost

HEIGHT, SPEED, ANGLE = 1.05, 1.6, 27.0


def _legs():
    return [segslip.StraightLeg(20.0, damping_ratio=0.1),
            segslip.LinearKneeLeg(20.0, 0.8, 110.0, attachment=(0.4, 0.7), damping_ratio=0.1),
            segslip.RotationalKneeLeg(20.0, 1.0, 120.0, damping_ratio=0.1)]


GROUNDS = [segslip.Ground(), segslip.Ground(40.0, 0.25), segslip.Ground(300.0, 0.8, "returned")]


@pytest.mark.parametrize("ground", GROUNDS, ids=["default", "soft", "stiff-returned"])
@pytest.mark.parametrize("leg", _legs(), ids=lambda leg: leg.kind)
def test_losses_match_independent_quadrature(leg, ground):
    """Route: ``independent_stride`` (tests/conftest.py): the leg damper and the ground
    constants rg = ratio r, bg* = 2 zeta_g sqrt(rg) re-derived from docs/model.md in the
    test, the leg loss as a quadrature of the damper power b (dq/dl l_dot)^2 along the
    trajectory, the ground as its own ODE driven by F(t); e* = E*/(T* v*) from those."""
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE, ground)
    assert result.ok
    expected = independent_stride(leg, HEIGHT, SPEED, ANGLE, ground)
    record = cost.cost_of(result)
    # the core integrates the losses at loss_rtol = 1e-9 (measured agreement ~2e-9)
    assert record.leg_loss == pytest.approx(expected["leg_loss"], rel=1e-7)
    assert record.ground_damping_loss == pytest.approx(expected["ground_damping_loss"], rel=1e-7)
    # the stored energy is a residual of the fast ground state: bounded relative to the ground loss
    assert abs(record.ground_stored - expected["ground_stored"]) <= 1e-7 * expected["ground_loss"]
    assert record.ground_loss == pytest.approx(expected["ground_loss"], rel=1e-7)
    assert record.total_loss == pytest.approx(expected["leg_loss"] + expected["ground_loss"], rel=1e-7)
    # eq. 17 from its definition: E* / (T* v*), v* = stride length / stride time of the model
    e_star = (expected["leg_loss"] + expected["ground_loss"]) / (expected["stride_time"] * expected["mean_speed"])
    assert record.cost_of_locomotion == pytest.approx(e_star, rel=1e-7)
    assert record.ground_storage == ground.storage


def test_ground_storage_returned_excludes_stored_energy():
    leg = _legs()[0]
    lost = cost.cost_of(segslip.stride(leg, HEIGHT, SPEED, ANGLE, segslip.Ground(storage="lost")))
    kept = cost.cost_of(segslip.stride(leg, HEIGHT, SPEED, ANGLE, segslip.Ground(storage="returned")))
    # the storage option only books the same stored energy differently (same stride)
    assert lost.ground_loss - kept.ground_loss == pytest.approx(lost.ground_stored, rel=1e-12)
    assert kept.ground_storage == "returned"


@pytest.mark.parametrize("leg", _legs(), ids=lambda leg: leg.kind)
def test_ground_energy_balance(leg):
    """Work on the ground, integral of F lg_dot = integral of (rg lg + bg lg_dot) lg_dot
    = stored energy + damping loss (eq. 14 times lg_dot)."""
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE)
    record = cost.cost_of(result)
    # three separately integrated quantities at loss_rtol = 1e-9
    assert result.ground_work == pytest.approx(record.ground_damping_loss + record.ground_stored, rel=1e-7)


def test_specific_resistance_in_si():
    """Route: ``independent_stride`` gives E*, T* and v*; the SI energy, power and speed
    are formed by hand from m, l0 and a gravity of 3.71 m/s^2 (Mars), and e = P/(m g v)
    (eq. 16) from them equals e* (eq. 17)."""
    m, l0, g = 30.0, 0.6, 3.71
    robot = segslip.Robot(mass=m, leg_length=l0, stiffness=m * g * 20 / l0, gravity=g)
    leg = segslip.StraightLeg(robot.relative_stiffness, damping_ratio=0.1)
    record = cost.cost_of(segslip.stride(leg, HEIGHT, SPEED, ANGLE), robot)
    expected = independent_stride(leg, HEIGHT, SPEED, ANGLE)
    total = expected["leg_loss"] + expected["ground_loss"]
    energy = total * m * g * l0
    seconds = expected["stride_time"] * math.sqrt(l0 / g)
    power = energy / seconds
    speed = expected["mean_speed"] * math.sqrt(g * l0)
    # losses agree to ~1e-9 relative, times and lengths to ~1e-12 (see above)
    assert record.si["energy_per_stride_j"] == pytest.approx(energy, rel=1e-7)
    assert record.si["leg_loss_j"] == pytest.approx(expected["leg_loss"] * m * g * l0, rel=1e-7)
    assert record.si["ground_loss_j"] == pytest.approx(expected["ground_loss"] * m * g * l0, rel=1e-7)
    assert record.si["stride_time_s"] == pytest.approx(seconds, rel=1e-10)
    assert record.si["stride_length_m"] == pytest.approx(expected["stride_length"] * l0, rel=1e-10)
    assert record.si["mean_speed_mps"] == pytest.approx(speed, rel=1e-10)
    assert record.si["mean_power_w"] == pytest.approx(power, rel=1e-7)
    assert record.si["specific_resistance"] == pytest.approx(power / (m * g * speed), rel=1e-7)
    assert record.si["specific_resistance"] == pytest.approx(expected["cost_of_locomotion"], rel=1e-7)


def test_failed_gait_has_no_numbers():
    record = cost.cost_of(segslip.stride(_legs()[0], 0.5, 1.0, 20.0))  # apex below cos(20 deg)
    assert record.status == "no_touchdown"
    assert record.cost_of_locomotion is None and record.total_loss is None


# ---------------------------------------------------------------- mobility
def _foot(l1, l2, hip_angle, knee_angle):
    """Foot position of a two-link leg from (hip angle, internal knee angle)."""
    knee = np.array([l1 * math.sin(hip_angle), -l1 * math.cos(hip_angle)])
    shank = hip_angle + math.pi - knee_angle  # internal angle phi between the segments
    return knee + l2 * np.array([math.sin(shank), -math.cos(shank)])


def _numerical_omega(l1, l2, phi):
    step = 1e-6
    jac = np.column_stack([
        (_foot(l1, l2, 0.3 + step, phi) - _foot(l1, l2, 0.3 - step, phi)) / (2 * step),
        (_foot(l1, l2, 0.3, phi + step) - _foot(l1, l2, 0.3, phi - step)) / (2 * step)])
    return math.sqrt(np.linalg.det(jac @ jac.T))


@pytest.mark.parametrize("ratio,knee", [(1.0, 110.0), (0.6, 70.0), (1.7, 150.0)])
def test_mobility_closed_form_and_jacobian(ratio, knee):
    leg = segslip.RotationalKneeLeg(20.0, ratio, knee)
    l1, l2 = leg.segment_lengths
    phi = math.radians(knee)
    omega = cost.mobility_of(leg, None, omega_at="touchdown", omega_units="leg_length")
    assert omega == pytest.approx(l1 * l2 * abs(math.sin(phi)), rel=1e-12)  # closed form, eq. 18
    # central differences of a smooth map: truncation ~1e-12, rounding ~1e-10
    assert omega == pytest.approx(_numerical_omega(l1, l2, phi), rel=1e-8)
    reach = cost.mobility_of(leg, None, omega_at="touchdown", omega_units="reach")
    assert reach == pytest.approx(omega / ((l1 + l2) ** 2 / 4), rel=1e-12)


def test_reach_mobility_is_one_at_equal_segments_and_right_angle():
    leg = segslip.LinearKneeLeg(20.0, 1.0, 90.0)
    # l1 = l2 and sin 90 deg = 1: omega = l^2 / ((2 l)^2 / 4) = 1 up to rounding
    assert cost.mobility_of(leg, None, "touchdown", "reach") == pytest.approx(1.0, abs=1e-15)


def test_mobility_along_stance_from_trajectory():
    leg = segslip.LinearKneeLeg(20.0, 1.0, 130.0, damping_ratio=0.1)
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE, trajectory=True)
    tr = result.trajectory
    on = tr["stance"]
    l1, l2 = leg.segment_lengths
    omega = l1 * l2 * np.abs(np.sin(np.radians(tr["knee_angle_deg"][on])))
    lowest = cost.mobility_of(leg, result, "stance_min", "leg_length")
    # the samples pass near, not through, the deepest compression: they stay above the min
    assert lowest <= omega.min() + 1e-12
    assert lowest == pytest.approx(omega.min(), rel=1e-4)  # dense samples, 8 per step
    mean = cost.mobility_of(leg, result, "stance_mean", "leg_length")
    t = tr["t"][on]
    # trapezoid rule over ~100 dense samples of a smooth curve
    assert mean == pytest.approx(trapezoid(omega, t) / (t[-1] - t[0]), rel=1e-4)


def test_straight_leg_has_no_mobility():
    leg = segslip.StraightLeg(20.0)
    assert cost.mobility_of(leg, segslip.stride(leg, HEIGHT, SPEED, ANGLE)) is None


@pytest.mark.parametrize("kwargs", [{"omega_at": "apex"}, {"omega_units": "meters"}])
def test_mobility_bad_options(kwargs):
    with pytest.raises(ValueError, match="omega_"):
        cost.mobility_of(segslip.LinearKneeLeg(20.0, 1.0, 110.0), None, **kwargs)


# ------------------------------------------------------- performance index
def test_performance_index_signed_default():
    e = [0.2, 0.1, 0.4]
    w = [0.5, 0.25, 1.0]
    pi = cost.performance_index(e, w)
    expected = [-0.5 + 2.0, -0.25 + 1.0, -1.0 + 4.0]  # by hand: -w/max(w) + e/min(e)
    assert pi.values == pytest.approx(expected, rel=1e-15)
    assert pi.best_index == 1
    assert pi.options["w_omega"] == -1.0 and pi.options["w_e"] == 1.0 and pi.options["form"] == "signed"


def test_performance_index_literal_and_missing():
    pi = cost.performance_index([0.2, None, 0.1], [0.5, 0.9, 1.0], form="literal")
    assert pi.values[1] is None  # no e*: excluded, and excluded from max(omega)
    # by hand: w/max(w) + e/min(e) over the designs with both numbers
    assert pi.values[0] == pytest.approx(0.5 + 2.0, rel=1e-15)
    assert pi.values[2] == pytest.approx(1.0 + 1.0, rel=1e-15)
    assert pi.best_index == 2
    assert pi.options["w_omega"] == 1.0 and pi.max_mobility == 1.0


@pytest.mark.parametrize("kwargs,match", [
    ({"form": "plus"}, "form"),
    ({"w_e": float("nan")}, "w_e"),
    ({"w_omega": "x"}, "w_omega"),
    ({"w_e": 0.0, "w_omega": 0.0}, "both 0"),
    ({"form": "literal", "w_omega": -1.0}, "w_omega"),
    ({"form": "literal", "w_e": -2.0}, "w_e"),
])
def test_performance_index_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cost.performance_index([0.1, 0.2], [0.3, 0.4], **kwargs)


@pytest.mark.parametrize("e,w,match", [([0.1], [0.1, 0.2], "same length"), ([0.0, 0.1], [0.1, 0.2], "> 0"),
                                       ([0.1, 0.2], [-0.1, 0.2], ">= 0"), ([0.1, 0.2], [0.0, 0.0], "max")])
def test_performance_index_bad_values(e, w, match):
    with pytest.raises(ValueError, match=match):
        cost.performance_index(e, w)


def _brentq_fixed_point(leg, speed: float, height: float):
    """An independent fixed point: a scan of touchdown angles and brentq on next
    height - height over stride(), keeping a root whose next speed is +speed."""
    from scipy.optimize import brentq

    def residual(angle: float) -> float:
        result = segslip.stride(leg, height, speed, angle)
        return result.apex_height - height if result.ok else math.nan

    angles = np.linspace(1.0, 60.0, 60)
    values = [residual(a) for a in angles]
    for i in range(len(angles) - 1):
        f0, f1 = values[i], values[i + 1]
        if math.isfinite(f0) and math.isfinite(f1) and f0 * f1 <= 0.0 and f0 != f1:
            angle = brentq(residual, angles[i], angles[i + 1], xtol=1e-13, rtol=1e-14)
            result = segslip.stride(leg, height, speed, angle)
            if result.ok and abs(result.apex_speed - speed) < 1e-6 * max(1.0, speed):
                return result
    raise AssertionError("no brentq fixed point")


def test_fixed_point_gait_and_extras():
    """A fixed point from segslip.gaits carries its stride: the cost record and the
    fixedpoint --json extras agree with a brentq fixed point found here on stride()."""
    leg = segslip.LinearKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)
    fixed = cost.find_fixed_point(leg, 1.6, 1.05)
    own = _brentq_fixed_point(leg, 1.6, 1.05)
    # both solve next height = height to ~1e-12; e* is smooth in the touchdown angle
    assert cost.cost_of(fixed).cost_of_locomotion == pytest.approx(own.cost_of_locomotion, rel=1e-8)
    extras = cost.gait_extras(leg, fixed)
    assert set(extras) == {"leg_loss", "ground_loss", "ground_stored", "cost_of_locomotion", "mobility",
                           "peak_knee_torque"}
    assert extras["mobility"] == pytest.approx(cost.mobility_of(leg, own), rel=1e-8)  # same gait, two solvers


MOBILITY_LEGS = _legs()[1:] + [  # phi0 = 100 deg: here the stance minimum is at the deepest compression
    segslip.LinearKneeLeg(20.0, 1.0, 100.0, attachment=(0.4, 0.7), damping_ratio=0.1),
    segslip.RotationalKneeLeg(20.0, 1.3, 100.0, damping_ratio=0.1)]


@pytest.mark.parametrize("leg", MOBILITY_LEGS, ids=lambda leg: f"{leg.kind}-{leg.knee_angle:g}")
def test_mobility_options_against_the_independent_stride(leg):
    """Route: ``independent_stride`` gives the deepest compression (scipy event at
    l_dot = 0) and the stance integral of l1 l2 sin phi (quadrature); omega over the
    stance is then scanned on 2001 leg lengths in [l_min, 1] here (no unimodality
    assumed), with l1, l2 and phi from docs/model.md's geometry written in the test."""
    from conftest import model_leg

    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE)
    expected = independent_stride(leg, HEIGHT, SPEED, ANGLE)
    m = model_leg(leg)
    reach = (m.thigh + m.shank) ** 2 / 4.0
    lengths = np.linspace(expected["min_leg_length"], 1.0, 2001)
    omega = np.array([m.thigh * m.shank * abs(math.sin(m.knee_angle(l))) for l in lengths])
    if leg.knee_angle == 100.0:
        assert omega.argmin() == 0  # the case where l_min decides omega
    # l_min agrees to 1e-9 and omega is Lipschitz in l with constant ~2: 1e-8 leaves margin
    for units, scale in (("leg_length", 1.0), ("reach", reach)):
        assert cost.mobility_of(leg, result, "stance_min", units) == pytest.approx(omega.min() / scale, abs=1e-8)
        touchdown = m.thigh * m.shank * math.sin(m.rest_angle) / scale
        assert cost.mobility_of(leg, result, "touchdown", units) == pytest.approx(touchdown, rel=1e-12)
        mean = expected["stance_mobility_integral"] / expected["stance_time"] / scale
        # quadrature vs the core's loss-controlled integral (loss_rtol 1e-9)
        assert cost.mobility_of(leg, result, "stance_mean", units) == pytest.approx(mean, rel=1e-7)


def test_performance_index_against_a_plain_loop():
    """Route: eq. 19 written as a plain loop in the test over random designs with some
    missing, for both forms and several weights."""
    rng = np.random.default_rng(7)
    e = list(rng.uniform(0.05, 0.5, 12))
    w = list(rng.uniform(0.1, 1.0, 12))
    e[3] = None
    w[8] = None
    for form, w_e, w_omega in (("signed", 1.0, -1.0), ("signed", 2.0, -0.5), ("literal", 1.0, 1.0),
                               ("literal", 0.3, 2.0)):
        usable = [i for i in range(12) if e[i] is not None and w[i] is not None]
        min_e = min(e[i] for i in usable)
        max_w = max(w[i] for i in usable)
        expected = [w_omega * w[i] / max_w + w_e * e[i] / min_e if i in usable else None for i in range(12)]
        pi = cost.performance_index(e, w, w_e, w_omega, form)
        for got, want in zip(pi.values, expected):
            assert (got is None) == (want is None)
            if want is not None:
                assert got == pytest.approx(want, rel=1e-14)  # the same few operations: rounding
        best = min(usable, key=lambda i: expected[i])
        assert pi.best_index == best and pi.min_cost == min_e and pi.max_mobility == max_w


def test_mobility_options_given_as_runtime_strings():
    """Route: option values read from a TOML file or the command line are strings built at
    run time (not interned literals); "touchdown" so built must still need no gait and
    equal the closed form l1 l2 sin phi0 / ((l1 + l2)^2 / 4) computed here."""
    leg = segslip.LinearKneeLeg(20.0, 1.2, 105.0, attachment=(0.3, 0.6))
    option = "".join(["touch", "down"])
    l1, l2 = leg.segment_lengths
    expected = l1 * l2 * math.sin(math.radians(105.0)) / ((l1 + l2) ** 2 / 4.0)
    assert cost.mobility_of(leg, None, omega_at=option) == pytest.approx(expected, rel=1e-12)
    units = "".join(["re", "ach"])
    assert cost.mobility_of(leg, None, omega_at=option, omega_units=units) == pytest.approx(expected, rel=1e-12)
