"""Logit quantal-response equilibria: the rest points of stochastic fictitious play.

``x = softmax(A x / τ)``, also the ρ → 0 limit of Boltzmann Q-learning.
:func:`logit_qre` follows the principal branch by pseudo-arclength continuation in
``λ = 1/τ`` from the uniform mix (through its turning points) and adds Newton's method
from many starts; :func:`logit_qre_2x2` gives the exact answer of a 2 x 2 game by 1-D
theory.

References
----------
McKelvey, R. D. and Palfrey, T. R. (1995), "Quantal response equilibria for normal form
games", GEB 10:6-38; Turocy, T. L. (2005), "A dynamic homotopy interpretation of the
logistic quantal response equilibrium correspondence", GEB 51:243-263 (continuation in
λ).  Allgower, E. L. and Georg, K. (2003), *Introduction to Numerical Continuation
Methods*, SIAM (pseudo-arclength predictor-corrector).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from lctgames.core.numeric import payoff_span, tv_distance
from lctgames.core.validation import generator
from lctgames.errors import LctInputError
from lctgames.learning.dynamics import logit_rhs
from lctgames.learning.restpoints.common import (
    RestPoint,
    classify_growth,
    dedupe_points,
    numeric_jacobian,
    order_points,
    payoff_matrix,
    tangent_eigenvalues,
)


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
    # scipy.optimize is imported where it is used (here and in logit_qre_2x2), so that
    # importing the rest-point package does not pay for it
    from scipy import optimize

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
        of :func:`lctgames.learning.dynamics.logit_rhs`).

    References
    ----------
    McKelvey and Palfrey (1995); Turocy (2005); Fudenberg and Levine (1998), ch. 4.
    """
    A = payoff_matrix(A)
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
    span = payoff_span(A)
    for w, principal in found:
        x = _logit_x(w)
        J = numeric_jacobian(lambda y: logit_rhs(A, y, temperature), x)
        g = float(np.max(np.real(tangent_eigenvalues(J))))
        res = float(tv_distance(x, _logit_x(lam * ((A @ x)[1:] - (A @ x)[0]))))
        points.append(
            RestPoint(
                tuple(float(v) for v in x),
                "logit-qre",
                classify_growth(g, 1.0 + span / temperature, 1e-6),
                g,
                res,
                note="principal branch" if principal else "",
            )
        )
    # keep the principal-branch label when a Newton start found the same point
    points.sort(key=lambda p: p.note != "principal branch")
    return order_points(dedupe_points(points, 1e-7))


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
    A = payoff_matrix(A)
    if A.shape != (2, 2):
        raise LctInputError(f"logit_qre_2x2 needs a 2 x 2 game, got {A.shape}")
    tau = float(temperature)
    if not (tau > 0 and math.isfinite(tau)):
        raise LctInputError(f"temperature must be a positive finite number, got {temperature}")
    a, b = A[0, 0] - A[1, 0], A[0, 1] - A[1, 1]
    from scipy import optimize  # imported where used (see _newton_at)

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
