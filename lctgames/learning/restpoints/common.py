"""Results of the rest-point computations and the helpers every family shares.

:class:`RestPoint` (one rest point of a learner's mean dynamics, with its stability) and
:class:`Prediction` (where a population lands, and how that was computed); the payoff
matrix and start-mix checks, the Jacobian on the tangent space of the simplex and the
stability verdict from its eigenvalues, and the ordering and matching of candidates
(see :mod:`lctgames.learning.restpoints`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from lctgames.core.numeric import tangent_basis, tv_distance
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame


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
# Helpers the families share


def payoff_matrix(game) -> np.ndarray:
    """The payoff matrix ``A`` of a symmetric game (a copy, as floats).

    ``game`` is a symmetric :class:`~lctgames.games.matrix.MatrixGame` or a square array.

    Raises
    ------
    LctInputError
        For a non-symmetric game, or an array that is not finite and square.
    """
    if isinstance(game, MatrixGame):
        if not game.is_symmetric:
            raise LctInputError("rest points of a population need a symmetric game (B = A.T)")
        return np.array(game.A, dtype=float)
    A = np.array(game, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] < 1 or not np.isfinite(A).all():
        raise LctInputError(f"need a finite square payoff matrix, got shape {A.shape}")
    return A


def method_names(game, m: int) -> tuple:
    """The method names of ``game``; ``s0, s1, ...`` for a bare matrix of ``m`` methods."""
    return tuple(game.methods) if isinstance(game, MatrixGame) else tuple(f"s{i}" for i in range(m))


def start_mix(start, m: int) -> np.ndarray:
    """The starting mix of ``m`` methods, checked and renormalised (None: uniform).

    Raises
    ------
    LctInputError
        Unless ``start`` is ``m`` nonnegative shares summing to 1.
    """
    if start is None:
        return np.full(m, 1.0 / m)
    x = np.asarray(start, dtype=float)
    if x.shape != (m,) or np.any(x < 0) or not np.isclose(x.sum(), 1.0):
        raise LctInputError(f"start mix must be {m} nonnegative shares summing to 1, got {start}")
    return x / x.sum()


def tangent_eigenvalues(J: np.ndarray) -> np.ndarray:
    """Eigenvalues of the Jacobian ``J`` (M x M, mapping the tangent space
    ``{sum z = 0}`` into itself) restricted to that space."""
    V = tangent_basis(J.shape[0])
    if V.shape[1] == 0:
        return np.zeros(0)
    return np.linalg.eigvals(V.T @ J @ V)


def numeric_jacobian(rhs, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of a vector field (the dynamics' own right-hand side)."""
    m = x.size
    J = np.empty((m, m))
    for j in range(m):
        e = np.zeros(m)
        e[j] = h
        J[:, j] = (rhs(x + e) - rhs(x - e)) / (2 * h)
    return J


def classify_growth(growth: float, scale: float = 1.0, tol: float = 1e-7) -> str:
    """Stability from the largest real part ``growth`` of the Jacobian's eigenvalues:
    ``"stable"`` below ``-tol * scale``, ``"unstable"`` above ``tol * scale``,
    ``"neutral"`` in between.

    >>> classify_growth(-0.5), classify_growth(1e-9), classify_growth(2.0, 10.0, 0.1)
    ('stable', 'neutral', 'unstable')
    """
    if growth < -tol * scale:
        return "stable"
    if growth > tol * scale:
        return "unstable"
    return "neutral"


def dedupe_points(points: list[RestPoint], tol: float) -> list[RestPoint]:
    """``points`` without those within ``tol`` (largest share difference) of an earlier
    one: the first of each cluster is kept."""
    out: list[RestPoint] = []
    for p in points:
        if not any(np.max(np.abs(np.asarray(p.mix) - np.asarray(q.mix))) <= tol for q in out):
            out.append(p)
    return out


def order_points(points):
    """Stable first, then by decreasing share of the first methods (a fixed order)."""
    rank = {"stable": 0, "neutral": 1, "unstable": 2}
    return tuple(sorted(points, key=lambda p: (rank[p.stability], tuple(-v for v in p.mix))))


def nearest_candidate(candidates, x, tol: float, stable_only: bool = True):
    """Index of the (stable) candidate nearest to ``x`` within TV ``tol``, or None."""
    best, best_d = None, math.inf
    for i, c in enumerate(candidates):
        if stable_only and c.stability != "stable":
            continue
        d = float(tv_distance(np.asarray(c.mix), x))
        if d < best_d:
            best, best_d = i, d
    return best if best_d <= tol else None
