"""Peak internal loads: the compiled batch route (``segslip.cost.peak_loads_array``, the
sweep outputs) against the scan-and-refine route (``peak_internal_forces``: 2,001
lengths in Python, each peak refined by scipy's bounded Brent), in one process.

Run: ``.venv/bin/python benchmarks/bench_loads.py [--n 2000]``. Prints microseconds per
design for both routes, their ratio, and the largest relative difference between them.
Numba compile (or cache load) time is reported first, outside the timed regions.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import segslip
from _timing import best  # benchmarks/ is on the path when a benchmark runs as a script
from segslip import cost



def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000, help="designs (rest knee angles 20-160 deg)")
    args = parser.parse_args()
    angles = np.linspace(20.0, 160.0, args.n)
    legs = [segslip.LinearKneeLeg(20.0, 1.0, float(a)) for a in angles]
    rows = np.stack([leg.packed() for leg in legs])
    start = time.perf_counter()
    cost.peak_loads_array(rows[:2], [0.8, 0.8])
    print(f"compile / cache load: {time.perf_counter() - start:.2f} s (not timed below)")
    gaits = [segslip.fixed_point(leg, speed=1.6, height=1.05) for leg in legs]
    shortest = np.array([g.stride.min_leg_length if g.ok else np.nan for g in gaits])
    fast = best(lambda: cost.peak_loads_array(rows, shortest)) / args.n * 1e6
    sample = list(range(0, args.n, max(1, args.n // 40)))  # the slow route on a sample
    slow = best(lambda: [cost.peak_internal_forces(legs[i], gaits[i]) for i in sample], 1) / len(sample) * 1e6
    peaks = cost.peak_loads_array(rows, shortest)
    worst = 0.0
    for i in sample:
        reference = cost.peak_internal_forces(legs[i], gaits[i])
        if reference is None:
            continue
        for name in cost.LOAD_PEAKS:
            worst = max(worst, abs(peaks[name][i] - reference[name]) / max(abs(reference[name]), 1e-300))
    print(f"peak loads per design: compiled batch {fast:.2f} us, scan-and-refine {slow:.0f} us, "
          f"ratio {slow / fast:.0f}x; largest relative difference {worst:.1e}")


if __name__ == "__main__":
    main()
