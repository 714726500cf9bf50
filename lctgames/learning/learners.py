"""Stateless learners, vectorized over a population (arrays of agents x methods).

This module holds the shared implementation of the EI stateless Q-learning rule of
thesis Algorithm 1, used both by the population-learning simulations
(:mod:`lctgames.learning.matching`) and by the selectors of the built-in simulators, and the
other stateless learners of Hopkins (1999): cumulative proportional reinforcement
(Erev–Roth) and (stochastic) fictitious play.

Every population learner is a small frozen dataclass of parameters.  Its state is one
float array of shape ``(replicates, agents, methods)`` (Q values, propensities or
belief counts).  A round of play calls

* ``choose(ctx, state, u)`` with one uniform number ``u`` per agent (shape
  ``(replicates, agents)``), returning the realised actions and the greedy intentions
  (the method each agent currently rates best, before exploration);
* ``update(ctx, state, agents, actions, rewards, opp_actions)`` for the agents that
  were in a conflict (``agents`` are flat agent indices ``k * N + i``, or ``None`` for
  all).

The state arrays have shape ``(replicates, agents, methods)`` but are stored
method-major (each method's values of all agents contiguous, see :func:`new_state`):
the per-method passes of the choice kernels then read contiguous memory, which is
several times faster than a reduction over a short last axis.

A single uniform per agent drives the choice (inverse-CDF sampling; for ε-greedy
``u < β`` explores and ``u / β`` picks the random method), so the vectorized code and
the per-agent reference methods (``ref_choose`` / ``ref_update``, pure Python on one
agent's row, used by the tests and the benchmark) consume exactly the same random
numbers and agree step for step.

References
----------
Thesis Algorithm 1 (EI stateless Q-learning): ``Q[a] <- Q[a] + rho * (R - gamma * Q[a])``
with reward ``R = -EI``, constant exploration ``beta``.

Erev, I. and Roth, A. E. (1998), "Predicting how people play games: reinforcement
learning in experimental games with unique, mixed strategy equilibria", American
Economic Review 88:848–881 (cumulative propensities, choice proportional to them).

Hopkins, E. (1999), "Learning, matching, and aggregation", Games and Economic Behavior
26:79–110 (stimulus–response and fictitious play under random matching).

Fudenberg, D. and Levine, D. K. (1998), *The Theory of Learning in Games*, MIT Press,
ch. 2 (fictitious play) and ch. 4 (stochastic fictitious play, logit response).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import LEARNING_RATE, POSITIVE, PROBABILITY, Rule
from lctgames.errors import LctInputError

__all__ = [
    "init_q",
    "ei_q_update",
    "epsilon_greedy",
    "Context",
    "QLearner",
    "ErevRoth",
    "FictitiousPlay",
    "StochasticFictitiousPlay",
    "LEARNERS",
    "make_learner",
    "argmax_last",
    "sample_categorical",
    "epsilon_greedy_choice",
    "boltzmann_choice",
    "softmax",
    "new_state",
    "planes",
]


# ---------------------------------------------------------------------------
# The single-population helpers shared with the simulators (signatures fixed).


def init_q(n_agents: int, n_methods: int, rng: np.random.Generator) -> np.ndarray:
    """Initial Q table, uniform in [0, 1), shape ``(n_agents, n_methods)`` (thesis Alg. 1)."""
    return rng.random((n_agents, n_methods))


def ei_q_update(
    Q: np.ndarray,
    agents: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    rho: float,
    gamma: float,
) -> None:
    """Apply ``Q[i, a] <- Q[i, a] + rho * (r - gamma * Q[i, a])`` in place.

    Parameters
    ----------
    Q : ndarray, shape (n_agents, n_methods)
        The Q tables, updated in place.
    agents, actions, rewards : ndarray, shape (k,)
        Agent indices (each at most once), the method each used, and the reward
        (``-EI``) each received.
    rho, gamma : float
        Learning rate and discount of thesis Algorithm 1.
    """
    q = Q[agents, actions]
    Q[agents, actions] = q + rho * (rewards - gamma * q)


def epsilon_greedy(Q: np.ndarray, beta: float, rng: np.random.Generator) -> np.ndarray:
    """Choose one method per row of ``Q``: uniform with probability ``beta``, else argmax.

    Ties in the argmax go to the lowest index (as ``numpy.argmax``).
    """
    n, m = Q.shape
    greedy = np.argmax(Q, axis=1)
    explore = rng.random(n) < beta
    random_pick = rng.integers(0, m, size=n)
    return np.where(explore, random_pick, greedy)


# ---------------------------------------------------------------------------
# Vectorized choice kernels over the last axis.


def action_dtype(n_methods: int) -> type[np.integer]:
    """Smallest index type for actions (int8 keeps random gathers in cache)."""
    return np.int8 if n_methods * n_methods <= 127 else np.intp


def argmax_last(X: np.ndarray) -> np.ndarray:
    """``numpy.argmax(X, axis=-1)`` (ties to the lowest index), fast for few methods.

    A reduction over a short last axis is slow in numpy; for up to 8 methods a
    column-by-column comparison is faster.  Returns :func:`action_dtype` indices.
    """
    m = X.shape[-1]
    if m > 8:
        return np.argmax(X, axis=-1).astype(action_dtype(m))
    dt = action_dtype(m)
    best = X[..., 0].copy()
    idx = np.zeros(X.shape[:-1], dtype=dt)
    gt = np.empty(X.shape[:-1], dtype=bool)
    for k in range(1, m):
        col = X[..., k]
        np.greater(col, best, out=gt)
        np.maximum(best, col, out=best)
        # idx = where(gt, k, idx) without a masked assignment (slow in numpy)
        idx *= ~gt
        idx += gt * dt(k)
    return idx


def sample_categorical(weights: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Inverse-CDF draw from nonnegative ``weights`` (last axis) with uniforms ``u``.

    Returns the first index ``k`` with ``cumsum(w)[k] > u * sum(w)`` (the running sums
    are accumulated left to right, as in the per-agent reference).
    """
    m = weights.shape[-1]
    total = weights[..., 0].copy()
    for k in range(1, m):
        total += weights[..., k]
    thresh = u * total
    a = np.zeros(u.shape, dtype=action_dtype(m))
    acc = weights[..., 0].copy()
    for k in range(m - 1):
        if k:
            acc += weights[..., k]
        a += acc <= thresh
    return a


def softmax(X: np.ndarray, temperature: float) -> np.ndarray:
    """Logit choice probabilities ``exp(X / T) / sum exp(X / T)`` over the last axis."""
    Z = X / temperature
    Z = Z - Z.max(axis=-1, keepdims=True)
    E = np.exp(Z)
    return E / E.sum(axis=-1, keepdims=True)


def epsilon_greedy_choice(
    values: np.ndarray, beta: float, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """ε-greedy choice from ``values`` (last axis) with one uniform ``u`` per agent.

    ``u < beta`` explores and takes method ``floor(u / beta * M)``; otherwise the
    argmax.  Returns ``(actions, greedy)``.
    """
    m = values.shape[-1]
    greedy = argmax_last(values)
    if beta <= 0.0:
        return greedy, greedy
    # Only the exploring agents (a fraction beta) are touched after the argmax.
    actions = greedy.copy()
    ex = np.flatnonzero(u < beta)
    pick = np.minimum(u.reshape(-1)[ex] * (m / beta), m - 1).astype(greedy.dtype)
    actions.reshape(-1)[ex] = pick
    return actions, greedy


def boltzmann_choice(
    values: np.ndarray, temperature: float, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Logit (Boltzmann) choice at ``temperature`` with one uniform per agent.

    Returns ``(actions, greedy)``.
    """
    return sample_categorical(softmax(values, temperature), u), argmax_last(values)


# Pure-Python single-agent versions, for the reference loops.


def _ref_argmax(row) -> int:
    best, idx = row[0], 0
    for k in range(1, len(row)):
        if row[k] > best:
            best, idx = row[k], k
    return idx


def _ref_sample(weights, u: float) -> int:
    cs, acc = [], 0.0
    for w in weights:
        acc += w
        cs.append(acc)
    thresh = u * cs[-1]
    return sum(1 for c in cs[:-1] if c <= thresh)


def _ref_softmax(values, temperature: float):
    z = [v / temperature for v in values]
    top = max(z)
    e = [math.exp(v - top) for v in z]
    s = sum(e)
    return [v / s for v in e]


def _ref_eps(values, beta: float, u: float):
    g = _ref_argmax(values)
    if beta > 0.0 and u < beta:
        return min(int(u * (len(values) / beta)), len(values) - 1), g
    return g, g


# ---------------------------------------------------------------------------
# Learners.


class Context(NamedTuple):
    """What a learner knows about the game it plays.

    Attributes
    ----------
    A : ndarray, shape (M, M)
        Own payoff ``A[own, opponent]`` (symmetric game).
    low : float
        A lower bound of the rewards the reward model can produce (for the positive
        shift of Erev–Roth).
    rows : ndarray or None
        ``arange(K * N)``, cached by the caller for updates of the whole population.
    """

    A: np.ndarray
    low: float
    rows: np.ndarray | None = None


#: The values each learner parameter takes, in one place: the learners check their
#: parameters with these rules, and so do ``lctgames check``/``map`` options and sweep
#: configs.  ρ = 0 would never learn; φ = 1 would forget everything at once.
PARAMETER_RULES = {
    "rho": LEARNING_RATE,
    "gamma": PROBABILITY,
    "beta": PROBABILITY,
    "temperature": POSITIVE,
    "s0": POSITIVE,
    "shift": POSITIVE,
    "phi": Rule(low=0.0, high=1.0, high_open=True),
    "w0": POSITIVE,
}


def _set_floats(obj, *names) -> None:
    """Check numeric parameters (:data:`PARAMETER_RULES`) and store them as floats (an
    int ``s0`` must not make int state)."""
    for n in names:
        object.__setattr__(obj, n, PARAMETER_RULES[n].check(n, getattr(obj, n)))


def _favoured(init_mix, shape, rng) -> np.ndarray:
    """One method per agent drawn from ``init_mix``."""
    p = np.asarray(init_mix, dtype=float)
    return sample_categorical(np.broadcast_to(p, (*shape, p.size)), rng.random(shape))


def new_state(shape: tuple[int, ...], m: int, values: ArrayLike | None = None) -> np.ndarray:
    """A ``(*shape, m)`` float array stored method-major (``moveaxis(state, -1, 0)`` is
    C-contiguous), optionally filled with ``values``."""
    P = np.empty((m, *shape))
    state = np.moveaxis(P, 0, -1)
    if values is not None:
        state[...] = values
    return state


def planes(state: np.ndarray) -> np.ndarray | None:
    """The method-major storage ``(m, K * N)`` of a state (a view), or None when the
    state is an ordinary C-ordered array (then ``state.reshape(-1, m)`` is the view)."""
    P = np.moveaxis(state, -1, 0)
    if P.flags.c_contiguous:
        return P.reshape(P.shape[0], -1)
    if not state.flags.c_contiguous:
        raise ValueError("learner state must be C-ordered or allocated by new_state")
    return None


def _flat(state: np.ndarray):
    """``(flat view, agent stride, method stride)`` of a state in either layout."""
    P = planes(state)
    if P is not None:
        return P.reshape(-1), 1, P.shape[1]
    return state.reshape(-1), state.shape[-1], 1


def _flat_update_index(ctx, agents, actions, state):
    """``(flat view, flat indices)`` of the (agent, action) pairs of an update."""
    flat, sa, sm = _flat(state)
    idx = np.multiply(actions, sm, dtype=np.intp)
    if agents is None:
        rows = ctx.rows
        if rows is None or rows.size != actions.size:
            rows = np.arange(actions.size, dtype=np.intp)
        idx += rows if sa == 1 else rows * sa
    else:
        idx += agents if sa == 1 else agents * sa
    return flat, idx


@dataclass(frozen=True)
class QLearner:
    """EI stateless Q-learning (thesis Algorithm 1), vectorized over a population.

    Update of the method ``a`` an agent used, with reward ``r`` (``-EI``, or the
    game payoff)::

        Q[a] <- Q[a] + rho * (r - gamma * Q[a])

    Choice: ε-greedy with constant exploration ``beta`` (thesis), or Boltzmann
    ``P(a) ∝ exp(Q[a] / temperature)`` when ``choice="boltzmann"``.  Initial Q values
    are uniform in [0, 1) (thesis Alg. 1).

    Parameters
    ----------
    rho : float in (0, 1]
        Learning rate ρ.
    gamma : float in [0, 1]
        Discount γ (γ = 1: ``Q[a]`` is an exponential moving average of rewards).
    beta : float in [0, 1]
        Exploration probability β (ε-greedy).
    choice : {"epsilon", "boltzmann"}
    temperature : float > 0
        Boltzmann temperature.

    References
    ----------
    Thesis Algorithm 1; Boltzmann choice: Sutton and Barto (2018), §2.8 / Tuyls et al.
    (2003), "A selection-mutation model for Q-learning in multi-agent systems".
    """

    rho: float = 0.1
    gamma: float = 1.0
    beta: float = 0.1
    choice: str = "epsilon"
    temperature: float = 0.1
    name = "q"

    def __post_init__(self) -> None:
        _set_floats(self, "rho", "gamma", "beta", "temperature")
        if self.choice not in ("epsilon", "boltzmann"):
            raise LctInputError(f"choice must be 'epsilon' or 'boltzmann', got {self.choice!r}")

    @property
    def params(self) -> dict[str, float | str]:
        d: dict[str, float | str] = {"rho": self.rho, "gamma": self.gamma, "choice": self.choice}
        if self.choice == "epsilon":
            d["beta"] = self.beta
        else:
            d["temperature"] = self.temperature
        return d

    def init_state(
        self,
        ctx: Context,
        shape: tuple[int, ...],
        rng: np.random.Generator,
        init_mix: ArrayLike | None = None,
    ) -> np.ndarray:
        """Q uniform in [0, 1); with ``init_mix``, each agent's largest Q value is moved
        to a method drawn from ``init_mix`` (so the greedy mix starts there)."""
        m = ctx.A.shape[0]
        Q = rng.random((*shape, m))
        if init_mix is not None:
            fav = _favoured(init_mix, shape, rng)
            cur = argmax_last(Q)
            Qf = Q.reshape(-1, m)
            rows = np.arange(Qf.shape[0])
            top = Qf[rows, cur.ravel()].copy()
            Qf[rows, cur.ravel()] = Qf[rows, fav.ravel()]
            Qf[rows, fav.ravel()] = top
        return new_state(shape, m, Q)

    def choose(
        self, ctx: Context, state: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.choice == "epsilon":
            return epsilon_greedy_choice(state, self.beta, u)
        return boltzmann_choice(state, self.temperature, u)

    def update(
        self,
        ctx: Context,
        state: np.ndarray,
        agents: np.ndarray | None,
        actions: np.ndarray,
        rewards: np.ndarray,
        opp_actions: np.ndarray,
    ) -> None:
        flat, idx = _flat_update_index(ctx, agents, actions, state)
        q = np.take(flat, idx)
        # q + rho * (r - gamma * q), in place (same rounding as the reference;
        # gamma * q == q exactly when gamma == 1)
        t = np.subtract(rewards, q) if self.gamma == 1.0 else rewards - self.gamma * q
        t *= self.rho
        t += q
        flat[idx] = t

    def ref_choose(self, ctx: Context, row: list[float], u: float) -> tuple[int, int]:
        if self.choice == "epsilon":
            return _ref_eps(row, self.beta, u)
        return _ref_sample(_ref_softmax(row, self.temperature), u), _ref_argmax(row)

    def ref_update(
        self, ctx: Context, row: list[float], action: int, reward: float, opp_action: int
    ) -> None:
        q = row[action]
        row[action] = q + self.rho * (reward - self.gamma * q)

    def mix_state(self, state: np.ndarray) -> np.ndarray:
        """Per-replicate mean Q values, shape (replicates, M) (stationarity evidence)."""
        return state.mean(axis=1)


@dataclass(frozen=True)
class ErevRoth:
    """Cumulative proportional reinforcement (Erev–Roth / stimulus–response).

    Each agent holds propensities ``S[a] > 0`` and chooses ``a`` with probability
    ``S[a] / sum(S)``.  After a conflict in which it used ``a`` and got reward ``r``::

        S <- (1 - phi) * S            (forgetting; phi = 0 is the basic model)
        S[a] <- S[a] + (r - low + shift)

    Payoffs are shifted positive: ``low`` is a lower bound of the rewards (the
    game's smallest payoff, or the smallest resampled EI reward) so every
    reinforcement is at least ``shift`` > 0; a reward that still falls below ``low``
    (unbounded Gaussian noise) reinforces by 0.  Adding a constant to all payoffs does
    not change the game's equilibria, but a large shift slows learning (the choice
    probabilities move by ``(r - mean r) / sum(S)``).  Initial propensities are ``s0``
    for every method (uniformly random first choices), or ``s0 * M * init_mix``.

    With ``phi = 0`` the step size falls like ``1 / t`` and the mean dynamics is the
    replicator dynamics slowed by the total propensity (Hopkins 1999, Beggs 2005).

    References
    ----------
    Erev and Roth (1998); Hopkins (1999), §4 ("stimulus–response learning"); Beggs, A.
    (2005), "On the convergence of reinforcement learning", JET 122:1–36.
    """

    s0: float = 1.0
    shift: float = 0.1
    phi: float = 0.0
    name = "erev-roth"

    def __post_init__(self) -> None:
        _set_floats(self, "s0", "shift", "phi")

    @property
    def params(self) -> dict[str, float | str]:
        return {"s0": self.s0, "shift": self.shift, "phi": self.phi}

    def init_state(
        self,
        ctx: Context,
        shape: tuple[int, ...],
        rng: np.random.Generator,
        init_mix: ArrayLike | None = None,
    ) -> np.ndarray:
        m = ctx.A.shape[0]
        base = np.full(m, self.s0, dtype=float)
        if init_mix is not None:
            base = self.s0 * m * np.asarray(init_mix, dtype=float)
        return new_state(shape, m, base)

    def choose(
        self, ctx: Context, state: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        return sample_categorical(state, u), argmax_last(state)

    def update(
        self,
        ctx: Context,
        state: np.ndarray,
        agents: np.ndarray | None,
        actions: np.ndarray,
        rewards: np.ndarray,
        opp_actions: np.ndarray,
    ) -> None:
        if self.phi > 0.0:
            if agents is None:
                state *= 1.0 - self.phi
            else:
                P = planes(state)
                if P is None:
                    state.reshape(-1, state.shape[-1])[agents] *= 1.0 - self.phi
                else:
                    P[:, agents] *= 1.0 - self.phi
        flat, idx = _flat_update_index(ctx, agents, actions, state)
        inc = np.subtract(rewards, ctx.low)
        inc += self.shift
        np.maximum(inc, 0.0, out=inc)
        inc += np.take(flat, idx)
        flat[idx] = inc

    def ref_choose(self, ctx: Context, row: list[float], u: float) -> tuple[int, int]:
        return _ref_sample(row, u), _ref_argmax(row)

    def ref_update(
        self, ctx: Context, row: list[float], action: int, reward: float, opp_action: int
    ) -> None:
        if self.phi > 0.0:
            for k in range(len(row)):
                row[k] *= 1.0 - self.phi
        row[action] = max(reward - ctx.low + self.shift, 0.0) + row[action]

    def mix_state(self, state: np.ndarray) -> np.ndarray:
        """Per-replicate mean choice probabilities, shape (replicates, M)."""
        return (state / state.sum(axis=-1, keepdims=True)).mean(axis=1)


def _fp_init(ctx, shape, rng, init_mix, w0):
    """Belief counts: ``w0`` times a Dirichlet draw centred on ``init_mix``."""
    m = ctx.A.shape[0]
    p = np.full(m, 1.0 / m) if init_mix is None else np.asarray(init_mix, dtype=float)
    # Dirichlet(m * p) via normalised gammas (alpha = 0 entries stay 0).
    g = rng.standard_gamma(np.broadcast_to(m * p, (*shape, m)))
    s = g.sum(axis=-1, keepdims=True)
    s[s == 0] = 1.0
    return new_state(shape, m, w0 * g / s)


def _expected_payoffs(A: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``C @ A.T`` (payoff of each method against belief counts ``C``), method-major."""
    PC = planes(C)
    m = A.shape[0]
    if PC is None:
        return C @ A.T
    V = new_state(C.shape[:-1], m)
    PV = planes(V)
    assert PV is not None  # new_state stores states method-major
    if m > 8:
        PV[...] = A @ PC
        return V
    # plane by plane, summed left to right like the per-agent reference (and about
    # twice as fast as a 3 x 3 by 3 x n matrix product)
    tmp = np.empty_like(PC[0])
    for a in range(m):
        np.multiply(PC[0], A[a, 0], out=PV[a])
        for b in range(1, m):
            np.multiply(PC[b], A[a, b], out=tmp)
            PV[a] += tmp
    return V


@dataclass(frozen=True)
class FictitiousPlay:
    """Population fictitious play on observed opponent actions.

    Each agent counts the methods its opponents used, ``C[b] <- C[b] + 1`` after each
    conflict (initial counts: ``w0`` times a random Dirichlet belief, centred on
    ``init_mix`` when given), and plays a best response to its belief
    ``C / sum(C)``: ``argmax_a (A C)[a]``, exploring a uniformly random method with
    probability ``beta``.

    References
    ----------
    Brown (1951); Fudenberg and Levine (1998), ch. 2; Hopkins (1999), §3 (fictitious
    play under random matching).
    """

    w0: float = 1.0
    beta: float = 0.0
    name = "fp"

    def __post_init__(self) -> None:
        _set_floats(self, "w0", "beta")

    @property
    def params(self) -> dict[str, float | str]:
        return {"w0": self.w0, "beta": self.beta}

    def init_state(
        self,
        ctx: Context,
        shape: tuple[int, ...],
        rng: np.random.Generator,
        init_mix: ArrayLike | None = None,
    ) -> np.ndarray:
        return _fp_init(ctx, shape, rng, init_mix, self.w0)

    def choose(
        self, ctx: Context, state: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        return epsilon_greedy_choice(_expected_payoffs(ctx.A, state), self.beta, u)

    def update(
        self,
        ctx: Context,
        state: np.ndarray,
        agents: np.ndarray | None,
        actions: np.ndarray,
        rewards: np.ndarray,
        opp_actions: np.ndarray,
    ) -> None:
        flat, idx = _flat_update_index(ctx, agents, opp_actions, state)
        flat[idx] += 1.0

    def _ref_values(self, ctx, row):
        m = len(row)
        return [sum(float(ctx.A[a, b]) * row[b] for b in range(m)) for a in range(m)]

    def ref_choose(self, ctx: Context, row: list[float], u: float) -> tuple[int, int]:
        return _ref_eps(self._ref_values(ctx, row), self.beta, u)

    def ref_update(
        self, ctx: Context, row: list[float], action: int, reward: float, opp_action: int
    ) -> None:
        row[opp_action] += 1.0

    def mix_state(self, state: np.ndarray) -> np.ndarray:
        """Per-replicate mean beliefs, shape (replicates, M)."""
        return (state / state.sum(axis=-1, keepdims=True)).mean(axis=1)


@dataclass(frozen=True)
class StochasticFictitiousPlay(FictitiousPlay):
    """Stochastic (smooth) fictitious play: logit response to the belief.

    As :class:`FictitiousPlay`, but each agent plays ``a`` with probability
    ``∝ exp(u_a / temperature)`` where ``u = A C / sum(C)`` is its expected payoff
    against its belief.  Its mean dynamics is the logit dynamics; its rest points
    are the logit quantal-response equilibria at that temperature.

    References
    ----------
    Fudenberg and Levine (1998), ch. 4; Hopkins (1999), §3.
    """

    temperature: float = 0.1
    name = "sfp"

    def __post_init__(self) -> None:
        super().__post_init__()
        _set_floats(self, "temperature")

    @property
    def params(self) -> dict[str, float | str]:
        return {"w0": self.w0, "temperature": self.temperature}

    def choose(
        self, ctx: Context, state: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        v = _expected_payoffs(ctx.A, state) / state.sum(axis=-1, keepdims=True)
        return boltzmann_choice(v, self.temperature, u)

    def ref_choose(self, ctx: Context, row: list[float], u: float) -> tuple[int, int]:
        s = sum(row)
        v = [x / s for x in self._ref_values(ctx, row)]
        return _ref_sample(_ref_softmax(v, self.temperature), u), _ref_argmax(v)


#: Learner classes by their CLI name.
LEARNERS: dict[str, type[QLearner | ErevRoth | FictitiousPlay]] = {
    "q": QLearner,
    "erev-roth": ErevRoth,
    "fp": FictitiousPlay,
    "sfp": StochasticFictitiousPlay,
}


def make_learner(
    name: str, **params: float | str | None
) -> QLearner | ErevRoth | FictitiousPlay | StochasticFictitiousPlay:
    """Build a learner by its CLI name (``q``, ``erev-roth``, ``fp``, ``sfp``).

    Parameters that the learner does not take are ignored when ``None``.

    Raises
    ------
    LctInputError
        For an unknown name or a bad parameter value.
    """
    try:
        cls = LEARNERS[name]
    except KeyError:
        raise LctInputError(
            f"unknown learner {name!r}; choose one of {', '.join(LEARNERS)}"
        ) from None
    names = {f.name for f in fields(cls)}
    # which learner takes which names is known at run time only; the values are checked
    # by the learner's own __post_init__
    kwargs: dict[str, Any] = {k: v for k, v in params.items() if v is not None}
    unknown = sorted(set(kwargs) - names)
    if unknown:
        raise LctInputError(f"learner {name!r} takes no parameter {', '.join(unknown)}")
    return cls(**kwargs)
