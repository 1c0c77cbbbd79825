"""Regenerate the MuJoCo images of docs/simulator.md in ``docs/gallery/``.

    MUJOCO_GL=egl .venv/bin/python scripts/make_mujoco_images.py [--out docs/gallery]

The tutorial's 20 kg robot with its recommended design (lambda = 0.956, phi0 = 105.9 deg,
3.5 m/s, 0.525 m apex), damping_ratio 0 and stiff contact (ground_stiffness_ratio 1e6):
``mujoco.png``, MuJoCo's own offscreen rendering of a stance, and ``mujoco_strides.png``,
the run's strides beside segslip's fixed point. Headless: MUJOCO_GL=egl or osmesa.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import segslip  # noqa: E402
from segslip.export import render_frames, run_figure, simulate_mujoco  # noqa: E402
from segslip.model import Ground, build_leg  # noqa: E402

ROBOT = segslip.Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/gallery")
    out = Path(parser.parse_args(argv).out)
    leg = build_leg({"leg": "linear-knee", "stiffness": ROBOT.relative_stiffness, "segment_ratio": 0.956,
                     "knee_angle": 105.9, "damping_ratio": 0.0})
    ground = Ground(stiffness_ratio=1e6)
    gait = segslip.fixed_point(leg, speed=ROBOT.from_si(3.5, "speed"), height=0.525 / 0.5, ground=ground)
    run = simulate_mujoco(leg, ROBOT, gait, ground, strides=10)
    run_figure(run).savefig(out / "mujoco_strides.png", dpi=80)
    stance = [k for k, on in enumerate(run.trajectory["in_stance"]) if on]
    frame = render_frames(run, indices=[stance[len(stance) // 5]])[0]  # early in the first stance
    from PIL import Image

    Image.fromarray(frame).save(out / "mujoco.png", optimize=True)
    print(run.status, {key: f"{value:+.4f}" for key, value in run.difference.items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
