"""The pygambit bridge: lctgames games as pygambit games, and cross-checks of lctgames'
equilibria against Gambit's solvers.

When pygambit is installed (the ``gambit`` extra, pygambit 16.7), :func:`to_pygambit`
hands a matrix game or a game tree to pygambit through the text formats
(:mod:`lctgames.gambit.nfg`, :mod:`lctgames.gambit.efg`), :func:`gambit_equilibria` solves a
game with Gambit's ``enummixed``, ``lcp`` or ``logit`` and :func:`compare_with_gambit`
checks lctgames' own equilibria against them.  pygambit is imported only when one of
these is called.

References
----------
McKelvey, McLennan & Turocy, Gambit: Software Tools for Game Theory.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lctgames.equilibria.nash import nash_equilibria, unmatched
from lctgames.extensive.gametree import GameTree
from lctgames.gambit.efg import efg_text
from lctgames.gambit.nfg import nfg_text
from lctgames.games.matrix import MatrixGame

if TYPE_CHECKING:
    import pygambit

__all__ = ["to_pygambit", "gambit_equilibria", "compare_with_gambit", "GambitComparison"]


def _gbt():
    try:
        import pygambit as gbt  # optional (the gambit extra): imported when it is used
    except ImportError:
        raise ImportError(
            "pygambit is not installed: pip install 'lctgames[gambit]' (pygambit==16.7.0)"
        ) from None
    return gbt


def to_pygambit(obj: MatrixGame | GameTree) -> pygambit.Game:
    """A :class:`pygambit.Game` for a matrix game or a tree (through the text formats)."""
    gbt = _gbt()
    if isinstance(obj, MatrixGame):
        return gbt.read_nfg(io.StringIO(nfg_text(obj)))
    return gbt.read_efg(io.StringIO(efg_text(obj)))


def gambit_equilibria(
    game: MatrixGame, method: str = "enummixed", *, rational: bool = False
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Equilibria of ``game`` from pygambit (``enummixed``, ``lcp`` or ``logit``).

    Parameters
    ----------
    game : MatrixGame
    method : {"enummixed", "lcp", "logit"}
        ``enummixed``: all extreme equilibria; ``lcp``: Lemke–Howson paths (a subset);
        ``logit``: the limit of the principal branch of logit QRE (one equilibrium).
    rational : bool
        Exact rational arithmetic (enummixed, lcp).  Float payoffs are converted exactly
        through their shortest decimal representation.

    Returns
    -------
    list of (p, q)
    """
    gbt = _gbt()
    g = to_pygambit(game)
    if method == "enummixed":
        res = gbt.nash.enummixed_solve(g, rational=rational)
    elif method == "lcp":
        res = gbt.nash.lcp_solve(g, rational=rational)
    elif method == "logit":
        res = gbt.nash.logit_solve(g)
    else:
        raise ValueError(f"method must be 'enummixed', 'lcp' or 'logit', got {method!r}")
    out = []
    for eq in res.equilibria:
        p, q = ([float(eq[s]) for s in player.strategies] for player in g.players)
        out.append((np.array(p), np.array(q)))
    return out


@dataclass(frozen=True, eq=False)
class GambitComparison:
    """lctgames' equilibria against one of Gambit's solvers.

    ``missing``: Gambit equilibria lctgames did not list; ``extra``: lctgames equilibria
    Gambit did not list.  For ``enummixed`` both must be empty (the same set of extreme
    equilibria); for ``lcp`` and ``logit`` (subsets) only ``missing`` must be.
    """

    method: str
    ours: list
    theirs: list
    missing: list
    extra: list
    tol: float

    @property
    def agree(self) -> bool:
        if self.method == "enummixed":
            return not self.missing and not self.extra
        return not self.missing

    def summary(self) -> str:
        verdict = "agree" if self.agree else "DISAGREE"
        return (
            f"lctgames vs Gambit {self.method}: {verdict} (lctgames {len(self.ours)}, "
            f"Gambit {len(self.theirs)}, missing {len(self.missing)}, extra {len(self.extra)})"
        )


def compare_with_gambit(
    game: MatrixGame, method: str = "enummixed", *, tol: float = 1e-6, rational: bool = False
) -> GambitComparison:
    """Compare :func:`lctgames.equilibria.nash.nash_equilibria` with a Gambit solver.

    ``logit`` returns an approximate equilibrium; it is matched with tolerance
    ``max(tol, 1e-4)``.
    """
    ours = [(e.p, e.q) for e in nash_equilibria(game).equilibria]
    theirs = gambit_equilibria(game, method, rational=rational)
    t = max(tol, 1e-4) if method == "logit" else tol
    missing = unmatched(theirs, ours, atol=t)
    extra = unmatched(ours, theirs, atol=t)
    return GambitComparison(method, ours, theirs, missing, extra, t)
