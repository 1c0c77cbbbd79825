"""The two routes of a default ``stride()`` call, side by side in one process.

Run: ``.venv/bin/python benchmarks/bench_stride_routes.py [--strides N] [--rounds R]``.

``stride(leg, height, speed, angle)`` with every option at its default may take a route
of its own (remembered designs and records); ``stride(..., tolerances=Tolerances())``
asks for the same stride through the general route (the same kernel call, the same
record). Both are timed over the same strides, in interleaved rounds (the best of each
kept; CPU time of this thread, ``time.thread_time``, after a full garbage collection),
with ``losses=True`` and ``losses=False``, per leg kind; the kernel alone is timed too.
Printed: microseconds per call of each route, the difference, and the difference as a
fraction of the general route's call. The two routes' records are checked equal.
"""

from __future__ import annotations

import argparse
import gc
import math
import time

import numpy as np

import segslip
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, Tolerances, core_parameters

CLOCK = time.thread_time

LEGS = {
    "straight": segslip.StraightLeg(20.0, damping_ratio=0.1),
    "linear-knee": segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
    "rotational-knee": segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1),
}


def _requests(n: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    angles = rng.uniform(20.0, 30.0, n)
    heights = np.cos(np.radians(angles)) + rng.uniform(0.08, 0.2, n)
    speeds = rng.uniform(1.2, 2.0, n)
    return heights.tolist(), speeds.tolist(), angles.tolist()


def _time_calls(leg, ground, heights, speeds, angles, **options) -> tuple[float, list]:
    gc.collect()
    start = CLOCK()
    results = [segslip.stride(leg, h, v, a, ground, **options) for h, v, a in zip(heights, speeds, angles)]
    return (CLOCK() - start) / len(heights) * 1e6, results


def _time_kernel(p, heights, speeds, angles) -> float:
    n = len(heights)
    params = np.tile(p, (n, 1))
    out = np.empty((n, st.N_OUT))
    h, v, a = np.array(heights), np.array(speeds), np.radians(angles)
    st.stride_batch_serial(params[:2], h[:2], v[:2], a[:2], out[:2])
    start = CLOCK()
    st.stride_batch_serial(params, h, v, a, out)
    return (CLOCK() - start) / n * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strides", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    heights, speeds, angles = _requests(args.strides)
    ground = segslip.Ground()
    general = Tolerances()  # equal to the default, but given: the general route
    print(f"segslip {segslip.__version__}, {args.strides} strides per leg, best of {args.rounds} interleaved rounds")
    print(f"{'leg':16} {'losses':>6} {'kernel us':>10} {'default us':>11} {'general us':>11} {'diff us':>8} "
          f"{'diff / call':>12}")
    for name, leg in LEGS.items():
        for losses in (True, False):
            segslip.stride(leg, 1.05, 1.6, 25.0, ground, losses=losses)
            segslip.stride(leg, 1.05, 1.6, 25.0, ground, losses=losses, tolerances=general)
            p = core_parameters(leg, ground, DEFAULT_TOLERANCES, losses=losses)
            kernel = fast = slow = math.inf
            for _ in range(args.rounds):
                kernel = min(kernel, _time_kernel(p, heights, speeds, angles))
                us, fast_results = _time_calls(leg, ground, heights, speeds, angles, losses=losses)
                fast = min(fast, us)
                us, slow_results = _time_calls(leg, ground, heights, speeds, angles, losses=losses,
                                               tolerances=general)
                slow = min(slow, us)
            same = all(a.to_dict() == b.to_dict() for a, b in zip(fast_results, slow_results))
            print(f"{name:16} {str(losses):>6} {kernel:10.2f} {fast:11.2f} {slow:11.2f} {slow - fast:8.2f} "
                  f"{(slow - fast) / slow:11.1%}{'' if same else '  RECORDS DIFFER'}")


if __name__ == "__main__":
    main()
