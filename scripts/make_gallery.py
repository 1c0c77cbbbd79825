"""Regenerate the README gallery images in ``docs/gallery/``.

    .venv/bin/python scripts/make_gallery.py [--out docs/gallery]

The Fig. 2 analogues are the figures ``segslip paper`` makes (the study is run here,
with its defaults, into a temporary folder, ~20 s on 2 cores) and copied, shrunk to
stay under 150 KB. The others come from the public API (``segslip.plots``) on gaits
computed here: the periodic gait of the paper's linear-knee leg, the force laws of the
three leg kinds, the straight leg's family over touchdown angle at fixed energy, and a
three-stride animation. Headless: Agg only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")


import segslip  # noqa: E402
from segslip import plots  # noqa: E402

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


PAPER_FIGURES = {  # segslip paper's file -> gallery file
    "fig_linear_lambda_phi0.png": "paper_linear_lambda_phi0.png",
    "fig_linear_p1_p2.png": "paper_linear_p1_p2.png",
    "fig_rotational_lambda_phi0.png": "paper_rotational_lambda_phi0.png",
}


def paper_figures(out: Path) -> tuple[list[Path], str]:
    """Run ``segslip paper`` with its defaults; copy its maps, shrunk under MAX_BYTES."""
    import tempfile

    from PIL import Image

    from segslip.studies.paper import run_paper

    written = []
    with tempfile.TemporaryDirectory() as folder:
        summary = run_paper(folder)
        for source, target in PAPER_FIGURES.items():
            image = Image.open(Path(folder) / source).convert("RGB")
            scale = 1.0
            while True:
                size = (int(image.width * scale), int(image.height * scale))
                image.resize(size, Image.LANCZOS).quantize(colors=256).save(out / target, optimize=True)
                if (out / target).stat().st_size <= MAX_BYTES or scale < 0.3:
                    break
                scale *= 0.85
            written.append(out / target)
    return written, summary.get("headline", "")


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
    # the family's own title names the leg and the energy (from its meta)
    written.append(plots.save(plots.plot_family(table), out / "family.png", dpi=110))

    paper_written, headline = paper_figures(out)
    written += paper_written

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
    print(f"segslip paper: {headline}")
    return status


if __name__ == "__main__":
    sys.exit(main())
