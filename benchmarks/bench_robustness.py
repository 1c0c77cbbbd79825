"""The step tolerance of one gait (``segslip.robustness``, docs/model.md "Robustness of
one gait"): ``max_step_down`` alone, per leg kind, and the parts of the whole call.

Run: ``.venv/bin/python benchmarks/bench_robustness.py [--cold] [--repeats 5]``. Prints,
in one process:

* the compile (or cache load) time of the first call, outside every timed region;
  ``--cold`` compiles into an empty numba cache (a temporary ``NUMBA_CACHE_DIR``);
* per leg kind at the default gait (speed 1.6, height 1.05, r = 20): the best wall time
  of ``max_step_down``'s search (``largest_step``: from 1e-3 l0 times 4, then bisection to 1e-4 l0,
  50 strides per survived step), of ``max_step_up``'s, of ``steps_to_recover`` and of the
  whole call without and with the viability kernel; and the numbers themselves.

Every figure is a best of repeats (the machine may be shared). Target (issue 24):
``max_step_down`` in at most 20 ms a gait after compilation.
"""

from __future__ import annotations

import argparse
import math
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
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="segslip-bench-robustness-")

    import numba

    import segslip
    from segslip.gaits import _robustness as module
    from segslip.stride_map import DEFAULT_TOLERANCES, check_ground, packed_for

    from _timing import best

    legs = {"straight": segslip.StraightLeg(20.0), "linear-knee": segslip.LinearKneeLeg(20.0),
            "rotational-knee": segslip.RotationalKneeLeg(20.0)}
    start = time.perf_counter()
    for leg in legs.values():
        segslip.robustness(leg, speed=1.6, height=1.05, viability_heights=3, viability_angles=3)
    compile_time = time.perf_counter() - start
    print(f"numba threads: {numba.get_num_threads()}; cache: {'empty (--cold)' if args.cold else 'as found'}")
    print(f"first calls (compile or cache load, not timed below): {compile_time:.2f} s")
    print(f"{'leg':<16} {'step down [ms]':>15} {'step up [ms]':>13} {'recover [ms]':>13} {'call [ms]':>10} "
          f"{'+ kernel [s]':>13} {'max down':>9} {'max up':>8} {'recover':>8}")
    for kind, leg in legs.items():
        gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
        p = packed_for(leg, check_ground(None), DEFAULT_TOLERANCES, losses=False)
        angle = math.radians(gait.touchdown_angle_deg)
        h, v = gait.apex_height, gait.apex_speed
        down = best(lambda: module.largest_step(p, h, v, angle, module.STRIDES, "down", module.STEP_DOWN_LIMIT,
                                                module.STEP_TOLERANCE), args.repeats)
        up = best(lambda: module.largest_step(p, h, v, angle, module.STRIDES, "up", h - math.cos(angle),
                                              module.STEP_TOLERANCE), args.repeats)
        recover = best(lambda: module._steps_to_recover(p, gait, angle), args.repeats)
        call = best(lambda: segslip.robustness(leg, speed=1.6, height=1.05, viability=False), args.repeats)
        whole = best(lambda: segslip.robustness(leg, speed=1.6, height=1.05), max(1, args.repeats // 2))
        result = segslip.robustness(leg, speed=1.6, height=1.05, viability=False)
        print(f"{kind:<16} {down * 1e3:>15.2f} {up * 1e3:>13.2f} {recover * 1e3:>13.2f} {call * 1e3:>10.2f} "
              f"{whole:>13.3f} {result.max_step_down:>9.4f} {result.max_step_up:>8.4f} "
              f"{result.steps_to_recover:>8g}")


if __name__ == "__main__":
    main()
