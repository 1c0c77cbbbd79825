"""Where a first-gait search and a sweep point spend their time, and the on-demand scan
beside the scan-first reference (the route before it), in one process.

Run: ``.venv/bin/python benchmarks/bench_first_gait.py [--n 2000] [--num 200] [--skip-store]``.

1. The first-gait search (``fixed_point``, ``fixed_point_grid`` and the sweeps use it) on
   a 2,000-point speed array and a 2,000-point height array of the straight leg and on
   a sample of the 200 x 200 linear-knee plane of ``bench_sweep.py``: gaits per CPU
   second on one core of the reference (``solve_first_reference`` of
   tests/gaits/first_reference.py on every row: the 16-point scan first, Newton on the
   exact Jacobian) beside ``firstgait.first_rows_serial`` (the scan on demand and the
   second Newton stride without the variational equations: the route of ``fixed_point``,
   ``fixed_point_grid`` and the sweeps), the ratio, and the mean strides per gait by
   kind (scan, cheap brackets/probes, full accuracy).
2. One stride of each kind the search runs (scan, apex with Jacobian, full), in us.
3. A sweep point: building its leg (``point_rows``), the solve and outputs
   (``solve_points``), in us of CPU.
4. The whole plane into a Zarr store on 2 workers: points/s of wall time and the CPU
   of the parent and the workers (user + sys; 200 % = both cores busy).
5. Start-up: ``segslip sweep`` of a 4 x 4 plane in a fresh process (wall and CPU) beside
   a fresh process that only loads one cached numba function (the floor of any numba
   program on this machine).

Times are process CPU time where noted (other load on the shared machine does not
inflate them); wall times are best of repeats. Numba compile (or cache load) time is
measured first and reported on its own.
"""

from __future__ import annotations

import argparse
import itertools
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import segslip
from segslip._core import firstgait as fg
from segslip._core import fixedpoint as fpc
from segslip._core import stance as st
from segslip._core.jit import jit
from segslip._core.legforce import P_LOSSES, P_SENSITIVITY
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
from segslip.sweep import SweepSpec, run_sweep

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "gaits"))
from first_reference import solve_first_reference  # noqa: E402  (the reference lives beside its tests)

SCAN, BOUNDARY = 16, 10


def plane(num: int) -> SweepSpec:
    """The linear-knee plane of ``bench_sweep.py``."""
    return SweepSpec.create("linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": num, "scale": "log"},
                                  "knee_angle": {"start": 60, "stop": 170, "num": num}})


def _rows(kernel, params, heights, speeds, count=True):
    n = heights.size
    modes = np.zeros(n, dtype=np.int64)
    bounds = np.array([fpc.angle_range(h) for h in heights.tolist()])
    result = [np.empty(n, dtype=np.int64), np.empty(n), np.empty(n), np.empty(n), np.empty(n),
              np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64),
              np.empty((n, st.N_OUT))]
    kernel(params, modes, heights, speeds, np.ascontiguousarray(bounds[:, 0]), np.ascontiguousarray(bounds[:, 1]),
           SCAN, BOUNDARY, count, *result)
    return result


@jit
def reference_rows_serial(params, modes, a_values, b_values, lowers, uppers, n_scan, n_boundary, count_solutions,
                          status, x, residual, mismatch, eigenvalue, strides, n_brackets, evaluations, outs):
    """``solve_first_reference`` on every row, one thread: the rows loop of
    ``firstgait.first_rows_serial`` around the reference (the route before it, which
    always counts: ``count_solutions`` is ignored)."""
    summary = np.empty(fpc.N_SUMMARY)
    for i in range(a_values.shape[0]):
        p = params[i] if params.shape[0] > 1 else params[0]
        code, xi, ri, mi, eig, used = solve_first_reference(p, modes[i], a_values[i], b_values[i], lowers[i],
                                                            uppers[i], n_scan, n_boundary, summary, outs[i])
        status[i] = code
        x[i] = xi
        residual[i] = ri
        mismatch[i] = mi
        eigenvalue[i] = eig
        strides[i] = used
        n_brackets[i] = int(summary[fpc.S_N_BRACKETS])
        evaluations[i] = int(summary[fpc.S_EVALUATIONS])


ROUTES = (("reference: scan first, exact Newton", reference_rows_serial, True),
          ("on demand, count_solutions (to the end)", fg.first_rows_serial, True),
          ("on demand, first gait only (the default)", fg.first_rows_serial, False))


def compile_all(params) -> float:
    start = time.perf_counter()
    for _name, kernel, count in ROUTES:
        _rows(kernel, params[:1], np.array([1.05]), np.array([1.6]), count)
    return time.perf_counter() - start


def bench_search(label: str, params, heights, speeds) -> None:
    print(f"{label} ({heights.size} gaits), one core, gaits per CPU second:")
    base = None
    reference = None
    for name, kernel, count in ROUTES:
        cpu = np.inf
        for _ in range(3):
            start = time.process_time()
            result = _rows(kernel, params, heights, speeds, count)
            cpu = min(cpu, time.process_time() - start)
        rate = heights.size / cpu
        base = base or rate
        if reference is None:
            reference = result
        same = all(np.array_equal(a, b, equal_nan=True) for a, b in zip(result[:5], reference[:5]))
        ok = result[0] == st.OK
        both = ok & (reference[0] == st.OK)
        worst = np.degrees(np.max(np.abs(result[1][both] - reference[1][both]), initial=0.0))
        print(f"  {name:42s} {rate:8.0f}  ratio {rate / base:4.2f}x  strides per gait {result[7].mean():5.1f} "
              f"(full accuracy {result[5][ok].mean():3.1f})  gait bit for bit: {same} (angle {worst:.0e} deg)")


def bench_strides(params) -> None:
    p = params[0]
    q = fpc.loose_copy(p)
    q[P_SENSITIVITY] = 0.0
    apex = p.copy()
    apex[P_LOSSES] = 0.0
    out = np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    line = []
    for name, packed in (("scan (loose, apex only)", q), ("apex + Jacobian", apex), ("full (losses + Jacobian)", p)):
        fpc.evaluate(packed, 0, 0.47, 1.05, 1.6, out, traj)
        start = time.process_time()
        for _ in range(2000):
            fpc.evaluate(packed, 0, 0.47, 1.05, 1.6, out, traj)
        line.append(f"{name} {(time.process_time() - start) / 2000 * 1e6:.1f}")
    print("  one stride at the gait (us of CPU): " + "; ".join(line))


def bench_point_cost(grid: SweepSpec) -> None:
    from segslip.sweep._evaluate import point_rows, solve_points

    points = [grid.point(index) for index in itertools.product(range(10), range(grid.shape[1]))]
    options = grid.option_values
    point_rows(grid, points[:2])
    start = time.process_time()
    rows, speeds, heights, storages = point_rows(grid, points)
    t_rows = time.process_time() - start
    lost = np.array([s == "lost" for s in storages])
    # once untimed: a row that falls back on the thorough search compiles it on first use
    solve_points(rows, speeds, heights, lost, options["omega_at"], options["omega_units"])
    start = time.process_time()
    solve_points(rows, speeds, heights, lost, options["omega_at"], options["omega_units"])
    t_solve = time.process_time() - start
    n = len(points)
    print(f"sweep point (linear knee, {n} points, us of CPU per point): legs built and packed {t_rows / n * 1e6:.1f}; "
          f"solve and outputs {t_solve / n * 1e6:.1f}; that is {n / (t_rows + t_solve):,.0f} points per CPU second")


def _cpu() -> tuple[float, float]:
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


def bench_store(grid: SweepSpec, folder: str) -> None:
    own0, children0 = _cpu()
    start = time.perf_counter()
    run = run_sweep(grid, f"{folder}/plane.zarr", workers=2, progress=False)
    wall = time.perf_counter() - start
    own1, children1 = _cpu()
    own, children = own1 - own0, children1 - children0
    print(f"store, 2 workers: {grid.size:,} points in {wall:.2f} s = {grid.size / wall:,.0f} points/s; CPU parent "
          f"{own:.2f} s, workers {children:.2f} s: {(own + children) / wall:.0%} of one core "
          f"({grid.size / max(children, 1e-9):,.0f} points per worker CPU second; {run.chunks_computed} chunks)")


def _fresh(command: list[str], folder: str, runs: int = 3) -> tuple[float, float]:
    """Best wall and CPU (user + sys) of ``command`` in a fresh process."""
    walls, cpus = [], []
    for k in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([arg.replace("{k}", str(k)) for arg in command], check=True, capture_output=True, cwd=folder)
        walls.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    return min(walls), min(cpus)


def bench_startup(folder: str) -> None:
    path = Path(folder)
    (path / "small.toml").write_text('[leg]\nkind = "linear-knee"\n[axes]\nsegment_ratio = [0.8, 1.0, 1.2, 1.4]\n'
                                     'knee_angle = [90, 100, 110, 120]\n')
    (path / "floor.py").write_text("from numba import njit\n\n\n@njit(cache=True)\ndef one(x):\n"
                                   "    return x + 1.0\n\n\none(1.0)\n")
    _fresh([sys.executable, "floor.py"], folder, 1)  # its cache
    sweep = _fresh([sys.executable, "-m", "segslip.cli", "sweep", "small.toml", "--out", "small{k}.zarr"], folder)
    floor = _fresh([sys.executable, "floor.py"], folder)
    bare = _fresh([sys.executable, "-c", "pass"], folder)
    print(f"start-up, segslip sweep of a 4 x 4 plane into a store: {sweep[0]:.2f} s wall, {sweep[1]:.2f} s CPU; "
          f"one cached numba function in a fresh process {floor[0]:.2f} s wall, {floor[1]:.2f} s CPU; "
          f"bare python {bare[0]:.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000, help="gaits per array")
    parser.add_argument("--num", type=int, default=200, help="points per axis of the linear-knee plane")
    parser.add_argument("--skip-store", action="store_true", help="leave out the store run and the start-up")
    args = parser.parse_args()
    straight = core_parameters(segslip.StraightLeg(20.0), segslip.Ground(), DEFAULT_TOLERANCES,
                               sensitivity=True)[None, :]
    print(f"segslip {segslip.__version__}")
    print(f"numba compile / cache load: {compile_all(straight):.2f} s (outside every timed region)")
    n = args.n
    bench_search("straight leg, speed array 1.2-2.4 at height 1.05", straight, np.full(n, 1.05),
                 np.linspace(1.2, 2.4, n))
    bench_search("straight leg, height array 1.0-1.15 at speed 1.6", straight, np.linspace(1.0, 1.15, n),
                 np.full(n, 1.6))
    bench_strides(straight)

    from segslip.sweep._evaluate import point_rows

    grid = plane(args.num)
    sample = [grid.point(index) for index in itertools.product(range(0, args.num, max(args.num // 20, 1)),
                                                               range(args.num))]
    rows, speeds, heights, _ = point_rows(grid, sample)
    bench_search(f"linear-knee plane, {len(sample)} of its points", rows, heights, speeds)
    bench_strides(rows[len(sample) // 2:])
    bench_point_cost(grid)
    if not args.skip_store:
        run_sweep(plane(2), None, workers=1, progress=False)
        with tempfile.TemporaryDirectory() as folder:
            bench_store(grid, folder)
            bench_startup(folder)


if __name__ == "__main__":
    main()
