"""Stride benchmark: the compiled core and the scipy reference on the same 1,000 strides.

Run: ``.venv/bin/python benchmarks/bench_stride.py [--strides N]``. Prints, per leg kind,
microseconds per stride for the compiled batch kernel (with the loss integrals, and
apex-only as the fixed-point scans use it), the public ``stride()`` call and the scipy
backend, their ratios, the largest apex difference (full and apex-only kernel), the
largest relative difference of the leg and ground losses, and the mean accepted steps of
both kernels; then the public calls beside their kernels: ``stride()`` with its default
losses over the kernel with losses, and ``stride(..., losses=False)`` over the apex-only
kernel (the per-call cost of the Python layer: checks, packed parameters, the result
record); then the cold and warm numba start-up (import + first stride in a fresh
process with an empty / filled cache), whose difference is the compile time; then what
the private numba option ``_nrt=False`` buys (``--no-nrt`` skips it): two fresh copies of
the compiled core in this process, one compiled as the package compiles it and one with
``jit_no_refcount`` as plain ``jit`` (reference counting on), each in its own empty cache,
their compile times, their kernel times on the same strides side by side, the ratio,
and whether their outputs agree bit for bit. Compile time is never inside a timed region. In-process timings are the CPU time of this thread
(``time.thread_time``), so other processes sharing the machine do not inflate them; the
start-up figures are wall time. A full garbage collection precedes each timed loop of
``stride()`` calls, so that a one-off collection of the heap left by the imports and the
compilation is not charged to the first leg's strides (it was: ~8 us per stride). The
kernels and the public calls are timed in interleaved rounds over the same strides, the
best of each kept (``--rounds``).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import importlib.util
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import segslip
from segslip._core import stance as st

CLOCK = time.thread_time  # CPU time of this thread: robust to other load on the machine
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

LEGS = {
    "straight": segslip.StraightLeg(20.0, damping_ratio=0.1),
    "linear-knee": segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
    "rotational-knee": segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1),
}


def kernel_time(p: np.ndarray, heights, speeds, radians, repeats: int = 5, core=st) -> tuple[float, np.ndarray]:
    """Best-of-``repeats`` microseconds per stride of the serial batch kernel (warmed up) of
    ``core`` (the package's ``stance`` or a copy of it)."""
    n = heights.size
    params = np.tile(p, (n, 1))
    out = np.empty((n, core.N_OUT))
    core.stride_batch_serial(params[:2], heights[:2], speeds[:2], radians[:2], out[:2])  # compile / load
    best = math.inf
    for _ in range(repeats):
        start = CLOCK()
        core.stride_batch_serial(params, heights, speeds, radians, out)
        best = min(best, CLOCK() - start)
    return best / n * 1e6, out


def public_time(leg, ground, heights, speeds, angles, losses: bool, repeats: int = 3) -> tuple[float, list]:
    """Best-of-``repeats`` microseconds per ``segslip.stride()`` call over the same strides
    as the kernel (the same best-of estimator as ``kernel_time``; the results of each pass
    are kept, as a user's loop keeps them), and the last pass's results."""
    n = heights.size
    best = math.inf
    for _ in range(repeats):
        results = None
        gc.collect()  # the heap left by the previous pass is not charged to this one
        start = CLOCK()
        results = [segslip.stride(leg, heights[i], speeds[i], angles[i], ground, losses=losses) for i in range(n)]
        best = min(best, CLOCK() - start)
    return best / n * 1e6, results


def requests(n: int, seed: int = 7):
    """Apex states around the paper's gait that complete a stride."""
    rng = np.random.default_rng(seed)
    angles = rng.uniform(20.0, 30.0, n)
    heights = np.cos(np.radians(angles)) + rng.uniform(0.08, 0.2, n)
    speeds = rng.uniform(1.2, 2.0, n)
    return heights, speeds, angles


def startup(cache_dir: str) -> float:
    code = ("import time; t = time.perf_counter(); import segslip; "
            "segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 25.0); print(time.perf_counter() - t)")
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def core_copy(name: str, refcount: bool, cache_dir: str):
    """A fresh copy of ``segslip._core`` imported as package ``name``, its compiled functions
    cached in ``cache_dir`` (empty: numba's cache index does not key on compile flags, so
    the copies must not share the package's cache); with ``refcount`` its
    ``jit_no_refcount`` functions are compiled as plain ``jit``. Returns its ``stance``."""
    folder = os.path.dirname(st.__file__)
    spec = importlib.util.spec_from_file_location(name, os.path.join(folder, "__init__.py"),
                                                  submodule_search_locations=[folder])
    package = importlib.util.module_from_spec(spec)
    sys.modules[name] = package
    spec.loader.exec_module(package)
    jit_module = importlib.import_module(f"{name}.jit")
    jit_module.CACHE_DIR = cache_dir  # read when each function is decorated
    if refcount:
        jit_module.jit_no_refcount = jit_module.jit
    return importlib.import_module(f"{name}.stance")


def nrt_speedup(heights, speeds, radians, ground, rounds: int) -> None:
    """The speed-up of ``_nrt=False``: the same kernel compiled with and without it."""
    print("\n_nrt=False (jit_no_refcount) against reference counting, the same kernel, two fresh copies:")
    with tempfile.TemporaryDirectory() as cache_off, tempfile.TemporaryDirectory() as cache_on:
        copies, compile_s = {}, {}
        for label, refcount, cache in (("_nrt=False", False, cache_off), ("refcount", True, cache_on)):
            copy = core_copy(f"_bench_core_{'on' if refcount else 'off'}", refcount, cache)
            p = core_parameters(LEGS["straight"], ground, DEFAULT_TOLERANCES)
            start = CLOCK()
            copy.stride_batch_serial(np.tile(p, (2, 1)), heights[:2], speeds[:2], radians[:2],
                                     np.empty((2, copy.N_OUT)))
            compile_s[label] = CLOCK() - start
            copies[label] = copy
        print(f"compile (import of the copy's first batch stride, CPU s): _nrt=False {compile_s['_nrt=False']:.1f}, "
              f"refcount {compile_s['refcount']:.1f}")
        print(f"{'leg':16} {'kernel':>8} {'_nrt=False us':>14} {'refcount us':>12} {'speed-up':>9} {'same bits':>10}")
        for name, leg in LEGS.items():
            for kernel, losses in (("losses", True), ("apex", False)):
                p = core_parameters(leg, ground, DEFAULT_TOLERANCES, losses=losses)
                times = {label: math.inf for label in copies}
                outs = {}
                for _ in range(rounds):  # interleaved: a burst of load hits both sides
                    for label, copy in copies.items():
                        us, outs[label] = kernel_time(p, heights, speeds, radians, repeats=2, core=copy)
                        times[label] = min(times[label], us)
                same = np.array_equal(outs["_nrt=False"], outs["refcount"], equal_nan=True)
                print(f"{name:16} {kernel:>8} {times['_nrt=False']:14.2f} {times['refcount']:12.2f} "
                      f"{times['refcount'] / times['_nrt=False']:8.2f}x {str(same):>10}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--strides", type=int, default=1000)
    parser.add_argument("--scipy-strides", type=int, default=None, help="default: the same as --strides")
    parser.add_argument("--kernel-only", action="store_true",
                        help="the compiled kernel alone (with losses / apex-only), best of --rounds")
    parser.add_argument("--rounds", type=int, default=4,
                        help="interleaved rounds of the kernel and public timings (best of them is kept)")
    parser.add_argument("--no-nrt", action="store_true",
                        help="skip the comparison with reference counting on (two fresh compiles of the core)")
    args = parser.parse_args()
    n = args.strides
    n_ref = args.scipy_strides or n
    heights, speeds, angles = requests(n)
    ground = segslip.Ground()
    if args.kernel_only:
        print(f"segslip {segslip.__version__}, {n} strides per leg, kernel us per stride (with losses / apex-only)")
        for name, leg in LEGS.items():
            full = min(kernel_time(core_parameters(leg, ground, DEFAULT_TOLERANCES), heights, speeds,
                                   np.radians(angles))[0] for _ in range(args.rounds))
            apex = min(kernel_time(core_parameters(leg, ground, DEFAULT_TOLERANCES, losses=False), heights, speeds,
                                   np.radians(angles))[0] for _ in range(args.rounds))
            print(f"{name:16} {full:8.2f} {apex:8.2f}")
        return
    print(f"segslip {segslip.__version__}, {n} strides per leg (scipy: {n_ref}), tolerances {DEFAULT_TOLERANCES}")
    print(f"{'leg':16} {'kernel us':>10} {'apex-only us':>13} {'stride() us':>12} {'scipy us':>10} "
          f"{'ratio':>8} {'ratio apex':>11} {'max |d apex|':>13} {'apex-only':>10} {'rel d loss':>11} {'ok':>6} "
          f"{'steps':>6} {'apex-only':>10}")
    kernel_times, public = {}, []
    radians = np.radians(angles)
    for name, leg in LEGS.items():
        segslip.stride(leg, 1.05, 1.6, 25.0, ground)  # warm-up: load the compiled stride outside the timing
        segslip.stride(leg, 1.05, 1.6, 25.0, ground, losses=False)
        kernel = apex_only = api_us = api_apex_us = math.inf
        for _ in range(args.rounds):  # interleaved, so that a burst of load on the machine hits both sides
            kernel_us, out = kernel_time(core_parameters(leg, ground, DEFAULT_TOLERANCES), heights, speeds,
                                         radians, repeats=2)
            apex_us, out_apex = kernel_time(core_parameters(leg, ground, DEFAULT_TOLERANCES, losses=False),
                                            heights, speeds, radians, repeats=2)
            call_us, api = public_time(leg, ground, heights, speeds, angles, losses=True, repeats=1)
            call_apex_us, _ = public_time(leg, ground, heights, speeds, angles, losses=False, repeats=1)
            kernel, apex_only = min(kernel, kernel_us), min(apex_only, apex_us)
            api_us, api_apex_us = min(api_us, call_us), min(api_apex_us, call_apex_us)
        kernel_times[name] = kernel
        public.append((name, api_us, kernel, api_apex_us, apex_only))
        segslip.stride(leg, 1.05, 1.6, 25.0, ground, backend="scipy")  # warm-up
        start = CLOCK()
        reference = [segslip.stride(leg, heights[i], speeds[i], angles[i], ground, backend="scipy") for i in range(n_ref)]
        scipy_us = (CLOCK() - start) / n_ref * 1e6
        diffs = [max(abs(api[i].apex_height - reference[i].apex_height), abs(api[i].apex_speed - reference[i].apex_speed))
                 for i in range(n_ref) if api[i].ok and reference[i].ok]
        diffs_apex = [max(abs(out_apex[i, st.O_APEX_HEIGHT] - reference[i].apex_height),
                          abs(out_apex[i, st.O_APEX_SPEED] - reference[i].apex_speed))
                      for i in range(n_ref) if reference[i].ok and out_apex[i, st.O_STATUS] == st.OK]
        # relative differences of the leg and the ground loss (zero losses compared absolutely)
        diffs_loss = [abs(getattr(api[i], key) - getattr(reference[i], key)) / max(abs(getattr(reference[i], key)), 1e-14)
                      for i in range(n_ref) if api[i].ok and reference[i].ok for key in ("leg_loss", "ground_loss")]
        ok = sum(r.ok for r in api)
        steps = float(np.mean(out[:, st.O_STEPS]))
        steps_apex = float(np.mean(out_apex[:, st.O_STEPS]))
        print(f"{name:16} {kernel:10.2f} {apex_only:13.2f} {api_us:12.2f} {scipy_us:10.1f} {scipy_us / kernel:8.1f} "
              f"{scipy_us / apex_only:11.1f} {max(diffs, default=float('nan')):13.2e} "
              f"{max(diffs_apex, default=float('nan')):10.2e} {max(diffs_loss, default=float('nan')):11.2e} {ok:6d} "
              f"{steps:6.1f} {steps_apex:10.1f}")
    print(f"\n{'public call':16} {'stride() us':>12} {'kernel us':>10} {'x kernel':>9} "
          f"{'losses=False us':>16} {'apex-only us':>13} {'x kernel':>9}")
    for name, api_us, kernel, api_apex_us, apex_only in public:
        print(f"{name:16} {api_us:12.2f} {kernel:10.2f} {api_us / kernel:9.2f} {api_apex_us:16.2f} "
              f"{apex_only:13.2f} {api_apex_us / apex_only:9.2f}")
    straight = kernel_times["straight"]
    for name in ("linear-knee", "rotational-knee"):
        print(f"{name} / straight kernel time: {kernel_times[name] / straight:.2f}x")
    with tempfile.TemporaryDirectory() as cache:
        cold = startup(cache)
        warm = startup(cache)
    print(f"import + first stride: cold numba cache {cold:.2f} s, warm cache {warm:.2f} s "
          f"(compile: {cold - warm:.2f} s)")
    if not args.no_nrt:
        nrt_speedup(heights, speeds, radians, ground, args.rounds)


if __name__ == "__main__":
    main()
