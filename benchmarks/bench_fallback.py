"""The cost of the thorough fallback of the sweeps' kernel, side by side in one process.

``fixed_point_batch`` (the sweeps' kernel) runs the first-gait search on every row and,
where it converges on no gait, the thorough search of ``fixed_point`` (181 scan points,
every root), so every sweep point equals ``fixed_point`` there. This prints, for each
plane of the study (``segslip.studies.paper``, default grid: the three planes under each
damping and normalisation option, the sensitivity planes) and for the 200 x 200
linear-knee plane of ``bench_sweep.py`` (sampled):

* the cells that fall back, and those where the fallback finds a gait the first-gait
  search missed (the others have none, or a not_converged root);
* points per CPU second of ``fixed_point_batch`` on one core with ``fallback=False``
  (the route before) and with the fallback (the route now), and their ratio;
* a whole in-memory sweep (``run_sweep``, one worker: building the legs, the solve, the
  outputs) of one plane, points per CPU second with and without the fallback.

Numba compile (or cache load) is measured first and kept out of every timed region.

    python benchmarks/bench_fallback.py [--quick]
"""

from __future__ import annotations

import argparse
import functools
import itertools
import time

import numpy as np

from segslip import gaits
from segslip.studies import paper
from segslip.sweep import SweepSpec, run_sweep
from segslip.sweep import _evaluate
from segslip.sweep._spec import BOUNDARY_STEPS, SCAN_POINTS


def study_planes(quick: bool):
    """(label, SweepSpec) of the study's planes on its default grid."""
    grid = paper.GRIDS["default"]
    for damping, normalization in itertools.product(paper.DAMPING, paper.NORMALIZATION):
        for name, (kind, fixed, axes) in paper.plane_definitions(grid, damping, normalization).items():
            yield f"{name} ({damping}, {normalization})", SweepSpec.create(kind, fixed=fixed, axes=axes)
    if quick:
        return
    for parameter, values in paper.SENSITIVITY.items():
        for value in values:
            yield f"sensitivity {parameter} = {value:g}", paper.sensitivity_spec(grid, parameter, value)


def bench_plane(label: str, spec: SweepSpec, stride: int = 1) -> tuple[int, int, float, float]:
    """Fallback counts and CPU seconds of the batch without and with the fallback."""
    indices = list(itertools.product(*[range(0, n, stride if k == 0 else 1) for k, n in enumerate(spec.shape)]))
    rows, speeds, heights, _ = _evaluate.point_rows(spec, [spec.point(index) for index in indices])
    seconds = {}
    results = {}
    for fallback in (False, True):
        start = time.process_time()
        results[fallback] = gaits.fixed_point_batch(rows, speeds, heights, parallel=False, scan_points=SCAN_POINTS,
                                                    boundary_steps=BOUNDARY_STEPS, fallback=fallback)
        seconds[fallback] = time.process_time() - start
    before, after = results[False], results[True]
    hits = int(after["fallback"].sum())
    gained = int(((before["status"] != 0) & (after["status"] == 0)).sum())
    n = len(indices)
    print(f"  {label:58s} {n:6d} cells  fallback {hits:5d} ({100 * hits / n:5.1f} %)  gaits it finds {gained:3d}  "
          f"points/CPU s {n / seconds[False]:8,.0f} -> {n / seconds[True]:8,.0f}  "
          f"({seconds[True] / seconds[False]:4.1f}x the CPU)")
    return n, hits, seconds[False], seconds[True]


def bench_sweep(label: str, spec: SweepSpec) -> None:
    """A whole in-memory sweep on one worker, with the kernel's fallback off and on."""
    rates = {}
    original = _evaluate.fixed_point_batch
    try:
        for fallback in (False, True):
            _evaluate.fixed_point_batch = functools.partial(original, fallback=fallback)
            start = time.process_time()
            run_sweep(spec, None, workers=1, progress=False)
            rates[fallback] = spec.size / (time.process_time() - start)
    finally:
        _evaluate.fixed_point_batch = original
    print(f"  sweep of {label} ({spec.size} points, one worker, in memory): points/CPU s "
          f"{rates[False]:,.0f} without the fallback, {rates[True]:,.0f} with it ({rates[False] / rates[True]:.1f}x)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the three planes under each option only")
    args = parser.parse_args()
    start = time.perf_counter()
    run_sweep(paper.sensitivity_spec(paper.GRIDS["small"], "speed", 1.3), None, workers=1, progress=False)
    tiny = SweepSpec.create("straight", fixed={"speed": 3.21, "height": 1.05}, axes={"stiffness": [12.0]})
    rows, speeds, heights, _ = _evaluate.point_rows(tiny, [tiny.point((0,))])
    for parallel in (False, True):
        gaits.fixed_point_batch(rows, speeds, heights, parallel=parallel)  # the fallback's kernels
    print(f"numba compile / cache load: {time.perf_counter() - start:.2f} s (outside every timed region)")
    print("fixed_point_batch on one core, without the fallback -> with it:")
    totals = np.zeros(4)
    for label, spec in study_planes(args.quick):
        totals += bench_plane(label, spec)
    n, hits, before, after = totals
    print(f"  {'the study planes together':58s} {int(n):6d} cells  fallback {int(hits):5d} ({100 * hits / n:5.1f} %)"
          f"{'':20s}points/CPU s {n / before:8,.0f} -> {n / after:8,.0f}  ({after / before:4.1f}x the CPU, "
          f"+{after - before:.2f} CPU s)")
    bench_plane("bench_sweep.py plane, 200 x 200 (every 10th row)", SweepSpec.create(
        "linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
        axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": 200, "scale": "log"},
              "knee_angle": {"start": 60, "stop": 170, "num": 200}}), stride=10)
    kind, fixed, axes = paper.plane_definitions(paper.GRIDS["default"], "reflected", "touchdown")[
        "rotational_lambda_phi0"]
    bench_sweep("the rotational knee plane (reflected, touchdown)", SweepSpec.create(kind, fixed=fixed, axes=axes))
    kind, fixed, axes = paper.plane_definitions(paper.GRIDS["default"], "reflected", "touchdown")["linear_lambda_phi0"]
    bench_sweep("the linear knee plane (reflected, touchdown)", SweepSpec.create(kind, fixed=fixed, axes=axes))


if __name__ == "__main__":
    main()
