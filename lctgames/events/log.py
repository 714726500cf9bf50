"""The event-log data object, :class:`EventLog` (validated when it is built), and its
intervals.

:func:`intervals` gives each event's active and passive interval (derived while the log
was validated); :func:`with_horizon` applies a horizon given from outside (the CLI's
``--horizon``) like a ``horizon`` column (thesis ch. 3; docs/pipeline.md §1).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import POSITIVE
from lctgames.errors import EventDataError
from lctgames.events.checks import Inconsistency, check_policy, validate
from lctgames.events.columns import (
    ALL_COLUMNS,
    ROW_REF,
    STRING_COLUMNS,
    Column,
    InvalidRow,
    categorical_column,
    compact_codes,
    float_column,
)
from lctgames.events.timeline import Intervals, make_intervals, passive_times

__all__ = ["EventLog", "intervals", "with_horizon"]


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
    on_inconsistent : {"error", "drop", "own", "opponent"}
        What to do with rows whose ``opponent_method`` contradicts the opponent's own row
        of their conflict (:data:`lctgames.events.checks.INCONSISTENT_POLICIES`); with a
        policy other than ``error`` the rows found and what was done with them are in
        :attr:`inconsistent`.

    Attributes
    ----------
    inconsistent : Inconsistency or None
        The contradicting rows a policy let through (None: there were none).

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
        "_policy",
        "inconsistent",
    )
    # (set by _setup from the validation, which sorts the rows and derives intervals)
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
    _policy: str
    inconsistent: Inconsistency | None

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
        on_inconsistent: str = "error",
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
        cats = {name: categorical_column(given[name], name, n, source) for name in STRING_COLUMNS}
        nums = {
            name: float_column(values, name, n, source)
            for name, values in (
                ("start", start),
                ("resolved", resolved),
                ("cost", cost),
                ("horizon", horizon),
                ("group_size", group_size),
            )
        }
        self._setup(cats, nums, source, lines, None, on_inconsistent)

    @classmethod
    def from_encoded(
        cls,
        cats: Mapping[str, tuple[np.ndarray, np.ndarray]],
        nums: Mapping[str, np.ndarray],
        source: str,
        lines: ArrayLike | None = None,
        line_finder: Callable[[], ArrayLike] | None = None,
        on_inconsistent: str = "error",
    ) -> EventLog:
        """A log from encoded columns (the readers' path), validated.

        Parameters
        ----------
        cats : mapping column -> (codes, labels)
            Every identifier column (:data:`~lctgames.events.columns.STRING_COLUMNS`) as
            ``int32`` codes into sorted unique labels (``""``: unknown).
        nums : mapping column -> ndarray
            Every numeric column as floats (NaN: unknown; ``group_size`` 0 or NaN).
        source : str
            For error messages.
        lines : array_like of int, optional
            File line of each row.
        line_finder : callable, optional
            Returns the lines when first needed (an error message, :attr:`lines`).
        on_inconsistent : str
            As the constructor's.

        Raises
        ------
        EventDataError
            As the constructor.
        """
        self = object.__new__(cls)
        self._setup(cats, nums, source, lines, line_finder, on_inconsistent)
        return self

    def _setup(self, cats, nums, source, lines, line_finder, on_inconsistent) -> None:
        self._policy = check_policy(on_inconsistent)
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
            checked = validate(self._codes, self._labels, self._nums, self._policy)
        except InvalidRow as bad:
            self._raise(bad)
        self._order = checked.order
        self._intervals = checked.intervals
        self.inconsistent = checked.inconsistent
        if self.inconsistent is not None:
            self._settle(self.inconsistent)
        self._nums["group_size"] = np.where(np.isnan(gs), 0, gs).astype(np.int64)
        for arr in (*self._codes.values(), *self._labels.values(), *self._nums.values()):
            arr.setflags(write=False)
        used = set(self._labels["method"].tolist()) | set(self._labels["opponent_method"].tolist())
        self._methods = tuple(sorted(used - {""}))

    def _settle(self, found: Inconsistency) -> None:
        """Apply the policy to the contradicting rows (``own``: nothing to do)."""
        rows = found.rows
        if found.policy == "drop":
            for name in ("opponent", "opponent_method"):
                codes, labels = self._codes[name], self._labels[name]
                if labels[0] != "":  # sorted: "" comes first when present
                    codes, labels = codes + 1, np.r_[np.array([""]), labels]
                codes = codes.astype(np.int32)
                codes[rows] = 0
                self._codes[name], self._labels[name] = compact_codes(codes, labels)
        elif found.policy == "opponent":
            codes, labels = self._codes["opponent_method"], self._labels["opponent_method"]
            text = labels[codes].astype(object)
            text[rows] = found.labels[found.methods]
            self._codes["opponent_method"], self._labels["opponent_method"] = categorical_column(
                text.astype(str), "opponent_method", len(text), self.source
            )

    # -- errors ----------------------------------------------------------------------
    def _find_lines(self) -> np.ndarray | None:
        # the fast readers find the file lines only when a message or a caller needs them
        if self._lines is None and self._line_finder is not None:
            self._lines = np.asarray(self._line_finder(), dtype=np.int64)
            self._line_finder = None
        return self._lines

    def line(self, i: int) -> int:
        """File line of row ``i`` (its index for in-memory data), for messages."""
        lines = self._find_lines()
        return int(lines[i]) if lines is not None else int(i)

    def _where(self, i: int) -> str:
        # the same word as EventDataError uses for the row the message is about
        return f"{'row' if self.source == '<events>' else 'line'} {self.line(i)}"

    def _raise(self, bad: InvalidRow):
        row = None if bad.index is None else self.line(int(bad.index))
        message = bad.message
        for j in bad.refs:
            message = message.replace(ROW_REF, self._where(int(j)), 1)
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
        return self._find_lines()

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
        cats = {k: (self._codes[k][mask], self._labels[k]) for k in STRING_COLUMNS}
        nums = {k: v[mask] for k, v in self._nums.items()}
        gs = nums["group_size"].astype(float)
        gs[gs == 0] = np.nan
        nums["group_size"] = gs
        lines = self.lines
        cats = {k: compact_codes(*v) for k, v in cats.items()}  # labels of the rows kept only
        kept = None if lines is None else lines[mask]
        return EventLog.from_encoded(cats, nums, self.source, kept, on_inconsistent=self._policy)

    def __repr__(self) -> str:
        return (
            f"EventLog({len(self)} events, {len(self.trials)} trials, "
            f"methods={self.methods}, source={self.source!r})"
        )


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
    passive = passive_times(
        log._codes["trial"], log._codes["robot"], log._order, log.start, log.resolved, log.horizon
    )
    log._intervals = make_intervals(log.resolved - log.start, passive)
    return log._intervals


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
            log.line(i),
            "resolved",
        )
    return log._replace(horizon=np.full(len(log), T))
