"""The Illinois steps the core's root searches share (``_core.illinois``): on functions
with known roots they converge superlinearly, and the halving rule is the textbook one."""

import math

import pytest

from segslip._core.illinois import illinois_point, illinois_update


def _solve(f, a, b, iterations=60):
    fa, fb, side = f(a), f(b), 0
    for count in range(1, iterations + 1):
        x = illinois_point(a, b, fa, fb)
        fx = f(x)
        if fx == 0.0 or abs(b - a) <= 4e-16 * max(1.0, abs(a)):
            return x, count
        a, b, fa, fb, side = illinois_update(x, fx, (fx < 0.0) == (fb < 0.0), a, b, fa, fb, side)
    return x, iterations


@pytest.mark.parametrize("f, a, b, root", [
    (lambda x: x**3 - 2.0, 0.0, 2.0, 2.0 ** (1.0 / 3.0)),
    (lambda x: math.cos(x) - x, 0.0, 1.0, 0.7390851332151607),  # the Dottie number
    (lambda x: math.exp(x) - 10.0, 0.0, 5.0, math.log(10.0)),
    (lambda x: (x - 0.3) * (x * x + 1.0), -4.0, 1.0, 0.3),
])
def test_converges_to_the_known_root(f, a, b, root):
    x, count = _solve(f, a, b)
    assert abs(x - root) <= 4.0 * math.ulp(root)  # double precision, a few ulps of rounding in f
    assert count <= 30  # superlinear: plain bisection needs ~50 halvings for this


def test_the_end_kept_twice_is_halved():
    # replacing end b twice: the second time f_a is halved (Illinois), the first time not
    state = illinois_update(1.0, 2.0, True, 0.0, 3.0, -4.0, 5.0, 0)
    assert state == (0.0, 1.0, -4.0, 2.0, 1)
    state = illinois_update(0.5, 1.0, True, *state[:4], state[4])
    assert state == (0.0, 0.5, -2.0, 1.0, 1)
    # then replacing a resets the run: nothing halved
    assert illinois_update(0.25, -1.0, False, *state[:4], state[4]) == (0.25, 0.5, -1.0, 1.0, -1)


def test_a_secant_point_outside_the_bracket_falls_back_to_the_midpoint():
    assert illinois_point(0.0, 1.0, 1.0, 1.0) == 0.5  # equal values: no secant zero
    assert illinois_point(0.0, 1.0, -1.0, 1.0) == 0.5
    assert illinois_point(2.0, 0.0, 3.0, -1.0) == pytest.approx(0.5)  # unordered ends
