"""The maze world: maps, grid coordination methods and the vectorised step kernels.

The domain is described in :mod:`lctgames.sim.maze.engine` (thesis §6.2).  This module holds
what does not depend on learning: the ASCII maps and their neighbour and distance tables
(:class:`Maze`, :func:`parse_maze`, :func:`load_maze`, :data:`MAPS`), the coordination
methods (:class:`MazeMethod`, :func:`parse_maze_method`), the observed states
(:data:`STATE_LABELS`) and the kernels of one step, vectorised over all agents of all
trials: :func:`step_targets` (where each agent wants to go) and :func:`resolve_moves`
(simultaneous moves without overlap).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.sim.grid import agent_range, draw_frame, legend

if TYPE_CHECKING:
    from lctgames.events import EventLog

__all__ = [
    "MAPS",
    "MAX_AGENTS",
    "LEGEND",
    "METHOD_KINDS",
    "DEFAULT_METHODS",
    "STATE_LABELS",
    "N_STATES",
    "Maze",
    "MazeMethod",
    "parse_maze",
    "load_maze",
    "parse_maze_method",
    "parse_maze_methods",
    "parse_kind_steps",
    "parse_method_list",
    "conflict_event_log",
    "method_key",
    "initial_positions",
    "pick_true",
    "step_targets",
    "resolve_moves",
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

METHOD_KINDS = ("wait", "aside", "back", "random")
_DEFAULT_STEPS = {"wait": 5, "aside": 2, "back": 3, "random": 2}
DEFAULT_METHODS = ("wait:5", "aside:2", "back:3", "random:2")

_PLACES = ("corridor", "open")
_RELATIONS = ("head-on", "cross", "queue")
#: State labels, index ``place * 3 + relation``.
STATE_LABELS = tuple(f"{p}/{r}" for p in _PLACES for r in _RELATIONS)
N_STATES = len(STATE_LABELS)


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


# ---------------------------------------------------------------------------
# Methods


@dataclass(frozen=True)
class MazeMethod:
    """A grid coordination method: ``kind`` (:data:`METHOD_KINDS`) run for ``steps``."""

    kind: str
    steps: int

    @property
    def label(self) -> str:
        return f"{self.kind}:{self.steps}"

    @property
    def code(self) -> int:
        return METHOD_KINDS.index(self.kind)


def parse_maze_method(text: str) -> MazeMethod:
    """Parse ``wait``, ``wait:3``, ``aside``, ``back:4``, ``random:2`` ...

    Raises
    ------
    LctInputError
        Unknown kind or a step count that is not an integer in 1..50.
    """
    return MazeMethod(*parse_kind_steps(text, _DEFAULT_STEPS, "maze method"))


def parse_maze_methods(methods: str | Iterable[str | MazeMethod]) -> tuple[MazeMethod, ...]:
    """Parse a comma-separated string or a sequence of method names (no duplicates)."""
    return parse_method_list(methods, MazeMethod, parse_maze_method, "maze")


def parse_kind_steps(text: str, default_steps: dict, what: str) -> tuple[str, int]:
    """``(kind, steps)`` of a grid method name ``KIND`` or ``KIND:STEPS`` (the maze's and
    the patrol's); ``default_steps`` maps each known kind to its default step count.

    Raises
    ------
    LctInputError
        Unknown kind (naming ``what``) or a step count that is not an integer in 1..50.
    """
    s = str(text).strip().lower()
    kind, sep, rest = s.partition(":")
    kind = kind.strip()
    if kind not in default_steps:
        raise LctInputError(
            f"unknown {what} {text!r}; known: {', '.join(default_steps)} "
            "(optionally with a step count, e.g. 'wait:3')"
        )
    if not sep:
        return kind, default_steps[kind]
    try:
        k = int(rest)
    except ValueError:
        raise LctInputError(f"{what} {text!r}: step count {rest!r} is not an integer") from None
    if not 1 <= k <= 50:
        raise LctInputError(f"{what} {text!r}: step count must be in 1..50, got {k}")
    return kind, k


class _Labelled(Protocol):
    """A parsed method: anything with a canonical ``label``."""

    @property
    def label(self) -> str: ...


_Spec = TypeVar("_Spec", bound=_Labelled)


def parse_method_list(
    methods: str | Iterable[str | _Spec],
    spec_type: type[_Spec],
    parse_one: Callable[[str], _Spec],
    domain: str,
) -> tuple[_Spec, ...]:
    """Parse a comma-separated string or a sequence of method names (or ``spec_type``
    objects) with ``parse_one``; no duplicates.

    Raises
    ------
    LctInputError
        An empty list or a method given twice (naming the ``domain``).
    """
    items = (
        [m for m in methods.split(",") if m.strip()] if isinstance(methods, str) else list(methods)
    )
    if not items:
        raise LctInputError(f"at least one {domain} coordination method is needed")
    # Not a spec_type object: a name.  (mypy cannot narrow ``str | _Spec`` by the negative
    # isinstance on a type variable, hence the cast; parse_one reports anything else.)
    specs = tuple(m if isinstance(m, spec_type) else parse_one(cast(str, m)) for m in items)
    labels = [s.label for s in specs]
    dup = {x for x in labels if labels.count(x) > 1}
    if dup:
        raise LctInputError(f"{domain} method given twice: {', '.join(sorted(dup))}")
    return specs


def method_key(name: str) -> str:
    """Identity of a maze method name: its canonical label (``"wait"`` is ``"wait:5"``)."""
    return parse_maze_method(name).label


# ---------------------------------------------------------------------------
# Vectorized kernels of one step


def pick_true(mask: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Column of a uniformly random True entry of each row of ``mask`` (-1 if none)."""
    cnt = mask.sum(axis=1)
    k = np.minimum((u * cnt).astype(np.int64), np.maximum(cnt - 1, 0))
    cs = np.cumsum(mask, axis=1)
    col = np.argmax(cs > k[:, None], axis=1)
    return np.where(cnt > 0, col, -1)


def resolve_moves(
    gpos: np.ndarray, gtgt: np.ndarray, prio: np.ndarray, occ: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simultaneous move resolution.

    Returns ``(ok, opp, lost)``: whether each agent moves, the agent that blocked it
    (-1 if none) and whether it lost a claim on a contested cell.
    """
    A = gpos.size
    ok = np.zeros(A, dtype=bool)
    opp = np.full(A, -1, dtype=np.int64)
    lost = np.zeros(A, dtype=bool)
    mv = np.flatnonzero(gtgt != gpos)
    if mv.size == 0:
        return ok, opp, lost
    order = mv[np.lexsort((prio[mv], gtgt[mv]))]
    ts = gtgt[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = ts[1:] != ts[:-1]
    head = np.maximum.accumulate(np.where(first, np.arange(order.size), 0))
    losers = order[~first]
    opp[losers] = order[head[~first]]
    lost[losers] = True
    win = order[first]
    # status: 1 moves, -1 stays, 0 undecided
    status = np.full(A, -1, dtype=np.int8)
    occupant = occ[gtgt[win]]
    empty = occupant < 0
    status[win[empty]] = 1
    pend, pocc = win[~empty], occupant[~empty]
    status[pend] = 0
    opp[pend] = pocc
    while pend.size:
        s = status[pocc]
        dec = s != 0
        if not dec.any():
            break  # the rest are cycles (head-on swaps, rotations): refused
        status[pend[dec]] = s[dec]
        pend, pocc = pend[~dec], pocc[~dec]
    if pend.size:
        status[pend] = -1
    ok = status == 1
    opp[ok] = -1
    return ok, opp, lost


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


def step_targets(
    maze: Maze,
    pos_l: np.ndarray,
    gpos: np.ndarray,
    goal: np.ndarray,
    coord: np.ndarray,
    kind: np.ndarray,
    phase: np.ndarray,
    avoid: np.ndarray,
    occ: np.ndarray,
    u: np.ndarray,
    B: int,
    C: int,
) -> np.ndarray:
    """Targets of all agents for one step (vectorized)."""
    nb = maze.nbr[pos_l]  # (A, 4), -1 = wall
    valid = nb >= 0
    nbc = np.where(valid, nb, pos_l[:, None])
    free_nb = valid & (occ[nbc + (gpos - pos_l)[:, None]] < 0)
    dflat = maze.dist.reshape(-1)
    g0 = goal * C
    d_here = dflat[g0 + pos_l][:, None]
    d_nb = dflat[g0[:, None] + nbc]
    closer = valid & (d_nb == d_here - 1)
    farther = valid & (d_nb == d_here + 1)
    cf = closer & free_nb
    ff = farther & free_nb
    # on task: shortest-path step, free cells preferred
    task = np.where(cf.any(axis=1)[:, None], cf, closer)
    # back off: a cell farther from the goal, free ones preferred
    back = np.where(ff.any(axis=1)[:, None], ff, farther)
    # aside, first step only: a free neighbour other than the blocked cell
    aside = free_nb & (nb != avoid[:, None])
    mode = np.where(coord, np.where((kind == 1) & (phase == 0), 1, np.where(kind == 2, 2, 3)), 0)
    m = mode[:, None]
    mask = np.where(m == 0, task, np.where(m == 1, aside, back & (m == 2)))
    col = pick_true(mask, u[0])
    rnd = coord & (kind == 3)
    col = np.where(rnd, np.minimum((u[0] * 4).astype(np.int64), 3), col)
    tgt = np.take_along_axis(nb, np.maximum(col, 0)[:, None], axis=1)[:, 0]
    return np.where((col >= 0) & (tgt >= 0), tgt, pos_l)


# ---------------------------------------------------------------------------
# Events


def conflict_event_log(
    ev: dict[str, np.ndarray],
    n_agents: int,
    labels: Sequence[str],
    horizon: ArrayLike,
    source: str,
    trial_offset: int = 0,
) -> EventLog:
    """The conflicts of grid agents (the maze's and the patrol's) as an
    :class:`lctgames.events.EventLog`.

    Parameters
    ----------
    ev : dict of ndarray
        Raw columns ``agent`` (flat ``trial * n_agents + agent``), ``start``, ``resolved``,
        ``method`` and ``opponent_method`` (indices into ``labels``; -1: unknown),
        ``cost``, ``opponent`` (flat agent), ``state`` (index into :data:`STATE_LABELS`).
    n_agents : int
    labels : sequence of str
        Method labels.
    horizon : float or ndarray
        The horizon of every trial (one number) or of each trial (indexed by trial).
    source : str
    trial_offset : int
        Added to the trial numbers.
    """
    from lctgames.events import EventLog, contradictions

    N = n_agents
    names = np.array(tuple(labels) + ("",))
    order = np.lexsort((ev["start"], ev["agent"]))
    trial = ev["agent"][order] // N
    n = order.size
    h = np.asarray(horizon, dtype=float)
    # one agent's conflict may span two of its opponent's: those rows name no opponent,
    # so the log does not read them as one conflict
    opponent = (ev["opponent"][order] % N).astype(str)
    claim, _ = contradictions(
        trial, ev["agent"][order] % N, ev["opponent"][order] % N, ev["start"][order],
        ev["resolved"][order], ev["method"][order], ev["opponent_method"][order],
    )  # fmt: skip
    opponent[claim] = ""
    return EventLog(
        trial=(trial + trial_offset).astype(str),
        robot=(ev["agent"][order] % N).astype(str),
        start=ev["start"][order].astype(float),
        resolved=ev["resolved"][order].astype(float),
        method=names[ev["method"][order]],
        cost=ev["cost"][order].astype(float),
        opponent=opponent,
        opponent_method=names[ev["opponent_method"][order]],
        horizon=np.full(n, float(h)) if h.ndim == 0 else h[trial],
        state=np.array(STATE_LABELS)[ev["state"][order]],
        group_size=np.full(n, N),
        source=source,
    )
