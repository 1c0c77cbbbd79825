"""The knee linkage's limits (docs/model.md "Legs"): segments within [1e-4, 1e3] l0 and
at least 1e-3 l0 of compression before the knee folds, each checked just inside and just
outside its boundary.

Independent route: the segment lengths from the law of cosines written here,
l(phi0) = 1 with l1 = lambda l2, so l2 = 1 / sqrt(lambda^2 + 1 - 2 lambda cos phi0),
solved for the knee angle or the segment ratio that puts a limit at a chosen value. The
margins are 1e-9 relative (1e-6 for the compression, found by brentq): far above the
~1e-15 rounding of either formula, far below any other change of the leg.
"""

from __future__ import annotations

import math

import pytest
from scipy.optimize import brentq

import segslip

SEGMENT_MIN, SEGMENT_MAX, COMPRESSION_MIN = 1e-4, 1e3, 1e-3  # docs/model.md "Legs"
KINDS = [segslip.LinearKneeLeg, segslip.RotationalKneeLeg]


def _equal_segments_knee_angle(segment: float) -> float:
    """lambda = 1: l2 = 1 / (2 sin(phi0 / 2)); the rest knee angle [deg] giving ``segment``."""
    return math.degrees(2.0 * math.asin(1.0 / (2.0 * segment)))


def _right_angle_ratio(shank: float) -> float:
    """phi0 = 90 deg: l2 = 1 / sqrt(lambda^2 + 1); the segment ratio giving ``shank``."""
    return math.sqrt(1.0 / shank**2 - 1.0)


@pytest.mark.parametrize("kind", KINDS)
def test_longest_segment_just_under_the_limit_is_accepted_just_over_refused(kind):
    """Segments of 1e3 (1 -+ 1e-9) l0 (lambda = 1, phi0 ~ 0.0573 deg). Independent route:
    the law of cosines above."""
    inside = kind(20.0, 1.0, _equal_segments_knee_angle(SEGMENT_MAX * (1.0 - 1e-9)))
    # the leg's own segments agree with the law of cosines to rounding (~1e-15 relative)
    assert inside.segment_lengths == pytest.approx((SEGMENT_MAX * (1 - 1e-9),) * 2, rel=1e-12)
    outside = _equal_segments_knee_angle(SEGMENT_MAX * (1.0 + 1e-9))
    with pytest.raises(ValueError, match=r"longer than 1000 l0.*raise knee_angle") as error:
        kind(20.0, 1.0, outside)
    assert f"knee_angle={outside!r}" in str(error.value)  # names what was given


@pytest.mark.parametrize("kind", KINDS)
def test_shortest_segment_limit_is_named_on_its_side(kind):
    """A shank of 1e-4 (1 -+ 1e-9) l0 (phi0 = 90 deg). Just under: refused as too short
    a segment; just over: the segment passes and the leg is refused for its compression
    (a shank this short leaves ~1e-4 l0 of it), so each message names its own limit.
    Independent route: the law of cosines above."""
    with pytest.raises(ValueError, match=r"shorter than 0.0001 l0"):
        kind(20.0, _right_angle_ratio(SEGMENT_MIN * (1.0 - 1e-9)), 90.0)
    with pytest.raises(ValueError, match=r"shorten by only 0.0001 l0.*at least 0.001 l0"):
        kind(20.0, _right_angle_ratio(SEGMENT_MIN * (1.0 + 1e-9)), 90.0)


def _compression(ratio: float) -> float:
    """1 - |l1 - l2| at phi0 = 90 deg by the law of cosines (l0 units)."""
    shank = 1.0 / math.sqrt(ratio * ratio + 1.0)
    return 1.0 - abs(ratio * shank - shank)


@pytest.mark.parametrize("kind", KINDS)
def test_compression_just_over_the_limit_is_accepted_just_under_refused(kind):
    """1 - |l1 - l2| = 1e-3 (1 +- 1e-6) at phi0 = 90 deg, the segment ratio found by
    brentq on the law of cosines (to 1e-14: ~1e-12 in the compression)."""
    def ratio_for(target):
        return brentq(lambda r: _compression(r) - target, 1.0, 1e4, xtol=1e-14, rtol=1e-15)

    leg = kind(20.0, ratio_for(COMPRESSION_MIN * (1.0 + 1e-6)), 90.0)
    thigh, shank = leg.segment_lengths
    # the leg's segments against the law of cosines: rounding only
    assert 1.0 - abs(thigh - shank) == pytest.approx(COMPRESSION_MIN * (1.0 + 1e-6), rel=1e-9)
    with pytest.raises(ValueError, match=r"at least 0.001 l0 needed.*nearer 1"):
        kind(20.0, ratio_for(COMPRESSION_MIN * (1.0 - 1e-6)), 90.0)
