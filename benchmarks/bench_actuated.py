"""The actuated gait against the passive fixed point, side by side in one process
(issue 25 item 5: an actuated gait costs at most 5x a passive ``fixed_point`` call).

Run: ``.venv/bin/python benchmarks/bench_actuated.py``. For the three default legs and
the three actuators at the default apex (speed 1.6, height 1.05), prints the best time
of ``segslip.actuated_gait`` (which solves the passive gait first, for its first guess,
plus Newton on the actuated strides, one more stride for the peaks and four for the
return map's eigenvalues) beside ``segslip.fixed_point``, and their ratio; then the same
gait by the reference route (scipy's hybrid Powell root on Radau strides) for one case;
then the tutorial's 31 x 36 plane (``examples/tutorial_20kg_robot.toml``) swept without
and with the ``actuated`` outputs, on 2 processes (issue 25: at most 60 s).

Numba compile (or cache load) time is measured first and reported on its own, outside
every timed region. Times are wall clock (``time.perf_counter``), best of repeats.
"""

from __future__ import annotations

import time
from pathlib import Path

import segslip
from _timing import best  # benchmarks/ is on the path when a benchmark runs as a script
from segslip import cost

LEGS = (segslip.StraightLeg(), segslip.LinearKneeLeg(), segslip.RotationalKneeLeg())
ACTUATORS = ("hip_torque", "leg_thrust", "rest_length")


def main() -> None:
    start = time.perf_counter()
    for leg in LEGS:
        segslip.fixed_point(leg, speed=1.6, height=1.05)
        segslip.actuated_gait(leg)
    print(f"compile / cache load: {time.perf_counter() - start:.2f} s (not timed below)")
    worst = 0.0
    print(f"{'leg':>16} {'actuator':>12} {'actuated ms':>12} {'passive ms':>11} {'ratio':>6} {'iterations':>10}")
    for leg in LEGS:
        passive = best(lambda: segslip.fixed_point(leg, speed=1.6, height=1.05), 30)
        for actuator in ACTUATORS:
            actuated = best(lambda: segslip.actuated_gait(leg, actuator=actuator), 30)
            gait = segslip.actuated_gait(leg, actuator=actuator)
            worst = max(worst, actuated / passive)
            print(f"{leg.kind:>16} {actuator:>12} {actuated * 1e3:12.3f} {passive * 1e3:11.3f} "
                  f"{actuated / passive:6.2f} {gait.iterations:10d}")
    print(f"largest ratio actuated / passive: {worst:.2f}x")
    leg = LEGS[1]
    gait = segslip.actuated_gait(leg, actuator="hip_torque")
    guess = (gait.passive_touchdown_angle_deg, gait.magnitude * 0.9)
    reference = best(lambda: cost.periodic_actuated_gait(leg, 1.6, 1.05, None, guess, "radau", "hip_torque"), 1)
    fast = best(lambda: segslip.actuated_gait(leg, actuator="hip_torque"), 10)
    print(f"linear-knee hip_torque: compiled Newton {fast * 1e3:.2f} ms, scipy root on Radau strides "
          f"{reference:.2f} s, ratio {reference / fast:.0f}x")
    plane()


def plane() -> None:
    from segslip.sweep import load_spec, run_sweep

    spec = load_spec(Path(__file__).resolve().parents[1] / "examples" / "tutorial_20kg_robot.toml")
    for options in ({}, {"actuated": True}):
        chosen = spec.replace(options=options) if options else spec
        start = time.perf_counter()
        run = run_sweep(chosen, None, workers=2)
        elapsed = time.perf_counter() - start
        extra = ""
        if options:
            codes = run.dataset["actuated_status"].values
            extra = f"; actuated gaits ok: {int((codes == 0).sum())} of {codes.size}"
        print(f"31 x 36 tutorial plane, 2 processes, {'with' if options else 'without'} the actuated outputs: "
              f"{elapsed:.1f} s{extra}")


if __name__ == "__main__":
    main()
