"""Commands of segslip.export: ``export`` (the design as a MuJoCo model) and ``mujoco``
(the design run in MuJoCo beside segslip's fixed point).

Both take the design flags of ``fixedpoint`` and need the robot in SI (``--mass
--leg-length --leg-stiffness``): a simulator model has metres and kilograms.
"""

from __future__ import annotations

from typing import Annotated

import typer

from ._given import with_options
from ._group import EXIT_NO_FIXED_POINT, add_command
from ._io import check_input_file, check_output_file, print_json, print_table
from ._options import GAIT, GROUND, LEG, ROBOT, SI_GAIT, JsonOpt

_DESIGN = (*LEG, *GROUND, *GAIT, "root", "root_near", *ROBOT, *SI_GAIT, "segment_mass_ratio")

SpecOpt = Annotated[str | None, typer.Option("--spec", metavar="PATH",
                                             help="The sweep spec (TOML) that `segslip optimize` optimised; with "
                                                  "--optimum, the design instead of the design flags.",
                                             show_default=False)]
OptimumOpt = Annotated[str | None, typer.Option("--optimum", metavar="PATH",
                                                help="The output of `segslip optimize SPEC --json` (a file), "
                                                     "with --spec.", show_default=False)]
DesignOpt = Annotated[str | None, typer.Option("--design", metavar="PATH",
                                               help="A design downloaded from segslip explore (its design.toml), "
                                                    "or any spec without axes: the design instead of the design "
                                                    "flags; the robot is its [robot], or --mass --leg-length "
                                                    "--leg-stiffness.", show_default=False)]
ModelOut = Annotated[str, typer.Option("--out", "--output", "-o", metavar="PATH",
                                       help="File to write (.xml, MJCF). Default: robot.xml.", show_default=False)]
VideoOut = Annotated[str | None, typer.Option("--video", metavar="PATH",
                                              help="Also write MuJoCo's offscreen rendering of the run: .gif, .mp4 "
                                                   "(with ffmpeg; numbered .png frames without it), or .png for "
                                                   "numbered frames (needs MUJOCO_GL=egl or osmesa without a "
                                                   "display).", show_default=False)]
FigureOut = Annotated[str | None, typer.Option("--figure", metavar="PATH",
                                               help="Also draw MuJoCo's strides beside segslip's fixed point "
                                                    "(.png, .pdf, .svg).", show_default=False)]


def _optimum_design(spec_path: str, optimum_path: str, given):
    """The leg, ground and robot of an optimum of ``segslip optimize SPEC --json``: the
    spec's fixed values and kind with the optimum's parameters over them (as
    ``segslip.sweep.optimum_in_si``), and the gait keywords at the spec's speed and height."""
    import json

    from ..model import build_ground, build_leg
    from ..sweep import load_spec

    typed = [name for name in given.values if name not in ("segment_mass_ratio", "mujoco_strides")]
    if typed:
        raise ValueError(f"--spec and --optimum give the design: drop {', '.join(given.typed.get(n, n) for n in typed)}")
    spec = load_spec(check_input_file("--spec", spec_path))
    try:
        result = json.loads(check_input_file("--optimum", optimum_path).read_text())
        parameters = {**result["grid_parameters"], **result["parameters"]}
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"--optimum {optimum_path!r}: not the JSON of `segslip optimize --json` ({error})") from None
    unknown = sorted(set(parameters) - {axis.name for axis in spec.axes})
    if unknown:
        raise ValueError(f"--optimum {optimum_path!r}: its parameters {unknown} are not axes of --spec {spec_path!r}")
    if spec.robot is None:
        raise ValueError(f"--spec {spec_path!r} has no [robot]: the simulator model is in SI")
    point = {**spec.fixed_values, **parameters}
    values = {"leg": spec.kind, **{k: v for k, v in point.items() if v is not None}}
    leg, ground = build_leg(values), build_ground(values)
    return leg, ground, spec.robot, {"speed": point["speed"], "height": point["height"]}


def _file_design(design_path: str, given):
    """The leg, ground, robot and gait of a design file (``segslip explore``'s design.toml:
    a spec without axes), the robot from its [robot] or the robot flags, whose r must be
    the design's."""
    import math

    from ..model import build_ground, build_leg
    from ..sweep import load_spec

    typed = [name for name in given.values if name not in ("segment_mass_ratio", "mujoco_strides", *ROBOT)]
    if typed:
        raise ValueError(f"--design gives the design: drop {', '.join(given.typed.get(n, n) for n in typed)}")
    spec = load_spec(check_input_file("--design", design_path))
    if spec.axes and spec.shape != ():
        raise ValueError(f"--design {design_path!r} sweeps {', '.join(spec.axis_names)}: give one design (the "
                         "design.toml of segslip explore), or --spec with --optimum for an optimised sweep")
    robot = spec.robot if spec.robot is not None else given.robot()
    if robot is None:
        raise ValueError(f"--design {design_path!r} has no [robot]: give --mass, --leg-length and --leg-stiffness "
                         "(the simulator model is in SI)")
    values = {"leg": spec.kind, **{k: v for k, v in spec.fixed_values.items() if v is not None}}
    if spec.robot is None and not math.isclose(robot.relative_stiffness, values["stiffness"], rel_tol=1e-9):
        raise ValueError(f"--design {design_path!r} has stiffness r = {values['stiffness']:g}, but the robot flags "
                         f"give r = k l0 / (m g) = {robot.relative_stiffness:.6g}: give a robot of that r")
    return build_leg(values), build_ground(values), robot, {"speed": values["speed"], "height": values["height"]}


def _design(given, spec_path=None, optimum_path=None, design_path=None):
    """The leg, ground, robot and segslip's gait of the flags, of --spec and --optimum, or
    of --design; no gait is exit 3 with its status and reason (as ``fixedpoint``)."""
    from ..gaits import search_fixed_points

    if (spec_path is None) != (optimum_path is None):
        raise ValueError("--spec and --optimum go together: the optimised spec and its `segslip optimize --json`")
    if design_path is not None and spec_path is not None:
        raise ValueError("give --design, or --spec with --optimum, not both")
    if design_path is not None:
        leg, ground, robot, gait = _file_design(design_path, given)
        point = search_fixed_points(leg, ground=ground, **gait).pick("smallest", None)
    elif spec_path is not None:
        leg, ground, robot, gait = _optimum_design(spec_path, optimum_path, given)
        point = search_fixed_points(leg, ground=ground, **gait).pick("smallest", None)
    else:
        robot = given.robot()
        if robot is None:
            raise ValueError("--mass, --leg-length and --leg-stiffness are needed: the simulator model is in SI")
        leg, ground = given.leg(), given.ground()
        point = search_fixed_points(leg, ground=ground, **given.gait()).pick(given.get("root"),
                                                                             given.get("root_near"))
    if not point.ok:
        print_table({"status": point.status, "reason": f"the design has no gait to export: {point.reason}"})
        raise typer.Exit(EXIT_NO_FIXED_POINT)
    return leg, ground, robot, point


@with_options(*_DESIGN)
def export_command(given, fmt: Annotated[str, typer.Option("--format", metavar="[mjcf]",
                                                           help="Model format: mjcf (MuJoCo). Default: mjcf.",
                                                           show_default=False)] = "mjcf",
                   spec: SpecOpt = None, optimum: OptimumOpt = None, design: DesignOpt = None,
                   out: ModelOut = "robot.xml") -> None:
    """The design as a planar MuJoCo model (MJCF, SI): body on slide joints rootx and
    rootz, hinge hip, the leg with its spring and damper, foot geom "foot", the ground as
    the foot's contact, the position servo hip_servo and the keyframe "apex" at segslip's
    fixed point (docs/simulator.md). The design is the flags, or an optimum:
    --spec SPEC.toml --optimum OPT.json (the output of segslip optimize SPEC.toml --json),
    or a design pinned in segslip explore: --design design.toml (its download).
    Exit 3 when the design has no gait.

    \f
    Parameters
    ----------
    given : Given
        The design: leg, ground, gait, robot, segment_mass_ratio.
    fmt : str
        The model format (mjcf).
    spec, optimum : str, optional
        An optimised spec and its ``segslip optimize --json`` output.
    design : str, optional
        A design file (``segslip explore``'s design.toml).
    out : str
        The file to write.
    """
    from ..export import to_mjcf

    if fmt != "mjcf":
        raise ValueError(f"--format must be mjcf, got {fmt!r}")
    path = check_output_file("--out", out, (".xml",))
    leg, ground, robot, point = _design(given, spec, optimum, design)
    xml = to_mjcf(leg, robot, point, ground, segment_mass_ratio=given.get("segment_mass_ratio"))
    path.write_text(xml, encoding="utf-8")
    print_table({"wrote": str(path), "touchdown_angle_deg": point.touchdown_angle_deg,
                 "segment_mass_ratio": given.get("segment_mass_ratio")})


def _require_mujoco():
    from ..export import require_mujoco

    try:
        return require_mujoco()
    except ModuleNotFoundError as error:
        raise ValueError(str(error)) from None


@with_options(*_DESIGN, "mujoco_strides")
def mujoco_command(given, spec: SpecOpt = None, optimum: OptimumOpt = None, design: DesignOpt = None,
                   figure: FigureOut = None, video: VideoOut = None, as_json: JsonOpt = False) -> None:
    """The design run in MuJoCo from segslip's fixed point's apex, --strides strides, the
    hip servo holding the touchdown angle in flight and off in stance. Prints, stride by
    stride, MuJoCo's apex height and speed, stance time, peak ground force and energy lost,
    and segslip's fixed point beside them, labelled (docs/simulator.md). Needs the extra
    segslip[mujoco]. The design is the flags, --spec with --optimum, or --design (as
    export).
    Exit 3 when the design has no gait.

    \f
    Parameters
    ----------
    given : Given
        The design and --strides.
    spec, optimum : str, optional
        An optimised spec and its ``segslip optimize --json`` output.
    design : str, optional
        A design file (``segslip explore``'s design.toml).
    figure : str, optional
        A figure of the strides.
    video : str, optional
        MuJoCo's rendering of the run.
    as_json : bool
        Print JSON.
    """
    _require_mujoco()
    path = None if figure is None else check_output_file("--figure", figure, (".png", ".pdf", ".svg"))
    movie = None if video is None else check_output_file("--video", video, (".gif", ".mp4", ".png"))
    from ..export import simulate_mujoco

    leg, ground, robot, point = _design(given, spec, optimum, design)
    run = simulate_mujoco(leg, robot, point, ground, segment_mass_ratio=given.get("segment_mass_ratio"),
                          strides=given.get("mujoco_strides"))
    if path is not None:
        from ..export import run_figure

        run_figure(run).savefig(path, dpi=150)
    if movie is not None:
        from ..export import render_frames, write_video

        try:
            frames = render_frames(run)
        except RuntimeError as error:
            raise ValueError(f"--video: {error}") from None
        written = write_video(frames, movie)
        if written and written[0] != movie:
            typer.echo(f"# --video: {len(written)} frames {written[0].name} ... (no video encoder for "
                       f"{movie.suffix}: ffmpeg is not on the PATH)", err=True)
    if as_json:
        print_json(run.to_dict())
    else:
        typer.echo(f"# segslip fixed point (not MuJoCo): {run.segslip}")
        typer.echo("stride  apex_height_m  apex_speed_mps  stance_time_s  peak_force_n  energy_lost_j   (MuJoCo)")
        for row in run.strides:
            typer.echo(f"{row['stride']:6d}  {row['apex_height_m']:13.6f}  {row['apex_speed_mps']:14.6f}  "
                       f"{row['stance_time_s']:13.6f}  {row['peak_force_n']:12.3f}  {row['energy_lost_j']:13.6f}")
        print_table({"status": run.status, "reason": run.reason or "-",
                     **{f"max_rel_difference_{k}": v for k, v in run.difference.items()}})


def register(app: typer.Typer) -> None:
    """Add ``export`` and ``mujoco`` to the app."""
    add_command(app, "export", export_command)
    add_command(app, "mujoco", mujoco_command)
