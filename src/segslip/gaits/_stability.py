"""Stability of gaits: self-stable touchdown-angle windows at one energy (Seyfarth et al.
2002) and the eigenvalue over touchdown angle x speed (docs/model.md "Stability")."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .._core import drivers
from .._core import fixedpoint as fpc
from .._core import stance as st
from ..model import Status
from ..model import validate as check
from ..stride_map import DEFAULT_TOLERANCES, Tolerances, check_ground, check_leg, check_tolerances, core_parameters
from ._fixed_point import LIMITS, check_scan_points
from ._request import _EDGE, HEIGHT_SPAN
from ._result import _finite
from ._table import GaitTable


# ---------------------------------------------------------------- stability

STABILITY_COLUMNS = ("touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue", "stable",
                     "residual", "status")
_EDGE_BISECTIONS = 14


def _solve_many(p: np.ndarray, modes, a_values, b_values, lowers, uppers, scan_points: int):
    n = len(a_values)
    params = np.ascontiguousarray(np.broadcast_to(p, (n, p.size)))
    roots = np.full((n, fpc.MAX_ROOTS, fpc.N_ROOT_COLS), np.nan)
    summaries = np.empty((n, fpc.N_SUMMARY))
    first = np.empty((n, st.N_OUT))
    drivers.solve_batch(params, np.asarray(modes, dtype=np.int64), np.asarray(a_values, dtype=float),
                    np.asarray(b_values, dtype=float), np.asarray(lowers, dtype=float),
                    np.asarray(uppers, dtype=float), int(scan_points), 30, roots, summaries, first)
    return roots, summaries


@dataclass(frozen=True)
class StabilityWindows:
    """Touchdown angles [deg] at which a self-stable gait (|eig| < 1) exists at one energy
    (docs/model.md "Stability"; Seyfarth et al. 2002; Rummel & Seyfarth 2008 for segmented
    legs).

    Attributes
    ----------
    energy : float
        The gait energy E = speed^2/2 + height.
    windows : tuple of (float, float)
        (from, to) [deg] of each window.
    table : GaitTable
        Every gait of the angle grid (``STABILITY_COLUMNS``).
    options : dict
        Leg, ground, angle range, step, scan points.
    apexes : tuple of (dict, dict)
        The apex (``apex_height`` [l0], ``apex_speed`` [sqrt(g l0)]) of the self-stable
        gait at each window's two edges: the window holds at this energy, and each
        touchdown angle in it has its own apex between those.

    Examples
    --------
    >>> import segslip
    >>> found = segslip.stability_windows(segslip.StraightLeg(20.0, damping_ratio=0.0), energy=2.33,
    ...                                   angles=(20.0, 30.0), step=2.0)
    >>> found.energy
    2.33
    """

    energy: float
    windows: tuple[tuple[float, float], ...]
    table: GaitTable
    options: dict
    apexes: tuple = ()

    def to_dict(self) -> dict:
        """JSON-ready windows and options.

        Returns
        -------
        dict
            ``energy``, ``windows`` (``from_deg``, ``to_deg`` and the apex at each,
            ``from_apex``, ``to_apex``), ``options``.
        """
        return {"energy": self.energy,
                "windows": [{"from_deg": lo, "to_deg": hi, "from_apex": apex[0], "to_apex": apex[1]}
                            for (lo, hi), apex in zip(self.windows, self.apexes)],
                "options": self.options}


def stability_windows(leg, *, energy=None, speed=None, height=None, angles=(1.0, 89.0), step: float = 0.5,
                      ground=None, tolerances: Tolerances | None = None, scan_points: int = 121) -> StabilityWindows:
    """The self-stable touchdown-angle windows at one gait energy (docs/model.md "Stability").

    Every fixed point at each angle of the grid (apex height solved at the energy) is found;
    an angle is in a window when one of its gaits has |eig| < 1; window edges are refined by
    bisection in the angle to ~step/2^14.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    energy : float, optional
        The gait energy; or give ``speed`` and ``height`` (their energy).
    speed, height : float, optional
        An apex whose energy is used.
    angles : (float, float)
        Touchdown angle range [deg].
    step : float
        Grid step [deg].
    ground : Ground, optional
        The compliant ground.
    tolerances : Tolerances, optional
        Error control of the compiled strides.
    scan_points : int
        Scan grid of the apex height at each angle.

    Returns
    -------
    StabilityWindows
        The windows, the table of gaits and the options.

    Examples
    --------
    >>> import segslip
    >>> found = segslip.stability_windows(segslip.StraightLeg(20.0), energy=2.33, angles=(20.0, 30.0), step=2.0)
    >>> len(found.table) > 0
    True
    """
    check_leg(leg)
    ground = check_ground(ground)
    tolerances = check_tolerances(tolerances)
    if energy is None:
        if speed is None or height is None:
            raise ValueError("give energy, or both speed and height (the gait energy)")
        energy = 0.5 * check.non_negative("speed", speed) ** 2 + check.positive("height", height)
    elif speed is not None or height is not None:
        raise ValueError("give energy, or speed and height, not both")
    energy = check.positive("energy", energy)
    scan_points = check_scan_points(scan_points)
    if isinstance(angles, (str, bytes)) or not hasattr(angles, "__len__") or len(angles) != 2:
        raise ValueError(f"angles must be a (from, to) pair of touchdown angles in [0, 90] deg, got {angles!r}")
    lo_deg = check.in_range("angles[0]", angles[0], 0.0, 90.0, low_open=False)
    hi_deg = check.in_range("angles[1]", angles[1], 0.0, 90.0, low_open=False)
    if not lo_deg < hi_deg:
        raise ValueError(f"angles must be increasing (from, to), got {angles!r}")
    step = check.in_range("step", step, 0.0, hi_deg - lo_deg, high_open=False)
    count = int(round((hi_deg - lo_deg) / step)) + 1
    if count > LIMITS["stability_angles"]:
        raise ValueError(f"step {step!r} deg over [{lo_deg:g}, {hi_deg:g}] deg means {count} touchdown angles, more "
                         f"than the limit {LIMITS['stability_angles']} (raise segslip.gaits.LIMITS['stability_angles'], or give a "
                         "larger step: the window edges are bisected to ~step/2^14 anyway)")
    grid = np.linspace(lo_deg, hi_deg, count)
    p = core_parameters(leg, ground, tolerances, sensitivity=True)

    def scan(angle_values):
        radians = np.radians(angle_values)
        cos_td = np.cos(radians)
        roots, summaries = _solve_many(p, np.full(len(radians), fpc.MODE_HEIGHT_AT_ENERGY), radians,
                                       np.full(len(radians), energy), cos_td + _EDGE,
                                       np.full(len(radians), energy - _EDGE), scan_points)
        stable = np.zeros(len(radians), dtype=bool)
        for i in range(len(radians)):
            n = int(summaries[i, fpc.S_N_ROOTS])
            ok = roots[i, :n, fpc.R_STATUS] == st.OK
            stable[i] = bool(np.any(ok & (np.abs(roots[i, :n, fpc.R_EIGENVALUE]) < 1.0)))
        return roots, summaries, stable

    roots, summaries, stable = scan(grid)
    rows = []
    for i, angle in enumerate(grid):
        for k in range(int(summaries[i, fpc.S_N_ROOTS])):
            eig = roots[i, k, fpc.R_EIGENVALUE]
            rows.append({"touchdown_angle_deg": float(angle), "apex_height": float(roots[i, k, fpc.R_HEIGHT]),
                         "apex_speed": float(roots[i, k, fpc.R_SPEED]), "energy": energy, "eigenvalue": _finite(eig),
                         "stable": bool(abs(eig) < 1.0) if math.isfinite(eig) else None,
                         "residual": float(roots[i, k, fpc.R_RESIDUAL]),
                         "status": Status.from_code(int(roots[i, k, fpc.R_STATUS])).value})

    def edge(inside: float, outside: float) -> float:
        for _ in range(_EDGE_BISECTIONS):
            middle = 0.5 * (inside + outside)
            if scan(np.array([middle]))[2][0]:
                inside = middle
            else:
                outside = middle
        return inside

    def stable_apex(angle: float) -> dict:
        """The apex of the self-stable gait at a window's edge (the least |eig| of its gaits)."""
        found, summary, _ = scan(np.array([angle]))
        n = int(summary[0, fpc.S_N_ROOTS])
        sizes = np.where(found[0, :n, fpc.R_STATUS] == st.OK, np.abs(found[0, :n, fpc.R_EIGENVALUE]), np.inf)
        k = int(np.argmin(sizes))
        return {"apex_height": float(found[0, k, fpc.R_HEIGHT]), "apex_speed": float(found[0, k, fpc.R_SPEED])}

    windows, apexes = [], []
    i = 0
    while i < len(grid):
        if not stable[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(grid) and stable[j + 1]:
            j += 1
        lower = edge(grid[i], grid[i - 1]) if i > 0 else float(grid[i])
        upper = edge(grid[j], grid[j + 1]) if j + 1 < len(grid) else float(grid[j])
        windows.append((float(lower), float(upper)))
        apexes.append(tuple(stable_apex(angle) for angle in (lower, upper)))
        i = j + 1
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "angles": [lo_deg, hi_deg], "step": step,
               "scan_points": scan_points}
    table = GaitTable(STABILITY_COLUMNS, tuple(rows), {"energy": energy, **options})
    return StabilityWindows(energy, tuple(windows), table, options, tuple(apexes))


def eigenvalue_map(leg, touchdown_angles, speeds, *, ground=None, tolerances: Tolerances | None = None,
                   scan_points: int = 61):
    """The energy-level eigenvalue over touchdown angle [deg] x apex speed, the apex height
    solved at each cell (docs/model.md "Stability"; mode: angle and speed).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    touchdown_angles : array_like
        1-D, [deg] in [0, 90).
    speeds : array_like
        1-D apex speeds >= 0.
    ground : Ground, optional
        The compliant ground.
    tolerances : Tolerances, optional
        Error control of the compiled strides.
    scan_points : int
        Scan grid of the apex height per cell.

    Returns
    -------
    xarray.Dataset
        ``eigenvalue`` and ``apex_height`` of the lowest gait of each cell, ``n_solutions``,
        ``stable`` (any gait of the cell has |eig| < 1) and ``status`` (codes of
        ``segslip.Status``); NaN where no gait exists.

    Examples
    --------
    >>> import segslip
    >>> data = segslip.eigenvalue_map(segslip.StraightLeg(20.0), [24.0, 26.0], [1.6])
    >>> data.eigenvalue.dims
    ('touchdown_angle_deg', 'speed')
    """
    import xarray as xr

    check_leg(leg)
    ground = check_ground(ground)
    tolerances = check_tolerances(tolerances)
    scan_points = check_scan_points(scan_points)
    angles = np.atleast_1d(check.floats("touchdown_angles", touchdown_angles))
    speed_values = np.atleast_1d(check.floats("speeds", speeds))
    if angles.ndim != 1 or not np.all((angles >= 0.0) & (angles < 90.0)):
        raise ValueError(f"touchdown_angles must be a 1-D array in [0, 90) deg, got {touchdown_angles!r}")
    if speed_values.ndim != 1 or not np.all(speed_values >= 0.0) or not np.all(np.isfinite(speed_values)):
        raise ValueError(f"speeds must be a 1-D array of finite values >= 0, got {speeds!r}")
    p = core_parameters(leg, ground, tolerances, sensitivity=True)
    grid_angle, grid_speed = np.meshgrid(np.radians(angles), speed_values, indexing="ij")
    a = grid_angle.ravel()
    b = grid_speed.ravel()
    cos_td = np.cos(a)
    roots, summaries = _solve_many(p, np.full(a.size, fpc.MODE_HEIGHT_AT_SPEED), a, b, cos_td + _EDGE,
                                   cos_td + HEIGHT_SPAN, scan_points)
    shape = grid_angle.shape
    n_solutions = summaries[:, fpc.S_N_ROOTS].astype(int)
    first_ok = roots[:, 0, fpc.R_STATUS] == st.OK
    eigenvalue = np.where(first_ok, roots[:, 0, fpc.R_EIGENVALUE], np.nan)
    height = np.where(first_ok, roots[:, 0, fpc.R_HEIGHT], np.nan)
    stable = np.zeros(a.size, dtype=bool)
    for i in range(a.size):
        n = n_solutions[i]
        ok = roots[i, :n, fpc.R_STATUS] == st.OK
        stable[i] = bool(np.any(ok & (np.abs(roots[i, :n, fpc.R_EIGENVALUE]) < 1.0)))
    dims = ("touchdown_angle_deg", "speed")
    return xr.Dataset(
        {"eigenvalue": (dims, eigenvalue.reshape(shape)), "apex_height": (dims, height.reshape(shape)),
         "n_solutions": (dims, n_solutions.reshape(shape)), "stable": (dims, stable.reshape(shape)),
         "status": (dims, summaries[:, fpc.S_STATUS].astype(int).reshape(shape))},
        coords={"touchdown_angle_deg": angles, "speed": speed_values},
        attrs={"leg": json.dumps(leg.to_dict()), "ground": json.dumps(ground.to_dict()),
               "solved_for": "apex_height", "scan_points": scan_points},
    )
