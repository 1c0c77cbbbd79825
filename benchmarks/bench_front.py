"""The trade-off front's filter against a brute-force dominance check, side by side in one
process, and the front of the tutorial's plane end to end.

Run: ``.venv/bin/python benchmarks/bench_front.py``. Prints, for planes of 1,600 to 40,000
designs of three objectives drawn like a sweep's (e*, mobility and knee torque of the
tutorial's 31 x 36 plane, resampled with noise), the time of
``segslip.sweep.non_dominated`` beside an O(n^2) numpy dominance check (each design
against every other, in blocks) and checks that both give the same set; then the front of
``examples/tutorial_20kg_robot.toml`` under a 150 N m knee limit: the sweep, the front,
the figure, and NSGA-II's refinement (pymoo) of 24 x 8 designs.

Numba compile (or cache load) time is measured first and reported on its own, outside
every timed region. Times are wall clock (``time.perf_counter``), best of repeats.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from _timing import best  # benchmarks/ is on the path when a benchmark runs as a script
from segslip.plots import plot_front
from segslip.sweep import front_of, load_spec, non_dominated, pareto_front, run_sweep, with_constraints

ROOT = Path(__file__).resolve().parents[1]


def brute(values: np.ndarray, block: int = 500) -> np.ndarray:
    """Each row against every other row: dominated when another is <= in all and < in one."""
    keep = np.ones(len(values), dtype=bool)
    for start in range(0, len(values), block):
        part = values[start:start + block]
        le = np.all(values[None, :, :] <= part[:, None, :], axis=2)
        lt = np.any(values[None, :, :] < part[:, None, :], axis=2)
        keep[start:start + block] = ~np.any(le & lt, axis=1)
    return keep


def main() -> None:
    start = time.perf_counter()
    spec = with_constraints(load_spec(ROOT / "examples" / "tutorial_20kg_robot.toml"), {"max_knee_torque_nm": 150.0})
    data = run_sweep(spec, workers=2, progress=False).dataset
    print(f"compile / cache load and the tutorial's sweep: {time.perf_counter() - start:.2f} s (not timed below)")
    base = np.stack([data.cost_of_locomotion.values.ravel(), -data.mobility.values.ravel(),
                     data.peak_knee_torque.values.ravel()], axis=1)
    base = base[np.all(np.isfinite(base), axis=1)]
    rng = np.random.default_rng(0)
    print(f"{'designs':>8} {'front':>6} {'non_dominated s':>16} {'brute force s':>14} {'ratio':>7}")
    for n in (1600, 10000, 40000):
        values = base[rng.integers(0, len(base), n)] * (1 + 1e-3 * rng.standard_normal((n, 3)))
        fast = best(lambda: non_dominated(values), 3)
        slow = best(lambda: brute(values), 1)
        same = np.array_equal(non_dominated(values), brute(values))
        print(f"{n:8d} {int(non_dominated(values).sum()):6d} {fast:16.4f} {slow:14.4f} {slow / fast:7.1f}"
              f"{'' if same else '  DIFFERENT SETS'}")
    front = best(lambda: front_of(spec, data, ("cost", "mobility", "knee_torque")), 3)
    found = front_of(spec, data, ("cost", "mobility", "knee_torque"))
    with tempfile.TemporaryDirectory() as folder:
        figure = best(lambda: plot_front(found, Path(folder) / "front.png"), 2)
    refined = best(lambda: pareto_front(data, "cost,mobility,knee_torque", refine=True, population=24,
                                        generations=8), 1)
    print(f"tutorial plane ({found.cells} designs, {found.admissible_cells} within 150 N m, {len(found.rows)} on the "
          f"front): front {front:.3f} s, figure {figure:.2f} s, front refined by NSGA-II 24 x 8: {refined:.2f} s")


if __name__ == "__main__":
    main()
