"""``segslip stride``: one stride from an apex state (segslip.stride_map)."""

from __future__ import annotations

import typer

from ._given import with_options
from ._group import add_command
from ._io import print_json, print_table
from ._options import GROUND, LEG, ROBOT, SI_GAIT, STRIDE_TOUCHDOWN_ANGLE, JsonOpt

#: the angles ``segslip.stride`` takes [deg] (``segslip.stride_map.TOUCHDOWN_ANGLE_RANGE``,
#: written out here: the command line loads no numpy to print --help)
TOUCHDOWN_ANGLE_RANGE = (-90.0, 90.0)


@with_options(*LEG, *GROUND, "height", "speed", "touchdown_angle", *ROBOT, *SI_GAIT,
              defaults={"touchdown_angle": STRIDE_TOUCHDOWN_ANGLE},
              helps={"touchdown_angle": "Touchdown angle of the leg from the vertical (negative: the foot behind "
                                        "the hip)."},
              ranges={"touchdown_angle": TOUCHDOWN_ANGLE_RANGE})
def stride_command(given, as_json: JsonOpt = False) -> None:
    """One stride from an apex state: next apex, times, losses, cost of locomotion.
    Without --touchdown-angle the stride starts at 25 deg; a negative angle puts the foot
    behind the hip (a stride that fails says why in its status). With a robot (--mass
    --leg-length --leg-stiffness) the apex may be given in SI (--speed-mps, --height-m)
    and the output adds SI values (keys ending _m, _s, _mps, _n, _j, _w).

    \f
    Parameters
    ----------
    given : Given
        The leg, ground and apex options (defaults from ``segslip.model.options``; the
        touchdown angle defaults to 25 deg).
    as_json : bool
        Print one JSON object instead of a table.

    Examples
    --------
    ``segslip stride --leg straight --touchdown-angle 25 --json``
    """
    from ..stride_map import STRIDE_KEYS, stride

    leg, ground = given.leg(), given.ground()
    angle = given.values.get("touchdown_angle", STRIDE_TOUCHDOWN_ANGLE)
    result = stride(leg, given.model_value("height"), given.model_value("speed"), angle, ground)
    data = result.to_dict()
    shown = given.si_output({key: data[key] for key in STRIDE_KEYS})
    (print_json if as_json else print_table)(shown)


def register(app: typer.Typer) -> None:
    """Add ``stride`` to the app.

    Parameters
    ----------
    app : typer.Typer
        The ``segslip`` app.
    """
    add_command(app, "stride", stride_command)
