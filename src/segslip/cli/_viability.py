"""The command of segslip.gaits' viability kernels: ``viability`` (docs/model.md
"Viability").

It prints a summary of the kernel (or ``--json``), and with ``--out`` writes the dataset
(``viability.nc``, netCDF) and vibly's figure (``viability.png``) into a folder. With a
robot (--mass --leg-length --leg-stiffness) the apex may be given in SI
(--speed-mps --height-m), heights are reported in metres beside leg lengths and the
energy in joules.
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Optional

import typer

from ._given import with_options
from ._group import add_command
from ._io import check_output_folder
from ._options import GROUND, LEG, ROBOT, SI_GAIT, JsonOpt

#: the command line's largest grid (cells: strides); the API's own bound is larger
MAX_CELLS = 4_000_000
DATASET_FILE = "viability.nc"
FIGURE_FILE = "viability.png"


def _energy(given) -> dict:
    """--energy, or --speed and --height (their SI forms converted), the default apex
    filling in the one not given."""
    values = given.model_values()
    if "energy" in values:
        if "speed" in values or "height" in values:
            raise ValueError("give --energy, or --speed and --height (or their SI forms), not both")
        return {"energy": values["energy"]}
    return {"speed": given.model_value("speed"), "height": given.model_value("height")}


def _check_grid(heights: int, angles: int, angle_min: float, angle_max: float) -> None:
    for flag, value in (("--heights", heights), ("--angles", angles)):
        if value < 1:
            raise ValueError(f"{flag} must be at least 1, got {value}")
    if heights * angles > MAX_CELLS:
        raise ValueError(f"--heights x --angles must be at most {MAX_CELLS:,} cells, got {heights:,} x {angles:,}"
                         " (the command line's limit)")
    for flag, value in (("--angle-min", angle_min), ("--angle-max", angle_max)):
        if not (math.isfinite(value) and -90.0 < value < 90.0):
            raise ValueError(f"{flag} must be in (-90, 90) deg, got {value:g}")
    if angles > 1 and not angle_min < angle_max:
        raise ValueError(f"--angle-min must be below --angle-max, got {angle_min:g} and {angle_max:g}")


def _runs(heights, viable) -> list[list[float]]:
    """The kernel as intervals of consecutive viable grid heights, [first, last] each."""
    runs, start = [], None
    for k, inside in enumerate(list(viable) + [False]):
        if inside and start is None:
            start = k
        elif not inside and start is not None:
            runs.append([float(heights[start]), float(heights[k - 1])])
            start = None
    return runs


def summary(data, robot=None) -> dict:
    """The kernel's numbers as the command prints them (SI companions with a robot).

    Parameters
    ----------
    data : xarray.Dataset
        What ``segslip.viability`` returns.
    robot : segslip.Robot, optional

    Returns
    -------
    dict
    """
    import numpy as np

    heights = data.height.values
    measure = data.measure.values
    best = int(np.argmax(measure))
    out = {"leg": json.loads(data.attrs["leg"]), "energy": data.attrs["energy"],
           "heights": int(heights.size), "touchdown_angles": int(data.touchdown_angle.size),
           "height_range": [float(heights[0]), float(heights[-1])],
           "touchdown_angle_range_deg": [float(data.touchdown_angle[0]), float(data.touchdown_angle[-1])],
           "viable_heights": data.attrs["viable_heights"], "kernel": _runs(heights, data.viable_height.values),
           "viable_fraction": data.attrs["viable_fraction"], "failed_fraction": data.attrs["failed_fraction"],
           "max_measure": float(measure[best]), "max_measure_height": float(heights[best]),
           "sweeps": data.attrs["sweeps"], "rule": data.attrs["rule"]}
    if robot is not None:
        out.update(robot.si_record())
        out["energy_j"] = robot.to_si(out["energy"], "energy")
        out["height_range_m"] = [robot.to_si(h, "length") for h in out["height_range"]]
        out["kernel_m"] = [[robot.to_si(h, "length") for h in run] for run in out["kernel"]]
        out["max_measure_height_m"] = robot.to_si(out["max_measure_height"], "length")
    return out


def _span(pair, metres=None) -> str:
    text = f"{pair[0]:.4f} - {pair[1]:.4f} l0"
    return text if metres is None else text + f" ({metres[0]:.4f} - {metres[1]:.4f} m)"


def _print_summary(report: dict) -> None:
    si = "energy_j" in report
    leg = report["leg"]
    typer.echo(f"# {leg['kind']} leg, r = {leg['stiffness']:g}, energy {report['energy']:.8g}"
               + (f" ({report['energy_j']:.6g} J)" if si else "") + ": viability kernel")
    angles = report["touchdown_angle_range_deg"]
    typer.echo(f"grid: {report['heights']} apex heights {_span(report['height_range'], report.get('height_range_m'))}"
               f" x {report['touchdown_angles']} touchdown angles {angles[0]:g} - {angles[1]:g} deg")
    typer.echo(f"viable heights: {report['viable_heights']} of {report['heights']}")
    if not report["kernel"]:
        typer.echo("kernel: empty (no apex height at this energy keeps the runner from failing)")
    for k, run in enumerate(report["kernel"]):
        typer.echo(f"kernel: {_span(run, report['kernel_m'][k] if si else None)}")
    typer.echo(f"viable pairs: {report['viable_fraction']:.4f} of the grid; failed strides: "
               f"{report['failed_fraction']:.4f}")
    typer.echo(f"largest measure: {report['max_measure']:.4f} at apex height {report['max_measure_height']:.4f} l0"
               + (f" ({report['max_measure_height_m']:.4f} m)" if si else ""))
    typer.echo(f"sweeps of the iteration: {report['sweeps']}")


@with_options(*LEG, *GROUND, "speed", "height", "energy", *ROBOT, *SI_GAIT)
def viability_command(
    given,
    heights: Annotated[int, typer.Option("--heights", metavar="N", help="Apex heights of the grid, over the "
                                         "feasible range at the energy. Default: 180.", show_default=False)] = 180,
    angles: Annotated[int, typer.Option("--angles", metavar="N", help="Touchdown angles of the grid. "
                                        "Default: 161.", show_default=False)] = 161,
    angle_min: Annotated[float, typer.Option("--angle-min", metavar="DEG", help="First touchdown angle [deg], "
                                             "in (-90, 90); negative: the foot behind the hip. Default: -10.",
                                             show_default=False)] = -10.0,
    angle_max: Annotated[float, typer.Option("--angle-max", metavar="DEG", help="Last touchdown angle [deg]. "
                                             "Default: 70.", show_default=False)] = 70.0,
    out: Annotated[Optional[str], typer.Option("--out", "--output", "-o", metavar="PATH",
                                               help=f"Folder to write {DATASET_FILE} (the dataset, netCDF) and "
                                                    f"{FIGURE_FILE} (the map with the failure set and the "
                                                    "kernel) into.", show_default=False)] = None,
    as_json: JsonOpt = False,
) -> None:
    """The viability kernel at one energy (--energy, or --speed and --height; defaults
    --speed 1.6 --height 1.05): the apex heights from which some choice of touchdown
    angle keeps the runner from ever failing (Heim & Sproewitz 2019; docs/model.md
    "Viability"). With a robot (--mass --leg-length --leg-stiffness, optional --gravity)
    the apex may be given in SI (--speed-mps, --height-m) and heights are shown in m.

    \f
    Parameters
    ----------
    given : Given
        Leg, ground, gait and robot options.
    heights, angles : int
        Grid points.
    angle_min, angle_max : float
        The angle grid's ends [deg].
    out : str, optional
        Folder to write the dataset and the figure into.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip viability --leg straight --energy 2.33 --out viability-straight``
    """
    _check_grid(heights, angles, angle_min, angle_max)
    folder = None if out is None else check_output_folder("--out", out)
    import numpy as np

    from ..gaits import viability

    leg = given.leg()
    robot = given.robot()
    data = viability(leg, ground=given.ground(), heights=heights,
                     touchdown_angles=np.linspace(angle_min, angle_max, angles), **_energy(given))
    report = summary(data, robot)
    written = []
    if folder is not None:
        folder.mkdir(exist_ok=True)
        stored = data
        if robot is not None:
            stored = data.assign_coords(height_m=("height", data.height.values * robot.leg_length))
            stored.attrs.update(robot.si_record(), energy_j=report["energy_j"])
        stored.to_netcdf(folder / DATASET_FILE, engine="scipy")
        import matplotlib

        matplotlib.use("Agg", force=True)
        from ..plots import plot_viability, save

        title = f"{leg.kind} leg, r = {leg.stiffness:g}, E = {data.attrs['energy']:.6g}"
        save(plot_viability(data, title=title, length_unit=None if robot is None else robot.leg_length),
             folder / FIGURE_FILE)
        written = [str(folder / DATASET_FILE), str(folder / FIGURE_FILE)]
    if as_json:
        typer.echo(json.dumps({**report, "written": written}, indent=2))
        return
    _print_summary(report)
    for path in written:
        typer.echo(f"wrote {path}")


def register(app: typer.Typer) -> None:
    """Add ``viability`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "viability", viability_command)
