"""The multi-foraging world's parameters (Balch 1999): behaviours, perceptual features and
:class:`MultiForageConfig`, and the sizes of a run (:func:`~lctgames.sim.multiforage.run_teams`).

The model as a whole is described in :mod:`lctgames.sim.multiforage`.

References
----------
Balch, "Reward and diversity in multirobot foraging" (Balch 1999) §2 (field, attractors,
obstacles), Table 1 (perceptual features).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.core.validation import NON_NEGATIVE, POSITIVE, Rule, check_unit
from lctgames.errors import LctInputError

__all__ = [
    "BEHAVIOURS",
    "FEATURES",
    "N_STATES",
    "TEAM_SIZE",
    "TRIALS",
    "TRAIN",
    "EVALUATE",
    "MultiForageConfig",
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

#: Values run_teams takes (the CLI options and the sweep task's keys use the same rules):
#: a team size (as MultiForageConfig.n_agents), independent trials, training and
#: evaluation trials per team.
TEAM_SIZE = Rule(integer=True, low=1, high=50)
TRIALS = Rule(integer=True, low=1, high=10_000)
TRAIN = Rule(integer=True, low=0, high=100_000)
EVALUATE = Rule(integer=True, low=1, high=100_000)


@dataclass(frozen=True)
class MultiForageConfig:
    """The multi-foraging world and the learners' parameters (validated at construction).

    Lengths in metres, times in seconds.  Defaults follow Balch 1999 §2 where it gives a
    value (field, attractors, obstacles, home-zone radius, 10-minute trials); the others
    are documented choices (see :mod:`lctgames.sim.multiforage`).

    Parameters
    ----------
    n_agents : int
        Team size of :func:`~lctgames.sim.multiforage.engine.simulate`, 1..50 (4);
        :func:`~lctgames.sim.multiforage.engine.run_teams` takes a list of sizes instead.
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
    <lctgames.sim.multiforage.policies.hand_coded_policy>` delivers about 33 of them in 10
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
        w, h = (
            Rule(low=4.0, high=1000).check("field width", w),
            Rule(low=4.0, high=1000).check("field height", h),
        )
        s(self, "field", (w, h))
        s(self, "n_agents", TEAM_SIZE.check("n_agents", self.n_agents))
        s(self, "n_red", Rule(integer=True, low=0, high=10000).check("n_red", self.n_red))
        s(self, "n_blue", Rule(integer=True, low=0, high=10000).check("n_blue", self.n_blue))
        if self.n_red + self.n_blue == 0:
            raise LctInputError("the field needs at least one attractor")
        s(
            self,
            "n_obstacles",
            Rule(integer=True, low=0, high=1000).check("n_obstacles", self.n_obstacles),
        )
        s(self, "obstacle_area", POSITIVE.check("obstacle_area", self.obstacle_area))
        s(self, "minutes", Rule(low=0, high=10000, low_open=True).check("minutes", self.minutes))
        s(self, "dt", Rule(low=0.01, high=5.0).check("dt", self.dt))
        s(self, "robot_radius", Rule(low=0.01, high=2.0).check("robot_radius", self.robot_radius))
        s(self, "speed", POSITIVE.check("speed", self.speed))
        if self.speed * self.dt > self.robot_radius:
            raise LctInputError(
                f"speed * dt = {self.speed * self.dt:g} m per step exceeds the robot radius "
                f"{self.robot_radius:g} m; use a shorter step"
            )
        s(self, "fov", Rule(low=0, high=360, low_open=True).check("fov", self.fov))
        for name in ("vision", "reach", "conflict_distance", "avoid_obstacle", "avoid_robot"):
            s(self, name, NON_NEGATIVE.check(name, getattr(self, name)))
        for name in ("avoid_gain", "noise_gain", "home_gain", "wander_turn"):
            s(self, name, NON_NEGATIVE.check(name, getattr(self, name)))
        s(self, "home_radius", POSITIVE.check("home_radius", self.home_radius))
        s(self, "bin_size", POSITIVE.check("bin_size", self.bin_size))
        s(self, "bin_gap", NON_NEGATIVE.check("bin_gap", self.bin_gap))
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
