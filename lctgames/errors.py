"""Exceptions for a user's mistakes.

Every error a user can cause by giving bad input derives from :class:`LctInputError`
(a :class:`ValueError`), so the CLI can print its one-line message and exit with status 2
instead of a traceback.
"""

from __future__ import annotations

__all__ = [
    "LctInputError",
    "EventDataError",
    "GameFileError",
    "TreeTooLargeError",
    "LctDeprecationWarning",
]


class LctInputError(ValueError):
    """Bad input from a user: a file, a field or an option value."""


class GameFileError(LctInputError):
    """A game file (JSON, .nfg, .efg) that cannot be read or is invalid."""


class TreeTooLargeError(LctInputError):
    """A game tree that would exceed the node limit (``max_nodes``) it was asked to keep.

    Raised before anything is allocated; the CLI then checks the reduction along the
    stationary paths instead of the tree.

    Attributes
    ----------
    max_nodes : int
        The limit.
    conflict : int
        The conflict (1-based) whose level would cross it.
    """

    def __init__(self, message: str, max_nodes: int = 0, conflict: int = 0):
        super().__init__(message)
        self.max_nodes = max_nodes
        self.conflict = conflict


class EventDataError(LctInputError):
    """Invalid conflict-event data.

    Attributes
    ----------
    source : str
        The file (or ``"<events>"`` for in-memory data).
    row : int or None
        Line number in the file (the CSV header is line 1) or, for in-memory data,
        the 0-based row index.
    field : str or None
        The column at fault.
    """

    def __init__(
        self,
        message: str,
        source: str = "<events>",
        row: int | None = None,
        field: str | None = None,
    ):
        where = source
        if row is not None:
            where += f", line {row}" if source != "<events>" else f", row {row}"
        if field is not None:
            where += f", field '{field}'"
        super().__init__(f"{where}: {message}")
        self.source = source
        self.row = row
        self.field = field


class LctDeprecationWarning(FutureWarning):
    """A deprecated spelling kept for one release (a sweep task's old parameter name); the
    CLI prints its message once on stderr after the command succeeded."""
