"""Where the information sets of a drawn game tree go, so that no two of them overlap.

The classic drawing joins the nodes of an information set by one dashed line at their
level.  That works only when the set's nodes are neighbours: in a game where a robot
remembers its own earlier choice but not its opponent's, the sets of one level
interleave (nodes 1, 2, 5, 6 and 3, 4, 7, 8), and two dashed lines at one height run over
each other and over nodes that are not in the set.

:func:`information_set_lanes` keeps the classic line for a set whose nodes are neighbours
on their level, and gives every other set a *lane*: a dashed line a little above or below
the level, at a height no overlapping set of that level uses, with a short tick down (or
up) to each of its nodes.  :func:`draw_information_sets` draws them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Lane", "information_set_lanes", "draw_information_sets"]

#: Distance of the first lane from its level, and between lanes (levels are 1 apart).
LANE_STEP = 0.2


@dataclass(frozen=True)
class Lane:
    """The drawing of one information set.

    Attributes
    ----------
    infoset : int
        The information set's index.
    level : float
        The y of its nodes (minus their depth).
    y : float
        The y of its dashed line: ``level`` when its nodes are neighbours on their
        level, else a lane above or below it.
    members : tuple of float
        The x of its nodes, sorted; a lane has a tick from ``y`` to ``level`` at each.
    """

    infoset: int
    level: float
    y: float
    members: tuple[float, ...]

    @property
    def span(self) -> tuple[float, float]:
        return self.members[0], self.members[-1]


def _offsets():
    k = 1
    while True:  # above, below, further above, further below, ...
        yield k * LANE_STEP
        yield -k * LANE_STEP
        k += 1


def information_set_lanes(x, depth, infoset) -> list[Lane]:
    """One :class:`Lane` per information set of more than one node.

    Parameters
    ----------
    x : array_like of float
        The x of every node.
    depth : array_like of int
        The depth of every node (drawn at y = -depth).
    infoset : array_like of int
        Each node's information set (-1 for leaves and chance).

    Returns
    -------
    list of Lane
        Lines at the same y never overlap, and a line at its level (``y == level``) has
        no node of another set between its ends.
    """
    x = np.asarray(x, dtype=float)
    depth = np.asarray(depth, dtype=int)
    infoset = np.asarray(infoset, dtype=int)
    out = []
    for d in np.unique(depth):
        at = np.flatnonzero(depth == d)
        taken: dict[float, list[tuple[float, float]]] = {}  # lane y -> spans used
        for iset in np.unique(infoset[at]):
            members = at[infoset[at] == iset]
            if iset < 0 or len(members) < 2:
                continue
            xs = np.sort(x[members])
            lo, hi = xs[0], xs[-1]
            others = x[at][(infoset[at] != iset) & (x[at] > lo) & (x[at] < hi)]
            level = -float(d)
            y = level
            if len(others):  # interleaved with another set: the first free lane
                for off in _offsets():
                    spans = taken.setdefault(level + off, [])
                    if all(hi < a or lo > b for a, b in spans):
                        spans.append((lo, hi))
                        y = level + off
                        break
            out.append(Lane(int(iset), level, y, tuple(float(v) for v in xs)))
    return out


def draw_information_sets(ax, lanes, colors) -> None:
    """Draw :func:`information_set_lanes` on ``ax``: dashed lines, and a tick from each
    lane to each of its nodes; ``colors[k]`` is the colour of lane ``k`` (the deciding
    player's).  Every line gets the gid ``infoset:<index>``."""
    for lane, color in zip(lanes, colors, strict=True):
        gid = f"infoset:{lane.infoset}"
        style = {"ls": "--", "lw": 0.8, "color": color, "zorder": 2}
        lo, hi = lane.span
        ax.plot([lo, hi], [lane.y, lane.y], gid=gid, **style)
        if lane.y != lane.level:
            for v in lane.members:
                ax.plot([v, v], [lane.y, lane.level], gid=gid, **{**style, "ls": "-", "lw": 0.6})
