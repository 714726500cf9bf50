"""The multi-foraging runs: trials of a batch of teams, step by step, and the training and
evaluation of every team (:func:`run_teams`, :func:`simulate`).

A step of every robot of every team (arrays of shape ``(teams, robots)``) runs through
phases (:func:`run_trial`):

1. :func:`~lctgames.sim.multiforage.world.perceive` and the Q update of the previous step;
2. behaviour choice (epsilon-greedy, :class:`~lctgames.sim.multiforage.learning.QTables`);
3. :func:`~lctgames.sim.multiforage.world.task_vectors` (what each behaviour steers
   towards) and :func:`~lctgames.sim.multiforage.world.avoidance` (robots, obstacles,
   walls, noise): the motor-schema sum;
4. :meth:`Conflicts.step <lctgames.sim.multiforage.conflicts.Conflicts.step>` (conflicts
   begin and end, EI cycles close);
5. :func:`~lctgames.sim.multiforage.world.move` (walls, undo moves into obstacles or other
   robots);
6. :func:`~lctgames.sim.multiforage.world.gripper` (drop, deliver, pick up);
7. :func:`~lctgames.sim.multiforage.rewards.step_rewards`.

The model is described in :mod:`lctgames.sim.multiforage`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import SEED, concrete_seed
from lctgames.errors import LctInputError
from lctgames.sim.multiforage.config import (
    BEHAVIOURS,
    EVALUATE,
    N_STATES,
    TEAM_SIZE,
    TRAIN,
    TRIALS,
    MultiForageConfig,
)
from lctgames.sim.multiforage.conflicts import Conflicts, Events
from lctgames.sim.multiforage.learning import QTables
from lctgames.sim.multiforage.result import MultiForageResult
from lctgames.sim.multiforage.rewards import RewardSpec, parse_reward, step_rewards
from lctgames.sim.multiforage.world import (
    Environment,
    Setup,
    World,
    avoidance,
    gripper,
    make_environments,
    move,
    perceive,
    task_vectors,
)

__all__ = ["run_trial", "run_teams", "simulate"]

SeedArg = int | Sequence[int] | np.random.SeedSequence | np.random.Generator | None


def run_trial(
    su: Setup,
    learner: QTables,
    rng: np.random.Generator,
    *,
    learn: bool,
    epsilon: float,
    events: Events | None,
    trial: int,
    phase: int,
    visits: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """One trial of every team.

    Parameters
    ----------
    su : Setup
    learner : lctgames.sim.multiforage.learning.QTables
        One table per robot slot (flat index ``team * robots + robot``).
    rng : numpy.random.Generator
    learn : bool
        Apply Q updates.
    epsilon : float
        Exploration of the behaviour choice.
    events : Events or None
        Where to log this trial's conflicts (None: not logged).
    trial, phase : int
        Trial index and phase (0 training, 1 evaluation) written into the events.
    visits : ndarray, shape (teams * robots * states,), optional
        Incremented by the steps each robot spends in each state.

    Returns
    -------
    delivered : ndarray, shape (teams,)
    changes : ndarray, shape (teams, robots)
        Policy changes (Q updates that changed the greedy behaviour).
    """
    cfg = su.cfg
    B, N = su.shape
    fa = su.flat_active
    w = World.fresh(su, rng)
    cf = Conflicts(su.shape, events, trial, phase)
    changes = np.zeros(B * N, dtype=np.int64)
    prev = None
    n = cfg.n_steps
    for k in range(n + 1):
        now = k * cfg.dt
        carry_col = w.carry_colour(su)
        s, (near_r, near_b) = perceive(
            cfg, w.x, w.y, carry_col, w.ax, w.ay, w.astate == 0, w.head, su.buffers
        )
        s_act = s.ravel()[fa]
        if learn and prev is not None:
            changes[fa] += learner.update(fa, prev[0], prev[1], prev[2], s_act)
        if k == n:
            break
        if visits is not None:
            np.add.at(visits, fa * N_STATES + s_act, 1)
        a_act = learner.choose(fa, s_act, epsilon, rng)
        act = np.zeros(B * N, dtype=np.int64)
        act[fa] = a_act
        act = act.reshape(B, N)

        gx, gy, bin_dist = task_vectors(su, w, act, near_r, near_b, rng)
        vx, vy, dx, dy, d2 = avoidance(su, w, rng)
        vx += gx
        vy += gy
        vn = np.hypot(vx, vy)
        vn = np.where(vn > 1e-12, vn, 1.0)
        ux, uy = vx / vn, vy / vn
        w.head = np.arctan2(uy, ux)
        closed_ei = cf.step(su, now, d2, dx, dy, ux, uy, act, s)

        held = w.carry >= 0
        own = np.where(carry_col == 1, 1, 0)  # the bin of the carried colour
        d_before = np.where(own == 1, bin_dist[1], bin_dist[0])
        move(su, w, ux, uy, d2)
        d_after = np.hypot(su.bcx[own] - w.x, su.bcy[own] - w.y)
        delivered, dropped, picked = gripper(su, w, act, carry_col, near_r, near_b)
        rew = step_rewards(
            su.codes,
            su.lam,
            delivered=delivered,
            picked=picked,
            dropped=dropped,
            carrying=held,
            dist_before=d_before,
            dist_after=d_after,
            closed_ei=closed_ei,
            active=su.active,
        )
        prev = (s_act, a_act, rew.ravel()[fa])
    cf.close(cf.on, n * cfg.dt)
    return w.delivered, changes.reshape(B, N)


def run_teams(
    config: MultiForageConfig,
    rewards: Sequence[str] | str = ("local", "global", "shaped"),
    agents: Sequence[int] | int | None = None,
    *,
    trials: int = 5,
    train: int = 300,
    evaluate: int = 10,
    seed: SeedArg = None,
    log_events: str = "eval",
    q_init: ArrayLike | None = None,
    progress: ProgressCallback | None = None,
) -> MultiForageResult:
    """Train and evaluate one team per (reward, team size, trial), all at once.

    Every team starts from random Q tables, learns for ``train`` trials in its own random
    environment, then runs ``evaluate`` evaluation trials without exploration (see
    :mod:`lctgames.sim.multiforage`).  The ``trials`` independent trials (the batch
    dimension of the simulator contract; Balch's "five randomly generated environments")
    are one environment each, shared by the teams of every reward and size (common random
    layouts, so rewards are compared on the same worlds); environment ``e`` derives from
    ``seed`` and ``e`` alone.

    Parameters
    ----------
    config : MultiForageConfig
    rewards : str or sequence of str
        Reward names (:func:`lctgames.sim.multiforage.rewards.parse_reward`).
    agents : int or sequence of int, optional
        Team sizes, 1..50 (default ``config.n_agents``).
    trials : int
        Independent trials: random environments, one team each per (reward, size)
        (Balch 1999: 5).
    train : int
        Training trials per team (Balch 1999: 300); 0 evaluates the initial policies.
    evaluate : int
        Evaluation trials per team (>= 1).
    seed : int, SeedSequence, Generator or None
        A Generator is replaced by a seed drawn from it (recorded in the result).
    log_events : {"eval", "all", "none"}
        Which trials' conflicts to keep (``"all"`` adds the training trials).
    q_init : array_like, optional
        Initial Q tables instead of random ones: one table ``(states, behaviours)`` for
        every robot (e.g. ``policy_q(hand_coded_policy())``), or the ``q`` of an earlier
        result of the same rewards, sizes and trials, ``(teams, robots, states,
        behaviours)``.
    progress : callable, optional
        ``progress(done, total)`` with ``total = train + evaluate`` sequential trials,
        from ``(0, total)`` to ``(total, total)``.

    Returns
    -------
    MultiForageResult
    """
    if not isinstance(config, MultiForageConfig):
        raise LctInputError(f"config must be a MultiForageConfig, got {type(config).__name__}")
    cfg = config
    specs, size_list = _rewards_and_sizes(cfg, rewards, agents)
    E = TRIALS.check("trials", trials)
    T = TRAIN.check("train", train)
    K = EVALUATE.check("evaluate", evaluate)
    if log_events not in ("eval", "all", "none"):
        raise LctInputError(f"log_events must be eval, all or none, got {log_events!r}")
    N = max(size_list)
    recorded, ss = _seed_sequence(seed)
    # the run's size before any environment, table or record is allocated
    budget.multiforage(len(specs), size_list, E, T, K, cfg.n_steps, log_events).require()
    env_ss, run_ss = ss.spawn(2)
    env = make_environments(cfg, E, max_robots=N, seed=env_ss)
    rng = np.random.default_rng(run_ss)

    combos = [(sp, n, e) for sp in specs for n in size_list for e in range(E)]
    B = len(combos)
    su = _setup(cfg, combos, env, N)
    q0 = None if q_init is None else _q_tables(q_init, B, N)
    learner = QTables(
        B * N, N_STATES, len(BEHAVIOURS), alpha=cfg.alpha, gamma=cfg.gamma, rng=rng, q=q0
    )
    events = Events()
    d_train, d_eval, changes, visits = _train_and_evaluate(
        su, learner, rng, T, K, log_events, events, progress
    )
    q = learner.Q.reshape(B, N, N_STATES, len(BEHAVIOURS))
    return MultiForageResult(
        config=cfg,
        selector=",".join(sp.name for sp in specs),
        seed=recorded,
        reward=tuple(sp.name for sp, _, _ in combos),
        n_agents=np.array([n for _, n, _ in combos], dtype=np.int64),
        environment=np.array([e for _, _, e in combos], dtype=np.int64),
        delivered_train=d_train,
        delivered=d_eval,
        policy_changes=changes,
        policies=np.argmax(q, axis=3).astype(np.int8),
        visits=visits.reshape(B, N, N_STATES),
        q=q.copy(),
        columns=events.columns(),
        meta={"seed": recorded, "environment": env},
    )


def _rewards_and_sizes(
    cfg: MultiForageConfig, rewards: Sequence[str] | str, agents: Sequence[int] | int | None
) -> tuple[list[RewardSpec], list[int]]:
    """The rewards (parsed, distinct, at least one) and team sizes (distinct, at least one;
    default ``cfg.n_agents``) of a run."""
    specs = [parse_reward(rw) for rw in ([rewards] if isinstance(rewards, str) else rewards)]
    if not specs:
        raise LctInputError("give at least one reward")
    names = [sp.name for sp in specs]
    if len(set(names)) != len(names):
        raise LctInputError(f"rewards repeat: {', '.join(names)}")
    if agents is None:
        agents = cfg.n_agents
    size_list = [agents] if isinstance(agents, (int, np.integer)) else list(agents)
    size_list = [TEAM_SIZE.check("team size", n) for n in size_list]
    if not size_list or len(set(size_list)) != len(size_list):
        raise LctInputError(f"team sizes must be distinct and at least one, got {size_list}")
    return specs, size_list


def _seed_sequence(seed: SeedArg) -> tuple[object, np.random.SeedSequence]:
    """The seed a result records (a Generator replaced by an integer drawn from it) and the
    :class:`numpy.random.SeedSequence` of the run."""
    if isinstance(seed, np.random.Generator):
        seed = concrete_seed(seed)  # recorded as the integer drawn from it
    elif isinstance(seed, bool | np.bool_ | int | np.integer):
        seed = int(SEED.check("seed", seed))  # (an integer rule: already an int)
    try:
        ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"seed: {seed!r:.60} cannot seed a generator ({exc})") from None
    return seed, ss


def _setup(
    cfg: MultiForageConfig, combos: list[tuple[RewardSpec, int, int]], env: Environment, N: int
) -> Setup:
    """The constants of a batch: one team per ``(reward, size, environment)`` of ``combos``,
    padded to ``N`` robot slots."""
    codes = np.array([sp.code for sp, _, _ in combos], dtype=np.int64)
    lam = np.array([sp.ei for sp, _, _ in combos])
    n_agents = np.array([n for _, n, _ in combos], dtype=np.int64)
    env_idx = np.array([e for _, _, e in combos], dtype=np.int64)
    active = np.arange(N)[None, :] < n_agents[:, None]
    start = env.robots[env_idx].copy()
    # padding slots wait far outside the field, far from each other
    far = -1e4 * (1 + np.arange(N, dtype=float))
    start[..., 0] = np.where(active, start[..., 0], far[None, :])
    start[..., 1] = np.where(active, start[..., 1], -1e4)
    return Setup(cfg, codes, lam, active, env.obstacles[env_idx], env.attractors[env_idx], start)


def _train_and_evaluate(
    su: Setup,
    learner: QTables,
    rng: np.random.Generator,
    T: int,
    K: int,
    log_events: str,
    events: Events,
    progress: ProgressCallback | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``T`` training trials then ``K`` evaluation trials of every team of ``su``.

    Returns the attractors delivered per training and per evaluation trial, the policy
    changes per robot and trial, and the steps per (robot slot, state) in evaluation."""
    cfg = su.cfg
    B, N = su.shape
    d_train = np.zeros((B, T), dtype=np.int64)
    d_eval = np.zeros((B, K), dtype=np.int64)
    changes = np.zeros((B, N, T + K), dtype=np.int64)
    visits = np.zeros(B * N * N_STATES, dtype=np.int64)
    total = T + K
    if progress is not None:
        progress(0, total)
    for t in range(total):
        training = t < T
        eps = cfg.epsilon * cfg.epsilon_decay**t if training else cfg.eval_epsilon
        log = log_events == "all" or (log_events == "eval" and not training)
        k = t if training else t - T
        got, ch = run_trial(
            su,
            learner,
            rng,
            learn=training or cfg.eval_learning,
            epsilon=eps,
            events=events if log else None,
            trial=k,
            phase=0 if training else 1,
            visits=None if training else visits,
        )
        changes[:, :, t] = ch
        if training:
            d_train[:, k] = got
        else:
            d_eval[:, k] = got
        if progress is not None:
            progress(t + 1, total)
    return d_train, d_eval, changes, visits


def _q_tables(q_init, B: int, N: int) -> np.ndarray:
    """``q_init`` checked and broadcast to ``(B * N, states, behaviours)``."""
    try:
        q = np.asarray(q_init, dtype=float)
    except (TypeError, ValueError):
        raise LctInputError("q_init must be an array of numbers") from None
    one, full = (N_STATES, len(BEHAVIOURS)), (B, N, N_STATES, len(BEHAVIOURS))
    if q.shape not in (one, full):
        raise LctInputError(
            f"q_init must have shape (states, behaviours) = {one} or (teams, robots, "
            f"states, behaviours) = {full}, got {q.shape}"
        )
    if not np.all(np.isfinite(q)):
        raise LctInputError("q_init must be finite")
    return np.broadcast_to(q, full).reshape(B * N, N_STATES, len(BEHAVIOURS))


def simulate(
    config: MultiForageConfig,
    reward: str | RewardSpec = "local",
    *,
    trials: int = 5,
    train: int = 300,
    evaluate: int = 10,
    seed: SeedArg = None,
    progress: ProgressCallback | None = None,
    q_init: ArrayLike | None = None,
    log_events: str = "eval",
) -> MultiForageResult:
    """One learning system: ``config.n_agents`` robots with one reward, ``trials`` teams.

    The simulator contract's call (:mod:`lctgames.sim.contract`): the reward takes the
    place of the selector (what the robots' learning differs by; there is no conflict
    method to select here, the behaviours avoid other robots themselves).  The same as
    :func:`run_teams` with one reward and one team size; see there.
    """
    return run_teams(
        config,
        [parse_reward(reward).name],
        [config.n_agents],
        trials=trials,
        train=train,
        evaluate=evaluate,
        seed=seed,
        log_events=log_events,
        q_init=q_init,
        progress=progress,
    )
