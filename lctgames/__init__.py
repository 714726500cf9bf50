"""lctgames: game-theoretic analysis of multi-robot coordination.

Conflict events -> intervals and costs -> the Effectiveness Index (EI) -> LCT matrix
games -> equilibria, ESS and stability -> population learning under random matching.
"""

from lctgames.games.matrix import MatrixGame, load_game, save_game

__version__ = "0.1.0"

__all__ = ["MatrixGame", "load_game", "save_game", "__version__"]
