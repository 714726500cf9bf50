"""Two-player matrix games with labelled strategies, and the JSON game file.

A :class:`MatrixGame` is a small immutable object holding the row player's payoff
matrix ``A``, the column player's payoff matrix ``B`` and the labels of both players'
strategies (coordination methods).  For the homogeneous robots of an LCT task the game
is symmetric, ``B = A.T``; :meth:`MatrixGame.symmetric` builds such a game.

The JSON game file (documented in the README) is::

    {"methods": ["noise", "repel"], "A": [[...], [...]], "B": [[...], [...]]}

with ``B`` optional (absent means symmetric, ``B = A.T``).  A game with different row
and column strategies may add ``"col_methods"``.  Extra keys (``lctgames build`` writes
``lct`` with the per-cell statistics and both payoff matrices) are kept in
:attr:`MatrixGame.meta`.
"""

from lctgames.games.matrix import (  # noqa: F401
    MatrixGame,
    game_from_dict,
    load_game,
    save_game,
)

__all__ = [
    "MatrixGame",
    "load_game",
    "save_game",
    "game_from_dict",
]
