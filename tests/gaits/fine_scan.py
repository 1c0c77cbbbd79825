"""An exhaustive fine scan for the first gait, independent of the package's search: the
check of decision 3 of issue 30 (the first root is the smallest touchdown angle with a
periodic gait), used by ``test_first_root_fine_scan.py`` (1,000 designs) and
``benchmarks/bench_first_root_scan.py`` (10,000).

The route shares only the stride with the package (``drivers.stride_rows_*``: the model
itself, at the leg's own tolerances with its loss integrals, as the stride
``fixed_point`` accepts; without the variational equations, which change no step) and
none of its root finding: the touchdown angle on an even grid of ``STEP_DEG`` over the
feasible range, the next apex height minus the apex height at each grid point; every
failure boundary between a completing and a failing grid point bisected
``BOUNDARY_HALVINGS`` times for a root beside it; the first bracket (a sign change)
converged by ``scipy.optimize.brentq``. No loose stride anywhere: at the package's scan
tolerances the residual is off by up to 3e-4 and a few strides in 10^4 change status
beside a failure boundary, which is what the package's search must get right. With a
package root given the scan stops two grid steps above it (only the range below it
decides whether it is the first).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from segslip._core import drivers
from segslip._core import fixedpoint as fpc
from segslip._core import legforce as core
from segslip._core import stance as st

STEP_DEG = 0.01
BOUNDARY_HALVINGS = 40  # 0.01 deg / 2^40 ~ 1e-14 deg: as deep as a double resolves the angle


def _plain(p: np.ndarray) -> np.ndarray:
    """The leg at its own tolerances without the variational equations (the same residual)."""
    q = p.copy()
    q[core.P_SENSITIVITY] = 0.0
    return q


def _residuals(p, height, speed, angles):
    """(codes, h' - h) of strides at ``angles`` [rad], rows in parallel."""
    n = angles.size
    out = np.empty((n, st.N_OUT))
    drivers.stride_rows_parallel(p[None, :], np.full(n, height), np.full(n, speed), np.ascontiguousarray(angles), out)
    codes = out[:, st.O_STATUS].astype(np.int64)
    return codes, out[:, st.O_APEX_HEIGHT] - height


_OUT = np.empty((1, st.N_OUT))


def _one(p, height, speed, angle):
    """(code, h' - h) of one stride (on this thread: no thread start per stride)."""
    drivers.stride_rows_serial(p[None, :], np.array([height]), np.array([speed]), np.array([angle]), _OUT)
    return int(_OUT[0, st.O_STATUS]), float(_OUT[0, st.O_APEX_HEIGHT] - height)


def first_root(p_sensitive: np.ndarray, height: float, speed: float, stop: float | None = None):
    """The smallest touchdown angle [rad] with h' = h at apex (``height``, ``speed``) by
    the fine scan, or None; ``stop`` [rad]: scan no further than two grid steps beyond it.

    Returns
    -------
    tuple
        (root or None, grid points scanned, the completing window around the root: the
        first and last completing grid points of its run, or None).
    """
    full = _plain(p_sensitive)
    lower, upper = fpc.angle_range(height)
    step = math.radians(STEP_DEG)
    top = upper if stop is None else min(upper, stop + 2.0 * step)
    n = int(math.floor((top - lower) / step)) + 2
    xs = np.minimum(lower + step * np.arange(n), upper)
    codes, rs = _residuals(full, height, speed, xs)
    ok = codes == st.OK
    negative = rs < 0.0
    change = ok[:-1] & ok[1:] & (negative[:-1] != negative[1:])  # a sign change in (i, i + 1)
    edge = ok[:-1] != ok[1:]  # a failure boundary in (i, i + 1)
    for i in np.flatnonzero(change | edge).tolist():
        if change[i]:
            root = _converge(full, height, speed, xs[i], rs[i], xs[i + 1], rs[i + 1])
            if root is not None:
                return root, n, _window(xs, ok, i)
        else:
            k_ok, k_bad = (i, i + 1) if ok[i] else (i + 1, i)
            x_ok, r_ok, x_bad = xs[k_ok], rs[k_ok], xs[k_bad]
            x_edge, r_edge = x_ok, r_ok
            for _ in range(BOUNDARY_HALVINGS):
                xm = 0.5 * (x_edge + x_bad)
                code, rm = _one(full, height, speed, xm)
                if code == st.OK:
                    x_edge, r_edge = xm, rm
                    if (rm < 0.0) != (r_ok < 0.0):
                        break
                else:
                    x_bad = xm
            if x_edge != x_ok and (r_edge < 0.0) != (r_ok < 0.0):
                lo, hi = (x_ok, x_edge) if x_ok < x_edge else (x_edge, x_ok)
                r_lo, r_hi = (r_ok, r_edge) if x_ok < x_edge else (r_edge, r_ok)
                root = _converge(full, height, speed, lo, r_lo, hi, r_hi)
                if root is not None:
                    return root, n, _window(xs, ok, i)
    return None, n, None


def _window(xs, ok, i):
    """The run of completing grid points through interval (i, i + 1): (first, last) [rad]."""
    j0 = i if ok[i] else i + 1
    j1 = j0
    while j0 > 0 and ok[j0 - 1]:
        j0 -= 1
    while j1 + 1 < len(ok) and ok[j1 + 1]:
        j1 += 1
    return float(xs[j0]), float(xs[j1])


def unseen_window(p_sensitive, height: float, speed: float, window, scan_points: int = 181) -> bool:
    """Whether no point of the thorough search's grid (``scan_points`` over the feasible
    range, as ``search_fixed_points`` lays it out) completes within one fine step of the
    completing ``window`` (first, last) [rad]: a gait there is one the package's scans
    cannot see (a failure on both grid neighbours, no boundary to probe: docs/model.md
    "The first gait")."""
    lower, upper = fpc.angle_range(height)
    grid = lower + (upper - lower) * np.arange(scan_points) / (scan_points - 1)
    step = math.radians(STEP_DEG)
    inside = grid[(grid >= window[0] - step) & (grid <= window[1] + step)]
    if inside.size == 0:
        return True
    codes, _ = _residuals(_plain(p_sensitive), height, speed, inside)
    return bool(np.all(codes != st.OK))

def _converge(full, height, speed, lo, r_lo, hi, r_hi):
    """brentq on the residual in [lo, hi] (ends of opposite signs); None when a stride
    inside fails."""
    if r_lo == 0.0:
        return lo
    if r_hi == 0.0:
        return hi

    def residual(x):
        code, r = _one(full, height, speed, x)
        if code != st.OK:
            raise _Failed
        return r

    try:
        return brentq(residual, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    except _Failed:
        return None


class _Failed(Exception):
    """A stride inside a bracket failed: brentq cannot go on."""


def drawn_designs(n: int, seed: int):
    """``n`` (leg, speed, height) drawn across the three legs: r 8-40, lambda 0.5-2
    (log-uniform), phi0 70-160 deg (rotational knees to 150), spring attachments 0.1-1,
    damping ratio 0-0.2, apex speed 0.8-3 and height 0.95-1.2 (running gaits and their
    failure boundaries)."""
    import segslip

    rng = np.random.default_rng(seed)
    designs = []
    for k in range(n):
        kind = ("straight", "linear-knee", "rotational-knee")[k % 3]
        stiffness = float(rng.uniform(8.0, 40.0))
        ratio = float(np.exp(rng.uniform(math.log(0.5), math.log(2.0))))
        zeta = float(rng.uniform(0.0, 0.2))
        if kind == "straight":
            leg = segslip.StraightLeg(stiffness, damping_ratio=zeta)
        elif kind == "linear-knee":
            p1, p2 = (float(v) for v in rng.uniform(0.1, 1.0, 2))
            if abs(p1 - p2) < 0.02:  # p1 = p2 is a straight spring (docs/model.md)
                p2 = min(1.0, p1 + 0.05)
            leg = segslip.LinearKneeLeg(stiffness, ratio, float(rng.uniform(70.0, 160.0)), attachment=(p1, p2),
                                        damping_ratio=zeta)
        else:
            leg = segslip.RotationalKneeLeg(stiffness, ratio, float(rng.uniform(70.0, 150.0)), damping_ratio=zeta)
        designs.append((leg, float(rng.uniform(0.8, 3.0)), float(rng.uniform(0.95, 1.2))))
    return designs


def compare(designs, same_root_deg: float):
    """The package's first gait (``fixed_point_batch``, the route of ``fixed_point``; a
    root it reports ``not_converged`` counts as none) against the fine scan on each design.

    Returns
    -------
    dict
        ``n``, ``gaits`` (designs with the same root both ways), ``none`` (neither has
        one), ``disagreements`` (list of (index, package root [deg] or None, scan root
        [deg] or None)), ``points`` (fine-scan grid points), ``outcomes`` (per design:
        ``gait``, ``none``, ``unseen`` or ``disagree``), ``unseen`` (as
        ``disagreements``: a smaller root the package missed in a completing window no
        point of its 181-point grid falls in, ``unseen_window``).
    """
    import segslip
    from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

    ground = segslip.Ground()
    params = np.array([core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=True) for leg, _, _ in designs])
    speeds = np.array([s for _, s, _ in designs])
    heights = np.array([h for _, _, h in designs])
    found = segslip.fixed_point_batch(params, speeds, heights)
    disagreements, unseen, outcomes, points = [], [], [], 0
    for i in range(len(designs)):
        x = found["touchdown_angle"][i]
        # a root the package reports not_converged is no gait it claims (|h' - h| above the bound)
        package = float(x) if math.isfinite(x) and found["status"][i] != fpc.NOT_CONVERGED else None
        scan, n, window = first_root(params[i], heights[i], speeds[i], stop=package)
        points += n
        if package is None and scan is None:
            outcomes.append("none")
        elif package is not None and scan is not None and abs(math.degrees(package - scan)) <= same_root_deg:
            outcomes.append("gait")
        elif (scan is not None and (package is None or scan < package)
              and unseen_window(params[i], heights[i], speeds[i], window)):
            # a gait below the package's, in a window of completing strides no grid point
            # of the package's scans falls in (the known limit, docs/model.md "The first gait")
            outcomes.append("unseen")
            unseen.append((i, None if package is None else math.degrees(package), math.degrees(scan)))
        else:
            outcomes.append("disagree")
            disagreements.append((i, None if package is None else math.degrees(package),
                                  None if scan is None else math.degrees(scan)))
    return {"n": len(designs), "gaits": outcomes.count("gait"), "none": outcomes.count("none"),
            "disagreements": disagreements, "unseen": unseen, "points": points, "outcomes": outcomes}
