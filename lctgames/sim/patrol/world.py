"""The patrol world: ASCII grid maps of corridors, the dots on them, and rendering.

The domain is described in :mod:`lctgames.sim.patrol` (Hernández et al. 2012, a Ms.
Pac-Man-like grid world).  This module holds what does not depend on learning: the map
format (:func:`parse_patrol_map`, :func:`load_patrol_map`, the built-in :data:`MAPS` ``A``
and ``B``), its neighbour, distance and cell-kind tables (:class:`PatrolMap`), the
T-junctions of the paper's figures (:data:`FIGURE_STATES`) and ASCII frames of a running
patrol (:func:`render_frame`, :data:`LEGEND`).

Map format
----------
One text row per grid row, one character per cell:

=====  ==============================================================================
``#``  wall
``.``  free cell with a dot of fixed value (1)
``o``  free cell with a dot of variable value (drawn anew at every episode)
``_``  free cell without a dot
``H``  home: a charging dock (free, no dot); agent ``k`` starts at, and recharges on,
       the ``k``-th ``H`` in reading order, so a map needs one per agent
=====  ==============================================================================

Rows must all have the same length; blank lines before and after the map are ignored.
Cells outside the grid count as walls.  All free cells must be connected, and at least
one cell must hold a dot.  A bad map raises :class:`~lctgames.errors.LctInputError`
naming the map, the line and the column.

Cells are numbered in reading order of the free cells (the *state* numbers of the paper's
figures; ``state 13`` is free cell 12 counted from 0).  Moves are the paper's four actions
in its order ``N, W, S, E`` (:data:`ACTIONS`).

References
----------
Hernández et al. (2012) §2 (grid world "with a set of paths where each cell represents a state";
corridors, junctions, intersections and L-turns; dots of fixed and variable value).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.errors import LctInputError
from lctgames.sim.grid import AGENT_SYMBOLS, agent_range, draw_frame, legend

__all__ = [
    "ACTIONS",
    "OPPOSITE",
    "CELL_KINDS",
    "MAPS",
    "LEGEND",
    "FIGURE_STATES",
    "PatrolMap",
    "parse_patrol_map",
    "load_patrol_map",
    "render_frame",
]

#: The four actions in the paper's order; also the four orientations (the direction of
#: the move by which an agent entered its cell).
ACTIONS = ("N", "W", "S", "E")
#: Row and column step of each action.
_STEP = ((-1, 0), (0, -1), (1, 0), (0, 1))
#: The reverse of each action (N<->S, W<->E).
OPPOSITE = np.array([2, 3, 0, 1], dtype=np.int64)

#: Kinds of free cell by their open sides: 1 dead end, 2 in line corridor or L-turn,
#: 3 T-junction, 4 crossing.
CELL_KINDS = ("dead-end", "corridor", "L-turn", "T-junction", "junction")

_WALL, _DOT, _VAR, _EMPTY, _HOME = "#", ".", "o", "_", "H"
_CHARS = {_WALL, _DOT, _VAR, _EMPTY, _HOME}

#: Built-in maps (package data ``lctgames/data/patrol_map_<name>.txt``).
MAPS = ("A", "B")

#: The T-junctions of the paper's Figures 2-4 on the built-in maps: ``(cell, orientation)``
#: with the cell as a 0-based free-cell index (the paper's state 13 of A, 34 of B) and the
#: orientation ``E`` ("when each state is reached with east orientation").
FIGURE_STATES = {"A": (12, 3), "B": (33, 3)}

#: What the characters of :func:`render_frame` mean.
LEGEND = legend(
    [
        ("#", "wall"),
        (".", "dot"),
        ("o", "dot of variable value"),
        ("(space)", "eaten or no dot"),
        ("H", "home dock"),
        (agent_range(), "agent patrolling"),
        ("*", "agent coordinating in a conflict"),
        ("+", "agent homing or charging"),
    ]
)


@dataclass(frozen=True, eq=False)
class PatrolMap:
    """A parsed patrol map with its precomputed tables (all indexed by free cell).

    Attributes
    ----------
    name : str
    grid : ndarray of str, shape (H, W)
        The map's characters.
    cells : ndarray of int, shape (F,)
        Flat grid index (``row * W + col``) of each free cell, in reading order.
    moves : ndarray of int, shape (F, 4)
        Free cell reached by each action ``N, W, S, E``; -1 where a wall is.
    valid : ndarray of bool, shape (F, 4)
        ``moves >= 0``.
    nbr : ndarray of int, shape (F, 4)
        The same neighbours in the maze's order ``N, S, W, E`` (for the grid kernels of
        :mod:`lctgames.sim.grid`).
    degree : ndarray of int, shape (F,)
        Number of open sides.
    kind : ndarray of int, shape (F,)
        Index into :data:`CELL_KINDS`.
    dist : ndarray of int, shape (F, F)
        Shortest-path distances between free cells (moves): computed when first read,
        after :func:`lctgames.core.budget.patrol_distances` has checked that its
        ``8·F²`` bytes and its time fit the limits (a 100 x 100 map of 10 000 free cells
        needs 760 MB), so parsing and checking a map never build it.
    dot_value : ndarray of int, shape (F,)
        0 no dot, 1 fixed dot, -1 variable dot (its value is drawn per episode).
    homes : ndarray of int, shape (D,)
        Free-cell index of each home dock, in reading order.
    """

    name: str
    grid: np.ndarray = field(repr=False)
    cells: np.ndarray = field(repr=False)
    moves: np.ndarray = field(repr=False)
    valid: np.ndarray = field(repr=False)
    nbr: np.ndarray = field(repr=False)
    degree: np.ndarray = field(repr=False)
    kind: np.ndarray = field(repr=False)
    dot_value: np.ndarray = field(repr=False)
    homes: np.ndarray = field(repr=False)

    @property
    def dist(self) -> np.ndarray:
        """All-pairs shortest-path distances (class notes); built on first use."""
        d = self.__dict__.get("_dist")
        if d is None:
            budget.patrol_distances(self.n_free, f"map {self.name!r}").require()
            d = _distances(self.moves)
            d.setflags(write=False)
            object.__setattr__(self, "_dist", d)  # frozen: set once, like a field
        return d

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape

    @property
    def n_free(self) -> int:
        return int(self.cells.size)

    @property
    def dots(self) -> np.ndarray:
        """Free-cell indices of the cells with a dot (fixed or variable)."""
        return np.flatnonzero(self.dot_value != 0)

    @property
    def n_dots(self) -> int:
        return int(np.count_nonzero(self.dot_value))

    def cell_at(self, row: int, col: int) -> int:
        """The free-cell index of grid cell ``(row, col)`` (0-based).

        Raises
        ------
        LctInputError
            Outside the grid, or a wall.
        """
        H, W = self.shape
        if not (0 <= row < H and 0 <= col < W):
            raise LctInputError(f"map {self.name!r}: ({row}, {col}) is outside the {H}x{W} grid")
        hit = np.flatnonzero(self.cells == row * W + col)
        if hit.size == 0:
            raise LctInputError(f"map {self.name!r}: ({row}, {col}) is a wall")
        return int(hit[0])

    def position(self, cell: int) -> tuple[int, int]:
        """Grid ``(row, col)`` of free cell ``cell``."""
        return divmod(int(self.cells[cell]), self.shape[1])

    def cells_of_kind(self, kind: str) -> np.ndarray:
        """Free-cell indices of one kind of :data:`CELL_KINDS`."""
        if kind not in CELL_KINDS:
            raise LctInputError(f"unknown cell kind {kind!r}; known: {', '.join(CELL_KINDS)}")
        return np.flatnonzero(self.kind == CELL_KINDS.index(kind))

    def to_text(self) -> str:
        """The map as it was parsed."""
        return "\n".join("".join(r) for r in self.grid)


def _where(name: str, line: int, col: int | None = None) -> str:
    return f"map {name!r}, line {line}" + ("" if col is None else f", column {col}")


def parse_patrol_map(text: str, name: str = "custom") -> PatrolMap:
    """Parse an ASCII patrol map (see the module notes for the characters).

    Parameters
    ----------
    text : str
    name : str
        Used in error messages and results (a file's name).

    Raises
    ------
    LctInputError
        Empty map, rows of different lengths, an unknown character, no dot, no home or
        free cells not all connected; the message names the line (1-based, counting the
        lines of ``text``) and the column (1-based).
    """
    lines = str(text).split("\n")
    lines = [ln.rstrip("\r") for ln in lines]
    first = next((i for i, ln in enumerate(lines) if ln.strip()), None)
    if first is None:
        raise LctInputError(f"map {name!r}: empty map")
    last = max(i for i, ln in enumerate(lines) if ln.strip())
    rows = lines[first : last + 1]
    W = len(rows[0])
    for i, line in enumerate(rows):
        if len(line) != W:
            raise LctInputError(
                f"{_where(name, first + i + 1)}: row has {len(line)} columns, expected {W} "
                "(all rows must have the same length)"
            )
        for j, char in enumerate(line):
            if char not in _CHARS:
                raise LctInputError(
                    f"{_where(name, first + i + 1, j + 1)}: unknown character {char!r} "
                    "(use '#' wall, '.' dot, 'o' variable dot, '_' free, 'H' home)"
                )
    grid = np.array([list(r) for r in rows])
    H = grid.shape[0]
    flat = grid.ravel()
    cells = np.flatnonzero(flat != _WALL)
    if cells.size == 0:
        raise LctInputError(f"map {name!r}: no free cell")
    index = np.full(H * W, -1, dtype=np.int64)
    index[cells] = np.arange(cells.size)
    r, c = cells // W, cells % W
    moves = np.full((cells.size, 4), -1, dtype=np.int64)
    for k, (dr, dc) in enumerate(_STEP):
        rr, cc = r + dr, c + dc
        inside = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        tgt = np.where(inside, rr * W + cc, 0)
        moves[:, k] = np.where(inside, index[tgt], -1)
    valid = moves >= 0
    degree = valid.sum(axis=1)
    # two open sides: in line (N+S or W+E) or an L-turn
    straight = (valid[:, 0] & valid[:, 2]) | (valid[:, 1] & valid[:, 3])
    kind = np.select(
        [degree <= 1, (degree == 2) & straight, degree == 2, degree == 3],
        [0, 1, 2, 3],
        default=4,
    )
    unreached = _unconnected(moves)
    if unreached.size:
        row, col = divmod(int(cells[unreached[0]]), W)
        r0, c0 = divmod(int(cells[0]), W)
        raise LctInputError(
            f"{_where(name, first + row + 1, col + 1)}: free cell not connected to the cell "
            f"at line {first + r0 + 1}, column {c0 + 1} (all free cells must be connected)"
        )
    ch = flat[cells]
    dot_value = np.select([ch == _DOT, ch == _VAR], [1, -1], default=0).astype(np.int64)
    if not dot_value.any():
        raise LctInputError(f"map {name!r}: no dots ('.' or 'o'): nothing to patrol")
    homes = np.flatnonzero(ch == _HOME)
    if homes.size == 0:
        raise LctInputError(f"map {name!r}: no home dock 'H' (one per agent is needed)")
    nbr = moves[:, [0, 2, 1, 3]]
    for a in (grid, cells, moves, valid, nbr, degree, kind, dot_value, homes):
        a.setflags(write=False)
    return PatrolMap(name, grid, cells, moves, valid, nbr, degree, kind, dot_value, homes)


def _graph(moves: np.ndarray):
    """The free cells' adjacency as a sparse matrix."""
    # scipy.sparse takes about 0.5 s to import: only when a map is parsed
    from scipy.sparse import csr_matrix

    F = moves.shape[0]
    src, k = np.nonzero(moves >= 0)
    return csr_matrix((np.ones(src.size), (src, moves[src, k])), shape=(F, F))


def _unconnected(moves: np.ndarray) -> np.ndarray:
    """Free cells not connected to free cell 0 (linear in the cells: no distances)."""
    from scipy.sparse.csgraph import connected_components  # with scipy.sparse above

    _, label = connected_components(_graph(moves), directed=False)
    return np.flatnonzero(label != label[0])


#: Rows of the distance matrix computed at once (bounds the float64 temporaries).
_BLOCK_ENTRIES = 1 << 22


def _distances(moves: np.ndarray) -> np.ndarray:
    """All-pairs shortest-path lengths over the free cells (-1: unreachable).

    scipy's breadth-first search on the sparse adjacency graph (``unweighted=True``),
    a block of source cells at a time, so that the peak is the ``int64`` result plus one
    block of scipy's ``float64`` rows.
    """
    from scipy.sparse.csgraph import shortest_path  # with scipy.sparse above

    graph = _graph(moves)
    F = moves.shape[0]
    out = np.empty((F, F), dtype=np.int64)
    step = max(1, _BLOCK_ENTRIES // max(F, 1))
    for a in range(0, F, step):
        rows = np.arange(a, min(F, a + step))
        d = shortest_path(graph, directed=False, unweighted=True, indices=rows)
        out[a : a + step] = np.where(np.isfinite(d), d, -1)
    return out


def load_patrol_map(name_or_text: str) -> PatrolMap:
    """A built-in map by name (``"A"``, ``"B"``, case-insensitive) or ASCII map text.

    Raises
    ------
    LctInputError
        Neither a built-in name nor map text (a file path must be read first:
        :func:`parse_patrol_map` of its text).
    """
    s = str(name_or_text)
    if s.strip().upper() in MAPS:
        key = s.strip().upper()
        data = resources.files("lctgames").joinpath(f"data/patrol_map_{key}.txt")
        text = data.read_text(encoding="utf-8")
        return parse_patrol_map(text, key)
    if "\n" in s:
        return parse_patrol_map(s)
    raise LctInputError(f"unknown patrol map {s!r}; built-in maps: {', '.join(MAPS)}")


def render_frame(
    pmap: PatrolMap,
    positions: ArrayLike,
    dots_left: ArrayLike | None = None,
    *,
    busy: np.ndarray | None = None,
    homing: np.ndarray | None = None,
) -> str:
    """One ASCII frame: the map, the dots still to eat and the agents.

    Parameters
    ----------
    pmap : PatrolMap
    positions : sequence of int
        Free cell of each agent (agent ``k`` is drawn as ``0-9`` then ``a-z``).
    dots_left : ndarray of bool, shape (F,), optional
        Cells whose dot is not eaten yet (default: all dots of the map).
    busy, homing : ndarray of bool, shape (agents,), optional
        Agents coordinating in a conflict (drawn ``*``) and agents homing or charging
        (drawn ``+``).

    See :data:`LEGEND` for the characters.
    """
    g = pmap.grid.copy()
    free = pmap.cells
    left = pmap.dot_value != 0 if dots_left is None else np.asarray(dots_left, dtype=bool)
    ch = g.ravel()[free]
    ch = np.where((ch == _DOT) | (ch == _VAR) | (ch == _EMPTY), " ", ch)
    ch = np.where(left & (pmap.dot_value == 1), _DOT, ch)
    ch = np.where(left & (pmap.dot_value == -1), _VAR, ch)
    g.ravel()[free] = ch
    at = np.asarray(positions, dtype=np.int64)
    symbols = []
    for k in range(at.size):
        s = AGENT_SYMBOLS[k % len(AGENT_SYMBOLS)]
        if busy is not None and busy[k]:
            s = "*"
        elif homing is not None and homing[k]:
            s = "+"
        symbols.append(s)
    return draw_frame(g, free[at], symbols)
