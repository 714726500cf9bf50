"""TeamBots-style multi-robot foraging, vectorized over robots and independent trials.

The world (thesis §4.2, after Rosenfeld et al. 2008): a rectangular arena with a circular
goal region at its centre; pucks (default 40, half of them stationary, half moving at
random) that robots pick up and carry into the goal; N disc robots with Nomad-150-like
radius (0.247 m) and speed (0.508 m/s, the TeamBots ``SimpleN150`` values).  Each robot
forages: wander (search) → head for the nearest visible free puck → carry it to the goal
→ drop it (delivered pucks leave the game, so delivered + in play = total).

Simulated time advances in ticks of ``dt`` seconds (default **0.2 s**, twice TeamBots'
0.1 s cycle: it halves the cost of a 20-minute run while a robot still moves only 0.1 m,
0.41 radii, per tick).  All state arrays have shape ``(trials, robots, ...)`` and one tick
updates every robot of every trial with NumPy; pairwise distances are computed batched.

Movement: a robot moves ``speed * dt`` along its desired direction, clipped to the arena
(it slides along walls).  A move that would bring two discs closer than two radii is
undone (iterated until no overlap remains), so robots never pass through each other.

Conflicts: a robot doing its task is in conflict when another robot's disc ahead of it
(within 90 degrees of its task heading: an imminent collision) is within the conflict
distance (default 2 robot radii, measured between the disc edges).  Its selector
then picks a coordination method (:mod:`lctgames.sim.coordination`), which runs until it
declares the conflict resolved: noise when no robot ahead is within the conflict distance
any more; aggression and repel when their timed phases end.  Any method is cut off after
``max_conflict`` seconds.  Each conflict becomes one event-log row: start, resolved, method,
opponent (the nearest robot ahead at the start), the opponent's method at that moment ("" if the
opponent was not coordinating), the reported fuel spent during the conflict (``cost``),
the horizon and the group size.

Conflict distance as part of the method (thesis §6.1): a method may carry its own conflict
distance (``repel@8``, see :mod:`lctgames.sim.coordination`), so that a method set such as
``repel@2,repel@8,aggression@2,aggression@8`` is the product M x R and every selector works
on it unchanged.  A robot must decide that a conflict exists *before* it selects how to
resolve it, so the rule is: **a robot watches for conflicts at the distance of the
combination it currently holds** — the one chosen at its previous conflict (before its first
conflict, the selector's ``initial`` choice: fixed its method, RND uniform at random, EI
epsilon-greedy on its initial Q).  A noise conflict ends when no robot ahead is within that
same distance.  Why this rule: the choice made at a conflict then governs the whole
EI cycle that follows it — how the conflict is resolved (active interval) *and* how soon the
next conflict is declared (passive interval) — so the EI of a combination measures both parts
of the combination, and a fixed ``repel@8`` robot declares every conflict at 8 radii.  When
all methods share one distance nothing changes (no extra random draws: results of plain
method sets are the same as before).  The event column ``distance`` records the edge
distance (robot radii) to the nearest robot ahead when the conflict was declared.

Goal position and early end: ``goal`` puts the goal disc anywhere (default the arena
centre; the AIBO preset uses a corner).  With ``stop_when_done=True`` a trial ends when its
last puck is delivered: its robots stop, its open conflicts close at that moment, and the
event-log horizon of that trial is its finish time (``ForagingResult.finish_time``,
``ForagingResult.trial_time``).

The AIBO setting (thesis §4.3): :meth:`ForagingConfig.aibo` — 3 robots in a 2 m x 2 m
arena, 4 stationary pucks removed on delivery, the goal in a corner, trials of up to 10
minutes ending early when all pucks are in; EI starts from Q tables learned in a 15-minute
preliminary run (:func:`aibo_preliminary_q`; :func:`simulate` takes ``q_init`` and returns
the final tables in ``ForagingResult.q``).

Fuel (thesis §4.2, Figures 4.2–4.12): the thesis charges one unit per TeamBots cycle
(0.1 s) of motion and gives each robot 500 units.  Here the unit is **one second of
motion** (``fuel_rate`` units per second, default 1), so that the event ``cost`` is
commensurate with the intervals in EI = (I^a + w C)/(I^a + I^p); the thesis's 500 cycles are
``fuel_limit=50`` (:data:`THESIS_FUEL_LIMIT`).  Every tick in which a coordinating robot
moves costs ``fuel_rate * dt`` (task motion is free unless ``task_fuel=True``: with task
motion charged, 50 s of fuel could not last 20 minutes, yet the thesis's EI robots all stay
alive).  A method with a *leak* ``l`` spends ``l * dt`` more per motion tick than it reports
(the thesis's "``l`` additional units per cycle" when motion costs one unit per cycle): the
event ``cost`` and the selectors see only the reported part, the robot's tank loses both.
With a finite ``fuel_limit`` a robot whose tank is empty stops for good (it stays in the
arena as an obstacle, keeps any puck it carries, and its open conflict ends at its time of
death); a tick's spending is scaled down so the tank ends exactly at the limit.

Randomness: one ``numpy.random.Generator`` per call, seeded once; the same config,
selector, number of trials and seed give identical results.

References
----------
Thesis §2.1 and §4.2 (foraging, methods, fuel, leaks, RND/ACIM/EI); Balch & Arkin 1998
(noise); Vaughan et al. 2000 (aggression); Rosenfeld et al. 2008 (repel, ACIM); Balch's
TeamBots ``SimpleN150`` (radius 0.247 m, max speed 0.508 m/s, 0.1 s cycle).  The thesis's
arena size is illegible in the OCR text; the default 25 m x 25 m arena, 0.6 m puck vision
and 0.5 m goal radius were chosen so that small groups are search-limited (3 robots deliver
about 30 of the 40 pucks in 20 minutes) and large groups crowd the goal.  A slower world
(``speed=0.2, goal_radius=0.35``: 3 robots deliver about 13 pucks) keeps the 20-minute
totals below the 40-puck ceiling up to large groups, so the methods' differences show.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lctgames.errors import LctInputError
from lctgames.sim.coordination import KINDS, MethodSpec, parse_methods
from lctgames.sim.selectors import (
    AcimSelector,
    AcimTable,
    EISelector,
    FixedSelector,
    RandomSelector,
    parse_selector,
)

__all__ = [
    "THESIS_FUEL_LIMIT",
    "ForagingConfig",
    "ForagingResult",
    "simulate",
    "train_acim",
    "default_demo_events",
    "aibo_preliminary_q",
    "aibo_experiment",
    "group_sweep",
    "parse_selector",
    "FixedSelector",
    "RandomSelector",
    "EISelector",
    "AcimSelector",
    "AcimTable",
]

#: The thesis's fuel limit (500 TeamBots cycles of 0.1 s) in this module's unit (s of motion).
THESIS_FUEL_LIMIT = 50.0

_NOISE, _AGGR, _REPEL = (KINDS.index(k) for k in ("noise", "aggression", "repel"))


def _num(name, value, *, lo=None, hi=None, lo_open=False, allow_inf=False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise LctInputError(f"{name} must be a number, got {value!r}") from None
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise LctInputError(f"{name} must be a finite number, got {value!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        op = ">" if lo_open else ">="
        raise LctInputError(f"{name} must be {op} {lo:g}, got {v:g}")
    if hi is not None and v > hi:
        raise LctInputError(f"{name} must be <= {hi:g}, got {v:g}")
    return v


def _int(name, value, lo, hi) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise LctInputError(f"{name} must be an integer, got {value!r}")
    if not lo <= value <= hi:
        raise LctInputError(f"{name} must be in {lo}..{hi}, got {value}")
    return int(value)


@dataclass(frozen=True)
class ForagingConfig:
    """Parameters of one foraging world (validated at construction).

    Lengths in metres, times in seconds, fuel in seconds of motion (see the module notes).

    Parameters
    ----------
    n_robots : int
        Group size, 1..50.
    methods : str or sequence of str
        Coordination methods the selectors choose from (see
        :mod:`lctgames.sim.coordination`), e.g. ``"noise,aggression,repel:5"``.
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
        Fuel a moving coordinating robot spends per second.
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

    n_robots: int = 10
    methods: tuple = ("noise", "aggression", "repel")
    minutes: float = 20.0
    dt: float = 0.2
    arena: tuple = (25.0, 25.0)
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
    specs: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        s = object.__setattr__
        s(self, "n_robots", _int("n_robots", self.n_robots, 1, 50))
        specs = parse_methods(self.methods)
        s(self, "specs", specs)
        s(self, "methods", tuple(sp.label for sp in specs))
        s(self, "dt", _num("dt", self.dt, lo=0.01, hi=1.0))
        s(self, "minutes", _num("minutes", self.minutes, lo=0, lo_open=True, hi=10000))
        try:
            w, h = self.arena
        except (TypeError, ValueError):
            raise LctInputError(f"arena must be (width, height), got {self.arena!r}") from None
        w = _num("arena width", w, lo=1.0, hi=1000)
        h = _num("arena height", h, lo=1.0, hi=1000)
        s(self, "arena", (w, h))
        s(self, "robot_radius", _num("robot_radius", self.robot_radius, lo=0, lo_open=True))
        r = self.robot_radius
        s(self, "goal_radius", _num("goal_radius", self.goal_radius, lo=0, lo_open=True))
        if self.goal is not None:
            try:
                gx, gy = self.goal
            except (TypeError, ValueError):
                raise LctInputError(f"goal must be (x, y) or None, got {self.goal!r}") from None
            s(self, "goal", (_num("goal x", gx, lo=0, hi=w), _num("goal y", gy, lo=0, hi=h)))
            gx, gy = self.goal
            # a robot centre stays r from the walls: it must be able to enter the goal disc
            cx, cy = min(max(gx, r), w - r), min(max(gy, r), h - r)
            if math.hypot(cx - gx, cy - gy) >= self.goal_radius:
                raise LctInputError(
                    f"goal {self.goal!r} with radius {self.goal_radius:g} cannot be reached by "
                    f"a robot of radius {r:g} (its centre stays {r:g} m from the walls)"
                )
        s(self, "stop_when_done", bool(self.stop_when_done))
        if 2 * (self.goal_radius + 2 * r) >= min(w, h):
            raise LctInputError(
                f"goal_radius {self.goal_radius:g} is too large for a {w:g} x {h:g} arena"
            )
        s(self, "n_pucks", _int("n_pucks", self.n_pucks, 0, 10000))
        s(self, "n_moving", _int("n_moving", self.n_moving, 0, self.n_pucks))
        s(self, "puck_speed", _num("puck_speed", self.puck_speed, lo=0))
        s(self, "speed", _num("speed", self.speed, lo=0, lo_open=True))
        if self.speed * self.dt > r:
            raise LctInputError(
                f"speed * dt = {self.speed * self.dt:g} m per tick exceeds the robot radius "
                f"{r:g} m; use a shorter tick"
            )
        s(self, "vision", _num("vision", self.vision, lo=0))
        s(self, "conflict_distance", _num("conflict_distance", self.conflict_distance, lo=0))
        s(
            self,
            "fuel_limit",
            _num("fuel_limit", self.fuel_limit, lo=0, lo_open=True, allow_inf=True),
        )
        s(self, "fuel_rate", _num("fuel_rate", self.fuel_rate, lo=0))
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
            norm.append((lab, _num(f"leak of {lab}", value, lo=0)))
        s(self, "leaks", tuple(sorted(norm)))
        for name in ("max_conflict", "aggression_stop", "aggression_meek", "aggression_push"):
            s(self, name, _num(name, getattr(self, name), lo=self.dt))
        s(self, "density_radius", _num("density_radius", self.density_radius, lo=0))
        s(self, "wander_turn", _num("wander_turn", self.wander_turn, lo=0))
        s(self, "record_every", _num("record_every", self.record_every, lo=self.dt))
        # enough room to place the robots at random without overlap
        if self.n_robots * (2 * r + 0.05) ** 2 > 0.4 * w * h:
            raise LctInputError(
                f"{self.n_robots} robots of radius {r:g} m do not fit in a {w:g} x {h:g} arena"
            )

    @classmethod
    def aibo(cls, **overrides) -> ForagingConfig:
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
        kw = dict(
            n_robots=3,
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
        )
        kw.update(overrides)
        return cls(**kw)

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

    def leak_of(self, label: str) -> float:
        """Leak (units per second of motion) of a method label."""
        return dict(self.leaks).get(label, 0.0)


@dataclass(frozen=True)
class ForagingResult:
    """Outcome of a batch of trials.

    Attributes
    ----------
    config : ForagingConfig
    selector : str
        Name of the selector.
    seed : object
        The seed given to :func:`simulate`.
    delivered : ndarray, shape (trials,)
        Pucks delivered to the goal by the end.
    in_play : ndarray, shape (trials,)
        Pucks not delivered (free or carried) at the end.
    times : ndarray, shape (samples,)
        Sample times (s) of ``delivered_curve``.
    delivered_curve : ndarray, shape (trials, samples)
        Pucks delivered by each sample time.
    fuel : ndarray, shape (trials, robots)
        Fuel actually spent (leaks included).
    fuel_reported : ndarray, shape (trials, robots)
        Fuel the methods reported (leaks excluded).
    task_fuel : ndarray, shape (trials, robots)
        Part of ``fuel`` spent outside conflicts (zero unless ``config.task_fuel``).
    death_time : ndarray, shape (trials, robots)
        Time the robot ran out of fuel, NaN if it did not.
    columns : dict of ndarray
        The event log as columns (``trial, robot, start, resolved, method, cost,
        opponent, opponent_method, horizon, group_size``) plus the simulator's own
        per-event ``true_cost`` (leaks included), ``motion_ticks``, ``density`` and
        ``method_index`` (position of the method in ``config.methods``).
    trace : ndarray, shape (trials, snapshots, robots, 2), or None
        Robot positions after every ``trace_every``-th tick, if asked for.
    q : ndarray, shape (trials, robots, methods), or None
        The EI selector's final Q tables (learned -EI per method per robot); None for
        selectors without Q tables.
    finish_time : ndarray, shape (trials,), or None
        Time (s) the last puck was delivered, NaN if some were left.
    """

    config: ForagingConfig
    selector: str
    seed: object
    delivered: np.ndarray
    in_play: np.ndarray
    times: np.ndarray
    delivered_curve: np.ndarray
    fuel: np.ndarray
    fuel_reported: np.ndarray
    task_fuel: np.ndarray
    death_time: np.ndarray
    columns: dict
    trace: np.ndarray | None = None
    q: np.ndarray | None = None
    finish_time: np.ndarray | None = None

    @property
    def trials(self) -> int:
        return len(self.delivered)

    @property
    def trial_time(self) -> np.ndarray:
        """Length (s) of each trial: its finish time if it ended early
        (``config.stop_when_done``), else the horizon."""
        h = np.full(self.trials, self.config.horizon)
        if self.config.stop_when_done and self.finish_time is not None:
            h = np.where(np.isnan(self.finish_time), h, self.finish_time)
        return h

    @property
    def dead(self) -> np.ndarray:
        """Robots out of fuel at the end, per trial."""
        return np.sum(~np.isnan(self.death_time), axis=1)

    def event_log(self):
        """The conflicts as an :class:`lctgames.events.EventLog` (validated).

        The event schema only knows robots that have rows of their own, so an opponent
        that never declared a conflict itself in that trial (it was hit, but never had a
        robot ahead within its conflict distance) is written as "" (unknown).
        """
        from lctgames.events import EventLog

        c = self.columns
        n = self.config.n_robots
        has_rows = np.zeros(self.trials * n, dtype=bool)
        has_rows[c["trial"] * n + c["robot"]] = True
        known = has_rows[c["trial"] * n + c["opponent"]]
        opponent = np.where(known, c["opponent"].astype(str), "")
        return EventLog(
            trial=c["trial"],
            robot=c["robot"],
            start=c["start"],
            resolved=c["resolved"],
            method=c["method"],
            cost=c["cost"],
            opponent=opponent,
            opponent_method=c["opponent_method"],
            horizon=c["horizon"],
            group_size=c["group_size"],
        )


def _place_discs(rng, trials, n, w, h, margin, min_dist, goal, goal_clear):
    """Random non-overlapping points per trial (rejection sampling, vectorized over trials)."""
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
        else:  # pragma: no cover - guarded by the config's area check
            raise LctInputError("could not place the robots without overlap; enlarge the arena")
    return xs, ys


def _make_selector(selector, table=None):
    if isinstance(selector, str):
        return parse_selector(selector, table)
    if not hasattr(selector, "make_state"):
        raise LctInputError(f"not a selector: {selector!r}")
    return selector


def simulate(
    config: ForagingConfig,
    selector="rnd",
    *,
    trials: int = 1,
    seed=None,
    progress: Callable[[float], None] | None = None,
    trace_every: int | None = None,
    q_init=None,
) -> ForagingResult:
    """Run ``trials`` independent foraging trials at once.

    Parameters
    ----------
    config : ForagingConfig
        The world and its methods.
    selector : str or selector object
        ``"rnd"``, ``"ei"``, ``"ei:0.3"``, a method label (fixed), or a selector from
        :mod:`lctgames.sim.selectors` (an :class:`AcimSelector` carries its table).
    trials : int
        Independent trials simulated together (the batch dimension).
    seed : int, Generator or None
        Passed once to ``numpy.random.default_rng``.
    progress : callable, optional
        Called with the fraction done (0..1) about a hundred times per run.
    trace_every : int, optional
        Keep robot positions every this many ticks (``ForagingResult.trace``), for
        checks and plots.
    q_init : array_like, shape (robots, methods) or (trials, robots, methods), optional
        Initial Q tables of the EI selector (e.g. ``result.q[0]`` of a preliminary run,
        thesis §4.3); default: uniform random (thesis Algorithm 1).

    Returns
    -------
    ForagingResult

    Raises
    ------
    LctInputError
        Bad trial count, selector, or ``q_init`` (wrong shape, not finite, or given to a
        selector without Q tables).

    References
    ----------
    Thesis §4.2; see the module docstring for the model.
    """
    if not isinstance(config, ForagingConfig):
        raise LctInputError(f"config must be a ForagingConfig, got {type(config).__name__}")
    T = _int("trials", trials, 1, 100000)
    sel = _make_selector(selector)
    rng = np.random.default_rng(seed)
    cfg = config
    N, P = cfg.n_robots, cfg.n_pucks
    r, dt, v = cfg.robot_radius, cfg.dt, cfg.speed
    W, H = cfg.arena
    gx, gy = cfg.goal_xy
    specs: tuple[MethodSpec, ...] = cfg.specs
    M = len(specs)
    kinds = np.array([s.code for s in specs], dtype=np.int64)
    params = np.array([s.param for s in specs])
    unit = cfg.fuel_rate * dt
    leak_m = np.array([cfg.leak_of(s.label) for s in specs]) * dt
    limit = cfg.fuel_limit
    finite_fuel = math.isfinite(limit)
    # centre distance of a conflict, per method (§6.1: methods may carry their own)
    thr_m = 2 * r + np.array([sp.conflict_distance(cfg.conflict_distance) for sp in specs]) * r
    multi_r = bool(np.ptp(thr_m) > 0)
    min_c = 2 * r  # centre distance below which discs overlap
    n_ticks = cfg.n_ticks
    max_ticks = max(1, int(round(cfg.max_conflict / dt)))
    stop_ticks = max(1, int(round(cfg.aggression_stop / dt)))
    meek_ticks = max(1, int(round(cfg.aggression_meek / dt)))
    push_ticks = max(1, int(round(cfg.aggression_push / dt)))
    repel_ticks = np.maximum(1, np.ceil(params * r / (v * dt) - 1e-9)).astype(np.int64)
    rec_every = max(1, int(round(cfg.record_every / dt)))
    wander_sd = cfg.wander_turn * math.sqrt(dt)
    puck_sd = 0.5 * math.sqrt(dt)

    if trace_every is not None:
        trace_every = _int("trace_every", trace_every, 1, 10**9)
    state = sel.make_state(T * N, specs, rng)
    if q_init is not None:
        _set_q(state, q_init, T, N, M)
    trace = []

    # --- initial world -------------------------------------------------------------
    x, y = _place_discs(rng, T, N, W, H, r, 2 * r + 0.05, (gx, gy), 0.0)
    head = rng.uniform(-np.pi, np.pi, size=(T, N))
    px, py = _place_discs(rng, T, P, W, H, 0.1, 0.0, (gx, gy), cfg.goal_radius + 0.3)
    phead = rng.uniform(-np.pi, np.pi, size=(T, P))
    pmoving = np.zeros(P, dtype=bool)
    pmoving[P - cfg.n_moving :] = True
    pstate = np.zeros((T, P), dtype=np.int8)  # 0 free, 1 carried, 2 delivered
    carry = np.full((T, N), -1, dtype=np.int64)
    delivered = np.zeros(T, dtype=np.int64)
    alive = np.ones((T, N), dtype=bool)
    fuel = np.zeros((T, N))
    fuel_rep = np.zeros((T, N))
    task_fuel = np.zeros((T, N))
    death = np.full((T, N), np.nan)
    finish = np.full(T, np.nan)
    frozen = np.zeros(T, dtype=bool)  # trial over: all pucks in (stop_when_done)
    # the combination each robot holds; its distance is where it declares a conflict
    if multi_r:
        if hasattr(state, "initial"):
            held = np.asarray(state.initial(T * N, rng), dtype=np.int64).reshape(T, N)
        else:
            held = rng.integers(0, M, size=(T, N))
        thr = thr_m[held]
    else:
        thr = np.full((T, N), thr_m[0])

    cf = np.full((T, N), -1, dtype=np.int64)  # method index, -1 = doing the task
    cf_start = np.zeros((T, N), dtype=np.int64)
    cf_opp = np.zeros((T, N), dtype=np.int64)
    cf_oppm = np.full((T, N), -1, dtype=np.int64)
    cf_phase = np.zeros((T, N), dtype=np.int64)  # aggression: 0 stop, 1 meek, 2 push
    cf_timer = np.zeros((T, N), dtype=np.int64)
    cf_done = np.zeros((T, N), dtype=bool)
    cf_ax = np.zeros((T, N))
    cf_ay = np.zeros((T, N))
    cf_cost = np.zeros((T, N))
    cf_true = np.zeros((T, N))
    cf_moves = np.zeros((T, N), dtype=np.int64)
    cf_dens = np.zeros((T, N), dtype=np.int64)
    cf_dist = np.zeros((T, N))

    ev: dict[str, list] = {
        k: []
        for k in (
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
    }

    def close(mask, t_end):
        ti, ri = np.nonzero(mask)
        if not len(ti):
            return
        ev["trial"].append(ti)
        ev["robot"].append(ri)
        ev["start"].append(cf_start[ti, ri] * dt)
        ev["resolved"].append(np.full(len(ti), t_end))
        ev["method"].append(cf[ti, ri])
        ev["opponent"].append(cf_opp[ti, ri])
        ev["opponent_method"].append(cf_oppm[ti, ri])
        ev["cost"].append(cf_cost[ti, ri])
        ev["true_cost"].append(cf_true[ti, ri])
        ev["motion_ticks"].append(cf_moves[ti, ri])
        ev["density"].append(cf_dens[ti, ri])
        ev["distance"].append(cf_dist[ti, ri])
        state.resolved(ti * N + ri, t_end, cf_cost[ti, ri])
        cf[ti, ri] = -1
        cf_done[ti, ri] = False

    diag = np.arange(N)
    upper = np.triu(np.ones((N, N), dtype=bool), 1)[None]
    near_lim = min_c + 2 * v * dt + 1e-9
    n_samples = n_ticks // rec_every
    curve = np.zeros((T, n_samples), dtype=np.int64)
    tidx = np.arange(T)[:, None]
    prog_every = max(1, n_ticks // 100)

    for k in range(n_ticks):
        now = k * dt
        run = alive & ~frozen[:, None]
        # task direction: goal when carrying, else nearest visible free puck, else wander
        carrying = carry >= 0
        pdx = px[:, None, :] - x[:, :, None]
        pdy = py[:, None, :] - y[:, :, None]
        pd2 = pdx * pdx + pdy * pdy
        pd2 = np.where((pstate == 0)[:, None, :], pd2, np.inf)
        if P:
            pj = np.argmin(pd2, axis=2)
            pdmin2 = np.take_along_axis(pd2, pj[:, :, None], axis=2)[:, :, 0]
        else:
            pj = np.zeros((T, N), dtype=np.int64)
            pdmin2 = np.full((T, N), np.inf)
        see = ~carrying & (pdmin2 <= cfg.vision**2)
        wander = ~carrying & ~see
        head = head + np.where(wander, rng.normal(0.0, wander_sd, size=(T, N)), 0.0)
        tpx = px[tidx, pj] if P else x
        tpy = py[tidx, pj] if P else y
        tx = np.where(carrying, gx - x, np.where(see, tpx - x, np.cos(head)))
        ty = np.where(carrying, gy - y, np.where(see, tpy - y, np.sin(head)))
        tn = np.hypot(tx, ty)
        tn = np.where(tn > 1e-12, tn, 1.0)
        ux, uy = tx / tn, ty / tn

        # pairwise robot distances, all trials at once
        dx = x[:, :, None] - x[:, None, :]
        dy = y[:, :, None] - y[:, None, :]
        d2 = dx * dx + dy * dy  # squared: the square root only where needed
        d2[:, diag, diag] = np.inf
        if cfg.conflict_ahead:
            # only robots ahead (within 90 degrees of the task heading) are about to collide
            ahead = dx * ux[:, :, None] + dy * uy[:, :, None] < 0
            dcf = np.where(ahead, d2, np.inf)
        else:
            dcf = d2
        jmin = np.argmin(dcf, axis=2)
        dmin = np.sqrt(np.take_along_axis(dcf, jmin[:, :, None], axis=2)[:, :, 0])

        # conflicts that end at the start of this tick
        incf = cf >= 0
        if incf.any():
            kind_now = np.where(incf, kinds[np.maximum(cf, 0)], -1)
            fin = incf & (
                cf_done
                | ~run
                | (k - cf_start >= max_ticks)
                | ((kind_now == _NOISE) & (dmin >= thr) & (k > cf_start))
            )
            close(fin, now)

        # conflicts that start now
        cand = run & (cf < 0) & (dmin < thr)
        if cand.any():
            ti, ri = np.nonzero(cand)
            dens = np.sum(d2[ti, ri] < cfg.density_radius**2, axis=1)
            m = np.asarray(state.choose(ti * N + ri, now, dens, rng), dtype=np.int64)
            opp = jmin[ti, ri]
            cf[ti, ri] = m
            cf_start[ti, ri] = k
            cf_opp[ti, ri] = opp
            cf_cost[ti, ri] = 0.0
            cf_true[ti, ri] = 0.0
            cf_moves[ti, ri] = 0
            cf_dens[ti, ri] = dens
            cf_dist[ti, ri] = (dmin[ti, ri] - min_c) / r
            if multi_r:
                held[ti, ri] = m
                thr[ti, ri] = thr_m[m]
            cf_phase[ti, ri] = 0
            km = kinds[m]
            cf_timer[ti, ri] = np.where(
                km == _AGGR, stop_ticks, np.where(km == _REPEL, repel_ticks[m], 0)
            )
            dd = np.maximum(dmin[ti, ri], 1e-12)
            cf_ax[ti, ri] = (x[ti, ri] - x[ti, opp]) / dd
            cf_ay[ti, ri] = (y[ti, ri] - y[ti, opp]) / dd
            cf_oppm[ti, ri] = cf[ti, opp]

        # coordination overrides the task direction
        vx, vy = ux.copy(), uy.copy()
        spd = np.where(run, v, 0.0)
        incf = cf >= 0
        if incf.any():
            mi = np.maximum(cf, 0)
            kind_now = np.where(incf, kinds[mi], -1)
            away = (kind_now == _REPEL) | ((kind_now == _AGGR) & (cf_phase == 1))
            vx = np.where(away, cf_ax, vx)
            vy = np.where(away, cf_ay, vy)
            spd = np.where((kind_now == _AGGR) & (cf_phase == 0), 0.0, spd)
            ni, nr = np.nonzero(kind_now == _NOISE)
            if len(ni):
                dn = np.sqrt(d2[ni, nr])
                th = thr[ni, nr][:, None]
                wgt = np.where(dn < th, 1.0 - (dn - min_c) / np.maximum(th - min_c, 1e-12), 0.0)
                wgt = np.clip(wgt, 0.0, 1.0) / dn
                rx = np.sum(wgt * dx[ni, nr], axis=1)
                ry = np.sum(wgt * dy[ni, nr], axis=1)
                ang = rng.uniform(-np.pi, np.pi, size=len(ni))
                g = params[cf[ni, nr]]
                nx_ = ux[ni, nr] + 2.0 * rx + g * np.cos(ang)
                ny_ = uy[ni, nr] + 2.0 * ry + g * np.sin(ang)
                nn = np.hypot(nx_, ny_)
                nn = np.where(nn > 1e-12, nn, 1.0)
                vx[ni, nr] = nx_ / nn
                vy[ni, nr] = ny_ / nn

        # fuel: coordinating motion (and task motion if configured)
        moving = spd > 0
        charge = moving & (incf | cfg.task_fuel)
        if charge.any():
            leak = np.where(incf, leak_m[np.maximum(cf, 0)], 0.0)
            want = np.where(charge, unit + leak, 0.0)
            rep = np.where(charge, unit, 0.0)
            if finite_fuel:
                frac = np.where(
                    want > 0, np.clip((limit - fuel) / np.where(want > 0, want, 1.0), 0.0, 1.0), 0.0
                )
                want = want * frac
                rep = rep * frac
            fuel += want
            fuel_rep += rep
            cf_true += np.where(incf, want, 0.0)
            cf_cost += np.where(incf, rep, 0.0)
            task_fuel += np.where(incf, 0.0, want)
            cf_moves += charge & incf
            if finite_fuel:
                empty = alive & (fuel >= limit * (1 - 1e-12))
                if empty.any():
                    fuel[empty] = limit  # exact: the last tick was scaled to fill the tank
                    death[empty] = now + dt
                    # motion of this last tick still happens; the robot stops afterwards

        # move, slide along walls, undo moves that would overlap
        step = spd * dt
        nx = np.clip(x + step * vx, r, W - r)
        ny = np.clip(y + step * vy, r, H - r)
        hit_x = nx != x + step * vx
        hit_y = ny != y + step * vy
        head = np.where(hit_x, np.pi - head, head)
        head = np.where(hit_y, -head, head)
        moved = moving.copy()
        # only pairs closer than 2r + 2 steps before the move can overlap after it
        qt, qi, qj = np.nonzero((d2 < near_lim * near_lim) & upper)
        while len(qt):
            ddx = nx[qt, qi] - nx[qt, qj]
            ddy = ny[qt, qi] - ny[qt, qj]
            hit = ddx * ddx + ddy * ddy < min_c * min_c * (1 - 1e-9)
            if not hit.any():
                break
            bad = np.zeros((T, N), dtype=bool)
            bad[qt[hit], qi[hit]] = True
            bad[qt[hit], qj[hit]] = True
            bad &= moved
            if not bad.any():  # pragma: no cover - the state before the move had no overlap
                break
            nx = np.where(bad, x, nx)
            ny = np.where(bad, y, ny)
            moved &= ~bad
        x, y = nx, ny
        if finite_fuel:
            alive &= np.isnan(death)

        # aggression and repel phases
        incf = cf >= 0
        if incf.any():
            kind_now = np.where(incf, kinds[np.maximum(cf, 0)], -1)
            timed = run & ((kind_now == _REPEL) | (kind_now == _AGGR))
            cf_timer -= timed
            expired = timed & (cf_timer <= 0)
            to_phase = expired & (kind_now == _AGGR) & (cf_phase == 0)
            if to_phase.any():
                ti, ri = np.nonzero(to_phase)
                meek = rng.random(len(ti)) < params[cf[ti, ri]]
                cf_phase[ti, ri] = np.where(meek, 1, 2)
                cf_timer[ti, ri] = np.where(meek, meek_ticks, push_ticks)
            cf_done |= expired & ~to_phase

        # pick up and drop: the gripper works whatever the robot's coordination state
        task = run
        drop = task & carrying & ((x - gx) ** 2 + (y - gy) ** 2 <= cfg.goal_radius**2)
        if drop.any():
            ti, ri = np.nonzero(drop)
            pstate[ti, carry[ti, ri]] = 2
            np.add.at(delivered, ti, 1)
            carry[ti, ri] = -1
            if P:
                newly = ~frozen & (delivered >= P)
                finish[newly] = now + dt
                if cfg.stop_when_done and newly.any():
                    close((cf >= 0) & newly[:, None], now + dt)
                    frozen |= newly
        if P:
            reach = (r + 0.1) ** 2
            pick = task & see & ((tpx - x) ** 2 + (tpy - y) ** 2 <= reach)
            if pick.any():
                ti, ri = np.nonzero(pick)
                pk = pj[ti, ri]
                _, first = np.unique(ti * P + pk, return_index=True)
                carry[ti[first], ri[first]] = pk[first]
                pstate[ti[first], pk[first]] = 1

            # moving pucks wander, bounce off walls, stay out of the goal
            mv = (pstate == 0) & pmoving[None, :]
            if cfg.puck_speed > 0 and mv.any():
                phead = phead + rng.normal(0.0, puck_sd, size=(T, P))
                qx = px + cfg.puck_speed * dt * np.cos(phead)
                qy = py + cfg.puck_speed * dt * np.sin(phead)
                inside = (
                    (qx < 0.1)
                    | (qx > W - 0.1)
                    | (qy < 0.1)
                    | (qy > H - 0.1)
                    | ((qx - gx) ** 2 + (qy - gy) ** 2 < (cfg.goal_radius + 0.3) ** 2)
                )
                ok = mv & ~inside
                px = np.where(ok, qx, px)
                py = np.where(ok, qy, py)
                phead = np.where(mv & inside, phead + np.pi, phead)

        if trace_every is not None and k % trace_every == 0:
            trace.append(np.stack([x, y], axis=-1))
        if (k + 1) % rec_every == 0 and (k + 1) // rec_every <= n_samples:
            curve[:, (k + 1) // rec_every - 1] = delivered
        if progress is not None and (k + 1) % prog_every == 0 and k + 1 < n_ticks:
            progress((k + 1) / n_ticks)
        if frozen.all() and trace_every is None:
            curve[:, (k + 1) // rec_every :] = delivered[:, None]
            break

    horizon = n_ticks * dt
    close(cf >= 0, horizon)

    cols = {}
    for key, parts in ev.items():
        cols[key] = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)
    # chronological order within each (trial, robot)
    order = np.lexsort((cols["start"], cols["robot"], cols["trial"]))
    cols = {k: np.asarray(a)[order] for k, a in cols.items()}
    cols["method_index"] = cols["method"].astype(np.int64)
    labels = np.array(cfg.methods + ("",), dtype=object)
    cols["method"] = labels[cols["method"].astype(np.int64)].astype(str)
    om = cols["opponent_method"].astype(np.int64)
    cols["opponent_method"] = labels[np.where(om < 0, M, om)].astype(str)
    for key in ("start", "resolved", "cost", "true_cost", "distance"):
        cols[key] = np.asarray(cols[key], dtype=float)
    for key in ("trial", "robot", "opponent", "motion_ticks", "density"):
        cols[key] = np.asarray(cols[key], dtype=np.int64)
    trial_h = np.full(T, horizon)
    if cfg.stop_when_done:
        trial_h = np.where(np.isnan(finish), trial_h, np.round(finish, 9))
    cols["horizon"] = trial_h[cols["trial"]]
    cols["group_size"] = np.full(len(cols["trial"]), N, dtype=np.int64)
    cols["start"] = np.round(cols["start"], 9)
    cols["resolved"] = np.round(cols["resolved"], 9)

    if progress is not None:
        progress(1.0)
    return ForagingResult(
        config=cfg,
        selector=sel.name,
        seed=seed,
        delivered=delivered,
        in_play=np.sum(pstate != 2, axis=1),
        times=np.arange(1, n_samples + 1) * rec_every * dt,
        delivered_curve=curve,
        fuel=fuel,
        fuel_reported=fuel_rep,
        task_fuel=task_fuel,
        death_time=death,
        columns=cols,
        trace=np.stack(trace, axis=1) if trace else None,
        q=state.Q.reshape(T, N, M).copy() if hasattr(state, "Q") else None,
        finish_time=finish,
    )


def _set_q(state, q_init, T: int, N: int, M: int) -> None:
    """Install initial Q tables into a selector state (EI) after checking their shape."""
    if not hasattr(state, "Q"):
        raise LctInputError("q_init is only for a learning selector with Q tables (ei)")
    try:
        q = np.array(q_init, dtype=float)
    except (TypeError, ValueError):
        raise LctInputError("q_init must be an array of numbers") from None
    if q.shape == (N, M) or q.shape == (1, N, M):
        q = np.broadcast_to(q.reshape(N, M), (T, N, M))
    if q.shape != (T, N, M):
        raise LctInputError(
            f"q_init must have shape (robots, methods) = ({N}, {M}) or "
            f"(trials, robots, methods) = ({T}, {N}, {M}), got {q.shape}"
        )
    if not np.all(np.isfinite(q)):
        raise LctInputError("q_init must be finite")
    state.Q[...] = q.reshape(T * N, M)


def train_acim(
    config: ForagingConfig,
    *,
    group_sizes=(3, 5, 15, 25, 35, 45),
    trials: int = 4,
    minutes: float | None = None,
    n_bins: int = 12,
    seed=None,
    progress: Callable[[float], None] | None = None,
) -> AcimTable:
    """Estimate ACIM's table off-line: mean active time and fuel per method and density.

    Runs RND-selection trials at each group size (so every method is tried at every
    density) with ``config``'s world, methods and fuel settings but unlimited fuel, and
    averages, per method and per local-density bin (other robots within
    ``config.density_radius`` at the conflict's start), the active interval and the
    *reported* fuel of the resolved conflicts (those cut off by the horizon are left out).

    Parameters
    ----------
    config : ForagingConfig
        World and methods; ``n_robots`` and ``fuel_limit`` are overridden.
    group_sizes : sequence of int
        Group sizes to train on.
    trials : int
        Trials per group size.
    minutes : float, optional
        Length of a training trial (default ``config.minutes``).
    n_bins : int
        Density bins ``0, 1, ..., n_bins - 1`` (the last collects the rest).
    seed : int, Generator or None
        Seeds the training runs.

    Returns
    -------
    AcimTable

    References
    ----------
    Rosenfeld et al. 2008 (ACIM, CCC estimated off-line against robot density);
    thesis §4.2 (the ACIM t:1,f:0 and t:.7,f:.3 baselines).
    """
    from dataclasses import replace

    n_bins = _int("n_bins", n_bins, 1, 1000)
    rng = np.random.default_rng(seed)
    M = len(config.methods)
    tsum = np.zeros((M, n_bins))
    fsum = np.zeros((M, n_bins))
    cnt = np.zeros((M, n_bins))
    sizes = [int(g) for g in group_sizes]
    if not sizes:
        raise LctInputError("train_acim needs at least one group size")
    for i, g in enumerate(sizes):
        cfg = replace(
            config,
            n_robots=g,
            fuel_limit=math.inf,
            methods=config.methods,
            minutes=config.minutes if minutes is None else minutes,
        )
        inner = None
        if progress is not None:

            def inner(f, i=i):
                progress((i + f) / len(sizes))

        res = simulate(cfg, RandomSelector(), trials=trials, seed=rng, progress=inner)
        c = res.columns
        keep = c["resolved"] < c["horizon"]
        m = c["method_index"][keep]
        b = np.minimum(c["density"][keep], n_bins - 1)
        np.add.at(tsum, (m, b), (c["resolved"] - c["start"])[keep])
        np.add.at(fsum, (m, b), c["cost"][keep])
        np.add.at(cnt, (m, b), 1)
    if np.any(cnt.sum(axis=1) == 0):
        missing = [config.methods[j] for j in np.nonzero(cnt.sum(axis=1) == 0)[0]]
        raise LctInputError(
            f"ACIM training produced no conflicts for {', '.join(missing)}; "
            "use more robots, trials or minutes"
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        tm = tsum / cnt
        fm = fsum / cnt
    # empty bins take the nearest bin with data of the same method
    bins = np.arange(n_bins)
    for j in range(M):
        have = np.nonzero(cnt[j] > 0)[0]
        near = have[np.argmin(np.abs(bins[:, None] - have[None, :]), axis=1)]
        tm[j] = tm[j, near]
        fm[j] = fm[j, near]
    return AcimTable(
        methods=tuple(config.methods),
        time=tm,
        fuel=fm,
        count=cnt,
        meta={"group_sizes": sizes, "trials": trials, "density_radius": config.density_radius},
    )


def aibo_preliminary_q(
    config: ForagingConfig | None = None,
    *,
    minutes: float = 15.0,
    selector=None,
    seed=None,
) -> np.ndarray:
    """Q tables learned in a preliminary EI run of the AIBO setting (thesis §4.3).

    The thesis's robots could not learn within one 10-minute trial, so EI learned for about
    15 minutes first and every trial started from those Q values.  Here the preliminary run
    is a chain of trials of ``config`` (default :meth:`ForagingConfig.aibo`) whose lengths
    add up to ``minutes``: each starts with fresh pucks (the cans put back) and the Q tables
    the previous one ended with; a trial stops early when all pucks are in.

    Parameters
    ----------
    config : ForagingConfig, optional
        The world (default the AIBO preset).
    minutes : float
        Total simulated learning time (default 15).
    selector : EISelector, optional
        The learner (default ``EISelector()``, thesis parameters).
    seed : int, Generator or None

    Returns
    -------
    ndarray, shape (robots, methods)
        Final Q tables (learned -EI per method per robot), for ``simulate(q_init=...)``.

    References
    ----------
    Thesis §4.3 (preliminary learning of about 15 minutes; its Q values start each trial).
    """
    from dataclasses import replace

    cfg = ForagingConfig.aibo() if config is None else config
    sel = EISelector() if selector is None else _make_selector(selector)
    left = _num("minutes", minutes, lo=0, lo_open=True, hi=10000) * 60.0
    rng = np.random.default_rng(seed)
    q = None
    while left > 0.5 * cfg.dt:
        c = replace(cfg, minutes=min(cfg.minutes, left / 60.0))
        res = simulate(c, sel, trials=1, seed=rng, q_init=q)
        if res.q is None:
            raise LctInputError(f"selector {res.selector!r} has no Q tables to learn")
        q = res.q[0]
        left -= float(res.trial_time[0])
    return q


def aibo_experiment(
    config: ForagingConfig | None = None,
    *,
    trials: int = 10,
    prelim_minutes: float = 15.0,
    seed: int = 0,
) -> dict:
    """The AIBO experiment of thesis §4.3: EI (from preliminary Q), noise and repel.

    EI first learns for ``prelim_minutes`` (:func:`aibo_preliminary_q`); then ``trials``
    trials each of EI (every trial starting from those Q values), fixed noise and fixed
    repel.  Seeds derive from ``seed`` and the method, so each method's trials are the same
    whatever else is run.

    Parameters
    ----------
    config : ForagingConfig, optional
        Default :meth:`ForagingConfig.aibo`; its methods must include ``noise`` and
        ``repel`` (the fixed baselines).
    trials : int
        Trials per method (the thesis kept 10 EI, 8 noise and 9 repel trials).
    prelim_minutes : float
        Length of the preliminary learning run.
    seed : int

    Returns
    -------
    dict
        ``q_init`` (robots x methods), ``methods``, and per selector (``"ei"``, ``"noise"``,
        ``"repel"``) a dict with arrays ``delivered``, ``minutes`` (trial length: until the
        last puck or the time limit), ``pucks_per_minute``, ``conflicts`` (per trial) and,
        for EI, ``q`` (trials x robots x methods: final learned -EI).

    References
    ----------
    Thesis §4.3, Figures 4.14 (pucks per minute), 4.15 (conflicts), 4.16 (learned -EI).
    """
    cfg = ForagingConfig.aibo() if config is None else config
    for m in ("noise", "repel"):
        if m not in cfg.methods:
            raise LctInputError(f"the AIBO experiment needs method {m!r} among the methods")
    q0 = aibo_preliminary_q(
        cfg, minutes=prelim_minutes, seed=np.random.SeedSequence([int(seed), 0])
    )
    out = {"q_init": q0, "methods": cfg.methods}
    for i, sel in enumerate(("ei", "noise", "repel")):
        res = simulate(
            cfg,
            sel,
            trials=trials,
            seed=np.random.SeedSequence([int(seed), 1 + i]),
            q_init=q0 if sel == "ei" else None,
        )
        minutes = res.trial_time / 60.0
        out[sel] = {
            "delivered": res.delivered,
            "minutes": minutes,
            "pucks_per_minute": res.delivered / minutes,
            "conflicts": np.bincount(res.columns["trial"], minlength=trials),
            "q": res.q,
        }
    return out


def _summary(res: ForagingResult) -> dict:
    """Small, picklable per-cell summary of a batch (for sweeps and figures)."""
    c = res.columns
    # pucks delivered by half the trial (thesis Figs 4.6/4.7 read runs at 10 of 20 min)
    half = max(int(np.searchsorted(res.times, res.times[-1] / 2, side="right")) - 1, 0)
    return {
        "delivered": res.delivered.tolist(),
        "delivered_half": res.delivered_curve[:, half].tolist(),
        "dead": res.dead.tolist(),
        "conflicts": np.bincount(c["trial"], minlength=res.trials).tolist(),
        "trial_time": res.trial_time.tolist(),
        "method_use": {
            m: float(np.mean(c["method"] == m)) if len(c["method"]) else 0.0
            for m in res.config.methods
        },
        "q_mean": None if res.q is None else res.q.mean(axis=0).tolist(),
    }


def _sweep_cell(job):
    cfg, selector, trials, seed = job
    from time import perf_counter

    t0 = perf_counter()
    out = _summary(simulate(cfg, selector, trials=trials, seed=seed))
    out["wall"] = perf_counter() - t0
    return out


def group_sweep(
    config: ForagingConfig,
    selectors,
    sizes,
    *,
    trials: int,
    seed: int = 0,
    workers: int = 1,
    on_result: Callable[[int, str, dict], None] | None = None,
    table: AcimTable | None = None,
) -> dict:
    """Run every (group size, selector) cell of a pucks-vs-group-size figure.

    Each cell is a batch of ``trials`` trials of ``config`` with ``n_robots`` set to the
    size, seeded by ``SeedSequence([seed, selector position, size])``, so the result
    does not depend on ``workers`` or on the order the cells finish in.

    Parameters
    ----------
    config : ForagingConfig
        The world and methods (``n_robots`` is overridden).
    selectors : sequence of str
        Selector names (see :func:`parse_selector`; ``acim`` selectors need ``table``).
    sizes : sequence of int
        Group sizes.
    trials : int
        Trials per cell.
    seed : int
    workers : int
        Worker processes (1 = in this process).
    on_result : callable, optional
        Called as ``on_result(size, selector, summary)`` as each cell finishes.
    table : AcimTable, optional
        The off-line table of the ``acim`` selectors (:func:`train_acim`).

    Returns
    -------
    dict
        ``{(size, selector): summary}`` with lists ``delivered``, ``delivered_half`` (by half
        the trial length), ``dead``, ``conflicts`` and
        ``trial_time`` (one value per trial), ``method_use`` (fraction of conflicts per
        method), ``q_mean`` (mean final Q per robot and method, or None) and ``wall`` (s).

    References
    ----------
    Thesis §4.2 and §6.1 (Figures 4.1, 6.1 and 6.2: pucks against group size).
    """
    from dataclasses import replace

    sels = [str(x) for x in selectors]
    parsed = [parse_selector(sel, table) for sel in sels]  # fails early on a bad name
    _int("trials", trials, 1, 100000)
    jobs, keys = [], []
    for i, sel in enumerate(sels):
        for n in sizes:
            n = _int("group size", n, 1, 50)
            cfg = replace(config, n_robots=n)
            jobs.append((cfg, parsed[i], trials, np.random.SeedSequence([int(seed), i, n])))
            keys.append((n, sel))
    # big groups first keeps the workers busy to the end
    order = sorted(range(len(jobs)), key=lambda j: -keys[j][0])
    out = {}
    if workers <= 1:
        for j in order:
            out[keys[j]] = _sweep_cell(jobs[j])
            if on_result is not None:
                on_result(*keys[j], out[keys[j]])
        return out
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = {pool.submit(_sweep_cell, jobs[j]): keys[j] for j in order}
        for f in as_completed(futs):
            out[futs[f]] = f.result()
            if on_result is not None:
                on_result(*futs[f], out[futs[f]])
    return out


def default_demo_events(seed=0):
    """A small, informative foraging event log for ``lctgames demo``.

    Ten robots with noise, aggression and repel, chosen at random at every conflict
    (RND, so every joint cell of the 3 x 3 game gets data), four trials of five simulated
    minutes in a 7 m x 7 m arena (crowded enough for a few thousand conflicts).  Runs in a
    few seconds.

    Parameters
    ----------
    seed : int, Generator or None

    Returns
    -------
    lctgames.events.EventLog
    """
    cfg = ForagingConfig(
        n_robots=10, methods=("noise", "aggression", "repel"), minutes=5.0, arena=(7.0, 7.0)
    )
    return simulate(cfg, RandomSelector(), trials=4, seed=seed).event_log()
