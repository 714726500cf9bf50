"""The patrol simulator's step loop, vectorised over all agents of all trials.

The domain and its rules are described in :mod:`lctgames.sim.patrol`; this module runs
them (:func:`simulate_patrol`).  One step, for every agent of every trial still running
(flat agent index ``trial * n_agents + agent``, each trial on its own copy of the cells):

1. targets: a patroller's greedy action
   (:func:`~lctgames.sim.patrol.learning.greedy_actions`), a homing agent's shortest step
   home and a coordinating agent's method move (both by the grid kernel
   :func:`~lctgames.sim.grid.step_targets`), or stay;
2. simultaneous move resolution (:func:`~lctgames.sim.grid.resolve_moves`), then the swaps
   agreed by two swapping agents;
3. arrivals: dots eaten, states explored, rewards, idleness and visits;
4. Q-learning of the patrollers that moved by their own choice;
5. coordination progress (methods end; the selector learns the cost);
6. new conflicts for agents whose own move was refused (the selector picks a method);
7. battery: patrol, homing and charging switches;
8. episode ends (all dots eaten, or the cap): metrics, fresh dots.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import NON_NEGATIVE_INT, concrete_seed, generator
from lctgames.errors import LctInputError
from lctgames.sim.contract import SelectorState, check_trials, flat_q_init
from lctgames.sim.grid import (
    N_STATES,
    ConflictRows,
    conflict_states,
    resolve_moves,
    step_targets,
)
from lctgames.sim.patrol.config import PatrolConfig, choice_space
from lctgames.sim.patrol.learning import greedy_actions, initial_q, q_update, shaped_reward
from lctgames.sim.patrol.result import PatrolResult, division_of_labour
from lctgames.sim.selectors import as_selector

__all__ = ["simulate_patrol", "run_patrol", "patrol_loop"]

_PATROL, _HOMING, _CHARGING = 0, 1, 2
_SWAP = "swap"


def simulate_patrol(
    config: PatrolConfig,
    selector="ei",
    *,
    trials: int = 1,
    seed=None,
    progress: ProgressCallback | None = None,
    q_init: np.ndarray | None = None,
    record_events: bool = False,
    trace_steps: int = 0,
    watch: int | None = None,
    observer: Callable[[int, dict], None] | None = None,
) -> PatrolResult:
    """Run ``trials`` independent patrol trials at once (vectorised over trials and agents).

    Parameters
    ----------
    config : PatrolConfig
    selector : str or Selector
        How a conflict's coordination method is chosen: ``ei`` (EI learning, thesis
        Algorithm 1; ``ei:<w>`` with cost weight ``w``, default 1), ``msl1``, ``msl2``,
        ``rnd``, ``policy:<m0>;...;<m5>``, or a method name (see
        :func:`lctgames.sim.selectors.parse_selector` for the learner parameters).
    trials : int
    seed : int, Generator or None
    progress : callable, optional
        ``progress(done, total)`` in episodes over all trials.
    q_init : ndarray, shape (trials, agents, S, methods), optional
        Initial Q values of a learning conflict selector.
    record_events : bool
        Keep one row per conflict (:meth:`PatrolResult.event_log`).
    trace_steps : int
        Record rewards, ``γ max Q(s')`` and positions for the first steps
        (:attr:`PatrolResult.trace`).
    watch : int, optional
        A free cell (e.g. that of :data:`FIGURE_STATES`) whose learning steps are all
        recorded (``trace["visits"]``); with ``trace_steps`` also its Q values per step.
    observer : callable, optional
        Called after every step as ``observer(step, frame)``, ``frame`` a dict of
        read-only arrays: ``positions``, ``busy``, ``homing`` (trials, agents),
        ``dots_left`` (trials, cells), ``episode``, ``ended``, ``coverage`` (trials,); on
        the step an episode ends, before its dots come back.

    Returns
    -------
    PatrolResult

    References
    ----------
    Hernández et al. (2012) (the patrol task and its Q-learning); thesis Algorithm 1 (EI).
    """
    return run_patrol(
        config,
        selector,
        trials=trials,
        seed=seed,
        progress=progress,
        q_init=q_init,
        record_events=record_events,
        trace_steps=trace_steps,
        watch=watch,
        observer=observer,
    )


def run_patrol(
    config: PatrolConfig,
    selector,
    *,
    trials=1,
    seed=None,
    progress=None,
    q_init=None,
    record_events=False,
    trace_steps=0,
    watch=None,
    observer=None,
    **kernels,
) -> PatrolResult:
    """:func:`simulate_patrol` with the step kernels as keyword arguments (``choose_fn``,
    ``update_fn``, ``step_fn``, ``resolve_fn`` of
    :func:`patrol_loop`: by default the vectorised ones; the
    per-agent references of :mod:`lctgames.testing` must give the same result)."""
    if not isinstance(config, PatrolConfig):
        raise LctInputError(f"config must be a PatrolConfig, got {type(config).__name__}")
    B = check_trials(trials)
    budget.patrol(
        config.n_agents, B, config.episodes, config.max_episode_steps, record_events,
        free_cells=config.map.n_free,
    ).require()  # fmt: skip
    sel = as_selector(selector, "patrol", config.labels)
    trace_steps = NON_NEGATIVE_INT.check("trace_steps", trace_steps)
    if watch is not None:
        if isinstance(watch, bool) or not isinstance(watch, (int, np.integer)):
            raise LctInputError(f"watch must be a free-cell index, got {watch!r}")
        if not 0 <= watch < config.map.n_free:
            raise LctInputError(f"watch must be in 0..{config.map.n_free - 1}, got {watch}")
        watch = int(watch)
    seed = concrete_seed(seed)  # what the result records (a Generator: one integer drawn)
    rng = generator(seed)
    A = B * config.n_agents
    state = sel.make_state(
        choice_space(config), A, rng, q_init=flat_q_init(q_init, A, len(config.methods))
    )
    out = patrol_loop(
        config,
        state,
        B,
        rng,
        progress=progress,
        record_events=record_events,
        trace_steps=trace_steps,
        watch=watch,
        observer=observer,
        **kernels,
    )
    return PatrolResult(config=config, selector=sel.label, seed=seed, **out)


class _Team:
    """Mutable state of a batch of trials (agents flat, cells per trial)."""

    def __init__(self, cfg, B: int, rng):
        pm = cfg.map
        N, F = cfg.n_agents, pm.n_free
        A = B * N
        self.B, self.N, self.A, self.F = B, N, A, F
        self.trial = np.repeat(np.arange(B), N)
        self.offs = self.trial * F
        self.home = np.tile(pm.homes[:N], B)
        self.pos = self.home.copy()
        self.gpos = self.pos + self.offs
        self.ori = np.zeros(A, dtype=np.int64)  # N until the first move
        self.occ = np.full(B * F, -1, dtype=np.int64)
        self.occ[self.gpos] = np.arange(A)
        self.mode = np.full(A, _PATROL, dtype=np.int64)
        cap = cfg.battery
        self.battery = np.full(A, np.inf if cap is None else float(cap))
        self.stranded = np.zeros(A, dtype=bool)
        self.homing_trips = np.zeros(A, dtype=np.int64)
        # learning
        self.Q = initial_q(A, pm.valid, cfg.multiplier)
        self.Ncount = np.zeros(self.Q.shape, dtype=np.int32)
        self.streak = np.zeros(A, dtype=np.int64)
        self.ep_dots = np.zeros(A, dtype=np.int64)
        # what is known eaten / explored: per trial (shared) or per agent
        K = B if cfg.share else A
        self.key = self.trial if cfg.share else np.arange(A)
        self.known = np.zeros((K, F), dtype=bool)
        self.explored = np.zeros((K, F, 4), dtype=bool)
        self.n_known = np.zeros(K, dtype=np.int64)
        self.n_explored = np.zeros(K, dtype=np.int64)
        # the world's dots (ground truth, per trial)
        self.is_dot = pm.dot_value != 0
        self.n_dot_cells = int(self.is_dot.sum())
        self.dotval = np.zeros((B, F), dtype=np.int64)
        self.eaten = np.zeros((B, F), dtype=bool)
        self.n_eaten = np.zeros(B, dtype=np.int64)
        # episodes
        E = cfg.episodes
        self.active = np.ones(B, dtype=bool)
        self.episode = np.zeros(B, dtype=np.int64)
        self.ep_len = np.zeros(B, dtype=np.int64)
        self.ep_steps = np.zeros((B, E), dtype=np.int64)
        self.ep_start = np.zeros((B, E), dtype=np.int64)
        self.complete = np.zeros((B, E), dtype=bool)
        self.overlap = np.full((B, E), np.nan)
        self.exclusive = np.full((B, E), np.nan)
        self.end = np.zeros(B, dtype=np.int64)
        self.last_episode = np.zeros(B, dtype=bool)  # the team is stranded
        # visits and idleness (of the dot cells)
        self.visited = np.zeros((A, F), dtype=bool)  # this episode
        self.visits = np.zeros((A, F), dtype=np.int64)  # whole trial
        self.last = np.zeros((B, F), dtype=np.int64)
        self.idle_sum = np.zeros(B)
        self.last_sum = np.zeros(B)  # sum of ``last`` over the dot cells
        self.idle_worst = np.zeros(B, dtype=np.int64)
        # conflicts
        self.coord = np.zeros(A, dtype=bool)
        self.meth = np.zeros(A, dtype=np.int64)
        self.kcode = np.zeros(A, dtype=np.int64)
        self.is_swap = np.zeros(A, dtype=bool)
        self.rem = np.zeros(A, dtype=np.int64)
        self.phase = np.zeros(A, dtype=np.int64)
        self.avoid = np.full(A, -1, dtype=np.int64)
        self.c_goal = np.zeros(A, dtype=np.int64)
        self.cost = np.zeros(A, dtype=np.int64)
        self.c_start = np.zeros(A, dtype=np.int64)
        self.c_opp = np.full(A, -1, dtype=np.int64)
        self.c_oppm = np.full(A, -1, dtype=np.int64)
        self.c_state = np.zeros(A, dtype=np.int64)
        self.n_conf = np.zeros(A, dtype=np.int64)
        self.mcount = np.zeros((A, len(cfg.methods)), dtype=np.int64)
        self.scount = np.zeros((A, N_STATES), dtype=np.int64)
        self._new_dots(np.arange(B), cfg, rng)
        self.arrive(np.arange(A), start=True)

    def _new_dots(self, trials: np.ndarray, cfg, rng) -> None:
        """Fresh dots for ``trials``: fixed ones worth 1, variable ones drawn."""
        pm = cfg.map
        var = pm.dot_value < 0
        lo, hi = cfg.variable_values
        vals = np.broadcast_to(pm.dot_value, (trials.size, self.F)).copy()
        if var.any():
            vals[:, var] = rng.integers(lo, hi + 1, size=(trials.size, int(var.sum())))
        self.dotval[trials] = vals
        self.eaten[trials] = False
        self.n_eaten[trials] = 0
        keys = trials if cfg.share else np.flatnonzero(np.isin(self.trial, trials))
        self.known[keys] = False
        self.explored[keys] = False
        self.n_known[keys] = 0
        self.n_explored[keys] = 0

    def arrive(self, agents: np.ndarray, start: bool = False):
        """Agents ``agents`` (distinct) are on new cells: eat, explore, visit.  With
        ``start`` they are where an episode begins: their cells count as explored and
        eaten, but not as moves (no visit, no streak).

        Returns the value of the dot each ate as far as it knew (its ``dot(s)``), and its
        dot streak and dots eaten this episode before this step."""
        c, b, k = self.pos[agents], self.trial[agents], self.key[agents]
        ori = self.ori[agents]
        fresh = ~self.explored[k, c, ori]
        self.explored[k, c, ori] = True
        np.add.at(self.n_explored, k, fresh)
        new_dot = self.is_dot[c] & ~self.known[k, c]
        dot = np.where(new_dot, self.dotval[b, c], 0)
        self.known[k, c] = True
        np.add.at(self.n_known, k, new_dot)
        world = self.is_dot[c] & ~self.eaten[b, c]
        self.eaten[b, c] = True
        np.add.at(self.n_eaten, b, world)
        self.visited[agents, c] = True
        if start:
            return dot, None, None
        self.visits[agents, c] += 1
        ate = dot > 0
        streak, eaten = self.streak[agents], self.ep_dots[agents]
        self.streak[agents] = np.where(ate, streak + 1, 0)
        self.ep_dots[agents] += ate
        return dot, streak, eaten


def patrol_loop(
    cfg: PatrolConfig,
    state: SelectorState,
    B: int,
    rng: np.random.Generator,
    *,
    progress: ProgressCallback | None = None,
    record_events: bool = False,
    trace_steps: int = 0,
    watch: int | None = None,
    observer: Callable[[int, dict], None] | None = None,
    choose_fn: Callable[..., np.ndarray] = greedy_actions,
    update_fn: Callable[..., tuple[np.ndarray, np.ndarray]] = q_update,
    step_fn: Callable[..., np.ndarray] = step_targets,
    resolve_fn: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]] = resolve_moves,
) -> dict:
    """Simulate ``B`` trials of ``cfg`` with the conflict selector's state ``state``.

    ``choose_fn`` and ``update_fn`` are the Q-learning kernels
    (:func:`~lctgames.sim.patrol.learning.greedy_actions`,
    :func:`~lctgames.sim.patrol.learning.q_update`), ``step_fn`` and ``resolve_fn`` the
    grid kernels (:func:`~lctgames.sim.grid.step_targets`,
    :func:`~lctgames.sim.grid.resolve_moves`); or per-agent references of all four
    that must give the same result (tests, benchmark).  Returns the dict of fields of a
    :class:`~lctgames.sim.patrol.result.PatrolResult` (without ``config``, ``selector``,
    ``seed``).
    """
    tm = _Team(cfg, B, rng)
    methods = (
        np.array([m.kernel_code for m in cfg.methods], dtype=np.int64),
        np.array([m.kind == _SWAP for m in cfg.methods]),
        np.array([m.steps for m in cfg.methods], dtype=np.int64),
    )
    n_dots = int(tm.is_dot.sum())
    buf = ConflictRows() if record_events else None
    cov = []
    tr = _Trace(trace_steps, tm.A, watch)
    total, done_units = B * cfg.episodes, 0
    if progress is not None:
        progress(0, total)
    t = 0
    while tm.active.any():
        now = t + 1
        u = rng.random((4, tm.A))
        live = tm.active[tm.trial] & ~tm.stranded
        pa, acts, tgt = _targets(tm, cfg, live, u, choose_fn, step_fn)
        ok, opp, lost, swapped, moved = _moves(tm, cfg.map, live, tgt, u, resolve_fn)
        old_pos, old_ori = tm.pos.copy(), tm.ori.copy()
        blocked = live & ~tm.coord & (tgt != tm.pos) & ~ok
        _apply_moves(tm, cfg.map, moved, np.where(ok, tgt, tm.pos), swapped)
        dot, prev_streak, prev_dots = tm.arrive(moved)
        _idleness(tm, live, now)
        ended = tm.active & (tm.n_eaten == n_dots)
        own = ok[pa]
        la = pa[own]
        if la.size:  # learning of the patrollers that moved by their own choice
            i = np.searchsorted(moved, la)
            k = tm.key[la]
            r = shaped_reward(
                dot[i], prev_streak[i], prev_dots[i], tm.n_known[k], tm.n_explored[k],
                cfg.incremental,
            )  # fmt: skip
            _, disc = update_fn(
                tm.Q, tm.Ncount, la, old_pos[la], old_ori[la], acts[own], r, tm.pos[la],
                ended[tm.trial[la]], cfg.gamma,
            )  # fmt: skip
            tr.learned(t, la, old_pos[la], old_ori[la], acts[own], r, disc, tm.Q)
        tr.record(t, tm)
        _coordinate(tm, swapped, now, state, buf, live)
        if cfg.battery is not None:
            _battery(tm, cfg, live)
        cov.append(np.where(tm.active, tm.n_eaten / n_dots, np.nan).astype(np.float32))
        tm.ep_len[tm.active] += 1
        ended |= tm.active & (tm.ep_len >= cfg.max_episode_steps)
        lost_team = tm.active & tm.stranded.reshape(B, -1).all(axis=1)
        if lost_team.any():  # nobody can move: the trial is over
            tm.last_episode[lost_team] = True
            ended |= lost_team
        # no conflict begins in a trial that ends now (its cycle would have no length)
        final = ended & ((tm.episode + 1 >= cfg.episodes) | tm.last_episode)
        new = np.flatnonzero(blocked & ~tm.stranded & ~final[tm.trial])
        if new.size:
            _begin_conflicts(tm, cfg.map, new, opp, lost, tgt, now, state, rng, methods)
        if observer is not None:
            observer(now, _frame(tm, ended))
        if ended.any():
            _end_episodes(tm, cfg, np.flatnonzero(ended), now, rng)
            done_units += int(ended.sum())
            if progress is not None:
                progress(done_units, total)
        t += 1
    return _collect(tm, state, buf, cov, tr)


def _targets(tm: _Team, cfg, live, u, choose_fn, step_fn):
    """Where every agent wants to go: a patroller's greedy action, a homing agent's
    shortest step home and a coordinating agent's method move (the grid kernel,
    with the home or the opponent's cell as the goal), otherwise its own cell.

    Returns the patrollers, their actions and every agent's target cell."""
    pm = cfg.map
    pa = np.flatnonzero(live & ~tm.coord & (tm.mode == _PATROL))
    acts = choose_fn(
        tm.Q[pa, tm.pos[pa], tm.ori[pa]], pm.valid[tm.pos[pa]], u[0][pa],
        cfg.epsilon, u[2][pa], u[3][pa],
    )  # fmt: skip
    tgt = tm.pos.copy()
    tgt[pa] = pm.moves[tm.pos[pa], acts]
    kern = np.flatnonzero(live & (tm.coord | (tm.mode == _HOMING)))
    if kern.size:
        c = tm.coord[kern]
        tgt[kern] = step_fn(
            pm, tm.pos[kern], tm.gpos[kern], np.where(c, tm.c_goal[kern], tm.home[kern]),
            c, tm.kcode[kern], tm.phase[kern], tm.avoid[kern], tm.occ, u[:, kern],
            tm.B, tm.F,
        )  # fmt: skip
    return pa, acts, tgt


def _moves(tm: _Team, pm, live, tgt, u, resolve_fn):
    """Simultaneous moves (the grid resolution: claims by priority, chains, no
    head-on swaps), then the swaps two swapping agents agreed on.

    Returns ``ok``, ``opp``, ``lost`` of the resolution, the swapping agents and all
    agents that move."""
    ok, opp, lost = resolve_fn(tm.gpos, tgt + tm.offs, u[1], tm.occ)
    swapped = _swaps(tm, pm, live)
    moving = ok.copy()
    moving[swapped] = True
    return ok, opp, lost, swapped, np.flatnonzero(moving)


def _collect(tm: _Team, state, buf, cov, tr) -> dict:
    """The result fields at the end of the run."""
    B, N, F = tm.B, tm.N, tm.F
    if buf is not None:  # conflicts still open when their trial ended: truncated there
        still = np.flatnonzero(tm.coord)
        _record(buf, tm, still, tm.end[tm.trial[still]])
    dots = np.flatnonzero(tm.is_dot)
    idle_mean = tm.idle_sum / np.maximum(tm.end, 1) / max(dots.size, 1)
    worst = np.maximum(tm.idle_worst, (tm.end[:, None] - tm.last[:, dots]).max(axis=1))
    q = state.q
    return dict(
        episode_steps=tm.ep_steps,
        episode_start=tm.ep_start,
        complete=tm.complete,
        steps=tm.end.copy(),
        coverage=np.stack(cov, axis=1) if cov else np.zeros((B, 0), np.float32),
        idleness_mean=idle_mean,
        idleness_worst=worst,
        overlap=tm.overlap,
        exclusive=tm.exclusive,
        visits=tm.visits.reshape(B, N, F),
        conflicts=tm.n_conf.reshape(B, N).sum(axis=1),
        method_counts=tm.mcount.reshape(B, N, -1).sum(axis=1),
        state_counts=tm.scount.reshape(B, N, -1).sum(axis=1),
        homing_trips=tm.homing_trips.reshape(B, N).sum(axis=1),
        stranded=tm.stranded.reshape(B, N).sum(axis=1),
        patrol_q=tm.Q.reshape(B, N, F, 4, 4),
        visits_count=tm.Ncount.reshape(B, N, F, 4, 4),
        q=None if q is None else q.reshape(B, N, *q.shape[1:]).copy(),
        trace=tr.result(B, N),
        events=None if buf is None else buf.columns(),
    )


def _swaps(tm: _Team, pm, live) -> np.ndarray:
    """Agents whose swap goes through this step: both swapping, each other's opponent,
    adjacent."""
    sw = np.flatnonzero(live & tm.coord & tm.is_swap)
    if sw.size == 0:
        return sw
    j = tm.c_opp[sw]
    mutual = tm.coord[j] & tm.is_swap[j] & (tm.c_opp[j] == sw)
    mutual &= pm.dist[tm.pos[sw], tm.pos[j]] == 1
    return sw[mutual]


def _apply_moves(tm: _Team, pm, moved: np.ndarray, new_pos: np.ndarray, swapped) -> None:
    """Move ``moved`` to ``new_pos`` (swapping agents to their partner's cell); the
    orientation becomes the move's direction."""
    if moved.size == 0:
        return
    new_pos = new_pos.copy()
    new_pos[swapped] = tm.pos[tm.c_opp[swapped]]
    old = tm.pos[moved]
    new = new_pos[moved]
    tm.ori[moved] = np.argmax(pm.moves[old] == new[:, None], axis=1)
    tm.occ[tm.gpos[moved]] = -1
    tm.pos[moved] = new
    tm.gpos[moved] = new + tm.offs[moved]
    tm.occ[tm.gpos[moved]] = moved
    tm.battery[moved] -= 1
    tm.cost[moved] += tm.coord[moved]


def _idleness(tm: _Team, live, now: int) -> None:
    """Cells under an agent are seen now; accumulate the idleness of the dot cells."""
    on = np.flatnonzero(live)
    b, c = tm.trial[on], tm.pos[on]
    gap = np.where(tm.is_dot[c], now - tm.last[b, c], 0)
    np.maximum.at(tm.idle_worst, b, gap)
    tm.last[b, c] = now
    tm.visited[on, c] = True
    # sum over the dot cells of (now - last seen), kept from the running sum of ``last``
    np.add.at(tm.last_sum, b, gap)
    tm.idle_sum += np.where(tm.active, tm.n_dot_cells * now - tm.last_sum, 0)


def _coordinate(tm: _Team, swapped, now: int, state, buf, live) -> None:
    """Methods count down; a wait or swap ends when the blocked cell is free, a swap when
    it went through (cost +1 for the step aside); ended conflicts are resolved now."""
    cur = np.flatnonzero(tm.coord & live)
    if cur.size == 0:
        return
    tm.phase[cur] += 1
    tm.rem[cur] -= 1
    still = cur[(tm.kcode[cur] == 0)]
    tm.rem[still[tm.occ[tm.avoid[still] + tm.offs[still]] < 0]] = 0
    if swapped.size:
        tm.cost[swapped] += 1
        tm.rem[swapped] = 0
    done = cur[tm.rem[cur] <= 0]
    if done.size:
        state.resolved(done, now, tm.cost[done])
        tm.coord[done] = False
        if buf is not None:
            _record(buf, tm, done, np.full(done.size, now))


def _begin_conflicts(tm, pm, new, opp, lost, tgt, now, state, rng, methods) -> None:
    """Agents ``new`` (their own move refused) enter a conflict now: the observed state
    (the grid worlds' place x relation), the selector's method, the bookkeeping."""
    kcodes, swaps, durs = methods
    o = opp[new]
    st = conflict_states(pm.degree[tm.pos[new]] >= 3, tgt[o] == tm.pos[new], lost[new])
    choice = np.asarray(state.conflict(new, st, now, rng), dtype=np.int64)
    tm.coord[new] = True
    tm.meth[new] = choice
    tm.kcode[new] = kcodes[choice]
    tm.is_swap[new] = swaps[choice]
    tm.rem[new] = durs[choice]
    tm.phase[new] = 0
    tm.avoid[new] = tgt[new]
    tm.c_goal[new] = tm.pos[o]
    tm.cost[new] = 0
    tm.c_start[new] = now
    tm.c_opp[new] = o
    tm.c_state[new] = st
    tm.c_oppm[new] = np.where(tm.coord[o], tm.meth[o], -1)
    tm.n_conf[new] += 1
    tm.mcount[new, choice] += 1
    tm.scount[new, st] += 1


def _battery(tm: _Team, cfg, live) -> None:
    """Patrol -> homing when the battery is low, homing -> charging at home, charging ->
    patrol when full; an empty battery away from home strands the agent."""
    pm, cap, reserve = cfg.map, cfg.battery, cfg.reserve
    charge = cap / cfg.charge_steps
    free = live & ~tm.coord
    low = free & (tm.mode == _PATROL) & (tm.battery <= pm.dist[tm.pos, tm.home] + reserve)
    tm.mode[low] = _HOMING
    tm.homing_trips[low] += 1
    docked = free & (tm.mode == _HOMING) & (tm.pos == tm.home)
    tm.mode[docked] = _CHARGING
    ch = live & (tm.mode == _CHARGING) & ~docked
    tm.battery[ch] = np.minimum(tm.battery[ch] + charge, cap)
    full = ch & (tm.battery >= cap)
    tm.mode[full] = _PATROL
    tm.stranded |= live & (tm.battery <= 0) & (tm.pos != tm.home)


def _end_episodes(tm: _Team, cfg, ended: np.ndarray, now: int, rng) -> None:
    """Close the episodes of trials ``ended``: steps, completion, division of labour;
    fresh dots; trials with all their episodes done stop (their open conflicts are closed
    at their end when the events are collected)."""
    e = tm.episode[ended]
    tm.ep_steps[ended, e] = tm.ep_len[ended]
    tm.complete[ended, e] = tm.n_eaten[ended] == tm.is_dot.sum()
    V = tm.visited.reshape(tm.B, tm.N, tm.F)[ended]
    tm.overlap[ended, e], tm.exclusive[ended, e] = division_of_labour(V)
    tm.episode[ended] += 1
    tm.ep_len[ended] = 0
    agents = np.flatnonzero(np.isin(tm.trial, ended))
    tm.visited[agents] = False
    tm.streak[agents] = 0
    tm.ep_dots[agents] = 0
    over = (tm.episode[ended] >= cfg.episodes) | tm.last_episode[ended]
    finished, going = ended[over], ended[~over]
    if going.size:
        tm.ep_start[going, tm.episode[going]] = now
        tm._new_dots(going, cfg, rng)
        tm.arrive(np.flatnonzero(np.isin(tm.trial, going)), start=True)
    if finished.size:
        tm.active[finished] = False
        tm.end[finished] = now


def _frame(tm: _Team, ended) -> dict:
    """What an observer sees after a step: read-only views, shape (trials, agents) or
    (trials, cells)."""
    B, N = tm.B, tm.N
    out = {
        "positions": tm.pos.reshape(B, N),
        "dots_left": tm.is_dot & ~tm.eaten,
        "busy": tm.coord.reshape(B, N),
        "homing": (tm.mode != _PATROL).reshape(B, N),
        "episode": tm.episode,
        "ended": ended,
        "coverage": tm.n_eaten / max(int(tm.is_dot.sum()), 1),
    }
    out = {k: np.asarray(v).view() for k, v in out.items()}
    for v in out.values():
        v.flags.writeable = False
    return out


class _Trace:
    """Records for the paper's Figures 2-4: every step of the first ``steps`` steps, and
    every learning step taken from the watched cell."""

    def __init__(self, steps: int, A: int, watch: int | None) -> None:
        self.steps = int(steps)
        self.watch = watch
        if self.steps:
            self.reward = np.full((self.steps, A), np.nan)
            self.discounted = np.full((self.steps, A), np.nan)
            self.q = np.full((self.steps, A, 4, 4), np.nan)
            self.pos = np.zeros((self.steps, A), dtype=np.int64)
        self.log: list[tuple[np.ndarray, ...]] = []

    def learned(self, t, agents, cells, oris, acts, r, disc, Q) -> None:
        if t < self.steps:
            self.reward[t, agents] = r
            self.discounted[t, agents] = disc
        if self.watch is not None:
            at = np.flatnonzero(cells == self.watch)
            if at.size:
                a = agents[at]
                self.log.append(
                    (np.full(at.size, t + 1), a, oris[at], acts[at], r[at], disc[at],
                     Q[a, self.watch, oris[at]])
                )  # fmt: skip

    def record(self, t, tm: _Team) -> None:
        if t < self.steps:
            self.pos[t] = tm.pos
            if self.watch is not None:
                self.q[t] = tm.Q[:, self.watch]

    def result(self, B: int, N: int):
        if not self.steps and self.watch is None:
            return None

        def per(x):
            return np.moveaxis(x, 0, 1).reshape(B, N, *x.shape[:1], *x.shape[2:])

        out: dict[str, np.ndarray | int | dict[str, np.ndarray]] = {}
        if self.steps:
            out.update(
                reward=per(self.reward), discounted=per(self.discounted), position=per(self.pos)
            )
            if self.watch is not None:
                out["q"] = per(self.q)
        if self.watch is not None:
            out["watch"] = int(self.watch)
            names = ("step", "agent", "orientation", "action", "reward", "discounted", "q")
            cols = [np.concatenate(c) for c in zip(*self.log, strict=True)] if self.log else (
                [np.zeros(0, dtype=np.int64)] * 4 + [np.zeros(0)] * 2 + [np.zeros((0, 4))]
            )  # fmt: skip
            v = dict(zip(names, cols, strict=True))
            v["trial"], v["agent"] = v["agent"] // N, v["agent"] % N
            out["visits"] = v
        return out


def _record(buf: ConflictRows, tm: _Team, agents: np.ndarray, end) -> None:
    """The conflicts of ``agents``, ended at ``end`` (a step, or one per agent), as rows."""
    buf.add(agents, end, tm.c_start, tm.meth, tm.cost, tm.c_opp, tm.c_oppm, tm.c_state)
