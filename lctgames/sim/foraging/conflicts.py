"""Conflicts of the foraging robots: when they begin and end, how methods steer, the log.

Kernels of :func:`lctgames.sim.foraging.simulate`: :func:`end_conflicts` (at the start of
a tick), :func:`start_conflicts` (the selector picks a method), :func:`steer` (the method
overrides the task direction: noise, aggression's phases, repel) and :func:`advance`
(timed phases after the move).  :class:`Conflicts` holds the per-robot conflict state and
records one event row per conflict when it closes.
"""

from __future__ import annotations

import numpy as np

from lctgames.sim.foraging.methods import KINDS
from lctgames.sim.foraging.world import Neighbours, Run, Task, World

__all__ = ["Conflicts", "end_conflicts", "start_conflicts", "steer", "advance"]

NOISE, AGGR, REPEL = (KINDS.index(k) for k in ("noise", "aggression", "repel"))

_EVENT_KEYS = (
    "trial",
    "robot",
    "start",
    "resolved",
    "method",
    "opponent",
    "opponent_method",
    "cost",
    "true_cost",
    "motion_ticks",
    "density",
    "distance",
)


class Conflicts:
    """Per-robot conflict state of a batch, shape ``(trials, robots)`` each.

    ``cf`` the method index in use (-1: doing the task), ``start`` its start tick, ``opp``
    the opponent and ``oppm`` its method at that moment (-1: not coordinating), ``phase``
    and ``timer`` of the timed methods (aggression: 0 stop, 1 meek, 2 push), ``done`` a
    method that declared itself finished, ``ax, ay`` the unit vector away from the
    opponent, ``cost`` reported and ``true`` spent fuel, ``moves`` motion ticks, ``dens``
    the local density and ``dist`` the edge distance (radii) at the start; ``thr`` is the
    centre distance at which each robot declares a conflict (that of the combination it
    holds, ``held``, when the methods' distances differ, thesis §6.1).
    """

    def __init__(self, run: Run, state, rng: np.random.Generator):
        T, N = run.T, run.N
        self.run = run
        self.state = state
        if run.multi_r:
            self.held = np.asarray(state.initial(T * N, rng), dtype=np.int64).reshape(T, N)
            self.thr = run.thr_m[self.held]
        else:
            self.thr = np.full((T, N), run.thr_m[0])
        self.cf = np.full((T, N), -1, dtype=np.int64)
        self.start = np.zeros((T, N), dtype=np.int64)
        self.opp = np.zeros((T, N), dtype=np.int64)
        self.oppm = np.full((T, N), -1, dtype=np.int64)
        self.phase = np.zeros((T, N), dtype=np.int64)
        self.timer = np.zeros((T, N), dtype=np.int64)
        self.done = np.zeros((T, N), dtype=bool)
        self.ax = np.zeros((T, N))
        self.ay = np.zeros((T, N))
        self.cost = np.zeros((T, N))
        self.true = np.zeros((T, N))
        self.moves = np.zeros((T, N), dtype=np.int64)
        self.dens = np.zeros((T, N), dtype=np.int64)
        self.dist = np.zeros((T, N))
        self.events: dict[str, list] = {k: [] for k in _EVENT_KEYS}

    def kind_now(self, incf: np.ndarray) -> np.ndarray:
        """Method family code of each robot's conflict (-1 when not in one)."""
        return np.where(incf, self.run.kinds[np.maximum(self.cf, 0)], -1)

    def close(self, mask: np.ndarray, t_end: float) -> None:
        """End the conflicts in ``mask`` at ``t_end``: record their rows, tell the selector."""
        ti, ri = np.nonzero(mask)
        if not len(ti):
            return
        ev, dt = self.events, self.run.dt
        ev["trial"].append(ti)
        ev["robot"].append(ri)
        ev["start"].append(self.start[ti, ri] * dt)
        ev["resolved"].append(np.full(len(ti), t_end))
        ev["method"].append(self.cf[ti, ri])
        ev["opponent"].append(self.opp[ti, ri])
        ev["opponent_method"].append(self.oppm[ti, ri])
        ev["cost"].append(self.cost[ti, ri])
        ev["true_cost"].append(self.true[ti, ri])
        ev["motion_ticks"].append(self.moves[ti, ri])
        ev["density"].append(self.dens[ti, ri])
        ev["distance"].append(self.dist[ti, ri])
        self.state.resolved(ti * self.run.N + ri, t_end, self.cost[ti, ri])
        self.cf[ti, ri] = -1
        self.done[ti, ri] = False

    @property
    def n_parts(self) -> int:
        """How many batches of events have been recorded (one per :meth:`close` with rows)."""
        return len(self.events["trial"])

    def columns(self, finish: np.ndarray, first: int = 0) -> dict:
        """The recorded events as sorted columns of the event schema (plus extras); with
        ``first``, only those recorded from the ``first``-th batch on (:attr:`n_parts`)."""
        run, cfg = self.run, self.run.cfg
        cols = {}
        for key, parts in self.events.items():
            cols[key] = np.concatenate(parts[first:]) if parts[first:] else np.zeros(0, np.int64)
        # chronological order within each (trial, robot)
        order = np.lexsort((cols["start"], cols["robot"], cols["trial"]))
        cols = {k: np.asarray(a)[order] for k, a in cols.items()}
        cols["method_index"] = cols["method"].astype(np.int64)
        labels = np.array(cfg.methods + ("",), dtype=object)
        cols["method"] = labels[cols["method"].astype(np.int64)].astype(str)
        om = cols["opponent_method"].astype(np.int64)
        cols["opponent_method"] = labels[np.where(om < 0, run.M, om)].astype(str)
        for key in ("start", "resolved", "cost", "true_cost", "distance"):
            cols[key] = np.asarray(cols[key], dtype=float)
        for key in ("trial", "robot", "opponent", "motion_ticks", "density"):
            cols[key] = np.asarray(cols[key], dtype=np.int64)
        trial_h = np.full(run.T, run.n_ticks * run.dt)
        if cfg.stop_when_done:
            trial_h = np.where(np.isnan(finish), trial_h, np.round(finish, 9))
        cols["horizon"] = trial_h[cols["trial"]]
        cols["group_size"] = np.full(len(cols["trial"]), run.N, dtype=np.int64)
        cols["start"] = np.round(cols["start"], 9)
        cols["resolved"] = np.round(cols["resolved"], 9)
        return cols


def end_conflicts(c: Conflicts, k: int, now: float, dmin, running) -> None:
    """Close the conflicts that end at the start of tick ``k``: the method declared itself
    done, the robot stopped (out of fuel or trial over), the method ran ``max_conflict``,
    or noise has no robot ahead within the conflict distance any more."""
    incf = c.cf >= 0
    if not incf.any():
        return
    fin = incf & (
        c.done
        | ~running
        | (k - c.start >= c.run.max_ticks)
        | ((c.kind_now(incf) == NOISE) & (dmin >= c.thr) & (k > c.start))
    )
    c.close(fin, now)


def start_conflicts(
    c: Conflicts, w: World, nb: Neighbours, k: int, now: float, running, rng
) -> None:
    """Start a conflict for every running robot on task with a robot ahead within its
    conflict distance; the selector picks each one's method (its state: the density;
    its opponent: the nearest robot ahead)."""
    run = c.run
    cand = running & (c.cf < 0) & (nb.dmin < c.thr)
    if not cand.any():
        return
    ti, ri = np.nonzero(cand)
    dens = np.sum(nb.d2[ti, ri] < run.cfg.density_radius**2, axis=1)
    opp = nb.jmin[ti, ri]
    m = np.asarray(
        c.state.conflict(ti * run.N + ri, dens, now, rng, opponents=ti * run.N + opp),
        dtype=np.int64,
    )
    c.cf[ti, ri] = m
    c.start[ti, ri] = k
    c.opp[ti, ri] = opp
    c.cost[ti, ri] = 0.0
    c.true[ti, ri] = 0.0
    c.moves[ti, ri] = 0
    c.dens[ti, ri] = dens
    c.dist[ti, ri] = (nb.dmin[ti, ri] - run.min_c) / run.r
    if run.multi_r:
        c.held[ti, ri] = m
        c.thr[ti, ri] = run.thr_m[m]
    c.phase[ti, ri] = 0
    km = run.kinds[m]
    c.timer[ti, ri] = np.where(
        km == AGGR, run.stop_ticks, np.where(km == REPEL, run.repel_ticks[m], 0)
    )
    dd = np.maximum(nb.dmin[ti, ri], 1e-12)
    c.ax[ti, ri] = (w.x[ti, ri] - w.x[ti, opp]) / dd
    c.ay[ti, ri] = (w.y[ti, ri] - w.y[ti, opp]) / dd
    c.oppm[ti, ri] = c.cf[ti, opp]


def steer(c: Conflicts, task: Task, nb: Neighbours, running, rng):
    """Velocity of every robot: the task heading, overridden by its method in a conflict.

    Repel and aggression's meek phase back away from the opponent, aggression's stop
    phase stands still, noise adds a virtual repulsion from robots within the conflict
    distance and a random vector of its gain (one uniform angle per noise robot).

    Returns ``(vx, vy, spd, incf, steered)``: unit direction, speed, who is in a conflict
    and whose heading the method sets this tick (repel, aggression's meek phase, noise;
    not aggression's stop phase or its push phase, which drives on along the task heading).
    """
    run = c.run
    vx, vy = task.ux.copy(), task.uy.copy()
    spd = np.where(running, run.v, 0.0)
    incf = c.cf >= 0
    if not incf.any():
        return vx, vy, spd, incf, incf
    kind_now = c.kind_now(incf)
    away = (kind_now == REPEL) | ((kind_now == AGGR) & (c.phase == 1))
    steered = away | (kind_now == NOISE)
    vx = np.where(away, c.ax, vx)
    vy = np.where(away, c.ay, vy)
    spd = np.where((kind_now == AGGR) & (c.phase == 0), 0.0, spd)
    ni, nr = np.nonzero(kind_now == NOISE)
    if len(ni):
        min_c = run.min_c
        dn = np.sqrt(nb.d2[ni, nr])
        th = c.thr[ni, nr][:, None]
        wgt = np.where(dn < th, 1.0 - (dn - min_c) / np.maximum(th - min_c, 1e-12), 0.0)
        wgt = np.clip(wgt, 0.0, 1.0) / dn
        ox, oy = nb.offsets(ni, nr)
        rx = np.sum(wgt * ox, axis=1)
        ry = np.sum(wgt * oy, axis=1)
        ang = rng.uniform(-np.pi, np.pi, size=len(ni))
        g = run.params[c.cf[ni, nr]]
        nx_ = task.ux[ni, nr] + 2.0 * rx + g * np.cos(ang)
        ny_ = task.uy[ni, nr] + 2.0 * ry + g * np.sin(ang)
        nn = np.hypot(nx_, ny_)
        nn = np.where(nn > 1e-12, nn, 1.0)
        vx[ni, nr] = nx_ / nn
        vy[ni, nr] = ny_ / nn
    return vx, vy, spd, incf, steered


def advance(c: Conflicts, running, rng) -> None:
    """Count down the timed methods after the move: aggression's stop phase turns meek
    (probability = its parameter, one uniform per robot) or pushy; a finished repel or
    aggression phase declares its conflict done."""
    incf = c.cf >= 0
    if not incf.any():
        return
    run = c.run
    kind_now = c.kind_now(incf)
    timed = running & ((kind_now == REPEL) | (kind_now == AGGR))
    c.timer -= timed
    expired = timed & (c.timer <= 0)
    to_phase = expired & (kind_now == AGGR) & (c.phase == 0)
    if to_phase.any():
        ti, ri = np.nonzero(to_phase)
        meek = rng.random(len(ti)) < run.params[c.cf[ti, ri]]
        c.phase[ti, ri] = np.where(meek, 1, 2)
        c.timer[ti, ri] = np.where(meek, run.meek_ticks, run.push_ticks)
    c.done |= expired & ~to_phase
