"""Root finding on the simplex for an estimated vector field ``G(x) = F(x) - x``.

A grid of the simplex and its Freudenthal (Kuhn) triangulation, the piecewise-linear
interpolant of grid values and its zeros, Euler flow on it, and the stencil, affine fit
and capped Newton step of the quasi-Newton refinement
(:func:`lctgames.learning.restpoints.q_learning.q_rest_points`).  Tangent coordinates are the first
``M - 1`` shares (the last share takes the rest).

References
----------
Allgower, E. L. and Georg, K. (2003), *Introduction to Numerical Continuation Methods*,
SIAM (Freudenthal triangulation and piecewise-linear roots).
"""

from __future__ import annotations

import itertools

import numpy as np


def simplex_grid(m: int, k: int) -> tuple[np.ndarray, dict]:
    """Points ``c / k`` of the simplex (integer ``c``, ``sum c = k``) and their index by
    cumulative coordinates ``s_j = c_0 + ... + c_{j-1}`` (j = 1..M-1)."""
    pts: list[np.ndarray] = []
    index: dict[tuple[int, ...], int] = {}
    for s in itertools.combinations_with_replacement(range(k + 1), m - 1):
        c = np.diff(np.concatenate([[0], s, [k]]))
        index[tuple(s)] = len(pts)
        pts.append(c / k)
    return np.array(pts).reshape(-1, m), index


def kuhn_simplices(m: int, k: int, index: dict):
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


def pl_roots(points, G, simplices):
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


def stencil(x: np.ndarray, h: float) -> np.ndarray:
    """``x`` and ``(1 - h) x + h e_j`` for each method: inside the simplex, spanning it."""
    m = x.size
    return np.vstack([x[None], (1 - h) * x[None] + h * np.eye(m)])


def affine_fit(Y: np.ndarray, G: np.ndarray):
    """``G(y) ≈ g0 + J (y - y0)`` in tangent coordinates (first M-1 components):
    ``g0 = G(y0)`` itself (so a stencil's curvature does not move the root estimate
    near a root, where ``g0`` is small) and ``J`` by least squares from the differences
    to the other stencil points; returns ``(g0, J)`` with J (M-1) x (M-1)."""
    d = Y.shape[1] - 1
    dY = (Y[1:] - Y[0])[:, :d]
    dG = (G[1:] - G[0])[:, :d]
    J = np.linalg.lstsq(dY, dG, rcond=None)[0].T
    return G[0, :d], J


def to_mix(x0: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``x0`` moved by the tangent coordinates ``c`` (last share takes the rest)."""
    x = x0.copy()
    x[:-1] += c
    x[-1] -= c.sum()
    return x


def clip_to_simplex(x: np.ndarray) -> np.ndarray:
    """``x`` with negative shares set to 0, renormalised to sum 1 (a mix again after a
    step that left the simplex)."""
    x = np.clip(x, 0.0, None)
    return x / x.sum()


def grid_resolution(m: int) -> int | None:
    """Grid resolution for the first search (None: too many methods for a grid)."""
    return {1: 1, 2: 8, 3: 6, 4: 4}.get(m)


def capped_newton_step(g0, J, cap: float) -> np.ndarray:
    """Newton step ``-J^{-1} g0`` in tangent coordinates, its size capped at ``cap``."""
    try:
        c = -np.linalg.solve(J, g0)
    except np.linalg.LinAlgError:
        c = -np.linalg.lstsq(J, g0, rcond=None)[0]
    size = np.max(np.abs(c)) if c.size else 0.0
    if size > cap:
        c = c * (cap / size)
    return c


def pl_flow(x0, G, index, k, *, dt=0.05, steps=4000):
    """Integrate ``dx/dt = G(x)`` on the interpolated grid values (Euler) from ``x0``."""
    x = np.asarray(x0, dtype=float).copy()
    for _ in range(steps):
        v = _pl_value(x, G, index, k)
        x = clip_to_simplex(x + dt * v)
        if np.max(np.abs(v)) < 1e-4:
            break
    return x
