"""What a design can be limited by (docs/model.md "Constraints in design"): the
quantities of a sweep a designer constrains or trades off, and the constraints on them.

Two tables, the only place these facts live:

- ``QUANTITIES``: each quantity's name, what it is, its unit and SI quantity, which way
  is better, the stored outputs it is read from and the sweep option that stores them;
- ``CONSTRAINTS``: each constraint setting (``segslip.model.options``, group
  ``constraints``), the quantity it limits, which side, and its SI twin.

A constraint is judged on the same numbers the store holds, so a test (or a user) who
filters the store by hand excludes exactly the cells the index excludes. No numba and no
spec module here: ``_outputs`` reads these tables to decide what a sweep stores.

Adding a constraint takes one ``Setting`` (and its SI twin) in ``segslip.model.options``
and one row of ``CONSTRAINTS``; a new quantity, one row of ``QUANTITIES``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np


@dataclass(frozen=True)
class Quantity:
    """A number of each design that can be constrained or traded off.

    Parameters
    ----------
    name : str
        Its name (a stored output's, or a derived one's).
    long_name : str
        What it is, in words.
    unit : str
        Its dimensionless unit.
    si : str or None
        The ``Robot.unit`` quantity of its SI value (None: a pure number).
    better : str
        ``lower`` or ``higher``: which way a designer prefers.
    needs : tuple of str
        The stored outputs it is computed from.
    added_by : str
        The sweep option that stores them, as a user would type it.
    compute : callable or None
        ``arrays -> values`` for a derived quantity; None: the output ``needs[0]`` itself.
    """

    name: str
    long_name: str
    unit: str
    si: str | None
    better: str
    needs: tuple[str, ...]
    added_by: str
    compute: Callable[[Mapping[str, Any]], np.ndarray] | None = None

    def values(self, arrays: Mapping[str, Any]) -> np.ndarray:
        """Its value per design from a dataset or a mapping of output arrays (NaN where
        the design has no gait)."""
        if self.compute is not None:
            return np.asarray(self.compute(arrays), dtype=float)
        return _array(arrays[self.needs[0]])

    def missing(self, names) -> list[str]:
        """The outputs it needs that ``names`` (a store's outputs) lacks."""
        return [name for name in self.needs if name not in names]


def _array(values) -> np.ndarray:
    """A dataset variable or an array as a float numpy array."""
    return np.asarray(getattr(values, "values", values), dtype=float)


def _mean_power(arrays: Mapping[str, Any]) -> np.ndarray:
    """(leg_loss + ground_loss) / stride_time: the energy lost per stride over its time,
    what the SI companion ``mean_power_w`` is in watts."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return (_array(arrays["leg_loss"]) + _array(arrays["ground_loss"])) / _array(arrays["stride_time"])


_STANDARD = "every sweep"
#: the quantities, by name
QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    Quantity("cost_of_locomotion", "cost of locomotion e* (eq. 17)", "", None, "lower",
             ("cost_of_locomotion",), _STANDARD),
    Quantity("mobility", "mobility omega (eq. 18)", "", None, "higher", ("mobility",), _STANDARD),
    Quantity("peak_knee_torque", "peak knee torque over the stance", "m g l0", "torque", "lower",
             ("peak_knee_torque",), "internal_loads = true"),
    Quantity("peak_force", "peak leg force over the stance", "m g", "force", "lower", ("peak_force",), _STANDARD),
    Quantity("mean_power", "mean power lost (leg and ground losses per stride / stride time)", "m g sqrt(g l0)",
             "power", "lower", ("leg_loss", "ground_loss", "stride_time"), _STANDARD, _mean_power),
    Quantity("max_step_down", "largest step down survived for 50 strides, open loop", "l0", "length", "higher",
             ("max_step_down",), "robustness = true"),
    Quantity("viability_measure", "share of touchdown angles keeping the gait's apex viable", "", None, "higher",
             ("viability_measure",), "robustness = true"),
    Quantity("actuated_cost", "actuated cost: the actuator's positive work / stride length", "", None, "lower",
             ("actuated_cost",), "actuated = true"),
    Quantity("actuator_peak_power", "peak actuator power of the actuated gait", "m g sqrt(g l0)", "power", "lower",
             ("actuator_peak_power",), "actuated = true"),
)}


@dataclass(frozen=True)
class Constraint:
    """A limit on a quantity: ``quantity <= limit`` (``upper``) or ``>= limit`` (``lower``).

    Parameters
    ----------
    name : str
        The setting (dimensionless limit).
    si_name : str or None
        The setting of the same limit in SI (needs the robot), or None.
    quantity : str
        The ``QUANTITIES`` row it limits.
    side : str
        ``upper`` (a maximum) or ``lower`` (a minimum).
    """

    name: str
    si_name: str | None
    quantity: str
    side: str

    @property
    def of(self) -> Quantity:
        return QUANTITIES[self.quantity]

    def meets(self, values: np.ndarray, limit: float) -> np.ndarray:
        """Which values meet the limit (NaN never does)."""
        with np.errstate(invalid="ignore"):
            return values <= limit if self.side == "upper" else values >= limit

    def shortfall(self, value: float, limit: float) -> float:
        """How far ``value`` is from meeting the limit, relative to it (0 when met; 1 for
        a missing value), so an optimiser is pushed back towards admissible designs."""
        if not math.isfinite(value):
            return 1.0
        excess = value - limit if self.side == "upper" else limit - value
        return max(excess, 0.0) / max(abs(limit), 1e-12)


#: the constraints, in the order results list them
CONSTRAINTS: tuple[Constraint, ...] = (
    Constraint("max_knee_torque", "max_knee_torque_nm", "peak_knee_torque", "upper"),
    Constraint("max_leg_force", "max_leg_force_n", "peak_force", "upper"),
    Constraint("max_mean_power", "max_mean_power_w", "mean_power", "upper"),
    Constraint("min_step_down", "min_step_down_m", "max_step_down", "lower"),
    Constraint("min_viability_measure", None, "viability_measure", "lower"),
    Constraint("max_actuated_cost", None, "actuated_cost", "upper"),
    Constraint("max_actuator_power", "max_actuator_power_w", "actuator_peak_power", "upper"),
)
#: every constraint setting, dimensionless and SI
CONSTRAINT_SETTINGS: tuple[str, ...] = tuple(name for c in CONSTRAINTS for name in (c.name, c.si_name) if name)
#: a constraint setting -> its row
BY_SETTING: dict[str, Constraint] = {name: c for c in CONSTRAINTS for name in (c.name, c.si_name) if name}


@dataclass(frozen=True)
class Limit:
    """One constraint a spec gives: the row, the limit in the model's units, and what the
    user gave (the setting's name and value, in SI for an SI twin)."""

    constraint: Constraint
    value: float
    given_name: str
    given_value: float

    @property
    def name(self) -> str:
        return self.constraint.name

    def words(self) -> str:
        """e.g. ``max_knee_torque_nm = 40 (peak_knee_torque <= 0.4077 m g l0)``."""
        c = self.constraint
        unit = f" {c.of.unit}" if c.of.unit else ""
        relation = "<=" if c.side == "upper" else ">="
        return f"{self.given_name} = {self.given_value:g} ({c.quantity} {relation} {self.value:.4g}{unit})"


def given_constraints(option_values: Mapping[str, Any]) -> tuple[str, ...]:
    """The constraint settings set (not None) in a spec's options."""
    return tuple(name for name in CONSTRAINT_SETTINGS if option_values.get(name) is not None)


def limits(spec) -> list[Limit]:
    """The constraints ``spec`` gives, in ``CONSTRAINTS`` order, each limit in the model's
    units (an SI twin divided by the robot's unit once)."""
    opts = spec.option_values
    out = []
    for c in CONSTRAINTS:
        if opts.get(c.name) is not None:
            out.append(Limit(c, float(opts[c.name]), c.name, float(opts[c.name])))
        elif c.si_name and opts.get(c.si_name) is not None:
            given = float(opts[c.si_name])
            out.append(Limit(c, float(spec.robot.from_si(given, c.of.si)), c.si_name, given))
    return out


def check_given(chosen: Mapping[str, Any], typed: Mapping[str, str], robot) -> None:
    """Refuse a constraint given in both units, or in SI without a robot (one line naming
    what the user typed)."""
    for c in CONSTRAINTS:
        if c.si_name is None:
            continue
        both = [name for name in (c.name, c.si_name) if chosen.get(name) is not None]
        if len(both) == 2:
            unit = QUANTITIES[c.quantity].unit
            raise ValueError(f"give {typed.get(c.name, c.name)} [{unit}] or {typed.get(c.si_name, c.si_name)} "
                             "[SI], not both")
        if both == [c.si_name] and robot is None:
            raise ValueError(f"{typed.get(c.si_name, c.si_name)} is in SI and needs the robot ([robot] mass, "
                             f"leg_length, leg_stiffness; --mass --leg-length --leg-stiffness): give it, or "
                             f"{c.name} in the model's units")


def wants(option_values: Mapping[str, Any], quantity: str) -> bool:
    """Whether the options constrain ``quantity`` (its outputs are then stored)."""
    return any(option_values.get(name) is not None for name, c in BY_SETTING.items() if c.quantity == quantity)


def require_outputs(spec, names, what: str = "the store") -> None:
    """Refuse a constraint on a quantity whose outputs ``names`` lacks, naming the
    option that adds them."""
    for limit in limits(spec):
        missing = limit.constraint.of.missing(names)
        if missing:
            raise ValueError(f"{limit.given_name} limits {limit.constraint.quantity}, which {what} does not hold "
                             f"(no {', '.join(missing)}): run the sweep with [options] {limit.constraint.of.added_by} "
                             f"or with {limit.given_name} itself")


def meets_all(spec, arrays: Mapping[str, Any], shape) -> np.ndarray:
    """Which designs meet every constraint the spec gives (all, without one)."""
    keep = np.ones(shape, dtype=bool)
    for limit in limits(spec):
        keep &= limit.constraint.meets(limit.constraint.of.values(arrays), limit.value)
    return keep


def with_constraints(spec, given: Mapping[str, Any], typed: Mapping[str, str] | None = None):
    """``spec`` with the constraints ``given`` over its own (a limit given in one unit
    replaces the spec's limit of the same quantity in the other); ``None`` drops one.

    Raises
    ------
    ValueError
        An unknown constraint, or one limit given in both units, naming what was typed.
    """
    typed = dict(typed or {})
    unknown = sorted(set(given) - set(CONSTRAINT_SETTINGS))
    if unknown:
        raise ValueError(f"unknown constraint(s) {unknown} (valid: {', '.join(CONSTRAINT_SETTINGS)})")
    if not given:
        return spec
    check_given(given, typed, spec.robot)  # both units, or SI without a robot: refused by what was typed
    chosen = dict(given)
    for c in CONSTRAINTS:  # a limit given in one unit replaces the spec's in the other
        named = [name for name in (c.name, c.si_name) if name and given.get(name) is not None]
        if c.si_name and named:
            chosen.setdefault(c.si_name if named[0] == c.name else c.name, None)
    return spec.replace(options=chosen)
