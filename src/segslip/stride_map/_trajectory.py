"""The samples of a whole stride for plots and animations: the falling flight, the stance
(the compiled stride's dense rows, ``layouts.TRAJECTORY``) and the rising flight."""

from __future__ import annotations

import math

import numpy as np

from .._core import legforce as core
from .._core import stance as st

_FLIGHT_SAMPLES = 25


def stride_trajectory(leg, out: np.ndarray, rows: np.ndarray, height: float, speed: float,
                touchdown_angle: float) -> dict:
    """Samples of the whole stride for plots: falling flight, stance, rising flight."""
    p = leg._p
    fall_time = out[st.O_FALL_TIME]
    foot_x = out[st.O_FOOT_X]
    t_fall = np.linspace(0.0, fall_time, _FLIGHT_SAMPLES, endpoint=False)
    pieces_t = [t_fall]
    pieces_x = [speed * t_fall]
    pieces_y = [height - 0.5 * t_fall**2]
    pieces_l = [np.ones_like(t_fall)]
    pieces_ground = [np.zeros_like(t_fall)]
    stance = np.vstack([np.array([[0.0, -math.sin(touchdown_angle), math.cos(touchdown_angle),
                                   speed, -fall_time, 0.0]]), rows])
    pieces_t.append(fall_time + stance[:, 0])
    pieces_x.append(foot_x + stance[:, 1])
    pieces_y.append(stance[:, 2])
    pieces_l.append(np.hypot(stance[:, 1], stance[:, 2]))
    pieces_ground.append(stance[:, 5])
    if out[st.O_STATUS] == st.OK:
        rise = out[st.O_RISE_TIME]
        t_rise = np.linspace(0.0, rise, _FLIGHT_SAMPLES)[1:]
        x_lo, y_lo, xd_lo, yd_lo = out[st.O_LIFTOFF:st.O_LIFTOFF + 4]
        pieces_t.append(fall_time + out[st.O_STANCE_TIME] + t_rise)
        pieces_x.append(x_lo + xd_lo * t_rise)
        pieces_y.append(y_lo + yd_lo * t_rise - 0.5 * t_rise**2)
        pieces_l.append(np.ones_like(t_rise))
        pieces_ground.append(np.zeros_like(t_rise))
    length = np.concatenate(pieces_l)
    in_stance = np.zeros(length.size, dtype=bool)
    in_stance[t_fall.size:t_fall.size + stance.shape[0]] = True
    force = np.where(in_stance, np.array([core.leg_force(p, float(l)) for l in length]), 0.0)
    torque = np.where(in_stance, np.array([core.knee_torque(p, float(l)) for l in length]), 0.0)
    result = {
        "t": np.concatenate(pieces_t),
        "x": np.concatenate(pieces_x),
        "y": np.concatenate(pieces_y),
        "leg_length": np.minimum(length, 1.0),
        "stance": in_stance,
        "leg_force": force,
        "knee_torque": torque,
        "ground_deflection": np.concatenate(pieces_ground),
        "foot_x": np.full(length.size, foot_x),
    }
    if leg.segment_lengths is not None:
        result["knee_angle_deg"] = np.degrees([core.knee_angle(p, float(l)) for l in result["leg_length"]])
    return result
