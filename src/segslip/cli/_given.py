"""What the user typed: the argument list of the running command, to name a flag in the
spelling typed, and the values of a command's declared options, converted and validated
into one ``Given``.

Every value is read as text and converted here, so an error names the flag the user
typed: ``--zeta -0.1`` gives ``--zeta: damping_ratio must be >= 0, got -0.1 (valid
range: [0, inf))``. ``with_options`` gives a command the options it names (declared in
``_options``) and hands it their values as one ``Given``.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import functools
import inspect
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence

from ..model import options as settings
from ._options import (GAIT, GROUND, LEG, LIMITS, MAX_LIST_ENTRIES, flags_of, label, limit_option, parse_number,
                       setting_option)

ROBOT_NEEDS = "the robot: --mass, --leg-length and --leg-stiffness"

# the argument list of the running command, to find which spelling of a flag was typed
_ARGV: contextvars.ContextVar[tuple[str, ...]] = contextvars.ContextVar("segslip_argv", default=())


@contextlib.contextmanager
def recorded(argv: Sequence[str]) -> Iterator[None]:
    """``argv`` as the running command's arguments for the block (``SegslipGroup.main``),
    for ``typed_flag`` and ``command_again`` to read."""
    token = _ARGV.set(tuple(argv))
    try:
        yield
    finally:
        _ARGV.reset(token)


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


def given_values(raw: Mapping[str, Optional[str]], own: Mapping[str, "settings.Setting"] | None = None) -> Given:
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
        named = label(typed_flag(flags_of(name)), name if name in settings.SETTINGS else LIMITS[name].keyword)
        typed[name] = named
        if name in settings.SETTINGS:
            setting = (own or {}).get(name) or settings.SETTINGS[name]
            value = text if setting.kind in ("choice", "bool") else parse_number(named, text)
            values[name] = setting.check(value, named)
        else:
            values[name] = LIMITS[name].check(text, named)
    return Given(values, typed)


def with_options(*names: str, defaults: Mapping[str, Any] | None = None,
                 helps: Mapping[str, str] | None = None,
                 ranges: Mapping[str, tuple[float, float]] | None = None) -> Callable:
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
    ranges : mapping, optional
        Name -> the open range (low, high) the command accepts when it differs from the
        declared one because the function it calls takes more (``segslip stride``'s
        touchdown angle: ``segslip.stride`` takes the foot behind the hip, negative
        angles, which a fixed point's solved angle never is); the help and the check both
        show it.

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
    own = {name: dataclasses.replace(settings.SETTINGS[name], low=float(low), high=float(high), low_open=True,
                                     high_open=True) for name, (low, high) in (ranges or {}).items()}

    def decorate(command: Callable) -> Callable:
        signature = inspect.signature(command, eval_str=True)
        kept = [parameter.replace(kind=inspect.Parameter.KEYWORD_ONLY)
                for key, parameter in signature.parameters.items() if key != "given"]
        added = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=None,
                                   annotation=setting_option(name, shown.get(name), described.get(name),
                                                             own.get(name))
                                   if name in settings.SETTINGS
                                   else limit_option(name))
                 for name in names]

        @functools.wraps(command)
        def wrapper(**arguments: Any) -> Any:
            given = given_values({name: arguments.pop(name) for name in names}, own)
            return command(given=given, **arguments)

        parameters = [*added, *kept]
        wrapper.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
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

