"""The maze world: the maps with their neighbour and distance tables, and the agents.

The domain is described in :mod:`lctgames.sim.maze` (thesis §6.2).  This module holds
the ASCII maps (:class:`Maze`, :func:`parse_maze`, :func:`load_maze`, :data:`MAPS`), the
start cells (:func:`initial_positions`) and the mutable state of a batch of agents
(:class:`Agents`, moved by :func:`apply_moves`).  The step kernels are the grid worlds'
(:mod:`lctgames.sim.grid`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.sim.grid import N_STATES, agent_range, draw_frame, legend

__all__ = [
    "MAPS",
    "MAX_AGENTS",
    "LEGEND",
    "Maze",
    "parse_maze",
    "load_maze",
    "initial_positions",
    "Agents",
    "apply_moves",
]

MAPS = {
    "two": """\
#######################
#.....#...........#...#
#..G..#.#########.#.G.#
#.........#...#.......#
#.....#.#.#.#.#.#.....#
###.###.#...#...#.#####
#.........#####.......#
#.###.#.#.......#.###.#
#.....#...#####.......#
#######################""",
    "five": """\
#########################
#G....#.....#.....#....G#
#.###.#.###.#.###.#.###.#
#.#.......#...#.......#.#
#.#.#####.#.#.#.#####.#.#
#...#...#...#...#...#...#
###.#.#.###...###.#.#.###
#.....#.....G.....#.....#
###.#.#.###...###.#.#.###
#...#...#...#...#...#...#
#.#.#####.#.#.#.#####.#.#
#.#.......#...#.......#.#
#.###.#.###.#.###.#.###.#
#G....#.....#.....#....G#
#########################""",
}

MAX_AGENTS = 20

#: What the characters of :meth:`Maze.to_text` mean.
LEGEND = legend(
    [
        ("#", "wall"),
        (".", "free cell"),
        ("G", "goal"),
        (agent_range(MAX_AGENTS), "agent (its index)"),
    ]
)

# N, S, W, E
_DIRS = ((-1, 0), (1, 0), (0, -1), (0, 1))


# ---------------------------------------------------------------------------
# Maps


@dataclass(frozen=True)
class Maze:
    """A parsed maze with its precomputed neighbour and distance tables.

    Attributes
    ----------
    name : str
    free : ndarray of bool, shape (H, W)
        Passable cells.
    goals : ndarray of int, shape (G,)
        Flat cell indices (``row * W + col``) of the goal cells, in reading order.
    nbr : ndarray of int, shape (H*W, 4)
        Passable neighbour N/S/W/E of each cell, -1 for a wall.
    degree : ndarray of int, shape (H*W,)
        Number of passable neighbours.
    dist : ndarray of int, shape (G, H*W)
        BFS distance to each goal (-1 for walls).
    """

    name: str
    free: np.ndarray
    goals: np.ndarray
    nbr: np.ndarray = field(repr=False)
    degree: np.ndarray = field(repr=False)
    dist: np.ndarray = field(repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        return self.free.shape

    @property
    def n_cells(self) -> int:
        return self.free.size

    @property
    def n_free(self) -> int:
        return int(self.free.sum())

    def to_text(self, positions: ArrayLike | None = None) -> str:
        """The map as ASCII, with the agents at flat cells ``positions`` if given (agent
        ``k`` as :data:`lctgames.sim.grid.AGENT_SYMBOLS` ``[k]``; see :data:`LEGEND`)."""
        g = np.where(self.free, ".", "#").astype("<U1")
        g.ravel()[self.goals] = "G"
        return draw_frame(g, [] if positions is None else positions)


def parse_maze(text: str, name: str = "custom") -> Maze:
    """Parse an ASCII maze (``#`` wall, ``.`` free, ``G`` goal) and precompute its tables.

    The border must be walls; all passable cells must be connected; 2 to 9 goals.

    Raises
    ------
    LctInputError
        Ragged rows, unknown characters, an open border, too few/many goals or a
        disconnected map.
    """
    rows = [r for r in str(text).strip("\n").splitlines() if r.strip()]
    if not rows:
        raise LctInputError(f"maze {name!r}: empty map")
    W = len(rows[0])
    for i, line in enumerate(rows):
        if len(line) != W:
            raise LctInputError(f"maze {name!r}: row {i + 1} has {len(line)} cells, expected {W}")
        bad = set(line) - set("#.G")
        if bad:
            raise LctInputError(
                f"maze {name!r}: row {i + 1} has unknown characters {''.join(sorted(bad))!r} "
                "(use '#' wall, '.' free, 'G' goal)"
            )
    g = np.array([list(r) for r in rows])
    H = g.shape[0]
    free = g != "#"
    if free[0].any() or free[-1].any() or free[:, 0].any() or free[:, -1].any():
        raise LctInputError(f"maze {name!r}: the border must be walls")
    goals = np.flatnonzero((g == "G").ravel())
    if not 2 <= goals.size <= 9:
        raise LctInputError(f"maze {name!r}: needs 2 to 9 goal cells, has {goals.size}")
    n = H * W
    fr = free.ravel()
    nbr = np.full((n, 4), -1, dtype=np.int64)
    cells = np.arange(n)
    r, c = cells // W, cells % W
    for k, (dr, dc) in enumerate(_DIRS):
        rr, cc = r + dr, c + dc
        ok = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        tgt = np.where(ok, rr * W + cc, 0)
        ok &= fr & fr[tgt]
        nbr[:, k] = np.where(ok, tgt, -1)
    degree = (nbr >= 0).sum(axis=1)
    dist = np.stack([_bfs(nbr, int(s), n) for s in goals])
    if np.any(dist[0][fr] < 0):
        raise LctInputError(f"maze {name!r}: not all passable cells are connected")
    for a in (free, goals, nbr, degree, dist):
        a.setflags(write=False)
    return Maze(name, free, goals, nbr, degree, dist)


def _bfs(nbr: np.ndarray, source: int, n: int) -> np.ndarray:
    """Distances from ``source`` over the neighbour table, frontier by frontier."""
    dist = np.full(n, -1, dtype=np.int64)
    dist[source] = 0
    frontier = np.array([source])
    d = 0
    while frontier.size:
        d += 1
        nb = nbr[frontier].ravel()
        nb = np.unique(nb[nb >= 0])
        nb = nb[dist[nb] < 0]
        dist[nb] = d
        frontier = nb
    return dist


def load_maze(name_or_text: str) -> Maze:
    """A built-in map by name (:data:`MAPS`) or a map given as ASCII text."""
    if name_or_text in MAPS:
        return parse_maze(MAPS[name_or_text], name_or_text)
    if "\n" in str(name_or_text):
        return parse_maze(name_or_text)
    raise LctInputError(f"unknown maze {name_or_text!r}; built-in maps: {', '.join(MAPS)}")


def initial_positions(
    maze: Maze, B: int, N: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Distinct random non-goal start cells and random goals, shape (B, N)."""
    cand = np.flatnonzero(maze.free.ravel())
    cand = cand[~np.isin(cand, maze.goals)]
    keys = rng.random((B, cand.size))
    pos = cand[np.argsort(keys, axis=1)[:, :N]]
    goal = rng.integers(0, maze.goals.size, size=(B, N))
    return pos.astype(np.int64), goal.astype(np.int64)


# ---------------------------------------------------------------------------
# Agents


class Agents:
    """Mutable state of all flat agents of a batch (``trial * n_agents + agent``)."""

    def __init__(self, maze: Maze, B: int, N: int, M: int, rng):
        A = B * N
        C = maze.n_cells
        pos0, goal0 = initial_positions(maze, B, N, rng)
        self.pos_l = pos0.ravel().copy()  # cell within the agent's own maze copy
        self.goal = goal0.ravel().copy()
        self.offs = np.repeat(np.arange(B), N) * C  # each trial its own copy of the cells
        self.gpos = self.pos_l + self.offs
        self.occ = np.full(B * C, -1, dtype=np.int64)
        self.occ[self.gpos] = np.arange(A)
        self.coord = np.zeros(A, dtype=bool)
        self.kind = np.zeros(A, dtype=np.int64)
        self.meth = np.zeros(A, dtype=np.int64)
        self.rem = np.zeros(A, dtype=np.int64)
        self.phase = np.zeros(A, dtype=np.int64)
        self.avoid = np.full(A, -1, dtype=np.int64)
        self.moves = np.zeros(A, dtype=np.int64)
        self.c_start = np.zeros(A, dtype=np.int64)
        self.c_opp = np.full(A, -1, dtype=np.int64)
        self.c_oppm = np.full(A, -1, dtype=np.int64)
        self.c_state = np.zeros(A, dtype=np.int64)
        self.reached = np.zeros(A, dtype=np.int64)
        self.n_conf = np.zeros(A, dtype=np.int64)
        self.mcount = np.zeros((A, M), dtype=np.int64)
        self.scount = np.zeros((A, N_STATES), dtype=np.int64)


def apply_moves(a: Agents, maze: Maze, ok, tgt_l, gtgt, u_goal) -> np.ndarray:
    """Move the agents allowed to; count goals reached and draw the next goals.

    Returns the agents that moved."""
    mv = np.flatnonzero(ok)
    a.occ[a.gpos[mv]] = -1
    a.occ[gtgt[mv]] = mv
    a.pos_l[mv] = tgt_l[mv]
    a.gpos[mv] = gtgt[mv]
    a.moves[mv] += a.coord[mv]
    arrive = mv[a.pos_l[mv] == maze.goals[a.goal[mv]]]
    if arrive.size:
        G = maze.goals.size
        a.reached[arrive] += 1
        a.goal[arrive] = (a.goal[arrive] + 1 + (u_goal[arrive] * (G - 1)).astype(np.int64)) % G
    return mv
