"""Drawing and saving the study's figures: the route of ``segslip paper`` now
(``plots.save_all``: one Agg draw lays the figure out and writes the PNG, the PDF is
drawn once at those positions, maps' cells and failed cells rasterised) against the
previous route (``Figure.savefig`` for each format, each laying the figure out in a draw
without output first; only the maps' cells rasterised), side by side in one process.

The datasets are the study's own planes (``segslip.studies.paper``, default grid:
the three planes of the default dynamics, the internal loads of the linear-knee
plane, and the four dynamics options' linear-knee planes for the e*-by-option figure),
swept once in memory before anything is timed. Each figure is built afresh for every
call (saving changes its layout engine and rasterisation) and timed in CPU seconds
(``time.process_time``: the study draws its figures in one thread of its own process
while both cores run the workers, so CPU is what they cost), best of ``--repeats``; the
first draw in the process (fonts, mathtext: the cost the study pays once, in that
thread) is done before timing and reported. Prints CPU s per figure by both routes, their ratio,
the file sizes of both routes, whether the two PNGs are the same pixels, and the
figure draws and constrained-layout runs of each route (counted: CPU times on a shared
machine are noisy).

    python benchmarks/bench_figures.py [--grid small] [--repeats 3]
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
import time
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")

from segslip.studies import _figures, paper  # noqa: E402 (after choosing the backend)
from segslip.sweep import SweepSpec, run_sweep  # noqa: E402


def count_draws(save) -> tuple[int, int]:
    """(figure draws, constrained-layout runs) of one call of ``save(fig)``: the work the
    routes differ in, counted, as CPU times on a shared machine are noisy."""
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    counts = [0, 0]
    draw, execute = Figure.draw, ConstrainedLayoutEngine.execute

    def counted_draw(self, renderer):
        counts[0] += 1
        return draw(self, renderer)

    def counted_execute(self, fig):
        counts[1] += 1
        return execute(self, fig)

    Figure.draw, ConstrainedLayoutEngine.execute = counted_draw, counted_execute
    try:
        save()
    finally:
        Figure.draw, ConstrainedLayoutEngine.execute = draw, execute
    return counts[0], counts[1]


def previous_route(fig, out: Path, stem: str) -> list[Path]:
    """The save before ``save_all``: ``savefig`` per format; the layout engine left as a
    placeholder (``"none"``) between them, which still costs ``savefig`` a draw."""
    files = [out / f"{stem}.png", out / f"{stem}.pdf"]
    fig.savefig(files[0], dpi=150)
    fig.set_layout_engine("none")
    for ax in fig.axes:
        for mesh in ax.collections:
            if mesh.get_gid() == "values":
                mesh.set_rasterized(True)
    fig.savefig(files[1], dpi=150)
    return files


def _sweep(kind: str, fixed: dict, axes: dict, options: dict | None = None):
    spec = SweepSpec.create(kind, fixed=fixed, axes=axes, options=options)
    return spec, run_sweep(spec, None, workers=1, progress=False).dataset.load()


def _least_cell(dataset, variable: str) -> dict:
    """The grid cell of least ``variable`` among the gaits, where the study circles its
    refined optimum (the marker costs the same wherever it is)."""
    values = np.where(dataset["status"].values == 0, dataset[variable].values, np.inf)
    index = np.unravel_index(int(np.argmin(values)), values.shape)
    point = {dim: float(dataset[dim].values[i]) for dim, i in zip(dataset[variable].dims, index)}
    return {"optimum": point, "performance_index": float(values[index])}


def study_figures(grid: str) -> dict:
    """Figure name -> a function building that figure afresh (from swept datasets)."""
    sizes = paper.GRIDS[grid]
    gait = paper.DEFAULT_GAIT
    baseline = paper.straight_baseline(gait)["cost_of_locomotion"]
    builders = {}
    definitions = paper.plane_definitions(sizes, "reflected", "touchdown")
    for name, (kind, fixed, axes) in definitions.items():
        loads = paper.LOAD_OPTIONS if name == "linear_lambda_phi0" else None
        spec, dataset = _sweep(kind, fixed, axes, loads)
        best = _least_cell(dataset, "performance_index")
        title = paper.plane_title(name, gait)
        builders[f"fig_{name}"] = (lambda d=dataset, b=best, t=title: _figures.plane_figure(d, b, t, baseline))
        if loads:
            builders[f"fig_{name}_loads"] = (lambda d=dataset, b=best, t=title: _figures.loads_figure(d, b, t))
    by_option = {}
    for damping, normalization in itertools.product(paper.DAMPING, paper.NORMALIZATION):
        kind, fixed, axes = paper.plane_definitions(sizes, damping, normalization)["linear_lambda_phi0"]
        spec, dataset = _sweep(kind, fixed, axes)
        by_option[("linear_lambda_phi0", damping, normalization)] = (spec, dataset, None)
    builders["fig_linear_cost_by_option"] = lambda: _figures.dynamics_figure(by_option, "e* by option")
    return builders


def _cpu(build, saves, repeats: int) -> list[float]:
    """Best CPU time of building the figure, then of each way of saving it (each on a
    new figure), the ways taking turns within every repeat (the machine's load then
    weighs on both alike)."""
    times = [[] for _ in range(len(saves) + 1)]
    for _ in range(repeats):
        for index, save in enumerate(saves):
            start = time.process_time()
            fig = build()
            middle = time.process_time()
            save(fig)
            times[index + 1].append(time.process_time() - middle)
            times[0].append(middle - start)
    return [min(t) for t in times]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", choices=sorted(paper.GRIDS), default="default", help="the study's grid")
    parser.add_argument("--repeats", type=int, default=3, help="calls per route and figure (best is printed)")
    args = parser.parse_args()
    start = time.process_time()
    builders = study_figures(args.grid)
    print(f"sweeps ({args.grid} grid): {time.process_time() - start:.1f} CPU s (not timed below)")
    folder = Path(tempfile.mkdtemp(prefix="bench_figures_"))
    new, old = folder / "new", folder / "previous"
    new.mkdir(), old.mkdir()
    first = next(iter(builders.values()))
    start = time.process_time()
    _figures._save_both(first(), new, "warm-up")
    print(f"first figure in the process (fonts, mathtext): {time.process_time() - start:.2f} CPU s (not timed)")
    print("CPU s to build each figure, and to save it as PNG + PDF by the previous route and now")
    print(f"{'figure':34s} {'build':>6s} {'previous':>9s} {'now':>6s} {'ratio':>6s}  PNG kB prev/now  "
          f"PDF kB prev/now  same PNG pixels  draws (layouts) prev/now")
    totals = np.zeros(2)
    for stem, build in builders.items():
        built, before, after = _cpu(build, [lambda fig: previous_route(fig, old, stem),
                                            lambda fig: _figures._save_both(fig, new, stem)], args.repeats)
        totals += (before, after)
        same = np.array_equal(matplotlib.image.imread(old / f"{stem}.png"), matplotlib.image.imread(new / f"{stem}.png"))
        sizes = [(d / f"{stem}.{ext}").stat().st_size / 1e3 for ext in ("png", "pdf") for d in (old, new)]
        draws = [count_draws(lambda: route(build())) for route in (lambda fig: previous_route(fig, old, stem),
                                                                   lambda fig: _figures._save_both(fig, new, stem))]
        print(f"{stem:34s} {built:6.3f} {before:9.3f} {after:6.3f} {before / after:6.2f}  "
              f"{sizes[0]:6.0f} {sizes[1]:6.0f}   {sizes[2]:6.0f} {sizes[3]:6.0f}   {str(same):15s}  "
              f"{draws[0][0]} ({draws[0][1]}) / {draws[1][0]} ({draws[1][1]})")
    print(f"{'all (saving only, CPU s)':34s} {'':6s} {totals[0]:9.3f} {totals[1]:6.3f} {totals[0] / totals[1]:6.2f}")
    print(f"files in {folder}")


if __name__ == "__main__":
    main()
