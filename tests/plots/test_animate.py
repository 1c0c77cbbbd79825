"""Stick-figure animation (segslip.plots.animate, ``segslip animate``): frame count and
size, the strides repeated exactly one stride length apart, ballistic flight in the
frames, and bad input named."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

import segslip
from segslip import plots
from segslip.cli import app

runner = CliRunner()
HEIGHT, SPEED, ANGLE = 1.05, 1.6, 25.0


@pytest.fixture(scope="module")
def leg():
    return segslip.LinearKneeLeg(stiffness=20.0, segment_ratio=1.0, knee_angle=110.0, attachment=(0.3, 0.6))


@pytest.fixture(scope="module")
def result(leg):
    out = segslip.stride(leg, HEIGHT, SPEED, ANGLE, trajectory=True)
    assert out.ok
    return out


def test_gif_has_the_frames_and_size_asked_for(tmp_path, leg, result):
    path = tmp_path / "run.gif"
    plots.animate(leg, result, path, strides=3, frames_per_stride=12, size=(6.0, 2.0), dpi=50,
                  deflection_scale=30.0)
    image = Image.open(path)
    assert image.n_frames == 3 * 12
    assert image.size == (300, 100)
    # every frame differs from the next (the hip moves), so Pillow merged none of them
    first = np.asarray(image.convert("L"))
    image.seek(1)
    assert (np.asarray(image.convert("L")) != first).any()


def test_frames_repeat_the_stride_shifted_by_its_length(result):
    frames = plots.animation_frames(result, strides=3, frames_per_stride=20)
    n = 20
    for k in (1, 2):
        # the shift is an exact multiple of the stride length (one addition of rounding)
        np.testing.assert_allclose(frames["x"][k * n:(k + 1) * n] - frames["x"][:n], k * result.stride_length,
                                   rtol=0, atol=1e-12)
        np.testing.assert_array_equal(frames["y"][k * n:(k + 1) * n], frames["y"][:n])
    # uniform in time over the whole run
    np.testing.assert_allclose(np.diff(frames["t"]), result.stride_time / n, rtol=1e-12)  # rounding only


def test_frames_follow_the_ballistic_flight_and_the_touchdown_angle(result):
    frames = plots.animation_frames(result, strides=1, frames_per_stride=50)
    falling = frames["t"] < result.fall_time
    # independent route: flight is ballistic from the apex, y = h - t^2/2, x = v t
    # (docs/model.md). Frames interpolate 25 flight samples linearly: error <= dt^2/8 * |y''|.
    dt = result.fall_time / 25
    np.testing.assert_allclose(frames["y"][falling], HEIGHT - frames["t"][falling] ** 2 / 2, atol=dt**2 / 8 + 1e-12)
    np.testing.assert_allclose(frames["x"][falling], SPEED * frames["t"][falling], atol=1e-12)  # linear: exact
    # the leg is held at the touchdown angle while falling
    np.testing.assert_allclose(frames["leg_angle"][falling], math.radians(ANGLE), atol=0)
    # in stance the foot is on the touchdown point x + sin(theta) (docs/model.md)
    touchdown = result.touchdown
    np.testing.assert_allclose(frames["foot_x"], touchdown["x"] + math.sin(math.radians(ANGLE)), atol=1e-9)
    assert frames["stance"].any() and (~frames["stance"]).any()


def test_cli_animate_writes_a_gif(tmp_path):
    path = tmp_path / "run.gif"
    done = runner.invoke(app, ["animate", "--angle", str(ANGLE), "--strides", "2", "--frames-per-stride", "8",
                               "--deflection-scale", "20", "-o", str(path), "--dpi", "40"])
    assert done.exit_code == 0, done.output
    assert Image.open(path).n_frames == 16


def test_cli_animate_at_the_fixed_point(tmp_path):
    pytest.importorskip("segslip.gaits")
    path = tmp_path / "run.gif"
    done = runner.invoke(app, ["animate", "--strides", "1", "--frames-per-stride", "5", "-o", str(path),
                               "--dpi", "30"])
    assert done.exit_code == 0, done.output
    assert Image.open(path).n_frames == 5


@pytest.mark.skipif(shutil.which("ffmpeg") is not None, reason="ffmpeg present: mp4 is written")
def test_mp4_without_ffmpeg_is_bad_input(tmp_path):
    done = runner.invoke(app, ["animate", "--angle", "25", "-o", str(tmp_path / "run.mp4")])
    assert done.exit_code == 2 and "ffmpeg" in done.output


@pytest.mark.parametrize("args, message", [
    (["--strides", "0"], "--strides"),
    (["--frames-per-stride", "1"], "--frames-per-stride"),
    (["--deflection-scale", "-1"], "deflection_scale"),
    (["--knee-side", "up"], "--knee-side"),
    (["-o", "run.avi"], "must end in"),
])
def test_cli_animate_bad_input(args, message):
    done = runner.invoke(app, ["animate", "--angle", "25", *args])
    assert done.exit_code == 2, done.output
    assert message in done.output


def test_failed_stride_is_not_animated(leg):
    failed = segslip.stride(leg, 1.05, 0.3, 60.0, trajectory=True)
    assert not failed.ok
    with pytest.raises(ValueError):
        plots.animation_frames(failed)
