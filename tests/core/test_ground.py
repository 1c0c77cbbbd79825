"""The ground's exact propagator (``segslip._core.ground``; docs/model.md "Ground", "Numerics").

Independent route: scipy's ``solve_ivp`` (Radau, rtol 1e-13) on the ground's equation
``bg lg_dot + rg lg = P(t)`` with its loss and work as quadrature states, for a given
polynomial force P; and numpy's exact polynomial fit of ``dop853.dense_eval`` for the map
from the continuous extension to the force polynomial.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from segslip._core import dop853 as rk
from segslip._core import ground as gr
from segslip._core import legforce as lf


def _params(rg: float, bg: float) -> np.ndarray:
    p = np.zeros(lf.N_PARAMS)
    p[lf.P_GROUND_STIFFNESS] = rg
    p[lf.P_GROUND_DAMPER] = bg
    return p


def _scipy_ground(rg, bg, coefficients, span, lg0):
    """(lg, damper loss, work) after ``span`` for F(s) = sum a_j (s / span)^j, by Radau."""
    force = np.polynomial.Polynomial(coefficients)

    def rhs(s, y):
        f = force(s / span)
        lg_dot = (f - rg * y[0]) / bg
        return [lg_dot, bg * lg_dot * lg_dot, f * lg_dot]

    sol = solve_ivp(rhs, (0.0, span), [lg0, 0.0, 0.0], method="Radau", rtol=1e-13, atol=1e-18)
    return sol.y[:, -1]


# force polynomials of a stance step's size and shape (F ~ 1-3, smooth on the step)
FORCES = [np.array([0.0, 0.9, 0.3, -0.05, 0.01, -0.002, 0.0003]), np.array([2.5, 0.1, -0.4, 0.02, 0.0, 0.0, 0.0])]


@pytest.mark.parametrize("mu", [0.01, 0.3, 0.9999, 1.0, 1.7, 4.0, 40.0, 400.0])
@pytest.mark.parametrize("coefficients", FORCES)
def test_ground_advance_matches_radau(mu, coefficients):
    """Route: scipy Radau on the ground equation; both closed forms (mu below and above
    MU_STIFF = 1), a transient from a mismatched start, and a sub-interval."""
    rg = 2000.0
    h = 0.05
    bg = h * rg / mu
    p = _params(rg, bg)
    scratch = np.zeros(gr.N_GROUND)
    scratch[gr.G_FORCE:gr.G_FORCE + gr.DEGREE + 1] = coefficients
    lg0 = 0.3 * coefficients[0] / rg + 1e-4  # off the quasi-static deflection: a transient
    for theta_end in (1.0, 0.37):
        expected = _scipy_ground(rg, bg, coefficients * theta_end ** np.arange(7), h * theta_end, lg0)
        lg, damping, work = gr.ground_advance(p, lg0, h, theta_end, scratch)
        # Radau at rtol 1e-13: the reference is good to ~1e-11 relative on these integrals
        assert lg == pytest.approx(expected[0], rel=1e-10, abs=1e-16)
        assert damping == pytest.approx(expected[1], rel=1e-9, abs=1e-18)
        assert work == pytest.approx(expected[2], rel=1e-9, abs=1e-18)


def test_branches_agree_at_the_switch():
    """Route: the two closed forms are the same function of mu; just below and at the
    switch they must agree to rounding (1e-10: the stiff form's backward recurrence
    amplifies the force coefficients' rounding by at most 6!/mu^6 = 720 at mu = 1, and the
    loss is a square of the small lag, ~1e-2 of F / rg here)."""
    rg, h = 500.0, 0.04
    coefficients = FORCES[0]
    results = []
    for mu in (gr.MU_STIFF * (1.0 - 1e-12), gr.MU_STIFF):
        scratch = np.zeros(gr.N_GROUND)
        scratch[gr.G_FORCE:gr.G_FORCE + 7] = coefficients
        results.append(gr.ground_advance(_params(rg, h * rg / mu), 1e-4, h, 1.0, scratch))
    for below, at in zip(*results):
        assert below == pytest.approx(at, rel=1e-10)


def test_no_damper_tracks_nothing():
    """Route: the model's ground with bg = 0 is tracked as no deflection and no loss
    (as the scipy reference's right-hand side, which sets lg_dot = 0 then)."""
    scratch = np.zeros(gr.N_GROUND)
    scratch[gr.G_FORCE:gr.G_FORCE + 7] = FORCES[0]
    assert gr.ground_advance(_params(2000.0, 0.0), 0.0, 0.05, 1.0, scratch) == (0.0, 0.0, 0.0)


def test_force_polynomial_is_the_dense_derivative():
    """Route: numpy's exact degree-7 fit of dense_eval's values, differentiated, equals
    h * the force polynomial built from the same coefficients Q."""
    rng = np.random.default_rng(3)
    Q = rng.normal(size=(rk.INTERPOLATOR_POWER, 2))
    h = 0.07
    thetas = np.linspace(0.0, 1.0, 12)
    values = np.empty(thetas.size)
    out = np.empty(2)
    for i, theta in enumerate(thetas):
        rk.dense_eval(np.zeros(2), Q, theta, out, 2)
        values[i] = out[1]
    derivative = np.polynomial.Polynomial.fit(thetas, values, 7, domain=[0, 1], window=[0, 1]).deriv()
    scratch = np.zeros(gr.N_GROUND)
    gr.force_polynomial(Q, 1, h, scratch)
    # a least-squares fit of an exact degree-7 polynomial with O(10) coefficients: rounding
    # amplified by the fit's conditioning (~1e4 on 12 equispaced points) stays below 1e-10
    assert np.allclose(scratch[gr.G_FORCE:gr.G_FORCE + 7] * h, derivative.coef[:7], rtol=0, atol=1e-10)
