"""What a stride call checks and packs: the tolerances and their limits, the leg, ground
and apex checks, and the packed vector the compiled stride reads (remembered per design)."""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from .._core import legforce as core
from ..model import Ground, leg_types
from ..model import validate as check

#: the touchdown angles a stride accepts [deg], both ends open: from the vertical, positive
#: with the foot ahead of the hip, negative with it behind (docs/model.md "Bodies and phases")
TOUCHDOWN_ANGLE_RANGE = (-90.0, 90.0)

#: the loosest tolerance allowed for each (see ``Tolerances``: where the losses stay accurate)
TOLERANCE_LIMITS = {"rtol": 1e-3, "atol": 1e-3, "loss_rtol": 1e-6, "loss_atol": 1e-10}


@dataclass(frozen=True)
class Tolerances:
    """Error control of the compiled integrator.

    ``rtol``/``atol`` govern the hip state (and so the apex map; a stride with its
    losses holds the hip at a tenth of them); ``loss_rtol`` and ``loss_atol`` the leg
    damper and mobility integrals. The ground is advanced exactly over each step
    (docs/model.md "Numerics") and sets no step size.

    The allowed ranges keep the losses accurate. Measured against a converged
    reference (rtol 1e-13, loss_rtol 1e-13, loss_atol 1e-16) on straight and knee
    legs at three gaits, the ground loss is within 3.4e-6 relative up to
    ``loss_rtol = 1e-6`` and within 1.0e-6 up to ``loss_atol = 1e-10``; looser, it
    degrades fast (6e-4 at loss_rtol 1e-4, 1.4e-2 at loss_atol 1e-6, and negative
    ground losses were seen at 1e-3). The hip tolerances matter only where the losses
    are off (the apex map alone): there the energy drift per stride is 4e-7 at
    rtol = atol = 1e-6 and 1e-2 at 1e-3, which the fixed-point solver's full-accuracy
    Newton step then removes.

    Attributes
    ----------
    rtol, atol : float
        Relative and absolute tolerance of the hip state, in (0, 1e-3].
    loss_rtol : float
        Relative tolerance of the loss integrals and the ground state, in (0, 1e-6].
    loss_atol : float
        Their absolute tolerance, in (0, 1e-10].

    Examples
    --------
    >>> Tolerances().rtol
    1e-11
    """

    rtol: float = 1e-11
    atol: float = 1e-12
    loss_rtol: float = 1e-9
    loss_atol: float = 1e-13

    def __post_init__(self) -> None:
        for name, loosest in TOLERANCE_LIMITS.items():
            check.in_range(name, getattr(self, name), 0.0, loosest, high_open=False)

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            The four tolerances by name.
        """
        return {"rtol": self.rtol, "atol": self.atol, "loss_rtol": self.loss_rtol, "loss_atol": self.loss_atol}


DEFAULT_TOLERANCES = Tolerances()


def check_leg(leg: object) -> None:
    """Refuse anything but a leg of ``segslip.model``.

    Parameters
    ----------
    leg : object
        What was given as ``leg``.

    Raises
    ------
    ValueError
        Naming the parameter and the valid types.

    Examples
    --------
    >>> check_leg("straight")
    Traceback (most recent call last):
        ...
    ValueError: leg must be a StraightLeg, LinearKneeLeg or RotationalKneeLeg, got 'straight'

    Returns
    -------
    None
    """
    types = leg_types()
    if not isinstance(leg, types):
        names = [cls.__name__ for cls in types]
        raise ValueError(f"leg must be a {', '.join(names[:-1])} or {names[-1]}, got {leg!r}")


def check_tolerances(tolerances: object) -> "Tolerances":
    """The tolerances to use: ``DEFAULT_TOLERANCES`` for None, a ``Tolerances`` as given,
    anything else refused by name.

    Examples
    --------
    >>> check_tolerances("x")
    Traceback (most recent call last):
        ...
    ValueError: tolerances must be a segslip.Tolerances or None, got 'x'
    """
    if tolerances is None:
        return DEFAULT_TOLERANCES
    if not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances or None, got {tolerances!r}")
    return tolerances


_DEFAULT_GROUND: list = []  # Ground() built once (it is frozen): None costs nothing per call


def check_ground(ground: object) -> Ground:
    """The ground to use: ``Ground()`` for None (docs/model.md "Ground" defaults).

    Parameters
    ----------
    ground : Ground or None
        What was given as ``ground``.

    Returns
    -------
    Ground
        The ground (one shared default instance for None; grounds are immutable).

    Examples
    --------
    >>> check_ground(None).stiffness_ratio
    100.0
    """
    if ground is None:
        if not _DEFAULT_GROUND:
            _DEFAULT_GROUND.append(Ground())
        return _DEFAULT_GROUND[0]
    if not isinstance(ground, Ground):
        raise ValueError(f"ground must be a segslip.Ground or None, got {ground!r}")
    return ground


# numpy's float64 is a float: an element of an array of apexes (a set: one hash per look-up, whatever the type)
_PLAIN = frozenset((float, int, np.float64))
_FLOATS = frozenset((float, np.float64))
# the largest finite float: an int beyond it (10**400) compares below inf but has no float
_LARGEST = sys.float_info.max


def check_apex(height: object, speed: object, touchdown_angle: object) -> tuple[float, float, float]:
    """Validated apex state (docs/model.md "Bodies and phases").

    Parameters
    ----------
    height : float
        Apex height [l0], > 0.
    speed : float
        Apex forward speed [sqrt(g l0)], >= 0.
    touchdown_angle : float
        Leg angle from the vertical at touchdown [deg], in (-90, 90) (``TOUCHDOWN_ANGLE_RANGE``;
        negative: the foot behind the hip).

    Returns
    -------
    tuple of float
        (height, speed, touchdown angle [deg]).

    Examples
    --------
    >>> check_apex(1.05, 1.6, 25)
    (1.05, 1.6, 25.0)
    """
    # plain in-range numbers skip the general checks (a single call's overhead): floats
    # (numpy's float64 among them) converted first and compared as Python floats (a numpy
    # scalar's comparison costs several times a float's), other plain numbers compared as
    # given (an int beyond float's range has no float); the rest, or out of range, through
    # the general checks, whose messages show what the user typed
    if type(height) in _FLOATS and type(speed) in _FLOATS and type(touchdown_angle) in _FLOATS:
        apex = float(height), float(speed), float(touchdown_angle)
        if 0.0 < apex[0] <= _LARGEST and 0.0 <= apex[1] <= _LARGEST and -90.0 < apex[2] < 90.0:
            return apex
    elif (type(height) in _PLAIN and type(speed) in _PLAIN and type(touchdown_angle) in _PLAIN
            and 0.0 < height <= _LARGEST and 0.0 <= speed <= _LARGEST and -90.0 < touchdown_angle < 90.0):
        return float(height), float(speed), float(touchdown_angle)
    return (
        check.positive("height", height),
        check.non_negative("speed", speed),
        check.in_range("touchdown_angle", touchdown_angle, *TOUCHDOWN_ANGLE_RANGE),
    )


def core_parameters(leg, ground: Ground, tolerances: Tolerances, sensitivity: bool = False,
                    losses: bool = True) -> np.ndarray:
    """The packed vector the compiled stride reads (``losses=False``: the apex map only,
    about three quarters of the steps and a third of the time; fixed-point iterations use it).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    ground : Ground
        The ground (its constants depend on the leg's touchdown stiffness).
    tolerances : Tolerances
        Error control.
    sensitivity : bool
        Integrate the variational equations (the Jacobian).
    losses : bool
        Integrate the loss integrals.

    Returns
    -------
    numpy.ndarray
        A new vector of ``segslip._core.legforce.N_PARAMS`` floats.

    Examples
    --------
    >>> import segslip
    >>> p = core_parameters(segslip.StraightLeg(20.0), segslip.Ground(), DEFAULT_TOLERANCES)
    >>> p.ndim
    1
    """
    p = leg.packed(ground)
    p[core.P_LOSSES] = 1.0 if losses else 0.0
    p[core.P_RTOL] = tolerances.rtol
    p[core.P_ATOL] = tolerances.atol
    p[core.P_RTOL_LOSS] = tolerances.loss_rtol
    p[core.P_ATOL_LOSS] = tolerances.loss_atol
    p[core.P_SENSITIVITY] = 1.0 if sensitivity else 0.0
    return p


_PACKED: dict = {}  # (ids of leg, ground, tolerances, flags) -> (leg, ground, tolerances, packed vector)
_PACKED_MAX = 64


def packed_for(leg, ground: Ground, tolerances: Tolerances, sensitivity: bool = False,
               losses: bool = True) -> np.ndarray:
    """``core_parameters`` remembered for the last few (leg, ground, tolerances): repeated
    single calls on one design skip the packing. The entry keeps its objects alive, so an
    id in the key cannot be reused while cached. The caller must not modify the vector.

    Parameters
    ----------
    leg, ground, tolerances, sensitivity, losses
        As ``core_parameters``.

    Returns
    -------
    numpy.ndarray
        The packed vector (shared: read it, do not write it).

    Examples
    --------
    >>> import segslip
    >>> leg, ground = segslip.StraightLeg(20.0), segslip.Ground()
    >>> packed_for(leg, ground, DEFAULT_TOLERANCES) is packed_for(leg, ground, DEFAULT_TOLERANCES)
    True
    """
    key = (id(leg), id(ground), id(tolerances), sensitivity, losses)
    hit = _PACKED.get(key)
    if hit is not None and hit[0] is leg and hit[1] is ground and hit[2] is tolerances:
        return hit[3]
    p = core_parameters(leg, ground, tolerances, sensitivity=sensitivity, losses=losses)
    if len(_PACKED) >= _PACKED_MAX:
        _PACKED.clear()
    _PACKED[key] = (leg, ground, tolerances, p)
    return p


_RECORDS: dict = {}  # ids of (leg, ground, tolerances) -> (those objects, their to_dict() records)


def _records_for(leg, ground: Ground, tolerances: Tolerances) -> tuple[dict, dict, dict]:
    """Fresh copies of ``leg.to_dict()``, ``ground.to_dict()`` and ``tolerances.to_dict()``
    for a result's options, from records remembered per design: a shallow copy, with each
    list value (e.g. knee attachments) copied too, is a full copy of these flat records."""
    key = (id(leg), id(ground), id(tolerances))
    hit = _RECORDS.get(key)
    if hit is None or hit[0] is not leg or hit[1] is not ground or hit[2] is not tolerances:
        leg_record = leg.to_dict()
        lists = tuple(name for name, value in leg_record.items() if isinstance(value, list))
        if len(_RECORDS) >= _PACKED_MAX:
            _RECORDS.clear()
        hit = _RECORDS[key] = (leg, ground, tolerances, leg_record, lists, ground.to_dict(), tolerances.to_dict())
    leg_record = dict(hit[3])
    for name in hit[4]:
        leg_record[name] = list(leg_record[name])
    return leg_record, dict(hit[5]), dict(hit[6])
