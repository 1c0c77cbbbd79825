"""Fixed points per second: the compiled batch solver vs the scipy route, same requests.

Requests: apex (speed, height) pairs of running gaits, solve the touchdown angle (docs/model.md
"Return map and fixed points"). The compiled route is ``segslip.gaits.fixed_point_batch``
(one core: ``parallel=False``; and all cores); the scipy route is
``segslip.gaits.fixed_point(..., backend="scipy")`` (scipy strides, brentq) on a subset
of the same requests; single ``fixed_point()`` calls beside the thorough search (the route
``fixed_point`` took before its first-gait search). Numba compile time (or the cache
load) is reported on its own.

    python benchmarks/bench_fixedpoint.py [--n 400] [--scipy 6]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from segslip import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg
from segslip import gaits
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters


def requests(n: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    speeds = rng.uniform(1.2, 2.4, n)
    heights = rng.uniform(1.0, 1.15, n)
    return speeds, heights


def packed(leg, n: int) -> np.ndarray:
    p = core_parameters(leg, Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    return np.ascontiguousarray(np.broadcast_to(p, (n, p.size)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400, help="requests for the compiled solver")
    parser.add_argument("--scipy", type=int, default=6, help="requests for the scipy route (slow)")
    args = parser.parse_args()

    legs = {
        "straight": StraightLeg(20.0),
        "linear-knee": LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6)),
        "rotational-knee": RotationalKneeLeg(20.0, 0.8, 100.0),
    }
    speeds, heights = requests(args.n)

    start = time.perf_counter()
    p1 = packed(legs["straight"], 1)
    gaits.fixed_point_batch(p1, speeds[:1], heights[:1], parallel=False)
    gaits.fixed_point_batch(p1, speeds[:1], heights[:1], parallel=True)
    gaits.fixed_point(legs["straight"], speed=1.6, height=1.05)
    gaits.search_fixed_points(legs["straight"], speed=1.6, height=1.05)
    print(f"numba compile / cache load: {time.perf_counter() - start:.2f} s (not in the rates below)")

    rates = {}
    for name, leg in legs.items():
        params = packed(leg, args.n)
        t_serial = t_parallel = math.inf
        for _ in range(3):  # best of three: the machine is shared
            t0 = time.perf_counter()
            serial = gaits.fixed_point_batch(params, speeds, heights, parallel=False)
            t_serial = min(t_serial, time.perf_counter() - t0)
            t0 = time.perf_counter()
            gaits.fixed_point_batch(params, speeds, heights, parallel=True)
            t_parallel = min(t_parallel, time.perf_counter() - t0)
        ok = serial["status"] == 0
        rates[name] = args.n / t_serial
        print(f"{name:16s} compiled: {args.n / t_serial:9.0f} fixed points/s on one core, "
              f"{args.n / t_parallel:9.0f}/s all cores; {ok.mean():.0%} found; "
              f"strides per fixed point {serial['evaluations'].mean():.1f} "
              f"(Newton {serial['iterations'][ok].mean():.1f}); max residual {serial['residual'][ok].max():.1e}")

    # single calls: fixed_point() (first-gait search) beside the thorough search (the route
    # fixed_point took before) and the scipy route, same requests (straight leg)
    leg = legs["straight"]
    k = min(50, args.n)
    t_fast = t_thorough = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        fast = [gaits.fixed_point(leg, speed=float(speeds[i]), height=float(heights[i])) for i in range(k)]
        t_fast = min(t_fast, time.perf_counter() - t0)
        t0 = time.perf_counter()
        thorough = [gaits.search_fixed_points(leg, speed=float(speeds[i]), height=float(heights[i])).best
                    for i in range(k)]
        t_thorough = min(t_thorough, time.perf_counter() - t0)
    same = sum(a.ok == b.ok and (not a.ok or abs(a.touchdown_angle_deg - b.touchdown_angle_deg) < 1e-9)
               for a, b in zip(fast, thorough))
    print(f"straight         fixed_point(): {t_fast / k * 1e3:7.3f} ms per call; thorough search "
          f"{t_thorough / k * 1e3:7.3f} ms (ratio {t_thorough / t_fast:4.1f}x); same root in {same} of {k}")
    single_rate = k / t_fast

    # the scipy route on the first requests of the same set (straight leg)
    leg = legs["straight"]
    m = min(args.scipy, args.n)
    t0 = time.perf_counter()
    reference = [gaits.fixed_point(leg, speed=float(speeds[i]), height=float(heights[i]), backend="scipy")
                 for i in range(m)]
    t_scipy = time.perf_counter() - t0
    scipy_rate = m / t_scipy
    compiled = gaits.fixed_point_batch(packed(leg, m), speeds[:m], heights[:m], parallel=False)
    worst = max(abs(math.degrees(compiled["touchdown_angle"][i]) - point.touchdown_angle_deg)
                for i, point in enumerate(reference) if point.ok)
    print(f"straight         scipy route: {scipy_rate:9.2f} fixed points/s ({m} requests); "
          f"largest angle difference to the compiled solver {worst:.1e} deg")
    print(f"ratio compiled (one core) / scipy, straight leg: {rates['straight'] / scipy_rate:.0f}x")
    print(f"ratio fixed_point() / scipy, straight leg: {single_rate / scipy_rate:.0f}x")
    for name in ("linear-knee", "rotational-knee"):
        print(f"knee leg cost relative to straight ({name}): {rates['straight'] / rates[name]:.2f}x slower")


if __name__ == "__main__":
    main()
