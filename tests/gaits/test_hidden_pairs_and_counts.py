"""Close pairs of gaits hidden between two scan points, the repeated-root rule, and the
solvers' stride counts.

Independent routes: the roots by ``scipy.optimize.brentq`` on the public stride's
residual h'(x) - h, bracketed by a fine scan written here (not the solver's scan); the
stride counts by a counting wrapper around the stride kernel, run with numba's JIT
disabled in a subprocess (so every stride the solver runs goes through the wrapper).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.optimize import brentq

import segslip
from segslip import gaits
from segslip._core import fixedpoint as fpc
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

# brentq to 1e-13 in the unknown on a residual whose slope is >= 0.01 per unit near these
# roots (measured by the scan below): the reference roots are good to ~1e-11 in height
# and ~1e-9 deg in angle, far inside the comparison tolerances used below
XTOL = 1e-13


def _reference_roots(residual, start: float, stop: float, points: int) -> list[float]:
    """Every sign change of ``residual`` on a fine even grid of [start, stop], refined by
    brentq: the roots an exhaustive search finds, in increasing order."""
    xs = np.linspace(start, stop, points)
    values = [residual(x) for x in xs]
    roots = []
    for x0, x1, r0, r1 in zip(xs[:-1], xs[1:], values[:-1], values[1:]):
        if math.isfinite(r0) and math.isfinite(r1) and (r0 < 0.0) != (r1 < 0.0):
            roots.append(brentq(residual, x0, x1, xtol=XTOL, rtol=4 * np.finfo(float).eps))
    return roots


def _same_interval(grid: np.ndarray, first: float, second: float) -> bool:
    """Both values strictly inside one interval of the grid (no scan point between)."""
    i = np.searchsorted(grid, first)
    return 0 < i < grid.size and grid[i - 1] < first < second < grid[i]


# ---- a peak: h' - h < 0 on both scan points, > 0 between two close angles ----
PEAK_LEG = segslip.StraightLeg(12.0)
# two apexes near the speed where the pair merges (fold); both pairs sit inside the
# 16-point scan interval (60, 66) deg. FIRST: the scan stride at 66 deg hits the ground,
# and the first-gait search finds the lower root by probing that failure boundary.
# THOROUGH: both scan values negative (-0.139, -0.017); the parabola through 54, 60, 66
# deg puts its vertex beyond 66 deg and the other needs the failing stride at 72 deg, so
# the first-gait search misses it; the thorough search's exact slopes at the scan points
# see it, and fixed_point and the batch fall back on that search. (The first-gait
# parabola is exercised by the valley below.)
FIRST = (3.1, 1.2)
THOROUGH = (3.21, 1.05)


def _peak_roots(speed: float, height: float, leg=PEAK_LEG) -> list[float]:
    def residual(angle_deg: float) -> float:
        s = segslip.stride(leg, height, speed, angle_deg, losses=False)
        return s.apex_height - height if s.status == "ok" else math.nan

    # 0.01 deg grid over every completing angle: the two roots are ~2 deg apart
    roots = _reference_roots(residual, 0.01, 89.99, 9000)
    assert len(roots) == 2, roots  # premise: exactly one close pair and nothing below it
    grid = np.degrees(np.linspace(*fpc.angle_range(height), 16))  # fixed_point's 16 cheap strides
    assert _same_interval(grid, *roots)  # premise: the pair is hidden from the scan
    return roots


def _batch_args(speed: float, height: float, leg=PEAK_LEG) -> tuple:
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    return p[None, :], np.array([speed]), np.array([height])


def _batch(speed: float, height: float, leg=PEAK_LEG) -> dict:
    return gaits.fixed_point_batch(*_batch_args(speed, height, leg))


def test_hidden_peak_pair_first_gait_is_the_lower_root():
    """fixed_point's first-gait search itself (not its thorough fallback) and the sweeps'
    batch return the lower root of a pair with no scan point between (the upper end of
    its scan interval fails: found by the boundary probe). Independent route: brentq on
    the public stride's residual over a 0.01 deg scan."""
    low, _high = _peak_roots(*FIRST)
    point = segslip.fixed_point(PEAK_LEG, speed=FIRST[0], height=FIRST[1])
    assert point.status == "ok" and point.options.get("search") == "first"
    # the residual's slope at the root is ~0.08 per deg and both routes resolve it to
    # ~1e-11: the angles agree to ~1e-9 deg; 1e-7 deg leaves a margin
    assert point.touchdown_angle_deg == pytest.approx(low, abs=1e-7)
    batch = _batch(*FIRST)
    assert batch["status"][0] == 0
    assert math.degrees(batch["touchdown_angle"][0]) == pytest.approx(low, abs=1e-7)  # as above


def test_hidden_peak_pair_seen_by_the_scan_parabola():
    """r = 20, apex (0.98, 5.15): the pair (64.10, 67.51 deg) inside the scan interval
    (63.83, 69.06) deg whose ends both complete with h' - h < 0 (-0.004, -0.057): only
    the parabola through neighbouring scan values can reveal it. fixed_point's first-gait
    search and the sweeps' batch return the lower root. Independent route: brentq on the
    public stride's residual."""
    leg = segslip.StraightLeg(20.0)
    low, _high = _peak_roots(5.15, 0.98, leg)
    point = segslip.fixed_point(leg, speed=5.15, height=0.98)
    assert point.options.get("search") == "first"
    assert point.touchdown_angle_deg == pytest.approx(low, abs=1e-7)  # as above
    batch = _batch(5.15, 0.98, leg)
    assert batch["status"][0] == 0
    assert math.degrees(batch["touchdown_angle"][0]) == pytest.approx(low, abs=1e-7)


def test_hidden_peak_pair_thorough_search_finds_both():
    """The thorough search on a 16-point grid (no scan point between the roots; the exact
    slopes at the scan points say the residual turns between them) reports both, in
    order, and fixed_point the lower one. Independent route: brentq on the public
    stride's residual."""
    roots = _peak_roots(*THOROUGH)
    points = gaits.fixed_points(PEAK_LEG, speed=THOROUGH[0], height=THOROUGH[1], scan_points=16)
    # same slope and accuracy argument as above
    assert [p.touchdown_angle_deg for p in points] == pytest.approx(roots, abs=1e-7)
    assert all(p.status == "ok" for p in points)
    point = segslip.fixed_point(PEAK_LEG, speed=THOROUGH[0], height=THOROUGH[1])
    assert point.touchdown_angle_deg == pytest.approx(roots[0], abs=1e-7)


def test_hidden_peak_pair_next_to_a_failure_boundary_in_the_batch():
    """The THOROUGH pair in the sweeps' batch: the first-gait scan misses it (one
    parabola's vertex outside the interval, the other needing a failing stride), so the
    row falls back on the thorough search, as fixed_point does, and returns the lower
    root. Independent route: brentq on the public stride's residual."""
    low, _high = _peak_roots(*THOROUGH)
    first_only = gaits.fixed_point_batch(*_batch_args(*THOROUGH), fallback=False)
    assert first_only["status"][0] == fpc.NO_FIXED_POINT  # premise: the first-gait search misses it
    batch = _batch(*THOROUGH)
    assert batch["status"][0] == 0 and batch["fallback"][0]
    # same slope and accuracy argument as above
    assert math.degrees(batch["touchdown_angle"][0]) == pytest.approx(low, abs=1e-7)


# ---- a valley: h' - h > 0 on both scan points, < 0 between two close heights ----
VALLEY_LEG = segslip.StraightLeg(20.0)
VALLEY_ENERGY = 2.33
VALLEY_ANGLE = 27.0759  # 0.01 deg below the fold at 27.0859 deg (tests/gaits/test_families.py)


def _valley_residual(height: float) -> float:
    speed = math.sqrt(2.0 * (VALLEY_ENERGY - height))
    s = segslip.stride(VALLEY_LEG, height, speed, VALLEY_ANGLE, losses=False)
    return s.apex_height - height if s.status == "ok" else math.nan


@pytest.fixture(scope="module")
def valley_roots():
    request = gaits.resolve_request(touchdown_angle=VALLEY_ANGLE, energy=VALLEY_ENERGY)
    # a 1e-3 grid in height: the two roots are 0.03 apart
    roots = _reference_roots(_valley_residual, request.lower + 1e-6, request.upper - 1e-6, 1500)
    assert len(roots) == 2, roots  # premise
    return request, roots


def test_hidden_valley_pair_both_searches(valley_roots):
    """Energy mode: the two gaits 0.03 apart in apex height sit inside one interval of a
    16-point scan with the residual positive at both its ends. fixed_point's first-gait
    search returns the lower one, the thorough search on that grid both. Independent route: brentq on the
    public stride's residual over a fine scan."""
    request, (low, high) = valley_roots
    assert _same_interval(np.linspace(request.lower, request.upper, 16), low, high)  # premise
    point = segslip.fixed_point(VALLEY_LEG, touchdown_angle=VALLEY_ANGLE, energy=VALLEY_ENERGY)
    # slope of h' - h at the roots ~0.05 per unit height and both resolve |h' - h| to
    # ~1e-12: heights agree to ~1e-10; 1e-8 is the margin
    assert point.status == "ok" and point.apex_height == pytest.approx(low, abs=1e-8)
    assert point.options.get("search") == "first"  # the first-gait search itself, not its thorough fallback
    points = gaits.fixed_points(VALLEY_LEG, touchdown_angle=VALLEY_ANGLE, energy=VALLEY_ENERGY, scan_points=16)
    assert [p.apex_height for p in points] == pytest.approx([low, high], abs=1e-8)


# ---- the repeated-root rule of the thorough search ----
def test_a_repeat_of_the_previous_root_is_not_recorded_twice():
    """The root table's contract (``_core.fixedpoint._add_root``): a root within 1e-10
    (relative) of the previous one is the same root; a root 1e-6 away is another one.
    Independent route: the documented rule applied to hand-picked unknowns."""
    from segslip._core import stance as st

    roots = np.full((fpc.MAX_ROOTS, fpc.N_ROOT_COLS), np.nan)
    out = np.full(st.N_OUT, np.nan)
    out[st.O_STATUS] = st.STEP_SIZE_UNDERFLOW  # no stride to read an eigenvalue from
    first = np.empty(st.N_OUT)
    args = (fpc.MODE_ANGLE, 1.05, 1.6)
    n = fpc._add_root(roots, 0, *args, 0.5, 0.0, 0.0, 3, st.OK, out, first)
    assert n == 1
    # 1e-12 apart: the same root reached from a second bracket
    assert fpc._add_root(roots, n, *args, 0.5 + 1e-12, 0.0, 0.0, 3, st.OK, out, first) == 1
    # 1e-6 apart: far above the solver's resolution, a second root
    assert fpc._add_root(roots, n, *args, 0.5 + 1e-6, 0.0, 0.0, 3, st.OK, out, first) == 2
    assert roots[1, fpc.R_X] == 0.5 + 1e-6 and roots[0, fpc.R_X] == 0.5


# ---- stride counts ----
_COUNTING = textwrap.dedent("""
    import json, sys
    import numpy as np
    import segslip
    from segslip._core import legforce, stance
    from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

    calls = {"all": 0, "full": 0}
    kernel = stance.stride_kernel

    def counting(p, *args):
        calls["all"] += 1
        # at the leg's own tolerances (the scan's cheap strides run looser)
        calls["full"] += int(p[legforce.P_RTOL] == DEFAULT_TOLERANCES.rtol)
        return kernel(p, *args)

    stance.stride_kernel = counting  # the solver calls it through the module (JIT off)
    rows = []
    for kind, args, speed, height in json.loads(sys.argv[1]):
        leg = segslip.model.leg_class(kind)(**args)
        p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
        calls.update(all=0, full=0)
        result = segslip.fixed_point_batch(p[None, :], np.array([speed]), np.array([height]), parallel=False)
        rows.append({"status": int(result["status"][0]), "evaluations": int(result["evaluations"][0]),
                     "iterations": int(result["iterations"][0]), "counted": calls["all"],
                     "counted_full": calls["full"], "fallback": bool(result["fallback"][0]),
                     "single_iterations": segslip.fixed_point(leg, speed=speed, height=height).iterations})
    print(json.dumps(rows))
""")

COUNT_CASES = [
    ("straight", {"stiffness": 20.0}, 1.6, 1.05),  # one sign change
    ("straight", {"stiffness": 12.0}, *FIRST),  # the hidden pair the parabola sees
    ("straight", {"stiffness": 12.0}, 4.0, 1.05),  # above the fold: no gait, boundaries probed, thorough fallback
    ("straight", {"stiffness": 12.0}, *THOROUGH),  # a pair the parabolas miss: the thorough fallback finds it
    ("rotational-knee", {"stiffness": 20.0, "segment_ratio": 1.0, "knee_angle": 134.0, "damping_ratio": 0.1},
     1.6, 1.05),  # a root beside a collapse boundary (tests/gaits/test_gaits.py)
]


def test_reported_stride_counts_equal_the_strides_run():
    """``evaluations`` (all strides of a row) and ``iterations`` (full-accuracy strides:
    at the leg's own tolerances, where the scan's cheap strides run looser) of the
    first-gait search, over a plain root, a hidden pair, a row with no gait and a root
    beside a failure boundary. On a row that falls back on the thorough search,
    ``evaluations`` counts both searches' strides and the stride at the root, and
    ``iterations`` is fixed_point's (the strides spent on the reported root, a part of
    the full-accuracy ones). Independent route: a wrapper around the stride kernel counts
    the calls (numba's JIT disabled in a subprocess, so the solver's calls go through the
    module attribute)."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run([sys.executable, "-c", _COUNTING, json.dumps(COUNT_CASES)], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = json.loads(done.stdout.strip().splitlines()[-1])
    assert [row["status"] for row in rows] == [0, 0, 100, 0, 0]  # premise: each case takes its path
    assert [row["fallback"] for row in rows] == [False, False, True, True, False]  # premise
    for row in rows:
        assert row["evaluations"] == row["counted"], row
        if row["fallback"]:
            assert row["iterations"] == row["single_iterations"] <= row["counted_full"], row
        else:
            assert row["iterations"] == row["counted_full"], row
