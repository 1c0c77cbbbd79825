"""The ground's exact propagator over one stance step (docs/model.md "Ground", "Numerics").

The ground obeys a linear first-order equation driven by the leg force,
``bg lg_dot + rg lg = F(t)`` (docs/model.md "Ground"), and does not act back on the hip.
Its rate constant ``rg / bg`` is large on hard ground, so an explicit integrator would
spend most of its steps (and much of its error budget) resolving the fast decay of
``lg`` rather than the hip. Instead the stance integrator carries only the force's
integral over the current step as an extra state; the DOP853 continuous extension of
that integral, differentiated, is the force as a degree-6 polynomial in the step
fraction, ``F(t + h theta) = sum_j a_j theta^j``. This module advances the ground over
the step in closed form for that forcing: the deflection at the step's end, the damper
loss ``integral bg lg_dot^2`` (eq. 15) and the work ``integral F lg_dot``.

With ``mu = h rg / bg`` (the step in units of the ground's time constant) and
``e = F / rg - lg`` (the ground's lag, ``lg_dot = rg e / bg``), two forms are used, each
where it is free of cancellation:

* ``mu >= MU_STIFF``: ``lg = q(theta) + c exp(-mu theta)``, with ``q`` the polynomial
  particular solution (``q + q' / mu = P / rg``, a backward recurrence that damps
  rounding by ``j / mu``) and ``c = lg0 - q(0)`` the decaying transient; the integrals
  against ``exp(-mu theta)`` are the moments ``M_i = integral theta^i exp(-mu theta)``
  by their upward recurrence (stable for ``i <= 6 < mu`` ... in the sense of decaying
  error, since each step multiplies it by ``i / mu``).
* ``mu < MU_STIFF``: the power series of ``lg`` in ``theta`` (``lg' = mu e``), whose
  terms fall as ``mu^k / k!``; summed until that bound is below 1e-16 (at most
  ``SERIES_TERMS``).

The one-way contact (the ground only pushes) never acts here: ``F >= 0`` for ``l <= 1``
on every leg, so ``lg``, the force's exponentially weighted past, stays >= 0.
"""

import math

import numpy as np

from . import dop853 as rk
from .jit import jit_inline, jit_no_refcount
from .legforce import P_GROUND_DAMPER, P_GROUND_STIFFNESS

DEGREE = rk.INTERPOLATOR_POWER - 1  # the force polynomial's degree (6)
MU_STIFF = 1.0  # rg h / bg at and above which the particular-solution form is used
SERIES_TERMS = 20  # 1^19 / 19! < 1e-16: the series form to double precision below MU_STIFF

# slots of the ground scratch array (stance_workspace allocates N_GROUND floats)
G_DEFLECTION = 0  # lg at the start of the current step, then at its end
G_DAMPING = 1  # damper loss so far
G_WORK = 2  # work done on the ground so far
G_FORCE = 3  # a_0..a_6 of the current step's force polynomial
_G_SCALED = G_FORCE + DEGREE + 1  # the force polynomial on a sub-interval, zero-padded to SERIES_TERMS
_G_SERIES = _G_SCALED + SERIES_TERMS  # q (stiff) or g (series) coefficients
_G_LAG = _G_SERIES + SERIES_TERMS + 1  # the lag e's coefficients
_G_MOMENTS = _G_LAG + SERIES_TERMS  # M_0..M_6
N_GROUND = _G_MOMENTS + DEGREE + 1


def _monomial_map() -> np.ndarray:
    """DERIVATIVE[j, r]: d/dtheta of the dense form's row-r basis, coefficient of theta^j.

    ``dop853.dense_eval`` writes the interpolant as theta (Q0 + (1 - theta) (Q1 + theta
    (Q2 + ...))); expanding each Q_r's basis polynomial and differentiating gives the
    constant map from Q to the monomial coefficients of the interpolant's derivative."""
    power = rk.INTERPOLATOR_POWER
    out = np.zeros((power, power))
    theta = np.polynomial.Polynomial([0.0, 1.0])
    for r in range(power):
        basis = np.polynomial.Polynomial([1.0])
        for k in range(r, -1, -1):  # the factors that multiply Q_r, innermost first
            basis = basis * (theta if (power - 1 - k) % 2 == 0 else 1.0 - theta)
        derivative = basis.deriv().coef
        out[:derivative.size, r] = derivative
    return out


DERIVATIVE = _monomial_map()
# 1 / (k + 1): the integral of theta^k over [0, 1] (a table: no division in the loops)
MONOMIAL_INTEGRAL = 1.0 / np.arange(1.0, 2.0 * SERIES_TERMS + 1.0)


@jit_inline
def force_polynomial(Q, column, h, ground):
    """The step's force polynomial a_j (F(t + h theta) = sum a_j theta^j) from the
    continuous extension Q of the force's integral over the step (state ``column``)."""
    for j in range(DEGREE + 1):
        acc = 0.0
        for r in range(rk.INTERPOLATOR_POWER):
            acc += DERIVATIVE[j, r] * Q[r, column]
        ground[G_FORCE + j] = acc / h


@jit_inline
def _stiff_form(mu, rg, lg0, ground):
    """Particular solution and transient (mu >= MU_STIFF): fills q and the lag's slow
    part, the moments M_i; returns (lg at theta = 1, c, exp(-mu) - 1)."""
    a = _G_SCALED
    q = _G_SERIES
    lag = _G_LAG
    inv_mu = 1.0 / mu
    ground[q + DEGREE] = ground[a + DEGREE] / rg
    for j in range(DEGREE - 1, -1, -1):
        ground[q + j] = ground[a + j] / rg - inv_mu * (j + 1) * ground[q + j + 1]
    for j in range(DEGREE):
        ground[lag + j] = inv_mu * (j + 1) * ground[q + j + 1]  # P / rg - q, without cancellation
    ground[lag + DEGREE] = 0.0
    decay_minus_one = math.expm1(-mu)  # the one transcendental: exp(-mu) - 1 without cancellation
    decay = 1.0 + decay_minus_one
    moments = _G_MOMENTS
    ground[moments] = -decay_minus_one * inv_mu
    for i in range(1, DEGREE + 1):
        ground[moments + i] = (i * ground[moments + i - 1] - decay) * inv_mu
    transient = lg0 - ground[q]
    lg_end = transient * decay
    for j in range(DEGREE + 1):
        lg_end += ground[q + j]
    return lg_end, transient, decay_minus_one


@jit_inline
def _stiff_integrals(mu, transient, decay_minus_one, ground):
    """(integral P e, integral e^2) over theta in [0, 1] in the stiff form,
    e = slow lag - c exp(-mu theta)."""
    a = _G_SCALED
    lag = _G_LAG
    moments = _G_MOMENTS
    force_lag = 0.0
    lag_lag = 0.0
    force_decay = 0.0
    lag_decay = 0.0
    for i in range(DEGREE + 1):
        a_i = ground[a + i]
        e_i = ground[lag + i]
        force_decay += a_i * ground[moments + i]
        lag_decay += e_i * ground[moments + i]
        for j in range(DEGREE):  # the slow lag has degree DEGREE - 1
            weighted = ground[lag + j] * MONOMIAL_INTEGRAL[i + j]
            force_lag += a_i * weighted
            lag_lag += e_i * weighted
    # integral of exp(-2 mu theta) = (1 - exp(-2 mu)) / (2 mu), with 1 - E^2 = -(E - 1)(E + 1)
    decay_decay = -decay_minus_one * (2.0 + decay_minus_one) / (2.0 * mu)
    force_e = force_lag - transient * force_decay
    e_e = lag_lag - 2.0 * transient * lag_decay + transient * transient * decay_decay
    return force_e, e_e


@jit_inline
def _series_form(mu, rg, lg0, ground):
    """Power series in theta (mu < MU_STIFF): lg = sum g_k theta^k, lag e_k = a_k / rg - g_k.
    Returns (lg at theta = 1, integral P e, integral e^2)."""
    a = _G_SCALED
    g = _G_SERIES
    lag = _G_LAG
    terms = 1  # until mu^k / k! < 1e-16 (relative to lg's scale), and at least the forced terms
    bound = mu
    while terms < SERIES_TERMS and (bound >= 1e-16 or terms < DEGREE + 2):
        terms += 1
        bound *= mu / terms
    ground[g] = lg0
    lg_end = lg0
    for k in range(terms):
        ground[lag + k] = ground[a + k] / rg - ground[g + k]
        ground[g + k + 1] = mu * ground[lag + k] / (k + 1)
        lg_end += ground[g + k + 1]
    force_e = 0.0
    e_e = 0.0
    for i in range(terms):
        e_i = ground[lag + i]
        e_e += e_i * e_i * MONOMIAL_INTEGRAL[2 * i]
        for k in range(i + 1, terms):
            e_e += 2.0 * e_i * ground[lag + k] * MONOMIAL_INTEGRAL[i + k]
        if i <= DEGREE:
            for k in range(terms):
                force_e += ground[a + i] * ground[lag + k] * MONOMIAL_INTEGRAL[i + k]
    return lg_end, force_e, e_e


@jit_no_refcount
def ground_advance(p, lg0, h, theta_end, ground):
    """The ground from deflection lg0 over the first ``theta_end`` of a step of length h
    whose force polynomial is in ``ground[G_FORCE:]`` (docs/model.md "Ground", eqs. 14-15).

    Returns (lg at the end, damper loss, work done on the ground) over that interval,
    exact for the polynomial forcing. Compiled once, not inlined: the stance calls it
    from two places (the step and the trajectory samples)."""
    rg = p[P_GROUND_STIFFNESS]
    bg = p[P_GROUND_DAMPER]
    if not bg > 0.0:
        return 0.0, 0.0, 0.0  # no damper: no deflection is tracked, no loss (as the model's ground)
    span = h * theta_end
    scale = 1.0
    for k in range(DEGREE + 1):  # the polynomial in the sub-interval's own fraction
        ground[_G_SCALED + k] = ground[G_FORCE + k] * scale
        scale *= theta_end
    for k in range(DEGREE + 1, SERIES_TERMS):
        ground[_G_SCALED + k] = 0.0
    mu = span * rg / bg
    if mu >= MU_STIFF:
        lg_end, transient, decay_minus_one = _stiff_form(mu, rg, lg0, ground)
        force_e, e_e = _stiff_integrals(mu, transient, decay_minus_one, ground)
    else:
        lg_end, force_e, e_e = _series_form(mu, rg, lg0, ground)
    # lg_dot = rg e / bg: work = h' (rg / bg) integral P e, loss = h' (rg^2 / bg) integral e^2
    return lg_end, span * rg * rg / bg * e_e, span * rg / bg * force_e
