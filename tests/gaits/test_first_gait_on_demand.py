"""The first-gait search with its scan evaluated on demand
(``segslip._core.firstgait.solve_first_on_demand``, the route of ``fixed_point``,
``fixed_point_grid``, ``fixed_point_batch`` and the sweeps) returns what the
scan-everything-first search (``segslip._core.fixedpoint.solve_first_reference``) returns.

Independent route: ``solve_first_reference``, a separate implementation that evaluates all
16 scan points before it examines any interval; the new search reads the same scan
values lazily, so both must agree bit for bit (no tolerance: the same floating-point
operations on the same numbers). The cases are those of tests/gaits/test_fast_fixed_point.py
where several roots exist or a root sits next to a failure boundary (each checked there
against an exhaustive fine scan), and drawn legs and gaits. Stopping at the first gait
(``count_all=False``) may only change the bookkeeping of the scan above it (bracket
count, grid status counts, stride count), never the gait. The lean Newton
(``lean=True``) must converge on the same root (compared within the tolerances said).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import segslip
from segslip._core import firstgait as fg
from segslip._core import fixedpoint as fpc
from segslip._core import stance as st
from segslip.gaits import resolve_request
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

SCAN_POINTS = 16  # the route of fixed_point (gaits FIRST_SCAN_POINTS, sweep SCAN_POINTS)
BOUNDARY_STEPS = 10

# (returned tuple, summary, stride at the root) of each search
GAIT = slice(0, 6)  # status, x, residual, speed mismatch, eigenvalue, full-accuracy strides


def _solve(function, leg, *extra, **request):
    gait = resolve_request(**request)
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    summary = np.empty(fpc.N_SUMMARY)
    out = np.empty(st.N_OUT)
    result = function(p, gait.mode, gait.a, gait.b, gait.lower, gait.upper, SCAN_POINTS, BOUNDARY_STEPS, *extra,
                      summary, out)
    return np.array(result, dtype=float), summary, out


def _assert_same(case, leg, **request):
    reference, ref_summary, ref_out = _solve(fpc.solve_first_reference, leg, **request)
    counted, summary, out = _solve(fg.solve_first_on_demand, leg, True, False, **request)
    first, first_summary, first_out = _solve(fg.solve_first_on_demand, leg, False, False, **request)
    # count_all: every output, the counts included
    np.testing.assert_array_equal(counted, reference, err_msg=case)
    np.testing.assert_array_equal(summary, ref_summary, err_msg=case)
    np.testing.assert_array_equal(out, ref_out, err_msg=case)
    # stopping at the first gait: the same gait and stride; the scan above it unread
    np.testing.assert_array_equal(first[GAIT], reference[GAIT], err_msg=case)
    np.testing.assert_array_equal(first_out, ref_out, err_msg=case)
    assert first_summary[fpc.S_STATUS] == ref_summary[fpc.S_STATUS]
    assert first_summary[fpc.S_EVALUATIONS] <= ref_summary[fpc.S_EVALUATIONS]
    assert first_summary[fpc.S_N_BRACKETS] <= ref_summary[fpc.S_N_BRACKETS]
    if reference[0] == fpc.NO_FIXED_POINT:  # no gait: the whole scan was read either way
        np.testing.assert_array_equal(first_summary, ref_summary, err_msg=case)
    _assert_lean_same_root(case, reference, leg, **request)
    return reference, ref_summary, first_summary


def _assert_lean_same_root(case, reference, leg, **request):
    """The lean Newton (one stride without the variational equations) converges on the
    same root: same status, residual within RESIDUAL_TOL. Both routes run Newton on the
    same stride to |h' - h| <= NEWTON_TOL = 2e-14 from x differing by ~1e-20 (the slope
    error of the lean step times its ~1e-12 size), so their roots differ by an ulp or
    none; 1e-9 deg is the issue's bound for "the same root"."""
    for count_all in (True, False):
        lean, _summary, _out = _solve(fg.solve_first_on_demand, leg, count_all, True, **request)
        assert lean[0] == reference[0], case
        if reference[0] == st.OK:
            assert abs(np.degrees(lean[1] - reference[1])) <= 1e-9, case
            assert lean[2] <= fpc.RESIDUAL_TOL, case
            # the eigenvalue from the exact Jacobian at roots ~1e-12 apart
            assert lean[4] == pytest.approx(reference[4], rel=1e-9, abs=1e-12), case


@pytest.mark.parametrize("leg,request_", [
    # a root within 1 deg of the hip_hits_ground boundary (rotational knee, phi0 134-136 deg)
    (segslip.RotationalKneeLeg(20.0, 1.0, 134.0, damping_ratio=0.1), dict(speed=1.6, height=1.05)),
    (segslip.RotationalKneeLeg(20.0, 1.0, 136.0, damping_ratio=0.1), dict(speed=1.6, height=1.05)),
    (segslip.RotationalKneeLeg(20.0, 1.0, 150.0), dict(speed=1.6, height=1.05)),  # no gait
    (segslip.StraightLeg(20.0), dict(speed=1.6, height=1.05)),
    (segslip.StraightLeg(20.0), dict(speed=0.2, height=0.95)),  # no gait: the hip hits the ground
    (segslip.StraightLeg(20.0), dict(speed=0.5, height=1.0)),  # bounce-back roots only
    (segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6)), dict(speed=1.6, height=1.05)),
    (segslip.LinearKneeLeg(20.0, 1.3, 100.0, attachment=(0.3, 0.7)), dict(speed=2.4, height=1.15)),
    # two gaits at E = 2.33 and 24 deg (tests/gaits/test_gaits.py): the lower must be returned
    (segslip.StraightLeg(20.0), dict(touchdown_angle=24.0, energy=2.33)),
    (segslip.StraightLeg(20.0), dict(touchdown_angle=30.0, energy=2.0)),
    (segslip.StraightLeg(20.0), dict(touchdown_angle=25.0, speed=1.6)),
    (segslip.StraightLeg(20.0), dict(touchdown_angle=24.0, height=1.1)),
])
def test_on_demand_scan_returns_the_same_first_gait(leg, request_):
    _assert_same((leg, request_), leg, **request_)


def test_a_second_gait_above_the_first_is_not_taken():
    """Two gaits at E = 2.33, 24 deg: the full scan resolves both brackets; the search
    that stops at the first returns the lower one (the same as the full scan's) without
    reading the bracket of the upper one."""
    reference, ref_summary, first_summary = _assert_same("two roots", segslip.StraightLeg(20.0), touchdown_angle=24.0,
                                                         energy=2.33)
    assert reference[0] == st.OK
    assert ref_summary[fpc.S_N_BRACKETS] == 2
    assert first_summary[fpc.S_N_BRACKETS] == 1


@settings(max_examples=25)
@given(kind=hs.sampled_from(["straight", "linear", "rotational"]), stiffness=hs.floats(8.0, 40.0),
       ratio=hs.floats(0.5, 2.0), knee=hs.floats(70.0, 160.0), speed=hs.floats(0.3, 3.0),
       height=hs.floats(0.85, 1.25))
def test_drawn_legs_and_gaits(kind, stiffness, ratio, knee, speed, height):
    if kind == "straight":
        leg = segslip.StraightLeg(stiffness)
    elif kind == "linear":
        leg = segslip.LinearKneeLeg(stiffness, ratio, knee, attachment=(0.3, 0.6))
    else:
        leg = segslip.RotationalKneeLeg(stiffness, ratio, knee)
    _assert_same((leg, speed, height), leg, speed=speed, height=height)


def _batch(kernel, extra, params, speeds, heights):
    n = speeds.size
    result = {"status": np.empty(n, dtype=np.int64), "touchdown_angle": np.full(n, np.nan),
              "eigenvalue": np.full(n, np.nan), "residual": np.full(n, np.nan),
              "iterations": np.zeros(n, dtype=np.int64), "n_solutions": np.zeros(n, dtype=np.int64),
              "evaluations": np.zeros(n, dtype=np.int64), "stride_out": np.empty((n, st.N_OUT))}
    kernel(params, speeds, heights, SCAN_POINTS, BOUNDARY_STEPS, *extra, result["status"], result["touchdown_angle"],
           result["eigenvalue"], result["residual"], result["iterations"], result["n_solutions"],
           result["evaluations"], result["stride_out"])
    return result


def _reference_rows(params, speeds, heights):
    """``fixed_point_batch``'s outputs built row by row from ``solve_first_reference`` at
    the row's apex (``fpc.angle_range``); a row with height <= 0 or speed < 0 has no gait
    and nothing run, as ``fixed_point_batch`` documents."""
    n = speeds.size
    result = {"status": np.full(n, fpc.NO_FIXED_POINT, dtype=np.int64), "touchdown_angle": np.full(n, np.nan),
              "eigenvalue": np.full(n, np.nan), "residual": np.full(n, np.nan),
              "iterations": np.zeros(n, dtype=np.int64), "n_solutions": np.zeros(n, dtype=np.int64),
              "evaluations": np.zeros(n, dtype=np.int64), "stride_out": np.full((n, st.N_OUT), np.nan)}
    summary = np.empty(fpc.N_SUMMARY)
    for i in range(n):
        if not (heights[i] > 0.0 and speeds[i] >= 0.0):
            continue
        lower, upper = fpc.angle_range(heights[i])
        code, x, residual, _mismatch, eigenvalue, newton = fpc.solve_first_reference(
            params[i], fpc.MODE_ANGLE, heights[i], speeds[i], lower, upper, SCAN_POINTS, BOUNDARY_STEPS, summary,
            result["stride_out"][i])
        result["status"][i] = code
        result["iterations"][i] = newton
        result["evaluations"][i] = int(summary[fpc.S_EVALUATIONS])
        if code != fpc.NO_FIXED_POINT:
            result["touchdown_angle"][i] = x
            result["eigenvalue"][i] = eigenvalue
            result["residual"][i] = residual
            result["n_solutions"][i] = int(summary[fpc.S_N_BRACKETS])
    return result


BATCH_LEGS = [segslip.StraightLeg(20.0), segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6)),
              segslip.RotationalKneeLeg(20.0, 1.0, 134.0, damping_ratio=0.1)]
# gaits; no gait (speed 0.2 at h = 0.95: the hip hits the ground); an invalid row (height 0)
BATCH_SPEEDS = np.array([0.2, 1.2, 1.6, 2.4, 1.6])
BATCH_HEIGHTS = np.array([0.95, 1.0, 1.05, 1.15, 0.0])


def _batch_params(leg):
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    return np.ascontiguousarray(np.broadcast_to(p, (BATCH_SPEEDS.size, p.size)))


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_kernels_equal_the_reference_row_by_row(parallel):
    """``firstgait.batch_*`` equals ``solve_first_reference`` run row by row: with
    count_all every output bit for bit; stopping at the first gait every output but the
    counts. Independent route: the scan-everything-first reference, over straight and knee
    legs with gaits, no gait and an invalid row."""
    for leg in BATCH_LEGS:
        params = _batch_params(leg)
        reference = _reference_rows(params, BATCH_SPEEDS, BATCH_HEIGHTS)
        kernel = fg.batch_parallel if parallel else fg.batch_serial
        counted = _batch(kernel, (True, False), params, BATCH_SPEEDS, BATCH_HEIGHTS)
        first = _batch(kernel, (False, False), params, BATCH_SPEEDS, BATCH_HEIGHTS)
        for name, expected in reference.items():
            np.testing.assert_array_equal(counted[name], expected, err_msg=f"{leg} {name}")
            if name not in ("n_solutions", "evaluations"):
                np.testing.assert_array_equal(first[name], expected, err_msg=f"{leg} {name}")


@pytest.mark.parametrize("parallel", [False, True])
def test_fixed_point_batch_is_the_reference_with_the_lean_newton(parallel):
    """``segslip.gaits.fixed_point_batch`` (count_all, lean Newton) against
    ``solve_first_reference`` row by row. Independent route: the reference search. The
    scan and its brackets are the same arithmetic, so status and n_solutions are equal
    exactly; the root is the same to 1e-9 deg (the issue's bound for "the same root"; the
    two Newton routes end ~1 ulp apart, see ``_assert_lean_same_root``), the residual
    within RESIDUAL_TOL, and the eigenvalue, from the exact Jacobian at roots ~1e-12
    apart, to 1e-9 relative."""
    for leg in BATCH_LEGS:
        params = _batch_params(leg)
        reference = _reference_rows(params, BATCH_SPEEDS, BATCH_HEIGHTS)
        lean = segslip.gaits.fixed_point_batch(params, BATCH_SPEEDS, BATCH_HEIGHTS, parallel=parallel)
        np.testing.assert_array_equal(lean["status"], reference["status"], err_msg=str(leg))
        np.testing.assert_array_equal(lean["n_solutions"], reference["n_solutions"], err_msg=str(leg))
        ok = reference["status"] == st.OK
        assert ok.any(), leg  # gaits exist on these rows, so the comparison is not empty
        np.testing.assert_allclose(np.degrees(lean["touchdown_angle"][ok]),
                                   np.degrees(reference["touchdown_angle"][ok]), rtol=0, atol=1e-9)
        assert np.all(lean["residual"][ok] <= fpc.RESIDUAL_TOL), leg
        np.testing.assert_allclose(lean["eigenvalue"][ok], reference["eigenvalue"][ok], rtol=1e-9, atol=1e-12)
        assert np.all(np.isnan(lean["touchdown_angle"][~ok])), leg
