"""Batch and single calls against their compiled kernels, the route before them and scipy.

Run: ``.venv/bin/python benchmarks/bench_batch.py [--n 2000] [--scipy 3]``. Prints, for
the straight leg (docs/model.md defaults), in one process:

* ``segslip.strides`` per stride beside the serial kernel loop
  (``stance.stride_batch_serial``) and the scipy reference stride;
* ``segslip.fixed_point_grid`` gaits per second on a 2,000-point speed array and a
  2,000-point height array beside a loop of ``fixed_point`` calls, the thorough search
  (the route ``fixed_point`` took before the first-gait search), and scipy;
* single calls: ``stride()`` and ``stride(..., losses=False)`` beside their kernels,
  ``fixed_point()`` beside the thorough search and scipy.

Every figure is a best of repeats (the machine is shared); the ratio columns divide by
the reference named. Numba compile (or cache load) time is measured first and reported
on its own, outside every timed region.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import segslip
from segslip import gaits
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters


CLOCK = time.perf_counter  # --cpu-time: time.process_time (a loaded machine's queueing left out)


def best(function, repeats: int = 5) -> float:
    """Best time [s] of ``repeats`` calls on ``CLOCK``."""
    times = []
    for _ in range(repeats):
        start = CLOCK()
        function()
        times.append(CLOCK() - start)
    return min(times)


def per_call(function, calls: int, repeats: int = 5) -> float:
    """Best microseconds per call over ``repeats`` loops of ``calls`` calls."""
    return best(lambda: [function() for _ in range(calls)], repeats) / calls * 1e6


def compile_all(leg) -> float:
    start = time.perf_counter()
    segslip.strides(leg, height=1.05, speed=[1.6, 1.7], touchdown_angle=27.0)
    segslip.strides(leg, height=1.05, speed=[1.6, 1.7], touchdown_angle=27.0, parallel=False)
    gaits.fixed_point_grid(leg, speed=[1.6, 1.7], height=1.05)
    gaits.fixed_point_grid(leg, speed=[1.6, 1.7], height=1.05, parallel=False)
    segslip.fixed_point(leg, speed=1.6, height=1.05)
    gaits.search_fixed_points(leg, speed=1.6, height=1.05)
    segslip.stride(leg, 1.05, 1.6, 27.0)
    segslip.stride(leg, 1.05, 1.6, 27.0, losses=False)
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES)
    st.stride_batch_serial(p[None, :], np.array([1.05]), np.array([1.6]), np.array([0.47]), np.empty((1, st.N_OUT)))
    return time.perf_counter() - start


def bench_strides(leg, n: int, n_scipy: int) -> None:
    rng = np.random.default_rng(7)
    angles = rng.uniform(20.0, 30.0, n)
    heights = np.cos(np.radians(angles)) + rng.uniform(0.08, 0.2, n)
    speeds = rng.uniform(1.2, 2.0, n)
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES)
    params = np.ascontiguousarray(np.broadcast_to(p, (n, p.size)))
    out = np.empty((n, st.N_OUT))
    radians = np.radians(angles)
    kernel = best(lambda: st.stride_batch_serial(params, heights, speeds, radians, out)) / n * 1e6
    serial = best(lambda: segslip.strides(leg, height=heights, speed=speeds, touchdown_angle=angles,
                                          parallel=False)) / n * 1e6
    parallel = best(lambda: segslip.strides(leg, height=heights, speed=speeds, touchdown_angle=angles)) / n * 1e6
    scipy = per_call(lambda: segslip.stride(leg, 1.05, 1.6, 27.0, backend="scipy"), n_scipy, 2)
    print(f"strides, {n} apex states (us per stride):")
    print(f"  kernel loop (one core) {kernel:9.2f}")
    print(f"  strides(parallel=False) {serial:8.2f}   ratio to kernel {serial / kernel:5.2f}x")
    print(f"  strides() all cores    {parallel:9.2f}   ratio to kernel {parallel / kernel:5.2f}x")
    print(f"  scipy reference        {scipy:9.1f}   strides() is {scipy / parallel:6.0f}x faster")


def bench_grid(leg, n: int, n_scipy: int) -> None:
    arrays = {"speed": dict(speed=np.linspace(1.2, 2.4, n), height=1.05),
              "height": dict(speed=1.6, height=np.linspace(1.0, 1.15, n))}
    for name, request in arrays.items():
        parallel = best(lambda: gaits.fixed_point_grid(leg, **request), 3)
        serial = best(lambda: gaits.fixed_point_grid(leg, **request, parallel=False), 3)
        data = gaits.fixed_point_grid(leg, **request)
        points = [{k: float(np.broadcast_to(v, (n,))[i]) for k, v in request.items()} for i in range(0, n, n // 50)]
        loop = best(lambda: [segslip.fixed_point(leg, **pt) for pt in points], 3) / len(points)
        thorough = best(lambda: [gaits.search_fixed_points(leg, **pt).best for pt in points[:10]], 2) / 10
        scipy = best(lambda: [segslip.fixed_point(leg, **pt, backend="scipy") for pt in points[:n_scipy]], 1) / n_scipy
        ok = int((data.status == 0).sum())
        print(f"fixed_point_grid, {n}-point {name} array ({ok} gaits found), gaits per second:")
        print(f"  grid all cores {n / parallel:10.0f}   grid one core {n / serial:9.0f}")
        print(f"  fixed_point() loop {1 / loop:6.0f}   grid is {loop * n / parallel:5.1f}x faster")
        print(f"  thorough search loop (the route before) {1 / thorough:6.0f}   grid is {thorough * n / parallel:5.1f}x faster")
        print(f"  scipy route {1 / scipy:9.2f}   grid is {scipy * n / parallel:7.0f}x faster")


def bench_single(leg, n_scipy: int) -> None:
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES)
    q = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, losses=False)
    out = np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    angle = math.radians(27.0)
    calls = 400
    kernel = per_call(lambda: st.stride_kernel(p, 1.05, 1.6, angle, out, traj, 0), calls, 7)
    apex_kernel = per_call(lambda: st.stride_kernel(q, 1.05, 1.6, angle, out, traj, 0), calls, 7)
    single = per_call(lambda: segslip.stride(leg, 1.05, 1.6, 27.0), calls, 7)
    apex = per_call(lambda: segslip.stride(leg, 1.05, 1.6, 27.0, losses=False), calls, 7)
    scipy = per_call(lambda: segslip.stride(leg, 1.05, 1.6, 27.0, backend="scipy"), n_scipy, 2)
    print("single calls (us):")
    print(f"  stride()              {single:8.2f}   kernel {kernel:7.2f}   ratio {single / kernel:4.2f}x   "
          f"scipy {scipy:8.1f} ({scipy / single:4.0f}x slower)")
    print(f"  stride(losses=False)  {apex:8.2f}   kernel {apex_kernel:7.2f}   ratio {apex / apex_kernel:4.2f}x")
    fast = per_call(lambda: segslip.fixed_point(leg, speed=1.6, height=1.05), 100, 7)
    thorough = per_call(lambda: gaits.search_fixed_points(leg, speed=1.6, height=1.05).best, 20, 5)
    scipy_fp = per_call(lambda: segslip.fixed_point(leg, speed=1.6, height=1.05, backend="scipy"), 1, 2)
    print(f"  fixed_point()         {fast:8.1f}   thorough search (the route before) {thorough:8.1f} "
          f"({thorough / fast:4.1f}x slower)   scipy {scipy_fp:9.0f} ({scipy_fp / fast:5.0f}x slower)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000, help="points per batch")
    parser.add_argument("--scipy", type=int, default=3, help="calls of the scipy routes (slow)")
    parser.add_argument("--cpu-time", action="store_true",
                        help="time on the process CPU clock (for a shared, loaded machine; parallel rates "
                             "then count CPU seconds of all threads)")
    args = parser.parse_args()
    global CLOCK
    if args.cpu_time:
        CLOCK = time.process_time
    leg = segslip.StraightLeg(20.0)
    print(f"segslip {segslip.__version__}, {leg}; clock {CLOCK.__name__}")
    print(f"numba compile / cache load: {compile_all(leg):.2f} s (outside every timed region)")
    bench_single(leg, args.scipy)
    bench_strides(leg, args.n, args.scipy)
    bench_grid(leg, args.n, args.scipy)


if __name__ == "__main__":
    main()
