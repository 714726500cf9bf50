"""Density–performance law of a swarm: fit Π(N) = a·N^b·e^(cN) (+ d) to measured data.

Hamann's swarm calculus models the performance of a swarm of N agents in a fixed area as
a cooperation term times an interference term: cooperation ``C(N) = a₁·N^b`` (b > 0)
grows with the group, the share of time free of interference ``a₂·e^(cN)`` (c < 0)
shrinks, and their product

    Π(N) = a·N^b·e^(cN),     a > 0, b > 0, c < 0,

rises, peaks at the best group size ``N* = −b/c`` (where dΠ/dN = a·N^(b−1)·e^(cN)·(b + cN)
vanishes) and decays.  With ``offset=True`` a constant ``d`` is added (a baseline that does
not depend on the group; N* is unchanged).  In Hamann's decomposition the interference term
is ``I(N) = a₂·e^(cN) + d`` and ``Π = C·(I − d)``, so his ``d`` does not appear in Π; the
offset here is an additive baseline of the measured performance.

:func:`fit_density` fits one series by bounded nonlinear least squares
(:func:`scipy.optimize.curve_fit`, trust-region reflective) and bootstraps the trials within
each group size for confidence intervals of a, b, c, d, N* and the peak Π(N*);
:func:`fit_density_series` fits every series (e.g. every selector) of a
:class:`DensityData`, which :func:`read_density` reads from a sweep's JSON Lines records
(:func:`lctgames.sweep.read_records`) or from a CSV file of ``series,size,value`` rows
(the observations and their readers live in :mod:`lctgames.experiments.density_data`, re-exported
here).

Examples
--------
>>> import numpy as np
>>> n = np.repeat([2, 5, 10, 20, 40, 60], 5)
>>> y = productivity(n, 3.0, 1.5, -0.05) * (1 + 0.02 * np.sin(np.arange(n.size)))
>>> fit = fit_density(n, y, bootstrap=50, seed=1)
>>> round(fit.n_star), round(fit.params["b"], 1)
(30, 1.5)

References
----------
H. Hamann, "Towards swarm calculus: universal properties of swarm performance and
collective decisions", ANTS 2012, LNCS 7461, pp. 168–179, Springer, 2012.

H. Hamann, "Towards swarm calculus: urn models of collective decisions and universal
properties of swarm performance", Swarm Intelligence 7(2–3), pp. 145–172, 2013.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback, part
from lctgames.core.validation import NON_NEGATIVE_INT, SEED, Rule, concrete_seed
from lctgames.errors import LctInputError

# the observations and their readers live in lctgames.experiments.density_data; re-exported here
from lctgames.experiments.density_data import (
    TASK_FIELDS,
    DensityData,
    density_data,
    density_from_cells,
    density_from_records,
    read_density,
)
from lctgames.sweep import run_seed

#: A confidence level.
LEVEL = Rule(low=0.0, high=1.0, low_open=True, high_open=True)

__all__ = [
    "MODEL",
    "TASK_FIELDS",
    "productivity",
    "best_size",
    "DensityData",
    "density_data",
    "density_from_records",
    "read_density",
    "LackOfFit",
    "DensityFit",
    "fit_density",
    "fit_density_series",
    "density_from_cells",
    "fit_sweep_cells",
    "min_replicates",
]

#: The model, as printed in reports.
MODEL = "a*N^b*exp(c*N)"

# b >= _EPS and c <= -_EPS (in units of the largest size) make the bounds b > 0, c < 0
# strict; a parameter that ends within _AT_BOUND of its bound is reported as at the bound.
_EPS = 1e-9
_AT_BOUND = 1e-6
# Grid of (b, c·N_max) for starting values: N*/N_max = b/|c·N_max| from 0.04 to 15.
_GRID_B = (0.3, 0.7, 1.5, 3.0)
_GRID_G = (-0.2, -0.5, -1.0, -2.0, -4.0, -8.0)
_METHOD = (
    "bounded nonlinear least squares (scipy.optimize.curve_fit, trf) on the group means "
    "weighted by their trial counts (= least squares over all trials); starts from a "
    "log-linear fit and a (b, c) grid; percentile bootstrap over trials within each size"
)


# ---------------------------------------------------------------------------------------
# The model


def productivity(
    n: ArrayLike,
    a: float | np.ndarray,
    b: float | np.ndarray,
    c: float | np.ndarray,
    d: float | np.ndarray = 0.0,
) -> np.ndarray | float:
    """Hamann's swarm performance Π(N) = a·N^b·e^(cN) + d.

    Parameters
    ----------
    n : array-like
        Group sizes (> 0).
    a, b, c : float or ndarray
        Scale, cooperation exponent and interference rate (a > 0, b > 0, c < 0 in a fit);
        arrays broadcast against ``n`` (one curve per row of parameters).
    d : float or ndarray, optional
        Additive offset (0 for Hamann's model).

    Returns
    -------
    ndarray or float

    References
    ----------
    Hamann, ANTS 2012, §2; Hamann, Swarm Intelligence 7 (2013), §3.
    """
    x = np.asarray(n, dtype=float)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        return a * np.exp(b * np.log(x) + c * x) + d


def best_size(b: float, c: float) -> float:
    """The group size that maximises Π(N): ``N* = −b/c`` (b > 0, c < 0).

    Examples
    --------
    >>> best_size(1.5, -0.05)
    30.0
    """
    if not (b > 0 and c < 0):
        raise ValueError(f"N* = -b/c needs b > 0 and c < 0, got b={b}, c={c}")
    return float(-b / c)


# Internally the fit runs on s = N / S (S = the largest size) with theta = (log a', b, g[, d]),
# a' = a·S^b and g = c·S: the exponents stay O(1) whatever the units of N, and a > 0 holds
# by construction.


def _core(s, alpha, b, g):
    return np.exp(np.minimum(alpha + b * np.log(s) + g * s, 700.0))


def _f3(s, alpha, b, g):
    return _core(s, alpha, b, g)


def _f4(s, alpha, b, g, d):
    return _core(s, alpha, b, g) + d


def _j3(s, alpha, b, g):
    h = _core(s, alpha, b, g)
    return np.column_stack([h, h * np.log(s), h * s])


def _j4(s, alpha, b, g, d):
    return np.column_stack([_j3(s, alpha, b, g), np.ones_like(s)])


def _natural(theta: np.ndarray, scale: float) -> np.ndarray:
    """(log a', b, g[, d]) on s = N/S  ->  (a, b, c[, d]) on N."""
    out = np.array(theta, dtype=float)
    with np.errstate(over="ignore", under="ignore"):
        out[..., 0] = np.exp(theta[..., 0] - theta[..., 1] * math.log(scale))
    out[..., 2] = theta[..., 2] / scale
    return out


# ---------------------------------------------------------------------------------------
# Fit


@dataclass(frozen=True)
class LackOfFit:
    """The classical lack-of-fit F test (pure error from the replicate trials).

    ``F = (SS_lof / (m − k)) / (SS_pe / (n − m))`` with m group sizes, k parameters and n
    trials; a small ``p_value`` says the model misses the shape of the group means by more
    than the trial-to-trial noise explains.
    """

    f: float
    df_lof: int
    df_pe: int
    p_value: float
    ss_lof: float
    ss_pe: float


@dataclass(frozen=True, eq=False)
class DensityFit:
    """Π(N) = a·N^b·e^(cN) (+ d) fitted to one series, with how it was made.

    Attributes
    ----------
    series, source : str
    offset : bool
        Whether the offset d was fitted.
    params : dict of str to float
        ``a``, ``b``, ``c`` (and ``d``).
    ci : dict of str to (low, high), or None
        Percentile bootstrap intervals at ``level`` (None without a bootstrap).
    n_star : float
        Best group size −b/c; ∞ when c ended at its bound 0 (no interference detected in
        the measured sizes: the maximum lies beyond them), NaN when there is no peak: b
        ended at its bound too, or the group means are all equal (:attr:`flat`).
    n_star_ci : (low, high) or None
        Bootstrap replicates with c at its bound count as N* = ∞.  None without enough
        replicates for the level (:func:`min_replicates`), as are ``ci`` and ``peak_ci``.
    n_star_in_range : bool
        Whether N* lies within the measured sizes (otherwise it is an extrapolation).
    peak : float
        Π(N*) (∞ or NaN with N*).
    peak_ci : (low, high) or None
    at_bounds : tuple of str
        Parameters that ended at their bound (``b`` ~ 0: no cooperation gain detected;
        ``c`` ~ 0: no interference detected, N* unbounded).
    r2 : float or None
        1 − SSE/SST over the trials (None when all values are equal).
    r2_means : float or None
        The same over the group means (weighted by their trial counts): the share of the
        between-size variation the curve explains.
    rmse : float
        Root mean squared residual over the trials.
    lack_of_fit : LackOfFit or None
        None when no size has replicate trials.
    max_abs_z : float or None
        Largest |group mean − fit| / s.e. over sizes with a positive s.e.
    sizes, values, residuals : ndarray
        Per trial.
    group_sizes, group_counts, group_means, group_sems, group_residuals : ndarray
        Per distinct size (s.e. = sample s.d. / √n; NaN with one trial).
    boot_params : ndarray, shape (B_ok, k)
        The bootstrap replicates' parameters (columns as ``params``).
    bootstrap : int
        Bootstrap replicates requested.
    boot_failed : int
        Replicates whose fit did not converge (left out of the intervals).
    level : float
    seed : int or None
    method : str
    flat : bool
        The group means are all equal (to rounding): performance does not vary with the
        group size in these data, so there is no peak (N* and the peak are NaN, and no
        interval is given for them).
    """

    series: str
    source: str
    offset: bool
    params: dict
    ci: dict | None
    n_star: float
    n_star_ci: tuple | None
    n_star_in_range: bool
    peak: float
    peak_ci: tuple | None
    at_bounds: tuple
    r2: float | None
    r2_means: float | None
    rmse: float
    lack_of_fit: LackOfFit | None
    max_abs_z: float | None
    sizes: np.ndarray
    values: np.ndarray
    residuals: np.ndarray
    group_sizes: np.ndarray
    group_counts: np.ndarray
    group_means: np.ndarray
    group_sems: np.ndarray
    group_residuals: np.ndarray
    boot_params: np.ndarray
    bootstrap: int
    boot_failed: int
    level: float
    seed: int | None
    method: str = _METHOD
    model: str = MODEL
    flat: bool = False

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names in column order of ``boot_params``."""
        return tuple(self.params)

    def predict(self, n):
        """Π at group sizes ``n`` with the fitted parameters."""
        return productivity(n, **self.params)

    def band(self, n, level: float | None = None):
        """Pointwise percentile bootstrap band of Π at sizes ``n``.

        Returns
        -------
        (low, high) : ndarrays
            At ``level`` (default: the fit's level).

        Raises
        ------
        ValueError
            When the fit has no bootstrap replicates.
        """
        if len(self.boot_params) == 0:
            raise ValueError("the fit has no bootstrap replicates (bootstrap=0)")
        level = self.level if level is None else float(level)
        n = np.asarray(n, dtype=float)
        p = self.boot_params
        d = p[:, 3:4] if self.offset else 0.0
        curves = productivity(n[None, :], p[:, 0:1], p[:, 1:2], p[:, 2:3], d)
        q = (1 - level) / 2
        return np.quantile(curves, q, axis=0), np.quantile(curves, 1 - q, axis=0)

    def to_dict(self, trials: bool = False) -> dict:
        """JSON-ready summary (per-trial residuals too with ``trials=True``)."""
        out = {
            "series": self.series,
            "source": self.source,
            "model": self.model + (" + d" if self.offset else ""),
            "offset": self.offset,
            "params": dict(self.params),
            "ci": None if self.ci is None else {k: list(v) for k, v in self.ci.items()},
            "n_star": self.n_star,
            "n_star_ci": None if self.n_star_ci is None else list(self.n_star_ci),
            "n_star_in_range": self.n_star_in_range,
            "peak": self.peak,
            "peak_ci": None if self.peak_ci is None else list(self.peak_ci),
            "at_bounds": list(self.at_bounds),
            "r2": self.r2,
            "r2_means": self.r2_means,
            "rmse": self.rmse,
            "lack_of_fit": None if self.lack_of_fit is None else vars(self.lack_of_fit).copy(),
            "max_abs_z": self.max_abs_z,
            "trials": int(len(self.values)),
            "groups": [
                {
                    "size": float(s),
                    "trials": int(k),
                    "mean": float(m),
                    "sem": float(e),
                    "fitted": float(m - r),
                    "residual": float(r),
                }
                for s, k, m, e, r in zip(
                    self.group_sizes,
                    self.group_counts,
                    self.group_means,
                    self.group_sems,
                    self.group_residuals,
                    strict=True,
                )
            ],  # fmt: skip
            "bootstrap": self.bootstrap,
            "boot_failed": self.boot_failed,
            "level": self.level,
            "seed": self.seed,
            "method": self.method,
            "flat": self.flat,
        }
        if trials:
            out["trial_residuals"] = [
                {"size": float(s), "value": float(v), "residual": float(r)}
                for s, v, r in zip(self.sizes, self.values, self.residuals, strict=True)
            ]
        return out


def _amplitude(s, ybar, w, b, g, offset):
    """For fixed (b, g) the model is linear in a' (and d): weighted least squares."""
    h = _core(s, 0.0, b, g)
    if offset:
        X = np.column_stack([h, np.ones_like(h)]) * np.sqrt(w)[:, None]
        coef, *_ = np.linalg.lstsq(X, ybar * np.sqrt(w), rcond=None)
        amp, d = coef
    else:
        amp, d = float(np.sum(w * h * ybar) / np.sum(w * h * h)), 0.0
    if not (amp > 0 and math.isfinite(amp)):
        return None
    theta = [math.log(amp), b, g] + ([d] if offset else [])
    sse = float(np.sum(w * (ybar - amp * h - d) ** 2))
    return np.array(theta), sse


def _starts(s, ybar, w, offset, how_many: int = 3) -> list[np.ndarray]:
    """Starting values: a weighted log-linear fit of log Π = log a + b log N + cN (when the
    means are positive), then the best points of a (b, c) grid; a (and d) by linear least
    squares at each."""
    cands = []
    if np.all(ybar > 0):
        X = np.column_stack([np.ones_like(s), np.log(s), s]) * np.sqrt(w)[:, None]
        coef, *_ = np.linalg.lstsq(X, np.log(ybar) * np.sqrt(w), rcond=None)
        b0 = float(np.clip(coef[1], 0.05, 20.0))
        g0 = float(np.clip(coef[2], -50.0, -0.05))
        got = _amplitude(s, ybar, w, b0, g0, offset)
        if got is not None:
            cands.append(got)
    grid = [_amplitude(s, ybar, w, b, g, offset) for b in _GRID_B for g in _GRID_G]
    cands += sorted((c for c in grid if c is not None), key=lambda c: c[1])
    return [theta for theta, _ in cands[:how_many]]


def _fit_means(s, ybar, w, offset, starts):
    """Best curve_fit over the starting values: (theta, weighted SSE of the means)."""
    from scipy.optimize import OptimizeWarning, curve_fit  # ~0.5 s to import: only to fit

    f, jac = (_f4, _j4) if offset else (_f3, _j3)
    k = 4 if offset else 3
    lower = [-np.inf, _EPS, -np.inf] + [-np.inf] * (k - 3)
    upper = [np.inf, np.inf, -_EPS] + [np.inf] * (k - 3)
    sigma = 1.0 / np.sqrt(w)
    best = None
    for p0 in starts:
        p0 = np.array(p0, dtype=float)
        p0[1] = max(p0[1], 10 * _EPS)
        p0[2] = min(p0[2], -10 * _EPS)
        try:
            # a start far off may overflow on the way (exp is capped): not the user's concern
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore", OptimizeWarning)
                warnings.simplefilter("ignore", RuntimeWarning)
                theta, _ = curve_fit(
                    f, s, ybar, p0=p0, sigma=sigma, bounds=(lower, upper), jac=jac,
                    method="trf", x_scale="jac", max_nfev=2000,
                )  # fmt: skip
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            continue
        sse = float(np.sum(w * (ybar - f(s, *theta)) ** 2))
        if math.isfinite(sse) and (best is None or sse < best[1]):
            best = (theta, sse)
    return best


def min_replicates(level: float) -> int:
    """Bootstrap replicates a percentile interval at ``level`` needs: ``B·(1 − level)/2 ≥ 1``,
    so that each tail holds a replicate (fewer give the range of the replicates, not an
    interval at that level).

    >>> min_replicates(0.95), min_replicates(0.9)
    (40, 20)
    """
    return math.ceil(round(2.0 / (1.0 - float(level)), 9))


def _unscale(theta: np.ndarray, yscale: float) -> np.ndarray:
    """Parameters fitted to ``values / yscale`` as those of the values themselves (the
    model is linear in a and d: log a' shifts by log yscale, d scales)."""
    out = np.array(theta, dtype=float)
    out[..., 0] += math.log(yscale)
    if out.shape[-1] == 4:
        out[..., 3] *= yscale
    return out


def _quantiles(x: np.ndarray, level: float) -> tuple[float, float]:
    # inverted_cdf picks observed values: no interpolation towards an infinite N*
    q = (1 - level) / 2
    lo, hi = np.quantile(x, [q, 1 - q], method="inverted_cdf")
    return float(lo), float(hi)


def _star_and_peak(p: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """N* = −b/c and Π(N*) for each row of natural parameters; where c is at its bound
    (no interference detected) the maximum lies beyond any size: N* = Π(N*) = ∞."""
    p = np.atleast_2d(p)
    b, c = p[:, 1], p[:, 2]
    free = c * scale < -_AT_BOUND
    star = np.where(free, -b / np.where(free, c, -1.0), np.inf)
    d = p[:, 3] if p.shape[1] == 4 else 0.0
    safe = np.where(free, star, 1.0)
    peak = np.where(free, productivity(safe, p[:, 0], b, c, d), np.inf)
    return star, peak


def fit_density(
    sizes,
    values=None,
    *,
    offset: bool = False,
    bootstrap: int = 1000,
    level: float = 0.95,
    seed=0,
    series: str | None = None,
    progress: ProgressCallback | None = None,
) -> DensityFit:
    """Fit Hamann's productivity law Π(N) = a·N^b·e^(cN) (+ d) to one series.

    The parameters minimise the squared error over all trials (computed on the group means
    weighted by their trial counts, which has the same minimum) with
    :func:`scipy.optimize.curve_fit` under the bounds a > 0, b > 0, c < 0 (d free), from
    several starting values: a weighted log-linear least-squares fit of
    log ȳ = log a + b·log N + c·N (when every group mean is positive) and the best points of
    a grid over (b, c), with a (and d) solved linearly at each.  Confidence intervals come
    from a percentile bootstrap that resamples the trials within each group size.

    Parameters
    ----------
    sizes : array-like or DensityData
        Group size of each trial, or a :class:`DensityData` (then ``values`` is None and a
        data set of several series needs ``series``).
    values : array-like, optional
        Performance of each trial.
    offset : bool
        Also fit an additive offset d.
    bootstrap : int
        Bootstrap replicates (0: point fit only, no intervals).  Needs at least 2 trials
        at every group size.
    level : float
        Confidence level of the intervals, in (0, 1).
    seed : int, numpy.random.Generator or None
        Randomness of the bootstrap (:func:`lctgames.core.validation.concrete_seed`: a
        Generator gives one integer drawn from it, which the result records).
    series : str, optional
        The series to fit (of a DensityData); also names the result.
    progress : callable, optional
        ``progress(done, total)`` in bootstrap replicates, after each one
        (:data:`lctgames.core.progress.ProgressCallback`).

    Returns
    -------
    DensityFit

    Raises
    ------
    LctInputError
        Fewer distinct group sizes than parameters + 1 (4 without, 5 with the offset);
        without the offset, a negative value or a group size whose mean is not positive
        (the model is positive; single zero trials around a positive mean are kept);
        a non-positive or non-finite size, a non-finite value, mismatched lengths
        (naming the file, row and field when the data came from a file); a bootstrap
        with a size measured by one trial only; a bad ``bootstrap`` or ``level``.

    References
    ----------
    Hamann, "Towards swarm calculus: universal properties of swarm performance and
    collective decisions", ANTS 2012 (the model Π(N) = C(N)·(I(N) − d)); Hamann, Swarm
    Intelligence 7 (2013), §3 (fits of the model to swarm experiments).
    Efron & Tibshirani, An Introduction to the Bootstrap (1993), ch. 13 (percentile
    intervals).
    """
    data = _one_series(sizes, values, series)
    label = series if series is not None else data.series_names[0]
    bootstrap = NON_NEGATIVE_INT.check("bootstrap", bootstrap)
    level = LEVEL.check("level", level)
    k = 4 if offset else 3
    src = data.source
    uniq, inverse, counts, means = _groups(data, label, offset, bootstrap)

    # the point fit, on s = N / S and the values over their largest group mean (so that
    # the fit does not depend on the units of either: no overflow from huge values)
    scale = float(uniq.max())
    s = uniq / scale
    w = counts.astype(float)
    yscale = float(np.max(np.abs(means))) or 1.0
    ys = means / yscale
    best = _fit_means(s, ys, w, offset, _starts(s, ys, w, offset))
    if best is None:
        raise LctInputError(f"{src}: series {label!r}: the least-squares fit did not converge")
    theta = _unscale(best[0], yscale)
    nat = _natural(theta, scale)
    names = ("a", "b", "c", "d")[:k]
    params = {n: float(x) for n, x in zip(names, nat, strict=True)}
    at_bounds = tuple(
        n for n, hit in (("b", theta[1] <= _AT_BOUND), ("c", theta[2] >= -_AT_BOUND)) if hit
    )
    goodness = _goodness(data, uniq, inverse, counts, means, params)

    star, pk = _star_and_peak(nat, scale)
    n_star, peak = float(star[0]), float(pk[0])
    # all group means equal: performance does not vary with N here, whatever tiny b and c
    # the optimizer stopped at
    flat = bool(np.ptp(means) <= 1e-9 * np.max(np.abs(means)))
    if flat or at_bounds == ("b", "c"):  # Π is flat: no best size
        n_star = peak = math.nan

    seed = concrete_seed(seed)  # a Generator gives one integer: the result records it
    rng = np.random.default_rng(seed)
    boot, failed = _bootstrap(data, inverse, counts, s, offset, best[0], yscale, scale,
                              bootstrap, rng, progress)  # fmt: skip
    ci = n_star_ci = peak_ci = None
    if len(boot) >= min_replicates(level):
        ci = {n: _quantiles(boot[:, i], level) for i, n in enumerate(names)}
        if not math.isnan(n_star):
            stars, peaks = _star_and_peak(boot, scale)
            n_star_ci = _quantiles(stars, level)
            peak_ci = _quantiles(peaks, level)

    return DensityFit(
        series=str(label),
        source=src,
        offset=bool(offset),
        params=params,
        ci=ci,
        n_star=n_star,
        n_star_ci=n_star_ci,
        n_star_in_range=bool(uniq[0] <= n_star <= uniq[-1]),
        peak=peak,
        peak_ci=peak_ci,
        at_bounds=at_bounds,
        sizes=data.sizes.copy(),
        values=data.values.copy(),
        group_sizes=uniq,
        group_counts=counts,
        group_means=means,
        **goodness,
        boot_params=boot,
        bootstrap=int(bootstrap),
        boot_failed=failed,
        level=float(level),
        seed=seed,
        flat=flat,
    )


def _one_series(sizes, values, series: str | None) -> DensityData:
    """The observations :func:`fit_density` fits: a :class:`DensityData` of one series
    (or its series ``series``), or validated ``sizes`` and ``values``."""
    if isinstance(sizes, DensityData):
        if values is not None:
            raise TypeError("give a DensityData or sizes and values, not both")
        data = sizes
        if series is not None:
            return data.select(series)
        if len(data.series_names) > 1:
            raise LctInputError(
                f"{data.source}: {len(data.series_names)} series "
                f"({', '.join(data.series_names)}): name one, or use fit_density_series"
            )
        return data
    if values is None:
        raise TypeError("fit_density needs values (or a DensityData)")
    return density_data(sizes, values, source="<data>", size_field="sizes",
                        value_field="values")  # fmt: skip


def _groups(
    data: DensityData, label: str, offset: bool, bootstrap: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(sizes, inverse, counts, means)`` of the trials grouped by size, after checking
    that the series can be fitted: enough distinct sizes, values the model can reach
    (without an offset), a bootstrap within the budget and with 2 trials at each size."""
    k = 4 if offset else 3
    src = data.source
    uniq, inverse, counts = np.unique(data.sizes, return_inverse=True, return_counts=True)
    if len(uniq) < k + 1:
        raise LctInputError(
            f"{src}: series {label!r} has {len(uniq)} distinct group size(s) "
            f"({', '.join(f'{x:g}' for x in uniq)}); fitting {MODEL}{' + d' if offset else ''} "
            f"({k} parameters) needs at least {k + 1}"
        )
    means = np.bincount(inverse, weights=data.values) / counts
    if not offset:
        neg = np.flatnonzero(data.values < 0)
        if neg.size:
            i = int(neg[0])
            raise LctInputError(
                f"{data._where(i, data.value_field)}: performance {data.values[i]:g} is "
                f"negative; the model {MODEL} is positive (fit an offset for such data)"
            )
        bad = np.flatnonzero(means <= 0)
        if bad.size:
            j = int(bad[0])
            raise LctInputError(
                f"{src}: series {label!r}, group size {uniq[j]:g}: mean performance "
                f"{means[j]:g} is not positive; the model {MODEL} is positive "
                "(fit an offset for such data)"
            )
    budget.bootstrap(bootstrap, data.values.size, 1).require()  # B refits of (B, n) resamples
    if bootstrap > 0 and counts.min() < 2:
        j = int(np.argmin(counts))
        raise LctInputError(
            f"{src}: series {label!r}, group size {uniq[j]:g} has {counts[j]} trial; the "
            "bootstrap over trials needs at least 2 at each size (or bootstrap 0)"
        )
    return uniq, inverse, counts, means


def _goodness(data: DensityData, uniq, inverse, counts, means, params: dict) -> dict[str, Any]:
    """The goodness-of-fit fields of :class:`DensityFit`: residuals, R² over the trials
    and over the group means, RMSE, the lack-of-fit F test, and the group residuals with
    the largest in standard errors of the group mean."""
    k = len(params)
    w = counts.astype(float)
    fitted_groups = np.asarray(productivity(uniq, **params))
    fitted = fitted_groups[inverse]
    residuals = data.values - fitted
    sse = float(np.sum(residuals**2))
    n_obs = len(data.values)
    sst = float(np.sum((data.values - data.values.mean()) ** 2))
    ss_pe = float(np.sum((data.values - means[inverse]) ** 2))
    ss_between = float(np.sum(w * (means - data.values.mean()) ** 2))
    ss_lof = max(sse - ss_pe, 0.0)
    r2 = 1 - sse / sst if sst > 0 else None
    r2_means = 1 - ss_lof / ss_between if ss_between > 0 else None
    lof = None
    df_lof, df_pe = len(uniq) - k, n_obs - len(uniq)
    if df_pe > 0:
        from scipy.stats import f as f_dist  # scipy.stats: ~1 s, for this one p value

        if ss_pe > 0:
            F = (ss_lof / df_lof) / (ss_pe / df_pe)
            p = float(f_dist.sf(F, df_lof, df_pe))
        else:  # noiseless replicates: any misfit is significant
            # a misfit within the optimizer's precision (1e-4 of the values' root mean
            # square) is no misfit: scale invariant, so huge and tiny units agree
            exact = ss_lof <= 1e-8 * float(np.sum(data.values**2))
            F, p = (0.0, 1.0) if exact else (math.inf, 0.0)
        lof = LackOfFit(float(F), df_lof, df_pe, p, ss_lof, ss_pe)
    sd = np.sqrt(np.bincount(inverse, weights=(data.values - means[inverse]) ** 2)
                 / np.maximum(counts - 1, 1))  # fmt: skip
    sems = np.where(counts > 1, sd / np.sqrt(counts), np.nan)
    group_res = means - fitted_groups
    ok = np.isfinite(sems) & (sems > 0)
    max_z = float(np.max(np.abs(group_res[ok] / sems[ok]))) if ok.any() else None
    return {
        "r2": None if r2 is None else float(r2),
        "r2_means": None if r2_means is None else float(r2_means),
        "rmse": math.sqrt(sse / n_obs),
        "lack_of_fit": lof,
        "max_abs_z": max_z,
        "residuals": residuals,
        "group_sems": sems,
        "group_residuals": group_res,
    }


def _bootstrap(
    data: DensityData,
    inverse,
    counts,
    s,
    offset: bool,
    theta: np.ndarray,
    yscale: float,
    scale: float,
    bootstrap: int,
    rng: np.random.Generator,
    progress: ProgressCallback | None,
) -> tuple[np.ndarray, int]:
    """Percentile-bootstrap refits, resampling the trials within each group size:
    ``(natural parameters of each successful refit, number of refits that failed)``.

    ``theta`` is the point fit to the values over ``yscale`` (the refits start there
    and fit the resampled means over ``yscale`` too)."""
    boot = np.empty((0, len(theta)))
    failed = 0
    if bootstrap > 0:
        w = counts.astype(float)
        order = np.argsort(inverse, kind="stable")
        groups = np.split(data.values[order], np.cumsum(counts)[:-1])
        boot_means = np.column_stack(
            [g[rng.integers(0, g.size, size=(bootstrap, g.size))].mean(axis=1) for g in groups]
        )
        thetas = []
        for r in range(bootstrap):
            yb = boot_means[r] / yscale
            got = _fit_means(s, yb, w, offset, [theta])
            if got is None:  # fall back to fresh starting values
                got = _fit_means(s, yb, w, offset, _starts(s, yb, w, offset))
            if got is None:
                failed += 1
            else:
                thetas.append(got[0])
            if progress is not None:
                progress(r + 1, bootstrap)
        if thetas:
            boot = _natural(_unscale(np.array(thetas), yscale), scale)
    return boot, failed


def fit_density_series(
    data: DensityData,
    *,
    offset: bool = False,
    bootstrap: int = 1000,
    level: float = 0.95,
    seed: int = 0,
    progress: ProgressCallback | None = None,
) -> dict[str, DensityFit]:
    """:func:`fit_density` for every series of ``data`` (e.g. every selector).

    Each series' bootstrap has its own seed derived from ``seed`` and the series name
    (:func:`lctgames.sweep.run_seed`), so a series' result does not depend on the other
    series or their order.

    Returns
    -------
    dict of str to DensityFit
        In order of first appearance of the series.

    Raises
    ------
    LctInputError
        As :func:`fit_density`, for the first series with bad data.
    """
    seed = SEED.check("seed", seed)
    names = data.series_names
    budget.bootstrap(bootstrap, len(data), len(names)).require()
    out = {}
    for i, name in enumerate(names):
        fit = fit_density(
            data.select(name), offset=offset, bootstrap=bootstrap, level=level,
            seed=run_seed(int(seed), {"series": name}, 0), series=name,
            progress=part(progress, i, len(names)),
        )  # fmt: skip
        out[name] = fit
    return out


def fit_sweep_cells(
    cells: Mapping,
    value: str,
    *,
    offset: bool = False,
    bootstrap: int = 1000,
    level: float = 0.95,
    seed: int = 0,
    skip_bad: bool = False,
) -> dict[str, DensityFit]:
    """:func:`fit_density_series` on the cells of an in-memory sweep
    (:func:`density_from_cells`): one fit per series (selector).

    With ``skip_bad`` a series the law cannot describe (too few sizes, a group mean that
    is not positive) is left out with a warning instead of raising, so a figure can still
    show the others; its seeds are those :func:`fit_density_series` would use.
    """
    data = density_from_cells(cells, value)

    def fit(d: DensityData) -> dict[str, DensityFit]:
        return fit_density_series(d, offset=offset, bootstrap=bootstrap, level=level, seed=seed)

    if not skip_bad:
        return fit(data)
    out = {}
    for name in data.series_names:
        try:
            out.update(fit(data.select(name)))
        except LctInputError as e:
            warnings.warn(f"no density fit for {name!r}: {e}", stacklevel=2)
    return out
