"""The sweep output ``stable_window_deg``: ``segslip.gaits.stable_window_widths`` (every
angle of every design in one batch of the compiled solver, all window edges bisected
together) against a loop of ``segslip.stability_windows`` (one design at a time), side by
side in one process, with the largest difference of the widths.

Run: ``.venv/bin/python benchmarks/bench_stable_window.py [--designs 8]``. The designs are
linear knee legs at the default gait energy with rest knee angles from 90 to 150 deg.

Numba compile (or cache load) time is measured first and reported on its own, outside
every timed region. Times are wall clock (``time.perf_counter``), best of repeats.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import segslip
from _timing import best  # benchmarks/ is on the path when a benchmark runs as a script
from segslip.gaits import stable_window_widths
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters



def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=8, help="designs (rest knee angles) timed")
    parser.add_argument("--repeats", type=int, default=2, help="repeats of each route (best is reported)")
    args = parser.parse_args()
    energy = 0.5 * 1.6**2 + 1.05
    legs = [segslip.LinearKneeLeg(knee_angle=float(k)) for k in np.linspace(90.0, 150.0, args.designs)]
    ground = segslip.Ground()
    rows = np.array([core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=True) for leg in legs])
    energies = np.full(len(legs), energy)
    start = time.perf_counter()
    stable_window_widths(rows[:1], energies[:1], angles=(20.0, 30.0), step=5.0)
    segslip.stability_windows(legs[0], energy=energy, angles=(20.0, 30.0), step=5.0)
    print(f"compile / cache load: {time.perf_counter() - start:.2f} s (not timed below)")
    found = {}

    def batched():
        found["batched"] = stable_window_widths(rows, energies)

    def one_by_one():
        found["loop"] = np.array([sum(hi - lo for lo, hi in segslip.stability_windows(leg, energy=energy).windows)
                                  for leg in legs])

    fast = best(batched, args.repeats)
    slow = best(one_by_one, args.repeats)
    print(f"{len(legs)} designs: stable_window_widths {fast:.2f} s ({fast / len(legs) * 1e3:.0f} ms per design), "
          f"stability_windows loop {slow:.2f} s, ratio {slow / fast:.2f}x")
    print(f"largest width difference: {np.max(np.abs(found['batched'] - found['loop'])):.3g} deg")


if __name__ == "__main__":
    main()
