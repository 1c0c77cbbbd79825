"""Leg force laws F(l) on a packed parameter vector (docs/model.md "Legs").

A leg reaches the compiled core as a float64 vector ``p`` whose slots are named below;
``segslip.model.legs`` builds it. F > 0 pushes the hip away from the foot; l is the hip-foot
distance in units of the free leg length.
"""

import math

from .jit import jit, jit_inline

STRAIGHT = 0
LINEAR_KNEE = 1
ROTATIONAL_KNEE = 2

# Slots of the packed parameter vector.
P_KIND = 0
P_SPRING = 1  # spring constant on the spring's own coordinate: r, rk or c
P_THIGH = 2  # l1
P_SHANK = 3  # l2
P_REST_KNEE = 4  # phi0 [rad]
P_LK_A = 5  # lk^2 = A + B l^2 (linear knee spring, docs/model.md identity)
P_LK_B = 6  # B = p1 p2
P_LK_REST = 7  # lk0
P_DAMPER = 8  # damper on the spring's own coordinate: b*, bk or beta
P_L_MIN = 9  # |l1 - l2| (knee fully folded); -1 for the straight leg
P_L_MAX = 10  # l1 + l2 (knee straight); +inf for the straight leg
P_GROUND_STIFFNESS = 11  # rg
P_GROUND_DAMPER = 12  # bg*
P_SENSITIVITY = 13  # 1.0: integrate the variational equations too
P_RTOL = 14  # relative tolerance of the mechanical state
P_ATOL = 15
P_RTOL_LOSS = 16  # relative tolerance of the loss integrals and the ground state
P_ATOL_LOSS = 17
P_MAX_STANCE_TIME = 18  # time bound of a stance [sqrt(l0/g)]; <= 0 means the default
P_LOSSES = 19  # 1.0: integrate the loss integrals and the ground (0.0: the apex map only)
# 1.0: the stride's stance extrema (shortest leg, peak force, smallest knee angle) are not
# found: the fixed-point scans' strides (``fixedpoint.loose_copy``), which read the status
# and the apex only; those three outputs are then NaN
P_NO_EXTREMA = 20
N_PARAMS = 21

# Keeps acos/sqrt finite when a trial stage overshoots a fold; the fold event fires.
_COS_CLAMP = 1.0 - 1e-15
_MIN_SPRING_LENGTH = 1e-12


@jit_inline
def knee_cosine(p, l):
    """cos(phi) from the law of cosines, clamped into the open interval (-1, 1)."""
    l1 = p[P_THIGH]
    l2 = p[P_SHANK]
    c = (l1 * l1 + l2 * l2 - l * l) / (2.0 * l1 * l2)
    return min(_COS_CLAMP, max(-_COS_CLAMP, c))


@jit
def knee_angle(p, l):
    """Internal knee angle phi(l) [rad] of a segmented leg (180 deg = straight)."""
    return math.acos(knee_cosine(p, l))


@jit_inline
def force_and_slope(p, l):
    """(F(l), dF/dl) of the leg; the slope feeds the variational equations."""
    kind = int(p[P_KIND])
    k = p[P_SPRING]
    if kind == STRAIGHT:
        return k * (1.0 - l), -k
    if kind == LINEAR_KNEE:
        a_coef = p[P_LK_A]
        b_coef = p[P_LK_B]
        lk = math.sqrt(max(a_coef + b_coef * l * l, _MIN_SPRING_LENGTH**2))
        dlk = b_coef * l / lk
        d2lk = b_coef * a_coef / (lk * lk * lk)
        stretch = lk - p[P_LK_REST]
        return -k * stretch * dlk, -k * (dlk * dlk + stretch * d2lk)
    # rotational knee spring: torque c (phi0 - phi), F = torque * dphi/dl
    l1l2 = p[P_THIGH] * p[P_SHANK]
    cos_phi = knee_cosine(p, l)
    sin_phi = math.sqrt((1.0 - cos_phi) * (1.0 + cos_phi))
    phi = math.acos(cos_phi)
    dphi = l / (l1l2 * sin_phi)
    d2phi = (1.0 - l * cos_phi * dphi / sin_phi) / (l1l2 * sin_phi)
    deflection = p[P_REST_KNEE] - phi
    return k * deflection * dphi, k * (-dphi * dphi + deflection * d2phi)


@jit
def leg_force(p, l):
    """F(l) alone."""
    return force_and_slope(p, l)[0]


@jit
def spring_coordinate(p, l):
    """The spring's own coordinate q(l): l, lk or phi (docs/model.md "Legs")."""
    kind = int(p[P_KIND])
    if kind == STRAIGHT:
        return l
    if kind == LINEAR_KNEE:
        return math.sqrt(max(p[P_LK_A] + p[P_LK_B] * l * l, _MIN_SPRING_LENGTH**2))
    return knee_angle(p, l)


@jit_inline
def spring_rate_factor(p, l):
    """dq/dl: spring-coordinate rate per unit leg-length rate (q_dot = dq/dl * l_dot)."""
    kind = int(p[P_KIND])
    if kind == STRAIGHT:
        return 1.0
    if kind == LINEAR_KNEE:
        lk = math.sqrt(max(p[P_LK_A] + p[P_LK_B] * l * l, _MIN_SPRING_LENGTH**2))
        return p[P_LK_B] * l / lk
    return knee_rate_factor(p, l)


@jit
def knee_torque(p, l):
    """Knee torque [m g l0] that balances F by virtual work: tau dphi = F dl."""
    kind = int(p[P_KIND])
    if kind == STRAIGHT:
        return 0.0
    if kind == ROTATIONAL_KNEE:
        return p[P_SPRING] * (p[P_REST_KNEE] - knee_angle(p, l))
    return leg_force(p, l) / knee_rate_factor(p, l)


@jit_inline
def knee_rate_factor(p, l):
    """dphi/dl of a segmented leg (any knee spring)."""
    cos_phi = knee_cosine(p, l)
    sin_phi = math.sqrt((1.0 - cos_phi) * (1.0 + cos_phi))
    return l / (p[P_THIGH] * p[P_SHANK] * sin_phi)


@jit
def peak_force_on(p, l_low, l_high):
    """max F(l) over [l_low, l_high]: the stance sweeps l continuously from 1 down to
    its minimum and back, so this is the stance's peak leg force."""
    best = max(leg_force(p, l_low), leg_force(p, l_high))
    if int(p[P_KIND]) == STRAIGHT or l_high <= l_low:
        return best  # linear and monotone: the extreme is at the minimum length
    n_grid = 32
    best_l = l_low
    for i in range(n_grid + 1):
        l = l_low + (l_high - l_low) * i / n_grid
        f = leg_force(p, l)
        if f > best:
            best = f
            best_l = l
    # golden-section refinement around the best grid point (interior maxima)
    width = (l_high - l_low) / n_grid
    lo = max(l_low, best_l - width)
    hi = min(l_high, best_l + width)
    ratio = 0.6180339887498949
    x1 = hi - ratio * (hi - lo)
    x2 = lo + ratio * (hi - lo)
    f1 = leg_force(p, x1)
    f2 = leg_force(p, x2)
    for _ in range(60):
        if f1 > f2:
            hi = x2
            x2 = x1
            f2 = f1
            x1 = hi - ratio * (hi - lo)
            f1 = leg_force(p, x1)
        else:
            lo = x1
            x1 = x2
            f1 = f2
            x2 = lo + ratio * (hi - lo)
            f2 = leg_force(p, x2)
    return max(best, f1, f2)
