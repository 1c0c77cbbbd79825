"""One stride from apex to apex: the public call over the compiled core.

``stride(leg, height, speed, touchdown_angle)`` (docs/model.md "Bodies and phases",
"Losses") returns a ``StrideResult`` whose field names are the JSON keys of the CLI.
A numerical failure is a status with a reason, never an exception and never a NaN
reported as a number.

The pieces: ``_checks`` (tolerances, the checks of the arguments, the packed vector),
``_records`` (``StrideResult``, ``ApexMap`` and their construction from the core's output
vector), ``_trajectory`` (the samples of a stride), ``_losses`` (eqs. 15 and 17); the
package's ``__init__`` exports each name from its home.
"""

from __future__ import annotations

import math

import numpy as np

from .._core import stance as st
from ..model import Ground, StraightLeg
from ..model import validate as check
from ._checks import (
    DEFAULT_TOLERANCES,
    Tolerances,
    _PACKED_MAX,
    _records_for,
    check_apex,
    check_ground,
    check_leg,
    packed_for,
)
from ._records import (
    ApexMap,
    StrideResult,
    _OK_CODE,
    _apex_map,
    _mark_unphysical,
    completed_fields,
    result_from_core,
)
from ._reference import stride_reference
from ._trajectory import stride_trajectory

BACKENDS = ("compiled", "scipy")
_DENSE_SAMPLES_PER_STEP = 20  # ~18 steps per stance: samples ~2e-3 apart in time
_REFERENCE_TOLERANCES = {"rtol": 1e-12, "atol": 1e-12, "loss_atol": 1e-16}  # _scipy_backend's
_NO_TRAJECTORY = np.empty((0, st.N_TRAJ_COLS))  # the kernel writes no rows into it


# The default call's own route (``_default_stride``, ``_default_apex_map``): the same
# checks, kernel call and record as the general one, with what a default call needs
# remembered per (leg, ground). It is kept because it saves more than a tenth of a
# default call (``benchmarks/bench_stride_routes.py`` times both routes side by side);
# tests/stride_map/test_default_call.py holds both routes equal, bit for bit.
_DEFAULT_DESIGNS: dict = {}  # (id(leg), id(ground)) -> the design's constants for default-option strides
_LAST_DESIGN: dict = {}  # id(leg) -> the design last used with that leg (one id to look up per call)
_TO_DEGREES = 180.0 / math.pi  # math.degrees(x) is x * (180 / pi), bit for bit (CPython's mathmodule.c)
_TO_RADIANS = math.pi / 180.0  # and math.radians(x) is x * (pi / 180)
_new_result = object.__new__
_set_dict = object.__setattr__
_kernel = st.stride_kernel
_N_OUT = st.N_OUT
_SPARE_OUT: list = []  # output vectors finished default calls have read out (as many as ran at once)


def _output_vector() -> np.ndarray:
    """A spare output vector, or a new one (the kernel sets every slot before it runs,
    so a reused vector gives the same record): reusing it saves an allocation and keeps
    the vector in cache. A pop, not a test then a pop: two threads may race for the last
    one."""
    try:
        return _SPARE_OUT.pop()
    except IndexError:
        return np.empty(_N_OUT)


def _default_design(leg, ground) -> tuple:
    """The constants of default-option strides (the losses, ``DEFAULT_TOLERANCES``, no
    Jacobian, no trajectory) of one (leg, ground as given), remembered by the objects'
    ids like ``packed_for`` (the entry keeps them alive, so an id cannot be reused while
    cached): the leg and the ground checked once, the packed vector, the options'
    records, the two leg facts the record needs and the apex-only packed vector."""
    key = (id(leg), id(ground))
    hit = _DEFAULT_DESIGNS.get(key)
    if hit is not None and hit[0] is leg and hit[1] is ground:
        _LAST_DESIGN[key[0]] = hit
        return hit
    check_leg(leg)
    resolved = check_ground(ground)
    p = packed_for(leg, resolved, DEFAULT_TOLERANCES)
    p_apex = packed_for(leg, resolved, DEFAULT_TOLERANCES, losses=False)
    leg_record, ground_record, tolerance_record = _records_for(leg, resolved, DEFAULT_TOLERANCES)
    lists = tuple(name for name, value in leg_record.items() if isinstance(value, list))
    if len(_DEFAULT_DESIGNS) >= _PACKED_MAX:
        _DEFAULT_DESIGNS.clear()
        _LAST_DESIGN.clear()
    hit = _DEFAULT_DESIGNS[key] = _LAST_DESIGN[key[0]] = (
        leg, ground, resolved, p, leg_record, lists, ground_record, tolerance_record, resolved.storage == "lost",
        leg.segmented, p_apex)
    return hit


def _default_stride(leg, height, speed, touchdown_angle, ground) -> StrideResult:
    """``stride()`` with its default options: the same checks, kernel call and record as
    the general path (``check_apex``, ``result_from_core``: both fill a completed record
    with ``completed_fields``), with the per-call work cut to what a stride needs (one
    remembered design, a reused output vector)."""
    design = _LAST_DESIGN.get(id(leg))
    if design is None or design[0] is not leg or design[1] is not ground:
        design = _default_design(leg, ground)  # checks the leg, then the ground (the general order)
    _, _, resolved, p, leg_record, lists, ground_record, tolerance_record, lost, segmented, _ = design
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    out = _output_vector()
    _kernel(p, height, speed, angle_deg * _TO_RADIANS, out, _NO_TRAJECTORY, 0)
    leg_copy = leg_record.copy()  # fresh copies: a result's options are its own
    for name in lists:
        leg_copy[name] = list(leg_copy[name])
    options = {"leg": leg_copy, "ground": ground_record.copy(), "backend": "compiled",
               "tolerances": tolerance_record.copy(), "jacobian": False}
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": angle_deg}
    values = out.tolist()
    fields = completed_fields(values, segmented, lost) if values[0] == _OK_CODE else None
    if fields is None:  # a failure, or a NaN or inf among the numbers: the general path maps it to None
        return result_from_core(out, leg, resolved, inputs, options)
    _SPARE_OUT.append(out)  # read out into values: the next call may reuse it
    fields["inputs"] = inputs
    fields["options"] = options
    if fields["leg_loss"] + fields["ground_loss"] > 0.5 * speed ** 2 + height:
        _mark_unphysical(fields)
    result = _new_result(StrideResult)
    _set_dict(result, "__dict__", fields)
    return result


def _default_apex_map(leg, height, speed, touchdown_angle, ground) -> ApexMap:
    """``stride(..., losses=False)`` with the other options at their defaults: the general
    path's checks and ``_apex_map`` record over the remembered design's apex-only vector."""
    design = _LAST_DESIGN.get(id(leg))
    if design is None or design[0] is not leg or design[1] is not ground:
        design = _default_design(leg, ground)  # checks the leg, then the ground (the general order)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    out = _output_vector()
    _kernel(design[10], height, speed, angle_deg * _TO_RADIANS, out, _NO_TRAJECTORY, 0)
    apex_map = _apex_map(out, leg, height, angle_deg, False)  # Python numbers: out is free again
    _SPARE_OUT.append(out)
    return apex_map


def stride(leg, height: float, speed: float, touchdown_angle: float, ground: Ground | None = None,
           trajectory: bool = False, *, backend: str = "compiled", jacobian: bool = False,
           tolerances: Tolerances | None = None, losses: bool = True) -> StrideResult | ApexMap:
    """One stride from an apex state (docs/model.md "Bodies and phases", "Losses").

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    height, speed : float
        Apex height [l0] and forward speed [sqrt(g l0)].
    touchdown_angle : float
        Leg angle from the vertical at touchdown [deg], in (-90, 90): positive with the
        foot ahead of the hip, negative with it behind.
    ground : Ground, optional
        The compliant ground; None means ``Ground()`` (docs/model.md defaults:
        ``rg = 100 r``, ``zeta_g = 0.5``, stored energy lost).
    trajectory : bool
        Also return samples of t, x, y, leg length, knee angle, force, torque.
    backend : {"compiled", "scipy"}
        The numba DOP853 core or the solve_ivp reference.
    jacobian : bool
        (compiled) Also return d(next height, next speed)/d(height, speed, touchdown
        angle [rad], stiffness) from the variational equations, as a 2 x 4 nested list.
    tolerances : Tolerances, optional
        Error control of the compiled integrator (default ``Tolerances()``).
    losses : bool
        False: the apex map alone (compiled, no trajectory), returned as an ``ApexMap``;
        the same apex as the full stride to the integrator's tolerance (the loss
        integrals do not feed back into the motion; the full stride holds the hip at a
        tenth of the tolerance, docs/model.md "Numerics").

    Returns
    -------
    StrideResult or ApexMap
        Every stride output (``losses=True``) or the next apex only.

    Examples
    --------
    >>> import segslip
    >>> result = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0)
    >>> result.status, round(result.apex_height, 6)
    ('ok', 1.04616)
    """
    if trajectory is False and jacobian is False and tolerances is None and backend == "compiled":
        if losses is True:
            return _default_stride(leg, height, speed, touchdown_angle, ground)
        if losses is False:
            return _default_apex_map(leg, height, speed, touchdown_angle, ground)
    check_leg(leg)
    ground = check_ground(ground)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    if backend != "compiled":
        check.choice("backend", backend, BACKENDS)
    if tolerances is None:
        tolerances = DEFAULT_TOLERANCES
    elif not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
    if jacobian is not False or trajectory is not False:  # the fast path skips the checks of plain defaults
        jacobian = check.boolean("jacobian", jacobian)
        trajectory = check.boolean("trajectory", trajectory)
    if jacobian and backend != "compiled":
        raise ValueError('jacobian=True needs backend="compiled" (the variational equations)')
    if losses is not True:
        if losses is not False:
            raise ValueError(f"losses must be True or False, got {losses!r}")
        if trajectory or backend != "compiled":
            raise ValueError('losses=False (the apex map alone) needs backend="compiled" and trajectory=False')
    angle = math.radians(angle_deg)
    p = packed_for(leg, ground, tolerances, sensitivity=jacobian, losses=losses)
    out = np.empty(st.N_OUT)
    if not losses:
        st.stride_kernel(p, height, speed, angle, out, _NO_TRAJECTORY, 0)
        return _apex_map(out, leg, height, angle_deg, jacobian)
    rows = None
    if backend == "compiled":
        if trajectory:
            buffer = np.empty((4096, st.N_TRAJ_COLS))
            rows = buffer[:st.stride_kernel(p, height, speed, angle, out, buffer, _DENSE_SAMPLES_PER_STEP)]
        else:
            st.stride_kernel(p, height, speed, angle, out, _NO_TRAJECTORY, 0)
    else:
        rows = stride_reference(p, height, speed, angle, out, dense_samples=400 if trajectory else 0,
                                leg=leg)
    leg_record, ground_record, tolerance_record = _records_for(leg, ground, tolerances)
    options = {
        "leg": leg_record,
        "ground": ground_record,
        "backend": backend,
        "tolerances": tolerance_record if backend == "compiled" else dict(_REFERENCE_TOLERANCES),
        "jacobian": jacobian,
    }
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": angle_deg}
    samples = None
    if trajectory and out[st.O_STATUS] != st.NO_TOUCHDOWN and rows is not None:
        samples = stride_trajectory(leg, out, rows, height, speed, angle)
    return result_from_core(out, leg, ground, inputs, options, samples)


def si_stride(robot, height: float, speed: float, touchdown_angle: float, leg=None, ground=None) -> dict:
    """One stride of ``robot`` (a ``segslip.Robot``) from an apex ``height`` [m] and ``speed`` [m/s].

    ``leg`` defaults to a straight leg of this robot's relative stiffness; a leg given
    must have touchdown stiffness equal to it. Returns the dimensionless result and its
    SI counterparts.

    Parameters
    ----------
    robot : Robot
        Mass, leg length, gravity and relative stiffness.
    height, speed : float
        Apex [m], [m/s].
    touchdown_angle : float
        [deg].
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg, optional
        Defaults to a straight leg of the robot's relative stiffness.
    ground : Ground, optional
        The compliant ground.

    Examples
    --------
    >>> import segslip
    >>> robot = segslip.Robot(mass=80.0, leg_length=1.0, leg_stiffness=20.0 * 80.0 * 9.81)
    >>> sorted(segslip.si_stride(robot, 1.05, 1.6 * 9.81 ** 0.5, 27.0))
    ['dimensionless', 'si']
    """
    from ..model import Robot

    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a segslip.Robot, got {robot!r}")
    height = check.positive("height", height)
    speed = check.non_negative("speed", speed)
    r = robot.relative_stiffness
    if leg is not None:
        check_leg(leg)
    leg = StraightLeg(r) if leg is None else leg
    if not math.isclose(leg.touchdown_stiffness, r, rel_tol=1e-9):
        raise ValueError(f"leg touchdown stiffness {leg.touchdown_stiffness:g} differs from the robot's "
                         f"relative stiffness r = {r:g}")
    result = stride(leg, robot.from_si(height, "length"), robot.from_si(speed, "speed"),
                                  touchdown_angle, ground)
    si = None
    if result.ok:
        energy = result.leg_loss + result.ground_loss
        si = {
            "apex_height_m": robot.to_si(result.apex_height, "length"),
            "apex_speed_mps": robot.to_si(result.apex_speed, "speed"),
            "stance_time_s": robot.to_si(result.stance_time, "time"),
            "stride_time_s": robot.to_si(result.stride_time, "time"),
            "stride_length_m": robot.to_si(result.stride_length, "length"),
            "mean_speed_mps": robot.to_si(result.mean_speed, "speed"),
            "peak_force_n": robot.to_si(result.peak_force, "force"),
            "energy_per_stride_j": robot.to_si(energy, "energy"),
            "mean_power_w": robot.to_si(energy / result.stride_time, "power"),
            "specific_resistance": result.cost_of_locomotion,
        }
    return {"dimensionless": result, "si": si}
