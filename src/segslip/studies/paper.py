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
estimate against the actuated lossy gait (``segslip.cost.passive_check``).

Every PI is eq. 19 normalised by its own grid's least e* and largest omega, so a PI
value belongs to a grid: the study writes each default plane's spec (``specs/``) so that
``segslip optimize`` on it returns the same optimum and the same PI.
"""

from __future__ import annotations

import itertools
import json
import math
import time
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..cost import cost_of, passive_check
from ..gaits import fixed_point
from ..model import build_ground, build_leg, options
from ..sweep import SweepSpec, local_workers, process_pool, refine_optimum, run_sweep, with_options
from ._figures import PANELS, dynamics_figure, figure_dynamics, figure_plane, plane_figure  # noqa: F401 (public here)
from ._summary import headline_sentence, markdown, plane_title

_S = options.SETTINGS
#: the default gait and leg of the study: every value from ``segslip.model.options``
DEFAULT_GAIT = {"stiffness": _S["stiffness"].default, **options.DEFAULT_GAIT,
                **{name: _S[name].default for name in ("damping_ratio", "ground_stiffness_ratio",
                                                       "ground_damping_ratio", "ground_storage")}}
DEFAULT_ATTACHMENT = options.DEFAULT_ATTACHMENT  # p1 != p2: at p1 = p2 lambda and phi0 do not matter
P_PLANE_AT = {"segment_ratio": 1.0, "knee_angle": 110.0}  # the paper's claimed optimum

GRIDS = {
    # lambda log-spaced symmetric about 1 (0.4 = 1/2.5), so lambda -> 1/lambda maps the grid onto itself
    "default": {"lambda": 31, "phi0": 45, "p": 20, "sensitivity_lambda": 21, "sensitivity_phi0": 23},
    "small": {"lambda": 5, "phi0": 5, "p": 4, "sensitivity_lambda": 3, "sensitivity_phi0": 3},
}
LAMBDA_RANGE = (0.4, 2.5)
PHI0_RANGE = (60.0, 170.0)
P_RANGE = (0.05, 1.0)
SENSITIVITY = {"speed": (1.3, 1.9), "height": (1.0, 1.1), "damping_ratio": (0.05, 0.2),
               "ground_stiffness_ratio": (30.0, 300.0)}
SMALL_SENSITIVITY = {"speed": (1.9,), "height": (1.1,), "damping_ratio": (0.2,), "ground_stiffness_ratio": (30.0,)}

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


def _axes(grid: dict, name: str) -> dict:
    lam = {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": grid["lambda"], "scale": "log"}
    phi = {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": grid["phi0"]}
    p_axis = {"start": P_RANGE[0], "stop": P_RANGE[1], "num": grid["p"]}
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
        Plane name -> (kind, fixed, axes), as ``SweepSpec.create`` takes them.
    """
    common = {**DEFAULT_GAIT, "damping": damping, "normalization": normalization}
    attachment = {"p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
    return {"linear_lambda_phi0": ("linear-knee", {**common, **attachment}, _axes(grid, "linear_lambda_phi0")),
            "linear_p1_p2": ("linear-knee", {**common, **P_PLANE_AT}, _axes(grid, "linear_p1_p2")),
            "rotational_lambda_phi0": ("rotational-knee", common, _axes(grid, "rotational_lambda_phi0"))}


def spec_toml(kind: str, fixed: dict, axes: dict) -> str:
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

    Returns
    -------
    str
        The TOML text; ``load_spec`` of it gives the same spec (same hash).
    """
    def value(v):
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
                            **WEIGHTS[DEFAULT_OPTIONS["weights"]]}}
    lines = ["# written by segslip paper: `segslip optimize` on this file gives the study's optimum and PI"]
    for section, items in sections.items():
        lines += ["", f"[{section}]"] + [f"{k} = {value(v)}" for k, v in items.items()]
    lines += ["", "[axes]"] + [f"{k} = {table(v)}" for k, v in axes.items()]
    return "\n".join(lines) + "\n"


def _chunk_size(spec: SweepSpec, workers: int) -> int:
    return max(16, math.ceil(spec.size / (4 * max(workers, 1))))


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


@dataclass
class _Executor:
    """One process pool for every sweep of the study (started once): the sweeps' own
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

    def sweep(self, spec: SweepSpec, out=None):
        return run_sweep(spec, out, workers=1, executor=self.pool, chunk_size=_chunk_size(spec, self.workers),
                         overwrite=True, progress=False)

    def submit(self, function, *args):
        """Run ``function(*args)`` in the pool (beside the sweeps), or here without one."""
        if self.pool is None:
            future: Future = Future()
            future.set_result(function(*args))
            return future
        return self.pool.submit(function, *args)


def _run_planes(executor: _Executor, out: Path, sizes: dict, say) -> tuple[dict, int, list[Path]]:
    """Every plane under each dynamics option (damping x normalisation); the default
    options' planes are stored, with their spec as TOML."""
    datasets: dict[tuple, tuple] = {}
    fixed_points = 0
    files: list[Path] = []
    for damping, normalization in itertools.product(DAMPING, NORMALIZATION):
        for name, (kind, fixed, axes) in plane_definitions(sizes, damping, normalization).items():
            spec = SweepSpec.create(kind, fixed=fixed, axes=axes)
            store = None
            if (damping, normalization) == (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"]):
                store = out / "stores" / f"{name}.zarr"
                store.parent.mkdir(exist_ok=True)
                (out / "specs").mkdir(exist_ok=True)
                files.append(out / "specs" / f"{name}.toml")
                files[-1].write_text(spec_toml(kind, fixed, axes))
            run = executor.sweep(spec, store)
            fixed_points += run.points_computed
            datasets[(name, damping, normalization)] = (spec, run.dataset, run.counts)
            say(f"{name} (damping {damping}, normalization {normalization}): {run.summary()}")
    return datasets, fixed_points, files


def _optimum_row(optimum) -> dict:
    return {"grid_optimum": optimum.grid_parameters, "grid_value": optimum.grid_value,
            "optimum": optimum.parameters, "performance_index": optimum.value,
            "cost_of_locomotion": optimum.cost_of_locomotion, "mobility": optimum.mobility,
            "on_boundary": optimum.on_boundary, "optimizer_fixed_points": optimum.fixed_points}


def _refine(spec: SweepSpec, dataset, objective: str = "performance_index"):
    """``refine_optimum`` on a dataset without its attributes (a worker's argument)."""
    return refine_optimum(spec, dataset, objective)


def _optima(datasets: dict, executor: _Executor) -> tuple[list[dict], int]:
    """The refined optimum under every option combination (index options recomputed
    from the stored outputs; dynamics options from their own sweeps), refined in the
    pool's workers (each refinement is independent and deterministic)."""
    jobs = []
    for (name, damping, normalization), (spec, dataset, counts) in datasets.items():
        light = dataset[["status", "thigh_length", "shank_length", "min_leg_length", "stance_mobility_integral",
                         "stance_time", "cost_of_locomotion", "mobility", "performance_index"]].load()
        for omega_at, units, weights in itertools.product(OMEGA_AT, OMEGA_UNITS, WEIGHTS):
            o_spec, o_data = with_options(spec, light, omega_at=omega_at, omega_units=units, **WEIGHTS[weights])
            row = {"plane": name, "omega_at": omega_at, "omega_units": units, "weights": weights,
                   "damping": damping, "normalization": normalization, "status_counts": counts}
            jobs.append((row, executor.submit(_refine, o_spec, o_data)))
    combos, fixed_points = [], 0
    for row, job in jobs:
        optimum = job.result()
        fixed_points += optimum.fixed_points
        combos.append({**{k: v for k, v in row.items() if k != "status_counts"}, **_optimum_row(optimum),
                       "emerges": _emerges(optimum.parameters) if "segment_ratio" in optimum.parameters else None,
                       "status_counts": row["status_counts"]})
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


def _facts(datasets: dict, executor: _Executor) -> tuple[dict, int]:
    """e* facts (docs/model.md "What an independent check found")."""
    facts: dict[str, Any] = {"cost_spread": []}
    for (name, damping, normalization), (_spec, dataset, _counts) in datasets.items():
        facts["cost_spread"].append({"plane": name, "damping": damping, "normalization": normalization,
                                     **_spread(dataset["cost_of_locomotion"].values)})
    axes = {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": 5, "scale": "log"},
            "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": 5}}
    equal_run = executor.sweep(SweepSpec.create("linear-knee", fixed={**DEFAULT_GAIT, "p1": 0.5, "p2": 0.5},
                                                axes=axes))
    facts["p1_equals_p2"] = {"p1": 0.5, "p2": 0.5, "grid": "5 x 5 over the lambda x phi0 plane",
                             **_spread(equal_run.dataset["cost_of_locomotion"].values),
                             "touchdown_angle_deg": _spread(equal_run.dataset["touchdown_angle_deg"].values)}
    default = (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    facts["p1_p2_diagonal"] = _diagonal_facts(datasets[("linear_p1_p2", *default)][1])
    cost = datasets[("rotational_lambda_phi0", *default)][1]["cost_of_locomotion"].values
    mirrored = cost[::-1, :]
    both = np.isfinite(cost) & np.isfinite(mirrored)
    facts["rotational_symmetry"] = {
        "max_relative_difference_e_star_lambda_vs_1_over_lambda":
            float(np.max(np.abs(cost[both] - mirrored[both]) / np.abs(cost[both]))) if both.any() else None,
        "points_compared": int(both.sum())}
    return facts, equal_run.points_computed


def _sensitivity(executor: _Executor, sizes: dict, grid: str, default_combo: dict, plane_spread) -> tuple[list, int]:
    """The default optimum as the gait, damping and ground vary. The default row IS the
    plane's own optimum (same grid, same PI); the varied rows use the coarser
    sensitivity grid, each PI normalised over its own grid."""
    rows = [{"varied": "default", "value": None, "grid": f"{sizes['lambda']} x {sizes['phi0']}",
             **{k: default_combo[k] for k in ("optimum", "performance_index", "cost_of_locomotion", "mobility",
                                              "on_boundary")},
             "cost_spread": plane_spread, "status_counts": default_combo["status_counts"]}]
    fixed_points = 0
    axes = {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": sizes["sensitivity_lambda"],
                              "scale": "log"},
            "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": sizes["sensitivity_phi0"]}}
    base = {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
    for parameter, values in (SMALL_SENSITIVITY if grid == "small" else SENSITIVITY).items():
        for value in values:
            spec = SweepSpec.create("linear-knee", fixed={**base, parameter: value}, axes=axes)
            run = executor.sweep(spec)
            optimum = refine_optimum(spec, run.dataset)
            fixed_points += run.points_computed + optimum.fixed_points
            rows.append({"varied": parameter, "value": value,
                         "grid": f"{sizes['sensitivity_lambda']} x {sizes['sensitivity_phi0']}",
                         "optimum": optimum.parameters, "performance_index": optimum.value,
                         "cost_of_locomotion": optimum.cost_of_locomotion, "mobility": optimum.mobility,
                         "on_boundary": optimum.on_boundary,
                         "cost_spread": _spread(run.dataset["cost_of_locomotion"].values)["relative_spread"],
                         "status_counts": run.counts})
    return rows, fixed_points


def straight_baseline(gait: dict | None = None) -> dict:
    """e* of the straight leg (same r, damping ratio and rule) at the same gait and
    ground: the baseline every knee design is compared with (issue: no baseline).

    Returns
    -------
    dict
        ``cost_of_locomotion``, ``touchdown_angle_deg``, ``eigenvalue``, ``status``.
    """

    gait = {**DEFAULT_GAIT, **(gait or {})}
    leg = build_leg({"leg": "straight", "stiffness": gait["stiffness"], "damping_ratio": gait["damping_ratio"]})
    point = fixed_point(leg, speed=gait["speed"], height=gait["height"], ground=build_ground(gait))
    record = cost_of(point)
    return {"leg": leg.to_dict(), "status": point.status, "cost_of_locomotion": record.cost_of_locomotion,
            "touchdown_angle_deg": point.touchdown_angle_deg if point.ok else None,
            "eigenvalue": point.eigenvalue if point.ok else None}


def passive_error(kind: str, leg_values: dict, gait: dict | None = None) -> dict:
    """The passive estimate e* against the actuated lossy gait at the same apex
    (``segslip.cost.passive_check``) for one design at the default gait."""

    gait = {**DEFAULT_GAIT, **(gait or {})}
    leg = build_leg({"leg": kind, "stiffness": gait["stiffness"], "damping_ratio": gait["damping_ratio"],
                     **leg_values})
    check = passive_check(leg, speed=gait["speed"], height=gait["height"], ground=build_ground(gait))
    return {"leg": leg.to_dict(), "status": check.status, "reason": check.reason,
            "damping_ratio": gait["damping_ratio"], "passive_cost": check.passive_cost,
            "actuated_cost": check.actuated_cost, "relative_error": check.relative_error}


def _cost_only_jobs(datasets: dict, executor: _Executor) -> dict:
    """The cost-only optimum (least e*, w_omega = 0) of each default plane, submitted to
    the pool (collected by ``_cost_only``)."""
    jobs = {}
    for name in PLANES:
        spec, dataset, _counts = datasets[(name, DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])]
        light = dataset[["status", "cost_of_locomotion", "mobility", "performance_index"]].load()
        jobs[name] = executor.submit(_refine, spec, light, "cost_of_locomotion")
    return jobs


def _cost_only(jobs: dict) -> tuple[dict, int]:
    out, fixed_points = {}, 0
    for name, job in jobs.items():
        optimum = job.result()
        fixed_points += optimum.fixed_points
        out[name] = {k: v for k, v in _optimum_row(optimum).items() if k != "performance_index"}
    return out, fixed_points


def run_paper(out_dir, *, grid: str = "default", workers: int | None = None, log=None) -> dict:
    """Run the study into ``out_dir`` (figures, stores, specs, summary.md/json).

    Parameters
    ----------
    out_dir : str or Path
        Output folder (created).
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
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    workers = local_workers(workers)
    sizes = GRIDS[grid]
    default = (DEFAULT_OPTIONS["damping"], DEFAULT_OPTIONS["normalization"])
    with _Executor(workers) as executor:
        baseline = executor.submit(straight_baseline)
        straight_passive = executor.submit(passive_error, "straight", {})
        datasets, fixed_points, files = _run_planes(executor, out, sizes, say)
        combos, count = _optima(datasets, executor)
        fixed_points += count
        say(f"optimum refined under {len(combos)} option combinations")
        best = {c["plane"]: c for c in combos if _is_default(c)}
        optimum = best["linear_lambda_phi0"]["optimum"]
        passive = executor.submit(passive_error, "linear-knee", {**optimum, "p1": DEFAULT_ATTACHMENT[0],
                                                                 "p2": DEFAULT_ATTACHMENT[1]}) if optimum else None
        cost_only_jobs = _cost_only_jobs(datasets, executor)
        facts, count = _facts(datasets, executor)
        fixed_points += count
        plane_spread = _spread(datasets[("linear_lambda_phi0", *default)][1]["cost_of_locomotion"].values)
        sensitivity, count = _sensitivity(executor, sizes, grid, best["linear_lambda_phi0"],
                                          plane_spread["relative_spread"])
        fixed_points += count
        say(f"sensitivity: {len(sensitivity)} sweeps")
        cost_only, count = _cost_only(cost_only_jobs)
        fixed_points += count
        baseline, passive = baseline.result(), (passive.result() if passive is not None else None)
        straight_passive = straight_passive.result()
    for name in PLANES:
        files += figure_plane(out, name, datasets[(name, *default)][1], best[name], plane_title(name, DEFAULT_GAIT),
                              baseline.get("cost_of_locomotion"))
    files += figure_dynamics(out, datasets, DYNAMICS_TITLE)
    sentence, emerged = headline_sentence(combos, DEFAULT_OPTIONS)
    summary = {
        "study": "segslip paper: Chatzakos & Papadopoulos Fig. 2 analogues (docs/model.md)",
        "grid": grid, "grid_sizes": sizes, "workers": workers,
        "default_gait": DEFAULT_GAIT, "attachment_lambda_phi0_plane": list(DEFAULT_ATTACHMENT),
        "p_plane_at": P_PLANE_AT, "default_options": DEFAULT_OPTIONS,
        "emergence_criterion": {k: list(v) for k, v in EMERGES.items()},
        "planes": {name: {"spec": datasets[(name, *default)][0].to_dict(),
                          "status_counts": datasets[(name, *default)][2], "store": f"stores/{name}.zarr",
                          "spec_toml": f"specs/{name}.toml"} for name in PLANES},
        "default_optimum": {name: {k: best[name][k] for k in ("optimum", "grid_optimum", "performance_index",
                                                              "cost_of_locomotion", "mobility", "on_boundary")}
                            for name in PLANES},
        "cost_only_optimum": cost_only,
        "straight_baseline": baseline,
        "passive_check": passive,
        "passive_check_straight": straight_passive,
        "optima": combos,
        "sensitivity": sensitivity,
        "facts": facts,
        "headline": sentence,
        "emerges_under": emerged,
        "fixed_points": fixed_points,
        "segslip_version": __version__,
        "seconds": round(time.perf_counter() - started, 2),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default))
    (out / "summary.md").write_text(markdown(summary))
    files += [out / "summary.json", out / "summary.md"]
    _write_manifest(out, files, grid, __version__)
    return summary


def _write_manifest(out: Path, files: list[Path], grid: str, version: str) -> None:
    listed = sorted({str(f.relative_to(out)) for f in files} | {"paper-manifest.json"} |
                    {f"stores/{name}.zarr" for name in PLANES})
    command = f"segslip paper --out {out}" + ("" if grid == "default" else f" --grid {grid}")
    (out / "paper-manifest.json").write_text(json.dumps({"files": listed, "segslip_version": version,
                                                          "command": command}, indent=1))


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.bool_):
        return bool(value)
    raise TypeError(f"not JSON serialisable: {value!r}")
