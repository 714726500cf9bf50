"""ASCII frames of the grid worlds: agents drawn on a map, and the legend under it.

The maze (:mod:`lctgames.sim.maze.world`) and the patrol
(:mod:`lctgames.sim.patrol.world`) draw their ``--show`` frames with :func:`draw_frame`
and describe the characters with :func:`legend`, so that agent ``k`` has the same symbol
(:data:`AGENT_SYMBOLS`) and every legend reads the same way in both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["AGENT_SYMBOLS", "agent_range", "draw_frame", "legend"]

#: Symbol of agent ``k``: ``AGENT_SYMBOLS[k % 36]`` (its index, then letters).
AGENT_SYMBOLS = "0123456789abcdefghijklmnopqrstuvwxyz"

_WIDTH = 88
_HEAD = "legend: "


def agent_range(n: int | None = None) -> str:
    """The symbols of agents ``0..n-1`` as a legend writes them (all without ``n``).

    >>> agent_range(4), agent_range(20), agent_range()
    ('0-3', '0-9 a-j', '0-9 a-z')
    """
    n = len(AGENT_SYMBOLS) if n is None else max(1, min(int(n), len(AGENT_SYMBOLS)))
    digits = f"0-{min(n, 10) - 1}" if n > 1 else "0"
    if n <= 10:
        return digits
    return f"{digits} a-{AGENT_SYMBOLS[n - 1]}" if n > 11 else f"{digits} a"


def draw_frame(grid: ArrayLike, cells: ArrayLike, symbols: Sequence[str] | None = None) -> str:
    """The map's characters with the agents drawn on them, one text line per row.

    Parameters
    ----------
    grid : array_like of str, shape (H, W)
        One character per cell (walls, floor, goals: the world's own characters).
    cells : sequence of int
        Flat cell (``row * W + col``) of each agent.
    symbols : sequence of str, optional
        Character of each agent (a world marks agents in some state with its own
        character); default ``AGENT_SYMBOLS[k % 36]`` for agent ``k``.  Later agents are
        drawn over earlier ones on a shared cell.
    """
    g = np.array(grid, dtype="<U1")
    H, W = g.shape
    flat = g.ravel()
    for k, c in enumerate(np.asarray(cells, dtype=np.int64).ravel()):
        flat[int(c)] = AGENT_SYMBOLS[k % len(AGENT_SYMBOLS)] if symbols is None else symbols[k]
    return "\n".join("".join(flat[r * W : (r + 1) * W]) for r in range(H))


def legend(items: Sequence[tuple[str, str]], width: int = _WIDTH) -> str:
    """``legend: # wall  . floor ...``: each ``(characters, meaning)`` pair, wrapped
    between pairs to lines of at most ``width`` characters (when the pairs allow).

    >>> print(legend([("#", "wall"), (".", "floor"), ("0-3", "agent")], width=24))
    legend: # wall  . floor
            0-3 agent
    """
    lines, line = [], _HEAD
    for chars, meaning in items:
        entry = f"{chars} {meaning}"
        if line != _HEAD and len(line) + 2 + len(entry) > width:
            lines.append(line)
            line = " " * len(_HEAD) + entry
        else:
            line += ("  " if line != _HEAD else "") + entry
    lines.append(line)
    return "\n".join(lines)
