"""The reference stride: scipy's DOP853, with its own force laws, dampers and events.

This backend shares no model code with the compiled core, so that agreement between the
two checks the model as well as the integrator (docs/model.md "Legs", "Dampers",
"Ground", "Bodies and phases"):

* **Force laws from the potentials.** Each spring's energy is written as a function of the
  leg length ``l`` through the law of cosines: the knee angle
  ``cos(phi) = (l1^2 + l2^2 - l^2) / (2 l1 l2)`` and, for the linear knee spring, its
  length ``lk = sqrt(a^2 + c^2 - 2 a c cos(phi))`` from its ends ``a = p1 l1`` and
  ``c = p2 l2``. The leg force ``F = -dV/dl`` and the rate ``dq/dl`` of the spring's own
  coordinate are obtained by complex-step differentiation, ``f'(x) = Im f(x + i h) / h``
  with ``h = 1e-30``: it has no subtractive cancellation, and its truncation error
  ``h^2 f'''/6`` is about 1e-60, so the derivative is exact to rounding (a tolerance
  finite differences cannot reach) without writing any derivative by hand. The core
  instead uses hand-derived closed forms and the identity ``lk^2 = A + B l^2``.
* **The leg's constants recomputed** from the leg's design parameters when the leg is
  given: segment lengths from ``l(phi0) = 1``, the spring constant under the stiffness
  normalisation (touchdown stiffness ``V''(1) = k (dq/dl)^2`` at the rest length), and
  the damper under the damping rule. Without the leg, they are read from the packed
  vector (and the linear spring's ``a c``, ``a^2 + c^2`` recovered from its ``A``, ``B``).
* **Its own events and outputs**: liftoff, hip on the ground, fold, over-extension and
  deepest compression as ``solve_ivp`` events, and the peak force by a grid and a bounded
  scalar maximisation.
* **An independent integrator and event locator**: ``scipy.integrate.solve_ivp``
  (DOP853, rtol = atol = 1e-12 on the hip state). The loss integrals and the ground
  deflection are small numbers (1e-6 to 1e-3): an absolute tolerance of 1e-12 on them
  would bound them only to ~1e-6 of themselves, making the reference the least accurate
  party, so their atol is 1e-16.

Only the layout of the packed parameter vector and of the output vector (slot indices and
status codes) is shared with the core, so that both backends feed one result layer.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._core import legforce as core
from .._core import stance as st

REFERENCE_RTOL = 1e-12
REFERENCE_ATOL = 1e-12
REFERENCE_LOSS_ATOL = 1e-16

#: complex step: the truncation error h^2 f'''/6 is far below rounding (docs above)
COMPLEX_STEP = 1e-30

# loss block of the reference state: leg damper loss, ground deflection, ground damper
# loss, work on the ground, integral of l1 l2 sin(phi) dt
_N_MECH = 4
_LOSS_LEG, _LOSS_DEFLECTION, _LOSS_GROUND_DAMPING, _LOSS_GROUND_WORK, _LOSS_MOBILITY = range(5)


def complex_step(function: Callable[[complex], complex], x: float) -> float:
    """df/dx at a real x by the complex step, ``Im f(x + i h) / h``.

    Parameters
    ----------
    function : callable
        Analytic in a neighbourhood of the real axis (written with ``cmath``).
    x : float
        Where to differentiate.

    Returns
    -------
    float
        The derivative, exact to rounding for ``h = COMPLEX_STEP``.

    Examples
    --------
    >>> round(complex_step(lambda z: z**3, 2.0), 12)
    12.0
    """
    return function(complex(x, COMPLEX_STEP)).imag / COMPLEX_STEP


@dataclass(frozen=True)
class ReferenceLeg:
    """A leg's potential, written through the law of cosines (docs/model.md "Legs").

    Parameters
    ----------
    kind : int
        ``core.STRAIGHT``, ``core.LINEAR_KNEE`` or ``core.ROTATIONAL_KNEE``.
    spring : float
        Spring constant on the spring's own coordinate: r, rk or c.
    damper : float
        Damper on the spring's own coordinate: b*, bk* or beta.
    thigh, shank : float
        Segment lengths l1, l2 (unused for a straight leg).
    rest_knee : float
        Rest knee angle phi0 [rad].
    ends_product, ends_square_sum : float
        ``a c`` and ``a^2 + c^2`` of the linear knee spring's ends.
    length_limits : tuple of float, optional
        (fold, over-extension) leg lengths; by default (|l1 - l2|, l1 + l2) for a knee leg.
    """

    kind: int
    spring: float
    damper: float
    thigh: float = 0.0
    shank: float = 0.0
    rest_knee: float = 0.0
    ends_product: float = 0.0
    ends_square_sum: float = 0.0
    length_limits: tuple[float, float] | None = None

    @property
    def segmented(self) -> bool:
        return self.kind != core.STRAIGHT

    def knee_cosine(self, l):
        """cos(phi) of the hip-knee-foot triangle (law of cosines); real or complex l."""
        return (self.thigh**2 + self.shank**2 - l * l) / (2.0 * self.thigh * self.shank)

    def coordinate(self, l):
        """The spring's own coordinate q(l): l, lk or phi (complex-analytic in l)."""
        if self.kind == core.STRAIGHT:
            return l
        cos_phi = self.knee_cosine(l)
        if self.kind == core.LINEAR_KNEE:
            return cmath.sqrt(self.ends_square_sum - 2.0 * self.ends_product * cos_phi)
        return cmath.acos(cos_phi)

    def rest_coordinate(self) -> float:
        """q at the free length l = 1, where the spring is relaxed."""
        return complex(self.coordinate(complex(1.0, 0.0))).real

    def potential(self, l):
        """Spring energy V(l) = k/2 (q(l) - q(1))^2."""
        return 0.5 * self.spring * (self.coordinate(l) - self.rest_coordinate()) ** 2

    def force(self, l: float) -> float:
        """Leg force F = -dV/dl by complex step (positive pushes the hip away)."""
        return -complex_step(self.potential, l)

    def rate(self, l: float) -> float:
        """dq/dl by complex step, so that q_dot = dq/dl * l_dot."""
        return complex_step(self.coordinate, l)

    def knee_angle(self, l: float) -> float:
        """phi(l) [rad]."""
        return math.acos(min(1.0, max(-1.0, self.knee_cosine(l))))

    def mobility_rate(self, l: float) -> float:
        """l1 l2 sin(phi(l)) (eq. 18 in leg-length units); 0 for a straight leg."""
        if not self.segmented:
            return 0.0
        cos_phi = self.knee_cosine(l)
        return self.thigh * self.shank * math.sqrt(max(0.0, 1.0 - cos_phi * cos_phi))

    @property
    def length_range(self) -> tuple[float, float]:
        """Leg lengths the mechanism reaches: (|l1 - l2|, l1 + l2) unless given."""
        if self.length_limits is not None:
            return self.length_limits
        if not self.segmented:
            return (-1.0, math.inf)
        return (abs(self.thigh - self.shank), self.thigh + self.shank)


def _design_geometry(leg) -> dict:
    """Segments and spring ends of a knee leg from its design (docs/model.md "Legs")."""
    knee = math.radians(leg.knee_angle)
    # l(phi0) = 1 by the law of cosines with l1 = lambda l2
    shank = 1.0 / math.sqrt(leg.segment_ratio**2 + 1.0 - 2.0 * leg.segment_ratio * math.cos(knee))
    thigh = leg.segment_ratio * shank
    geometry = dict(thigh=thigh, shank=shank, rest_knee=knee)
    if leg.knee_spring == "linear":
        a, c = leg.attachment[0] * thigh, leg.attachment[1] * shank
        geometry.update(ends_product=a * c, ends_square_sum=a * a + c * c)
    return geometry


def reference_leg(leg) -> ReferenceLeg:
    """The reference's own model of a public leg object, constants recomputed.

    Parameters
    ----------
    leg : StraightLeg or LinearKneeLeg or RotationalKneeLeg

    Returns
    -------
    ReferenceLeg
        Spring constant from the stiffness normalisation and damper from the damping rule
        (docs/model.md "Legs", "Dampers"), evaluated on the potential's own derivatives.

    Examples
    --------
    >>> from segslip import LinearKneeLeg
    >>> leg = LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6))
    >>> abs(reference_leg(leg).spring / leg.spring_constant - 1.0) < 1e-12
    True
    """
    kind = leg.code
    geometry = {} if kind == core.STRAIGHT else _design_geometry(leg)
    unit = ReferenceLeg(kind, 1.0, 0.0, **geometry)
    rate = unit.rate(1.0)  # dq/dl at touchdown: V''(1) = k rate^2 at the rest length
    normalization = getattr(leg, "normalization", "touchdown")
    spring = leg.stiffness / rate**2 if normalization == "touchdown" else leg.stiffness
    if leg.damping == "direct":
        damper = leg.damper
    elif leg.damping == "reflected":
        damper = 2.0 * leg.damping_ratio * math.sqrt(spring * rate**2) / rate**2
    else:  # "knee": unit mass on the spring's own coordinate
        damper = 2.0 * leg.damping_ratio * math.sqrt(spring)
    return ReferenceLeg(kind, spring, damper, **geometry)


def _leg_from_packed(p: np.ndarray) -> ReferenceLeg:
    """The reference leg read from a packed vector (when no leg object is given)."""
    kind = int(p[core.P_KIND])
    limits = (float(p[core.P_L_MIN]), float(p[core.P_L_MAX]))
    if kind == core.STRAIGHT:
        return ReferenceLeg(kind, float(p[core.P_SPRING]), float(p[core.P_DAMPER]), length_limits=limits)
    thigh, shank = float(p[core.P_THIGH]), float(p[core.P_SHANK])
    product = square_sum = 0.0
    if kind == core.LINEAR_KNEE:
        # lk^2 = A + B l^2 with B = a c / (l1 l2) and A = a^2 + c^2 - B (l1^2 + l2^2)
        product = float(p[core.P_LK_B]) * thigh * shank
        square_sum = float(p[core.P_LK_A]) + float(p[core.P_LK_B]) * (thigh**2 + shank**2)
    return ReferenceLeg(kind, float(p[core.P_SPRING]), float(p[core.P_DAMPER]), thigh, shank,
                        float(p[core.P_REST_KNEE]), product, square_sum, limits)


class _NonFiniteRate(Exception):
    """The right-hand side is not finite: no step size can integrate it (solve_ivp's own
    step control never stops on NaN, so the reference stops itself)."""

    def __init__(self, time: float):
        super().__init__(time)
        self.time = time


def _stance_rhs(model: ReferenceLeg, ground_stiffness: float, ground_damper: float):
    """Stance equations about the foot (docs/model.md "Bodies and phases", "Ground")."""

    def rhs(t, z):
        rates = _rates(z)
        if not all(math.isfinite(rate) for rate in rates):
            raise _NonFiniteRate(float(t))
        return rates

    def _rates(z):
        x, y, xd, yd = z[:4]
        l = math.hypot(x, y)
        force = model.force(l)
        l_dot = (x * xd + y * yd) / l
        q_dot = model.rate(l) * l_dot
        lg = z[_N_MECH + _LOSS_DEFLECTION]
        lg_dot = 0.0
        if ground_damper > 0.0:
            lg_dot = (force - ground_stiffness * lg) / ground_damper
            if lg <= 0.0 and lg_dot < 0.0:
                lg_dot = 0.0  # the ground only pushes
        return [xd, yd, force * x / l, force * y / l - 1.0,
                model.damper * q_dot * q_dot, lg_dot, ground_damper * lg_dot * lg_dot,
                force * lg_dot, model.mobility_rate(l)]

    return rhs


def _events(model: ReferenceLeg) -> list:
    """Terminal events in the order liftoff, hip on ground, fold, over-extension; then the
    non-terminal deepest compression (l_dot = 0 rising)."""
    low, high = model.length_range

    def event(function, terminal: bool, direction: float):
        function.terminal = terminal
        function.direction = direction
        return function

    return [
        event(lambda t, z: math.hypot(z[0], z[1]) - 1.0, True, 1.0),
        event(lambda t, z: z[1], True, -1.0),
        event(lambda t, z: math.hypot(z[0], z[1]) - low, True, -1.0),
        event(lambda t, z: math.hypot(z[0], z[1]) - high, True, 1.0),
        event(lambda t, z: z[0] * z[2] + z[1] * z[3], False, 1.0),
    ]


def _peak_force(model: ReferenceLeg, low: float, high: float) -> float:
    """max F over [low, high]: a 64-cell grid, then a bounded maximisation near its best."""
    from scipy.optimize import minimize_scalar

    grid = np.linspace(low, high, 65)
    values = [model.force(float(l)) for l in grid]
    best = int(np.argmax(values))
    if not model.segmented or high <= low:
        return float(values[best])
    left, right = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    refined = minimize_scalar(lambda l: -model.force(l), bounds=(left, right), method="bounded",
                              options={"xatol": 1e-12})
    return float(max(max(values), -refined.fun))


_FAILURE = {1: st.HIP_HITS_GROUND, 2: st.LEG_FOLDED, 3: st.LEG_OVEREXTENDED}


def stride_reference(p: np.ndarray, height: float, speed: float, touchdown_angle: float,
                     out: np.ndarray, dense_samples: int = 0, *, leg=None) -> np.ndarray | None:
    """One stride on scipy with the reference's own model; fills ``out`` like the
    compiled ``stride_kernel`` (docs/model.md "Bodies and phases").

    Parameters
    ----------
    p : numpy.ndarray
        The packed parameter vector (``core_parameters``): the ground constants, the time
        bound and, when ``leg`` is None, the leg's constants are read from it.
    height, speed : float
        Apex height [l0] and forward speed [sqrt(g l0)].
    touchdown_angle : float
        Leg angle from the vertical at touchdown [rad].
    out : numpy.ndarray
        Output vector of length ``N_OUT``, filled in place.
    dense_samples : int
        When > 0, also return that many trajectory rows (t, X, Y, Xd, Yd, lg).
    leg : StraightLeg or LinearKneeLeg or RotationalKneeLeg, optional
        The leg object: its constants are then recomputed from its design parameters
        (``reference_leg``) instead of read from ``p``.

    Returns
    -------
    numpy.ndarray or None
        The trajectory rows, or None.

    Examples
    --------
    >>> import math, numpy as np
    >>> from segslip import StraightLeg
    >>> from segslip.stride_map import core_parameters, DEFAULT_TOLERANCES
    >>> from segslip._core import stance as st
    >>> leg = StraightLeg(20.0)
    >>> out = np.empty(st.N_OUT)
    >>> _ = stride_reference(core_parameters(leg, None, DEFAULT_TOLERANCES), 1.05, 1.6,
    ...                      math.radians(25.0), out, leg=leg)
    >>> int(out[st.O_STATUS]) == st.OK
    True
    """
    from scipy.integrate import solve_ivp

    out[:] = np.nan
    out[st.O_STEPS] = 0.0
    out[st.O_REJECTED] = 0.0
    cos_td, sin_td = math.cos(touchdown_angle), math.sin(touchdown_angle)
    drop = height - cos_td
    if not drop > 0.0:
        out[st.O_STATUS] = st.NO_TOUCHDOWN
        return None
    fall_time = math.sqrt(2.0 * drop)
    foot_x = speed * fall_time + sin_td
    out[st.O_FALL_TIME] = fall_time
    out[st.O_FOOT_X] = foot_x
    out[st.O_TOUCHDOWN:st.O_TOUCHDOWN + 4] = (speed * fall_time, cos_td, speed, -fall_time)
    model = _leg_from_packed(p) if leg is None else reference_leg(leg)
    ground_stiffness = float(p[core.P_GROUND_STIFFNESS])
    z0 = np.zeros(_N_MECH + 5)
    z0[:4] = (-sin_td, cos_td, speed, -fall_time)
    max_time = p[core.P_MAX_STANCE_TIME] if p[core.P_MAX_STANCE_TIME] > 0.0 else st.MAX_STANCE_TIME
    atol = np.full(z0.size, REFERENCE_LOSS_ATOL)
    atol[:_N_MECH] = REFERENCE_ATOL
    try:
        solution = solve_ivp(_stance_rhs(model, ground_stiffness, float(p[core.P_GROUND_DAMPER])),
                             (0.0, max_time), z0, method="DOP853", rtol=REFERENCE_RTOL, atol=atol,
                             events=_events(model), dense_output=dense_samples > 0)
    except _NonFiniteRate as stop:
        out[st.O_STATUS] = st.STEP_SIZE_UNDERFLOW
        out[st.O_EVENT_TIME] = stop.time
        return None
    out[st.O_STEPS] = solution.t.size - 1
    ended = [i for i in range(4) if solution.t_events[i].size]
    if not ended:
        out[st.O_STATUS] = st.NO_LIFTOFF if solution.status == 0 else st.STEP_SIZE_UNDERFLOW
        out[st.O_EVENT_TIME] = solution.t[-1]
        return None
    first = min(ended, key=lambda i: solution.t_events[i][0])
    t_end = float(solution.t_events[first][0])
    out[st.O_EVENT_TIME] = t_end
    trajectory = None
    if dense_samples > 0:
        times = np.linspace(0.0, t_end, dense_samples)
        states = solution.sol(times)
        trajectory = np.column_stack([times, states[0], states[1], states[2], states[3],
                                      states[_N_MECH + _LOSS_DEFLECTION]])
    if first != 0:
        out[st.O_STATUS] = _FAILURE[first]
        return trajectory
    _fill_liftoff(out, model, solution, solution.y_events[0][0], t_end, fall_time, foot_x, ground_stiffness)
    return trajectory


def _fill_liftoff(out, model: ReferenceLeg, solution, z, t_end, fall_time, foot_x, ground_stiffness) -> None:
    """Liftoff state, the flight to the next apex and the stance's outputs."""
    x_lo, y_lo, xd_lo, yd_lo = z[:4]
    out[st.O_STANCE_TIME] = t_end
    out[st.O_LIFTOFF:st.O_LIFTOFF + 4] = (foot_x + x_lo, y_lo, xd_lo, yd_lo)
    if not yd_lo > 0.0:
        out[st.O_STATUS] = st.LIFTOFF_DESCENDING
        return
    if not xd_lo > 0.0:
        out[st.O_STATUS] = st.BOUNCES_BACKWARD
        return
    compressions = solution.y_events[4]
    min_length = min((math.hypot(row[0], row[1]) for row in compressions), default=1.0)
    stride_time = fall_time + t_end + yd_lo  # the rise to the apex takes yd_lo
    stride_length = foot_x + x_lo + xd_lo * yd_lo
    out[st.O_RISE_TIME] = yd_lo
    out[st.O_APEX_HEIGHT] = y_lo + 0.5 * yd_lo**2
    out[st.O_APEX_SPEED] = xd_lo
    out[st.O_STRIDE_TIME] = stride_time
    out[st.O_STRIDE_LENGTH] = stride_length
    out[st.O_MEAN_SPEED] = stride_length / stride_time
    out[st.O_MIN_LENGTH] = min_length
    out[st.O_PEAK_FORCE] = _peak_force(model, min_length, 1.0)
    if model.segmented:
        out[st.O_MIN_KNEE_ANGLE] = model.knee_angle(min_length)
    losses = z[_N_MECH:]
    out[st.O_LEG_LOSS] = losses[_LOSS_LEG]
    out[st.O_GROUND_DAMPING_LOSS] = losses[_LOSS_GROUND_DAMPING]
    out[st.O_GROUND_STORED] = 0.5 * ground_stiffness * losses[_LOSS_DEFLECTION] ** 2
    out[st.O_GROUND_WORK] = losses[_LOSS_GROUND_WORK]
    out[st.O_MOBILITY_INTEGRAL] = losses[_LOSS_MOBILITY]
    out[st.O_STATUS] = st.OK
