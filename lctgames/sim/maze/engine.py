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

Code: the maps, methods and step kernels are in :mod:`lctgames.sim.maze.world`; this
module holds the experiment (:class:`MazeConfig`, :func:`simulate_maze`,
:class:`MazeResult`, :func:`goals_sweep`).  The simulator follows the contract of
:mod:`lctgames.sim.contract` and is registered as ``"maze"``; its learners (SSL, MSL1,
MSL2) are :class:`lctgames.sim.ei_learner.EILearner`.

References
----------
Thesis §6.2 and Figure 6.3 (maze domain, up to 20 agents, N/S/E/W moves, goals chosen
at random; the maps here are new designs of the same character, the thesis's exact
maps being unreadable in the source).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import COUNT, Rule, SeedLike, concrete_seed, generator
from lctgames.errors import LctInputError
from lctgames.sim.contract import (
    ChoiceSpace,
    Selector,
    SimulatorInfo,
    check_trials,
    flat_q_init,
    register_simulator,
)
from lctgames.sim.maze.world import (
    DEFAULT_METHODS,
    MAPS,
    MAX_AGENTS,
    METHOD_KINDS,
    N_STATES,
    STATE_LABELS,
    Maze,
    MazeMethod,
    conflict_event_log,
    initial_positions,
    load_maze,
    method_key,
    parse_maze,
    parse_maze_method,
    parse_maze_methods,
    resolve_moves,
    step_targets,
)
from lctgames.sim.selectors import as_selector, parse_selector

if TYPE_CHECKING:
    from lctgames.events import EventLog

__all__ = [
    "MAPS",
    "MAX_AGENTS",
    "METHOD_KINDS",
    "DEFAULT_METHODS",
    "STATE_LABELS",
    "SIMULATOR",
    "Maze",
    "MazeMethod",
    "MazeConfig",
    "MazeResult",
    "parse_maze",
    "load_maze",
    "parse_maze_method",
    "parse_maze_methods",
    "choice_space",
    "simulate_maze",
    "goals_sweep",
]

#: Options of :func:`goals_sweep` (and the maze sweep task) that go to the selector.
LEARNER_OPTIONS = ("beta", "rho", "gamma", "weight")


# ---------------------------------------------------------------------------
# Configuration and result


@dataclass(frozen=True, init=False)
class MazeConfig:
    """One maze world (the selector and its learning parameters are not part of it).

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
    back_stop : bool
        End ``back`` early when the agent reaches an open cell (degree >= 3).
    random_states : bool
        Control experiment: the learners are told a uniformly random state instead of
        the observed one (the event log still records the observed state).  If MSL does
        as well with random states, its edge over SSL does not come from the states.
    """

    # The fields hold the parsed values; __init__ takes the wider inputs documented above
    # (a map name or text, a method list as text), so it is written out.
    maze: Maze
    n_agents: int
    steps: int
    methods: tuple[MazeMethod, ...]
    back_stop: bool
    random_states: bool

    def __init__(
        self,
        maze: str | Maze = "two",
        n_agents: int = 10,
        steps: int = 1000,
        methods: str | Iterable[str | MazeMethod] = DEFAULT_METHODS,
        back_stop: bool = False,
        random_states: bool = False,
    ) -> None:
        set_ = object.__setattr__  # frozen
        mz = maze if isinstance(maze, Maze) else load_maze(maze)
        set_(self, "maze", mz)
        set_(self, "methods", parse_maze_methods(methods))
        cap = min(MAX_AGENTS, mz.n_free - mz.goals.size)
        set_(self, "n_agents", Rule(integer=True, low=1, high=cap).check("n_agents", n_agents))
        set_(self, "steps", COUNT.check("steps", steps))
        set_(self, "back_stop", back_stop)
        set_(self, "random_states", random_states)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(m.label for m in self.methods)


def choice_space(config: MazeConfig) -> ChoiceSpace:
    """The selectors' view of a maze: its methods and the six states of
    :data:`STATE_LABELS`."""
    return ChoiceSpace(config.labels, N_STATES, method_key)


@dataclass(frozen=True)
class MazeResult:
    """Outcome of a batch of maze trials.

    Attributes
    ----------
    config : MazeConfig
    selector : str
        Label of the selector.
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
    q : ndarray or None
        Final Q values of the learners, shape (trials, agents, S, methods).
    events : dict of ndarray or None
        Raw event columns (see :meth:`event_log`), when recorded.
    seed : object
    """

    config: MazeConfig
    selector: str
    goals: np.ndarray
    agent_goals: np.ndarray
    conflicts: np.ndarray
    method_counts: np.ndarray
    state_counts: np.ndarray
    positions: np.ndarray
    q: np.ndarray | None
    events: dict | None
    seed: object = None

    @property
    def trials(self) -> int:
        return len(self.goals)

    def summary(self) -> dict:
        """JSON-ready summary: per-trial ``goals`` and ``conflicts``, their means (and the
        standard error of the goals), and ``method_share`` (fraction of conflicts per
        method)."""
        g = self.goals.astype(float)
        n = g.size
        cfg = self.config
        return {
            "simulator": "maze",
            "selector": self.selector,
            "methods": list(cfg.labels),
            "agents": cfg.n_agents,
            "trials": n,
            "seed": self.seed,
            "maze": cfg.maze.name,
            "steps": cfg.steps,
            "goals": self.goals.tolist(),
            "conflicts": self.conflicts.tolist(),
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
        }

    def event_log(self, trial_offset: int = 0) -> EventLog:
        """The recorded conflicts as an :class:`lctgames.events.EventLog`.

        One row per conflict: trial (plus ``trial_offset``), robot (agent index), start
        and resolved step, method label, cost (cells moved while coordinating), opponent
        (the blocking agent), opponent_method (its method if it was coordinating, else
        ""), horizon (steps), state (:data:`STATE_LABELS`) and group size.  Conflicts
        still open at the horizon are truncated there.  A row whose opponent_method
        differs from the method of the opponent's own overlapping row naming this agent
        (one agent's conflict spanning two of the other's) gets no opponent name, so the
        log does not read them as one conflict.

        Raises
        ------
        LctInputError
            If the result was run without ``record_events=True``.
        """
        if self.events is None:
            raise LctInputError("this maze result has no events: run with record_events=True")
        cfg = self.config
        return conflict_event_log(
            self.events, cfg.n_agents, cfg.labels, cfg.steps, f"maze:{cfg.maze.name}", trial_offset
        )


class _EventBuffer:
    names = ("agent", "start", "resolved", "method", "cost", "opponent", "opponent_method")

    def __init__(self):
        self.chunks = []

    def add(self, agents, end, a) -> None:
        """Rows of ``agents`` (conflict state from ``a``: an :class:`_Agents`) ending at
        ``end``."""
        if len(agents):
            self.chunks.append(
                np.stack(
                    [
                        agents,
                        a.c_start[agents],
                        np.full(agents.size, end),
                        a.meth[agents],
                        a.moves[agents],
                        a.c_opp[agents],
                        a.c_oppm[agents],
                        a.c_state[agents],
                    ]
                ).astype(np.int64)
            )

    def columns(self) -> dict:
        names = self.names + ("state",)
        if not self.chunks:
            return {k: np.zeros(0, dtype=np.int64) for k in names}
        a = np.concatenate(self.chunks, axis=1)
        return dict(zip(names, a, strict=True))


# ---------------------------------------------------------------------------
# The simulation


def simulate_maze(
    config: MazeConfig,
    selector: str | Selector = "msl1",
    *,
    trials: int = 1,
    seed: SeedLike = None,
    progress: ProgressCallback | None = None,
    q_init: np.ndarray | None = None,
    record_events: bool = False,
    observer: Callable[[int, np.ndarray, np.ndarray], None] | None = None,
) -> MazeResult:
    """Run ``trials`` independent maze trials at once (vectorized over trials and agents).

    Parameters
    ----------
    config : MazeConfig
    selector : str or Selector
        ``ssl`` (or ``ei``), ``msl1``, ``msl2`` (with ``:<w>`` the EI cost weight; default
        1), ``rnd``, ``fixed:<method>`` or a method name, or ``policy:<m0>;<m1>;...``
        (one method per state of :data:`STATE_LABELS`); see
        :func:`lctgames.sim.selectors.parse_selector` for the learner parameters.
    trials : int
        Independent trials (each with its own start positions, goals and learners).
    seed : int, Generator or None
        Seeds one ``numpy.random.Generator``.
    progress : callable, optional
        ``progress(done, total)`` in steps.
    q_init : ndarray, shape (trials, agents, S, methods), optional
        Initial Q values of the learners (e.g. ``q`` of a previous result), instead of
        random.
    record_events : bool
        Keep one row per conflict (:meth:`MazeResult.event_log`).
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
    return run_maze(
        config,
        selector,
        trials=trials,
        seed=seed,
        progress=progress,
        q_init=q_init,
        record_events=record_events,
        observer=observer,
    )


class _Agents:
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


def _apply_moves(a: _Agents, maze: Maze, ok, tgt_l, gtgt, u_goal) -> np.ndarray:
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


def _coordinate(a: _Agents, maze: Maze, mv, t: int, back_stop: bool, selector, buf) -> None:
    """Coordination progress: methods count down, waiting ends when the blocked cell is
    free, backing off (with ``back_stop``) on reaching an open cell; ended conflicts are
    resolved at step ``t``."""
    cur = np.flatnonzero(a.coord)
    a.phase[cur] += 1
    a.rem[cur] -= 1
    wt = cur[a.kind[cur] == 0]
    a.rem[wt[a.occ[a.avoid[wt] + a.offs[wt]] < 0]] = 0
    if back_stop:
        out = mv[a.coord[mv] & (a.kind[mv] == 2) & (maze.degree[a.pos_l[mv]] >= 3)]
        a.rem[out] = 0
    done = cur[a.rem[cur] == 0]
    if done.size:
        selector.resolved(done, t, a.moves[done])
        a.coord[done] = False
        if buf is not None:
            buf.add(done, t, a)


def _begin_conflicts(a, maze, new, opp, lost, tgt_l, gtgt, t, ctx) -> None:
    """Agents ``new`` (on task, their step refused) enter a conflict at step ``t``: the
    observed state, the selector's method, the bookkeeping."""
    kinds, durs, random_states, selector, rng = ctx
    o = opp[new]
    place = (maze.degree[a.pos_l[new]] >= 3).astype(np.int64)
    headon = gtgt[o] == a.gpos[new]
    rel = np.where(headon, 0, np.where(lost[new], 1, 2))
    st = place * 3 + rel
    told = rng.integers(0, N_STATES, new.size) if random_states else st
    choice = np.asarray(selector.conflict(new, told, t, rng, opponents=o), dtype=np.int64)
    a.coord[new] = True
    a.meth[new] = choice
    a.kind[new] = kinds[choice]
    a.rem[new] = durs[choice]
    a.phase[new] = 0
    a.avoid[new] = tgt_l[new]
    a.moves[new] = 0
    a.c_start[new] = t
    a.c_opp[new] = o
    a.c_state[new] = st
    a.c_oppm[new] = np.where(a.coord[o], a.meth[o], -1)
    a.n_conf[new] += 1
    a.mcount[new, choice] += 1  # agents are distinct
    a.scount[new, st] += 1


def run_maze(
    config: MazeConfig,
    selector: str | Selector,
    *,
    trials: int = 1,
    seed: SeedLike = None,
    progress: ProgressCallback | None = None,
    q_init: np.ndarray | None = None,
    record_events: bool = False,
    observer: Callable[[int, np.ndarray, np.ndarray], None] | None = None,
    step_fn: Callable[..., np.ndarray] = step_targets,
    resolve_fn: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]] = resolve_moves,
) -> MazeResult:
    """:func:`simulate_maze` with the step kernels as arguments (``step_fn`` and
    ``resolve_fn``: the vectorised ones, or the per-agent references of
    :mod:`lctgames.testing`, which must give the same result)."""
    B = check_trials(trials)
    budget.maze(config.n_agents, B, config.steps, record_events).require()
    sel = as_selector(selector, "maze", config.labels)
    seed = concrete_seed(seed)  # what the result records (a Generator: one integer drawn)
    rng = generator(seed)
    maze = config.maze
    N, T = config.n_agents, config.steps
    A, C = B * N, maze.n_cells
    M = len(config.methods)
    kinds = np.array([m.code for m in config.methods], dtype=np.int64)
    durs = np.array([m.steps for m in config.methods], dtype=np.int64)
    a = _Agents(maze, B, N, M, rng)
    state = sel.make_state(choice_space(config), A, rng, q_init=flat_q_init(q_init, A, M))
    ctx = (kinds, durs, config.random_states, state, rng)
    buf = _EventBuffer() if record_events else None
    every = max(1, T // 50)
    if progress is not None:
        progress(0, T)
    for t in range(T):
        u = rng.random((3, A))
        tgt_l = step_fn(
            maze, a.pos_l, a.gpos, a.goal, a.coord, a.kind, a.phase, a.avoid, a.occ, u, B, C
        )
        gtgt = tgt_l + a.offs
        ok, opp, lost = resolve_fn(a.gpos, gtgt, u[1], a.occ)
        blocked = ~a.coord & ~ok  # on task and not moving: always wanted to move
        mv = _apply_moves(a, maze, ok, tgt_l, gtgt, u[2])
        _coordinate(a, maze, mv, t, config.back_stop, state, buf)
        new = np.flatnonzero(blocked)
        if new.size:
            _begin_conflicts(a, maze, new, opp, lost, tgt_l, gtgt, t, ctx)
        if observer is not None:
            pv, gv = a.pos_l.reshape(B, N).view(), a.goal.reshape(B, N).view()
            pv.flags.writeable = gv.flags.writeable = False
            observer(t, pv, gv)
        if progress is not None and (t + 1) % every == 0:
            progress(t + 1, T)
    if progress is not None and T % every:
        progress(T, T)
    if buf is not None:
        buf.add(np.flatnonzero(a.coord), T, a)  # conflicts still open: truncated at T
    q = getattr(state, "q", None)
    return MazeResult(
        config=config,
        selector=sel.label,
        goals=a.reached.reshape(B, N).sum(axis=1),
        agent_goals=a.reached.reshape(B, N),
        conflicts=a.n_conf.reshape(B, N).sum(axis=1),
        method_counts=a.mcount.reshape(B, N, M).sum(axis=1),
        state_counts=a.scount.reshape(B, N, N_STATES).sum(axis=1),
        positions=a.pos_l.reshape(B, N).copy(),
        q=None if q is None else q.reshape(B, N, *q.shape[1:]).copy(),
        events=None if buf is None else buf.columns(),
        seed=seed,
    )


# ---------------------------------------------------------------------------
# Sweeps (Figures 6.4 and 6.5)


def _goals_cell(params: dict, seed: int) -> dict:
    """One (group size, selector) cell of :func:`goals_sweep` (a :func:`run_grid` task)."""
    cfg = params["configs"][params["agents"]]
    sel = parse_selector(params["selector"], "maze", methods=cfg.labels, **params["learner"])
    return simulate_maze(cfg, sel, trials=params["trials"], seed=seed).summary()


def goals_sweep(
    maze: str | Maze,
    sizes: Iterable[int],
    selectors: Iterable[str],
    *,
    trials: int = 40,
    steps: int = 1000,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    workers: int = 0,
    out: str | Path | None = None,
    **options: Any,
) -> dict[tuple[int, str], dict]:
    """Goals reached against group size for several selectors (thesis Figures 6.4, 6.5).

    The cells run through the sweep path (:func:`lctgames.sweep.run_grid`): each cell's
    seed is :func:`lctgames.sweep.run_seed` of ``seed`` and its content (size, selector,
    trials, steps and the fingerprint of the maze and options), never its position.

    Parameters
    ----------
    maze : str or Maze
    sizes : sequence of int
        Group sizes.
    selectors : sequence of str
        Selector names (``msl1``, ``ssl``, ``rnd``, a method label, ...).
    trials, steps, seed : int
        Independent trials per cell, steps per trial, base seed.
    progress : callable, optional
        ``progress(done, total)`` in cells.
    workers : int
        Worker processes (0: in this process).
    out : path, optional
        Keep the cells as sweep records in this JSON Lines file (a rerun resumes).
    **options
        Learner parameters of the selectors (``beta``, ``rho``, ``gamma``, ``weight``)
        and further :class:`MazeConfig` fields (``methods``, ``random_states`` ...).

    Returns
    -------
    dict
        ``{(n, selector): summary}``: the cell's :meth:`MazeResult.summary` (per trial
        ``goals`` and ``conflicts``; ``goals_mean``, ``goals_sem``, ``method_share``, ...),
        so a density fit (:func:`lctgames.experiments.density.fit_density`) can use every trial.
    """
    from lctgames.sweep import fingerprint, run_grid

    learner = {k: options.pop(k) for k in LEARNER_OPTIONS if k in options}
    sizes, selectors = list(dict.fromkeys(sizes)), list(dict.fromkeys(selectors))
    # every configuration and selector is built (and checked) before anything runs
    configs = {n: MazeConfig(maze, n, steps, **options) for n in sizes}
    for cfg in configs.values():
        for name in selectors:
            parse_selector(name, "maze", methods=cfg.labels, **learner)
    records = run_grid(
        _goals_cell,
        {"agents": [int(n) for n in sizes], "selector": [str(x) for x in selectors]},
        seed=seed,
        fixed={
            "trials": int(trials),
            "steps": int(steps),
            "world": fingerprint((maze, options, learner)),
        },  # fmt: skip
        context={"configs": configs, "learner": learner},
        workers=workers,
        out=out,
        progress=progress,
    )
    return {(r["params"]["agents"], r["params"]["selector"]): r["result"] for r in records}


#: The maze simulator's registration (:mod:`lctgames.sim.contract`).
SIMULATOR = register_simulator(
    SimulatorInfo(
        name="maze",
        description="agents walking between goals in a corridor maze (thesis §6.2)",
        selectors=("rnd", "ei", "msl1", "msl2", "ei-team", "aei", "policy", "fixed"),
        method_key=method_key,
        default_selector="msl1",
        simulate=simulate_maze,
        config=MazeConfig,
        choice_space=choice_space,
        default_weight=1.0,
    )
)
