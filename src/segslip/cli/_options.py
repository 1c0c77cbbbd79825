"""What every command of the ``segslip`` command line shares: the option declarations,
the one place that turns bad input into exit code 2, and the printing helpers.

The options of the model's settings are built from ``segslip.model.options`` (the flag
is the setting's name with dashes, old spellings stay as aliases, the help text gives
the unit, the valid range and the default), and the command line's own numbers (dpi,
figure size, strides, workers, ...) are declared here once, as ``LIMITS``. Every value
is read as text and converted here, so an error names the flag the user typed:
``--zeta -0.1`` gives ``--zeta: damping_ratio must be >= 0, got -0.1 (valid range:
[0, inf))``.

Bad input (a ValueError from any command, a parse error of typer, a filesystem error
on a path given on the command line) is one line on stderr and exit code 2; Ctrl-C,
SIGTERM and SIGHUP are one ``segslip: interrupted (SIGNAL)`` line and exit code 128 +
the signal's number (``SegslipGroup``, ``segslip._process``).

This module imports only the standard library, typer and ``segslip.model.options``
(plain Python), so ``segslip --help`` starts quickly; the command modules import the
numerical library inside their command bodies.
"""

from __future__ import annotations

import contextvars
import errno
import functools
import inspect
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Callable, Mapping, Optional, Sequence

import typer
from typer.core import TyperGroup

from .._process import exit_code, say_interrupted
from ..model import options as settings
from ..model.validate import MAX_FAMILY_POINTS

EXIT_BAD_INPUT = 2
EXIT_NO_FIXED_POINT = 3
#: no design of an optimisation is admissible: the same code as "no gait", since both are an answer, not an error
EXIT_NOTHING_ADMISSIBLE = 3
EXIT_INTERRUPTED = 130

#: the settings of the leg, the ground and the gait, in the order --help lists them
LEG = tuple(s.name for s in settings.SETTINGS.values() if s.group == "leg")
GROUND = tuple(s.name for s in settings.SETTINGS.values() if s.group == "ground")
GAIT = ("speed", "height", "touchdown_angle", "energy")
#: the robot in SI (``--mass --leg-length --leg-stiffness --gravity``) and the gait in SI
#: (``--speed-mps --height-m``, with a robot only): docs/model.md "Units"
ROBOT = settings.ROBOT_SETTINGS
SI_GAIT = tuple(settings.SI_GAIT)
ROBOT_NEEDS = "the robot: --mass, --leg-length and --leg-stiffness"
#: the touchdown angle of ``segslip stride`` when none is given [deg] (a stride needs one;
#: the fixed-point commands solve it instead)
STRIDE_TOUCHDOWN_ANGLE = 25.0

# the argument list of the running command, to find which spelling of a flag was typed
_ARGV: contextvars.ContextVar[tuple[str, ...]] = contextvars.ContextVar("segslip_argv", default=())


# ---------------------------------------------------------------- bad input

def fail(message: str) -> None:
    """Bad input: raise the ValueError that ``SegslipGroup`` reports as one line on
    stderr and exit code 2 (the one place that does).

    Parameters
    ----------
    message : str
        What is wrong, naming what the user typed and what is valid.

    Raises
    ------
    ValueError
        Always.

    Examples
    --------
    >>> fail("--out 'x.txt': the file must end in .csv or .json")
    Traceback (most recent call last):
        ...
    ValueError: --out 'x.txt': the file must end in .csv or .json
    """
    raise ValueError(message)


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines included) made one space.

    Parameters
    ----------
    text : str
        A message.

    Returns
    -------
    str

    Examples
    --------
    >>> one_line("Choose from:\\n\\ta,\\n\\tb")
    'Choose from: a, b'
    """
    return " ".join(str(text).split())


def _os_error_line(error: OSError) -> str:
    where = f": {error.filename!s}" if error.filename else ""
    return f"{error.strerror or error}{where}"


def _usage_line(error: Exception) -> str:
    """A typer/click parse error as one line, naming the command and its --help."""
    context = getattr(error, "ctx", None)
    where = context.command_path if context is not None else "segslip"
    hint = f" (see '{where} --help')" if context is not None else ""
    return f"{where}: error: {one_line(error.format_message())}{hint}"  # type: ignore[attr-defined]


class SegslipGroup(TyperGroup):
    """The root command group: the one place bad input becomes one line and exit code 2.

    It records the argument list (to name the flag the user typed), runs typer without
    its multi-line error boxes (``standalone_mode=False``) and turns

    * a typer/click parse error (unknown option, missing value, ...) into one line and
      exit code 2;
    * a ``ValueError`` raised by a command (the library's bad-input error) into one line
      and exit code 2;
    * an ``OSError`` on a path of the command line (read-only, disk full, not a folder)
      into one line and exit code 2;
    * Ctrl-C, SIGTERM and SIGHUP into one ``segslip: interrupted (SIGNAL)`` line (with
      what to do next, e.g. a sweep's exact resume command) and exit code 128 + the
      signal's number (130, 143, 129), without a traceback (``segslip._process``).

    Any other exception is a bug and keeps its traceback.
    """

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True, **extra: Any) -> Any:
        """Run the command line; exit (or, with ``standalone_mode=False``, return) its code.

        Parameters
        ----------
        args : sequence of str, optional
            The arguments (default ``sys.argv[1:]``).
        prog_name, complete_var, **extra
            As for ``click.Command.main``.
        standalone_mode : bool
            Exit the process with the code (True) or return it.

        Returns
        -------
        int
            The exit code (only with ``standalone_mode=False``).
        """
        argv = list(sys.argv[1:] if args is None else args)
        token = _ARGV.set(tuple(argv))
        try:
            code = self._run(argv, prog_name, complete_var, extra)
        finally:
            _ARGV.reset(token)
        if standalone_mode:
            sys.exit(code)
        return code

    def _run(self, argv: list[str], prog_name: str | None, complete_var: str | None, extra: dict) -> int:
        try:
            result = super().main(args=argv, prog_name=prog_name, complete_var=complete_var,
                                  standalone_mode=False, **extra)
        except typer.TyperException as error:
            if type(error).__name__ == "NoArgsIsHelpError":  # bare `segslip` / `segslip plot`: the help
                typer.echo(error.format_message(), err=True)
                return EXIT_BAD_INPUT
            typer.echo(_usage_line(error), err=True)
            return EXIT_BAD_INPUT
        except typer.Abort:
            typer.echo("segslip: aborted", err=True)
            return 1
        except KeyboardInterrupt as error:  # Ctrl-C, SIGTERM or SIGHUP (segslip._process)
            say_interrupted(error)
            return exit_code(error)
        return result if isinstance(result, int) and not isinstance(result, bool) else 0

    def get_help_option(self, ctx: typer.Context) -> Any:
        """The ``--help`` option, defaulting to False rather than None: typer converts a
        None through pydantic, whose import alone takes longer than printing the help of
        a subcommand (``segslip CMD --help`` passes through this group)."""
        option = super().get_help_option(ctx)
        if option is not None and option.default is None:
            option.default = False
        return option

    def invoke(self, ctx: typer.Context) -> Any:
        """Invoke the chosen command; its bad input and Ctrl-C end as one line."""
        try:
            return super().invoke(ctx)
        except ValueError as error:
            typer.echo(f"segslip: error: {one_line(error)}", err=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except KeyboardInterrupt as error:
            say_interrupted(error)
            raise typer.Exit(exit_code(error)) from None
        except OSError as error:
            if error.errno == errno.EPIPE:  # the reader went away (`segslip ... | head`)
                raise typer.Exit(1) from None
            typer.echo(f"segslip: error: {one_line(_os_error_line(error))}", err=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None


def command_again(add: Sequence[str] = (), drop: Sequence[str] = ()) -> str:
    """The command line being run, as a shell command to type again: every argument the
    user gave, less the flags ``drop``, plus ``add`` (those not already given).

    Examples
    --------
    >>> command_again(add=("--resume",))  # outside a command: the bare program
    'segslip --resume'
    """
    import shlex

    argv = [a for a in _ARGV.get() if a.split("=", 1)[0] not in drop]
    argv += [a for a in add if a not in argv]
    return shlex.join(["segslip", *argv])


def typed_flag(flags: Sequence[str]) -> str:
    """The spelling of an option the user typed (the last one given wins, as in click);
    the first of ``flags`` when none is found.

    Parameters
    ----------
    flags : sequence of str
        The option's flag and its aliases, e.g. ``("--damping-ratio", "--zeta")``.

    Returns
    -------
    str

    Examples
    --------
    >>> typed_flag(("--damping-ratio", "--zeta"))  # outside a command: the main flag
    '--damping-ratio'
    """
    found = flags[0]
    for token in _ARGV.get():
        if token == "--":
            break
        head = token.split("=", 1)[0]
        if head in flags:
            found = head
    return found


def label(flag: str, name: str) -> str:
    """How an error names an option: the flag typed, and the setting's own name (its
    TOML key and Python keyword) when that is spelled differently.

    Parameters
    ----------
    flag : str
        The flag as typed.
    name : str
        The setting's (or parameter's) name.

    Returns
    -------
    str

    Examples
    --------
    >>> label("--zeta", "damping_ratio")
    '--zeta: damping_ratio'
    >>> label("--height", "height")
    '--height'
    """
    return flag if flag.lstrip("-") == name else f"{flag}: {name}"


# ---------------------------------------------------------------- declarations

@dataclass(frozen=True)
class Limit:
    """A number only the command line has (dpi, strides, workers, ...), with its range.

    Parameters
    ----------
    name : str
        The command's parameter name.
    default : int or float or None
        The default (None: not given, the command decides).
    help : str
        One line for ``--help``.
    unit : str
        Unit shown in ``--help`` (``""``: none).
    integer : bool
        Whether the value must be a whole number.
    low, high : float
        The valid range, both ends included (a larger value would run for minutes or
        exhaust memory: ``high`` is the command line's limit).
    low_open : bool
        Whether ``low`` itself is excluded.
    flags : tuple of str
        The flag and its aliases (default: ``--`` and the name with dashes).
    """

    name: str
    default: Any
    help: str
    unit: str = ""
    integer: bool = False
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    flags: tuple[str, ...] = field(default=())

    @property
    def flag(self) -> str:
        """The option's main flag."""
        return (self.flags or ("--" + self.name.replace("_", "-"),))[0]

    @property
    def all_flags(self) -> tuple[str, ...]:
        """The flag and its aliases."""
        return self.flags or (self.flag,)

    @property
    def range_text(self) -> str:
        """The valid range as text, e.g. ``[1, 1200]``."""
        low = "-inf" if self.low == -math.inf else f"{self.low:g}"
        high = "inf" if self.high == math.inf else f"{self.high:g}"
        return f"{'(' if self.low_open else '['}{low}, {high}]"

    def check(self, value: Any, typed: str | None = None) -> float | int:
        """The value as a number in range, or a ValueError naming ``typed``.

        Parameters
        ----------
        value : object
            A number or its text.
        typed : str, optional
            What the user typed (default: the flag).

        Returns
        -------
        int or float

        Examples
        --------
        >>> LIMITS["dpi"].check("100")
        100
        >>> LIMITS["dpi"].check("100000")
        Traceback (most recent call last):
            ...
        ValueError: --dpi must be in [1, 1200], got 100000 (the command line's limit)
        """
        name = typed or label(self.flag, self.name)
        number = parse_number(name, value)
        shown = value if isinstance(value, str) else repr(value)
        if self.integer and number != int(number):
            raise ValueError(f"{name} must be a whole number, got {shown}")
        above = number > self.low if self.low_open else number >= self.low
        if not (above and number <= self.high):
            raise ValueError(f"{name} must be in {self.range_text}, got {shown}"
                             + (" (the command line's limit)" if number > self.high else ""))
        return int(number) if self.integer else number


LIMITS: dict[str, Limit] = {limit.name: limit for limit in (
    Limit("dpi", 150, "Pixels per inch of raster output.", integer=True, low=1, high=1200),
    Limit("width", None, "Figure width (default: the plot's own).", unit="in", low=0.0, high=100.0,
          low_open=True),
    Limit("fig_height", None, "Figure height (default: the plot's own).", unit="in", low=0.0, high=100.0,
          low_open=True),
    Limit("strides", 3, "Strides to show (the stride repeated, shifted by its length).", integer=True, low=1,
          high=50),
    Limit("frames_per_stride", 40, "Frames per stride.", integer=True, low=2, high=500),
    Limit("fps", 25.0, "Frames per second.", low=0.0, high=120.0, low_open=True),
    Limit("deflection_scale", 1.0, "Exaggerate the drawn ground deflection by this factor.", low=0.0,
          high=1000.0),
    Limit("max_points", 400, "Continuation steps per branch.", integer=True, low=2, high=MAX_FAMILY_POINTS),
    Limit("angle_from", 1.0, "First touchdown angle scanned.", unit="deg", low=0.0, high=90.0,
          flags=("--from",)),
    Limit("angle_to", 89.0, "Last touchdown angle scanned.", unit="deg", low=0.0, high=90.0, flags=("--to",)),
    Limit("step", 0.5, "Angle grid step (at most 100,000 angles are scanned).", unit="deg", low=0.0, high=90.0,
          low_open=True),
    Limit("start", None, "First value of the varied parameter.", flags=("--from",)),
    Limit("stop", None, "Last value of the varied parameter.", flags=("--to",)),
    Limit("processes", None, "Local worker processes without Dask (default: all cores).", integer=True, low=1,
          high=1024),
    Limit("workers", None, "Start a local Dask cluster with N worker processes.", integer=True, low=1, high=1024),
    Limit("zetas", None, "Each leg damping ratio of the passive check (the actuated check's integration stiffens "
          "with the damper: --zetas 1e6 ran for minutes).", low=0.0, high=2.0),
    Limit("chunk_size", 1024, "Points per chunk (the unit of work and of resume).", integer=True, low=1,
          high=10_000_000),
)}
#: most touchdown angles one `segslip stability` scans (--from, --to, --step)
MAX_SCANNED_ANGLES = 100_000
#: most entries of a comma-separated list option (--zetas, --ground-stiffness-ratios)
MAX_LIST_ENTRIES = 1000


def parse_number(name: str, value: Any) -> float:
    """A finite real number from a number or its text, or a ValueError naming ``name``.

    Parameters
    ----------
    name : str
        How errors name the value (a flag).
    value : str or float
        What was typed.

    Returns
    -------
    float

    Examples
    --------
    >>> parse_number("--speed", "1.5")
    1.5
    >>> parse_number("--speed", "fast")
    Traceback (most recent call last):
        ...
    ValueError: --speed must be a real number, got 'fast'
    """
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ValueError(f"{name} must be a real number, got {value!r}") from None
    return settings.real_number(name, value)


def _help(text: str, unit: str, range_text: str, default: Any, legs: Sequence[str] = settings.LEG_KINDS) -> str:
    parts = [text.rstrip(".") + (f" [{unit}]" if unit else "") + "."]
    if tuple(legs) != settings.LEG_KINDS:
        parts.append(f"Legs: {', '.join(legs)}.")
    parts.append(f"Valid: {range_text}.")
    if default is not None:
        parts.append(f"Default: {default:g}." if isinstance(default, float) else f"Default: {default}.")
    return " ".join(parts)


def _metavar(setting: settings.Setting) -> str:
    return "[" + "|".join(setting.choices) + "]" if setting.kind == "choice" else "FLOAT"


def setting_option(name: str, default_text: Any = None, help_text: str | None = None) -> Any:
    """The typer option of the model's setting ``name`` (read as text, converted by
    ``given_values``): flag and aliases, metavar, and help with unit, range and default.

    Parameters
    ----------
    name : str
        A key of ``segslip.model.options.SETTINGS``.
    default_text : object, optional
        The default the help shows when the command's differs from the setting's.
    help_text : str, optional
        The command's own description of the setting (default: the setting's help).

    Returns
    -------
    typing.Annotated
        ``Optional[str]`` annotated with its ``typer.Option``.

    Examples
    --------
    >>> option = setting_option("damping_ratio").__metadata__[0]
    >>> option.default, option.param_decls, option.metavar
    ('--damping-ratio', ('--zeta',), 'FLOAT')
    """
    setting = settings.SETTINGS[name]
    default = setting.default if default_text is None else default_text
    shown = _help(help_text or setting.help, setting.unit, setting.range_text, default, setting.legs)
    if setting.kind == "bool":  # a switch: --name / --no-name, None when neither is typed
        off = "--no-" + setting.flag[2:]
        return Annotated[Optional[bool], typer.Option(f"{setting.flag}/{off}", help=shown, show_default=False)]
    return Annotated[Optional[str], typer.Option(setting.flag, *setting.aliases, metavar=_metavar(setting),
                                                 help=shown, show_default=False)]


def limit_option(name: str) -> Any:
    """The typer option of the command-line number ``LIMITS[name]`` (read as text).

    Parameters
    ----------
    name : str
        A key of ``LIMITS``.

    Returns
    -------
    typing.Annotated

    Examples
    --------
    >>> limit_option("angle_from").__metadata__[0].default
    '--from'
    """
    limit = LIMITS[name]
    return Annotated[Optional[str], typer.Option(*limit.all_flags, metavar="INTEGER" if limit.integer else "FLOAT",
                                                 help=_help(limit.help, limit.unit, limit.range_text, limit.default),
                                                 show_default=False)]


def _flags_of(name: str) -> tuple[str, ...]:
    if name in settings.SETTINGS:
        setting = settings.SETTINGS[name]
        return (setting.flag, *setting.aliases)
    return LIMITS[name].all_flags


@dataclass(frozen=True)
class Given:
    """The settings and numbers a command was given, converted and validated.

    Parameters
    ----------
    values : dict
        Name -> value of every option the user typed (settings of ``segslip.model.options``
        and ``LIMITS``); a name that was not typed is absent.
    typed : dict
        Name -> how errors name it (the flag typed, see ``label``).
    """

    values: dict
    typed: dict

    def robot(self):
        """The robot of ``--mass --leg-length --leg-stiffness [--gravity]``, or None
        (``segslip.model.units.robot_from_settings``).

        Returns
        -------
        segslip.Robot or None

        Examples
        --------
        >>> Given({"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0}, {}).robot().relative_stiffness
        20.0
        """
        from ..model.units import robot_from_settings

        return robot_from_settings(self.values, self.typed, needs=ROBOT_NEEDS)

    def model_values(self) -> dict:
        """The values in the model's units: ``--speed-mps``/``--height-m`` converted to
        speed and height (once), the stiffness r = k l0/(m g) from the robot, the robot's
        own settings left out (``segslip.model.units.model_values``).

        Returns
        -------
        dict

        Examples
        --------
        >>> given = Given({"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0, "height_m": 0.525}, {})
        >>> given.model_values()
        {'height': 1.05, 'stiffness': 20.0}
        """
        from ..model.units import model_values

        return model_values(self.values, self.robot(), self.typed, needs=ROBOT_NEEDS)

    def get(self, name: str) -> Any:
        """The value given for ``name``, else its declared default.

        Parameters
        ----------
        name : str
            A setting of ``segslip.model.options`` or a key of ``LIMITS``.

        Returns
        -------
        object

        Examples
        --------
        >>> Given({"speed": 2.0}, {}).get("height")
        1.05
        """
        if name in self.values:
            return self.values[name]
        return settings.SETTINGS[name].default if name in settings.SETTINGS else LIMITS[name].default

    def model_value(self, name: str) -> Any:
        """Like ``get``, in the model's units (``model_values``): ``speed`` is the one
        given by ``--speed`` or ``--speed-mps``, else its default.

        Examples
        --------
        >>> Given({"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0, "height_m": 0.525}, {}).model_value(
        ...     "height")
        1.05
        """
        values = self.model_values()
        return values[name] if name in values else Given({}, {}).get(name)

    def si_output(self, data: Mapping[str, Any], leg=None) -> dict:
        """``data`` with, when a robot is given, its SI companions
        (``segslip.model.units.si_companions``) and the leg's design in SI
        (``design_in_si``) after it; ``data`` as it is without a robot.

        Parameters
        ----------
        data : mapping
            Dimensionless result keys (a stride's, a fixed point's).
        leg : optional
            The leg, for its design in SI.

        Returns
        -------
        dict
        """
        robot = self.robot()
        if robot is None:
            return dict(data)
        from ..model.units import design_in_si, si_companions

        out = {**data, **robot.si_record()}
        out.update(si_companions(robot, data))
        if leg is not None:
            out.update(design_in_si(robot, leg))
        return out

    def leg(self):
        """The leg (``segslip.model.build_leg``, defaults filled in).

        Returns
        -------
        StraightLeg or LinearKneeLeg or RotationalKneeLeg
        """
        from ..model import build_leg

        return build_leg(self._settings(LEG, self.model_values()), typed=self.typed)

    def ground(self):
        """The ground (``segslip.model.build_ground``, defaults filled in).

        Returns
        -------
        Ground
        """
        from ..model import build_ground

        return build_ground(self._settings(GROUND), typed=self.typed)

    def gait(self, solved: Sequence[str] = ()) -> dict:
        """The gait keywords with the documented defaults filled in for what is not given.

        See ``fill_gait``; ``solved`` names gait parameters the command supplies itself
        (the varied parameter of a family).
        """
        values = self.model_values()
        return fill_gait({k: values[k] for k in GAIT if k in values}, solved)

    def _settings(self, names: Sequence[str], values: Mapping[str, Any] | None = None) -> dict:
        values = self.values if values is None else values
        return {name: values[name] for name in names if name in values}


def fill_gait(given: Mapping[str, float], solved: Sequence[str] = ()) -> dict:
    """Gait keywords (``speed``, ``height``, ``touchdown_angle``, ``energy``) with the
    documented defaults (``segslip.model.options.DEFAULT_GAIT``) filled in for what is
    not given, so that the request names one gait (docs/model.md "Return map and fixed
    points"):

    * without a touchdown angle, two of speed, height and energy are needed: the missing
      one of the default apex is added (the height first: ``--speed 2`` keeps height
      1.05, ``--height 50`` keeps speed 1.6, ``--energy 3`` keeps height 1.05);
    * with a touchdown angle, one of speed, height and energy is needed: when none is
      given, the energy of the default apex (speed^2/2 + height) is added.

    Over-specified requests are left as they are, for the library to refuse by name.

    Parameters
    ----------
    given : mapping
        The gait values the user gave.
    solved : sequence of str
        Gait parameters supplied otherwise (they count as given, and are not returned).

    Returns
    -------
    dict
        The gait keywords to pass on.

    Examples
    --------
    >>> fill_gait({"height": 50.0})
    {'height': 50.0, 'speed': 1.6}
    >>> fill_gait({"touchdown_angle": 26.0})
    {'touchdown_angle': 26.0, 'energy': 2.33}
    >>> fill_gait({})
    {'height': 1.05, 'speed': 1.6}
    """
    keywords = dict(given)
    present = set(keywords) | set(solved)
    apex = ("speed", "height", "energy")
    if "touchdown_angle" in present:
        if not present & set(apex):
            speed, height = settings.DEFAULT_GAIT["speed"], settings.DEFAULT_GAIT["height"]
            keywords["energy"] = round(0.5 * speed * speed + height, 12)
    else:
        for name in ("height", "speed"):
            if len(present & set(apex)) < 2 and name not in present:
                keywords[name] = settings.DEFAULT_GAIT[name]
                present.add(name)
    return {name: value for name, value in keywords.items() if name not in solved}


def given_values(raw: Mapping[str, Optional[str]]) -> Given:
    """Convert and validate what the user typed for settings and limits.

    Parameters
    ----------
    raw : mapping
        Name -> the text typed, or None when the option was not given.

    Returns
    -------
    Given

    Raises
    ------
    ValueError
        Naming the flag typed, the value and the valid range.

    Examples
    --------
    >>> given_values({"damping_ratio": "0.2", "speed": None}).values
    {'damping_ratio': 0.2}
    """
    values, typed = {}, {}
    for name, text in raw.items():
        if text is None:
            continue
        named = label(typed_flag(_flags_of(name)), name)
        typed[name] = named
        if name in settings.SETTINGS:
            setting = settings.SETTINGS[name]
            value = text if setting.kind in ("choice", "bool") else parse_number(named, text)
            values[name] = setting.check(value, named)
        else:
            values[name] = LIMITS[name].check(text, named)
    return Given(values, typed)


def with_options(*names: str, defaults: Mapping[str, Any] | None = None,
                 helps: Mapping[str, str] | None = None) -> Callable:
    """Give a command the options of ``names`` (settings of ``segslip.model.options``
    and ``LIMITS``); the command declares a ``given`` parameter and receives them as one
    validated ``Given``.

    Parameters
    ----------
    *names : str
        The settings and limits the command takes, in --help order.
    defaults : mapping, optional
        Name -> the default the command's help shows when it differs from the declared
        one (the command applies it).
    helps : mapping, optional
        Name -> the command's own description of a setting.

    Returns
    -------
    callable
        A decorator for the command function.

    Examples
    --------
    >>> @with_options("stiffness", "dpi")
    ... def command(given, as_json: bool = False):
    ...     return given.get("stiffness")
    >>> list(inspect.signature(command).parameters)
    ['stiffness', 'dpi', 'as_json']
    """
    shown, described = dict(defaults or {}), dict(helps or {})

    def decorate(command: Callable) -> Callable:
        own = inspect.signature(command, eval_str=True)
        kept = [parameter.replace(kind=inspect.Parameter.KEYWORD_ONLY)
                for key, parameter in own.parameters.items() if key != "given"]
        added = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=None,
                                   annotation=setting_option(name, shown.get(name), described.get(name))
                                   if name in settings.SETTINGS
                                   else limit_option(name))
                 for name in names]

        @functools.wraps(command)
        def wrapper(**arguments: Any) -> Any:
            given = given_values({name: arguments.pop(name) for name in names})
            return command(given=given, **arguments)

        parameters = [*added, *kept]
        wrapper.__signature__ = own.replace(parameters=parameters)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {parameter.name: parameter.annotation for parameter in parameters}
        del wrapper.__wrapped__  # typer must read the new signature, not the command's own
        return wrapper

    return decorate


def number_list(flag: str, text: str, setting: str, limit: str | None = None) -> list[float]:
    """A comma-separated list of numbers, each checked as the setting ``setting`` (and
    against ``LIMITS[limit]`` when given).

    An empty entry (``0.1,,0.2``) is an error, not a silent drop.

    Parameters
    ----------
    flag : str
        The option (named in errors).
    text : str
        What was typed.
    setting : str
        The setting of ``segslip.model.options`` each entry must satisfy.
    limit : str, optional
        A key of ``LIMITS``: the command line's own range for each entry.

    Returns
    -------
    list of float

    Examples
    --------
    >>> number_list("--zetas", "0.1,0.2", "damping_ratio")
    [0.1, 0.2]
    >>> number_list("--zetas", "0.1,,0.2", "damping_ratio")
    Traceback (most recent call last):
        ...
    ValueError: --zetas: entry 2 of '0.1,,0.2' is empty (give numbers separated by commas)
    """
    named = label(typed_flag((flag,)), flag.lstrip("-"))
    entries = text.split(",")
    if len(entries) > MAX_LIST_ENTRIES:
        raise ValueError(f"{named} lists {len(entries)} entries; the command line's limit is {MAX_LIST_ENTRIES}")
    values = []
    for position, entry in enumerate(entries, start=1):
        if not entry.strip():
            raise ValueError(f"{named}: entry {position} of {text!r} is empty (give numbers separated by commas)")
        number = parse_number(f"{named} entry {position}", entry.strip())
        value = settings.check(setting, number, f"{named} entry {position} ({setting})")
        if limit is not None:
            LIMITS[limit].check(value, f"{named} entry {position}")
        values.append(value)
    return values


def add_command(app: typer.Typer, name: str, command: Callable) -> None:
    """Register ``command`` on ``app`` as ``name``, its help being its docstring up to
    the form feed that starts the numpydoc sections (what ``--help`` and the docs'
    CLI page show).

    Parameters
    ----------
    app : typer.Typer
        The app or a subgroup.
    name : str
        The command's name.
    command : callable
        The command function.

    Examples
    --------
    >>> demo = typer.Typer()
    >>> def hello():
    ...     "Say hello.\f Parameters: none."
    >>> add_command(demo, "hello", hello)
    >>> demo.registered_commands[0].help
    'Say hello.'
    """
    summary = inspect.cleandoc((command.__doc__ or "").split("\f", 1)[0])
    app.command(name, help=summary)(command)


# ---------------------------------------------------------------- paths

def check_output_file(flag: str, path: str | Path, suffixes: Sequence[str]) -> Path:
    """A file to write: the right suffix, in an existing writable folder, not a folder
    and not a symbolic link (segslip never writes through a link).

    Parameters
    ----------
    flag : str
        The option (named in errors; the spelling typed is found).
    path : str or Path
        What was typed.
    suffixes : sequence of str
        Allowed suffixes, lower case with the dot.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        Naming the flag and what is wrong.
    """
    named = typed_flag((flag, "--output", "-o"))
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        choices = ", ".join(suffixes[:-1]) + " or " + suffixes[-1] if len(suffixes) > 1 else suffixes[0]
        raise ValueError(f"{named} {str(path)!r}: the file must end in {choices}")
    if path.is_symlink():
        raise ValueError(f"{named} {str(path)!r} is a symbolic link"
                         f"{'' if path.exists() else ' to nothing'}; give the file's own path")
    if path.is_dir():
        raise ValueError(f"{named} {str(path)!r} is a folder, not a file")
    _check_writable_folder(named, path)
    return path


def check_output_folder(flag: str, path: str | Path) -> Path:
    """A folder or store to write into: not a symbolic link, not a file, in a folder
    that exists and is writable.

    Parameters
    ----------
    flag : str
        The option (named in errors).
    path : str or Path
        What was typed.

    Returns
    -------
    Path
    """
    named = typed_flag((flag, "--output", "-o"))
    if not str(path).strip():  # Path("") is ".", the current folder: never what was meant
        raise ValueError(f"{named} is empty: give the path of a folder or store to write")
    path = Path(path)
    if path.is_symlink():
        raise ValueError(f"{named} {str(path)!r} is a symbolic link"
                         f"{'' if path.exists() else ' to nothing'}; give the folder's own path")
    if path.exists() and not path.is_dir():
        raise ValueError(f"{named} {str(path)!r} exists and is not a folder")
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{named} {str(path)!r} is not writable")
    if not path.exists():
        _check_writable_folder(named, path)
    return path


def _check_writable_folder(named: str, path: Path) -> None:
    parent = path.parent
    if not parent.exists():
        raise ValueError(f"{named} {str(path)!r}: folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise ValueError(f"{named} {str(path)!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"{named} {str(path)!r}: folder {str(parent)!r} is not writable")


def check_input_file(what: str, path: str | Path) -> Path:
    """A file to read: it exists and is a file.

    Parameters
    ----------
    what : str
        The argument's name (named in errors), e.g. ``SPEC.toml``.
    path : str or Path
        What was typed.

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.is_symlink() and not path.exists():
        raise ValueError(f"{what} {str(path)!r} is a symbolic link to nothing")
    if not path.exists():
        raise ValueError(f"{what} {str(path)!r} does not exist")
    if not path.is_file():
        raise ValueError(f"{what} {str(path)!r} is {'a folder' if path.is_dir() else 'not a file'}")
    if not os.access(path, os.R_OK):
        raise ValueError(f"{what} {str(path)!r} is not readable")
    return path


# ---------------------------------------------------------------- printing

def json_number(value: Any) -> Any:
    """``value``, with a non-finite float as None (JSON has no NaN).

    Parameters
    ----------
    value : object
        A value to print.

    Returns
    -------
    object

    Examples
    --------
    >>> json_number(float("nan")) is None, json_number(1.5)
    (True, 1.5)
    """
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(data: Mapping[str, Any]) -> None:
    """Print one JSON object (non-finite numbers as null).

    Parameters
    ----------
    data : mapping
        Flat key -> value.

    Examples
    --------
    >>> print_json({"eigenvalue": float("nan")})
    {
      "eigenvalue": null
    }
    """
    typer.echo(json.dumps({key: json_number(value) for key, value in data.items()}, indent=2, default=float))


def print_table(data: Mapping[str, Any]) -> None:
    """Print ``key  value`` lines, floats to 10 significant digits, None as ``-``.

    Parameters
    ----------
    data : mapping
        Flat key -> value.

    Examples
    --------
    >>> print_table({"status": "ok", "energy": 2.33, "reason": None})
    status  ok
    energy  2.33
    reason  -
    """
    width = max(len(key) for key in data)
    for key, value in data.items():
        shown = f"{value:.10g}" if isinstance(value, float) else ("-" if value is None else str(value))
        typer.echo(f"{key:<{width}}  {shown}")


JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]
