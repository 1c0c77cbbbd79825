"""check-passive: the compiled actuated stance against the route before it (scipy's
Radau driving the compiled right-hand side), side by side in one process.

Run: ``.venv/bin/python benchmarks/bench_passive.py [--cases 2]``. Prints, for the
default leg (linear knee, docs/model.md defaults):

* one actuated stride, compiled DOP853 beside Radau (best of repeats);
* ``passive_check`` cases of the ``check-passive`` default table, both routes, and the
  whole default table (12 cases) on the compiled route;
* the largest relative difference of the actuated cost between the routes.

Numba compile (or cache load) time is measured first and reported on its own, outside
every timed region. Times are wall clock (``time.perf_counter``), best of repeats.
"""

from __future__ import annotations

import argparse
import time

import segslip
from _timing import best  # benchmarks/ is on the path when a benchmark runs as a script
from segslip import cost



def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=2, help="default-table cases timed on the Radau route")
    args = parser.parse_args()
    leg = segslip.build_leg()
    ground = segslip.Ground()
    start = time.perf_counter()
    cost.actuated_stride(leg, 1.05, 1.6, 26.0, 0.1, ground, actuator="leg_thrust")
    print(f"compile / cache load of the compiled stance: {time.perf_counter() - start:.2f} s (not timed below)")

    fast = best(lambda: cost.actuated_stride(leg, 1.05, 1.6, 26.0, 0.1, ground, actuator="leg_thrust"), 20)
    slow = best(lambda: cost.actuated_stride(leg, 1.05, 1.6, 26.0, 0.1, ground, integrator="radau",
                                             actuator="leg_thrust"), 3)
    print(f"one actuated stride: compiled {fast * 1e3:.3f} ms, radau {slow * 1e3:.1f} ms, ratio {slow / fast:.0f}x")

    grid = [(zeta, ratio) for zeta in (0.02, 0.05, 0.1, 0.2) for ratio in (20.0, 100.0, 1000.0)]
    fast_total = slow_total = 0.0
    worst = 0.0
    for zeta, ratio in grid[:args.cases]:
        case_leg = segslip.build_leg({"damping_ratio": zeta})
        case_ground = segslip.Ground(stiffness_ratio=ratio)
        results = {}

        def run(integrator):
            results[integrator] = cost.passive_check(case_leg, ground=case_ground, integrator=integrator,
                                                     actuator="leg_thrust")

        fast_total += best(lambda: run("compiled"), 3)
        slow_total += best(lambda: run("radau"), 1)
        a, b = results["compiled"].actuated_cost, results["radau"].actuated_cost
        worst = max(worst, abs(a - b) / abs(b))
    print(f"passive_check, {args.cases} cases: compiled {fast_total:.3f} s, radau {slow_total:.2f} s, "
          f"ratio {slow_total / fast_total:.0f}x; largest actuated-cost difference {worst:.1e} (relative)")
    table = best(lambda: cost.passive_check_table("linear-knee", actuators=("leg_thrust",)), 2)
    print(f"the default check-passive table for one actuator ({len(grid)} cases), compiled: {table:.2f} s "
          f"(radau, extrapolated from the cases above: {slow_total / args.cases * len(grid):.0f} s)")


if __name__ == "__main__":
    main()
