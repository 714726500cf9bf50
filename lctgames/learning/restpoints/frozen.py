"""The frozen-mix response ``F(x)`` of constant-step learners.

A constant-step learner (thesis Algorithm 1 Q-learning, Erev–Roth with forgetting) has no
closed-form response to a population mix: only the chosen method's estimate is updated,
and estimates are noisy and stale.  :func:`frozen_mix_response` estimates ``F(x)`` by
simulating many independent learners (their own ``choose`` / ``update``) against a
population frozen at ``x``; :func:`settling_rounds` sizes its runs, and
:func:`prediction_estimate` the work of a prediction made from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from lctgames.core import budget
from lctgames.core.validation import generator
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.learners import Context, new_state, sample_categorical
from lctgames.learning.matching import MatrixRewards
from lctgames.learning.restpoints.common import payoff_matrix
from lctgames.team import RewardRule


def _response_estimate(name: str, learners: int, rounds: int, m: int):
    est = budget.matching(learners, rounds, 1, m)  # its time; it keeps no per-round record
    return budget.Estimate(
        f"the frozen-mix response of {name} ({learners} learners, {float(rounds):.3g} rounds:"
        " the settling run grows like 1/(rho*beta); lctgames check skips it with "
        "--no-predict)",
        budget.matching(learners, 1, 1, m).bytes,
        est.seconds,
        est.work,
    )


def prediction_estimate(learner, m: int):
    """A lower bound of the work of :func:`predict` for a constant-step learner: one
    frozen-mix response of 64 learners over its settling run and three times it for
    burn-in (:func:`frozen_mix_response`'s defaults), as a
    :class:`lctgames.core.budget.Estimate` (negligible for 1/t-step learners)."""
    run = max(100, settling_rounds(learner, m)[1])
    return _response_estimate(getattr(learner, "name", ""), 64, 4 * run, m)


def settling_rounds(learner, m: int) -> tuple[int, int]:
    """``(window, run)``: rounds a constant-step learner needs before a flat window
    means a stationary state — the window must span the memory of an exploited
    estimate (``1/(ργ)`` updates, ``1/ρ`` for γ = 0; ``1/φ`` for Erev–Roth with
    forgetting) and the run must let a rarely explored estimate refresh (``M / (ρ β)``
    rounds under ε-greedy).  ``(0, 0)`` for 1/t-step learners (judged by their
    mean-dynamics velocity).  Rounds in which an agent is in a conflict: divide by the
    conflict fraction for rounds of a population.
    """
    name = getattr(learner, "name", "")
    if name == "q":
        step = learner.rho * (learner.gamma if learner.gamma > 0 else 1.0)
        w = math.ceil(1.0 / step)
        if learner.choice == "epsilon" and learner.beta > 0:
            return w, math.ceil(m / (step * learner.beta))
        return w, w
    if name == "erev-roth" and getattr(learner, "phi", 0.0) > 0:
        w = math.ceil(1.0 / learner.phi)
        return w, w
    return 0, 0


@runtime_checkable
class MixDependentRewards(Protocol):
    """Rewards whose distribution depends on the population's mix (a population game):
    ``at(mixes)`` returns a reward model for those mixes whose ``values(own, opp, z)``
    take arrays with the mixes along their first axis."""

    @property
    def low(self) -> float: ...

    def at(self, mixes: np.ndarray) -> Any: ...


@dataclass(frozen=True, eq=False)
class FrozenResponse:
    """Monte Carlo estimate of ``F(x)``: the long-run mix of realised actions of one
    learner facing opponents drawn from a frozen population mix ``x``.

    Attributes
    ----------
    mixes : ndarray (P, M)
    batch : ndarray (P, B, M)
        Share of each method in each independent batch of learners.
    response : ndarray (P, M)
        Mean over batches.
    se : ndarray (P, M)
        Standard error over batches (zeros for one batch).
    learners, burn, rounds : int
        Learners per batch, rounds discarded, rounds measured.
    state : ndarray or None
        The final learner states, shape (P, B, learners, M) (for a warm start).
    """

    mixes: np.ndarray
    batch: np.ndarray
    response: np.ndarray
    se: np.ndarray
    learners: int
    burn: int
    rounds: int
    state: np.ndarray | None = None


def _mix_rows(mixes, m: int) -> np.ndarray:
    """``mixes`` as rows of ``m`` shares, checked, clipped at 0 and renormalised."""
    X = np.atleast_2d(np.asarray(mixes, dtype=float))
    if X.shape[1] != m or np.any(X < -1e-12) or not np.allclose(X.sum(axis=1), 1.0):
        raise LctInputError(f"mixes must be rows of {m} nonnegative shares summing to 1")
    X = np.clip(X, 0.0, None)
    return X / X.sum(axis=1, keepdims=True)


def frozen_mix_response(
    A,
    learner,
    mixes,
    *,
    learners: int = 1000,
    batches: int = 1,
    rounds: int | None = None,
    burn: int | None = None,
    rewards=None,
    seed=None,
    state=None,
    keep_state: bool = False,
    reward_rule=None,
) -> FrozenResponse:
    """Estimate the frozen-mix response ``F(x)`` of a learner at each mix of ``mixes``.

    ``batches x learners`` independent learners per mix play ``burn + rounds`` rounds;
    each round each learner chooses with its ``choose`` (one uniform, as in the
    population), meets an opponent whose method is drawn from ``x`` (not a learner:
    the population is frozen), gets its reward from the reward model and updates with
    its ``update``.  ``F(x)`` is the share of each method among the realised actions
    of the last ``rounds`` rounds.  All mixes share the random numbers (common random
    numbers: the same initial states, choice uniforms, opponent uniforms and reward
    noise), so differences between nearby mixes are estimated with little noise;
    batches are independent.

    In a large randomly matched population each agent meets an opponent drawn from the
    population's realised mix, and an agent that is not in a conflict neither plays
    nor updates, so a population resting at ``x`` has ``x = F(x)`` whatever its conflict
    fraction (up to O(1/N) effects of a finite population).

    Parameters
    ----------
    A : array_like (M, M) or symmetric MatrixGame
    learner : a learner of :mod:`lctgames.learning.learners`
    mixes : array_like (P, M) or (M,)
    learners, batches : int
        Learners per batch and independent batches per mix.
    rounds, burn : int, optional
        Measured and discarded rounds; default: the learner's settling run (see
        :func:`settling_rounds`; at least 100) and three times it.
    rewards : MatrixRewards, EmpiricalEIRewards or MixDependentRewards, optional
        Reward model (default: the matrix ``A`` without noise).  A
        :class:`MixDependentRewards` (a population game's payoffs, e.g.
        :class:`lctgames.learning.population_game.PopulationRewards`) gives the rewards at
        each mix of ``mixes`` through its ``at(mixes)``; ``A`` then only seeds the
        learners' context.
    seed : int, Generator or None
    state : ndarray, optional
        Initial learner states ``(P, B, learners, M)`` (or broadcastable), e.g. the
        ``state`` of an earlier call, instead of the learner's own initial state.
    keep_state : bool
        Return the final states.
    reward_rule : RewardRule or str, optional
        A static learning reward (:class:`lctgames.team.RewardRule`; team or aligned
        with a fixed baseline): each learner gets it from its own reward and the frozen
        opponent's (drawn from the reward model with its own noise).  ``A`` is then the
        local game (pass the MatrixGame for a baseline that names a method).

    Returns
    -------
    FrozenResponse
    """
    game = A if isinstance(A, MatrixGame) else None
    A = payoff_matrix(A)
    m = A.shape[0]
    X = _mix_rows(mixes, m)
    P, B, n = X.shape[0], int(batches), int(learners)
    if B < 1 or n < 1:
        raise LctInputError("learners and batches must be at least 1")
    run = max(100, settling_rounds(learner, m)[1])
    rounds = run if rounds is None else int(rounds)
    burn = 3 * run if burn is None else int(burn)
    if rounds < 1 or burn < 0:
        raise LctInputError("rounds must be >= 1 and burn >= 0")
    # a tiny step size needs a settling run of ~M / (rho beta) rounds: size it first
    _response_estimate(learner.name, P * B * n, rounds + burn, m).require()
    rewards = MatrixRewards(A) if rewards is None else rewards
    if isinstance(rewards, MixDependentRewards):
        rewards = rewards.at(X)  # payoffs that depend on the frozen mix: one model per mix
    rule = RewardRule.coerce(reward_rule)
    if not rule.static:
        raise LctInputError(
            f"the {rule} reward depends on the whole population: no frozen-mix response"
        )
    bound = rule.bind(game if game is not None else MatrixGame.symmetric(A))
    shaped = rule.kind != "local"
    rng = generator(seed)
    shape = (P, B, n)
    # learners know the game they optimise and a lower bound of their rewards
    ctx = Context(
        np.array(bound.matrix, dtype=float),
        bound.low(float(rewards.low)),
        np.arange(P * B * n, dtype=np.intp),
    )
    if state is None:
        s0 = learner.init_state(ctx, (B, n), rng)
        st = new_state(shape, m, np.broadcast_to(s0, (*shape, m)))
    else:
        st = new_state(shape, m, np.broadcast_to(np.asarray(state, dtype=float), (*shape, m)))
    W = np.broadcast_to(X[:, None, None, :], (*shape, m))
    counts = np.zeros((P, B, m))
    for t in range(burn + rounds):
        u = np.broadcast_to(rng.random((B, n)), shape)
        act, _ = learner.choose(ctx, st, u)
        opp = sample_categorical(W, np.broadcast_to(rng.random((B, n)), shape))
        z = rewards.noise((B, n), rng)
        if z is not None:
            z = np.broadcast_to(z, shape)
        r = rewards.values(act, opp, z)
        if shaped:  # the frozen opponent's own reward, with its own noise
            z2 = rewards.noise((B, n), rng)
            rp = rewards.values(opp, act, None if z2 is None else np.broadcast_to(z2, shape))
            r = bound.apply(r, rp, act, opp)
        learner.update(ctx, st, None, act.reshape(-1), r.reshape(-1), opp.reshape(-1))
        if t >= burn:
            for j in range(m - 1):
                counts[:, :, j] += np.count_nonzero(act == j, axis=-1)
    counts[:, :, m - 1] = rounds * n - counts[:, :, : m - 1].sum(axis=-1)
    batch = counts / (rounds * n)
    resp = batch.mean(axis=1)
    se = batch.std(axis=1, ddof=1) / math.sqrt(B) if B > 1 else np.zeros_like(resp)
    return FrozenResponse(X, batch, resp, se, n, burn, rounds, st if keep_state else None)
