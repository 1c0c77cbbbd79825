"""Regenerate the README gallery images in ``docs/gallery/``.

    .venv/bin/python scripts/make_gallery.py [--out docs/gallery]

Every image comes from the public API (``segslip.plots``) on gaits computed here:
the periodic gait of the paper's linear-knee leg, the force laws of the three leg
kinds, the straight leg's family over touchdown angle at fixed energy, a small design
map over segment ratio and knee angle, and a three-stride animation. PNGs are kept
under 150 KB (the script checks). Headless: Agg only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

import segslip  # noqa: E402
from segslip import plots  # noqa: E402
from segslip.status import Status  # noqa: E402

MAX_BYTES = 150_000
SPEED, HEIGHT = 1.6, 1.05  # apex speed [sqrt(g l0)] and height [l0] of the gallery gait
PAPER_LEG = dict(stiffness=20.0, segment_ratio=1.0, knee_angle=110.0, attachment=(0.3, 0.6), damping_ratio=0.1)


def periodic_stride(leg):
    """The fixed point at (SPEED, HEIGHT) and its stride with trajectory."""
    from segslip.gaits import fixed_point

    point = fixed_point(leg, speed=SPEED, height=HEIGHT)
    if not point.ok:
        raise SystemExit(f"no fixed point for the gallery gait: {point.reason}")
    result = segslip.stride(leg, point.apex_height, point.apex_speed, point.touchdown_angle_deg, trajectory=True)
    return point, result


def design_map(ratios, knee_angles, attachment=(0.3, 0.6)):
    """cost of locomotion, mobility and status of linear-knee designs at the gallery
    gait (a loop over fixed points; the sweep store's layout, built in memory)."""
    import xarray

    from segslip.cost import mobility_of
    from segslip.gaits import fixed_point

    shape = (len(ratios), len(knee_angles))
    cost = np.full(shape, np.nan)
    mobility = np.full(shape, np.nan)
    status = np.full(shape, Status.OK.code, dtype=int)
    for i, ratio in enumerate(ratios):
        for j, knee in enumerate(knee_angles):
            leg = segslip.LinearKneeLeg(20.0, ratio, knee, attachment=attachment, damping_ratio=0.1)
            point = fixed_point(leg, speed=SPEED, height=HEIGHT)
            if not point.ok or point.stride is None or not point.stride.ok:
                status[i, j] = Status.from_name(point.status).code if point.status != "ok" else \
                    Status.from_name(point.stride.status).code
                continue
            cost[i, j] = point.stride.cost_of_locomotion
            value = mobility_of(leg, point)
            mobility[i, j] = np.nan if value is None else value
    dims = ("segment_ratio", "knee_angle")
    return xarray.Dataset({"cost_of_locomotion": (dims, cost), "mobility": (dims, mobility),
                           "status": (dims, status)},
                          coords={"segment_ratio": np.asarray(ratios, float),
                                  "knee_angle": np.asarray(knee_angles, float)})


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs" / "gallery")
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    written = []

    leg = segslip.LinearKneeLeg(**PAPER_LEG)
    point, result = periodic_stride(leg)
    written.append(plots.save(plots.plot_gait(leg, result), out / "gait.png", dpi=110))

    legs = [segslip.StraightLeg(20.0), leg, segslip.RotationalKneeLeg(20.0, 1.0, 110.0)]
    written.append(plots.save(plots.plot_legs(legs), out / "legs.png", dpi=110))

    from segslip.gaits import family

    energy = SPEED**2 / 2 + HEIGHT
    table = family(segslip.StraightLeg(20.0), "touchdown_angle", 15.0, 35.0, energy=energy)
    written.append(plots.save(plots.plot_family(table.to_rows(), title=f"straight leg, r = 20, E = {energy:.3g}"),
                              out / "family.png", dpi=110))

    ratios = np.array([0.5, 0.65, 0.8, 1.0, 1.25, 1.55, 2.0])
    knees = np.arange(70.0, 171.0, 10.0)
    dataset = design_map(ratios, knees)
    written.append(plots.save(plots.plot_sweep(dataset, "cost_of_locomotion", x="segment_ratio", y="knee_angle",
                                               title="linear knee, p1 = 0.3, p2 = 0.6, gait (1.6, 1.05)"),
                              out / "sweep.png", dpi=110))

    gif = out / "run.gif"
    plots.animate(leg, result, gif, strides=3, frames_per_stride=24, fps=20, deflection_scale=20.0, dpi=60)
    written.append(gif)

    status = 0
    for path in written:
        size = path.stat().st_size
        flag = ""
        if path.suffix == ".png" and size > MAX_BYTES:
            flag, status = "  TOO BIG", 1
        print(f"{path}  {size / 1000:.0f} kB{flag}")
    print(f"gait: touchdown angle {point.touchdown_angle_deg:.4f} deg, eigenvalue {point.eigenvalue:.4f}, "
          f"cost of locomotion {result.cost_of_locomotion:.5f}")
    best = dataset["cost_of_locomotion"].where(dataset["status"] == Status.OK.code)
    at = best.argmin(...)
    print(f"map minimum: e* = {float(best.min()):.5f} at segment_ratio "
          f"{float(dataset.segment_ratio[at['segment_ratio']]):g}, knee_angle {float(dataset.knee_angle[at['knee_angle']]):g}")
    return status


if __name__ == "__main__":
    sys.exit(main())
