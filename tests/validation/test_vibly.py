"""Peer result: vibly's viability kernel of its straight SLIP (Heim & Sproewitz 2019,
github.com/sheim/vibly), docs/validation.md row V1.

Independent route: vibly's own code (scipy's solve_ivp stance, its binning and its
``compute_QV``), run from its repository at the commit named in ``vibly_reference``
on the parameters and grid of its ``demos/computeQ_slip.py``; its failure set and
kernel are stored there. The one rule that differs is documented (docs/model.md
"Viability"): vibly counts a next state above the grid's top height as viable when that
height is; segslip counts every next state outside the grid as not viable.
"""

import base64

import numpy as np
from _page import check_row

import segslip
import vibly_reference as ref

MASS, STIFFNESS, LEG_LENGTH, GRAVITY = 80.0, 8200.0, 1.0, 9.81
ENERGY = 0.85 / LEG_LENGTH + 5.5 ** 2 / (2 * GRAVITY * LEG_LENGTH)  # the apex 0.85 m at 5.5 m/s


def _unpacked(chunks) -> np.ndarray:
    bits = np.unpackbits(np.frombuffer(base64.b64decode("".join(chunks)), dtype=np.uint8))
    return bits[:ref.SHAPE[0] * ref.SHAPE[1]].reshape(ref.SHAPE).astype(bool)


def _near(mask: np.ndarray, boundary_of: np.ndarray) -> np.ndarray:
    """Cells of ``mask`` within one grid cell (8 neighbours) of a boundary of ``boundary_of``."""
    padded = np.pad(boundary_of, 1, mode="edge")
    edge = np.zeros_like(boundary_of)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            edge |= padded[1 + di:1 + di + boundary_of.shape[0], 1 + dj:1 + dj + boundary_of.shape[1]] != boundary_of
    return mask & edge


def test_vibly_straight_slip_kernel():
    """V1: the failure set and the viable heights are vibly's within one grid cell of their
    boundaries (here cell for cell); every viable pair that differs is one vibly bins
    above the grid's top height."""
    failed_ref, viable_ref, above = _unpacked(ref.FAILED), _unpacked(ref.VIABLE), _unpacked(ref.ABOVE)
    leg = segslip.StraightLeg(STIFFNESS * LEG_LENGTH / (MASS * GRAVITY))
    states = np.linspace(0.1, 1, 181)[:-1]  # vibly's s = h / E
    data = segslip.viability(leg, energy=ENERGY, heights=states * ENERGY, touchdown_angles=np.linspace(-10, 70, 161))
    failed, viable = data.failed.values, data.viable.values
    differ = failed != failed_ref
    assert np.array_equal(_near(differ, failed_ref), differ)
    heights_ref = viable_ref.any(axis=1)
    padded = np.pad(heights_ref, 1, mode="edge")
    boundary = (padded[:-2] != heights_ref) | (padded[2:] != heights_ref)
    assert not np.any((data.viable_height.values != heights_ref) & ~boundary)
    differ_pairs = viable != viable_ref
    assert np.array_equal(differ_pairs & ~above, _near(differ_pairs & ~above, viable_ref))
    assert not np.any(viable & ~viable_ref & above)  # above the grid segslip never says viable
    check_row("V1", int(differ.sum()), int(data.viable_height.sum()), int(viable.sum()), int(differ_pairs.sum()),
              int((differ_pairs & above).sum()))
