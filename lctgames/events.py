"""Conflict-event data: one row per conflict of one robot.

Columns (CSV header names; JSON Lines objects use the same keys):

=================  ========  ===============================================================
column             required  meaning
=================  ========  ===============================================================
``trial``          yes       trial (run) identifier
``robot``          yes       robot identifier, unique within a trial
``start``          yes       time the conflict started, ``c_ij`` (>= 0)
``resolved``       yes       time it was resolved, ``t_ij`` (>= ``start``)
``method``         yes       coordination method used
``cost``           yes       non-time resources spent coordinating, ``C^c_ij`` (>= 0)
``opponent``       no        the other robot in the conflict (a robot of the same trial)
``opponent_method`` no       the method the opponent used
``horizon``        no        trial end time ``T`` (the same for every row of a trial)
``state``          no        the robot's state at the conflict (multi-state learning)
``group_size``     no        number of robots in the trial
=================  ========  ===============================================================

Empty optional cells mean "unknown".  From the rows, :func:`intervals` derives the active
interval ``I^a = resolved - start`` and the passive interval ``I^p = next start -
resolved``; the last conflict of a robot runs to the horizon when it is known and is
*censored* (kept out of EI, and counted) when it is not (thesis ch. 3; docs/pipeline.md).

Consistency rules (checked when a log is built, with the file, line and field of the
first violation):

- within one (trial, robot) conflicts do not overlap: the next conflict starts at or after
  this one is resolved;
- ``horizon`` and ``group_size`` are constant within a trial, and every conflict is
  resolved by the horizon;
- an ``opponent`` is a robot with rows of its own in the same trial, never the robot
  itself;
- **both rows of one conflict agree**: when robot ``a``'s row names ``b`` as opponent and
  ``b``'s row names ``a``, and their intervals overlap (share some time, or start at the
  same instant), they describe the same conflict, so ``a``'s ``opponent_method`` must be
  ``b``'s ``method`` and vice versa (a contradiction would put the conflict in two
  different joint cells);
- ``group_size`` is *at least* the number of robots with rows in the trial.  Not equal:
  a robot that never met a conflict in a trial has no row, so the robots seen are only a
  lower bound on the group (the foraging simulator writes the full group size).

:func:`with_horizon` applies a task horizon given from outside (the CLI's ``--horizon``)
exactly like a horizon column: it closes every robot's last passive interval and is
refused if a conflict is resolved after it.

Reading large logs
------------------
:func:`read_events` parses with pyarrow's CSV and JSON readers, streamed in blocks, and
keeps identifiers as integer codes (pyarrow's dictionary encoding), so no
Python object is made per row or per cell; validation is vectorized over those codes.
If pyarrow cannot read the file, or anything in it is invalid, the file is read again by
the reference reader (:mod:`csv` / :mod:`json`, one row at a time into column arrays),
which defines what is valid and names the file, line and field of the first problem.  So
the fast path never accepts what the reference rejects, and every message is as precise
as before.

Measured on a 10⁶-row CSV log (58 MB, 10 robots x 100 trials, both rows of every
conflict), parse into columns only, best of 3 in one process, on 2 shared cores under
load (``python analysis/bench_events.py --readers``; seconds)::

    csv.reader pass (the baseline)                 1.60
    pyarrow.csv.read_csv, string columns           0.77
    pyarrow.csv.read_csv, dictionary columns       1.03
    pyarrow.csv.open_csv, 1 MB blocks + codes      1.29   (used here: bounded memory)
    pandas.read_csv, C engine                      1.06   (pyarrow engine 1.61)
    numpy.loadtxt, structured dtype                2.01
    numpy.genfromtxt, structured dtype            17.25

pandas is no faster and puts a DataFrame layer (and a dependency) over the same kind of
parser; numpy's readers are slower, hold identifiers as fixed-width unicode (40 bytes a
cell here) and need every column's type and width in advance.  pyarrow's streaming
reader gives integer codes for the identifiers directly and keeps memory bounded (its
whole-table reader is faster but holds all the file's strings at once).  The full read +
validation (all checks above) + game is 1.7x (rows in time order) to 1.9x (shuffled
rows) the csv.reader pass, at 330 MB peak RSS of the process (before: 21x, 1.3 GB).
"""

from __future__ import annotations

import csv
import io
import json
import math
from array import array
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import EventDataError, LctInputError
from lctgames.validation import MAX_MAGNITUDE, POSITIVE

__all__ = [
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "EVENT_SUFFIXES",
    "EventLog",
    "Intervals",
    "read_events",
    "write_events",
    "intervals",
    "with_horizon",
    "reciprocal_pairs",
    "contradictions",
]

REQUIRED_COLUMNS = ("trial", "robot", "start", "resolved", "method", "cost")
OPTIONAL_COLUMNS = ("opponent", "opponent_method", "horizon", "state", "group_size")
ALL_COLUMNS = REQUIRED_COLUMNS + OPTIONAL_COLUMNS
EVENT_SUFFIXES = (".csv", ".jsonl", ".ndjson")
_STRING = ("trial", "robot", "method", "opponent", "opponent_method", "state")
_NUMERIC = ("start", "resolved", "cost", "horizon", "group_size")
_JSONL = (".jsonl", ".ndjson")
_BOM = b"\xef\xbb\xbf"


# ---------------------------------------------------------------------------------------
# Columns


def _normalise(codes: np.ndarray, labels) -> tuple[np.ndarray, np.ndarray]:
    """Codes into sorted unique string labels (so code order is string order)."""
    labels = np.asarray([str(v) for v in labels] if not _is_str_array(labels) else labels)
    if labels.size == 0:
        return np.zeros(len(codes), dtype=np.int32), np.array([""])
    uniq, remap = np.unique(labels, return_inverse=True)
    codes = remap.astype(np.int32)[codes] if len(codes) else np.zeros(0, dtype=np.int32)
    return codes, uniq


def _compact(codes: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop labels no row uses (a subset of rows keeps its parent's labels otherwise)."""
    if len(codes) == 0:
        return codes, labels[labels == ""] if (labels == "").any() else np.array([""])
    used = np.bincount(codes, minlength=len(labels)) > 0
    if used.all():
        return codes, labels
    table = (np.cumsum(used) - 1).astype(np.int32)
    return table[codes], labels[used]


def _is_str_array(x) -> bool:
    return isinstance(x, np.ndarray) and x.dtype.kind == "U"


def _categorical(values: Any, name: str, n: int, source: str) -> tuple[np.ndarray, np.ndarray]:
    """``(codes, labels)`` of a string column given as a sequence ("" = unknown)."""
    if values is None:
        return np.zeros(n, dtype=np.int32), np.array([""])
    arr = values if isinstance(values, np.ndarray) else None
    if arr is None or arr.dtype.kind == "O":
        arr = np.array(["" if v is None else str(v) for v in values], dtype=str)
    arr = arr.reshape(-1)
    if arr.shape[0] != n:
        raise EventDataError(f"column has {arr.shape[0]} values, expected {n}", source, None, name)
    if n == 0:
        return np.zeros(0, dtype=np.int32), np.array([""])
    labels, codes = np.unique(arr, return_inverse=True)  # numbers: their str() below
    return _normalise(codes.reshape(-1), labels)


def _float_column(values: Any, name: str, n: int, source: str) -> np.ndarray:
    if values is None:
        return np.full(n, np.nan)
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        for i, v in enumerate(values):  # name the offending entry
            try:
                float(v)
            except (TypeError, ValueError):
                raise EventDataError(f"not a number: {v!r}", source, i, name) from None
        raise
    if arr.shape[0] != n:
        raise EventDataError(f"column has {arr.shape[0]} values, expected {n}", source, None, name)
    return arr


def _stable_order(key: np.ndarray, by: np.ndarray | None = None) -> np.ndarray:
    """Indices sorting by integer ``key``, ties kept in the order ``by`` (or row order).

    Keys with fewer than 2^16 distinct values are sorted as ``uint16`` (numpy's radix sort).
    """
    idx = np.arange(len(key)) if by is None else by
    k = key[idx]
    if len(k) and k.min() >= 0 and k.max() < 2**16:
        k = k.astype(np.uint16)
    return idx[np.argsort(k, kind="stable")]


_REF = "\x00"  # where another row's line goes in a validation message
_MAX_GROUP = 2**31 - 1  # robots in a trial (stored as integers)


class _Invalid(Exception):
    """A validation failure at a row index (turned into an :class:`EventDataError`)."""

    def __init__(self, message: str, index: int | None, field: str | None, refs=()):
        super().__init__(message)
        self.message, self.index, self.field, self.refs = message, index, field, tuple(refs)


#: One column of an event log as given: one value per row.
Column = Sequence[Any] | np.ndarray


class EventLog:
    """A validated table of conflict events (column arrays, one row per conflict).

    Identifier columns are held as integer codes into sorted labels (:meth:`codes`);
    reading them as attributes (``log.method``) gives numpy string arrays.

    Parameters
    ----------
    trial, robot, method : array_like of str
        Required identifier columns.
    start, resolved, cost : array_like of float
        Required numeric columns.
    opponent, opponent_method, state : array_like of str, optional
        ``""`` marks an unknown entry.
    horizon : array_like of float, optional
        Trial end time; NaN marks unknown (in files: an empty cell).
    group_size : array_like of int, optional
        0 or NaN marks unknown.
    source : str
        Where the data came from, for error messages.
    lines : array_like of int, optional
        File line number of each row (for error messages); default: row indices.

    Raises
    ------
    EventDataError
        On any invalid value or inconsistency (see the module docstring); the message
        names the source, the row (line) and the field.
    """

    __slots__ = (
        "_codes",
        "_labels",
        "_nums",
        "_text",
        "source",
        "_lines",
        "_line_finder",
        "_methods",
        "_order",
        "_intervals",
    )
    # (set by _setup and by the validation, which sorts the rows and derives intervals)
    _codes: dict[str, np.ndarray]
    _labels: dict[str, np.ndarray]
    _nums: dict[str, np.ndarray]
    _text: dict[str, np.ndarray]
    source: str
    _lines: np.ndarray | None
    _line_finder: Callable[[], ArrayLike] | None
    _methods: tuple[str, ...]
    _order: np.ndarray
    _intervals: Intervals | None

    def __init__(
        self,
        *,
        trial: Column,
        robot: Column,
        start: Column,
        resolved: Column,
        method: Column,
        cost: Column,
        opponent: Column | None = None,
        opponent_method: Column | None = None,
        horizon: Column | None = None,
        state: Column | None = None,
        group_size: Column | None = None,
        source: str = "<events>",
        lines: Column | None = None,
    ) -> None:
        n = len(trial)
        given = dict(
            trial=trial,
            robot=robot,
            method=method,
            opponent=opponent,
            opponent_method=opponent_method,
            state=state,
        )
        cats = {name: _categorical(given[name], name, n, source) for name in _STRING}
        nums = {
            name: _float_column(values, name, n, source)
            for name, values in (
                ("start", start),
                ("resolved", resolved),
                ("cost", cost),
                ("horizon", horizon),
                ("group_size", group_size),
            )
        }
        self._setup(cats, nums, source, lines, None)

    @classmethod
    def _from_parts(cls, cats, nums, source, lines=None, line_finder=None) -> EventLog:
        """A log from encoded columns (the readers' path; validates)."""
        self = object.__new__(cls)
        self._setup(cats, nums, source, lines, line_finder)
        return self

    def _setup(self, cats, nums, source, lines, line_finder) -> None:
        self.source = source
        self._lines = None if lines is None else np.asarray(lines, dtype=np.int64)
        self._line_finder = line_finder
        self._text = {}
        self._intervals = None
        self._codes = {k: v[0] for k, v in cats.items()}
        self._labels = {k: v[1] for k, v in cats.items()}
        gs = nums["group_size"]
        self._nums = dict(nums)
        try:
            _validate(self)
        except _Invalid as bad:
            self._raise(bad)
        self._nums["group_size"] = np.where(np.isnan(gs), 0, gs).astype(np.int64)
        for arr in (*self._codes.values(), *self._labels.values(), *self._nums.values()):
            arr.setflags(write=False)
        used = set(self._labels["method"].tolist()) | set(self._labels["opponent_method"].tolist())
        self._methods = tuple(sorted(used - {""}))

    # -- errors ----------------------------------------------------------------------
    def _line(self, i: int) -> int:
        if self._lines is None and self._line_finder is not None:
            self._lines = np.asarray(self._line_finder(), dtype=np.int64)
            self._line_finder = None
        return int(self._lines[i]) if self._lines is not None else int(i)

    def _where(self, i: int) -> str:
        # the same word as EventDataError uses for the row the message is about
        return f"{'row' if self.source == '<events>' else 'line'} {self._line(i)}"

    def _raise(self, bad: _Invalid):
        row = None if bad.index is None else self._line(int(bad.index))
        message = bad.message
        for j in bad.refs:
            message = message.replace(_REF, self._where(int(j)), 1)
        raise EventDataError(message, self.source, row, bad.field)

    # -- access ----------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._nums["start"])

    def __getattr__(self, name: str):
        try:
            codes = object.__getattribute__(self, "_codes")
        except AttributeError:
            raise AttributeError(name) from None
        if name in codes:
            text = object.__getattribute__(self, "_text")
            if name not in text:
                arr = self._labels[name][codes[name]]
                arr.setflags(write=False)
                text[name] = arr
            return text[name]
        nums = object.__getattribute__(self, "_nums")
        if name in nums:
            return nums[name]
        raise AttributeError(name)

    def codes(self, column: str) -> tuple[np.ndarray, np.ndarray]:
        """``(codes, labels)`` of an identifier column: ``labels[codes]`` is the column.

        ``labels`` are sorted and unique; ``""`` (when present) marks unknown entries.
        """
        return self._codes[column], self._labels[column]

    def index(self, column: str, labels: Iterable[object]) -> np.ndarray:
        """Position of each row's ``column`` value in ``labels`` (-1 where absent or unknown).

        >>> log = EventLog(trial=["1"], robot=["a"], start=[0], resolved=[1],
        ...                method=["repel"], cost=[0])
        >>> log.index("method", ["noise", "repel"]).tolist()
        [1]
        """
        lookup = {str(m): k for k, m in enumerate(labels)}
        codes, own = self.codes(column)
        table = np.array([lookup.get(str(u), -1) for u in own.tolist()], dtype=np.intp)
        return table[codes] if len(codes) else np.zeros(0, dtype=np.intp)

    @property
    def order(self) -> np.ndarray:
        """Row indices sorted by (trial, robot, start) (read-only)."""
        return self._order

    @property
    def lines(self) -> np.ndarray | None:
        """File line of each row (None for in-memory data)."""
        if self._lines is None and self._line_finder is not None:
            self._line(0)
        return self._lines

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """All columns, as read-only arrays (identifiers as numpy strings)."""
        return {name: getattr(self, name) for name in ALL_COLUMNS}

    @property
    def methods(self) -> tuple[str, ...]:
        """Sorted labels of every method used (own or opponent's)."""
        return self._methods

    @property
    def trials(self) -> tuple[str, ...]:
        """Trial identifiers in order of first appearance."""
        codes, labels = self.codes("trial")
        _, first = np.unique(codes, return_index=True)
        return tuple(labels[codes[np.sort(first)]].tolist())

    def has(self, column: str) -> bool:
        """Whether an optional column holds any known value."""
        if column in self._codes:
            return bool(np.any(self._labels[column] != ""))  # every label is used
        v = self._nums[column]
        if column == "group_size":
            return bool(np.any(v > 0))
        return bool(np.any(np.isfinite(v)))

    def _replace(self, **nums) -> EventLog:
        """A copy sharing every column but the numeric ones given (not re-validated)."""
        new = object.__new__(EventLog)
        for slot in EventLog.__slots__:
            setattr(new, slot, getattr(self, slot))
        new._nums = {**self._nums, **nums}
        new._text = dict(self._text)
        new._intervals = None
        for arr in nums.values():
            arr.setflags(write=False)
        return new

    def select(self, mask: ArrayLike) -> EventLog:
        """The rows where ``mask`` is true, as a new (re-validated) log."""
        mask = np.asarray(mask)
        cats = {k: (self._codes[k][mask], self._labels[k]) for k in _STRING}
        nums = {k: v[mask] for k, v in self._nums.items()}
        gs = nums["group_size"].astype(float)
        gs[gs == 0] = np.nan
        nums["group_size"] = gs
        lines = self.lines
        cats = {k: _compact(*v) for k, v in cats.items()}  # labels of the rows kept only
        return EventLog._from_parts(cats, nums, self.source, None if lines is None else lines[mask])

    def __repr__(self) -> str:
        return (
            f"EventLog({len(self)} events, {len(self.trials)} trials, "
            f"methods={self.methods}, source={self.source!r})"
        )


# ---------------------------------------------------------------------------------------
# Validation (vectorized over the integer codes)


def _too_large(value: float) -> str:
    return (
        f"must be at most {MAX_MAGNITUDE:g} (larger values overflow double precision in "
        f"the EI and payoff computations; use larger units), got {value:g}"
    )


def _validate(log: EventLog) -> None:
    c, codes, labels = log._nums, log._codes, log._labels
    n = len(c["start"])
    for name in ("trial", "robot", "method"):
        empty = np.flatnonzero(labels[name] == "")
        if empty.size:
            bad = np.flatnonzero(codes[name] == empty[0])
            if bad.size:
                raise _Invalid("required value is empty", bad[0], name)
    for name in ("start", "resolved", "cost"):
        bad = np.flatnonzero(~np.isfinite(c[name]))
        if bad.size:
            raise _Invalid(f"must be a finite number, got {c[name][bad[0]]}", bad[0], name)
    for name in ("horizon", "group_size"):
        bad = np.flatnonzero(np.isinf(c[name]))
        if bad.size:
            raise _Invalid(f"must be finite, got {c[name][bad[0]]}", bad[0], name)
    start, resolved, cost, horizon, gs = (c[k] for k in _NUMERIC)
    with np.errstate(invalid="ignore"):
        checks = (
            (start < 0, "start", lambda i: f"negative time: start must be >= 0, got {start[i]}"),
            (cost < 0, "cost", lambda i: f"negative cost: cost must be >= 0, got {cost[i]}"),
            (
                resolved < start,
                "resolved",
                lambda i: f"resolution before start: resolved {resolved[i]} < start {start[i]}",
            ),
            (horizon <= 0, "horizon", lambda i: f"horizon must be positive, got {horizon[i]}"),
            *(
                (c[k] > MAX_MAGNITUDE, k, lambda i, k=k: _too_large(c[k][i]))
                for k in ("start", "resolved", "cost", "horizon")
            ),
            (
                horizon < resolved,
                "horizon",
                lambda i: (
                    "conflict resolved after the trial horizon: horizon "
                    f"{horizon[i]} < resolved {resolved[i]}"
                ),
            ),
            (gs < 0, "group_size", lambda i: f"group_size must be >= 0, got {gs[i]}"),
            (
                gs > _MAX_GROUP,
                "group_size",
                lambda i: f"group_size must be at most {_MAX_GROUP}, got {gs[i]:g}",
            ),
            (
                np.isfinite(gs) & (gs != np.round(gs)),
                "group_size",
                lambda i: f"group_size must be a whole number, got {gs[i]}",
            ),
        )
        for mask, field, message in checks:
            bad = np.flatnonzero(mask)
            if bad.size:
                raise _Invalid(message(bad[0]), bad[0], field)
    log._order = np.zeros(0, dtype=np.intp)
    if n:
        _validate_structure(log)


def _names(log: EventLog):
    """Robot and opponent codes (int32) in one shared name space."""
    (rc, rl), (oc, ol) = log.codes("robot"), log.codes("opponent")
    names, inverse = np.unique(np.concatenate([rl, ol]), return_inverse=True)
    inverse = inverse.astype(np.int32)
    return names, inverse[: rl.size][rc], inverse[rl.size :][oc]


def _validate_structure(log: EventLog) -> None:
    # Memory matters here (10^6-row logs): int32 codes, temporaries dropped early.
    c = log._nums
    n = len(c["start"])
    tc, tl = log.codes("trial")
    names, rc, oc = _names(log)
    width = len(names)
    n_trials = len(tl)
    start, resolved = c["start"], c["resolved"]

    # Sort by (trial, robot, start): by start first (numpy's SIMD quicksort: ties only
    # matter between rows of different robots, or duplicates, reported in file order),
    # then stably by the integer group (a radix sort when it fits in 16 bits).
    by_start = np.argsort(start)
    compact = n_trials * width < 2**31  # then group // width is the trial code
    if compact:
        group = tc * np.int32(width) + rc
    else:
        group = np.unique(tc.astype(np.int64) * width + rc, return_inverse=True)[1]
    order = _stable_order(group, by_start)
    log._order = order
    g = group[order]
    del group
    same = g[1:] == g[:-1]
    s = start[order]
    dup = np.flatnonzero(same & (s[1:] == s[:-1]))
    if dup.size:
        k = dup[0]
        i, second = sorted((order[k], order[k + 1]))
        raise _Invalid(
            f"duplicate row: robot {str(names[rc[i]])!r} of trial {str(tl[tc[i]])!r} "
            f"already has a conflict starting at {s[k]:g} ({_REF})",
            second,
            "start",
            refs=(i,),
        )
    e = resolved[order]
    overlap = np.flatnonzero(same & (s[1:] < e[:-1]))
    if overlap.size:
        k = overlap[0]
        i = order[k]
        raise _Invalid(
            f"next conflict starts at {s[k + 1]:g}, before the previous conflict of robot "
            f"{str(names[rc[i]])!r} is resolved at {e[k]:g} ({_REF})",
            order[k + 1],
            "start",
            refs=(i,),
        )

    # Per-trial constants: horizon and group size (reduced per trial code in file
    # order: no gathers through the sort order, which are slow for shuffled rows).
    ranges = {}
    for field in ("horizon", "group_size"):
        vals = c[field]
        if not np.isfinite(vals).any():
            continue
        lo, hi = np.full(n_trials, np.inf), np.full(n_trials, -np.inf)
        np.fmin.at(lo, tc, vals)  # fmin/fmax skip NaN (unknown)
        np.fmax.at(hi, tc, vals)
        ranges[field] = hi
        differs = np.isfinite(lo) & (lo != hi)
        if differs.any():
            first = np.flatnonzero(differs[tc] & np.isfinite(vals))[0]
            rows = np.flatnonzero((tc == tc[first]) & np.isfinite(vals))
            ref = vals[rows[0]]  # the first known value in file order
            k = rows[np.flatnonzero(vals[rows] != ref)[0]]
            raise _Invalid(
                f"differs within trial {str(tl[tc[k]])!r}: {vals[k]:g} vs {ref:g}", k, field
            )

    # Robots with rows per trial, and group_size at least that.
    small = n_trials * width <= 50_000_000
    if small:
        present = np.zeros((n_trials, width), dtype=bool)
        present[tc, rc] = True
        robots_per_trial = present.sum(axis=1)
    else:
        t_sorted = (g // width) if compact else tc[order]
        robots_per_trial = np.bincount(t_sorted[np.r_[True, ~same]], minlength=n_trials)
        del t_sorted
    if "group_size" in ranges:
        gs = c["group_size"]
        short = ranges["group_size"] < robots_per_trial  # -inf where unknown: never short
        if short.any():
            k = np.flatnonzero(short[tc] & np.isfinite(gs))[0]
            t = tc[k]
            seen = np.unique(rc[tc == t])
            shown = ", ".join(repr(str(x)) for x in names[seen][:6])
            shown += ", ..." if seen.size > 6 else ""
            raise _Invalid(
                f"group_size {gs[k]:g} is less than the {robots_per_trial[t]} robots with rows "
                f"in trial {str(tl[t])!r} ({shown})",
                k,
                "group_size",
            )

    # The intervals, from the sorted arrays at hand (docs/pipeline.md §1; see intervals()).
    h_trial = ranges.get("horizon", np.full(n_trials, np.nan))
    h_trial = np.where(np.isfinite(h_trial), h_trial, np.nan)
    last = np.r_[~same, True]
    passive_sorted = np.empty(n)
    passive_sorted[:-1] = s[1:] - e[:-1]
    t_last = (g[last] // width) if compact else tc[order[last]]
    passive_sorted[last] = h_trial[t_last] - e[last]
    passive = np.empty(n)
    passive[order] = passive_sorted
    del passive_sorted, s, e, g, same, last
    log._intervals = _make_intervals(resolved - start, passive)

    # Opponents: robots of the same trial, never the robot itself.
    opp_unknown = np.flatnonzero(names == "")
    has = oc != opp_unknown[0] if opp_unknown.size else np.ones(n, dtype=bool)
    if not has.any():
        return
    if small:
        is_robot = present[tc, oc]
    else:
        is_robot = np.isin(tc.astype(np.int64) * width + oc, tc.astype(np.int64) * width + rc)
    missing = np.flatnonzero(has & ~is_robot)
    del is_robot
    if missing.size:
        i = missing[0]
        raise _Invalid(
            f"opponent {str(names[oc[i]])!r} is not a robot of trial {str(tl[tc[i]])!r}",
            i,
            "opponent",
        )
    selfish = np.flatnonzero(has & (oc == rc))
    if selfish.size:
        i = selfish[0]
        raise _Invalid(f"robot {str(names[oc[i]])!r} cannot be its own opponent", i, "opponent")
    _check_reciprocal(log, tc, rc, np.where(has, oc, np.int32(-1)), by_start)


_CHUNK = 1 << 18  # rows per block when pairing rows (bounds the temporaries)


def _pair_blocks(trial, robot, opponent, start, resolved, by_start=None):
    """Yield ``(i, j)`` blocks of :func:`reciprocal_pairs` (see there)."""
    tc, rc, oc = (np.asarray(x) for x in (trial, robot, opponent))
    start, resolved = np.asarray(start, dtype=float), np.asarray(resolved, dtype=float)
    has = oc >= 0
    rows = np.flatnonzero(has).astype(np.int32 if len(start) < 2**31 else np.int64)
    if rows.size < 2:
        return
    width = int(max(rc.max(initial=0), oc.max(initial=0))) + 1
    n_trials = int(tc.max(initial=0)) + 1
    wide = np.int32 if n_trials * width * width < 2**31 and tc.min(initial=0) >= 0 else np.int64
    r, o = rc[rows].astype(wide, copy=False), oc[rows].astype(wide, copy=False)
    pair = (tc[rows].astype(wide, copy=False) * width + np.minimum(r, o)) * width + np.maximum(r, o)
    side = r < o
    del r, o
    if pair.min() < 0 or pair.max() >= 2**31:
        pair = np.unique(pair, return_inverse=True)[1]
    pair = pair.astype(np.uint16 if pair.max() < 2**16 else np.int32)
    if by_start is None:
        by_start = np.argsort(start)
    pos = np.full(len(start), -1, dtype=rows.dtype)
    pos[rows] = np.arange(rows.size, dtype=rows.dtype)
    local = _stable_order(pair, pos[by_start[has[by_start]]])  # by pair, then start
    del pos
    p = pair[local]
    del pair
    m = local.size
    group_start = np.r_[0, np.flatnonzero(p[1:] != p[:-1]) + 1].astype(np.int64)
    at = np.searchsorted(group_start, np.arange(0, m, _CHUNK))
    bounds = np.unique(group_start[np.minimum(at, len(group_start) - 1)])
    for b0, b1 in zip(bounds, np.r_[bounds[1:], m], strict=True):
        # Arrays in pair order, so that the lookups below stay local in memory.
        ordered = rows[local[b0:b1]]
        pb, sb = p[b0:b1], side[local[b0:b1]]
        s, e = start[ordered], resolved[ordered]
        idx = np.arange(b1 - b0)
        gs = group_start[np.searchsorted(group_start, b0) : np.searchsorted(group_start, b1)] - b0
        gstart = np.repeat(gs, np.diff(np.r_[gs, b1 - b0]))
        last_a = np.maximum.accumulate(np.where(sb, idx, -1))
        last_b = np.maximum.accumulate(np.where(sb, -1, idx))
        other = np.where(sb, last_b, last_a)
        del last_a, last_b
        ok = other >= gstart
        tie = (pb[1:] == pb[:-1]) & (sb[1:] != sb[:-1]) & (s[1:] == s[:-1])
        pi = np.r_[idx[ok], idx[:-1][tie]]
        pj = np.r_[other[ok], idx[1:][tie]]
        si, ei, sj, ej = s[pi], e[pi], s[pj], e[pj]
        overlapping = ((sj < ei) & (si < ej)) | (si == sj)
        yield ordered[pi[overlapping]], ordered[pj[overlapping]]


def reciprocal_pairs(
    trial: ArrayLike,
    robot: ArrayLike,
    opponent: ArrayLike,
    start: ArrayLike,
    resolved: ArrayLike,
    by_start: ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Row pairs that are the two rows of one conflict (module docstring).

    Rows ``i`` and ``j`` pair up when they are of the same trial, each names the other's
    robot as opponent, and their intervals overlap (share some time, or start at the
    same instant).

    Parameters
    ----------
    trial, robot, opponent : array_like of int
        Integer codes; robots and opponents in one code space; ``opponent < 0`` unknown.
    start, resolved : array_like of float
        Conflicts of one robot must not overlap (as a valid log guarantees).
    by_start : array_like of int, optional
        An argsort of ``start``, if already known.

    Returns
    -------
    i, j : ndarray of int
        Paired rows (a pair may be listed twice).

    Notes
    -----
    Rows of the two robots of a pair that name each other are merged in order of start
    time.  Each robot's own conflicts do not overlap, so if two such rows overlap, one of
    them is the other robot's latest row starting at or before its own start: checking
    every row against that one row (and an equal start just after it) finds every pair,
    with two sorts in all.
    """
    blocks = list(_pair_blocks(trial, robot, opponent, start, resolved, by_start))
    if not blocks:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks])


def contradictions(
    trial: ArrayLike,
    robot: ArrayLike,
    opponent: ArrayLike,
    start: ArrayLike,
    resolved: ArrayLike,
    method: ArrayLike,
    opponent_method: ArrayLike,
    by_start: ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Rows whose ``opponent_method`` contradicts the opponent's own row of that conflict.

    Parameters
    ----------
    trial, robot, opponent : array_like of int
        As in :func:`reciprocal_pairs` (``opponent < 0`` unknown).
    start, resolved : array_like of float
    method, opponent_method : array_like of int
        Method codes in one code space; ``opponent_method < 0`` unknown.
    by_start : array_like of int, optional

    Returns
    -------
    claim, about : ndarray of int
        Row ``claim[k]`` names the opponent whose row ``about[k]`` of the same conflict
        used another method than ``claim[k]``'s ``opponent_method`` (sorted by ``claim``).

    Notes
    -----
    Simulators whose robots can enter a conflict while the other robot is still in an
    earlier one (so one conflict of ``b`` spans two of ``a``) call this before building
    their log and drop the opponent's name from those rows.
    """
    own = np.asarray(method)
    opp_m = np.asarray(opponent_method)
    claims, abouts = [np.zeros(0, dtype=np.intp)], [np.zeros(0, dtype=np.intp)]
    for i, j in _pair_blocks(trial, robot, opponent, start, resolved, by_start):
        bad_i = (opp_m[i] >= 0) & (opp_m[i] != own[j])  # i's claim about j
        bad_j = (opp_m[j] >= 0) & (opp_m[j] != own[i])  # j's claim about i
        claims += [i[bad_i], j[bad_j]]
        abouts += [j[bad_i], i[bad_j]]
    claim, about = np.concatenate(claims), np.concatenate(abouts)
    k = np.argsort(claim, kind="stable")
    return claim[k], about[k]


def _check_reciprocal(log, tc, rc, oc, by_start) -> None:
    """Both rows of one conflict must agree on each other's method (module docstring)."""
    (mc, ml), (omc, oml) = log.codes("method"), log.codes("opponent_method")
    labels, inverse = np.unique(np.concatenate([ml, oml]), return_inverse=True)
    inverse = inverse.astype(np.int32)
    own = inverse[: ml.size][mc]
    unknown = np.flatnonzero(labels == "")
    table = inverse[ml.size :]
    if unknown.size:
        table = np.where(table == unknown[0], -1, table)
    opp_m = table[omc]
    c = log._nums
    claim, about = contradictions(tc, rc, oc, c["start"], c["resolved"], own, opp_m, by_start)
    if claim.size == 0:
        return
    k = 0
    i, j = int(claim[k]), int(about[k])
    robot_j = str(log._labels["robot"][log._codes["robot"][j]])
    raise _Invalid(
        f"opponent_method {str(labels[opp_m[i]])!r} contradicts the opponent's own row of "
        f"this conflict ({_REF}): robot {robot_j!r} used {str(labels[own[j]])!r}",
        i,
        "opponent_method",
        refs=(j,),
    )


# ---------------------------------------------------------------------------------------
# Intervals


@dataclass(frozen=True)
class Intervals:
    """Active and passive intervals of each event (aligned with the log's rows).

    Attributes
    ----------
    active : ndarray
        ``I^a = resolved - start``.
    passive : ndarray
        ``I^p = next start - resolved``; for a robot's last conflict, ``horizon - resolved``
        when the trial's horizon is known (from any of its rows), else NaN (and
        ``censored`` is true).
    censored : ndarray of bool
        Last conflicts with no known horizon: kept out of EI.
    """

    active: np.ndarray
    passive: np.ndarray
    censored: np.ndarray

    @property
    def n_censored(self) -> int:
        """Number of censored events."""
        return int(self.censored.sum())


def intervals(log: EventLog) -> Intervals:
    """Derive active and passive intervals per robot and trial (docs/pipeline.md).

    Parameters
    ----------
    log : EventLog

    Returns
    -------
    Intervals
        Computed once per log and kept (a log is immutable).
    """
    if log._intervals is not None:
        return log._intervals  # computed while validating, or by an earlier call
    n = len(log)
    start, resolved, horizon = log.start, log.resolved, log.horizon
    passive = np.empty(n)
    if n:
        tc, tl = log.codes("trial")
        h_trial = np.full(len(tl), -np.inf)
        np.fmax.at(h_trial, tc, horizon)  # the trial's horizon, from any row giving it
        h_trial[~np.isfinite(h_trial)] = np.nan
        order = log._order  # sorted by (trial, robot, start) during validation
        rc = log._codes["robot"][order]
        t = tc[order]
        nxt = np.empty(n)
        nxt[:-1] = start[order][1:]
        last = np.ones(n, dtype=bool)
        last[:-1] = (t[1:] != t[:-1]) | (rc[1:] != rc[:-1])
        nxt[last] = h_trial[t[last]]
        passive[order] = nxt - resolved[order]
    log._intervals = _make_intervals(resolved - start, passive)
    return log._intervals


def _make_intervals(active: np.ndarray, passive: np.ndarray) -> Intervals:
    censored = np.isnan(passive)
    for arr in (active, passive, censored):
        arr.setflags(write=False)
    return Intervals(active, passive, censored)


def with_horizon(log: EventLog, horizon: float, option: str = "--horizon") -> EventLog:
    """The log with the task horizon ``T`` of every trial set to ``horizon``.

    It acts exactly like a ``horizon`` column holding ``horizon`` in every row (replacing
    the log's own): each robot's last passive interval runs to it (no event is censored),
    and it must not come before any conflict is resolved.

    Parameters
    ----------
    log : EventLog
    horizon : float
        Positive and finite.
    option : str
        How the user gave it, for messages.

    Raises
    ------
    LctInputError
        If ``horizon`` is not a positive finite number.
    EventDataError
        If a conflict is resolved after it (naming the first such row's line and the
        option).
    """
    T = POSITIVE.check(option, horizon)
    late = np.flatnonzero(log.resolved > T)
    if late.size:
        i = int(late[0])
        raise EventDataError(
            f"conflict resolved at {log.resolved[i]:g}, after the horizon {option} {T:g}",
            log.source,
            log._line(i) if (log._lines is not None or log._line_finder is not None) else i,
            "resolved",
        )
    return log._replace(horizon=np.full(len(log), T))


# ---------------------------------------------------------------------------------------
# Reading: the reference reader (defines validity, exact lines) ...


def _parse_float(text: str, source: str, line: int, field: str, required: bool) -> float:
    text = text.strip()
    if text == "":
        if required:
            raise EventDataError("required value is empty", source, line, field)
        return math.nan
    try:
        value = float(text)
    except ValueError:
        raise EventDataError(f"not a number: {text!r}", source, line, field) from None
    if not math.isfinite(value):
        raise EventDataError(f"must be a finite number, got {text!r}", source, line, field)
    return value


class _Builder:
    """Column arrays filled one record at a time (identifiers interned to codes)."""

    def __init__(self, source: str):
        self.source = source
        self.index: dict[str, dict[str, int]] = {c: {} for c in _STRING}
        self.codes = {c: array("i") for c in _STRING}
        self.nums = {c: array("d") for c in _NUMERIC}
        self.lines = array("q")

    def text(self, column: str, value: str) -> None:
        index = self.index[column]
        code = index.get(value)
        if code is None:
            code = index[value] = len(index)
        self.codes[column].append(code)

    def log(self) -> EventLog:
        """The validated log (columns never filled are unknown throughout)."""
        n = len(self.lines)
        cats, nums = {}, {}
        for c in _STRING:
            raw = self.codes[c]
            codes = np.frombuffer(raw, dtype=np.int32) if raw else np.zeros(n, np.int32)
            cats[c] = _normalise(codes, list(self.index[c]) or [""])
        for c in _NUMERIC:
            vals = self.nums[c]
            nums[c] = np.frombuffer(vals, dtype=float).copy() if vals else np.full(n, np.nan)
        return EventLog._from_parts(cats, nums, self.source, np.frombuffer(self.lines, np.int64))


def _check_header(header: list[str], source: str) -> list[str]:
    header = [h.strip() for h in header]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise EventDataError(
            f"missing required column(s) {', '.join(missing)} (header has: {', '.join(header)})",
            source,
            1,
            missing[0],
        )
    seen = set()
    for h in header:
        if h in seen:
            raise EventDataError(f"column {h!r} appears twice in the header", source, 1, h)
        seen.add(h)
    return header


def _decode(data: bytes, source: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise EventDataError(f"not UTF-8 text ({exc.reason})", source, line, None) from None


def _read_csv_reference(data: bytes, source: str) -> EventLog:
    reader = csv.reader(io.StringIO(_decode(data, source), newline=""))
    try:
        header = next(reader)
    except StopIteration:
        raise EventDataError("empty file: expected a header row", source, 1, None) from None
    except csv.Error as exc:
        raise EventDataError(f"bad CSV: {exc}", source, reader.line_num or 1, None) from None
    header = _check_header(header, source)
    width = len(header)
    b = _Builder(source)
    text_cols = [(c, header.index(c)) for c in _STRING if c in header]
    num_cols = [(c, header.index(c), c in REQUIRED_COLUMNS) for c in _NUMERIC if c in header]
    nums, lines = b.nums, b.lines
    try:
        for row in reader:
            line = reader.line_num
            if not row or all(not cell.strip() for cell in row):
                continue
            if len(row) != width:
                raise EventDataError(
                    f"row has {len(row)} fields, the header has {width}", source, line, None
                )
            for c, k in text_cols:
                v = row[k].strip()
                if not v and c in REQUIRED_COLUMNS:
                    raise EventDataError("required value is empty", source, line, c)
                b.text(c, v)
            for c, k, required in num_cols:
                nums[c].append(_parse_float(row[k], source, line, c, required))
            lines.append(line)
    except csv.Error as exc:
        raise EventDataError(f"bad CSV: {exc}", source, reader.line_num, None) from None
    return b.log()


def _json_lines(text: str):
    """``(line number, raw)`` of the non-blank lines (split on newlines only: JSON strings
    may hold other line separators such as U+2028)."""
    for line, raw in enumerate(text.split("\n"), start=1):
        if raw.strip():
            yield line, raw


def _read_jsonl_reference(data: bytes, source: str) -> EventLog:
    b = _Builder(source)
    nums, lines = b.nums, b.lines
    for line, raw in _json_lines(_decode(data, source)):
        try:
            rec = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise EventDataError(f"not valid JSON: {exc.msg}", source, line, None) from None
        if not isinstance(rec, dict):
            raise EventDataError("each line must be a JSON object", source, line, None)
        missing = [c for c in REQUIRED_COLUMNS if c not in rec]
        if missing:
            raise EventDataError(
                f"missing required field(s) {', '.join(missing)}", source, line, missing[0]
            )
        for c in _STRING:
            v = rec.get(c)
            if v is None or (isinstance(v, str) and v.strip() == ""):
                if c in REQUIRED_COLUMNS:
                    raise EventDataError("required value is empty", source, line, c)
                v = ""
            elif isinstance(v, float) and v.is_integer():
                v = str(int(v))
            b.text(c, str(v).strip())
        for c in _NUMERIC:
            v = rec.get(c)
            required = c in REQUIRED_COLUMNS
            if v is None:
                if required:
                    raise EventDataError("required value is empty", source, line, c)
                nums[c].append(math.nan)
            elif isinstance(v, bool) or not isinstance(v, int | float | str):
                raise EventDataError(f"not a number: {v!r}", source, line, c)
            elif isinstance(v, str):
                nums[c].append(_parse_float(v, source, line, c, required))
            else:
                fv = float(v)
                if not math.isfinite(fv):
                    raise EventDataError(f"must be a finite number, got {v!r}", source, line, c)
                nums[c].append(fv)
        lines.append(line)
    return b.log()


# ... and the fast path (pyarrow), which hands over to the reference on anything unusual.


class _Fallback(Exception):
    """The fast reader cannot vouch for this file: read it with the reference reader."""


_BLOCK = 1 << 20  # bytes per pyarrow block: bounded memory (measured: 4 MB blocks no faster)


def _values(arr, dtype) -> np.ndarray:
    """A primitive arrow array as numpy, nulls as NaN (read from its buffers: this avoids
    pyarrow's pandas shim, whose import alone costs a second)."""
    dtype = np.dtype(dtype)
    validity, data = arr.buffers()[:2]
    out = np.frombuffer(data, dtype=dtype)[arr.offset : arr.offset + len(arr)]
    if arr.null_count:
        bits = np.unpackbits(np.frombuffer(validity, dtype=np.uint8), bitorder="little")
        out = out.astype(float)
        out[bits[arr.offset : arr.offset + len(arr)] == 0] = np.nan
    return out


class _Columns:
    """Per-block arrow columns appended as codes (identifiers) and float arrays."""

    def __init__(self, present):
        self.present = present
        self.labels = {c: {} for c in _STRING}
        self.parts = {c: [] for c in present}

    def add_text(self, column: str, arr) -> None:
        import pyarrow as pa
        import pyarrow.compute as pc

        if arr.null_count:
            raise _Fallback
        if not pa.types.is_dictionary(arr.type):
            arr = pc.dictionary_encode(arr)
        index = self.labels[column]
        table = np.fromiter(
            (index.setdefault(v.strip(), len(index)) for v in arr.dictionary.to_pylist()),
            dtype=np.int32,
        )
        local = _values(arr.indices, np.int32)
        self.parts[column].append(table[local] if table.size else local.astype(np.int32))

    def add_number(self, column: str, arr) -> None:
        import pyarrow as pa

        if not pa.types.is_float64(arr.type):
            arr = arr.cast(pa.float64(), safe=False)  # JSON integers: rounded like float()
        values = _values(arr, np.float64)
        finite = np.isfinite(values)
        if not finite.all():
            # nulls (empty cells) arrive as NaN; a NaN or inf written in the file does not
            if np.isinf(values).any() or np.count_nonzero(~finite) != arr.null_count:
                raise _Fallback
            if column in REQUIRED_COLUMNS:
                raise _Fallback
        self.parts[column].append(values)

    def log(self, source: str, n: int, line_finder) -> EventLog:
        cats, nums = {}, {}
        for c in _STRING:
            if c in self.present:
                parts = self.parts.pop(c)  # freed as soon as joined
                codes = np.concatenate(parts) if parts else np.zeros(0, np.int32)
                del parts
                cats[c] = _normalise(codes, list(self.labels[c]) or [""])
            else:
                cats[c] = (np.zeros(n, dtype=np.int32), np.array([""]))
        for c in _NUMERIC:
            if c in self.present:
                parts = self.parts.pop(c)
                nums[c] = np.concatenate(parts) if parts else np.zeros(0)
                del parts
            else:
                nums[c] = np.full(n, np.nan)
        try:
            return EventLog._from_parts(cats, nums, source, None, line_finder)
        except EventDataError:
            raise _Fallback from None


def _csv_lines(path: Path):
    """File lines of the data rows, as the reference reader counts them."""
    with open(path, encoding="utf-8-sig", newline="") as fh:
        reader = csv.reader(fh)
        next(reader, None)
        return [reader.line_num for row in reader if row and any(cell.strip() for cell in row)]


def _check_utf8(data: bytes) -> None:
    """Validate the whole buffer as UTF-8 without copying it (the reference decodes
    everything, so the fast path must not accept what it would reject)."""
    import pyarrow as pa

    offsets = pa.py_buffer(np.array([0, len(data)], dtype=np.int64))
    text = pa.Array.from_buffers(pa.large_string(), 1, [None, offsets, pa.py_buffer(data)])
    text.validate(full=True)  # ArrowInvalid on bad UTF-8: the reference names the line


def _read_csv_fast(path: Path, source: str) -> EventLog:
    """pyarrow's streaming CSV reader, straight from the file (never all of it in memory).

    Every column is converted, extra ones as strings, so that pyarrow checks the UTF-8
    of every field (the header line is decoded here); quoted fields may hold newlines.
    """
    import pyarrow as pa
    import pyarrow.csv as pcsv

    with open(path, "rb") as fh:
        head = fh.readline()
    if head.startswith(_BOM):
        head = head[3:]
    head = head.rstrip(b"\n").rstrip(b"\r")
    if b'"' in head or b"\r" in head:
        raise _Fallback
    try:
        header = head.decode("utf-8").split(",")
    except UnicodeDecodeError:
        raise _Fallback from None
    if not "".join(header).strip():
        raise _Fallback  # empty file or blank first line: the reference says what is wrong
    header = _check_header(header, source)
    present = [c for c in ALL_COLUMNS if c in header]
    names = [h if h in present else f"extra {k}" for k, h in enumerate(header)]
    types = {h: (pa.float64() if h in _NUMERIC else pa.string()) for h in names}
    reader = pcsv.open_csv(
        path,
        read_options=pcsv.ReadOptions(column_names=names, skip_rows=1, block_size=_BLOCK),
        parse_options=pcsv.ParseOptions(newlines_in_values=True),
        convert_options=pcsv.ConvertOptions(
            column_types=types,
            null_values=[""],
            strings_can_be_null=False,
            quoted_strings_can_be_null=False,
        ),
    )
    cols = _Columns(present)
    n = 0
    for batch in reader:
        for c in present:
            arr = batch.column(c)
            if c in _STRING:
                cols.add_text(c, arr)
            else:
                cols.add_number(c, arr)
        n += batch.num_rows
    del reader
    pa.default_memory_pool().release_unused()  # the columns are numpy arrays now
    return cols.log(source, n, lambda: _csv_lines(path))


def _scan_jsonl(path: Path) -> int:
    """Lines of a JSON Lines file, read in chunks; :class:`_Fallback` unless every line
    starts with "{" (blank lines, two objects on a line, indentation: the reference
    decides) or if it is not UTF-8 (the reference names the line)."""
    n = starts = 0
    rest = b""
    with open(path, "rb") as fh:
        first = True
        while chunk := fh.read(16 << 20):
            if first and chunk.startswith(_BOM):
                chunk = chunk[3:]
            first = False
            data = rest + chunk
            cut = data.rfind(b"\n") + 1
            piece, rest = data[:cut], data[cut:]
            if piece:
                _check_utf8(piece)  # cut after a newline: never inside a UTF-8 sequence
                n += piece.count(b"\n")
                starts += (piece[:1] == b"{") + piece.count(b"\n{", 0, len(piece) - 1)
    if rest:
        _check_utf8(rest)
        n += 1
        starts += rest[:1] == b"{"
    if n == 0 or starts != n:
        raise _Fallback
    return n


def _read_jsonl_fast(path: Path, source: str) -> EventLog:
    """pyarrow's JSON reader (streaming where this pyarrow has it), batch by batch."""
    import pyarrow as pa
    import pyarrow.json as pjson

    n_lines = _scan_jsonl(path)
    read_options = pjson.ReadOptions(block_size=_BLOCK * 4)
    parse_options = pjson.ParseOptions(newlines_in_values=False)
    if hasattr(pjson, "open_json"):  # pyarrow >= 19: bounded memory
        batches = pjson.open_json(path, read_options=read_options, parse_options=parse_options)
    else:  # pragma: no cover - older pyarrow
        batches = pjson.read_json(path, read_options, parse_options).to_batches()
    cols = None
    n = 0
    for batch in batches:
        if cols is None:
            present = [c for c in ALL_COLUMNS if c in batch.schema.names]
            if any(c not in present for c in REQUIRED_COLUMNS):
                raise _Fallback
            cols = _Columns(present)
        for c in cols.present:
            arr = batch.column(c)
            kind = arr.type
            if c in _STRING:
                if pa.types.is_integer(kind):
                    arr = arr.cast(pa.string())
                elif pa.types.is_null(kind) and c not in REQUIRED_COLUMNS:
                    arr = pa.nulls(len(arr), pa.string())
                elif not pa.types.is_string(kind):
                    raise _Fallback  # floats, booleans, objects: the reference's rules
                if arr.null_count:
                    if c in REQUIRED_COLUMNS:
                        raise _Fallback
                    arr = arr.fill_null("")
                cols.add_text(c, arr)
            else:
                if pa.types.is_null(kind):
                    arr = pa.nulls(len(arr), pa.float64())
                elif not (pa.types.is_integer(kind) or pa.types.is_floating(kind)):
                    raise _Fallback
                cols.add_number(c, arr)
        n += batch.num_rows
    if cols is None or n != n_lines:
        raise _Fallback
    del batches
    pa.default_memory_pool().release_unused()

    def lines():
        return [k for k, _ in _json_lines(path.read_bytes().decode("utf-8-sig"))]

    return cols.log(source, n, lines)


def read_events(path: str | Path) -> EventLog:
    """Read an event log from CSV (``.csv``) or JSON Lines (``.jsonl``, ``.ndjson``).

    A UTF-8 byte-order mark, CRLF line ends, quoted fields, extra columns (ignored) and
    any Unicode identifiers are accepted; so are blank lines.  See the module docstring
    for the fast path and its reference.

    Raises
    ------
    EventDataError
        Naming the file, line and field of the first problem found.
    FileNotFoundError, IsADirectoryError, PermissionError
        If the file cannot be opened.
    """
    path = Path(path)
    source = str(path)
    suffix = path.suffix.lower()
    if suffix not in EVENT_SUFFIXES:
        raise EventDataError(
            f"unknown event file type {path.suffix!r}: use .csv, .jsonl or .ndjson", source
        )
    jsonl = suffix in _JSONL
    with open(path, "rb"):  # missing, unreadable or a directory: the OSError says so
        pass
    try:
        import pyarrow as pa

        try:
            return (_read_jsonl_fast if jsonl else _read_csv_fast)(path, source)
        except (_Fallback, pa.ArrowException):
            pass
    except ImportError:  # pragma: no cover - pyarrow is a dependency
        pass
    data = path.read_bytes()
    return (_read_jsonl_reference if jsonl else _read_csv_reference)(data, source)


# ---------------------------------------------------------------------------------------
# Writing


def _present_columns(log: EventLog) -> list[str]:
    return list(REQUIRED_COLUMNS) + [c for c in OPTIONAL_COLUMNS if log.has(c)]


def _cell(data: dict, col: str, i: int):
    v = data[col][i]
    if col in _STRING:
        return str(v)
    if col == "group_size":
        return int(v) if v > 0 else None
    if math.isnan(v):
        return None
    return float(v)


def write_events(log: EventLog, path: str | Path) -> None:
    """Write ``log`` as CSV (``.csv``) or JSON Lines (``.jsonl``, ``.ndjson``), atomically.

    Only optional columns that hold data are written.  Numbers are written with
    ``repr`` precision, so a round trip is exact.

    Raises
    ------
    LctInputError
        For any other file type (nothing is written).
    """
    from lctgames.io import atomic_write_text

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in EVENT_SUFFIXES:
        raise LctInputError(
            f"{path}: unknown event file type {path.suffix!r}: use .csv, .jsonl or .ndjson"
        )
    cols = _present_columns(log)
    data = {c: getattr(log, c) for c in cols}
    if suffix in _JSONL:
        out = []
        for i in range(len(log)):
            rec = {c: _cell(data, c, i) for c in cols}
            out.append(json.dumps({k: v for k, v in rec.items() if v not in (None, "")}))
        atomic_write_text(path, "\n".join(out) + ("\n" if out else ""))
        return
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    as_text = []
    for c in cols:
        v = data[c]
        if c in _STRING:
            as_text.append(v.astype(str))
        elif c == "group_size":
            as_text.append(np.where(v > 0, v.astype(str), ""))
        else:
            as_text.append(np.array(["" if math.isnan(x) else repr(float(x)) for x in v.tolist()]))
    for row in zip(*as_text, strict=True):
        writer.writerow(row)
    atomic_write_text(path, buf.getvalue())
