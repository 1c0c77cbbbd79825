"""Sweeps against routes that do not go through the sweep's own arithmetic.

- ``mobility_from`` and ``performance_index_array`` against a plain per-point loop
  written here from docs/model.md eqs. 18-19;
- non-default model options (normalisation ``knee``, damping ``knee``, ground stiffness,
  damping and storage) reaching each cell: the independent stride of tests/conftest.py,
  built from the same options, maps the cell's gait to itself and gives its losses;
- a cell whose failure is ``no_fixed_point`` for a stated physical reason;
- resume with another chunk size equals an uninterrupted in-memory run;
- ``refine_optimum`` with the default objective lands where a closed-form argument puts
  the optimum (the p1 = p2 identity makes e* constant, so PI is decided by mobility).
"""

import math
from concurrent.futures import Future

import numpy as np
import pytest
from conftest import independent_stride, model_leg

import segslip
from segslip import gaits
from segslip.sweep import OUTPUTS, SweepSpec, mobility_from, performance_index_array, refine_optimum, run_sweep

GAIT = {"speed": 1.6, "height": 1.05}


def _plain_mobility(l1, l2, phi0, l_min, integral, stance_time, ok, omega_at, units):
    """eq. 18 for one point, as written in docs/model.md (omega = l1 l2 |sin phi|)."""
    if not math.isfinite(l1):
        return math.nan
    if omega_at == "touchdown":
        omega = l1 * l2 * abs(math.sin(phi0))
    elif not ok:
        return math.nan
    elif omega_at == "stance_min":
        # worst configuration the stance passes through: scan l in [l_min, 1]
        omega = min(l1 * l2 * math.sqrt(max(0.0, 1.0 - ((l1 * l1 + l2 * l2 - l * l) / (2 * l1 * l2)) ** 2))
                    for l in np.linspace(l_min, 1.0, 401))
    else:
        omega = integral / stance_time
    return omega / ((l1 + l2) ** 2 / 4.0) if units == "reach" else omega


def test_mobility_and_index_arrays_equal_a_plain_loop():
    """Route: a per-point Python loop of eqs. 18-19 over constructed stored outputs
    (knee legs of every proportion, with failed points among them)."""
    rng = np.random.default_rng(3)
    n = 40
    ratio = rng.uniform(0.6, 1.6, n)
    phi0 = rng.uniform(math.radians(80), math.radians(150), n)
    l2 = 1.0 / np.sqrt(ratio**2 + 1.0 - 2.0 * ratio * np.cos(phi0))  # l(phi0) = 1 (docs/model.md "Legs")
    l1 = ratio * l2
    l_min = rng.uniform(0.75, 0.95, n)
    status = np.where(rng.uniform(size=n) < 0.2, 100, 0).astype(np.int16)
    data = {"thigh_length": l1, "shank_length": l2, "status": status, "min_leg_length": l_min,
            "stance_mobility_integral": rng.uniform(0.1, 0.3, n), "stance_time": rng.uniform(0.3, 0.6, n)}
    for omega_at in ("stance_min", "touchdown", "stance_mean"):
        for units in ("reach", "leg_length"):
            got = mobility_from(data, phi0, omega_at, units)
            want = [_plain_mobility(l1[i], l2[i], phi0[i], l_min[i], data["stance_mobility_integral"][i],
                                    data["stance_time"][i], status[i] == 0, omega_at, units) for i in range(n)]
            # the loop scans 401 lengths including both ends; omega is unimodal in l, so its
            # minimum is at an end, and the ends agree with the closed form to acos/sqrt
            # rounding at l = 1 (~1e-8 relative near phi0, where 1 - cos^2 loses digits)
            np.testing.assert_allclose(got, want, rtol=1e-7, equal_nan=True)
            cost = np.where(status == 0, rng.uniform(0.05, 0.4, n), np.nan)
            for w_e, w_omega, form in ((1.0, -1.0, "signed"), (2.0, -0.5, "signed"), (1.0, 1.0, "literal")):
                index = performance_index_array(cost, got, w_e, w_omega, form)
                usable = [i for i in range(n) if math.isfinite(cost[i]) and math.isfinite(got[i])]
                min_cost = min(cost[i] for i in usable)
                max_omega = max(got[i] for i in usable)
                plain = [w_omega * got[i] / max_omega + w_e * cost[i] / min_cost if i in usable else math.nan
                         for i in range(n)]
                np.testing.assert_allclose(index, plain, rtol=1e-14, equal_nan=True)


OPTION_CASES = {
    "knee-normalization": ("linear-knee", {"stiffness": 60.0, "p1": 0.6, "p2": 0.9, "normalization": "knee",
                                           "segment_ratio": 0.8}),
    "knee-damping": ("rotational-knee", {"stiffness": 20.0, "damping": "knee", "damping_ratio": 0.2,
                                         "segment_ratio": 1.2}),
    "ground": ("linear-knee", {"stiffness": 20.0, "p1": 0.3, "p2": 0.7, "ground_stiffness_ratio": 30.0,
                               "ground_damping_ratio": 0.2, "ground_storage": "returned"}),
}


def _leg_of(kind, values, knee_angle):
    common = {"damping_ratio": values.get("damping_ratio", 0.1), "normalization": values.get("normalization",
              "touchdown"), "damping": values.get("damping", "reflected")}
    if kind == "linear-knee":
        return segslip.LinearKneeLeg(values["stiffness"], values["segment_ratio"], knee_angle,
                                     attachment=(values["p1"], values["p2"]), **common)
    return segslip.RotationalKneeLeg(values["stiffness"], values["segment_ratio"], knee_angle, **common)


@pytest.mark.parametrize("case", OPTION_CASES)
def test_non_default_options_reach_every_cell(case):
    """Route: ``independent_stride`` built from the same options in the test maps each
    cell's gait (its touchdown angle) back to its apex and gives its losses and e*; had an
    option been dropped, the cell would hold another leg's gait and fail this."""
    kind, values = OPTION_CASES[case]
    values = {"segment_ratio": 1.0, **values}
    spec = SweepSpec.create(kind, fixed={**GAIT, **values}, axes={"knee_angle": [100.0, 115.0]})
    data = run_sweep(spec, None, workers=1, progress=False).dataset
    ground = segslip.Ground(values.get("ground_stiffness_ratio", 100.0), values.get("ground_damping_ratio", 0.5),
                            values.get("ground_storage", "lost"))
    for j, knee in enumerate(spec.axes[0].values):
        leg = _leg_of(kind, values, knee)
        if int(data.status[j]) == segslip.Status.LOSSES_EXCEED_ENERGY.code:
            # the store keeps no numbers for it: the independent route at the single call's gait must agree
            # that the losses exceed E = v^2/2 + h (the knee damper of this case at 115 deg does)
            gait = segslip.fixed_point(leg, ground=ground, **GAIT)
            model = independent_stride(leg, GAIT["height"], GAIT["speed"], gait.touchdown_angle_deg, ground)
            assert model["leg_loss"] + model["ground_loss"] > 0.5 * GAIT["speed"] ** 2 + GAIT["height"]
            continue
        assert int(data.status[j]) == 0
        model = independent_stride(leg, GAIT["height"], GAIT["speed"], float(data.touchdown_angle_deg[j]), ground)
        # a fixed point to |h' - h| <= 1e-12, re-integrated by scipy at 1e-12: 1e-9 margin
        assert model["apex_height"] == pytest.approx(GAIT["height"], abs=1e-9)
        assert model["apex_speed"] == pytest.approx(GAIT["speed"], abs=1e-9)
        # losses: loss_rtol 1e-9 of the core vs the quadrature
        assert float(data.cost_of_locomotion[j]) == pytest.approx(model["cost_of_locomotion"], rel=1e-7)
        assert float(data.ground_loss[j]) == pytest.approx(model["ground_loss"], rel=1e-7)
        assert float(data.min_leg_length[j]) == pytest.approx(model["min_leg_length"], abs=1e-9)
        assert float(data.peak_force[j]) == pytest.approx(model["peak_force"], rel=1e-8)
        m = model_leg(leg)
        assert float(data.thigh_length[j]) == pytest.approx(m.thigh, rel=1e-14)


def test_collapsing_rotational_knee_cell_has_no_fixed_point():
    """Route: docs/model.md's stated finding: a touchdown-normalised rotational knee leg at
    phi0 = 150 deg and r = 20 softens and collapses, so no running gait exists; the cell
    reports ``no_fixed_point`` with NaN numbers while its neighbour at 100 deg runs, and the
    single-point API names the reason the scan found."""
    spec = SweepSpec.create("rotational-knee", fixed={**GAIT, "stiffness": 20.0},
                            axes={"knee_angle": [100.0, 150.0]})
    data = run_sweep(spec, None, workers=1, progress=False).dataset
    assert int(data.status[0]) == 0
    assert segslip.Status.from_code(int(data.status[1])) is segslip.Status.NO_FIXED_POINT
    assert np.isnan(float(data.cost_of_locomotion[1])) and np.isnan(float(data.touchdown_angle_deg[1]))
    point = gaits.fixed_point(segslip.RotationalKneeLeg(20.0, 1.0, 150.0), **GAIT)
    assert point.status == "no_fixed_point"
    # the reason counts the failed strides of the scan by status (a non-trivial reason)
    assert any(name in point.reason for name in ("hip_hits_ground", "leg_folded", "liftoff_descending"))


class _InterruptedExecutor:
    """Runs the first ``good`` chunks; every later chunk fails as if the run was killed."""

    def __init__(self, good):
        self.good = good
        self.submitted = 0

    def submit(self, function, task):
        future = Future()
        self.submitted += 1
        if self.submitted <= self.good:
            future.set_result(function(task))
        else:
            future.set_exception(KeyboardInterrupt())
        return future


def test_resume_with_another_chunk_size_equals_an_uninterrupted_run(tmp_path):
    """Route: an uninterrupted in-memory run (other chunking, no store) is the reference;
    the interrupted store resumed with a different ``chunk_size`` keeps its own chunk
    shape, computes only the missing chunks, and ends bit-for-bit equal."""
    spec = SweepSpec.create("linear-knee", fixed={**GAIT, "p1": 0.3, "p2": 0.6},
                            axes={"segment_ratio": [0.7, 1.0, 1.4], "knee_angle": [95.0, 110.0, 125.0]})
    reference = run_sweep(spec, None, workers=1, chunk_size=9, progress=False).dataset
    out = tmp_path / "store.zarr"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, chunk_size=2, executor=_InterruptedExecutor(2), progress=False)
    resumed = run_sweep(spec, out, workers=1, chunk_size=5, resume=True, progress=False)
    assert resumed.chunks_skipped >= 1 and resumed.chunks_computed >= 1
    # the store keeps its chunks of 1 x 2 (3 x 2 = 6 blocks), not chunk_size 5's 1 x 3 (3 blocks)
    assert resumed.chunks_skipped + resumed.chunks_computed == 6
    for name in OUTPUTS:
        if name in ("iterations", "evaluations"):
            continue
        assert np.array_equal(resumed.dataset[name].values, reference[name].values, equal_nan=True), name


def test_refine_optimum_default_objective_finds_the_mobility_optimum():
    """Route: with p1 = p2 the knee leg is a straight leg of stiffness r whatever phi0
    (docs/model.md identity), so the gait, its deepest compression l_min and e* are the
    same in every cell and PI = -omega/max(omega) + 1: the optimum maximises the
    stance-minimum mobility min(sin phi0, sin phi_min) (reach units, lambda = 1), i.e.
    phi0 + phi_min = 180 deg with cos phi_min = 1 - 2 l_min^2 sin^2(phi0/2). l_min comes
    from the independent stride of a straight leg at its fixed point (brentq on the
    independent model), and the crossing from brentq in phi0."""
    from scipy.optimize import brentq

    spec = SweepSpec.create("linear-knee", fixed={**GAIT, "stiffness": 20.0, "p1": 0.5, "p2": 0.5,
                                                  "segment_ratio": 1.0},
                            axes={"knee_angle": [90.0, 100.0, 110.0, 120.0, 130.0]})
    data = run_sweep(spec, None, workers=1, progress=False).dataset
    found = refine_optimum(spec, data)  # default objective: the performance index
    assert found.objective == "performance_index"
    straight = segslip.StraightLeg(20.0, damping_ratio=0.1)
    guess = float(data.touchdown_angle_deg[0])

    def residual(angle):
        return independent_stride(straight, GAIT["height"], GAIT["speed"], angle)["apex_height"] - GAIT["height"]

    angle = brentq(residual, guess - 0.2, guess + 0.2, xtol=1e-12)
    l_min = independent_stride(straight, GAIT["height"], GAIT["speed"], angle)["min_leg_length"]

    def crossing(phi0_deg):
        half = math.radians(phi0_deg) / 2
        phi_min = math.degrees(math.acos(1 - 2 * l_min**2 * math.sin(half) ** 2))
        return phi0_deg + phi_min - 180.0

    best = brentq(crossing, 95.0, 125.0, xtol=1e-10)
    # Nelder-Mead stops at xatol = 1e-4 of the 40 deg axis (4e-3 deg) on a kink: 0.02 deg
    assert found.parameters["knee_angle"] == pytest.approx(best, abs=0.02)
    assert found.value <= found.grid_value
    assert found.on_boundary == []
