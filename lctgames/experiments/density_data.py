"""Observations for a density–performance fit: (group size, performance) per trial.

:class:`DensityData` holds validated observations of one or more series (e.g. one per
selector); :func:`density_data` builds one from arrays, :func:`density_from_records` from
a sweep's JSON Lines records (:func:`lctgames.sweep.read_records`),
:func:`density_from_cells` from an in-memory sweep (``group_sweep``, ``goals_sweep``) and
:func:`read_density` from a sweep output or a CSV file of ``series,size,value`` rows.
Every error names the file, the line or record, and the field.  The fit of the law is
:mod:`lctgames.experiments.density`'s (which re-exports these names).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lctgames.core.io import csv_fields_unbounded, read_text_file, require_file
from lctgames.core.validation import LABEL_FORBIDDEN, MAX_MAGNITUDE
from lctgames.errors import LctInputError
from lctgames.sweep import canonical_json, read_records, records_table

__all__ = [
    "TASK_FIELDS",
    "DensityData",
    "density_data",
    "density_from_records",
    "density_from_cells",
    "read_density",
]

#: Default (size, value, series) fields of the records of the simulators' sweep tasks
#: (dotted: a task's result summary repeats ``agents`` and ``selector``).
TASK_FIELDS = {
    "forage": ("params.agents", "result.delivered", "params.selector"),
    "maze": ("params.agents", "result.goals", "params.selector"),
}


@dataclass(frozen=True, eq=False)
class DensityData:
    """(group size, performance) observations of one or more series, validated.

    Attributes
    ----------
    sizes, values : ndarray of float
        One entry per observation (a trial); sizes are positive and finite, values finite.
    series : ndarray of str
        The series of each observation (e.g. the selector).
    rows : tuple of str
        Where each observation came from (``"line 7"``, ``"record 3, trial 2"``,
        ``"row 5"``), for error messages.
    source : str
        The file (or ``"<data>"``).
    size_field, value_field, series_field : str or None
        The fields the observations were read from.
    notes : tuple of str
        Remarks from reading (e.g. sweep axes folded into the series names).
    """

    sizes: np.ndarray
    values: np.ndarray
    series: np.ndarray
    rows: tuple
    source: str = "<data>"
    size_field: str = "size"
    value_field: str = "value"
    series_field: str | None = None
    notes: tuple = ()

    def __len__(self) -> int:
        return len(self.sizes)

    @property
    def series_names(self) -> list[str]:
        """The series in order of first appearance."""
        return list(dict.fromkeys(self.series.tolist()))

    def select(self, name: str) -> DensityData:
        """The observations of one series."""
        keep = self.series == name
        if not keep.any():
            raise LctInputError(
                f"{self.source}: no series {name!r}; series: {', '.join(self.series_names)}"
            )
        rows = tuple(r for r, k in zip(self.rows, keep, strict=True) if k)
        return DensityData(
            self.sizes[keep], self.values[keep], self.series[keep], rows, self.source,
            self.size_field, self.value_field, self.series_field, self.notes,
        )  # fmt: skip

    def _where(self, i: int, field: str) -> str:
        return f"{self.source}, {self.rows[i]}, field '{field}'"


def density_data(
    sizes,
    values,
    series=None,
    *,
    source: str = "<data>",
    rows: Sequence[str] | None = None,
    size_field: str = "size",
    value_field: str = "value",
    series_field: str | None = None,
    notes: Sequence[str] = (),
) -> DensityData:
    """Validate (size, value[, series]) observations into a :class:`DensityData`.

    Parameters
    ----------
    sizes, values : array-like of numbers
        Group size and performance of each observation (one trial each).
    series : array-like of str, optional
        Series of each observation; default: one series ``"all"``.
    source : str
        Named in error messages (the file the data came from).
    rows : sequence of str, optional
        Where each observation came from (``"line 7"``); default ``"row i"`` (0-based).
    size_field, value_field, series_field : str
        Field names used in error messages.
    notes : sequence of str

    Raises
    ------
    LctInputError
        Mismatched lengths, no observations, a size that is not a positive finite number,
        a value that is not a finite number, either beyond
        :data:`~lctgames.core.validation.MAX_MAGNITUDE` in magnitude, a series label with
        a control character; naming source, row and field.
    """
    size_list = _as_list(sizes, size_field, source)
    value_list = _as_list(values, value_field, source)
    n = len(size_list)
    if len(value_list) != n:
        raise LctInputError(
            f"{source}: '{size_field}' and '{value_field}' differ in length "
            f"({n} vs {len(value_list)})"
        )
    if series is None:
        series_list = ["all"] * n
    else:
        series_list = [str(x) for x in _as_list(series, series_field or "series", source)]
        if len(series_list) != n:
            raise LctInputError(
                f"{source}: '{series_field or 'series'}' has {len(series_list)} entries for "
                f"{n} observations"
            )
    if rows is None:
        rows = tuple(f"row {i}" for i in range(n))
    elif len(rows) != n:
        raise ValueError(f"rows has {len(rows)} entries for {n} observations")
    if n == 0:
        raise LctInputError(f"{source}: no observations")

    def where(i: int, f: str) -> str:
        return f"{source}, {rows[i]}, field '{f}'"

    for i, label in enumerate(series_list):
        if LABEL_FORBIDDEN.search(label):
            raise LctInputError(
                f"{where(i, series_field or 'series')}: a series name must not hold control "
                f"characters or line breaks, got {label[:60]!r}"
            )

    s = np.empty(n)
    v = np.empty(n)
    for i in range(n):
        s[i] = _number(size_list[i], where(i, size_field))
        if not (math.isfinite(s[i]) and s[i] > 0):
            raise LctInputError(
                f"{where(i, size_field)}: a group size must be a positive finite number, "
                f"got {size_list[i]!r}"
            )
        v[i] = _number(value_list[i], where(i, value_field))
        if not math.isfinite(v[i]):
            raise LctInputError(
                f"{where(i, value_field)}: performance must be a finite number, "
                f"got {value_list[i]!r}"
            )
    return DensityData(
        s, v, np.array(series_list, dtype=str), tuple(rows), source, size_field,
        value_field, series_field, tuple(notes),
    )  # fmt: skip


def _as_list(x, field: str, source: str) -> list:
    if isinstance(x, str | bytes) or not hasattr(x, "__len__"):
        raise LctInputError(f"{source}: '{field}' must be a sequence of values, got {x!r}")
    if isinstance(x, np.ndarray):
        if x.ndim != 1:
            raise LctInputError(f"{source}: '{field}' must be one-dimensional, got shape {x.shape}")
        return x.tolist()
    return list(x)


def _number(x, where: str) -> float:
    """A number of the data; NaN and infinity are the caller's to refuse, a magnitude
    beyond :data:`~lctgames.core.validation.MAX_MAGNITUDE` is refused here (its squares
    and sums would overflow the fit)."""
    if x is None:
        raise LctInputError(f"{where}: missing value (null: NaN or infinity in the run?)")
    number = isinstance(x, int | float | np.integer | np.floating) and not isinstance(x, bool)
    try:
        v = float(x) if number else float(str(x).strip())
    except ValueError:
        raise LctInputError(f"{where}: not a number: {x!r:.60}") from None
    except OverflowError:  # an integer beyond the float range
        v = math.inf
    if abs(v) > MAX_MAGNITUDE and not (math.isinf(v) and not isinstance(x, int | np.integer)):
        huge = isinstance(x, int) and x.bit_length() > 200  # repr() of such ints is limited
        shown = "an integer of over 60 digits" if huge else f"{x!r:.60}"
        raise LctInputError(
            f"{where}: must be at most {MAX_MAGNITUDE:g} in magnitude (larger values overflow "
            f"the fit; use other units), got {shown}"
        )
    return v


def _resolve_field(table: Mapping, name: str, source: str, what: str) -> str:
    if name in table:
        return name
    found = [k for k in (f"params.{name}", f"result.{name}") if k in table]
    if len(found) == 1:
        return found[0]
    if len(found) == 2:
        raise LctInputError(
            f"{source}: {what} field {name!r} is both 'params.{name}' and 'result.{name}'; "
            "give the dotted name"
        )
    known = ", ".join(k for k in table if k.startswith(("params.", "result.")))
    raise LctInputError(f"{source}: no {what} field {name!r} in the records; fields: {known}")


def density_from_records(
    records,
    *,
    size: str | None = None,
    value: str | None = None,
    series: str | Sequence[str] | None = None,
    source: str = "<records>",
) -> DensityData:
    """Observations from sweep records (:mod:`lctgames.sweep` JSON Lines output).

    A record's value may be a number or a list of numbers (one per trial, as the
    ``forage`` task's ``delivered`` and the ``maze`` task's ``goals``); each number is one
    observation.  Parameters other than the size and the series fields that vary across
    the records (a second grid axis such as ``minutes``) are folded into the series
    names (``"ei, minutes=5"``), so that different conditions are never pooled.

    Parameters
    ----------
    records : path or iterable of dict
        A sweep output file or its records.
    size, value : str, optional
        Fields: a name looked up as ``params.NAME`` or ``result.NAME``, or a dotted name.
        Defaults for the ``forage`` task: ``params.agents``, ``result.delivered``; for
        ``maze``: ``params.agents``, ``result.goals`` (:data:`TASK_FIELDS`); other tasks
        need them.
    series : str or list of str, optional
        Field(s) naming the series; default ``selector`` for ``forage`` and ``maze`` when
        the records have it, otherwise none (one series).  ``""`` or an empty list: one series.
    source : str
        Named in error messages (set to the file's path when ``records`` is a path).

    Raises
    ------
    LctInputError
        No records, records of several tasks, an unknown field, or a bad value
        (naming the record number, counted from 1, and the field).
    """
    if isinstance(records, str | os.PathLike):
        source = str(records)
        records = read_records(source)
    records = list(records)
    if not records:
        raise LctInputError(f"{source}: no records")
    table = records_table(records)
    tasks = sorted({str(t) for t in table.get("task", [None]) if t is not None})
    if len(tasks) > 1:
        raise LctInputError(f"{source}: records of several tasks ({', '.join(tasks)})")
    defaults = TASK_FIELDS.get(tasks[0] if tasks else "", (None, None, None))
    size_name, value_name = size or defaults[0], value or defaults[1]
    if size_name is None or value_name is None:  # an unknown task: no defaults
        task = tasks[0] if tasks else "unknown"
        raise LctInputError(
            f"{source}: task {task!r} has no default fields: name the size and the value fields"
        )
    size_key = _resolve_field(table, size_name, source, "size")
    value_key = _resolve_field(table, value_name, source, "value")
    if series is None:  # the default series field, when the sweep has it
        default = defaults[2]
        series = (
            [default]
            if default
            and (default in table or any(f"{p}.{default}" in table for p in ("params", "result")))
            else []
        )
    elif isinstance(series, str):
        series = [series] if series else []
    series_keys = [_resolve_field(table, f, source, "series") for f in series]
    used = {size_key, *series_keys}
    extra = []
    for key, col in table.items():
        if key.startswith("params.") and key not in used:
            if len({canonical_json(v) for v in col}) > 1:
                extra.append(key)
    sizes, values, labels, rows = [], [], [], []
    for k in range(len(records)):
        where = f"record {k + 1}"
        parts = [_label(table[key][k]) for key in series_keys]
        parts += [f"{key.removeprefix('params.')}={_label(table[key][k])}" for key in extra]
        label = ", ".join(parts) if parts else "all"
        v = table[value_key][k]
        if isinstance(v, list):
            if not v:
                raise LctInputError(f"{source}, {where}, field '{value_key}': no trials")
            for j, x in enumerate(v):
                sizes.append(table[size_key][k])
                values.append(x)
                labels.append(label)
                rows.append(f"{where}, trial {j + 1}")
        else:
            sizes.append(table[size_key][k])
            values.append(v)
            labels.append(label)
            rows.append(where)
    notes: tuple[str, ...] = ()
    if extra:
        names = ", ".join(k.removeprefix("params.") for k in extra)
        notes = (f"series split by {names} (varies across the records)",)
    return density_data(
        sizes, values, labels, source=source, rows=rows, size_field=size_key,
        value_field=value_key, series_field=",".join(series_keys) or None, notes=notes,
    )  # fmt: skip


def _label(x) -> str:
    return x if isinstance(x, str) else json.dumps(x)


def _read_csv(path: Path, size: str | None, value: str | None, series: str | None):
    """CSV rows; ``series`` None uses a ``series`` column when there is one, "" none."""
    size, value = size or "size", value or "value"
    text = read_text_file(path, "results file")
    with csv_fields_unbounded():
        try:
            return _csv_rows(path, csv.DictReader(io.StringIO(text, newline="")), size, value,
                             series)  # fmt: skip
        except csv.Error as exc:
            raise LctInputError(f"{path}: bad CSV: {exc}") from None


def _csv_rows(path: Path, reader: csv.DictReader, size: str, value: str, series: str | None):
    """The observations of a CSV file (a CSV parser: quoted cells may hold commas, line
    breaks and any Unicode line separator)."""
    header = reader.fieldnames or []
    if not header:
        raise LctInputError(f"{path}: empty file (expected a header row such as size,value)")
    for name in (size, value) + ((series,) if series else ()):
        if name not in header:
            raise LctInputError(f"{path}, line 1: no column {name!r}; columns: {', '.join(header)}")
    if series is None:
        series = "series" if "series" in header else ""
    sizes, values, labels, rows = [], [], [], []
    for row in reader:
        line = f"line {reader.line_num}"
        if None in row:
            raise LctInputError(f"{path}, {line}: more cells than columns in the header")
        for name in (size, value):
            if row.get(name) in (None, ""):
                raise LctInputError(f"{path}, {line}, field '{name}': empty cell")
        sizes.append(row[size])
        values.append(row[value])
        labels.append(row[series] if series else "all")
        rows.append(line)
    if not rows:
        raise LctInputError(f"{path}: no data rows under the header")
    return density_data(
        sizes, values, labels, source=str(path), rows=rows, size_field=size,
        value_field=value, series_field=series or None,
    )  # fmt: skip


def read_density(
    path: str | Path,
    *,
    size: str | None = None,
    value: str | None = None,
    series: str | Sequence[str] | None = None,
) -> DensityData:
    """Read (size, performance) observations from a sweep output or a CSV file.

    Parameters
    ----------
    path : str or Path
        ``.jsonl`` / ``.ndjson``: sweep records (see :func:`density_from_records` for the
        fields and their defaults).  ``.csv``: a header row and one row per trial, by
        default with columns ``size``, ``value`` and optionally ``series``.
    size, value, series : str, optional
        The fields (columns) to read.  For a CSV file ``series=""`` ignores a series
        column.

    Raises
    ------
    LctInputError
        A missing file, an unknown file type, or bad data (naming file, line or record,
        and field).
    """
    path = require_file(path, "results file")
    suffix = path.suffix.lower()
    if suffix in (".jsonl", ".ndjson"):
        return density_from_records(path, size=size, value=value, series=series)
    if suffix == ".csv":
        if not (series is None or isinstance(series, str)):
            raise LctInputError(f"{path}: a CSV file has one series column, got {series!r}")
        return _read_csv(path, size, value, series)
    raise LctInputError(
        f"{path}: unknown results type {suffix!r}: expected sweep records (.jsonl) or a "
        "CSV file (.csv)"
    )


def density_from_cells(cells: Mapping, value: str, *, source: str = "<sweep cells>") -> DensityData:
    """Observations from an in-memory sweep: ``{(size, series): summary}`` as returned by
    :func:`lctgames.experiments.foraging.group_sweep` and
    :func:`lctgames.experiments.maze.goals_sweep`,
    where ``summary[value]`` lists one number per trial (``"delivered"``, ``"goals"``).

    Raises
    ------
    LctInputError
        A cell without the field, a field that is not a list of numbers, or bad values
        (naming the cell and the trial).
    """
    sizes, values, series, rows = [], [], [], []
    for key, summary in cells.items():
        try:
            n, name = key
        except (TypeError, ValueError):
            raise LctInputError(
                f"{source}: cell keys must be (size, series), got {key!r}"
            ) from None
        if not isinstance(summary, Mapping) or value not in summary:
            raise LctInputError(f"{source}, cell {key!r}: no field '{value}'")
        trials = _as_list(summary[value], value, f"{source}, cell {key!r}")
        for j, v in enumerate(trials):
            sizes.append(n)
            values.append(v)
            series.append(str(name))
            rows.append(f"cell ({n}, {name}), trial {j + 1}")
    return density_data(
        sizes, values, series, source=source, rows=rows, size_field="size", value_field=value,
        series_field="series",
    )  # fmt: skip
