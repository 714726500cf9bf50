"""Rest points of the replicator dynamics: the mean field of Erev–Roth learners.

References
----------
Hopkins, E. (1999), "Learning, matching, and aggregation", GEB 26:79-110.
"""

from __future__ import annotations

import numpy as np

from lctgames.core.numeric import payoff_span
from lctgames.learning.dynamics import replicator_rhs
from lctgames.learning.restpoints.best_response import face_points, support_faces
from lctgames.learning.restpoints.common import (
    RestPoint,
    classify_growth,
    dedupe_points,
    numeric_jacobian,
    order_points,
    payoff_matrix,
    tangent_eigenvalues,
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
    A = payoff_matrix(A)
    m = A.shape[0]
    span = payoff_span(A)
    points = []
    for x, _, S, degenerate in face_points(A, 0.0, support_faces(m), inequalities=False, tol=tol):
        J = numeric_jacobian(lambda y: replicator_rhs(A, y), x)
        g = float(np.max(np.real(tangent_eigenvalues(J)))) if m > 1 else -1.0
        points.append(
            RestPoint(
                tuple(float(v) for v in x),
                "replicator",
                classify_growth(g, span, 1e-6),
                g,
                support=S,
                note="degenerate: a continuum of rest points on this face" if degenerate else "",
            )
        )
    return order_points(dedupe_points(points, 1e-9))
