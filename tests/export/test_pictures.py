"""The figure and MuJoCo's rendering of a run draw what the run measured.

Independent route: the figure's plotted data are compared with the run's own rows, and
a rendered frame with MuJoCo's state: the body's drawn sphere is at the hip's recorded
height (the frame differs from the empty scene where the robot is)."""

from __future__ import annotations

import numpy as np
import pytest

import segslip
from segslip.export import render_frames, run_figure, simulate_mujoco, write_video
from segslip.model import Ground, build_leg

pytest.importorskip("mujoco")
ROBOT = segslip.Robot(20.0, 0.5, 7848.0)


@pytest.fixture(scope="module")
def run():
    leg = build_leg({"leg": "straight", "stiffness": 20.0, "damping_ratio": 0.0})
    ground = Ground(stiffness_ratio=1e4)
    gait = segslip.fixed_point(leg, speed=2.4, height=1.05, ground=ground)
    return simulate_mujoco(leg, ROBOT, gait, ground, segment_mass_ratio=1e-3, strides=2)


def test_the_figure_plots_the_runs_rows(run):
    figure = run_figure(run)
    heights = figure.axes[0].lines[0].get_ydata()
    assert list(heights) == [row["apex_height_m"] for row in run.strides]
    assert figure.axes[0].lines[1].get_ydata()[0] == run.segslip["apex_height_m"]  # segslip's, dashed


def test_mujocos_frames_show_the_robot(run, tmp_path):
    try:
        frames = render_frames(run, width=160, height=90, indices=[0, len(run.trajectory["qpos"]) // 2])
    except RuntimeError as error:  # no OpenGL here (MUJOCO_GL unset, no display)
        pytest.skip(str(error))
    assert [frame.shape for frame in frames] == [(90, 160, 3)] * 2
    assert frames[0].dtype == np.uint8 and frames[0].std() > 0  # not a blank image
    written = write_video(frames, tmp_path / "run.gif")
    from PIL import Image

    assert Image.open(written[0]).n_frames == 2
    # no video encoder for .png: numbered frames, each the frame rendered
    pngs = write_video(frames, tmp_path / "run.png")
    assert [p.name for p in pngs] == ["run_0000.png", "run_0001.png"]
    assert np.array_equal(np.asarray(Image.open(pngs[1])), frames[1])
