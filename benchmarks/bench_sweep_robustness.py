"""The tutorial's 31 x 36 plane with the robustness outputs (issue 24: at most 60 s on 2
cores), beside the same plane without them and the per-design reference route.

The plane is ``examples/tutorial_20kg_robot.toml`` (lambda x phi0 of the linear knee leg,
the 20 kg robot at 3.5 m/s and a 0.525 m apex). Printed, in one process:

* the compile (or cache load) time of a one-design sweep with the outputs, outside every
  timed region (the worker processes load the same numba cache);
* the plane in memory on ``--workers`` processes without and with ``[options] robustness
  = true`` at the default viability grid (``robustness_heights`` x ``robustness_angles``,
  60 x 81), and with ``--grid H A`` if given;
* the reference: ``segslip.robustness`` called per design (the gait solved again, the
  steps and one kernel on the same grid) on ``--reference`` designs of the plane, in this
  process on one core, scaled to the plane; and the check that its numbers equal the
  sweep's there.

Run: ``.venv/bin/python benchmarks/bench_sweep_robustness.py [--workers 2] [--reference 40]``
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--reference", type=int, default=40, help="designs of the per-design reference route")
    parser.add_argument("--grid", type=int, nargs=2, metavar=("HEIGHTS", "ANGLES"), help="also this grid")
    args = parser.parse_args()

    import numba

    import segslip
    from segslip.model import build_ground, build_leg
    from segslip.sweep import load_spec, run_sweep

    spec = load_spec(os.path.join(ROOT, "examples", "tutorial_20kg_robot.toml"))
    robust = spec.replace(options={"robustness": True})
    start = time.perf_counter()
    run_sweep(robust.replace(axes={"segment_ratio": [1.0], "knee_angle": [100.0]}), workers=1, progress=False)
    print(f"numba threads: {numba.get_num_threads()}; cores: {os.cpu_count()}; workers: {args.workers}")
    print(f"first one-design sweep (compile or cache load, not timed below): {time.perf_counter() - start:.2f} s")

    def timed(which):
        start = time.perf_counter()
        data = run_sweep(which, workers=args.workers, progress=False).dataset
        return time.perf_counter() - start, data

    plain, _ = timed(spec)
    print(f"plane {spec.shape[0]} x {spec.shape[1]} without the robustness outputs: {plain:.2f} s")
    opts = robust.option_values
    seconds, data = timed(robust)
    ok = int((data.status.values == 0).sum())
    print(f"plane with them (grid {opts['robustness_heights']} x {opts['robustness_angles']}): {seconds:.2f} s "
          f"({ok} designs with a gait; {seconds / max(ok, 1) * 1e3 * args.workers:.1f} ms a design per worker)")
    if args.grid:
        other = spec.replace(options={"robustness": True, "robustness_heights": args.grid[0],
                                      "robustness_angles": args.grid[1]})
        extra, _ = timed(other)
        print(f"plane with them (grid {args.grid[0]} x {args.grid[1]}): {extra:.2f} s")

    # the reference: segslip.robustness per design, on an even subset of the plane's cells
    cells = np.argwhere(data.status.values == 0)
    chosen = cells[np.linspace(0, len(cells) - 1, min(args.reference, len(cells))).astype(int)]
    low, high = -10.0, 70.0
    angles = np.linspace(low, high, opts["robustness_angles"])
    start = time.perf_counter()
    same = 0
    for i, j in chosen:
        point = robust.point((i, j))
        values = {"leg": robust.kind, **{k: v for k, v in point.items() if v is not None}}
        found = segslip.robustness(build_leg(values), speed=point["speed"], height=point["height"],
                                   ground=build_ground(values), viability_heights=opts["robustness_heights"],
                                   viability_angles=angles)
        same += bool(found.max_step_down == data.max_step_down.values[i, j]
                     and found.max_step_up == data.max_step_up.values[i, j]
                     and found.measure == data.viability_measure.values[i, j]
                     and found.viable_fraction == data.viable_fraction.values[i, j])
    reference = time.perf_counter() - start
    scaled = reference / len(chosen) * ok
    print(f"reference (segslip.robustness per design, one core): {reference / len(chosen) * 1e3:.1f} ms a design, "
          f"{scaled:.1f} s for the plane's {ok} designs; ratio to the sweep {scaled / seconds:.2f}x "
          f"({same} of {len(chosen)} designs equal the sweep's numbers)")


if __name__ == "__main__":
    main()
