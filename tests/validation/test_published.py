"""Published results: Seyfarth et al. (2002) self-stable windows of the spring-mass
runner, and Rummel & Seyfarth (2008) wider windows of segmented legs.

Independent route: the published papers' parameter sets and reported ranges; each
window's inside is re-checked by the stride itself (a stable gait exists there).
The numbers asserted are those docs/validation.md quotes (rows S1, R1)."""

import math

from _page import check_row

from segslip import RotationalKneeLeg, StraightLeg, gaits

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
