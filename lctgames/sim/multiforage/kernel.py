"""One trial of many multi-foraging teams at once: the per-step phase kernels.

A step of every robot of every team (arrays of shape ``(teams, robots)``) runs through
phases, each a function of the mutable :class:`_World` and the constant :class:`Setup`:

1. :func:`~lctgames.sim.multiforage.world.perceive` and the Q update of the previous step;
2. behaviour choice (epsilon-greedy);
3. :func:`_task_vectors` (what each behaviour steers towards) and :func:`_avoidance`
   (robots, obstacles, walls, noise): the motor-schema sum;
4. :func:`_Conflicts.step` (conflicts begin and end, EI cycles close);
5. :func:`_move` (walls, undo moves into obstacles or other robots);
6. :func:`_gripper` (drop, deliver, pick up);
7. :func:`~lctgames.sim.multiforage.rewards.step_rewards`.

The model is described in :mod:`lctgames.sim.multiforage.simulation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lctgames.sim.multiforage.learning import QTables
from lctgames.sim.multiforage.rewards import step_rewards
from lctgames.sim.multiforage.world import (
    N_STATES,
    Buffers,
    MultiForageConfig,
    dist_to_boxes,
    perceive,
)

__all__ = ["Setup", "Events", "run_trial"]

_WANDER, _STAY, _ACQ_R, _ACQ_B, _DEL_R, _DEL_B = range(6)


class Setup:
    """What stays fixed over the trials of one batch of teams.

    Parameters
    ----------
    config : MultiForageConfig
    codes, lam : ndarray, shape (teams,)
        Base reward code and EI-penalty weight of each team.
    active : ndarray of bool, shape (teams, robots)
        Robot slots in use (smaller teams are padded).
    obstacles : ndarray, shape (teams, obstacles, 2)
    attractors : ndarray, shape (teams, attractors, 2)
        Initial attractor positions (restored every trial).
    start : ndarray, shape (teams, robots, 2)
        Starting points (padding slots far outside the field).
    """

    def __init__(
        self,
        config: MultiForageConfig,
        codes: np.ndarray,
        lam: np.ndarray,
        active: np.ndarray,
        obstacles: np.ndarray,
        attractors: np.ndarray,
        start: np.ndarray,
    ) -> None:
        cfg = self.cfg = config
        self.codes, self.lam, self.active = codes, lam, active
        self.att0, self.start = attractors, start
        B, N = active.shape
        self.shape = (B, N)
        self.flat_active = np.flatnonzero(active.ravel())
        self.ox = obstacles[..., 0][:, None, :]
        self.oy = obstacles[..., 1][:, None, :]
        b = cfg.bins
        self.bcx = (b[:, 0] + b[:, 2]) / 2.0
        self.bcy = (b[:, 1] + b[:, 3]) / 2.0
        self.colour = (np.arange(cfg.n_attractors) >= cfg.n_red).astype(np.int64)
        r = cfg.robot_radius
        self.conflict_thr = 2 * r + cfg.conflict_distance * r  # centre distance
        self.near_lim = 2 * r + 2 * cfg.speed * cfg.dt + 1e-9
        self.upper = np.triu(np.ones((N, N), dtype=bool), 1)[None]
        self.diag = np.arange(N)
        self.tidx = np.arange(B)[:, None]
        self.wander_sd = cfg.wander_turn * math.sqrt(cfg.dt)
        self.buffers = Buffers()


class Events:
    """Conflict rows collected as array chunks (concatenated once, at the end)."""

    KEYS = (
        "team",
        "trial",
        "phase",
        "robot",
        "start",
        "resolved",
        "behaviour",
        "opponent",
        "opponent_behaviour",
        "state",
    )

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {k: [] for k in self.KEYS}

    def add(self, **cols: ArrayLike) -> None:
        for k in self.KEYS:
            self.parts[k].append(np.asarray(cols[k]))

    def columns(self) -> dict:
        """The rows as columns, sorted by team, phase, trial, robot and start."""
        out = {}
        for k, parts in self.parts.items():
            a = np.concatenate(parts) if parts else np.zeros(0)
            out[k] = a.astype(float) if k in ("start", "resolved") else a.astype(np.int64)
        order = np.lexsort((out["start"], out["robot"], out["trial"], out["phase"], out["team"]))
        return {k: v[order] for k, v in out.items()}


@dataclass
class _World:
    """Mutable state of one trial of every team."""

    x: np.ndarray
    y: np.ndarray
    head: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    astate: np.ndarray  # 0 free, 1 carried, 2 delivered
    carry: np.ndarray  # attractor held, -1 none
    delivered: np.ndarray  # per team

    @classmethod
    def fresh(cls, su: Setup, rng) -> _World:
        B, N = su.shape
        P = su.att0.shape[1]
        return cls(
            x=su.start[..., 0].copy(),
            y=su.start[..., 1].copy(),
            head=rng.uniform(-np.pi, np.pi, size=(B, N)),
            ax=su.att0[..., 0].copy(),
            ay=su.att0[..., 1].copy(),
            astate=np.zeros((B, P), dtype=np.int8),
            carry=np.full((B, N), -1, dtype=np.int64),
            delivered=np.zeros(B, dtype=np.int64),
        )

    def carry_colour(self, su: Setup) -> np.ndarray:
        return np.where(self.carry >= 0, su.colour[np.maximum(self.carry, 0)], -1)


class _Conflicts:
    """Conflicts in progress and the EI cycle of every robot (cycles do not span trials).

    A robot is in conflict while another robot ahead of it (within 90 degrees of its
    heading) is closer than the conflict distance (:mod:`lctgames.sim.foraging`'s rule).
    When its next conflict begins, its previous cycle closes with
    ``EI = (I^a + w C) / (I^a + I^p)`` (docs/pipeline.md; this world has no costs, C = 0).
    """

    def __init__(self, shape, events: Events | None, trial: int, phase: int):
        self.events, self.trial, self.phase = events, trial, phase
        self.on = np.zeros(shape, dtype=bool)
        self.start = np.zeros(shape)
        self.opp = np.zeros(shape, dtype=np.int64)
        self.opp_beh = np.zeros(shape, dtype=np.int64)
        self.beh = np.zeros(shape, dtype=np.int64)
        self.state = np.zeros(shape, dtype=np.int64)
        self.has_prev = np.zeros(shape, dtype=bool)
        self.prev_start = np.zeros(shape)
        self.prev_end = np.zeros(shape)

    def close(self, mask, t_end: float) -> None:
        ti, ri = np.nonzero(mask)
        if not len(ti):
            return
        if self.events is not None:
            self.events.add(
                team=ti,
                trial=np.full(len(ti), self.trial),
                phase=np.full(len(ti), self.phase),
                robot=ri,
                start=self.start[ti, ri],
                resolved=np.full(len(ti), t_end),
                behaviour=self.beh[ti, ri],
                opponent=self.opp[ti, ri],
                opponent_behaviour=self.opp_beh[ti, ri],
                state=self.state[ti, ri],
            )
        self.on[ti, ri] = False
        self.has_prev[ti, ri] = True
        self.prev_start[ti, ri] = self.start[ti, ri]
        self.prev_end[ti, ri] = t_end

    def step(self, su: Setup, now, d2, dx, dy, ux, uy, act, s) -> np.ndarray:
        """End and begin conflicts at time ``now``; returns the EI of each closed cycle
        (NaN where none closed)."""
        ahead = dx * ux[:, :, None] + dy * uy[:, :, None] < 0
        dcf = np.where(ahead, d2, np.inf)
        jmin = np.argmin(dcf, axis=2)
        dmin = np.sqrt(np.take_along_axis(dcf, jmin[:, :, None], axis=2)[:, :, 0])
        thr = su.conflict_thr
        self.close(self.on & (dmin >= thr) & (self.start < now), now)
        new = su.active & ~self.on & (dmin < thr)
        closed_ei = np.full(su.shape, np.nan)
        if new.any():
            ti, ri = np.nonzero(new)
            hp = self.has_prev[ti, ri]
            ta = self.prev_end[ti, ri] - self.prev_start[ti, ri]
            cycle = now - self.prev_start[ti, ri]
            closed_ei[ti[hp], ri[hp]] = ta[hp] / np.maximum(cycle[hp], 1e-12)
            opp = jmin[ti, ri]
            self.on[ti, ri] = True
            self.start[ti, ri] = now
            self.opp[ti, ri] = opp
            self.opp_beh[ti, ri] = act[ti, opp]
            self.beh[ti, ri] = act[ti, ri]
            self.state[ti, ri] = s[ti, ri]
        return closed_ei


def _task_vectors(su: Setup, w: _World, act, near_r, near_b, rng):
    """The task vector of each robot's behaviour (unit length except stay_near_home)."""
    cfg, x, y = su.cfg, w.x, w.y
    w.head = w.head + rng.normal(0.0, su.wander_sd, size=su.shape)
    wx, wy = np.cos(w.head), np.sin(w.head)
    hx, hy = cfg.home
    hdx, hdy = hx - x, hy - y
    hd = np.hypot(hdx, hdy)
    # the homebase pulls as hard as wandering pushes once the robot is at the zone's edge
    pull = cfg.home_gain * np.minimum(hd / cfg.home_radius, 1.0) / np.maximum(hd, 1e-12)
    goals = []
    for near in (near_r, near_b):
        j = np.maximum(near, 0)
        tdx, tdy = w.ax[su.tidx, j] - x, w.ay[su.tidx, j] - y
        tn = np.maximum(np.hypot(tdx, tdy), 1e-12)
        goals.append((np.where(near >= 0, tdx / tn, wx), np.where(near >= 0, tdy / tn, wy)))
    bins = []
    for c in (0, 1):
        bdx, bdy = su.bcx[c] - x, su.bcy[c] - y
        bn = np.maximum(np.hypot(bdx, bdy), 1e-12)
        bins.append((bdx / bn, bdy / bn, bn))
    gx = np.choose(act, (wx, wx + pull * hdx, goals[0][0], goals[1][0], bins[0][0], bins[1][0]))
    gy = np.choose(act, (wy, wy + pull * hdy, goals[0][1], goals[1][1], bins[0][1], bins[1][1]))
    return gx, gy, (bins[0][2], bins[1][2])


def _avoidance(su: Setup, w: _World, rng):
    """Repulsion from other robots, obstacles and walls, plus noise; and the robot pairs.

    Returns ``(vx, vy, dx, dy, d2)``: the summed vectors and the pairwise offsets and
    squared centre distances of the robots (``inf`` on the diagonal).
    """
    cfg, x, y = su.cfg, w.x, w.y
    r = cfg.robot_radius
    W, H = cfg.field
    dx = x[:, :, None] - x[:, None, :]
    dy = y[:, :, None] - y[:, None, :]
    d2 = dx * dx + dy * dy
    d2[:, su.diag, su.diag] = np.inf
    cd = np.sqrt(d2)
    vx, vy = _repel(dx, dy, cd, cd - 2 * r, cfg.avoid_robot, cfg.avoid_gain)
    odx, ody = x[:, :, None] - su.ox, y[:, :, None] - su.oy
    od = np.hypot(odx, ody)
    ox, oy = _repel(
        odx, ody, od, od - (cfg.obstacle_radius + r), cfg.avoid_obstacle, cfg.avoid_gain
    )
    sw = max(cfg.avoid_obstacle, 1e-12)
    g = cfg.avoid_gain
    vx += ox + g * (np.clip(1 - (x - r) / sw, 0, 1) - np.clip(1 - (W - r - x) / sw, 0, 1))
    vy += oy + g * (np.clip(1 - (y - r) / sw, 0, 1) - np.clip(1 - (H - r - y) / sw, 0, 1))
    phi = rng.uniform(-np.pi, np.pi, size=su.shape)
    vx += cfg.noise_gain * np.cos(phi)
    vy += cfg.noise_gain * np.sin(phi)
    return vx, vy, dx, dy, d2


def _repel(dx, dy, dist, edge, sphere, gain):
    """Repulsion summed over the last axis: ``gain * (1 - edge / sphere)`` inside ``sphere``.

    ``dx, dy`` point from each obstacle (or robot) to the robot, ``dist`` is their length
    (> 0: discs never overlap; an infinite distance gives no push) and ``edge`` the
    distance between the disc edges.
    """
    mag = np.clip(1.0 - edge / max(sphere, 1e-12), 0.0, 1.0)
    mag *= gain
    mag /= dist
    return np.einsum("ijk,ijk->ij", mag, dx), np.einsum("ijk,ijk->ij", mag, dy)


def _move(su: Setup, w: _World, ux, uy, d2) -> None:
    """Move every active robot one step along ``(ux, uy)``; stay inside the walls; undo a
    move into an obstacle, and moves that would overlap two robots (the foraging
    simulator's loop: only pairs closer than two radii plus two steps can collide)."""
    cfg, x, y, active = su.cfg, w.x, w.y, su.active
    r = cfg.robot_radius
    W, H = cfg.field
    step = cfg.speed * cfg.dt
    nx = np.where(active, np.clip(x + step * ux, r, W - r), x)
    ny = np.where(active, np.clip(y + step * uy, r, H - r), y)
    if cfg.n_obstacles:
        reach2 = (cfg.obstacle_radius + r) ** 2
        hit = np.any((nx[:, :, None] - su.ox) ** 2 + (ny[:, :, None] - su.oy) ** 2 < reach2, 2)
        nx = np.where(hit, x, nx)
        ny = np.where(hit, y, ny)
    moved = active & ((nx != x) | (ny != y))
    qt, qi, qj = np.nonzero((d2 < su.near_lim * su.near_lim) & su.upper)
    while len(qt):
        ddx = nx[qt, qi] - nx[qt, qj]
        ddy = ny[qt, qi] - ny[qt, qj]
        bump = ddx * ddx + ddy * ddy < 4 * r * r * (1 - 1e-9)
        if not bump.any():
            break
        bad = np.zeros(su.shape, dtype=bool)
        bad[qt[bump], qi[bump]] = True
        bad[qt[bump], qj[bump]] = True
        bad &= moved
        if not bad.any():  # pragma: no cover - the state before the move had no overlap
            break
        nx = np.where(bad, x, nx)
        ny = np.where(bad, y, ny)
        moved &= ~bad
    w.x, w.y = nx, ny


def _gripper(su: Setup, w: _World, act, carry_col, near_r, near_b):
    """Open grippers release (delivered into the bin of the colour, else dropped where
    the robot is); acquire behaviours grasp their target once within reach (two robots
    on one attractor: the lower index gets it).  Returns (delivered, dropped, picked)."""
    cfg = su.cfg
    held = w.carry >= 0
    release = held & ((act == _WANDER) | (act == _STAY))
    in_bin = dist_to_boxes(w.x, w.y, cfg.bins) <= cfg.bin_reach
    match = np.where(carry_col == 1, in_bin[..., 1], in_bin[..., 0])
    delivered = release & match
    dropped = release & ~match
    if release.any():
        ti, ri = np.nonzero(release)
        j = w.carry[ti, ri]
        w.astate[ti, j] = np.where(delivered[ti, ri], 2, 0)
        w.ax[ti, j] = w.x[ti, ri]
        w.ay[ti, j] = w.y[ti, ri]
        w.carry[ti, ri] = -1
        w.delivered += delivered.sum(axis=1)
    target = np.where(act == _ACQ_R, near_r, np.where(act == _ACQ_B, near_b, -1))
    picked = np.zeros(su.shape, dtype=bool)
    want = ~held & (target >= 0)
    if want.any():
        ti, ri = np.nonzero(want)
        j = target[ti, ri]
        reach2 = (cfg.robot_radius + cfg.reach) ** 2
        ok = (w.ax[ti, j] - w.x[ti, ri]) ** 2 + (w.ay[ti, j] - w.y[ti, ri]) ** 2 <= reach2
        ti, ri, j = ti[ok], ri[ok], j[ok]
        if len(ti):
            _, first = np.unique(ti * w.ax.shape[1] + j, return_index=True)
            ti, ri, j = ti[first], ri[first], j[first]
            w.carry[ti, ri] = j
            w.astate[ti, j] = 1
            picked[ti, ri] = True
    return delivered, dropped, picked


def run_trial(
    su: Setup,
    learner: QTables,
    rng: np.random.Generator,
    *,
    learn: bool,
    epsilon: float,
    events: Events | None,
    trial: int,
    phase: int,
    visits: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """One trial of every team.

    Parameters
    ----------
    su : Setup
    learner : lctgames.sim.multiforage.learning.QTables
        One table per robot slot (flat index ``team * robots + robot``).
    rng : numpy.random.Generator
    learn : bool
        Apply Q updates.
    epsilon : float
        Exploration of the behaviour choice.
    events : Events or None
        Where to log this trial's conflicts (None: not logged).
    trial, phase : int
        Trial index and phase (0 training, 1 evaluation) written into the events.
    visits : ndarray, shape (teams * robots * states,), optional
        Incremented by the steps each robot spends in each state.

    Returns
    -------
    delivered : ndarray, shape (teams,)
    changes : ndarray, shape (teams, robots)
        Policy changes (Q updates that changed the greedy behaviour).
    """
    cfg = su.cfg
    B, N = su.shape
    fa = su.flat_active
    w = _World.fresh(su, rng)
    cf = _Conflicts(su.shape, events, trial, phase)
    changes = np.zeros(B * N, dtype=np.int64)
    prev = None
    n = cfg.n_steps
    for k in range(n + 1):
        now = k * cfg.dt
        carry_col = w.carry_colour(su)
        s, (near_r, near_b) = perceive(
            cfg, w.x, w.y, carry_col, w.ax, w.ay, w.astate == 0, w.head, su.buffers
        )
        s_act = s.ravel()[fa]
        if learn and prev is not None:
            changes[fa] += learner.update(fa, prev[0], prev[1], prev[2], s_act)
        if k == n:
            break
        if visits is not None:
            np.add.at(visits, fa * N_STATES + s_act, 1)
        a_act = learner.choose(fa, s_act, epsilon, rng)
        act = np.zeros(B * N, dtype=np.int64)
        act[fa] = a_act
        act = act.reshape(B, N)

        gx, gy, bin_dist = _task_vectors(su, w, act, near_r, near_b, rng)
        vx, vy, dx, dy, d2 = _avoidance(su, w, rng)
        vx += gx
        vy += gy
        vn = np.hypot(vx, vy)
        vn = np.where(vn > 1e-12, vn, 1.0)
        ux, uy = vx / vn, vy / vn
        w.head = np.arctan2(uy, ux)
        closed_ei = cf.step(su, now, d2, dx, dy, ux, uy, act, s)

        held = w.carry >= 0
        own = np.where(carry_col == 1, 1, 0)  # the bin of the carried colour
        d_before = np.where(own == 1, bin_dist[1], bin_dist[0])
        _move(su, w, ux, uy, d2)
        d_after = np.hypot(su.bcx[own] - w.x, su.bcy[own] - w.y)
        delivered, dropped, picked = _gripper(su, w, act, carry_col, near_r, near_b)
        rew = step_rewards(
            su.codes,
            su.lam,
            delivered=delivered,
            picked=picked,
            dropped=dropped,
            carrying=held,
            dist_before=d_before,
            dist_after=d_after,
            closed_ei=closed_ei,
            active=su.active,
        )
        prev = (s_act, a_act, rew.ravel()[fa])
    cf.close(cf.on, n * cfg.dt)
    return w.delivered, changes.reshape(B, N)
