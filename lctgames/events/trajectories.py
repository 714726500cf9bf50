"""Pose tables (robot trajectories): CSV, JSON Lines and Parquet (:func:`read_trajectories`).

The input of :func:`lctgames.events.detect.detect_conflicts`, which turns poses into a
conflict-event log.  The format, precisely (``lctgames detect`` reads it; a simulator that
writes a trajectory file writes exactly this):

=============  ========  ================================================================
column         required  meaning
=============  ========  ================================================================
``trial``      yes       trial (run) identifier, text (JSON/Parquet integers are read as
                         their decimal text)
``robot``      yes       robot identifier, unique within a trial; the event log's
                         ``robot`` and ``opponent`` are these labels
``t``          yes       time of the pose (seconds, or any unit the radius' speed and the
                         horizon share), finite and ``>= 0``
``x``, ``y``   yes       position (metres, or the unit of the radius), finite
``method``     no        the coordination method (behaviour) the robot runs from this pose
                         until its next one; empty = none recorded (e.g. doing its task)
*energy*       no        any column named by ``--cost energy-column:NAME``: the energy the
                         robot has used so far (a meter that never decreases) or its level
                         (never increases), finite
=============  ========  ================================================================

Rules, each checked with the file, line (Parquet: row) and field of the first violation:

- the header (CSV), every line (JSON Lines) or the schema (Parquet) has the required
  columns; other columns are ignored;
- each robot's poses appear in increasing time: rows of different robots may come in any
  order (grouped by robot, one block per time step, interleaved), but a robot's own rows
  are in time order (a time going back is refused, not sorted: it is usually two logs
  merged badly or a clock jump), and two poses of one robot at one time are refused;
- every robot has at least two poses (a trajectory is a polyline between them);
- an energy column is monotone for each robot (see above), so that the energy of an
  interval is the difference of its ends.

Between two of its poses a robot moves in a straight line at constant speed (linear
interpolation); it exists from its first pose to its last.

:func:`pose_table` builds the same validated object from in-memory columns (the ROS 2 bag
reader, :mod:`lctgames.events.rosbag`, uses it).  The readers follow
:mod:`lctgames.events.readers`: pyarrow parses (its CSV and JSON readers, Parquet
directly) and, if it cannot, a reference reader of the standard library reads the file
again one row at a time to name the line and field of the first problem.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.core.io import (
    JSONTextError,
    arrow_can_open,
    csv_fields_unbounded,
    json_too_deep,
    parse_json,
)
from lctgames.core.validation import MAX_MAGNITUDE
from lctgames.errors import LctInputError

__all__ = [
    "TRAJECTORY_COLUMNS",
    "TRAJECTORY_SUFFIXES",
    "TrajectoryError",
    "Trajectories",
    "pose_table",
    "read_trajectories",
]

#: Required columns of a pose table.
TRAJECTORY_COLUMNS = ("trial", "robot", "t", "x", "y")
#: File types :func:`read_trajectories` reads.
TRAJECTORY_SUFFIXES = (".csv", ".jsonl", ".ndjson", ".parquet")
_IDS = ("trial", "robot")
_COORDS = ("t", "x", "y")


class TrajectoryError(LctInputError):
    """Invalid pose data: ``WHERE[, field 'F']: message`` on one line.

    ``where`` names the file and line (``traj.csv, line 7``), the Parquet row or the bag's
    topic and message; ``field`` the column (none when empty).
    """

    def __init__(self, message: str, where: str, field: str | None = None):
        text = f"{where}, field '{field}'" if field else where
        super().__init__(f"{text}: {message}")
        self.where = where
        self.field = field


#: Where an input row is, for messages: row index (input order) -> ``"FILE, line 7"``.
Locator = Callable[[int], str]


@dataclass(frozen=True, eq=False)
class Trajectories:
    """A validated pose table, rows sorted by (trial, robot, t).

    Attributes
    ----------
    trial, robot : ndarray of int32
        Codes into ``trial_labels`` and ``robot_labels`` (sorted unique text).
    t, x, y : ndarray of float
    method : ndarray of int32
        Codes into ``method_labels``; -1 where no method is recorded (or no method column).
    energy : ndarray of float or None
        The energy column named ``energy_column``, when one was read.
    row : ndarray of int64
        Each row's index in the input (for :meth:`where`).
    source : str
        The file or bag, for messages.
    """

    trial: np.ndarray
    robot: np.ndarray
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    method: np.ndarray
    energy: np.ndarray | None
    trial_labels: np.ndarray
    robot_labels: np.ndarray
    method_labels: np.ndarray
    energy_column: str | None
    row: np.ndarray
    source: str
    locate: Locator

    def __len__(self) -> int:
        return len(self.t)

    def where(self, i: int) -> str:
        """Where sorted row ``i`` came from (``"traj.csv, line 7"``)."""
        return self.locate(int(self.row[i]))

    @property
    def segments(self) -> np.ndarray:
        """Offsets of the robots' row blocks: robot ``k`` (of its trial) is rows
        ``segments[k]:segments[k + 1]``."""
        new = np.flatnonzero((np.diff(self.trial) != 0) | (np.diff(self.robot) != 0)) + 1
        return np.concatenate([[0], new, [len(self.t)]]).astype(np.int64)

    @property
    def has_method(self) -> bool:
        """Whether any pose records a method."""
        return bool(np.any(self.method >= 0))


# ---------------------------------------------------------------------------------------
# Validation (in-memory columns, any source)


def _sorted_codes(codes: np.ndarray, labels: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Codes into sorted unique labels (so code order is label order)."""
    uniq, remap = np.unique(np.asarray(labels, dtype=str), return_inverse=True)
    if len(uniq) == 0:
        return np.asarray(codes, dtype=np.int32), np.array([], dtype=str)
    return remap.reshape(-1).astype(np.int32)[codes], uniq


def _check_numbers(name: str, values: np.ndarray, locate: Locator, shown: str) -> None:
    bad = np.flatnonzero(~np.isfinite(values) | (np.abs(values) > MAX_MAGNITUDE))
    if bad.size:
        v = values[bad[0]]
        what = "a finite number" if not math.isfinite(v) else f"at most {MAX_MAGNITUDE:g}"
        raise TrajectoryError(f"must be {what}, got {float(v)!r}", locate(int(bad[0])), shown)


def _first(mask: np.ndarray, rows: np.ndarray) -> int | None:
    """The position of the earliest input row among those where ``mask`` holds."""
    hits = np.flatnonzero(mask)
    return None if hits.size == 0 else int(hits[np.argmin(rows[hits])])


def _name(labels: np.ndarray, codes: np.ndarray, k: int) -> str:
    return repr(str(labels[codes[k]]))


def _check_order(tr: Trajectories, fields: dict[str, str]) -> None:
    """Each robot's poses in increasing time, two or more; energy monotone."""
    t, row, seg = tr.t, tr.row, tr.segments
    same = np.ones(len(t), dtype=bool)
    same[seg[:-1]] = False  # row k continues the robot of row k-1
    dt = np.diff(t, prepend=np.nan)
    k = _first(same & (dt <= 0), row)
    if k is not None:
        who = f"robot {_name(tr.robot_labels, tr.robot, k)} of trial "
        who += _name(tr.trial_labels, tr.trial, k)
        if dt[k] == 0:
            msg = (
                f"duplicate pose: {who} has two poses at t={float(t[k])!r} "
                f"(the other: {tr.where(k - 1)})"
            )
        else:
            msg = (
                f"time goes back for {who}: t={float(t[k])!r} after t={float(t[k - 1])!r} "
                f"({tr.where(k - 1)}); each robot's poses must be in time order"
            )
        raise TrajectoryError(msg, tr.where(k), fields["t"])
    lone = seg[:-1][np.diff(seg) == 1]
    if lone.size:
        k = int(lone[np.argmin(row[lone])])
        raise TrajectoryError(
            f"robot {_name(tr.robot_labels, tr.robot, k)} of trial "
            f"{_name(tr.trial_labels, tr.trial, k)} has a single pose: a trajectory needs "
            "two or more",
            tr.where(k),
            fields["robot"],
        )
    if tr.energy is not None:
        _check_monotone(tr, same)


def _check_monotone(tr: Trajectories, same: np.ndarray) -> None:
    """The energy column rises or falls, per robot, never both."""
    assert tr.energy is not None
    step = np.where(same, np.sign(np.diff(tr.energy, prepend=np.nan)), 0.0)
    seg = tr.segments
    seg_id = np.cumsum(~same) - 1
    rises = np.bincount(seg_id, step > 0, len(seg) - 1) > 0
    falls = np.bincount(seg_id, step < 0, len(seg) - 1) > 0
    bad = []
    for s in np.flatnonzero(rises & falls):  # the first reversal of each such robot
        moves = seg[s] + np.flatnonzero(step[seg[s] : seg[s + 1]])
        turn = moves[np.flatnonzero(step[moves] != step[moves[0]])[0]]
        bad.append(int(turn))
    if bad:
        k = min(bad, key=lambda j: int(tr.row[j]))
        raise TrajectoryError(
            f"energy {'rises' if step[k] > 0 else 'falls'} after it "
            f"{'fell' if step[k] > 0 else 'rose'} for robot "
            f"{_name(tr.robot_labels, tr.robot, k)} of trial "
            f"{_name(tr.trial_labels, tr.trial, k)}: the energy column must be the energy "
            "used so far (never decreasing) or the energy left (never increasing)",
            tr.where(k),
            tr.energy_column,
        )


def _build(
    ids: Mapping[str, tuple[np.ndarray, Sequence[str]]],
    nums: dict[str, np.ndarray],
    method: tuple[np.ndarray, Sequence[str]] | None,
    energy: np.ndarray | None,
    energy_column: str | None,
    source: str,
    locate: Locator,
    fields: dict[str, str] | None = None,
) -> Trajectories:
    """Validate encoded columns (input order) and sort them by (trial, robot, t).

    ``method`` codes index its labels, ``""`` meaning none; ``fields`` maps a column to
    the name messages use for it (a bag's message field).
    """
    names = {c: c for c in (*TRAJECTORY_COLUMNS, "method")} | (fields or {})
    n = len(nums["t"])
    for c in _COORDS:
        _check_numbers(c, nums[c], locate, names[c])
    if energy is not None:
        _check_numbers(str(energy_column), energy, locate, str(energy_column))
    neg = np.flatnonzero(nums["t"] < 0)
    if neg.size:
        raise TrajectoryError(
            f"negative time: t must be >= 0, got {float(nums['t'][neg[0]])!r} (shift the clock so "
            "that the run starts at 0 or later)",
            locate(int(neg[0])),
            names["t"],
        )
    trial, trial_labels = _sorted_codes(*ids["trial"])
    robot, robot_labels = _sorted_codes(*ids["robot"])
    for c, (codes, labels) in (("trial", (trial, trial_labels)), ("robot", (robot, robot_labels))):
        empty = np.flatnonzero(labels == "")
        bad = np.flatnonzero(codes == empty[0]) if empty.size else empty
        if bad.size:
            raise TrajectoryError("required value is empty", locate(int(bad[0])), names[c])
    if method is None:
        mcodes, mlabels = np.full(n, -1, dtype=np.int32), np.array([], dtype=str)
    else:
        mcodes, mlabels = _sorted_codes(*method)
        if mlabels.size and mlabels[0] == "":  # "" sorts first: none recorded
            mcodes, mlabels = mcodes - 1, mlabels[1:]
    rows = np.arange(n, dtype=np.int64)
    # rows of one robot keep their input order, so that a time going back is seen
    order = np.lexsort((rows, robot, trial))
    tr = Trajectories(
        trial=trial[order],
        robot=robot[order],
        t=nums["t"][order],
        x=nums["x"][order],
        y=nums["y"][order],
        method=mcodes[order].astype(np.int32),
        energy=None if energy is None else energy[order],
        trial_labels=trial_labels,
        robot_labels=robot_labels,
        method_labels=mlabels,
        energy_column=energy_column,
        row=rows[order],
        source=source,
        locate=locate,
    )
    _check_order(tr, names)
    for arr in (tr.trial, tr.robot, tr.t, tr.x, tr.y, tr.method, tr.row, tr.energy):
        if arr is not None:
            arr.setflags(write=False)
    return tr


def pose_table(
    *,
    trial: Sequence[Any] | np.ndarray,
    robot: Sequence[Any] | np.ndarray,
    t: Sequence[float] | np.ndarray,
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    method: Sequence[Any] | np.ndarray | None = None,
    energy: Sequence[float] | np.ndarray | None = None,
    energy_column: str = "energy",
    source: str = "<poses>",
    locate: Locator | None = None,
    fields: dict[str, str] | None = None,
) -> Trajectories:
    """A validated pose table from in-memory columns (one entry per pose, in input order).

    Parameters
    ----------
    trial, robot : sequence of str (or of anything with a ``str``)
    t, x, y : sequence of float
    method : sequence of str, optional
        ``""`` (or None) where no method is recorded.
    energy : sequence of float, optional
        Named ``energy_column`` in messages.
    source : str
        For messages.
    locate : callable, optional
        Input row index -> where it is, for messages (default: ``"SOURCE, row I"``).
    fields : dict, optional
        Names for the columns in messages (e.g. ``{"x": "pose.position.x"}``).

    Raises
    ------
    TrajectoryError
        At the first invalid value or order (see the module docstring).

    Examples
    --------
    >>> tr = pose_table(trial=[1, 1], robot=["a", "a"], t=[0, 1], x=[0, 1], y=[0, 0])
    >>> len(tr), tr.robot_labels.tolist()
    (2, ['a'])
    """
    where: Locator = locate or (lambda i: f"{source}, row {i}")
    n = len(t)

    def text(values, name: str) -> tuple[np.ndarray, list[str]]:
        if len(values) != n:
            raise TrajectoryError(f"has {len(values)} values, expected {n}", source, name)
        seen: dict[str, int] = {}
        codes = np.fromiter(
            (seen.setdefault("" if v is None else str(v).strip(), len(seen)) for v in values),
            dtype=np.int32,
            count=n,
        )
        return codes, list(seen)

    def number(values, name: str) -> np.ndarray:
        if len(values) != n:
            raise TrajectoryError(f"has {len(values)} values, expected {n}", source, name)
        try:
            return np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            for i, v in enumerate(values):
                try:
                    float(v)
                except (TypeError, ValueError):
                    raise TrajectoryError(f"not a number: {v!r}", where(i), name) from None
            raise

    ids = {"trial": text(trial, "trial"), "robot": text(robot, "robot")}
    nums = {"t": number(t, "t"), "x": number(x, "x"), "y": number(y, "y")}
    meth = None if method is None else text(method, "method")
    en = None if energy is None else number(energy, energy_column)
    return _build(
        ids, nums, meth, en, energy_column if en is not None else None, source, where, fields
    )


# ---------------------------------------------------------------------------------------
# Reading files


class _Fallback(Exception):
    """The fast reader cannot vouch for this file: the reference reader names the problem."""


@dataclass(frozen=True)
class _Want:
    """The columns to read: the required ones, the method's and the energy's."""

    method: str | None
    energy: str | None

    @property
    def columns(self) -> list[str]:
        return [*TRAJECTORY_COLUMNS, *(c for c in (self.method, self.energy) if c is not None)]

    def kind(self, column: str) -> str:
        """``"id"``, ``"method"`` or ``"number"``."""
        if column == self.method:
            return "method"
        return "id" if column in _IDS else "number"

    def check(self) -> _Want:
        for c, role in ((self.method, "method"), (self.energy, "energy")):
            if c in TRAJECTORY_COLUMNS:
                raise LctInputError(f"{c!r} is a pose column: it cannot be the {role} column")
        if self.method is not None and self.method == self.energy:
            raise LctInputError(f"{self.method!r} cannot be both the method and the energy column")
        return self


def _missing(names: Sequence[str], wanted: Sequence[str], where: str, what: str) -> None:
    missing = [c for c in wanted if c not in names]
    if missing:
        raise TrajectoryError(
            f"missing column(s) {', '.join(missing)} ({what} has: {', '.join(names) or 'nothing'})",
            where,
            missing[0],
        )


def _float_cell(value: Any, where: str, field: str) -> float:
    """A number from a cell (text, or a JSON number); refuses empty, bool and others."""
    if value is None or (isinstance(value, str) and not value.strip()):
        raise TrajectoryError("required value is empty", where, field)
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise TrajectoryError(f"not a number: {value!r}", where, field)
    try:
        return float(value)
    except ValueError:
        raise TrajectoryError(f"not a number: {value!r}", where, field) from None


def _id_cell(value: Any, where: str, field: str, required: bool) -> str:
    if value is None or (isinstance(value, str) and not value.strip()):
        if required:
            raise TrajectoryError("required value is empty", where, field)
        return ""
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    if isinstance(value, dict | list | bool):
        raise TrajectoryError(f"expected text or a number, got {value!r}", where, field)
    return str(value).strip()


class _Rows:
    """Columns filled one record at a time by a reference reader."""

    def __init__(self, want: _Want):
        self.want = want
        self.cols: dict[str, list] = {c: [] for c in want.columns}
        self.lines: list[int] = []

    def add(self, record: dict[str, Any], where: str, line: int) -> None:
        for c, values in self.cols.items():
            kind = self.want.kind(c)
            v = record.get(c)
            values.append(
                _float_cell(v, where, c)
                if kind == "number"
                else _id_cell(v, where, c, kind == "id")
            )
        self.lines.append(line)

    def table(self, source: str) -> Trajectories:
        lines, cols, want = self.lines, self.cols, self.want
        return pose_table(
            trial=cols["trial"],
            robot=cols["robot"],
            t=cols["t"],
            x=cols["x"],
            y=cols["y"],
            method=cols[want.method] if want.method else None,
            energy=cols[want.energy] if want.energy else None,
            energy_column=want.energy or "energy",
            source=source,
            locate=lambda i: f"{source}, line {lines[i]}",
        )


def _read_text(path: Path, source: str) -> str:
    data = path.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise TrajectoryError(f"not UTF-8 text ({exc.reason})", f"{source}, line {line}") from None


def _csv_reference(path: Path, source: str, want: _Want) -> Trajectories:
    text = _read_text(path, source)
    with csv_fields_unbounded():  # fields of any length, as pyarrow's reader takes them
        return _csv_rows(csv.reader(io.StringIO(text, newline="")), source, want)


def _csv_rows(reader, source: str, want: _Want) -> Trajectories:
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise TrajectoryError("empty file: expected a header row", f"{source}, line 1") from None
    except csv.Error as exc:
        raise TrajectoryError(f"bad CSV: {exc}", f"{source}, line 1") from None
    _missing(header, want.columns, f"{source}, line 1", "the header")
    twice = [c for c in want.columns if header.count(c) > 1]
    if twice:
        raise TrajectoryError("appears twice in the header", f"{source}, line 1", twice[0])
    rows = _Rows(want)
    try:
        for cells in reader:
            if not any(c.strip() for c in cells):
                continue
            where = f"{source}, line {reader.line_num}"
            if len(cells) != len(header):
                raise TrajectoryError(
                    f"row has {len(cells)} fields, the header has {len(header)}", where
                )
            rows.add(dict(zip(header, cells, strict=True)), where, reader.line_num)
    except csv.Error as exc:
        raise TrajectoryError(f"bad CSV: {exc}", f"{source}, line {reader.line_num}") from None
    if not rows.lines:
        raise TrajectoryError("no poses: the file has a header only", source)
    return rows.table(source)


def _jsonl_reference(path: Path, source: str, want: _Want) -> Trajectories:
    rows = _Rows(want)
    required = [c for c in want.columns if c != want.method]
    for line, raw in enumerate(_read_text(path, source).split("\n"), start=1):
        if not raw.strip():
            continue
        where = f"{source}, line {line}"
        try:
            rec = parse_json(raw)
        except JSONTextError as exc:
            raise TrajectoryError(exc.message, where) from None
        if not isinstance(rec, dict):
            raise TrajectoryError("each line must be a JSON object", where)
        _missing(list(rec), required, where, "the line")
        rows.add(rec, where, line)
    if not rows.lines:
        raise TrajectoryError("empty file: no poses", source)
    return rows.table(source)


def _numpy(arr, dtype) -> np.ndarray:
    """A primitive arrow array without nulls as numpy, read from its data buffer
    (``to_numpy`` would import pandas, about a second)."""
    data = arr.buffers()[1]
    if data is None or len(arr) == 0:
        return np.zeros(0, dtype=dtype)
    return np.frombuffer(data, dtype=dtype)[arr.offset : arr.offset + len(arr)]


def _from_arrow(table, want: _Want, source: str, locate: Locator, strict: bool) -> Trajectories:
    """A pose table from a pyarrow table; with ``strict`` (Parquet) a wrong type or a null is
    an error here, otherwise (CSV, JSON) :class:`_Fallback` lets the reference name it."""
    import pyarrow as pa  # a dependency, but only the file readers need it
    import pyarrow.compute as pc

    def fail(message: str, arr, field: str):
        if not strict:
            raise _Fallback
        at = source if arr is None else locate(int(np.flatnonzero(arr.is_null())[0]))
        raise TrajectoryError(message, at, field)

    ids, nums = {}, {}
    method = energy = None
    for c in want.columns:
        arr = table.column(c).combine_chunks()
        kind = arr.type
        if pa.types.is_dictionary(kind):
            arr, kind = arr.cast(kind.value_type), kind.value_type
        if want.kind(c) == "number":
            if not (pa.types.is_integer(kind) or pa.types.is_floating(kind)):
                fail(f"column holds {kind}, expected numbers", None, c)
            if arr.null_count:
                fail("required value is empty", arr, c)
            values = _numpy(arr.cast(pa.float64()), np.float64)
            if c == want.energy:
                energy = values
            else:
                nums[c] = values
            continue
        if pa.types.is_integer(kind):
            arr = arr.cast(pa.string())
        elif pa.types.is_null(kind):
            arr = pa.nulls(len(arr), pa.string())
        elif not (pa.types.is_string(kind) or pa.types.is_large_string(kind)):
            fail(f"column holds {kind}, expected text", None, c)
        if arr.null_count:
            if c != want.method:
                fail("required value is empty", arr, c)
            arr = arr.fill_null("")
        enc = pc.dictionary_encode(arr)
        labels = [v.strip() for v in enc.dictionary.to_pylist()]
        codes = _numpy(enc.indices.cast(pa.int32()), np.int32)
        if c == want.method:
            method = (codes, labels)
        else:
            ids[c] = (codes, labels)
    return _build(ids, nums, method, energy, want.energy, source, locate)


def _csv_fast(path: Path, source: str, want: _Want) -> Trajectories:
    if not arrow_can_open(path):
        raise _Fallback  # the reference reader opens it with Python's open
    import pyarrow as pa
    import pyarrow.csv as pcsv

    with open(path, encoding="utf-8-sig", newline="") as fh:
        try:
            header = [h.strip() for h in next(csv.reader([fh.readline()]), [])]
        except (UnicodeDecodeError, csv.Error):
            raise _Fallback from None
    if not "".join(header) or len(set(header)) != len(header):
        raise _Fallback
    _missing(header, want.columns, f"{source}, line 1", "the header")
    types = {c: pa.float64() if want.kind(c) == "number" else pa.string() for c in want.columns}
    table = pcsv.read_csv(
        path,
        parse_options=pcsv.ParseOptions(newlines_in_values=True),
        convert_options=pcsv.ConvertOptions(
            column_types=types,
            include_columns=want.columns,
            null_values=[""],
            strings_can_be_null=False,
        ),
    )
    if table.num_rows == 0:
        raise _Fallback
    found: list[int] = []

    def locate(i: int) -> str:
        if not found:  # file lines of the data rows, as the reference counts them
            with csv_fields_unbounded(), open(path, encoding="utf-8-sig", newline="") as fh:
                reader = csv.reader(fh)
                next(reader, None)
                found.extend(reader.line_num for r in reader if any(c.strip() for c in r))
        return f"{source}, line {found[i]}"

    return _from_arrow(table, want, source, locate, False)


def _jsonl_fast(path: Path, source: str, want: _Want) -> Trajectories:
    if not arrow_can_open(path):
        raise _Fallback  # the reference reader opens it with Python's open
    import pyarrow as pa
    import pyarrow.json as pjson

    raws = _read_text(path, source).split("\n")
    lines = [k for k, raw in enumerate(raws, start=1) if raw.strip()]
    if not lines or any(not raws[k - 1].lstrip().startswith("{") for k in lines):
        raise _Fallback  # blank-only, or a line that is no object: the reference says which
    if any(json_too_deep(raws[k - 1]) for k in lines):
        raise _Fallback  # pyarrow's parser would crash on it: the reference refuses it
    table = pjson.read_json(path, parse_options=pjson.ParseOptions(newlines_in_values=False))
    names = table.column_names
    if table.num_rows != len(lines) or any(
        c not in names for c in want.columns if c != want.method
    ):
        raise _Fallback
    if want.method is not None and want.method not in names:
        table = table.append_column(want.method, pa.nulls(table.num_rows, pa.string()))
    return _from_arrow(table, want, source, lambda i: f"{source}, line {lines[i]}", False)


def _parquet(path: Path, source: str, want: _Want) -> Trajectories:
    import pyarrow as pa
    import pyarrow.parquet as pq

    # a name pyarrow cannot encode: the file's bytes, read with Python's open
    where = path if arrow_can_open(path) else pa.BufferReader(Path(path).read_bytes())
    try:
        schema = pq.read_schema(where)
        _missing(schema.names, want.columns, source, "the schema")
        table = pq.read_table(where, columns=want.columns)
    except pa.ArrowException as exc:
        detail = " ".join(str(exc).split())
        raise TrajectoryError(f"not a readable Parquet file ({detail})", source) from None
    if table.num_rows == 0:
        raise TrajectoryError("empty table: no poses", source)
    return _from_arrow(table, want, source, lambda i: f"{source}, row {i + 1}", True)


def read_trajectories(
    path: str | Path,
    *,
    method_column: str | None = None,
    energy_column: str | None = None,
) -> Trajectories:
    """Read a pose table from CSV, JSON Lines (``.jsonl``, ``.ndjson``) or Parquet.

    Parameters
    ----------
    path : str or Path
    method_column : str, optional
        The column of methods (none read when None; then no pose records a method).
    energy_column : str, optional
        A column of energy (see the module docstring), read as :attr:`Trajectories.energy`.

    Raises
    ------
    TrajectoryError
        Naming the file, line (Parquet: row) and field of the first problem.
    LctInputError
        If the method or energy column is a pose column, or both are one column.
    FileNotFoundError, IsADirectoryError, PermissionError
        If the file cannot be opened.
    """
    path = Path(path)
    source = str(path)
    suffix = path.suffix.lower()
    if suffix not in TRAJECTORY_SUFFIXES:
        raise TrajectoryError(
            f"unknown pose table type {path.suffix!r}: use .csv, .jsonl, .ndjson or .parquet",
            source,
        )
    want = _Want(method_column, energy_column).check()
    with open(path, "rb"):  # missing, unreadable or a directory: the OSError says so
        pass
    if suffix == ".parquet":
        return _parquet(path, source, want)
    import pyarrow as pa

    fast, reference = (
        (_csv_fast, _csv_reference) if suffix == ".csv" else (_jsonl_fast, _jsonl_reference)
    )
    try:
        return fast(path, source, want)
    except (_Fallback, pa.ArrowException):
        pass
    return reference(path, source, want)
