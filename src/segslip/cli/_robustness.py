"""The command of one gait's robustness: ``robustness`` (docs/model.md "Robustness of one
gait").

It prints the gait, the largest step down and up of the ground it survives for
--strides strides with its touchdown angle held, its viability measure and the strides
it takes to recover from a 1 % higher apex (or ``--json``). With a robot
(--mass --leg-length --leg-stiffness) the gait may be given in SI (--speed-mps
--height-m) and the steps are reported in metres beside leg lengths. No gait: the
record's status and reason, exit code 3.
"""

from __future__ import annotations

import json
from typing import Annotated

import typer

from ._given import with_options
from ._group import EXIT_NO_FIXED_POINT, add_command
from ._io import print_table
from ._options import GAIT, GROUND, LEG, ROBOT, SI_GAIT, JsonOpt


def report(result, robot=None) -> dict:
    """The record as the command prints it: ``to_dict`` without the options, the robot's
    SI settings added.

    Parameters
    ----------
    result : segslip.gaits.Robustness
    robot : segslip.Robot, optional

    Returns
    -------
    dict
    """
    data = result.to_dict()
    data.pop("options")
    if robot is not None:
        data.update(robot.si_record())
    return data


@with_options(*LEG, *GROUND, *GAIT, "survive_strides", *ROBOT, *SI_GAIT)
def robustness_command(
    given,
    no_viability: Annotated[bool, typer.Option("--no-viability", help="Skip the viability kernel at the gait's "
                                               "energy (measure and viable_fraction; about 0.1-0.5 s).")] = False,
    as_json: JsonOpt = False,
) -> None:
    """How robust one gait is: the largest single step down and up of the ground, met at
    the next touchdown, after which the runner completes --strides strides (default 50)
    with its touchdown angle held; the viability measure at its apex and the kernel's
    share of the grid at its energy; the strides it takes to come back within 1e-6 of its
    apex height after a 1 % higher apex ("inf": unstable, or it fails). The gait is
    fixedpoint's (defaults --speed 1.6 --height 1.05). With a robot (--mass
    --leg-length --leg-stiffness, optional --gravity) the gait may be given in SI and
    the steps are also shown in m. Exit 3 when there is no gait.

    \f
    Parameters
    ----------
    given : Given
        Leg, ground, gait, --strides and robot options.
    no_viability : bool
        Skip the viability kernel.
    as_json : bool
        Print JSON.

    Examples
    --------
    ``segslip robustness --leg linear-knee --strides 50``
    """
    from ..gaits import robustness

    robot = given.robot()
    result = robustness(given.leg(), ground=given.ground(), strides=given.get("survive_strides"), robot=robot,
                        viability=not no_viability, **given.gait())
    data = report(result, robot)
    if as_json:
        typer.echo(json.dumps(data, indent=2))
    else:
        for key in ("step_down_bracket", "step_up_bracket"):
            if data[key] is not None:
                data[key] = ", ".join("-" if x is None else f"{x:.6g}" for x in data[key])
        print_table(data)
    if not result.ok:
        raise typer.Exit(EXIT_NO_FIXED_POINT)


def register(app: typer.Typer) -> None:
    """Add ``robustness`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "robustness", robustness_command)
