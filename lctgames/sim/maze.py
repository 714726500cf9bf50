"""A grid maze of narrow corridors: agents walk between goals and coordinate when blocked.

The domain of thesis §6.2 (Figure 6.3), vectorized over agents and independent trials.

World
-----
A grid of walls (``#``) and passable cells (``.``), with 2 or 5 goal cells (``G``).
Two built-in maps (:data:`MAPS`) with the character of Figure 6.3 — narrow one-cell
corridors between small open areas:

``two`` (10 x 23, 115 passable cells, 2 goals)::

    #######################
    #.....#...........#...#
    #..G..#.#########.#.G.#
    #.........#...#.......#
    #.....#.#.#.#.#.#.....#
    ###.###.#...#...#.#####
    #.........#####.......#
    #.###.#.#.......#.###.#
    #.....#...#####.......#
    #######################

Two goal rooms joined by four corridors of different lengths (the top one long,
the middle ones winding, the bottom ones sharing a bottleneck).

``five`` (15 x 25, 185 passable cells, 5 goals)::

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
    #########################

Four corner goals and one in the central hall, joined by a symmetric maze of
corridors with many junctions.

Agents and motion
-----------------
Up to :data:`MAX_AGENTS` agents start on distinct random passable non-goal cells, each
with a random goal.  Each step every agent moves at most one cell N/S/E/W.  An agent on
task takes a shortest-path step towards its goal (BFS distance fields per goal,
precomputed; among equally short next cells it prefers one not occupied now, ties
broken at random).  When it steps onto its goal the goal is counted and it draws
another goal uniformly among the others.

Moves are resolved simultaneously: of several agents claiming one cell a random one
wins; a winner moves if its target cell is empty, or is vacated this step by an agent
that itself moves (chains, e.g. a queue advancing).  Cyclic moves — in particular
head-on swaps of two agents — are refused.  So agents never share a cell and never
enter walls.

Conflicts
---------
An agent on task whose step towards its goal is refused is **in conflict** (its next
cell is blocked by another agent).  Its opponent is the agent it is blocked by: the
claim winner if it lost a claim, else the agent occupying its target cell.  The
observed **state** (local observation, used by MSL1/MSL2; recorded for every learner)
is ``<place>/<relation>`` with

* place: ``corridor`` (the agent's cell has at most 2 passable neighbours) or ``open``
  (3 or 4: junction or room);
* relation: ``head-on`` (the opponent wants to move into the agent's cell), ``cross``
  (both claimed the same free cell and the agent lost), ``queue`` (the opponent stays:
  it is blocked or coordinating itself).

The conflict starts at that step ``t``; the selector picks a coordination method, which
runs from step ``t + 1`` for at most its ``k`` steps; the conflict is resolved at the
step the method ends, ``t + d`` (``1 <= d <= k``), and the agent is back on task from the
next step (a new conflict can start at ``t + d + 1`` at the earliest).  Coordination
moves obey the same no-overlap rule; a refused coordination move just leaves the agent
in place (it is not a new conflict).  The **cost** of a conflict (event column ``cost``)
is the number of cells the agent moved while coordinating (the ``Cost`` of thesis
Algorithm 2: moves spend energy).  EI is ``(I^a + w C) / (I^a + I^p)`` with default
cost weight ``w = 1``.  The weight matters (``analysis/maze_reproduction.py``): with
``w = 1`` MSL1 > MSL2 > SSL by wide margins but no learner beats RND; with ``w = 0``
(time only; backing off then looks cheap, since the cells walked back are re-walked as
passive time) all three learners beat RND and are close to each other.

Coordination methods (:func:`parse_maze_method`)
------------------------------------------------
``wait:k``     stay in place until the blocked cell is free, at most ``k`` steps
               (default 5);
``aside:k``    step to a free neighbouring cell other than the blocked one (stay if
               there is none), then stay; ``k`` steps in all (default 2);
``back:k``     back off along the path: each of ``k`` steps (default 3) move to a
               neighbour one cell *farther* from the goal (free ones preferred); with
               ``MazeConfig(back_stop=True)`` it ends early on reaching an open cell;
``random:k``   ``k`` random moves (default 2): a uniformly random direction each step,
               refused into walls or agents.

The set was designed so that the right method depends on the state: in a corridor
there is no cell to step aside to and only backing off clears a head-on block; in the
open, stepping aside is cheap; in a queue waiting is.  Measured under RND (10 agents,
``two``, ``w = 1``), the lowest mean EI is aside/random in corridor states and wait in
open states.  Yet that per-state choice, used by everyone, jams the maze (measured:
about 4 goals in 1000 steps for 6 to 20 agents): the conflicts are symmetric
coordination games, and two agents that both wait at a head-on block stay blocked.
Individually cheap choices are collectively bad here; backing off (individually the
most expensive, ``back:3`` has the highest EI in every state) is the best fixed method
from 8 agents up.

Randomness: one ``numpy.random.Generator`` per call; per step one array of uniforms
``(3, agents)`` (next-cell tie-break and coordination moves, claim priority, next goal)
plus the selector's draws.  Same inputs and seed, same result.

References
----------
Thesis §6.2 and Figure 6.3 (maze domain, up to 20 agents, N/S/E/W moves, goals chosen
at random; the maps here are new designs of the same character, the thesis's exact
maps being unreadable in the source).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lctgames.errors import LctInputError
from lctgames.multistate import SelectorSpec, parse_selector

__all__ = [
    "MAPS",
    "MAX_AGENTS",
    "METHOD_KINDS",
    "DEFAULT_METHODS",
    "STATE_LABELS",
    "Maze",
    "MazeMethod",
    "MazeConfig",
    "MazeResult",
    "parse_maze",
    "load_maze",
    "parse_maze_method",
    "parse_maze_methods",
    "simulate_maze",
    "simulate_maze_reference",
    "maze_events",
    "goals_sweep",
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

    def to_text(self, positions=None) -> str:
        """The map as ASCII (``a``-``t`` for agents at flat ``positions`` if given)."""
        g = np.where(self.free, ".", "#").astype("<U1").ravel()
        g[self.goals] = "G"
        if positions is not None:
            for k, p in enumerate(np.asarray(positions)):
                g[int(p)] = chr(ord("a") + k % 26)
        H, W = self.shape
        return "\n".join("".join(g[r * W : (r + 1) * W]) for r in range(H))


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
    for i, r in enumerate(rows):
        if len(r) != W:
            raise LctInputError(f"maze {name!r}: row {i + 1} has {len(r)} cells, expected {W}")
        bad = set(r) - set("#.G")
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
    s = str(text).strip().lower()
    kind, sep, rest = s.partition(":")
    kind = kind.strip()
    if kind not in METHOD_KINDS:
        raise LctInputError(
            f"unknown maze method {text!r}; known: {', '.join(METHOD_KINDS)} "
            "(optionally with a step count, e.g. 'wait:3')"
        )
    if not sep:
        return MazeMethod(kind, _DEFAULT_STEPS[kind])
    try:
        k = int(rest)
    except ValueError:
        raise LctInputError(
            f"maze method {text!r}: step count {rest!r} is not an integer"
        ) from None
    if not 1 <= k <= 50:
        raise LctInputError(f"maze method {text!r}: step count must be in 1..50, got {k}")
    return MazeMethod(kind, k)


def parse_maze_methods(methods) -> tuple[MazeMethod, ...]:
    """Parse a comma-separated string or a sequence of method names (no duplicates)."""
    items = (
        [m for m in methods.split(",") if m.strip()] if isinstance(methods, str) else list(methods)
    )
    if not items:
        raise LctInputError("at least one maze coordination method is needed")
    specs = tuple(m if isinstance(m, MazeMethod) else parse_maze_method(m) for m in items)
    labels = [s.label for s in specs]
    dup = {x for x in labels if labels.count(x) > 1}
    if dup:
        raise LctInputError(f"maze method given twice: {', '.join(sorted(dup))}")
    return specs


def _canonical(name: str) -> str:
    return parse_maze_method(name).label


# ---------------------------------------------------------------------------
# Configuration and result


@dataclass(frozen=True)
class MazeConfig:
    """One maze experiment.

    Parameters
    ----------
    maze : str or Maze
        A built-in map name (``"two"``, ``"five"``), ASCII text, or a parsed maze.
    n_agents : int
        1 .. :data:`MAX_AGENTS` (and at most the number of free non-goal cells).
    steps : int
        Steps per trial (thesis: 1000).
    methods : str or sequence
        Coordination methods (default :data:`DEFAULT_METHODS`).
    selector : str or SelectorSpec
        ``ssl``, ``msl1``, ``msl2``, ``rnd``, ``fixed:<method>`` or a method name, or
        ``policy:<m0>;<m1>;...`` (one method per state of :data:`STATE_LABELS`).
    beta, rho, gamma : float
        Learner parameters (thesis: 0.2, 0.8, 1.0).
    weight : float
        Cost weight ``w`` of EI (default 1: a move costs as much as a step of time).
    back_stop : bool
        End ``back`` early when the agent reaches an open cell (degree >= 3).
    random_states : bool
        Control experiment: the learners are told a uniformly random state instead of
        the observed one (the event log still records the observed state).  If MSL does
        as well with random states, its edge over SSL does not come from the states.
    """

    maze: object = "two"
    n_agents: int = 10
    steps: int = 1000
    methods: object = DEFAULT_METHODS
    selector: object = "msl1"
    beta: float = 0.2
    rho: float = 0.8
    gamma: float = 1.0
    weight: float = 1.0
    back_stop: bool = False
    random_states: bool = False

    def __post_init__(self):
        mz = self.maze if isinstance(self.maze, Maze) else load_maze(self.maze)
        object.__setattr__(self, "maze", mz)
        object.__setattr__(self, "methods", parse_maze_methods(self.methods))
        n = int(self.n_agents)
        cap = min(MAX_AGENTS, mz.n_free - mz.goals.size)
        if not 1 <= n <= cap:
            raise LctInputError(f"n_agents must be in 1..{cap}, got {self.n_agents}")
        object.__setattr__(self, "n_agents", n)
        if int(self.steps) < 1:
            raise LctInputError(f"steps must be >= 1, got {self.steps}")
        object.__setattr__(self, "steps", int(self.steps))
        sel = self.selector
        if not isinstance(sel, SelectorSpec):
            sel = parse_selector(
                sel,
                canonical=_canonical,
                beta=self.beta,
                rho=self.rho,
                gamma=self.gamma,
                weight=self.weight,
            )
        object.__setattr__(self, "selector", sel)
        labels = [m.label for m in self.methods]
        if sel.kind == "policy":
            sel.make(1, N_STATES, labels, None)  # validates the table
        if sel.kind == "fixed" and sel.method not in labels:
            raise LctInputError(
                f"fixed method {sel.method!r} is not among the methods {', '.join(labels)}"
            )

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(m.label for m in self.methods)


@dataclass(frozen=True)
class MazeResult:
    """Outcome of a batch of maze trials.

    Attributes
    ----------
    config : MazeConfig
    goals : ndarray, shape (trials,)
        Goals reached by the whole group in each trial.
    agent_goals : ndarray, shape (trials, agents)
    conflicts : ndarray, shape (trials,)
        Conflicts started.
    method_counts : ndarray, shape (trials, methods)
        Conflicts per chosen method.
    state_counts : ndarray, shape (trials, states)
    positions : ndarray, shape (trials, agents)
        Final flat cell of each agent.
    Q : ndarray or None
        Final Q values of the learners, shape (trials, agents, S, methods).
    events : dict of ndarray or None
        Raw event columns (see :func:`maze_events`), when recorded.
    seed : object
    """

    config: MazeConfig
    goals: np.ndarray
    agent_goals: np.ndarray
    conflicts: np.ndarray
    method_counts: np.ndarray
    state_counts: np.ndarray
    positions: np.ndarray
    Q: np.ndarray | None
    events: dict | None
    seed: object = None

    def summary(self) -> dict:
        """JSON-ready summary (means and standard errors over trials)."""
        g = self.goals.astype(float)
        n = g.size
        cfg = self.config
        return {
            "maze": cfg.maze.name,
            "agents": cfg.n_agents,
            "steps": cfg.steps,
            "selector": cfg.selector.label,
            "methods": list(cfg.labels),
            "trials": n,
            "goals_mean": float(g.mean()),
            "goals_sem": float(g.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
            "conflicts_mean": float(self.conflicts.mean()),
            "method_share": dict(
                zip(
                    cfg.labels,
                    (self.method_counts.sum(0) / max(self.method_counts.sum(), 1)).tolist(),
                    strict=True,
                )
            ),
            "seed": self.seed if isinstance(self.seed, (int, type(None))) else str(self.seed),
        }


# ---------------------------------------------------------------------------
# Vectorized kernels


def _pick(mask: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Column of a uniformly random True entry of each row of ``mask`` (-1 if none)."""
    cnt = mask.sum(axis=1)
    k = np.minimum((u * cnt).astype(np.int64), np.maximum(cnt - 1, 0))
    cs = np.cumsum(mask, axis=1)
    col = np.argmax(cs > k[:, None], axis=1)
    return np.where(cnt > 0, col, -1)


def _resolve(gpos, gtgt, prio, occ):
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


def _initial(maze: Maze, B: int, N: int, rng):
    """Distinct random non-goal start cells and random goals, shape (B, N)."""
    cand = np.flatnonzero(maze.free.ravel())
    cand = cand[~np.isin(cand, maze.goals)]
    keys = rng.random((B, cand.size))
    pos = cand[np.argsort(keys, axis=1)[:, :N]]
    goal = rng.integers(0, maze.goals.size, size=(B, N))
    return pos.astype(np.int64), goal.astype(np.int64)


class _EventBuffer:
    def __init__(self):
        self.chunks = []

    def add(self, agents, start, end, method, cost, opp, opp_method, state):
        if len(agents):
            self.chunks.append(
                np.stack([agents, start, end, method, cost, opp, opp_method, state]).astype(
                    np.int64
                )
            )

    def columns(self) -> dict:
        names = (
            "agent",
            "start",
            "resolved",
            "method",
            "cost",
            "opponent",
            "opponent_method",
            "state",
        )
        if not self.chunks:
            return {k: np.zeros(0, dtype=np.int64) for k in names}
        a = np.concatenate(self.chunks, axis=1)
        return dict(zip(names, a, strict=True))


def simulate_maze(
    config: MazeConfig,
    trials: int = 1,
    seed=None,
    *,
    record_events: bool = False,
    Q0: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
    observer: Callable[[int, np.ndarray, np.ndarray], None] | None = None,
) -> MazeResult:
    """Run ``trials`` independent maze trials at once (vectorized over trials and agents).

    Parameters
    ----------
    config : MazeConfig
    trials : int
        Independent trials (each with its own start positions, goals and learners).
    seed : int, Generator or None
        Seeds one ``numpy.random.Generator``.
    record_events : bool
        Keep one row per conflict (see :func:`maze_events` to make an EventLog).
    Q0 : ndarray, shape (trials, agents, S, methods), optional
        Initial Q values of the learners (e.g. from a previous result), instead of random.
    progress : callable, optional
        Called with the fraction done (0..1) from time to time.
    observer : callable, optional
        Called after every step as ``observer(t, positions, goals)`` with the flat cell of
        each agent and the index of its current goal, both shape (trials, agents)
        (read-only views; for tests and animations).

    Returns
    -------
    MazeResult

    References
    ----------
    Thesis §6.2 (maze domain); the learners: thesis Algorithms 1 and 2.
    """
    return _run(
        config, trials, seed, record_events, Q0, progress, _step_vectorized, _resolve, observer
    )


def _step_vectorized(maze, pos_l, gpos, goal, coord, kind, phase, avoid, occ, u, B, C):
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
    col = _pick(mask, u[0])
    rnd = coord & (kind == 3)
    col = np.where(rnd, np.minimum((u[0] * 4).astype(np.int64), 3), col)
    tgt = np.take_along_axis(nb, np.maximum(col, 0)[:, None], axis=1)[:, 0]
    return np.where((col >= 0) & (tgt >= 0), tgt, pos_l)


def _run(config, trials, seed, record_events, Q0, progress, step_fn, resolve_fn, observer=None):
    trials = int(trials)
    if trials < 1:
        raise LctInputError(f"trials must be >= 1, got {trials}")
    rng = np.random.default_rng(seed)
    maze = config.maze
    B, N, T = trials, config.n_agents, config.steps
    A = B * N
    C = maze.n_cells
    G = maze.goals.size
    methods = config.methods
    M = len(methods)
    kinds = np.array([m.code for m in methods], dtype=np.int64)
    durs = np.array([m.steps for m in methods], dtype=np.int64)
    pos0, goal0 = _initial(maze, B, N, rng)
    pos_l = pos0.ravel().copy()
    goal = goal0.ravel().copy()
    trial_of = np.repeat(np.arange(B), N)
    offs = trial_of * C
    gpos = pos_l + offs
    occ = np.full(B * C, -1, dtype=np.int64)
    occ[gpos] = np.arange(A)
    selector = config.selector.make(
        A, N_STATES, config.labels, rng, None if Q0 is None else np.asarray(Q0).reshape(A, -1, M)
    )
    coord = np.zeros(A, dtype=bool)
    kind = np.zeros(A, dtype=np.int64)
    meth = np.zeros(A, dtype=np.int64)
    rem = np.zeros(A, dtype=np.int64)
    phase = np.zeros(A, dtype=np.int64)
    avoid = np.full(A, -1, dtype=np.int64)
    moves = np.zeros(A, dtype=np.int64)
    c_start = np.zeros(A, dtype=np.int64)
    c_opp = np.full(A, -1, dtype=np.int64)
    c_oppm = np.full(A, -1, dtype=np.int64)
    c_state = np.zeros(A, dtype=np.int64)
    reached = np.zeros(A, dtype=np.int64)
    n_conf = np.zeros(A, dtype=np.int64)
    mcount = np.zeros((A, M), dtype=np.int64)
    scount = np.zeros((A, N_STATES), dtype=np.int64)
    buf = _EventBuffer() if record_events else None
    goal_cells = maze.goals
    back_stop = config.back_stop
    every = max(1, T // 50)
    for t in range(T):
        u = rng.random((3, A))
        tgt_l = step_fn(maze, pos_l, gpos, goal, coord, kind, phase, avoid, occ, u, B, C)
        gtgt = tgt_l + offs
        ok, opp, lost = resolve_fn(gpos, gtgt, u[1], occ)
        blocked = ~coord & ~ok  # on task and not moving: always wanted to move
        # apply moves
        mv = np.flatnonzero(ok)
        occ[gpos[mv]] = -1
        occ[gtgt[mv]] = mv
        pos_l[mv] = tgt_l[mv]
        gpos[mv] = gtgt[mv]
        moves[mv] += coord[mv]
        arrive = mv[pos_l[mv] == goal_cells[goal[mv]]]
        if arrive.size:
            reached[arrive] += 1
            goal[arrive] = (goal[arrive] + 1 + (u[2][arrive] * (G - 1)).astype(np.int64)) % G
        # coordination progress; backing off ends early on reaching an open cell
        cur = np.flatnonzero(coord)
        phase[cur] += 1
        rem[cur] -= 1
        # waiting ends as soon as the blocked cell is free
        wt = cur[kind[cur] == 0]
        rem[wt[occ[avoid[wt] + offs[wt]] < 0]] = 0
        if back_stop:
            out = mv[coord[mv] & (kind[mv] == 2) & (maze.degree[pos_l[mv]] >= 3)]
            rem[out] = 0
        done = cur[rem[cur] == 0]
        if done.size:
            selector.resolved(done, t, moves[done])
            coord[done] = False
            if buf is not None:
                buf.add(
                    done,
                    c_start[done],
                    np.full(done.size, t),
                    meth[done],
                    moves[done],
                    c_opp[done],
                    c_oppm[done],
                    c_state[done],
                )
        # new conflicts
        new = np.flatnonzero(blocked)
        if new.size:
            o = opp[new]
            place = (maze.degree[pos_l[new]] >= 3).astype(np.int64)
            headon = gtgt[o] == gpos[new]
            rel = np.where(headon, 0, np.where(lost[new], 1, 2))
            st = place * 3 + rel
            told = rng.integers(0, N_STATES, new.size) if config.random_states else st
            choice = np.asarray(selector.conflict(new, told, t, rng), dtype=np.int64)
            coord[new] = True
            meth[new] = choice
            kind[new] = kinds[choice]
            rem[new] = durs[choice]
            phase[new] = 0
            avoid[new] = tgt_l[new]
            moves[new] = 0
            c_start[new] = t
            c_opp[new] = o
            c_state[new] = st
            c_oppm[new] = np.where(coord[o], meth[o], -1)
            n_conf[new] += 1
            mcount[new, choice] += 1  # agents are distinct
            scount[new, st] += 1
        if observer is not None:
            pv, gv = pos_l.reshape(B, N).view(), goal.reshape(B, N).view()
            pv.flags.writeable = gv.flags.writeable = False
            observer(t, pv, gv)
        if progress is not None and (t + 1) % every == 0:
            progress((t + 1) / T)
    if buf is not None:
        # conflicts still open at the horizon: truncated at T
        still = np.flatnonzero(coord)
        buf.add(
            still,
            c_start[still],
            np.full(still.size, T),
            meth[still],
            moves[still],
            c_opp[still],
            c_oppm[still],
            c_state[still],
        )
    Q = getattr(selector, "Q", None)
    return MazeResult(
        config=config,
        goals=reached.reshape(B, N).sum(axis=1),
        agent_goals=reached.reshape(B, N),
        conflicts=n_conf.reshape(B, N).sum(axis=1),
        method_counts=mcount.reshape(B, N, M).sum(axis=1),
        state_counts=scount.reshape(B, N, N_STATES).sum(axis=1),
        positions=pos_l.reshape(B, N).copy(),
        Q=None if Q is None else Q.reshape(B, N, *Q.shape[1:]).copy(),
        events=None if buf is None else buf.columns(),
        seed=seed,
    )


# ---------------------------------------------------------------------------
# Pure-Python per-agent reference (tests and benchmark)


def _step_reference(maze, pos_l, gpos, goal, coord, kind, phase, avoid, occ, u, B, C):
    """Targets of all agents, one agent at a time in pure Python."""
    A = len(pos_l)
    nbr = maze.nbr.tolist()
    dist = maze.dist
    out = np.empty(A, dtype=np.int64)
    for a in range(A):
        p = int(pos_l[a])
        base = int(gpos[a]) - p
        nb = nbr[p]
        dg = dist[goal[a]]
        dh = int(dg[p])
        free = [n >= 0 and occ[n + base] < 0 for n in nb]
        choices = None
        if not coord[a]:
            closer = [k for k in range(4) if nb[k] >= 0 and dg[nb[k]] == dh - 1]
            cf = [k for k in closer if free[k]]
            choices = cf or closer
        elif kind[a] == 1 and phase[a] == 0:
            choices = [k for k in range(4) if free[k] and nb[k] != avoid[a]]
        elif kind[a] == 2:
            far = [k for k in range(4) if nb[k] >= 0 and dg[nb[k]] == dh + 1]
            ff = [k for k in far if free[k]]
            choices = ff or far
        elif kind[a] == 3:
            k = min(int(u[0][a] * 4), 3)
            out[a] = nb[k] if nb[k] >= 0 else p
            continue
        if choices:
            k = min(int(u[0][a] * len(choices)), len(choices) - 1)
            out[a] = nb[choices[k]]
        else:
            out[a] = p
    return out


def _resolve_reference(gpos, gtgt, prio, occ):
    """Move resolution one agent at a time (claims by priority, then chains)."""
    A = len(gpos)
    claim = {}
    for a in range(A):
        if gtgt[a] != gpos[a]:
            t = int(gtgt[a])
            if t not in claim or (prio[a], a) < (prio[claim[t]], claim[t]):
                claim[t] = a
    ok = np.zeros(A, dtype=bool)
    opp = np.full(A, -1, dtype=np.int64)
    lost = np.zeros(A, dtype=bool)
    state = {}

    def moves(a, seen):
        if a in state:
            return state[a]
        if gtgt[a] == gpos[a] or claim[int(gtgt[a])] != a or a in seen:
            return False
        o = int(occ[gtgt[a]])
        r = True if o < 0 else moves(o, seen | {a})
        state[a] = r
        return r

    for a in range(A):
        if gtgt[a] == gpos[a]:
            continue
        w = claim[int(gtgt[a])]
        if w != a:
            opp[a], lost[a] = w, True
        elif moves(a, frozenset()):
            ok[a] = True
        else:
            opp[a] = occ[gtgt[a]]
    return ok, opp, lost


def simulate_maze_reference(config: MazeConfig, trials: int = 1, seed=None, **kw) -> MazeResult:
    """:func:`simulate_maze` with the per-agent kernels in pure Python (same random numbers).

    A slow reference for tests and the benchmark: for the same inputs and seed it must
    give exactly the same result as the vectorized simulator.
    """
    return _run(
        config,
        trials,
        seed,
        kw.get("record_events", False),
        kw.get("Q0"),
        None,
        _step_reference,
        _resolve_reference,
    )


# ---------------------------------------------------------------------------
# Events


def maze_events(result: MazeResult, trial_offset: int = 0):
    """The recorded conflicts of a result as an :class:`lctgames.events.EventLog`.

    One row per conflict: trial, robot (agent index), start and resolved step, method
    label, cost (cells moved while coordinating), opponent (the blocking agent),
    opponent_method (its method if it was coordinating, else ""), horizon (steps),
    state (:data:`STATE_LABELS`) and group size.  Conflicts still open at the horizon are
    truncated there.

    Raises
    ------
    LctInputError
        If the result was run without ``record_events=True``.
    """
    from lctgames.events import EventLog

    if result.events is None:
        raise LctInputError("this maze result has no events: run with record_events=True")
    ev = result.events
    cfg = result.config
    N = cfg.n_agents
    labels = np.array(cfg.labels + ("",))
    trial = ev["agent"] // N + trial_offset
    order = np.lexsort((ev["start"], ev["agent"]))
    n = order.size
    return EventLog(
        trial=trial[order].astype(str),
        robot=(ev["agent"][order] % N).astype(str),
        start=ev["start"][order].astype(float),
        resolved=ev["resolved"][order].astype(float),
        method=labels[ev["method"][order]],
        cost=ev["cost"][order].astype(float),
        opponent=(ev["opponent"][order] % N).astype(str),
        opponent_method=labels[ev["opponent_method"][order]],
        horizon=np.full(n, float(cfg.steps)),
        state=np.array(STATE_LABELS)[ev["state"][order]],
        group_size=np.full(n, N),
        source=f"maze:{cfg.maze.name}",
    )


# ---------------------------------------------------------------------------
# Sweeps (Figures 6.4 and 6.5)


def goals_sweep(
    maze,
    sizes,
    selectors,
    *,
    trials: int = 40,
    steps: int = 1000,
    seed: int = 0,
    progress: Callable[[float], None] | None = None,
    **config,
) -> dict:
    """Goals reached against group size for several selectors (thesis Figures 6.4, 6.5).

    Parameters
    ----------
    maze : str or Maze
    sizes : sequence of int
        Group sizes.
    selectors : sequence of str
        Selector names (``msl1``, ``ssl``, ``rnd``, a method label, ...).
    trials, steps, seed : int
        Independent trials per cell, steps per trial, base seed (cell ``(i, j)`` uses
        the seed sequence ``[seed, i, j]``).
    progress : callable, optional
        Called with the fraction of cells done.
    **config
        Further :class:`MazeConfig` fields (``gamma``, ``weight``, ``random_states`` ...).

    Returns
    -------
    dict
        ``{(n, selector): (mean goals, standard error)}`` over the trials.
    """
    out = {}
    sizes, selectors = list(sizes), list(selectors)
    total = len(sizes) * len(selectors)
    for i, n in enumerate(sizes):
        for j, sel in enumerate(selectors):
            cfg = MazeConfig(maze, n, steps, selector=sel, **config)
            g = simulate_maze(cfg, trials, seed=[seed, i, j]).goals.astype(float)
            sem = g.std(ddof=1) / math.sqrt(g.size) if g.size > 1 else 0.0
            out[n, sel] = (float(g.mean()), float(sem))
            if progress is not None:
                progress((i * len(selectors) + j + 1) / total)
    return out
