"""Lossy, actuated stance dynamics for the check of the passive approximation
(``segslip.cost.passive_check``; beyond the paper, docs/model.md "Losses" premise).

Unlike the passive stance (``stance``), the leg damper and the ground act back on the
hip here. The ground is a spring-damper in series with the leg along the leg axis,
joined to it by a massless junction: with L the distance from the hip to the original
contact point and lg >= 0 the ground deflection, the leg length is l = L + lg and the
junction balance

    gain F_s(l) - b_eff(l) l_dot = rg lg + bg lg_dot,   l_dot = L_dot + lg_dot,

with b_eff = b (dq/dl)^2 the damper on the spring's own coordinate reflected onto the
leg axis, gives lg_dot = (gain F_s - b_eff L_dot - rg lg) / (b_eff + bg) (bg > 0 keeps
it explicit). The actuator scales the spring force by gain = 1 + u during
decompression (phase 1, after L_dot = 0), so it injects u F_s l_dot and vanishes at
liftoff with the spring. Contact ends when the contact force G = gain F_s - b_eff l_dot
returns to zero.

State: X, Y, Xd, Yd (hip about the contact point), lg, actuator work, leg damper loss,
ground damper loss. Integrated by the compiled DOP853 of ``actuated_stance``; scipy's
implicit Radau drives the same right-hand side as the reference route (the junction is
stiff only when the ground damper is small).
"""

import math

from .jit import jit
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
    leg_force,
    spring_rate_factor,
)

N_STATE = 8
S_LG = 4
S_ACTUATOR_WORK = 5
S_LEG_LOSS = 6
S_GROUND_LOSS = 7


@jit
def junction(z, p, gain):
    """(G contact force, lg_dot, l_dot, L_dot, b_eff, F_s) at state z."""
    x = z[0]
    y = z[1]
    big_l = math.sqrt(x * x + y * y)
    big_l_dot = (x * z[2] + y * z[3]) / big_l
    lg = z[S_LG]
    l = big_l + lg
    spring = leg_force(p, l)
    rate = spring_rate_factor(p, l)
    b_eff = p[P_DAMPER] * rate * rate
    bg = p[P_GROUND_DAMPER]
    lg_dot = (gain * spring - b_eff * big_l_dot - p[P_GROUND_STIFFNESS] * lg) / (b_eff + bg)
    if lg <= 0.0 and lg_dot < 0.0:
        lg_dot = 0.0  # the ground only pushes: the junction rests on the undeformed ground
    l_dot = big_l_dot + lg_dot
    contact = gain * spring - b_eff * l_dot
    return contact, lg_dot, l_dot, big_l_dot, b_eff, spring


@jit
def actuated_rhs(z, p, actuator_gain, phase, out):
    """Right-hand side of the lossy, actuated stance; phase 1 = decompression."""
    gain = 1.0 + actuator_gain * phase
    contact, lg_dot, l_dot, big_l_dot, b_eff, spring = junction(z, p, gain)
    x = z[0]
    y = z[1]
    big_l = math.sqrt(x * x + y * y)
    out[0] = z[2]
    out[1] = z[3]
    out[2] = contact * x / big_l
    out[3] = contact * y / big_l - 1.0
    out[S_LG] = lg_dot
    out[S_ACTUATOR_WORK] = actuator_gain * phase * spring * l_dot
    out[S_LEG_LOSS] = b_eff * l_dot * l_dot
    out[S_GROUND_LOSS] = p[P_GROUND_DAMPER] * lg_dot * lg_dot


@jit
def contact_force(z, p, actuator_gain, phase):
    return junction(z, p, 1.0 + actuator_gain * phase)[0]


@jit
def leg_length(z):
    return math.sqrt(z[0] * z[0] + z[1] * z[1]) + z[S_LG]


@jit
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
