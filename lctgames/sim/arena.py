"""What the continuous worlds share: disc robots in a rectangular arena.

The foraging world (:mod:`lctgames.sim.foraging`) and Balch's multi-foraging field
(:mod:`lctgames.sim.multiforage`) both place discs at random without overlap
(:func:`place_discs`) and move their robots so that two discs never overlap: a move
that would bring two robots closer than two radii is undone (:func:`undo_overlaps`).
Arrays have shape ``(trials, robots)`` (or ``(teams, robots)``); nothing loops over
robots or trials.
"""

from __future__ import annotations

import numpy as np

from lctgames.errors import LctInputError

__all__ = ["place_discs", "undo_overlaps"]


def place_discs(
    rng: np.random.Generator,
    trials: int,
    n: int,
    w: float,
    h: float,
    margin: float,
    min_dist: float,
    goal: tuple[float, float],
    goal_clear: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Random non-overlapping points per trial (rejection sampling, vectorized over trials).

    Point ``i`` of every trial is drawn uniformly in ``[margin, w - margin] x [margin, h -
    margin]``, at least ``goal_clear`` from ``goal`` and ``min_dist`` from the points
    before it (redrawn, for the trials that failed, until it is).

    Returns
    -------
    xs, ys : ndarray, shape (trials, n)

    Raises
    ------
    LctInputError
        A point that could not be placed in 10,000 draws (the arena is too full).
    """
    xs = np.empty((trials, n))
    ys = np.empty((trials, n))
    for i in range(n):
        todo = np.arange(trials)
        for _ in range(10000):
            px = rng.uniform(margin, w - margin, size=len(todo))
            py = rng.uniform(margin, h - margin, size=len(todo))
            ok = (px - goal[0]) ** 2 + (py - goal[1]) ** 2 >= goal_clear**2
            if i:
                d2 = (xs[todo, :i] - px[:, None]) ** 2 + (ys[todo, :i] - py[:, None]) ** 2
                ok &= np.all(d2 >= min_dist**2, axis=1)
            xs[todo[ok], i] = px[ok]
            ys[todo[ok], i] = py[ok]
            todo = todo[~ok]
            if not len(todo):
                break
        else:  # pragma: no cover - guarded by the configs' area checks
            raise LctInputError("could not place the robots without overlap; enlarge the arena")
    return xs, ys


def undo_overlaps(
    pairs: tuple[np.ndarray, np.ndarray, np.ndarray],
    x: np.ndarray,
    y: np.ndarray,
    nx: np.ndarray,
    ny: np.ndarray,
    moved: np.ndarray,
    min_c: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The new centres ``(nx, ny)`` with every move that makes two discs overlap undone.

    ``pairs = (trial, i, j)`` are the robot pairs that can collide (closer than two radii
    plus two steps before the move, each pair once); ``(x, y)`` the centres before the
    move and ``moved`` the robots that moved (updated in place: a robot sent back has not
    moved).  Both robots of a pair closer than ``min_c`` (two radii) after the move go
    back, if they moved, until no pair overlaps.
    """
    qt, qi, qj = pairs
    while len(qt):
        ddx = nx[qt, qi] - nx[qt, qj]
        ddy = ny[qt, qi] - ny[qt, qj]
        hit = ddx * ddx + ddy * ddy < min_c * min_c * (1 - 1e-9)
        if not hit.any():
            break
        bad = np.zeros(moved.shape, dtype=bool)
        bad[qt[hit], qi[hit]] = True
        bad[qt[hit], qj[hit]] = True
        bad &= moved
        if not bad.any():  # pragma: no cover - the state before the move had no overlap
            break
        nx = np.where(bad, x, nx)
        ny = np.where(bad, y, ny)
        moved &= ~bad
    return nx, ny
