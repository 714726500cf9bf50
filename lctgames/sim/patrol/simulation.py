"""Multi-robot grid-world patrol with Q-learning (Hernández et al. 2012), and EI when
patrollers meet.

Hernández et al. (2012) adapt Ms. Pac-Man to infrastructure security: robots patrol a grid world of
corridors, junctions, T-junctions and L-turns, "eating" the dots on the cells, each
learning its route with Q-learning; a team divides the map through a pheromone-like
sharing of the states explored, without negotiating.  This module adds what the seed
leaves out and lctgames is about: two patrollers meeting in a corridor are in a spatial
conflict, resolved with a coordination method (wait, back off, swap) chosen by EI
learning (thesis Algorithm 1), and logged as conflict events.

World (:mod:`lctgames.sim.patrol.world`)
    An ASCII map (built-in ``A`` and ``B`` or a user's); dots of fixed value 1 (``.``)
    and of variable value (``o``: drawn uniformly from ``variable_values`` at every
    episode); one home dock ``H`` per agent.  An **episode ends when all dots are
    eaten**; the dots then come back and the next episode starts where the agents are
    (the patrol is continuous).  ``max_episode_steps`` caps an episode (then it counts as
    incomplete).

Agents
    Each step every agent makes one move ``N, W, S, E``; moves are simultaneous and
    resolved as in the maze (:mod:`lctgames.sim.maze.engine`: of several claims on a cell a random
    one wins; chains advance; head-on swaps are refused), so agents never share a cell.
    Agent ``k`` starts on the ``k``-th dock.  An agent **patrols** (Q-learning below),
    goes **home** when its battery (``battery`` moves; unlimited when None) is down to its
    distance home plus ``reserve``, along a shortest path, and **charges** there for
    ``charge_steps`` steps before patrolling again (paper §2: "each agent switches its
    internal task between Patrol and Homing considering battery life value").  An agent
    whose battery runs out away from home is stranded for the rest of the trial (a
    trial whose agents are all stranded ends there).

Learning (:mod:`lctgames.sim.patrol.learning`)
    The state is the cell *and the orientation in which the agent entered it*; ``Q`` has
    one entry per (cell, orientation, action).  A patrolling agent takes the action of
    highest Q among the open sides (random among ties; ε-greedy with ``epsilon`` > 0, the
    seed has none), and after its move updates ``Q(s, a)`` with ``α = 1/N(s, a)`` and
    ``γ = gamma`` (seed: 0.1) towards ``r + γ max Q(s')`` (``max Q(s') = 0`` on the step
    that ends the episode).  Initial values: ``multiplier * (3, 2, 1, 2)`` for
    ``N, W, S, E`` (north first, then west or east, south last; the paper's multipliers
    are 1, 10, 100, 1000 and it chose 100).  The reward is ``dot(s) + incrementalDots +
    λ``: the dot's value on entering a cell whose dot the agent does not know to be
    eaten, the ``incremental`` bonus (:func:`~lctgames.sim.patrol.learning.shaped_reward`;
    default ``streak``: the dots eaten on the consecutive steps just before), and ``λ`` =
    dots eaten / states explored.  Moves made while homing, charging or coordinating are
    not learned from (they are not the patrol policy's choices) but do eat dots.

Sharing (``share``)
    "Each time step they inform others the state explored" (paper §2): with ``share=True``
    (default) the team has one explored set — the (cell, orientation) states entered and
    the dots eaten — so a dot eaten by one agent is gone for all and ``λ`` counts the
    team's dots and states; with ``share=False`` each agent knows only what it explored
    itself: it is rewarded for dots other agents ate already, and ``λ`` is its own.  Either
    way the episode ends when the team has eaten every dot.

Conflicts and coordination (methods: :func:`~lctgames.sim.patrol.world.parse_patrol_method`)
    An agent whose move (patrolling or homing) is refused is in conflict with the agent
    that blocked it; its state is the maze's ``<place>/<relation>`` (corridor or open
    cell x head-on, cross or queue; :data:`lctgames.sim.maze.engine.STATE_LABELS`) and its
    selector picks a method, which runs from the next step:

    ``wait:k``     stay until the blocked cell is free, at most ``k`` steps;
    ``back:k``     back off: ``k`` moves, each to a neighbour farther from the opponent's
                   cell (free ones preferred; the maze's ``back`` with the opponent in
                   place of the goal);
    ``swap:k``     squeeze past: when the opponent is also swapping, adjacent and blocked
                   by this agent, the two exchange cells (cost 2 each: the step aside and
                   the step past); else stay, at most ``k`` steps;
    ``aside:k``, ``random:k``   the maze's methods.

    A wait or swap ends early when the blocked cell is free.  The conflict's **cost** is
    the cells moved while coordinating (plus 1 for a swap's step aside); EI is
    ``(I^a + w C) / (I^a + I^p)``.  Conflicts become event-log rows
    (:meth:`PatrolResult.event_log`) that feed ``build``, ``equilibria`` and ``check``.

Metrics (:class:`PatrolResult`)
    steps to eat all dots per episode; coverage over time (fraction of the dots eaten in
    the current episode, per step); idleness of the dot cells, average and worst (the
    standard patrolling measure: instantaneous idleness of a cell is the time since an
    agent last stood on it; Chevaleyre 2004); division of labour per episode: the mean
    Jaccard overlap of the agents' visited cells and the share of visited cells only one
    agent visited.

Where the seed is silent (choices of this package)
    * "incrementalDots" (never defined): by default the dots the agent ate on the
      consecutive steps just before (``incremental="streak"``; ``"episode"`` and ``"none"``
      are the other readings);
    * "explored states": the (cell, orientation) states entered in the current episode
      (the cells the agents stand on when it begins included); λ counts dots, not their
      values;
    * the magnitudes of the initial values (the paper gives the order only);
    * all four actions are open wherever there is no wall, going back included (the paper:
      "it has four possible actions to select"); a refused move (a conflict) is not a
      learning step;
    * episodes follow each other without moving the agents back (the patrol goes on);
    * the paper's "first 100 steps of the algorithm in state 34" (its Figures 2-4) are the
      first 100 learning steps taken from that state (:mod:`lctgames.experiments.patrol`).

Vectorised over all agents of all trials; trials run their episodes side by side (each
at its own episode), so one call simulates ``trials x episodes`` episodes.  Randomness:
one Generator per call; per step one array of uniforms ``(4, agents)`` (ties and grid
moves, claim priority, ε test, ε action) plus the selector's and the variable dots'
draws.  Same inputs and seed, same result.

References
----------
Hernández et al. (2012) (§2 problem, §3 Q-learning, §4 initial values, γ, reward and α;
Figures 2-4 on Maps A and B; the team of four).  The maps here are new designs in the spirit of the
paper's Maps A and B (Figure 1 is not legible in the source): in ``A`` state 13 is a
T-junction whose west branch is a one-cell stub and whose east branch runs 22 cells to
the next junction; in ``B`` state 34 is a T-junction with 4 cells to the next junction
west and east, as the paper describes them.  Thesis Algorithm 1 (EI learning); Chevaleyre
2004 (idleness).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import check_positive, check_unit, concrete_seed, generator
from lctgames.errors import LctInputError
from lctgames.sim.contract import (
    ChoiceSpace,
    SimulatorInfo,
    check_trials,
    flat_q_init,
    register_simulator,
)
from lctgames.sim.maze.world import N_STATES, STATE_LABELS, conflict_event_log
from lctgames.sim.patrol.engine import patrol_loop
from lctgames.sim.patrol.learning import INCREMENTAL
from lctgames.sim.patrol.world import (
    DEFAULT_METHODS,
    MAPS,
    PatrolMap,
    PatrolMethod,
    load_patrol_map,
    method_key,
    parse_patrol_methods,
)
from lctgames.sim.selectors import as_selector

__all__ = [
    "MAPS",
    "DEFAULT_METHODS",
    "STATE_LABELS",
    "FIGURE_STATES",
    "SIMULATOR",
    "PatrolConfig",
    "PatrolResult",
    "choice_space",
    "simulate_patrol",
    "run_patrol",
]

#: The T-junctions of the paper's Figures 2-4 on the built-in maps: ``(cell, orientation)``
#: with the cell as a 0-based free-cell index (the paper's state 13 of A, 34 of B) and the
#: orientation ``E`` ("when each state is reached with east orientation").
FIGURE_STATES = {"A": (12, 3), "B": (33, 3)}


@dataclass(frozen=True, init=False)
class PatrolConfig:
    """One patrol world and the patrollers' Q-learning (the conflict selector is apart).

    Parameters
    ----------
    map : str or PatrolMap
        ``"A"``, ``"B"``, map text, or a parsed map.
    n_agents : int
        1 .. number of home docks of the map.
    episodes : int
        Episodes per trial (each ends when all dots are eaten).
    methods : str or sequence
        Coordination methods (default :data:`DEFAULT_METHODS`: wait:4, back:4, swap:3).
    multiplier : float > 0
        Scale of the initial Q values (seed: 1, 10, 100, 1000; it chose 100).
    gamma : float in [0, 1]
        Discount of the patrol Q-learning (seed: 0.1).
    epsilon : float in [0, 1]
        ε-greedy exploration (seed: none, 0).
    incremental : {"streak", "episode", "none"}
        Reading of the paper's "incrementalDots" (see
        :func:`~lctgames.sim.patrol.learning.shaped_reward`).
    share : bool
        The agents share what they explored (a team-wide explored set and dot map).
    battery : int or None
        Moves on a full battery (None: unlimited, no homing).
    reserve : int >= 0
        Go home when the battery is down to the distance home plus this.
    charge_steps : int >= 1
        Steps on the dock from empty to full.
    variable_values : (int, int)
        Range (inclusive) of the value of a variable dot, drawn per dot and episode.
    max_episode_steps : int or None
        Cap on an episode's steps (default 100 x the number of free cells).
    """

    # The fields hold the checked values (the parsed map and methods, ints, a step cap);
    # __init__ takes what the parameters above allow, so it is written out.
    map: PatrolMap
    n_agents: int
    episodes: int
    methods: tuple[PatrolMethod, ...]
    multiplier: float
    gamma: float
    epsilon: float
    incremental: str
    share: bool
    battery: int | None
    reserve: int
    charge_steps: int
    variable_values: tuple[int, int]
    max_episode_steps: int

    def __init__(
        self,
        map: str | PatrolMap = "A",
        n_agents: int = 1,
        episodes: int = 10,
        methods: str | Iterable[str | PatrolMethod] = DEFAULT_METHODS,
        multiplier: float = 100.0,
        gamma: float = 0.1,
        epsilon: float = 0.0,
        incremental: str = "streak",
        share: bool = True,
        battery: int | None = None,
        reserve: int = 20,
        charge_steps: int = 10,
        variable_values: tuple[int, int] = (2, 5),
        max_episode_steps: int | None = None,
    ) -> None:
        pm = map if isinstance(map, PatrolMap) else load_patrol_map(map)
        set_ = object.__setattr__  # frozen
        set_(self, "map", pm)
        set_(self, "methods", parse_patrol_methods(methods))
        n = _int(n_agents, "n_agents", 1)
        if n > pm.homes.size:
            raise LctInputError(
                f"n_agents must be in 1..{pm.homes.size} (map {pm.name!r} has "
                f"{pm.homes.size} home docks 'H', one per agent), got {n}"
            )
        set_(self, "n_agents", n)
        set_(self, "episodes", _int(episodes, "episodes", 1))
        set_(self, "multiplier", check_positive("multiplier", multiplier))
        set_(self, "gamma", check_unit("gamma", gamma))
        set_(self, "epsilon", check_unit("epsilon", epsilon))
        if incremental not in INCREMENTAL:
            raise LctInputError(
                f"incremental must be one of {', '.join(INCREMENTAL)}, got {incremental!r}"
            )
        set_(self, "incremental", incremental)
        set_(self, "share", bool(share))
        set_(self, "battery", None if battery is None else _int(battery, "battery", 1))
        set_(self, "reserve", _int(reserve, "reserve", 0))
        set_(self, "charge_steps", _int(charge_steps, "charge_steps", 1))
        try:
            lo, hi = (int(v) for v in variable_values)
        except (TypeError, ValueError):
            raise LctInputError(
                f"variable_values must be two integers (low, high), got {variable_values!r}"
            ) from None
        if not 1 <= lo <= hi:
            raise LctInputError(f"variable_values must satisfy 1 <= low <= high, got {lo}, {hi}")
        set_(self, "variable_values", (lo, hi))
        cap = 100 * pm.n_free if max_episode_steps is None else max_episode_steps
        set_(self, "max_episode_steps", _int(cap, "max_episode_steps", 1))

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(m.label for m in self.methods)


def _int(value: object, name: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise LctInputError(f"{name} must be an integer, got {value!r}")
    if value < low:
        raise LctInputError(f"{name} must be >= {low}, got {value}")
    return int(value)


@dataclass(frozen=True)
class PatrolResult:
    """Outcome of a batch of patrol trials.

    Attributes
    ----------
    config : PatrolConfig
    selector : str
        Label of the conflict selector.
    episode_steps : ndarray of int, shape (trials, episodes)
        Steps each episode took (to eat all dots, or the cap); 0 for episodes never
        begun because every agent of the trial was stranded.
    complete : ndarray of bool, shape (trials, episodes)
        Whether the episode ate all dots (False: stopped at ``max_episode_steps``).
    episode_start : ndarray of int, shape (trials, episodes)
        Step at which each episode began.
    steps : ndarray of int, shape (trials,)
        Steps each trial ran (the horizon of its event log).
    coverage : ndarray of float32, shape (trials, steps)
        Fraction of the dots eaten in the current episode after each step (1 on the step
        an episode ends; NaN once the trial has ended).
    idleness_mean, idleness_worst : ndarray, shape (trials,)
        Average and worst idleness of the dot cells over the trial.
    overlap, exclusive : ndarray, shape (trials, episodes)
        Division of labour per episode (:func:`~lctgames.sim.patrol.engine.division_of_labour`).
    visits : ndarray of int, shape (trials, agents, cells)
        Times each agent entered each cell.
    conflicts : ndarray, shape (trials,)
    method_counts : ndarray, shape (trials, methods)
    state_counts : ndarray, shape (trials, states)
    homing_trips, stranded : ndarray, shape (trials,)
        Trips home to recharge; agents whose battery ran out away from home.
    patrol_q, visits_count : ndarray, shape (trials, agents, cells, 4, 4)
        Final patrol Q tables and ``N(s, a)`` counts (``[cell, orientation, action]``).
    q : ndarray or None
        Final Q values of the conflict selector, shape (trials, agents, S, methods).
    trace : dict or None
        With ``trace_steps``: per step of the first ones, ``reward`` and ``discounted``
        (``γ max Q(s')``) of each agent's learning step (NaN where it made none) and
        ``position``, shape (trials, agents, steps), and with ``watch`` the Q values
        ``q`` of the watched cell, shape (trials, agents, steps, orientation, action).
        With ``watch``: ``visits``, one row per learning step taken *from* the watched
        cell (the paper's "steps in state 34"): columns ``step``, ``trial``, ``agent``,
        ``orientation``, ``action``, ``reward``, ``discounted`` and ``q`` (the four Q
        values of that state after the update, shape (rows, 4)), in time order.
    events : dict or None
        Raw event columns (:meth:`event_log`).
    seed : object
    """

    config: PatrolConfig
    selector: str
    episode_steps: np.ndarray
    complete: np.ndarray
    episode_start: np.ndarray
    steps: np.ndarray
    coverage: np.ndarray
    idleness_mean: np.ndarray
    idleness_worst: np.ndarray
    overlap: np.ndarray
    exclusive: np.ndarray
    visits: np.ndarray
    conflicts: np.ndarray
    method_counts: np.ndarray
    state_counts: np.ndarray
    homing_trips: np.ndarray
    stranded: np.ndarray
    patrol_q: np.ndarray
    visits_count: np.ndarray
    q: np.ndarray | None
    trace: dict | None
    events: dict | None
    seed: object = None

    @property
    def trials(self) -> int:
        return len(self.steps)

    def coverage_curves(self, episode: int) -> np.ndarray:
        """Coverage against the step within ``episode``, shape (trials, longest episode);
        after an episode ends its curve stays at its final coverage."""
        e = int(episode)
        if not 0 <= e < self.config.episodes:
            raise LctInputError(f"episode must be in 0..{self.config.episodes - 1}, got {e}")
        L = int(self.episode_steps[:, e].max())
        out = np.empty((self.trials, L))
        for b in range(self.trials):
            s, n = int(self.episode_start[b, e]), int(self.episode_steps[b, e])
            out[b, :n] = self.coverage[b, s : s + n]
            out[b, n:] = out[b, n - 1]
        return out

    def territories(self) -> np.ndarray:
        """The agent that entered each cell most often in each trial, shape (trials,
        cells) (-1 for cells nobody entered)."""
        best = self.visits.argmax(axis=1)
        return np.where(self.visits.sum(axis=1) > 0, best, -1)

    def summary(self) -> dict:
        """JSON-ready summary: per-trial metrics (lists) and their means.

        ``episode_steps`` is a list per trial; ``steps_mean`` the mean over trials per
        episode; ``overlap`` and ``exclusive`` are each trial's mean over its episodes.
        """
        cfg = self.config
        steps = self.episode_steps.astype(float)
        with np.errstate(invalid="ignore"):
            ov = _nanmean_rows(self.overlap)
            ex = _nanmean_rows(self.exclusive)
        total = max(int(self.method_counts.sum()), 1)
        return {
            "simulator": "patrol",
            "selector": self.selector,
            "methods": list(cfg.labels),
            "agents": cfg.n_agents,
            "trials": self.trials,
            "seed": self.seed,
            "map": cfg.map.name,
            "episodes": cfg.episodes,
            "multiplier": cfg.multiplier,
            "gamma": cfg.gamma,
            "incremental": cfg.incremental,
            "share": cfg.share,
            "battery": cfg.battery,
            "episode_steps": self.episode_steps.tolist(),
            "complete": self.complete.tolist(),
            "steps_mean": steps.mean(axis=0).tolist(),
            "first_episode_steps_mean": float(steps[:, 0].mean()),
            "last_episode_steps_mean": float(steps[:, -1].mean()),
            "complete_share": float(self.complete.mean()),
            "idleness_mean": self.idleness_mean.tolist(),
            "idleness_worst": self.idleness_worst.tolist(),
            "idleness_mean_mean": float(self.idleness_mean.mean()),
            "idleness_worst_mean": float(self.idleness_worst.mean()),
            "overlap": ov.tolist(),
            "exclusive": ex.tolist(),
            "overlap_mean": _nanmean(ov),
            "exclusive_mean": _nanmean(ex),
            "conflicts": self.conflicts.tolist(),
            "conflicts_mean": float(self.conflicts.mean()),
            "method_share": dict(
                zip(cfg.labels, (self.method_counts.sum(0) / total).tolist(), strict=True)
            ),
            "homing_trips": self.homing_trips.tolist(),
            "stranded": self.stranded.tolist(),
        }

    def event_log(self, trial_offset: int = 0):
        """The recorded conflicts as an :class:`lctgames.events.EventLog`.

        One row per conflict: trial (plus ``trial_offset``), robot (agent index), start
        and resolved step, method label, cost (cells moved while coordinating, +1 for a
        swap), opponent (the blocking agent), opponent_method (its method if it was
        coordinating, else ""), horizon (the trial's steps), state
        (:data:`STATE_LABELS`) and group size.  Conflicts still open when a trial ended
        are truncated there.

        Raises
        ------
        LctInputError
            If the result was run without ``record_events=True``.
        """
        if self.events is None:
            raise LctInputError("this patrol result has no events: run with record_events=True")
        cfg = self.config
        return conflict_event_log(
            self.events, cfg.n_agents, cfg.labels, self.steps, f"patrol:{cfg.map.name}",
            trial_offset,
        )  # fmt: skip


def _nanmean_rows(x: np.ndarray) -> np.ndarray:
    ok = np.isfinite(x)
    n = ok.sum(axis=1)
    s = np.where(ok, x, 0.0).sum(axis=1)
    return np.divide(s, n, out=np.full(x.shape[0], np.nan), where=n > 0)


def _nanmean(x: np.ndarray):
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else None


def choice_space(config: PatrolConfig) -> ChoiceSpace:
    """The conflict selectors' view of a patrol: its methods and the maze's six conflict
    states (:data:`STATE_LABELS`)."""
    return ChoiceSpace(config.labels, N_STATES, method_key)


def simulate_patrol(
    config: PatrolConfig,
    selector="ei",
    *,
    trials: int = 1,
    seed=None,
    progress: ProgressCallback | None = None,
    q_init: np.ndarray | None = None,
    record_events: bool = False,
    trace_steps: int = 0,
    watch: int | None = None,
    observer: Callable[[int, dict], None] | None = None,
) -> PatrolResult:
    """Run ``trials`` independent patrol trials at once (vectorised over trials and agents).

    Parameters
    ----------
    config : PatrolConfig
    selector : str or Selector
        How a conflict's coordination method is chosen: ``ei`` (EI learning, thesis
        Algorithm 1; ``ei:<w>`` with cost weight ``w``, default 1), ``msl1``, ``msl2``,
        ``rnd``, ``policy:<m0>;...;<m5>``, or a method name (see
        :func:`lctgames.sim.selectors.parse_selector` for the learner parameters).
    trials : int
    seed : int, Generator or None
    progress : callable, optional
        ``progress(done, total)`` in episodes over all trials.
    q_init : ndarray, shape (trials, agents, S, methods), optional
        Initial Q values of a learning conflict selector.
    record_events : bool
        Keep one row per conflict (:meth:`PatrolResult.event_log`).
    trace_steps : int
        Record rewards, ``γ max Q(s')`` and positions for the first steps
        (:attr:`PatrolResult.trace`).
    watch : int, optional
        A free cell (e.g. that of :data:`FIGURE_STATES`) whose learning steps are all
        recorded (``trace["visits"]``); with ``trace_steps`` also its Q values per step.
    observer : callable, optional
        Called after every step as ``observer(step, frame)``, ``frame`` a dict of
        read-only arrays: ``positions``, ``busy``, ``homing`` (trials, agents),
        ``dots_left`` (trials, cells), ``episode``, ``ended``, ``coverage`` (trials,); on
        the step an episode ends, before its dots come back.

    Returns
    -------
    PatrolResult

    References
    ----------
    Hernández et al. (2012) (the patrol task and its Q-learning); thesis Algorithm 1 (EI).
    """
    return run_patrol(
        config,
        selector,
        trials=trials,
        seed=seed,
        progress=progress,
        q_init=q_init,
        record_events=record_events,
        trace_steps=trace_steps,
        watch=watch,
        observer=observer,
    )


def run_patrol(
    config: PatrolConfig,
    selector,
    *,
    trials=1,
    seed=None,
    progress=None,
    q_init=None,
    record_events=False,
    trace_steps=0,
    watch=None,
    observer=None,
    **kernels,
) -> PatrolResult:
    """:func:`simulate_patrol` with the step kernels as keyword arguments (``choose_fn``,
    ``update_fn``, ``step_fn``, ``resolve_fn`` of
    :func:`~lctgames.sim.patrol.engine.patrol_loop`: by default the vectorised ones; the
    per-agent references of :mod:`lctgames.testing` must give the same result)."""
    if not isinstance(config, PatrolConfig):
        raise LctInputError(f"config must be a PatrolConfig, got {type(config).__name__}")
    B = check_trials(trials)
    budget.patrol(
        config.n_agents, B, config.episodes, config.max_episode_steps, record_events
    ).require()
    sel = as_selector(selector, "patrol", config.labels)
    trace_steps = _int(trace_steps, "trace_steps", 0)
    if watch is not None:
        if isinstance(watch, bool) or not isinstance(watch, (int, np.integer)):
            raise LctInputError(f"watch must be a free-cell index, got {watch!r}")
        if not 0 <= watch < config.map.n_free:
            raise LctInputError(f"watch must be in 0..{config.map.n_free - 1}, got {watch}")
        watch = int(watch)
    seed = concrete_seed(seed)  # what the result records (a Generator: one integer drawn)
    rng = generator(seed)
    A = B * config.n_agents
    state = sel.make_state(
        choice_space(config), A, rng, q_init=flat_q_init(q_init, A, len(config.methods))
    )
    out = patrol_loop(
        config,
        state,
        B,
        rng,
        progress=progress,
        record_events=record_events,
        trace_steps=trace_steps,
        watch=watch,
        observer=observer,
        **kernels,
    )
    return PatrolResult(config=config, selector=sel.label, seed=seed, **out)


#: The patrol simulator's registration (:mod:`lctgames.sim.contract`).
SIMULATOR = register_simulator(
    SimulatorInfo(
        name="patrol",
        description="Q-learning patrollers eating the dots of a grid world (Hernández et al. 2012)",
        selectors=("rnd", "ei", "msl1", "msl2", "policy", "fixed"),
        method_key=method_key,
        default_selector="ei",
        simulate=simulate_patrol,
        config=PatrolConfig,
        choice_space=choice_space,
        default_weight=1.0,
    )
)
