"""The multi-foraging world of Balch 1999: field, layouts, and the robots' perception.

Configuration (:class:`MultiForageConfig`), random environments
(:func:`make_environments`: obstacles, attractors, robot starting points) and the
nine-bit perceptual state of Balch 1999 Table 1 (:func:`perceive`).  The model as a whole
is described in :mod:`lctgames.sim.multiforage.simulation`.

References
----------
Balch, "Reward and diversity in multirobot foraging" (Balch 1999) §2 (field, attractors,
obstacles), Table 1 (perceptual features).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from lctgames.core.validation import check_unit
from lctgames.errors import LctInputError
from lctgames.sim.foraging.config import _int, _num
from lctgames.sim.foraging.world import _place_discs

__all__ = [
    "BEHAVIOURS",
    "FEATURES",
    "N_STATES",
    "MultiForageConfig",
    "Environment",
    "make_environments",
    "perceive",
    "state_bits",
    "dist_to_boxes",
]

#: The six behaviours (actions), in the order of their indices.
BEHAVIOURS = (
    "wander",
    "stay_near_home",
    "acquire_red",
    "acquire_blue",
    "deliver_red",
    "deliver_blue",
)
#: The nine perceptual features of Balch 1999 Table 1; feature k is bit k of the state.
FEATURES = (
    "red_visible",
    "blue_visible",
    "red_visible_outside_homezone",
    "blue_visible_outside_homezone",
    "red_in_gripper",
    "blue_in_gripper",
    "close_to_homezone",
    "close_to_red_bin",
    "close_to_blue_bin",
)
#: Number of perceptual states (2 ** 9).
N_STATES = 1 << len(FEATURES)


@dataclass(frozen=True)
class MultiForageConfig:
    """The multi-foraging world and the learners' parameters (validated at construction).

    Lengths in metres, times in seconds.  Defaults follow Balch 1999 §2 where it gives a
    value (field, attractors, obstacles, home-zone radius, 10-minute trials); the others
    are documented choices (see the module notes).

    Parameters
    ----------
    n_agents : int
        Team size of :func:`~lctgames.sim.multiforage.simulation.simulate`, 1..50 (4);
        :func:`~lctgames.sim.multiforage.simulation.run_teams` takes a list of sizes instead.
    field : (float, float)
        Width and height of the field (10 x 10).
    n_red, n_blue : int
        Attractors of each colour (20 and 20).
    n_obstacles : int
        Obstacles (5), discs of area ``obstacle_area`` (1 m²).
    minutes : float
        Trial length (10).
    dt : float
        Movement step (1 s): each step a robot perceives, selects a behaviour, learns.
    robot_radius, speed : float
        Disc radius (0.247 m, TeamBots' Nomad 150) and speed (0.2 m/s; a step moves
        less than a radius).
    vision, fov : float
        A robot sees attractors up to ``vision`` metres away (2 m) within ``fov``
        degrees around its heading (90; 360 = all round).  Balch 1999 Fig. 1 draws the
        sensing range as arcs; the Nomad 150s carried a forward-looking colour camera.

    Notes
    -----
    Speed and vision were chosen so that a trial is not capped by the 40 attractors:
    with 0.45 m/s and 3 m all-round vision one robot running :func:`hand_coded_policy
    <lctgames.sim.multiforage.simulation.hand_coded_policy>` delivers about 33 of them in 10
    minutes and two about 38, so team size and reward could not show.  With these
    defaults the hand-coded team delivers about 19, 26, 34 and 38 with 1, 2, 4 and 8
    robots (Balch's laboratory robot, Table 2, delivered 8 of 20 in a smaller field).
    home_radius : float
        Radius of the home zone around the homebase (3 m, seed Table 1).
    bin_size, bin_gap : float
        Side of the two square bins and the gap between them (1 m and 1 m), side by side
        at the homebase, the centre of the field; red on the left.
    reach : float
        How far beyond its radius a robot grasps an attractor or reaches into a bin.
    conflict_distance : float
        Another robot ahead (within 90 degrees of the heading) closer than this many
        robot radii, edge to edge, is a conflict (2, as in the foraging simulator).
    avoid_obstacle, avoid_robot : float
        Spheres of influence (edge distance, m) of the obstacle and robot repulsion.
    avoid_gain, noise_gain, home_gain : float
        Strength of the repulsion at contact, of the per-step noise, and of the
        attraction of ``stay_near_home`` at the home-zone edge (the task vector has 1).
    wander_turn : float
        Standard deviation of the wander heading's change, rad per sqrt(s).
    alpha, gamma : float
        Q-learning rate and discount per step.
    epsilon, epsilon_decay : float
        Exploration in the first training trial and its decay per trial.
    """

    n_agents: int = 4
    field: tuple = (10.0, 10.0)
    n_red: int = 20
    n_blue: int = 20
    n_obstacles: int = 5
    obstacle_area: float = 1.0
    minutes: float = 10.0
    dt: float = 1.0
    robot_radius: float = 0.247
    speed: float = 0.2
    vision: float = 2.0
    fov: float = 90.0
    home_radius: float = 3.0
    bin_size: float = 1.0
    bin_gap: float = 1.0
    reach: float = 0.1
    conflict_distance: float = 2.0
    avoid_obstacle: float = 0.6
    avoid_robot: float = 0.5
    avoid_gain: float = 1.5
    noise_gain: float = 0.2
    home_gain: float = 1.0
    wander_turn: float = 1.0
    alpha: float = 0.2
    gamma: float = 0.95
    epsilon: float = 0.1
    epsilon_decay: float = 0.99
    eval_learning: bool = True
    eval_epsilon: float = 0.0

    def __post_init__(self):
        s = object.__setattr__
        try:
            w, h = self.field
        except (TypeError, ValueError):
            raise LctInputError(f"field must be (width, height), got {self.field!r}") from None
        w, h = _num("field width", w, lo=4.0, hi=1000), _num("field height", h, lo=4.0, hi=1000)
        s(self, "field", (w, h))
        s(self, "n_agents", _int("n_agents", self.n_agents, 1, 50))
        s(self, "n_red", _int("n_red", self.n_red, 0, 10000))
        s(self, "n_blue", _int("n_blue", self.n_blue, 0, 10000))
        if self.n_red + self.n_blue == 0:
            raise LctInputError("the field needs at least one attractor")
        s(self, "n_obstacles", _int("n_obstacles", self.n_obstacles, 0, 1000))
        s(self, "obstacle_area", _num("obstacle_area", self.obstacle_area, lo=0, lo_open=True))
        s(self, "minutes", _num("minutes", self.minutes, lo=0, lo_open=True, hi=10000))
        s(self, "dt", _num("dt", self.dt, lo=0.01, hi=5.0))
        s(self, "robot_radius", _num("robot_radius", self.robot_radius, lo=0.01, hi=2.0))
        s(self, "speed", _num("speed", self.speed, lo=0, lo_open=True))
        if self.speed * self.dt > self.robot_radius:
            raise LctInputError(
                f"speed * dt = {self.speed * self.dt:g} m per step exceeds the robot radius "
                f"{self.robot_radius:g} m; use a shorter step"
            )
        s(self, "fov", _num("fov", self.fov, lo=0, lo_open=True, hi=360))
        for name in ("vision", "reach", "conflict_distance", "avoid_obstacle", "avoid_robot"):
            s(self, name, _num(name, getattr(self, name), lo=0))
        for name in ("avoid_gain", "noise_gain", "home_gain", "wander_turn"):
            s(self, name, _num(name, getattr(self, name), lo=0))
        s(self, "home_radius", _num("home_radius", self.home_radius, lo=0, lo_open=True))
        s(self, "bin_size", _num("bin_size", self.bin_size, lo=0, lo_open=True))
        s(self, "bin_gap", _num("bin_gap", self.bin_gap, lo=0))
        for name in ("alpha", "gamma", "epsilon", "epsilon_decay", "eval_epsilon"):
            s(self, name, check_unit(name, getattr(self, name)))
        s(self, "eval_learning", bool(self.eval_learning))
        span = 2 * self.bin_size + self.bin_gap + 2 * (self.robot_radius + self.reach)
        if span >= min(w, h) - 1.0:
            raise LctInputError(f"bins of size {self.bin_size:g} do not fit a {w:g} x {h:g} field")
        r_o = self.obstacle_radius
        free = w * h - self.n_obstacles * math.pi * (r_o + 2 * self.robot_radius) ** 2
        if free < 0.5 * w * h:
            raise LctInputError(
                f"{self.n_obstacles} obstacles of {self.obstacle_area:g} m² leave too little "
                f"room in a {w:g} x {h:g} field"
            )

    @property
    def n_attractors(self) -> int:
        return self.n_red + self.n_blue

    @property
    def obstacle_radius(self) -> float:
        """Radius of an obstacle disc of area ``obstacle_area``."""
        return math.sqrt(self.obstacle_area / math.pi)

    @property
    def home(self) -> tuple[float, float]:
        """The homebase: the centre of the field."""
        return (self.field[0] / 2.0, self.field[1] / 2.0)

    @property
    def bins(self) -> np.ndarray:
        """Bin squares as ``[[x0, y0, x1, y1] (red), [...] (blue)]``."""
        hx, hy = self.home
        half, off = self.bin_size / 2.0, (self.bin_gap + self.bin_size) / 2.0
        return np.array(
            [
                [hx - off - half, hy - half, hx - off + half, hy + half],
                [hx + off - half, hy - half, hx + off + half, hy + half],
            ]
        )

    @property
    def bin_reach(self) -> float:
        """A robot centre this close to a bin square can drop into it."""
        return self.robot_radius + self.reach

    @property
    def n_steps(self) -> int:
        """Movement steps per trial."""
        return max(1, int(round(self.minutes * 60.0 / self.dt)))

    @property
    def horizon(self) -> float:
        """Trial length in seconds (whole steps)."""
        return self.n_steps * self.dt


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
    robot diameter apart (:mod:`lctgames.sim.foraging`'s disc placement); attractors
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
    n = _int("environments", n, 1, 100000)
    max_robots = _int("max_robots", max_robots, 1, 100)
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
        ox, oy = _place_discs(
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
