"""The ground's loss under its storage rule (paper eq. 15) and the cost of locomotion
(eq. 17), one definition each for a stride's numbers and for arrays of them
(docs/model.md "Losses and cost of locomotion").

They live here, in the lowest layer that needs them (a stride's record reports both);
``segslip.cost``, whose concept they are, re-exports them.
"""

from __future__ import annotations

import numpy as np


def ground_loss(damping, stored, storage_lost):
    """Eg*: the ground damper's loss, plus the energy left in the ground spring at liftoff
    when the storage rule is ``lost`` (eq. 15).

    Parameters
    ----------
    damping, stored : float or numpy.ndarray
        The ground damper's loss and the stored energy [m g l0].
    storage_lost : bool or array of bool
        The rule ``lost`` (per element for an array).

    Returns
    -------
    float or numpy.ndarray

    Examples
    --------
    >>> ground_loss(0.25, 0.5, True), ground_loss(0.25, 0.5, False)
    (0.75, 0.25)
    >>> ground_loss(np.array([0.25, 0.25]), np.array([0.5, 0.5]), np.array([True, False])).tolist()
    [0.75, 0.25]
    """
    if isinstance(storage_lost, (bool, np.bool_)):
        return damping + (stored if storage_lost else 0.0)
    return damping + np.where(storage_lost, stored, 0.0)


def cost_of_locomotion(leg_loss, ground, stride_length):
    """e* = E* / (T* v*) = (Em* + Eg*) / stride length (eq. 17).

    Parameters
    ----------
    leg_loss, ground : float or numpy.ndarray
        Em* and Eg* (``ground_loss``) per stride [m g l0].
    stride_length : float or numpy.ndarray
        [l0]; an array may hold NaN (no gait) and zeros, giving NaN or inf there.

    Returns
    -------
    float or numpy.ndarray

    Examples
    --------
    >>> cost_of_locomotion(0.25, 0.25, 2.0)
    0.25
    """
    if isinstance(stride_length, np.ndarray):
        with np.errstate(invalid="ignore", divide="ignore"):
            return (leg_loss + ground) / stride_length
    return (leg_loss + ground) / stride_length
