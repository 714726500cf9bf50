"""The step kernels of the grid worlds, vectorised over all agents of all trials.

Every agent moves at most one cell N/S/W/E per step.  :func:`step_targets` says where
each agent wants to go (a shortest-path step to its goal, or a coordination method's
move), :func:`resolve_moves` lets the agents move at once without ever sharing a cell,
and :func:`pick_true` is the random tie-break both use.  The maze
(:mod:`lctgames.sim.maze`) runs them on its corridors; the patrol
(:mod:`lctgames.sim.patrol`) on its map, with the opponent's cell or the home dock as
the goal.  Agents are flat (``trial * n_agents + agent``) and every trial has its own
copy of the cells (``gpos = cell + trial * n_cells``), so one occupancy array ``occ``
serves the whole batch.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

__all__ = ["GridMap", "pick_true", "resolve_moves", "step_targets"]


class GridMap(Protocol):
    """What the kernels read of a map: its neighbour table and distance fields.

    ``nbr[c, k]`` is the passable neighbour of cell ``c`` in direction ``k`` (N, S, W,
    E; -1 for a wall); ``dist[g]`` the distance of every cell to goal ``g`` (a maze's
    goals, or every cell of a patrol map), ``dist[g, c] == -1`` where unreachable.
    """

    @property
    def nbr(self) -> np.ndarray: ...

    @property
    def dist(self) -> np.ndarray: ...


def pick_true(mask: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Column of a uniformly random True entry of each row of ``mask`` (-1 if none)."""
    cnt = mask.sum(axis=1)
    k = np.minimum((u * cnt).astype(np.int64), np.maximum(cnt - 1, 0))
    cs = np.cumsum(mask, axis=1)
    col = np.argmax(cs > k[:, None], axis=1)
    return np.where(cnt > 0, col, -1)


def resolve_moves(
    gpos: np.ndarray, gtgt: np.ndarray, prio: np.ndarray, occ: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simultaneous move resolution.

    Of several agents claiming one cell the one of lowest ``prio`` wins; a winner moves
    if its target is empty or vacated this step by an agent that itself moves (chains);
    cycles (head-on swaps, rotations) are refused.

    Returns ``(ok, opp, lost)``: whether each agent moves, the agent that blocked it
    (-1 if none) and whether it lost a claim on a contested cell.
    """
    A = gpos.size
    ok = np.zeros(A, dtype=bool)
    opp = np.full(A, -1, dtype=np.int64)
    lost = np.zeros(A, dtype=bool)
    mv = np.flatnonzero(gtgt != gpos)
    if mv.size == 0:
        return ok, opp, lost
    order = mv[np.lexsort((prio[mv], gtgt[mv]))]
    ts = gtgt[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = ts[1:] != ts[:-1]
    head = np.maximum.accumulate(np.where(first, np.arange(order.size), 0))
    losers = order[~first]
    opp[losers] = order[head[~first]]
    lost[losers] = True
    win = order[first]
    # status: 1 moves, -1 stays, 0 undecided
    status = np.full(A, -1, dtype=np.int8)
    occupant = occ[gtgt[win]]
    empty = occupant < 0
    status[win[empty]] = 1
    pend, pocc = win[~empty], occupant[~empty]
    status[pend] = 0
    opp[pend] = pocc
    while pend.size:
        s = status[pocc]
        dec = s != 0
        if not dec.any():
            break  # the rest are cycles (head-on swaps, rotations): refused
        status[pend[dec]] = s[dec]
        pend, pocc = pend[~dec], pocc[~dec]
    if pend.size:
        status[pend] = -1
    ok = status == 1
    opp[ok] = -1
    return ok, opp, lost


def step_targets(
    grid: GridMap,
    pos_l: np.ndarray,
    gpos: np.ndarray,
    goal: np.ndarray,
    coord: np.ndarray,
    kind: np.ndarray,
    phase: np.ndarray,
    avoid: np.ndarray,
    occ: np.ndarray,
    u: np.ndarray,
    B: int,
    C: int,
) -> np.ndarray:
    """Targets of all agents for one step (vectorized).

    An agent on task (``coord`` False) takes a shortest-path step towards ``goal``, free
    cells preferred; a coordinating one runs its method ``kind`` (0 wait, 1 aside: in its
    first ``phase`` a free neighbour other than ``avoid``, 2 back: a cell farther from the
    goal, 3 random: a uniformly random direction).  ``C`` is the number of cells of one
    trial's copy; ties are broken with the uniforms ``u[0]``.
    """
    nb = grid.nbr[pos_l]  # (A, 4), -1 = wall
    valid = nb >= 0
    nbc = np.where(valid, nb, pos_l[:, None])
    free_nb = valid & (occ[nbc + (gpos - pos_l)[:, None]] < 0)
    dflat = grid.dist.reshape(-1)
    g0 = goal * C
    d_here = dflat[g0 + pos_l][:, None]
    d_nb = dflat[g0[:, None] + nbc]
    closer = valid & (d_nb == d_here - 1)
    farther = valid & (d_nb == d_here + 1)
    cf = closer & free_nb
    ff = farther & free_nb
    # on task: shortest-path step, free cells preferred
    task = np.where(cf.any(axis=1)[:, None], cf, closer)
    # back off: a cell farther from the goal, free ones preferred
    back = np.where(ff.any(axis=1)[:, None], ff, farther)
    # aside, first step only: a free neighbour other than the blocked cell
    aside = free_nb & (nb != avoid[:, None])
    mode = np.where(coord, np.where((kind == 1) & (phase == 0), 1, np.where(kind == 2, 2, 3)), 0)
    m = mode[:, None]
    mask = np.where(m == 0, task, np.where(m == 1, aside, back & (m == 2)))
    col = pick_true(mask, u[0])
    rnd = coord & (kind == 3)
    col = np.where(rnd, np.minimum((u[0] * 4).astype(np.int64), 3), col)
    tgt = np.take_along_axis(nb, np.maximum(col, 0)[:, None], axis=1)[:, 0]
    return np.where((col >= 0) & (tgt >= 0), tgt, pos_l)
