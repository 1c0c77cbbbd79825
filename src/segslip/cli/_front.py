"""The trade-off front: ``front`` (docs/model.md "Constraints in design";
``segslip.sweep.pareto_front``).

It sweeps a spec (with the outputs its objectives need) or reads a store, and writes the
designs no other admissible design beats in every objective: ``front.csv``,
``front.json`` and ``front.png`` in --out, and prints the front's size, the recommended
design and where it sits, and the files. Nothing admissible: one line saying why, exit 3.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._given import with_options
from ._group import EXIT_NOTHING_ADMISSIBLE, add_command
from ._io import check_output_folder, print_json, print_table
from ._options import ROBOT, SI_GAIT, JsonOpt
from ._sweep import CONSTRAINT_FLAGS, _as_flags, _load_spec, _with_command_options

_INDEX = ("require_stable", "stability_margin", "cost", "actuator", "regeneration_efficiency", "thrust_time")
#: the objectives, listed for --help (segslip.sweep.FRONT_OBJECTIVES; not imported here: --help stays quick)
_OBJECTIVE_NAMES = ("cost", "mobility", "knee_torque", "leg_force", "mean_power", "robustness", "viability",
                    "actuated_cost", "actuator_power")
FILES = ("front.csv", "front.json", "front.png")


def _source(path: str, given):
    """A spec (a TOML file) with the command's options over it, or a store's path."""
    target = Path(path)
    if target.is_dir():
        chosen = [given.typed[name] for name in (*ROBOT, *SI_GAIT, *_INDEX) if name in given.values]
        if chosen:
            raise ValueError(f"{chosen[0]} applies to a spec; a store keeps the options and robot it was swept with "
                             "(only constraints can be given over a store)")
        return None, target
    return _with_command_options(_load_spec(path, given), given), None


@with_options("processes", *ROBOT, *SI_GAIT, *_INDEX, *CONSTRAINT_FLAGS)
def front_command(
    given,
    source: Annotated[str, typer.Argument(metavar="SPEC.toml|STORE", help="A sweep spec (swept here, with the "
                                          "outputs the objectives need) or a sweep store.")],
    objectives: Annotated[str, typer.Option("--objectives", metavar="A,B[,C...]",
                                            help="Objectives, comma-separated: " + ", ".join(_OBJECTIVE_NAMES)
                                            + ". Default: cost,mobility,knee_torque.", show_default=False)
                          ] = "cost,mobility,knee_torque",
    out: Annotated[str, typer.Option("--out", "--output", metavar="PATH", help="Folder for front.csv, front.json "
                                     "and front.png. Default: front-out.", show_default=False)] = "front-out",
    refine: Annotated[bool, typer.Option("--refine", help="Refine the grid's front with NSGA-II (pymoo: "
                                         "pip install 'segslip[design]').")] = False,
    population: Annotated[int, typer.Option("--population", min=4, max=10_000,
                                            help="NSGA-II population (with --refine).")] = 24,
    generations: Annotated[int, typer.Option("--generations", min=1, max=10_000,
                                             help="NSGA-II generations (with --refine).")] = 8,
    as_json: JsonOpt = False,
) -> None:
    """The trade-off front of a design sweep: the admissible designs (under
    --require-stable and the constraints, e.g. --max-knee-torque-nm) that no other
    admissible design beats in every objective at once. Writes front.csv, front.json
    and front.png (every pair of objectives, and 3-D, with the recommended design: the
    best performance index, and the straight leg of the same stiffness and gait as a
    reference). With a robot the table gives each quantity in SI too. Exit 3 when no
    design is admissible.

    \f
    Parameters
    ----------
    given : Given
        --processes, the robot, the index options and the constraints.
    source : str
        A spec or a store.
    objectives : str
        Comma-separated objective names.
    out : str
        Output folder.
    refine : bool
        NSGA-II refinement.
    population, generations : int
        Its settings.
    as_json : bool
        Print the front as JSON.

    Examples
    --------
    ``segslip front spec.toml --objectives cost,mobility,knee_torque --max-knee-torque-nm 60``
    """
    from ..plots import plot_front
    from ..sweep import check_objectives, front_of, open_store, pareto_front, spec_of, with_constraints

    chosen = check_objectives(objectives, "--objectives")
    if (population != 24 or generations != 8) and not refine:
        raise ValueError("--population and --generations apply only with --refine: give it too")
    spec, store = _source(source, given)
    folder = check_output_folder("--out", out)
    if store is not None:
        dataset = open_store(store)
        limits = {name: given.values[name] for name in CONSTRAINT_FLAGS if name in given.values}
        spec = with_constraints(spec_of(dataset), limits, given.typed)
        front = front_of(spec, dataset, chosen, refine=refine, population=population, generations=generations)
    else:
        front = pareto_front(spec, chosen, workers=given.values.get("processes"), refine=refine,
                             population=population, generations=generations)
    if not front.rows:
        if as_json:
            print_json(front.to_dict())
        typer.echo(f"segslip front: {_as_flags(front.nothing_admissible)}", err=True)
        raise typer.Exit(EXIT_NOTHING_ADMISSIBLE)
    folder.mkdir(exist_ok=True)
    from ..model.files import written_whole

    paths = [folder / name for name in FILES]
    with written_whole(paths[0]) as tmp:
        front.write_csv(tmp)
    with written_whole(paths[1]) as tmp:
        front.write_json(tmp)
    plot_front(front, paths[2])
    if as_json:
        print_json(front.to_dict())
        return
    shown = {"objectives": ", ".join(f"{o} ({q}, {b} is better)" for o, q, b in
                                     zip(front.objectives, front.quantities, front.better)),
             "admissible cells": f"{front.admissible_cells:,} of {front.cells:,}",
             "front": f"{len(front.rows)} designs"}
    if front.options["constraints"]:
        shown["constraints"] = "; ".join(front.options["constraints"])
    if front.refined is not None:
        shown["refined"] = (f"{front.refined.get('refined_on_front', 0)} NSGA-II designs on the front "
                            f"({front.refined.get('evaluations', 0)} evaluated)")
    if front.recommended:
        best = front.recommended
        shown.update({f"recommended {k}": v for k, v in best.items() if v is not None and k != "on_front"})
        shown["recommended on the front"] = str(best["on_front"])
    if front.straight and "leg" in front.straight:
        shown.update({f"straight leg {k}": v for k, v in front.straight.items() if v is not None and k != "leg"})
    shown.update({f"wrote {name}": str(path) for name, path in zip(("table", "json", "figure"), paths)})
    print_table(shown)


def register(app: typer.Typer) -> None:
    """Add ``front`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "front", front_command)

