"""Task-oriented EI: agents choose one of P paths to a target (thesis §6.3, Figure 6.7).

K agents repeat a trip to a common target.  Before each run every agent chooses one of
P paths (the "method" is a task decision, not a coordination method: the coordination is
implicit, through crowding).  Vectorized over agents and independent repetitions.

Travel-time model
-----------------
Agent ``i`` on path ``p`` shared by ``n_p`` agents (itself included) arrives after::

    T_i = (L_p + c * (n_p - 1) ** e) / s_i

``L_p`` the base (free-flow) travel time of the path, ``c`` the crowding delay per extra
agent on the same path (``e`` its exponent, default 1: linear), and ``s_i`` the agent's
speed factor in this run, uniform in ``(1 - jitter, 1]`` (the thesis: "the actual
movement velocity of the robots is not always the same, and varies slightly from one
run to the next").  A slower run never beats the free-flow time: ``T_i >= L_p``.

Intervals and EI
----------------
A run is one conflict cycle of fixed length ``R`` (the run period, default twice the
worst-case travel time): all agents start together at ``j * R``.  The **active
interval** of agent ``i`` is the time the path choice cost it — its travel time minus the
free-flow time of the shortest path, ``I^a = T_i - min_p L_p`` (detour plus crowding plus
slowness) — and the **passive interval** is the rest of the run, ``I^p = R - I^a``.  So
``EI = I^a / R`` (no other resources: cost 0), and ranking paths by ``-EI`` is ranking
them by travel time.  Each agent learns ``Q[path]`` with thesis Algorithm 1 (the shared
:func:`lctgames.learning.learners.ei_q_update` / :func:`~lctgames.learning.learners.epsilon_greedy`
/
:func:`~lctgames.learning.learners.init_q`), the EI of run ``j`` closing cycle ``j``; the Q values
carry over from run to run (the thesis saved its EI values between its 21 runs).  The
learner is the simulators' one (:class:`lctgames.sim.ei_learner.EILearner`, SSL): each run
is a conflict at ``j R`` resolved at ``j R + I^a``, the next run's conflict closes its
cycle, and the last cycle is closed at the horizon ``runs * R``.  The selectors are those
of the simulator contract (:mod:`lctgames.sim.contract`, registered as ``"paths"``):
``ei``, ``rnd`` and ``fixed:<path number>`` (1-based) or ``path<p>``.

The corresponding game is the K-player congestion game with cost ``L_p + c (n_p - 1)^e``
(the speed noise multiplies every agent's time by a factor with the same distribution,
so it does not change best responses in expectation); :func:`congestion_equilibria`
enumerates all ``P^K`` pure profiles and returns the pure Nash equilibria.

References
----------
Thesis §6.3 and Figure 6.7 (four VR-Forces robots, two paths, path 1 slightly shorter;
21 runs with EI carried over; three robots settle on path 1, the fourth alternates);
Rosenthal, R. W. (1973), "A class of games possessing pure-strategy Nash equilibria",
International Journal of Game Theory 2:65–67 (congestion games).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import (
    COUNT,
    MAX_MAGNITUDE,
    NON_NEGATIVE,
    POSITIVE,
    Rule,
    SeedLike,
    concrete_seed,
    generator,
)
from lctgames.errors import LctInputError
from lctgames.sim.contract import (
    ChoiceSpace,
    SimulatorInfo,
    check_trials,
    flat_q_init,
    register_simulator,
)
from lctgames.sim.selectors import as_selector

if TYPE_CHECKING:
    from lctgames.events import EventLog
    from lctgames.sim.contract import Selector

__all__ = [
    "SIMULATOR",
    "PathConfig",
    "PathResult",
    "travel_times",
    "congestion_equilibria",
    "CongestionEquilibria",
    "split_text",
    "choice_space",
    "method_key",
    "simulate_paths",
]


@dataclass(frozen=True, init=False)
class PathConfig:
    """One path-choice experiment.

    Parameters
    ----------
    n_agents : int
        K (2..12; the game enumeration has ``P^K`` profiles).
    lengths : sequence of float
        Free-flow travel time of each path (default ``(10, 11)``: path 1 slightly shorter).
    crowding : float
        Delay ``c`` per extra agent on the same path (default 0.4).
    exponent : float
        ``e`` in ``c (n - 1)^e`` (default 1).
    jitter : float in [0, 1)
        Speed factors are uniform in ``(1 - jitter, 1]`` (default 0.05).
    runs : int
        Runs per experiment (thesis: 21).
    period : float, optional
        Run period ``R``; default twice the worst-case travel time.
    """

    # The fields hold the checked values (the period always set); __init__ takes what the
    # parameters above allow, so it is written out.
    n_agents: int
    lengths: tuple[float, ...]
    crowding: float
    exponent: float
    jitter: float
    runs: int
    period: float

    def __init__(
        self,
        n_agents: int = 4,
        lengths: Sequence[float] = (10.0, 11.0),
        crowding: float = 0.4,
        exponent: float = 1.0,
        jitter: float = 0.05,
        runs: int = 21,
        period: float | None = None,
    ) -> None:
        set_ = object.__setattr__  # frozen
        K = Rule(integer=True, low=2, high=12).check("n_agents", n_agents)
        set_(self, "n_agents", K)
        try:
            L = tuple(POSITIVE.check("lengths", x) for x in lengths)
        except TypeError:
            raise LctInputError(f"lengths must be a sequence of numbers, got {lengths!r}") from None
        if not 2 <= len(L) <= 6:
            raise LctInputError(f"lengths must be 2..6 positive numbers, got {lengths}")
        set_(self, "lengths", L)
        set_(self, "crowding", NON_NEGATIVE.check("crowding", crowding))
        set_(self, "exponent", NON_NEGATIVE.check("exponent", exponent))
        set_(self, "jitter", Rule(low=0.0, high=1.0, high_open=True).check("jitter", jitter))
        set_(self, "runs", COUNT.check("runs", runs))
        try:
            worst = self.worst_time
        except OverflowError:
            worst = math.inf
        if not worst <= MAX_MAGNITUDE:
            raise LctInputError(
                "lengths, crowding, exponent: the worst-case travel time (longest length + "
                f"crowding * (n_agents - 1)^exponent) / (1 - jitter) is too large ({worst:g}); "
                "shorten the paths or lower the crowding delay or its exponent"
            )
        if period is None:
            R = 2.0 * worst
        else:
            R = POSITIVE.check("period", period)
            if R < worst:
                raise LctInputError(
                    f"period must be at least the worst-case travel time {worst:g}, got {R:g}"
                )
        set_(self, "period", R)

    @property
    def n_paths(self) -> int:
        return len(self.lengths)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(f"path{p + 1}" for p in range(self.n_paths))

    @property
    def worst_time(self) -> float:
        K = self.n_agents
        return (max(self.lengths) + self.crowding * (K - 1) ** self.exponent) / (1 - self.jitter)

    def delay(self, n: ArrayLike) -> np.ndarray:
        """Crowding delay ``c (n - 1)^e`` for ``n >= 1`` agents on a path."""
        k = np.asarray(n, dtype=float)
        return self.crowding * np.maximum(k - 1.0, 0.0) ** self.exponent


def travel_times(
    config: PathConfig, choices: ArrayLike, speed: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Travel time of every agent for path choices ``choices`` (``..., K``; 0-based).

    ``speed`` (same shape) are the speed factors (default 1: expected-free model).

    Returns
    -------
    T : ndarray, same shape as ``choices``
    counts : ndarray, shape ``(..., P)``
        Agents per path.
    """
    choices = np.asarray(choices, dtype=np.int64)
    P = config.n_paths
    if choices.shape[-1] != config.n_agents or np.any((choices < 0) | (choices >= P)):
        raise LctInputError(f"choices must have last axis {config.n_agents} and values 0..{P - 1}")
    counts = (choices[..., None] == np.arange(P)).sum(axis=-2)
    n_own = np.take_along_axis(counts, choices, axis=-1)
    T = np.asarray(config.lengths)[choices] + config.delay(n_own)
    if speed is not None:
        T = T / speed
    return T, counts


@dataclass(frozen=True)
class CongestionEquilibria:
    """Pure Nash equilibria of the K-player path congestion game.

    Attributes
    ----------
    profiles : ndarray, shape (E, K)
        Equilibrium path of each agent (0-based).
    splits : tuple of tuple
        Distinct agent counts per path among the equilibria, e.g. ``((3, 1),)``.
    costs : ndarray, shape (E, K)
        Expected travel time of each agent at each equilibrium.
    n_profiles : int
        ``P^K`` profiles enumerated.
    optimum_split : tuple
        Split with the least total travel time.
    """

    profiles: np.ndarray
    splits: tuple
    costs: np.ndarray
    n_profiles: int
    optimum_split: tuple


def congestion_equilibria(config: PathConfig, tol: float = 1e-12) -> CongestionEquilibria:
    """Enumerate all ``P^K`` pure profiles (vectorized) and keep the Nash equilibria.

    A profile is an equilibrium when no agent can lower its expected travel time
    ``L_p + c (n_p - 1)^e`` by moving alone to another path (where it would face
    ``L_q + c n_q^e``).

    References
    ----------
    Rosenthal (1973): congestion games always have a pure equilibrium.
    """
    K, P = config.n_agents, config.n_paths
    prof = np.indices((P,) * K).reshape(K, -1).T
    cost, counts = travel_times(config, prof)
    L = np.asarray(config.lengths)
    dev = L[None, :] + config.delay(counts + 1)  # (n, P): cost of joining path q
    # an agent already on q would face its own cost there; exclude own path
    own = prof[..., None] == np.arange(P)
    dev_k = np.where(own, np.inf, dev[:, None, :])  # (n, K, P)
    best_dev = dev_k.min(axis=-1)
    ne = np.all(cost <= best_dev + tol, axis=1)
    splits = tuple(sorted({tuple(int(x) for x in c) for c in counts[ne]}, reverse=True))
    total = cost.sum(axis=1)
    opt = tuple(int(x) for x in counts[np.argmin(total)])
    return CongestionEquilibria(prof[ne], splits, cost[ne], prof.shape[0], opt)


def split_text(split: Iterable[int]) -> str:
    """A split (agents per path, path 1 first) in words.

    Examples
    --------
    >>> split_text((3, 1))
    '3 agents on path 1, 1 on path 2'
    >>> split_text((1, 0, 2))
    '1 agent on path 1, none on path 2, 2 on path 3'
    >>> split_text((0, 4))
    'no agents on path 1, 4 on path 2'
    """
    counts = [int(n) for n in split]
    if not counts or any(n < 0 for n in counts):
        raise ValueError(f"a split is a non-empty sequence of counts >= 0, got {split!r}")
    words = [str(n) if n else "none" for n in counts]
    words[0] = {0: "no agents", 1: "1 agent"}.get(counts[0], f"{counts[0]} agents")
    return ", ".join(f"{w} on path {p + 1}" for p, w in enumerate(words))


def method_key(name: str) -> str:
    """Identity of a path name: ``"path<p>"`` or the path number ``"<p>"`` (1-based).

    Raises
    ------
    LctInputError
        Anything else.
    """
    s = str(name).strip().lower()
    num = s[4:] if s.startswith("path") else s
    if not num.isdigit() or int(num) < 1:
        raise LctInputError(f"path {name!r}: expected a path number (1, 2, ...) or 'path<p>'")
    return f"path{int(num)}"


def choice_space(config: PathConfig) -> ChoiceSpace:
    """The selectors' view of a path experiment: the paths, no states."""
    return ChoiceSpace(config.labels, 1, method_key)


@dataclass(frozen=True)
class PathResult:
    """Outcome of ``trials`` independent experiments of ``runs`` runs each.

    Attributes
    ----------
    config : PathConfig
    selector : str
        Label of the selector.
    choices : ndarray, shape (trials, runs, K)
        Path of each agent in each run (0-based).
    times : ndarray, shape (trials, runs, K)
        Travel times.
    ei : ndarray, shape (trials, runs, K)
        EI of each agent's run (``(T - min L) / R``).
    q : ndarray or None, shape (trials, K, P)
        Final Q values (EI learners).
    opponents : ndarray, shape (trials, runs, K)
        The randomly matched other agent recorded as ``opponent`` in event logs.
    seed : object
    """

    config: PathConfig
    selector: str
    choices: np.ndarray
    times: np.ndarray
    ei: np.ndarray
    q: np.ndarray | None
    opponents: np.ndarray
    seed: object = None

    @property
    def trials(self) -> int:
        return self.choices.shape[0]

    def path_counts(self) -> np.ndarray:
        """Runs in which each agent chose each path, shape (trials, K, P) (Figure 6.7)."""
        P = self.config.n_paths
        return (self.choices[..., None] == np.arange(P)).sum(axis=1)

    def ranked_path_counts(self, path: int = 0) -> np.ndarray:
        """Runs on ``path`` per agent, sorted descending within each trial, shape
        (trials, K): rank 0 is the agent that chose it most (Figure 6.7, agents A-D)."""
        return np.sort(self.path_counts()[..., path], axis=1)[:, ::-1]

    def splits(self) -> np.ndarray:
        """Agents per path in each run, shape (trials, runs, P)."""
        P = self.config.n_paths
        return (self.choices[..., None] == np.arange(P)).sum(axis=2)

    def summary(self) -> dict:
        """JSON-ready summary: the runs on path 1 by agent rank (mean over trials), mean
        travel time and EI, and per trial the mean travel time."""
        cfg = self.config
        return {
            "simulator": "paths",
            "selector": self.selector,
            "methods": list(cfg.labels),
            "agents": cfg.n_agents,
            "trials": self.trials,
            "seed": self.seed,
            "lengths": list(cfg.lengths),
            "crowding": cfg.crowding,
            "runs": cfg.runs,
            "path1_runs_by_rank_mean": self.ranked_path_counts(0).mean(axis=0).tolist(),
            "trial_mean_time": self.times.mean(axis=(1, 2)).tolist(),
            "mean_time": float(self.times.mean()),
            "mean_ei": float(self.ei.mean()),
        }

    def event_log(self) -> EventLog:
        """The runs as an :class:`lctgames.events.EventLog`: one row per agent per run.

        ``trial`` = experiment, ``robot`` = agent, ``start = j R``, ``resolved = j R +
        I^a``, ``method`` = ``path<p>``, ``cost`` 0, ``opponent`` a uniformly random other
        agent and ``opponent_method`` its path in that run (random anonymous matching, so
        that the two-player −EI game of own path against another agent's path can be
        built), ``horizon = runs * R``, ``group_size = K``; no state.
        """
        from lctgames.events import EventLog

        cfg = self.config
        trials, J, K = self.choices.shape
        R = cfg.period
        labels = np.array(cfg.labels)
        rr, jj, kk = np.meshgrid(np.arange(trials), np.arange(J), np.arange(K), indexing="ij")
        active = self.ei * R
        opp = self.opponents
        opp_choice = np.take_along_axis(self.choices, opp, axis=2)
        n = rr.size
        return EventLog(
            trial=rr.ravel().astype(str),
            robot=kk.ravel().astype(str),
            start=(jj * R).ravel().astype(float),
            resolved=(jj * R + active).ravel(),
            method=labels[self.choices.ravel()],
            cost=np.zeros(n),
            opponent=opp.ravel().astype(str),
            opponent_method=labels[opp_choice.ravel()],
            horizon=np.full(n, J * R),
            group_size=np.full(n, K),
            source="paths",
        )


def simulate_paths(
    config: PathConfig,
    selector: str | Selector = "ei",
    *,
    trials: int = 1,
    seed: SeedLike = None,
    progress: ProgressCallback | None = None,
    q_init: np.ndarray | None = None,
) -> PathResult:
    """Run ``trials`` independent path-choice experiments at once.

    Parameters
    ----------
    config : PathConfig
    selector : str or Selector
        ``ei`` (thesis Algorithm 1; ``parse_selector("ei", "paths", beta=...)`` for other
        learner parameters), ``rnd``, or ``fixed:<path number>`` (1-based).
    trials : int
        Independent experiments (each of ``config.runs`` runs, with its own learners).
    seed : int, Generator or None
    progress : callable, optional
        ``progress(done, total)`` in runs.
    q_init : ndarray, shape (trials, K, P), optional
        Initial Q values (default uniform in [0, 1), thesis Algorithm 1).

    Returns
    -------
    PathResult

    References
    ----------
    Thesis §6.3; thesis Algorithm 1 for the EI learner.
    """
    trials = check_trials(trials)
    budget.paths(config.n_agents, trials, config.runs, config.n_paths).require()
    sel = as_selector(selector, "paths", config.labels)
    seed = concrete_seed(seed)  # what the result records (a Generator: one integer drawn)
    rng = generator(seed)
    K, P, J = config.n_agents, config.n_paths, config.runs
    A = trials * K
    state = sel.make_state(choice_space(config), A, rng, q_init=flat_q_init(q_init, A, P))
    agents = np.arange(A)
    no_state = np.zeros(A, dtype=np.int64)
    Lmin = min(config.lengths)
    R = config.period
    choices = np.empty((trials, J, K), dtype=np.int64)
    times = np.empty((trials, J, K))
    eis = np.empty((trials, J, K))
    opps = np.empty((trials, J, K), dtype=np.int64)
    if progress is not None:
        progress(0, J)
    for j in range(J):
        # each run is one conflict cycle of length R: choose at j R, resolve at j R + I^a
        c = np.asarray(state.conflict(agents, no_state, j * R, rng), dtype=np.int64)
        c = c.reshape(trials, K)
        speed = 1.0 - config.jitter * rng.random((trials, K))
        T, _ = travel_times(config, c, speed)
        ei = (T - Lmin) / R
        state.resolved(agents, j * R + (T - Lmin).ravel(), np.zeros(A))
        # a uniformly random other agent as the "opponent" of the cycle
        o = rng.integers(0, K - 1, size=(trials, K))
        opps[:, j] = o + (o >= np.arange(K))
        choices[:, j], times[:, j], eis[:, j] = c, T, ei
        if progress is not None:
            progress(j + 1, J)
    state.close(agents, J * R)  # the last run's cycle ends at the horizon
    q = getattr(state, "q", None)
    return PathResult(
        config,
        sel.label,
        choices,
        times,
        eis,
        None if q is None else q.reshape(trials, K, P).copy(),
        opps,
        seed,
    )


#: The path-choice simulator's registration (:mod:`lctgames.sim.contract`).
SIMULATOR = register_simulator(
    SimulatorInfo(
        name="paths",
        description="agents choosing between paths with crowding delays (thesis §6.3)",
        selectors=("rnd", "ei", "fixed"),
        method_key=method_key,
        default_selector="ei",
        simulate=simulate_paths,
        config=PathConfig,
        choice_space=choice_space,
        default_weight=0.0,
    )
)
