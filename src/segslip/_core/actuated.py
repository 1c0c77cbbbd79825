"""Lossy, actuated stance dynamics (docs/model.md "Actuated gait"; beyond the paper).

Unlike the passive stance (``stance``), the leg damper and the ground act back on the
hip here. The ground is a spring-damper in series with the leg along the leg axis,
joined to it by a massless junction: with L the distance from the hip to the original
contact point, lg >= 0 the ground deflection and delta the stroke of a series actuator
(``REST_LENGTH``; 0 otherwise), the spring leg's own length is l = L + lg - delta and the
junction balance

    gain F_s(l) - b_eff(l) l_dot = rg lg + bg lg_dot,   l_dot = L_dot + lg_dot - delta_dot,

with b_eff = b (dq/dl)^2 the damper on the spring's own coordinate reflected onto the
leg axis, gives lg_dot = (gain F_s - b_eff (L_dot - delta_dot) - rg lg) / (b_eff + bg)
(bg > 0 keeps it explicit). The contact force along the leg is G = gain F_s - b_eff l_dot.

The actuators (the ``actuator`` setting; codes below), each of one magnitude u per gait:
  LEG_THRUST   gain = 1 + u from the deepest compression (phase 1) to liftoff: the
               actuator adds u F_s along the leg; power u F_s l_dot.
  HIP_TORQUE   a constant hip torque tau* = u over the whole stance (the paper's eq. 1):
               on the hip, the force u / L along e_theta = (Y, -X) / L; power u theta_dot.
  REST_LENGTH  a series actuator lengthens the spring's rest point by
               delta = u (1 - cos(pi c / T)) / 2 over the time T (``A_THRUST_TIME``)
               from the deepest compression (c the time since it), then holds it:
               power G delta_dot.
Liftoff is the vertical ground reaction falling through zero: the foot cannot pull on the
ground. It is G Y / L - u X / L^2 with the hip torque, and has the sign of G otherwise
(``liftoff_value``).

State: X, Y, Xd, Yd (hip about the contact point), lg, the actuator's positive work,
its negative work (as a positive number), leg damper loss, ground damper loss, and the
clock c (time since the phase started). Integrated by the compiled DOP853 of
``actuated_stance``; scipy's implicit Radau drives the same right-hand side as the
reference route.
"""

import math

from .jit import jit_inline
from .legforce import (
    LINEAR_KNEE,
    P_DAMPER,
    P_GROUND_DAMPER,
    P_GROUND_STIFFNESS,
    P_KIND,
    P_LK_A,
    P_LK_B,
    P_LK_REST,
    P_REST_KNEE,
    P_SPRING,
    STRAIGHT,
    knee_angle,
    knee_rate_factor,
    leg_force,
    spring_rate_factor,
)

N_STATE = 10
S_LG = 4
S_POSITIVE_WORK = 5
S_NEGATIVE_WORK = 6
S_LEG_LOSS = 7
S_GROUND_LOSS = 8
S_CLOCK = 9

# actuator codes (the order of ``segslip.cost.ACTUATORS``)
LEG_THRUST = 0
HIP_TORQUE = 1
REST_LENGTH = 2
# the actuator's parameter vector
A_KIND = 0
A_MAGNITUDE = 1
A_THRUST_TIME = 2
A_SAMPLES = 3  # points inside each step where the peaks are sampled (``actuated_stance``)
N_ACTUATOR = 4
#: the samples of a reported stride: the peaks then agree with a 200,001-point scan of a
#: scipy DOP853 solution at rtol 1e-13 to ~1e-5 relative (3 samples: ~1e-3)
PEAK_SAMPLES = 16


@jit_inline
def drive(a, phase, clock):
    """(gain, delta, delta_dot, hip torque) of the actuator a in a phase (0 compression,
    1 decompression; under REST_LENGTH 1 the ramp and 2 the hold)."""
    kind = int(a[A_KIND])
    u = a[A_MAGNITUDE]
    if kind == LEG_THRUST:
        return 1.0 + u * min(phase, 1.0), 0.0, 0.0, 0.0
    if kind == HIP_TORQUE:
        return 1.0, 0.0, 0.0, u
    if phase == 0.0:
        return 1.0, 0.0, 0.0, 0.0
    period = a[A_THRUST_TIME]
    if phase == 2.0 or clock >= period:
        return 1.0, u, 0.0, 0.0
    angle = math.pi * clock / period
    return 1.0, 0.5 * u * (1.0 - math.cos(angle)), 0.5 * u * math.pi / period * math.sin(angle), 0.0


@jit_inline
def junction(z, p, gain, delta, delta_dot):
    """(G contact force, lg_dot, l_dot, b_eff, F_s) at state z."""
    x = z[0]
    y = z[1]
    big_l = math.sqrt(x * x + y * y)
    big_l_dot = (x * z[2] + y * z[3]) / big_l
    lg = z[S_LG]
    l = big_l + lg - delta
    spring = leg_force(p, l)
    rate = spring_rate_factor(p, l)
    b_eff = p[P_DAMPER] * rate * rate
    bg = p[P_GROUND_DAMPER]
    lg_dot = (gain * spring - b_eff * (big_l_dot - delta_dot) - p[P_GROUND_STIFFNESS] * lg) / (b_eff + bg)
    if lg <= 0.0 and lg_dot < 0.0:
        lg_dot = 0.0  # the ground only pushes: the junction rests on the undeformed ground
    l_dot = big_l_dot + lg_dot - delta_dot
    contact = gain * spring - b_eff * l_dot
    return contact, lg_dot, l_dot, b_eff, spring


@jit_inline
def actuator_power(z, a, gain, delta_dot, torque, contact, spring, l_dot):
    """Power the actuator delivers to the runner."""
    kind = int(a[A_KIND])
    if kind == LEG_THRUST:
        return (gain - 1.0) * spring * l_dot
    if kind == HIP_TORQUE:
        x = z[0]
        y = z[1]
        return torque * (y * z[2] - x * z[3]) / (x * x + y * y)
    return contact * delta_dot


@jit_inline
def actuator_output(a, gain, torque, contact, spring):
    """The actuator's force [m g] (LEG_THRUST, REST_LENGTH: it carries G in series) or
    torque [m g l0] (HIP_TORQUE)."""
    kind = int(a[A_KIND])
    if kind == LEG_THRUST:
        return (gain - 1.0) * spring
    if kind == HIP_TORQUE:
        return torque
    return contact


@jit_inline
def actuated_rhs(z, p, a, phase, out):
    """Right-hand side of the lossy, actuated stance; phase 1 = decompression."""
    gain, delta, delta_dot, torque = drive(a, phase, z[S_CLOCK])
    contact, lg_dot, l_dot, b_eff, spring = junction(z, p, gain, delta, delta_dot)
    x = z[0]
    y = z[1]
    big_l2 = x * x + y * y
    big_l = math.sqrt(big_l2)
    out[0] = z[2]
    out[1] = z[3]
    out[2] = contact * x / big_l + torque * y / big_l2
    out[3] = contact * y / big_l - torque * x / big_l2 - 1.0
    out[S_LG] = lg_dot
    power = actuator_power(z, a, gain, delta_dot, torque, contact, spring, l_dot)
    out[S_POSITIVE_WORK] = max(power, 0.0)
    out[S_NEGATIVE_WORK] = max(-power, 0.0)
    out[S_LEG_LOSS] = b_eff * l_dot * l_dot
    out[S_GROUND_LOSS] = p[P_GROUND_DAMPER] * lg_dot * lg_dot
    out[S_CLOCK] = 1.0


@jit_inline
def liftoff_value(z, p, a, phase):
    """The liftoff test: the ground's vertical reaction on the foot (the leg is
    massless) under a hip torque, else the contact force G along the leg (the same zero
    while Y > 0, but not also zero where the hip reaches the ground, Y = 0)."""
    gain, delta, delta_dot, torque = drive(a, phase, z[S_CLOCK])
    contact = junction(z, p, gain, delta, delta_dot)[0]
    if torque == 0.0:
        return contact
    x = z[0]
    y = z[1]
    big_l2 = x * x + y * y
    return contact * y / math.sqrt(big_l2) - torque * x / big_l2


@jit_inline
def peaks_at(z, p, a, phase):
    """(actuator output, actuator power, knee angular speed) at state z (the knee's 0 on
    a straight leg)."""
    gain, delta, delta_dot, torque = drive(a, phase, z[S_CLOCK])
    contact, lg_dot, l_dot, b_eff, spring = junction(z, p, gain, delta, delta_dot)
    knee_speed = 0.0
    if int(p[P_KIND]) != STRAIGHT:
        l = math.sqrt(z[0] * z[0] + z[1] * z[1]) + z[S_LG] - delta
        knee_speed = knee_rate_factor(p, l) * l_dot
    return (actuator_output(a, gain, torque, contact, spring),
            actuator_power(z, a, gain, delta_dot, torque, contact, spring, l_dot), knee_speed)


@jit_inline
def spring_length(z, a, phase):
    """The spring leg's own length l = L + lg - delta."""
    delta = drive(a, phase, z[S_CLOCK])[1]
    return math.sqrt(z[0] * z[0] + z[1] * z[1]) + z[S_LG] - delta


@jit_inline
def spring_energy(p, l):
    """Energy in the leg spring at length l: r(1-l)^2/2, rk(lk-lk0)^2/2 or c(phi0-phi)^2/2."""
    kind = int(p[P_KIND])
    k = p[P_SPRING]
    if kind == STRAIGHT:
        return 0.5 * k * (1.0 - l) ** 2
    if kind == LINEAR_KNEE:
        lk = math.sqrt(max(p[P_LK_A] + p[P_LK_B] * l * l, 0.0))
        return 0.5 * k * (lk - p[P_LK_REST]) ** 2
    return 0.5 * k * (p[P_REST_KNEE] - knee_angle(p, l)) ** 2
