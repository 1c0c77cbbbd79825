"""Peak internal loads of a massless two-link leg over a passive stance, compiled
(docs/model.md "Internal forces").

Every load is a function of the leg length l alone (massless leg, point foot: the
ground force F(l) acts along the hip-foot line), and the passive stance sweeps l from 1
down to its minimum and back, so a load's peak over the stance is its peak |value| over
[min leg length, 1]: found here on a grid, refined by golden-section search around the
grid's best point. The loads (``LOAD_*``):

* knee torque: F d, with d = l1 l2 sin(phi) / l the knee's distance from the hip-foot
  line (``legforce.knee_torque``: the virtual-work torque F dl/dphi);
* thigh axial force: F cos(alpha1), alpha1 the hip-foot triangle's angle at the hip;
* shank axial force: F cos(alpha2), alpha2 its angle at the foot.

A straight leg carries F in both "segments" and no torque.
"""

import math

import numpy as np

from .jit import jit
from .legforce import P_KIND, P_SHANK, P_THIGH, STRAIGHT, knee_torque, leg_force

LOAD_KNEE_TORQUE = 0
LOAD_THIGH_AXIAL = 1
LOAD_SHANK_AXIAL = 2
N_LOADS = 3

_GOLDEN = 0.6180339887498949


@jit
def load_value(p, l, load):
    """One load of the leg at length l: ``LOAD_KNEE_TORQUE`` [m g l0], or an axial force
    [m g] (compression positive)."""
    if load == LOAD_KNEE_TORQUE:
        return knee_torque(p, l)
    force = leg_force(p, l)
    if int(p[P_KIND]) == STRAIGHT:
        return force
    l1 = p[P_THIGH]
    l2 = p[P_SHANK]
    if load == LOAD_THIGH_AXIAL:
        cosine = (l1 * l1 + l * l - l2 * l2) / (2.0 * l1 * l)
    else:
        cosine = (l2 * l2 + l * l - l1 * l1) / (2.0 * l2 * l)
    return force * min(1.0, max(-1.0, cosine))


@jit
def peak_load(p, l_low, l_high, load, n_grid, n_golden):
    """max |load(l)| over [l_low, l_high]: ``n_grid`` + 1 grid points (the ends
    included, so a peak at an end is exact), then ``n_golden`` golden-section steps on
    the two grid cells around the best one (the value's error is quadratic in the
    bracket left)."""
    width = (l_high - l_low) / n_grid
    best = -1.0
    best_l = l_low
    for i in range(n_grid + 1):
        l = l_low + width * i
        value = abs(load_value(p, l, load))
        if value > best:
            best = value
            best_l = l
    if not width > 0.0:
        return best
    lo = max(l_low, best_l - width)
    hi = min(l_high, best_l + width)
    x1 = hi - _GOLDEN * (hi - lo)
    x2 = lo + _GOLDEN * (hi - lo)
    f1 = abs(load_value(p, x1, load))
    f2 = abs(load_value(p, x2, load))
    for _ in range(n_golden):
        if f1 > f2:
            hi = x2
            x2 = x1
            f2 = f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = abs(load_value(p, x1, load))
        else:
            lo = x1
            x1 = x2
            f1 = f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = abs(load_value(p, x2, load))
    return max(best, f1, f2)


@jit
def peak_loads_rows(rows, min_lengths, n_grid, n_golden, out):
    """``peak_load`` of every load (columns of ``out``, ``LOAD_*``) for each packed leg
    row and its gait's shortest leg length; NaN where that length is not finite."""
    for i in range(rows.shape[0]):
        shortest = min_lengths[i]
        for load in range(N_LOADS):
            if math.isfinite(shortest) and shortest > 0.0:
                out[i, load] = peak_load(rows[i], min(shortest, 1.0), 1.0, load, n_grid, n_golden)
            else:
                out[i, load] = np.nan
