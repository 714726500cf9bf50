"""The columns of an event log and their encoding (see :mod:`lctgames.events`).

Column names, identifier columns as integer codes into sorted string labels, numeric
columns as float arrays, and the exception a check raises at a row index
(:class:`InvalidRow`, turned into an :class:`~lctgames.errors.EventDataError` naming the
file line by :class:`~lctgames.events.log.EventLog`).  The lowest module of
:mod:`lctgames.events`: the checks, the log, the readers and the writer share these.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from lctgames.errors import EventDataError

REQUIRED_COLUMNS = ("trial", "robot", "start", "resolved", "method", "cost")
OPTIONAL_COLUMNS = ("opponent", "opponent_method", "horizon", "state", "group_size")
ALL_COLUMNS = REQUIRED_COLUMNS + OPTIONAL_COLUMNS
EVENT_SUFFIXES = (".csv", ".jsonl", ".ndjson")
#: Identifier columns (held as integer codes into sorted string labels).
STRING_COLUMNS = ("trial", "robot", "method", "opponent", "opponent_method", "state")
#: Numeric columns (held as float arrays; NaN where unknown).
NUMERIC_COLUMNS = ("start", "resolved", "cost", "horizon", "group_size")
#: The suffixes of JSON Lines event files (the others are CSV).
JSONL_SUFFIXES = (".jsonl", ".ndjson")
#: The UTF-8 byte-order mark a file may start with.
UTF8_BOM = b"\xef\xbb\xbf"

__all__ = [
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "ALL_COLUMNS",
    "EVENT_SUFFIXES",
    "Column",
]


def normalise_codes(codes: np.ndarray, labels) -> tuple[np.ndarray, np.ndarray]:
    """Codes into sorted unique string labels (so code order is string order).

    Parameters
    ----------
    codes : ndarray of int
        Indices into ``labels``.
    labels : sequence
        The labels (made strings); repeated labels merge into one code.

    Returns
    -------
    codes, labels : ndarray
        ``int32`` codes into the sorted unique labels (``[""]`` when there are none).
    """
    labels = np.asarray([str(v) for v in labels] if not _is_str_array(labels) else labels)
    if labels.size == 0:
        return np.zeros(len(codes), dtype=np.int32), np.array([""])
    uniq, remap = np.unique(labels, return_inverse=True)
    codes = remap.astype(np.int32)[codes] if len(codes) else np.zeros(0, dtype=np.int32)
    return codes, uniq


def compact_codes(codes: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(codes, labels)`` without the labels no row uses (a subset of rows keeps its
    parent's labels otherwise); the order of the labels kept is unchanged."""
    if len(codes) == 0:
        return codes, labels[labels == ""] if (labels == "").any() else np.array([""])
    used = np.bincount(codes, minlength=len(labels)) > 0
    if used.all():
        return codes, labels
    table = (np.cumsum(used) - 1).astype(np.int32)
    return table[codes], labels[used]


def _is_str_array(x) -> bool:
    return isinstance(x, np.ndarray) and x.dtype.kind == "U"


def categorical_column(
    values: Any, name: str, n: int, source: str
) -> tuple[np.ndarray, np.ndarray]:
    """``(codes, labels)`` of an identifier column given as a sequence ("" = unknown).

    ``None`` (the column not given) is unknown throughout.  Values are made strings.

    Raises
    ------
    EventDataError
        If the column does not have ``n`` values (naming ``source`` and ``name``).
    """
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
    return normalise_codes(codes.reshape(-1), labels)


def float_column(values: Any, name: str, n: int, source: str) -> np.ndarray:
    """A numeric column given as a sequence, as a float array (``None``: NaN throughout).

    Raises
    ------
    EventDataError
        For an entry that is not a number, or if the column does not have ``n`` values
        (naming ``source``, the entry's index and ``name``).
    """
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


def stable_order(key: np.ndarray, by: np.ndarray | None = None) -> np.ndarray:
    """Indices sorting by integer ``key``, ties kept in the order ``by`` (or row order).

    Keys with fewer than 2^16 distinct values are sorted as ``uint16`` (numpy's radix sort).
    """
    idx = np.arange(len(key)) if by is None else by
    k = key[idx]
    if len(k) and k.min() >= 0 and k.max() < 2**16:
        k = k.astype(np.uint16)
    return idx[np.argsort(k, kind="stable")]


#: Where another row's line goes in a validation message (one per entry of ``refs``).
ROW_REF = "\x00"
#: The largest group size (robots in a trial, stored as integers).
MAX_GROUP_SIZE = 2**31 - 1


class InvalidRow(Exception):
    """A validation failure at a row index (turned into an :class:`EventDataError`).

    Parameters
    ----------
    message : str
        What is wrong; each :data:`ROW_REF` in it becomes the line of the next row of
        ``refs``.
    index : int or None
        The row the message is about (None: the whole log).
    field : str or None
        The column.
    refs : sequence of int
        Other rows the message names.
    """

    def __init__(self, message: str, index: int | None, field: str | None, refs=()):
        super().__init__(message)
        self.message, self.index, self.field, self.refs = message, index, field, tuple(refs)


#: One column of an event log as given: one value per row.
Column = Sequence[Any] | np.ndarray
