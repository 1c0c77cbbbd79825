"""The options the commands declare: the model's settings, built from
``segslip.model.options`` (the flag is the setting's name with dashes, old spellings stay
as aliases, the help text gives the unit, the valid range and the default), and the
command line's own numbers (dpi, figure size, strides, workers, ...), declared here once,
as ``LIMITS``.

This module imports only the standard library, typer and ``segslip.model.options``
(plain Python), so ``segslip --help`` starts quickly; the command modules import the
numerical library inside their command bodies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Annotated, Any, Optional, Sequence

import typer

from ..model import options as settings
from ..model.validate import MAX_FAMILY_POINTS

#: the settings of the leg, the ground and the gait, in the order --help lists them
LEG = tuple(s.name for s in settings.SETTINGS.values() if s.group == "leg")
GROUND = tuple(s.name for s in settings.SETTINGS.values() if s.group == "ground")
GAIT = ("speed", "height", "touchdown_angle", "energy")
#: the robot in SI (``--mass --leg-length --leg-stiffness --gravity``) and the gait in SI
#: (``--speed-mps --height-m``, with a robot only): docs/model.md "Units"
ROBOT = settings.ROBOT_SETTINGS
SI_GAIT = tuple(settings.SI_GAIT)
#: the touchdown angle of ``segslip stride`` when none is given [deg] (a stride needs one;
#: the fixed-point commands solve it instead)
STRIDE_TOUCHDOWN_ANGLE = 25.0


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
    python_name : str, optional
        The keyword of the Python call the value goes to, which errors name beside the
        flag when it is spelled otherwise (default: the name; another limit's name may
        take the keyword, as ``strides`` of ``animate`` does for ``robustness``).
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
    python_name: str | None = None

    @property
    def keyword(self) -> str:
        """The Python keyword errors name beside the flag."""
        return self.python_name or self.name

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
        name = typed or label(self.flag, self.keyword)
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
    Limit("mujoco_strides", 20, "Strides to run in MuJoCo from the fixed point's apex.", integer=True, low=1,
          high=1000, flags=("--strides",)),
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
    Limit("survive_strides", 50, "Strides the runner must complete after the step of the ground.", integer=True,
          low=1, high=10_000, flags=("--strides",), python_name="strides"),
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
    if setting.kind == "choice":
        return "[" + "|".join(setting.choices) + "]"
    return "INTEGER" if setting.integer else "FLOAT"


def setting_option(name: str, default_text: Any = None, help_text: str | None = None,
                   setting: settings.Setting | None = None) -> Any:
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
    setting : Setting, optional
        The command's own version of the declared setting (its range: ``with_options``'s
        ``ranges``).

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
    setting = setting or settings.SETTINGS[name]
    default = setting.default if default_text is None else default_text
    shown = _help(help_text or setting.help, setting.unit, setting.range_text, default, setting.legs)
    if setting.kind == "bool":  # a switch: --name / --no-name, None when neither is typed
        off = "--no-" + setting.flag[2:]
        return Annotated[Optional[bool], typer.Option(f"{setting.flag}/{off}", *setting.aliases, help=shown,
                                                      show_default=False)]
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


def flags_of(name: str) -> tuple[str, ...]:
    """The flag and aliases of a setting or of ``LIMITS[name]``, main flag first."""
    if name in settings.SETTINGS:
        setting = settings.SETTINGS[name]
        return (setting.flag, *setting.aliases)
    return LIMITS[name].all_flags


JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]
