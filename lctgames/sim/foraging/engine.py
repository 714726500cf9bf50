"""The foraging tick loop: :func:`simulate` runs the phase kernels of one tick in order.

One tick (``dt`` seconds, all trials and robots at once):

1. :func:`~lctgames.sim.foraging.world.sense` — the task heading of every robot;
2. :func:`~lctgames.sim.foraging.world.neighbours` — pairwise distances, the robot ahead;
3. :func:`~lctgames.sim.foraging.conflicts.end_conflicts` — conflicts that end now;
4. :func:`~lctgames.sim.foraging.conflicts.start_conflicts` — conflicts that begin now
   (the selector chooses their methods);
5. :func:`~lctgames.sim.foraging.conflicts.steer` — methods override the task heading;
6. :func:`~lctgames.sim.foraging.world.move` — motion without overlap;
7. :func:`~lctgames.sim.foraging.fuel.charge` — fuel of this tick's motion, as the fuel
   model bills it (:func:`~lctgames.sim.foraging.fuel.motion_share`); robots whose tank
   ran empty stop;
8. :func:`~lctgames.sim.foraging.conflicts.advance` — timed method phases;
9. :func:`~lctgames.sim.foraging.world.handle_pucks` — drop, pick up, moving pucks.

The order of the random draws (wander turns, selector choices, noise angles, aggression
coin flips, puck turns) is fixed by this order, so a seed gives one result.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import Rule, concrete_seed, generator
from lctgames.errors import LctInputError
from lctgames.sim.contract import check_trials
from lctgames.sim.foraging.config import ForagingConfig, choice_space
from lctgames.sim.foraging.conflicts import (
    Conflicts,
    advance,
    end_conflicts,
    start_conflicts,
    steer,
)
from lctgames.sim.foraging.fuel import Tank, charge, motion_share
from lctgames.sim.foraging.result import ForagingResult
from lctgames.sim.foraging.world import Run, World, handle_pucks, move, neighbours, sense
from lctgames.sim.poses import PoseRecorder
from lctgames.sim.selectors import as_selector

__all__ = ["Engine", "simulate"]


def _q_init(q_init, T: int, N: int, M: int) -> np.ndarray:
    """Initial Q tables as ``(T * N, M)``: one table set for every trial, or one per trial."""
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
    return q.reshape(T * N, M)


def simulate(
    config: ForagingConfig,
    selector="rnd",
    *,
    trials: int = 1,
    seed=None,
    progress: ProgressCallback | None = None,
    q_init=None,
    trace_every: int | None = None,
    start=None,
    record_poses: bool = False,
) -> ForagingResult:
    """Run ``trials`` independent foraging trials at once.

    Parameters
    ----------
    config : ForagingConfig
        The world and its methods.
    selector : str or Selector
        ``"rnd"``, ``"ei"``, ``"ei:0.3"``, ``"acim:..."`` (with a table), a method label
        (fixed), or a selector from :mod:`lctgames.sim.selectors` (an
        :class:`~lctgames.sim.selectors.AcimSelector` carries its table).
    trials : int
        Independent trials simulated together (the batch dimension).
    seed : int, Generator or None
        Passed once to ``numpy.random.default_rng``.
    progress : callable, optional
        ``progress(done, total)`` in ticks, about a hundred times per run.
    q_init : array_like, shape (robots, methods) or (trials, robots, methods), optional
        Initial Q tables of the EI selector (e.g. ``result.q[0]`` of a preliminary run,
        thesis §4.3); default: uniform random (thesis Algorithm 1).
    trace_every : int, optional
        Keep robot positions every this many ticks (``ForagingResult.trace``), for
        checks and plots.
    start : (x, y, heading), optional
        Hand-built starting positions (m) and headings (rad) of the robots, each of shape
        (robots,) or (trials, robots), instead of random ones (the random draws are made
        all the same, so the rest of the run's randomness does not depend on it).  For
        tests and worked examples.
    record_poses : bool
        Keep every robot's pose, method and fuel at every tick (``ForagingResult.poses``,
        the pose table that ``lctgames detect`` reads, :mod:`lctgames.sim.poses`): the
        position and fuel spent at every tick's start and the method each robot runs in
        that tick, and a last pose at the end of the run.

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
    Thesis §4.2; see :mod:`lctgames.sim.foraging` for the model.
    """
    if not isinstance(config, ForagingConfig):
        raise LctInputError(f"config must be a ForagingConfig, got {type(config).__name__}")
    T = check_trials(trials)
    budget.foraging(config.n_agents, T, config.minutes, config.dt).require()
    sel = as_selector(selector, "forage", config.methods)
    if trace_every is not None:
        trace_every = Rule(integer=True, low=1, high=10**9).check("trace_every", trace_every)
    seed = concrete_seed(seed)  # what the result records (a Generator: one integer drawn)
    rng = generator(seed)
    run = Run(config, T)
    N, M = run.N, run.M
    if q_init is not None:
        if not sel.learns:
            raise LctInputError(
                f"q_init is only for a learning selector with Q tables (ei), not {sel.label!r}"
            )
        q_init = _q_init(q_init, T, N, M)
    state = sel.make_state(choice_space(config), T * N, rng, q_init=q_init)
    eng = Engine(run, state, rng, start=start)
    poses = PoseRecorder(T, N, run.n_ticks + 1, config.methods, "fuel") if record_poses else None
    curve, trace = _loop(eng, progress, trace_every, poses)
    world, tank = eng.world, eng.tank
    q = getattr(state, "q", None)
    return ForagingResult(
        config=config,
        selector=sel.label,
        seed=seed,
        delivered=world.delivered,
        in_play=np.sum(world.pstate != 2, axis=1),
        times=np.arange(1, run.n_samples + 1) * run.rec_every * run.dt,
        delivered_curve=curve,
        fuel=tank.fuel,
        fuel_reported=tank.reported,
        task_fuel=tank.task,
        death_time=tank.death,
        columns=eng.conflicts.columns(world.finish),
        trace=np.stack(trace, axis=1) if trace else None,
        q=None if q is None else q.reshape(T, N, M).copy(),
        finish_time=world.finish,
        poses=None if poses is None else poses.table(),
    )


def _place(run: Run, w: World, start) -> None:
    """Put the robots where ``start = (x, y, heading)`` says (checked: inside, no overlap)."""
    try:
        x, y, head = (np.broadcast_to(np.asarray(a, dtype=float), (run.T, run.N)) for a in start)
    except (TypeError, ValueError):
        raise LctInputError(
            f"start must be (x, y, heading), each of shape ({run.N},) or ({run.T}, {run.N})"
        ) from None
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(np.isfinite(head))):
        raise LctInputError("start positions and headings must be finite")
    r = run.r
    if np.any((x < r) | (x > run.W - r) | (y < r) | (y > run.H - r)):
        raise LctInputError(f"start: every robot centre must be at least {r:g} m from the walls")
    d2 = (x[:, :, None] - x[:, None, :]) ** 2 + (y[:, :, None] - y[:, None, :]) ** 2
    d2[:, run.diag, run.diag] = np.inf
    if np.any(d2 < run.min_c**2):
        raise LctInputError(f"start: robots overlap (centres closer than {run.min_c:g} m)")
    w.x, w.y, w.head = x.copy(), y.copy(), head.copy()


class Engine:
    """One batch of foraging trials, advanced one tick at a time by :meth:`tick`.

    :func:`simulate` runs it to the end; :mod:`lctgames.envs` steps it from a PettingZoo
    environment (its selector state then returns the agents' actions).  The state is the
    kernels' own: ``run`` (:class:`~lctgames.sim.foraging.world.Run`), ``world``,
    ``conflicts``, ``tank`` and the tick counter ``k`` (ticks done).

    Parameters
    ----------
    run : Run
    state : SelectorState
        Made by the selector from the same ``rng`` (before the world, as :func:`simulate`
        does: the order of the random draws is part of a seed's result).
    rng : numpy.random.Generator
    start : (x, y, heading), optional
        Hand-built starting positions (see :func:`simulate`).
    """

    def __init__(self, run: Run, state, rng: np.random.Generator, *, start=None):
        self.run = run
        self.rng = rng
        self.world = World(run, rng)
        if start is not None:
            _place(run, self.world, start)
        self.conflicts = Conflicts(run, state, rng)
        self.tank = Tank(run)
        self.k = 0

    @property
    def now(self) -> float:
        """Simulated time (s) at the start of the next tick."""
        return self.k * self.run.dt

    @property
    def over(self) -> bool:
        """Whether the run is over: every tick done, or every trial finished."""
        return self.k >= self.run.n_ticks or bool(self.world.frozen.all())

    def tick(self, observer: Callable[[Engine], None] | None = None) -> None:
        """Advance every trial by one tick (the phases of :mod:`~lctgames.sim.foraging.engine`).

        ``observer(engine)``, if given, is called once conflicts have begun and ended for
        this tick and before anything moves: positions and fuel are those at
        :attr:`now`, each robot's conflict state is the one it acts in during the tick.
        """
        run, w, c, tank, rng = self.run, self.world, self.conflicts, self.tank, self.rng
        k = self.k
        now = k * run.dt
        running = w.alive & ~w.frozen[:, None]
        task = sense(run, w, rng)
        nb = neighbours(run, w, task)
        end_conflicts(c, k, now, nb.dmin, running)
        start_conflicts(c, w, nb, k, now, running, rng)
        if observer is not None:
            observer(self)
        vx, vy, spd, incf, steered = steer(c, task, nb, running, rng)
        moving = spd > 0
        step = move(run, w, vx, vy, spd, nb, moving)
        charge(run, tank, c, incf, motion_share(run, incf, moving, steered, step), w.alive, now)
        if run.finite_fuel:
            w.alive &= np.isnan(tank.death)
        advance(c, running, rng)
        handle_pucks(run, w, task, running, now, rng, self._trials_done)
        self.k = k + 1

    def _trials_done(self, trials_mask: np.ndarray, t: float) -> None:
        c = self.conflicts
        c.close((c.cf >= 0) & trials_mask[:, None], t)

    def finish(self) -> None:
        """Close the conflicts still open at the horizon (the end of the run)."""
        c = self.conflicts
        c.close(c.cf >= 0, self.run.n_ticks * self.run.dt)


def _record(poses: PoseRecorder, eng: Engine) -> None:
    """One pose of every robot: position, conflict method and fuel spent at ``eng.now``."""
    # times rounded as the event log's (3 * 0.2 is 0.6000000000000001, the log says 0.6)
    poses.add(round(eng.now, 9), eng.world.x, eng.world.y, eng.conflicts.cf, eng.tank.fuel)


def _loop(eng: Engine, progress, trace_every, poses: PoseRecorder | None):
    """The ticks; returns the delivered-pucks curve and the position trace."""
    run, w = eng.run, eng.world
    n_ticks, rec_every = run.n_ticks, run.rec_every
    curve = np.zeros((run.T, run.n_samples), dtype=np.int64)
    trace = []
    prog_every = max(1, n_ticks // 100)
    observer = None if poses is None else partial(_record, poses)
    if progress is not None:
        progress(0, n_ticks)
    for k in range(n_ticks):
        eng.tick(observer)
        if trace_every is not None and k % trace_every == 0:
            trace.append(np.stack([w.x, w.y], axis=-1))
        if (k + 1) % rec_every == 0 and (k + 1) // rec_every <= run.n_samples:
            curve[:, (k + 1) // rec_every - 1] = w.delivered
        if progress is not None and (k + 1) % prog_every == 0 and k + 1 < n_ticks:
            progress(k + 1, n_ticks)
        if w.frozen.all() and trace_every is None:
            curve[:, (k + 1) // rec_every :] = w.delivered[:, None]
            break
    eng.finish()
    if poses is not None:
        _record(poses, eng)  # the last pose, at the end of the last tick run
    if progress is not None:
        progress(n_ticks, n_ticks)
    return curve, trace
