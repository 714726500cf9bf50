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
:func:`lctgames.learners.ei_q_update` / :func:`~lctgames.learners.epsilon_greedy` /
:func:`~lctgames.learners.init_q`), the EI of run ``j`` closing cycle ``j``; the Q values
carry over from run to run (the thesis saved its EI values between its 21 runs).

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
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lctgames.errors import LctInputError
from lctgames.learners import ei_q_update, epsilon_greedy, init_q

__all__ = [
    "PathConfig",
    "PathResult",
    "travel_times",
    "congestion_equilibria",
    "CongestionEquilibria",
    "simulate_paths",
    "path_events",
]


def _unit(name, v):
    v = float(v)
    if not (math.isfinite(v) and 0.0 <= v <= 1.0):
        raise LctInputError(f"{name} must be in [0, 1], got {v!r}")
    return v


@dataclass(frozen=True)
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
    selector : str
        ``ei`` (thesis Algorithm 1), ``rnd``, or ``fixed:<path number>`` (1-based).
    beta, rho, gamma : float
        Learner parameters (defaults: the thesis's 0.2, 0.8, 1.0).
    """

    n_agents: int = 4
    lengths: tuple = (10.0, 11.0)
    crowding: float = 0.4
    exponent: float = 1.0
    jitter: float = 0.05
    runs: int = 21
    period: float | None = None
    selector: str = "ei"
    beta: float = 0.2
    rho: float = 0.8
    gamma: float = 1.0

    def __post_init__(self):
        K = int(self.n_agents)
        if not 2 <= K <= 12:
            raise LctInputError(f"n_agents must be in 2..12, got {self.n_agents}")
        object.__setattr__(self, "n_agents", K)
        L = tuple(float(x) for x in self.lengths)
        if len(L) < 2 or len(L) > 6 or not all(math.isfinite(x) and x > 0 for x in L):
            raise LctInputError(f"lengths must be 2..6 positive numbers, got {self.lengths}")
        object.__setattr__(self, "lengths", L)
        for n in ("crowding", "exponent"):
            v = float(getattr(self, n))
            if not (math.isfinite(v) and v >= 0):
                raise LctInputError(f"{n} must be a finite number >= 0, got {v!r}")
        j = float(self.jitter)
        if not (math.isfinite(j) and 0 <= j < 1):
            raise LctInputError(f"jitter must be in [0, 1), got {self.jitter!r}")
        if int(self.runs) < 1:
            raise LctInputError(f"runs must be >= 1, got {self.runs}")
        object.__setattr__(self, "runs", int(self.runs))
        for n in ("beta", "rho", "gamma"):
            _unit(n, getattr(self, n))
        worst = self.worst_time
        R = 2.0 * worst if self.period is None else float(self.period)
        if not (math.isfinite(R) and R >= worst):
            raise LctInputError(
                f"period must be at least the worst-case travel time {worst:g}, got {self.period}"
            )
        object.__setattr__(self, "period", R)
        sel = str(self.selector).strip().lower()
        head, sep, rest = sel.partition(":")
        if sel not in ("ei", "rnd") and not (head == "fixed" and sep):
            raise LctInputError(f"unknown path selector {self.selector!r}: ei, rnd or fixed:<path>")
        if head == "fixed":
            try:
                p = int(rest)
            except ValueError:
                raise LctInputError(
                    f"selector {self.selector!r}: path {rest!r} is not a number"
                ) from None
            if not 1 <= p <= len(L):
                raise LctInputError(f"selector {self.selector!r}: path must be in 1..{len(L)}")
        object.__setattr__(self, "selector", sel)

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

    def delay(self, n) -> np.ndarray:
        """Crowding delay ``c (n - 1)^e`` for ``n >= 1`` agents on a path."""
        n = np.asarray(n, dtype=float)
        return self.crowding * np.maximum(n - 1.0, 0.0) ** self.exponent


def travel_times(config: PathConfig, choices: np.ndarray, speed: np.ndarray | None = None):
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


@dataclass(frozen=True)
class PathResult:
    """Outcome of ``reps`` independent experiments of ``runs`` runs each.

    Attributes
    ----------
    config : PathConfig
    choices : ndarray, shape (reps, runs, K)
        Path of each agent in each run (0-based).
    times : ndarray, shape (reps, runs, K)
        Travel times.
    ei : ndarray, shape (reps, runs, K)
        EI of each agent's run (``(T - min L) / R``).
    Q : ndarray or None, shape (reps, K, P)
        Final Q values (EI learners).
    opponents : ndarray, shape (reps, runs, K)
        The randomly matched other agent recorded as ``opponent`` in event logs.
    """

    config: PathConfig
    choices: np.ndarray
    times: np.ndarray
    ei: np.ndarray
    Q: np.ndarray | None
    opponents: np.ndarray
    seed: object = None

    def path_counts(self) -> np.ndarray:
        """Runs in which each agent chose each path, shape (reps, K, P) (Figure 6.7)."""
        P = self.config.n_paths
        return (self.choices[..., None] == np.arange(P)).sum(axis=1)

    def ranked_path_counts(self, path: int = 0) -> np.ndarray:
        """Runs on ``path`` per agent, sorted descending within each repetition, shape
        (reps, K): rank 0 is the agent that chose it most (Figure 6.7, agents A-D)."""
        return np.sort(self.path_counts()[..., path], axis=1)[:, ::-1]

    def splits(self) -> np.ndarray:
        """Agents per path in each run, shape (reps, runs, P)."""
        P = self.config.n_paths
        return (self.choices[..., None] == np.arange(P)).sum(axis=2)

    def summary(self) -> dict:
        cfg = self.config
        pc = self.path_counts()
        sorted1 = np.sort(pc[..., 0], axis=1)[:, ::-1]
        return {
            "agents": cfg.n_agents,
            "lengths": list(cfg.lengths),
            "crowding": cfg.crowding,
            "runs": cfg.runs,
            "reps": int(self.choices.shape[0]),
            "selector": cfg.selector,
            "path1_runs_by_rank_mean": sorted1.mean(axis=0).tolist(),
            "mean_time": float(self.times.mean()),
            "mean_ei": float(self.ei.mean()),
        }


def simulate_paths(
    config: PathConfig,
    reps: int = 1,
    seed=None,
    *,
    Q0: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
) -> PathResult:
    """Run ``reps`` independent path-choice experiments at once.

    Parameters
    ----------
    config : PathConfig
    reps : int
        Independent experiments (each of ``config.runs`` runs, with its own learners).
    seed : int, Generator or None
    Q0 : ndarray, shape (reps, K, P), optional
        Initial Q values (default uniform in [0, 1), thesis Algorithm 1).
    progress : callable, optional
        Called with the fraction of runs done.

    Returns
    -------
    PathResult

    References
    ----------
    Thesis §6.3; thesis Algorithm 1 for the EI learner.
    """
    reps = int(reps)
    if reps < 1:
        raise LctInputError(f"reps must be >= 1, got {reps}")
    rng = np.random.default_rng(seed)
    K, P, J = config.n_agents, config.n_paths, config.runs
    A = reps * K
    sel = config.selector
    Q = None
    if sel == "ei":
        if Q0 is None:
            Q = init_q(A, P, rng)
        else:
            Q = np.array(Q0, dtype=float).reshape(A, P)
    fixed = int(sel.partition(":")[2]) - 1 if sel.startswith("fixed") else None
    agents = np.arange(A)
    Lmin = min(config.lengths)
    R = config.period
    choices = np.empty((reps, J, K), dtype=np.int64)
    times = np.empty((reps, J, K))
    eis = np.empty((reps, J, K))
    opps = np.empty((reps, J, K), dtype=np.int64)
    for j in range(J):
        if Q is not None:
            c = epsilon_greedy(Q, config.beta, rng)
        elif fixed is not None:
            c = np.full(A, fixed)
        else:
            c = rng.integers(0, P, size=A)
        c = c.reshape(reps, K)
        speed = 1.0 - config.jitter * rng.random((reps, K))
        T, _ = travel_times(config, c, speed)
        ei = (T - Lmin) / R
        if Q is not None:
            ei_q_update(Q, agents, c.ravel(), -ei.ravel(), config.rho, config.gamma)
        # a uniformly random other agent as the "opponent" of the cycle
        o = rng.integers(0, K - 1, size=(reps, K))
        opps[:, j] = o + (o >= np.arange(K))
        choices[:, j], times[:, j], eis[:, j] = c, T, ei
        if progress is not None:
            progress((j + 1) / J)
    return PathResult(
        config, choices, times, eis, None if Q is None else Q.reshape(reps, K, P), opps, seed
    )


def path_events(result: PathResult):
    """The runs as an :class:`lctgames.events.EventLog`: one row per agent per run.

    ``trial`` = repetition, ``robot`` = agent, ``start = j R``, ``resolved = j R + I^a``,
    ``method`` = ``path<p>``, ``cost`` 0, ``opponent`` a uniformly random other agent
    and ``opponent_method`` its path in that run (random anonymous matching, so that the
    two-player −EI game of own path against another agent's path can be built),
    ``horizon = runs * R``, ``group_size = K``; no state.
    """
    from lctgames.events import EventLog

    cfg = result.config
    reps, J, K = result.choices.shape
    R = cfg.period
    labels = np.array(cfg.labels)
    rr, jj, kk = np.meshgrid(np.arange(reps), np.arange(J), np.arange(K), indexing="ij")
    active = result.ei * R
    opp = result.opponents
    opp_choice = np.take_along_axis(result.choices, opp, axis=2)
    n = rr.size
    return EventLog(
        trial=rr.ravel().astype(str),
        robot=kk.ravel().astype(str),
        start=(jj * R).ravel().astype(float),
        resolved=(jj * R + active).ravel(),
        method=labels[result.choices.ravel()],
        cost=np.zeros(n),
        opponent=opp.ravel().astype(str),
        opponent_method=labels[opp_choice.ravel()],
        horizon=np.full(n, J * R),
        group_size=np.full(n, K),
        source="paths",
    )
