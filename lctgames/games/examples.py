"""Named textbook games with known answers (used by tests, notebooks and examples)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from lctgames.games.matrix import MatrixGame

__all__ = ["hawk_dove", "prisoners_dilemma", "coordination", "rock_paper_scissors"]


def hawk_dove(V: float = 2.0, C: float = 3.0) -> MatrixGame:
    """Hawk-Dove with value ``V`` and cost ``C``: for ``V < C`` the ESS plays hawk w.p. V/C.

    ``A = [[(V - C)/2, V], [0, V/2]]`` (Maynard Smith 1982).
    """
    return MatrixGame.symmetric(
        [[(V - C) / 2, V], [0.0, V / 2]], ["hawk", "dove"], f"Hawk-Dove V={V:g} C={C:g}"
    )


def prisoners_dilemma(T: float = 5, R: float = 3, P: float = 1, S: float = 0) -> MatrixGame:
    """Prisoner's Dilemma (``T > R > P > S``): defection strictly dominates."""
    if not T > R > P > S:
        raise ValueError(f"a Prisoner's Dilemma needs T > R > P > S, got {T}, {R}, {P}, {S}")
    return MatrixGame.symmetric([[R, S], [T, P]], ["cooperate", "defect"], "Prisoner's Dilemma")


def coordination(
    n: int = 3, payoffs: ArrayLike | None = None, methods: Sequence[str] | None = None
) -> MatrixGame:
    """Pure coordination: payoff ``payoffs[i]`` when both choose ``i``, else 0.

    With ``n`` strategies it has ``2**n - 1`` equilibria (one per support); the ``n``
    pure ones are ESS.  ``methods`` names the strategies (default ``c0``, ``c1``, ...).
    """
    d = np.ones(n) if payoffs is None else np.asarray(payoffs, dtype=float)
    names = [f"c{i}" for i in range(len(d))] if methods is None else list(methods)
    return MatrixGame.symmetric(np.diag(d), names, f"{len(d)}x{len(d)} coordination")


def rock_paper_scissors(win: float = 1.0, loss: float = 1.0) -> MatrixGame:
    """Rock-paper-scissors with payoff ``win`` for a win and ``-loss`` for a loss.

    The unique equilibrium is (1/3, 1/3, 1/3): stable (and an ESS) when ``win > loss``,
    unstable when ``win < loss``, neutral (zero-sum, closed replicator orbits) when equal.
    """
    w, l = float(win), float(loss)
    return MatrixGame.symmetric(
        [[0, -l, w], [w, 0, -l], [-l, w, 0]],
        ["rock", "paper", "scissors"],
        f"RPS win={w:g} loss={l:g}",
    )
