"""Where a population of learners lands: predicted rest points (docs/pipeline.md §5).

A large randomly matched population of identical learners, facing a population mix
``x``, plays in the long run a mix ``F(x)``; its rest points solve ``x = F(x)``.  This
module computes them for every population learner of :mod:`lctgames.learners`, without
running the population simulation of :mod:`lctgames.matching`:

* stochastic fictitious play (and the ρ → 0 limit of Boltzmann Q-learning):
  ``F(x) = softmax(A x / τ)``, the **logit quantal-response equilibria**
  (:func:`logit_qre`: continuation in ``λ = 1/τ`` from the uniform mix, following the
  branch through its turning points, plus Newton from many starts);
* fictitious play with exploration β (and the ρ → 0 limit of ε-greedy Q-learning):
  ``x ∈ (1 - β) BR(x) + β/M``, the **perturbed best-response equilibria**
  (:func:`perturbed_br_equilibria`, solved exactly on every best-response region, ties
  included);
* Erev–Roth: the rest points of its mean-field (replicator) dynamics
  (:func:`replicator_rest_points`);
* constant-step Q-learning (thesis Algorithm 1, ε-greedy or Boltzmann choice): ``F`` has
  no closed form, because only the chosen method's estimate is updated and estimates
  are noisy and stale; :func:`frozen_mix_response` estimates it by simulating many
  independent learners against a population frozen at ``x`` (with the learners' own
  ``choose`` / ``update``), and :func:`q_rest_points` solves ``x = F(x)`` along the
  simplex (piecewise-linear roots on a grid, then quasi-Newton steps, with common random
  numbers on a stencil for the slope) with a confidence interval from independent
  batches.

For 2 x 2 games :func:`logit_qre_2x2` and :func:`perturbed_br_2x2` give the same answers
by one-dimensional theory (a monotone-interval root search and a closed form), which the
tests compare against.  :func:`predict` picks the right computation for a learner and
returns a :class:`Prediction` that records how it was made.

Stability of each rest point is judged under the learner's mean dynamics
``dx/dt = F(x) - x`` (the logit, perturbed best-response or replicator dynamics of
:mod:`lctgames.dynamics`, or the estimated ``F``): eigenvalues of its Jacobian on the
tangent space of the simplex.  The predicted landing point is a stable rest point, the
one the mean dynamics reaches from the starting mix.

References
----------
McKelvey, R. D. and Palfrey, T. R. (1995), "Quantal response equilibria for normal form
games", GEB 10:6-38; Turocy, T. L. (2005), "A dynamic homotopy interpretation of the
logistic quantal response equilibrium correspondence", GEB 51:243-263 (continuation in
λ).  Fudenberg and Levine (1998), *The Theory of Learning in Games*, ch. 4 (smooth and
perturbed best responses).  Hofbauer, J. and Sandholm, W. H. (2009), "Stable games and
their dynamics", JET 144:1665-1693.  Hopkins (1999), "Learning, matching, and
aggregation", GEB 26:79-110.  Thesis Algorithm 1.  Allgower, E. L. and Georg, K. (2003),
*Introduction to Numerical Continuation Methods*, SIAM (pseudo-arclength
predictor-corrector; Freudenthal triangulation and piecewise-linear roots).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from scipy import optimize, stats

from lctgames import budget
from lctgames.dynamics import logit_rhs, replicator_rhs, rest_point
from lctgames.equilibria import _tangent_basis, tangent_definiteness
from lctgames.errors import LctInputError
from lctgames.games import MatrixGame
from lctgames.learners import Context, new_state, sample_categorical
from lctgames.matching import MatrixRewards, tv_distance
from lctgames.team import RewardRule
from lctgames.validation import generator

__all__ = [
    "RestPoint",
    "Prediction",
    "FrozenResponse",
    "settling_rounds",
    "logit_qre",
    "logit_qre_2x2",
    "perturbed_br_equilibria",
    "perturbed_br_2x2",
    "replicator_rest_points",
    "frozen_mix_response",
    "q_rest_points",
    "predict",
]

#: Largest number of methods whose best-response regions (2^M - 1 supports) are solved.
MAX_SUPPORT_METHODS = 14


# ---------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class RestPoint:
    """One rest point ``x = F(x)`` of a learner's mean dynamics.

    Attributes
    ----------
    mix : tuple of float
        The population mix.
    kind : str
        ``"logit-qre"``, ``"perturbed-br"``, ``"replicator"`` or ``"frozen-mix"``.
    stability : str
        ``"stable"``, ``"unstable"`` or ``"neutral"`` under the mean dynamics.
    growth : float or None
        Largest real part of the Jacobian's eigenvalues on the tangent space (negative:
        stable).  For perturbed best responses, the rate of the smoothed response in
        units of the inverse smoothing (only its sign is meaningful); None for a
        strict best response.
    residual : float
        TV distance between ``mix`` and ``F(mix)`` (estimated, for ``frozen-mix``).
    ci : tuple of (float, float) or None
        95% confidence interval of each share (Monte Carlo, for ``frozen-mix``).
    support : tuple of int or None
        The best-response (or rest-point) support face it was solved on.
    note : str
        e.g. ``"principal branch"`` (logit QRE reached by continuation from λ = 0),
        ``"degenerate: a continuum of rest points"``.
    """

    mix: tuple
    kind: str
    stability: str
    growth: float | None = None
    residual: float = 0.0
    ci: tuple | None = None
    support: tuple | None = None
    note: str = ""

    def to_dict(self) -> dict:
        d = asdict(self)
        d["mix"] = list(self.mix)
        d["ci"] = None if self.ci is None else [list(c) for c in self.ci]
        d["support"] = None if self.support is None else list(self.support)
        return d


@dataclass(frozen=True)
class Prediction:
    """Where a learner's population is predicted to land, and how that was computed.

    Attributes
    ----------
    mix : tuple of float or None
        The predicted landing point: the stable rest point the learner's mean dynamics
        reaches from ``start`` (None when it reaches none: cycling, or only unstable or
        neutral rest points).
    method : str
        ``"logit-qre"``, ``"perturbed-best-response"``, ``"replicator-rest-point"`` or
        ``"frozen-mix-fixed-point"``.
    ci : tuple of (float, float) or None
        95% interval of each share of ``mix`` (equal to ``mix`` for exact methods).
    index : int or None
        Position of ``mix`` in ``candidates``.
    candidates : tuple of RestPoint
        Every rest point found (stable or not).
    limit : tuple of RestPoint
        For constant-step Q-learning: the rest points of its small-step limit
        (perturbed best-response equilibria for ε-greedy, logit QRE for Boltzmann
        choice), for comparison; empty otherwise.
    learner : str
    params : dict
        Learner parameters.
    methods : tuple of str
    start : tuple of float
        Starting mix the landing point is reached from.
    seed : object
        Seed of the Monte Carlo estimate (None for exact methods).
    settings : dict
        Sizes and tolerances used.
    note : str
        Why the learner lands there (one sentence).
    """

    mix: tuple | None
    method: str
    ci: tuple | None
    index: int | None
    candidates: tuple
    limit: tuple
    learner: str
    params: dict
    methods: tuple
    start: tuple
    seed: object = None
    settings: dict = field(default_factory=dict)
    note: str = ""

    @property
    def halfwidth(self) -> tuple | None:
        """Half-width of ``ci`` per method (0 for exact methods)."""
        if self.ci is None:
            return None
        return tuple(float((hi - lo) / 2) for lo, hi in self.ci)

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {
            "mix": None if self.mix is None else list(self.mix),
            "method": self.method,
            "ci": None if self.ci is None else [list(c) for c in self.ci],
            "index": self.index,
            "candidates": [c.to_dict() for c in self.candidates],
            "limit": [c.to_dict() for c in self.limit],
            "learner": self.learner,
            "params": dict(self.params),
            "methods": list(self.methods),
            "start": list(self.start),
            "seed": self.seed if isinstance(self.seed, int | None) else repr(self.seed),
            "settings": dict(self.settings),
            "note": self.note,
        }


# ---------------------------------------------------------------------------
# Helpers


def _matrix(game) -> np.ndarray:
    if isinstance(game, MatrixGame):
        if not game.is_symmetric:
            raise LctInputError("rest points of a population need a symmetric game (B = A.T)")
        return np.array(game.A, dtype=float)
    A = np.array(game, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] < 1 or not np.isfinite(A).all():
        raise LctInputError(f"need a finite square payoff matrix, got shape {A.shape}")
    return A


def _names(game, m: int) -> tuple:
    return tuple(game.methods) if isinstance(game, MatrixGame) else tuple(f"s{i}" for i in range(m))


def _start(start, m: int) -> np.ndarray:
    if start is None:
        return np.full(m, 1.0 / m)
    x = np.asarray(start, dtype=float)
    if x.shape != (m,) or np.any(x < 0) or not np.isclose(x.sum(), 1.0):
        raise LctInputError(f"start mix must be {m} nonnegative shares summing to 1, got {start}")
    return x / x.sum()


def _tangent_eigenvalues(J: np.ndarray) -> np.ndarray:
    """Eigenvalues of the Jacobian ``J`` (M x M, mapping the tangent space
    ``{sum z = 0}`` into itself) restricted to that space."""
    V = _tangent_basis(J.shape[0], range(J.shape[0]))
    if V.shape[1] == 0:
        return np.zeros(0)
    return np.linalg.eigvals(V.T @ J @ V)


def _numeric_jacobian(rhs, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of a vector field (the dynamics' own right-hand side)."""
    m = x.size
    J = np.empty((m, m))
    for j in range(m):
        e = np.zeros(m)
        e[j] = h
        J[:, j] = (rhs(x + e) - rhs(x - e)) / (2 * h)
    return J


def _classify(growth: float, scale: float = 1.0, tol: float = 1e-7) -> str:
    if growth < -tol * scale:
        return "stable"
    if growth > tol * scale:
        return "unstable"
    return "neutral"


def _dedupe_points(points: list[RestPoint], tol: float) -> list[RestPoint]:
    out: list[RestPoint] = []
    for p in points:
        if not any(np.max(np.abs(np.asarray(p.mix) - np.asarray(q.mix))) <= tol for q in out):
            out.append(p)
    return out


def _order(points):
    """Stable first, then by decreasing share of the first methods (a fixed order)."""
    rank = {"stable": 0, "neutral": 1, "unstable": 2}
    return tuple(sorted(points, key=lambda p: (rank[p.stability], tuple(-v for v in p.mix))))


def _nearest(candidates, x, tol: float, stable_only: bool = True):
    """Index of the (stable) candidate nearest to ``x`` within TV ``tol``, or None."""
    best, best_d = None, math.inf
    for i, c in enumerate(candidates):
        if stable_only and c.stability != "stable":
            continue
        d = float(tv_distance(np.asarray(c.mix), x))
        if d < best_d:
            best, best_d = i, d
    return best if best_d <= tol else None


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
    :class:`lctgames.budget.Estimate` (negligible for 1/t-step learners)."""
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


# ---------------------------------------------------------------------------
# Logit quantal-response equilibria


def _logit_x(w: np.ndarray) -> np.ndarray:
    """Mix from log-odds against method 0: ``softmax([0, w])``."""
    z = np.concatenate([[0.0], w])
    z = z - z.max()
    e = np.exp(z)
    return e / e.sum()


def _logit_system(A: np.ndarray, w: np.ndarray, lam: float):
    """``H(w, λ) = w - λ D A x(w)`` (D: differences against method 0) and its partial
    derivatives ``(H, H_w, H_λ)``."""
    x = _logit_x(w)
    f = A @ x
    H = w - lam * (f[1:] - f[0])
    S = np.diag(x) - np.outer(x, x)  # dx/dz
    dfdw = (A @ S)[:, 1:]
    Hw = np.eye(w.size) - lam * (dfdw[1:] - dfdw[0])
    Hl = -(f[1:] - f[0])
    return H, Hw, Hl


def _newton_at(A, w0, lam, *, tol=1e-12, maxiter=60):
    """Solve ``H(w, λ) = 0`` at fixed λ from ``w0`` (scipy's hybrid method, analytic
    Jacobian); None if it fails."""

    def fun(w):
        H, Hw, _ = _logit_system(A, w, lam)
        return H, Hw

    try:
        sol = optimize.root(fun, w0, jac=True, method="hybr", tol=tol, options={"maxfev": 200})
    except (ValueError, FloatingPointError, np.linalg.LinAlgError):  # pragma: no cover
        return None
    if not sol.success and np.max(np.abs(sol.fun)) > 1e-9 * max(1.0, np.abs(sol.x).max()):
        return None
    if not np.all(np.isfinite(sol.x)):
        return None
    return sol.x


def _branch_crossings(A, lam_target, *, lam_stop=None, h0=0.1, max_steps=4000):
    """Follow the logit QRE branch from ``(w, λ) = (0, 0)`` by pseudo-arclength
    continuation; return the ``w`` of every crossing of ``λ = lam_target``.

    The branch may turn back in λ (a fold); a pseudo-arclength step follows it through,
    so every crossing on the principal branch is found.  It stops at ``lam_stop``
    (default ``3 λ* + 5``).
    """
    m = A.shape[0]
    d = m - 1
    lam_stop = 3.0 * lam_target + 5.0 if lam_stop is None else lam_stop
    y = np.zeros(d + 1)  # (w, λ)
    H, Hw, Hl = _logit_system(A, y[:d], 0.0)
    t = np.append(-np.linalg.solve(Hw, Hl), 1.0)
    t /= np.linalg.norm(t)
    h = h0
    out = []
    for _ in range(max_steps):
        yp = y + h * t
        ok = False
        z = yp.copy()
        for _it in range(12):
            H, Hw, Hl = _logit_system(A, z[:d], z[d])
            Jf = np.vstack([np.hstack([Hw, Hl[:, None]]), t[None, :]])
            r = np.append(H, t @ (z - yp))
            try:
                dz = np.linalg.solve(Jf, -r)
            except np.linalg.LinAlgError:
                break
            z = z + dz
            if np.max(np.abs(dz)) < 1e-11 * max(1.0, np.max(np.abs(z))):
                ok = True
                break
        if not ok or np.max(np.abs(z - yp)) > 0.5 * h + 1e-9:
            h *= 0.5
            if h < 1e-9:
                break
            continue
        H, Hw, Hl = _logit_system(A, z[:d], z[d])
        # new tangent: null vector of [H_w H_λ], oriented along the old one
        ns = np.linalg.svd(np.hstack([Hw, Hl[:, None]]))[2][-1]
        t_new = ns if ns @ t >= 0 else -ns
        if (y[d] - lam_target) * (z[d] - lam_target) <= 0 and z[d] != y[d]:
            s = (lam_target - y[d]) / (z[d] - y[d])
            w = _newton_at(A, y[:d] + s * (z[:d] - y[:d]), lam_target)
            if w is not None:
                out.append(w)
        y, t = z, t_new
        h = min(h * 1.5, 1.0 + 0.25 * abs(y[d]))
        if y[d] > lam_stop or y[d] < -1.0:
            break
    return out


def logit_qre(A, temperature: float, *, starts: int = 48, seed=0) -> tuple[RestPoint, ...]:
    """All logit quantal-response equilibria ``x = softmax(A x / τ)`` found for the
    symmetric game ``A``, with their stability under the logit dynamics.

    Solutions are sought (1) along the principal branch, followed by pseudo-arclength
    continuation in ``λ = 1/τ`` from the uniform mix at ``λ = 0`` through its turning
    points (Turocy 2005), and (2) by Newton's method from ``starts`` starting mixes
    (the vertices, the centre and random Dirichlet draws), in log-odds coordinates so
    every iterate is an interior mix; solutions are deduplicated.  Generic games have
    finitely many QRE; this search is not a proof that none is missed in a large game
    (for 2 x 2 games :func:`logit_qre_2x2` is exact).

    Parameters
    ----------
    A : array_like (M, M) or symmetric MatrixGame
    temperature : float > 0
        The logit temperature τ (that of SFP or Boltzmann choice).
    starts : int
        Newton starts besides the vertices and the centre.
    seed : int, Generator or None
        For the random starts.

    Returns
    -------
    tuple of RestPoint
        ``kind="logit-qre"``, stable ones first; ``note="principal branch"`` on those
        met by the continuation.  ``growth`` is the largest real part of the
        eigenvalues of ``(diag x - x xᵀ) A / τ - I`` on the tangent space (the Jacobian
        of :func:`lctgames.dynamics.logit_rhs`).

    References
    ----------
    McKelvey and Palfrey (1995); Turocy (2005); Fudenberg and Levine (1998), ch. 4.
    """
    A = _matrix(A)
    if not (temperature > 0 and math.isfinite(temperature)):
        raise LctInputError(f"temperature must be a positive finite number, got {temperature}")
    m = A.shape[0]
    lam = 1.0 / float(temperature)
    if m == 1:
        return (RestPoint((1.0,), "logit-qre", "stable", -1.0, note="principal branch"),)
    found = [(w, True) for w in _branch_crossings(A, lam)]
    rng = generator(seed)
    init = [np.full(m, 1.0 / m)]
    for j in range(m):
        x = np.full(m, 0.02 / (m - 1))
        x[j] = 0.98
        init.append(x)
    init += list(rng.dirichlet(np.ones(m), size=int(starts)))
    for x in init:
        w0 = np.log(x[1:]) - np.log(x[0])
        w = _newton_at(A, w0, lam)
        if w is not None:
            found.append((w, False))
    points = []
    span = max(float(np.ptp(A)), 1e-300)
    for w, principal in found:
        x = _logit_x(w)
        J = _numeric_jacobian(lambda y: logit_rhs(A, y, temperature), x)
        g = float(np.max(np.real(_tangent_eigenvalues(J))))
        res = float(tv_distance(x, _logit_x(lam * ((A @ x)[1:] - (A @ x)[0]))))
        points.append(
            RestPoint(
                tuple(float(v) for v in x),
                "logit-qre",
                _classify(g, 1.0 + span / temperature, 1e-6),
                g,
                res,
                note="principal branch" if principal else "",
            )
        )
    # keep the principal-branch label when a Newton start found the same point
    points.sort(key=lambda p: p.note != "principal branch")
    return _order(_dedupe_points(points, 1e-7))


def logit_qre_2x2(A, temperature: float) -> tuple[float, ...]:
    """Share of method 0 at every logit QRE of a symmetric 2 x 2 game, by 1-D theory.

    With ``d(p) = p a + (1 - p) b`` the payoff advantage of method 0 (``a = A00 - A10``,
    ``b = A01 - A11``) and log-odds ``w = log(p / (1 - p))``, a QRE solves
    ``h(w) = τ w - d(σ(w)) = 0`` (σ the logistic function).  ``h' = τ - (a - b) σ(1 - σ)``
    vanishes where ``σ(1 - σ) = τ / (a - b)``: at most two points, which split the line
    into at most three monotone pieces, each holding at most one root (found by
    bracketing).  All roots lie in ``[min(a, b), max(a, b)] / τ``.

    Returns
    -------
    tuple of float
        Increasing shares of method 0 (one or three for a generic game).
    """
    A = _matrix(A)
    if A.shape != (2, 2):
        raise LctInputError(f"logit_qre_2x2 needs a 2 x 2 game, got {A.shape}")
    tau = float(temperature)
    if not (tau > 0 and math.isfinite(tau)):
        raise LctInputError(f"temperature must be a positive finite number, got {temperature}")
    a, b = A[0, 0] - A[1, 0], A[0, 1] - A[1, 1]

    def sig(w):
        return 0.5 * (1.0 + math.tanh(w / 2.0))

    def h(w):
        s = sig(w)
        return tau * w - (s * a + (1 - s) * b)

    lo, hi = min(a, b) / tau - 1.0, max(a, b) / tau + 1.0
    cuts = [lo, hi]
    k = tau / (a - b) if a != b else -1.0
    if 0 < k < 0.25:
        r = math.sqrt(1 - 4 * k)
        for s in ((1 - r) / 2, (1 + r) / 2):
            cuts.append(math.log(s / (1 - s)))
    cuts = sorted(c for c in cuts if lo <= c <= hi)
    roots = []
    for u, v in itertools.pairwise(cuts):
        hu, hv = h(u), h(v)
        if hu == 0:
            roots.append(u)
        if hu * hv < 0:
            roots.append(optimize.brentq(h, u, v, xtol=1e-14, rtol=1e-14))
    if h(cuts[-1]) == 0:
        roots.append(cuts[-1])
    shares = sorted({round(sig(w), 15) for w in roots})
    return tuple(float(s) for s in shares)


# ---------------------------------------------------------------------------
# Perturbed best-response equilibria and replicator rest points (support faces)


def _face_points(A, beta: float, supports, *, inequalities: bool, tol: float):
    """Points ``x = (1 - β) y + β/M`` with ``y`` on the face ``S`` and equal payoffs on
    ``S`` (and, with ``inequalities``, no better payoff off ``S``).

    Returns ``(x, y, S, degenerate)`` tuples; a singular face system with a consistent
    least-squares solution is a continuum (``degenerate``).
    """
    m = A.shape[0]
    span = max(float(np.ptp(A)), 1.0)
    c = (beta / m) * A.sum(axis=1)
    out = []
    for S in supports:
        k = len(S)
        S_ = list(S)
        lhs = np.zeros((k + 1, k + 1))
        lhs[:k, :k] = (1.0 - beta) * A[np.ix_(S_, S_)]
        lhs[:k, k] = -1.0
        lhs[k, :k] = 1.0
        rhs = np.append(-c[S_], 1.0)
        degenerate = False
        try:
            sol = np.linalg.solve(lhs, rhs)
            if not np.all(np.isfinite(sol)):
                raise np.linalg.LinAlgError
        except np.linalg.LinAlgError:
            sol = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
            if np.max(np.abs(lhs @ sol - rhs)) > tol * span:
                continue
            degenerate = True
        else:
            if np.linalg.cond(lhs) > 1e12:
                degenerate = True
        y_s = sol[:k]
        if np.any(y_s < -tol):
            continue
        y = np.zeros(m)
        y[S_] = np.clip(y_s, 0.0, None)
        if y.sum() <= 0:
            continue
        y /= y.sum()
        x = (1.0 - beta) * y + beta / m
        f = A @ x
        if inequalities and f.max() > f[S_].max() + tol * span:
            continue
        out.append((x, y, tuple(S), degenerate))
    return out


def _supports(m: int):
    if m > MAX_SUPPORT_METHODS:
        raise LctInputError(
            f"{m} methods: solving all {2**m - 1} best-response regions is too much "
            f"(at most {MAX_SUPPORT_METHODS} methods)"
        )
    for k in range(1, m + 1):
        yield from itertools.combinations(range(m), k)


def perturbed_br_equilibria(A, beta: float, *, tol: float = 1e-9) -> tuple[RestPoint, ...]:
    """All perturbed best-response equilibria ``x ∈ (1 - β) BR(x) + β/M`` of the
    symmetric game ``A``: the rest points of fictitious play with exploration β and of
    ε-greedy choice on exact values.

    ``BR`` is set-valued at ties, so the equation is solved honestly on every
    best-response region: for each support ``S``, ``x = (1 - β) y + β/M`` with ``y`` a
    mix on ``S`` that equalises the payoffs ``(A x)_a`` over ``S`` (a linear system), kept
    if ``y >= 0`` and no method off ``S`` earns more.  With β = 0 these are the symmetric
    Nash equilibria.  Singular face systems (payoff ties on a whole face) are reported
    once, flagged as a continuum.

    Stability under the perturbed best-response dynamics: a strict best response
    (``|S| = 1``) is stable; on a larger face, stable when ``A`` is negative
    (semi)definite on its tangent space (a stable game: Hofbauer and Sandholm 2009,
    which includes zero-sum faces, where best-response dynamics converge), unstable when
    positive (semi)definite; otherwise decided by the eigenvalues of the smoothed
    response ``(diag y - y yᵀ) A`` on the face (the limit of a logit smoothing).

    Parameters
    ----------
    A : array_like (M, M) or symmetric MatrixGame
    beta : float in [0, 1]
        Exploration probability.
    tol : float
        Tolerance relative to the payoff range.

    Returns
    -------
    tuple of RestPoint
        ``kind="perturbed-br"``, stable ones first, each with its ``support``.

    References
    ----------
    Fudenberg and Levine (1998), ch. 4; Hofbauer and Sigmund (1998), §8; Hofbauer and
    Sandholm (2009).
    """
    A = _matrix(A)
    beta = float(beta)
    if not 0.0 <= beta <= 1.0:
        raise LctInputError(f"beta must be in [0, 1], got {beta}")
    m = A.shape[0]
    points = []
    for x, y, S, degenerate in _face_points(A, beta, _supports(m), inequalities=True, tol=tol):
        if len(S) == 1 or beta == 1.0:
            stab, growth = "stable", None
        else:
            d = tangent_definiteness(A, S, tol)
            V = _tangent_basis(m, S)
            P = np.diag(y) - np.outer(y, y)
            growth = float(np.max(np.real(np.linalg.eigvals(V.T @ P @ A @ V))))
            if d in ("negative", "negative-semidefinite", "zero"):
                stab = "stable"
            elif d in ("positive", "positive-semidefinite"):
                stab = "unstable"
            else:
                stab = _classify(growth, max(float(np.ptp(A)), 1.0), 1e-9)
                stab = "stable" if stab == "neutral" else stab
        f = A @ x
        br = np.flatnonzero(f >= f.max() - tol * max(float(np.ptp(A)), 1.0))
        res = 0.0 if set(br) >= set(S) else 1.0
        points.append(
            RestPoint(
                tuple(float(v) for v in x),
                "perturbed-br",
                stab,
                growth,
                res,
                support=S,
                note="degenerate: a continuum of rest points on this face" if degenerate else "",
            )
        )
    return _order(_dedupe_points(points, 1e-9))


def perturbed_br_2x2(A, beta: float) -> tuple[float, ...]:
    """Share of method 0 at every perturbed best-response equilibrium of a symmetric
    2 x 2 game, in closed form.

    With ``d(p) = p a + (1 - p) b`` (``a = A00 - A10``, ``b = A01 - A11``): ``1 - β/2``
    if ``d(1 - β/2) >= 0`` (method 0 a best response there), ``β/2`` if ``d(β/2) <= 0``,
    and the tie ``p* = b / (b - a)`` if ``a != b`` and ``β/2 <= p* <= 1 - β/2``.  (A game
    with ``a = b = 0`` ties everywhere: every share in ``[β/2, 1 - β/2]``; the two ends
    are returned.)
    """
    A = _matrix(A)
    if A.shape != (2, 2):
        raise LctInputError(f"perturbed_br_2x2 needs a 2 x 2 game, got {A.shape}")
    a, b = A[0, 0] - A[1, 0], A[0, 1] - A[1, 1]
    lo, hi = beta / 2, 1 - beta / 2
    out = set()
    if hi * a + (1 - hi) * b >= 0:
        out.add(hi)
    if lo * a + (1 - lo) * b <= 0:
        out.add(lo)
    if a != b:
        p = b / (b - a)
        if lo <= p <= hi:
            out.add(p)
    return tuple(sorted(float(v) for v in out))


def replicator_rest_points(A, *, tol: float = 1e-9) -> tuple[RestPoint, ...]:
    """All rest points of the replicator dynamics of the symmetric game ``A`` — the
    mean-field dynamics of Erev–Roth learners (Hopkins 1999; time-rescaled, so the rest
    points and their stability are the same).

    On every support face ``S``, the mix equalising the payoffs over ``S``; Nash or not
    (a pure non-equilibrium profile is a rest point too, an unstable one).  Stability
    from the eigenvalues of the Jacobian of :func:`lctgames.dynamics.replicator_rhs` on
    the tangent space (which includes the invasion rates of the methods off ``S``);
    neutral for zero real parts (e.g. the centre of zero-sum rock-paper-scissors).

    Returns
    -------
    tuple of RestPoint
        ``kind="replicator"``, stable ones first.
    """
    A = _matrix(A)
    m = A.shape[0]
    span = max(float(np.ptp(A)), 1.0)
    points = []
    for x, _, S, degenerate in _face_points(A, 0.0, _supports(m), inequalities=False, tol=tol):
        J = _numeric_jacobian(lambda y: replicator_rhs(A, y), x)
        g = float(np.max(np.real(_tangent_eigenvalues(J)))) if m > 1 else -1.0
        points.append(
            RestPoint(
                tuple(float(v) for v in x),
                "replicator",
                _classify(g, span, 1e-6),
                g,
                support=S,
                note="degenerate: a continuum of rest points on this face" if degenerate else "",
            )
        )
    return _order(_dedupe_points(points, 1e-9))


# ---------------------------------------------------------------------------
# The frozen-mix response F(x) of constant-step learners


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
    learner : a learner of :mod:`lctgames.learners`
    mixes : array_like (P, M) or (M,)
    learners, batches : int
        Learners per batch and independent batches per mix.
    rounds, burn : int, optional
        Measured and discarded rounds; default: the learner's settling run (see
        :func:`settling_rounds`; at least 100) and three times it.
    rewards : MatrixRewards or EmpiricalEIRewards, optional
        Reward model (default: the matrix ``A`` without noise).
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
    A = _matrix(A)
    m = A.shape[0]
    X = np.atleast_2d(np.asarray(mixes, dtype=float))
    if X.shape[1] != m or np.any(X < -1e-12) or not np.allclose(X.sum(axis=1), 1.0):
        raise LctInputError(f"mixes must be rows of {m} nonnegative shares summing to 1")
    X = np.clip(X, 0.0, None)
    X /= X.sum(axis=1, keepdims=True)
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


# ---------------------------------------------------------------------------
# Fixed points of F on the simplex


def _grid(m: int, k: int) -> tuple[np.ndarray, dict]:
    """Points ``c / k`` of the simplex (integer ``c``, ``sum c = k``) and their index by
    cumulative coordinates ``s_j = c_0 + ... + c_{j-1}`` (j = 1..M-1)."""
    pts: list[np.ndarray] = []
    index: dict[tuple[int, ...], int] = {}
    for s in itertools.combinations_with_replacement(range(k + 1), m - 1):
        c = np.diff(np.concatenate([[0], s, [k]]))
        index[tuple(s)] = len(pts)
        pts.append(c / k)
    return np.array(pts).reshape(-1, m), index


def _simplices(m: int, k: int, index: dict):
    """Freudenthal (Kuhn) triangulation of the grid: lists of vertex indices."""
    d = m - 1
    out = []
    for base in itertools.product(range(k), repeat=d):
        for perm in itertools.permutations(range(d)):
            v = list(base)
            verts = [index.get(tuple(v))]
            for j in perm:
                v[j] += 1
                verts.append(index.get(tuple(v)))
            if None not in verts:
                out.append(verts)
    return out


def _cumulative(x: np.ndarray, k: int) -> np.ndarray:
    return k * np.cumsum(x)[:-1]


def _pl_value(x, G, index, k):
    """Piecewise-linear (Kuhn) interpolation of grid values ``G`` at the mix ``x``."""
    s = np.clip(_cumulative(x, k), 0.0, k)
    base = np.minimum(np.floor(s), k - 1).astype(int)
    f = s - base
    # largest fraction first; ties: the later coordinate first, which keeps every
    # vertex in the monotone region 0 <= s_1 <= ... <= s_d <= k
    order = np.lexsort((-np.arange(f.size), -f))
    v = base.copy()
    fs = np.concatenate([[1.0], f[order], [0.0]])
    val = (fs[0] - fs[1]) * G[index[tuple(v)]]
    for i, j in enumerate(order):
        v[j] += 1
        val = val + (fs[i + 1] - fs[i + 2]) * G[index[tuple(v)]]
    return val


def _pl_roots(points, G, simplices):
    """Zeros of the piecewise-linear interpolant of ``G`` (tangent coordinates: its
    first M-1 components) in each grid simplex."""
    m = points.shape[1]
    out = []
    for verts in simplices:
        g = G[verts][:, : m - 1].T  # (M-1, M)
        lhs = np.vstack([g, np.ones((1, m))])
        rhs = np.zeros(m)
        rhs[-1] = 1.0
        try:
            lam = np.linalg.solve(lhs, rhs)
        except np.linalg.LinAlgError:
            continue
        if np.all(lam >= -1e-9):
            out.append(lam @ points[verts])
    return out


def _stencil(x: np.ndarray, h: float) -> np.ndarray:
    """``x`` and ``(1 - h) x + h e_j`` for each method: inside the simplex, spanning it."""
    m = x.size
    return np.vstack([x[None], (1 - h) * x[None] + h * np.eye(m)])


def _affine_fit(Y: np.ndarray, G: np.ndarray):
    """``G(y) ≈ g0 + J (y - y0)`` in tangent coordinates (first M-1 components):
    ``g0 = G(y0)`` itself (so a stencil's curvature does not move the root estimate
    near a root, where ``g0`` is small) and ``J`` by least squares from the differences
    to the other stencil points; returns ``(g0, J)`` with J (M-1) x (M-1)."""
    d = Y.shape[1] - 1
    dY = (Y[1:] - Y[0])[:, :d]
    dG = (G[1:] - G[0])[:, :d]
    J = np.linalg.lstsq(dY, dG, rcond=None)[0].T
    return G[0, :d], J


def _to_mix(x0: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``x0`` moved by the tangent coordinates ``c`` (last share takes the rest)."""
    x = x0.copy()
    x[:-1] += c
    x[-1] -= c.sum()
    return x


def _project(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, None)
    return x / x.sum()


def _grid_resolution(m: int) -> int | None:
    """Grid resolution for the first search (None: too many methods for a grid)."""
    return {1: 1, 2: 8, 3: 6, 4: 4}.get(m)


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
    The verdict of :func:`lctgames.convergence.check` decides convergence from the run.

    Parameters
    ----------
    A : array_like (M, M) or symmetric MatrixGame
    learner : QLearner (or any constant-step learner of :mod:`lctgames.learners`)
    rewards : reward model, optional
        As in :func:`lctgames.matching.simulate` (noise and resampled EI change ``F``).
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
        :data:`lctgames.progress.ProgressCallback`, one step per simulated stage.

    Returns
    -------
    Prediction
        ``method="frozen-mix-fixed-point"``.
    """
    A_in, A = A, _matrix(A)
    names = _names(A_in, A.shape[0])
    local = A_in if isinstance(A_in, MatrixGame) else MatrixGame.symmetric(A)
    rule = RewardRule.coerce(reward_rule)
    learned_A = np.asarray(rule.learned_game(local).A, dtype=float)
    m = A.shape[0]
    x_start = _start(start, m)
    rng = generator(seed)
    run = max(100, settling_rounds(learner, m)[1])
    # a learner's choices persist for about a settling run, so the precision depends on
    # the number of learners more than on the rounds: fewer learners for slow learners
    # keep the cost near 10^7 learner-rounds per root
    if learners is None:
        learners = int(np.clip(80_000 // run, 64, 400))
    if grid_learners is None:
        grid_learners = int(np.clip(40_000 // run, 64, 200))
    k = _grid_resolution(m) if grid is None else int(grid)
    kw = {"rewards": rewards, "reward_rule": rule}
    steps = 2 + _MAX_ITER
    done = 0

    def tick(n=1):
        nonlocal done
        done = min(done + n, steps)
        if progress is not None:
            progress(done, steps)

    if progress is not None:
        progress(0, steps)
    settings = {
        "learners": int(learners),
        "batches": int(batches),
        "grid": k,
        "grid_learners": int(grid_learners),
        "settling_run": run,
    }
    if m == 1:
        pt = RestPoint((1.0,), "frozen-mix", "stable", None, 0.0, ((1.0, 1.0),))
        tick(steps)
        return _q_prediction((pt,), 0, learner, x_start, seed, settings, learned_A, names)

    # 1. grid search
    cand = [np.asarray(s, dtype=float) for s in (seeds or ())]
    Gg = index = None
    if k:
        pts, index = _grid(m, k)
        fr = frozen_mix_response(
            local, learner, pts, learners=grid_learners, rounds=run, burn=3 * run, seed=rng, **kw
        )
        Gg = fr.response - pts
        cand += _pl_roots(pts, Gg, _simplices(m, k, index))
        spacing = 1.0 / k
    else:
        # too many methods for a grid: start from the small-step limit's stable points
        cand += [x_start, np.full(m, 1.0 / m)]
        cand += [np.array(c.mix) for c in _q_limit(learned_A, learner) if c.stability == "stable"]
        spacing = 0.2
    cand = [_project(c) for c in cand]
    uniq: list[np.ndarray] = []
    for c in cand:
        if not any(np.max(np.abs(c - u)) < spacing / 4 for u in uniq):
            uniq.append(c)

    # 2. refine every seed (independent batches, common random numbers on a stencil)
    B, n_b = int(batches), int(learners)
    tick()
    roots = _refine(local, learner, uniq, spacing, run, B, n_b, rng, kw, tick)

    # 3. merge roots within their intervals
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
    cands = _order(merged)

    # landing point from the start
    if Gg is not None:
        end = _pl_flow(x_start, Gg, index, k)
        idx = _nearest(cands, end, 2.0 * spacing)
    else:
        idx = _nearest(cands, x_start, 2.0)
    tick(steps)
    return _q_prediction(cands, idx, learner, x_start, seed, settings, learned_A, names)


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
    Y = np.vstack([_stencil(x, 0.5 * spacing) for x in seeds])  # (S * (M + 1), M)
    fr = frozen_mix_response(
        A, learner, Y, learners=n_b, batches=B, rounds=run, burn=3 * run, seed=rng,
        keep_state=True, **kw,
    )  # fmt: skip
    G = (fr.response - Y).reshape(S, m + 1, m)
    Ys = Y.reshape(S, m + 1, m)
    fits = [_affine_fit(Ys[i], G[i]) for i in range(S)]
    J = [f[1] for f in fits]
    g_prev = [f[0] for f in fits]
    x_prev = [np.asarray(x, dtype=float) for x in seeds]
    X = np.array(
        [
            _project(_to_mix(x, _newton_step(g, j, 2 * spacing)))
            for x, g, j in zip(x_prev, g_prev, J, strict=True)
        ]
    )
    near = [i * (m + 1) + int(np.argmin(np.abs(Ys[i] - X[i]).sum(axis=1))) for i in range(S)]
    assert fr.state is not None  # kept (keep_state=True)
    state = fr.state[near]
    tick()
    c_prev = [np.zeros(d) for _ in range(S)]
    tq = stats.t.ppf(0.975, B - 1) if B > 1 else 0.0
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
            # step is too short for its change of G to stand out of the noise
            se = fr.batch[row, :, :d].std(axis=0, ddof=1).max() / math.sqrt(B) if B > 1 else 0.0
            if np.max(np.abs(J[i] @ dx)) > 10.0 * se:
                J[i] = J[i] + np.outer(g - g_prev[i] - J[i] @ dx, dx) / float(dx @ dx)
            c = _newton_step(g, J[i], spacing)
            xb = np.array(
                [_to_mix(x, _newton_step(gb[:d] - x[:d], J[i], spacing)) for gb in fr.batch[row]]
            )
            half = tq * xb.std(axis=0, ddof=1) / math.sqrt(B) if B > 1 else np.zeros(m)
            x_new = _project(_to_mix(x, c))
            # done once the correction is within a few intervals: from there the new
            # estimate's error is its interval (the linearisation error is smaller)
            done = it > 0 and np.max(np.abs(x_new - x)) <= max(3.0 * float(np.max(half)), 1e-4)
            if done or it == max_iter - 1:
                half = np.maximum(half, 0 if done else np.abs(x_new - x))
                growth = float(np.max(np.real(np.linalg.eigvals(J[i]))))
                ci = tuple(
                    (float(max(0.0, v - hw)), float(min(1.0, v + hw)))
                    for v, hw in zip(x_new, half, strict=True)
                )
                result[i] = RestPoint(
                    tuple(float(v) for v in x_new),
                    "frozen-mix",
                    _classify(growth, 1.0, 1e-3),
                    growth,
                    float(tv_distance(fr.response[row], x)),
                    ci,
                    note="" if done else "quasi-Newton steps did not settle: interval widened",
                )
                X[i] = x_new
            else:
                still.append((row, i))
                # a step reversing the last one: the slope is off along it, or the steps
                # chase the noise; half a step there
                X[i] = x_new if c @ c_prev[i] >= 0 else _project(_to_mix(x, 0.5 * c))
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


def _newton_step(g0, J, cap: float) -> np.ndarray:
    """Newton step ``-J^{-1} g0`` in tangent coordinates, its size capped at ``cap``."""
    try:
        c = -np.linalg.solve(J, g0)
    except np.linalg.LinAlgError:
        c = -np.linalg.lstsq(J, g0, rcond=None)[0]
    size = np.max(np.abs(c)) if c.size else 0.0
    if size > cap:
        c = c * (cap / size)
    return c


def _pl_flow(x0, G, index, k, *, dt=0.05, steps=4000):
    """Integrate ``dx/dt = G(x)`` on the interpolated grid values (Euler) from ``x0``."""
    x = np.asarray(x0, dtype=float).copy()
    for _ in range(steps):
        v = _pl_value(x, G, index, k)
        x = _project(x + dt * v)
        if np.max(np.abs(v)) < 1e-4:
            break
    return x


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


# ---------------------------------------------------------------------------
# Dispatch


def _exact_prediction(A, learner, cands, x_start, settings, note) -> Prediction:
    """Landing point of an exact method: where the learner's mean dynamics (from
    :mod:`lctgames.dynamics`) goes from ``x_start``, matched to a stable candidate."""
    name = getattr(learner, "name", "")
    if name == "sfp":
        end = rest_point(A, x_start, "logit", temperature=learner.temperature, horizon=400.0)
        tol = 1e-4
        method = "logit-qre"
    elif name == "fp":
        end = rest_point(A, x_start, "best-response", beta=learner.beta, horizon=200.0)
        tol = 0.02  # Euler steps of the discontinuous dynamics chatter around ties
        method = "perturbed-best-response"
    else:
        # the replicator from an interior start; a start on the boundary stays there
        end = rest_point(A, x_start, "replicator", horizon=2000.0)
        tol = 1e-3
        method = "replicator-rest-point"
    idx = _nearest(cands, end, tol)
    mix = ci = None
    if idx is not None:
        mix = cands[idx].mix
        ci = tuple((v, v) for v in mix)
    settings = dict(settings, end=[float(v) for v in end], match_tol=tol)
    return Prediction(
        mix,
        method,
        ci,
        idx,
        tuple(cands),
        (),
        name,
        dict(getattr(learner, "params", {})),
        tuple(f"s{i}" for i in range(A.shape[0])),
        tuple(float(v) for v in x_start),
        None,
        settings,
        note,
    )


def predict(
    game,
    learner,
    *,
    rewards=None,
    init_mix=None,
    seed=None,
    reward_rule=None,
    progress=None,
    **q_kw,
) -> Prediction:
    """Where a randomly matched population of ``learner`` is predicted to land.

    * ``sfp``: the logit QRE at its temperature (:func:`logit_qre`);
    * ``fp``: the perturbed best-response equilibria at its exploration
      (:func:`perturbed_br_equilibria`);
    * ``erev-roth``: the rest points of its mean-field (replicator) dynamics
      (:func:`replicator_rest_points`; with forgetting φ > 0 the rest points of the mean
      field are the same, the noise around them is not modelled);
    * ``q``: the fixed points of its frozen-mix response (:func:`q_rest_points`), with the
      small-step limit points in ``limit``.

    The landing point (``mix``) is the stable rest point the learner's mean dynamics
    reaches from ``init_mix`` (default: the uniform mix, where the learners' random
    initial states start a population).

    Parameters
    ----------
    game : MatrixGame (symmetric) or array_like (M, M)
        The local game (the source of the rewards, as for
        :func:`lctgames.matching.simulate`).
    learner : a learner of :mod:`lctgames.learners`
    rewards : reward model, optional
        Used by Q-learning's frozen-mix estimate (reward noise and resampled EI
        change it); the other learners respond to expected payoffs.
    init_mix : array_like, optional
    seed : int, Generator or None
        For the Monte Carlo estimate (Q-learning) and the random QRE starts.
    reward_rule : RewardRule or {"local", "team", "aligned"}, optional
        The learning reward (:class:`lctgames.team.RewardRule`): the rest points are
        those of the learned game (team or aligned); Q-learning's frozen-mix learners
        get the transformed rewards (the frozen opponent's own reward drawn from the
        reward model).  A rule whose reward depends on the whole population (team
        scope ``population``, the ``population`` baseline) has no frozen-mix or
        mean-field prediction here: ``mix`` is None and ``note`` says why (fictitious
        play, which does not use rewards, is still predicted).
    progress : callable(done, total), optional
        :data:`lctgames.progress.ProgressCallback`, in steps of the computation.
    **q_kw
        Sizes for :func:`q_rest_points` (``learners``, ``batches``, ``grid_learners``,
        ``grid``).

    Returns
    -------
    Prediction
        With the game's method names.
    """
    local = game if isinstance(game, MatrixGame) else MatrixGame.symmetric(_matrix(game))
    _matrix(local)  # symmetric
    rule = RewardRule.coerce(reward_rule)
    learned = rule.learned_game(local)
    A = _matrix(learned)
    m = A.shape[0]
    x_start = _start(init_mix, m)
    name = getattr(learner, "name", "")
    exact_progress = progress is not None and (name != "q" or not rule.static)
    if exact_progress:
        progress(0, 1)
    if name not in ("q", "sfp", "fp", "erev-roth"):
        raise LctInputError(f"no rest-point prediction for learner {name!r}")
    if not rule.static and name != "fp":
        pred = Prediction(
            None,
            "none",
            None,
            None,
            (),
            (),
            name,
            dict(getattr(learner, "params", {})),
            tuple(local.methods),
            tuple(float(v) for v in x_start),
            None,
            {"reward_rule": rule.to_dict()},
            f"no prediction for the {rule} reward: it depends on the whole population, "
            "not on a frozen mix",
        )
    elif name == "q":
        pred = q_rest_points(
            local, learner, rewards=rewards, start=x_start, seed=seed, reward_rule=rule,
            progress=progress, **q_kw,
        )  # fmt: skip
    elif name == "sfp":
        tau = learner.temperature
        cands = logit_qre(A, tau, seed=seed if seed is not None else 0)
        note = (
            "its logit choice noise shifts the logit QRE off the equilibrium, toward the "
            "uniform mix (the shift vanishes as τ → 0)"
        )
        pred = _exact_prediction(A, learner, cands, x_start, {"temperature": tau}, note)
    elif name == "fp":
        beta = learner.beta
        cands = perturbed_br_equilibria(A, beta)
        note = (
            "exploration with β mixes a uniform share β/M into its best responses (an "
            "interior equilibrium with every share >= β/M does not move)"
        )
        pred = _exact_prediction(A, learner, cands, x_start, {"beta": beta}, note)
    else:
        cands = replicator_rest_points(A)
        note = (
            "its mean field is the replicator dynamics slowed by the growing "
            "propensities: the population approaches the rest point ever more slowly"
        )
        pred = _exact_prediction(A, learner, cands, x_start, {}, note)
    if exact_progress:
        progress(1, 1)
    settings = dict(pred.settings, reward_rule=rule.to_dict())
    return replace(pred, methods=tuple(local.methods), settings=settings)
