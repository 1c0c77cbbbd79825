"""The width of the self-stable touchdown-angle window of many designs at once: the
scan of ``stability_windows`` (docs/model.md "Stability"; Rummel & Seyfarth 2008),
batched over designs, for sweeps (docs/model.md "Stability in design").

Every angle of every design is one row of the compiled solver, and the window edges of
all designs are bisected together; each row depends only on its own inputs, so a
design's width is the one ``stability_windows`` finds for it, whatever the batch.
"""

from __future__ import annotations

import numpy as np

from .._core import drivers
from .._core import fixedpoint as fpc
from .._core import stance as st
from ._fixed_point import LIMITS
from ._request import _EDGE
from ._stability import _EDGE_BISECTIONS

#: designs scanned per call of the compiled solver (bounds the scratch arrays)
DESIGNS_PER_BATCH = 32


def _stable_rows(params: np.ndarray, radians: np.ndarray, energies: np.ndarray, scan_points: int) -> np.ndarray:
    """Whether any gait of each row (a leg, a touchdown angle, an energy) has |eig| < 1:
    ``stability_windows``'s scan, one row per request."""
    n = len(radians)
    roots = np.full((n, fpc.MAX_ROOTS, fpc.N_ROOT_COLS), np.nan)
    summaries = np.empty((n, fpc.N_SUMMARY))
    first = np.empty((n, st.N_OUT))
    drivers.solve_batch(np.ascontiguousarray(params), np.full(n, fpc.MODE_HEIGHT_AT_ENERGY, dtype=np.int64),
                    np.ascontiguousarray(radians), np.ascontiguousarray(energies), np.cos(radians) + _EDGE,
                    energies - _EDGE, int(scan_points), 30, roots, summaries, first)
    counts = summaries[:, fpc.S_N_ROOTS].astype(int)
    found = np.arange(fpc.MAX_ROOTS)[None, :] < counts[:, None]
    ok = found & (roots[:, :, fpc.R_STATUS] == st.OK)
    with np.errstate(invalid="ignore"):
        return np.any(ok & (np.abs(roots[:, :, fpc.R_EIGENVALUE]) < 1.0), axis=1)


def _bisect_edges(params, energies, inside, outside, scan_points: int) -> np.ndarray:
    """Every window edge refined together: the last stable angle of ``_EDGE_BISECTIONS``
    halvings between ``inside`` (stable) and ``outside`` (not), as ``stability_windows``
    refines each."""
    inside, outside = inside.copy(), outside.copy()
    for _ in range(_EDGE_BISECTIONS):
        middle = 0.5 * (inside + outside)
        stable = _stable_rows(params, np.radians(middle), energies, scan_points)
        inside = np.where(stable, middle, inside)
        outside = np.where(stable, outside, middle)
    return inside


def _widths_of_batch(rows: np.ndarray, energies: np.ndarray, grid: np.ndarray, scan_points: int) -> np.ndarray:
    n, count = len(rows), len(grid)
    stable = _stable_rows(np.repeat(rows, count, axis=0), np.tile(np.radians(grid), n), np.repeat(energies, count),
                          scan_points).reshape(n, count)
    padded = np.zeros((n, count + 2), dtype=bool)
    padded[:, 1:-1] = stable
    starts = np.argwhere(padded[:, 1:-1] & ~padded[:, :-2])  # (design, first stable index of a window)
    ends = np.argwhere(padded[:, 1:-1] & ~padded[:, 2:])  # (design, last stable index), same order
    lower = grid[starts[:, 1]].astype(float)
    upper = grid[ends[:, 1]].astype(float)
    inner = starts[:, 1] > 0
    lower[inner] = _bisect_edges(rows[starts[inner, 0]], energies[starts[inner, 0]], grid[starts[inner, 1]],
                                 grid[starts[inner, 1] - 1], scan_points)
    inner = ends[:, 1] < count - 1
    upper[inner] = _bisect_edges(rows[ends[inner, 0]], energies[ends[inner, 0]], grid[ends[inner, 1]],
                                 grid[ends[inner, 1] + 1], scan_points)
    widths = np.zeros(n)
    np.add.at(widths, starts[:, 0], upper - lower)
    return widths


def stable_window_widths(parameter_rows, energies, *, angles=(1.0, 89.0), step: float = 0.5,
                         scan_points: int = 121) -> np.ndarray:
    """Total width [deg] of the self-stable touchdown-angle windows of many designs, each
    at its own gait energy (docs/model.md "Stability"; Rummel & Seyfarth 2008).

    The windows of ``segslip.stability_windows`` (the same grid of angles, the same apex
    height scan, the same bisection of each edge), summed per design: 0 where no angle
    has a self-stable gait. Computed for all designs in batches of the compiled solver.

    Parameters
    ----------
    parameter_rows : array_like
        (n, N_PARAMS) compiled-solver rows, one per design
        (``segslip.stride_map.core_parameters(leg, ground, tolerances, sensitivity=True)``).
    energies : array_like
        (n,) gait energy E = speed^2/2 + height of each design.
    angles : (float, float)
        Touchdown angle range [deg] scanned, in [0, 90).
    step : float
        Grid step [deg] (edges are bisected to ~step/2^14).
    scan_points : int
        Apex-height scan points per angle.

    Returns
    -------
    numpy.ndarray
        (n,) widths [deg].

    Examples
    --------
    >>> import segslip
    >>> from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
    >>> row = core_parameters(segslip.StraightLeg(20.0), segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    >>> width = stable_window_widths([row], [2.33], angles=(20.0, 30.0), step=1.0)
    >>> bool(width[0] > 0)
    True
    """
    rows = np.atleast_2d(np.asarray(parameter_rows, dtype=float))
    energies = np.atleast_1d(np.asarray(energies, dtype=float))
    if rows.shape[0] != energies.shape[0]:
        raise ValueError(f"parameter_rows has {rows.shape[0]} rows but energies has {energies.shape[0]} values")
    low, high = float(angles[0]), float(angles[1])
    if not (0.0 <= low < high < 90.0) or not (0.0 < step <= high - low):
        raise ValueError(f"angles must be increasing in [0, 90) deg and step in (0, {high - low:g}], got "
                         f"angles={angles!r}, step={step!r}")
    count = int(round((high - low) / step)) + 1
    if count > LIMITS["stability_angles"]:
        raise ValueError(f"step {step!r} deg means {count} touchdown angles, more than the limit "
                         f"{LIMITS['stability_angles']} (segslip.gaits.LIMITS['stability_angles'])")
    grid = np.linspace(low, high, count)
    widths = np.zeros(len(rows))
    for start in range(0, len(rows), DESIGNS_PER_BATCH):
        part = slice(start, start + DESIGNS_PER_BATCH)
        widths[part] = _widths_of_batch(rows[part], energies[part], grid, scan_points)
    return widths
