"""Writing event logs: CSV and JSON Lines (:func:`write_events`), atomically."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.errors import LctInputError
from lctgames.events.columns import (
    EVENT_SUFFIXES,
    JSONL_SUFFIXES,
    OPTIONAL_COLUMNS,
    REQUIRED_COLUMNS,
    STRING_COLUMNS,
)
from lctgames.events.log import EventLog

__all__ = ["write_events"]


def _present_columns(log: EventLog) -> list[str]:
    return list(REQUIRED_COLUMNS) + [c for c in OPTIONAL_COLUMNS if log.has(c)]


def _cell(data: dict, col: str, i: int):
    v = data[col][i]
    if col in STRING_COLUMNS:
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
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in EVENT_SUFFIXES:
        raise LctInputError(
            f"{path}: unknown event file type {path.suffix!r}: use .csv, .jsonl or .ndjson"
        )
    cols = _present_columns(log)
    data = {c: getattr(log, c) for c in cols}
    if suffix in JSONL_SUFFIXES:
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
        if c in STRING_COLUMNS:
            as_text.append(v.astype(str))
        elif c == "group_size":
            as_text.append(np.where(v > 0, v.astype(str), ""))
        else:
            as_text.append(np.array(["" if math.isnan(x) else repr(float(x)) for x in v.tolist()]))
    for row in zip(*as_text, strict=True):
        writer.writerow(row)
    atomic_write_text(path, buf.getvalue())
