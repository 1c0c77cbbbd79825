"""Tables of gait data (families, stability scans) with fixed columns, written as CSV or
JSON (docs/model.md "Return map and fixed points", "Stability")."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field

import numpy as np

# ---------------------------------------------------------------- tables

@dataclass(frozen=True)
class GaitTable:
    """Rows of gait data (families, stability scans) with fixed columns (docs/model.md
    "Return map and fixed points", "Stability").

    Attributes
    ----------
    columns : tuple of str
        The column names.
    rows : tuple of dict
        One dict per row, keyed by ``columns``.
    meta : dict
        What produced the table.

    Examples
    --------
    >>> table = GaitTable(("a", "b"), ({"a": 1.0, "b": None},))
    >>> len(table), table.column("b").tolist()
    (1, [nan])
    """

    columns: tuple[str, ...]
    rows: tuple[dict, ...]
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.rows)

    def to_rows(self) -> list[dict]:
        """The rows as a list of dicts.

        Returns
        -------
        list of dict
            Keys: ``columns``.
        """
        return [dict(row) for row in self.rows]

    def column(self, name: str) -> np.ndarray:
        """One column as a float array.

        Parameters
        ----------
        name : str
            One of ``columns``.

        Returns
        -------
        numpy.ndarray
            The values, None as NaN.
        """
        if name not in self.columns:
            raise ValueError(f"column must be one of {', '.join(self.columns)}; got {name!r}")
        return np.array([np.nan if row[name] is None else row[name] for row in self.rows], dtype=float)

    def where(self, column: str, value) -> list[dict]:
        """The rows whose ``column`` equals ``value``.

        Parameters
        ----------
        column : str
            A column name.
        value : object
            The value to match.

        Returns
        -------
        list of dict
        """
        return [dict(row) for row in self.rows if row.get(column) == value]

    @property
    def folds(self) -> list[dict]:
        """Located folds (two branches meet; the continuation parameter turns).

        Returns
        -------
        list of dict
        """
        return self.where("point", "fold")

    @property
    def period_doublings(self) -> list[dict]:
        """Located period-doubling points (eigenvalue -1).

        Returns
        -------
        list of dict
        """
        return self.where("point", "period_doubling")

    def to_csv(self, path) -> None:
        """Write the rows as CSV (empty cells for None); ``meta`` is not written.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.

        Returns
        -------
        None
        """
        with open(path, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(self.columns))
            writer.writeheader()
            for row in self.rows:
                writer.writerow({k: ("" if row[k] is None else row[k]) for k in self.columns})

    def to_dict(self) -> dict:
        """JSON-ready table.

        Returns
        -------
        dict
            ``columns``, ``rows``, ``meta``.
        """
        return {"columns": list(self.columns), "rows": self.to_rows(), "meta": self.meta}

    def to_json(self, path) -> None:
        """Write ``{"columns", "rows", "meta"}`` as JSON.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.

        Returns
        -------
        None
        """
        with open(path, "w") as handle:
            json.dump(_jsonable(self.to_dict()), handle, indent=1)


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
