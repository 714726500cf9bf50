"""Reading event logs: CSV and JSON Lines (:func:`read_events`).

:func:`read_events` parses with pyarrow's CSV and JSON readers, streamed in blocks, and
keeps identifiers as integer codes (pyarrow's dictionary encoding), so no
Python object is made per row or per cell; validation is vectorized over those codes.
If pyarrow cannot read the file, or anything in it is invalid, the file is read again by
the reference reader (:mod:`csv` / :mod:`json`, one row at a time into column arrays),
which defines what is valid and names the file, line and field of the first problem.  So
the fast path never accepts what the reference rejects, and every message is as precise
as before.  Both read CSV fields of any length (:func:`lctgames.core.io.csv_fields_unbounded`),
and a JSON line nested deeper than :data:`lctgames.core.io.MAX_JSON_DEPTH` levels never
reaches pyarrow (its parser crashes the process on 30 000 levels) and is refused by the
reference, naming the line; extra fields are otherwise ignored, whatever they hold.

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
validation (all checks of :mod:`lctgames.events`) + game is 1.7x (rows in time order) to
1.9x (shuffled rows) the csv.reader pass, at 330 MB peak RSS of the process (before: 21x, 1.3 GB).
"""

from __future__ import annotations

import csv
import io
import math
from array import array
from pathlib import Path

import numpy as np

from lctgames.core.io import (
    MAX_JSON_DEPTH,
    JSONTextError,
    arrow_can_open,
    csv_fields_unbounded,
    parse_json,
)
from lctgames.core.validation import MAX_MAGNITUDE, check_label
from lctgames.errors import EventDataError, LctInputError
from lctgames.events.checks import check_policy
from lctgames.events.columns import (
    ALL_COLUMNS,
    EVENT_SUFFIXES,
    JSONL_SUFFIXES,
    NUMERIC_COLUMNS,
    REQUIRED_COLUMNS,
    STRING_COLUMNS,
    UTF8_BOM,
    normalise_codes,
)
from lctgames.events.log import EventLog

__all__ = ["read_events", "read_csv_reference", "read_jsonl_reference"]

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

    def __init__(self, source: str, on_inconsistent: str = "error"):
        self.source = source
        self.policy = on_inconsistent
        self.index: dict[str, dict[str, int]] = {c: {} for c in STRING_COLUMNS}
        self.codes = {c: array("i") for c in STRING_COLUMNS}
        self.nums = {c: array("d") for c in NUMERIC_COLUMNS}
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
        for c in STRING_COLUMNS:
            raw = self.codes[c]
            codes = np.frombuffer(raw, dtype=np.int32) if raw else np.zeros(n, np.int32)
            cats[c] = normalise_codes(codes, list(self.index[c]) or [""])
        for c in NUMERIC_COLUMNS:
            vals = self.nums[c]
            nums[c] = np.frombuffer(vals, dtype=float).copy() if vals else np.full(n, np.nan)
        lines = np.frombuffer(self.lines, np.int64)
        return EventLog.from_encoded(cats, nums, self.source, lines, on_inconsistent=self.policy)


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


def read_csv_reference(data: bytes, source: str, on_inconsistent: str = "error") -> EventLog:
    """Read CSV event data with :mod:`csv`, one row at a time: the reference reader.

    It defines which files are valid (:func:`read_events` reads with pyarrow and hands
    over to it on anything unusual or invalid) and names the line and field of the first
    problem.

    Parameters
    ----------
    data : bytes
        The file's content (UTF-8, an optional byte-order mark).
    source : str
        The file name, for messages.
    on_inconsistent : str
        As :class:`~lctgames.events.EventLog`'s.

    Raises
    ------
    EventDataError
        Naming ``source``, the line and the field of the first problem.
    """
    with csv_fields_unbounded():
        reader = csv.reader(io.StringIO(_decode(data, source), newline=""))
        return _read_csv_rows(reader, source, on_inconsistent)


def _read_csv_rows(reader, source: str, on_inconsistent: str) -> EventLog:
    try:
        header = next(reader)
    except StopIteration:
        raise EventDataError("empty file: expected a header row", source, 1, None) from None
    except csv.Error as exc:
        raise EventDataError(f"bad CSV: {exc}", source, reader.line_num or 1, None) from None
    header = _check_header(header, source)
    width = len(header)
    b = _Builder(source, on_inconsistent)
    text_cols = [(c, header.index(c)) for c in STRING_COLUMNS if c in header]
    num_cols = [(c, header.index(c), c in REQUIRED_COLUMNS) for c in NUMERIC_COLUMNS if c in header]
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


def _json_text(v, source: str, line: int, c: str) -> str:
    """An identifier of a JSON line as its label ("" for unknown)."""
    if v is None or (isinstance(v, str) and v.strip() == ""):
        if c in REQUIRED_COLUMNS:
            raise EventDataError("required value is empty", source, line, c)
        return ""
    try:
        return check_label(c, v.strip() if isinstance(v, str) else v)
    except LctInputError as exc:
        raise EventDataError(str(exc).removeprefix(f"{c} "), source, line, c) from None


def _json_number(v, source: str, line: int, c: str) -> float:
    """A numeric field of a JSON line (NaN for unknown)."""
    required = c in REQUIRED_COLUMNS
    if v is None:
        if required:
            raise EventDataError("required value is empty", source, line, c)
        return math.nan
    if isinstance(v, bool) or not isinstance(v, int | float | str):
        raise EventDataError(f"not a number: {v!r:.60}", source, line, c)
    if isinstance(v, str):
        return _parse_float(v, source, line, c, required)
    try:
        fv = float(v)
    except OverflowError:  # an integer beyond the float range
        digits = int(int(v).bit_length() * math.log10(2)) + 1
        raise EventDataError(
            f"must be at most {MAX_MAGNITUDE:g} (use larger units), got an integer of about "
            f"{digits} digits",
            source,
            line,
            c,
        ) from None
    if not math.isfinite(fv):
        raise EventDataError(f"must be a finite number, got {v!r}", source, line, c)
    return fv


def read_jsonl_reference(data: bytes, source: str, on_inconsistent: str = "error") -> EventLog:
    """Read JSON Lines event data with :mod:`json`, one line at a time: the reference
    reader (see :func:`read_csv_reference`).

    Identifiers are strings or numbers (``7`` is the label ``"7"``); a boolean, a list or
    an object is refused, as is a line nested deeper than
    :data:`~lctgames.core.io.MAX_JSON_DEPTH` levels.

    Raises
    ------
    EventDataError
        Naming ``source``, the line and the field of the first problem.
    """
    b = _Builder(source, on_inconsistent)
    nums, lines = b.nums, b.lines
    for line, raw in _json_lines(_decode(data, source)):
        try:
            rec = parse_json(raw)
        except JSONTextError as exc:
            raise EventDataError(exc.message, source, line, None) from None
        if not isinstance(rec, dict):
            raise EventDataError("each line must be a JSON object", source, line, None)
        missing = [c for c in REQUIRED_COLUMNS if c not in rec]
        if missing:
            raise EventDataError(
                f"missing required field(s) {', '.join(missing)}", source, line, missing[0]
            )
        for c in STRING_COLUMNS:
            b.text(c, _json_text(rec.get(c), source, line, c))
        for c in NUMERIC_COLUMNS:
            nums[c].append(_json_number(rec.get(c), source, line, c))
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
        self.labels = {c: {} for c in STRING_COLUMNS}
        self.parts = {c: [] for c in present}

    def add_text(self, column: str, arr) -> None:
        import pyarrow as pa  # heavy: imported where a file is read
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
        import pyarrow as pa  # heavy: imported where a file is read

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

    def log(self, source: str, n: int, line_finder, on_inconsistent: str) -> EventLog:
        cats, nums = {}, {}
        for c in STRING_COLUMNS:
            if c in self.present:
                parts = self.parts.pop(c)  # freed as soon as joined
                codes = np.concatenate(parts) if parts else np.zeros(0, np.int32)
                del parts
                cats[c] = normalise_codes(codes, list(self.labels[c]) or [""])
            else:
                cats[c] = (np.zeros(n, dtype=np.int32), np.array([""]))
        for c in NUMERIC_COLUMNS:
            if c in self.present:
                parts = self.parts.pop(c)
                nums[c] = np.concatenate(parts) if parts else np.zeros(0)
                del parts
            else:
                nums[c] = np.full(n, np.nan)
        try:
            return EventLog.from_encoded(cats, nums, source, None, line_finder, on_inconsistent)
        except EventDataError:
            raise _Fallback from None


def _csv_lines(path: Path):
    """File lines of the data rows, as the reference reader counts them."""
    with csv_fields_unbounded(), open(path, encoding="utf-8-sig", newline="") as fh:
        reader = csv.reader(fh)
        next(reader, None)
        return [reader.line_num for row in reader if row and any(cell.strip() for cell in row)]


def _check_utf8(data: bytes) -> None:
    """Validate the whole buffer as UTF-8 without copying it (the reference decodes
    everything, so the fast path must not accept what it would reject)."""
    import pyarrow as pa  # heavy: imported where a file is read

    offsets = pa.py_buffer(np.array([0, len(data)], dtype=np.int64))
    text = pa.Array.from_buffers(pa.large_string(), 1, [None, offsets, pa.py_buffer(data)])
    text.validate(full=True)  # ArrowInvalid on bad UTF-8: the reference names the line


def _read_csv_fast(path: Path, source: str, on_inconsistent: str) -> EventLog:
    """pyarrow's streaming CSV reader, straight from the file (never all of it in memory).

    Every column is converted, extra ones as strings, so that pyarrow checks the UTF-8
    of every field (the header line is decoded here); quoted fields may hold newlines.
    """
    if not arrow_can_open(path):
        raise _Fallback  # the reference reader opens it with Python's open
    import pyarrow as pa  # heavy: imported where a file is read
    import pyarrow.csv as pcsv

    with open(path, "rb") as fh:
        head = fh.readline()
    if head.startswith(UTF8_BOM):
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
    types = {h: (pa.float64() if h in NUMERIC_COLUMNS else pa.string()) for h in names}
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
            if c in STRING_COLUMNS:
                cols.add_text(c, arr)
            else:
                cols.add_number(c, arr)
        n += batch.num_rows
    del reader
    pa.default_memory_pool().release_unused()  # the columns are numpy arrays now
    return cols.log(source, n, lambda: _csv_lines(path), on_inconsistent)


def _may_nest_too_deep(piece: bytes) -> bool:
    """Whether a line of ``piece`` (whole lines) nests deeper than
    :data:`~lctgames.core.io.MAX_JSON_DEPTH`: only lines with more opening brackets than
    that can, and only those are scanned (brackets in strings do not count)."""
    if piece.count(b"[") + piece.count(b"{") <= MAX_JSON_DEPTH:
        return False
    buf = np.frombuffer(piece, dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)
    opens = np.flatnonzero((buf == 91) | (buf == 123))
    per_line = np.bincount(np.searchsorted(ends, opens), minlength=ends.size + 1)
    for k in np.flatnonzero(per_line > MAX_JSON_DEPTH).tolist():
        a = int(ends[k - 1]) + 1 if k else 0
        b = int(ends[k]) if k < ends.size else len(piece)
        try:
            parse_json(piece[a:b].decode("utf-8"))
        except JSONTextError:
            return True
    return False


def _scan_jsonl(path: Path) -> int:
    """Lines of a JSON Lines file, read in chunks; :class:`_Fallback` unless every line
    starts with "{" (blank lines, two objects on a line, indentation: the reference
    decides), if it is not UTF-8 (the reference names the line) or if a line nests too
    deep for pyarrow (the reference refuses it)."""
    n = starts = 0
    rest = b""
    with open(path, "rb") as fh:
        first = True
        while chunk := fh.read(16 << 20):
            if first and chunk.startswith(UTF8_BOM):
                chunk = chunk[3:]
            first = False
            data = rest + chunk
            cut = data.rfind(b"\n") + 1
            piece, rest = data[:cut], data[cut:]
            if piece:
                _check_utf8(piece)  # cut after a newline: never inside a UTF-8 sequence
                if _may_nest_too_deep(piece):
                    raise _Fallback
                n += piece.count(b"\n")
                starts += (piece[:1] == b"{") + piece.count(b"\n{", 0, len(piece) - 1)
    if rest:
        _check_utf8(rest)
        if _may_nest_too_deep(rest):
            raise _Fallback
        n += 1
        starts += rest[:1] == b"{"
    if n == 0 or starts != n:
        raise _Fallback
    return n


def _read_jsonl_fast(path: Path, source: str, on_inconsistent: str) -> EventLog:
    """pyarrow's JSON reader (streaming where this pyarrow has it), batch by batch."""
    import pyarrow as pa  # heavy: imported where a file is read
    import pyarrow.json as pjson

    if not arrow_can_open(path):
        raise _Fallback  # the reference reader opens it with Python's open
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
            if c in STRING_COLUMNS:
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

    return cols.log(source, n, lines, on_inconsistent)


def read_events(path: str | Path, on_inconsistent: str = "error") -> EventLog:
    """Read an event log from CSV (``.csv``) or JSON Lines (``.jsonl``, ``.ndjson``).

    A UTF-8 byte-order mark, CRLF line ends, quoted fields, extra columns (ignored) and
    any Unicode identifiers are accepted; so are blank lines.  See the module docstring
    for the fast path and its reference.

    Parameters
    ----------
    path : str or Path
    on_inconsistent : {"error", "drop", "own", "opponent"}
        What to do with rows whose ``opponent_method`` contradicts the opponent's own row
        of their conflict (:data:`lctgames.events.checks.INCONSISTENT_POLICIES`; the
        log's :attr:`~lctgames.events.EventLog.inconsistent` says what was found).

    Raises
    ------
    EventDataError
        Naming the file, line and field of the first problem found.
    FileNotFoundError, IsADirectoryError, PermissionError
        If the file cannot be opened.
    """
    check_policy(on_inconsistent)
    path = Path(path)
    source = str(path)
    suffix = path.suffix.lower()
    if suffix not in EVENT_SUFFIXES:
        raise EventDataError(
            f"unknown event file type {path.suffix!r}: use .csv, .jsonl or .ndjson", source
        )
    jsonl = suffix in JSONL_SUFFIXES
    with open(path, "rb"):  # missing, unreadable or a directory: the OSError says so
        pass
    try:
        import pyarrow as pa  # heavy: imported where a file is read

        try:
            return (_read_jsonl_fast if jsonl else _read_csv_fast)(path, source, on_inconsistent)
        except (_Fallback, pa.ArrowException):
            pass
    except ImportError:  # pragma: no cover - pyarrow is a dependency
        pass
    data = path.read_bytes()
    return (read_jsonl_reference if jsonl else read_csv_reference)(data, source, on_inconsistent)
