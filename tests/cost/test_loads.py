"""The fast peak internal loads (issue 12: knee torque and segment axial forces as sweep
outputs): virtual work and the hip-knee-foot geometry built here, peaks against fine
scans and against the scipy stride's trajectory, the isosceles leg's closed forms and
their growth as the rest knee angle approaches 0 or 180 deg."""

import math

import numpy as np
import pytest

import segslip
from segslip import cost
from segslip._core import loads as loads_core

LEGS = [segslip.LinearKneeLeg(20.0, 0.8, 110.0, attachment=(0.4, 0.7)),
        segslip.LinearKneeLeg(20.0, 1.0, 60.0),
        segslip.LinearKneeLeg(20.0, 1.6, 150.0),
        segslip.RotationalKneeLeg(20.0, 1.3, 120.0),
        segslip.RotationalKneeLeg(20.0, 0.7, 80.0)]
IDS = [f"{leg.kind}-{leg.segment_ratio:g}-{leg.knee_angle:g}" for leg in LEGS]
LENGTHS = np.linspace(0.75, 0.995, 8)


def _leg_length(leg, phi):
    """Hip-foot distance at knee angle phi (law of cosines, built here)."""
    l1, l2 = leg.segment_lengths
    return math.sqrt(l1**2 + l2**2 - 2 * l1 * l2 * math.cos(phi))


def _phi(leg, l):
    l1, l2 = leg.segment_lengths
    return math.acos((l1**2 + l2**2 - l**2) / (2 * l1 * l2))


def _segments(leg, l):
    """Unit vectors hip->knee and knee->foot with the foot at the origin and the hip at
    (0, l): the knee from the two circles |K| = l2, |K - H| = l1."""
    l1, l2 = leg.segment_lengths
    ky = (l2**2 - l1**2 + l**2) / (2 * l)
    knee = np.array([math.sqrt(l2**2 - ky**2), ky])
    hip = np.array([0.0, l])
    return (knee - hip) / l1, -knee / l2


@pytest.mark.parametrize("leg", LEGS, ids=IDS)
def test_knee_torque_is_the_virtual_work_torque(leg):
    """Independent route: virtual work of the massless linkage, tau = F dl/dphi, with
    dl/dphi a central finite difference of the leg length against the knee angle."""
    p = leg.packed()
    step = 1e-6
    for l in LENGTHS:
        phi = _phi(leg, l)
        dl_dphi = (_leg_length(leg, phi + step) - _leg_length(leg, phi - step)) / (2 * step)
        force = loads_core.leg_force(p, l)
        torque = loads_core.load_value(p, l, loads_core.LOAD_KNEE_TORQUE)
        # central difference: truncation ~step^2 ~1e-12, rounding ~1e-16/step ~1e-10 relative
        assert torque == pytest.approx(force * dl_dphi, rel=1e-8, abs=1e-10)


@pytest.mark.parametrize("leg", LEGS, ids=IDS)
def test_axial_forces_project_the_hip_force_on_the_segments(leg):
    """Independent route: the hip force F along the leg axis (0, -F) on the thigh's hip
    end, and the ground force (0, F) at the foot, projected on segment vectors built
    from the two circles (compression positive)."""
    p = leg.packed()
    for l in LENGTHS:
        thigh_dir, shank_dir = _segments(leg, l)
        force = loads_core.leg_force(p, l)
        # the thigh is pushed from the hip toward the knee: compression = F (axis . thigh)
        thigh = force * np.dot(np.array([0.0, -1.0]), thigh_dir)
        shank = force * np.dot(np.array([0.0, -1.0]), shank_dir)
        # both sides are a few products of O(1) numbers: rounding
        assert loads_core.load_value(p, l, loads_core.LOAD_THIGH_AXIAL) == pytest.approx(thigh, rel=1e-12, abs=1e-14)
        assert loads_core.load_value(p, l, loads_core.LOAD_SHANK_AXIAL) == pytest.approx(shank, rel=1e-12, abs=1e-14)


def _scan_peaks(leg, shortest, n=200_001):
    """max |load| on a grid of n lengths over [shortest, 1], by ``internal_forces`` (the
    numpy evaluation, not the compiled kernel) and a bound on the grid's miss."""
    grid = np.linspace(shortest, 1.0, n)
    loads = cost.internal_forces(leg, grid)
    out = {}
    for name, (_, _, key) in cost.LOAD_PEAKS.items():
        values = np.abs(loads[key])
        # the grid misses a smooth interior maximum by at most |f''| h^2 / 8
        slope_change = np.max(np.abs(np.diff(values, 2))) if n > 2 else 0.0
        out[name] = (float(values.max()), slope_change)
    return out


@pytest.mark.parametrize("leg", LEGS, ids=IDS)
def test_fast_peaks_equal_a_fine_scan(leg):
    """Independent route: a scan of 200,001 lengths of ``internal_forces`` over the
    stance's range [min leg length, 1] of a fixed point (6,000 times finer than the
    kernel's grid)."""
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
    assert gait.ok
    fast = cost.peak_loads(leg, gait)
    for name, (scanned, bound) in _scan_peaks(leg, gait.stride.min_leg_length).items():
        # the scan is below the true peak by at most |f''| h^2 / 8 (bound = |f''| h^2)
        assert scanned <= fast[name] * (1 + 1e-13) + 1e-15
        assert fast[name] - scanned <= bound / 8 + 1e-13 * fast[name]


@pytest.mark.parametrize("leg", LEGS[:2] + LEGS[3:4], ids=IDS[:2] + IDS[3:4])
def test_fast_peaks_over_the_scipy_stride_trajectory(leg):
    """Independent route: the scipy (solve_ivp DOP853) reference stride; the leg length
    is taken from its trajectory's hip positions and the loads evaluated there by
    ``internal_forces``. The fast peak over [that stride's min length, 1] must bound every
    sample and be within the samples' resolution of their maximum."""
    result = segslip.stride(leg, 1.05, 1.6, 27.0, trajectory=True, backend="scipy")
    assert result.ok
    samples = result.trajectory
    stance = samples["stance"]
    lengths = np.hypot(samples["x"][stance] - samples["foot_x"][stance], samples["y"][stance])
    # the stance's lengths cover [min, 1]: the sampled minimum is the reported one to the
    # resolution of 400 dense samples near a quadratic minimum
    assert lengths.min() == pytest.approx(result.min_leg_length, abs=1e-5)
    fast = cost.peak_loads_array(leg.packed()[None, :], [result.min_leg_length])
    loads = cost.internal_forces(leg, np.sort(lengths))
    for name, (_, _, key) in cost.LOAD_PEAKS.items():
        values = np.abs(loads[key])
        slope = np.max(np.abs(np.diff(values) / np.maximum(np.diff(np.sort(lengths)), 1e-300)))
        gap = np.max(np.diff(np.sort(lengths)))
        peak = float(fast[name][0])
        assert values.max() <= peak * (1 + 1e-9)  # samples lie in the range; integrator tolerance 1e-10
        # no sample is farther than one sample gap from the peak's length
        assert peak - values.max() <= slope * gap + 1e-9


def test_isosceles_leg_closed_forms_and_growth_near_the_folded_knee():
    """Independent route: closed forms of the isosceles leg (lambda = 1, l1 = l2). With
    p1 = p2 = p the linear knee leg is exactly the straight spring F = r (1 - l) at every
    phi0 (docs/model.md), and the triangle gives the knee's distance from the axis
    d = sqrt(l1^2 - l^2/4) and cos(alpha) = l / (2 l1), so

        tau(l) = r (1 - l) sqrt(l1^2 - l^2/4),  axial(l) = r (1 - l) l / (2 l1),

    with l1 = 1 / (2 sin(phi0/2)). As phi0 -> 0, l1 ~ 1/phi0: the peak torque grows like
    F_peak / (2 sin(phi0/2)) and the axial forces vanish like F l sin(phi0/2); as
    phi0 -> 180 deg, l1 -> 1/2 and tau(1) -> 0 while the axial forces tend to F l: in this
    leg (hip force along the axis) no axial force exceeds F at either end."""
    r = 20.0
    angles = [5.0, 10.0, 20.0, 90.0, 170.0, 179.0]
    torques = []
    for angle in angles:
        leg = segslip.LinearKneeLeg(r, 1.0, angle, attachment=(0.5, 0.5))
        gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
        shortest = gait.stride.min_leg_length
        l1 = 1.0 / (2.0 * math.sin(math.radians(angle) / 2.0))
        grid = np.linspace(shortest, 1.0, 400_001)
        tau = r * (1.0 - grid) * np.sqrt(l1**2 - grid**2 / 4.0)
        axial = r * (1.0 - grid) * grid / (2.0 * l1)
        fast = cost.peak_loads(leg, gait)
        # closed forms scanned on 400,001 points: miss <= |f''| h^2 / 8 ~ 1e-11 relative
        assert fast["peak_knee_torque"] == pytest.approx(tau.max(), rel=1e-9)
        assert fast["peak_thigh_axial"] == pytest.approx(axial.max(), rel=1e-9)
        assert fast["peak_shank_axial"] == pytest.approx(axial.max(), rel=1e-9)
        torques.append(fast["peak_knee_torque"])
        peak_force = r * (1.0 - shortest)
        if angle <= 10.0:
            # tau_peak * 2 sin(phi0/2) = max r(1-l) sqrt(1 - l^2 sin^2(phi0/2)) -> F_peak;
            # the correction is O(sin^2(phi0/2)) <= 0.8 %
            assert torques[-1] * 2.0 * math.sin(math.radians(angle) / 2.0) == pytest.approx(peak_force, rel=8e-3)
    assert all(a > b for a, b in zip(torques, torques[1:]))  # the torque falls as the knee opens


def test_failed_gait_and_bad_rows():
    """Independent route: the documented contract (None / NaN for a failed gait, a
    ValueError naming the mismatch)."""
    leg = segslip.RotationalKneeLeg(20.0, 1.0, 110.0)
    assert cost.peak_loads(leg, segslip.stride(leg, 0.5, 1.0, 20.0)) is None
    peaks = cost.peak_loads_array(np.stack([leg.packed()] * 2), [0.9, np.nan])
    assert np.isnan(peaks["peak_knee_torque"][1]) and np.isfinite(peaks["peak_knee_torque"][0])
    with pytest.raises(ValueError, match="min_leg_length"):
        cost.peak_loads_array(np.stack([leg.packed()] * 2), [0.9])


def test_straight_leg_carries_the_leg_force_and_no_torque():
    """Independent route: a straight spring F = r (1 - l) peaks at the shortest length."""
    leg = segslip.StraightLeg(20.0)
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
    fast = cost.peak_loads(leg, gait)
    expected = 20.0 * (1.0 - gait.stride.min_leg_length)
    assert fast["peak_knee_torque"] == 0.0
    assert fast["peak_thigh_axial"] == pytest.approx(expected, rel=1e-14)  # one product: rounding
    assert fast["peak_shank_axial"] == pytest.approx(expected, rel=1e-14)


def test_sweep_outputs_equal_per_design_calls(tmp_path):
    """Independent route: each design of a small sweep rebuilt here, its fixed point
    solved by ``segslip.fixed_point`` and its peaks by ``cost.peak_internal_forces`` (the
    numpy scan of 2,001 lengths refined by scipy's bounded Brent, not the compiled
    kernel); a store written to disk and read back carries the same numbers."""
    from segslip.sweep import SweepSpec, open_store, run_sweep

    axes = {"segment_ratio": [0.7, 1.0, 1.4], "knee_angle": [25.0, 70.0, 120.0]}
    spec = SweepSpec.create("rotational-knee", axes=axes, options={"internal_loads": True})
    data = run_sweep(spec, tmp_path / "loads.zarr", workers=1, chunk_size=4, progress=False).dataset
    stored = open_store(tmp_path / "loads.zarr")
    assert {"peak_knee_torque", "peak_thigh_axial", "peak_shank_axial"} <= set(stored.data_vars)
    assert stored["peak_knee_torque"].attrs["units"] == cost.LOAD_PEAKS["peak_knee_torque"][1]
    assert stored["peak_thigh_axial"].attrs["units"] == cost.LOAD_PEAKS["peak_thigh_axial"][1]
    compared = 0
    for i, ratio in enumerate(data["segment_ratio"].values):
        for j, angle in enumerate(data["knee_angle"].values):
            leg = segslip.RotationalKneeLeg(20.0, float(ratio), float(angle))
            gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
            cell = {name: float(data[name].values[i, j]) for name in cost.LOAD_PEAKS}
            if not gait.ok:
                assert all(np.isnan(value) for value in cell.values())
                continue
            reference = cost.peak_internal_forces(leg, gait)
            for name in cost.LOAD_PEAKS:
                # the same gait (the sweep's points equal fixed_point to 1e-9 deg); two
                # maximisers of one smooth curve: rounding plus Brent's xatol 1e-12
                assert cell[name] == pytest.approx(reference[name], rel=1e-9), (ratio, angle, name)
                assert float(stored[name].values[i, j]) == cell[name]
            compared += 1
    assert compared >= 6  # most of the plane has gaits, so the comparison is not vacuous


def test_load_maps_carry_their_units(tmp_path):
    """Independent route: the units declared in ``cost.LOAD_PEAKS`` appear in the map's
    colour-bar label, and ``segslip plot sweep`` draws each load from a store."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    from typer.testing import CliRunner

    from segslip.cli import app
    from segslip.plots import plot_sweep
    from segslip.sweep import SweepSpec, run_sweep

    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.8, 1.2], "knee_angle": [90.0, 130.0]},
                            options={"internal_loads": True})
    store = tmp_path / "maps.zarr"
    data = run_sweep(spec, store, workers=1, progress=False).dataset
    for name, (_, units, _) in cost.LOAD_PEAKS.items():
        fig = plot_sweep(data, name)
        labels = [ax.get_ylabel() for ax in fig.axes] + [ax.get_xlabel() for ax in fig.axes]
        assert any(f"[{units}]" in text for text in labels), (name, labels)
        out = tmp_path / f"{name}.png"
        result = CliRunner().invoke(app, ["plot", "sweep", str(store), name, "--out", str(out)])
        assert result.exit_code == 0, result.output
        assert out.read_bytes()[:4] == b"\x89PNG"
