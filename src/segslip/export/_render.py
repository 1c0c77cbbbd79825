"""Pictures of a MuJoCo run from MuJoCo's own offscreen renderer: frames, a GIF, a
screenshot. Headless machines need an offscreen OpenGL: ``MUJOCO_GL=egl`` (or osmesa)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._simulate import MujocoRun, require_mujoco

#: the camera looks at the hip from the side (MuJoCo's azimuth 90: along +y), slightly
#: from above, from this many leg lengths away
CAMERA_DISTANCE = 3.0


def render_frames(run: MujocoRun, *, width: int = 640, height: int = 360, every: int = 4,
                  indices=None):
    """MuJoCo's images of the run's recorded states, the camera following the hip.

    Parameters
    ----------
    run : MujocoRun
        A run of ``simulate_mujoco`` (its ``xml`` and ``trajectory``).
    width, height : int
        Pixels.
    every : int
        Render every this many recorded states.
    indices : sequence of int, optional
        Render these recorded states instead.

    Returns
    -------
    list of numpy.ndarray
        RGB images, height x width x 3, uint8.

    Raises
    ------
    RuntimeError
        When MuJoCo has no OpenGL context here (no display, and MUJOCO_GL unset or its
        library missing): set ``MUJOCO_GL=egl`` or ``osmesa``.
    """
    mujoco = require_mujoco()
    if not run.xml or not run.trajectory.get("qpos"):
        return []
    model = mujoco.MjModel.from_xml_string(run.xml)
    data = mujoco.MjData(model)
    leg_length = float(run.options["robot"]["leg_length_m"])
    try:
        renderer = mujoco.Renderer(model, height, width)
    except Exception as error:  # noqa: BLE001 - MuJoCo raises several kinds when OpenGL is missing
        raise RuntimeError(f"MuJoCo cannot render here ({error}); set MUJOCO_GL=egl or MUJOCO_GL=osmesa") from None
    camera = mujoco.MjvCamera()
    camera.azimuth, camera.elevation, camera.distance = 90.0, -8.0, CAMERA_DISTANCE * leg_length
    frames = []
    try:
        states = run.trajectory["qpos"]
        chosen = states[::max(1, int(every))] if indices is None else [states[k] for k in indices]
        for qpos in chosen:
            data.qpos[:] = qpos
            mujoco.mj_forward(model, data)
            camera.lookat[:] = (qpos[0], 0.0, 0.6 * leg_length)
            renderer.update_scene(data, camera=camera)
            frames.append(np.array(renderer.render(), copy=True))
    finally:
        renderer.close()
    return frames


def write_video(frames, path: str | Path, fps: float = 25.0) -> list[Path]:
    """The frames as a GIF (Pillow), an MP4 (ffmpeg, where it is on the PATH), or
    otherwise as numbered PNG frames next to ``path`` (its stem + ``_0000.png``, ...): a
    ``.mp4`` without ffmpeg is written as frames too.

    Returns
    -------
    list of Path
        The files written.
    """
    import shutil
    import subprocess

    from PIL import Image

    path = Path(path)
    images = [Image.fromarray(frame) for frame in frames]
    if not images:
        return []
    if path.suffix.lower() == ".gif":
        images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        return [path]
    ffmpeg = shutil.which("ffmpeg")
    if path.suffix.lower() == ".mp4" and ffmpeg is not None:
        height, width = frames[0].shape[:2]
        command = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s",
                   f"{width}x{height}", "-r", f"{fps:g}", "-i", "-", "-pix_fmt", "yuv420p", "-vf",
                   "pad=ceil(iw/2)*2:ceil(ih/2)*2", str(path)]
        subprocess.run(command, input=b"".join(np.ascontiguousarray(f).tobytes() for f in frames), check=True)
        return [path]
    written = []
    for k, image in enumerate(images):
        frame = path.with_name(f"{path.stem}_{k:04d}.png")
        image.save(frame)
        written.append(frame)
    return written
