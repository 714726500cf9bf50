"""Population learning under randomized anonymous matching.

Every round, in each of ``K`` independent replicate populations of ``N`` agents, the
agents are paired at random (a fresh uniform permutation per replicate; consecutive
entries form the pairs), optionally only a random fraction of them being in a
conflict.  Each agent chooses a method with its learner, gets a reward from the
reward model (the game's matrix, optionally with noise, or EI resampled from the
events of a measured cell), and updates.  Neither agent knows who its opponent is.

Per round the simulation records, for every replicate: the mix of realised actions
(among the agents in a conflict), the mix of greedy intentions (over all agents), the
mean reward, and (through :class:`Trajectory`) the distance of the realised mix to
each equilibrium of the game.

The learning reward can be the agent's own (``local``), the pair's total (``team``) or
a difference reward (``aligned``), for every reward model: see
:class:`lctgames.team.RewardRule`.  The transformation is applied in one place after
the reward model, in both :func:`simulate` and the reference loop.

The random numbers of a round are drawn in bulk, in a fixed order (choice uniforms,
pairing permutations, reward noise), so the per-agent reference loop
:func:`lctgames.testing.simulate_reference` consumes the same numbers and agrees step
for step.

References
----------
Hopkins (1999), "Learning, matching, and aggregation", GEB 26:79–110 (random
anonymous matching of a large population); thesis §5.3.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.core.numeric import tv_distance
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import (
    COUNT,
    Rule,
    SeedLike,
    check_nonnegative,
    check_unit,
    concrete_seed,
)
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.learners import Context
from lctgames.team import BoundRewardRule, RewardRule

if TYPE_CHECKING:
    from lctgames.events.ei import CellStats

__all__ = [
    "MatrixRewards",
    "EmpiricalEIRewards",
    "Trajectory",
    "simulate",
    "random_pairing",
    "pairing_method",
    "PAIRINGS",
    "prepare_run",
]


# ---------------------------------------------------------------------------
# Reward models: values(own, opp, z) with z = noise(shape, rng) drawn in bulk.


@dataclass(frozen=True, eq=False)
class MatrixRewards:
    """Rewards ``A[own, opp]`` of a symmetric game, plus optional Gaussian noise.

    Parameters
    ----------
    A : array_like, shape (M, M)
        Own payoff against each opponent method.
    noise_sd : float
        Standard deviation of independent Gaussian noise added to every reward.
    """

    A: np.ndarray
    noise_sd: float = 0.0

    def __post_init__(self) -> None:
        A = np.array(self.A, dtype=float)
        A.setflags(write=False)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "noise_sd", check_nonnegative("noise_sd", self.noise_sd))

    @property
    def low(self) -> float:
        """A lower bound of the rewards (the smallest payoff, 4 s.d. below with noise)."""
        return float(self.A.min() - 4.0 * self.noise_sd)

    def noise(self, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray | None:
        """The round's standard normal draws (None without noise: nothing is drawn)."""
        if self.noise_sd == 0.0:
            return None
        return rng.standard_normal(shape)

    def values(self, own: np.ndarray, opp: np.ndarray, z: np.ndarray | None) -> np.ndarray:
        """Rewards of agents playing ``own`` against ``opp`` (integer arrays)."""
        m = self.A.shape[0]
        r = self.A.ravel()[own * m + opp]
        if z is not None:
            r = r + self.noise_sd * z
        return r

    def ref_value(self, own: int, opp: int, z: float | None) -> float:
        """One agent's reward (the reference loop's scalar version of :meth:`values`)."""
        r = float(self.A[own, opp])
        return r + self.noise_sd * float(z) if z is not None else r


@dataclass(frozen=True, eq=False)
class EmpiricalEIRewards:
    """Reward ``-EI`` resampled from the measured events of the joint cell.

    An agent using ``own`` against ``opp`` gets ``-e`` for an EI value ``e`` drawn
    uniformly from the EI values of the events of cell ``(own, opp)`` (the game is
    played with its real variability).  A cell without events falls back to the
    fixed reward ``fallback[own, opp]`` (e.g. the −EI game's entry); without a
    fallback an empty cell is an error.

    Build it with :meth:`from_cell_stats`.
    """

    values_flat: np.ndarray
    offsets: np.ndarray
    counts: np.ndarray
    fallback: np.ndarray

    @classmethod
    def from_cell_stats(
        cls, cells: CellStats, fallback: ArrayLike | None = None
    ) -> EmpiricalEIRewards:
        """From :class:`lctgames.events.ei.CellStats` (``cells.samples(i, j)``).

        Raises
        ------
        LctInputError
            If a cell has no EI values and ``fallback`` is None.
        """
        m = len(cells.methods)
        chunks, counts = [], np.zeros(m * m, dtype=np.intp)
        fb = np.zeros((m, m)) if fallback is None else np.asarray(fallback, dtype=float)
        for i in range(m):
            for j in range(m):
                s = np.asarray(cells.samples(i, j), dtype=float)
                s = s[np.isfinite(s)]
                if s.size == 0 and fallback is None:
                    raise LctInputError(
                        f"cell ({cells.methods[i]}, {cells.methods[j]}) has no EI values to "
                        "resample; give a fallback game"
                    )
                chunks.append(s)
                counts[i * m + j] = s.size
        offsets = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
        vals = np.concatenate(chunks) if chunks else np.zeros(0)
        return cls(vals, offsets, counts, fb)

    @property
    def low(self) -> float:
        """The smallest reward an agent can get."""
        lows = [-float(self.values_flat.max())] if self.values_flat.size else []
        empty = self.counts.reshape(self.fallback.shape) == 0
        if empty.any():
            lows.append(float(self.fallback[empty].min()))
        return min(lows)

    def noise(self, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
        """The round's uniform draws (which event of the cell each agent gets)."""
        return rng.random(shape)

    def values(self, own: np.ndarray, opp: np.ndarray, z: np.ndarray | None) -> np.ndarray:
        """Rewards of agents playing ``own`` against ``opp`` (integer arrays); ``z`` the
        round's draws from :meth:`noise` (never None for this model)."""
        if z is None:
            raise ValueError("empirical rewards pick an event per agent: pass the draws z")
        m = self.fallback.shape[0]
        cell = own * m + opp
        cnt = self.counts[cell]
        k = self.offsets[cell] + (z * cnt).astype(np.intp)
        k = np.minimum(k, max(self.values_flat.size - 1, 0))
        if self.values_flat.size == 0:
            return self.fallback.ravel()[cell].copy()
        return np.where(cnt > 0, -self.values_flat[k], self.fallback.ravel()[cell])

    def ref_value(self, own: int, opp: int, z: float | None) -> float:
        """One agent's reward (the reference loop's scalar version of :meth:`values`)."""
        if z is None:
            raise ValueError("empirical rewards pick an event per agent: pass the draw z")
        m = self.fallback.shape[0]
        cell = own * m + opp
        cnt = int(self.counts[cell])
        if cnt == 0:
            return float(self.fallback[own, opp])
        return -float(self.values_flat[int(self.offsets[cell]) + int(float(z) * cnt)])


# ---------------------------------------------------------------------------
# Trajectory.


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Per-round record of a population-learning run.

    Attributes
    ----------
    methods : tuple of str
    rounds : ndarray, shape (T,)
        Round numbers (1-based) of the records.
    actions : ndarray, shape (T, K, M)
        Share of the agents in a conflict that used each method (realised actions).
    greedy : ndarray, shape (T, K, M)
        Share of all agents whose greedy intention is each method.
    payoff : ndarray, shape (T, K)
        Mean local reward (own payoff or −EI) of the agents in a conflict, whatever
        the learning reward (so twice it is the mean pair total, the team measure).
    state_rounds, state : ndarray, shapes (S,), (S, K, M)
        A coarser record of the learner's mean internal state (mean Q values, choice
        probabilities or beliefs), used as stationarity evidence.
    equilibria : ndarray, shape (E, M)
        Symmetric equilibrium profiles the distances refer to.
    info : dict
        Game name, learner name and parameters, agents, replicates, conflict
        fraction, seed.
    """

    methods: tuple
    rounds: np.ndarray
    actions: np.ndarray
    greedy: np.ndarray
    payoff: np.ndarray
    state_rounds: np.ndarray
    state: np.ndarray
    equilibria: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    info: dict = field(default_factory=dict)

    @property
    def distances(self) -> np.ndarray:
        """TV distance of the realised mix to each equilibrium, shape (T, K, E)."""
        if self.equilibria.size == 0:
            return np.zeros((*self.actions.shape[:2], 0))
        return tv_distance(self.actions[:, :, None, :], self.equilibria[None, None])

    def with_equilibria(self, profiles: ArrayLike) -> Trajectory:
        """The same record with distances to ``profiles`` (shape (E, M))."""
        prof = np.asarray(profiles, dtype=float).reshape(-1, len(self.methods))
        return Trajectory(
            self.methods,
            self.rounds,
            self.actions,
            self.greedy,
            self.payoff,
            self.state_rounds,
            self.state,
            prof,
            dict(self.info),
        )

    def rows(self) -> list[dict]:
        """Long-format rows (one per round and replicate) for CSV/JSON output."""
        out = []
        dist = self.distances
        for t, rnd in enumerate(self.rounds.tolist()):
            for k in range(self.actions.shape[1]):
                row = {"round": rnd, "replicate": k}
                for j, m in enumerate(self.methods):
                    row[f"mix_{m}"] = float(self.actions[t, k, j])
                for j, m in enumerate(self.methods):
                    row[f"greedy_{m}"] = float(self.greedy[t, k, j])
                row["mean_payoff"] = float(self.payoff[t, k])
                for e in range(dist.shape[2]):
                    row[f"dist_eq{e}"] = float(dist[t, k, e])
                out.append(row)
        return out


# ---------------------------------------------------------------------------
# Simulation.


PAIRINGS = ("auto", "shuffle", "sort")

# From this many agents in all, "sort" pairings are drawn ahead in a worker thread.
_THREAD_MIN = 50_000


def pairing_method(pairing: str) -> str:
    """Resolve ``"auto"`` to ``"shuffle"`` (exact and the least CPU work; ``"sort"``
    only pays off when a second core is idle).  Never machine-dependent, so a seed
    gives the same run everywhere.
    """
    if pairing not in PAIRINGS:
        raise LctInputError(f"pairing must be one of {', '.join(PAIRINGS)}, got {pairing!r}")
    return "shuffle" if pairing == "auto" else pairing


def random_pairing(
    rng: np.random.Generator, replicates: int, agents: int, method: str = "shuffle"
) -> np.ndarray:
    """A uniformly random permutation of ``range(agents)`` per replicate, shape (K, N).

    Consecutive entries ``(perm[2j], perm[2j + 1])`` are the pairs of the round: every
    perfect matching is equally likely.

    ``method="shuffle"``: Fisher–Yates per row (``Generator.permutation``; exact, the
    least work, but it holds the GIL).  ``method="sort"``: ``argsort`` of uniform
    float64 keys (ties, broken by index, have probability about ``N**2 / 2**54`` per
    round); sorting releases the GIL, so :func:`simulate` draws the next round's
    pairing in a worker thread while the learners update (faster when a second core
    is free).
    """
    if method == "sort":
        return np.argsort(rng.random((replicates, agents)), axis=1)
    out = np.empty((replicates, agents), dtype=np.intp)
    for k in range(replicates):  # 1-D permutations: numpy's fastest shuffle path
        out[k] = rng.permutation(agents)
    return out


class _Pairings:
    """Pairings drawn from their own generator (ahead, in a worker thread, for
    ``"sort"``).  ``next()`` returns the round's permutations as flat agent indices
    ``k * N + i``, shape (K, N)."""

    def __init__(self, rng: np.random.Generator, K: int, N: int, method: str):
        self.rng, self.K, self.N, self.method = rng, K, N, method
        threaded = method == "sort" and K * N >= _THREAD_MIN and (os.cpu_count() or 1) > 1
        self.offsets = (np.arange(K, dtype=np.intp) * N)[:, None]
        self.rows = np.arange(K, dtype=np.intp)[:, None]
        self.pool = ThreadPoolExecutor(1) if threaded else None
        self.pending = self.pool.submit(self._make) if self.pool else None

    def _make(self):
        perm = random_pairing(self.rng, self.K, self.N, self.method)
        if self.K > 1:
            perm += self.offsets  # flat agent indices
        return perm

    def next(self):
        if self.pool is None:
            return self._make()
        out = self.pending.result()
        self.pending = self.pool.submit(self._make)
        return out

    def close(self):
        if self.pool is not None:
            self.pending.cancel()
            self.pool.shutdown(wait=True)


def prepare_run(
    game: MatrixGame | ArrayLike,
    agents: int,
    rounds: int,
    replicates: int,
    conflict_fraction: float,
    rewards: MatrixRewards | EmpiricalEIRewards | None,
    init_mix: ArrayLike | None,
    reward_rule: RewardRule | str | None,
) -> tuple[
    MatrixGame, Context, MatrixRewards | EmpiricalEIRewards, int, np.ndarray | None, BoundRewardRule
]:
    """Validate the arguments shared by :func:`simulate` and the reference loop
    (:func:`lctgames.testing.simulate_reference`) and derive what both need.

    Returns
    -------
    game : MatrixGame
        The symmetric game (a square array becomes one).
    ctx : Context
        What the learners know: the learned game's matrix and a lower bound of their
        rewards.
    rewards : MatrixRewards or EmpiricalEIRewards
        The reward model (default: the game's matrix without noise).
    n_pair : int
        Agents in a conflict each round (``2 * floor(f N / 2)``).
    init_mix : ndarray or None
        The starting mix, renormalised.
    rule : BoundRewardRule
        The learning reward bound to ``game``.

    Raises
    ------
    LctInputError
        For a non-symmetric game, a bad size, fraction or initial mix, or a run over
        the budget.
    """
    if not isinstance(game, MatrixGame):
        game = MatrixGame.symmetric(game)
    if not game.is_symmetric:
        raise LctInputError(
            "population matching needs a symmetric game (B = A.T): every agent plays "
            f"both roles; game {game.name or ''} is not symmetric".replace("  ", " ")
        )
    Rule(integer=True, low=2).check("agents", agents)
    COUNT.check("rounds", rounds)
    COUNT.check("replicates", replicates)
    # before anything is allocated: a billion agents or 1e12 rounds stop here
    budget.matching(agents, rounds, replicates, game.A.shape[0]).require()
    f = check_unit("conflict_fraction", conflict_fraction, open_low=True)
    n_pair = 2 * int(f * agents // 2)
    if n_pair < 2:
        raise LctInputError(f"conflict_fraction {f} of {agents} agents leaves no pair in conflict")
    m = game.A.shape[0]
    if rewards is None:
        rewards = MatrixRewards(game.A)
    mix = None
    if init_mix is not None:
        p = np.asarray(init_mix, dtype=float)
        if p.shape != (m,) or np.any(p < 0) or not np.isclose(p.sum(), 1.0):
            raise LctInputError(
                f"init_mix must be {m} nonnegative shares summing to 1, got {str(init_mix)}"
            )
        mix = p / p.sum()
    # learners know the game they optimise (fictitious play best-responds in it) and a
    # lower bound of the rewards they get (Erev-Roth's shift)
    rule = RewardRule.coerce(reward_rule).bind(game)
    ctx = Context(np.array(rule.matrix, dtype=float), rule.low(rewards.low))
    return game, ctx, rewards, n_pair, mix, rule


def _info(
    game: MatrixGame,
    learner: Any,
    agents: int,
    replicates: int,
    conflict_fraction: float,
    seed: int | list[int] | None,
    rewards: MatrixRewards | EmpiricalEIRewards,
    init_mix: np.ndarray | None,
    rule: BoundRewardRule,
) -> dict[str, Any]:
    """What :attr:`Trajectory.info` records: enough to run the simulation again."""
    return {
        "game": game.name,
        "learner": learner.name,
        "params": dict(learner.params),
        "agents": int(agents),
        "replicates": int(replicates),
        "conflict_fraction": float(conflict_fraction),
        "seed": seed,
        "rewards": type(rewards).__name__,
        "init_mix": None if init_mix is None else [float(x) for x in init_mix],
        "reward_rule": rule.rule.to_dict(),
    }


@overload
def simulate(
    game: MatrixGame | ArrayLike,
    learner: Any,
    *,
    agents: int,
    rounds: int,
    replicates: int = 1,
    seed: SeedLike = None,
    conflict_fraction: float = 1.0,
    rewards: MatrixRewards | EmpiricalEIRewards | None = None,
    init_mix: ArrayLike | None = None,
    equilibria: ArrayLike | None = None,
    state_records: int = 200,
    progress: ProgressCallback | None = None,
    return_state: Literal[False] = False,
    pairing: str = "auto",
    reward_rule: RewardRule | str | None = None,
) -> Trajectory: ...
@overload
def simulate(
    game: MatrixGame | ArrayLike,
    learner: Any,
    *,
    agents: int,
    rounds: int,
    replicates: int = 1,
    seed: SeedLike = None,
    conflict_fraction: float = 1.0,
    rewards: MatrixRewards | EmpiricalEIRewards | None = None,
    init_mix: ArrayLike | None = None,
    equilibria: ArrayLike | None = None,
    state_records: int = 200,
    progress: ProgressCallback | None = None,
    return_state: Literal[True],
    pairing: str = "auto",
    reward_rule: RewardRule | str | None = None,
) -> tuple[Trajectory, np.ndarray]: ...
def simulate(
    game: MatrixGame | ArrayLike,
    learner: Any,
    *,
    agents: int,
    rounds: int,
    replicates: int = 1,
    seed: SeedLike = None,
    conflict_fraction: float = 1.0,
    rewards: MatrixRewards | EmpiricalEIRewards | None = None,
    init_mix: ArrayLike | None = None,
    equilibria: ArrayLike | None = None,
    state_records: int = 200,
    progress: ProgressCallback | None = None,
    return_state: bool = False,
    pairing: str = "auto",
    reward_rule: RewardRule | str | None = None,
) -> Trajectory | tuple[Trajectory, np.ndarray]:
    """Simulate ``replicates`` populations of learners under random anonymous matching.

    Parameters
    ----------
    game : MatrixGame or array_like
        A symmetric game (a square array is taken as ``A`` of one).
    learner : a learner of :mod:`lctgames.learning.learners`
    agents, rounds, replicates : int
        Population size ``N`` (>= 2), rounds, and independent replicate populations.
    seed : int, Generator or None
        Source of all randomness: ``numpy.random.default_rng(s)`` with
        ``s = lctgames.core.validation.concrete_seed(seed)`` (a Generator gives one integer
        drawn from it), and ``s`` is recorded in ``info["seed"]``, so passing it again
        repeats the run.
    conflict_fraction : float in (0, 1]
        Share of the agents in a conflict each round (the first ``2*floor(f N / 2)``
        of the round's random permutation); the others neither play nor update.
    rewards : MatrixRewards or EmpiricalEIRewards, optional
        Reward model; default: the game's matrix without noise.
    init_mix : array_like, optional
        Starting population mix (see each learner's ``init_state``).
    equilibria : array_like, shape (E, M), optional
        Profiles to measure the distance to (see :attr:`Trajectory.distances`).
    state_records : int
        About how many times to record the learner's mean state.
    progress : callable, optional
        ``progress(done, total)`` in rounds, after every round
        (:data:`lctgames.core.progress.ProgressCallback`).
    return_state : bool
        Also return the final learner state array ``(K, N, M)``.
    pairing : {"auto", "shuffle", "sort"}
        How the random pairing is drawn (:func:`random_pairing`); ``"auto"`` is
        ``"shuffle"``; ``"sort"`` draws the pairings in a worker thread from 50,000
        agents on.  Different methods give different (equally valid) random streams.
    reward_rule : RewardRule or {"local", "team", "aligned"}, optional
        How each agent's learning reward is formed from the pair's local rewards
        (:class:`lctgames.team.RewardRule`; default local).  ``game`` stays the local
        game (the source of the rewards); the learners' own model of the game
        (fictitious play) is the rule's learned game.

    Returns
    -------
    Trajectory, or (Trajectory, ndarray) with ``return_state``.

    Raises
    ------
    LctInputError
        For a non-symmetric game or a bad size, fraction or initial mix.
    """
    game, ctx, rewards, n_pair, init_mix, rule = prepare_run(
        game, agents, rounds, replicates, conflict_fraction, rewards, init_mix, reward_rule
    )
    shaped = rule.kind != "local"
    seed = concrete_seed(seed)
    rng = np.random.default_rng(seed)
    pair_rng = rng.spawn(1)[0]
    N, K, R, m = int(agents), int(replicates), int(rounds), ctx.A.shape[0]
    state = learner.init_state(ctx, (K, N), rng, init_mix)
    full = n_pair == N
    if full:
        ctx = ctx._replace(rows=np.arange(K * N, dtype=np.intp))
    rec = _Records(R, K, m, N, n_pair, max(1, R // max(1, state_records)))

    pairings = _Pairings(pair_rng, K, N, pairing_method(pairing))
    try:
        for t in range(R):
            # the draws of a round, in the reference loop's order
            u = rng.random((K, N))
            act, grd = learner.choose(ctx, state, u)
            z = rewards.noise((K, N), rng)
            perm = pairings.next()
            if full:
                own, opp, r, rp, agents_idx = _play_all(act, perm, z, rewards, shaped)
            else:
                own, opp, r, rp, agents_idx = _play_some(act, perm, z, rewards, shaped, n_pair)
            learn = rule.apply(r, rp, own, opp) if shaped else r
            learner.update(
                ctx, state, agents_idx, own.reshape(-1), learn.reshape(-1), opp.reshape(-1)
            )
            rec.record(t, own, grd, r, learner, state)
            if progress is not None:
                progress(t + 1, R)
    finally:
        pairings.close()

    eq = np.zeros((0, m)) if equilibria is None else np.asarray(equilibria, float).reshape(-1, m)
    info = _info(game, learner, N, K, conflict_fraction, seed, rewards, init_mix, rule)
    traj = rec.trajectory(tuple(game.methods), eq, info)
    return (traj, state) if return_state else traj


def _play_all(act, perm, z, rewards, shaped: bool):
    """Every agent in a conflict: ``(own, opp, rewards, partner's rewards or None, None)``,
    all in agent order, shape (K, N)."""
    # opponents' actions in agent order: gather along the permutation, swap within
    # pairs, scatter back (cheaper than an opponent-index map)
    pairs = perm.reshape(-1, 2)
    acts_p = act.reshape(-1)[perm.reshape(-1)].reshape(-1, 2)
    opp = np.empty_like(act)
    opp_flat = opp.reshape(-1)
    opp_flat[pairs[:, 0]] = acts_p[:, 1]
    opp_flat[pairs[:, 1]] = acts_p[:, 0]
    r = rewards.values(act, opp, z)
    rp = None
    if shaped:  # the partner's reward, in agent order like r
        r_flat = r.reshape(-1)
        rp = np.empty_like(r)
        rp_flat = rp.reshape(-1)
        rp_flat[pairs[:, 0]] = r_flat[pairs[:, 1]]
        rp_flat[pairs[:, 1]] = r_flat[pairs[:, 0]]
    return act, opp, r, rp, None


def _play_some(act, perm, z, rewards, shaped: bool, n_pair: int):
    """The first ``n_pair`` agents of each permutation in a conflict: ``(own, opp,
    rewards, partner's rewards or None, flat agent indices)`` in pair order (partners
    adjacent), shape (K, n_pair)."""
    K = act.shape[0]
    idx = perm[:, :n_pair]
    own = act.reshape(-1)[idx]
    opp = own.reshape(K, n_pair // 2, 2)[:, :, ::-1].reshape(K, n_pair)
    r = rewards.values(own, opp, None if z is None else z.reshape(-1)[idx])
    rp = r.reshape(K, n_pair // 2, 2)[:, :, ::-1].reshape(K, n_pair) if shaped else None
    return own, opp, r, rp, idx.reshape(-1)


class _Records:
    """The per-round record of :func:`simulate`: mixes of realised actions and of greedy
    intentions, mean reward, and every ``stride`` rounds the learner's mean state."""

    def __init__(self, R: int, K: int, m: int, N: int, n_pair: int, stride: int):
        self.R, self.K, self.m, self.N, self.n_pair, self.stride = R, K, m, N, n_pair, stride
        self.actions = np.empty((R, K, m))
        self.greedy = np.empty((R, K, m))
        self.payoff = np.empty((R, K))
        self.s_rounds: list[int] = []
        self.s_rec: list[np.ndarray] = []

    def record(self, t: int, own, grd, r, learner, state) -> None:
        m = self.m
        for j in range(m - 1):  # the last count is what is left
            self.actions[t, :, j] = np.count_nonzero(own == j, axis=1)
            self.greedy[t, :, j] = np.count_nonzero(grd == j, axis=1)
        self.actions[t, :, m - 1] = self.n_pair - self.actions[t, :, : m - 1].sum(axis=1)
        self.greedy[t, :, m - 1] = self.N - self.greedy[t, :, : m - 1].sum(axis=1)
        self.payoff[t] = r.mean(axis=1)
        if (t + 1) % self.stride == 0 or t == self.R - 1:
            self.s_rounds.append(t + 1)
            self.s_rec.append(learner.mix_state(state))

    def trajectory(self, methods: tuple, equilibria: np.ndarray, info: dict) -> Trajectory:
        """The :class:`Trajectory` of the recorded rounds (counts turned into shares)."""
        self.actions /= self.n_pair
        self.greedy /= self.N
        return Trajectory(
            methods,
            np.arange(1, self.R + 1),
            self.actions,
            self.greedy,
            self.payoff,
            np.asarray(self.s_rounds),
            np.asarray(self.s_rec).reshape(-1, self.K, self.m),
            equilibria,
            info,
        )
