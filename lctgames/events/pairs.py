"""The two rows of one conflict: pairing rows that name each other as opponents.

:func:`reciprocal_pairs` finds them (two sorts in all, in bounded blocks);
:func:`contradictions` lists the rows whose ``opponent_method`` contradicts the
opponent's own row of the same conflict (the consistency rule of
:mod:`lctgames.events`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lctgames.events.columns import stable_order

__all__ = ["reciprocal_pairs", "contradictions"]

_CHUNK = 1 << 18  # rows per block when pairing rows (bounds the temporaries)


def _pair_blocks(trial, robot, opponent, start, resolved, by_start=None):
    """Yield ``(i, j)`` blocks of :func:`reciprocal_pairs` (see there)."""
    tc, rc, oc = (np.asarray(x) for x in (trial, robot, opponent))
    start, resolved = np.asarray(start, dtype=float), np.asarray(resolved, dtype=float)
    has = oc >= 0
    rows = np.flatnonzero(has).astype(np.int32 if len(start) < 2**31 else np.int64)
    if rows.size < 2:
        return
    width = int(max(rc.max(initial=0), oc.max(initial=0))) + 1
    n_trials = int(tc.max(initial=0)) + 1
    wide = np.int32 if n_trials * width * width < 2**31 and tc.min(initial=0) >= 0 else np.int64
    r, o = rc[rows].astype(wide, copy=False), oc[rows].astype(wide, copy=False)
    pair = (tc[rows].astype(wide, copy=False) * width + np.minimum(r, o)) * width + np.maximum(r, o)
    side = r < o
    del r, o
    if pair.min() < 0 or pair.max() >= 2**31:
        pair = np.unique(pair, return_inverse=True)[1]
    pair = pair.astype(np.uint16 if pair.max() < 2**16 else np.int32)
    if by_start is None:
        by_start = np.argsort(start)
    pos = np.full(len(start), -1, dtype=rows.dtype)
    pos[rows] = np.arange(rows.size, dtype=rows.dtype)
    local = stable_order(pair, pos[by_start[has[by_start]]])  # by pair, then start
    del pos
    p = pair[local]
    del pair
    m = local.size
    group_start = np.r_[0, np.flatnonzero(p[1:] != p[:-1]) + 1].astype(np.int64)
    at = np.searchsorted(group_start, np.arange(0, m, _CHUNK))
    bounds = np.unique(group_start[np.minimum(at, len(group_start) - 1)])
    for b0, b1 in zip(bounds, np.r_[bounds[1:], m], strict=True):
        # Arrays in pair order, so that the lookups below stay local in memory.
        ordered = rows[local[b0:b1]]
        pb, sb = p[b0:b1], side[local[b0:b1]]
        s, e = start[ordered], resolved[ordered]
        idx = np.arange(b1 - b0)
        gs = group_start[np.searchsorted(group_start, b0) : np.searchsorted(group_start, b1)] - b0
        gstart = np.repeat(gs, np.diff(np.r_[gs, b1 - b0]))
        last_a = np.maximum.accumulate(np.where(sb, idx, -1))
        last_b = np.maximum.accumulate(np.where(sb, -1, idx))
        other = np.where(sb, last_b, last_a)
        del last_a, last_b
        ok = other >= gstart
        tie = (pb[1:] == pb[:-1]) & (sb[1:] != sb[:-1]) & (s[1:] == s[:-1])
        pi = np.r_[idx[ok], idx[:-1][tie]]
        pj = np.r_[other[ok], idx[1:][tie]]
        si, ei, sj, ej = s[pi], e[pi], s[pj], e[pj]
        overlapping = ((sj < ei) & (si < ej)) | (si == sj)
        yield ordered[pi[overlapping]], ordered[pj[overlapping]]


def reciprocal_pairs(
    trial: ArrayLike,
    robot: ArrayLike,
    opponent: ArrayLike,
    start: ArrayLike,
    resolved: ArrayLike,
    by_start: ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Row pairs that are the two rows of one conflict (module docstring).

    Rows ``i`` and ``j`` pair up when they are of the same trial, each names the other's
    robot as opponent, and their intervals overlap (share some time, or start at the
    same instant).

    Parameters
    ----------
    trial, robot, opponent : array_like of int
        Integer codes; robots and opponents in one code space; ``opponent < 0`` unknown.
    start, resolved : array_like of float
        Conflicts of one robot must not overlap (as a valid log guarantees).
    by_start : array_like of int, optional
        An argsort of ``start``, if already known.

    Returns
    -------
    i, j : ndarray of int
        Paired rows (a pair may be listed twice).

    Notes
    -----
    Rows of the two robots of a pair that name each other are merged in order of start
    time.  Each robot's own conflicts do not overlap, so if two such rows overlap, one of
    them is the other robot's latest row starting at or before its own start: checking
    every row against that one row (and an equal start just after it) finds every pair,
    with two sorts in all.
    """
    blocks = list(_pair_blocks(trial, robot, opponent, start, resolved, by_start))
    if not blocks:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks])


def contradictions(
    trial: ArrayLike,
    robot: ArrayLike,
    opponent: ArrayLike,
    start: ArrayLike,
    resolved: ArrayLike,
    method: ArrayLike,
    opponent_method: ArrayLike,
    by_start: ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Rows whose ``opponent_method`` contradicts the opponent's own row of that conflict.

    Parameters
    ----------
    trial, robot, opponent : array_like of int
        As in :func:`reciprocal_pairs` (``opponent < 0`` unknown).
    start, resolved : array_like of float
    method, opponent_method : array_like of int
        Method codes in one code space; ``opponent_method < 0`` unknown.
    by_start : array_like of int, optional

    Returns
    -------
    claim, about : ndarray of int
        Row ``claim[k]`` names the opponent whose row ``about[k]`` of the same conflict
        used another method than ``claim[k]``'s ``opponent_method`` (sorted by ``claim``).

    Notes
    -----
    Simulators whose robots can enter a conflict while the other robot is still in an
    earlier one (so one conflict of ``b`` spans two of ``a``) call this before building
    their log and drop the opponent's name from those rows.
    """
    own = np.asarray(method)
    opp_m = np.asarray(opponent_method)
    claims, abouts = [np.zeros(0, dtype=np.intp)], [np.zeros(0, dtype=np.intp)]
    for i, j in _pair_blocks(trial, robot, opponent, start, resolved, by_start):
        bad_i = (opp_m[i] >= 0) & (opp_m[i] != own[j])  # i's claim about j
        bad_j = (opp_m[j] >= 0) & (opp_m[j] != own[i])  # j's claim about i
        claims += [i[bad_i], j[bad_j]]
        abouts += [j[bad_i], i[bad_j]]
    claim, about = np.concatenate(claims), np.concatenate(abouts)
    k = np.argsort(claim, kind="stable")
    return claim[k], about[k]
