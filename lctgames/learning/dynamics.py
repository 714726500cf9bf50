"""Mean (deterministic) dynamics of a large randomly matched population.

For a symmetric game with payoff matrix ``A`` and population mix ``x`` (share using
each method), the payoff of method ``a`` is ``(A x)_a``.  The dynamics here are the
mean-field limits of the learners of :mod:`lctgames.learning.learners`:

* replicator dynamics ``dx_a/dt = x_a ((A x)_a - x·A x)`` — the aggregate dynamics
  of stimulus–response (Erev–Roth) learners, up to a change of time scale
  (Hopkins 1999, Börgers and Sarin 1997);
* logit dynamics ``dx/dt = softmax(A x / T) - x`` — stochastic fictitious play and
  Boltzmann Q-learning; its rest points are the logit quantal-response equilibria;
* (perturbed) best-response dynamics ``dx/dt = (1 - β) BR(x) + β/M - x`` —
  fictitious play (β = 0) and ε-greedy choice; ``BR`` splits ties evenly;
* :func:`erev_roth_mean_field` — the exact mean ODE of a homogeneous Erev–Roth
  population in round time (propensities ``dS_a/dt = x_a ((A x)_a - low + shift)``),
  to compare with a simulation round by round.

All are integrated with :func:`scipy.integrate.solve_ivp` except the discontinuous
best-response dynamics (explicit Euler, see :func:`best_response_dynamics`).

References
----------
Taylor and Jonker (1978); Hofbauer and Sigmund (1998), *Evolutionary Games and
Population Dynamics*, ch. 7 (replicator) and §8 (best response); Fudenberg and Levine
(1998), ch. 4 (logit); Hopkins (1999), "Learning, matching, and aggregation".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError

if TYPE_CHECKING:
    from lctgames.games.matrix import MatrixGame

__all__ = [
    "DynamicsResult",
    "replicator_rhs",
    "logit_rhs",
    "best_response_rhs",
    "best_response",
    "integrate",
    "replicator",
    "logit_dynamics",
    "best_response_dynamics",
    "erev_roth_mean_field",
    "rest_point",
    "learner_dynamics",
    "simulation_mean_field",
]


@dataclass(frozen=True, eq=False)
class DynamicsResult:
    """A trajectory of a mean dynamics.

    Attributes
    ----------
    kind : str
        ``"replicator"``, ``"logit"``, ``"best-response"`` or ``"erev-roth"``.
    t : ndarray, shape (T,)
    x : ndarray, shape (T, M)
        Population mix at each time.
    params : dict
        Temperature, exploration and solver settings.
    """

    kind: str
    t: np.ndarray
    x: np.ndarray
    params: dict = field(default_factory=dict)


def _matrix(A: ArrayLike | MatrixGame) -> np.ndarray:
    M = np.asarray(getattr(A, "A", A), dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or not np.all(np.isfinite(M)):
        raise LctInputError(f"dynamics need a finite square payoff matrix, got shape {M.shape}")
    return M


def _simplex_point(x0: ArrayLike, m: int) -> np.ndarray:
    x = np.asarray(x0, dtype=float)
    if x.shape != (m,) or np.any(x < -1e-12) or not np.isclose(x.sum(), 1.0, atol=1e-9):
        raise LctInputError(f"x0 must be {m} nonnegative shares summing to 1, got {str(x0)}")
    return np.clip(x, 0.0, None) / np.clip(x, 0.0, None).sum()


def replicator_rhs(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``x * (A x - x·A x)``."""
    f = A @ x
    return x * (f - x @ f)


def _softmax(v: np.ndarray, temperature: float) -> np.ndarray:
    z = v / temperature
    e = np.exp(z - z.max())
    return e / e.sum()


def logit_rhs(A: np.ndarray, x: np.ndarray, temperature: float) -> np.ndarray:
    """``softmax(A x / T) - x``."""
    return _softmax(A @ x, temperature) - x


def best_response(A: np.ndarray, x: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """Mixed best response to ``x``, ties (within ``tol``) split evenly."""
    f = A @ x
    best = f >= f.max() - tol * max(1.0, abs(f.max()))
    return best / best.sum()


def best_response_rhs(A: np.ndarray, x: np.ndarray, beta: float = 0.0) -> np.ndarray:
    """``(1 - β) BR(x) + β/M - x``."""
    m = x.size
    return (1.0 - beta) * best_response(A, x) + beta / m - x


def integrate(
    rhs: Callable[[np.ndarray], np.ndarray],
    x0: ArrayLike,
    t: ArrayLike,
    *,
    method: str = "LSODA",
    rtol: float = 1e-9,
    atol: float = 1e-11,
    max_step: float = np.inf,
) -> np.ndarray:
    """Integrate ``dx/dt = rhs(x)`` from ``x0`` and return ``x`` at the times ``t``."""
    ts = np.asarray(t, dtype=float)
    if ts.ndim != 1 or ts.size < 1 or np.any(np.diff(ts) < 0):
        raise LctInputError("t must be a non-empty increasing 1-D array of times")
    if ts.size == 1 or ts[-1] == ts[0]:
        return np.repeat(np.asarray(x0, float)[None], ts.size, axis=0)
    # a scipy submodule used here only: importing this module need not pay for it
    from scipy.integrate import solve_ivp

    sol = solve_ivp(
        lambda _t, y: rhs(y),
        (ts[0], ts[-1]),
        np.asarray(x0, dtype=float),
        t_eval=ts,
        method=method,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
    )
    if not sol.success:  # pragma: no cover - solver failure is exceptional
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol.y.T


def replicator(
    A: ArrayLike | MatrixGame,
    x0: ArrayLike,
    t: ArrayLike,
    *,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> DynamicsResult:
    """Replicator dynamics ``dx_a/dt = x_a ((A x)_a - x·A x)`` of the symmetric game ``A``.

    Parameters
    ----------
    A : array_like (M, M) or MatrixGame
    x0 : array_like (M,)
        Initial mix.
    t : array_like (T,)
        Increasing times at which to report the mix (``t[0]`` is the start).

    References
    ----------
    Taylor and Jonker (1978); Hofbauer and Sigmund (1998), ch. 7.
    """
    M = _matrix(A)
    start = _simplex_point(x0, M.shape[0])
    # the field is evaluated at y / sum(y): the same on the simplex, but bounded off it,
    # where the solver's trial steps go (there x * (Ax - x.Ax) grows without bound: an
    # overflow at horizon 200 on a -EI game of the demo log)
    x = integrate(lambda y: replicator_rhs(M, y / y.sum()), start, t, rtol=rtol, atol=atol)
    x = x / x.sum(axis=1, keepdims=True)
    return DynamicsResult("replicator", np.asarray(t, float), x, {"rtol": rtol})


def logit_dynamics(
    A: ArrayLike | MatrixGame, x0: ArrayLike, t: ArrayLike, temperature: float
) -> DynamicsResult:
    """Logit dynamics ``dx/dt = softmax(A x / T) - x`` (rest points: logit QRE).

    References
    ----------
    Fudenberg and Levine (1998), ch. 4; McKelvey and Palfrey (1995).
    """
    M = _matrix(A)
    if not temperature > 0:
        raise LctInputError(f"temperature must be > 0, got {temperature}")
    start = _simplex_point(x0, M.shape[0])
    x = integrate(lambda y: logit_rhs(M, y, temperature), start, t)
    return DynamicsResult("logit", np.asarray(t, float), x, {"temperature": temperature})


def best_response_dynamics(
    A: ArrayLike | MatrixGame,
    x0: ArrayLike,
    t: ArrayLike,
    beta: float = 0.0,
    *,
    dt: float | None = None,
) -> DynamicsResult:
    """(Perturbed) best-response dynamics ``dx/dt = (1-β) BR(x) + β/M - x``.

    The right-hand side jumps where best responses switch, and an adaptive solver
    stalls chattering around a mixed rest point; so this one is integrated by
    explicit Euler steps of ``dt`` (default: 1/1000 of the span, at most 0.01), which
    converge to the Filippov solution as ``dt -> 0``.  Ties split evenly.

    References
    ----------
    Gilboa and Matsui (1991); Hofbauer and Sigmund (1998), §8.
    """
    M = _matrix(A)
    x = _simplex_point(x0, M.shape[0])
    ts = np.asarray(t, float)
    if ts.ndim != 1 or ts.size < 1 or np.any(np.diff(ts) < 0):
        raise LctInputError("t must be a non-empty increasing 1-D array of times")
    span = float(ts[-1] - ts[0])
    h = dt if dt is not None else min(0.01, span / 1000.0) if span > 0 else 0.01
    out = np.empty((ts.size, x.size))
    now, k = float(ts[0]), 0
    while k < ts.size:
        if now >= ts[k] - 1e-12:
            out[k] = x
            k += 1
            continue
        step = min(h, ts[k] - now)
        x = x + step * best_response_rhs(M, x, beta)
        now += step
    return DynamicsResult("best-response", ts, out, {"beta": beta, "dt": h})


def erev_roth_mean_field(
    A: ArrayLike | MatrixGame,
    rounds: ArrayLike,
    *,
    s0: float = 1.0,
    shift: float = 0.1,
    low: float | None = None,
    init_mix: ArrayLike | None = None,
) -> DynamicsResult:
    """Mean ODE of a homogeneous Erev–Roth population, in rounds.

    Every agent holds the same propensities ``S``; per round the method ``a`` is used
    with probability ``x_a = S_a / sum S`` and reinforced by its expected shifted
    payoff, so ``dS_a/dt = x_a ((A x)_a - low + shift)``.  The mix follows the
    replicator dynamics slowed by ``sum S`` (which grows linearly): the mean-field
    prediction for :class:`lctgames.learning.learners.ErevRoth` round by round.

    Parameters
    ----------
    A : (M, M) array_like or MatrixGame
    rounds : array_like
        Round numbers at which to report the mix (0 = the start).
    s0, shift : float
        As in :class:`~lctgames.learning.learners.ErevRoth`.
    low : float, optional
        Reward lower bound (default: the smallest payoff, as the simulator uses).
    init_mix : array_like, optional
        Initial choice probabilities (default uniform).

    References
    ----------
    Erev and Roth (1998); Hopkins (1999), §4; Beggs (2005).
    """
    M = _matrix(A)
    m = M.shape[0]
    lo = float(M.min()) if low is None else float(low)
    p = np.full(m, 1.0 / m) if init_mix is None else _simplex_point(init_mix, m)
    S0 = s0 * m * p

    def rhs(S: np.ndarray) -> np.ndarray:
        x = S / S.sum()
        return x * (M @ x - lo + shift)

    t = np.asarray(rounds, dtype=float)
    S = integrate(rhs, S0, t, method="LSODA", rtol=1e-10, atol=1e-12)
    x = S / S.sum(axis=1, keepdims=True)
    return DynamicsResult("erev-roth", t, x, {"s0": s0, "shift": shift, "low": lo})


def rest_point(
    A: ArrayLike | MatrixGame,
    x0: ArrayLike,
    kind: str = "replicator",
    *,
    temperature: float | None = None,
    beta: float = 0.0,
    horizon: float = 200.0,
) -> np.ndarray:
    """Where the mean dynamics ``kind`` started at ``x0`` settles (integrated to ``horizon``).

    For ``"logit"`` started at an equilibrium this is the nearby logit QRE (the
    equilibrium shifted by the logit noise); for ``"best-response"`` with ``beta`` it
    is the β-perturbed rest point.
    """
    t = np.array([0.0, float(horizon)])
    if kind == "replicator":
        return replicator(A, x0, t).x[-1]
    if kind == "logit":
        if temperature is None:
            raise LctInputError("the logit rest point needs a temperature")
        return logit_dynamics(A, x0, t, temperature).x[-1]
    if kind == "best-response":
        return best_response_dynamics(A, x0, t, beta).x[-1]
    raise LctInputError(f"unknown dynamics {kind!r}")


def learner_dynamics(learner) -> tuple[str, dict]:
    """The mean dynamics that fits a learner, with its parameters.

    ``erev-roth`` → replicator (time-rescaled); ``sfp`` and Boltzmann ``q`` → logit at
    the learner's temperature; ``fp`` and ε-greedy ``q`` → best response perturbed by
    the exploration β (for Q-learning this is the small-ρ limit: with a constant step
    the noisy, stale estimates shift the population off it — docs/verdicts.md).
    """
    name = getattr(learner, "name", "")
    if name == "erev-roth":
        return "replicator", {}
    if name == "sfp" or (name == "q" and learner.choice == "boltzmann"):
        return "logit", {"temperature": learner.temperature}
    if name in ("fp", "q"):
        return "best-response", {"beta": learner.beta}
    raise LctInputError(f"no mean dynamics known for learner {name!r}")


def simulation_mean_field(traj, A, learner, low=None):
    """The mean-field prediction for a simulated run, round by round, where one exists.

    For Erev–Roth without forgetting this is :func:`erev_roth_mean_field` at the run's
    rounds (from its initial mix); other learners have no round-time mean field here
    (their mean dynamics live on another clock), so None.

    Returns
    -------
    (DynamicsResult, float) or None
        The prediction and the largest TV gap between it and the replicate-mean mix
        after the first 10% of the rounds.
    """
    if getattr(learner, "name", "") != "erev-roth" or learner.phi != 0.0:
        return None
    init = traj.info.get("init_mix")
    rounds = np.concatenate([[0.0], np.asarray(traj.rounds, float)])
    mf = erev_roth_mean_field(A, rounds, s0=learner.s0, shift=learner.shift, low=low, init_mix=init)
    mf = DynamicsResult(mf.kind, mf.t[1:], mf.x[1:], mf.params)
    x = traj.actions.mean(axis=1)
    start = len(x) // 10
    gap = float(0.5 * np.abs(x[start:] - mf.x[start:]).sum(axis=1).max()) if len(x) else 0.0
    return mf, gap
