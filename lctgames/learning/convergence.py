"""Convergence verdicts for population-learning runs.

From the replicate trajectories of :func:`lctgames.learning.matching.simulate`, decide with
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

With a prediction (:func:`lctgames.learning.restpoints.predict`, made by :func:`check`), the
verdict also reports where the learner itself is predicted to land (the fixed point of
its frozen-mix response for constant-step Q-learning, the logit QRE, the perturbed
best-response equilibrium or the replicator rest point) and explains the gap between
that point and the equilibrium (docs/pipeline.md §5).

Flatness alone is never taken for convergence: fictitious play on an unstable
rock–paper–scissors sits for hundreds of rounds on a pure, non-equilibrium profile
while its beliefs drift (docs/verdicts.md), which the state drift and the equilibrium
conditions expose.  Each verdict is related to the analytic stability of the
equilibria (:attr:`lctgames.equilibria.nash.Equilibrium.stability`).

References
----------
Hopkins (1999), "Learning, matching, and aggregation"; docs/verdicts.md (reading a verdict).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from lctgames.core.numeric import tv_distance
from lctgames.equilibria.nash import nash_equilibria
from lctgames.games.matrix import MatrixGame
from lctgames.learning.convergence_evidence import (
    SAME_POINT,
    WindowEvidence,
    default_tolerance,
    discrimination,
    expected_point,
    mix_regret,
    window_evidence,
)
from lctgames.learning.matching import Trajectory, simulate
from lctgames.learning.restpoints import Prediction, predict, settling_rounds
from lctgames.team import RewardRule

__all__ = [
    "VERDICTS",
    "ConvergenceResult",
    "default_tolerance",
    "settling_rounds",
    "expected_point",
    "mix_regret",
    "power_text",
    "reference_points",
    "verdict_power",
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
        the reached point (see :mod:`lctgames.learning.convergence_evidence`); must
        be <= ``tolerance``.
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
        The learner's predicted landing point (:class:`lctgames.learning.restpoints.Prediction`
        as a dict: ``mix``, ``method``, ``ci``, the candidate rest points, how it was
        computed); None when no prediction was made.
    tv_to_predicted : float or None
        TV distance between the final mix and the predicted landing point.
    at_predicted : bool or None
        Is the final mix within ``tolerance`` plus the prediction's interval of it.
    power : dict or None
        Can the tolerance tell the verdict's reference points apart (the symmetric
        equilibria and the predicted landing point)?
        :func:`lctgames.learning.convergence_evidence.discrimination`'s ``tolerance``,
        ``min_separation``, ``between`` and ``discriminates``, and ``agents_needed``:
        with the default tolerance, the agents whose tolerance ``1/√n`` would resolve the
        closest pair (None when it resolves them, with ``--tv-tol``, or below the 0.02 floor).
    discriminates : bool
        ``power["discriminates"]``: False when a final mix at one reference point would
        also be within the band of another (the verdict cannot tell which).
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
    power: dict | None = None
    discriminates: bool = True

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
        lines = [head]
        if not self.discriminates and self.power is not None:
            lines.append("WARNING: " + power_text(self.power))
        lines += [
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


def power_text(power: dict) -> str:
    """The warning of a verdict that cannot tell its reference points apart."""
    a, b = power["between"]
    d, tol = power["min_separation"], power["tolerance"]
    text = (
        f"this verdict cannot tell {a} from {b}: they are {d:.3g} apart (TV), within its "
        f"tolerance {tol:.3g}, so a mix at one is also within the band of the other"
    )
    n = power.get("agents_needed")
    if n is not None:
        return text + f"; about {n} agents (tolerance 1/√N) or --tv-tol below {d:.3g} resolve them"
    return text + f"; a --tv-tol below {d:.3g} resolves them"


def reference_points(equilibria, prediction: Prediction | None) -> list:
    """The points a verdict tells apart, as ``(label, mix, radius)`` for
    :func:`~lctgames.learning.convergence_evidence.discrimination`: every symmetric
    equilibrium (``equilibria``: an EquilibriumSet or its list) and the predicted landing
    point, whose radius is its interval's half-width (TV)."""
    eqs = getattr(equilibria, "equilibria", equilibria)
    points = [(f"equilibrium {i}", e.p, SAME_POINT) for i, e in enumerate(eqs) if e.symmetric]
    if prediction is not None and prediction.mix is not None:
        hw = prediction.halfwidth
        points.append(("the predicted landing point", prediction.mix, 0.5 * sum(hw or (0.0,))))
    return points


def verdict_power(w: WindowEvidence, prediction: Prediction | None, default_tol: bool) -> dict:
    """:func:`discrimination` of the verdict's :func:`reference_points` at its
    tolerance, with the agents a default tolerance would need."""
    power = discrimination(reference_points(w.eqs, prediction), w.tol)
    d = power["min_separation"]
    power["agents_needed"] = None
    if default_tol and not power["discriminates"] and d > default_tolerance(10**12):
        need = int(1.0 / d**2) + 1  # agents in conflict with 1/sqrt(n) < d
        agents = max(2, math.ceil(need / w.frac))
        while 2 * int(w.frac * agents // 2) < need:
            agents += 1
        power["agents_needed"] = agents
    return power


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


@dataclass(frozen=True)
class _Standing:
    """Where the window stands against the equilibria and the learner's expected points
    (phase 2 of :func:`convergence_verdict`)."""

    rep_eq: list[int | None]  # per replicate: the equilibrium it converged to
    entered: list[int]  # rounds at which converged replicates entered their band
    dist_all: list[float | None]  # TV of the mean mix to each equilibrium
    lookup: dict[int, int]  # equilibrium index -> row of w.profiles
    d_mean: np.ndarray  # TV of the mean mix to each symmetric profile
    nearest_row: int | None
    nearest: int | None
    regret_avg: float
    regret_final: float
    stable: tuple[int, ...]
    all_in: bool
    reached: int | None
    counts: np.ndarray | None  # replicates per equilibrium (when all are in)
    shift: float | None
    near_expected: bool
    decreasing: bool
    approx_eq: bool
    trivial: bool
    attractor: bool


def _standing(traj: Trajectory, w: WindowEvidence, equilibria) -> _Standing:
    """Classify each replicate and the mean mix against the symmetric equilibria and the
    learner's expected points; regrets; is the game trivial; is the point reached an
    attractor."""
    A, K, m, tol, span, sym, profiles, xk = w.A, w.K, w.m, w.tol, w.span, w.sym, w.profiles, w.xk
    dist_k = tv_distance(xk[:, None, :], profiles[None]) if len(sym) else np.zeros((K, 0))
    rep_eq: list[int | None] = []
    entered: list[int] = []
    for k in range(K):
        j = int(np.argmin(dist_k[k])) if len(sym) else None
        eq_k = None  # the equilibrium replicate k converged to
        if (
            j is not None
            and dist_k[k, j] <= tol
            and w.stationary
            and mix_regret(A, xk[k]) <= mix_regret(A, profiles[j]) + 2 * tol * span
        ):
            d_t = tv_distance(w.sm[:, k], profiles[j])
            e = _entered(d_t, tol)
            if e is not None:
                entered.append(e + w.smooth_w)
                eq_k = sym[j][0]
        rep_eq.append(eq_k)

    dist_all: list[float | None] = []
    lookup = {i: r for r, (i, _) in enumerate(sym)}
    d_mean = tv_distance(w.xbar[None], profiles) if len(sym) else np.zeros(0)
    for i in range(len(w.eqs)):
        dist_all.append(float(d_mean[lookup[i]]) if i in lookup else None)
    nearest_row = int(np.argmin(d_mean)) if len(sym) else None
    nearest = sym[nearest_row][0] if nearest_row is not None else None

    second_half = traj.actions[w.R // 2 :].mean(axis=(0, 1))
    regret_avg = mix_regret(A, second_half)
    regret_final = mix_regret(A, w.xbar)
    stable = tuple(i for i, e in enumerate(w.eqs) if e.symmetric and e.stability == "stable")

    all_in = K > 0 and all(r is not None for r in rep_eq)
    reached = None
    counts = None
    if all_in:
        counts = np.bincount(np.array(rep_eq), minlength=len(w.eqs))
        reached = int(np.argmax(counts))
    # where a flat window is not a rest point of a 1/t-step learner's mean dynamics
    r = nearest_row
    shift = float(tv_distance(w.expected[r], profiles[r])) if r is not None else None
    # every replicate (not just their mean: replicates cycling out of phase average
    # to the centre) near the learner's expected point of some equilibrium
    near_expected = r is not None and bool(
        np.all(tv_distance(xk[:, None, :], w.expected[None]).min(axis=1) <= tol)
    )
    decreasing = w.velocity is not None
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
    attractor = reached is not None and w.eqs[reached].stability not in ("unstable", "neutral")
    return _Standing(
        rep_eq=rep_eq,
        entered=entered,
        dist_all=dist_all,
        lookup=lookup,
        d_mean=d_mean,
        nearest_row=nearest_row,
        nearest=nearest,
        regret_avg=regret_avg,
        regret_final=regret_final,
        stable=stable,
        all_in=all_in,
        reached=reached,
        counts=counts,
        shift=shift,
        near_expected=near_expected,
        decreasing=decreasing,
        approx_eq=approx_eq,
        trivial=trivial,
        attractor=attractor,
    )


@dataclass
class _Judgement:
    """The verdict of one branch (phase 3 of :func:`convergence_verdict`)."""

    verdict: str
    stability: str | None
    consistent: bool
    equilibrium: int | None = None
    within: bool | None = None
    evidence: list[str] = field(default_factory=list)


def _judge_trivial(w: WindowEvidence, s: _Standing) -> _Judgement:
    """A trivial game: every mix is an equilibrium, so the run converged."""
    equilibrium = None
    if s.all_in:
        equilibrium = s.reached
    elif s.nearest_row is not None and float(s.d_mean[s.nearest_row]) <= w.tol:
        equilibrium = s.nearest
    stability = w.eqs[equilibrium].stability if equilibrium is not None else "neutral"
    text = (
        "the game has one method: its only mix is the equilibrium"
        if w.m == 1
        else "every method earns the same against each opponent, so every mix is an "
        "equilibrium (the whole simplex, a continuum of neutral rest points); the "
        f"final mix [{', '.join(f'{v:.3f}' for v in w.xbar)}] is one, regret "
        f"{s.regret_final:.3g}"
    )
    return _Judgement("converged", stability, True, equilibrium=equilibrium, evidence=[text])


def _judge_converged(w: WindowEvidence, s: _Standing, reached: int) -> _Judgement:
    """Every replicate at an attracting equilibrium (``reached``, the most common one)."""
    evidence = []
    if s.counts is not None and np.count_nonzero(s.counts) > 1:
        split = ", ".join(f"{c} to equilibrium {i}" for i, c in enumerate(s.counts) if c)
        evidence.append(f"replicates split: {split}; reported the most common")
    evidence.append(
        f"every replicate within {w.tol:.3g} of equilibrium {reached} over the last "
        f"{w.W} rounds (TV distance of the mean mix {float(s.d_mean[s.lookup[reached]]):.3g}), "
        f"stationary, regret {s.regret_final:.3g}"
    )
    stability = w.eqs[reached].stability
    evidence.append(f"analytic stability of equilibrium {reached}: {stability}")
    return _Judgement("converged", stability, True, equilibrium=reached, evidence=evidence)


def _judge_elsewhere(
    w: WindowEvidence, s: _Standing, equilibria, prediction: Prediction | None, at_pred: bool | None
) -> _Judgement:
    """Stationary off every equilibrium: within the learner's expected shift or not."""
    tol, r, nearest, shift = w.tol, s.nearest_row, s.nearest, s.shift
    evidence = []
    stability = w.eqs[nearest].stability if nearest is not None else None
    within = s.near_expected if r is not None else None
    if r is not None and shift is not None:  # shift is set with r
        evidence.append(
            f"stationary over the last {w.W} rounds (range {w.window_range:.3g}, drift "
            f"{w.drift:.3g}, state drift {w.state_drift:.3g}) but {float(s.d_mean[r]):.3g} (TV) "
            f"from the nearest equilibrium {nearest} (stability {stability})"
        )
        evidence.append(
            f"expected shift of this learner there: {shift if shift > 1e-12 else 0:.3g} (to "
            f"[{', '.join(f'{v:.3f}' for v in w.expected[r])}]); the point is "
            + ("within" if within else "outside")
            + " it"
        )
    consistent = bool(within) and stability != "unstable"
    if s.regret_final <= tol * w.span:
        evidence.append(
            f"the point is itself an approximate equilibrium (regret {s.regret_final:.3g})"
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
    return _Judgement(
        "converged-elsewhere", stability, consistent, within=within, evidence=evidence
    )


def _judge_not_converged(w: WindowEvidence, s: _Standing) -> _Judgement:
    """Cycling, drifting, too short, or resting at a point that attracts nothing."""
    tol, W, nearest, reached = w.tol, w.W, s.nearest, s.reached
    evidence = []
    stability = w.eqs[nearest].stability if nearest is not None else None
    n_conv = sum(r_ is not None for r_ in s.rep_eq)
    if reached is not None:  # all replicates in, at a rest point that attracts nothing
        kind = w.eqs[reached].stability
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
        evidence.append(f"only {n_conv} of {w.K} replicates converged")
    if w.too_short:
        evidence.append(
            f"too short to judge this learner: a flat window must span {w.need_w} rounds "
            f"(has {W}) and the run {w.need_r} rounds (has {w.R}) for its estimates to settle"
        )
    if w.stationary and s.decreasing and not s.all_in:
        evidence.append(
            "flat only because the step size falls like 1/t: the point is no rest point "
            f"of the learner's mean dynamics (nearest equilibrium {nearest} at "
            f"{float(s.d_mean[s.nearest_row]):.3g} TV)"
        )
    evidence.append(
        f"over the last {W} rounds: range of the smoothed mix {w.window_range:.3g} "
        f"(limit {2 * tol:.3g}), drift {w.drift:.3g} and learner-state drift "
        f"{w.state_drift:.3g} (limit {tol / 2:.3g})"
        + (
            ""
            if w.velocity is None
            else f", mean-dynamics velocity {w.velocity:.3g} (limit {tol:.3g})"
        )
    )
    evidence.append(
        f"regret of the final mix {s.regret_final:.3g}, of the mix averaged over the "
        f"second half {s.regret_avg:.3g}"
    )
    consistent = not s.stable
    evidence.append(
        "no equilibrium is analytically stable: non-convergence expected"
        if not s.stable
        else f"equilibria {list(s.stable)} are analytically stable: more rounds or a "
        "smaller step may be needed"
    )
    return _Judgement("not-converged", stability, consistent, evidence=evidence)


def _result(
    traj: Trajectory,
    game: MatrixGame,
    w: WindowEvidence,
    s: _Standing,
    j: _Judgement,
    seed,
    prediction: Prediction | None,
    tv_pred: float | None,
    at_pred: bool | None,
    power: dict,
) -> ConvergenceResult:
    """Assemble the :class:`ConvergenceResult` (phase 4 of :func:`convergence_verdict`)."""
    ent = sorted(s.entered)
    converged = bool(ent) and j.verdict == "converged"
    learner, info, xbar, W = w.learner, w.info, w.xbar, w.W
    return ConvergenceResult(
        verdict=j.verdict,
        equilibrium=j.equilibrium,
        nearest_equilibrium=s.nearest,
        methods=tuple(traj.methods),
        game={"name": game.name, "A": w.A.tolist()},
        learner=str(info.get("learner", getattr(learner, "name", ""))),
        params=dict(info.get("params", getattr(learner, "params", {}))),
        seed=seed if seed is not None else info.get("seed"),
        agents=w.agents,
        rounds=w.R,
        replicates=w.K,
        conflict_fraction=w.frac,
        tolerance=w.tol,
        window=W,
        final_mix=tuple(float(v) for v in xbar),
        final_mix_ci_low=tuple(float(v) for v in xbar - w.half),
        final_mix_ci_high=tuple(float(v) for v in xbar + w.half),
        final_greedy=tuple(float(v) for v in traj.greedy[-W:].mean(axis=(0, 1))),
        distances=tuple(s.dist_all),
        expected_points=tuple(tuple(float(v) for v in e) for e in w.expected),
        expected_shifts=tuple(
            float(tv_distance(e, p)) for e, p in zip(w.expected, w.profiles, strict=True)
        ),
        within_expected_shift=j.within,
        regret=s.regret_final,
        regret_time_average=s.regret_avg,
        window_range=w.window_range,
        drift=w.drift,
        state_drift=w.state_drift,
        velocity=w.velocity,
        entered_round=int(np.median(ent)) if converged else None,
        entered_round_range=(int(ent[0]), int(ent[-1])) if converged else None,
        replicate_equilibria=tuple(s.rep_eq),
        stability=j.stability,
        stable_equilibria=s.stable,
        consistent=bool(j.consistent),
        evidence=tuple(j.evidence),
        predicted=None if prediction is None else prediction.to_dict(),
        tv_to_predicted=tv_pred,
        at_predicted=at_pred,
        power=power,
        discriminates=bool(power["discriminates"]),
    )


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
        A run of :func:`lctgames.learning.matching.simulate` (any number of replicates).
    game : MatrixGame
        The symmetric game that was played.
    equilibria : EquilibriumSet, optional
        Default: :func:`lctgames.equilibria.nash.nash_equilibria` of ``game``.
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
        The learner's predicted landing point (:func:`lctgames.learning.restpoints.predict`):
        compared with the final mix, and the gap between prediction and equilibrium
        explained in the evidence.

    Returns
    -------
    ConvergenceResult
    """
    if equilibria is None:
        equilibria = nash_equilibria(game)
    w = window_evidence(traj, game, equilibria, learner, tol, window)
    s = _standing(traj, w, equilibria)
    tv_pred = at_pred = None
    if prediction is not None:
        tv_pred, at_pred = _prediction_gap(prediction, w.xbar, w.tol)

    if s.trivial:
        j = _judge_trivial(w, s)
    elif s.attractor and s.reached is not None:
        j = _judge_converged(w, s, s.reached)
    elif w.stationary and not s.all_in and (not s.decreasing or s.near_expected or s.approx_eq):
        j = _judge_elsewhere(w, s, equilibria, prediction, at_pred)
    else:
        j = _judge_not_converged(w, s)

    if prediction is not None:
        near_p = w.profiles[s.nearest_row] if s.nearest_row is not None else None
        if s.trivial and prediction.mix is not None:
            near_p = np.asarray(prediction.mix)  # every mix, the predicted one too, is one
        j.evidence.insert(
            0, _prediction_text(prediction, w.xbar, tuple(traj.methods), near_p, w.tol, j.verdict)
        )
    power = verdict_power(w, prediction, tol is None)
    return _result(traj, game, w, s, j, seed, prediction, tv_pred, at_pred, power)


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

    ``simulate_kw`` go to :func:`lctgames.learning.matching.simulate` (``conflict_fraction``,
    ``rewards``, ``init_mix``, ``progress``, ``reward_rule``).  With a team or aligned
    ``reward_rule`` the run is judged against the game the learners optimise
    (:meth:`lctgames.team.RewardRule.learned_game`; ``equilibria`` are its).  With
    ``predict_rest_point`` (default) the learner's landing point is predicted by
    :func:`lctgames.learning.restpoints.predict` (with the run's reward model and rule, initial
    mix and seed) and compared in the verdict; pass a ready ``prediction`` to reuse one.
    """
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
