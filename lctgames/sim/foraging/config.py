"""The foraging world's parameters (:class:`ForagingConfig`), validated at construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from lctgames.core.validation import NON_NEGATIVE, POSITIVE, Rule
from lctgames.errors import LctInputError
from lctgames.sim.contract import ChoiceSpace
from lctgames.sim.foraging.methods import method_key, parse_methods

__all__ = [
    "THESIS_FUEL_LIMIT",
    "MAX_AGENTS",
    "FUEL_MODELS",
    "PRESETS",
    "ForagingConfig",
    "choice_space",
]

#: The thesis's fuel limit (500 TeamBots cycles of 0.1 s) in this module's unit (s of motion).
THESIS_FUEL_LIMIT = 50.0

#: The fuel models of :mod:`lctgames.sim.foraging.fuel` (what motion costs fuel), default first.
FUEL_MODELS = ("motion", "coordinating", "distance")

#: Largest group size (the pairwise geometry is O(N^2) per tick and trial).
MAX_AGENTS = 200


@dataclass(frozen=True)
class ForagingConfig:
    """Parameters of one foraging world (validated at construction).

    Lengths in metres, times in seconds, fuel in seconds of motion (see the module notes).

    The default world (15 m x 15 m, 40 pucks that reappear when delivered, TeamBots robot
    size and speed, goal radius 0.5 m, 20-minute trials) was chosen by measurement, not to
    match the thesis's ranking, against four criteria: (a) no selector is capped at any
    group size up to 100, (b) productivity rises and then falls (interference) within 3-100
    robots for at least some selectors, (c) the selectors differ by several standard
    errors at some sizes, (d) it costs no more to simulate than the earlier world (the
    cost depends on robots, pucks and ticks, not on the arena).  Pucks delivered in 20
    minutes (seed 5, mean over 3 trials at 3, 10, 25, 50, 100 robots; ``*``: 4 trials at
    3, 5, 10, 15, 25, 35, 50, 70, 100), as "3 robots → peak (at N) → 100 robots"::

        world                   noise           aggression      repel           rnd
        classic (25 m, no       30 → 40 (25)    29 → 40 (25)    27 → 40 (25)    26 → 40 (25)
          respawn): capped at 40 from 10-25 robots, every selector
        slow (classic, 0.2 m/s, 13 → 40 (50)    14 → 38 (100)   11 → 33 (25)    14 → 40 (100)
          goal 0.35 m): capped for noise and rnd from 50 robots
        25 m, respawn           46 → 377 (100)  44 → 164 (25)   44 → 114 (25)   46 → 342 (100)
        25 m, goal 0.35 m,      46 → 302 (50)   45 → 142 (25)   44 → 103 (10)   43 → 265 (100)
          respawn
        20 m, respawn*          64 → 394 (50)   67 → 169 (25)   63 → 149 (15)   69 → 341 (70)
                                   → 308           → 79            → 64            → 335
        15 m, respawn*          103 → 394 (35)  91 → 205 (15)   102 → 175 (10)  113 → 361 (50)
          (the default)            → 269           → 64            → 54            → 318

    The worlds without respawning pucks (``classic``, ``slow`` in :data:`PRESETS`) fail (a).
    Of the others, only the 15 m world has every selector's peak well inside 3-100 robots
    (EI: 105 → 372 at 50 → 318 at 100; in the 20 m world RND only flattens from 70), so
    the best group size N* of each is measured, not extrapolated.  At 35 robots the
    selectors differ by 6 (EI 371 ± 4 vs RND 329 ± 5) to 30 (noise vs aggression)
    standard errors.

    Parameters
    ----------
    n_agents : int
        Group size, 1.. :data:`MAX_AGENTS`.
    methods : str or sequence of str
        Coordination methods the selectors choose from (see
        :mod:`lctgames.sim.foraging.methods`), e.g. ``"noise,aggression,repel:5"``.
    minutes : float
        Trial length (the event-log horizon is ``60 * minutes`` rounded to whole ticks).
    dt : float
        Tick length (default 0.2 s).
    arena : (float, float)
        Width and height; the goal is a disc of radius ``goal_radius`` at ``goal``.
    goal : (float, float) or None
        Centre of the goal disc (None: the arena centre); it may lie on a wall or corner.
    stop_when_done : bool
        End a trial when all its pucks are delivered (default False: run to ``minutes``).
    respawn : bool
        A delivered puck reappears at once at a random place (outside the goal's
        clearance), so ``n_pucks`` are always in play and the supply never runs out.
    n_pucks, n_moving : int
        Pucks in total and how many of them move at random (speed ``puck_speed``).
    robot_radius, speed, vision : float
        Robot disc radius, speed and the range within which it sees pucks.
    conflict_distance : float
        Edge-to-edge distance, in robot radii, within which another robot is a conflict
        (methods with an ``@x`` suffix use their own distance ``x``).
    conflict_ahead : bool
        Count only robots ahead of the robot (within 90 degrees of its task heading): a
        conflict is an imminent collision (default True).
    fuel_limit : float
        Fuel per robot (``inf`` = unlimited; the thesis's 500 cycles are 50 here).
    fuel_rate : float
        Fuel per second of billed motion (a full tick of motion costs ``fuel_rate * dt``).
    fuel_model : str
        What motion is billed (:data:`~lctgames.sim.foraging.fuel.FUEL_MODELS`):
        ``"motion"`` (default: every tick a coordinating robot moves), ``"coordinating"``
        (only ticks in which the method, not the task, sets the heading) or ``"distance"``
        (in proportion to the distance actually travelled); see
        :mod:`lctgames.sim.foraging.fuel`.
    task_fuel : bool
        Whether motion while doing the task also costs fuel (default False).
    leaks : dict or sequence of (label, float)
        Extra, unreported fuel per second of motion, per method label.
    max_conflict : float
        Longest a method may run before the conflict is cut off as resolved.
    density_radius : float
        Radius within which other robots count as the local density (ACIM's state).
    aggression_stop, aggression_meek, aggression_push : float
        Durations of aggression's stop, back-away (meek) and push-on (aggressive) phases.
    wander_turn : float
        Standard deviation of the heading change of a searching robot, rad per sqrt(s).
    record_every : float
        Sampling interval of the pucks-delivered-over-time curves.
    """

    n_agents: int = 10
    methods: tuple = ("noise", "aggression", "repel")
    minutes: float = 20.0
    dt: float = 0.2
    arena: tuple = (15.0, 15.0)
    goal_radius: float = 0.5
    n_pucks: int = 40
    n_moving: int = 20
    puck_speed: float = 0.1
    robot_radius: float = 0.247
    speed: float = 0.508
    vision: float = 0.6
    conflict_distance: float = 2.0
    conflict_ahead: bool = True
    fuel_limit: float = math.inf
    fuel_rate: float = 1.0
    fuel_model: str = "motion"
    task_fuel: bool = False
    leaks: tuple = ()
    max_conflict: float = 30.0
    density_radius: float = 2.0
    aggression_stop: float = 1.0
    aggression_meek: float = 2.0
    aggression_push: float = 2.0
    wander_turn: float = 1.0
    record_every: float = 10.0
    goal: tuple | None = None
    stop_when_done: bool = False
    respawn: bool = True
    specs: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        s = object.__setattr__
        s(
            self,
            "n_agents",
            Rule(integer=True, low=1, high=MAX_AGENTS).check("n_agents", self.n_agents),
        )
        specs = parse_methods(self.methods)
        s(self, "specs", specs)
        s(self, "methods", tuple(sp.label for sp in specs))
        s(self, "dt", Rule(low=0.01, high=1.0).check("dt", self.dt))
        s(self, "minutes", Rule(low=0, high=10000, low_open=True).check("minutes", self.minutes))
        try:
            w, h = self.arena
        except (TypeError, ValueError):
            raise LctInputError(f"arena must be (width, height), got {self.arena!r}") from None
        w = Rule(low=1.0, high=1000).check("arena width", w)
        h = Rule(low=1.0, high=1000).check("arena height", h)
        s(self, "arena", (w, h))
        s(self, "robot_radius", POSITIVE.check("robot_radius", self.robot_radius))
        r = self.robot_radius
        s(self, "goal_radius", POSITIVE.check("goal_radius", self.goal_radius))
        if self.goal is not None:
            try:
                gx, gy = self.goal
            except (TypeError, ValueError):
                raise LctInputError(f"goal must be (x, y) or None, got {self.goal!r}") from None
            s(
                self,
                "goal",
                (Rule(low=0, high=w).check("goal x", gx), Rule(low=0, high=h).check("goal y", gy)),
            )
            gx, gy = self.goal
            # a robot centre stays r from the walls: it must be able to enter the goal disc
            cx, cy = min(max(gx, r), w - r), min(max(gy, r), h - r)
            if math.hypot(cx - gx, cy - gy) >= self.goal_radius:
                raise LctInputError(
                    f"goal {self.goal!r} with radius {self.goal_radius:g} cannot be reached by "
                    f"a robot of radius {r:g} (its centre stays {r:g} m from the walls)"
                )
        s(self, "stop_when_done", bool(self.stop_when_done))
        s(self, "respawn", bool(self.respawn))
        if self.respawn and self.stop_when_done:
            raise LctInputError(
                "respawn and stop_when_done exclude each other: with respawning pucks a "
                "trial never runs out of pucks"
            )
        if 2 * (self.goal_radius + 2 * r) >= min(w, h):
            raise LctInputError(
                f"goal_radius {self.goal_radius:g} is too large for a {w:g} x {h:g} arena"
            )
        s(self, "n_pucks", Rule(integer=True, low=0, high=10000).check("n_pucks", self.n_pucks))
        s(
            self,
            "n_moving",
            Rule(integer=True, low=0, high=self.n_pucks).check("n_moving", self.n_moving),
        )
        s(self, "puck_speed", NON_NEGATIVE.check("puck_speed", self.puck_speed))
        s(self, "speed", POSITIVE.check("speed", self.speed))
        if self.speed * self.dt > r:
            raise LctInputError(
                f"speed * dt = {self.speed * self.dt:g} m per tick exceeds the robot radius "
                f"{r:g} m; use a shorter tick"
            )
        s(self, "vision", NON_NEGATIVE.check("vision", self.vision))
        s(
            self,
            "conflict_distance",
            NON_NEGATIVE.check("conflict_distance", self.conflict_distance),
        )
        if self.fuel_limit != math.inf:  # inf: unlimited fuel
            s(self, "fuel_limit", POSITIVE.check("fuel_limit", self.fuel_limit))
        s(self, "fuel_rate", NON_NEGATIVE.check("fuel_rate", self.fuel_rate))
        model = str(self.fuel_model).strip().lower()
        if model not in FUEL_MODELS:
            raise LctInputError(
                f"fuel_model must be one of {', '.join(FUEL_MODELS)}, got {self.fuel_model!r}"
            )
        s(self, "fuel_model", model)
        s(self, "task_fuel", bool(self.task_fuel))
        s(self, "conflict_ahead", bool(self.conflict_ahead))
        leaks = dict(self.leaks.items() if isinstance(self.leaks, dict) else self.leaks)
        norm = []
        for label, value in leaks.items():
            lab = str(label).strip().lower()
            if lab not in self.methods:
                raise LctInputError(
                    f"leak given for method {label!r}, which is not among the methods "
                    f"{', '.join(self.methods)}"
                )
            norm.append((lab, NON_NEGATIVE.check(f"leak of {lab}", value)))
        s(self, "leaks", tuple(sorted(norm)))
        for name in ("max_conflict", "aggression_stop", "aggression_meek", "aggression_push"):
            s(self, name, Rule(low=self.dt).check(name, getattr(self, name)))
        s(self, "density_radius", NON_NEGATIVE.check("density_radius", self.density_radius))
        s(self, "wander_turn", NON_NEGATIVE.check("wander_turn", self.wander_turn))
        s(self, "record_every", Rule(low=self.dt).check("record_every", self.record_every))
        # enough room to place the robots at random without overlap
        if self.n_agents * (2 * r + 0.05) ** 2 > 0.4 * w * h:
            raise LctInputError(
                f"{self.n_agents} robots of radius {r:g} m do not fit in a {w:g} x {h:g} arena"
            )

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> ForagingConfig:
        """A named world of :data:`PRESETS` (``"default"``, ``"classic"``, ``"slow"``,
        ``"aibo"``), with any field overridden by keyword.

        Raises
        ------
        LctInputError
            An unknown preset name (or a bad override).
        """
        key = str(name).strip().lower()
        if key not in PRESETS:
            raise LctInputError(f"unknown foraging preset {name!r}; known: {', '.join(PRESETS)}")
        return cls(**{**PRESETS[key], **overrides})

    @classmethod
    def classic(cls, **overrides: Any) -> ForagingConfig:
        """The world of the first versions (the defaults before the density study):
        25 m x 25 m, 40 pucks (20 moving) that leave the game when delivered.

        Every selector delivers all 40 pucks in 20 minutes from about 15 robots on, so
        it cannot tell the selectors apart at large groups; kept for comparison and for
        the event logs made with it.
        """
        return cls.preset("classic", **overrides)

    @classmethod
    def slow(cls, **overrides: Any) -> ForagingConfig:
        """:meth:`classic` with slower robots and a smaller goal (``speed=0.2``,
        ``goal_radius=0.35``): 3 robots deliver about 13 of the 40 pucks in 20 minutes,
        45 robots 30-40 (the figures of earlier versions used it)."""
        return cls.preset("slow", **overrides)

    @classmethod
    def aibo(cls, **overrides: Any) -> ForagingConfig:
        """The three-robot AIBO setting of thesis §4.3 (Figures 4.13–4.16).

        3 robots in a 2 m x 2 m arena with 4 stationary pucks (weighted cans) that are
        removed when delivered, the goal a quarter disc of radius 0.5 m in the corner
        (0, 0), trials of up to 10 minutes that end when all pucks are in, and the methods
        noise and repel.  Robot size and speed are AIBO-like, not TeamBots': radius 0.15 m,
        0.1 m/s (a walking AIBO leading a can); pucks are seen up to 1 m (its camera).
        Anything can be overridden by keyword.

        Returns
        -------
        ForagingConfig

        References
        ----------
        Thesis §4.3 (2 m x 2 m, three AIBOs, four cans taken out of the arena once in the
        blue corner goal, up to 10 minutes, methods Noise, Repel and EI).
        """
        return cls.preset("aibo", **overrides)

    @property
    def goal_xy(self) -> tuple[float, float]:
        """Centre of the goal disc."""
        if self.goal is None:
            return (self.arena[0] / 2.0, self.arena[1] / 2.0)
        return self.goal

    @property
    def n_ticks(self) -> int:
        """Ticks per trial."""
        return max(1, int(round(self.minutes * 60.0 / self.dt)))

    @property
    def horizon(self) -> float:
        """Trial length in seconds (whole ticks)."""
        return self.n_ticks * self.dt

    @property
    def conflict_centres(self) -> tuple[float, ...]:
        """Centre distance (m) within which a robot is in conflict, per method: two radii
        plus the conflict distance (the world's, or the method's own ``@x``, thesis 6.1).
        The ``--radius`` at which ``lctgames detect`` sees the simulator's conflicts."""
        r = self.robot_radius
        return tuple(2 * r + sp.conflict_distance(self.conflict_distance) * r for sp in self.specs)

    def leak_of(self, label: str) -> float:
        """Leak (units per second of motion) of a method label."""
        return dict(self.leaks).get(label, 0.0)


def choice_space(config: ForagingConfig) -> ChoiceSpace:
    """The selectors' view of a foraging world: its methods, and the local density (other
    robots within ``density_radius``, ``0..n_agents-1``) as the state of a conflict."""
    return ChoiceSpace(config.methods, config.n_agents, method_key)


#: Named worlds (field overrides of the defaults) for :meth:`ForagingConfig.preset` and
#: ``lctgames forage --preset``.  ``"default"`` is :class:`ForagingConfig` as it is.
PRESETS: dict[str, dict] = {
    "default": {},
    "classic": dict(arena=(25.0, 25.0), n_pucks=40, n_moving=20, respawn=False),
    "slow": dict(
        arena=(25.0, 25.0), n_pucks=40, n_moving=20, respawn=False, speed=0.2, goal_radius=0.35
    ),
    "aibo": dict(
        n_agents=3,
        methods=("noise", "repel"),
        minutes=10.0,
        arena=(2.0, 2.0),
        goal=(0.0, 0.0),
        goal_radius=0.5,
        n_pucks=4,
        n_moving=0,
        robot_radius=0.15,
        speed=0.1,
        vision=1.0,
        stop_when_done=True,
        respawn=False,
    ),
}
