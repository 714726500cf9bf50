"""The multi-foraging world of Balch 1999: layouts, perception and the physics of a step.

Random environments (:func:`make_environments`: obstacles, attractors, robot starting
points), the nine-bit perceptual state of Balch 1999 Table 1 (:func:`perceive`), and the
state of one trial of a batch of teams (:class:`Setup`, fixed over the trials, and
:class:`World`, updated in place) with the phases of a step that move things:
:func:`task_vectors` (what each behaviour steers towards), :func:`avoidance` (robots,
obstacles, walls, noise: the motor-schema sum), :func:`move` (walls, no overlap) and
:func:`gripper` (drop, deliver, pick up).  The model as a whole is described in
:mod:`lctgames.sim.multiforage`.

References
----------
Balch, "Reward and diversity in multirobot foraging" (Balch 1999) §2 (field, attractors,
obstacles), §3 (motor schemas), Table 1 (perceptual features); Arkin 1989 (motor schemas).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from lctgames.core.validation import Rule
from lctgames.errors import LctInputError
from lctgames.sim.arena import place_discs, undo_overlaps
from lctgames.sim.multiforage.config import FEATURES, MultiForageConfig

__all__ = [
    "Environment",
    "make_environments",
    "perceive",
    "state_bits",
    "dist_to_boxes",
    "Buffers",
    "Setup",
    "World",
    "task_vectors",
    "avoidance",
    "move",
    "gripper",
]

_WANDER, _STAY, _ACQ_R, _ACQ_B, _DEL_R, _DEL_B = range(6)


# ---------------------------------------------------------------------------------------
# Environments


@dataclass(frozen=True)
class Environment:
    """Random layouts: obstacle centres, attractors and robot starting points.

    Attributes
    ----------
    obstacles : ndarray, shape (envs, n_obstacles, 2)
    attractors : ndarray, shape (envs, n_attractors, 2)
        The first ``n_red`` are red, the rest blue.
    robots : ndarray, shape (envs, max_robots, 2)
        Starting points; a team of ``n`` robots uses the first ``n``.
    """

    obstacles: np.ndarray
    attractors: np.ndarray
    robots: np.ndarray

    @property
    def n(self) -> int:
        return self.obstacles.shape[0]


def dist_to_boxes(x: ArrayLike, y: ArrayLike, boxes: np.ndarray) -> np.ndarray:
    """Distance from points to axis-aligned boxes ``[x0, y0, x1, y1]`` (0 inside).

    ``x``, ``y`` of any shape ``S``; returns shape ``S + (n_boxes,)``.
    """
    px = np.asarray(x, dtype=float)[..., None]
    py = np.asarray(y, dtype=float)[..., None]
    ddx = np.maximum(np.maximum(boxes[:, 0] - px, px - boxes[:, 2]), 0.0)
    ddy = np.maximum(np.maximum(boxes[:, 1] - py, py - boxes[:, 3]), 0.0)
    return np.hypot(ddx, ddy)


def _free_points(rng, n, cfg, obstacles, margin, clear_obstacle, clear_bins, min_dist):
    """``n`` random points of one environment, clear of obstacles, bins and each other.

    Candidates come in batches of a fixed size and are accepted in order, so the first
    ``m`` points do not depend on ``n``: a team of 3 starts where the first 3 of a team of
    8 start.
    """
    w, h = cfg.field
    pts = np.empty((n, 2))
    got = 0
    for _ in range(10000):
        if got == n:
            break
        cand = rng.uniform((margin, margin), (w - margin, h - margin), size=(64, 2))
        ok = np.ones(len(cand), dtype=bool)
        if len(obstacles):
            d2 = ((cand[:, None, :] - obstacles[None, :, :]) ** 2).sum(-1)
            ok &= np.all(d2 >= clear_obstacle**2, axis=1)
        ok &= np.all(dist_to_boxes(cand[:, 0], cand[:, 1], cfg.bins) > clear_bins, axis=1)
        for c in cand[ok]:
            if got == n:
                break
            if min_dist > 0 and got and np.min(((pts[:got] - c) ** 2).sum(-1)) < min_dist**2:
                continue
            pts[got] = c
            got += 1
    if got < n:  # pragma: no cover - the config's room check keeps this from happening
        raise LctInputError("could not place the robots and attractors; enlarge the field")
    return pts


def make_environments(
    config: MultiForageConfig,
    n: int,
    *,
    max_robots: int = 8,
    seed: int | Sequence[int] | np.random.SeedSequence | None = None,
) -> Environment:
    """``n`` random environments (Balch 1999 §5: "five randomly generated environments").

    Obstacles are placed clear of the bins (so both bins can be reached) and at least a
    robot diameter apart (:func:`lctgames.sim.arena.place_discs`); attractors
    clear of obstacles and bins (none starts delivered); robots clear of obstacles, bins
    and each other.  Environment ``e`` is drawn from the ``e``-th child of ``seed``'s
    :class:`numpy.random.SeedSequence`, so it is the same whatever ``n`` and
    ``max_robots`` are (and a smaller team's starting points are a prefix of a larger's).

    Parameters
    ----------
    config : MultiForageConfig
    n : int
        Number of environments.
    max_robots : int
        Starting points per environment (the largest team).
    seed : int, SeedSequence or None

    Returns
    -------
    Environment
    """
    cfg = config
    n = Rule(integer=True, low=1, high=100000).check("environments", n)
    max_robots = Rule(integer=True, low=1, high=100).check("max_robots", max_robots)
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    r, r_o = cfg.robot_radius, cfg.obstacle_radius
    w, h = cfg.field
    # obstacles keep a robot diameter of room beyond the bins' far corners
    b = cfg.bins
    corner = float(np.max(np.hypot(b[:, [0, 2]] - cfg.home[0], b[:, [1, 3]] - cfg.home[1])))
    obstacles = np.empty((n, cfg.n_obstacles, 2))
    attractors = np.empty((n, cfg.n_attractors, 2))
    robots = np.empty((n, max_robots, 2))
    for e, child in enumerate(ss.spawn(n)):
        r_obs, r_att, r_rob = (np.random.default_rng(c) for c in child.spawn(3))
        ox, oy = place_discs(
            r_obs, 1, cfg.n_obstacles, w, h, r_o, 2 * r_o + 4 * r, cfg.home, corner + r_o + 2 * r
        )
        obstacles[e] = np.stack([ox[0], oy[0]], axis=-1)
        attractors[e] = _free_points(
            r_att, cfg.n_attractors, cfg, obstacles[e], 0.1, r_o + r + 0.05, cfg.bin_reach + 0.1, 0
        )
        robots[e] = _free_points(
            r_rob, max_robots, cfg, obstacles[e], r, r_o + r + 0.05, 0.0, 2 * r + 0.05
        )
    return Environment(obstacles, attractors, robots)


# ---------------------------------------------------------------------------------------
# Perception


def state_bits(state: ArrayLike) -> dict[str, np.ndarray]:
    """The nine features of perceptual state numbers, ``{feature: bool array}``."""
    s = np.asarray(state, dtype=np.int64)
    return {f: ((s >> k) & 1).astype(bool) for k, f in enumerate(FEATURES)}


def _bits_to_state(bits: Sequence[ArrayLike]) -> np.ndarray:
    s = np.zeros(np.shape(bits[0]), dtype=np.int64)
    for k, b in enumerate(bits):
        s |= np.asarray(b, dtype=np.int64) << k
    return s


class Buffers:
    """Work arrays reused from step to step.

    The robot-attractor arrays of a big batch are hundreds of kilobytes; allocating them
    anew every step costs more (fresh pages from the system) than the arithmetic on them.
    """

    def __init__(self) -> None:
        self._arrays: dict[str, np.ndarray] = {}

    def get(self, name: str, shape: tuple[int, ...], dtype: DTypeLike = float) -> np.ndarray:
        a = self._arrays.get(name)
        if a is None or a.shape != tuple(shape) or a.dtype != dtype:
            a = self._arrays[name] = np.empty(shape, dtype)
        return a


def perceive(
    config: MultiForageConfig,
    x: np.ndarray,
    y: np.ndarray,
    carry_colour: np.ndarray,
    ax: np.ndarray,
    ay: np.ndarray,
    free: np.ndarray,
    heading: np.ndarray | None = None,
    buffers: Buffers | None = None,
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Perceptual state of every robot (Balch 1999 Table 1) and its nearest visible targets.

    Parameters
    ----------
    config : MultiForageConfig
    x, y : ndarray, shape (teams, robots)
        Robot positions.
    carry_colour : ndarray of int, shape (teams, robots)
        Colour held (0 red, 1 blue) or -1.
    ax, ay : ndarray, shape (teams, attractors)
        Attractor positions (the first ``n_red`` are red).
    free : ndarray of bool, shape (teams, attractors)
        Attractors lying on the field (not carried, not delivered).
    heading : ndarray, shape (teams, robots), optional
        Heading of each robot (rad); needed unless ``config.fov`` is 360.
    buffers : optional
        Work arrays kept between calls (internal).

    Returns
    -------
    state : ndarray of int, shape (teams, robots)
        The nine-bit state number (bit k = ``FEATURES[k]``).
    nearest : (ndarray, ndarray)
        Index of the nearest visible red and blue attractor of each robot (-1: none).
    """
    cfg = config
    buf = Buffers() if buffers is None else buffers
    B, N = x.shape
    nr = cfg.n_red
    hx, hy = cfg.home
    outside = (ax - hx) ** 2 + (ay - hy) ** 2 > cfg.home_radius**2
    v2 = cfg.vision**2
    cone = cfg.fov < 360.0
    if cone:
        if heading is None:
            raise LctInputError("perceive needs the robots' headings when fov < 360")
        cos_h = math.cos(math.radians(cfg.fov) / 2.0)
        hcx, hcy = np.cos(heading)[:, :, None], np.sin(heading)[:, :, None]
    nearest: list[np.ndarray] = []
    bits: list[ArrayLike] = []  # red visible, red outside, blue visible, blue outside
    for c, sl in enumerate((slice(0, nr), slice(nr, ax.shape[1]))):
        n = sl.stop - sl.start
        if n == 0:
            bits += [np.zeros((B, N), dtype=bool)] * 2
            nearest.append(np.full((B, N), -1))
            continue
        d2 = buf.get(f"d2_{c}", (B, N, n))
        tmp = buf.get(f"tmp_{c}", (B, N, n))
        vis = buf.get(f"vis_{c}", (B, N, n), bool)
        np.subtract(ax[:, None, sl], x[:, :, None], out=d2)
        np.subtract(ay[:, None, sl], y[:, :, None], out=tmp)
        if cone:
            # inside the cone: projection on the heading >= cos(fov/2) * distance
            proj = buf.get(f"proj_{c}", (B, N, n))
            np.multiply(d2, hcx, out=proj)
            proj += tmp * hcy
        np.multiply(d2, d2, out=d2)
        np.multiply(tmp, tmp, out=tmp)
        np.add(d2, tmp, out=d2)
        np.copyto(d2, np.inf, where=~free[:, None, sl])
        if cone:
            np.multiply(proj, np.abs(proj), out=tmp)
            np.copyto(d2, np.inf, where=(tmp < math.copysign(cos_h * cos_h, cos_h) * d2))
        j = np.argmin(d2, axis=2)
        seen = np.take_along_axis(d2, j[:, :, None], axis=2)[:, :, 0] <= v2
        np.less_equal(d2, v2, out=vis)
        np.logical_and(vis, outside[:, None, sl], out=vis)
        bits += [seen, vis.any(axis=2)]
        nearest.append(np.where(seen, j + sl.start, -1))
    red_vis, red_out, blue_vis, blue_out = bits
    near_home = (x - hx) ** 2 + (y - hy) ** 2 <= cfg.home_radius**2
    close = dist_to_boxes(x, y, cfg.bins) <= cfg.bin_reach
    state = _bits_to_state(
        [
            red_vis,
            blue_vis,
            red_out,
            blue_out,
            carry_colour == 0,
            carry_colour == 1,
            near_home,
            close[..., 0],
            close[..., 1],
        ]
    )
    return state, (nearest[0], nearest[1])


# ---------------------------------------------------------------------------------------
# One step of a batch of teams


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


@dataclass
class World:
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
    def fresh(cls, su: Setup, rng: np.random.Generator) -> World:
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


def task_vectors(su: Setup, w: World, act, near_r, near_b, rng):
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


def avoidance(su: Setup, w: World, rng: np.random.Generator):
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


def move(su: Setup, w: World, ux, uy, d2) -> None:
    """Move every active robot one step along ``(ux, uy)``; stay inside the walls; undo a
    move into an obstacle, and moves that would overlap two robots (the foraging
    simulator's rule, :func:`lctgames.sim.arena.undo_overlaps`: only pairs closer than two
    radii plus two steps can collide)."""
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
    w.x, w.y = undo_overlaps((qt, qi, qj), x, y, nx, ny, moved, 2 * r)


def gripper(su: Setup, w: World, act, carry_col, near_r, near_b):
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
