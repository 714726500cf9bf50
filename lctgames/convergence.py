"""Convergence verdicts for population-learning runs.

From the replicate trajectories of :func:`lctgames.matching.simulate`, decide with
evidence whether the population mix

* **converged** to equilibrium ``k``: in every replicate the mix of the last window is
  within ``tol`` (total-variation distance) of the symmetric equilibrium ``p_k``, it
  entered that band and stayed, it is stationary, its regret is that of an
  equilibrium up to the tolerance, and ``p_k`` is not analytically unstable or neutral
  (a population resting at such a point, e.g. the centre of zero-sum
  rock-paper-scissors, sits at a rest point that attracts nothing);
* **converged-elsewhere**: stationary (mix and learner state both flat over the
  window) but off every equilibrium — e.g. shifted by constant exploration.  The
  result reports, for the nearest equilibrium, the expected shift for the learner
  (the β-mixed profile for ε-greedy choice, the nearby logit QRE for logit choice)
  and whether the point lies within it;
* **not-converged**: cycling or drifting (the evidence: range and drift of the mix
  over the window, drift of the learner's state, regret of the time-averaged mix).

With a prediction (:func:`lctgames.restpoints.predict`, made by :func:`check`), the
verdict also reports where the learner itself is predicted to land (the fixed point of
its frozen-mix response for constant-step Q-learning, the logit QRE, the perturbed
best-response equilibrium or the replicator rest point) and explains the gap between
that point and the equilibrium (docs/pipeline.md §5).

Flatness alone is never taken for convergence: fictitious play on an unstable
rock–paper–scissors sits for hundreds of rounds on a pure, non-equilibrium profile
while its beliefs drift (docs/verdicts.md), which the state drift and the equilibrium
conditions expose.  Each verdict is related to the analytic stability of the
equilibria (:attr:`lctgames.equilibria.Equilibrium.stability`).

References
----------
Hopkins (1999), "Learning, matching, and aggregation"; docs/verdicts.md (reading a verdict).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import stats

from lctgames.dynamics import rest_point
from lctgames.errors import LctInputError
from lctgames.games import MatrixGame
from lctgames.matching import Trajectory, simulate, tv_distance
from lctgames.restpoints import Prediction, predict, settling_rounds

__all__ = [
    "VERDICTS",
    "ConvergenceResult",
    "default_tolerance",
    "settling_rounds",
    "expected_point",
    "mix_regret",
    "convergence_verdict",
    "check",
]

VERDICTS = ("converged", "converged-elsewhere", "not-converged")


@dataclass(frozen=True)
class ConvergenceResult:
    """A convergence verdict with its evidence and how it was produced.

    Attributes
    ----------
    verdict : str
        One of :data:`VERDICTS`.
    equilibrium : int or None
        Index (into the equilibrium list of the game, as ``lctgames equilibria``
        prints it) of the equilibrium reached; None unless ``converged``.
    nearest_equilibrium : int or None
        The symmetric equilibrium closest to the final mix.
    methods : tuple of str
    game : dict
        ``name`` and the payoff matrix ``A``.
    learner : str
    params : dict
        Learner parameters.
    seed, agents, rounds, replicates, conflict_fraction
        The run.
    tolerance : float
        Total-variation band around a point.
    window : int
        Rounds at the end over which the final mix and the evidence are measured.
    final_mix, final_mix_ci_low, final_mix_ci_high : tuple of float
        Mean over replicates of the window-mean realised mix, and a 95% t-interval over
        replicates (equal to the mean for one replicate).
    final_greedy : tuple of float
        Mean greedy-intention mix over the window.
    distances : tuple
        TV distance of the final mix to each equilibrium (None for non-symmetric ones).
    expected_points, expected_shifts : tuple
        Where the learner is expected to settle near each symmetric equilibrium (its
        exploration / logit shift) and the TV size of that shift.
    within_expected_shift : bool or None
        For converged-elsewhere: is the point within ``tolerance`` of the expected
        shifted point of the nearest equilibrium.
    regret, regret_time_average : float
        ``max_a (A x)_a - x·A x`` of the final mix and of the mix averaged over the
        second half of the run.
    window_range, drift, state_drift : float
        Largest (over replicates and methods) range of the smoothed mix over the
        window, difference between the means of the window's two halves, and the same
        drift of the learner's mean state (payoff units scaled by the payoff range).
    velocity : float or None
        For learners with a step falling like 1/t: speed of their mean dynamics at
        the reached point (see :func:`_mean_velocity`); must be <= ``tolerance``.
    entered_round, entered_round_range : int or None, (int, int) or None
        Median over replicates of the round after which the smoothed mix stays within
        the band of the point reached, and its range over replicates.
    replicate_equilibria : tuple
        Per replicate: the equilibrium index it converged to, or None.
    stability : str or None
        Analytic stability of the equilibrium reached (or the nearest one).
    stable_equilibria : tuple of int
        Indices of the equilibria classed "stable".
    consistent : bool
        Does the verdict agree with the analytic stability.
    evidence : tuple of str
        Human-readable reasons.
    predicted : dict or None
        The learner's predicted landing point (:class:`lctgames.restpoints.Prediction`
        as a dict: ``mix``, ``method``, ``ci``, the candidate rest points, how it was
        computed); None when no prediction was made.
    tv_to_predicted : float or None
        TV distance between the final mix and the predicted landing point.
    at_predicted : bool or None
        Is the final mix within ``tolerance`` plus the prediction's interval of it.
    """

    verdict: str
    equilibrium: int | None
    nearest_equilibrium: int | None
    methods: tuple
    game: dict
    learner: str
    params: dict
    seed: object
    agents: int
    rounds: int
    replicates: int
    conflict_fraction: float
    tolerance: float
    window: int
    final_mix: tuple
    final_mix_ci_low: tuple
    final_mix_ci_high: tuple
    final_greedy: tuple
    distances: tuple
    expected_points: tuple
    expected_shifts: tuple
    within_expected_shift: bool | None
    regret: float
    regret_time_average: float
    window_range: float
    drift: float
    state_drift: float
    velocity: float | None
    entered_round: int | None
    entered_round_range: tuple | None
    replicate_equilibria: tuple
    stability: str | None
    stable_equilibria: tuple
    consistent: bool
    evidence: tuple = field(default=())
    predicted: dict | None = None
    tv_to_predicted: float | None = None
    at_predicted: bool | None = None

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d

    def summary(self) -> str:
        """A few lines for a terminal."""
        mix = ", ".join(f"{m} {x:.3f}" for m, x in zip(self.methods, self.final_mix, strict=True))
        head = f"verdict: {self.verdict}"
        if self.equilibrium is not None:
            head += f" (equilibrium {self.equilibrium}, stability {self.stability})"
        lines = [
            head,
            f"final mix (mean of {self.replicates} replicate(s), last {self.window} rounds): {mix}",
            f"tolerance {self.tolerance:.3g} (TV); regret of final mix {self.regret:.3g}; "
            f"of time-averaged mix {self.regret_time_average:.3g}",
        ]
        if self.entered_round is not None and self.entered_round_range is not None:
            lo, hi = self.entered_round_range  # (both set for a converged run)
            lines.append(
                f"entered and stayed in band at round {self.entered_round} (range {lo}..{hi})"
            )
        lines += [f"  - {e}" for e in self.evidence]
        return "\n".join(lines)


def default_tolerance(agents_in_conflict: int) -> float:
    """TV band: ``max(0.02, 1 / sqrt(n))`` — two standard deviations of one round's
    realised share among ``n`` agents (``2 sqrt(1/4n)``), at least 0.02."""
    return max(0.02, 1.0 / math.sqrt(max(1, agents_in_conflict)))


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
    :mod:`lctgames.restpoints`; ``p`` need not be an equilibrium here, e.g. a team
    optimum.)  Constant-step Q-learning lands elsewhere again: see
    :func:`lctgames.restpoints.predict`.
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


def _entered(dist: np.ndarray, tol: float) -> int | None:
    """First index after which every value of ``dist`` is <= tol (None if never)."""
    out = np.flatnonzero(dist > tol)
    if out.size == 0:
        return 0
    return None if out[-1] == dist.size - 1 else int(out[-1] + 1)


def _mix_text(x, methods) -> str:
    """``0.281 hawk`` for two methods, ``[a 0.35, b 0.38, c 0.27]`` otherwise."""
    if len(methods) == 2:
        return f"{x[0]:.3f} {methods[0]}"
    return "[" + ", ".join(f"{m} {v:.3f}" for m, v in zip(methods, x, strict=True)) + "]"


_METHOD_TEXT = {  # (singular, plural)
    "frozen-mix-fixed-point": (
        "fixed point of its frozen-mix response",
        "fixed points of its frozen-mix response",
    ),
    "logit-qre": ("logit QRE", "logit QRE"),
    "perturbed-best-response": (
        "perturbed best-response equilibrium",
        "perturbed best-response equilibria",
    ),
    "replicator-rest-point": (
        "rest point of its mean-field (replicator) dynamics",
        "rest points of its mean-field (replicator) dynamics",
    ),
}


def _learner_text(pred: Prediction) -> str:
    p = pred.params
    if pred.learner == "q":
        if p.get("choice") == "boltzmann":
            return f"constant-step Q (Boltzmann, ρ = {p['rho']:g}, τ = {p['temperature']:g})"
        return f"constant-step Q (ε-greedy, ρ = {p['rho']:g}, β = {p['beta']:g})"
    if pred.learner == "sfp":
        return f"stochastic fictitious play (τ = {p['temperature']:g})"
    if pred.learner == "fp":
        return f"fictitious play (β = {p['beta']:g})"
    return "Erev–Roth"


def _prediction_gap(pred: Prediction, xbar, tol: float):
    """``(tv_to_predicted, at_predicted)``: TV distance of the final mix to the
    predicted landing point, and whether it is within ``tol`` plus the prediction's
    interval (None, None without a landing point)."""
    if pred.mix is None:
        return None, None
    tv = float(tv_distance(xbar, np.asarray(pred.mix)))
    hw = pred.halfwidth  # None: no interval, as for an exact method (half-width 0)
    return tv, bool(tv <= tol + 0.5 * (0.0 if hw is None else float(np.sum(hw))))


def _prediction_text(pred: Prediction, xbar, methods, eq, tol: float, verdict: str) -> str:
    """The final mix against the learner's predicted landing point, with the gap
    between prediction and the nearest equilibrium explained."""
    who = _learner_text(pred)
    what = _METHOD_TEXT.get(pred.method, (pred.method, pred.method))
    if pred.mix is None:
        stable = [c for c in pred.candidates if c.stability == "stable"]
        why = (
            "none of them is stable"
            if not stable
            else "its mean dynamics reaches none of the stable ones from the start"
        )
        return (
            f"{who}: no landing point predicted ({len(pred.candidates)} {what[1]} found; "
            f"{why}), so no settling is expected"
        )
    tv, at = _prediction_gap(pred, xbar, tol)
    mix = np.asarray(pred.mix)
    hw = np.asarray(pred.halfwidth)
    if len(methods) == 2:
        pm = f"{mix[0]:.3f}" + (f" ± {hw[0]:.3f}" if hw[0] > 0 else "")
    else:
        pm = _mix_text(mix, methods) + (f" ± {hw.max():.3f}" if hw.max() > 0 else "")
    settled = verdict != "not-converged"
    text = (
        f"{who} {'settles' if settled else 'ends, not settled,'} at "
        f"{_mix_text(xbar, methods)}: predicted {pm} ({what[0]}, TV {tv:.3g} away)"
    )
    if eq is not None:
        text += f", equilibrium {_mix_text(eq, methods)}"
        if float(tv_distance(mix, eq)) > tol:
            lim = [np.asarray(c.mix) for c in pred.limit]
            near = min(lim, key=lambda p: float(tv_distance(mix, p))) if lim else None
            if near is not None and float(tv_distance(mix, near)) <= tol:
                text += (
                    f"; the gap is mostly its exploration's: its small-step limit point is "
                    f"{_mix_text(near, methods)}"
                )
            else:
                text += f"; {pred.note}"
    if not at:
        text += (
            f"; the final mix is {tv:.3g} (TV) from the prediction (tolerance {tol:.3g}): "
            "the run may be too short or in another basin, or the prediction's "
            "assumptions (a large, well-mixed population) fail"
        )
    elif not settled and pred.method == "frozen-mix-fixed-point":
        text += (
            "; the rest point is stable for dx/dt = F(x) - x, but the learners respond "
            "with a lag (their memory spans a settling run), which can keep the "
            "population cycling around it"
        )
    return text


def convergence_verdict(
    traj: Trajectory,
    game: MatrixGame,
    equilibria=None,
    *,
    learner=None,
    tol: float | None = None,
    window: int | None = None,
    seed=None,
    prediction: Prediction | None = None,
) -> ConvergenceResult:
    """Decide, with evidence, whether the population of ``traj`` converged.

    Parameters
    ----------
    traj : Trajectory
        A run of :func:`lctgames.matching.simulate` (any number of replicates).
    game : MatrixGame
        The symmetric game that was played.
    equilibria : EquilibriumSet, optional
        Default: :func:`lctgames.equilibria.nash_equilibria` of ``game``.
    learner : optional
        The learner (for the expected exploration shift); parameters are also read
        from ``traj.info``.
    tol : float, optional
        TV tolerance; default :func:`default_tolerance` of the agents in conflict.
    window : int, optional
        Rounds at the end to judge (default: the last 20%, at least 10 rounds).
    seed : optional
        Recorded in the result (default: the seed in ``traj.info``).
    prediction : Prediction, optional
        The learner's predicted landing point (:func:`lctgames.restpoints.predict`):
        compared with the final mix, and the gap between prediction and equilibrium
        explained in the evidence.

    Returns
    -------
    ConvergenceResult
    """
    from lctgames.equilibria import nash_equilibria

    if equilibria is None:
        equilibria = nash_equilibria(game)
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
    span = float(np.ptp(A)) or 1.0

    eqs = list(equilibria.equilibria)
    sym = [(i, e) for i, e in enumerate(eqs) if e.symmetric]
    profiles = np.array([e.p for _, e in sym]).reshape(-1, m)
    expected = np.array([expected_point(A, p, learner) for p in profiles]).reshape(-1, m)

    win = traj.actions[-W:]  # (W, K, m)
    xk = win.mean(axis=0)  # (K, m)
    xbar = xk.mean(axis=0)
    if K > 1:
        half = stats.t.ppf(0.975, K - 1) * xk.std(axis=0, ddof=1) / math.sqrt(K)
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
        from lctgames.learners import make_learner

        learner = make_learner(info["learner"], **info.get("params", {}))
    velocity = _mean_velocity(A, traj, learner, W)
    need_w, need_r = settling_rounds(learner, m) if learner is not None else (0, 0)
    # an agent updates only in the rounds it is in a conflict
    need_w, need_r = math.ceil(need_w / frac), math.ceil(need_r / frac)
    too_short = W < need_w or R < need_r
    dist_k = tv_distance(xk[:, None, :], profiles[None]) if len(sym) else np.zeros((K, 0))
    stationary = (
        window_range <= 2 * tol
        and drift <= tol / 2
        and state_drift <= tol / 2
        and (velocity is None or velocity <= tol)
        and not too_short
    )

    rep_eq: list[int | None] = []
    entered: list[int] = []
    for k in range(K):
        j = int(np.argmin(dist_k[k])) if len(sym) else None
        eq_k = None  # the equilibrium replicate k converged to
        if (
            j is not None
            and dist_k[k, j] <= tol
            and stationary
            and mix_regret(A, xk[k]) <= mix_regret(A, profiles[j]) + 2 * tol * span
        ):
            d_t = tv_distance(sm[:, k], profiles[j])
            e = _entered(d_t, tol)
            if e is not None:
                entered.append(e + smooth_w)
                eq_k = sym[j][0]
        rep_eq.append(eq_k)

    dist_all: list[float | None] = []
    lookup = {i: r for r, (i, _) in enumerate(sym)}
    d_mean = tv_distance(xbar[None], profiles) if len(sym) else np.zeros(0)
    for i in range(len(eqs)):
        dist_all.append(float(d_mean[lookup[i]]) if i in lookup else None)
    nearest_row = int(np.argmin(d_mean)) if len(sym) else None
    nearest = sym[nearest_row][0] if nearest_row is not None else None

    second_half = traj.actions[R // 2 :].mean(axis=(0, 1))
    regret_avg = mix_regret(A, second_half)
    regret_final = mix_regret(A, xbar)
    stable = tuple(i for i, e in enumerate(eqs) if e.symmetric and e.stability == "stable")

    evidence = []
    tv_pred = at_pred = None
    if prediction is not None:
        tv_pred, at_pred = _prediction_gap(prediction, xbar, tol)
    within = None
    equilibrium = None
    all_in = K > 0 and all(r is not None for r in rep_eq)
    reached = None
    if all_in:
        counts = np.bincount(np.array(rep_eq), minlength=len(eqs))
        reached = int(np.argmax(counts))
    # where a flat window is not a rest point of a 1/t-step learner's mean dynamics
    r = nearest_row
    shift = float(tv_distance(expected[r], profiles[r])) if r is not None else None
    # every replicate (not just their mean: replicates cycling out of phase average
    # to the centre) near the learner's expected point of some equilibrium
    near_expected = r is not None and bool(
        np.all(tv_distance(xk[:, None, :], expected[None]).min(axis=1) <= tol)
    )
    decreasing = velocity is not None
    # in a degenerate game a zero-regret mix off the listed extreme points may be an
    # equilibrium of a continuum: a rest point of every payoff-monotone dynamics
    approx_eq = bool(equilibria.degenerate) and all(
        mix_regret(A, xk[k]) <= tol * span for k in range(K)
    )

    # A trivial game (one method, or every method earning the same against each
    # opponent: all-zero payoffs) has every mix as an equilibrium, so wherever the
    # population is, it is at one: the answer needs no dynamics.
    trivial = m == 1 or bool(np.ptp(A, axis=0).max() <= 1e-9 * span)
    # A population sitting at an unstable or neutral rest point has not converged to it:
    # under the mean dynamics it is no attractor (zero-sum RPS: closed orbits around it).
    attractor = reached is not None and eqs[reached].stability not in ("unstable", "neutral")
    if trivial:
        verdict = "converged"
        if all_in:
            equilibrium = reached
        elif nearest_row is not None and float(d_mean[nearest_row]) <= tol:
            equilibrium = nearest
        stability = eqs[equilibrium].stability if equilibrium is not None else "neutral"
        consistent = True
        evidence.append(
            "the game has one method: its only mix is the equilibrium"
            if m == 1
            else "every method earns the same against each opponent, so every mix is an "
            "equilibrium (the whole simplex, a continuum of neutral rest points); the "
            f"final mix [{', '.join(f'{v:.3f}' for v in xbar)}] is one, regret "
            f"{regret_final:.3g}"
        )
    elif attractor and reached is not None:
        verdict = "converged"
        equilibrium = reached
        if np.count_nonzero(counts) > 1:
            split = ", ".join(f"{c} to equilibrium {i}" for i, c in enumerate(counts) if c)
            evidence.append(f"replicates split: {split}; reported the most common")
        evidence.append(
            f"every replicate within {tol:.3g} of equilibrium {reached} over the last "
            f"{W} rounds (TV distance of the mean mix {float(d_mean[lookup[reached]]):.3g}), "
            f"stationary, regret {regret_final:.3g}"
        )
        stability = eqs[reached].stability
        consistent = True
        evidence.append(f"analytic stability of equilibrium {equilibrium}: {stability}")
    elif stationary and not all_in and (not decreasing or near_expected or approx_eq):
        verdict = "converged-elsewhere"
        stability = eqs[nearest].stability if nearest is not None else None
        within = near_expected if r is not None else None
        if r is not None and shift is not None:  # shift is set with r
            evidence.append(
                f"stationary over the last {W} rounds (range {window_range:.3g}, drift "
                f"{drift:.3g}, state drift {state_drift:.3g}) but {float(d_mean[r]):.3g} (TV) "
                f"from the nearest equilibrium {nearest} (stability {stability})"
            )
            evidence.append(
                f"expected shift of this learner there: {shift if shift > 1e-12 else 0:.3g} (to "
                f"[{', '.join(f'{v:.3f}' for v in expected[r])}]); the point is "
                + ("within" if within else "outside")
                + " it"
            )
        consistent = bool(within) and stability != "unstable"
        if regret_final <= tol * span:
            evidence.append(
                f"the point is itself an approximate equilibrium (regret {regret_final:.3g})"
                + (
                    ": the game is degenerate, so it may lie on a continuum of equilibria "
                    "between the listed extreme points"
                    if equilibria.degenerate
                    else ""
                )
            )
        if not within and not (prediction is not None and at_pred):
            evidence.append(
                "a stable point not explained by exploration: constant-step learners "
                "compare noisy, stale estimates (see docs/verdicts.md)"
            )
    else:
        verdict = "not-converged"
        stability = eqs[nearest].stability if nearest is not None else None
        n_conv = sum(r_ is not None for r_ in rep_eq)
        if reached is not None:  # all replicates in, at a rest point that attracts nothing
            kind = eqs[reached].stability
            why = (
                "unstable"
                if kind == "unstable"
                else "neutral (closed orbits around it under the replicator dynamics)"
            )
            evidence.append(
                f"the mix sits within {tol:.3g} of equilibrium {reached}, which is "
                f"analytically {why}: a rest point (here the start, or not yet left), "
                "not an attractor"
            )
        elif n_conv:
            evidence.append(f"only {n_conv} of {K} replicates converged")
        if too_short:
            evidence.append(
                f"too short to judge this learner: a flat window must span {need_w} rounds "
                f"(has {W}) and the run {need_r} rounds (has {R}) for its estimates to settle"
            )
        if stationary and decreasing and not all_in:
            evidence.append(
                "flat only because the step size falls like 1/t: the point is no rest point "
                f"of the learner's mean dynamics (nearest equilibrium {nearest} at "
                f"{float(d_mean[r]):.3g} TV)"
            )
        evidence.append(
            f"over the last {W} rounds: range of the smoothed mix {window_range:.3g} "
            f"(limit {2 * tol:.3g}), drift {drift:.3g} and learner-state drift "
            f"{state_drift:.3g} (limit {tol / 2:.3g})"
            + (
                ""
                if velocity is None
                else f", mean-dynamics velocity {velocity:.3g} (limit {tol:.3g})"
            )
        )
        evidence.append(
            f"regret of the final mix {regret_final:.3g}, of the mix averaged over the "
            f"second half {regret_avg:.3g}"
        )
        consistent = not stable
        evidence.append(
            "no equilibrium is analytically stable: non-convergence expected"
            if not stable
            else f"equilibria {list(stable)} are analytically stable: more rounds or a "
            "smaller step may be needed"
        )

    if prediction is not None:
        near_p = profiles[nearest_row] if nearest_row is not None else None
        if trivial and prediction.mix is not None:
            near_p = np.asarray(prediction.mix)  # every mix, the predicted one too, is one
        evidence.insert(
            0, _prediction_text(prediction, xbar, tuple(traj.methods), near_p, tol, verdict)
        )

    ent = sorted(entered)
    return ConvergenceResult(
        verdict=verdict,
        equilibrium=equilibrium,
        nearest_equilibrium=nearest,
        methods=tuple(traj.methods),
        game={"name": game.name, "A": A.tolist()},
        learner=str(info.get("learner", getattr(learner, "name", ""))),
        params=dict(info.get("params", getattr(learner, "params", {}))),
        seed=seed if seed is not None else info.get("seed"),
        agents=agents,
        rounds=R,
        replicates=K,
        conflict_fraction=frac,
        tolerance=tol,
        window=W,
        final_mix=tuple(float(v) for v in xbar),
        final_mix_ci_low=tuple(float(v) for v in xbar - half),
        final_mix_ci_high=tuple(float(v) for v in xbar + half),
        final_greedy=tuple(float(v) for v in traj.greedy[-W:].mean(axis=(0, 1))),
        distances=tuple(dist_all),
        expected_points=tuple(tuple(float(v) for v in e) for e in expected),
        expected_shifts=tuple(
            float(tv_distance(e, p)) for e, p in zip(expected, profiles, strict=True)
        ),
        within_expected_shift=within,
        regret=regret_final,
        regret_time_average=regret_avg,
        window_range=window_range,
        drift=drift,
        state_drift=state_drift,
        velocity=velocity,
        entered_round=int(np.median(ent)) if ent and verdict == "converged" else None,
        entered_round_range=(int(ent[0]), int(ent[-1])) if ent and verdict == "converged" else None,
        replicate_equilibria=tuple(rep_eq),
        stability=stability,
        stable_equilibria=stable,
        consistent=bool(consistent),
        evidence=tuple(evidence),
        predicted=None if prediction is None else prediction.to_dict(),
        tv_to_predicted=tv_pred,
        at_predicted=at_pred,
    )


def check(
    game: MatrixGame,
    learner,
    *,
    agents: int,
    rounds: int,
    replicates: int = 1,
    seed=None,
    tol: float | None = None,
    window: int | None = None,
    equilibria=None,
    predict_rest_point: bool = True,
    prediction: Prediction | None = None,
    **simulate_kw,
):
    """Simulate and judge: returns ``(ConvergenceResult, Trajectory, EquilibriumSet)``.

    ``simulate_kw`` go to :func:`lctgames.matching.simulate` (``conflict_fraction``,
    ``rewards``, ``init_mix``, ``progress``, ``reward_rule``).  With a team or aligned
    ``reward_rule`` the run is judged against the game the learners optimise
    (:meth:`lctgames.team.RewardRule.learned_game`; ``equilibria`` are its).  With
    ``predict_rest_point`` (default) the learner's landing point is predicted by
    :func:`lctgames.restpoints.predict` (with the run's reward model and rule, initial
    mix and seed) and compared in the verdict; pass a ready ``prediction`` to reuse one.
    """
    from lctgames.equilibria import nash_equilibria
    from lctgames.team import RewardRule

    judged = RewardRule.coerce(simulate_kw.get("reward_rule")).learned_game(game)
    if equilibria is None:
        equilibria = nash_equilibria(judged)
    profiles = [e.p for e in equilibria.equilibria if e.symmetric]
    traj = simulate(
        game,
        learner,
        agents=agents,
        rounds=rounds,
        replicates=replicates,
        seed=seed,
        equilibria=np.array(profiles).reshape(-1, game.shape[0]),
        **simulate_kw,
    )
    # the verdict and the prediction use the integer seed the run recorded (traj.info),
    # never a Generator that the simulation has already advanced
    if prediction is None and predict_rest_point:
        prediction = predict(
            game,
            learner,
            rewards=simulate_kw.get("rewards"),
            init_mix=simulate_kw.get("init_mix"),
            seed=traj.info.get("seed", seed),
            reward_rule=simulate_kw.get("reward_rule"),
        )
    res = convergence_verdict(
        traj,
        judged,
        equilibria,
        learner=learner,
        tol=tol,
        window=window,
        prediction=prediction,
    )
    return res, traj, equilibria
