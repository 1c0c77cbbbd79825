"""The layouts of the compiled core's flat arrays, each declared once, as a table.

A table lists an array's columns in order: the constant's name (without the array's
prefix), its width (consecutive slots), its unit and what it holds; for the stride's
outputs also the public field it is reported as. The index constants (``O_APEX_HEIGHT``,
``S_STATUS``, ``R_X``, ``B_XL``, ...) and the lengths (``N_OUT``, ...) are generated from
the tables as plain module-level ints: numba reads a global int when it compiles a
function and folds it as a constant, so an index from a table costs nothing in the
kernels. Everything above the core that reads these arrays (``StrideResult``,
``segslip.strides`` datasets, the fixed-point batches, the sweeps) iterates the tables
instead of listing slots again.

Adding a stride output (docs/extending.md)
------------------------------------------
1. One row in ``STRIDE_OUTPUTS`` below, before ``SPARE`` (which gives up a slot to it;
   with no spare slot left the vector grows, and ``N_OUT`` with it): its constant's name,
   width, unit and description, ``field`` (the name it is reported under), ``when``
   (``"ok"``: defined on a completed stride only; ``"reached"``: whenever the stride got
   that far) and ``per`` (``"knee"``: knee legs only). A value held in rad is reported
   in degrees, under a field named ``*_deg``.
2. The code computing it in the compiled stride (``stance.py``): ``out[O_<NAME>] = ...``
   where the stride knows it (``liftoff`` or ``record_losses`` for a completed one).
3. Its field in ``segslip.stride_map.StrideResult`` (``stride_map/_records.py``: the
   attribute and its docstring line; the record's field order is its JSON key order, so
   it is declared there, not generated). Importing ``segslip.stride_map`` fails, naming
   the field, until it is there.
4. Optionally, to store it in design sweeps too: an entry in ``segslip.sweep.OUTPUTS``
   (a change of the store's format, so a choice, not automatic).

Everything else follows from the row: the record's value (None where undefined), the
``strides()`` and ``fixed_point_grid`` datasets' variable, the fixed-point records, and
the sweep's output once declared there.
"""

from __future__ import annotations

from typing import NamedTuple


class Column(NamedTuple):
    """One column (``width`` consecutive slots) of a core array.

    Attributes
    ----------
    name : str
        The index constant without the array's prefix (``APEX_HEIGHT``: ``O_APEX_HEIGHT``).
    width : int
        Consecutive slots; the constant is the first.
    unit : str
        Of the value as the core holds it (dimensionless units of docs/model.md).
    description : str
        What it holds.
    field : str
        Stride outputs: the public field it is reported under ("" when it is not one
        number of the record: internal, or reported in another form).
    when : str
        Stride outputs with a field: ``ok`` (defined on a completed stride only, else
        None/NaN) or ``reached`` (defined whenever the stride got that far).
    per : str
        Stride outputs with a field: ``any`` leg, or ``knee`` legs only (None/NaN on a
        straight leg).
    """

    name: str
    width: int
    unit: str
    description: str
    field: str = ""
    when: str = "ok"
    per: str = "any"


def indices(prefix: str, table: tuple[Column, ...]) -> dict[str, int]:
    """The index constants of a table: ``prefix + name`` -> first slot.

    Parameters
    ----------
    prefix : str
        The array's prefix (``O_``).
    table : tuple of Column
        Its columns in order.

    Returns
    -------
    dict of str to int

    Examples
    --------
    >>> indices("X_", (Column("A", 1, "", ""), Column("B", 2, "", ""), Column("C", 1, "", "")))
    {'X_A': 0, 'X_B': 1, 'X_C': 3}
    """
    slots = {}
    start = 0
    for column in table:
        slots[prefix + column.name] = start
        start += column.width
    return slots


def width(table: tuple[Column, ...]) -> int:
    """Slots of a table's array.

    Parameters
    ----------
    table : tuple of Column

    Returns
    -------
    int
    """
    return sum(column.width for column in table)


# ---- the stride's status codes (``segslip.model.Status`` carries their names and messages) ----
OK = 0
NO_TOUCHDOWN = 1
HIP_HITS_GROUND = 2
LEG_FOLDED = 3
LEG_OVEREXTENDED = 4
LIFTOFF_DESCENDING = 5
BOUNCES_BACKWARD = 6
NO_LIFTOFF = 7
STEP_SIZE_UNDERFLOW = 8
N_STRIDE_CODES = STEP_SIZE_UNDERFLOW + 1
_CODES = ["OK", "NO_TOUCHDOWN", "HIP_HITS_GROUND", "LEG_FOLDED", "LEG_OVEREXTENDED", "LIFTOFF_DESCENDING",
          "BOUNCES_BACKWARD", "NO_LIFTOFF", "STEP_SIZE_UNDERFLOW", "N_STRIDE_CODES"]

# ---- the stance state vector (``stance``'s module docstring): the hip, then the
# sensitivities when they ride along, then the loss block when the losses are on ----
N_MECH = 4  # X, Y, Xd, Yd about the foot
N_PARAMS_SENS = 4  # d/d(height, speed, touchdown angle, ln stiffness)
N_SENS = N_MECH * N_PARAMS_SENS
N_LOSS = 3
LOSS_LEG = 0  # offsets inside the loss block
LOSS_MOBILITY = 1
LOSS_STEP_FORCE = 2  # the force's integral over the current step (the ground's forcing)
N_LOSS_CONTROLLED = 2  # the leg loss and the mobility integral are error-controlled
_STATE = ["N_MECH", "N_PARAMS_SENS", "N_SENS", "N_LOSS", "LOSS_LEG", "LOSS_MOBILITY", "LOSS_STEP_FORCE",
          "N_LOSS_CONTROLLED"]

#: the outputs of one stride (``stance.stride_kernel``'s ``out``): prefix ``O_``
STRIDE_OUTPUTS = (
    Column("STATUS", 1, "", "status code (OK or the failure that ended the stride)"),
    Column("APEX_HEIGHT", 1, "l0", "next apex height", "apex_height"),
    Column("APEX_SPEED", 1, "sqrt(g l0)", "next apex speed", "apex_speed"),
    Column("FALL_TIME", 1, "sqrt(l0/g)", "flight time apex to touchdown", "fall_time", "reached"),
    Column("STANCE_TIME", 1, "sqrt(l0/g)", "stance time", "stance_time"),
    Column("RISE_TIME", 1, "sqrt(l0/g)", "flight time liftoff to apex", "rise_time"),
    Column("STRIDE_TIME", 1, "sqrt(l0/g)", "stride time, apex to apex", "stride_time"),
    Column("STRIDE_LENGTH", 1, "l0", "stride length, apex to apex", "stride_length"),
    Column("MEAN_SPEED", 1, "sqrt(g l0)", "mean forward speed", "mean_speed"),
    Column("PEAK_FORCE", 1, "m g", "peak leg force", "peak_force"),
    Column("MIN_LENGTH", 1, "l0", "shortest leg length in stance", "min_leg_length"),
    Column("MIN_KNEE_ANGLE", 1, "rad", "smallest knee angle in stance (reported in deg)", "min_knee_angle_deg",
           per="knee"),
    Column("LEG_LOSS", 1, "m g l0", "leg damper loss Em* (eq. 13)", "leg_loss"),
    Column("GROUND_DAMPING_LOSS", 1, "m g l0", "ground damper loss (eq. 15)", "ground_damping_loss"),
    Column("GROUND_STORED", 1, "m g l0", "energy left in the ground spring at liftoff", "ground_stored"),
    Column("GROUND_WORK", 1, "m g l0", "work done on the ground (a balance check)", "ground_work"),
    Column("TOUCHDOWN", 4, "l0, sqrt(g l0)", "hip x, y, xd, yd at touchdown (apex at x = 0)"),
    Column("LIFTOFF", 4, "l0, sqrt(g l0)", "hip x, y, xd, yd at liftoff"),
    Column("FOOT_X", 1, "l0", "foot position (apex at x = 0)"),
    Column("STEPS", 1, "", "accepted integrator steps"),
    Column("REJECTED", 1, "", "rejected integrator steps"),
    Column("EVENT_TIME", 1, "sqrt(l0/g)", "stance time at which the stride ended (any status)"),
    Column("JACOBIAN", 8, "", "2 x 4: d(next height, next speed)/d(height, speed, angle [rad], ln stiffness)"),
    Column("DSTANCE_TIME", 4, "sqrt(l0/g)", "d(stance time)/d(height, speed, angle [rad], ln stiffness)"),
    Column("MOBILITY_INTEGRAL", 1, "l0^2 sqrt(l0/g)", "integral over stance of l1 l2 |sin phi| dt (eq. 18)",
           "stance_mobility_integral", per="knee"),
    Column("SPARE", 3, "", "unused (NaN): room for new outputs without changing the vector's length"),
)

#: one row per fixed-point request of ``fixedpoint.solve`` / ``firstgait``: prefix ``S_``
SUMMARY = (
    Column("STATUS", 1, "", "status of the request (OK, NO_FIXED_POINT, NOT_CONVERGED)"),
    Column("N_ROOTS", 1, "", "distinct roots found"),
    Column("OK_MIN", 1, "l0", "min of h' - h over the completing grid strides (for the reason)"),
    Column("OK_MAX", 1, "l0", "max of h' - h over the completing grid strides"),
    Column("EVALUATIONS", 1, "", "strides run for this row"),
    Column("N_BRACKETS", 1, "", "distinct sign brackets found (roots, refined or not)"),
    Column("COUNTS", N_STRIDE_CODES, "", "grid strides per stride status code"),
)

#: one row per root of ``fixedpoint.solve``: prefix ``R_``
ROOTS = (
    Column("X", 1, "", "the unknown at the root (its unit: the mode's)"),
    Column("RESIDUAL", 1, "l0", "|h' - h|"),
    Column("ITERATIONS", 1, "", "strides of the refinement"),
    Column("EIGENVALUE", 1, "", "eigenvalue of the return map on the energy level"),
    Column("STATUS", 1, "", "OK or NOT_CONVERGED"),
    Column("HEIGHT", 1, "l0", "apex height of the gait"),
    Column("SPEED", 1, "sqrt(g l0)", "apex speed of the gait"),
    Column("ANGLE", 1, "rad", "touchdown angle of the gait"),
    Column("SPEED_MISMATCH", 1, "sqrt(g l0)", "next speed - speed"),
)

#: one row per bracket of a root of h' - h: prefix ``B_``; r = h' - h, d = dr/dx (NaN
#: where the cheap strides of the first-gait search carry no slope)
BRACKET = (
    Column("XL", 1, "", "one end of the bracket"),
    Column("RL", 1, "l0", "r at XL"),
    Column("DL", 1, "", "dr/dx at XL"),
    Column("XH", 1, "", "the other end, r of the other sign"),
    Column("RH", 1, "l0", "r at XH"),
    Column("DH", 1, "", "dr/dx at XH"),
)
# each end's r and dr/dx follow its x (``fixedpoint.solve`` reads them so)
assert [column.name for column in BRACKET] == ["XL", "RL", "DL", "XH", "RH", "DH"]

#: the rows of a stance trajectory (``stance.sample_step``): prefix ``T_``
TRAJECTORY = (
    Column("TIME", 1, "sqrt(l0/g)", "stance clock"),
    Column("STATE", 4, "l0, sqrt(g l0)", "hip X, Y, Xd, Yd about the foot"),
    Column("GROUND", 1, "l0", "ground deflection lg"),
)

#: each table with its prefix and the name of its length constant
TABLES = {"O_": (STRIDE_OUTPUTS, "N_OUT"), "S_": (SUMMARY, "N_SUMMARY"), "R_": (ROOTS, "N_ROOT_COLS"),
          "B_": (BRACKET, "N_BRACKET_COLS"), "T_": (TRAJECTORY, "N_TRAJ_COLS")}

# the constants, generated: O_STATUS = 0, O_APEX_HEIGHT = 1, ..., N_OUT = 44, ...
_GENERATED: dict[str, int] = {}
for _prefix, (_table, _length) in TABLES.items():
    _GENERATED.update(indices(_prefix, _table))
    _GENERATED[_length] = width(_table)
globals().update(_GENERATED)
# what ``from .layouts import *`` gives the kernels' modules: the constants alone (the
# tables and helpers are read as ``layouts.<name>``)
__all__ = [*_CODES, *_STATE, *_GENERATED]
del _prefix, _table, _length
