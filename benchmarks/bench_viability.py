"""One viability kernel (``segslip.viability``, docs/model.md "Viability") on the default
180 x 161 grid, per leg kind.

Run: ``.venv/bin/python benchmarks/bench_viability.py [--cold] [--repeats 5]``. Prints,
in one process:

* the compile (or cache load) time of the first call, on a 3 x 3 grid, outside every
  timed region; ``--cold`` compiles into an empty numba cache (a temporary
  ``NUMBA_CACHE_DIR``), so the figure is the compile time itself;
* per leg kind at the default gait's energy (E = 1.05 + 1.6^2/2): the best wall time of
  the whole call, of the apex map alone (the strides, rows on all cores) and of the
  kernel's iteration, the strides per second, and the kernel's size;
* the straight leg's map on one thread (``parallel=False``) beside it.

Every figure is a best of repeats (the machine may be shared). Target (issue 24): the
whole 180 x 161 call in at most 0.5 s on 2 cores.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cold", action="store_true", help="compile into an empty numba cache")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if args.cold:
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="segslip-bench-viability-")

    import numba
    import numpy as np

    import segslip
    from segslip.gaits import _viability as viability_module
    from segslip.stride_map import DEFAULT_TOLERANCES, check_ground

    from _timing import best

    energy = 1.05 + 0.5 * 1.6 ** 2
    legs = {"straight": segslip.StraightLeg(20.0), "linear-knee": segslip.LinearKneeLeg(20.0),
            "rotational-knee": segslip.RotationalKneeLeg(20.0)}
    start = time.perf_counter()
    for leg in legs.values():
        segslip.viability(leg, energy=energy, heights=3, touchdown_angles=3)
        segslip.viability(leg, energy=energy, heights=3, touchdown_angles=3, parallel=False)
    compile_time = time.perf_counter() - start
    print(f"numba threads: {numba.get_num_threads()}; cache: {'empty (--cold)' if args.cold else 'as found'}")
    print(f"first calls (compile or cache load, not timed below): {compile_time:.2f} s")
    print(f"default grid: {viability_module.HEIGHT_POINTS} heights x {viability_module.ANGLE_POINTS} angles "
          f"[{viability_module.ANGLE_SPAN_DEG[0]:g}, {viability_module.ANGLE_SPAN_DEG[1]:g}] deg, E = {energy:g}")
    print(f"{'leg':<16} {'call [s]':>9} {'map [s]':>8} {'iterate [ms]':>13} {'strides/s':>10} "
          f"{'kernel heights':>15} {'viable pairs':>13} {'sweeps':>7}")
    ground = check_ground(None)
    for kind, leg in legs.items():
        data = segslip.viability(leg, energy=energy)
        heights = data.height.values
        angles = data.touchdown_angle.values
        call = best(lambda: segslip.viability(leg, energy=energy), args.repeats)
        mapped = best(lambda: viability_module.apex_map(leg, energy, heights, angles, ground, DEFAULT_TOLERANCES),
                      args.repeats)
        failed = data.failed.values
        next_height = data.next_height.values
        iterate = best(lambda: viability_module.viability_kernel(heights, next_height, failed), args.repeats)
        cells = heights.size * angles.size
        print(f"{kind:<16} {call:>9.3f} {mapped:>8.3f} {iterate * 1e3:>13.2f} {cells / mapped:>10,.0f} "
              f"{int(data.viable_height.sum()):>11} / {heights.size} {int(data.viable.sum()):>13,} "
              f"{data.attrs['sweeps']:>7}")
    leg = legs["straight"]
    heights = np.linspace(np.cos(np.radians(70.0)), energy, viability_module.HEIGHT_POINTS)
    angles = np.linspace(*viability_module.ANGLE_SPAN_DEG, viability_module.ANGLE_POINTS)
    serial = best(lambda: viability_module.apex_map(leg, energy, heights, angles, ground, DEFAULT_TOLERANCES,
                                                    parallel=False), max(1, args.repeats // 2))
    print(f"straight map on one thread: {serial:.3f} s ({heights.size * angles.size / serial:,.0f} strides/s)")


if __name__ == "__main__":
    main()
