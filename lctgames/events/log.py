"""The event-log data object: :class:`EventLog` (validated when it is built)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import EventDataError
from lctgames.events.checks import _validate
from lctgames.events.columns import (
    _REF,
    _STRING,
    ALL_COLUMNS,
    Column,
    _categorical,
    _compact,
    _float_column,
    _Invalid,
)

if TYPE_CHECKING:
    from lctgames.events.timeline import Intervals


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
