"""Rest points of the replicator dynamics: the mean field of Erev–Roth learners.

References
----------
Hopkins, E. (1999), "Learning, matching, and aggregation", GEB 26:79-110.
"""

from __future__ import annotations

import numpy as np

from lctgames.learning.dynamics import replicator_rhs
from lctgames.learning.restpoints.best_response import _face_points, _supports
from lctgames.learning.restpoints.common import (
    RestPoint,
    _classify,
    _dedupe_points,
    _matrix,
    _numeric_jacobian,
    _order,
    _tangent_eigenvalues,
)


def replicator_rest_points(A, *, tol: float = 1e-9) -> tuple[RestPoint, ...]:
    """All rest points of the replicator dynamics of the symmetric game ``A`` — the
    mean-field dynamics of Erev–Roth learners (Hopkins 1999; time-rescaled, so the rest
    points and their stability are the same).

    On every support face ``S``, the mix equalising the payoffs over ``S``; Nash or not
    (a pure non-equilibrium profile is a rest point too, an unstable one).  Stability
    from the eigenvalues of the Jacobian of :func:`lctgames.learning.dynamics.replicator_rhs` on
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
