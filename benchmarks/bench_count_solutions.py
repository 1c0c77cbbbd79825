"""What ``count_solutions`` costs (issue 30, decision 1): the first-gait search stopping
at the first gait (the default) beside the route before it, which scans to the end of the
grid to count every root (``count_solutions=True``: the same search, the same gaits bit
for bit), in one process, best of several, ratio reported.

1. ``fixed_point_grid`` gaits/s: 2,000 apex heights 1.02-1.10 at speed 1.6 (straight leg,
   defaults) and ``bench_batch.py``'s 2,000-point speed array, all cores.
2. The 200 x 200 linear-knee plane of ``bench_sweep.py`` (losses, eigenvalue, mobility,
   PI) into a Zarr store on 2 workers, through ``run_sweep`` and through the command
   users run, ``segslip sweep`` (a fresh process: start-up included, and reported on
   its own from a 4 x 4 plane).

Run: ``.venv/bin/python benchmarks/bench_count_solutions.py [--num 200] [--repeats 3]``.
Numba compile (or the cache load) is timed first and kept out of the rest.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import segslip
from segslip import gaits
from segslip.sweep import SweepSpec, run_sweep

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import best  # noqa: E402

ROUTES = (("first gait only (default)", False), ("count_solutions (the route before)", True))


def plane_toml(num: int, count: bool) -> str:
    """``bench_sweep.py``'s plane as a spec file for ``segslip sweep``."""
    options = "[options]\ncount_solutions = true\n" if count else ""
    return ('[leg]\nkind = "linear-knee"\np1 = 0.3\np2 = 0.6\ndamping_ratio = 0.1\n[axes]\n'
            f'segment_ratio = {{start = 0.4, stop = 2.5, num = {num}, scale = "log"}}\n'
            f'knee_angle = {{start = 60, stop = 170, num = {num}}}\n{options}')


def plane(num: int, count: bool) -> SweepSpec:
    return SweepSpec.create("linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": num, "scale": "log"},
                                  "knee_angle": {"start": 60, "stop": 170, "num": num}},
                            options={"count_solutions": count})


def bench_grid(repeats: int) -> None:
    leg = segslip.StraightLeg(20.0)
    arrays = {"heights 1.02-1.10 at speed 1.6": dict(speed=1.6, height=np.linspace(1.02, 1.10, 2000)),
              "bench_batch's speeds 1.2-2.4 at height 1.05": dict(speed=np.linspace(1.2, 2.4, 2000), height=1.05)}
    for name, request in arrays.items():
        print(f"fixed_point_grid, 2,000 {name}, all cores, gaits/s (best of {repeats}):")
        base = None
        results = {}
        for label, count in ROUTES:
            seconds = best(lambda: gaits.fixed_point_grid(leg, **request, count_solutions=count), repeats)
            cpu = np.inf  # process CPU (both threads): robust to other load on the shared machine
            for _ in range(repeats):
                start = time.process_time()
                results[count] = gaits.fixed_point_grid(leg, **request, count_solutions=count)
                cpu = min(cpu, time.process_time() - start)
            rate = 2000 / seconds
            base = base or 2000 / cpu
            print(f"  {label:36s} {rate:9,.0f} gaits/s ({seconds:.3f} s wall); {2000 / cpu:7,.0f} gaits per CPU "
                  f"second, ratio default / this {base / (2000 / cpu):4.2f}")
        same = all(np.array_equal(results[False][v].values, results[True][v].values, equal_nan=True)
                   for v in results[False].data_vars if v != "reason")
        print(f"  every output but n_solutions and the reason equal bit for bit: {same}; "
              f"{int((results[False].status == 0).sum())} gaits")


def _command(spec_path: str, out: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "segslip.cli", "sweep", spec_path, "--out", out, "--processes", "2"],
                   check=True, capture_output=True)
    return time.perf_counter() - start


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the pool's workers, reaped
    when ``run_sweep`` ends): robust to other load on the shared machine."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def bench_sweep(num: int, repeats: int) -> None:
    size = num * num
    with tempfile.TemporaryDirectory() as folder:
        small = Path(folder) / "small.toml"
        small.write_text(plane_toml(4, False))
        startup = min(_command(str(small), f"{folder}/small{k}.zarr") for k in range(repeats))
        print(f"start-up: segslip sweep of a 4 x 4 plane, 2 processes, fresh process: {startup:.2f} s")
        print(f"the {num} x {num} linear-knee plane into a store, 2 workers, points/s (best of {repeats}):")
        for label, count in ROUTES:
            spec = plane(num, count)
            wall, cpu = [], []
            for k in range(repeats):
                before = _cpu()
                run = run_sweep(spec, f"{folder}/api{count}{k}.zarr", workers=2, progress=False)
                wall.append(run.seconds)
                cpu.append(_cpu() - before)
            path = Path(folder) / f"plane{count}.toml"
            path.write_text(plane_toml(num, count))
            command = min(_command(str(path), f"{folder}/cli{count}{k}.zarr") for k in range(repeats))
            print(f"  {label:36s} run_sweep {size / min(wall):8,.0f} ({min(wall):.2f} s; {size / min(cpu):6,.0f} per "
                  f"CPU second of parent and workers); segslip sweep {size / command:8,.0f} ({command:.2f} s; less "
                  f"the start-up {size / (command - startup):8,.0f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-sweep", action="store_true")
    args = parser.parse_args()
    start = time.perf_counter()
    gaits.fixed_point_grid(segslip.StraightLeg(20.0), speed=[1.6, 1.7], height=1.05)
    gaits.fixed_point_grid(segslip.StraightLeg(20.0), speed=[1.6, 1.7], height=1.05, count_solutions=True)
    run_sweep(plane(2, False), None, workers=1, progress=False)
    run_sweep(plane(2, True), None, workers=1, progress=False)
    print(f"numba compile / cache load: {time.perf_counter() - start:.2f} s")
    bench_grid(args.repeats)
    if not args.skip_sweep:
        bench_sweep(args.num, args.repeats)


if __name__ == "__main__":
    main()
