"""Legs: force laws against closed forms and docs/model.md identities; validation."""

import math

import numpy as np
import pytest

import segslip
from segslip import LinearKneeLeg, RotationalKneeLeg, StraightLeg


def central_difference(function, x, step=1e-6):
    return (function(x + step) - function(x - step)) / (2.0 * step)


# central differences at step 1e-6 carry O(step^2 F''') ~ 1e-10 truncation and
# ~1e-10 rounding relative error; 1e-7 leaves margin for the stiffest knee springs.
FD_RTOL = 1e-7


@pytest.mark.parametrize(
    "leg",
    [
        StraightLeg(20.0),
        LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6)),
        LinearKneeLeg(35.0, 0.5, 70.0, attachment=(1.0, 0.2)),
        RotationalKneeLeg(20.0, 1.0, 110.0),
        RotationalKneeLeg(12.0, 2.0, 140.0),
    ],
)
def test_touchdown_normalisation_gives_stiffness_r_at_free_length(leg):
    slope = central_difference(leg.force, 1.0)
    assert -slope == pytest.approx(leg.stiffness, rel=FD_RTOL)
    assert leg.touchdown_stiffness == pytest.approx(leg.stiffness, rel=1e-12)  # rounding only


@pytest.mark.parametrize("leg", [LinearKneeLeg(20.0, 1.4, 100.0, attachment=(0.4, 0.8)), RotationalKneeLeg(20.0, 0.7, 120.0)])
def test_stiffness_at_is_minus_dF_dl(leg):
    for length in (0.95, 0.85, 0.75):
        assert leg.stiffness_at(length) == pytest.approx(-central_difference(leg.force, length), rel=FD_RTOL)


def test_rotational_knee_normalisation_closed_form():
    # docs/model.md: touchdown stiffness -dF/dl = c / (l1 l2 sin phi0)^2
    leg = RotationalKneeLeg(7.5, 1.3, 95.0, normalization="knee")
    l1, l2 = leg.segment_lengths
    expected = 7.5 / (l1 * l2 * math.sin(math.radians(95.0))) ** 2
    assert leg.touchdown_stiffness == pytest.approx(expected, rel=1e-12)  # rounding only
    assert -central_difference(leg.force, 1.0) == pytest.approx(expected, rel=FD_RTOL)


@pytest.mark.parametrize("ratio,angle", [(1.0, 110.0), (0.4, 60.0), (2.5, 170.0)])
def test_segments_reach_free_length_at_rest_angle(ratio, angle):
    leg = RotationalKneeLeg(20.0, ratio, angle)
    l1, l2 = leg.segment_lengths
    assert l1 / l2 == pytest.approx(ratio, rel=1e-14)  # rounding only
    length = math.sqrt(l1**2 + l2**2 - 2 * l1 * l2 * math.cos(math.radians(angle)))
    assert length == pytest.approx(1.0, rel=1e-14)  # law of cosines, rounding only
    assert leg.knee_angle_at(1.0) == pytest.approx(angle, abs=1e-6)  # acos near +-1 loses ~sqrt(eps)
    assert leg.force(1.0) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("p1,p2", [(0.3, 0.6), (1.0, 0.2), (0.5, 0.5)])
def test_spring_length_identity(p1, p2):
    # docs/model.md: lk^2 = (p1 - p2)(p1 l1^2 - p2 l2^2) + p1 p2 l^2, against the law of
    # cosines on the attachment points a = p1 l1, c = p2 l2 at the knee angle phi(l).
    leg = LinearKneeLeg(20.0, 1.3, 105.0, attachment=(p1, p2))
    l1, l2 = leg.segment_lengths
    a, c = leg.attachment_lengths
    for length in (1.0, 0.9, 0.8, 0.7):
        phi = math.radians(leg.knee_angle_at(length))
        law_of_cosines = math.sqrt(a * a + c * c - 2 * a * c * math.cos(phi))
        assert leg.spring_coordinate(length) == pytest.approx(law_of_cosines, rel=1e-9)  # acos/cos round trip


def test_linear_knee_force_from_spring_energy():
    # F = -dU/dl with U = rk/2 (lk - lk0)^2: finite difference of the energy
    leg = LinearKneeLeg(20.0, 0.9, 115.0, attachment=(0.7, 0.4))
    rest = leg.spring_coordinate(1.0)

    def energy(length):
        return 0.5 * leg.spring_constant * (leg.spring_coordinate(length) - rest) ** 2

    for length in (0.95, 0.8):
        assert leg.force(length) == pytest.approx(-central_difference(energy, length), rel=FD_RTOL)


def test_rotational_force_from_torque_by_virtual_work():
    # tau dphi = F dl, tau = c (phi0 - phi)
    leg = RotationalKneeLeg(20.0, 1.1, 115.0)
    for length in (0.97, 0.85):
        dphi_dl = central_difference(lambda l: math.radians(leg.knee_angle_at(l)), length)
        torque = leg.spring_constant * (leg.rest_knee_angle - math.radians(leg.knee_angle_at(length)))
        assert leg.force(length) == pytest.approx(torque * dphi_dl, rel=FD_RTOL)
        assert leg.knee_torque(length) == pytest.approx(torque, rel=1e-12)  # same closed form


def test_damping_rules():
    # docs/model.md "damping": reflected -> leg-axis damping 2 zeta sqrt(r) at touchdown
    zeta, r = 0.2, 20.0
    for leg in (LinearKneeLeg(r, 1.2, 100.0, attachment=(0.3, 0.8), damping_ratio=zeta),
                RotationalKneeLeg(r, 1.2, 100.0, damping_ratio=zeta)):
        rate = leg.spring_rate_factor(1.0)
        assert leg.damper_coefficient * rate**2 == pytest.approx(2 * zeta * math.sqrt(r), rel=1e-12)
    knee_rule = LinearKneeLeg(r, 1.2, 100.0, attachment=(0.3, 0.8), damping_ratio=zeta, damping="knee")
    assert knee_rule.damper_coefficient == pytest.approx(2 * zeta * math.sqrt(knee_rule.spring_constant), rel=1e-14)
    rot_knee = RotationalKneeLeg(r, 1.2, 100.0, damping_ratio=zeta, damping="knee")
    assert rot_knee.damper_coefficient == pytest.approx(2 * zeta * math.sqrt(rot_knee.spring_constant), rel=1e-14)
    straight = StraightLeg(r, damping_ratio=zeta)
    assert straight.damper_coefficient == pytest.approx(2 * zeta * math.sqrt(r), rel=1e-14)
    direct = RotationalKneeLeg(r, 1.2, 100.0, damping="direct", damper=0.37)
    assert direct.damper_coefficient == 0.37


def test_feasible_range_and_mobility_closed_forms():
    leg = LinearKneeLeg(20.0, 1.0, 90.0)
    l1, l2 = leg.segment_lengths
    assert leg.feasible_range == pytest.approx((0.0, l1 + l2), abs=1e-15)
    # equal segments at 90 deg: omega = l1 l2 = (reach/2)^2, so reach-normalised omega = 1
    assert leg.mobility(1.0) == pytest.approx(1.0, rel=1e-12)
    assert leg.mobility(1.0, units="leg_length") == pytest.approx(l1 * l2, rel=1e-12)
    assert StraightLeg(20.0).mobility(1.0) is None


def test_force_length_curve():
    leg = RotationalKneeLeg(20.0, 1.0, 110.0)
    lengths, forces = leg.force_length_curve(num=50)
    assert lengths.shape == forces.shape == (50,)
    assert forces[-1] == pytest.approx(0.0, abs=1e-9)  # l = 1 - 1e-9 ... 1
    assert np.all(np.diff(lengths) > 0)


BAD_LEGS = [
    (lambda: StraightLeg(0.0), "stiffness"),
    (lambda: StraightLeg(-3.0), "stiffness"),
    (lambda: StraightLeg(float("nan")), "stiffness"),
    (lambda: StraightLeg(float("inf")), "stiffness"),
    (lambda: StraightLeg(20.0, damping_ratio=-0.1), "damping_ratio"),
    (lambda: LinearKneeLeg(20.0, 0.0, 110.0), "segment_ratio"),
    (lambda: LinearKneeLeg(20.0, -1.0, 110.0), "segment_ratio"),
    (lambda: LinearKneeLeg(20.0, 1.0, 0.0), "knee_angle"),
    (lambda: LinearKneeLeg(20.0, 1.0, 180.0), "knee_angle"),
    (lambda: LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.0, 0.5)), "attachment p1"),
    (lambda: LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.5, 1.2)), "attachment p2"),
    (lambda: LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.5,)), "attachment"),
    (lambda: LinearKneeLeg(20.0, 1.0, 110.0, normalization="mass"), "normalization"),
    (lambda: LinearKneeLeg(20.0, 1.0, 110.0, damping="viscous"), "damping"),
    (lambda: RotationalKneeLeg(20.0, 1.0, 200.0), "knee_angle"),
    (lambda: RotationalKneeLeg(20.0, 1.0, 110.0, damping="direct"), "damper"),
    (lambda: RotationalKneeLeg(20.0, 1.0, 110.0, damping="direct", damper=-1.0), "damper"),
    (lambda: segslip.Ground(stiffness_ratio=0.0), "stiffness_ratio"),
    (lambda: segslip.Ground(damping_ratio=-1.0), "damping_ratio"),
    (lambda: segslip.Ground(storage="kept"), "storage"),
    (lambda: segslip.model.leg_class("telescopic"), "leg kind"),
    (lambda: segslip.build_leg({"leg": "telescopic"}), "leg must be one of"),
    (lambda: segslip.build_leg({"leg": "straight", "attachment": (0.3, 0.6)}), "unknown setting"),
]


@pytest.mark.parametrize("build,name", BAD_LEGS)
def test_bad_leg_parameters_name_the_parameter(build, name):
    with pytest.raises(ValueError, match=name):
        build()


def test_legs_are_frozen_and_record_their_options():
    """Route: a leg rebuilt by its kind's class (``leg_class``) from nothing but its
    recorded ``to_dict`` has the same force law, damper and touchdown stiffness as the
    original, for non-default options (so the record names every option that changes the
    computation)."""
    legs = [LinearKneeLeg(20.0, 1.2, 110.0, attachment=(0.3, 0.6), damping_ratio=0.2, normalization="knee",
                          damping="knee"),
            RotationalKneeLeg(15.0, 0.7, 120.0, damping="direct", damper=0.4),
            StraightLeg(12.0, damping_ratio=0.05)]
    for leg in legs:
        with pytest.raises(AttributeError):
            leg.stiffness = 5.0  # type: ignore[misc]
        record = leg.to_dict()
        rebuilt = segslip.model.leg_class(record.pop("kind"))(**{k: tuple(v) if isinstance(v, list) else v
                                                                 for k, v in record.items()})
        for length in (0.97, 0.85):
            assert rebuilt.force(length) == leg.force(length)  # the same arithmetic: bit-equal
        assert rebuilt.damper_coefficient == leg.damper_coefficient
        assert rebuilt.touchdown_stiffness == leg.touchdown_stiffness


@pytest.mark.parametrize("leg", [StraightLeg(20.0), LinearKneeLeg(35.0, 1.3, 100.0, attachment=(0.3, 0.7)),
                                 RotationalKneeLeg(12.0, 0.8, 120.0, normalization="knee")])
@pytest.mark.parametrize("ground", [segslip.Ground(), segslip.Ground(30.0, 0.2), segslip.Ground(500.0, 1.5)])
def test_ground_constants_follow_the_model_definitions(leg, ground):
    """Route: docs/model.md "Losses" computed in the test: rg = stiffness_ratio * r with r
    the leg's touchdown stiffness -dF/dl(1) (a central difference of the force law),
    bg* = 2 zeta_g sqrt(rg); and these are the constants the compiled core reads."""
    r = -central_difference(leg.force, 1.0)
    rg = ground.stiffness_ratio * r
    bg = 2.0 * ground.damping_ratio * math.sqrt(rg)
    got_rg, got_bg = ground.constants(leg.touchdown_stiffness)
    assert got_rg == pytest.approx(rg, rel=FD_RTOL)
    assert got_bg == pytest.approx(bg, rel=FD_RTOL)
    from segslip._core import legforce as core

    packed = leg.packed(ground)
    assert packed[core.P_GROUND_STIFFNESS] == pytest.approx(rg, rel=FD_RTOL)
    assert packed[core.P_GROUND_DAMPER] == pytest.approx(bg, rel=FD_RTOL)


def test_knee_constants_follow_the_model_definitions():
    """Route: the independent leg of tests/conftest.py (docs/model.md formulas for l1, l2,
    rk or c under each normalisation, and the damper under each damping rule) against the
    leg's reported spring constant, damper and segment lengths."""
    from conftest import model_leg

    legs = [LinearKneeLeg(20.0, 1.3, 100.0, attachment=(0.3, 0.7), damping_ratio=0.1),
            LinearKneeLeg(60.0, 0.8, 115.0, attachment=(0.6, 0.9), damping_ratio=0.15, normalization="knee"),
            LinearKneeLeg(25.0, 1.0, 110.0, attachment=(0.9, 0.4), damping_ratio=0.2, damping="knee"),
            RotationalKneeLeg(20.0, 0.8, 100.0, damping_ratio=0.1),
            RotationalKneeLeg(6.0, 1.2, 120.0, damping_ratio=0.1, normalization="knee"),
            RotationalKneeLeg(30.0, 1.0, 95.0, damping_ratio=0.1, damping="knee"),
            StraightLeg(14.0, damping_ratio=0.3)]
    for leg in legs:
        model = model_leg(leg)
        # every quantity is a few arithmetic operations: rounding only
        assert leg.spring_constant == pytest.approx(model.spring, rel=1e-12), leg
        assert leg.damper_coefficient == pytest.approx(model.damper, rel=1e-12), leg
        assert leg.touchdown_stiffness == pytest.approx(model.touchdown_stiffness, rel=1e-12), leg
        if leg.kind != "straight":
            assert leg.segment_lengths == pytest.approx((model.thigh, model.shank), rel=1e-14)
            for length in (0.95, 0.8):
                assert leg.force(length) == pytest.approx(model.force(length), rel=1e-12)


@pytest.mark.parametrize("ratio,angle", [(1.5, 0.5), (0.5, 0.4), (2000.0, 90.0)])
def test_linkage_that_barely_shortens_is_refused(ratio, angle):
    """Route: docs/model.md geometry in the test: l2 = 1/sqrt(lambda^2 + 1 - 2 lambda cos phi0),
    l1 = lambda l2; the knee folds at l = |l1 - l2|, so the leg can shorten by 1 - |l1 - l2|,
    here below 1e-3 l0 (the documented minimum): the leg is refused, naming that margin."""
    shank = 1.0 / math.sqrt(ratio**2 + 1.0 - 2.0 * ratio * math.cos(math.radians(angle)))
    margin = 1.0 - abs(ratio * shank - shank)
    assert margin < 1e-3
    for build in (LinearKneeLeg, RotationalKneeLeg):
        with pytest.raises(ValueError, match="shorten by only"):
            build(20.0, ratio, angle)


@pytest.mark.parametrize("ratio,angle", [(1.5, 2.0), (1.5, 1.5)])
def test_linkage_that_shortens_enough_is_accepted(ratio, angle):
    """Route: the same margin 1 - |l1 - l2| computed in the test is above 1e-3 here, and the
    leg's own feasible range agrees with it."""
    shank = 1.0 / math.sqrt(ratio**2 + 1.0 - 2.0 * ratio * math.cos(math.radians(angle)))
    margin = 1.0 - abs(ratio * shank - shank)
    assert margin > 1e-3
    leg = RotationalKneeLeg(20.0, ratio, angle)
    assert 1.0 - leg.feasible_range[0] == pytest.approx(margin, rel=1e-9)  # cos near 1: cancellation ~1e-12


def _runtime(text: str) -> str:
    """The same characters as a string built at run time (as a TOML or CLI value is), not
    an interned literal: an option must be compared by value."""
    return "".join(list(text))


@pytest.mark.parametrize("build,options", [
    (LinearKneeLeg, {"normalization": "knee", "damping": "knee"}),
    (RotationalKneeLeg, {"damping": "direct", "damper": 0.37}),
    (RotationalKneeLeg, {"normalization": "knee", "damping": "reflected"}),
])
def test_options_given_as_runtime_strings(build, options):
    """Route: the constants of tests/conftest.py ``model_leg`` (docs/model.md formulas) for
    the leg built with the option strings made at run time."""
    from conftest import model_leg

    given = {k: _runtime(v) if isinstance(v, str) else v for k, v in options.items()}
    leg = build(20.0, 1.2, 105.0, damping_ratio=0.2, **given)
    model = model_leg(leg)
    assert leg.spring_constant == pytest.approx(model.spring, rel=1e-12)  # rounding only
    assert leg.damper_coefficient == pytest.approx(model.damper, rel=1e-12)


@pytest.mark.parametrize("leg", [LinearKneeLeg(20.0, 1.4, 100.0, attachment=(0.3, 0.6)),
                                 RotationalKneeLeg(20.0, 0.6, 125.0)])
def test_mobility_at_any_length_is_the_closed_form(leg):
    """Route: eq. 18 in the test, omega = l1 l2 |sin phi| with phi from the law of cosines
    and l1, l2 from docs/model.md's geometry (tests/conftest.py ``model_leg``)."""
    from conftest import model_leg

    m = model_leg(leg)
    for length in (0.97, 0.85, 0.75):
        omega = m.thigh * m.shank * abs(math.sin(m.knee_angle(length)))
        assert leg.mobility(length, units="leg_length") == pytest.approx(omega, rel=1e-12)  # rounding
        assert leg.mobility(length) == pytest.approx(omega / ((m.thigh + m.shank) ** 2 / 4), rel=1e-12)
