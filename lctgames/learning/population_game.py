"""The population game of a world: each method's payoff as a function of the population's mix.

A game measured from one log is one slice of a world.  Where robots crowd, a method's −EI
depends on what everyone else does, so the object the learners face is a *population game*
``f(x)``: ``f_i(x)`` is the expected payoff (−EI) of method ``i`` to a robot in a
population whose conflicts are resolved by the mix ``x`` (Sandholm 2010, ch. 2).  It is
measured on a lattice of mixes with a fixed-mix selector (:mod:`lctgames.experiments.landscape`)
and modelled here:

- :func:`simplex_lattice`: the mixes whose shares are multiples of a step;
- :class:`PayoffObservations`: per lattice point and trial, each method's mean −EI and
  the number of events behind it (missing where the method was not used);
- :func:`fit_payoffs`: a polynomial in the shares per method, its degree chosen by
  leave-one-point-out cross-validation (:class:`PayoffFit`), and bootstrap refits over
  trials for its uncertainty;
- :func:`population_equilibria`: every mix ``x*`` where each method in the support earns
  the same, maximal payoff (pure and mixed), with its stability under the replicator
  dynamic ``dx_i/dt = x_i (f_i(x) − x·f(x))`` on the simplex, and bootstrap intervals;
- :func:`predict_landing`: where constant-step Q-learners (thesis Algorithm 1) facing
  these payoffs settle: the fixed points ``x = F(x)`` of their frozen-mix response
  (:mod:`lctgames.learning.restpoints`), with rewards drawn from the fitted ``f̂(x)`` and
  the reward noise measured at the lattice (:class:`PopulationRewards`).

A world whose payoffs do not depend on the mix has ``f(x) = A x`` for its matrix game
``A``: then the fit is linear and the equilibria are the game's symmetric equilibria.

References
----------
W. H. Sandholm, *Population Games and Evolutionary Dynamics*, MIT Press 2010, ch. 2
(population games, Nash equilibria as rest points) and ch. 5, 8 (replicator dynamic,
local stability from the Jacobian on the tangent space).
T. Hastie, R. Tibshirani, J. Friedman, *The Elements of Statistical Learning*, 2nd ed.,
§7.10 (cross-validation, the one-standard-error rule).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.numeric import payoff_span
from lctgames.core.validation import generator
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.restpoints.common import (
    RestPoint,
    classify_growth,
    numeric_jacobian,
    order_points,
    tangent_eigenvalues,
)
from lctgames.learning.restpoints.q_learning import q_rest_points
from lctgames.learning.restpoints.simplex import simplex_grid

__all__ = [
    "simplex_lattice",
    "lattice_size",
    "MAX_LATTICE",
    "PayoffObservations",
    "PayoffFit",
    "fit_payoffs",
    "population_equilibria",
    "replicator_growth",
    "PopulationRewards",
    "predict_landing",
]


#: The most mixes a lattice may have (a landscape runs a world at each).
MAX_LATTICE = 100_000


def lattice_size(m: int, step: float) -> int:
    """The number of mixes of :func:`simplex_lattice` (without building it).

    >>> lattice_size(3, 0.25), lattice_size(6, 0.01)
    (15, 96560646)
    """
    k = _steps(step)
    return math.comb(k + int(m) - 1, int(m) - 1)


def _steps(step: float) -> int:
    if not (isinstance(step, int | float) and math.isfinite(step) and 0 < step <= 1):
        raise LctInputError(f"--step must be a number in (0, 1], got {step}")
    k = round(1.0 / step)
    if abs(k * step - 1.0) > 1e-9:
        raise LctInputError(f"--step must divide 1 into a whole number of steps, got {step}")
    return k


def simplex_lattice(m: int, step: float) -> np.ndarray:
    """Every mix of ``m`` methods whose shares are multiples of ``step``, endpoints included.

    ``1 / step`` must be a whole number ``k``; there are ``C(k + m - 1, m - 1)`` points,
    in lexicographic order of their shares (first method's largest share first).

    >>> simplex_lattice(3, 0.25).shape
    (15, 3)
    >>> simplex_lattice(2, 0.5).tolist()
    [[1.0, 0.0], [0.5, 0.5], [0.0, 1.0]]
    """
    if int(m) != m or m < 1:
        raise LctInputError(f"a lattice needs at least one method, got {m}")
    k = _steps(step)
    n = lattice_size(m, step)
    if n > MAX_LATTICE:
        raise LctInputError(
            f"--step {step:g} gives {n} mixes of {m} methods, more than {MAX_LATTICE}: "
            "use a larger step"
        )
    X = simplex_grid(int(m), k)[0]
    return X[np.lexsort(-X.T[::-1])]


@dataclass(frozen=True, eq=False)
class PayoffObservations:
    """Payoffs measured at mixes: ``values[p, t, i]`` is method ``i``'s mean payoff (−EI)
    over its events in trial ``t`` at mix ``mixes[p]``, from ``counts[p, t, i]`` events
    (NaN and 0 where the method had no event).

    Attributes
    ----------
    methods : tuple of str
    mixes : ndarray (P, M)
    values : ndarray (P, T, M)
    counts : ndarray (P, T, M)
    """

    methods: tuple[str, ...]
    mixes: np.ndarray
    values: np.ndarray
    counts: np.ndarray

    def __post_init__(self) -> None:
        X = np.asarray(self.mixes, dtype=float)
        V = np.asarray(self.values, dtype=float)
        C = np.asarray(self.counts, dtype=float)
        m = len(self.methods)
        if X.ndim != 2 or X.shape[1] != m or V.ndim != 3 or V.shape != C.shape:
            raise LctInputError(
                f"observations need mixes (P, {m}) and values/counts (P, T, {m}), got "
                f"{X.shape}, {V.shape} and {C.shape}"
            )
        if V.shape[0] != X.shape[0] or V.shape[2] != m:
            raise LctInputError(f"values have shape {V.shape}, expected ({X.shape[0]}, T, {m})")
        if np.any(X < -1e-12) or not np.allclose(X.sum(axis=1), 1.0):
            raise LctInputError("every mix must have nonnegative shares summing to 1")
        if np.any(C < 0) or np.any(np.isfinite(V) != (C > 0)):
            raise LctInputError("a value is finite exactly where its count is positive")
        object.__setattr__(self, "methods", tuple(str(s) for s in self.methods))
        object.__setattr__(self, "mixes", X)
        object.__setattr__(self, "values", V)
        object.__setattr__(self, "counts", C)

    def point_means(self) -> tuple[np.ndarray, np.ndarray]:
        """Each method's mean payoff over all its events at each mix, and the event
        counts: arrays (P, M), NaN where the method had no event."""
        n = self.counts.sum(axis=1)
        total = np.where(self.counts > 0, self.values * self.counts, 0.0).sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n > 0, total / n, np.nan), n

    def resample(self, rng: np.random.Generator) -> PayoffObservations:
        """A bootstrap replicate: the trials of every mix drawn again with replacement."""
        P, T, _ = self.values.shape
        idx = rng.integers(0, T, size=(P, T))
        rows = np.arange(P)[:, None]
        return PayoffObservations(
            self.methods, self.mixes, self.values[rows, idx], self.counts[rows, idx]
        )


def _coordinates(X: np.ndarray) -> np.ndarray:
    # the first M - 1 shares chart the simplex (the last share is the rest)
    return np.asarray(X, dtype=float)[..., :-1]


def _exponents(d: int, degree: int) -> list[tuple[int, ...]]:
    return [e for k in range(degree + 1) for e in _compositions(d, k)]


def _compositions(d: int, k: int) -> list[tuple[int, ...]]:
    if d == 0:
        return [()] if k == 0 else []
    return [(a, *rest) for a in range(k, -1, -1) for rest in _compositions(d - 1, k - a)]


def _design(Y: np.ndarray, exps: Sequence[tuple[int, ...]]) -> np.ndarray:
    Y = np.atleast_2d(Y)
    cols = [np.prod(Y ** np.array(e, dtype=float), axis=1) if e else np.ones(len(Y)) for e in exps]
    return np.stack(cols, axis=1)


def _wls(D: np.ndarray, y: np.ndarray, w: np.ndarray) -> np.ndarray:
    sw = np.sqrt(w)
    coef, *_ = np.linalg.lstsq(D * sw[:, None], y * sw, rcond=None)
    return coef


@dataclass(frozen=True, eq=False)
class PayoffFit:
    """A fitted population game ``f̂(x)``: one polynomial in the shares per method.

    Each method's payoff is a polynomial of total degree ``degrees[i]`` in the first
    ``M - 1`` shares, fitted by least squares to the per-trial means weighted by their
    event counts (so, at each mix, to the mean over all of the method's events).  The
    fit assumes the payoff changes smoothly with the mix and uses the mixes where the
    method was used; on the face where a method is absent (``x_i = 0``) its payoff is
    extrapolated from the nearest mixes that use it, which is what an equilibrium's
    invasion condition needs.

    Attributes
    ----------
    methods : tuple of str
    degrees : tuple of int
        Polynomial degree per method (chosen by cross-validation in :func:`fit_payoffs`).
    coef : tuple of ndarray
        Coefficients per method, in the order of :meth:`exponents`.
    r2 : ndarray (M,)
        Weighted R² of each method's fit at the mixes it was fitted to.
    cv_rmse : ndarray (M,)
        Leave-one-mix-out root mean squared error of each method's point means at the
        chosen degree (weighted by events).
    cv_by_degree : ndarray (D + 1, M)
        The same for every degree tried (NaN where a degree had too few mixes).
    points : ndarray (M,)
        Mixes with data per method.
    bootstrap : tuple of PayoffFit
        Refits on bootstrap replicates (trials resampled within mixes), degrees fixed.
    """

    methods: tuple[str, ...]
    degrees: tuple[int, ...]
    coef: tuple[np.ndarray, ...]
    r2: np.ndarray
    cv_rmse: np.ndarray
    cv_by_degree: np.ndarray
    points: np.ndarray
    bootstrap: tuple[PayoffFit, ...] = field(default=())

    @property
    def m(self) -> int:
        return len(self.methods)

    def exponents(self, i: int) -> list[tuple[int, ...]]:
        """The monomials of method ``i``'s polynomial (exponents of the first M−1 shares)."""
        return _exponents(self.m - 1, self.degrees[i])

    def __call__(self, x: ArrayLike) -> np.ndarray:
        """``f̂(x)`` at one mix (shape (M,)) or many (shape (P, M))."""
        X = np.asarray(x, dtype=float)
        Y = np.atleast_2d(_coordinates(X))
        out = np.stack(
            [_design(Y, self.exponents(i)) @ self.coef[i] for i in range(self.m)], axis=1
        )
        return out[0] if X.ndim == 1 else out

    def band(self, x: ArrayLike, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
        """Percentile band of ``f̂(x)`` over the bootstrap refits (lower, upper); NaN
        without refits."""
        X = np.asarray(x, dtype=float)
        if not self.bootstrap:
            nan = np.full(np.shape(self(X)), np.nan)
            return nan, nan
        draws = np.stack([b(X) for b in self.bootstrap])
        a = (1 - level) / 2
        return np.quantile(draws, a, axis=0), np.quantile(draws, 1 - a, axis=0)

    def to_dict(self) -> dict:
        return {
            "methods": list(self.methods),
            "degrees": list(self.degrees),
            "coefficients": [
                {"exponents": [list(e) for e in self.exponents(i)], "values": c.tolist()}
                for i, c in enumerate(self.coef)
            ],
            "r2": self.r2.tolist(),
            "cv_rmse": self.cv_rmse.tolist(),
            "cv_by_degree": self.cv_by_degree.tolist(),
            "points": self.points.tolist(),
            "bootstrap": len(self.bootstrap),
        }


def _method_rows(obs: PayoffObservations, i: int):
    """Rows (mix index, point mean, weight) of method ``i``'s point means."""
    means, n = obs.point_means()
    keep = n[:, i] > 0
    return np.flatnonzero(keep), means[keep, i], n[keep, i]


def _fit_method(Y: np.ndarray, y: np.ndarray, w: np.ndarray, degree: int) -> np.ndarray:
    return _wls(_design(Y, _exponents(Y.shape[1], degree)), y, w)


def _cv_error(Y: np.ndarray, y: np.ndarray, w: np.ndarray, degree: int) -> tuple[float, float]:
    """Leave-one-mix-out weighted mean squared error and its standard error."""
    k = len(_exponents(Y.shape[1], degree))
    if len(y) <= k:
        return math.nan, math.nan
    err = np.empty(len(y))
    for j in range(len(y)):
        keep = np.arange(len(y)) != j
        coef = _fit_method(Y[keep], y[keep], w[keep], degree)
        err[j] = (_design(Y[j : j + 1], _exponents(Y.shape[1], degree)) @ coef)[0] - y[j]
    wn = w / w.sum()
    mse = float(np.sum(wn * err**2))
    spread = float(np.sqrt(np.sum(wn * (err**2 - mse) ** 2) * len(y) / max(len(y) - 1, 1)))
    return mse, spread / math.sqrt(len(y))


def _r2(y: np.ndarray, yhat: np.ndarray, w: np.ndarray) -> float:
    mean = np.average(y, weights=w)
    tot = float(np.sum(w * (y - mean) ** 2))
    res = float(np.sum(w * (y - yhat) ** 2))
    return 1.0 - res / tot if tot > 0 else (1.0 if res <= 1e-24 else 0.0)


def _fit_fixed(obs: PayoffObservations, degrees: Sequence[int]) -> tuple[np.ndarray, ...]:
    Y = _coordinates(obs.mixes)
    coefs = []
    for i, d in enumerate(degrees):
        rows, y, w = _method_rows(obs, i)
        coefs.append(_fit_method(Y[rows], y, w, d))
    return tuple(coefs)


def fit_payoffs(
    obs: PayoffObservations,
    *,
    max_degree: int = 3,
    degree: int | None = None,
    bootstrap: int = 200,
    seed=None,
) -> PayoffFit:
    """Fit a population game to payoffs measured on a lattice of mixes.

    Parameters
    ----------
    obs : PayoffObservations
    max_degree : int
        Largest polynomial degree tried (a degree needs more mixes with data than it has
        coefficients).
    degree : int, optional
        Use this degree for every method instead of choosing by cross-validation.
    bootstrap : int
        Bootstrap refits (trials resampled within each mix), for bands and intervals.
    seed : int, Generator or None
        Seeds the bootstrap.

    Returns
    -------
    PayoffFit
        The degree of each method is the smallest whose leave-one-mix-out error is within
        one standard error of the smallest error over the degrees tried (the one-standard-
        error rule: the simplest model the data cannot tell from the best).

    Raises
    ------
    LctInputError
        When a method has no data at all, or too few mixes for a constant.
    """
    if int(max_degree) != max_degree or max_degree < 0:
        raise LctInputError(f"max_degree must be a nonnegative integer, got {max_degree}")
    if degree is not None and (int(degree) != degree or degree < 0):
        raise LctInputError(f"degree must be a nonnegative integer, got {degree}")
    if int(bootstrap) != bootstrap or bootstrap < 0:
        raise LctInputError(f"bootstrap must be a nonnegative integer, got {bootstrap}")
    m = len(obs.methods)
    Y = _coordinates(obs.mixes)
    top = int(max_degree if degree is None else degree)
    cv = np.full((top + 1, m), np.nan)
    degrees, coefs, r2, points = [], [], np.zeros(m), np.zeros(m, dtype=int)
    for i in range(m):
        rows, y, w = _method_rows(obs, i)
        points[i] = len(rows)
        if len(rows) == 0:
            raise LctInputError(f"method {obs.methods[i]} was not used at any mix")
        se = np.full(top + 1, np.nan)
        for d in range(top + 1):
            cv[d, i], se[d] = _cv_error(Y[rows], y, w, d)  # mean squared errors
        if degree is not None:
            if len(rows) <= len(_exponents(m - 1, int(degree))) - 1:
                raise LctInputError(
                    f"method {obs.methods[i]} has data at {len(rows)} mixes: too few for "
                    f"degree {degree}"
                )
            d_i = int(degree)
        elif np.all(np.isnan(cv[:, i])):
            d_i = 0  # one mix: a constant
        else:
            best = int(np.nanargmin(cv[:, i]))
            limit = cv[best, i] + (0.0 if np.isnan(se[best]) else se[best])
            d_i = next(d for d in range(top + 1) if cv[d, i] <= limit)
        coef = _fit_method(Y[rows], y, w, d_i)
        yhat = _design(Y[rows], _exponents(m - 1, d_i)) @ coef
        degrees.append(d_i)
        coefs.append(coef)
        r2[i] = _r2(y, yhat, w)
    cv = np.sqrt(cv)  # reported as root mean squared errors
    chosen = np.array([cv[d, i] for i, d in enumerate(degrees)])
    base = PayoffFit(obs.methods, tuple(degrees), tuple(coefs), r2, chosen, cv, points)
    if bootstrap == 0:
        return base
    rng = generator(seed)
    reps = []
    for _ in range(int(bootstrap)):
        sample = obs.resample(rng)
        reps.append(
            PayoffFit(
                obs.methods, base.degrees, _fit_fixed(sample, base.degrees), r2, chosen, cv, points
            )
        )
    return PayoffFit(obs.methods, base.degrees, base.coef, r2, chosen, cv, points, tuple(reps))


# ---------------------------------------------------------------------------------------
# Equilibria of a population game and their stability


def replicator_growth(f: Callable[[np.ndarray], np.ndarray], x: ArrayLike) -> np.ndarray:
    """Eigenvalues of the replicator dynamic's Jacobian at ``x`` on the simplex's tangent
    space, by central differences.

    All real parts negative: ``x`` is asymptotically stable; one positive: unstable.  At
    a boundary mix the eigenvalues include the invasion rates ``f_k(x) − x·f(x)`` of the
    absent methods.
    """
    x = np.asarray(x, dtype=float)

    def velocity(z: np.ndarray) -> np.ndarray:
        g = f(z)
        return z * (g - z @ g)

    return tangent_eigenvalues(numeric_jacobian(velocity, x))


def _face_roots(f, support: Sequence[int], m: int, grid: int, tol: float) -> list[np.ndarray]:
    """Mixes in the relative interior of the face ``support`` where every method of the
    support earns the same: roots of ``f_s(x) - f_{s_0}(x)`` (s in the support)."""
    from scipy.optimize import brentq, least_squares  # only when a face is solved

    S = list(support)
    k = len(S)

    def mixes(T: np.ndarray) -> np.ndarray:
        T = np.atleast_2d(T)
        X = np.zeros((len(T), m))
        X[:, S] = np.concatenate([T, 1.0 - T.sum(axis=1, keepdims=True)], axis=1)
        return X

    def gaps(T: np.ndarray) -> np.ndarray:
        v = np.atleast_2d(f(mixes(T)))[:, S]
        return v[:, 1:] - v[:, :1]

    if k == 2:
        # the brackets run from vertex to vertex: a root between a vertex and the first
        # grid point (an equilibrium a share of 1e-4 from a pure one) is bracketed too
        ts = np.linspace(0.0, 1.0, grid * 10 + 1)
        g = gaps(ts[:, None])[:, 0]
        roots = list(ts[1:-1][np.abs(g[1:-1]) <= tol])
        for j in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0):
            roots.append(brentq(lambda t: gaps(np.array([[t]]))[0, 0], ts[j], ts[j + 1]))
        return list(mixes(np.array(roots)[:, None])) if roots else []
    # k >= 3: least squares from the grid points of the face where the gaps are smallest
    pts = simplex_lattice(k, 1.0 / grid)
    pts = pts[np.all(pts > 0, axis=1)]
    if len(pts) == 0:
        return []
    norms = np.linalg.norm(gaps(pts[:, :-1]), axis=1)
    out = []
    for p in pts[np.argsort(norms)[: max(8, 4 * k)]]:
        sol = least_squares(
            lambda t: gaps(t)[0], p[:-1], bounds=(0.0, 1.0), xtol=1e-14, ftol=1e-14, gtol=1e-14
        )
        t = sol.x
        if t.sum() <= 1.0 and np.linalg.norm(gaps(t)[0]) <= tol:
            out.append(mixes(t)[0])
    return out


def population_equilibria(
    fit: PayoffFit | Callable[[np.ndarray], np.ndarray],
    m: int | None = None,
    *,
    grid: int = 60,
    tol: float = 1e-9,
    level: float = 0.95,
) -> tuple[RestPoint, ...]:
    """Every Nash equilibrium of a population game, with its replicator stability.

    ``x*`` is an equilibrium when every method in its support earns the largest payoff:
    ``f_i(x*) = max_k f_k(x*)`` for ``x*_i > 0``.  Each support face is solved in turn:
    vertices directly, edges by bracketing sign changes of the payoff difference on a
    fine grid (Brent's method), larger faces by least squares from the grid points where
    the differences are smallest; a solution is kept when no absent method earns more.

    Parameters
    ----------
    fit : PayoffFit or callable
        The game: a fit (its bootstrap refits give intervals) or any ``f`` mapping mixes
        of shape (P, M) to payoffs (P, M) and one mix (M,) to (M,).
    m : int, optional
        Number of methods, for a callable.
    grid : int
        Grid resolution per face (an edge is scanned at ``10 * grid`` points).
    tol : float
        Tolerance on payoff differences, relative to the payoffs' range over the simplex.
    level : float
        Level of the bootstrap intervals.

    Returns
    -------
    tuple of RestPoint
        ``kind="population-game"``; ``stability`` from the replicator Jacobian's
        eigenvalues (``growth``: the largest real part), ``residual`` the largest payoff
        gap within the support, ``ci`` the bootstrap percentile interval of each share
        (None without refits), ``note`` the share of refits that have the equilibrium.
        Stable ones first.
    """
    f = fit if not isinstance(fit, PayoffFit) else fit.__call__
    if isinstance(fit, PayoffFit):
        m = fit.m
    if m is None or m < 1:
        raise LctInputError("population_equilibria needs the number of methods")
    m = int(m)
    scale = payoff_span(f(simplex_lattice(m, 1.0 / min(grid, 20))))
    atol = tol * scale
    found: list[tuple[np.ndarray, tuple[int, ...]]] = []
    for k in range(1, m + 1):
        for S in itertools.combinations(range(m), k):
            if k == 1:
                cands = [np.eye(m)[S[0]]]
            else:
                cands = _face_roots(f, S, m, grid, atol)
            for x in cands:
                v = f(x)
                best = max(v[list(S)])
                if np.max(v) <= best + max(atol, 1e-12 * scale) and not any(
                    np.max(np.abs(x - y)) <= 1e-7 for y, _ in found
                ):
                    found.append((x, S))
    out = []
    for x, S in found:
        v = f(x)
        eig = replicator_growth(f, x)
        growth = float(np.max(eig.real)) if eig.size else 0.0
        stability = classify_growth(growth, scale)
        ci, share = None, ""
        if isinstance(fit, PayoffFit) and fit.bootstrap:
            ci, share = _bootstrap_interval(fit, x, S, 1e3 * atol, level)
        out.append(
            RestPoint(
                mix=tuple(float(a) for a in x),
                kind="population-game",
                stability=stability,
                growth=growth,
                residual=float(np.ptp(v[list(S)])),
                ci=ci,
                support=S,
                note=share,
            )
        )
    return order_points(out)


def _polish(f, S: Sequence[int], m: int, x0: np.ndarray, atol: float) -> np.ndarray | None:
    """The equilibrium of ``f`` on the face ``S`` nearest ``x0`` (least squares from it),
    or None when there is none there."""
    from scipy.optimize import least_squares  # only when a face is solved

    S = list(S)
    if len(S) == 1:
        x = np.eye(m)[S[0]]
    else:

        def gap(t: np.ndarray) -> np.ndarray:
            x = np.zeros(m)
            x[S] = np.append(t, 1.0 - t.sum())
            v = f(x)[S]
            return v[1:] - v[0]

        sol = least_squares(gap, x0[S][:-1], bounds=(0.0, 1.0), xtol=1e-14, ftol=1e-14)
        x = np.zeros(m)
        x[S] = np.append(sol.x, 1.0 - sol.x.sum())
        if np.any(x[S] <= 0) or np.linalg.norm(gap(sol.x)) > atol:
            return None
    v = f(x)
    return x if np.max(v) <= np.max(v[S]) + atol else None


def _bootstrap_interval(fit: PayoffFit, x: np.ndarray, S, atol: float, level: float):
    """Percentile interval of each share over the refits' equilibria on the same support
    near ``x``, and the share of refits that have one."""
    near = [
        y
        for b in fit.bootstrap
        if (y := _polish(b.__call__, S, fit.m, x, atol)) is not None
        and 0.5 * np.abs(y - x).sum() <= 0.25
    ]
    if not near:
        return None, f"found in 0 of {len(fit.bootstrap)} bootstrap refits"
    arr = np.array(near)
    a = (1 - level) / 2
    lo, hi = np.quantile(arr, a, axis=0), np.quantile(arr, 1 - a, axis=0)
    ci = tuple((float(p), float(q)) for p, q in zip(lo, hi, strict=True))
    return ci, f"found in {len(near)} of {len(fit.bootstrap)} bootstrap refits"


# ---------------------------------------------------------------------------------------
# Where learners facing a population game land


@dataclass(frozen=True, eq=False)
class PopulationRewards:
    """Rewards of a population game for the frozen-mix response of learners.

    A learner using method ``i`` when the population plays ``x`` gets ``f̂_i(x)`` (the fit)
    plus a deviation drawn from those measured for method ``i`` at the lattice mixes
    nearest ``x`` where ``i`` was used (each measured payoff minus that mix's mean for the
    method; a mixture of the ``M`` nearest mixes weighted by inverse distance,
    :meth:`mixture`).  So the rewards keep the measured spread *and shape*
    (−EI is bounded and skewed; a constant-step learner with a large step ρ compares
    nearly single rewards, so the shape matters), while their mean follows the fit
    between the lattice mixes.  The opponent's method does not enter: ``f̂_i(x)`` already
    averages over the opponents a population at ``x`` sends.  It implements
    :class:`lctgames.learning.restpoints.frozen.MixDependentRewards`.

    Attributes
    ----------
    fit : PayoffFit
    mixes : ndarray (P, M)
        The lattice mixes where payoffs were measured.
    deviations : ndarray (P, M, K)
        ``K`` measured deviations per mix and method (drawn with replacement from its
        events; NaN rows where a method had no event).
    """

    fit: PayoffFit
    mixes: np.ndarray
    deviations: np.ndarray

    def __post_init__(self) -> None:
        X = np.asarray(self.mixes, dtype=float)
        D = np.asarray(self.deviations, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.fit.m or D.ndim != 3 or D.shape[:2] != X.shape:
            raise LctInputError(
                f"the deviations need shape (P, {self.fit.m}, K) for mixes (P, {self.fit.m}), "
                f"got {D.shape} and {X.shape}"
            )
        have = np.all(np.isfinite(D), axis=2)
        if np.any(~have.any(axis=0)):
            raise LctInputError("every method needs measured payoffs at some mix")
        object.__setattr__(self, "mixes", X)
        object.__setattr__(self, "deviations", np.where(have[..., None], D, np.nan))

    def mixture(self, X: np.ndarray) -> np.ndarray:
        """The deviations at each mix of ``X`` (P', M): for each method, a mixture of the
        deviations measured at the ``M`` nearest lattice mixes where it was used, weighted
        by inverse TV distance (linear interpolation between two neighbours on an edge),
        as ``K`` values, shape (P', M, K)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        P, m, K = len(X), self.fit.m, self.deviations.shape[2]
        d = 0.5 * np.abs(X[:, None, :] - self.mixes[None, :, :]).sum(axis=2)  # (P', P)
        out = np.empty((P, m, K))
        for i in range(m):
            have = np.flatnonzero(np.isfinite(self.deviations[:, i, 0]))
            near = np.argsort(d[:, have], axis=1)[:, :m]  # (P', <= m)
            dist = np.take_along_axis(d[:, have], near, axis=1)
            w = np.where(
                dist[:, :1] < 1e-12, (dist < 1e-12).astype(float), 1.0 / np.maximum(dist, 1e-12)
            )
            w /= w.sum(axis=1, keepdims=True)
            # take the first round(w K) draws of each neighbour (its draws are independent)
            counts = np.floor(np.cumsum(w, axis=1) * K + 0.5).astype(int)
            counts = np.diff(np.concatenate([np.zeros((P, 1), int), counts], axis=1), axis=1)
            for r in range(P):
                parts = [
                    self.deviations[have[near[r, j]], i, : counts[r, j]]
                    for j in range(near.shape[1])
                ]
                mix = np.concatenate(parts)
                out[r, i] = mix - mix.mean()  # the fit alone sets the mean
        return out

    @property
    def low(self) -> float:
        """A lower bound of the rewards: the smallest fitted payoff on the lattice plus
        the most negative measured deviation."""
        return float(np.min(self.fit(self.mixes)) + np.nanmin(self.deviations))

    def at(self, mixes: np.ndarray) -> _RewardsAtMixes:
        X = np.atleast_2d(np.asarray(mixes, dtype=float))
        return _RewardsAtMixes(self.fit(X), self.mixture(X), self.low)


@dataclass(frozen=True, eq=False)
class _RewardsAtMixes:
    """The reward model at fixed mixes (the first axis of the agents' arrays): the fitted
    mean plus a measured deviation picked by the round's uniform draw."""

    mean: np.ndarray  # (P, M)
    deviations: np.ndarray  # (P, M, K)
    low: float

    def noise(self, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
        return rng.random(shape)

    def values(self, own: np.ndarray, opp: np.ndarray, z: np.ndarray | None) -> np.ndarray:
        P, M, K = self.deviations.shape
        flat = own.reshape(P, -1)
        r = np.take_along_axis(self.mean, flat, axis=1)
        if z is not None:
            k = np.minimum((np.reshape(z, (P, -1)) * K).astype(np.intp), K - 1)
            r = r + self.deviations[np.arange(P)[:, None], flat, k]
        return r.reshape(own.shape)


def predict_landing(
    fit: PayoffFit,
    learner,
    rewards: PopulationRewards,
    *,
    start: ArrayLike | None = None,
    seed=None,
    progress=None,
    **settings,
):
    """Where a population of constant-step learners facing the population game lands.

    The fixed points ``x = F(x)`` of the learners' frozen-mix response
    (:func:`lctgames.learning.restpoints.q_learning.q_rest_points`), where a learner
    facing a population frozen at ``x`` gets the rewards of ``rewards`` at ``x``; the
    landing point is the stable fixed point the mean flow reaches from ``start``.  For a
    world whose payoffs do not depend on the mix this is the prediction of
    :func:`lctgames.learning.restpoints.predict` for its matrix game.

    Parameters
    ----------
    fit : PayoffFit
    learner : QLearner
        The learners (thesis Algorithm 1: ρ, γ, β of the world's EI selector).
    rewards : PopulationRewards
    start : array_like, optional
        The mix the population starts from (default uniform).
    seed : int, Generator or None
    progress : callable, optional
    **settings
        Passed to ``q_rest_points`` (``learners``, ``batches``, ``grid``, ...).

    Returns
    -------
    lctgames.learning.restpoints.Prediction
    """
    m = fit.m
    centre = fit(np.full(m, 1.0 / m))
    # the learners' context and the perturbed best-response seeds take one matrix: the
    # game a population at the centre of the simplex faces (the rewards follow the mix)
    A = np.repeat(centre[:, None], m, axis=1)
    game = MatrixGame.symmetric(A, methods=fit.methods)
    return q_rest_points(
        game, learner, rewards=rewards, start=start, seed=seed, progress=progress, **settings
    )
