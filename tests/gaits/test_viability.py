"""Viability kernels (``segslip.viability``, docs/model.md "Viability").

Independent routes, none of them the function's own code:

* each cell against the public ``segslip.stride`` at that apex and angle (the apex map
  alone, ``losses=False``): status and next height, bit for bit; on small grids every
  cell, by a loop of ``stride`` calls, with the kernel from the test's own iteration;
* the kernel against the viability operator written here in plain numpy (neighbours by
  comparisons, not ``searchsorted``): a fixed point of it, and the largest one (the
  test's own iteration from every non-failed pair reaches the same set);
* a stable gait from ``segslip.fixed_point`` lies in the kernel at its own energy;
* physics: the lossless map keeps the energy; the damper and the ground do not act on
  the map; the p1 = p2 linear knee is its straight twin (docs/model.md "Legs");
* bad input is a ValueError naming the parameter and its valid range.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import segslip
from segslip import gaits

ENERGY = 1.05 + 0.5 * 1.6 ** 2  # the default gait's

LEGS = {
    "straight": segslip.StraightLeg(20.0),
    "linear-knee": segslip.LinearKneeLeg(20.0),
    "linear-knee/knee": segslip.LinearKneeLeg(20.0, normalization="knee"),
    "rotational-knee": segslip.RotationalKneeLeg(20.0),
    "rotational-knee/knee": segslip.RotationalKneeLeg(2.0, normalization="knee"),
}


@pytest.fixture(scope="module")
def default_straight():
    return segslip.viability(LEGS["straight"], energy=ENERGY)


def operator(heights, next_height, failed, viable):
    """The viability operator, written apart from the package: a pair stays viable when
    it does not fail and both grid heights around its next height (one, on a grid
    height) are viable heights; outside the grid it is not viable."""
    state = viable.any(axis=1)
    result = np.zeros_like(viable)
    for i, j in zip(*np.nonzero(~failed)):
        h = next_height[i, j]
        if not heights[0] <= h <= heights[-1]:
            continue
        below = heights[heights <= h]
        above = heights[heights >= h]
        lower = int(np.flatnonzero(heights == below[-1])[0])
        upper = int(np.flatnonzero(heights == above[0])[0])
        result[i, j] = state[lower] and state[upper]
    return result


def kernel_by_iteration(heights, next_height, failed):
    """The largest fixed point of ``operator``: iterate from every non-failed pair."""
    viable = ~failed
    while True:
        kept = operator(heights, next_height, failed, viable)
        if np.array_equal(kept, viable):
            return viable
        viable = kept


def apex_speed(energy, height):
    return math.sqrt(max(2.0 * (energy - height), 0.0))


def test_dataset_layout(default_straight):
    data = default_straight
    assert data.sizes == {"height": 180, "touchdown_angle": 161}
    assert data.touchdown_angle.values[0] == -10.0 and data.touchdown_angle.values[-1] == 70.0
    assert np.allclose(np.diff(data.touchdown_angle.values), 0.5)
    # heights over the feasible range: from the lowest touchdown height, cos 70 deg, to E
    assert data.height.values[0] == pytest.approx(math.cos(math.radians(70.0)), rel=1e-15)
    assert data.height.values[-1] == ENERGY
    for name in ("status", "next_height", "next_speed", "failed", "viable"):
        assert data[name].dims == ("height", "touchdown_angle"), name
    assert data.viable_height.dims == data.measure.dims == ("height",)
    assert "status_table" in data.status.attrs
    assert data.attrs["energy"] == ENERGY and data.attrs["map"] == "apex map (losses=False)"
    assert '"kind": "straight"' in data.attrs["leg"]


def test_cells_equal_stride(default_straight):
    """(a) A sample of cells, every status among them: the status and the next apex equal
    ``segslip.stride``'s apex map there, bit for bit; the full stride (with the losses,
    the hip held at a tenth of the tolerance) agrees to its tolerance."""
    data = default_straight
    rng = np.random.default_rng(24)
    status = data.status.values
    cells = [tuple(rng.choice(np.argwhere(status == code))) for code in np.unique(status)]
    cells += [tuple(c) for c in rng.integers(0, (180, 161), size=(40, 2))]
    cells += [(i, j) for i in (0, 90, 179) for j in (0, 20, 160)]  # the grid's edges, negative angles
    leg = LEGS["straight"]
    for i, j in cells:
        height = float(data.height[i])
        angle = float(data.touchdown_angle[j])
        speed = apex_speed(ENERGY, height)
        assert float(data.speed[i]) == speed
        single = segslip.stride(leg, height, speed, angle, losses=False)
        assert segslip.Status.from_code(int(status[i, j])).value == single.status, (height, angle)
        assert bool(data.failed[i, j]) == (not single.ok)
        if single.ok:
            assert float(data.next_height[i, j]) == single.apex_height
            assert float(data.next_speed[i, j]) == single.apex_speed
            full = segslip.stride(leg, height, speed, angle)
            if full.status == "ok":
                assert full.apex_height == pytest.approx(single.apex_height, abs=1e-8)
        else:
            assert math.isnan(float(data.next_height[i, j]))


@pytest.mark.parametrize("kind", list(LEGS))
def test_every_cell_by_a_loop_of_strides(kind):
    """Every leg kind and both normalisations, on a small grid: a loop of public
    ``stride`` calls and the test's own iteration give the map, the failures and the
    kernel cell for cell."""
    leg = LEGS[kind]
    heights = np.linspace(0.6, ENERGY, 13)
    angles = np.linspace(-8.0, 64.0, 10)
    data = segslip.viability(leg, energy=ENERGY, heights=heights, touchdown_angles=angles)
    codes = np.empty((13, 10), dtype=int)
    next_height = np.full((13, 10), np.nan)
    for i, height in enumerate(heights):
        for j, angle in enumerate(angles):
            single = segslip.stride(leg, float(height), apex_speed(ENERGY, float(height)), float(angle), losses=False)
            codes[i, j] = segslip.Status.from_name(single.status).code
            if single.ok:
                next_height[i, j] = single.apex_height
    assert np.array_equal(data.status.values, codes)
    assert np.array_equal(data.next_height.values, next_height, equal_nan=True)
    failed = codes != 0
    assert np.array_equal(data.failed.values, failed)
    viable = kernel_by_iteration(heights, next_height, failed)
    assert np.array_equal(data.viable.values, viable)
    assert np.array_equal(data.viable_height.values, viable.any(axis=1))
    assert np.array_equal(data.measure.values, viable.sum(axis=1) / angles.size)


@pytest.mark.parametrize("kind", ["straight", "linear-knee", "rotational-knee"])
def test_kernel_is_the_largest_fixed_point_of_the_operator(kind):
    """(b) On the default grid (E = 3.5, where the iteration removes pairs): the kernel is
    a fixed point of the operator written here, and the largest one."""
    data = segslip.viability(LEGS[kind], energy=3.5)
    heights = data.height.values
    next_height = data.next_height.values
    failed = data.failed.values
    viable = data.viable.values
    assert np.array_equal(operator(heights, next_height, failed, viable), viable)
    assert np.array_equal(kernel_by_iteration(heights, next_height, failed), viable)
    assert np.array_equal(data.viable_height.values, viable.any(axis=1))
    assert np.array_equal(data.measure.values, viable.mean(axis=1))
    assert not np.any(viable & failed)


def test_operator_rule_on_a_hand_example():
    """The conservative rule on a map small enough to follow by hand, heights 0, 1, 2:
    state 0 goes to 0.5 (between 0 and 1); state 1 to 2.5 (outside the grid) or fails;
    state 2 to itself or to 1.5. State 1 is not viable, so neither is 0, nor 2 -> 1.5;
    2 -> 2 is. Then the same map with 1 -> 1: everything but the outside pair is viable."""
    heights = np.array([0.0, 1.0, 2.0])
    next_height = np.array([[0.5, np.nan], [2.5, np.nan], [2.0, 1.5]])
    failed = np.isnan(next_height)
    viable, sweeps = gaits.viability_kernel(heights, next_height, failed)
    assert viable.tolist() == [[False, False], [False, False], [True, False]] and sweeps == 2
    assert np.array_equal(kernel_by_iteration(heights, next_height, failed), viable)
    next_height[1, 1] = 1.0
    failed = np.isnan(next_height)
    viable, _ = gaits.viability_kernel(heights, next_height, failed)
    assert viable.tolist() == [[True, False], [False, True], [True, True]]
    assert np.array_equal(kernel_by_iteration(heights, next_height, failed), viable)


@pytest.mark.parametrize("kind,speed,height", [("straight", 2.0, 1.05), ("linear-knee", 1.6, 1.05),
                                               ("rotational-knee", 2.0, 1.05)])
def test_stable_gait_lies_in_the_kernel(kind, speed, height):
    """(c) A self-stable gait's apex, at its own energy and angle, is a viable pair with a
    positive measure (the grid holds the gait's height and angle)."""
    leg = LEGS[kind]
    gait = segslip.fixed_point(leg, speed=speed, height=height)
    assert gait.ok and abs(gait.eigenvalue) < 1.0
    energy = gait.apex_height + 0.5 * gait.apex_speed ** 2
    heights = np.sort(np.append(np.linspace(0.5, energy, 120), gait.apex_height))
    angles = np.sort(np.append(np.linspace(-10.0, 70.0, 81), gait.touchdown_angle_deg))
    data = segslip.viability(leg, energy=energy, heights=heights, touchdown_angles=angles)
    i = int(np.flatnonzero(heights == gait.apex_height)[0])
    j = int(np.flatnonzero(angles == gait.touchdown_angle_deg)[0])
    assert abs(float(data.next_height[i, j]) - gait.apex_height) < 1e-9
    assert bool(data.viable[i, j]) and bool(data.viable_height[i]) and float(data.measure[i]) > 0.0


def test_speed_and_height_give_their_energy():
    leg = LEGS["straight"]
    by_energy = segslip.viability(leg, energy=ENERGY, heights=20, touchdown_angles=15)
    by_apex = segslip.viability(leg, speed=1.6, height=1.05, heights=20, touchdown_angles=15)
    assert by_apex.attrs["energy"] == ENERGY
    assert np.array_equal(by_apex.viable.values, by_energy.viable.values)
    assert np.array_equal(by_apex.next_height.values, by_energy.next_height.values, equal_nan=True)


@pytest.mark.parametrize("kind", ["straight", "linear-knee", "rotational-knee"])
def test_lossless_map_keeps_the_energy(kind, default_straight):
    """(d) The passive map conserves E = h + v^2/2: every completed stride's next apex is
    on the energy level, to the integrator's tolerance."""
    data = default_straight if kind == "straight" else segslip.viability(LEGS[kind], energy=ENERGY)
    ok = ~data.failed.values
    energy = data.next_height.values[ok] + 0.5 * data.next_speed.values[ok] ** 2
    assert ok.sum() > 1000
    assert np.max(np.abs(energy - ENERGY)) < 1e-9


def test_dampers_and_ground_do_not_act_on_the_map(default_straight):
    """The damper and the ground measure losses along the passive motion (docs/model.md
    "Dampers", "Ground"): the map, and so the kernel, is the same bit for bit."""
    other = segslip.viability(segslip.StraightLeg(20.0, damping_ratio=0.3), energy=ENERGY,
                              ground=segslip.Ground(stiffness_ratio=5.0, damping_ratio=1.0))
    assert np.array_equal(other.next_height.values, default_straight.next_height.values, equal_nan=True)
    assert np.array_equal(other.viable.values, default_straight.viable.values)
    assert json.loads(other.attrs["ground"])["stiffness_ratio"] == 5.0


def test_equal_attachments_make_the_straight_twin(default_straight):
    """p1 = p2 makes the linear knee a straight spring of the same touchdown stiffness
    (docs/model.md "Legs"): the same statuses and kernel, next heights to the tolerance."""
    twin = segslip.viability(segslip.LinearKneeLeg(20.0, 0.8, 120.0, attachment=(0.5, 0.5)), energy=ENERGY)
    assert np.array_equal(twin.status.values, default_straight.status.values)
    assert np.array_equal(twin.viable.values, default_straight.viable.values)
    assert np.nanmax(np.abs(twin.next_height.values - default_straight.next_height.values)) < 1e-9


def test_a_failure_is_a_status_never_a_bare_nan(default_straight):
    data = default_straight
    status = data.status.values
    assert np.array_equal(np.isnan(data.next_height.values), status != 0)
    assert np.array_equal(data.failed.values, status != 0)
    names = set(segslip.Status.table())
    assert set(np.unique(status).tolist()) <= names
    # negative angles fail with a status where they fail, and complete elsewhere
    negative = data.touchdown_angle.values < 0.0
    assert (status[:, negative] == 0).any() and (status[:, negative] == 5).any()


@pytest.mark.parametrize("kwargs,message", [
    (dict(energy=-1.0), r"energy must be > 0"),
    (dict(energy=math.nan), r"energy must be finite"),
    (dict(energy=0.2), r"energy must exceed the lowest touchdown height .*valid range: \(0.34202, inf\)"),
    (dict(), r"give energy, or an apex speed with its height"),
    (dict(speed=1.6), r"got speed alone"),
    (dict(energy=2.0, speed=1.0, height=1.0), r"not both"),
    (dict(energy=2.0, heights=[]), r"heights must be a non-empty 1-D array"),
    (dict(energy=2.0, touchdown_angles=[]), r"touchdown_angles must be a non-empty 1-D array"),
    (dict(energy=2.0, heights=[1.0, 0.9]), r"heights must be strictly increasing, got heights\[0\] = 1.0"),
    (dict(energy=2.0, heights=[1.0, 1.0]), r"heights must be strictly increasing"),
    (dict(energy=2.0, touchdown_angles=[30.0, 10.0]), r"touchdown_angles must be strictly increasing"),
    (dict(energy=2.0, heights=[1.0, 2.5]), r"heights\[1\] must be in \(0, 2\]"),
    (dict(energy=2.0, heights=[0.0, 1.0]), r"heights\[0\] must be in \(0, 2\]"),
    (dict(energy=2.0, heights=[1.0, math.nan]), r"heights\[1\] must be finite"),
    (dict(energy=2.0, touchdown_angles=[-95.0, 10.0]), r"touchdown_angles\[0\] must be in \(-90, 90\)"),
    (dict(energy=2.0, touchdown_angles=[10.0, 90.0]), r"touchdown_angles\[1\] must be in \(-90, 90\)"),
    (dict(energy=2.0, heights=0), r"heights must be an integer in \[1, 10000000\]"),
    (dict(energy=2.0, heights=[[1.0, 1.5]]), r"heights must be a non-empty 1-D array"),
    (dict(energy=2.0, heights="many"), r"heights must be a real number or an array"),
    (dict(energy=2.0, heights=100_000, touchdown_angles=100_000), r"at most 10,000,000 cells, got 100,000 x 100,000"),
    (dict(energy=2.0, tolerances="tight"), r"tolerances must be a segslip.Tolerances"),
])
def test_bad_input_is_refused_by_name(kwargs, message):
    """(e) One clear line naming the parameter and the valid range; a 10^5 x 10^5 grid is
    refused before any memory is sized by it."""
    with pytest.raises(ValueError, match=message):
        segslip.viability(LEGS["straight"], **kwargs)


def test_bad_leg_and_ground_are_refused():
    with pytest.raises(ValueError, match="leg must be a"):
        segslip.viability("straight", energy=2.0)
    with pytest.raises(ValueError, match="ground must be a segslip.Ground"):
        segslip.viability(LEGS["straight"], energy=2.0, ground=100.0)


def test_serial_equals_parallel():
    leg = LEGS["rotational-knee"]
    parallel = segslip.viability(leg, energy=ENERGY, heights=30, touchdown_angles=21)
    serial = segslip.viability(leg, energy=ENERGY, heights=30, touchdown_angles=21, parallel=False)
    assert np.array_equal(parallel.next_height.values, serial.next_height.values, equal_nan=True)
    assert np.array_equal(parallel.status.values, serial.status.values)


def test_the_model_page_states_the_rule():
    from pathlib import Path

    page = " ".join((Path(__file__).resolve().parents[2] / "docs" / "model.md").read_text().split())
    for text in ("## Viability", "The **conservative rule** decides a next height",
                 "it counts as viable only when both", "A next height outside \\([h_1, h_n]\\) is not viable"):
        assert text in page, text
