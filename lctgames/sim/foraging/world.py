"""The foraging world's state and physics, one tick at a time (all trials at once).

Kernels of :func:`lctgames.sim.foraging.simulate`, each a phase of one tick:
:func:`sense` (task heading: goal, nearest visible puck or wander), :func:`neighbours`
(pairwise robot distances, the robot ahead), :func:`move` (motion, walls, no overlap) and
:func:`handle_pucks` (drop, pick up, moving pucks).  Every array has shape
``(trials, robots)`` or ``(trials, pucks)``; nothing loops over robots or trials.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.sim.arena import place_discs, undo_overlaps
from lctgames.sim.foraging.config import ForagingConfig

__all__ = [
    "Run",
    "World",
    "Task",
    "Neighbours",
    "sense",
    "neighbours",
    "move",
    "respawn_points",
    "handle_pucks",
]


class Run:
    """Constants of one batch: the config turned into ticks, radii and per-method arrays."""

    def __init__(self, cfg: ForagingConfig, trials: int):
        self.cfg = cfg
        self.T, self.N, self.P = trials, cfg.n_agents, cfg.n_pucks
        self.r, self.dt, self.v = cfg.robot_radius, cfg.dt, cfg.speed
        self.W, self.H = cfg.arena
        self.gx, self.gy = cfg.goal_xy
        specs = cfg.specs
        self.M = len(specs)
        self.kinds = np.array([s.code for s in specs], dtype=np.int64)
        self.params = np.array([s.param for s in specs])
        self.unit = cfg.fuel_rate * self.dt
        self.leak_m = np.array([cfg.leak_of(s.label) for s in specs]) * self.dt
        self.limit = cfg.fuel_limit
        self.finite_fuel = math.isfinite(self.limit)
        r, dt, v = self.r, self.dt, self.v
        # centre distance of a conflict, per method (§6.1: methods may carry their own)
        self.thr_m = np.array(cfg.conflict_centres)
        self.multi_r = bool(np.ptp(self.thr_m) > 0)
        self.near_lim = 2 * r + 2 * v * dt + 1e-9  # closer pairs may overlap after a move
        # pairs that matter this tick: within the largest conflict distance (the robot
        # ahead) or close enough to collide (with a margin for rounding)
        self.pair_lim2 = (max(float(np.max(self.thr_m)), self.near_lim) * (1 + 1e-9)) ** 2
        self.min_c = 2 * r  # centre distance below which discs overlap
        self.n_ticks = cfg.n_ticks
        self.max_ticks = max(1, int(round(cfg.max_conflict / dt)))
        self.stop_ticks = max(1, int(round(cfg.aggression_stop / dt)))
        self.meek_ticks = max(1, int(round(cfg.aggression_meek / dt)))
        self.push_ticks = max(1, int(round(cfg.aggression_push / dt)))
        self.repel_ticks = np.maximum(1, np.ceil(self.params * r / (v * dt) - 1e-9)).astype(
            np.int64
        )
        self.rec_every = max(1, int(round(cfg.record_every / dt)))
        self.n_samples = self.n_ticks // self.rec_every
        self.wander_sd = cfg.wander_turn * math.sqrt(dt)
        self.puck_sd = 0.5 * math.sqrt(dt)
        self.diag = np.arange(self.N)
        self.tidx = np.arange(self.T)[:, None]


class World:
    """Robots, pucks and the trial clock of a batch (mutable arrays, updated in place).

    Attributes: robot centres ``x, y`` and headings ``head``; puck centres ``px, py``,
    headings ``phead``, which pucks move (``pmoving``) and their state ``pstate`` (0 free,
    1 carried, 2 delivered); the puck each robot carries (``carry``, -1 none); pucks
    ``delivered`` per trial; ``alive`` robots; ``finish`` time of the last delivery and
    ``frozen`` trials (over: all pucks in, with ``stop_when_done``).
    """

    def __init__(self, run: Run, rng: np.random.Generator):
        cfg, T, N, P, r = run.cfg, run.T, run.N, run.P, run.r
        goal = (run.gx, run.gy)
        self.x, self.y = place_discs(rng, T, N, run.W, run.H, r, 2 * r + 0.05, goal, 0.0)
        self.head = rng.uniform(-np.pi, np.pi, size=(T, N))
        self.px, self.py = place_discs(
            rng, T, P, run.W, run.H, 0.1, 0.0, goal, cfg.goal_radius + 0.3
        )
        self.phead = rng.uniform(-np.pi, np.pi, size=(T, P))
        self.pmoving = np.zeros(P, dtype=bool)
        self.pmoving[P - cfg.n_moving :] = True
        self.pstate = np.zeros((T, P), dtype=np.int8)
        self.carry = np.full((T, N), -1, dtype=np.int64)
        self.delivered = np.zeros(T, dtype=np.int64)
        self.alive = np.ones((T, N), dtype=bool)
        self.finish = np.full(T, np.nan)
        self.frozen = np.zeros(T, dtype=bool)


@dataclass
class Task:
    """What each robot's task asks of it this tick (from :func:`sense`)."""

    carrying: np.ndarray  # carries a puck: heads for the goal
    see: np.ndarray  # sees a free puck: heads for it
    pj: np.ndarray  # index of the nearest free puck
    tpx: np.ndarray  # its position
    tpy: np.ndarray
    ux: np.ndarray  # unit task heading
    uy: np.ndarray


def sense(run: Run, w: World, rng: np.random.Generator) -> Task:
    """Task direction: the goal when carrying, else the nearest visible free puck, else
    wander (the heading of a wandering robot turns at random; one normal draw per robot
    per tick, whether it wanders or not)."""
    T, N, P = run.T, run.N, run.P
    x, y = w.x, w.y
    carrying = w.carry >= 0
    pdx = w.px[:, None, :] - x[:, :, None]
    pdy = w.py[:, None, :] - y[:, :, None]
    pd2 = pdx * pdx + pdy * pdy
    pd2 = np.where((w.pstate == 0)[:, None, :], pd2, np.inf)
    if P:
        pj = np.argmin(pd2, axis=2)
        pdmin2 = np.take_along_axis(pd2, pj[:, :, None], axis=2)[:, :, 0]
    else:
        pj = np.zeros((T, N), dtype=np.int64)
        pdmin2 = np.full((T, N), np.inf)
    see = ~carrying & (pdmin2 <= run.cfg.vision**2)
    wander = ~carrying & ~see
    w.head = w.head + np.where(wander, rng.normal(0.0, run.wander_sd, size=(T, N)), 0.0)
    tpx = w.px[run.tidx, pj] if P else x
    tpy = w.py[run.tidx, pj] if P else y
    tx = np.where(carrying, run.gx - x, np.where(see, tpx - x, np.cos(w.head)))
    ty = np.where(carrying, run.gy - y, np.where(see, tpy - y, np.sin(w.head)))
    tn = np.hypot(tx, ty)
    tn = np.where(tn > 1e-12, tn, 1.0)
    return Task(carrying, see, pj, tpx, tpy, tx / tn, ty / tn)


@dataclass
class Neighbours:
    """Pairwise robot geometry of this tick (from :func:`neighbours`).

    Offsets ``x[i] - x[j]`` are not kept for all pairs: :meth:`offsets` computes them for
    the rows that need them (the same numbers)."""

    x: np.ndarray  # (T, N): the positions the distances were computed from
    y: np.ndarray
    d2: np.ndarray  # (T, N, N) squared centre distances, inf on the diagonal
    jmin: np.ndarray  # (T, N): the nearest robot ahead (any robot without conflict_ahead)
    dmin: np.ndarray  # its centre distance (inf beyond the largest conflict distance)
    pairs: tuple  # (trial, i, j) of the near pairs (both orders), C order

    def offsets(self, ti, ri):
        """``(x[i] - x[j], y[i] - y[j])`` for the robots ``(ti, ri)`` against every robot,
        shape ``(len(ti), N)``."""
        return (
            self.x[ti, ri][:, None] - self.x[ti],
            self.y[ti, ri][:, None] - self.y[ti],
        )


def neighbours(run: Run, w: World, task: Task) -> Neighbours:
    """Pairwise robot distances, all trials at once, and the nearest robot ahead.

    Only the near pairs (``pairs``: within the largest conflict distance or close enough
    to collide in this tick's move, ``run.pair_lim2``) are searched for the robot ahead:
    ``dmin`` is exact below the largest conflict distance and ``inf`` where no robot ahead
    is that near, which is all its users need (a conflict starts below the distance and a
    noise conflict ends at or beyond it); the search then costs a few gathered pairs instead
    of four more passes over every pair.  Among equally near robots the lowest index is
    taken (as ``argmin``).
    """
    x, y = w.x, w.y
    T, N = run.T, run.N
    # squared distances (the square root only where needed), one scratch array for dx, dy
    buf = np.subtract(x[:, :, None], x[:, None, :])
    d2 = np.multiply(buf, buf)
    np.subtract(y[:, :, None], y[:, None, :], out=buf)
    np.multiply(buf, buf, out=buf)
    d2 += buf
    d2[:, run.diag, run.diag] = np.inf
    pairs = np.nonzero(d2 < run.pair_lim2)
    qt, qi, qj = pairs
    if run.cfg.conflict_ahead and len(qt):
        # only robots ahead (within 90 degrees of the task heading) are about to collide
        pdx = x[qt, qi] - x[qt, qj]
        pdy = y[qt, qi] - y[qt, qj]
        ahead = pdx * task.ux[qt, qi] + pdy * task.uy[qt, qi] < 0
        qt, qi, qj = qt[ahead], qi[ahead], qj[ahead]
    jmin = np.zeros((T, N), dtype=np.int64)
    dmin = np.full((T, N), np.inf)
    if len(qt):
        key = qt * N + qi
        vals = d2[qt, qi, qj]
        order = np.lexsort((qj, vals, key))  # per robot: nearest first, then lowest index
        key, vals, qj = key[order], vals[order], qj[order]
        first = np.ones(len(key), dtype=bool)
        first[1:] = key[1:] != key[:-1]
        jmin.ravel()[key[first]] = qj[first]
        dmin.ravel()[key[first]] = np.sqrt(vals[first])
    return Neighbours(x, y, d2, jmin, dmin, pairs)


def move(run: Run, w: World, vx, vy, spd, nb: Neighbours, moving) -> np.ndarray:
    """Move along ``(vx, vy)`` at ``spd``, slide along walls (bouncing the heading), and
    undo moves that would make discs overlap (iterated until none does).

    Returns the distance each robot actually travelled (m), shape ``(trials, robots)``."""
    x, y, r = w.x, w.y, run.r
    step = spd * run.dt
    nx = np.clip(x + step * vx, r, run.W - r)
    ny = np.clip(y + step * vy, r, run.H - r)
    hit_x = nx != x + step * vx
    hit_y = ny != y + step * vy
    head = np.where(hit_x, np.pi - w.head, w.head)
    w.head = np.where(hit_y, -head, head)
    # only pairs closer than 2r + 2 steps before the move can overlap after it
    qt, qi, qj = nb.pairs
    close = (qi < qj) & (nb.d2[qt, qi, qj] < run.near_lim * run.near_lim)
    pairs = (qt[close], qi[close], qj[close])
    nx, ny = undo_overlaps(pairs, x, y, nx, ny, moving.copy(), run.min_c)
    w.x, w.y = nx, ny
    return np.hypot(nx - x, ny - y)


def respawn_points(run: Run, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` uniform puck positions in the arena, outside the goal's clearance (as at the
    start: 0.1 m from the walls, ``goal_radius + 0.3`` from the goal centre)."""
    x, y = np.empty(n), np.empty(n)
    todo = np.arange(n)
    clear = run.cfg.goal_radius + 0.3
    while len(todo):
        px = rng.uniform(0.1, run.W - 0.1, size=len(todo))
        py = rng.uniform(0.1, run.H - 0.1, size=len(todo))
        ok = (px - run.gx) ** 2 + (py - run.gy) ** 2 >= clear**2
        x[todo[ok]], y[todo[ok]] = px[ok], py[ok]
        todo = todo[~ok]
    return x, y


def handle_pucks(run: Run, w: World, task: Task, running, now: float, rng, on_done) -> None:
    """Drop carried pucks in the goal, pick up reached ones, move the moving pucks.

    The gripper works whatever the robot's coordination state (``running`` robots only).
    With ``respawn`` a delivered puck reappears at once at a uniformly random place outside
    the goal's clearance (two uniforms per delivery, redrawn while inside it), free again.
    When a trial's last puck is delivered its finish time is set and, with
    ``stop_when_done``, ``on_done(trials_mask, t)`` is called before the trial freezes.
    """
    cfg, P, x, y = run.cfg, run.P, w.x, w.y
    drop = running & task.carrying & ((x - run.gx) ** 2 + (y - run.gy) ** 2 <= cfg.goal_radius**2)
    if drop.any():
        ti, ri = np.nonzero(drop)
        pk = w.carry[ti, ri]
        np.add.at(w.delivered, ti, 1)
        w.carry[ti, ri] = -1
        if cfg.respawn:
            # a delivered puck comes back at once somewhere else: the supply never runs out
            w.px[ti, pk], w.py[ti, pk] = respawn_points(run, rng, len(ti))
            w.pstate[ti, pk] = 0
        else:
            w.pstate[ti, pk] = 2
        if P and not cfg.respawn:
            # only trials finishing now: a drop in another trial must not move it
            newly = ~w.frozen & (w.delivered >= P) & np.isnan(w.finish)
            w.finish[newly] = now + run.dt
            if cfg.stop_when_done and newly.any():
                on_done(newly, now + run.dt)
                w.frozen |= newly
    if not P:
        return
    reach = (run.r + 0.1) ** 2
    pick = running & task.see & ((task.tpx - x) ** 2 + (task.tpy - y) ** 2 <= reach)
    if pick.any():
        ti, ri = np.nonzero(pick)
        pk = task.pj[ti, ri]
        _, first = np.unique(ti * P + pk, return_index=True)
        w.carry[ti[first], ri[first]] = pk[first]
        w.pstate[ti[first], pk[first]] = 1
    # moving pucks wander, bounce off walls, stay out of the goal
    mv = (w.pstate == 0) & w.pmoving[None, :]
    if cfg.puck_speed > 0 and mv.any():
        phead = w.phead + rng.normal(0.0, run.puck_sd, size=(run.T, P))
        qx = w.px + cfg.puck_speed * run.dt * np.cos(phead)
        qy = w.py + cfg.puck_speed * run.dt * np.sin(phead)
        inside = (
            (qx < 0.1)
            | (qx > run.W - 0.1)
            | (qy < 0.1)
            | (qy > run.H - 0.1)
            | ((qx - run.gx) ** 2 + (qy - run.gy) ** 2 < (cfg.goal_radius + 0.3) ** 2)
        )
        ok = mv & ~inside
        w.px = np.where(ok, qx, w.px)
        w.py = np.where(ok, qy, w.py)
        w.phead = np.where(mv & inside, phead + np.pi, phead)
