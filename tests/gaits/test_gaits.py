"""Fixed points of the apex map (docs/model.md "Return map and fixed points").

Independent routes: the stride itself (a fixed point must map to itself), the scipy
backend with brentq, central finite differences of the stride, energy conservation,
the liftoff state of strides that bounce backwards (where a spurious root would sit).
"""

import math

import numpy as np
import pytest
from conftest import total_energy

from segslip import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, stride
from segslip import gaits
from segslip._core import fixedpoint as fpc
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

# the bar for "maps to itself": both components of the next apex
SELF_MAP_TOL = 1e-11

REQUESTS = [
    dict(speed=1.6, height=1.05),
    dict(speed=2.0, height=1.1),
    dict(touchdown_angle=24.0, energy=2.33),
    dict(touchdown_angle=24.0, speed=1.6),
    dict(touchdown_angle=24.0, height=1.05),
]


def next_apex(leg, point, backend="compiled"):
    result = stride(leg, point.apex_height, point.apex_speed, point.touchdown_angle_deg, backend=backend)
    assert result.ok, result.reason
    return result.apex_height, result.apex_speed


@pytest.mark.parametrize("request_", REQUESTS, ids=lambda r: ",".join(r))
def test_fixed_points_map_to_themselves_compiled(any_leg, request_):
    points = gaits.fixed_points(any_leg, **request_)
    if not points:
        pytest.skip("no gait for this leg and request")
    for point in points:
        assert point.ok, point.reason
        height, speed = next_apex(any_leg, point)
        assert abs(height - point.apex_height) <= SELF_MAP_TOL
        assert abs(speed - point.apex_speed) <= SELF_MAP_TOL
        assert point.residual <= 1e-12  # the solver's stated acceptance bound
        # energy conservation of the passive map: E = v^2/2 + h
        assert point.energy == pytest.approx(total_energy(point.apex_height, point.apex_speed), abs=1e-14)


@pytest.mark.parametrize("request_", [dict(speed=1.6, height=1.05), dict(touchdown_angle=24.0, energy=2.33)],
                         ids=lambda r: ",".join(r))
def test_fixed_points_map_to_themselves_scipy(request_):
    leg = StraightLeg(20.0)
    points = gaits.fixed_points(leg, backend="scipy", scan_points=25, **request_)
    assert points
    for point in points:
        height, speed = next_apex(leg, point, backend="scipy")
        assert abs(height - point.apex_height) <= SELF_MAP_TOL
        assert abs(speed - point.apex_speed) <= SELF_MAP_TOL


@pytest.mark.parametrize("request_", [dict(speed=1.6, height=1.05), dict(speed=1.2, height=1.0),
                                      dict(touchdown_angle=24.0, energy=2.33),
                                      dict(touchdown_angle=22.0, height=1.1)],
                         ids=lambda r: ",".join(r))
def test_straight_leg_matches_scipy_brentq(request_):
    leg = StraightLeg(20.0)
    compiled = gaits.fixed_points(leg, **request_)
    reference = gaits.fixed_points(leg, backend="scipy", scan_points=31, **request_)
    assert len(compiled) == len(reference) >= 1
    for a, b in zip(compiled, reference):
        # the two integrators agree to ~1e-11 in the next apex; divided by the map's
        # slope (order 1) that is ~1e-11 in the solved unknown
        assert a.touchdown_angle_deg == pytest.approx(b.touchdown_angle_deg, abs=1e-8)
        assert a.apex_height == pytest.approx(b.apex_height, abs=1e-9)
        assert a.apex_speed == pytest.approx(b.apex_speed, abs=1e-9)
        # scipy's eigenvalue is a central difference with step 1e-5 (error ~1e-7)
        assert a.eigenvalue == pytest.approx(b.eigenvalue, abs=1e-5)


@pytest.mark.parametrize("mode,x,a,b", [
    (fpc.MODE_ANGLE, math.radians(26.0), 1.05, 1.6),
    (fpc.MODE_HEIGHT_AT_ENERGY, 1.0, math.radians(24.0), 2.33),
    (fpc.MODE_HEIGHT_AT_SPEED, 1.0, math.radians(24.0), 1.6),
    (fpc.MODE_SPEED, 1.5, math.radians(24.0), 1.05),
])
def test_solver_derivative_matches_central_differences(any_leg, mode, x, a, b):
    # the Newton slope dr/dx comes from the variational equations; central differences
    # of the stride are the independent route
    p = core_parameters(any_leg, Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    out = np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    code, r, dr, _ = fpc.evaluate(p, mode, x, a, b, out, traj)
    if code != st.OK:
        pytest.skip("stride does not complete here")
    step = 1e-5
    values = [fpc.evaluate(p, mode, x + s, a, b, out, traj)[1] for s in (step, -step)]
    central = (values[0] - values[1]) / (2 * step)
    # truncation ~step^2 * r''' ~1e-10 and integrator noise 1e-13/1e-5 ~1e-8: 1e-6 relative
    assert dr == pytest.approx(central, rel=1e-6, abs=1e-7)


def test_eigenvalue_matches_finite_difference_of_the_energy_map(any_leg):
    points = gaits.fixed_points(any_leg, touchdown_angle=24.0, energy=2.33) or \
        gaits.fixed_points(any_leg, speed=1.6, height=1.05)
    assert points
    for point in points:
        energy = point.energy
        # the fall time sqrt(2 (h - cos angle)) is singular at touchdown height: keep the
        # step far inside that distance
        step = min(1e-5, 1e-3 * (point.apex_height - math.cos(math.radians(point.touchdown_angle_deg))))
        heights = []
        for h in (point.apex_height + step, point.apex_height - step):
            result = stride(any_leg, h, math.sqrt(2 * (energy - h)), point.touchdown_angle_deg)
            assert result.ok
            heights.append(result.apex_height)
        central = (heights[0] - heights[1]) / (2 * step)
        # central difference: truncation ~(step/distance)^2 ~1e-6 relative, noise
        # 1e-13/step <= 1e-6 absolute; 1e-6 relative
        assert point.eigenvalue == pytest.approx(central, rel=1e-6, abs=1e-7)
        assert point.stable == (abs(central) < 1.0)


def test_seyfarth_window_sanity():
    # Seyfarth et al. 2002: k = 20 kN/m, m = 80 kg, l0 = 1 m (r ~ 25), ~5 m/s: self-stable
    # running near 65-70 deg from the horizontal. A sanity band, not an exact value.
    leg = StraightLeg(20000.0 / (80 * 9.81))
    speed = 5.0 / math.sqrt(9.81)
    report = gaits.stability_windows(leg, energy=1.0 + speed**2 / 2, angles=(10.0, 40.0), step=1.0)
    assert report.windows
    lower, upper = report.windows[0]
    assert 15.0 < lower < upper < 30.0  # from the vertical: 60-75 deg from the horizontal
    # inside the window the gait is stable by the stride itself (1-D map slope below 1)
    middle = 0.5 * (lower + upper)
    stable = [p for p in gaits.fixed_points(leg, touchdown_angle=middle, energy=report.energy) if p.stable]
    assert stable


def test_fixed_point_returns_the_first_and_counts_them():
    leg = StraightLeg(20.0)
    points = gaits.fixed_points(leg, touchdown_angle=24.0, energy=2.33)
    assert len(points) == 2
    heights = [p.apex_height for p in points]
    assert heights == sorted(heights) and heights[1] - heights[0] > 1e-3
    first = gaits.fixed_point(leg, touchdown_angle=24.0, energy=2.33, count_solutions=True)
    assert first.apex_height == points[0].apex_height and first.n_solutions == 2
    assert first.options["count_solutions"] is True
    # not asked to count: the same gait, and no count (absent, not a guess)
    uncounted = gaits.fixed_point(leg, touchdown_angle=24.0, energy=2.33)
    assert uncounted.apex_height == first.apex_height and uncounted.n_solutions is None and not uncounted.roots
    assert uncounted.options["count_solutions"] is False and "one of" not in uncounted.reason
    data = first.to_dict()
    from segslip.stride_map import STRIDE_KEYS

    for key in STRIDE_KEYS + ("touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue",
                              "stable", "residual", "speed_mismatch", "iterations", "n_solutions", "options"):
        assert key in data
    assert data["status"] == "ok"


@pytest.mark.parametrize("speed,height", [(0.5, 1.0), (1.0, 1.0), (0.8, 0.98)])
def test_no_bounce_back_root(speed, height):
    leg = StraightLeg(20.0)
    # independent route: the liftoff state of strides that bounce backwards gives the
    # "next height" a solver ignoring the speed sign would use; it crosses zero there
    virtual = []
    for angle in np.arange(25.0, 60.0, 0.5):
        result = stride(leg, height, speed, angle)
        if result.status == "bounces_backward":
            lo = result.liftoff
            virtual.append((angle, lo["y"] + 0.5 * lo["yd"] ** 2 - height))
    crossings = [a for (a, r0), (b, r1) in zip(virtual, virtual[1:]) if b - a < 0.75 and (r0 < 0) != (r1 < 0)]
    assert crossings, "this case must contain a spurious bounce-back root"
    points = gaits.fixed_points(leg, speed=speed, height=height)
    for point in points:
        assert point.stride.apex_speed > 0 and point.stride.stride_length > 0
        assert abs(point.stride.apex_speed - speed) <= SELF_MAP_TOL
        assert all(abs(point.touchdown_angle_deg - c) > 1.0 for c in crossings)


def test_bad_requests_raise_clear_errors():
    leg = StraightLeg(20.0)
    with pytest.raises(ValueError, match="exactly two of speed, height, energy"):
        gaits.fixed_point(leg)
    with pytest.raises(ValueError, match="exactly two of speed, height, energy"):
        gaits.fixed_point(leg, speed=1.0, height=1.0, energy=2.0)
    with pytest.raises(ValueError, match="exactly one of speed, height, energy"):
        gaits.fixed_point(leg, touchdown_angle=20.0, speed=1.0, height=1.0)
    with pytest.raises(ValueError, match="touchdown_angle must be in"):
        gaits.fixed_point(leg, touchdown_angle=95.0, energy=2.0)
    with pytest.raises(ValueError, match="speed must be >= 0"):
        gaits.fixed_point(leg, speed=-1.0, height=1.0)
    with pytest.raises(ValueError, match="energy must exceed"):
        gaits.fixed_point(leg, speed=2.0, energy=1.0)
    with pytest.raises(ValueError, match="backend must be one of"):
        gaits.fixed_point(leg, speed=1.0, height=1.0, backend="fortran")
    with pytest.raises(ValueError, match="leg must be"):
        gaits.fixed_point("leg", speed=1.0, height=1.0)


@pytest.mark.parametrize("request_,seen", [
    (dict(touchdown_angle=30.0, energy=0.8), "no_touchdown"),  # E < cos(30 deg): never lands
    (dict(touchdown_angle=24.0, height=0.5), "no_touchdown"),
    (dict(speed=0.2, height=0.95), "hip_hits_ground"),
    (dict(touchdown_angle=28.0, energy=2.33), "never zero"),
])
def test_infeasible_requests_say_why(request_, seen):
    point = gaits.fixed_point(StraightLeg(20.0), count_solutions=True, **request_)
    assert point.status == "no_fixed_point"
    assert seen in point.reason
    assert point.n_solutions == 0 and point.touchdown_angle_deg is None
    assert gaits.fixed_point(StraightLeg(20.0), **request_).n_solutions is None  # not counted
    assert gaits.fixed_points(StraightLeg(20.0), **request_) == []


# ---------------------------------------------------------------- batch

def _batch_inputs():
    legs = [StraightLeg(k) for k in (15.0, 20.0, 25.0, 30.0)] + \
        [LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6)), RotationalKneeLeg(20.0, 0.8, 100.0)]
    params = np.array([core_parameters(leg, Ground(), DEFAULT_TOLERANCES, sensitivity=True) for leg in legs])
    speeds = np.array([1.6, 1.8, 2.0, 1.4, 1.6, 1.6])
    heights = np.array([1.05, 1.1, 1.0, 1.05, 1.05, 1.05])
    return legs, params, speeds, heights


def test_batch_rows_are_independent_bit_for_bit():
    legs, params, speeds, heights = _batch_inputs()
    whole = gaits.fixed_point_batch(params, speeds, heights)
    serial = gaits.fixed_point_batch(params, speeds, heights, parallel=False)
    order = np.array([3, 0, 5, 1, 4, 2])
    shuffled = gaits.fixed_point_batch(params[order], speeds[order], heights[order])
    for key, values in whole.items():
        assert np.array_equal(values, serial[key], equal_nan=True), key
        assert np.array_equal(values[order], shuffled[key], equal_nan=True), key
        for i in (0, 4):  # one row alone
            single = gaits.fixed_point_batch(params[i:i + 1], speeds[i:i + 1], heights[i:i + 1])
            assert np.array_equal(values[i:i + 1], single[key], equal_nan=True), key


def test_batch_matches_single_solver_and_maps_to_itself():
    legs, params, speeds, heights = _batch_inputs()
    result = gaits.fixed_point_batch(params, speeds, heights)
    for i, leg in enumerate(legs):
        single = gaits.fixed_point(leg, speed=speeds[i], height=heights[i])
        if single.status != "ok":
            assert result["status"][i] != 0
            continue
        assert result["status"][i] == 0
        # both Newton iterations end below |r| = 2e-14; the slope dr/dangle is order 1
        assert math.degrees(result["touchdown_angle"][i]) == pytest.approx(single.touchdown_angle_deg, abs=1e-9)
        out = result["stride_out"][i]
        assert abs(out[st.O_APEX_HEIGHT] - heights[i]) <= SELF_MAP_TOL
        assert abs(out[st.O_APEX_SPEED] - speeds[i]) <= SELF_MAP_TOL
        assert result["eigenvalue"][i] == pytest.approx(single.eigenvalue, abs=1e-8)


def test_batch_rejects_bad_shapes():
    _, params, speeds, heights = _batch_inputs()
    with pytest.raises(ValueError, match="params must have shape"):
        gaits.fixed_point_batch(params[:, :5], speeds, heights)
    with pytest.raises(ValueError, match="speeds and heights must have"):
        gaits.fixed_point_batch(params, speeds[:2], heights)
    plain = params.copy()
    plain[:, 13] = 0.0
    with pytest.raises(ValueError, match="sensitivity=True"):
        gaits.fixed_point_batch(plain, speeds, heights)


def test_batch_reports_no_fixed_point_as_status():
    _, params, speeds, heights = _batch_inputs()
    result = gaits.fixed_point_batch(params[:2], np.array([0.2, 1.6]), np.array([0.95, -1.0]))
    assert list(result["status"]) == [fpc.NO_FIXED_POINT, fpc.NO_FIXED_POINT]
    assert np.all(np.isnan(result["touchdown_angle"]))


def test_eigenvalue_map_matches_single_solves():
    leg = StraightLeg(20.0)
    angles = [20.0, 24.0, 28.0]
    speeds = [1.4, 1.8]
    data = gaits.eigenvalue_map(leg, angles, speeds)
    assert data.eigenvalue.shape == (3, 2)
    for i, angle in enumerate(angles):
        for j, speed in enumerate(speeds):
            points = gaits.fixed_points(leg, touchdown_angle=angle, speed=speed)
            assert int(data.n_solutions[i, j]) == len(points)
            if points:
                # the same root from the same solver with another grid: Newton to |r| ~ 1e-14
                assert float(data.eigenvalue[i, j]) == pytest.approx(points[0].eigenvalue, abs=1e-8)
                assert bool(data.stable[i, j]) == any(p.stable for p in points)
            else:
                assert math.isnan(float(data.eigenvalue[i, j]))


def test_nearly_straight_rotational_knee_has_no_gait():
    # docs/model.md: rotational knee legs with phi0 >= 140 deg have no running fixed point at r = 20
    point = gaits.fixed_point(RotationalKneeLeg(20.0, 1.0, 150.0), speed=1.6, height=1.05)
    assert point.status == "no_fixed_point"
    assert "no stride in the range" in point.reason and "hip_hits_ground" in point.reason


def test_batch_finds_a_root_next_to_a_collapse_boundary():
    # rotational knee near phi0 = 134 deg: h' - h jumps from -0.68 to +0.90 within 1 deg
    # of the hip_hits_ground boundary; the thorough 181-point solver (an independent scan)
    # finds the root, and the sweep's 16-point batch must find it too
    leg = RotationalKneeLeg(20.0, 1.0, 134.0, damping_ratio=0.1)
    thorough = gaits.fixed_points(leg, speed=1.6, height=1.05)
    assert len(thorough) == 1
    p = core_parameters(leg, Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    batch = gaits.fixed_point_batch(p[None, :], np.array([1.6]), np.array([1.05]))
    assert batch["status"][0] == 0
    # both converge |h' - h| to 1e-12 on the same map: the angles agree far below 1e-8 deg
    assert math.degrees(batch["touchdown_angle"][0]) == pytest.approx(thorough[0].touchdown_angle_deg, abs=1e-8)
