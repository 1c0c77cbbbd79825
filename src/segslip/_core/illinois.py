"""Illinois regula falsi, the two steps every bracketed root search of the core shares:
the event locators on a step's continuous extension (``events.locate_event``,
``actuated_stance.locate``) and the fixed-point bracket's refinement
(``fixedpoint._illinois``). Each caller keeps its own loop, stopping rule and function
evaluation; these are the arithmetic between evaluations.

Method: regula falsi, with the value at an end kept twice in a row halved (the Illinois
modification: Dowell & Jarratt, BIT 11 (1971) 168-174), which keeps the convergence
superlinear where plain regula falsi would stall on one end.
"""

from .jit import jit_inline


@jit_inline
def illinois_point(x_a, x_b, f_a, f_b):
    """The secant's zero through (x_a, f_a), (x_b, f_b), or the midpoint when it does not
    fall strictly between them (rounding, or equal values)."""
    x = (x_a * f_b - x_b * f_a) / (f_b - f_a)
    if not (min(x_a, x_b) < x < max(x_a, x_b)):
        x = 0.5 * (x_a + x_b)
    return x


@jit_inline
def illinois_update(x, f, replaces_b, x_a, x_b, f_a, f_b, side):
    """The bracket after evaluating f at x: x replaces end b when ``replaces_b`` (the
    caller's sign test), else end a; the end left twice in a row has its value halved.
    ``side`` remembers which end was replaced last (0 before the first update).
    Returns (x_a, x_b, f_a, f_b, side)."""
    if replaces_b:
        x_b = x
        f_b = f
        if side == 1:
            f_a *= 0.5
        side = 1
    else:
        x_a = x
        f_a = f
        if side == -1:
            f_b *= 0.5
        side = -1
    return x_a, x_b, f_a, f_b, side
