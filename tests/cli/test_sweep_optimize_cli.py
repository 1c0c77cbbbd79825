"""``segslip optimize`` with its default objective and ``segslip sweep --overwrite``,
``--workers`` and ``--scheduler``, run from the command line.

Independent routes: the optimum from the closed-form argument of
tests/sweep/test_sweep_independent.py (with p1 = p2 the knee leg is a straight spring, so
PI is decided by the stance-minimum mobility; l_min from the independent stride of
tests/conftest.py, the crossing by brentq); each stored cell against a single
``segslip.fixed_point`` call at that cell's design (the public per-design API, not the
sweep's chunked batch path and store).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import independent_stride
from scipy.optimize import brentq
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.sweep import open_store

runner = CliRunner()
GAIT = {"speed": 1.6, "height": 1.05}

OPTIMIZE_SPEC = """
[leg]
kind = "linear-knee"
stiffness = 20.0
p1 = 0.5
p2 = 0.5
segment_ratio = 1.0
[gait]
speed = 1.6
height = 1.05
[axes]
knee_angle = [90.0, 100.0, 110.0, 120.0, 130.0]
"""


def _mobility_optimum() -> float:
    """phi0 with phi0 + phi_min = 180 deg, cos phi_min = 1 - 2 l_min^2 sin^2(phi0 / 2),
    l_min of the straight leg (r = 20, zeta = 0.1) at its fixed point, all independent."""
    straight = segslip.StraightLeg(20.0, damping_ratio=0.1)

    def residual(angle):
        return independent_stride(straight, GAIT["height"], GAIT["speed"], angle)["apex_height"] - GAIT["height"]

    angle = brentq(residual, 26.5, 27.5, xtol=1e-12)  # the r = 20 gait is near 27.08 deg
    l_min = independent_stride(straight, GAIT["height"], GAIT["speed"], angle)["min_leg_length"]

    def crossing(phi0_deg):
        half = math.radians(phi0_deg) / 2
        return phi0_deg + math.degrees(math.acos(1 - 2 * l_min**2 * math.sin(half) ** 2)) - 180.0

    return brentq(crossing, 95.0, 125.0, xtol=1e-10)


def test_optimize_from_the_command_line_with_the_default_objective(tmp_path):
    """``segslip optimize spec.toml --json`` (no --objective): the performance index, its
    optimum where the closed-form mobility argument puts it."""
    spec = tmp_path / "spec.toml"
    spec.write_text(OPTIMIZE_SPEC)
    result = runner.invoke(app, ["optimize", str(spec), "--json", "--processes", "1"])
    assert result.exit_code == 0, result.output
    found = json.loads(result.output)
    assert found["objective"] == "performance_index"
    # Nelder-Mead stops at xatol = 1e-4 of the 40 deg axis (4e-3 deg) on a kink: 0.02 deg
    assert found["parameters"]["knee_angle"] == pytest.approx(_mobility_optimum(), abs=0.02)
    assert found["value"] <= found["grid_value"] and found["on_boundary"] == []


SWEEP_SPEC = """
[leg]
kind = "straight"
[gait]
speed = 1.6
height = 1.05
[axes]
stiffness = {stiffnesses}
"""


def _write_spec(path, stiffnesses) -> str:
    path.write_text(SWEEP_SPEC.format(stiffnesses=list(stiffnesses)))
    return str(path)


def _assert_cells_are_single_fixed_points(store, stiffnesses):
    """Every cell's touchdown angle and e* equal one fixed_point call at its design."""
    data = open_store(store)
    assert data.stiffness.values.tolist() == list(stiffnesses)
    for i, stiffness in enumerate(stiffnesses):
        point = segslip.fixed_point(segslip.StraightLeg(stiffness), **GAIT)
        # the sweep's cell is solved by the same first-gait search fixed_point runs: the
        # same bits are expected, 1e-12 allows for a last-bit difference in a reduction
        assert float(data.touchdown_angle_deg[i]) == pytest.approx(point.touchdown_angle_deg, rel=1e-12)
        cost = segslip.cost.cost_of(point).cost_of_locomotion
        assert float(data.cost_of_locomotion[i]) == pytest.approx(cost, rel=1e-12)


def test_sweep_overwrite_replaces_a_finished_store(tmp_path):
    """A store of one spec, then ``--overwrite`` with another: the store then holds the
    second spec's cells only (each a single fixed_point call) and no other data. Without
    the flag the same call is refused (exit 2) and leaves the store untouched."""
    store = tmp_path / "sweep.zarr"
    first = _write_spec(tmp_path / "first.toml", [18.0, 20.0])
    assert runner.invoke(app, ["sweep", first, "--out", str(store), "--processes", "1"]).exit_code == 0
    second = _write_spec(tmp_path / "second.toml", [15.0, 25.0, 30.0])
    refused = runner.invoke(app, ["sweep", second, "--out", str(store), "--processes", "1"])
    assert refused.exit_code == 2 and "--overwrite" in refused.output
    _assert_cells_are_single_fixed_points(store, [18.0, 20.0])
    done = runner.invoke(app, ["sweep", second, "--out", str(store), "--overwrite", "--processes", "1"])
    assert done.exit_code == 0, done.output
    _assert_cells_are_single_fixed_points(store, [15.0, 25.0, 30.0])


def test_sweep_on_a_local_dask_cluster_of_workers(tmp_path):
    """``--workers 1`` runs the chunks on a local Dask cluster of one process; the cells
    equal single fixed_point calls."""
    pytest.importorskip("distributed")
    store = tmp_path / "dask.zarr"
    spec = _write_spec(tmp_path / "spec.toml", [18.0, 22.0])
    result = runner.invoke(app, ["sweep", spec, "--out", str(store), "--workers", "1", "--chunk-size", "1"])
    assert result.exit_code == 0, result.output
    _assert_cells_are_single_fixed_points(store, [18.0, 22.0])


def test_sweep_on_an_existing_dask_scheduler(tmp_path):
    """``--scheduler ADDRESS`` sends the chunks to a scheduler started here (one
    in-process worker); the cells equal single fixed_point calls. Giving --workers as
    well, or an address that is not one, is refused with exit 2 naming the flag."""
    distributed = pytest.importorskip("distributed")
    spec = _write_spec(tmp_path / "spec.toml", [18.0, 22.0])
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        store = tmp_path / "remote.zarr"
        result = runner.invoke(app, ["sweep", spec, "--out", str(store), "--scheduler", address,
                                     "--chunk-size", "1"])
        assert result.exit_code == 0, result.output
        _assert_cells_are_single_fixed_points(store, [18.0, 22.0])
        both = runner.invoke(app, ["sweep", spec, "--out", str(tmp_path / "b.zarr"), "--scheduler", address,
                                   "--workers", "1"])
        assert both.exit_code == 2 and "--workers" in both.output and "--scheduler" in both.output
    bad = runner.invoke(app, ["sweep", spec, "--out", str(tmp_path / "c.zarr"), "--scheduler", "nowhere"])
    assert bad.exit_code == 2 and "--scheduler" in bad.output
    assert not (tmp_path / "b.zarr").exists() and not (tmp_path / "c.zarr").exists()
