"""Two-player matrix games with labelled strategies, and the JSON game file.

A :class:`MatrixGame` is a small immutable object holding the row player's payoff
matrix ``A``, the column player's payoff matrix ``B`` and the labels of both players'
strategies (coordination methods).  For the homogeneous robots of an LCT task the game
is symmetric, ``B = A.T``; :meth:`MatrixGame.symmetric` builds such a game.

The JSON game file (documented in the README) is::

    {"methods": ["noise", "repel"], "A": [[...], [...]], "B": [[...], [...]]}

with ``B`` optional (absent means symmetric, ``B = A.T``).  A game with different row
and column strategies may add ``"col_methods"``.  Extra keys (``lctgames build`` writes
``lct`` with the per-cell statistics and both payoff matrices) are kept in
:attr:`MatrixGame.meta`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.io import atomic_write_text, read_json_file
from lctgames.core.validation import check_label, check_magnitudes, check_number
from lctgames.errors import GameFileError, LctInputError

if TYPE_CHECKING:
    import nashpy

__all__ = ["MatrixGame", "load_game", "save_game", "game_from_dict"]


def _as_matrix(values: ArrayLike, name: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise LctInputError(f"{name} must be a 2-D array of numbers: {exc}") from None
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise LctInputError(f"{name} must be a non-empty 2-D matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise LctInputError(f"{name} must be finite, got {arr[bad]} at {name}{list(bad)}")
    check_magnitudes(name, arr)  # payoffs are multiplied and summed: keep them in range
    arr.setflags(write=False)
    return arr


def _labels(values: Any, n: int, name: str) -> tuple[str, ...]:
    if values is None:
        return tuple(f"s{i}" for i in range(n))
    if isinstance(values, str | bytes | dict) or not isinstance(values, Sequence | np.ndarray):
        raise LctInputError(f"{name} must be a list of labels, got {values!r:.60}")
    labels = tuple(check_label(f"{name}[{k}]", v) for k, v in enumerate(values))
    if len(labels) != n:
        raise LctInputError(f"{name} has {len(labels)} labels but the matrix has {n} strategies")
    if len(set(labels)) != n:
        raise LctInputError(f"{name} labels must be unique, got {list(labels)}")
    return labels


@dataclass(frozen=True, eq=False, init=False)
class MatrixGame:
    """A bimatrix game with labelled strategies.

    Parameters
    ----------
    A : array_like, shape (m, n)
        Row player's payoffs.
    B : array_like, shape (m, n), optional
        Column player's payoffs.  ``None`` means the symmetric game ``B = A.T``
        (``A`` must then be square).
    methods : sequence of str, optional
        Row strategy labels (``s0, s1, ...`` by default).
    col_methods : sequence of str, optional
        Column strategy labels; default: the row labels when square.
    name : str
        A short description, carried into reports.
    meta : dict
        Extra information (provenance, statistics); not used by any algorithm.

    Raises
    ------
    LctInputError
        If a matrix is not 2-D, not finite, the shapes disagree or labels are bad.

    Examples
    --------
    >>> hd = MatrixGame.symmetric([[-0.5, 2.0], [0.0, 1.0]], ["hawk", "dove"])
    >>> hd
    MatrixGame(symmetric, 2x2, methods=('hawk', 'dove'))
    >>> hd.payoffs([1, 0], [0.5, 0.5])
    (0.75, -0.25)
    >>> MatrixGame([[1.0, float("nan")]])
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: A must be finite, got nan at A[0, 1]
    """

    # The fields hold the validated values (read-only float matrices, label tuples);
    # __init__ takes what the parameters above allow, so it is written out.
    A: np.ndarray
    B: np.ndarray
    methods: tuple[str, ...]
    col_methods: tuple[str, ...]
    name: str
    meta: dict

    def __init__(
        self,
        A: ArrayLike,
        B: ArrayLike | None = None,
        methods: Sequence[str] | None = None,
        col_methods: Sequence[str] | None = None,
        name: str = "",
        meta: dict | None = None,
    ) -> None:
        named = f"{name}: " if name else ""  # which game, when it has a name
        Am = _as_matrix(A, f"{named}A")
        if B is None:
            if Am.shape[0] != Am.shape[1]:
                raise LctInputError(f"a symmetric game needs a square A, got shape {Am.shape}")
            Bm = Am.T
        else:
            Bm = _as_matrix(B, f"{named}B")
            if Bm.shape != Am.shape:
                raise LctInputError(
                    f"A and B must have the same shape, got {Am.shape} and {Bm.shape}"
                )
        m, n = Am.shape
        rows = _labels(methods, m, "methods")
        if col_methods is None:
            cols = rows if m == n else _labels(None, n, "col_methods")
        else:
            cols = _labels(col_methods, n, "col_methods")
        set_ = object.__setattr__  # frozen
        set_(self, "A", Am)
        set_(self, "B", Bm)
        set_(self, "methods", rows)
        set_(self, "col_methods", cols)
        set_(self, "name", name)
        set_(self, "meta", {} if meta is None else meta)

    @classmethod
    def symmetric(
        cls,
        A: ArrayLike,
        methods: Sequence[str] | None = None,
        name: str = "",
        meta: dict[str, Any] | None = None,
    ) -> MatrixGame:
        """The symmetric game with row payoffs ``A`` and column payoffs ``A.T``."""
        return cls(A, None, methods, None, name, dict(meta or {}))

    @property
    def shape(self) -> tuple[int, int]:
        """Number of row and column strategies."""
        m, n = self.A.shape
        return m, n

    @property
    def is_symmetric(self) -> bool:
        """True when ``B == A.T`` exactly and both players have the same labels."""
        return (
            self.A.shape[0] == self.A.shape[1]
            and self.methods == self.col_methods
            and bool(np.array_equal(self.B, self.A.T))
        )

    def payoffs(self, p: ArrayLike, q: ArrayLike) -> tuple[float, float]:
        """Expected payoffs ``(p A q, p B q)`` of the mixed profile ``(p, q)``."""
        x = np.asarray(p, dtype=float)
        y = np.asarray(q, dtype=float)
        return float(x @ self.A @ y), float(x @ self.B @ y)

    def permuted(self, order: Sequence[int]) -> MatrixGame:
        """The same game with strategies (of both players, for a square game) reordered.

        ``order[k]`` is the old index of the new k-th strategy.
        """
        idx = np.asarray(order, dtype=int)
        if sorted(idx.tolist()) != list(range(self.A.shape[0])):
            raise LctInputError(f"order must be a permutation of 0..{self.A.shape[0] - 1}")
        if self.A.shape[0] != self.A.shape[1]:
            raise LctInputError("permuted() reorders both players and needs a square game")
        return MatrixGame(
            self.A[np.ix_(idx, idx)],
            self.B[np.ix_(idx, idx)],
            [self.methods[i] for i in idx],
            [self.col_methods[i] for i in idx],
            self.name,
            dict(self.meta),
        )

    def to_nashpy(self) -> nashpy.Game:
        """This game as a :class:`nashpy.Game` (``Game(A, B)``, never the zero-sum default)."""
        import nashpy  # optional (tests and benchmarks): imported when it is used

        return nashpy.Game(np.array(self.A), np.array(self.B))

    def to_dict(self) -> dict[str, Any]:
        """The JSON game-file representation (``B`` omitted when symmetric)."""
        out: dict[str, Any] = {"methods": list(self.methods)}
        if self.col_methods != self.methods:
            out["col_methods"] = list(self.col_methods)
        out["A"] = self.A.tolist()
        if not self.is_symmetric:
            out["B"] = self.B.tolist()
        if self.name:
            out["name"] = self.name
        out.update({k: v for k, v in self.meta.items() if k not in out})
        return out

    def __repr__(self) -> str:
        kind = "symmetric" if self.is_symmetric else "bimatrix"
        return f"MatrixGame({kind}, {self.A.shape[0]}x{self.A.shape[1]}, methods={self.methods})"


_RESERVED = {"methods", "col_methods", "A", "B", "name"}


def game_from_dict(data: Any, source: str = "<dict>") -> MatrixGame:
    """Build a game from the JSON game-file structure; errors name ``source`` and the field."""
    if not isinstance(data, dict):
        raise GameFileError(
            f"{source}: a game file must hold a JSON object, got {type(data).__name__}"
        )
    if "A" not in data:
        raise GameFileError(f"{source}: missing field 'A' (the row player's payoff matrix)")
    for key in ("A", "B"):
        if key in data and data[key] is not None:
            _check_rows(data[key], key, source)
    _check_label_fields(data, source)
    try:
        return MatrixGame(
            data["A"],
            data.get("B"),
            data.get("methods"),
            data.get("col_methods"),
            _name(data.get("name", ""), source),
            {k: v for k, v in data.items() if k not in _RESERVED},
        )
    except LctInputError as exc:
        raise GameFileError(f"{source}: {exc}") from None


def _check_label_fields(data: dict, source: str) -> None:
    """``methods`` and ``col_methods`` name the rows and columns of the matrices: lists
    of as many labels (the error names the file and the field)."""
    shape = np.shape(data["A"])
    for key, axis, what in (("methods", 0, "rows"), ("col_methods", 1, "columns")):
        values = data.get(key)
        if values is None:
            continue
        if not isinstance(values, list):
            raise GameFileError(
                f"{source}: field '{key}' must be a list of labels, got {values!r:.60}"
            )
        for k, v in enumerate(values):
            try:
                check_label(f"field '{key}[{k}]'", v)
            except LctInputError as exc:
                raise GameFileError(f"{source}: {exc}") from None
        if len(shape) == 2 and len(values) != shape[axis]:
            raise GameFileError(
                f"{source}: field '{key}' has {len(values)} label(s) but field 'A' has "
                f"{shape[axis]} {what}"
            )


def _check_rows(matrix: Any, key: str, source: str) -> None:
    if not isinstance(matrix, list) or not all(isinstance(r, list) for r in matrix):
        raise GameFileError(f"{source}: field '{key}' must be a list of rows (lists of numbers)")
    for i, row in enumerate(matrix):
        for j, v in enumerate(row):
            try:
                check_number(f"field '{key}' row {i} column {j}", v)
            except LctInputError as exc:
                raise GameFileError(f"{source}: {exc}") from None
        if len(row) != len(matrix[0]):
            raise GameFileError(
                f"{source}: field '{key}' row {i} has {len(row)} entries, "
                f"row 0 has {len(matrix[0])}"
            )


def _name(value: Any, source: str) -> str:
    if not isinstance(value, str):
        raise GameFileError(f"{source}: field 'name' must be a string, got {value!r:.60}")
    return value


def load_game(path: str | Path) -> MatrixGame:
    """Read a JSON game file (see the module docstring).

    Raises
    ------
    GameFileError
        If the file cannot be read, is not JSON, or its fields are invalid; the message
        names the file and the field.
    """
    return game_from_dict(read_json_file(path, "game file", GameFileError), str(path))


def save_game(game: MatrixGame, path: str | Path) -> None:
    """Write ``game`` as a JSON game file, atomically (no partial file on failure)."""
    atomic_write_text(path, json.dumps(game.to_dict(), indent=2) + "\n")
