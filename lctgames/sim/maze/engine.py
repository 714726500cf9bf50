"""The maze's step loop: :func:`simulate_maze` runs all agents of all trials at once.

One step (the rules are in :mod:`lctgames.sim.maze`): the targets of every agent and the
simultaneous moves (the grid kernels of :mod:`lctgames.sim.grid`), goals reached
(:func:`~lctgames.sim.maze.world.apply_moves`), coordination progress (methods end, the
selector learns their cost) and new conflicts (the selector picks their methods).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import SeedLike, concrete_seed, generator
from lctgames.sim.contract import Selector, check_trials, flat_q_init
from lctgames.sim.grid import (
    N_STATES,
    ConflictRows,
    conflict_states,
    resolve_moves,
    step_targets,
)
from lctgames.sim.maze.config import MazeConfig, choice_space
from lctgames.sim.maze.result import MazeResult
from lctgames.sim.maze.world import Agents, Maze, apply_moves
from lctgames.sim.poses import PoseRecorder
from lctgames.sim.selectors import as_selector

__all__ = ["MazeEngine", "simulate_maze", "run_maze"]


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
    record_poses: bool = False,
) -> MazeResult:
    """Run ``trials`` independent maze trials at once (vectorized over trials and agents).

    Parameters
    ----------
    config : MazeConfig
    selector : str or Selector
        ``ssl`` (or ``ei``), ``msl1``, ``msl2`` (with ``:<w>`` the EI cost weight; default
        1), ``rnd``, ``fixed:<method>`` or a method name, or ``policy:<m0>;<m1>;...``
        (one method per state of :data:`~lctgames.sim.grid.STATE_LABELS`); see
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
    record_poses : bool
        Keep every agent's pose at every step (:attr:`MazeResult.poses`, the pose table
        ``lctgames detect`` reads; :mod:`lctgames.sim.poses`): at time ``t`` its cell at
        the start of step ``t`` (``x`` its column, ``y`` its row), the method it runs in
        step ``t`` (a conflict that starts at step ``s`` and is resolved at ``r`` runs its
        method in steps ``s + 1 .. r``: the blocked step itself is on task) and, in
        column ``moves``, the cells it has moved while coordinating before step ``t``;
        a last pose at ``t = steps``.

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
        record_poses=record_poses,
    )


def _coordinate(a: Agents, maze: Maze, mv, t: int, back_stop: bool, selector, buf) -> None:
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
            _record(buf, a, done, t)


def _record(buf: ConflictRows, a: Agents, agents: np.ndarray, end: int) -> None:
    """The conflicts of ``agents``, ended at step ``end``, as rows of ``buf``."""
    buf.add(agents, end, a.c_start, a.meth, a.moves, a.c_opp, a.c_oppm, a.c_state)


def _begin_conflicts(a, maze, new, opp, lost, tgt_l, gtgt, t, ctx) -> None:
    """Agents ``new`` (on task, their step refused) enter a conflict at step ``t``: the
    observed state, the selector's method, the bookkeeping."""
    kinds, durs, random_states, selector, rng = ctx
    o = opp[new]
    st = conflict_states(maze.degree[a.pos_l[new]] >= 3, gtgt[o] == a.gpos[new], lost[new])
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
    record_poses: bool = False,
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
    N, T, M = config.n_agents, config.steps, len(config.methods)
    a = Agents(config.maze, B, N, M, rng)
    state = sel.make_state(choice_space(config), B * N, rng, q_init=flat_q_init(q_init, B * N, M))
    eng = MazeEngine(
        config,
        a,
        state,
        rng,
        record_events=record_events,
        record_poses=record_poses,
        step_fn=step_fn,
        resolve_fn=resolve_fn,
    )
    every = max(1, T // 50)
    if progress is not None:
        progress(0, T)
    while not eng.over:
        t = eng.t
        eng.tick()
        if observer is not None:
            pv, gv = a.pos_l.reshape(B, N).view(), a.goal.reshape(B, N).view()
            pv.flags.writeable = gv.flags.writeable = False
            observer(t, pv, gv)
        if progress is not None and (t + 1) % every == 0:
            progress(t + 1, T)
    if progress is not None and T % every:
        progress(T, T)
    eng.finish()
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
        events=None if eng.buf is None else eng.buf.columns(),
        seed=seed,
        poses=None if eng.poses is None else eng.poses.rec.table(),
    )


class MazeEngine:
    """The trials of :func:`run_maze` stepped one step at a time (:meth:`tick`, then
    :meth:`finish` once :attr:`over`): the loop of :func:`run_maze` and of the maze's
    PettingZoo environment (:mod:`lctgames.envs`).

    Parameters
    ----------
    config : MazeConfig
    agents : Agents
        The agents of the trials (``Agents(config.maze, trials, n_agents, methods, rng)``).
    state : SelectorState
        The selector's state: it picks each new conflict's method and is told of its end.
    rng : numpy.random.Generator
        The run's stream (after the agents and the state were made from it).
    record_events, record_poses : bool
        Keep the conflict rows (:attr:`buf`) and the poses (:attr:`poses`).
    step_fn, resolve_fn : callable
        The grid kernels (see :func:`run_maze`).
    """

    def __init__(
        self,
        config: MazeConfig,
        agents: Agents,
        state,
        rng: np.random.Generator,
        *,
        record_events: bool = False,
        record_poses: bool = False,
        step_fn: Callable[..., np.ndarray] = step_targets,
        resolve_fn: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]] = resolve_moves,
    ):
        self.config, self.a, self.state, self.rng = config, agents, state, rng
        self.B = agents.pos_l.size // config.n_agents
        kinds = np.array([m.code for m in config.methods], dtype=np.int64)
        durs = np.array([m.steps for m in config.methods], dtype=np.int64)
        self.ctx = (kinds, durs, config.random_states, state, rng)
        self.buf = ConflictRows() if record_events else None
        self.poses = _Poses(config, self.B) if record_poses else None
        self.step_fn, self.resolve_fn = step_fn, resolve_fn
        self.t = 0

    @property
    def over(self) -> bool:
        """Every step of the trials has run."""
        return self.t >= self.config.steps

    def tick(self) -> None:
        """Step :attr:`t` (a tick, as the foraging engine's): targets, moves,
        coordination, new conflicts."""
        a, maze, t = self.a, self.config.maze, self.t
        if self.poses is not None:
            self.poses.add(t, a)
        u = self.rng.random((3, a.pos_l.size))
        tgt_l = self.step_fn(
            maze, a.pos_l, a.gpos, a.goal, a.coord, a.kind, a.phase, a.avoid, a.occ, u,
            self.B, maze.n_cells,
        )  # fmt: skip
        gtgt = tgt_l + a.offs
        ok, opp, lost = self.resolve_fn(a.gpos, gtgt, u[1], a.occ)
        blocked = ~a.coord & ~ok  # on task and not moving: always wanted to move
        mv = apply_moves(a, maze, ok, tgt_l, gtgt, u[2])
        if self.poses is not None:
            self.poses.moved(a, mv)
        _coordinate(a, maze, mv, t, self.config.back_stop, self.state, self.buf)
        new = np.flatnonzero(blocked)
        if new.size:
            _begin_conflicts(a, maze, new, opp, lost, tgt_l, gtgt, t, self.ctx)
        self.t = t + 1

    def finish(self) -> None:
        """After the last step: conflicts still open are truncated at the horizon."""
        T = self.config.steps
        if self.buf is not None:
            _record(self.buf, self.a, np.flatnonzero(self.a.coord), T)
        if self.poses is not None:
            self.poses.add(T, self.a, over=True)  # the last pose: every conflict ended (at T)


class _Poses:
    """The poses of ``record_poses``: a :class:`~lctgames.sim.poses.PoseRecorder` and the
    coordination moves so far."""

    def __init__(self, config: MazeConfig, B: int):
        N = config.n_agents
        self.shape = (B, N)
        self.width = config.maze.shape[1]
        self.rec = PoseRecorder(B, N, config.steps + 1, config.labels, "moves")
        self.moves = np.zeros(B * N)

    def add(self, t: int, a: Agents, over: bool = False) -> None:
        row, col = np.divmod(a.pos_l, self.width)
        method = np.where(a.coord & (not over), a.meth, -1)
        self.rec.add(float(t), *(v.reshape(self.shape) for v in (col, row, method, self.moves)))

    def moved(self, a: Agents, mv: np.ndarray) -> None:
        self.moves[mv] += a.coord[mv]  # as the conflict's cost counts them
