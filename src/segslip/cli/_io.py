"""What a command reads and writes: the paths it is given, checked before anything is
computed (one line naming the flag when one is wrong), and its results printed as a
table or as one JSON object.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import typer

from ._given import typed_flag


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
