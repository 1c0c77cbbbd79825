"""``fixedpoint._hermite_extremum``, where the hidden-pair search splits a bracket: the
cubic Hermite interpolant reproduces a cubic exactly (values and slopes at both ends),
so on a cubic its slope's zero is the cubic's own stationary point, in closed form."""

import math

import numpy as np
import pytest

from segslip._core import fixedpoint as fpc


def _cubic(roots):
    """f(x) = prod (x - root), its derivative, and its stationary points (closed form)."""
    a, b, c = roots
    s1, s2 = a + b + c, a * b + b * c + c * a

    def f(x):
        return (x - a) * (x - b) * (x - c)

    def df(x):
        return 3.0 * x * x - 2.0 * s1 * x + s2

    disc = math.sqrt(s1 * s1 - 3.0 * s2)
    return f, df, ((s1 - disc) / 3.0, (s1 + disc) / 3.0)


@pytest.mark.parametrize("roots, x0, x1", [
    ((0.2, 0.7, 2.0), 0.0, 1.0),       # a maximum between the first two roots
    ((1.5, 2.2, 4.0), 1.0, 3.0),       # a wider interval: the slopes scale with its width
    ((-3.0, -1.0, 0.5), -2.5, -1.2),   # negative x, the other sign of the slopes
    ((0.1, 0.15, 5.0), 0.0, 0.5),      # two close roots: the valley the hidden-pair search splits
])
def test_the_split_is_the_cubics_stationary_point(roots, x0, x1):
    f, df, stationary = _cubic(roots)
    assert df(x0) * df(x1) < 0.0  # one stationary point inside, as the caller guarantees
    expected = next(x for x in stationary if x0 < x < x1)
    found = fpc._hermite_extremum(x0, f(x0), df(x0), x1, f(x1), df(x1))
    # 48 halvings of the unit interval resolve 2^-48 ~ 3.6e-15 of the width; the slope's
    # coefficients round at ~1e-16 relative, which moves a simple zero by as little
    assert found == pytest.approx(expected, abs=1e-13 * (x1 - x0))


def test_a_slope_that_is_not_finite_gives_the_midpoint():
    assert fpc._hermite_extremum(0.0, 1.0, np.nan, 2.0, 1.0, -1.0) == 1.0
    assert fpc._hermite_extremum(0.0, np.inf, 1.0, 2.0, 1.0, -1.0) == 1.0
