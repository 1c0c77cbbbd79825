"""The first-gait search with its scan evaluated on demand
(``segslip._core.firstgait.solve_first_on_demand``, the route of ``fixed_point``,
``fixed_point_grid``, ``fixed_point_batch`` and the sweeps) returns the gait the
scan-everything-first search (``first_reference.solve_first_reference``) returns.

Independent route: ``solve_first_reference`` (tests/gaits/first_reference.py), a separate
implementation that evaluates all 16 scan points before it examines any interval and
runs every full-accuracy Newton step on the exact Jacobian. The scan, its brackets and
the failure-boundary probes are the same arithmetic on the same numbers, so the status,
the bracket count, the grid's status counts and the residual range are equal exactly.
The package's Newton runs its second full-accuracy stride without the variational
equations (the same residual; the step's slope error moves x by ~1e-20), so the two
roots agree to an ulp or none: compared to 1e-9 deg (the bound for "the same root"), the
residual within RESIDUAL_TOL and the eigenvalue (from the exact Jacobian at roots ~1e-12
apart) to 1e-9 relative. The cases are those of tests/gaits/test_fast_fixed_point.py
where several roots exist or a root sits next to a failure boundary (each checked there
against an exhaustive fine scan), and drawn legs and gaits.
"""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import segslip
from segslip._core import firstgait as fg
from segslip._core import fixedpoint as fpc
from segslip._core import stance as st
from segslip.gaits import resolve_request

from first_reference import solve_first_reference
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


def _assert_same_root(case, found, reference):
    """Same status; with a gait the root to 1e-9 deg, the residual within RESIDUAL_TOL and
    the eigenvalue to 1e-9 relative (the module docstring says why)."""
    assert found[0] == reference[0], case
    if reference[0] == st.OK:
        assert abs(np.degrees(found[1] - reference[1])) <= 1e-9, case
        assert found[2] <= fpc.RESIDUAL_TOL, case
        assert found[4] == pytest.approx(reference[4], rel=1e-9, abs=1e-12), case


def _assert_same(case, leg, **request):
    reference, ref_summary, _ref_out = _solve(solve_first_reference, leg, **request)
    found, summary, out = _solve(fg.solve_first_on_demand, leg, True, **request)  # count_solutions: as the reference
    _assert_same_root(case, found, reference)
    # without the count the search stops at the first gait: the same gait, bit for bit
    # (the intervals above it change nothing below), and the count left at -1 (not counted)
    first, first_summary, first_out = _solve(fg.solve_first_on_demand, leg, False, **request)
    np.testing.assert_array_equal(first, found, err_msg=str(case))
    np.testing.assert_array_equal(first_out, out, err_msg=str(case))
    assert first_summary[fpc.S_N_BRACKETS] == (-1 if found[0] != fpc.NO_FIXED_POINT else summary[fpc.S_N_BRACKETS])
    # the scan's bookkeeping: the same grid strides, brackets and statuses
    for slot in (fpc.S_STATUS, fpc.S_N_ROOTS, fpc.S_N_BRACKETS, fpc.S_OK_MIN, fpc.S_OK_MAX):
        assert summary[slot] == ref_summary[slot], (case, slot)
    np.testing.assert_array_equal(summary[fpc.S_COUNTS:], ref_summary[fpc.S_COUNTS:], err_msg=str(case))
    if reference[0] == st.OK:
        assert int(out[st.O_STATUS]) == st.OK, case
    return reference, ref_summary, summary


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
    """Two gaits at E = 2.33, 24 deg: the scan resolves both brackets (counted) and the
    search returns the lower one, the same as the reference's."""
    reference, ref_summary, summary = _assert_same("two roots", segslip.StraightLeg(20.0), touchdown_angle=24.0,
                                                   energy=2.33)
    assert reference[0] == st.OK
    assert ref_summary[fpc.S_N_BRACKETS] == 2
    assert summary[fpc.S_N_BRACKETS] == 2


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


def _batch(kernel, params, speeds, heights, count=True):
    n = speeds.size
    result = {"status": np.empty(n, dtype=np.int64), "touchdown_angle": np.full(n, np.nan),
              "eigenvalue": np.full(n, np.nan), "residual": np.full(n, np.nan),
              "iterations": np.zeros(n, dtype=np.int64), "n_solutions": np.zeros(n, dtype=np.int64),
              "evaluations": np.zeros(n, dtype=np.int64), "stride_out": np.empty((n, st.N_OUT))}
    kernel(params, speeds, heights, SCAN_POINTS, BOUNDARY_STEPS, count, result["status"], result["touchdown_angle"],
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
        code, x, residual, _mismatch, eigenvalue, newton = solve_first_reference(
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
def test_batch_kernels_equal_the_search_row_by_row(parallel):
    """``firstgait.batch_*`` equals ``solve_first_on_demand`` run row by row, every output
    bit for bit (each row depends only on its inputs). Rows with gaits, without, and an
    invalid one (height 0: nothing run)."""
    for leg, count in itertools.product(BATCH_LEGS, (False, True)):
        params = _batch_params(leg)
        kernel = fg.batch_parallel if parallel else fg.batch_serial
        batch = _batch(kernel, params, BATCH_SPEEDS, BATCH_HEIGHTS, count)
        for i in range(BATCH_SPEEDS.size - 1):
            lower, upper = fpc.angle_range(BATCH_HEIGHTS[i])
            summary = np.empty(fpc.N_SUMMARY)
            out = np.empty(st.N_OUT)
            code, x, residual, _mismatch, eigenvalue, newton = fg.solve_first_on_demand(
                params[i], fpc.MODE_ANGLE, BATCH_HEIGHTS[i], BATCH_SPEEDS[i], lower, upper, SCAN_POINTS,
                BOUNDARY_STEPS, count, summary, out)
            assert batch["status"][i] == code and batch["iterations"][i] == newton, leg
            assert batch["evaluations"][i] == int(summary[fpc.S_EVALUATIONS]), leg
            assert batch["n_solutions"][i] == (int(summary[fpc.S_N_BRACKETS]) if code != fpc.NO_FIXED_POINT else 0)
            np.testing.assert_array_equal(batch["stride_out"][i], out, err_msg=str(leg))
            if code != fpc.NO_FIXED_POINT:
                np.testing.assert_array_equal(batch["touchdown_angle"][i], x)
                np.testing.assert_array_equal(batch["eigenvalue"][i], eigenvalue)
                np.testing.assert_array_equal(batch["residual"][i], residual)
        assert batch["status"][-1] == fpc.NO_FIXED_POINT and np.all(np.isnan(batch["stride_out"][-1])), leg


@pytest.mark.parametrize("parallel", [False, True])
def test_fixed_point_batch_is_the_reference(parallel):
    """``segslip.gaits.fixed_point_batch`` against ``solve_first_reference`` row by row
    (independent route: the reference search): status and n_solutions exactly, the root,
    residual and eigenvalue within the module docstring's bounds."""
    for leg in BATCH_LEGS:
        params = _batch_params(leg)
        reference = _reference_rows(params, BATCH_SPEEDS, BATCH_HEIGHTS)
        found = segslip.gaits.fixed_point_batch(params, BATCH_SPEEDS, BATCH_HEIGHTS, parallel=parallel,
                                                count_solutions=True)
        np.testing.assert_array_equal(found["status"], reference["status"], err_msg=str(leg))
        np.testing.assert_array_equal(found["n_solutions"], reference["n_solutions"], err_msg=str(leg))
        ok = reference["status"] == st.OK
        assert ok.any(), leg  # gaits exist on these rows, so the comparison is not empty
        np.testing.assert_allclose(np.degrees(found["touchdown_angle"][ok]),
                                   np.degrees(reference["touchdown_angle"][ok]), rtol=0, atol=1e-9)
        assert np.all(found["residual"][ok] <= fpc.RESIDUAL_TOL), leg
        np.testing.assert_allclose(found["eigenvalue"][ok], reference["eigenvalue"][ok], rtol=1e-9, atol=1e-12)
        assert np.all(np.isnan(found["touchdown_angle"][~ok])), leg
