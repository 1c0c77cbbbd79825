"""Published results: Seyfarth et al. (2002) self-stable windows of the spring-mass
runner, Rummel & Seyfarth (2008) wider windows of segmented legs, and the approximate
stance solution of Geyer et al. (2005).

Independent route: the published papers' parameter sets, reported ranges and stated
accuracy; each window's inside is re-checked by the stride itself (a stable gait exists
there); Geyer et al.'s closed-form approximation is restated in the test. The numbers
asserted are those docs/validation.md quotes (rows S1, R1, G1)."""

import math

import numpy as np
from _page import check_row

from segslip import RotationalKneeLeg, StraightLeg, gaits, stride

# Seyfarth et al. 2002's runner: m = 80 kg, l0 = 1 m, k = 20 kN/m, at 5 m/s, apex 1 m
SEYFARTH_R = 20000.0 / (80.0 * 9.81)
SEYFARTH_SPEED = 5.0 / math.sqrt(9.81)
SEYFARTH_ENERGY = 1.0 + SEYFARTH_SPEED**2 / 2


def _window(leg, angles=(5.0, 45.0)):
    report = gaits.stability_windows(leg, energy=SEYFARTH_ENERGY, angles=angles, step=1.0)
    assert len(report.windows) == 1, report.windows
    return report.windows[0]


def test_seyfarth_2002_window():
    """S1: the self-stable window of the straight leg lies in the published band of
    about 65-70 deg from the horizontal (read from the paper's figure: a band, not an
    exact value; 15-30 deg from the vertical is the test's generous bracket)."""
    lower, upper = _window(StraightLeg(SEYFARTH_R), angles=(10.0, 40.0))
    assert 15.0 < lower < upper < 30.0
    # edges are bisected to ~1/2^14 deg; the page quotes them to 0.01 deg
    check_row("S1", SEYFARTH_R, lower, upper, 90.0 - upper, 90.0 - lower)
    middle = 0.5 * (lower + upper)
    stable = [p for p in gaits.fixed_points(StraightLeg(SEYFARTH_R), touchdown_angle=middle,
                                            energy=SEYFARTH_ENERGY) if p.stable]
    assert stable


def test_rummel_seyfarth_2008_segmented_windows_are_wider():
    """R1: at the same runner and energy, the rotational-knee (segmented) leg of equal
    touchdown stiffness is self-stable over a wider range of touchdown angles than the
    straight leg, as Rummel & Seyfarth (2008) report; the page quotes the widths."""
    straight = _window(StraightLeg(SEYFARTH_R), angles=(10.0, 40.0))
    widths = [straight[1] - straight[0]]
    for knee in (100.0, 110.0, 120.0, 130.0):
        lower, upper = _window(RotationalKneeLeg(SEYFARTH_R, 1.0, knee))
        widths.append(upper - lower)
    assert all(width > widths[0] for width in widths[1:])
    check_row("R1", *widths)


def _geyer_stance(r: float, speed: float, height: float, angle_deg: float):
    """The small-sweep, small-compression stance of Geyer, Seyfarth & Blickhan (2005),
    restated in model units (l0 = m = g = 1). Angular momentum P = r^2 psi_dot is held at
    its touchdown value, cos(psi) ~ 1, and P^2/r^3 is linearised about r = 1, so the
    radial deflection rho = r - 1 obeys rho'' = -(k + 3 w0^2) rho + (w0^2 - 1): with
    w^2 = k + 3 w0^2 and a = (w0^2 - 1)/w^2, rho = a (1 - cos wt) + (rdot0/w) sin wt,
    and psi_dot ~ w0 (1 - 2 rho). Returns (largest compression, sweep angle [deg])."""
    angle = math.radians(angle_deg)
    fall_speed = math.sqrt(2.0 * (height - math.cos(angle)))
    w0 = speed * math.cos(angle) - fall_speed * math.sin(angle)  # psi_dot at touchdown
    rdot0 = -speed * math.sin(angle) - fall_speed * math.cos(angle)
    w = math.sqrt(r + 3.0 * w0**2)
    a, b = (w0**2 - 1.0) / w**2, rdot0 / w
    stance_time = 2.0 * math.atan2(-b, a) / w  # rho returns to 0
    t = stance_time * np.arange(2001) / 2000
    rho = a * (1 - np.cos(w * t)) + b * np.sin(w * t)
    sweep = w0 * ((1 - 2 * a) * stance_time + 2 * a * math.sin(w * stance_time) / w
                  - 2 * rdot0 * (1 - math.cos(w * stance_time)) / w**2)
    return float(-rho.min()), math.degrees(sweep)


def test_geyer_2005_approximate_stance():
    """G1: Geyer et al. (2005) report that their approximate stance solution stays within
    1 % (of the leg length) in spring compression and 0.6 deg in leg angle of the numerical
    solution, for compressions up to 20 % and angles of attack of 60 deg or more (from the
    horizontal). segslip's stance for the S1 runner at angles of attack of 66-70 deg
    (compressions 13-16 %) is held to those bars against the approximation."""
    compression_diff = sweep_diff = 0.0
    for angle in (20.0, 22.0, 24.0):
        result = stride(StraightLeg(SEYFARTH_R, damping_ratio=0.0), 1.0, SEYFARTH_SPEED, angle, trajectory=True)
        assert result.ok
        foot = result.trajectory["foot_x"][0]
        swept = math.degrees(math.atan2(result.liftoff["x"] - foot, result.liftoff["y"])) + angle
        compression, sweep = _geyer_stance(SEYFARTH_R, SEYFARTH_SPEED, 1.0, angle)
        assert sweep <= 60.0 and compression <= 0.2  # inside the paper's stated domain
        compression_diff = max(compression_diff, abs((1.0 - result.min_leg_length) - compression))
        sweep_diff = max(sweep_diff, abs(swept - sweep))
    assert compression_diff < 0.01 and sweep_diff < 0.6  # the published accuracy
    check_row("G1", compression_diff, sweep_diff)
