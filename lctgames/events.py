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

Empty optional cells mean "unknown".  Within one (trial, robot) conflicts may not
overlap: the next conflict starts at or after this one is resolved.  From the rows,
:func:`intervals` derives the active interval ``I^a = resolved - start`` and the passive
interval ``I^p = next start - resolved``; the last conflict of a robot runs to the horizon
when it is known and is *censored* (kept out of EI, and counted) when it is not
(thesis ch. 3, DESIGN.md §2).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.errors import EventDataError

__all__ = [
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "EventLog",
    "Intervals",
    "read_events",
    "write_events",
    "intervals",
]

REQUIRED_COLUMNS = ("trial", "robot", "start", "resolved", "method", "cost")
OPTIONAL_COLUMNS = ("opponent", "opponent_method", "horizon", "state", "group_size")
ALL_COLUMNS = REQUIRED_COLUMNS + OPTIONAL_COLUMNS
_STRING = ("trial", "robot", "method", "opponent", "opponent_method", "state")


def _float_column(values: Any, name: str, n: int, source: str, lines) -> np.ndarray:
    if values is None:
        return np.full(n, np.nan)
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        # Find the offending entry to name it.
        for i, v in enumerate(values):
            try:
                float(v)
            except (TypeError, ValueError):
                raise EventDataError(
                    f"not a number: {v!r}", source, _line(lines, i), name
                ) from None
        raise
    if arr.shape[0] != n:
        raise EventDataError(f"column has {arr.shape[0]} values, expected {n}", source, None, name)
    return arr


def _string_column(values: Any, name: str, n: int) -> np.ndarray:
    if values is None:
        return np.full(n, "", dtype=str)
    if isinstance(values, np.ndarray) and values.dtype.kind == "U":
        arr = values.reshape(-1)
    else:
        arr = np.array(["" if v is None else str(v) for v in values], dtype=str)
    if arr.shape[0] != n:
        raise EventDataError(
            f"column has {arr.shape[0]} values, expected {n}", "<events>", None, name
        )
    return arr.copy()


def _line(lines, i: int):
    return None if lines is None else int(lines[i])


class EventLog:
    """A validated table of conflict events (column arrays, one row per conflict).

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
        0 marks unknown.
    source : str
        Where the data came from, for error messages.
    lines : array_like of int, optional
        File line number of each row (for error messages); default: row indices.

    Raises
    ------
    EventDataError
        On any invalid value; the message names the source, the row and the field.
    """

    __slots__ = ("_cols", "source", "lines", "_methods", "_order")

    def __init__(
        self,
        *,
        trial,
        robot,
        start,
        resolved,
        method,
        cost,
        opponent=None,
        opponent_method=None,
        horizon=None,
        state=None,
        group_size=None,
        source: str = "<events>",
        lines=None,
    ):
        n = len(trial)
        self.source = source
        self.lines = None if lines is None else np.asarray(lines, dtype=int)
        cols: dict[str, np.ndarray] = {}
        given = dict(
            trial=trial,
            robot=robot,
            method=method,
            opponent=opponent,
            opponent_method=opponent_method,
            state=state,
        )
        for name in _STRING:
            cols[name] = _string_column(given[name], name, n)
        for name, values in (
            ("start", start),
            ("resolved", resolved),
            ("cost", cost),
            ("horizon", horizon),
        ):
            cols[name] = _float_column(values, name, n, source, self.lines)
        gs = _float_column(group_size, "group_size", n, source, self.lines)
        cols["group_size"] = gs
        self._cols = cols
        self._validate()
        cols["group_size"] = np.where(np.isnan(gs), 0, gs).astype(int)
        for arr in cols.values():
            arr.setflags(write=False)
        self._methods = tuple(
            sorted(set(cols["method"].tolist()) | (set(cols["opponent_method"].tolist()) - {""}))
        )

    # -- validation ------------------------------------------------------------------
    def _fail(self, message: str, i: int | None, field: str | None):
        row = None if i is None else (int(self.lines[i]) if self.lines is not None else int(i))
        raise EventDataError(message, self.source, row, field)

    def _validate(self) -> None:
        c = self._cols
        for name in ("trial", "robot", "method"):
            empty = np.flatnonzero(c[name] == "")
            if empty.size:
                self._fail("required value is empty", empty[0], name)
        for name in ("start", "resolved", "cost"):
            bad = np.flatnonzero(~np.isfinite(c[name]))
            if bad.size:
                self._fail(f"must be a finite number, got {c[name][bad[0]]}", bad[0], name)
        for name in ("horizon", "group_size"):
            bad = np.flatnonzero(np.isinf(c[name]))
            if bad.size:
                self._fail(f"must be finite, got {c[name][bad[0]]}", bad[0], name)
        checks = (
            (c["start"] < 0, "start", "negative time: start must be >= 0, got {}", "start"),
            (c["cost"] < 0, "cost", "negative cost: cost must be >= 0, got {}", "cost"),
            (
                c["resolved"] < c["start"],
                "resolved",
                "resolution before start: resolved {} < start {}",
                None,
            ),
            (c["horizon"] <= 0, "horizon", "horizon must be positive, got {}", "horizon"),
            (
                c["horizon"] < c["resolved"],
                "horizon",
                "conflict resolved after the trial horizon: horizon {} < resolved {}",
                None,
            ),
            (c["group_size"] < 0, "group_size", "group_size must be >= 0, got {}", "group_size"),
        )
        for mask, field, template, value_col in checks:
            bad = np.flatnonzero(mask)
            if bad.size:
                i = bad[0]
                if value_col is None:
                    msg = template.format(
                        c[field][i], c["resolved" if field == "horizon" else "start"][i]
                    )
                else:
                    msg = template.format(c[value_col][i])
                self._fail(msg, i, field)
        gs = c["group_size"]
        frac = np.flatnonzero(np.isfinite(gs) & (gs != np.round(gs)))
        if frac.size:
            self._fail(
                f"group_size must be a whole number, got {gs[frac[0]]}", frac[0], "group_size"
            )
        self._validate_structure()

    def _validate_structure(self) -> None:
        c = self._cols
        n = len(c["trial"])
        self._order = np.zeros(0, dtype=np.intp)
        if n == 0:
            return
        # Integer codes for the string identifiers: sorting and matching on them is much
        # faster than on strings.  Robots and opponents share one code space.
        tc = np.unique(c["trial"], return_inverse=True)[1]
        names, ids = np.unique(np.concatenate([c["robot"], c["opponent"]]), return_inverse=True)
        rc, oc = ids[:n], ids[n:]
        order = np.lexsort((c["start"], rc, tc))
        self._order = order
        t, r, s, e = c["trial"][order], c["robot"][order], c["start"][order], c["resolved"][order]
        tco, rco = tc[order], rc[order]
        same = (tco[1:] == tco[:-1]) & (rco[1:] == rco[:-1])
        dup = np.flatnonzero(same & (s[1:] == s[:-1]))
        if dup.size:
            first, second = order[dup[0]], order[dup[0] + 1]
            self._fail(
                f"duplicate row: robot {str(r[dup[0]])!r} of trial {str(t[dup[0]])!r} "
                f"already has a conflict starting at {s[dup[0]]:g} ({self._where(first)})",
                second,
                "start",
            )
        overlap = np.flatnonzero(same & (s[1:] < e[:-1]))
        if overlap.size:
            k = overlap[0]
            self._fail(
                f"next conflict starts at {s[k + 1]:g}, before the previous conflict of robot "
                f"{str(r[k])!r} is resolved at {e[k]:g} ({self._where(order[k])})",
                order[k + 1],
                "start",
            )
        # Horizon and group size must be constant within a trial.
        group = np.concatenate([[0], np.cumsum(tco[1:] != tco[:-1])])
        for field in ("horizon", "group_size"):
            vals = c[field][order]
            known = np.flatnonzero(np.isfinite(vals))
            if known.size == 0:
                continue
            g = group[known]
            _, first, inverse = np.unique(g, return_index=True, return_inverse=True)
            ref = vals[known][first][inverse]
            bad = np.flatnonzero(vals[known] != ref)
            if bad.size:
                k = known[bad[0]]
                self._fail(
                    f"differs within trial {str(t[k])!r}: {vals[k]:g} vs {ref[bad[0]]:g}",
                    order[k],
                    field,
                )
        opp = c["opponent"]
        has = opp != ""
        if np.any(has):
            width = len(names)
            missing = np.flatnonzero(has & ~np.isin(tc * width + oc, tc * width + rc))
            if missing.size:
                i = missing[0]
                self._fail(
                    f"opponent {str(opp[i])!r} is not a robot of trial {str(c['trial'][i])!r}",
                    i,
                    "opponent",
                )
            selfish = np.flatnonzero(has & (oc == rc))
            if selfish.size:
                self._fail(
                    f"robot {str(opp[selfish[0]])!r} cannot be its own opponent",
                    selfish[0],
                    "opponent",
                )

    def _where(self, i: int) -> str:
        return f"line {self.lines[i]}" if self.lines is not None else f"row {i}"

    # -- access ----------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._cols["trial"])

    def __getattr__(self, name: str):
        cols = object.__getattribute__(self, "_cols")
        if name in cols:
            return cols[name]
        raise AttributeError(name)

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """All columns, as read-only arrays."""
        return dict(self._cols)

    @property
    def methods(self) -> tuple[str, ...]:
        """Sorted labels of every method used (own or opponent's)."""
        return self._methods

    @property
    def trials(self) -> tuple[str, ...]:
        """Trial identifiers in order of first appearance."""
        _, first = np.unique(self._cols["trial"], return_index=True)
        return tuple(self._cols["trial"][np.sort(first)].tolist())

    def has(self, column: str) -> bool:
        """Whether an optional column holds any known value."""
        v = self._cols[column]
        if v.dtype.kind in "U":
            return bool(np.any(v != ""))
        if column == "group_size":
            return bool(np.any(v > 0))
        return bool(np.any(np.isfinite(v)))

    def select(self, mask) -> EventLog:
        """The rows where ``mask`` is true, as a new (re-validated) log."""
        mask = np.asarray(mask)
        cols = {k: v[mask] for k, v in self._cols.items()}
        cols["group_size"] = cols["group_size"].astype(float)
        cols["group_size"][cols["group_size"] == 0] = np.nan
        return EventLog(
            **cols, source=self.source, lines=None if self.lines is None else self.lines[mask]
        )

    def __repr__(self) -> str:
        return (
            f"EventLog({len(self)} events, {len(self.trials)} trials, "
            f"methods={self.methods}, source={self.source!r})"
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
        when the horizon is known, else NaN (and ``censored`` is true).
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
    """Derive active and passive intervals per robot and trial (DESIGN.md §2).

    Parameters
    ----------
    log : EventLog

    Returns
    -------
    Intervals
    """
    n = len(log)
    active = log.resolved - log.start
    passive = np.empty(n)
    if n:
        order = log._order  # sorted by (trial, robot, start) during validation
        t, r = log.trial[order], log.robot[order]
        nxt = np.empty(n)
        nxt[:-1] = log.start[order][1:]
        last = np.ones(n, dtype=bool)
        last[:-1] = (t[1:] != t[:-1]) | (r[1:] != r[:-1])
        nxt[last] = log.horizon[order][last]
        passive[order] = nxt - log.resolved[order]
    censored = np.isnan(passive)
    for arr in (active, passive, censored):
        arr.setflags(write=False)
    return Intervals(active, passive, censored)


# ---------------------------------------------------------------------------------------
# Reading and writing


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


def _from_records(records, source: str) -> EventLog:
    """Build a log from ``(line, dict)`` records with string or number values."""
    cols: dict[str, list] = {c: [] for c in ALL_COLUMNS}
    lines = []
    for line, rec in records:
        lines.append(line)
        for c in ALL_COLUMNS:
            v = rec.get(c)
            required = c in REQUIRED_COLUMNS
            if c in _STRING:
                if v is None or (isinstance(v, str) and v.strip() == ""):
                    if required:
                        raise EventDataError("required value is empty", source, line, c)
                    v = ""
                elif isinstance(v, float) and v.is_integer():
                    v = str(int(v))
                cols[c].append(str(v).strip())
            else:
                if v is None:
                    if required:
                        raise EventDataError("required value is empty", source, line, c)
                    cols[c].append(math.nan)
                elif isinstance(v, bool) or not isinstance(v, int | float | str):
                    raise EventDataError(f"not a number: {v!r}", source, line, c)
                elif isinstance(v, str):
                    cols[c].append(_parse_float(v, source, line, c, required))
                else:
                    if not math.isfinite(v):
                        raise EventDataError(f"must be a finite number, got {v!r}", source, line, c)
                    cols[c].append(float(v))
    return EventLog(**cols, source=source, lines=lines)


def _read_csv(path: Path, text: str) -> EventLog:
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        raise EventDataError("empty file: expected a header row", str(path), 1, None) from None
    header = [h.strip() for h in header]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise EventDataError(
            f"missing required column(s) {', '.join(missing)} (header has: {', '.join(header)})",
            str(path),
            1,
            missing[0],
        )
    seen = set()
    for h in header:
        if h in seen:
            raise EventDataError(f"column {h!r} appears twice in the header", str(path), 1, h)
        seen.add(h)
    index = {c: header.index(c) for c in ALL_COLUMNS if c in header}

    def records():
        for row in reader:
            line = reader.line_num
            if not row or all(not cell.strip() for cell in row):
                continue
            if len(row) != len(header):
                raise EventDataError(
                    f"row has {len(row)} fields, the header has {len(header)}",
                    str(path),
                    line,
                    None,
                )
            yield line, {c: row[i] for c, i in index.items()}

    return _from_records(records(), str(path))


def _read_jsonl(path: Path, text: str) -> EventLog:
    def records():
        for line, raw in enumerate(text.splitlines(), start=1):
            if not raw.strip():
                continue
            try:
                rec = json.loads(raw)
            except json.JSONDecodeError as exc:
                raise EventDataError(f"not valid JSON: {exc.msg}", str(path), line, None) from None
            if not isinstance(rec, dict):
                raise EventDataError("each line must be a JSON object", str(path), line, None)
            missing = [c for c in REQUIRED_COLUMNS if c not in rec]
            if missing:
                raise EventDataError(
                    f"missing required field(s) {', '.join(missing)}", str(path), line, missing[0]
                )
            yield line, rec

    return _from_records(records(), str(path))


def read_events(path: str | Path) -> EventLog:
    """Read an event log from CSV (``.csv``) or JSON Lines (``.jsonl``, ``.ndjson``).

    Raises
    ------
    EventDataError
        Naming the file, line and field of the first problem found.
    FileNotFoundError
        If the file does not exist.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8-sig")
    if path.suffix.lower() in (".jsonl", ".ndjson"):
        return _read_jsonl(path, text)
    if path.suffix.lower() in (".csv", ".txt", ""):
        return _read_csv(path, text)
    raise EventDataError(
        f"unknown event file type {path.suffix!r}: use .csv or .jsonl", str(path), None, None
    )


def _present_columns(log: EventLog) -> list[str]:
    return list(REQUIRED_COLUMNS) + [c for c in OPTIONAL_COLUMNS if log.has(c)]


def _cell(log: EventLog, col: str, i: int):
    v = log.columns[col][i]
    if col in _STRING:
        return str(v)
    if col == "group_size":
        return int(v) if v > 0 else None
    if math.isnan(v):
        return None
    return float(v)


def write_events(log: EventLog, path: str | Path) -> None:
    """Write ``log`` as CSV or JSON Lines (by suffix), atomically.

    Only optional columns that hold data are written.  Numbers are written with
    ``repr`` precision, so a round trip is exact.
    """
    from lctgames.io import atomic_write_text

    path = Path(path)
    cols = _present_columns(log)
    data = log.columns
    if path.suffix.lower() in (".jsonl", ".ndjson"):
        out = []
        for i in range(len(log)):
            rec = {c: _cell(log, c, i) for c in cols}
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
