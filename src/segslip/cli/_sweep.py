"""CLI commands of segslip.sweep (registered on the main app by ``segslip.cli``):
``sweep``, ``optimize`` and ``paper``."""

from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer


class Objective(str, Enum):
    performance_index = "performance_index"
    cost_of_locomotion = "cost_of_locomotion"


class Grid(str, Enum):
    default = "default"
    small = "small"


WorkersOpt = Annotated[Optional[int], typer.Option(
    "--workers", help="Start a local Dask cluster with N worker processes (default: local processes, all cores).")]
SchedulerOpt = Annotated[Optional[str], typer.Option(
    "--scheduler", help="Address of an existing Dask scheduler (tcp://host:port) to run the chunks on.")]
ProcessesOpt = Annotated[Optional[int], typer.Option(
    "--processes", help="Local worker processes without Dask (default: all cores).")]
ChunkOpt = Annotated[int, typer.Option("--chunk-size", help="Points per chunk (the unit of work and of resume).")]


def _client(workers: Optional[int], scheduler: Optional[str]):
    """A Dask client: an existing scheduler, or a local cluster of ``workers`` processes."""
    from ._app import fail

    if workers is not None and scheduler is not None:
        fail("give either --workers (a local Dask cluster) or --scheduler (an existing one), not both")
    if workers is None and scheduler is None:
        return None, None
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as error:
            fail(f"cannot connect to the Dask scheduler {scheduler!r}: {error}")
    if workers < 1:
        fail(f"--workers must be >= 1, got {workers}")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def register(app: typer.Typer) -> None:
    """Add this module's commands to the app."""

    @app.command("sweep")
    def sweep_command(
        spec_path: Annotated[Path, typer.Argument(metavar="SPEC.toml", help="The sweep spec (TOML).")],
        out: Annotated[Path, typer.Option("--out", help="The Zarr store to write.")],
        resume: Annotated[bool, typer.Option("--resume", help="Compute only the chunks a previous run of the same "
                                                              "spec did not finish.")] = False,
        overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing store.")] = False,
        processes: ProcessesOpt = None,
        workers: WorkersOpt = None,
        scheduler: SchedulerOpt = None,
        chunk_size: ChunkOpt = 1024,
    ) -> None:
        """Run a design sweep into a Zarr store (chunks on local cores or Dask; resumable)."""
        from ._app import fail
        from ..sweep import load_spec, run_sweep

        try:
            spec = load_spec(spec_path)
            if resume and overwrite:
                raise ValueError("give either --resume or --overwrite, not both")
            if processes is not None and processes < 1:
                raise ValueError(f"--processes must be >= 1, got {processes}")
            if out.exists() and not resume and not overwrite:
                raise ValueError(f"the store {str(out)!r} already exists: continue it with --resume, or replace it "
                                 "with --overwrite")
            if resume and out.exists():
                from ..sweep import SweepStore
                from ..sweep import chunk_shape_for

                SweepStore.open_for_resume(out, spec, chunk_shape_for(spec.shape, chunk_size))  # refuse early
        except ValueError as error:
            fail(str(error))
        client, cluster = _client(workers, scheduler)
        try:
            run = run_sweep(spec, out, workers=processes, chunk_size=chunk_size, resume=resume,
                            overwrite=overwrite, client=client)
        except ValueError as error:
            fail(str(error))
        except KeyboardInterrupt:
            typer.echo(f"segslip: interrupted; finished chunks are kept: continue with "
                       f"segslip sweep {spec_path} --out {out} --resume", err=True)
            raise typer.Exit(130)
        finally:
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()
        typer.echo(f"segslip: {run.summary()}", err=True)
        typer.echo(str(out))

    @app.command("optimize")
    def optimize_command(
        spec_path: Annotated[Path, typer.Argument(metavar="SPEC.toml", help="The sweep spec (TOML): its axes are "
                                                                             "the bounds, the rest is fixed.")],
        objective: Annotated[Objective, typer.Option("--objective", help="What to minimise.")]
        = Objective.performance_index,
        processes: ProcessesOpt = None,
        as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    ) -> None:
        """Bounded continuous optimum of a spec: its grid's best cell, refined (Nelder-Mead)."""
        from ._app import fail, print_json, print_table
        from ..sweep import load_spec, optimize

        try:
            spec = load_spec(spec_path)
            result = optimize(spec, objective.value, workers=processes)
        except ValueError as error:
            fail(str(error))
        data = result.to_dict()
        if as_json:
            print_json(data)
            return
        shown = {"objective": result.objective}
        shown.update({f"optimum {k}": v for k, v in result.parameters.items()})
        shown.update({"value": result.value, "cost_of_locomotion": result.cost_of_locomotion,
                      "mobility": result.mobility})
        shown.update({f"best cell {k}": v for k, v in result.grid_parameters.items()})
        shown.update({"best cell value": result.grid_value, "grid fixed points": result.grid_points,
                      "optimizer fixed points": result.fixed_points,
                      "on boundary": ", ".join(result.on_boundary) or "-", "converged": str(result.converged)})
        print_table(shown)

    @app.command("paper")
    def paper_command(
        out: Annotated[Path, typer.Option("--out", help="Folder for the figures, summary and stores.")]
        = Path("paper-out"),
        processes: ProcessesOpt = None,
        grid: Annotated[Grid, typer.Option("--grid", help="'small' is the reduced test grid.", hidden=True)]
        = Grid.default,
    ) -> None:
        """The paper's study with built-in defaults: Fig. 2 analogues, optimum under every option."""
        import sys

        from ._app import fail
        from ..studies import run_paper

        if out.exists() and not out.is_dir():
            fail(f"--out {str(out)!r} exists and is not a folder")
        log = (lambda message: typer.echo(f"segslip paper: {message}", err=True)) if sys.stderr.isatty() else None
        try:
            summary = run_paper(out, grid=os.environ.get("SEGSLIP_PAPER_GRID", grid.value), workers=processes,
                                log=log)
        except ValueError as error:
            fail(str(error))
        typer.echo(summary["headline"])
        typer.echo(f"segslip paper: {summary['fixed_points']} fixed points in {summary['seconds']} s; "
                   f"results in {out}/ (summary.md, figures, stores)", err=True)
