"""Internal forces of a massless two-link leg and their peaks over a stance
(docs/model.md "Internal forces"), and the extra keys a fixed point reports."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from .._core import legforce as core
from .._core import loads as loads_core
from ..model import Ground, Status, leg_class, validate
from ..stride_map import check_leg, check_values
from ._gait import _field, _gait_ok, find_fixed_point
from ._losses import cost_of
from ._mobility import mobility_of

# --------------------------------------------------------------- internal forces
def internal_forces(leg, lengths) -> dict:
    """Loads in a massless leg with a point foot at hip-foot distances ``lengths``.

    The leg force F(l) acts along the hip-foot line (no hip or foot torque). For a
    two-link leg the triangle hip-knee-foot has angles alpha1 at the hip (between thigh
    and leg axis) and alpha2 at the foot; a section of the thigh near the hip and of the
    shank near the foot carries F, whose components along the segment are the axial
    forces ``F cos(alpha)`` (compression positive) and across it the shear
    ``F sin(alpha)``; the shank shear times l2 is the knee torque. ``spring_force`` is
    the spring's own load: the straight leg's F, the linear knee spring's compression
    rk (lk0 - lk) [m g], the rotational spring's torque c (phi0 - phi) [m g l0].
    ``knee_joint_force`` is the pin force at the knee: F for the rotational spring and
    the straight leg; for the linear knee spring F plus the spring's push on the shank.
    Returns arrays keyed by name (``leg_length``, ``leg_force``, ``knee_torque``,
    ``thigh_axial``, ``shank_axial``, ``thigh_shear``, ``shank_shear``, ``spring_force``,
    ``knee_joint_force``, ``knee_angle_deg``).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    lengths : array_like
        Hip-foot distances l [l0].

    Examples
    --------
    >>> import segslip
    >>> loads = segslip.cost.internal_forces(segslip.LinearKneeLeg(20.0, 1.0, 110.0), [0.9, 1.0])
    >>> abs(float(loads["leg_force"][1]))  # the spring is at rest at l = 1
    0.0
    """
    check_leg(leg)
    l = np.atleast_1d(validate.floats("lengths", lengths))
    check_values("lengths", l.ravel(), 0.0, math.inf, low_open=True)  # a distance: finite and > 0
    p = leg._p
    force = np.array([core.leg_force(p, float(x)) for x in l])
    out: dict[str, np.ndarray] = {"leg_length": l, "leg_force": force}
    if leg.segment_lengths is None:
        zeros = np.zeros_like(l)
        out.update(knee_torque=zeros, thigh_axial=force.copy(), shank_axial=force.copy(), thigh_shear=zeros,
                   shank_shear=zeros.copy(), spring_force=force.copy(), knee_joint_force=np.abs(force),
                   knee_angle_deg=np.full_like(l, np.nan))
        return out
    l1, l2 = leg.segment_lengths
    cos_phi = np.clip((l1**2 + l2**2 - l**2) / (2 * l1 * l2), -1.0, 1.0)
    phi = np.arccos(cos_phi)
    cos_hip = np.clip((l1**2 + l**2 - l2**2) / (2 * l1 * l), -1.0, 1.0)
    cos_foot = np.clip((l2**2 + l**2 - l1**2) / (2 * l2 * l), -1.0, 1.0)
    sin_hip = np.sqrt(1.0 - cos_hip**2)
    sin_foot = np.sqrt(1.0 - cos_foot**2)
    out["knee_angle_deg"] = np.degrees(phi)
    out["knee_torque"] = np.array([core.knee_torque(p, float(x)) for x in l])
    out["thigh_axial"] = force * cos_hip
    out["shank_axial"] = force * cos_foot
    out["thigh_shear"] = force * sin_hip
    out["shank_shear"] = force * sin_foot
    if leg.knee_spring == "rotational":
        out["spring_force"] = leg.spring_constant * (leg.rest_knee_angle - phi)
        out["knee_joint_force"] = np.abs(force)
        return out
    # linear knee spring: lk^2 = A + B l^2 (docs/model.md identity)
    a_coef, b_coef, rest = p[core.P_LK_A], p[core.P_LK_B], p[core.P_LK_REST]
    lk = np.sqrt(np.maximum(a_coef + b_coef * l**2, 0.0))
    compression = leg.spring_constant * (rest - lk)
    out["spring_force"] = compression
    # Frame: foot at the origin, hip at (0, l); knee off the axis by alpha2 at the foot.
    knee = np.stack([l2 * sin_foot, l2 * cos_foot])
    hip = np.stack([np.zeros_like(l), l])
    a, c = leg.attachment_lengths
    thigh_dir = (hip - knee) / l1
    shank_dir = -knee / l2
    on_thigh = knee + a * thigh_dir
    on_shank = knee + c * shank_dir
    spring_dir = on_shank - on_thigh
    spring_dir = spring_dir / np.maximum(np.linalg.norm(spring_dir, axis=0), 1e-300)
    # shank equilibrium: ground force F (0, 1) at the foot + spring push + pin force = 0
    pin = -(np.stack([np.zeros_like(l), force]) + compression * spring_dir)
    out["knee_joint_force"] = np.linalg.norm(pin, axis=0)
    return out


PEAK_KEYS = ("leg_force", "knee_torque", "thigh_axial", "shank_axial", "thigh_shear", "shank_shear",
             "spring_force", "knee_joint_force")


def peak_internal_forces(leg, gait: Any, samples: int = 2001) -> dict | None:
    """Peak |load| over a stance: every internal force is a function of the leg length
    alone (massless leg), and the stance sweeps l from 1 down to its minimum and back,
    so the peaks are maxima over l in [min leg length, 1] (grid of ``samples`` points,
    refined by a bounded scalar search). Keys ``peak_<name>``; None for a failed gait.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    gait : StrideResult or FixedPoint
        The gait (a fixed point carries its stride).
    samples : int
        Grid points over [min leg length, 1].

    Returns
    -------
    dict or None
        ``peak_<name>`` for each of ``PEAK_KEYS`` [m g] or [m g l0]; None for a failed gait.

    Examples
    --------
    >>> import segslip
    >>> leg = segslip.LinearKneeLeg(20.0, 1.0, 110.0)
    >>> peaks = segslip.cost.peak_internal_forces(leg, segslip.stride(leg, 1.05, 1.6, 27.0))
    >>> peaks["peak_leg_force"] > 1.0
    True
    """
    from scipy.optimize import minimize_scalar

    if not _gait_ok(gait):
        return None
    shortest = float(_field(gait, "min_leg_length"))
    grid = np.linspace(shortest, 1.0, validate.samples("samples", samples))
    loads = internal_forces(leg, grid)
    peaks = {}
    step = grid[1] - grid[0] if grid.size > 1 else 0.0
    for key in PEAK_KEYS:
        values = np.abs(loads[key])
        i = int(np.argmax(values))
        best = float(values[i])
        if step > 0.0 and 0 < i < grid.size - 1:
            found = minimize_scalar(lambda x: -abs(float(internal_forces(leg, [x])[key][0])),
                                    bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                                    options={"xatol": 1e-12})
            best = max(best, -float(found.fun))
        peaks[f"peak_{key}"] = best
    return peaks


def peak_knee_torque(leg, gait: Any) -> float | None:
    """Peak |knee torque| over the gait's stance [m g l0] (0 for a straight leg), by the
    fast route ``peak_loads``.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    gait : StrideResult or FixedPoint
        The gait (a fixed point carries its stride).

    Returns
    -------
    float or None
        None for a failed gait.

    Examples
    --------
    >>> import segslip
    >>> leg = segslip.StraightLeg(20.0)
    >>> segslip.cost.peak_knee_torque(leg, segslip.stride(leg, 1.05, 1.6, 27.0))
    0.0
    """
    peaks = peak_loads(leg, gait)
    return None if peaks is None else peaks["peak_knee_torque"]


def gait_extras(leg, gait: Any, omega_at: str = "stance_min", omega_units: str = "reach") -> dict:
    """The keys a fixed point adds to ``fixedpoint --json``: leg_loss, ground_loss,
    ground_stored, cost_of_locomotion, mobility, peak_knee_torque (None where undefined).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    gait : StrideResult or FixedPoint
        The gait (a fixed point carries its stride).
    omega_at, omega_units : str
        As ``mobility_of`` (docs/model.md "Mobility and performance index").

    Returns
    -------
    dict
        The six keys (eqs. 13-18).

    Examples
    --------
    >>> import segslip
    >>> leg = segslip.StraightLeg(20.0)
    >>> extras = segslip.cost.gait_extras(leg, segslip.fixed_point(leg, speed=1.6, height=1.05))
    >>> extras["mobility"] is None and extras["cost_of_locomotion"] > 0
    True
    """
    record = cost_of(gait)
    return {
        "leg_loss": record.leg_loss,
        "ground_loss": record.ground_loss,
        "ground_stored": record.ground_stored,
        "cost_of_locomotion": record.cost_of_locomotion,
        "mobility": mobility_of(leg, gait, omega_at, omega_units) if record.status == Status.OK.value else None,
        "peak_knee_torque": peak_knee_torque(leg, gait),
    }


# ------------------------------------------ fast peaks: many designs at once
#: The peak internal loads of a gait (and optional sweep outputs): name -> (long name,
#: units, the ``internal_forces`` key whose peak |value| it is).
LOAD_PEAKS: dict[str, tuple[str, str, str]] = {
    "peak_knee_torque": ("peak knee torque over the stance", "m g l0", "knee_torque"),
    "peak_thigh_axial": ("peak thigh axial force over the stance", "m g", "thigh_axial"),
    "peak_shank_axial": ("peak shank axial force over the stance", "m g", "shank_axial"),
}
#: Grid intervals per design over [min leg length, 1] before the golden-section refinement.
LOAD_GRID_INTERVALS = 32
#: Golden-section steps on the bracket of two grid cells around the grid's best point
#: (0.618^28 ~ 1.4e-6 of it, ~1e-8 l0: the peak value's error is quadratic in that,
#: ~1e-14 relative; a peak at an end of the range is a grid point, exact).
LOAD_GOLDEN_STEPS = 28
_LOAD_COLUMNS = {"knee_torque": loads_core.LOAD_KNEE_TORQUE, "thigh_axial": loads_core.LOAD_THIGH_AXIAL,
                 "shank_axial": loads_core.LOAD_SHANK_AXIAL}


def peak_loads_array(rows, min_leg_length, names: Sequence[str] = tuple(LOAD_PEAKS)) -> dict[str, np.ndarray]:
    """Peak knee torque and segment axial forces of many gaits at once (docs/model.md
    "Internal forces"): the sweep outputs ``LOAD_PEAKS``.

    Every load of the massless leg is a function of the leg length alone, and the
    passive stance sweeps l continuously from 1 down to ``min_leg_length`` and back, so
    the peak over the stance is exactly the peak of |load(l)| over [min leg length, 1]:
    a grid of ``LOAD_GRID_INTERVALS`` cells per leg, refined around its largest value by
    ``LOAD_GOLDEN_STEPS`` golden-section steps (compiled, ``segslip._core.loads``; to
    rounding where the grid resolves the curve's maxima, which the tests check against
    scans 100 times finer). The knee torque is F d, d = l1 l2 sin(phi)/l the knee's
    distance from the hip-foot line; the axial forces F cos(alpha1), F cos(alpha2). The damper
    does not act in the passive gait (docs/model.md "Ground": the passive premise), so
    it adds no load; in the actuated gait it would add b (dq/dl)^2 l_dot to F.

    Parameters
    ----------
    rows : array_like, shape (n, N_PARAMS)
        Packed legs (``leg.packed()``, or a sweep's parameter rows).
    min_leg_length : array_like, shape (n,)
        Each gait's shortest leg length [l0]; NaN for a failed gait.
    names : sequence of str
        Which of ``LOAD_PEAKS`` to compute.

    Returns
    -------
    dict of str to numpy.ndarray
        name -> peak [m g l0] or [m g]; NaN where ``min_leg_length`` is not finite.

    Examples
    --------
    >>> import numpy as np, segslip
    >>> leg = segslip.RotationalKneeLeg(20.0, 1.0, 110.0)
    >>> peaks = segslip.cost.peak_loads_array(np.stack([leg.packed()] * 2), [0.9, np.nan])
    >>> bool(abs(peaks["peak_knee_torque"][0] - leg.knee_torque(0.9)) < 1e-9), bool(np.isnan(peaks["peak_knee_torque"][1]))
    (True, True)
    """
    rows = np.ascontiguousarray(np.atleast_2d(np.asarray(rows, dtype=float)))
    shortest = np.ascontiguousarray(np.atleast_1d(np.asarray(min_leg_length, dtype=float)))
    if rows.shape[0] != shortest.shape[0]:
        raise ValueError(f"rows has {rows.shape[0]} legs but min_leg_length {shortest.shape[0]} lengths")
    table = np.empty((shortest.shape[0], loads_core.N_LOADS))
    loads_core.peak_loads_rows(rows, shortest, LOAD_GRID_INTERVALS, LOAD_GOLDEN_STEPS, table)
    return {name: table[:, _LOAD_COLUMNS[LOAD_PEAKS[name][2]]].copy() for name in names}


def peak_loads(leg, gait: Any) -> dict | None:
    """Peak knee torque and segment axial forces of one gait (``peak_loads_array``).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    gait : StrideResult or FixedPoint
        The gait (a fixed point carries its stride).

    Returns
    -------
    dict or None
        ``peak_knee_torque`` [m g l0], ``peak_thigh_axial``, ``peak_shank_axial`` [m g];
        None for a failed gait.

    Examples
    --------
    >>> import segslip
    >>> leg = segslip.LinearKneeLeg(20.0, 1.0, 110.0)
    >>> peaks = segslip.cost.peak_loads(leg, segslip.fixed_point(leg, speed=1.6, height=1.05))
    >>> sorted(peaks)
    ['peak_knee_torque', 'peak_shank_axial', 'peak_thigh_axial']
    """
    check_leg(leg)
    if not _gait_ok(gait):
        return None
    peaks = peak_loads_array(leg._p, [float(_field(gait, "min_leg_length"))])
    return {name: float(values[0]) for name, values in peaks.items()}


# ------------------------------------------------- growth of the loads with phi0
def knee_angle_load_table(kind: str = "linear-knee", stiffness: float = 20.0, segment_ratio: float = 1.0,
                          knee_angles: Sequence[float] = (10, 20, 40, 60, 90, 110, 130, 150, 165, 175),
                          speed: float = 1.6, height: float = 1.05, ground: Ground | None = None,
                          **leg_options) -> list[dict]:
    """Peak internal loads at the passive fixed point (given apex speed and height) for
    rest knee angles phi0 approaching 0 and 180 deg: one row per phi0 with the status
    and ``peak_*`` keys (None where no fixed point exists).

    Parameters
    ----------
    kind : str
        A knee leg kind (``segslip.model.LEGS``).
    stiffness, segment_ratio : float
        Leg parameters.
    knee_angles : sequence of float
        Rest knee angles phi0 [deg].
    speed, height : float
        The apex of the passive fixed point.
    ground : Ground, optional
        The compliant ground.
    **leg_options
        Further keywords of the kind's class (``segslip.model.leg_class(kind)``).

    Returns
    -------
    list of dict
        ``knee_angle``, ``status`` and ``peak_*`` per phi0.

    Examples
    --------
    >>> from segslip.cost import knee_angle_load_table
    >>> rows = knee_angle_load_table(knee_angles=(90.0,))
    >>> rows[0]["status"]
    'ok'
    """
    rows = []
    for angle in knee_angles:
        leg = leg_class(kind)(stiffness=stiffness, segment_ratio=segment_ratio, knee_angle=float(angle),
                              **leg_options)
        gait = find_fixed_point(leg, speed, height, ground)
        row: dict = {"knee_angle": float(angle)}
        if gait is None:
            row["status"] = Status.NO_FIXED_POINT.value
            row.update({f"peak_{k}": None for k in PEAK_KEYS})
        else:
            row["status"] = Status.OK.value
            row.update(peak_internal_forces(leg, gait))
        rows.append(row)
    return rows
