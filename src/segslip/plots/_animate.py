"""Stick-figure animations of several strides (GIF via Pillow, MP4 via ffmpeg), with
their sizes bounded before anything is allocated (``LIMITS``)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from ..model.files import written_whole
from ._gait import check_trajectory
from ._leg import leg_drawing
from ._style import KNEE_SIDES, PALETTE, check_limit, check_pixels, new_figure, style


def _check_counts(strides, frames_per_stride) -> tuple[int, int]:
    """Whole, positive and within ``LIMITS``: checked before any frame is computed."""
    for name, value, least in (("strides", strides, 1), ("frames_per_stride", frames_per_stride, 2)):
        try:
            whole = int(value)
        except (TypeError, ValueError, OverflowError):
            whole = None
        if isinstance(value, bool) or whole is None or whole != value:
            raise ValueError(f"{name} must be a whole number, got {value!r}")
        if value < least:
            raise ValueError(f"{name} must be >= {least}, got {value}")
        check_limit(name, int(value))
    check_limit("frames", int(strides) * int(frames_per_stride),
                f"frames = strides x frames_per_stride = {int(strides)} x {int(frames_per_stride)}")
    return int(strides), int(frames_per_stride)


def animation_frames(result, *, strides: int = 3, frames_per_stride: int = 40) -> dict[str, np.ndarray]:
    """Uniform-in-time samples of several strides for the animation.

    The stride in ``result`` (apex to apex) is repeated ``strides`` times, each copy
    shifted by the stride length in x (exact for a periodic gait; for any other stride
    the apex heights do not match and the picture says nothing about the next stride).
    In flight the leg swings, linearly in time over the rising flight, from its liftoff
    angle back to the touchdown angle and is held there while falling (docs/model.md:
    the leg is at the touchdown angle at touchdown).

    Parameters
    ----------
    result : StrideResult
        A stride computed with ``trajectory=True``.
    strides : int
        Strides to show, 1 to ``LIMITS["strides"]``.
    frames_per_stride : int
        Frames per stride, 2 to ``LIMITS["frames_per_stride"]``; ``strides x
        frames_per_stride`` at most ``LIMITS["frames"]`` (checked before anything else).

    Returns
    -------
    dict of numpy.ndarray
        ``t, x, y, foot_x, stance, ground_deflection, leg_angle``, each of length
        ``strides * frames_per_stride``.
    """
    strides, frames_per_stride = _check_counts(strides, frames_per_stride)
    trajectory = check_trajectory(result)
    if not result.ok:
        raise ValueError(f"cannot animate a failed stride (status {result.status}: {result.reason})")
    t = np.asarray(trajectory["t"])
    period = float(t[-1])
    local = np.linspace(0.0, period, frames_per_stride, endpoint=False)
    stance = np.asarray(trajectory["stance"], bool)
    t_touchdown, t_liftoff = float(t[stance][0]), float(t[stance][-1])
    x = np.interp(local, t, trajectory["x"])
    y = np.interp(local, t, trajectory["y"])
    deflection = np.interp(local, t, trajectory["ground_deflection"])
    in_stance = (local >= t_touchdown) & (local <= t_liftoff)
    angle_td = math.radians(result.inputs["touchdown_angle_deg"])
    lo = result.liftoff
    foot_x = float(trajectory["foot_x"][0])
    angle_lo = math.atan2(foot_x - lo["x"], lo["y"])  # negative: foot behind the hip
    angle = np.where(local < t_touchdown, angle_td, np.nan)
    rising = local > t_liftoff
    fraction = (local[rising] - t_liftoff) / max(period - t_liftoff, 1e-12)
    angle[rising] = angle_lo + (angle_td - angle_lo) * fraction
    in_stance_angle = np.arctan2(foot_x - x, y)
    angle = np.where(in_stance, in_stance_angle, angle)
    shift = float(result.stride_length)
    out = {"t": [], "x": [], "y": [], "foot_x": [], "stance": [], "ground_deflection": [], "leg_angle": []}
    for k in range(strides):
        out["t"].append(local + k * period)
        out["x"].append(x + k * shift)
        out["y"].append(y)
        out["foot_x"].append(np.full_like(local, foot_x + k * shift))
        out["stance"].append(in_stance)
        out["ground_deflection"].append(np.where(in_stance, deflection, 0.0))
        out["leg_angle"].append(angle)
    return {key: np.concatenate(value) for key, value in out.items()}


def animate(leg, result, path, *, strides: int = 3, frames_per_stride: int = 40, fps: float = 25.0,
            deflection_scale: float = 1.0, knee_side: str = "forward", size: tuple[float, float] | None = None,
            dpi: int = 100):
    """Write a stick-figure animation of several strides (GIF via Pillow; ``.mp4`` via
    ffmpeg, only where ``ffmpeg`` is on the PATH).

    Thigh and shank are drawn (straight leg: one bar), the spring between its attachment
    points, the hip path traced, and the ground dented under the foot by the ground
    deflection times ``deflection_scale`` (docs/model.md "Losses": the ground spring acts
    in series along the leg; it does not act back on the hip, so the dent is a picture
    of the ground state only). Frames: ``strides * frames_per_stride``, uniform in time.

    Parameters
    ----------
    leg : Leg
        The leg drawn.
    result : StrideResult
        Its stride, computed with ``trajectory=True``.
    path : str or Path
        ``.gif`` or ``.mp4``.
    strides, frames_per_stride : int
        As in ``animation_frames`` (bounded by ``LIMITS``).
    fps : float
        Frames per second, > 0.
    deflection_scale : float
        Exaggeration of the drawn ground dent, >= 0.
    knee_side : {"forward", "backward"}
        Which of the two knee positions is drawn.
    size : (float, float), optional
        Frame size [in] (default: from the path's extent); ``size x dpi`` at most
        ``LIMITS["pixels"]`` pixels.
    dpi : int
        Pixels per inch.

    Returns
    -------
    matplotlib.figure.Figure
        The figure of the last frame.

    Raises
    ------
    ValueError
        Bad input or a size beyond ``LIMITS``, before any frame is drawn or file written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"animation path must end in .gif or .mp4, got {path.name!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("writing .mp4 needs ffmpeg on the PATH (not found); write a .gif instead")
    if not (deflection_scale >= 0.0 and math.isfinite(deflection_scale)):
        raise ValueError(f"deflection_scale must be >= 0, got {deflection_scale}")
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    if knee_side not in KNEE_SIDES:
        raise ValueError(f"knee side must be one of {KNEE_SIDES}, got {knee_side!r}")
    _check_counts(strides, frames_per_stride)
    if size is not None:
        check_pixels(size, dpi)
    frames = animation_frames(result, strides=strides, frames_per_stride=frames_per_stride)
    n = frames["t"].size
    low = float(min(frames["x"].min(), frames["foot_x"].min())) - 0.4
    high = float(max(frames["x"].max(), frames["foot_x"].max())) + 0.4
    top = float(frames["y"].max()) + 0.25
    if size is None:
        width = min(max(4.0, (high - low) * 1.0), 10.0)
        # equal aspect: the axes box is (high - low) by (top + 0.2); leave room for labels
        size = (width, max(2.0, (width - 0.8) * (top + 0.2) / (high - low) + 0.9))
    check_pixels(size, dpi)
    # whole pixels, so the frame size is exactly round(size * dpi)
    size = (round(size[0] * dpi) / dpi, round(size[1] * dpi) / dpi)
    with style():
        fig = new_figure(size)
        fig.set_dpi(dpi)  # frames are grabbed from the canvas at the figure's own dpi
        FigureCanvasAgg(fig)
        ax = fig.subplots(1, 1)
        ax.set_xlim(low, high)
        ax.set_ylim(-0.2, top)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [l0]")
        ax.set_ylabel("y [l0]")
        (trace,) = ax.plot([], [], color=PALETTE[0], lw=1.0, alpha=0.7)
        ground_x = np.linspace(low, high, 400)
        (ground,) = ax.plot(ground_x, np.zeros_like(ground_x), color="0.3", lw=1.0)
        ground.set_gid("ground")
        parts_artists = {}
        for name, artist_style in (("thigh", dict(color="0.15", lw=2.6)), ("shank", dict(color="0.15", lw=2.6)),
                            ("leg", dict(color="0.15", lw=2.6)), ("spring", dict(color=PALETTE[1], lw=1.1)),
                            ("knee", dict(color="0.15", marker="o", ms=4, ls="none")),
                            ("hip", dict(color="0.15", marker="o", ms=8, ls="none"))):
            (artist,) = ax.plot([], [], solid_capstyle="round", zorder=4, **artist_style)
            artist.set_gid(name)
            parts_artists[name] = artist
        clock = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)
        title = f"{leg.kind} leg"
        if deflection_scale != 1.0:
            title += f"; ground deflection x{deflection_scale:g}"
        ax.set_title(title)
        with written_whole(path) as tmp:  # a failed write (a full disk) leaves no truncated file
            writer = None
            images = []
            if suffix == ".mp4":
                from matplotlib.animation import FFMpegWriter

                writer = FFMpegWriter(fps=fps)
                context = writer.saving(fig, str(tmp), dpi)
                context.__enter__()
            try:
                for i in range(n):
                    hip = np.array([frames["x"][i], frames["y"][i]])
                    angle = frames["leg_angle"][i]
                    if frames["stance"][i]:
                        foot = np.array([frames["foot_x"][i], 0.0])
                    else:
                        foot = hip + np.array([math.sin(angle), -math.cos(angle)])
                    parts = leg_drawing(leg, hip, foot, knee_side)
                    for name, artist in parts_artists.items():
                        if name == "hip":
                            artist.set_data([hip[0]], [hip[1]])
                        elif name in parts:
                            artist.set_data(parts[name][:, 0], parts[name][:, 1])
                        else:
                            artist.set_data([], [])
                    trace.set_data(frames["x"][: i + 1], frames["y"][: i + 1])
                    dent = frames["ground_deflection"][i] * deflection_scale
                    if dent > 0.0:
                        # the ground spring is compressed along the leg; show its vertical part
                        # as a smooth dent of width ~0.15 l0 centred under the foot
                        depth = dent * math.cos(angle)
                        shape = np.exp(-(((ground_x - foot[0]) / 0.06) ** 2))
                        ground.set_ydata(-depth * shape)
                        parts_artists["shank" if "shank" in parts else "leg"].set_data(
                            *np.vstack([parts["shank" if "shank" in parts else "leg"][:-1],
                                        [foot[0], foot[1] - depth]]).T)
                    else:
                        ground.set_ydata(np.zeros_like(ground_x))
                    clock.set_text(f"t = {frames['t'][i]:.2f} sqrt(l0/g)")
                    if writer is not None:
                        writer.grab_frame()
                    else:
                        fig.canvas.draw()
                        buffer = np.asarray(fig.canvas.buffer_rgba())
                        images.append(Image.fromarray(buffer[..., :3].copy()))
            finally:
                if writer is not None:
                    context.__exit__(None, None, None)
            if images:
                duration = int(round(1000.0 / fps))
                # a shared palette keeps the file small and avoids flicker between frames
                palette = images[len(images) // 2].quantize(colors=96, method=Image.Quantize.MEDIANCUT)
                quantized = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
                quantized[0].save(tmp, save_all=True, append_images=quantized[1:], duration=duration, loop=0,
                                  disposal=1, optimize=False)
    return fig

