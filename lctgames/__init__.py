"""lctgames: game-theoretic analysis of multi-robot coordination.

Conflict events -> intervals and costs -> the Effectiveness Index (EI) -> LCT matrix
games -> equilibria, ESS and stability -> population learning under random matching.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lctgames.games.matrix import MatrixGame, load_game, save_game

__version__ = "0.1.0"

__all__ = ["MatrixGame", "load_game", "save_game", "__version__"]

_GAME_NAMES = {"MatrixGame", "load_game", "save_game"}


def __getattr__(name: str) -> Any:
    # The package's names are imported when first used (PEP 562), so that the command
    # line's start (``lctgames --help``, which imports this package) does not pay for NumPy.
    if name in _GAME_NAMES:
        from lctgames.games import matrix

        return getattr(matrix, name)
    raise AttributeError(f"module 'lctgames' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | _GAME_NAMES)
