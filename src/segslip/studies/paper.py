"""``segslip paper``: the paper's study (Fig. 2 analogues) with built-in defaults.

docs/model.md "The paper's headline, as a target": sweep the segment ratio lambda and the
rest knee angle phi0 (Fig. 2 left) and the spring placement p1, p2 (Fig. 2 right) for
the linear knee leg, with the rotational knee leg's lambda x phi0 plane beside it, at
the default gait (``DEFAULT_GAIT``); map e*, omega and PI; refine the optimum with a
bounded continuous optimiser; report it under every combination of the docs/model.md
options (omega_at x omega_units x weights x damping x normalisation), its sensitivity
to the gait speed, apex height, damping ratio and ground stiffness, and whether "equal
segments, about 110 deg" emerges.

The study states what docs/model.md's independent check found and measures it: with
p1 = p2 the dynamics do not depend on lambda, phi0 (the e* spread of such a sweep is
reported), e* varies only a few percent over the plane under reflected damping (its
spread is reported per option), the mobility term and its normalisation decide where
the PI optimum lands, and the knee damping rule moves e* a lot.
"""

from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..sweep import SweepSpec, refine_optimum, run_sweep, with_options

#: the documented default gait and leg of the study (docs/model.md defaults; the CLI's)
DEFAULT_GAIT = {"stiffness": 20.0, "speed": 1.6, "height": 1.05, "damping_ratio": 0.1,
                "ground_stiffness_ratio": 100.0, "ground_damping_ratio": 0.5, "ground_storage": "lost"}
DEFAULT_ATTACHMENT = (0.3, 0.6)  # the example placement (p1 != p2: lambda, phi0 matter)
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

OMEGA_AT = ("stance_min", "touchdown", "stance_mean")
OMEGA_UNITS = ("reach", "leg_length")
WEIGHTS = {"signed": {"w_e": 1.0, "w_omega": -1.0, "form": "signed"},
           "literal": {"w_e": 1.0, "w_omega": 1.0, "form": "literal"}}
DAMPING = ("reflected", "knee")
NORMALIZATION = ("touchdown", "knee")
DEFAULT_OPTIONS = {"omega_at": "stance_min", "omega_units": "reach", "weights": "signed", "damping": "reflected",
                   "normalization": "touchdown"}
#: "equal segments, about 110 deg": lambda within 10 % of 1 and phi0 within 10 deg of 110
EMERGES = {"segment_ratio": (0.9, 1.1), "knee_angle": (100.0, 120.0)}


def _plane_specs(grid: dict, damping: str, normalization: str) -> dict[str, SweepSpec]:
    lam = {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1], "num": grid["lambda"], "scale": "log"}
    phi = {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": grid["phi0"]}
    p_axis = {"start": P_RANGE[0], "stop": P_RANGE[1], "num": grid["p"]}
    common = {**DEFAULT_GAIT, "damping": damping, "normalization": normalization}
    return {
        "linear_lambda_phi0": SweepSpec.create(
            "linear-knee", fixed={**common, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]},
            axes={"segment_ratio": lam, "knee_angle": phi}),
        "linear_p1_p2": SweepSpec.create("linear-knee", fixed={**common, **P_PLANE_AT},
                                         axes={"p1": p_axis, "p2": p_axis}),
        "rotational_lambda_phi0": SweepSpec.create("rotational-knee", fixed=common,
                                                   axes={"segment_ratio": lam, "knee_angle": phi}),
    }


PLANE_TITLES = {
    "linear_lambda_phi0": f"linear knee spring, p1 = {DEFAULT_ATTACHMENT[0]}, p2 = {DEFAULT_ATTACHMENT[1]}",
    "linear_p1_p2": f"linear knee spring, lambda = {P_PLANE_AT['segment_ratio']:g}, "
                    f"phi0 = {P_PLANE_AT['knee_angle']:g} deg",
    "rotational_lambda_phi0": "rotational knee spring",
}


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


def _fmt(value, digits: int = 4) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


@dataclass
class _Executor:
    """One process pool for every sweep of the study (started once)."""

    workers: int
    pool: Any = None

    def __enter__(self):
        if self.workers > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            from ..sweep import limit_threads

            method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
            self.pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context(method),
                                            initializer=limit_threads)
        return self

    def __exit__(self, *exc):
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)

    def sweep(self, spec: SweepSpec, out=None):
        return run_sweep(spec, out, workers=1, executor=self.pool, chunk_size=_chunk_size(spec, self.workers),
                         overwrite=True, progress=False)


def run_paper(out_dir, *, grid: str = "default", workers: int | None = None, log=None) -> dict:
    """Run the study into ``out_dir``; returns the summary (also written as
    ``summary.json``). ``grid="small"`` is the reduced grid of the tests."""
    from ..sweep import local_workers

    if grid not in GRIDS:
        raise ValueError(f"grid must be one of {', '.join(map(repr, GRIDS))}; got {grid!r}")
    say = log or (lambda message: None)
    started = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    workers = local_workers(workers)
    sizes = GRIDS[grid]
    files: list[Path] = []
    planes: dict[str, dict] = {}
    datasets: dict[tuple, tuple] = {}
    fixed_points = 0
    with _Executor(workers) as executor:
        # ---- the planes under each dynamics option (damping x normalisation) ----
        for damping, normalization in itertools.product(DAMPING, NORMALIZATION):
            for name, spec in _plane_specs(sizes, damping, normalization).items():
                default_dynamics = (damping, normalization) == ("reflected", "touchdown")
                store = out / "stores" / f"{name}.zarr" if default_dynamics else None
                if store is not None:
                    store.parent.mkdir(exist_ok=True)
                run = executor.sweep(spec, store)
                fixed_points += run.points_computed
                datasets[(name, damping, normalization)] = (spec, run.dataset, run.counts)
                say(f"{name} (damping {damping}, normalization {normalization}): {run.summary()}")
        # ---- optimum under every option combination ----
        combos = []
        for (name, damping, normalization), (spec, dataset, counts) in datasets.items():
            for omega_at, units, weights in itertools.product(OMEGA_AT, OMEGA_UNITS, WEIGHTS):
                o_spec, o_data = with_options(spec, dataset, omega_at=omega_at, omega_units=units,
                                              **WEIGHTS[weights])
                optimum = refine_optimum(o_spec, o_data)
                fixed_points += optimum.fixed_points
                combos.append({
                    "plane": name, "omega_at": omega_at, "omega_units": units, "weights": weights,
                    "damping": damping, "normalization": normalization,
                    "grid_optimum": optimum.grid_parameters, "grid_value": optimum.grid_value,
                    "optimum": optimum.parameters, "performance_index": optimum.value,
                    "cost_of_locomotion": optimum.cost_of_locomotion, "mobility": optimum.mobility,
                    "on_boundary": optimum.on_boundary, "optimizer_fixed_points": optimum.fixed_points,
                    "emerges": _emerges(optimum.parameters) if "segment_ratio" in optimum.parameters else None,
                    "status_counts": counts,
                })
        say(f"optimum refined under {len(combos)} option combinations")
        # ---- e* facts (docs/model.md "What an independent check found") ----
        facts = {"cost_spread": [], "p1_equals_p2": None, "rotational_symmetry": None}
        for (name, damping, normalization), (spec, dataset, counts) in datasets.items():
            facts["cost_spread"].append({"plane": name, "damping": damping, "normalization": normalization,
                                         **_spread(dataset["cost_of_locomotion"].values)})
        equal_p = SweepSpec.create("linear-knee", fixed={**DEFAULT_GAIT, "p1": 0.5, "p2": 0.5},
                                   axes={"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1],
                                                           "num": 5, "scale": "log"},
                                         "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": 5}})
        equal_run = executor.sweep(equal_p)
        fixed_points += equal_run.points_computed
        facts["p1_equals_p2"] = {"p1": 0.5, "p2": 0.5, "grid": "5 x 5 over the lambda x phi0 plane",
                                 **_spread(equal_run.dataset["cost_of_locomotion"].values),
                                 "touchdown_angle_deg": _spread(equal_run.dataset["touchdown_angle_deg"].values)}
        # the p1 x p2 plane's valley: on the diagonal p1 = p2 the leg is a linear spring
        # (docs/model.md identity), so every diagonal cell ties; say so rather than crown one
        _spec_pp, data_pp, _ = datasets[("linear_p1_p2", "reflected", "touchdown")]
        cost_pp = data_pp["cost_of_locomotion"]
        p1_values = cost_pp["p1"].values
        p2_values = cost_pp["p2"].values
        diagonal = [float(cost_pp.sel(p1=a, p2=b).values) for a in p1_values for b in p2_values
                    if abs(a - b) <= 1e-12]
        diagonal = np.array([v for v in diagonal if np.isfinite(v)])
        plane_min = float(np.nanmin(cost_pp.values)) if np.isfinite(cost_pp.values).any() else None
        facts["p1_p2_diagonal"] = {
            "cells": int(diagonal.size),
            "relative_spread": float(diagonal.max() / diagonal.min() - 1.0) if diagonal.size else None,
            "diagonal_min_over_plane_min": float(diagonal.min() / plane_min) if diagonal.size and plane_min else None,
        }
        rot_spec, rot_data, _ = datasets[("rotational_lambda_phi0", "reflected", "touchdown")]
        cost = rot_data["cost_of_locomotion"].values
        mirrored = cost[::-1, :]
        both = np.isfinite(cost) & np.isfinite(mirrored)
        facts["rotational_symmetry"] = {
            "max_relative_difference_e_star_lambda_vs_1_over_lambda":
                float(np.max(np.abs(cost[both] - mirrored[both]) / np.abs(cost[both]))) if both.any() else None,
            "points_compared": int(both.sum())}
        # ---- sensitivity of the default optimum ----
        sensitivity = []
        base_fixed = {**DEFAULT_GAIT, "p1": DEFAULT_ATTACHMENT[0], "p2": DEFAULT_ATTACHMENT[1]}
        axes = {"segment_ratio": {"start": LAMBDA_RANGE[0], "stop": LAMBDA_RANGE[1],
                                  "num": sizes["sensitivity_lambda"], "scale": "log"},
                "knee_angle": {"start": PHI0_RANGE[0], "stop": PHI0_RANGE[1], "num": sizes["sensitivity_phi0"]}}
        variations = [("default", None, None)] + [
            (parameter, parameter, value)
            for parameter, values in (SMALL_SENSITIVITY if grid == "small" else SENSITIVITY).items()
            for value in values]
        for label, parameter, value in variations:
            fixed = dict(base_fixed)
            if parameter is not None:
                fixed[parameter] = value
            spec = SweepSpec.create("linear-knee", fixed=fixed, axes=axes)
            run = executor.sweep(spec)
            optimum = refine_optimum(spec, run.dataset)
            fixed_points += run.points_computed + optimum.fixed_points
            sensitivity.append({"varied": label, "value": value if parameter else None,
                                "optimum": optimum.parameters, "performance_index": optimum.value,
                                "cost_of_locomotion": optimum.cost_of_locomotion, "mobility": optimum.mobility,
                                "on_boundary": optimum.on_boundary,
                                "cost_spread": _spread(run.dataset["cost_of_locomotion"].values)["relative_spread"],
                                "status_counts": run.counts})
        say(f"sensitivity: {len(sensitivity)} sweeps")
    # ---- figures (default options) ----
    for name in ("linear_lambda_phi0", "linear_p1_p2", "rotational_lambda_phi0"):
        spec, dataset, counts = datasets[(name, "reflected", "touchdown")]
        default = next(c for c in combos if c["plane"] == name and all(
            c[k] == v for k, v in DEFAULT_OPTIONS.items()))
        files += _figure_plane(out, name, dataset, default)
        planes[name] = {"spec": spec.to_dict(), "status_counts": counts,
                        "store": f"stores/{name}.zarr"}
    files += _figure_dynamics(out, datasets)
    sentence, emerged = _headline_sentence(combos)
    summary = {
        "study": "segslip paper: Chatzakos & Papadopoulos Fig. 2 analogues (docs/model.md)",
        "grid": grid, "workers": workers,
        "default_gait": DEFAULT_GAIT, "attachment_lambda_phi0_plane": list(DEFAULT_ATTACHMENT),
        "p_plane_at": P_PLANE_AT, "default_options": DEFAULT_OPTIONS,
        "emergence_criterion": {k: list(v) for k, v in EMERGES.items()},
        "planes": planes,
        "default_optimum": {c["plane"]: {k: c[k] for k in ("optimum", "grid_optimum", "performance_index",
                                                           "cost_of_locomotion", "mobility", "on_boundary")}
                            for c in combos if all(c[k] == v for k, v in DEFAULT_OPTIONS.items())},
        "optima": combos,
        "sensitivity": sensitivity,
        "facts": facts,
        "headline": sentence,
        "emerges_under": emerged,
        "fixed_points": fixed_points,
        "seconds": None,
    }
    from .._version import __version__

    summary["segslip_version"] = __version__
    summary["seconds"] = round(time.perf_counter() - started, 2)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default))
    (out / "summary.md").write_text(_markdown(summary))
    files += [out / "summary.json", out / "summary.md"]
    manifest = out / "paper-manifest.json"
    listed = sorted({str(f.relative_to(out)) for f in files} | {"paper-manifest.json"} |
                    {f"stores/{name}.zarr" for name in planes})
    manifest.write_text(json.dumps({"files": listed, "segslip_version": __version__,
                                    "command": f"segslip paper --out {out}" + ("" if grid == "default" else
                                                                              f" --grid {grid}")}, indent=1))
    return summary


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.bool_):
        return bool(value)
    raise TypeError(f"not JSON serialisable: {value!r}")


def _lambda_ticks(ax) -> None:
    from matplotlib.ticker import NullFormatter

    ax.set_xticks([0.4, 0.6, 1.0, 1.6, 2.5], labels=["0.4", "0.6", "1", "1.6", "2.5"])
    ax.xaxis.set_minor_formatter(NullFormatter())


def _figure_plane(out: Path, name: str, dataset, default: dict) -> list[Path]:
    from ..plots import new_figure, style, plot_sweep, save

    x, y = ("segment_ratio", "knee_angle") if "segment_ratio" in dataset.dims else ("p1", "p2")
    with style():
        fig = new_figure((13.5, 4.2))
        axes = fig.subplots(1, 3)
        for ax, var in zip(axes, ("cost_of_locomotion", "mobility", "performance_index")):
            plot_sweep(dataset, var, x=x, y=y, ax=ax, title=var.replace("_", " "))
            if x == "segment_ratio":
                ax.set_xscale("log")
                _lambda_ticks(ax)
            point = default["optimum"]
            if point:
                (marker,) = ax.plot([point[x]], [point[y]], marker="o", ms=8, mfc="none", mec="#D55E00", mew=2.0,
                                    ls="none", zorder=7, label="refined PI optimum")
                marker.set_gid("refined_optimum")
        fig.suptitle(f"{PLANE_TITLES[name]} (r = {DEFAULT_GAIT['stiffness']:g}, speed {DEFAULT_GAIT['speed']:g}, "
                     f"apex height {DEFAULT_GAIT['height']:g}, zeta {DEFAULT_GAIT['damping_ratio']:g}; "
                     "omega at stance_min in reach units, PI signed; o = refined PI optimum)")
    paths = []
    for suffix in ("png", "pdf"):
        paths.append(save(fig, out / f"fig_{name}.{suffix}"))
    return paths


def _figure_dynamics(out: Path, datasets: dict) -> list[Path]:
    """e* over lambda x phi0 (linear knee) under the four dynamics options, one colour scale."""
    from ..plots import new_figure, style, plot_sweep, save

    with style():
        fig = new_figure((10.0, 7.6))
        axes = fig.subplots(2, 2)
        for ax, (damping, normalization) in zip(axes.ravel(), itertools.product(DAMPING, NORMALIZATION)):
            spec, dataset, counts = datasets[("linear_lambda_phi0", damping, normalization)]
            plot_sweep(dataset, "cost_of_locomotion", x="segment_ratio", y="knee_angle", ax=ax,
                       title=f"e*: damping {damping}, normalization {normalization}")
            ax.set_xscale("log")
            _lambda_ticks(ax)
    paths = []
    for suffix in ("png", "pdf"):
        paths.append(save(fig, out / f"fig_linear_cost_by_option.{suffix}"))
    return paths


def _label(c: dict) -> str:
    return (f"omega_at={c['omega_at']}, omega_units={c['omega_units']}, weights={c['weights']}, "
            f"damping={c['damping']}, normalization={c['normalization']}")


def _headline_sentence(combos: list[dict]) -> tuple[str, list[str]]:
    linear = [c for c in combos if c["plane"] == "linear_lambda_phi0"]
    emerged = [_label(c) for c in linear if c["emerges"]]
    default = next(c for c in linear if all(c[k] == v for k, v in DEFAULT_OPTIONS.items()))
    where = default["optimum"]
    at = (f"lambda = {where['segment_ratio']:.3g}, phi0 = {where['knee_angle']:.3g} deg" if where else "nowhere")
    if not emerged:
        sentence = (f"'Equal segments, about 110 deg' does not emerge for the linear knee leg under any of the "
                    f"{len(linear)} option combinations; under the default options the optimum lies at {at}.")
    else:
        default_note = "including" if default["emerges"] else "but not"
        sentence = (f"'Equal segments, about 110 deg' (lambda in [0.9, 1.1], phi0 in [100, 120] deg) emerges for "
                    f"the linear knee leg under {len(emerged)} of {len(linear)} option combinations, "
                    f"{default_note} the defaults (default optimum at {at}): " + "; ".join(emerged) + ".")
    return sentence, emerged


def _why(s: dict) -> str:
    """What decides the default optimum, in numbers (docs/model.md 'What an independent check found')."""
    spreads = {(c["plane"], c["damping"], c["normalization"]): c["relative_spread"] for c in s["facts"]["cost_spread"]}
    reflected = spreads.get(("linear_lambda_phi0", "reflected", "touchdown"))
    knee = spreads.get(("linear_lambda_phi0", "knee", "touchdown"))
    return (f"Why: under reflected damping e* varies by only {_fmt(100 * reflected, 3) if reflected is not None else '-'} % "
            f"over the linear leg's lambda x phi0 plane, so the mobility term (and its normalisation: reach units "
            f"put its maximum at equal segments, leg-length units push the optimum to the most folded knee, the "
            f"literal + weights to the grid corner of least mobility) decides where the optimum lands; the knee "
            f"damping rule changes e* by {_fmt(100 * knee, 3) if knee is not None else '-'} % over the same plane "
            f"and moves the optimum to {_knee_damping_optimum(s)}.")


def _knee_damping_optimum(s: dict) -> str:
    for c in s["optima"]:
        if c["plane"] == "linear_lambda_phi0" and c["damping"] == "knee" and all(
                c[k] == DEFAULT_OPTIONS[k] for k in ("omega_at", "omega_units", "weights", "normalization")):
            o = c["optimum"]
            if o:
                return f"lambda = {o['segment_ratio']:.3g}, phi0 = {o['knee_angle']:.3g} deg"
    return "no gait"


def _markdown(s: dict) -> str:
    g = s["default_gait"]
    lines = [
        "# segslip paper: the lambda x phi0 and p1 x p2 planes (Fig. 2 analogues)",
        "",
        f"Default gait: r = {g['stiffness']:g}, apex speed {g['speed']:g}, apex height {g['height']:g}, "
        f"damping ratio {g['damping_ratio']:g}, ground stiffness ratio {g['ground_stiffness_ratio']:g}, "
        f"ground damping ratio {g['ground_damping_ratio']:g} (energy stored at liftoff {g['ground_storage']}). "
        f"Linear knee spring at p1 = {s['attachment_lambda_phi0_plane'][0]}, "
        f"p2 = {s['attachment_lambda_phi0_plane'][1]} on the lambda x phi0 plane; the p1 x p2 plane at "
        f"lambda = {s['p_plane_at']['segment_ratio']:g}, phi0 = {s['p_plane_at']['knee_angle']:g} deg. "
        f"Grid: {s['grid']}; {s['fixed_points']} fixed points in {s['seconds']} s on {s['workers']} workers "
        f"(segslip {s.get('segslip_version')}).",
        "",
        "## Headline",
        "",
        s["headline"],
        "",
        _why(s),
        "",
        "PI = w_omega omega/max(omega) + w_e e*/min(e*) over each plane (eq. 19), least is best; 'signed' weights "
        "are w_e = +1, w_omega = -1 (mobility rewarded, the default), 'literal' the paper's printed + form "
        "(w_e = w_omega = +1, which rewards singular legs). The optimum is the best grid cell refined by "
        "bounded Nelder-Mead (scipy) with the grid's normalisers. An optimum 'on edge' sits on the grid's boundary.",
        "",
        "## Default options",
        "",
        "| plane | optimum | PI | e* | omega | on edge |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for plane, d in s["default_optimum"].items():
        point = ", ".join(f"{k} = {_fmt(v)}" for k, v in d["optimum"].items())
        lines.append(f"| {plane} | {point} | {_fmt(d['performance_index'])} | {_fmt(d['cost_of_locomotion'])} | "
                     f"{_fmt(d['mobility'])} | {', '.join(d['on_boundary']) or '-'} |")
    lines += ["", "## What decides the optimum (docs/model.md 'What an independent check found')", ""]
    f = s["facts"]
    pe = f["p1_equals_p2"]
    lines.append(f"- p1 = p2 = 0.5 (lambda x phi0, 5 x 5): e* from {_fmt(pe['min'], 10)} to {_fmt(pe['max'], 10)} "
                 f"(relative spread {_fmt(pe['relative_spread'], 3)}): with p1 = p2 the dynamics do not depend on "
                 "lambda and phi0.")
    dg = f.get("p1_p2_diagonal") or {}
    if dg.get("cells"):
        lines.append(f"- p1 x p2 plane: e* is least along the diagonal p1 = p2, where the leg is a linear spring "
                     f"(docs/model.md identity); its {dg['cells']} diagonal cells tie to a relative spread of "
                     f"{_fmt(dg['relative_spread'], 3)} (diagonal minimum / plane minimum = "
                     f"{_fmt(dg['diagonal_min_over_plane_min'], 12)}), so the p1 x p2 'optimum' is any p1 = p2, "
                     "not one placement.")
    for c in f["cost_spread"]:
        lines.append(f"- e* over {c['plane']} (damping {c['damping']}, normalization {c['normalization']}): "
                     f"{_fmt(c['min'])} to {_fmt(c['max'])}, spread {_fmt(c['relative_spread'], 3)} "
                     f"over {c['ok_points']} gaits.")
    rs = f["rotational_symmetry"]
    lines.append(f"- rotational leg, e*(lambda) vs e*(1/lambda): largest relative difference "
                 f"{_fmt(rs['max_relative_difference_e_star_lambda_vs_1_over_lambda'], 3)} over "
                 f"{rs['points_compared']} points (the leg is symmetric under lambda -> 1/lambda).")
    lines += ["", "## Optimum under every option combination", "",
              "| plane | damping | normalization | omega_at | omega_units | weights | optimum | PI | e* | omega | "
              "on edge | failed cells |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in s["optima"]:
        point = ", ".join(f"{k} = {_fmt(v)}" for k, v in c["optimum"].items()) or "none"
        failed = sum(n for k, n in c["status_counts"].items() if k != "ok")
        lines.append(f"| {c['plane']} | {c['damping']} | {c['normalization']} | {c['omega_at']} | "
                     f"{c['omega_units']} | {c['weights']} | {point} | {_fmt(c['performance_index'])} | "
                     f"{_fmt(c['cost_of_locomotion'])} | {_fmt(c['mobility'])} | "
                     f"{', '.join(c['on_boundary']) or '-'} | {failed} |")
    lines += ["", "## Sensitivity of the default optimum (linear knee, lambda x phi0, default options)", "",
              "| varied | value | lambda | phi0 [deg] | PI | e* | omega | e* spread | on edge |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in s["sensitivity"]:
        o = r["optimum"]
        lines.append(f"| {r['varied']} | {_fmt(r['value'])} | {_fmt(o.get('segment_ratio'))} | "
                     f"{_fmt(o.get('knee_angle'))} | {_fmt(r['performance_index'])} | "
                     f"{_fmt(r['cost_of_locomotion'])} | {_fmt(r['mobility'])} | {_fmt(r['cost_spread'], 3)} | "
                     f"{', '.join(r['on_boundary']) or '-'} |")
    lines += ["", "## Files", "",
              "- `fig_linear_lambda_phi0`, `fig_linear_p1_p2`, `fig_rotational_lambda_phi0` (.png, .pdf): e*, omega "
              "and PI maps under the default options; star = best cell of each map, circle = refined PI optimum; "
              "grey = no gait (reasons in the legend).",
              "- `fig_linear_cost_by_option` (.png, .pdf): e* over lambda x phi0 under the four damping x "
              "normalisation options.",
              "- `stores/*.zarr`: the default-option sweeps (xarray/Zarr; `segslip plot sweep STORE VAR`).",
              "- `summary.json`: everything above as data; `paper-manifest.json`: every output file.", ""]
    return "\n".join(lines)
