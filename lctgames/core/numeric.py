"""Small numeric concepts that several stages share, written once.

- :func:`payoff_span`: the scale that relative payoff tolerances are measured against;
- :func:`tv_distance`: the total-variation distance between mixes;
- :func:`t_half_width`: the half-width of a Student-t confidence interval of a mean;
- :func:`t_interval`: that interval itself, clipped to the quantity's known bounds;
- :func:`tangent_basis`: an orthonormal basis of a face of the simplex's tangent space;
- :func:`clean_zero`: floating-point noise shown as an exact 0 in tables and reports.

Only NumPy is imported here; SciPy's special functions are imported where the interval is
computed, so that a command which never builds an interval does not pay for them.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "payoff_span",
    "tv_distance",
    "t_half_width",
    "t_interval",
    "tangent_basis",
    "clean_zero",
]


def payoff_span(*payoffs: ArrayLike) -> float:
    """The scale of one or more payoff arrays: their largest range ``max - min``.

    Tolerances relative to it give a game and every positive rescaling of it (by 1e-8 or
    by 1e8) the same answers.  Constant arrays have no range; their largest magnitude is
    the scale then, and all-zero arrays have scale 1.

    >>> payoff_span([[0.0, 3.0], [1.0, 2.0]])
    3.0
    >>> payoff_span([[0.0, 3e-8], [1e-8, 2e-8]]) == 3e-8   # no floor: scale invariant
    True
    >>> payoff_span([[5.0, 5.0]]), payoff_span([[0.0, 0.0]])
    (5.0, 1.0)
    >>> payoff_span([[0, 1]], [[0, 4]])
    4.0
    """
    arrays = [np.asarray(M, dtype=float) for M in payoffs]
    span = max((float(np.ptp(M)) if M.size else 0.0) for M in arrays)
    if span > 0:
        return span
    size = max((float(np.max(np.abs(M))) if M.size else 0.0) for M in arrays)
    return size if size > 0 else 1.0


def tv_distance(x: ArrayLike, p: ArrayLike) -> np.ndarray:
    """Total-variation distance ``0.5 * sum |x - p|`` over the last axis.

    >>> tv_distance([0.5, 0.5], [[1.0, 0.0], [0.5, 0.5]]).tolist()
    [0.5, 0.0]
    """
    return 0.5 * np.abs(np.asarray(x) - np.asarray(p)).sum(axis=-1)


def t_half_width(std: ArrayLike, n: ArrayLike, confidence: float = 0.95) -> np.ndarray:
    """Half-width of the Student-t confidence interval of a mean of ``n`` observations.

    ``t_{n-1}((1 + confidence) / 2) * std / sqrt(n)``, elementwise; NaN where ``n < 2``
    (one observation has no spread, so no interval).  ``std`` is the sample standard
    deviation (``ddof=1``).

    >>> round(float(t_half_width(1.0, 4)), 4)  # t_3(0.975) / 2
    1.5912
    >>> bool(np.isnan(t_half_width(1.0, 1)))
    True
    """
    from scipy.special import stdtrit  # about 0.3 s to import: only where an interval is made

    s = np.asarray(std, dtype=float)
    k = np.asarray(n, dtype=float)
    ok = k >= 2
    df = np.where(ok, k - 1, 1.0)
    half = stdtrit(df, 0.5 + confidence / 2) * s / np.sqrt(np.where(ok, k, 1.0))
    return np.where(ok, half, np.nan)


def t_interval(
    mean: ArrayLike,
    std: ArrayLike,
    n: ArrayLike,
    confidence: float = 0.95,
    bounds: tuple[float | None, float | None] = (None, None),
) -> tuple[np.ndarray, np.ndarray]:
    """The Student-t confidence interval ``mean -/+ t_half_width(std, n)`` of a mean,
    elementwise, as ``(low, high)``; NaN where ``n < 2``.

    ``bounds = (lower, upper)`` are the quantity's known bounds (``(0, 1)`` for a share or
    a 0/1 field, ``(0, None)`` for a count; None: unbounded on that side).  The interval
    is clipped to them, since the mean of such a quantity cannot lie outside; the
    convention for every printed interval of lctgames (``[low, high]``).  A quantity
    whose bounds are not known keeps the plain symmetric interval.

    >>> [round(float(v), 4) for v in t_interval(0.1, 0.2, 4, bounds=(0, 1))]
    [0.0, 0.4182]
    >>> [round(float(v), 4) for v in t_interval(0.1, 0.2, 4)]
    [-0.2182, 0.4182]
    """
    m = np.asarray(mean, dtype=float)
    half = t_half_width(std, n, confidence)
    low, high = m - half, m + half
    lower, upper = bounds
    if lower is not None:
        low, high = np.maximum(low, lower), np.maximum(high, lower)
    if upper is not None:
        low, high = np.minimum(low, upper), np.minimum(high, upper)
    return low, high


def tangent_basis(n: int, support: Iterable[int] | None = None) -> np.ndarray:
    """Orthonormal basis (columns, shape ``(n, len(support) - 1)``) of the tangent space
    ``{z : sum z = 0, z_i = 0 off the support}`` of a face of the simplex.

    >>> B = tangent_basis(3)
    >>> B.shape, bool(np.allclose(B.sum(axis=0), 0)), bool(np.allclose(B.T @ B, np.eye(2)))
    ((3, 2), True, True)
    >>> tangent_basis(3, [0, 2])[1].tolist()
    [0.0]
    """
    idx = list(range(n)) if support is None else [int(i) for i in support]
    k = len(idx)
    full = np.zeros((n, max(k - 1, 0)))
    if k > 1:
        # the right singular vectors of the all-ones row beyond the first span its null space
        _, _, vt = np.linalg.svd(np.ones((1, k)))
        full[idx] = vt[1:].T
    return full


@overload
def clean_zero(x: float, scale: float = 1.0, rel: float = 1e-12) -> float: ...
@overload
def clean_zero(x: ArrayLike, scale: float = 1.0, rel: float = 1e-12) -> float | np.ndarray: ...
def clean_zero(x: ArrayLike, scale: float = 1.0, rel: float = 1e-12) -> float | np.ndarray:
    """``x`` with floating-point noise shown as 0: values with ``|x| <= rel * max(scale, 1)``
    become 0.0 (elementwise for arrays).  For tables and reports, so that an exact zero
    computed as 1.3e-15 prints as 0.

    >>> clean_zero(1.3e-15), clean_zero(0.25)
    (0.0, 0.25)
    """
    tol = rel * max(float(scale), 1.0)
    arr = np.asarray(x, dtype=float)
    out = np.where(np.abs(arr) <= tol, 0.0, arr)
    return float(out) if out.ndim == 0 else out
