"""Means and Student-t confidence intervals of a sweep's results, per grid cell.

A sweep (:mod:`lctgames.sweep`) writes one record per run: its ``params`` (the fixed
parameters and the grid point), its ``replicate`` index and seed, and the task's
``result``.  :func:`summarize_sweep` groups the records into *cells* (by default one per
grid point: records with equal values of every parameter that varies in the file; or by
the parameters named in ``by``, pooling over the others) and summarises each numeric
result field in each cell by its mean and a confidence interval.

**Unit of replication.**  Each field has one:

* a *per-run* field (a number, or a list that is not per trial, such as the learners'
  final mix per method) gives one observation per run: ``n`` is the number of runs in
  the cell (its replicates, times the grid points pooled when ``by`` leaves parameters
  out);
* a *per-trial* field (a list with one value per trial, such as the maze's ``goals``)
  gives one observation per trial.  The trials of a simulator run are independent
  simulations (the simulator contract, :mod:`lctgames.sim.contract`), so a cell pools the
  trials of all its runs: ``n`` is their total, each trial counting once whatever run it
  came from.

A list field is per trial when the task declares it so: the ``per_trial`` fields of its
registration (:func:`lctgames.sweep.register_task`), as the simulator tasks of
:mod:`lctgames.experiments` declare them.  For a task that declares nothing, or whose module
cannot
be imported, a list is per trial when its length equals the result's ``trials`` in every
record that has it.  Nested lists, and lists that are not per trial, are summarised
element by element (``episode_steps[0]``: the first episode, over trials;
``final_mix[1]``: the second method, over runs).  Booleans count as 0 and 1, so their
mean is a proportion.

**Interval.**  Student's t interval for the mean over the field's observations,
``mean ± t_{(1+c)/2, n-1} s / √n`` with the sample standard deviation ``s``
(:func:`lctgames.core.numeric.t_interval`), clipped to ``[0, 1]`` for a field of booleans
(whose mean is a proportion); with fewer than two observations there is no
interval (JSON null).  Pooling over grid points (``by``) treats the pooled observations as one
sample, so the interval then describes the mean of that mixture of settings.  Null
values (a NaN or infinity in a run's result is recorded as null) are left out of the
observations and counted as ``missing``, never averaged in; a record that lacks a field
altogether (another task's record) is not counted.  A value that is no number in a field
whose other records hold numbers (a string, a table) is left out of its cell and said in
:attr:`SweepSummary.notes`, field by field; the field stays summarised from the others.

By default every numeric result field and per-trial list is summarised, except the
fields that echo the run's configuration (``agents``, ``trials`` and ``seed``, which every
simulator summary repeats, and fields named like a parameter of the task or of the
records, such as the maze's ``steps``) and lists that are not per trial; name them in
``fields`` to have them too.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np

from lctgames.core.io import json_ready, read_json_file, require_file
from lctgames.core.numeric import t_interval
from lctgames.errors import LctInputError
from lctgames.sweep.records import manifest_path, read_records, records_table
from lctgames.sweep.registry import get_task

__all__ = ["FieldSummary", "CellSummary", "SweepSummary", "summarize_sweep"]

_RESULT = "result."
#: Record fields that say how a run was made, not what it found (``wall_time`` is a
#: measurement and may be named).
_NOT_RESULTS = ("params.", "seed", "replicate", "task", "finished")
#: Result fields of the simulator contract that repeat the configuration.
_ECHOES = ("agents", "trials", "seed")
_ABSENT = object()  # a record without the field (not the same as a null value)


@dataclass(frozen=True)
class FieldSummary:
    """One result field in one cell.

    Attributes
    ----------
    unit : str
        ``"run"`` (one observation per run) or ``"trial"`` (one per trial).
    count : int
        Observations used (``n``).
    missing : int
        Null observations left out (a whole null per-trial list counts its trials).
    mean, std : float
        Sample mean and standard deviation (``ddof=1``); NaN when undefined.
    ci_low, ci_high : float
        Student-t confidence interval for the mean; infinite with fewer than two
        observations.
    """

    unit: str
    count: int
    missing: int
    mean: float
    std: float
    ci_low: float
    ci_high: float

    def to_dict(self) -> dict:
        """Plain JSON (undefined values are null)."""
        return json_ready(
            {
                "unit": self.unit,
                "n": self.count,
                "missing": self.missing,
                "mean": self.mean,
                "std": self.std,
                "ci": [self.ci_low, self.ci_high],
            }
        )


@dataclass(frozen=True)
class CellSummary:
    """The records of one cell and their field summaries.

    Attributes
    ----------
    params : dict
        The grouping parameters' values (None where a record lacks the parameter).
    runs : int
        Records in the cell.
    fields : dict of str to FieldSummary
        In the order of :attr:`SweepSummary.fields`; a field that no record of the cell
        has is absent.
    """

    params: dict
    runs: int
    fields: dict

    def to_dict(self) -> dict:
        """Plain JSON."""
        return {
            "params": json_ready(self.params),
            "runs": self.runs,
            "fields": {k: v.to_dict() for k, v in self.fields.items()},
        }


@dataclass(frozen=True)
class SweepSummary:
    """A sweep's results summarised per cell (:func:`summarize_sweep`).

    Attributes
    ----------
    source : str
        The file (or ``"<records>"``).
    records : int
        Records read.
    tasks : tuple of str
    by : tuple of str
        The grouping parameters (``"task"`` is one when the records come from several
        tasks).
    fields : dict of str to str
        The summarised fields, element fields (``"x[0]"``) included, and their unit
        (``"run"`` or ``"trial"``).
    left_out : tuple of str
        Numeric fields not summarised by default (configuration echoes, the seed, lists
        that are not per trial).
    confidence : float
        Level of the intervals.
    cells : tuple of CellSummary
        Sorted by the grouping values (numbers in numeric order).
    notes : tuple of str
        One line per numeric field some records of which hold a value that is no number
        (left out of their cells): how many, and the first such record.
    """

    source: str
    records: int
    tasks: tuple
    by: tuple
    fields: dict
    left_out: tuple
    confidence: float
    cells: tuple
    notes: tuple = ()

    def to_dict(self) -> dict:
        """Plain JSON: the header, then one entry per cell."""
        return {
            "source": self.source,
            "records": self.records,
            "tasks": list(self.tasks),
            "by": list(self.by),
            "confidence": self.confidence,
            "interval": "Student t for the mean over each field's unit (run or trial)",
            "fields": dict(self.fields),
            "left_out": list(self.left_out),
            "notes": list(self.notes),
            "cells": [c.to_dict() for c in self.cells],
        }

    def table(self) -> str:
        """The summary as text: a header line, one row per cell and field, notes."""
        pct = f"{self.confidence * 100:g}%"
        nulls = any(f.missing for c in self.cells for f in c.fields.values())
        head = [*self.by, "runs", "field", "unit", "n", *(["null"] if nulls else [])]
        head += ["mean", f"{pct} CI"]
        b = len(self.by)
        right = {b, b + 3, len(head) - 2} | ({b + 4} if nulls else set())
        rows = []
        for cell in self.cells:
            first = [_show(cell.params[name]) for name in self.by] + [str(cell.runs)]
            for i, (name, f) in enumerate(cell.fields.items()):
                row = [*(first if i == 0 else [""] * len(first)), name, f.unit, str(f.count)]
                if nulls:
                    row.append(str(f.missing))
                ci = "-"
                if math.isfinite(f.ci_low):
                    ci = f"[{_num(f.ci_low)}, {_num(f.ci_high)}]"
                rows.append([*row, _num(f.mean), ci])
            if not cell.fields:
                rows.append([*first, "(no values)"] + [""] * (len(head) - len(first) - 1))
        width = [max(len(r[j]) for r in [head, *rows]) for j in range(len(head))]

        def line(r):
            cells = (
                c.rjust(w) if j in right else c.ljust(w)
                for j, (c, w) in enumerate(zip(r, width, strict=True))
            )
            return "  ".join(cells).rstrip()

        grouped = f"by {', '.join(self.by)}" if self.by else "all records pooled"
        out = [
            f"{self.source}: {_count(self.records, 'record')} of task "
            f"{', '.join(self.tasks)}, {_count(len(self.cells), 'cell')} ({grouped})",
            "",
            line(head),
            *(line(r) for r in rows),
            "",
            f"n: runs for a 'run' field, the trials of the cell's runs for a 'trial' field; "
            f"{pct} CI: Student t for the mean ('-' when n < 2)",
        ]
        if nulls:
            out.append("null: values recorded as null (NaN or infinite in the run), left out")
        if self.left_out:
            out.append(
                "not shown (configuration echoes, lists that are not per trial): "
                f"{', '.join(self.left_out)}; name them with --fields"
            )
        out += [f"note: {note}" for note in self.notes]
        return "\n".join(out)


# ---------------------------------------------------------------------------------------
# helpers


def _num(x: float) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    if 1e4 <= abs(x) < 1e7:
        return f"{x:.0f}"
    return f"{x:.4g}"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _show(v) -> str:
    return v if isinstance(v, str) else json.dumps(v)


def _is_number(v) -> bool:
    return isinstance(v, bool | int | float)


def _sort_key(values: Sequence) -> tuple:
    """Orders cells: numbers numerically, then strings, then other data, then None."""
    key = []
    for v in values:
        if v is None:
            key.append((3, 0.0, ""))
        elif _is_number(v):
            key.append((0, float(v), ""))
        elif isinstance(v, str):
            key.append((1, 0.0, v))
        else:
            key.append((2, 0.0, json.dumps(v, sort_keys=True)))
    return tuple(key)


def _as_array(v) -> np.ndarray | None:
    """A result value as a float array (None inside becomes NaN), or None when it is
    not numeric data (strings, tables, ragged lists)."""
    if isinstance(v, list):
        try:
            return np.array(v, dtype=float)
        except (TypeError, ValueError):
            return None
    return np.array(float(v)) if _is_number(v) else None


def _numeric(v) -> np.ndarray:
    """:func:`_as_array` of a value in a numeric column (:func:`_numeric_kinds`)."""
    a = _as_array(v)
    if a is None:
        raise AssertionError(f"a numeric column holds {v!r}")
    return a


def _task_info(task_name: str) -> tuple[tuple[str, ...] | None, set[str]]:
    """The task's ``per_trial`` declaration (None: none) and parameter names;
    nothing when the task is not available here (its records can still be summarised)."""
    try:
        task = get_task(task_name)
    except Exception:  # unknown, or its module fails to import here: use the length rule
        return None, set()
    return task.per_trial, set(task.defaults or ())


@overload
def _names(x: None, what: str) -> None: ...
@overload
def _names(x: str | Iterable[str], what: str) -> tuple[str, ...]: ...
def _names(x: str | Iterable[str] | None, what: str) -> tuple[str, ...] | None:
    if x is None:
        return None
    if isinstance(x, str):
        x = x.split(",") if x else []
    names = tuple(str(n).strip() for n in x)
    if any(not n for n in names):
        raise LctInputError(f"{what}: empty name in {','.join(names)!r}")
    return tuple(dict.fromkeys(names))


def _short(col: str) -> str:
    return col[len(_RESULT) :] if col.startswith(_RESULT) else col


def _element(name: str, index: tuple) -> str:
    return name if not index else f"{name}[{','.join(map(str, index))}]"


def _columns(records: list) -> dict[str, list]:
    """Flattened fields (:func:`lctgames.sweep.records_table`), with :data:`_ABSENT`
    where a record lacks a field (a null stays None)."""
    rows = [{k: v[0] for k, v in records_table([r]).items()} for r in records]
    names = dict.fromkeys(k for row in rows for k in row)
    return {k: [row.get(k, _ABSENT) for row in rows] for k in names}


def _numeric_kinds(table: dict) -> tuple[dict[str, str], dict[str, list[int]]]:
    """``"scalar"`` or ``"array"`` for each numeric result column (and ``wall_time``),
    and the records of each whose value is no number of that kind.

    A column is numeric when some record holds a number (then ``"scalar"``) or, if none
    does, a numeric list (``"array"``); a column of strings or tables is not.
    """
    kinds, odd = {}, {}
    for col, values in table.items():
        if col.startswith(_NOT_RESULTS) and not col.startswith(_RESULT):
            continue
        present = [(i, v) for i, v in enumerate(values) if v is not None and v is not _ABSENT]
        if any(_is_number(v) for _, v in present):
            kinds[col] = "scalar"
            bad = [i for i, v in present if not _is_number(v)]
        elif any(isinstance(v, list) and _as_array(v) is not None for _, v in present):
            kinds[col] = "array"
            bad = [i for i, v in present if not (isinstance(v, list) and _as_array(v) is not None)]
        else:
            continue
        if bad:
            odd[col] = bad
    return kinds, odd


def _left_out_values(table: dict, odd: dict[str, list[int]]) -> tuple[str, ...]:
    """Take the values that are no number out of their columns (as if the records lacked
    the field); one note per field."""
    notes = []
    for col, rows in odd.items():
        first = table[col][rows[0]]
        kind = "number" if any(_is_number(v) for v in table[col]) else "list of numbers"
        notes.append(
            f"{_short(col)}: {len(rows)} of {len(table[col])} records hold a value that is "
            f"no {kind}, left out (first: record {rows[0] + 1}, {json.dumps(first)[:40]})"
        )
        for i in rows:
            table[col][i] = _ABSENT
    return tuple(notes)


def _grid_axes(path) -> tuple[str, ...]:
    """The grid axes of the config in the sweep's manifest (none without a manifest)."""
    mpath = manifest_path(path)
    if not mpath.is_file():
        return ()
    try:
        grid = read_json_file(mpath, "sweep manifest")["config"]["grid"]
        return tuple(str(k) for k in grid)
    except (LctInputError, KeyError, TypeError) as exc:
        warnings.warn(
            f"{mpath}: no grid in this sweep manifest ({exc}); grouping by the parameters "
            "that vary",
            stacklevel=3,
        )
        return ()


def _cells(records: list, by, axes: tuple, source: str):
    """The grouping parameters and the record indices of each cell, in sorted order."""
    tasks = tuple(dict.fromkeys(str(r.get("task", "")) for r in records))
    params = list(dict.fromkeys(k for r in records for k in r["params"]))

    def value(rec, name):
        return rec.get("task") if name == "task" else rec["params"].get(name)

    names = _names(by, "by")
    if names is None:  # the grid axes, and any other parameter that varies
        names = tuple(
            n
            for n in dict.fromkeys([*(a for a in axes if a in params), *params])
            if n in axes or len({json.dumps(value(r, n), sort_keys=True) for r in records}) > 1
        )
        if len(tasks) > 1:
            names = ("task", *names)
    for n in names:
        if n not in params and n != "task":
            raise LctInputError(
                f"{source}: cannot group by {n!r}: no record has that parameter; "
                f"parameters: {', '.join(params) or 'none'}"
            )
    groups: dict[str, tuple[tuple, list[int]]] = {}
    for i, rec in enumerate(records):
        vals = tuple(value(rec, n) for n in names)
        groups.setdefault(json.dumps(vals, sort_keys=True), (vals, []))[1].append(i)
    return names, sorted(groups.values(), key=lambda g: _sort_key(g[0]))


# ---------------------------------------------------------------------------------------


def summarize_sweep(
    records: str | os.PathLike[str] | Iterable[dict],
    *,
    fields: str | Iterable[str] | None = None,
    by: str | Iterable[str] | None = None,
    confidence: float = 0.95,
) -> SweepSummary:
    """Means and Student-t confidence intervals of a sweep's result fields per grid cell.

    See the module notes for the unit of replication (runs, or the trials of a cell's
    runs pooled) and the interval.

    Parameters
    ----------
    records : path or iterable of dict
        A sweep's JSON Lines output (read with :func:`lctgames.sweep.read_records`) or
        its records.
    fields : str or iterable of str, optional
        Fields to summarise (comma-separated in a string): names in ``result``
        (``goals``; a table's name selects all its entries, ``method_share``), or
        ``wall_time``.  Default: every numeric field and per-trial list of the results
        except configuration echoes (see the module notes).
    by : str or iterable of str, optional
        Parameters to group by; the records of each combination of their values are
        pooled.  Default: one cell per grid point: the grid axes of the config in the
        sweep's manifest (``<out>.manifest.json``, when ``records`` is its output file),
        every other parameter that varies in the records, and ``task`` when the records
        come from several tasks.  ``()``: one cell.
    confidence : float
        Level of the intervals, in (0, 1).

    Returns
    -------
    SweepSummary

    Raises
    ------
    LctInputError
        A missing file or a line that is not a sweep record (naming the file and line),
        no records, a ``by`` name that no record has as a parameter, or a field that no
        record has or that is not numeric (naming the file and the field).

    Examples
    --------
    >>> recs = [{"params": {"n": 2}, "seed": s, "result": {"k": k}}
    ...         for s, k in enumerate([1.0, 2.0, 3.0])]
    >>> f = summarize_sweep(recs).cells[0].fields["k"]
    >>> f.unit, f.count, f.mean, round(f.ci_low, 3), round(f.ci_high, 3)
    ('run', 3, 2.0, -0.484, 4.484)
    """
    if not (isinstance(confidence, int | float) and 0 < confidence < 1):
        raise LctInputError(f"confidence must be a number in (0, 1), got {confidence!r}")
    axes: tuple[str, ...] = ()
    if isinstance(records, str | os.PathLike):
        source = str(records)
        records = read_records(require_file(records, "sweep output (JSON Lines)"))
        axes = _grid_axes(source) if by is None else ()
    else:
        source = "<records>"
        records = list(records)
    if not records:
        raise LctInputError(f"{source}: no sweep records")
    by_names, groups = _cells(records, by, axes, source)
    tasks = tuple(dict.fromkeys(str(r.get("task", "")) for r in records))
    info = {t: _task_info(t) for t in tasks}
    table = _columns(records)
    kinds, odd = _numeric_kinds(table)
    notes = _left_out_values(table, odd)

    def trials_of(i):
        res = records[i].get("result")
        t = res.get("trials") if isinstance(res, dict) else None
        return t if isinstance(t, int) and not isinstance(t, bool) else None

    def per_trial(col) -> bool:
        if kinds.get(col) != "array" or not col.startswith(_RESULT):
            return False
        for i, v in enumerate(table[col]):
            if v is None or v is _ABSENT:
                continue
            declared = info[str(records[i].get("task", ""))][0]
            if declared is not None:
                if _short(col) not in declared:
                    return False
            elif len(v) != trials_of(i):
                return False
        return True

    unit = {col: "trial" if per_trial(col) else "run" for col in kinds}
    chosen, left_out = _choose(fields, table, kinds, unit, records, info, source)

    # Fields of booleans (every value True/False, or lists of them) are 0/1: their
    # interval is clipped to [0, 1]; other fields have no known bounds.
    boolean = {col for col in chosen if _all_bool(table[col])}
    # Element fields ("x[0]") in column order, then each cell's observations.
    elements: dict[str, tuple[str, str]] = {}  # element -> (column, unit)
    for col in chosen:
        shapes = {_numeric(v).shape for v in table[col] if v is not None and v is not _ABSENT}
        for shape in sorted(shapes, key=len) or [()]:
            for index in np.ndindex(shape[1:] if unit[col] == "trial" else shape):
                elements.setdefault(_element(_short(col), index), (col, unit[col]))
    cells = []
    for vals, idx in groups:
        parts: dict[str, list] = {}  # element -> arrays of observations
        nulls: dict[str, int] = {}  # column -> observations of its runs with a null
        for col in chosen:
            for i in idx:
                v = table[col][i]
                if v is _ABSENT:
                    continue
                nulls.setdefault(col, 0)
                if v is None:  # a whole null list: its trials (if known) are missing
                    nulls[col] += (trials_of(i) or 1) if unit[col] == "trial" else 1
                    continue
                a = _numeric(v)
                a = a if unit[col] == "trial" else a[None]
                for index in np.ndindex(a.shape[1:]):
                    name = _element(_short(col), index)
                    parts.setdefault(name, []).append(a[(slice(None), *index)])
        summaries = {}
        for name, (col, u) in elements.items():
            if col not in nulls:
                continue  # no record of the cell has the field
            x = np.concatenate(parts.get(name) or [np.empty(0)])
            ok = np.isfinite(x)
            missing = int((~ok).sum()) + nulls.get(col, 0)
            bounds = (0.0, 1.0) if col in boolean else (None, None)
            summaries[name] = _field_summary(u, x[ok], missing, confidence, bounds)
        cells.append(CellSummary(dict(zip(by_names, vals, strict=True)), len(idx), summaries))
    return SweepSummary(
        source, len(records), tasks, tuple(by_names), {k: u for k, (_, u) in elements.items()},
        tuple(left_out), float(confidence), tuple(cells), notes,
    )  # fmt: skip


def _all_bool(values) -> bool:
    """Whether every present value of a column is a boolean or a (nested) list of them."""

    def ok(v) -> bool:
        if isinstance(v, list):
            return all(ok(e) for e in v)
        return isinstance(v, bool)

    present = [v for v in values if v is not None and v is not _ABSENT]
    return bool(present) and all(ok(v) for v in present)


def _field_summary(
    unit: str,
    x: np.ndarray,
    missing: int,
    confidence: float,
    bounds: tuple[float | None, float | None] = (None, None),
) -> FieldSummary:
    """Mean, standard deviation and Student-t interval of the observations ``x``, clipped
    to the field's known ``bounds``; no interval (``-inf, inf``) and no deviation (NaN)
    from fewer than two."""
    n = x.size
    mean = float(x.mean()) if n else math.nan
    if n < 2:
        return FieldSummary(unit, n, missing, mean, math.nan, -math.inf, math.inf)
    std = float(x.std(ddof=1))
    low, high = t_interval(mean, std, n, confidence, bounds)
    return FieldSummary(unit, n, missing, mean, std, float(low), float(high))


def _choose(fields, table, kinds, unit, records, info, source) -> tuple[list, list]:
    """The columns to summarise and the numeric ones left out by default."""
    if fields is None:
        echoes = {*_ECHOES, *(k for r in records for k in r["params"])}
        for _, params in info.values():
            echoes |= params
        chosen, left_out = [], []
        for col in kinds:
            if not col.startswith(_RESULT):
                continue
            if _short(col) not in echoes and (kinds[col] == "scalar" or unit[col] == "trial"):
                chosen.append(col)
            else:
                left_out.append(_short(col))
        if not chosen:
            raise LctInputError(
                f"{source}: no numeric result fields to summarise"
                + (f" (only {', '.join(left_out)}; name them with fields)" if left_out else "")
            )
        return chosen, sorted(left_out)
    chosen = []
    for name in _names(fields, "fields"):
        cols = [
            c
            for c in table
            if (c.startswith(_RESULT) or not c.startswith(_NOT_RESULTS))
            and (_short(c) == name or _short(c).startswith(name + "."))
        ]
        if not cols:
            known = sorted({_short(c).split(".")[0] for c in kinds})
            raise LctInputError(
                f"{source}: unknown field {name!r}; numeric fields: {', '.join(known) or 'none'}"
            )
        bad = [c for c in cols if c not in kinds]
        if bad:
            example = next((v for v in table[bad[0]] if v is not None and v is not _ABSENT), None)
            what = "only null values" if example is None else f"e.g. {json.dumps(example)[:60]}"
            raise LctInputError(f"{source}: field {_short(bad[0])!r} is not numeric ({what})")
        chosen += [c for c in cols if c not in chosen]
    return chosen, []
