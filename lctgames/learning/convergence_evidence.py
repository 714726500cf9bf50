"""The evidence of a population-learning run's last window, for convergence verdicts.

The measurements :func:`lctgames.learning.convergence.convergence_verdict` judges: the final mix
of the window and its interval over replicates, the range and drift of the mix and of
the learner's state, the speed of a 1/t-step learner's mean dynamics, whether the run is
long enough for the learner to settle, and where the learner is expected to settle near
a symmetric profile (:func:`expected_point`).  The verdict itself, and its evidence
text, are :mod:`lctgames.learning.convergence`'s.

References
----------
Hopkins (1999), "Learning, matching, and aggregation"; docs/verdicts.md (reading a verdict).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from lctgames.core.numeric import payoff_span, t_half_width, tv_distance
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.dynamics import rest_point
from lctgames.learning.learners import make_learner
from lctgames.learning.matching import Trajectory
from lctgames.learning.restpoints import settling_rounds

__all__ = [
    "SAME_POINT",
    "discrimination",
    "default_tolerance",
    "mix_regret",
    "expected_point",
    "WindowEvidence",
    "window_evidence",
]


def default_tolerance(agents_in_conflict: int) -> float:
    """TV band: ``max(0.02, 1 / sqrt(n))`` — two standard deviations of one round's
    realised share among ``n`` agents (``2 sqrt(1/4n)``), at least 0.02."""
    return max(0.02, 1.0 / math.sqrt(max(1, agents_in_conflict)))


#: Points closer than this (TV) are one point to a verdict (e.g. a prediction that is the
#: equilibrium itself), not two it should tell apart.
SAME_POINT = 1e-6


def discrimination(points, tol: float, against=None) -> dict:
    """Can a TV band of ``tol`` tell the reference points of a verdict apart?

    A final mix at one point lies outside the band of another only when the two are more
    than ``tol`` apart: a verdict with that tolerance cannot tell closer points apart.

    Parameters
    ----------
    points : sequence of (label, mix, radius)
        The reference points (equilibria, a predicted landing point, a team optimum) and
        the radius (TV) within which another point counts as the same one (its own
        uncertainty; at least :data:`SAME_POINT`).
    tol : float
        The verdict's TV tolerance.
    against : (label, mix, radius), optional
        Compare only this point with each of ``points`` (default: every pair).

    Returns
    -------
    dict
        ``tolerance``; ``min_separation`` (TV) of the closest pair of distinct points and
        ``between`` (their labels), None when there is no such pair; ``discriminates``:
        every distinct pair is more than ``tol`` apart.

    Examples
    --------
    >>> d = discrimination([("a", [0.5, 0.5], 0), ("b", [0.7, 0.3], 0)], 0.5)
    >>> d["discriminates"], round(d["min_separation"], 3), d["between"]
    (False, 0.2, ['a', 'b'])
    """
    pts = [(str(a), np.asarray(x, dtype=float), float(r)) for a, x, r in points]
    if against is None:
        pairs = [(pts[i], pts[j]) for i in range(len(pts)) for j in range(i + 1, len(pts))]
    else:
        ref = (str(against[0]), np.asarray(against[1], dtype=float), float(against[2]))
        pairs = [(ref, p) for p in pts]
    best: tuple[float, list[str]] | None = None
    for (a, x, ra), (b, y, rb) in pairs:
        d = float(tv_distance(x, y))
        if d > max(ra, rb, SAME_POINT) and (best is None or d < best[0]):
            best = (d, [a, b])
    return {
        "tolerance": float(tol),
        "min_separation": None if best is None else best[0],
        "between": None if best is None else best[1],
        "discriminates": best is None or best[0] > tol,
    }


def mix_regret(A: np.ndarray, x: np.ndarray) -> float:
    """``max_a (A x)_a - x·A x``: zero exactly at a symmetric equilibrium ``(x, x)``."""
    f = A @ x
    return float(f.max() - x @ f)


def expected_point(A, p, learner) -> np.ndarray:
    """Where ``learner`` is expected to settle near the symmetric profile ``p``, in the
    small-step limit (exact values).

    ε-greedy choice with exploration β (Q-learning, fictitious play): agents exploit a
    best reply with probability 1-β, so a profile with every share >= β/M can still be
    played exactly (the greedy share compensates; interior equilibria do not move),
    otherwise the population plays the β-mixed profile ``(1-β) p + β/M``.  Logit
    choice at temperature T (stochastic FP, Boltzmann Q): the logit QRE reached from
    ``p`` by the logit dynamics.  Erev–Roth: ``p`` itself.  (For an equilibrium ``p``
    these are perturbed best-response equilibria and logit QRE of
    :mod:`lctgames.learning.restpoints`; ``p`` need not be an equilibrium here, e.g. a team
    optimum.)  Constant-step Q-learning lands elsewhere again: see
    :func:`lctgames.learning.restpoints.predict`.
    """
    A = np.asarray(A, dtype=float)
    p = np.asarray(p, dtype=float)
    m = p.size
    name = getattr(learner, "name", "")
    logit = name == "sfp" or (name == "q" and getattr(learner, "choice", "") == "boltzmann")
    if logit:
        return rest_point(A, p, "logit", temperature=learner.temperature, horizon=400.0)
    beta = float(getattr(learner, "beta", 0.0) or 0.0)
    if beta > 0 and p.min() < beta / m - 1e-12:
        return (1.0 - beta) * p + beta / m
    return p.copy()


def _smooth(x: np.ndarray, width: int) -> np.ndarray:
    """Trailing moving average over axis 0 (valid part only)."""
    if width <= 1 or x.shape[0] < width:
        return x
    c = np.cumsum(x, axis=0)
    c = np.concatenate([np.zeros((1, *x.shape[1:])), c])
    return (c[width:] - c[:-width]) / width


def _mean_velocity(A, traj, learner, W) -> float | None:
    """How fast the learner's mean dynamics still moves at the reached point (TV units
    per unit of its natural time), for learners whose step size falls like 1/t.

    Their trajectories flatten however far from a rest point they are (Erev–Roth's
    mean dynamics is the replicator in log time; fictitious play's beliefs move by
    1/t), so a flat window proves nothing unless the mean dynamics is also at rest:
    for Erev–Roth the replicator velocity at the window's mix, for (stochastic)
    fictitious play the gap between the realised mix and the mean belief (beliefs
    move toward the realised mix, ``db/dt = x - b``).  None for constant-step
    learners (Q-learning, Erev–Roth with forgetting), whose flat windows are
    stationary states.
    """
    name = getattr(learner, "name", "")
    x = traj.actions[-W:].mean(axis=0)  # (K, m)
    if name == "erev-roth" and getattr(learner, "phi", 0.0) == 0.0:
        f = x @ A.T
        v = x * (f - (x * f).sum(axis=1, keepdims=True))
        return float(0.5 * np.abs(v).sum(axis=1).max())
    if name in ("fp", "sfp") and traj.state.size:
        b = traj.state[-1]  # mean belief per replicate at the end
        x_last = traj.actions[-max(1, W // 10) :].mean(axis=0)
        return float(0.5 * np.abs(x_last - b).sum(axis=1).max())
    return None


@dataclass(frozen=True)
class WindowEvidence:
    """The evidence of the judged window of a run (:func:`window_evidence`; phase 1 of
    :func:`lctgames.learning.convergence.convergence_verdict`)."""

    A: np.ndarray
    R: int  # rounds
    K: int  # replicates
    m: int  # methods
    info: dict
    agents: int
    frac: float  # conflict fraction
    tol: float
    W: int  # window length
    span: float  # payoff scale (core.numeric.payoff_span)
    eqs: list
    sym: list  # (index, equilibrium) of the symmetric equilibria
    profiles: np.ndarray  # (len(sym), m)
    expected: np.ndarray  # the learner's expected point near each profile
    xk: np.ndarray  # (K, m) window-mean mix per replicate
    xbar: np.ndarray  # mean over replicates
    half: np.ndarray  # 95% t half-width over replicates
    smooth_w: int
    sm: np.ndarray  # smoothed mix (R', K, m)
    window_range: float
    drift: float
    state_drift: float
    learner: Any
    velocity: float | None
    need_w: int
    need_r: int
    too_short: bool
    stationary: bool


def window_evidence(
    traj: Trajectory, game: MatrixGame, equilibria, learner, tol, window
) -> WindowEvidence:
    """Measure the last window of ``traj``: the final mix and its 95% t-interval over
    replicates, range and drift of the mix and of the learner's state, the mean-dynamics
    velocity, whether the run is long enough for this learner, and so whether it is
    stationary.

    Parameters
    ----------
    traj : Trajectory
    game : MatrixGame
        The symmetric game judged.
    equilibria : EquilibriumSet
        Its equilibria (the symmetric ones are the profiles).
    learner : optional
        For the expected points and the settling rounds (None: made from ``traj.info``).
    tol : float or None
        TV tolerance (None: :func:`default_tolerance` of the agents in conflict).
    window : int or None
        Rounds at the end (None: the last 20%, at least 10).

    Returns
    -------
    WindowEvidence

    Raises
    ------
    LctInputError
        For a tolerance that is not positive.
    """
    A = np.asarray(game.A, dtype=float)
    R, K, m = traj.actions.shape
    info = traj.info
    agents = int(info.get("agents", 0))
    frac = float(info.get("conflict_fraction", 1.0))
    n_conf = 2 * int(frac * agents // 2) if agents else 0
    tol = float(tol) if tol is not None else default_tolerance(n_conf)
    if not tol > 0:
        raise LctInputError(f"tolerance must be > 0, got {tol}")
    W = int(window) if window is not None else max(10, R // 5)
    W = min(max(W, 1), R)
    span = payoff_span(A)

    eqs = list(equilibria.equilibria)
    sym = [(i, e) for i, e in enumerate(eqs) if e.symmetric]
    profiles = np.array([e.p for _, e in sym]).reshape(-1, m)
    # (the learner as passed: one made from traj.info below does not shift the points)
    expected = np.array([expected_point(A, p, learner) for p in profiles]).reshape(-1, m)

    win = traj.actions[-W:]  # (W, K, m)
    xk = win.mean(axis=0)  # (K, m)
    xbar = xk.mean(axis=0)
    if K > 1:
        half = t_half_width(xk.std(axis=0, ddof=1), K)
    else:
        half = np.zeros(m)
    smooth_w = max(1, W // 10)
    sm = _smooth(traj.actions, smooth_w)  # (R', K, m)
    sm_win = sm[-max(1, W - smooth_w + 1) :]
    window_range = float((sm_win.max(axis=0) - sm_win.min(axis=0)).max())
    h = max(1, W // 2)
    drift = float(np.abs(win[:h].mean(axis=0) - win[h:].mean(axis=0)).max()) if W >= 2 else 0.0

    state_drift = 0.0
    if traj.state.size:
        sel = traj.state_rounds > R - W
        st = traj.state[sel]
        if st.shape[0] >= 4:
            scale = span if info.get("learner") == "q" else 1.0
            hs = st.shape[0] // 2
            state_drift = float(np.abs(st[:hs].mean(axis=0) - st[hs:].mean(axis=0)).max() / scale)

    if learner is None and info.get("learner"):
        learner = make_learner(info["learner"], **info.get("params", {}))
    velocity = _mean_velocity(A, traj, learner, W)
    need_w, need_r = settling_rounds(learner, m) if learner is not None else (0, 0)
    # an agent updates only in the rounds it is in a conflict
    need_w, need_r = math.ceil(need_w / frac), math.ceil(need_r / frac)
    too_short = W < need_w or R < need_r
    stationary = (
        window_range <= 2 * tol
        and drift <= tol / 2
        and state_drift <= tol / 2
        and (velocity is None or velocity <= tol)
        and not too_short
    )
    return WindowEvidence(
        A=A,
        R=R,
        K=K,
        m=m,
        info=info,
        agents=agents,
        frac=frac,
        tol=tol,
        W=W,
        span=span,
        eqs=eqs,
        sym=sym,
        profiles=profiles,
        expected=expected,
        xk=xk,
        xbar=xbar,
        half=half,
        smooth_w=smooth_w,
        sm=sm,
        window_range=window_range,
        drift=drift,
        state_drift=state_drift,
        learner=learner,
        velocity=velocity,
        need_w=need_w,
        need_r=need_r,
        too_short=too_short,
        stationary=stationary,
    )
