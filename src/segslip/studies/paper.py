"""``segslip paper``: the paper's study (Fig. 2 analogues) with built-in defaults.

docs/model.md "The paper's headline, as a target": sweep the segment ratio lambda and the
rest knee angle phi0 (Fig. 2 left) and the spring placement p1, p2 (Fig. 2 right) for
the linear knee leg, with the rotational knee leg's lambda x phi0 plane beside it, at
the default gait (``segslip.model.options``); map e*, omega and PI; refine the optimum
with a bounded continuous optimiser; report it under every combination of the
docs/model.md options (omega_at x omega_units x weights x damping x normalisation), its
sensitivity to the gait speed, apex height, damping ratio and ground stiffness, and
whether "equal segments, about 110 deg" emerges. Beside the answer: the cost-only
optimum (w_omega = 0), the straight leg at the same gait, and the error of the passive
estimate against the actuated lossy gait (``segslip.cost.passive_check``), at the
optimum and over a coarse lambda x phi0 map (does the design answer survive on the
actuated cost?); the sensitivity also varies r (eq. 8) and the spring placement; the
self-stable optimum (|eigenvalue| < 1) is reported beside the unconstrained one; the
robustness section (``_robustness``) maps the step tolerance and viability of both knee
legs' lambda x phi0 planes on a coarse grid and tests Rummel & Seyfarth's (2008) claim
that segmented legs are more robust against the straight leg at the same gait.

Speed: every task (a whole sweep with its refinements and, for a stored plane, its
figure; a sensitivity row; the passive map) goes to one process pool at once, largest
first (``_Scheduler``), so both cores stay busy until the end.

Every PI is eq. 19 normalised by its own grid's least e* and largest omega, so a PI
value belongs to a grid: the study writes each default plane's spec (``specs/``) so that
``segslip optimize`` on it returns the same optimum and the same PI.
"""

from __future__ import annotations

import heapq
import itertools
import json
import math
import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..model import Robot, options
from ..model.options import ACTUATORS
from ..sweep import SweepSpec, local_workers, process_pool
from ._front import front_figures, front_summary
from ._output import MANIFEST, begin, check_output_folder, manifest_record, write_file
from ._figures import PANELS, dynamics_figure, passive_map_figure, plane_figure  # noqa: F401 (public here)
from ._robustness import (KINDS as ROBUST_KINDS, ROBUST_GRIDS, design_robustness, recommended_point,
                          recommended_task, robustness_figures, robustness_options, robustness_summary,
                          robustness_task)
from ._summary import headline_sentence, markdown, plane_title
from ._tasks import (best_cell, dynamics_figures, passive_map_figures, passive_map_task, plane_figures, plane_task,
                     sensitivity_task, sweep_task, tie_words)
from ._tasks import passive_error as _passive_error
from ._tasks import straight_baseline as _straight_baseline

_S = options.SETTINGS
#: the default gait and leg of the study: every value from ``segslip.model.options``
DEFAULT_GAIT = {"stiffness": _S["stiffness"].default, **options.DEFAULT_GAIT,
                **{name: _S[name].default for name in ("damping_ratio", "ground_stiffness_ratio",
                                                       "ground_damping_ratio", "ground_storage")}}
DEFAULT_ATTACHMENT = options.DEFAULT_ATTACHMENT  # p1 != p2: at p1 = p2 lambda and phi0 do not matter
P_PLANE_AT = {"segment_ratio": 1.0, "knee_angle": 110.0}  # the paper's claimed optimum
#: the recommended plane also stores the internal loads (peak knee torque, segment axial forces)
LOAD_OPTIONS = {"internal_loads": True}

#: the actuator of the premise's headline numbers (every actuator is in the passive map)
DEFAULT_ACTUATOR = options.SETTINGS["actuator"].default
GRIDS = {
    # lambda log-spaced symmetric about 1 (0.4 = 1/2.5), so lambda -> 1/lambda maps the grid onto itself
    # the planes of the other dynamics options (other_*) and the sensitivity grid only start their
    # refinements and normalise their PI: on coarser grids the refined optima agree with the finer grids'
    # to about 3 digits and every headline count is the same, so finer grids would only cost time
    "default": {"lambda": 31, "phi0": 45, "p": 20, "other_lambda": 21, "other_phi0": 23, "other_p": 14,
                "sensitivity_lambda": 15, "sensitivity_phi0": 17, "passive": 10},
    "small": {"lambda": 5, "phi0": 5, "p": 4, "other_lambda": 4, "other_phi0": 4, "other_p": 3,
              "sensitivity_lambda": 3, "sensitivity_phi0": 3, "passive": 3},
}
LAMBDA_RANGE = (0.4, 2.5)
PHI0_RANGE = (60.0, 170.0)
P_RANGE = (0.05, 1.0)
#: the varied values of the sensitivity table: the gait, damping and ground, r (the relative leg
#: stiffness, eq. 8) and the spring placement (p1, p2) of the lambda x phi0 plane
SENSITIVITY = {"speed": (1.3, 1.9), "height": (1.0, 1.1), "damping_ratio": (0.05, 0.2),
               "ground_stiffness_ratio": (30.0, 300.0), "stiffness": (10.0, 15.0, 30.0, 40.0),
               "p1": (0.15, 0.45), "p2": (0.45, 0.9)}
SMALL_SENSITIVITY = {"speed": (1.9,), "height": (1.1,), "damping_ratio": (0.2,), "ground_stiffness_ratio": (30.0,),
                     "stiffness": (30.0,), "p2": (0.9,)}

OMEGA_AT = options.OMEGA_AT
OMEGA_UNITS = options.OMEGA_UNITS
WEIGHTS = {"signed": {"w_e": 1.0, "w_omega": -1.0, "form": "signed"},
           "literal": {"w_e": 1.0, "w_omega": 1.0, "form": "literal"}}
DAMPING = ("reflected", "knee")  # the ratio rules; 'direct' takes a damper value, not a ratio
NORMALIZATION = options.NORMALIZATIONS
DEFAULT_OPTIONS = {"omega_at": _S["omega_at"].default, "omega_units": _S["omega_units"].default,
                   "weights": _S["form"].default, "damping": _S["damping"].default,
                   "normalization": _S["normalization"].default}
#: "equal segments, about 110 deg": lambda within 10 % of 1 and phi0 within 10 deg of 110
EMERGES = {"segment_ratio": (0.9, 1.1), "knee_angle": (100.0, 120.0)}
PLANES = ("linear_lambda_phi0", "linear_p1_p2", "rotational_lambda_phi0")
DYNAMICS_TITLE = (f"Cost of locomotion e* of the linear knee leg (p1 = {DEFAULT_ATTACHMENT[0]:g}, "
                  f"p2 = {DEFAULT_ATTACHMENT[1]:g}) under the four dynamics choices, on one colour scale")


def _axes(grid: dict, name: str, other_dynamics: bool = False) -> dict:
    prefix = "other_" if other_dynamics else ""
    lam = {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": grid[prefix + "lambda"], "scale": "log"}
    phi = {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": grid[prefix + "phi0"]}
    p_axis = {"start": P_RANGE[0], "stop": P_RANGE[1], "num": grid[prefix + "p"]}
    return {"p1": p_axis, "p2": dict(p_axis)} if name == "linear_p1_p2" else {"segment_ratio": lam, "knee_angle": phi}


def plane_definitions(grid: dict, damping: str, normalization: str) -> dict[str, tuple[str, dict, dict]]:
    """Each plane of the study as (leg kind, fixed values, axes).

    Parameters
    ----------
    grid : dict
        One of ``GRIDS`` (points per axis).
    damping, normalization : str
        The dynamics options of the planes.

    Returns
    -------
    dict
        Plane name -> (kind, fixed, axes), as ``SweepSpec.create`` takes them: the
        default dynamics on the grid's main axes, the other dynamics options on its
        ``other_*`` axes.
    """
    common = {**DEFAULT_GAIT, "damping": damping, "normalization": normalization}
    attachment = {"p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
    other = (damping, normalization) != (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    return {"linear_lambda_phi0": ("linear-knee", {**common, **attachment}, _axes(grid, "linear_lambda_phi0", other)),
            "linear_p1_p2": ("linear-knee", {**common, **P_PLANE_AT}, _axes(grid, "linear_p1_p2", other)),
            "rotational_lambda_phi0": ("rotational-knee", common, _axes(grid, "rotational_lambda_phi0", other))}


def spec_toml(kind: str, fixed: dict, axes: dict, extra_options: dict | None = None) -> str:
    """A sweep spec in the TOML layout ``segslip sweep``/``optimize`` read, with the
    default index options written out.

    Parameters
    ----------
    kind : str
        Leg kind.
    fixed : dict
        Flat fixed values (leg, ``speed``/``height``, ``ground_*``).
    axes : dict
        Axis name -> ``{start, stop, num, scale}``.
    extra_options : dict, optional
        More ``[options]`` (e.g. ``internal_loads``).

    Returns
    -------
    str
        The TOML text; ``load_spec`` of it gives the same spec (same hash).
    """
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        return str(v) if isinstance(v, int) and not isinstance(v, bool) else repr(float(v))

    def table(d):
        return "{ " + ", ".join(f"{k} = {value(v)}" for k, v in d.items()) + " }"

    sections = {"leg": {"kind": kind, **{k: v for k, v in fixed.items()
                                         if k not in ("speed", "height") and not k.startswith("ground_")}},
                "gait": {k: fixed[k] for k in ("speed", "height")},
                "ground": {k[len("ground_"):]: v for k, v in fixed.items() if k.startswith("ground_")},
                "options": {"omega_at": DEFAULT_OPTIONS["omega_at"], "omega_units": DEFAULT_OPTIONS["omega_units"],
                            **WEIGHTS[DEFAULT_OPTIONS["weights"]], **(extra_options or {})}}
    lines = ["# written by segslip paper: `segslip optimize` on this file gives the study's optimum and PI"]
    for section, items in sections.items():
        lines += ["", f"[{section}]"] + [f"{k} = {value(v)}" for k, v in items.items()]
    lines += ["", "[axes]"] + [f"{k} = {table(v)}" for k, v in axes.items()]
    return "\n".join(lines) + "\n"


def _spread(values: np.ndarray) -> dict:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {"min": None, "max": None, "relative_spread": None, "ok_points": 0}
    return {"min": float(finite.min()), "max": float(finite.max()),
            "relative_spread": float(finite.max() / finite.min() - 1.0), "ok_points": int(finite.size)}


def _emerges(parameters: dict) -> bool:
    return all(lo <= parameters.get(name, math.nan) <= hi for name, (lo, hi) in EMERGES.items())


def _is_default(combo: dict) -> bool:
    return all(combo[k] == v for k, v in DEFAULT_OPTIONS.items())


def _run_in(pool, function, *args) -> Future:
    """``function(*args)`` submitted to ``pool``, or run here at once when there is none."""
    if pool is None:
        future: Future = Future()
        future.set_result(function(*args))
        return future
    return pool.submit(function, *args)


@dataclass
class _Executor:
    """One process pool for every task of the study (started once): the sweeps' own
    ``segslip.sweep.process_pool``, whose workers ignore Ctrl-C."""

    workers: int
    pool: Any = None
    _context: Any = None

    def __enter__(self):
        self._context = process_pool(self.workers)
        self.pool = self._context.__enter__()
        return self

    def __exit__(self, *exc):
        return self._context.__exit__(*exc)

    def submit(self, function, *args):
        """Run ``function(*args)`` in the pool, or here without one."""
        return _run_in(self.pool, function, *args)


class _Drawer:
    """The study's figures, drawn one after another by one thread of this process while
    the workers compute (at once, in the caller, without a pool). Drawing in one process
    pays matplotlib's first-figure cost (fonts, mathtext: about a CPU second) once, where
    drawing in the workers paid it in each (``benchmarks/bench_figures.py`` measures it)."""

    def __init__(self, threaded: bool) -> None:
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="segslip-figures") if threaded else None
        self._drawn: dict = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def draw(self, key, function, *args) -> None:
        """Draw ``function(*args)`` (it returns the files written) under ``key``."""
        self._drawn[key] = _run_in(self._pool, function, *args)

    def files(self) -> dict:
        """key -> the files drawn, once every figure is done (a drawing's error is raised here)."""
        return {key: future.result() for key, future in self._drawn.items()}


class _Scheduler:
    """The study's tasks in the pool, largest first (each task is a whole sweep with its
    follow-ups, ``_tasks``), with at most ``workers + 1`` in flight: a task added later
    (a figure waiting for its planes) runs next, not behind every queued task."""

    def __init__(self, executor: _Executor, workers: int, say) -> None:
        self.executor, self.depth, self.say = executor, workers + 1, say
        self.waiting: list = []
        self.running: dict = {}
        self.results: dict = {}
        self._order = itertools.count()

    def add(self, key, function, job: dict, seconds: float, first: bool = False) -> None:
        """Queue ``function(job)`` under ``key``; ``seconds`` (its rough CPU time) orders
        the queue, after the tasks marked ``first``."""
        heapq.heappush(self.waiting, (not first, -seconds, next(self._order), key, function, job))

    def run(self, on_result) -> dict:
        """Run every task; ``on_result(key, result)`` may add tasks. Returns key -> result."""
        while self.waiting or self.running:
            while self.waiting and len(self.running) < self.depth:
                _first, _seconds, _order, key, function, job = heapq.heappop(self.waiting)
                self.running[self.executor.submit(function, job)] = key
            done, _pending = wait(list(self.running), return_when=FIRST_COMPLETED)
            for future in done:
                key = self.running.pop(future)
                self.results[key] = future.result()
                on_result(key, self.results[key])
        return self.results


#: rough CPU seconds of the tasks on one core: they only order the queue (largest first), so rough will do
#: added to a task whose result is drawn: it goes earlier, so that its figure is drawn (in this
#: process, ``_Drawer``) while the workers still compute
FIGURE_SECONDS = 1.2
POINT_SECONDS = 3e-4  # a grid point of a sweep
#: the placement plane with the knee's damper and spring: 3 of 4 cells have no gait (each a full scan) and
#: its refinements cross them, so it gets its own estimate
SLOW_PLANES = {("linear_p1_p2", "knee", "knee"): 2.5}


def _plane_seconds(name: str, damping: str, normalization: str, size: int) -> float:
    return SLOW_PLANES.get((name, damping, normalization), size * POINT_SECONDS + 0.2)



def _combos(name: str, damping: str, normalization: str) -> list[tuple[dict, dict]]:
    """(row, index options) of every index-option combination, the defaults first."""
    rows = []
    for omega_at, units, weights in itertools.product(OMEGA_AT, OMEGA_UNITS, WEIGHTS):
        row = {"plane": name, "omega_at": omega_at, "omega_units": units, "weights": weights,
               "damping": damping, "normalization": normalization}
        rows.append((row, {"omega_at": omega_at, "omega_units": units, **WEIGHTS[weights]}))
    return sorted(rows, key=lambda item: not _is_default(item[0]))


def _plane_jobs(scheduler: _Scheduler, out: Path, sizes: dict) -> list[Path]:
    """Every plane under each dynamics option (damping x normalisation); the default
    options' planes are stored, with their spec as TOML, and drawn."""
    files: list[Path] = []
    default = (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    for damping, normalization in itertools.product(DAMPING, NORMALIZATION):
        for name, (kind, fixed, axes) in plane_definitions(sizes, damping, normalization).items():
            job = {"kind": kind, "fixed": fixed, "axes": axes, "store": None,
                   "combos": _combos(name, damping, normalization)}
            seconds = _plane_seconds(name, damping, normalization, math.prod(axis["num"] for axis in axes.values()))
            if (damping, normalization) == default:
                (out / "stores").mkdir(exist_ok=True)
                (out / "specs").mkdir(exist_ok=True)
                files.append(write_file(out / "specs" / f"{name}.toml", spec_toml(
                    kind, fixed, axes, LOAD_OPTIONS if name == "linear_lambda_phi0" else None).encode()))
                job.update(store=out / "stores" / f"{name}.zarr", cost_only=True,
                           figure=(out, name, plane_title(name, DEFAULT_GAIT), DEFAULT_GAIT))
                seconds += FIGURE_SECONDS
                if name == "linear_lambda_phi0":  # the recommended plane: its stability and its internal loads
                    job.update(stable=dict(job["combos"][0][1]), options=LOAD_OPTIONS)
            scheduler.add(("plane", name, damping, normalization), plane_task, job, seconds,
                          first=(name, damping, normalization) in SLOW_PLANES)
    return files


def _sensitivity_axes(sizes: dict) -> dict:
    return {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": sizes["sensitivity_lambda"],
                              "scale": "log"},
            "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": sizes["sensitivity_phi0"]}}


def sensitivity_spec(sizes: dict, parameter: str, value: float) -> SweepSpec:
    """The spec of one varied row of the sensitivity table: the linear-knee lambda x phi0
    plane on the sensitivity grid with ``parameter`` set to ``value`` (``stiffness`` is
    r, eq. 8; ``p1``/``p2`` the spring placement).

    Parameters
    ----------
    sizes : dict
        One of ``GRIDS``.
    parameter : str
        A key of ``SENSITIVITY``.
    value : float
        Its value.

    Returns
    -------
    SweepSpec

    Examples
    --------
    >>> spec = sensitivity_spec(GRIDS["small"], "stiffness", 30.0)
    >>> spec.fixed_values["stiffness"], spec.shape
    (30.0, (3, 3))
    """
    base = {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
    return SweepSpec.create("linear-knee", fixed={**base, parameter: value}, axes=_sensitivity_axes(sizes))


def _sensitivity_jobs(scheduler: _Scheduler, sizes: dict, grid: str) -> None:
    base = {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
    size = sizes["sensitivity_lambda"] * sizes["sensitivity_phi0"]
    for parameter, values in (SMALL_SENSITIVITY if grid == "small" else SENSITIVITY).items():
        for value in values:
            job = {"kind": "linear-knee", "fixed": {**base, parameter: value}, "axes": _sensitivity_axes(sizes)}
            scheduler.add(("sensitivity", parameter, value), sensitivity_task, job, size * POINT_SECONDS + 0.05)


def _passive_map_job(scheduler: _Scheduler, out: Path, sizes: dict) -> None:
    n = sizes["passive"]
    axes = {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": n, "scale": "log"},
            "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": n}}
    fixed = {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
    title = (f"Passive premise on a coarse {n} x {n} map: the passive estimate against what the motors pay, by "
             f"actuator, at the same apex\nlinear knee, p1 = {DEFAULT_ATTACHMENT[0]:g}, p2 = {DEFAULT_ATTACHMENT[1]:g}; gait r = "
             f"{DEFAULT_GAIT['stiffness']:g}, apex speed {DEFAULT_GAIT['speed']:g}, apex height "
             f"{DEFAULT_GAIT['height']:g}, damping ratio {DEFAULT_GAIT['damping_ratio']:g}")
    # first, beside the slowest plane: on a cold numba cache the two workers then compile different parts
    # of the core at once (this task the single-gait and actuated kernels, the plane the sweep's)
    scheduler.add(("passive_map",), passive_map_task, {"fixed": fixed, "axes": axes, "gait": DEFAULT_GAIT,
                                                       "figure": (out, title)}, n * n * 2e-3 + FIGURE_SECONDS,
                  first=True)


#: rough CPU seconds of one design of a robustness plane (its steps and one coarse kernel)
ROBUST_POINT_SECONDS = 0.02


def _robustness_jobs(scheduler: _Scheduler, grid: str) -> None:
    """The robustness section (``_robustness``): each knee leg's coarse lambda x phi0 plane
    with the robustness outputs, and the straight leg on the same viability grid."""
    sizes = ROBUST_GRIDS[grid]
    axes = {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": sizes["lambda"],
                              "scale": "log"},
            "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": sizes["phi0"]}}
    for kind in ROBUST_KINDS:
        fixed = {**DEFAULT_GAIT, **({"p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
                                   if kind == "linear-knee" else {})}
        job = {"kind": kind, "fixed": fixed, "axes": axes, "options": robustness_options(sizes)}
        scheduler.add(("robustness", kind), robustness_task, job, sizes["lambda"] * sizes["phi0"] * ROBUST_POINT_SECONDS)
    scheduler.add(("robustness_straight",), _call, (design_robustness, "straight", {}, DEFAULT_GAIT, sizes), 0.05)


ROBUSTNESS_TITLE = (f"Robustness over lambda x phi0 (larger is better): steps of the ground survived for 50 strides\n"
                    f"open loop, and viability; gait r = {DEFAULT_GAIT['stiffness']:g}, apex speed "
                    f"{DEFAULT_GAIT['speed']:g}, apex height {DEFAULT_GAIT['height']:g}; linear knee p1 = "
                    f"{DEFAULT_ATTACHMENT[0]:g}, p2 = {DEFAULT_ATTACHMENT[1]:g}")


def _facts_job(scheduler: _Scheduler) -> None:
    axes = {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": 5, "scale": "log"},
            "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": 5}}
    scheduler.add(("p1_equals_p2",), sweep_task, {"kind": "linear-knee", "axes": axes,
                                                  "fixed": {**DEFAULT_GAIT, "p1": 0.5, "p2": 0.5}}, 0.01)


def _small_jobs(scheduler: _Scheduler) -> None:
    scheduler.add(("baseline",), _call, (straight_baseline, DEFAULT_GAIT), 0.01)
    scheduler.add(("passive_straight",), _call, (passive_error, "straight", {}, DEFAULT_GAIT), 0.01)


def _call(job: tuple):
    function, *args = job
    return function(*args)


def _optimum_row(optimum) -> dict:
    return {"grid_optimum": optimum.grid_parameters, "grid_value": optimum.grid_value,
            "optimum": optimum.parameters, "performance_index": optimum.value,
            "cost_of_locomotion": optimum.cost_of_locomotion, "mobility": optimum.mobility,
            "on_boundary": optimum.on_boundary, "optimizer_fixed_points": optimum.fixed_points,
            "eigenvalue": optimum.eigenvalue, "stable": optimum.stable, "ties": tie_words(optimum)}


def _optima(planes: dict) -> tuple[list[dict], int]:
    """The refined optimum under every option combination (index options recomputed
    from the stored outputs; dynamics options from their own sweeps), in the order of
    the planes and the option product."""
    combos, fixed_points = [], 0
    for result in planes.values():
        rows = sorted(result["optima"], key=lambda item: (OMEGA_AT.index(item[0]["omega_at"]),
                                                          OMEGA_UNITS.index(item[0]["omega_units"]),
                                                          list(WEIGHTS).index(item[0]["weights"])))
        for row, optimum in rows:
            fixed_points += optimum.fixed_points
            combos.append({**row, "grid": " x ".join(str(n) for n in result["dataset"]["cost_of_locomotion"].shape),
                           **_optimum_row(optimum),
                           "emerges": _emerges(optimum.parameters) if "segment_ratio" in optimum.parameters
                           else None, "status_counts": result["counts"]})
    return combos, fixed_points


def _diagonal_facts(dataset) -> dict:
    """The p1 x p2 plane's valley: on the diagonal p1 = p2 the leg is a linear spring
    (docs/model.md identity), so every diagonal cell ties; say so rather than crown one."""
    cost = dataset["cost_of_locomotion"]
    diagonal = np.array([float(cost.sel(p1=a, p2=b).values) for a in cost["p1"].values for b in cost["p2"].values
                         if abs(a - b) <= 1e-12])
    diagonal = diagonal[np.isfinite(diagonal)]
    plane_min = float(np.nanmin(cost.values)) if np.isfinite(cost.values).any() else None
    return {"cells": int(diagonal.size),
            "relative_spread": float(diagonal.max() / diagonal.min() - 1.0) if diagonal.size else None,
            "min": float(diagonal.min()) if diagonal.size else None,
            "diagonal_min_over_plane_min": float(diagonal.min() / plane_min) if diagonal.size and plane_min else None}


def _facts(planes: dict, equal: dict) -> dict:
    """e* facts (docs/model.md "What an independent check found")."""
    facts: dict[str, Any] = {"cost_spread": []}
    for (name, damping, normalization), result in planes.items():
        facts["cost_spread"].append({"plane": name, "damping": damping, "normalization": normalization,
                                     **_spread(result["dataset"]["cost_of_locomotion"].values)})
    facts["p1_equals_p2"] = {"p1": 0.5, "p2": 0.5, "grid": "5 x 5 over the lambda x phi0 plane",
                             **_spread(equal["dataset"]["cost_of_locomotion"].values),
                             "touchdown_angle_deg": _spread(equal["dataset"]["touchdown_angle_deg"].values)}
    default = (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    facts["p1_p2_diagonal"] = _diagonal_facts(planes[("linear_p1_p2", *default)]["dataset"])
    cost = planes[("rotational_lambda_phi0", *default)]["dataset"]["cost_of_locomotion"].values
    mirrored = cost[::-1, :]
    both = np.isfinite(cost) & np.isfinite(mirrored)
    facts["rotational_symmetry"] = {
        "max_relative_difference_e_star_lambda_vs_1_over_lambda":
            float(np.max(np.abs(cost[both] - mirrored[both]) / np.abs(cost[both]))) if both.any() else None,
        "points_compared": int(both.sum())}
    return facts


def _sensitivity(results: dict, sizes: dict, default_combo: dict, plane_spread) -> tuple[list, int]:
    """The default optimum as the gait, damping, ground, r and the spring placement vary.
    The default row IS the plane's own optimum (same grid, same PI); the varied rows use
    the coarser sensitivity grid, each PI normalised over its own grid."""
    rows = [{"varied": "default", "value": None, "grid": f"{sizes['lambda']} x {sizes['phi0']}",
             **{k: default_combo[k] for k in ("optimum", "performance_index", "cost_of_locomotion", "mobility",
                                              "on_boundary")},
             "cost_spread": plane_spread, "status_counts": default_combo["status_counts"]}]
    fixed_points = 0
    keys = sorted((key for key in results if key[0] == "sensitivity"),
                  key=lambda key: (list(SENSITIVITY).index(key[1]), key[2]))
    for _kind, parameter, value in keys:
        result = results[(_kind, parameter, value)]
        optimum = result["optimum"]
        fixed_points += result["points"] + optimum.fixed_points
        rows.append({"varied": parameter, "value": value,
                     "grid": f"{sizes['sensitivity_lambda']} x {sizes['sensitivity_phi0']}",
                     "optimum": optimum.parameters, "performance_index": optimum.value,
                     "cost_of_locomotion": optimum.cost_of_locomotion, "mobility": optimum.mobility,
                     "on_boundary": optimum.on_boundary, "cost_spread": result["cost_spread"],
                     "status_counts": result["counts"]})
    return rows, fixed_points


def straight_baseline(gait: dict | None = None) -> dict:
    """e* of the straight leg (same r, damping ratio and rule) at the same gait and
    ground: the baseline every knee design is compared with.

    Parameters
    ----------
    gait : dict, optional
        Values that replace ``DEFAULT_GAIT``'s.

    Returns
    -------
    dict
        ``cost_of_locomotion``, ``touchdown_angle_deg``, ``eigenvalue``, ``status``.

    Examples
    --------
    >>> round(straight_baseline()["cost_of_locomotion"], 4)
    0.1458
    """
    return _straight_baseline({**DEFAULT_GAIT, **(gait or {})})


def passive_error(kind: str, leg_values: dict, gait: dict | None = None) -> dict:
    """The passive estimate e* against the actuated lossy gait at the same apex
    (``segslip.cost.passive_check``) for one design at the default gait.

    Parameters
    ----------
    kind : str
        Leg kind.
    leg_values : dict
        The leg's own values (segment ratio, knee angle, p1, p2, ...).
    gait : dict, optional
        Values that replace ``DEFAULT_GAIT``'s.

    Returns
    -------
    dict
        ``passive_cost``, ``actuated_cost``, ``relative_error``, ``status``, ``reason``.

    Examples
    --------
    >>> round(passive_error("straight", {})["relative_error"], 2)
    0.48
    """
    return _passive_error(kind, leg_values, {**DEFAULT_GAIT, **(gait or {})})


def _passive_map_summary(result: dict, sizes: dict) -> dict:
    """The coarse map's error range and its best cells under the passive and the
    actuated cost (PI and least e*): does the design answer survive?"""
    data = result["dataset"]
    error = np.asarray(data["passive_relative_error"].values, dtype=float)
    finite = error[np.isfinite(error)]
    best = {"passive_pi": best_cell(data, "performance_index"),
            "actuated_pi": best_cell(data, "actuated_performance_index"),
            "passive_cost": best_cell(data, "cost_of_locomotion"), "actuated_cost": best_cell(data, "actuated_cost")}
    return {"grid": f"{sizes['passive']} x {sizes['passive']}", "cells": result["cells"],
            "checked": int(finite.size), "relative_error_min": float(finite.min()) if finite.size else None,
            "relative_error_max": float(finite.max()) if finite.size else None, "best_cells": best,
            "pi_answer_survives": best["passive_pi"] == best["actuated_pi"] and best["passive_pi"] is not None,
            "cost_answer_survives": best["passive_cost"] == best["actuated_cost"] and best["passive_cost"] is not None,
            "mobility": "of the passive gait in both indices (the same apex)",
            "actuator": DEFAULT_ACTUATOR, "actuators": {name: _actuator_map(data, name, best) for name in ACTUATORS}}


def _actuator_map(data, name: str, best: dict) -> dict:
    """One actuator over the coarse map: the passive estimate's error range, the best
    cells of PI and of the cost when ranked by what its motors pay, and whether they are
    the passive ranking's."""
    error = np.asarray(data[f"{name}_error_percent"].values, dtype=float) / 100.0
    cost = np.asarray(data[f"{name}_cost"].values, dtype=float)
    finite = error[np.isfinite(error)]
    pi_cell, cost_cell = best_cell(data, f"{name}_performance_index"), best_cell(data, f"{name}_cost")
    return {"checked": int(finite.size), "relative_error_min": float(finite.min()) if finite.size else None,
            "relative_error_max": float(finite.max()) if finite.size else None,
            "relative_error_median": float(np.median(finite)) if finite.size else None,
            "cost_min": float(np.nanmin(cost)) if np.isfinite(cost).any() else None,
            "best_pi": pi_cell, "best_cost": cost_cell,
            "pi_answer_survives": pi_cell == best["passive_pi"] and pi_cell is not None,
            "cost_answer_survives": cost_cell == best["passive_cost"] and cost_cell is not None}


def _run_tasks(executor: _Executor, workers: int, out: Path, sizes: dict, grid: str, say) -> tuple[dict, list]:
    """Every task of the study submitted at once, largest first; each figure drawn
    (``_Drawer``) as soon as its data are in, the dynamics figure when its four planes are."""
    scheduler = _Scheduler(executor, workers, say)
    files = _plane_jobs(scheduler, out, sizes)
    _sensitivity_jobs(scheduler, sizes, grid)
    _passive_map_job(scheduler, out, sizes)
    _facts_job(scheduler)
    _small_jobs(scheduler)
    _robustness_jobs(scheduler, grid)
    linear = [("plane", "linear_lambda_phi0", *key) for key in itertools.product(DAMPING, NORMALIZATION)]
    main_plane = ("plane", "linear_lambda_phi0", DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    robust = [("robustness", kind) for kind in ROBUST_KINDS] + [("robustness_straight",), main_plane]

    def on_result(key, result):
        if key[0] == "plane":
            say(f"{key[1]} (damping {key[2]}, normalization {key[3]}): {result['summary']}")
        if key[0] in ("plane", "passive_map") and result.get("figure"):
            drawer.draw(key, plane_figures if key[0] == "plane" else passive_map_figures, result)
        if key == ("plane", "linear_lambda_phi0", DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"]) \
                and result["optima"][0][1].parameters:  # the passive check at the default optimum
            leg = {**result["optima"][0][1].parameters, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
            scheduler.add(("passive_optimum",), _call, (passive_error, "linear-knee", leg, DEFAULT_GAIT), 0.01)
        if key == main_plane and (chosen := recommended_point(result)) is not None:  # its robustness, in a worker
            scheduler.add(("robustness_recommended",), recommended_task,
                          (chosen["point"], {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]},
                           ROBUST_GRIDS[grid]), 0.05, first=True)
        if key in linear and all(k in scheduler.results for k in linear):  # the last of the four
            datasets = {k[1:]: (None, scheduler.results[k]["dataset"][["cost_of_locomotion", "status"]], None)
                        for k in linear}
            drawer.draw(("dynamics",), dynamics_figures, {"out": out, "datasets": datasets, "title": DYNAMICS_TITLE})
        if key in robust and all(k in scheduler.results for k in robust):  # the robustness maps, once all are in
            drawer.draw(("robustness_figure",), robustness_figures, {
                "out": out, "title": ROBUSTNESS_TITLE, "straight": scheduler.results[("robustness_straight",)],
                "recommended": recommended_point(scheduler.results[main_plane]),
                "datasets": {kind: scheduler.results[("robustness", kind)]["dataset"] for kind in ROBUST_KINDS}})

    with _Drawer(threaded=executor.pool is not None) as drawer:
        results = scheduler.run(on_result)
        # the front of the default plane: its stored dataset, no new sweep (one straight-leg gait)
        main_result = results[main_plane]
        results[("front",)] = front_summary(main_result["spec"], main_result["dataset"], _optimum_quantities(
            main_result), Robot(**SI_ROBOT).unit("torque"))
        drawer.draw(("front_figure",), front_figures, {"out": out, "front": results[("front",)]["front"],
                                                       "title": FRONT_TITLE})
        drawn = drawer.files()
    for key, written in drawn.items():
        if key in (("dynamics",), ("robustness_figure",), ("front_figure",)):
            results[key] = written
        else:
            results[key]["files"] = written
    return results, files


def run_paper(out_dir, *, grid: str = "default", workers: int | None = None, log=None) -> dict:
    """Run the study into ``out_dir`` (figures, stores, specs, summary.md/json).

    Parameters
    ----------
    out_dir : str or Path
        Output folder: created, or empty, or one a previous run wrote (its
        ``paper-manifest.json`` lists and hashes every file; ``studies._output``). Any
        other content, a changed file or a symbolic link is refused before the study
        computes; every file is written to a temporary and renamed into place.
    grid : {"default", "small"}
        ``small`` is the reduced grid of the tests.
    workers : int, optional
        Processes (default: the machine's cores).
    log : callable, optional
        Called with one progress line at a time.

    Returns
    -------
    dict
        The summary (also written as ``summary.json``).
    """

    if grid not in GRIDS:
        raise ValueError(f"grid must be one of {', '.join(map(repr, GRIDS))}; got {grid!r}")
    say = log or (lambda message: None)
    started = time.perf_counter()
    out = check_output_folder(out_dir)  # before any work: a folder of the user's is refused, not written into
    workers = local_workers(workers)
    out.mkdir(parents=True, exist_ok=True)
    begin(out, grid, __version__)  # the folder is the study's from here on, even if this run is killed
    sizes = GRIDS[grid]
    with _Executor(workers) as executor:
        results, files = _run_tasks(executor, workers, out, sizes, grid, say)
    summary = _summary(results, sizes, grid, workers)
    summary["seconds"] = round(time.perf_counter() - started, 2)
    files += [f for key, result in results.items() if key[0] in ("plane", "passive_map")
              for f in result.get("files", [])] + list(results[("dynamics",)]) + list(results[("robustness_figure",)]) \
        + list(results[("front_figure",)])
    files.append(write_file(out / "summary.json", json.dumps(summary, indent=1, default=_json_default).encode()))
    files.append(write_file(out / "summary.md", markdown(summary).encode()))
    _write_manifest(out, files, grid, __version__)
    return summary


def _summary(results: dict, sizes: dict, grid: str, workers: int) -> dict:
    """summary.json's content from the tasks' results."""
    default = (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    planes = {key[1:]: result for key, result in results.items() if key[0] == "plane"}
    planes = {key: planes[key] for key in sorted(planes, key=lambda k: (DAMPING.index(k[1]),
                                                                        NORMALIZATION.index(k[2]),
                                                                        PLANES.index(k[0])))}
    combos, fixed_points = _optima(planes)
    best = {c["plane"]: c for c in combos if _is_default(c)}
    main = planes[("linear_lambda_phi0", *default)]
    plane_spread = _spread(main["dataset"]["cost_of_locomotion"].values)
    sensitivity, count = _sensitivity(results, sizes, best["linear_lambda_phi0"], plane_spread["relative_spread"])
    cost_only = {name: {k: v for k, v in _optimum_row(planes[(name, *default)]["cost_only"]).items()
                        if k != "performance_index"} for name in PLANES}
    passive_map = results[("passive_map",)]
    fixed_points += (count + sum(p["points"] for p in planes.values()) + results[("p1_equals_p2",)]["points"]
                     + sum(c["optimizer_fixed_points"] for c in cost_only.values()) + passive_map["points"]
                     + sum(results[("robustness", kind)]["points"] for kind in ROBUST_KINDS))
    sentence, emerged = headline_sentence(combos, DEFAULT_OPTIONS)
    return {
        "study": "segslip paper: Chatzakos & Papadopoulos Fig. 2 analogues (docs/model.md)",
        "grid": grid, "grid_sizes": sizes, "workers": workers,
        "default_gait": DEFAULT_GAIT, "attachment_lambda_phi0_plane": list(DEFAULT_ATTACHMENT),
        "p_plane_at": P_PLANE_AT, "default_options": DEFAULT_OPTIONS,
        "emergence_criterion": {k: list(v) for k, v in EMERGES.items()},
        "planes": {name: {"spec": planes[(name, *default)]["spec"].to_dict(),
                          "status_counts": planes[(name, *default)]["counts"], "store": f"stores/{name}.zarr",
                          "spec_toml": f"specs/{name}.toml"} for name in PLANES},
        "default_optimum": {name: {k: best[name][k] for k in ("optimum", "grid_optimum", "performance_index",
                                                              "cost_of_locomotion", "mobility", "on_boundary",
                                                              "eigenvalue", "stable", "ties")}
                            for name in PLANES},
        "cost_only_optimum": cost_only,
        "stability": main.get("stable"),
        "recommendation": (rec := recommendation(best["linear_lambda_phi0"], main.get("stable"))),
        "robustness": robustness_summary({kind: results[("robustness", kind)] for kind in ROBUST_KINDS},
                                         {"point": rec["point"], "which": rec["which"]},
                                         {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]},
                                         grid, results[("robustness_straight",)],
                                         results.get(("robustness_recommended",))),
        "internal_loads": main.get("loads"),
        "front": {k: v for k, v in results[("front",)].items() if k != "front"},
        "straight_baseline": results[("baseline",)],
        "passive_check": results.get(("passive_optimum",)),
        "passive_check_straight": results[("passive_straight",)],
        "passive_map": _passive_map_summary(passive_map, sizes),
        "optima": combos,
        "sensitivity": sensitivity,
        "facts": _facts(planes, results[("p1_equals_p2",)]),
        "headline": sentence,
        "emerges_under": emerged,
        "fixed_points": fixed_points,
        "segslip_version": __version__,
    }


#: the robot the first screen gives the recommendation for in SI: the tutorial's
#: (docs/tutorial.md), whose r = k l0 / (m g) = 20 is the study's default
SI_ROBOT = {"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0}


def recommendation(default: dict, stability: dict | None) -> dict:
    """The design to build: the default plane's PI optimum when its gait is self-stable,
    else the best self-stable design; with its gait solved again at the default gait,
    and in SI for ``SI_ROBOT`` (segment and spring lengths, knee spring, mean power, the
    energy lost per stride, the peak knee torque).

    Returns
    -------
    dict
        ``which`` ("PI optimum" or "best self-stable design"), ``point``, ``eigenvalue``,
        ``stable``, ``cost_of_locomotion``, ``performance_index`` and ``normalised_over``
        (its PI's cells), ``robot``, ``si`` and the gait in SI.
    """
    from ..cost import cost_of, peak_knee_torque
    from ..gaits import fixed_point
    from ..model import LinearKneeLeg, Robot
    from ..model.units import design_in_si

    stable = (stability or {}).get("stable") or {}
    use_stable = not default.get("stable") and stable.get("optimum")
    chosen = stable if use_stable else default
    point = chosen["optimum"]
    cells = (stability or {}).get("stable_cells") if use_stable else None
    total = (stability or {}).get("cells")
    g = DEFAULT_GAIT
    leg = LinearKneeLeg(g["stiffness"], point["segment_ratio"], point["knee_angle"], attachment=DEFAULT_ATTACHMENT,
                        damping_ratio=g["damping_ratio"])
    robot = Robot(**SI_ROBOT)
    gait = fixed_point(leg, speed=g["speed"], height=g["height"])
    out = {"which": "best self-stable design" if use_stable else "PI optimum", "point": point,
           "performance_index": chosen.get("performance_index"),
           "normalised_over": (f"the plane's {cells} self-stable cells of {total}" if use_stable
                               else f"the plane's {total} cells" if total else "the plane's cells"),
           "robot": robot.settings(), "speed_mps": robot.to_si(g["speed"], "speed"),
           "height_m": robot.to_si(g["height"], "length"), "si": design_in_si(robot, leg),
           "eigenvalue": gait.eigenvalue, "stable": gait.stable}
    if gait.ok:
        record = cost_of(gait.stride, robot)
        out.update(cost_of_locomotion=record.cost_of_locomotion, mean_power_w=record.si["mean_power_w"],
                   energy_per_stride_j=record.si["energy_per_stride_j"],
                   peak_knee_torque_nm=robot.to_si(peak_knee_torque(leg, gait), "torque"))
    return out


#: the front figure's title: what it shows
FRONT_TITLE = ("Trade-off front of the linear-knee lambda x phi0 plane (default options): e*, mobility and peak "
               "knee torque\nblue = designs no other beats in all three, grey = the others, star = best PI cell, "
               "dashed = straight leg")


def _optimum_quantities(plane: dict) -> dict | None:
    """The refined PI optimum's cost, mobility and peak knee torque [m g l0] (its gait
    solved again at the default gait, as the recommendation does)."""
    from ..cost import peak_knee_torque
    from ..gaits import fixed_point
    from ..model import LinearKneeLeg

    optimum = plane["optima"][0][1]
    if not optimum.parameters:
        return None
    g = DEFAULT_GAIT
    leg = LinearKneeLeg(g["stiffness"], optimum.parameters["segment_ratio"], optimum.parameters["knee_angle"],
                        attachment=DEFAULT_ATTACHMENT, damping_ratio=g["damping_ratio"])
    gait = fixed_point(leg, speed=g["speed"], height=g["height"])
    if not gait.ok:
        return None
    return {"optimum": dict(optimum.parameters), "cost_of_locomotion": optimum.cost_of_locomotion,
            "mobility": optimum.mobility, "peak_knee_torque": peak_knee_torque(leg, gait)}


def _write_manifest(out: Path, files: list[Path], grid: str, version: str) -> None:
    stores = [f"stores/{name}.zarr" for name in PLANES]
    write_file(out / MANIFEST, manifest_record(out, files, stores, grid, version))


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.bool_):
        return bool(value)
    raise TypeError(f"not JSON serialisable: {value!r}")
