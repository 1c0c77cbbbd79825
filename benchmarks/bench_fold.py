"""Strides of rotational knees near collapse: what each outcome costs, and the folds
beside the scipy reference.

The rotational knee spring's force grows like 1/sqrt(l - l_min) as the knee folds, so a
stance that closes on the fold used to creep toward it under error control (~100 step
attempts, half rejected) until the fold event or a step-size underflow; the energy test
``events.fold_certain`` (docs/model.md "Numerics") now ends it as soon as the fold is
certain. This prints, over a grid of rotational-knee designs (segment ratio x rest knee
angle, the study's plane at r = 20) and 61 touchdown angles each, at the full search's
scan tolerances and at the leg's own: strides per status, us of CPU per stride, mean
accepted and rejected steps, and each status's share of the time. Then a few folded
strides on the scipy reference (``stride_reference``, rtol 1e-12) beside the kernel: its
status, steps and time, and the ratio.

Measured before the energy test, on the 733 rotational designs the study's full search
ran (181 angles each, scan tolerances): folded strides 55.6 us with 48.7 accepted and
58.7 rejected steps, 62 % of those scans' time; with it, 21.1 us, 22.6 and 18.2 steps.
Widening the band it is tried in from 1e-3 to 0.05 (``FOLD_CHECK_DISTANCE``), over the
study's 1,583 full-search designs: folded rotational strides 20.8 -> 10.1 us (22.2 + 17.5
-> 11.2 + 6.5 steps), the full search 0.99 -> 0.88 ms a design; here, leg_folded at the
scan tolerances 19.0 -> 9.2 us.

    python benchmarks/bench_fold.py [--ratios 15] [--angles 12] [--reference 2]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import segslip
from segslip._core import fixedpoint as fpc
from segslip._core import legforce as lf
from segslip._core import stance as st
from segslip.model import Status
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
from segslip.stride_map._reference import stride_reference

CLOCK = time.process_time
SPEED, HEIGHT = 1.6, 1.05  # the study's gait
SCAN_ANGLES = 61


def designs(n_ratios: int, n_angles: int) -> list:
    """Rotational knees over the study's plane: lambda 0.4-2.5 (log), phi0 60-170 deg."""
    return [segslip.RotationalKneeLeg(20.0, float(ratio), float(angle), damping_ratio=0.1)
            for ratio in np.geomspace(0.4, 2.5, n_ratios) for angle in np.linspace(60.0, 170.0, n_angles)]


def strides(legs, loose: bool):
    """Packed rows, apexes and touchdown angles of every design's scan."""
    rows = []
    for leg in legs:
        p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, losses=False)
        rows.append(fpc.loose_copy(p) if loose else p)
    lower, upper = fpc.angle_range(HEIGHT)
    angles = np.tile(np.linspace(lower, upper, SCAN_ANGLES), len(rows))
    params = np.repeat(np.array(rows), SCAN_ANGLES, axis=0)
    return params, np.full(angles.size, HEIGHT), np.full(angles.size, SPEED), angles


def by_status(params, heights, speeds, angles) -> None:
    """Per status: count, us per stride, steps, rejections, share of the time."""
    out = np.empty((angles.size, st.N_OUT))
    st.stride_batch_serial(params[:2], heights[:2], speeds[:2], angles[:2], out[:2])  # load the kernel
    start = CLOCK()
    st.stride_batch_serial(params, heights, speeds, angles, out)
    total = CLOCK() - start
    status = out[:, st.O_STATUS].astype(int)
    print(f"  {angles.size} strides, {total / angles.size * 1e6:.2f} us each, {total:.2f} s")
    for code in np.unique(status):
        rows = status == code
        part = np.empty((int(rows.sum()), st.N_OUT))
        start = CLOCK()
        st.stride_batch_serial(params[rows], heights[rows], speeds[rows], angles[rows], part)
        spent = CLOCK() - start
        print(f"  {Status.from_code(int(code)).value:20} {rows.sum():7d} strides {spent / rows.sum() * 1e6:7.2f} us "
              f"steps {part[:, st.O_STEPS].mean():6.1f} rejected {part[:, st.O_REJECTED].mean():6.1f} "
              f"share {spent / total * 100:5.1f} %")


def reference_folds(legs, count: int) -> None:
    """The first ``count`` folded strides at the leg's tolerances on scipy beside the kernel."""
    out, ref = np.empty(st.N_OUT), np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    lower, upper = fpc.angle_range(1.0)
    found = 0
    for leg in legs:
        p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES)
        if not p[lf.P_L_MIN] > 0.0:
            continue
        for angle in np.linspace(lower, upper, 31):
            st.stride_kernel(p, 1.0, 3.0, angle, out, traj, st.NO_SAMPLES)
            if int(out[st.O_STATUS]) != st.LEG_FOLDED:
                continue
            start = CLOCK()
            for _ in range(100):
                st.stride_kernel(p, 1.0, 3.0, angle, out, traj, st.NO_SAMPLES)
            kernel = (CLOCK() - start) / 100
            start = CLOCK()
            stride_reference(p, 1.0, 3.0, angle, ref, leg=leg)
            scipy = CLOCK() - start
            print(f"  lambda {leg.segment_ratio:.3g}, phi0 {leg.knee_angle:.0f} deg, angle {np.degrees(angle):.1f} deg: "
                  f"kernel {Status.from_code(int(out[st.O_STATUS])).value} at t {out[st.O_EVENT_TIME]:.6f} in "
                  f"{out[st.O_STEPS]:.0f} steps, {kernel * 1e6:.1f} us; scipy "
                  f"{Status.from_code(int(ref[st.O_STATUS])).value} at t {ref[st.O_EVENT_TIME]:.6f} in "
                  f"{ref[st.O_STEPS]:.0f} steps, {scipy:.2f} s; ratio {scipy / kernel:.0f}x")
            found += 1
            if found == count:
                return


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ratios", type=int, default=15, help="segment ratios of the design grid")
    parser.add_argument("--angles", type=int, default=12, help="rest knee angles of the design grid")
    parser.add_argument("--reference", type=int, default=2, help="folded strides run on scipy (~20 s each)")
    args = parser.parse_args()
    legs = designs(args.ratios, args.angles)
    print(f"segslip {segslip.__version__}: {len(legs)} rotational knees x {SCAN_ANGLES} touchdown angles "
          f"at apex speed {SPEED}, height {HEIGHT}")
    for loose, name in ((True, "scan tolerances (the full search's scan, apex only)"),
                        (False, "the leg's tolerances (apex only)")):
        print(name)
        by_status(*strides(legs, loose))
    if args.reference > 0:
        print("folded strides at apex speed 3.0, height 1.0, beside the scipy reference")
        reference_folds(legs, args.reference)


if __name__ == "__main__":
    main()
