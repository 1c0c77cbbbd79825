"""Commands of segslip.sweep and segslip.studies: ``sweep``, ``optimize`` and ``paper``."""

from __future__ import annotations

import os
import re
import sys
from typing import Annotated, Optional

import typer

from ._given import command_again, with_options
from ._group import EXIT_NOTHING_ADMISSIBLE, add_command
from ._io import check_input_file, check_output_folder, print_json, print_table
from ..model.options import SETTINGS
from ._options import ROBOT, SI_GAIT, JsonOpt

_OBJECTIVES = ("performance_index", "cost_of_locomotion")
_GRIDS = ("default", "small")

SpecArg = Annotated[str, typer.Argument(metavar="SPEC.toml", help="The sweep spec (TOML).")]
SchedulerOpt = Annotated[Optional[str], typer.Option(
    "--scheduler", metavar="ADDRESS",
    help="Address of an existing Dask scheduler (tcp://host:port) to run the chunks on.")]


def _client(given, scheduler: Optional[str]):
    """A Dask client: an existing scheduler, or a local cluster of --workers processes."""
    workers = given.values.get("workers")
    if workers is not None and scheduler is not None:
        raise ValueError("give either --workers (a local Dask cluster) or --scheduler (an existing one), not both")
    if workers is None and scheduler is None:
        return None, None
    if scheduler is not None and not _looks_like_address(scheduler):
        raise ValueError(f"--scheduler must be a Dask scheduler address such as tcp://host:8786, got {scheduler!r}")
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as error:
            raise ValueError(f"--scheduler {scheduler!r}: cannot connect to the Dask scheduler: {error}") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def _looks_like_address(text: str) -> bool:
    """``protocol://host[:port]`` or ``host:port`` (what ``distributed.Client`` accepts)."""
    protocol, sep, rest = text.partition("://")
    target = rest if sep else text
    host, colon, port = target.rpartition(":")
    if not sep and not colon:
        return False
    return bool(target) and (not colon or (bool(host) and port.isdigit()))


def _load_spec(spec_path: str, given):
    """The spec, with the command line's robot (--mass --leg-length --leg-stiffness
    --gravity) over its ``[robot]`` table and --speed-mps/--height-m over its ``[gait]``,
    key by key; errors name the flag that gave a value."""
    from ..sweep import load_spec

    overrides = {"robot": {name: given.values[name] for name in ROBOT if name in given.values},
                 "gait": {name: given.values[name] for name in SI_GAIT if name in given.values}}
    return load_spec(check_input_file("SPEC.toml", spec_path), overrides=overrides, labels=given.typed)


def _optimum_in_si(spec, result) -> dict:
    """``optimum <key>`` -> value of the optimum in SI (``segslip.sweep.optimum_in_si``),
    empty without a robot."""
    from ..sweep import optimum_in_si

    return {f"optimum {key}": value for key, value in (optimum_in_si(spec, result) or {}).items()}


#: the spec options a command line may set over the spec's ``[options]``
_ACTUATOR = ("actuator", "regeneration_efficiency", "thrust_time")
#: the constraints (segslip.sweep.CONSTRAINTS), each a flag over the spec's [constraints]
CONSTRAINT_FLAGS = tuple(name for name, setting in SETTINGS.items() if setting.group == "constraints")
_SWEEP_OPTIONS = ("require_stable", "stability_margin", "cost", "stable_window", "internal_loads", "robustness",
                  "robustness_heights", "robustness_angles", "actuated", "count_solutions", *_ACTUATOR,
                  *CONSTRAINT_FLAGS)
_OPTIMIZE_OPTIONS = ("require_stable", "stability_margin", "cost", *_ACTUATOR, *CONSTRAINT_FLAGS)


def _with_command_options(spec, given):
    """The spec with the spec options typed on the command line (``--require-stable``,
    ``--stability-margin``, ``--stable-window``, ``--internal-loads``, ``--robustness``,
    ``--robustness-heights``, ``--robustness-angles``) over its ``[options]``."""
    from ..sweep import with_constraints

    limits = {name: given.values[name] for name in CONSTRAINT_FLAGS if name in given.values}
    chosen = {name: given.values[name] for name in _SWEEP_OPTIONS if name in given.values and name not in limits}
    if not chosen and not limits:
        return spec
    merged = {**spec.option_values, **chosen}
    if merged["stability_margin"] > 0.0 and not merged["require_stable"]:
        named = given.typed.get("stability_margin", "[options] stability_margin")
        raise ValueError(f"{named} {merged['stability_margin']:g} applies only with --require-stable (or [options] "
                         "require_stable = true): give both")
    for name in ("robustness_heights", "robustness_angles"):
        if name in chosen and not merged["robustness"] and "min_viability_measure" not in {**merged, **limits}:
            raise ValueError(f"{given.typed[name]} {chosen[name]} applies only with --robustness (or [options] "
                             "robustness = true): give both")
    spec = spec.replace(options=chosen) if chosen else spec
    # a limit typed in one unit replaces the spec's in the other (segslip.sweep.with_constraints)
    return with_constraints(spec, limits, given.typed)


def _refuse_early(spec, out, resume: bool, overwrite: bool, chunk_size: int) -> None:
    """The store checks that need no computation, before any worker starts."""
    if resume and overwrite:
        raise ValueError("give either --resume or --overwrite, not both")
    from ..sweep import check_target

    check_target(out, spec, resume=resume, overwrite=overwrite)  # reads only: takes no lock, writes nothing


@with_options("processes", "workers", "chunk_size", *ROBOT, *SI_GAIT, *_SWEEP_OPTIONS)
def sweep_command(
    given,
    spec_path: SpecArg,
    out: Annotated[str, typer.Option("--out", "--output", metavar="PATH", help="The Zarr store to write "
                                     "(required).")],
    resume: Annotated[bool, typer.Option("--resume", help="Compute only the chunks a previous run of the same "
                                                          "spec did not finish.")] = False,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing store.")] = False,
    scheduler: SchedulerOpt = None,
) -> None:
    """Run a design sweep into a Zarr store (chunks on local cores or Dask; resumable).
    The robot options (--mass --leg-length --leg-stiffness --gravity, --speed-mps
    --height-m) replace the spec's [robot] and [gait] keys; with a robot the store adds
    SI companions of the outputs.

    \f
    Parameters
    ----------
    given : Given
        --processes, --workers, --chunk-size.
    spec_path : str
        The spec.
    out : str
        The store.
    resume, overwrite : bool
        What to do with an existing store.
    scheduler : str, optional
        A Dask scheduler.

    Examples
    --------
    ``segslip sweep spec.toml --out sweep.zarr --processes 2``
    """
    from ..sweep import run_sweep

    spec = _with_command_options(_load_spec(spec_path, given), given)
    store = check_output_folder("--out", out)
    chunk_size = given.values.get("chunk_size")  # None: segslip.sweep.auto_chunk_size
    _refuse_early(spec, store, resume, overwrite, chunk_size)
    from .._process import noted
    from ..sweep import WorkerLost

    again = command_again(add=("--resume",), drop=("--overwrite",))
    client, cluster = _client(given, scheduler)
    try:
        with noted(lambda: f"finished chunks are kept: continue with {again}"):
            run = run_sweep(spec, store, workers=given.values.get("processes"), chunk_size=chunk_size,
                            resume=resume, overwrite=overwrite, client=client)
    except WorkerLost as error:
        typer.echo(f"segslip: error: {error}; finished chunks are kept: continue with {again}", err=True)
        raise typer.Exit(1) from None
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    typer.echo(f"segslip: {run.summary()}", err=True)
    typer.echo(str(store))


#: the settings ``segslip.sweep`` names in a "nothing admissible" line, as their flags
_FLAGGED = re.compile(r"\b(speed_mps|height_m|speed|height|require_stable)\b")


def _as_flags(line: str) -> str:
    """The line with each gait setting it names given as its flag (--speed-mps, ...)."""
    return _FLAGGED.sub(lambda match: "--" + match.group(1).replace("_", "-"), line)


@with_options("processes", *ROBOT, *SI_GAIT, *_OPTIMIZE_OPTIONS)
def optimize_command(
    given,
    spec_path: Annotated[str, typer.Argument(metavar="SPEC.toml", help="The sweep spec (TOML): its axes are "
                                                                        "the bounds, the rest is fixed.")],
    objective: Annotated[str, typer.Option("--objective", metavar="[" + "|".join(_OBJECTIVES) + "]",
                                           help="What to minimise. Default: performance_index.",
                                           show_default=False)] = "performance_index",
    as_json: JsonOpt = False,
) -> None:
    """Bounded continuous optimum of a spec: its grid's best cell, refined (Nelder-Mead).
    With a robot (the spec's [robot], or --mass --leg-length --leg-stiffness) the optimum
    is also given in SI: segments and spring ends [mm], knee spring [N/m] and damper
    [N s/m], touchdown angle [deg], peak knee torque [N m], mean power [W] ("si" in --json).
    When no design is admissible (none has a gait, or --require-stable excludes every
    one), one line says why, how many cells each rule excluded, the design closest to
    self-stable and the speed and apex height at which it is, and the exit code is 3.

    \f
    Parameters
    ----------
    given : Given
        --processes.
    spec_path : str
        The spec.
    objective : str
        performance_index or cost_of_locomotion.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip optimize spec.toml --objective cost_of_locomotion --json``

    ``segslip optimize spec.toml --require-stable --stability-margin 0.02``
    """
    from ..sweep import optimize

    if objective not in _OBJECTIVES:
        raise ValueError(f"--objective must be one of {', '.join(_OBJECTIVES)}, got {objective!r}")
    spec = _with_command_options(_load_spec(spec_path, given), given)
    result = optimize(spec, objective, workers=given.values.get("processes"))
    if result.nothing_admissible is not None:
        if as_json:
            print_json(result.to_dict())
        typer.echo(f"segslip optimize: {_as_flags(result.message)}", err=True)
        raise typer.Exit(EXIT_NOTHING_ADMISSIBLE)
    in_si = _optimum_in_si(spec, result)
    if as_json:
        data = result.to_dict()
        if in_si:
            data["si"] = {key.removeprefix("optimum "): value for key, value in in_si.items()}
        print_json(data)
        return
    shown = {"objective": result.objective}
    shown.update({f"optimum {k}": v for k, v in result.parameters.items()})
    ranked = "actuated_cost" if result.options.get("cost") == "actuated" else "cost_of_locomotion"
    shown.update({"value": result.value, ranked: result.cost_of_locomotion,
                  "mobility": result.mobility, "eigenvalue": result.eigenvalue,
                  "stable": "-" if result.stable is None else str(result.stable),
                  "require_stable": str(result.options["require_stable"]),
                  "stability_margin": result.options["stability_margin"],
                  "excluded cells (not stable enough)": result.excluded_cells})
    for entry in result.constraints:  # each limit at the optimum: its value, slack and whether it binds
        state = "active" if entry["active"] else "inactive"
        shown[f"constraint {entry['setting']} {'<=' if entry['side'] == 'upper' else '>='} {entry['limit']:g}"] = (
            f"{entry['quantity']} {entry['value']:.6g}, slack {entry['slack']:.3g}, {state}")
        if entry["without_it"] is not None:  # the grid's best without the limit: what relaxing it buys
            other = entry["without_it"]
            shown[f"without {entry['setting']}"] = (
                f"best cell {', '.join(f'{k}={v:g}' for k, v in other['parameters'].items())}: "
                f"cost {other['cost']:.6g}, {entry['quantity']} {other[entry['quantity']]:.6g}")
    if result.constraints:
        shown["excluded cells (by require_stable or a constraint)"] = shown.pop("excluded cells (not stable enough)")
    shown.update({f"optimum {name}": value for name, value in result.quantities.items()
                  if not name.endswith("_si") and name not in ("cost_of_locomotion", "mobility")})
    shown.update({f"best cell {k}": v for k, v in result.grid_parameters.items()})
    shown.update({"best cell value": result.grid_value, "grid fixed points": result.grid_points,
                  "optimizer fixed points": result.fixed_points,
                  "on boundary": ", ".join(result.on_boundary) or "-",
                  "ties": result.ties.get("description", "-"), "converged": str(result.converged)})
    shown.update(in_si)
    print_table(shown)


@with_options("processes")
def paper_command(
    given,
    out: Annotated[str, typer.Option("--out", "--output", metavar="PATH",
                                     help="Folder for the figures, summary and stores. Default: paper-out.",
                                     show_default=False)] = "paper-out",
    grid: Annotated[str, typer.Option("--grid", metavar="[default|small]", help="'small' is the reduced test grid.",
                                      hidden=True)] = "default",
) -> None:
    """The paper's study with built-in defaults: the design maps of its Fig. 2, and the
    optimum under every modelling option.

    \f
    Parameters
    ----------
    given : Given
        --processes.
    out : str
        The output folder.
    grid : str
        default or small (hidden: the test grid).

    Examples
    --------
    ``segslip paper --out paper-out``
    """
    from ..studies import run_paper

    if grid not in _GRIDS:
        raise ValueError(f"--grid must be one of {', '.join(_GRIDS)}, got {grid!r}")
    folder = check_output_folder("--out", out)
    log = (lambda message: typer.echo(f"segslip paper: {message}", err=True)) if sys.stderr.isatty() else None
    summary = run_paper(folder, grid=os.environ.get("SEGSLIP_PAPER_GRID", grid),
                        workers=given.values.get("processes"), log=log)
    typer.echo(summary["headline"])
    typer.echo(f"segslip paper: {summary['fixed_points']} fixed points in {summary['seconds']} s; "
               f"results in {out}/ (summary.md, figures, stores)", err=True)


def verify_command(
    store: Annotated[str, typer.Argument(metavar="STORE", help="The sweep store (Zarr folder) to check.")],
) -> None:
    """Check a sweep store: every chunk against its SHA-256, the spec and the markers.

    Prints a report; exit code 0 when the store is whole and finished, 1 otherwise.

    \f
    Parameters
    ----------
    store : str
        The store.

    Examples
    --------
    ``segslip verify sweep.zarr``
    """
    from ..sweep import verify_store

    report = verify_store(store)
    typer.echo(report.text())
    raise typer.Exit(0 if report.ok else 1)


def register(app: typer.Typer) -> None:
    """Add ``sweep``, ``optimize``, ``paper`` and ``verify`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "sweep", sweep_command)
    add_command(app, "optimize", optimize_command)
    add_command(app, "paper", paper_command)
    add_command(app, "verify", verify_command)
