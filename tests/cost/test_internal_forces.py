"""Internal forces of the massless two-link leg (issue 4): knee torque by virtual
work, axial forces by projecting F onto segment vectors built here, moment balance of
the shank, peaks against the core's own peak force."""

import math

import numpy as np
import pytest

import segslip
from segslip import cost

LEGS = [segslip.LinearKneeLeg(20.0, 0.8, 110.0, attachment=(0.4, 0.7)),
        segslip.LinearKneeLeg(20.0, 1.0, 60.0),
        segslip.RotationalKneeLeg(20.0, 1.3, 120.0)]
LENGTHS = np.linspace(0.8, 1.0, 9)


def _phi(leg, l):
    l1, l2 = leg.segment_lengths
    return math.acos((l1**2 + l2**2 - l**2) / (2 * l1 * l2))


def _frame(leg, l):
    """Foot at the origin, hip at (0, l), knee from the two circles |K| = l2, |K - H| = l1."""
    l1, l2 = leg.segment_lengths
    ky = (l2**2 - l1**2 + l**2) / (2 * l)
    knee = np.array([math.sqrt(l2**2 - ky**2), ky])
    return np.zeros(2), np.array([0.0, l]), knee


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: f"{leg.kind}-{leg.knee_angle:g}")
def test_knee_torque_by_virtual_work(leg):
    loads = cost.internal_forces(leg, LENGTHS)
    step = 1e-6
    for l, torque, force in zip(LENGTHS[:-1], loads["knee_torque"][:-1], loads["leg_force"][:-1]):
        dphi_dl = (_phi(leg, l + step) - _phi(leg, l - step)) / (2 * step)
        # tau dphi = F dl; central difference of a smooth map, error ~1e-10 relative
        assert torque * dphi_dl == pytest.approx(force, rel=1e-7, abs=1e-9)


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: f"{leg.kind}-{leg.knee_angle:g}")
def test_axial_and_shear_by_projection(leg):
    """Route: F projected onto segment unit vectors built here from the two circles
    (dot product: axial; cross product: shear), for the thigh and the shank."""
    loads = cost.internal_forces(leg, LENGTHS)
    l1, l2 = leg.segment_lengths
    for i, l in enumerate(LENGTHS):
        foot, hip, knee = _frame(leg, l)
        axis = (hip - foot) / l  # F acts along the hip-foot line
        thigh = (hip - knee) / l1
        shank = (knee - foot) / l2
        f = loads["leg_force"][i]
        # the knee angle between the segment vectors (acos of a dot product, ~1e-8 deg)
        between = math.degrees(math.acos(float(-thigh @ shank)))
        assert loads["knee_angle_deg"][i] == pytest.approx(between, abs=1e-6)
        # same geometry by vectors instead of the law of cosines: rounding only
        assert loads["thigh_axial"][i] == pytest.approx(f * axis @ thigh, rel=1e-9, abs=1e-12)
        assert loads["shank_axial"][i] == pytest.approx(f * axis @ shank, rel=1e-9, abs=1e-12)
        cross = abs(axis[0] * shank[1] - axis[1] * shank[0])
        assert loads["shank_shear"][i] == pytest.approx(f * cross, rel=1e-9, abs=1e-12)
        cross = abs(axis[0] * thigh[1] - axis[1] * thigh[0])
        assert loads["thigh_shear"][i] == pytest.approx(f * cross, rel=1e-9, abs=1e-12)
    # moment balance of the shank about the knee (rotational spring): shear * l2 = torque
    if isinstance(leg, segslip.RotationalKneeLeg):
        assert np.allclose(loads["shank_shear"] * l2, loads["knee_torque"], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("leg", LEGS[:2], ids=lambda leg: f"{leg.kind}-{leg.knee_angle:g}")
def test_linear_spring_moment_balance_on_shank(leg):
    """Ground force at the foot plus the spring push at its attachment have no moment
    about the knee pin (the shank is massless); spring compression from the distance
    between the attachment points built here."""
    loads = cost.internal_forces(leg, LENGTHS)
    l1, l2 = leg.segment_lengths
    a, c = leg.attachment_lengths
    rest = None
    for i, l in enumerate(np.append(LENGTHS, 1.0)):
        foot, hip, knee = _frame(leg, l)
        on_thigh = knee + a * (hip - knee) / l1
        on_shank = knee + c * (foot - knee) / l2
        length = np.linalg.norm(on_shank - on_thigh)
        if i == len(LENGTHS):
            rest = length
    for i, l in enumerate(LENGTHS):
        foot, hip, knee = _frame(leg, l)
        on_thigh = knee + a * (hip - knee) / l1
        on_shank = knee + c * (foot - knee) / l2
        span = on_shank - on_thigh
        compression = leg.spring_constant * (rest - np.linalg.norm(span))
        assert loads["spring_force"][i] == pytest.approx(compression, rel=1e-9, abs=1e-12)  # rounding
        push = compression * span / np.linalg.norm(span)
        ground = np.array([0.0, loads["leg_force"][i]])

        def moment(r, f):
            return r[0] * f[1] - r[1] * f[0]

        total = moment(foot - knee, ground) + moment(on_shank - knee, push)
        # equilibrium holds exactly; rounding on forces of order 10
        assert total == pytest.approx(0.0, abs=1e-9)
        pin = -(ground + push)
        assert loads["knee_joint_force"][i] == pytest.approx(np.linalg.norm(pin), rel=1e-9)


def test_peaks_over_the_stance():
    leg = segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.05)
    result = segslip.stride(leg, 1.05, 1.6, 27.0, trajectory=True)
    peaks = cost.peak_internal_forces(leg, result)
    # the core locates the peak leg force by its own golden-section search
    assert peaks["peak_leg_force"] == pytest.approx(result.peak_force, rel=1e-9)
    # rotational spring: torque c (phi0 - phi) is largest at the smallest knee angle
    expected = leg.spring_constant * (leg.rest_knee_angle - math.radians(result.min_knee_angle_deg))
    assert peaks["peak_knee_torque"] == pytest.approx(expected, rel=1e-9)  # same min length, rounding
    samples = np.abs(result.trajectory["knee_torque"]).max()
    assert samples <= peaks["peak_knee_torque"] * (1 + 1e-12)  # samples cannot exceed the peak
    # peak_knee_torque takes the compiled route (grid + golden section), this the scan +
    # bounded Brent: two maximisers of one smooth curve agree to rounding
    assert cost.peak_knee_torque(leg, result) == pytest.approx(peaks["peak_knee_torque"], rel=1e-12)


def test_peaks_of_a_failed_gait_are_none():
    leg = segslip.RotationalKneeLeg(20.0, 1.0, 110.0)
    assert cost.peak_internal_forces(leg, segslip.stride(leg, 0.5, 1.0, 20.0)) is None


def test_load_table_over_rest_knee_angle():
    """Linear knee spring with p1 = p2: the leg is exactly a straight leg of stiffness
    p^2 rk (docs/model.md identity), so every phi0 has the same gait and the same peak leg
    force, while the knee torque tau = F l1 l2 sin(phi)/l grows without bound as phi0 -> 0
    (l1 l2 ~ 1/phi0^2, sin phi ~ phi0)."""
    angles = (10.0, 20.0, 40.0, 90.0, 150.0, 175.0)
    rows = cost.knee_angle_load_table("linear-knee", knee_angles=angles, attachment=(0.5, 0.5))
    forces = [row["peak_leg_force"] for row in rows]
    assert all(row["status"] == "ok" for row in rows)
    # same dynamics at every phi0: fixed points agree to the solver tolerance
    assert np.allclose(forces, forces[0], rtol=1e-8)
    torques = [row["peak_knee_torque"] for row in rows]
    assert all(a > b for a, b in zip(torques, torques[1:]))
    # tau ~ 1/phi0 near the fold: halving phi0 nearly doubles the peak torque (O(phi0^2))
    assert torques[0] / torques[1] == pytest.approx(2.0, rel=0.05)
