"""Balch's multi-robot multi-foraging with learned behaviour selection (Balch 1999).

The task (Balch 1999 §2): a 10 m x 10 m field holds 40 attractors, 20 red and 20 blue, and
five obstacles of 1 m² each (discs of radius 0.564 m, 5% of the field), at random.  A home
zone of radius 3 m holds two colour-coded delivery areas (bins, 1 m squares).  One to eight
disc robots collect the attractors and put each into the bin of its colour; performance
is the number of attractors properly delivered in a 10-minute trial (delivered ones leave
the field; nothing is replaced).

Behaviours (Balch 1999 §3), motor schemas in the style of Arkin's: each one adds a task
vector to avoidance vectors (obstacles, other robots, walls: a repulsion that grows
linearly inside a sphere of influence) and a little noise; the robot moves at its speed
along the sum.

===================  ==============================================================  =======
behaviour            task vector                                                     gripper
===================  ==============================================================  =======
``wander``           keep going, turning at random (a random walk of the heading)    open
``stay_near_home``   wander plus an attraction to the homebase (as strong as the     open
                     wander vector at the home-zone edge)
``acquire_red``      towards the nearest visible red attractor (wander if none)      grasps
``acquire_blue``     towards the nearest visible blue attractor (wander if none)     grasps
``deliver_red``      towards the red bin                                             closed
``deliver_blue``     towards the blue bin                                            closed
===================  ==============================================================  =======

An open gripper releases what it holds (seed: "when close enough to deposit the attractor
in the delivery area, most agents learn to open their gripper and transition to one of the
wander assemblages"): into the bin of its colour it is *delivered*; anywhere else (the
other bin included) it is *dropped* and lies there to be picked up again.  An acquire
behaviour grasps the nearest visible attractor of its colour once it is within reach
(robot radius + 0.1 m); two robots reaching for one attractor in one step: the lower index
gets it.  Hard contact: a move that would overlap an obstacle or another robot is undone
(the overlap loop of :mod:`lctgames.sim.foraging`); robots stay inside the walls.

Perceptual state (Balch 1999 Table 1), nine bits, bit ``k`` of the state number is
``FEATURES[k]``: red/blue attractor visible (a free attractor within ``vision`` metres,
no occlusion), visible outside the home zone, red/blue in the gripper, within the home
zone, close enough to the red/blue bin to drop into it (robot centre within the reach of
the bin square).

Learning: each robot has its own Q table over (512 states, 6 behaviours), uniform random
in [0, 1) at the start ("random policies"), and at every movement step selects a
behaviour epsilon-greedily and applies one-step Q-learning,
``Q[s,a] += alpha (r + gamma max_b Q[s',b] - Q[s,a])``, with the reward ``r`` of
:mod:`lctgames.sim.multiforage.rewards`.  Exploration decays per trial,
``epsilon * epsilon_decay ** trial``.  A team learns for ``train`` trials in one random
*environment* (obstacles, attractors and the robots' starting points, restored at the
start of every trial; the paper trains 300 trials in each of five environments), then is
evaluated for ``evaluate`` trials without exploration (``eval_epsilon = 0``), still
learning (``eval_learning``): a robot that meets a state it rarely saw in training
would otherwise keep a random initial choice there, and a greedy choice that leads
nowhere (parking in the wrong bin) would trap it for the rest of the trial, while
learning lowers that choice's value until another one wins.  Parameter values
(``alpha``, ``gamma``, ``epsilon``, speed, vision, avoidance gains) are not given by the
seed; the defaults are documented choices, not fitted to its figures.

Modules: :mod:`~lctgames.sim.multiforage.world` (configuration, layouts, perception),
:mod:`~lctgames.sim.multiforage.rewards`, :mod:`~lctgames.sim.multiforage.kernel` (the
per-step phases), :mod:`lctgames.sim.multiforage.learning` (the Q tables); this module runs
batches of teams and holds their results.

Metrics: attractors delivered per trial; *policy changes* per robot and trial (Q updates
that change the greedy behaviour of the updated state, seed §5); the greedy policies and
the states visited in evaluation, from which :mod:`lctgames.sim.multiforage.diversity` computes
social
entropy.  Conflicts (another robot ahead within ``conflict_distance`` robot radii,
edge to edge, as in :mod:`lctgames.sim.foraging`) are logged in the lctgames event
schema with the behaviour as the "method", the opponent's behaviour, and the perceptual
state, so ``lctgames build``, ``equilibria`` and ``check`` apply.

Vectorisation: every array has shape ``(teams, robots, ...)``; teams of every reward,
size and environment run together in one batch (smaller teams are padded with inactive
robot slots far outside the field), one step of all of them per NumPy pass.

References
----------
Balch, T., "Reward and diversity in multirobot foraging" (Balch 1999), §2-§6 and Table 1;
Balch 1998 (PhD thesis, Georgia Tech); Arkin 1989 (motor schemas); Watkins & Dayan 1992
(Q-learning); Mataric 1997 (shaped reinforcement).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import SEED, Rule, concrete_seed
from lctgames.errors import LctInputError
from lctgames.sim.multiforage.kernel import Events, Setup, run_trial
from lctgames.sim.multiforage.learning import QTables
from lctgames.sim.multiforage.rewards import RewardSpec, parse_reward
from lctgames.sim.multiforage.world import (
    BEHAVIOURS,
    FEATURES,
    N_STATES,
    Environment,
    MultiForageConfig,
    make_environments,
    perceive,
    state_bits,
)

if TYPE_CHECKING:
    from lctgames.events import EventLog

__all__ = [
    "BEHAVIOURS",
    "FEATURES",
    "N_STATES",
    "DEFAULT_THRESHOLD",
    "MultiForageConfig",
    "Environment",
    "make_environments",
    "perceive",
    "state_bits",
    "RewardSpec",
    "parse_reward",
    "MultiForageResult",
    "run_teams",
    "simulate",
    "TEAM_SIZE",
    "TRIALS",
    "TRAIN",
    "EVALUATE",
    "hand_coded_policy",
    "policy_q",
]

#: Values run_teams takes (the CLI options and the sweep task's keys use the same rules):
#: a team size (as MultiForageConfig.n_agents), independent trials, training and
#: evaluation trials per team.
TEAM_SIZE = Rule(integer=True, low=1, high=50)
TRIALS = Rule(integer=True, low=1, high=10_000)
TRAIN = Rule(integer=True, low=0, high=100_000)
EVALUATE = Rule(integer=True, low=1, high=100_000)

#: Clustering distance at which the simple social entropy H groups policies: robots
#: whose behaviours differ in at most a quarter of the team's time share a group.
DEFAULT_THRESHOLD = 0.25


@dataclass(frozen=True)
class MultiForageResult:
    """Outcome of :func:`run_teams`: one row per team (reward x size x environment).

    Attributes
    ----------
    config : MultiForageConfig
    seed : object
        The seed given.
    selector : str
        The reward names, comma-separated (the contract's selector label: here the reward
        is what the robots' learning differs by).
    reward : tuple of str
        Reward name of each team.
    n_agents : ndarray of int, shape (teams,)
        Team size of each team.
    environment : ndarray of int, shape (teams,)
        Index of each team's environment, ``0..trials-1`` (its independent trial).
    delivered_train : ndarray, shape (teams, train)
        Attractors delivered in each training trial.
    delivered : ndarray, shape (teams, evaluate)
        Attractors delivered in each evaluation trial.
    policy_changes : ndarray, shape (teams, robots, train + evaluate)
        Policy changes of each robot in each trial, training trials first (padding
        slots: 0; evaluation trials have changes only with ``config.eval_learning``).
    policies : ndarray of int8, shape (teams, robots, states)
        Greedy behaviour per state at the end (after the evaluation trials).
    visits : ndarray of int, shape (teams, robots, states)
        Steps each robot spent in each state during evaluation.
    q : ndarray, shape (teams, robots, states, behaviours)
        Final Q tables.
    columns : dict of ndarray
        Conflict events of the logged trials (``team``, ``trial`` = trial index within
        the phase, ``phase`` 0 train / 1 evaluation, ``robot``, ``start``, ``resolved``,
        ``behaviour``, ``opponent``, ``opponent_behaviour``, ``state``).
    """

    config: MultiForageConfig
    selector: str
    seed: object
    reward: tuple
    n_agents: np.ndarray
    environment: np.ndarray
    delivered_train: np.ndarray
    delivered: np.ndarray
    policy_changes: np.ndarray
    policies: np.ndarray
    visits: np.ndarray
    q: np.ndarray
    columns: dict
    meta: dict = field(default_factory=dict)

    @property
    def teams(self) -> int:
        """Number of teams: rewards x team sizes x trials."""
        return len(self.reward)

    @property
    def trials(self) -> int:
        """Independent trials (environments, one team each) per (reward, size) cell."""
        return int(len(np.unique(self.environment)))

    def cells(self) -> list[tuple[str, int]]:
        """The distinct (reward, team size) cells, in order of first appearance."""
        seen: dict[tuple[str, int], None] = {}  # an ordered set
        for rw, n in zip(self.reward, self.n_agents.tolist(), strict=True):
            seen.setdefault((rw, int(n)), None)
        return list(seen)

    def select(self, reward: str | None = None, n_agents: int | None = None) -> np.ndarray:
        """Indices of the teams with this reward and/or team size."""
        keep = np.ones(self.teams, dtype=bool)
        if reward is not None:
            keep &= np.array([r == parse_reward(reward).name for r in self.reward])
        if n_agents is not None:
            keep &= self.n_agents == int(n_agents)
        return np.flatnonzero(keep)

    def diversity(
        self, team: int, *, threshold: float = DEFAULT_THRESHOLD, method: str = "complete"
    ) -> tuple[float, float]:
        """Social entropy of one team: ``(H at threshold, hierarchic S)``.

        Policies are compared on the states the team visited in evaluation, each
        weighted by the team's share of time in it
        (:func:`lctgames.sim.multiforage.diversity.policy_distances`).
        """
        from lctgames.sim.multiforage.diversity import (
            hierarchic_social_entropy,
            policy_distances,
            social_entropy_at,
        )

        n = int(self.n_agents[team])
        if n < 2:
            return 0.0, 0.0
        w = self.visits[team, :n].sum(axis=0).astype(float)
        d = policy_distances(self.policies[team, :n], w)
        return social_entropy_at(d, threshold, method), hierarchic_social_entropy(d, method)

    def event_log(self, teams: Iterable[int] | None = None, phase: str = "eval") -> EventLog:
        """The conflicts of some teams as an :class:`lctgames.events.EventLog`.

        Trials are named ``"<reward>/n<size>/e<environment>/<t|e><k>"`` (training or
        evaluation trial ``k``); the method is the behaviour the robot ran when the
        conflict started, ``state`` its perceptual state, ``cost`` 0 (this world has no
        fuel, so EI is the share of the cycle spent in conflict).  An opponent that has
        no conflict of its own in that trial is written "" (the schema knows only robots
        with rows), and so is the opponent of a row whose ``opponent_method`` (the
        opponent's behaviour when this conflict began) differs from the behaviour of the
        opponent's own overlapping row naming this robot (one conflict spanning two of
        the other's, :func:`lctgames.events.contradictions`).

        Parameters
        ----------
        teams : sequence of int, optional
            Default: all teams.
        phase : {"eval", "train", "all"}
        """
        from lctgames.events import EventLog, contradictions

        c = self.columns
        keep = np.ones(len(c["team"]), dtype=bool)
        if teams is not None:
            keep &= np.isin(c["team"], np.asarray(list(teams), dtype=np.int64))
        if phase not in ("eval", "train", "all"):
            raise LctInputError(f"phase must be eval, train or all, got {phase!r}")
        if phase != "all":
            keep &= c["phase"] == (1 if phase == "eval" else 0)
        cols = {k: v[keep] for k, v in c.items()}
        team = cols["team"]
        names = np.array(
            [
                f"{self.reward[t]}/n{self.n_agents[t]}/e{self.environment[t]}/"
                for t in range(self.teams)
            ]
            + [""]
        )
        trial = np.char.add(
            np.char.add(names[team], np.where(cols["phase"] == 1, "e", "t")),
            cols["trial"].astype(str),
        )
        # the schema only knows robots with rows of their own
        key = (team * 2 + cols["phase"]) * 1_000_000 + cols["trial"]
        own = np.unique(key * 1000 + cols["robot"])
        known = np.isin(key * 1000 + cols["opponent"], own)
        # a robot's conflict can span two of its opponent's, whose behaviour changed in
        # between: those rows would read as one conflict seen two ways, so their opponent
        # is left unknown (as the foraging simulator does)
        claim, _ = contradictions(
            key,
            cols["robot"],
            np.where(known, cols["opponent"], -1),
            cols["start"],
            cols["resolved"],
            cols["behaviour"],
            cols["opponent_behaviour"],
        )
        known[claim] = False
        labels = np.array(BEHAVIOURS)
        return EventLog(
            trial=trial,
            robot=cols["robot"].astype(str),
            start=cols["start"],
            resolved=cols["resolved"],
            method=labels[cols["behaviour"]],
            cost=np.zeros(len(team)),
            opponent=np.where(known, cols["opponent"].astype(str), ""),
            opponent_method=labels[cols["opponent_behaviour"]],
            horizon=np.full(len(team), self.config.horizon),
            state=cols["state"].astype(str),
            group_size=self.n_agents[team],
        )

    def summary(
        self,
        *,
        threshold: float = DEFAULT_THRESHOLD,
        confidence: float = 0.95,
        team_curves: bool = False,
    ) -> dict:
        """Per (reward, team size) cell: performance, convergence and diversity.

        Teams (independent trials, one environment each) are the units: each cell's mean
        and its confidence interval (Student's t, :func:`lctgames.events.ei.summarize`) are over
        its teams' values (a team's performance is its mean over evaluation trials).

        Returns
        -------
        dict
            The contract's keys (``simulator``, ``selector``, ``methods`` = the
            behaviours, ``agents`` = the team sizes, ``trials``, ``seed``), ``train``,
            ``evaluate``, ``minutes``, ``threshold`` and ``cells``; each cell has
            ``reward``, ``n_agents``, ``delivered`` (count, mean, std, ci95),
            ``entropy`` (H at ``threshold``), ``hierarchic_entropy`` (S),
            ``changes_train`` (policy changes per robot and trial over all training trials)
            and ``changes_late`` (over the last fifth of them) as summaries, the curves
            ``policy_changes`` (per robot, mean over robots and teams, for every trial,
            training first) and ``delivered_train`` (mean per training trial), and the
            per-team values (``team_*``; with ``team_curves`` also each team's
            ``team_policy_changes`` and ``team_delivered_train`` curves, so that the
            teams of several runs can be pooled).
        """
        from lctgames.events.ei import summarize

        cells = []
        for rw, n in self.cells():
            idx = self.select(rw, n)
            perf = self.delivered[idx].mean(axis=1)
            div = np.array([self.diversity(int(t), threshold=threshold) for t in idx])
            changes = self.policy_changes[idx, :n].mean(axis=1)  # (teams, trials)
            T = self.delivered_train.shape[1]
            late = changes[:, T - max(1, T // 5) : T] if T else changes[:, :0]
            cells.append(
                {
                    "reward": rw,
                    "n_agents": n,
                    "teams": len(idx),
                    "delivered": summarize(perf, confidence).to_dict(),
                    "entropy": summarize(div[:, 0], confidence).to_dict(),
                    "hierarchic_entropy": summarize(div[:, 1], confidence).to_dict(),
                    "changes_train": summarize(
                        changes[:, :T].mean(axis=1) if T else [], confidence
                    ).to_dict(),
                    "changes_late": summarize(late.mean(axis=1) if T else [], confidence).to_dict(),
                    "policy_changes": changes.mean(axis=0).tolist(),
                    "policy_changes_sd": (
                        changes.std(axis=0, ddof=1).tolist() if len(idx) > 1 else None
                    ),
                    "delivered_train": self.delivered_train[idx].mean(axis=0).tolist(),
                    "team_delivered": perf.tolist(),
                    "team_entropy": div[:, 0].tolist(),
                    "team_hierarchic_entropy": div[:, 1].tolist(),
                }
            )
            if team_curves:
                cells[-1]["team_policy_changes"] = changes.tolist()
                cells[-1]["team_delivered_train"] = self.delivered_train[idx].tolist()
        sizes = sorted({n for _, n in self.cells()})
        out = {
            "simulator": "multiforage",
            "selector": self.selector,
            "methods": list(BEHAVIOURS),
            "agents": sizes[0] if len(sizes) == 1 else sizes,
            "trials": self.trials,
            "seed": self.meta.get("seed"),
            "train": int(self.delivered_train.shape[1]),
            "evaluate": int(self.delivered.shape[1]),
            "minutes": self.config.minutes,
            "threshold": threshold,
            "cells": cells,
        }
        if len(cells) == 1:  # one learning system: its per-trial metrics at the top
            c = cells[0]
            out["delivered"] = c["team_delivered"]
            out["mean_delivered"] = c["delivered"]["mean"]
            out["hierarchic_entropy"] = c["team_hierarchic_entropy"]
            out["mean_hierarchic_entropy"] = c["hierarchic_entropy"]["mean"]
        return out


def run_teams(
    config: MultiForageConfig,
    rewards: Sequence[str] | str = ("local", "global", "shaped"),
    agents: Sequence[int] | int | None = None,
    *,
    trials: int = 5,
    train: int = 300,
    evaluate: int = 10,
    seed: int | Sequence[int] | np.random.SeedSequence | np.random.Generator | None = None,
    log_events: str = "eval",
    q_init: ArrayLike | None = None,
    progress: ProgressCallback | None = None,
) -> MultiForageResult:
    """Train and evaluate one team per (reward, team size, trial), all at once.

    Every team starts from random Q tables, learns for ``train`` trials in its own random
    environment, then runs ``evaluate`` evaluation trials without exploration (see the
    module notes).  The ``trials`` independent trials (the batch dimension of the
    simulator contract; Balch's "five randomly generated environments") are one
    environment each, shared by the teams of every reward and size (common random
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
    E = TRIALS.check("trials", trials)
    T = TRAIN.check("train", train)
    K = EVALUATE.check("evaluate", evaluate)
    if log_events not in ("eval", "all", "none"):
        raise LctInputError(f"log_events must be eval, all or none, got {log_events!r}")
    N = max(size_list)
    if isinstance(seed, np.random.Generator):
        seed = concrete_seed(seed)  # recorded as the integer drawn from it
    elif isinstance(seed, bool | np.bool_ | int | np.integer):
        seed = int(SEED.check("seed", seed))  # (an integer rule: already an int)
    try:
        ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"seed: {seed!r:.60} cannot seed a generator ({exc})") from None
    # the run's size before any environment, table or record is allocated
    budget.multiforage(len(specs), size_list, E, T, K, cfg.n_steps, log_events).require()
    env_ss, run_ss = ss.spawn(2)
    env = make_environments(cfg, E, max_robots=N, seed=env_ss)
    rng = np.random.default_rng(run_ss)

    combos = [(sp, n, e) for sp in specs for n in size_list for e in range(E)]
    B = len(combos)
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
    su = Setup(cfg, codes, lam, active, env.obstacles[env_idx], env.attractors[env_idx], start)
    q0 = None if q_init is None else _q_tables(q_init, B, N)
    learner = QTables(
        B * N, N_STATES, len(BEHAVIOURS), alpha=cfg.alpha, gamma=cfg.gamma, rng=rng, q=q0
    )
    events = Events()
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
    q = learner.Q.reshape(B, N, N_STATES, len(BEHAVIOURS))
    return MultiForageResult(
        config=cfg,
        selector=",".join(names),
        seed=seed,
        reward=tuple(sp.name for sp, _, _ in combos),
        n_agents=n_agents,
        environment=env_idx,
        delivered_train=d_train,
        delivered=d_eval,
        policy_changes=changes,
        policies=np.argmax(q, axis=3).astype(np.int8),
        visits=visits.reshape(B, N, N_STATES),
        q=q.copy(),
        columns=events.columns(),
        meta={"seed": seed, "environment": env},
    )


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


def hand_coded_policy() -> np.ndarray:
    """A homogeneous hand-coded foraging strategy over the nine-bit states.

    Carrying: go to the bin of the carried colour and, once close enough to drop into it,
    switch to ``wander`` (which opens the gripper).  Empty-handed: acquire the visible
    colour (red first when both are visible), else ``wander``.  Balch 1999 §5 plots the best
    hand-coded (homogeneous) strategy of Balch 1999 for comparison; this is a strategy of
    that kind, not Balch's own code.

    Returns
    -------
    ndarray of int, shape (states,)
        Behaviour index per state.
    """
    b = state_bits(np.arange(N_STATES))
    pol = np.full(N_STATES, BEHAVIOURS.index("wander"))
    pol[b["blue_visible"]] = BEHAVIOURS.index("acquire_blue")
    pol[b["red_visible"]] = BEHAVIOURS.index("acquire_red")
    for colour in ("red", "blue"):
        holding = b[f"{colour}_in_gripper"]
        pol[holding] = BEHAVIOURS.index(f"deliver_{colour}")
        pol[holding & b[f"close_to_{colour}_bin"]] = BEHAVIOURS.index("wander")
    return pol


def policy_q(policy: ArrayLike) -> np.ndarray:
    """A Q table whose greedy behaviour in each state is ``policy[state]`` (1 vs 0)."""
    pol = np.asarray(policy, dtype=np.int64)
    if pol.shape != (N_STATES,) or pol.min() < 0 or pol.max() >= len(BEHAVIOURS):
        raise LctInputError(f"a policy needs one behaviour index per state ({N_STATES})")
    q = np.zeros((N_STATES, len(BEHAVIOURS)))
    q[np.arange(N_STATES), pol] = 1.0
    return q


def simulate(
    config: MultiForageConfig,
    reward: str | RewardSpec = "local",
    *,
    trials: int = 5,
    train: int = 300,
    evaluate: int = 10,
    seed: int | Sequence[int] | np.random.SeedSequence | np.random.Generator | None = None,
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
