"""Sweeps: tiny sweeps equal direct fixed_point calls (the single-point API is the
independent route); mobility and PI equal segslip.cost; results are bit-for-bit equal
whatever the backend (in-process, processes, Dask), the workers and the chunk size."""

import math

import numpy as np
import pytest

import segslip
from segslip import cost, gaits
from segslip.sweep import OUTPUTS, SweepSpec, run_sweep, with_options

FIXED = {"stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1, "speed": 1.6, "height": 1.05}


def _spec(**options):
    return SweepSpec.create("linear-knee", fixed=FIXED,
                            axes={"segment_ratio": [0.7, 1.0, 1.6], "knee_angle": [90.0, 120.0]}, options=options)


@pytest.fixture(scope="module")
def tiny():
    spec = _spec()
    return spec, run_sweep(spec, None, workers=1, progress=False).dataset


def test_tiny_sweep_equals_direct_fixed_points(tiny):
    spec, data = tiny
    for i, ratio in enumerate(spec.axes[0].values):
        for j, angle in enumerate(spec.axes[1].values):
            leg = segslip.LinearKneeLeg(20.0, ratio, angle, attachment=(0.3, 0.6), damping_ratio=0.1)
            point = gaits.fixed_point(leg, speed=1.6, height=1.05, ground=segslip.Ground())
            assert point.ok and int(data.status[i, j]) == 0
            # both solve |h' - h| <= 1e-12 by Newton on the same stride; the root moves ~1e-10 deg at most
            assert data.touchdown_angle_deg.values[i, j] == pytest.approx(point.touchdown_angle_deg, abs=1e-8)
            # strides at touchdown angles 1e-10 apart: losses agree to the loss tolerance (loss_rtol 1e-9)
            assert data.cost_of_locomotion.values[i, j] == pytest.approx(point.stride.cost_of_locomotion, rel=1e-7)
            assert data.leg_loss.values[i, j] == pytest.approx(point.stride.leg_loss, rel=1e-7)
            assert data.ground_loss.values[i, j] == pytest.approx(point.stride.ground_loss, rel=1e-7)
            # eigenvalue from the same exact Jacobian at (nearly) the same root
            assert data.eigenvalue.values[i, j] == pytest.approx(point.eigenvalue, rel=1e-6, abs=1e-9)
            assert bool(data.stable.values[i, j]) == point.stable
            assert data.stride_length.values[i, j] == pytest.approx(point.stride.stride_length, rel=1e-9)
            assert data.peak_force.values[i, j] == pytest.approx(point.stride.peak_force, rel=1e-8)
            for omega_at in ("stance_min", "touchdown", "stance_mean"):
                for units in ("reach", "leg_length"):
                    _, other = with_options(spec, data, omega_at=omega_at, omega_units=units)
                    expected = cost.mobility_of(leg, point, omega_at, units)
                    # closed form l1 l2 |sin phi| vs the leg's own knee angle; stance_mean: same integral
                    assert other.mobility.values[i, j] == pytest.approx(expected, rel=1e-7)


def test_performance_index_equals_cost_module(tiny):
    spec, data = tiny
    for options in ({}, {"form": "literal"}, {"w_e": 2.0, "w_omega": -0.5}):
        o_spec, o_data = with_options(spec, data, **options)
        opts = o_spec.option_values
        expected = cost.performance_index(data.cost_of_locomotion.values.ravel(), o_data.mobility.values.ravel(),
                                          opts["w_e"], opts["w_omega"], opts["form"])
        # the same formula, vectorised: equal to rounding
        np.testing.assert_allclose(o_data.performance_index.values.ravel(), expected.values, rtol=1e-14)


def test_straight_leg_has_no_mobility_and_failures_are_statuses():
    spec = SweepSpec.create("straight", fixed={"speed": 1.6, "height": 1.05},
                            axes={"stiffness": [20.0, 0.5]})
    data = run_sweep(spec, None, workers=1, progress=False).dataset
    assert int(data.status[0]) == 0 and np.isnan(data.mobility[0])
    # r = 0.5 at speed 1.6: the leg collapses; a status, never a number
    code = int(data.status[1])
    assert code != 0 and segslip.Status.from_code(code).value in segslip.Status.table().values()
    assert np.isnan(data.cost_of_locomotion[1]) and np.isnan(data.touchdown_angle_deg[1])


def _assert_identical(a, b):
    for name in OUTPUTS:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
        assert a[name].dtype == b[name].dtype


@pytest.fixture(scope="module")
def medium():
    spec = SweepSpec.create("rotational-knee", fixed={"damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.5, "stop": 2.0, "num": 4, "scale": "log"},
                                  "knee_angle": {"start": 70, "stop": 150, "num": 5}})
    return spec, run_sweep(spec, None, workers=1, chunk_size=1000, progress=False).dataset


def test_bit_for_bit_workers_and_chunk_sizes(medium):
    spec, reference = medium
    assert set(np.unique(reference.status.values)) >= {0}
    _assert_identical(reference, run_sweep(spec, None, workers=2, chunk_size=3, progress=False).dataset)
    _assert_identical(reference, run_sweep(spec, None, workers=1, chunk_size=7, progress=False).dataset)


def test_bit_for_bit_dask(medium, tmp_path):
    from distributed import Client, LocalCluster

    spec, reference = medium
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            run = run_sweep(spec, tmp_path / "dask.zarr", client=client, chunk_size=6, progress=False)
    assert run.backend == "dask"
    _assert_identical(reference, run.dataset)


def test_optimizer_refines_the_best_cell(tiny):
    from segslip.sweep import refine_optimum

    spec, data = tiny
    result = refine_optimum(spec, data, "cost_of_locomotion")
    assert result.fixed_points > 0
    assert result.value <= np.nanmin(data.cost_of_locomotion.values)  # never worse than the best cell
    # the reported optimum is a real fixed point: re-solve it directly (independent single-point route)
    leg = segslip.LinearKneeLeg(20.0, result.parameters["segment_ratio"], result.parameters["knee_angle"],
                                attachment=(0.3, 0.6), damping_ratio=0.1)
    point = gaits.fixed_point(leg, speed=1.6, height=1.05)
    assert point.stride.cost_of_locomotion == pytest.approx(result.value, rel=1e-7)  # loss tolerance, as above
    for name, axis in zip(spec.axis_names, spec.axes):
        assert min(axis.values) <= result.parameters[name] <= max(axis.values)
    assert math.isfinite(result.cost_of_locomotion)


def test_refinements_sharing_a_memo_give_what_each_gives_alone(tiny):
    """Refinements of one sweep under other index options that share a ``memo``
    return what each returns alone, field for field (the identity: a gait depends only on
    the design, never on omega_at, omega_units or the weights), while the memo holds fewer
    fixed points than they evaluated together (the second refinement re-used the first's)."""
    from segslip.sweep import refine_optimum

    spec, data = tiny
    combos = [{}, {"omega_at": "touchdown"}, {"omega_units": "leg_length", "w_e": 0.7}]
    memo: dict = {}
    evaluated = 0
    for options in combos:
        option_spec, option_data = with_options(spec, data, **options)
        alone = refine_optimum(option_spec, option_data)
        shared = refine_optimum(option_spec, option_data, memo=memo)
        assert shared.to_dict() == alone.to_dict()
        evaluated += shared.fixed_points
    solved = [key for key in memo if isinstance(key[0], bytes)]  # the fixed points (the rest: packed designs)
    assert 0 < len(solved) < evaluated
