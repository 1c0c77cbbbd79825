"""Closed forms: vertical hopping on a straight leg, and the ballistic flight.

Independent route: the stance of a vertical hop is half a period of a linear oscillator
about the static deflection, solved by hand; flight is a parabola. Rows H1, H2 of
docs/validation.md."""

import math

import numpy as np
from _page import check_row

from segslip import Ground, StraightLeg, stride
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters, stride_reference


def _hop_stance_time(r: float, height: float) -> float:
    """y'' = r (1 - y) - 1: y = 1 - 1/r + A cos(w t + phase); the time back at y = 1."""
    w = math.sqrt(r)
    v0 = -math.sqrt(2.0 * (height - 1.0))
    return 2.0 * (math.pi - math.atan2(-v0 / w, 1.0 / r)) / w


def test_vertical_hopping_stance_time():
    """H1: r = 20 dropped from 1.2, through the public API: ``stride`` at speed 1e-6 and
    touchdown angle 0 on both backends has the closed form's stance time (integrator rtol
    1e-11 compiled, 1e-12 scipy, and the speed's own effect 0.45 v^2 = 5e-13: the page's
    bound 1e-10 relative). Speed 0 exactly ends ``bounces_backward`` (liftoff demands a
    forward speed > 0); the kernel's event time there is the exact vertical hop, to the
    same bound."""
    r, height, speed = 20.0, 1.2, 1e-6
    expected = _hop_stance_time(r, height)
    leg = StraightLeg(r)
    compiled = stride(leg, height, speed, 0.0)
    scipy = stride(leg, height, speed, 0.0, backend="scipy")
    assert compiled.ok and scipy.ok, (compiled.reason, scipy.reason)
    compiled_error = abs(compiled.stance_time / expected - 1.0)
    scipy_error = abs(scipy.stance_time / expected - 1.0)
    check_row("H1", compiled.stance_time, compiled_error, scipy_error)

    vertical = stride(leg, height, 0.0, 0.0)
    assert vertical.status == "bounces_backward" and vertical.liftoff["xd"] == 0.0
    p = core_parameters(leg, Ground(), DEFAULT_TOLERANCES)
    out = np.empty(st.N_OUT)
    st.stride_kernel(p, height, 0.0, 0.0, out, np.empty((0, st.N_TRAJ_COLS)), 0)
    reference = np.empty(st.N_OUT)
    stride_reference(p, height, 0.0, 0.0, reference, leg=leg)
    assert abs(out[st.O_EVENT_TIME] / expected - 1.0) < 1e-10
    assert abs(reference[st.O_EVENT_TIME] / expected - 1.0) < 1e-10


def test_flight_is_ballistic():
    """H2: fall time sqrt(2 (h - cos theta)) and the rise time equal to the liftoff
    vertical speed (y'' = -1), to rounding."""
    result = stride(StraightLeg(20.0), 1.05, 1.6, 25.0)
    fall = math.sqrt(2.0 * (1.05 - math.cos(math.radians(25.0))))
    fall_error = abs(result.fall_time - fall)
    rise_error = abs(result.rise_time - result.liftoff["yd"])
    check_row("H2", fall_error, rise_error)
