"""Rest points of constant-step Q-learning: the fixed points of its frozen-mix response.

:func:`q_rest_points` solves ``x = F(x)`` for the response ``F`` estimated by
:func:`lctgames.learning.restpoints.frozen.frozen_mix_response`: piecewise-linear roots on a grid of
the simplex (:mod:`lctgames.learning.restpoints.simplex`), then quasi-Newton steps with common
random numbers on a stencil for the slope, with a confidence interval from independent
batches.  Thesis Algorithm 1 (ε-greedy or Boltzmann choice).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lctgames.core.numeric import t_half_width, tv_distance
from lctgames.core.validation import generator
from lctgames.games.matrix import MatrixGame
from lctgames.learning.restpoints.best_response import perturbed_br_equilibria
from lctgames.learning.restpoints.common import (
    Prediction,
    RestPoint,
    classify_growth,
    method_names,
    nearest_candidate,
    order_points,
    payoff_matrix,
    start_mix,
)
from lctgames.learning.restpoints.frozen import frozen_mix_response, settling_rounds
from lctgames.learning.restpoints.logit import logit_qre
from lctgames.learning.restpoints.simplex import (
    affine_fit,
    capped_newton_step,
    clip_to_simplex,
    grid_resolution,
    kuhn_simplices,
    pl_flow,
    pl_roots,
    simplex_grid,
    stencil,
    to_mix,
)
from lctgames.team import RewardRule


def q_rest_points(
    A,
    learner,
    *,
    rewards=None,
    start=None,
    seed=None,
    learners: int | None = None,
    batches: int = 8,
    grid_learners: int | None = None,
    grid: int | None = None,
    seeds=None,
    reward_rule=None,
    progress=None,
) -> Prediction:
    """Rest points of a constant-step learner (thesis Algorithm 1 Q-learning, ε-greedy or
    Boltzmann): the fixed points of its frozen-mix response ``x = F(x)``, with 95%
    intervals, their stability, and the predicted landing point from ``start``.

    1. ``F`` is estimated (:func:`frozen_mix_response`) on a grid of the simplex (for up
       to 4 methods) and every zero of the piecewise-linear interpolant of
       ``G = F(x) - x`` on its Freudenthal triangulation is a seed; with more methods
       the seeds are the small-step limit points (``seeds``, the start and the centre).
    2. Per seed, an affine fit of ``G`` on a stencil of ``M + 1`` nearby mixes
       evaluated with common random numbers (so the fitted slope is not swamped by
       noise) starts quasi-Newton iterations (Broyden's update; the secant method for
       two methods), each measuring ``G`` at the new estimate with ``batches``
       independent batches of ``learners`` learners that continue from the previous
       estimate, until the step is within the root's 95% interval (see
       :func:`_refine`).  All seeds are simulated in one array.
    3. Each batch's Newton root (with the pooled slope) gives the 95% t-interval over
       batches; the eigenvalues of the slope give the stability under
       ``dx/dt = F(x) - x``.  Roots closer than their intervals are merged.

    The landing point is the stable root that ``dx/dt = F(x) - x`` on the interpolated
    grid values reaches from ``start`` (the nearest stable root without a grid).

    ``dx/dt = F(x) - x`` assumes the learners respond at once to a change of the mix;
    they respond with a lag of about a settling run, and a lag can destabilise an
    oscillating system: on rock-paper-scissors with a loss larger than the win, ε-greedy
    Q-learning (ρ = 0.1) keeps cycling around a centre that is stable in this sense.
    The verdict of :func:`lctgames.learning.convergence.check` decides convergence from the run.

    Parameters
    ----------
    A : array_like (M, M) or symmetric MatrixGame
    learner : QLearner (or any constant-step learner of :mod:`lctgames.learning.learners`)
    rewards : reward model, optional
        As in :func:`lctgames.learning.matching.simulate` (noise and resampled EI change ``F``).
    start : array_like (M,), optional
        The population's starting mix (default uniform, where random initial Q values
        start it).
    seed : int, Generator or None
    learners, batches : int
        Learners per batch (default: 80,000 / the settling run, within 64..400) and
        independent batches of the final estimate.
    grid_learners : int
        Learners per grid point (default: 40,000 / the settling run, within 64..200).
    grid : int, optional
        Grid resolution (default 8 for 2 methods, 6 for 3, 4 for 4, none above).
    seeds : sequence of mixes, optional
        Extra starting points for the quasi-Newton iterations.
    reward_rule : RewardRule or str, optional
        A static learning reward (:class:`lctgames.team.RewardRule`): the frozen-mix
        learners get it (see :func:`frozen_mix_response`).
    progress : callable(done, total), optional
        :data:`lctgames.core.progress.ProgressCallback`, one step per simulated stage.

    Returns
    -------
    Prediction
        ``method="frozen-mix-fixed-point"``.
    """
    A_in, A = A, payoff_matrix(A)
    m = A.shape[0]
    names = method_names(A_in, m)
    local = A_in if isinstance(A_in, MatrixGame) else MatrixGame.symmetric(A)
    rule = RewardRule.coerce(reward_rule)
    learned_A = np.asarray(rule.learned_game(local).A, dtype=float)
    x_start = start_mix(start, m)
    rng = generator(seed)
    tick = _Ticks(progress, 2 + _MAX_ITER)
    settings = _q_settings(learner, m, learners, batches, grid_learners, grid)
    if m == 1:
        pt = RestPoint((1.0,), "frozen-mix", "stable", None, 0.0, ((1.0, 1.0),))
        tick(tick.steps)
        return _q_prediction((pt,), 0, learner, x_start, seed, settings, learned_A, names)
    kw = {"rewards": rewards, "reward_rule": rule}
    search = _seed_search(local, learner, learned_A, x_start, seeds, settings, rng, kw)
    tick()
    roots = _refine(
        local, learner, search.seeds, search.spacing, settings["settling_run"],
        settings["batches"], settings["learners"], rng, kw, tick,
    )  # fmt: skip
    cands = _merge_roots(roots)
    idx = _landing(cands, x_start, search)
    tick(tick.steps)
    return _q_prediction(cands, idx, learner, x_start, seed, settings, learned_A, names)


class _Ticks:
    """``progress(done, steps)`` after each stage (at most ``steps``); ``progress(0, steps)``
    at once."""

    def __init__(self, progress, steps: int):
        self.progress, self.steps, self.done = progress, steps, 0
        if progress is not None:
            progress(0, steps)

    def __call__(self, n: int = 1) -> None:
        self.done = min(self.done + n, self.steps)
        if self.progress is not None:
            self.progress(self.done, self.steps)


def _q_settings(learner, m: int, learners, batches, grid_learners, grid) -> dict:
    """The sizes of a run: learners per batch and per grid point, batches, grid resolution
    and the settling run (recorded in :attr:`Prediction.settings`)."""
    run = max(100, settling_rounds(learner, m)[1])
    # a learner's choices persist for about a settling run, so the precision depends on
    # the number of learners more than on the rounds: fewer learners for slow learners
    # keep the cost near 10^7 learner-rounds per root
    if learners is None:
        learners = int(np.clip(80_000 // run, 64, 400))
    if grid_learners is None:
        grid_learners = int(np.clip(40_000 // run, 64, 200))
    return {
        "learners": int(learners),
        "batches": int(batches),
        "grid": grid_resolution(m) if grid is None else int(grid),
        "grid_learners": int(grid_learners),
        "settling_run": run,
    }


class _Search(NamedTuple):
    """Phase 1 of :func:`q_rest_points`: the seeds of the refinement, their spacing, and
    the grid values of ``G = F(x) - x`` (None without a grid) for the landing flow."""

    seeds: list
    spacing: float
    G: np.ndarray | None
    grid_index: dict | None
    k: int | None


def _seed_search(local, learner, learned_A, x_start, seeds, settings, rng, kw) -> _Search:
    """Seeds of the quasi-Newton refinement: the piecewise-linear roots of ``G`` estimated
    on a grid (up to 4 methods), or the small-step limit's stable points, the start and
    the centre (more methods); with the extra ``seeds``, deduplicated."""
    m = local.shape[0]
    k, run = settings["grid"], settings["settling_run"]
    cand = [np.asarray(s, dtype=float) for s in (seeds or ())]
    Gg = index = None
    if k:
        pts, index = simplex_grid(m, k)
        fr = frozen_mix_response(
            local, learner, pts, learners=settings["grid_learners"], rounds=run, burn=3 * run,
            seed=rng, **kw,
        )  # fmt: skip
        Gg = fr.response - pts
        cand += pl_roots(pts, Gg, kuhn_simplices(m, k, index))
        spacing = 1.0 / k
    else:
        # too many methods for a grid: start from the small-step limit's stable points
        cand += [x_start, np.full(m, 1.0 / m)]
        cand += [np.array(c.mix) for c in _q_limit(learned_A, learner) if c.stability == "stable"]
        spacing = 0.2
    uniq: list[np.ndarray] = []
    for c in (clip_to_simplex(c) for c in cand):
        if not any(np.max(np.abs(c - u)) < spacing / 4 for u in uniq):
            uniq.append(c)
    return _Search(uniq, spacing, Gg, index, k)


def _merge_roots(roots: list[RestPoint]) -> tuple[RestPoint, ...]:
    """Roots closer than three of their interval half-widths (or 0.01) merged, the one
    with the smaller residual kept; in :func:`order_points` order."""

    def half_width(p: RestPoint) -> float:
        assert p.ci is not None  # _refine gives every root its interval
        return max(hi - lo for lo, hi in p.ci) / 2

    merged: list[RestPoint] = []
    for r in sorted(roots, key=lambda r: r.residual):
        hw = half_width(r)
        if not any(
            float(tv_distance(np.array(r.mix), np.array(o.mix)))
            <= max(3 * hw, 3 * half_width(o), 0.01)
            for o in merged
        ):
            merged.append(r)
    return order_points(merged)


def _landing(cands, x_start, search: _Search) -> int | None:
    """Index of the stable root ``dx/dt = G(x)`` on the interpolated grid values reaches
    from the start (the stable root nearest the start without a grid), or None."""
    if search.G is not None:
        end = pl_flow(x_start, search.G, search.grid_index, search.k)
        return nearest_candidate(cands, end, 2.0 * search.spacing)
    return nearest_candidate(cands, x_start, 2.0)


_MAX_ITER = 6


def _refine(A, learner, seeds, spacing, run, B, n_b, rng, kw, tick) -> list[RestPoint]:
    """The root of ``G = F - x`` near each seed, with its 95% interval (all seeds are
    simulated together, in one array).

    1. Fresh, independent learners (``B`` batches of ``n_b``, burned in for three
       settling runs) on the stencil ``x, (1 - h) x + h e_j`` with common random
       numbers: an affine fit gives the slope ``J`` of ``G`` at the seed.
    2. Quasi-Newton iterations: the learners continue at the new estimate for three runs
       of burn-in and two of measurement, ``G`` is measured there per batch, the slope
       is updated from the last step (Broyden's rank-one update: the secant method for
       two methods; ``F`` can be steep and strongly curved, like a smoothed step, where
       a fixed slope overshoots) and a capped Newton step taken (halved when it reverses
       the previous step), until the step is
       within three times the 95% interval of the root (from there the step's own
       noise, not its linearisation, dominates the error; iterating on would chase
       the noise).  Each batch's root (Newton step from its own
       ``G`` with the pooled slope) gives the t-interval; the eigenvalues of the slope
       the stability.  A root whose steps did not settle is flagged in its note, with
       its interval widened by the last step.
    """
    m, d = A.shape[0], A.shape[0] - 1
    max_iter = _MAX_ITER
    S = len(seeds)
    Y = np.vstack([stencil(x, 0.5 * spacing) for x in seeds])  # (S * (M + 1), M)
    fr = frozen_mix_response(
        A, learner, Y, learners=n_b, batches=B, rounds=run, burn=3 * run, seed=rng,
        keep_state=True, **kw,
    )  # fmt: skip
    G = (fr.response - Y).reshape(S, m + 1, m)
    Ys = Y.reshape(S, m + 1, m)
    fits = [affine_fit(Ys[i], G[i]) for i in range(S)]
    J = [f[1] for f in fits]
    g_prev = [f[0] for f in fits]
    x_prev = [np.asarray(x, dtype=float) for x in seeds]
    X = np.array(
        [
            clip_to_simplex(to_mix(x, capped_newton_step(g, j, 2 * spacing)))
            for x, g, j in zip(x_prev, g_prev, J, strict=True)
        ]
    )
    near = [i * (m + 1) + int(np.argmin(np.abs(Ys[i] - X[i]).sum(axis=1))) for i in range(S)]
    assert fr.state is not None  # kept (keep_state=True)
    state = fr.state[near]
    tick()
    c_prev = [np.zeros(d) for _ in range(S)]
    result: list[RestPoint | None] = [None] * S
    active = list(range(S))
    for it in range(max_iter):
        fr = frozen_mix_response(
            A, learner, X[active], learners=n_b, batches=B, rounds=2 * run, burn=3 * run,
            seed=rng, state=state, keep_state=True, **kw,
        )  # fmt: skip
        still = []
        for row, i in enumerate(active):
            x = X[i]
            g = fr.response[row, :d] - x[:d]
            dx = x[:d] - x_prev[i][:d]
            # Broyden update of the slope from the secant of the last step, unless the
            # change of G the step made does not stand out of the noise: a secant of noise
            # can flip the slope's sign (and the slope's own prediction J dx cannot tell,
            # as it is wrong exactly when the update is needed)
            se = fr.batch[row, :, :d].std(axis=0, ddof=1).max() / math.sqrt(B) if B > 1 else 0.0
            if float(dx @ dx) > 0 and np.max(np.abs(g - g_prev[i])) > 10.0 * se:
                J[i] = J[i] + np.outer(g - g_prev[i] - J[i] @ dx, dx) / float(dx @ dx)
            c = capped_newton_step(g, J[i], spacing)
            # each batch's own root, with the pooled slope: the spread gives the interval
            steps = [capped_newton_step(gb[:d] - x[:d], J[i], spacing) for gb in fr.batch[row]]
            xb = np.array([to_mix(x, step) for step in steps])
            half = t_half_width(xb.std(axis=0, ddof=1), B) if B > 1 else np.zeros(m)
            x_new = clip_to_simplex(to_mix(x, c))
            # done once the correction is within a few intervals: from there the new
            # estimate's error is its interval (the linearisation error is smaller)
            done = it > 0 and np.max(np.abs(x_new - x)) <= max(3.0 * float(np.max(half)), 1e-4)
            if done or it == max_iter - 1:
                result[i] = _root(x_new, x, half, J[i], fr.response[row], done)
                X[i] = x_new
            else:
                still.append((row, i))
                # a step reversing the last one: the slope is off along it, or the steps
                # chase the noise; half a step there
                X[i] = x_new if c @ c_prev[i] >= 0 else clip_to_simplex(to_mix(x, 0.5 * c))
            x_prev[i], g_prev[i], c_prev[i] = x, g, c
        tick()
        if not still:
            break
        assert fr.state is not None  # kept (keep_state=True)
        state = fr.state[[row for row, _ in still]]
        active = [i for _, i in still]
    roots = [r for r in result if r is not None]
    assert len(roots) == S  # the last iteration settles every seed still open
    return roots


def _root(x_new, x, half, J, response, done: bool) -> RestPoint:
    """The root reached at ``x_new`` from ``x`` (where the response was ``response``),
    with its 95% interval (widened by the last step unless ``done``) and the stability
    from the eigenvalues of the slope ``J``."""
    half = np.maximum(half, 0 if done else np.abs(x_new - x))
    growth = float(np.max(np.real(np.linalg.eigvals(J))))
    ci = tuple(
        (float(max(0.0, v - hw)), float(min(1.0, v + hw)))
        for v, hw in zip(x_new, half, strict=True)
    )
    return RestPoint(
        tuple(float(v) for v in x_new),
        "frozen-mix",
        classify_growth(growth, 1.0, 1e-3),
        growth,
        float(tv_distance(response, x)),
        ci,
        note="" if done else "quasi-Newton steps did not settle: interval widened",
    )


def _q_prediction(cands, idx, learner, x_start, seed, settings, A, names) -> Prediction:
    mix = ci = None
    if idx is not None:
        mix, ci = cands[idx].mix, cands[idx].ci
    limit = _q_limit(A, learner)
    if getattr(learner, "choice", "epsilon") == "epsilon":
        note = (
            "only the chosen method's estimate is updated: after a bad draw an estimate "
            "stays low (stale) until exploration retries it, so a method whose reward "
            "varies from draw to draw is under-played; the rest point tends to the "
            "perturbed best-response equilibrium only as ρ → 0"
        )
    else:
        note = (
            "only the chosen method's estimate is updated, so the estimates are noisy and "
            "stale: the rest point tends to the logit QRE only as ρ → 0"
        )
    return Prediction(
        mix,
        "frozen-mix-fixed-point",
        ci,
        idx,
        tuple(cands),
        limit,
        getattr(learner, "name", "q"),
        dict(getattr(learner, "params", {})),
        names,
        tuple(float(v) for v in x_start),
        seed if isinstance(seed, int | None) else repr(seed),
        settings,
        note,
    )


def _q_limit(A, learner) -> tuple:
    """Small-step (ρ → 0) limit rest points of Q-learning: the estimates tend to
    ``(A x) / γ``, so ε-greedy choice gives the perturbed best-response equilibria and
    Boltzmann choice the logit QRE at temperature ``γ τ`` (with γ = 0 the estimates are
    running sums that grow apart, and the limit is the Nash equilibria)."""
    if getattr(learner, "choice", "epsilon") == "epsilon":
        return perturbed_br_equilibria(A, learner.beta)
    if learner.gamma == 0:  # running sums of rewards: the logit choice turns greedy
        return perturbed_br_equilibria(A, 0.0)
    return logit_qre(A, learner.temperature * learner.gamma)
