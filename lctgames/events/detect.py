"""Conflict events from robot trajectories (:func:`detect_conflicts`).

A pose table (:mod:`lctgames.events.trajectories`) becomes a conflict-event log
(:class:`~lctgames.events.EventLog`) with both rows of every conflict, ``opponent``,
``opponent_method``, ``horizon`` and ``group_size`` filled.  What detection assumes:

**Time steps.**  Within a trial, detection looks at every time at which some robot of the
trial has a pose (the union of their pose times; a simulator's ticks).  A robot exists from
its first pose to its last; in between, its position at a step is interpolated linearly
between its poses (exact at its own pose times).  Two robots "meet" only at steps where
both exist.

**Conflicts, with hysteresis.**  A conflict between robots ``a`` and ``b`` starts at the
first step at which their distance is ``<= radius`` while both are free (in no conflict),
and ends (``resolved``) at the first later step at which it is ``> exit_radius``
(``exit_radius >= radius``, default ``radius``).  A robot is in at most one conflict at a
time, so the log's rule that one robot's conflicts do not overlap holds by construction:
at each step, free robots within ``radius`` of each other are paired closest pair first
(exact ties in distance go by robot label); a robot already in a conflict is not paired
again until it ends.

**Dropped encounters.**  A conflict that would last less than ``min_duration`` is not a
conflict: it is not logged and does not keep its robots busy.  A conflict still going on
when one of its robots' trajectories ends (the end of the trial, or a robot that drops
out) has no resolution time: it keeps its robots busy but is not logged
(:attr:`Detection.open_at_end` counts them).

**Method** (``method_rule``): ``"start"`` takes the method in force at the conflict's
start (the ``method`` of the robot's last pose at or before it), or, when that pose records
none, the first method recorded during the conflict; ``"longest"`` the method in force for
the longest time during the conflict (ties: the one in force first), ignoring time with no
method recorded.  A robot with no method recorded during a conflict is an error naming it.
A constant ``method`` gives every row that method.

**Cost** (``cost``): ``"distance"`` the length of the robot's path during the conflict (of
its interpolated positions, so exact for straight moves between poses); ``"energy"`` the
change of the energy column between the conflict's start and end (interpolated like the
positions); ``"time"`` the duration ``resolved - start``.

**Horizon.**  Each trial's horizon is its last pose time, or ``horizon`` when given
(which must not be before any trial's last pose).  ``group_size`` is the number of robots
with poses in the trial.  A trial in which no conflict happens has no rows.

The pairs within ``exit_radius`` are found for all steps at once: with few robots a step,
by checking every pair of each step (vectorized, in chunks); in crowds, by one k-d tree
(:class:`scipy.spatial.cKDTree`) over the points ``(x, y, step * 4 * exit_radius)``, so
points of different steps are never within range of each other.  The pairing of the
encounters is one pass over them in time order (a heap), not over the steps.
``analysis/bench_detect.py`` measures the rows per second.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from lctgames.core.budget import Estimate
from lctgames.core.validation import NON_NEGATIVE, POSITIVE
from lctgames.errors import LctInputError
from lctgames.events.log import EventLog
from lctgames.events.trajectories import Trajectories

__all__ = ["COSTS", "METHOD_RULES", "Detection", "detect_conflicts", "parse_cost"]

#: Cost measures: path length, energy used (a column), duration.
COSTS = ("distance", "energy", "time")
#: How a conflict's method is chosen from the methods a robot ran during it.
METHOD_RULES = ("start", "longest")
_ENERGY = "energy-column:"
#: Peak bytes and seconds per robot position: measured 130-150 bytes of numpy arrays (10
#: and 50 robots a step, 10^6 positions; the k-d tree's own nodes come on top) and 1-3 µs
#: on 2 shared cores; rounded up.
_BYTES_PER_POINT = 300
_SECONDS_PER_POINT = 3e-6
#: Up to this many pairs per position, :func:`_runs` checks every pair of robots at each
#: step; beyond it (crowds), it asks a k-d tree for the near ones.
_PAIRS_PER_POINT = 16.0
_CHUNK = 1 << 21  # pairs checked at once (bounded memory)


def parse_cost(text: str) -> tuple[str, str | None]:
    """``"distance"``, ``"time"`` or ``"energy-column:C"`` as ``(kind, column)``.

    >>> parse_cost("energy-column:fuel")
    ('energy', 'fuel')
    >>> parse_cost("time")
    ('time', None)
    """
    text = str(text).strip()
    if text in ("distance", "time"):
        return text, None
    if text.startswith(_ENERGY) and text[len(_ENERGY) :].strip():
        return "energy", text[len(_ENERGY) :].strip()
    raise LctInputError(
        f"cost: expected distance, time or energy-column:NAME (a column of the pose table), "
        f"got {text!r}"
    )


@dataclass(frozen=True)
class Detection:
    """The result of :func:`detect_conflicts`.

    Attributes
    ----------
    log : EventLog
        Two rows per conflict (empty when there was none).
    conflicts : int
        Conflicts logged (``len(log) == 2 * conflicts``).
    open_at_end : int
        Conflicts still going on when a trajectory ended (not logged).
    too_short : int
        Encounters shorter than ``min_duration`` (not logged).
    steps : int
        Time steps examined (all trials).
    points : int
        Robot positions at those steps (interpolated poses).
    """

    log: EventLog
    conflicts: int
    open_at_end: int
    too_short: int
    steps: int
    points: int


@dataclass(frozen=True)
class _Grid:
    """Every robot's position at the steps of its trial: robot (segment) ``k`` has points
    ``off[k]:off[k + 1]`` at steps ``lo[k]:hi[k]`` (global step indices into ``times``)."""

    times: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    off: np.ndarray
    seg: np.ndarray  # segment of each point
    step: np.ndarray  # step of each point
    pose: np.ndarray  # the robot's last pose (sorted row) at or before the point's time
    x: np.ndarray
    y: np.ndarray
    energy: np.ndarray | None

    def point(self, seg: np.ndarray, step: np.ndarray) -> np.ndarray:
        """Point index of segment ``seg`` at step ``step``."""
        return self.off[seg] + (step - self.lo[seg])


def _grid(tr: Trajectories, segments: np.ndarray) -> _Grid:
    """Interpolate every robot at the union of its trial's pose times (vectorized)."""
    n_seg = len(segments) - 1
    by_time = np.lexsort((tr.t, tr.trial))
    ts, trs = tr.t[by_time], tr.trial[by_time]
    new = np.ones(len(ts), dtype=bool)
    new[1:] = (ts[1:] != ts[:-1]) | (trs[1:] != trs[:-1])
    gidx = np.empty(len(ts), dtype=np.int64)
    gidx[by_time] = np.cumsum(new) - 1  # each pose's step
    times = ts[new]
    lo, hi = gidx[segments[:-1]], gidx[segments[1:] - 1] + 1
    count = hi - lo
    Estimate(
        f"{int(count.sum())} robot positions at {len(times)} time steps",
        _BYTES_PER_POINT * float(count.sum()),
        _SECONDS_PER_POINT * float(count.sum()),
    ).require()
    off = np.concatenate([[0], np.cumsum(count)]).astype(np.int64)
    seg = np.repeat(np.arange(n_seg), count)
    step = np.arange(off[-1]) - off[seg] + lo[seg]
    row_seg = np.repeat(np.arange(n_seg), np.diff(segments))
    mark = np.zeros(off[-1], dtype=np.int64)
    mark[off[row_seg] + gidx - lo[row_seg]] = 1
    pose = np.cumsum(mark) - 1  # rows and points are both in (segment, time) order
    nxt = np.minimum(pose + 1, segments[1:][seg] - 1)
    t0, t1 = tr.t[pose], tr.t[nxt]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(t1 > t0, (times[step] - t0) / (t1 - t0), 0.0)

    def at(values: np.ndarray) -> np.ndarray:
        return values[pose] + w * (values[nxt] - values[pose])

    energy = None if tr.energy is None else at(tr.energy)
    return _Grid(times, lo, hi, off, seg, step, pose, at(tr.x), at(tr.y), energy)


@dataclass(frozen=True)
class _Runs:
    """Maximal runs of consecutive steps at which a pair is within the exit radius.

    Per run: the pair ``a < b`` (segments), its ``end`` step (the first step out of range,
    or where one of them stops existing: then ``open``) and its records ``inner`` (within
    the radius) as ``first:last`` into ``step``/``dist`` (step order).
    """

    a: np.ndarray
    b: np.ndarray
    end: np.ndarray
    open: np.ndarray
    first: np.ndarray
    last: np.ndarray
    step: np.ndarray
    dist: np.ndarray


def _tree_pairs(grid: _Grid, exit_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Candidate pairs of points: one k-d tree over ``(x, y, step * 4 * exit_radius)``."""
    from scipy.spatial import cKDTree  # scipy's spatial module: only detection needs it

    z = grid.step * (4.0 * exit_radius)  # steps apart are never in range of each other
    tree = cKDTree(np.column_stack([grid.x, grid.y, z]), balanced_tree=False, compact_nodes=False)
    pairs = tree.query_pairs(exit_radius * (1 + 1e-9), output_type="ndarray")
    return pairs[:, 0], pairs[:, 1]


def _step_pairs(grid: _Grid, exit_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of points within ``exit_radius`` at the same step, by checking every pair of
    each step: the steps with ``c`` robots as one ``(steps, c)`` array each, in chunks of
    about :data:`_CHUNK` pairs."""
    order = np.argsort(grid.step, kind="stable")
    x, y = grid.x[order], grid.y[order]  # contiguous per step
    starts = np.flatnonzero(np.diff(grid.step[order], prepend=-1))
    sizes = np.diff(np.append(starts, order.size))
    out_i, out_j = [], []
    reach = (exit_radius * (1 + 1e-9)) ** 2  # candidates: _runs keeps those within range
    for c in np.unique(sizes[sizes > 1]).tolist():
        u, v = np.triu_indices(c, 1)
        blocks = starts[sizes == c]
        per = max(1, _CHUNK // len(u))
        for lo in range(0, len(blocks), per):
            idx = blocks[lo : lo + per, None] + np.arange(c)
            bx, by = x[idx], y[idx]
            b, k = np.nonzero((bx[:, u] - bx[:, v]) ** 2 + (by[:, u] - by[:, v]) ** 2 <= reach)
            out_i.append(order[idx[b, u[k]]])
            out_j.append(order[idx[b, v[k]]])
    if not out_i:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(out_i), np.concatenate(out_j)


def _runs(grid: _Grid, radius: float, exit_radius: float) -> _Runs:
    counts = np.bincount(grid.step)
    every_pair = float(np.sum(counts * (counts - 1.0) / 2))
    # few robots a step (the usual case): checking every pair beats building the tree
    pairs = _step_pairs if every_pair <= _PAIRS_PER_POINT * len(grid.step) else _tree_pairs
    i, j = pairs(grid, exit_radius)
    dist = np.hypot(grid.x[i] - grid.x[j], grid.y[i] - grid.y[j])
    keep = (dist <= exit_radius) & (grid.step[i] == grid.step[j])
    i, j, dist = i[keep], j[keep], dist[keep]
    a, b = np.minimum(grid.seg[i], grid.seg[j]), np.maximum(grid.seg[i], grid.seg[j])
    step = grid.step[i]
    order = np.lexsort((step, b, a))
    a, b, step, dist = a[order], b[order], step[order], dist[order]
    new = np.ones(len(a), dtype=bool)
    new[1:] = (a[1:] != a[:-1]) | (b[1:] != b[:-1]) | (step[1:] != step[:-1] + 1)
    run = np.cumsum(new) - 1
    heads = np.flatnonzero(new)
    tails = np.append(heads[1:], len(a))[: len(heads)] - 1
    inner = np.flatnonzero(dist <= radius)
    first = np.searchsorted(run[inner], np.arange(len(heads)), "left")
    last = np.searchsorted(run[inner], np.arange(len(heads)), "right")
    ra, rb = a[heads], b[heads]
    end = step[tails] + 1
    return _Runs(
        ra,
        rb,
        end,
        end >= np.minimum(grid.hi[ra], grid.hi[rb]),
        first,
        last,
        step[inner],
        dist[inner],
    )


def _pair(runs: _Runs, times: np.ndarray, n_seg: int, min_duration: float):
    """Accept encounters in time order, closest pair first at each step; returns the
    accepted ``(a, b, start step, end step)`` and the counts of open and short ones."""
    busy = [0] * n_seg  # the step at which each robot is free again
    a, b, end, is_open = (v.tolist() for v in (runs.a, runs.b, runs.end, runs.open))
    first, last = runs.first.tolist(), runs.last.tolist()
    step, dist = runs.step, runs.dist
    steps, dists = step.tolist(), dist.tolist()
    heap = [
        (steps[first[r]], dists[first[r]], a[r], b[r], r)
        for r in range(len(a))
        if last[r] > first[r]
    ]
    heapq.heapify(heap)
    accepted: list[tuple[int, int, int, int]] = []
    n_open = n_short = 0
    while heap:
        s, _, ra, rb, r = heapq.heappop(heap)
        free = max(busy[ra], busy[rb])
        if free > s:  # one of them is busy: try again at its first step in range after that
            k = first[r] + int(np.searchsorted(step[first[r] : last[r]], free))
            if k < last[r]:
                heapq.heappush(heap, (steps[k], dists[k], ra, rb, r))
            continue
        e = end[r]
        if is_open[r]:
            busy[ra] = busy[rb] = e
            n_open += 1
        elif times[e] - times[s] < min_duration:
            n_short += 1
        else:
            busy[ra] = busy[rb] = e
            accepted.append((ra, rb, s, e))
    return accepted, n_open, n_short


def _expand(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(owner, index)`` of every index in the ranges ``lo[k]..hi[k]`` (inclusive)."""
    count = hi - lo + 1
    owner = np.repeat(np.arange(len(lo)), count)
    return owner, np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count) + lo[owner]


def _longest(tr: Trajectories, seg_end, p0, p1, start, end) -> np.ndarray:
    """Per row, the method in force longest in ``[start, end]`` (ties: the earliest);
    -1 where none is recorded.  ``p0``/``p1``: the robot's poses in force at the ends,
    ``seg_end`` the end of its rows."""
    owner, k = _expand(p0, p1)
    seg_end = seg_end[owner]
    t_next = np.where(k + 1 < seg_end, tr.t[np.minimum(k + 1, len(tr.t) - 1)], np.inf)
    t_from = np.maximum(tr.t[k], start[owner])
    dur = np.minimum(t_next, end[owner]) - t_from
    m = tr.method[k]
    ok = (m >= 0) & (dur > 0)
    owner, m, dur, t_from = owner[ok], m[ok], dur[ok], t_from[ok]
    n_m = max(len(tr.method_labels), 1)
    key = owner * n_m + m
    uniq, inv = np.unique(key, return_inverse=True)
    total = np.bincount(inv, dur, len(uniq))
    begin = np.full(len(uniq), np.inf)
    np.minimum.at(begin, inv, t_from)
    u_owner = uniq // n_m
    pick = np.lexsort((begin, -total, u_owner))
    u_owner, u_m = u_owner[pick], (uniq % n_m)[pick]
    head = np.ones(len(u_owner), dtype=bool)
    head[1:] = u_owner[1:] != u_owner[:-1]
    out = np.full(len(p0), -1, dtype=np.int64)
    out[u_owner[head]] = u_m[head]
    return out


def _at_start(tr: Trajectories, seg_end, p0, p1, end) -> np.ndarray:
    """Per row, the method of pose ``p0``, else the first recorded in ``(p0, p1]`` before
    ``end``; -1 where none is."""
    n = len(tr.t)
    idx = np.where(tr.method >= 0, np.arange(n), n)
    nxt = np.minimum.accumulate(idx[::-1])[::-1]  # next pose (this one included) with one
    k = nxt[p0]
    ok = (k < seg_end) & (k <= p1)
    ok[ok] &= tr.t[k[ok]] < end[ok]
    return np.where(ok, tr.method[np.minimum(k, n - 1)], -1)


def _methods(tr, grid, segments, rob, ps, pe, start, end, rule) -> np.ndarray:
    p0, p1 = grid.pose[ps], grid.pose[pe]
    seg_end = segments[1:][rob]
    if rule == "start":
        m = _at_start(tr, seg_end, p0, p1, end)
    else:
        m = _longest(tr, seg_end, p0, p1, start, end)
    bad = np.flatnonzero(m < 0)
    if bad.size:
        i = int(bad[np.argmin(start[bad])])
        raise LctInputError(
            f"{tr.where(int(p0[i]))}: robot {str(tr.robot_labels[tr.robot[p0[i]]])!r} of trial "
            f"{str(tr.trial_labels[tr.trial[p0[i]]])!r} has no method recorded during its conflict "
            f"from t={float(start[i])!r} to t={float(end[i])!r} (another method column, "
            f"e.g. a simulator's cycle_method, may have one: --method-column C; or one "
            f"method for every robot: --method NAME)"
        )
    return m


def _check_args(radius, exit_radius, min_duration, method_rule, cost, horizon):
    radius = POSITIVE.check("radius", radius)
    exit_radius = radius if exit_radius is None else POSITIVE.check("exit radius", exit_radius)
    if exit_radius < radius:
        raise LctInputError(
            f"exit radius must be >= radius (hysteresis: a conflict ends only beyond it), "
            f"got {exit_radius!r} < {radius!r}"
        )
    min_duration = NON_NEGATIVE.check("min duration", min_duration)
    if method_rule not in METHOD_RULES:
        raise LctInputError(
            f"method rule must be one of {', '.join(METHOD_RULES)}, got {method_rule!r}"
        )
    if cost not in COSTS:
        raise LctInputError(f"cost must be one of {', '.join(COSTS)}, got {cost!r}")
    horizon = None if horizon is None else POSITIVE.check("horizon", horizon)
    return radius, exit_radius, min_duration, horizon


def _horizons(tr: Trajectories, horizon: float | None) -> np.ndarray:
    """Per trial code, its horizon (checked against its last pose)."""
    n = len(tr.trial_labels)
    last = np.full(n, -np.inf)
    np.maximum.at(last, tr.trial, tr.t)
    if horizon is None:
        return last
    late = np.flatnonzero(last > horizon)
    if late.size:
        k = int(late[0])
        rows = np.flatnonzero((tr.trial == k) & (tr.t == last[k]))
        raise LctInputError(
            f"horizon {horizon!r} is before the last pose of trial {str(tr.trial_labels[k])!r} "
            f"(t={float(last[k])!r}, {tr.where(int(rows[0]))}): the horizon must cover "
            "the trajectories"
        )
    return np.full(n, horizon)


def detect_conflicts(
    traj: Trajectories,
    radius: float,
    *,
    exit_radius: float | None = None,
    min_duration: float = 0.0,
    method: str | None = None,
    method_rule: str = "start",
    cost: str = "distance",
    horizon: float | None = None,
) -> Detection:
    """Conflict events from a pose table (see the module docstring for the rules).

    Parameters
    ----------
    traj : Trajectories
        From :func:`~lctgames.events.trajectories.read_trajectories`,
        :func:`~lctgames.events.trajectories.pose_table` or
        :func:`~lctgames.events.rosbag.read_bag`.
    radius : float
        A conflict starts when two free robots come within it (``> 0``).
    exit_radius : float, optional
        It ends when they are farther apart than this (``>= radius``; default ``radius``).
    min_duration : float
        Shorter encounters are not conflicts (default 0: every one is).
    method : str, optional
        One method for every robot, instead of the poses' ``method``.
    method_rule : {"start", "longest"}
    cost : {"distance", "energy", "time"}
        ``"energy"`` needs the table's energy column.
    horizon : float, optional
        Every trial's horizon (default: each trial's last pose time).

    Returns
    -------
    Detection

    Raises
    ------
    LctInputError
        For a bad parameter, a horizon before a trial's last pose, a missing energy
        column or a robot with no method recorded during one of its conflicts.

    Examples
    --------
    Two robots drive at each other along a line, pass and part:

    >>> from lctgames.events.trajectories import pose_table
    >>> t = [0, 1, 2, 3, 4] * 2
    >>> tr = pose_table(trial=[1] * 10, robot=["a"] * 5 + ["b"] * 5, t=t,
    ...                 x=[0, 1, 2, 3, 4] + [4, 3, 2, 1, 0], y=[0] * 10,
    ...                 method=["noise"] * 5 + ["repel"] * 5)
    >>> d = detect_conflicts(tr, radius=2, exit_radius=3)
    >>> d.log.start.tolist(), d.log.resolved.tolist(), d.log.opponent.tolist()
    ([1.0, 1.0], [4.0, 4.0], ['b', 'a'])
    >>> d.log.cost.tolist(), d.log.opponent_method.tolist()
    ([3.0, 3.0], ['repel', 'noise'])
    """
    radius, exit_radius, min_duration, horizon = _check_args(
        radius, exit_radius, min_duration, method_rule, cost, horizon
    )
    if cost == "energy" and traj.energy is None:
        raise LctInputError(f"{traj.source}: cost energy needs an energy column (none was read)")
    if method is None and not traj.has_method:
        raise LctInputError(
            f"{traj.source}: no pose records a method: give a method column (or topic) or one "
            "method for every robot"
        )
    if method is not None and not str(method).strip():
        raise LctInputError("method must be a non-empty name")
    horizons = _horizons(traj, horizon)
    segments = traj.segments
    grid = _grid(traj, segments)
    runs = _runs(grid, radius, exit_radius)
    accepted, n_open, n_short = _pair(runs, grid.times, len(segments) - 1, min_duration)
    acc = np.array(accepted, dtype=np.int64).reshape(-1, 4)
    rob = np.concatenate([acc[:, 0], acc[:, 1]])
    opp = np.concatenate([acc[:, 1], acc[:, 0]])
    s, e = np.tile(acc[:, 2], 2), np.tile(acc[:, 3], 2)
    ps, pe = grid.point(rob, s), grid.point(rob, e)
    start, end = grid.times[s], grid.times[e]
    first = segments[:-1]
    if method is not None:
        labels = np.array([str(method).strip()])
        mcode = np.zeros(len(rob), dtype=np.int64)
    else:
        labels = traj.method_labels
        mcode = _methods(traj, grid, segments, rob, ps, pe, start, end, method_rule)
    if cost == "time":
        spent = end - start
    elif cost == "distance":
        step_len = np.hypot(np.diff(grid.x, prepend=0.0), np.diff(grid.y, prepend=0.0))
        step_len[grid.off[:-1]] = 0.0  # no step into a robot's first point
        path = np.cumsum(step_len)
        spent = path[pe] - path[ps]
    else:
        assert grid.energy is not None
        spent = np.abs(grid.energy[pe] - grid.energy[ps])
    trial = traj.trial[first[rob]]
    half = len(acc)
    order = np.lexsort((traj.robot[first[rob]], start, trial))
    log = EventLog(
        trial=traj.trial_labels[trial][order],
        robot=traj.robot_labels[traj.robot[first[rob]]][order],
        start=start[order],
        resolved=end[order],
        method=labels[mcode][order] if len(labels) else np.array([], dtype=str),
        cost=spent[order],
        opponent=traj.robot_labels[traj.robot[first[opp]]][order],
        opponent_method=labels[np.r_[mcode[half:], mcode[:half]]][order] if len(labels) else None,
        horizon=horizons[trial][order],
        group_size=np.bincount(traj.trial[first], minlength=len(traj.trial_labels))[trial][order],
        source=traj.source,
    )
    return Detection(log, half, n_open, n_short, len(grid.times), int(grid.off[-1]))
