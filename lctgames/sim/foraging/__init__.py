"""TeamBots-style multi-robot foraging, vectorized over robots and independent trials.

The world (thesis §4.2, after Rosenfeld et al. 2008): a rectangular arena (default
15 m x 15 m) with a circular goal region at its centre; pucks (default 40, half of them
stationary, half moving at random) that robots pick up and carry into the goal; N disc
robots with Nomad-150-like radius (0.247 m) and speed (0.508 m/s, the TeamBots
``SimpleN150`` values).  Each robot forages: wander (search) → head for the nearest visible
free puck → carry it to the goal → drop it.  By default a delivered puck reappears at once
at a random place (``respawn``), so the supply never runs out and productivity is limited by
search and by interference, not by the puck count; with ``respawn=False`` delivered pucks
leave the game (delivered + in play = total).  Why this default, with the measurements, is
in :class:`ForagingConfig`; :data:`PRESETS` keeps the earlier worlds (``classic``,
``slow``) and the AIBO setting.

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
then picks a coordination method (:mod:`lctgames.sim.foraging.methods`), which runs until it
declares the conflict resolved: noise when no robot ahead is within the conflict distance
any more; aggression and repel when their timed phases end.  Any method is cut off after
``max_conflict`` seconds.  Each conflict becomes one event-log row: start, resolved, method,
opponent (the nearest robot ahead at the start), the opponent's method at that moment ("" if the
opponent was not coordinating), the reported fuel spent during the conflict (``cost``),
the horizon and the group size.

Conflict distance as part of the method (thesis §6.1): a method may carry its own conflict
distance (``repel@8``, see :mod:`lctgames.sim.foraging.methods`), so that a method set such as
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
``fuel_limit=50`` (:data:`THESIS_FUEL_LIMIT`).  Which motion is billed is the fuel model
(``fuel_model``, :mod:`~lctgames.sim.foraging.fuel`): ``"motion"`` (default, as in every
earlier version: each tick a coordinating robot moves costs ``fuel_rate * dt``),
``"coordinating"`` (only ticks in which the method, not the task, sets the heading) or
``"distance"`` (in proportion to the distance actually travelled).  Task motion is free
unless ``task_fuel=True`` (with task motion charged, 50 s of fuel could not last 20 minutes,
yet the thesis's EI robots all stay alive).  A method with a *leak* ``l`` spends ``l * dt``
more per billed tick than it reports (the thesis's "``l`` additional units per cycle" when
motion costs one unit per cycle): the event ``cost`` and the selectors see only the
reported part, the robot's tank loses both.  With a finite ``fuel_limit`` a robot whose tank
is empty stops for good (it stays in the arena as an obstacle, keeps any puck it carries,
and its open conflict ends at its time of death); a tick's spending is scaled down so the
tank ends exactly at the limit.

Randomness: one ``numpy.random.Generator`` per call, seeded once; the same config,
selector, number of trials and seed give identical results.

Code: :mod:`~lctgames.sim.foraging.config` (the world's parameters),
:mod:`~lctgames.sim.foraging.methods` (the coordination methods' names),
:mod:`~lctgames.sim.foraging.engine` (:func:`simulate`: the tick loop over phase kernels),
:mod:`~lctgames.sim.foraging.world` (sensing, motion, pucks; disc placement and moves
without overlap are :mod:`lctgames.sim.arena`'s),
:mod:`~lctgames.sim.foraging.conflicts` (conflicts, coordination methods, the event log),
:mod:`~lctgames.sim.foraging.fuel` (fuel accounting), :mod:`~lctgames.sim.foraging.result`
(:class:`ForagingResult` and its summary) and :mod:`~lctgames.sim.foraging.acim` (ACIM's
off-line table, :func:`train_acim`); the studies (the AIBO study, group-size sweeps) are in
:mod:`lctgames.experiments.foraging`.  The simulator follows the contract of
:mod:`lctgames.sim.contract` and is registered as ``"forage"``.

References
----------
Thesis §2.1 and §4.2 (foraging, methods, fuel, leaks, RND/ACIM/EI); Balch & Arkin 1998
(noise); Vaughan et al. 2000 (aggression); Rosenfeld et al. 2008 (repel, ACIM); Balch's
TeamBots ``SimpleN150`` (radius 0.247 m, max speed 0.508 m/s, 0.1 s cycle).  The thesis's
arena size is illegible in the OCR text.  The earlier default, now the ``classic`` preset
(25 m x 25 m, 0.6 m puck vision, 0.5 m goal radius, pucks that leave the game), was chosen so
that small groups are search-limited (3 robots deliver about 30 of the 40 pucks in 20
minutes), but from about 15 robots every selector delivers all 40.  The ``slow`` preset
(``speed=0.2, goal_radius=0.35``: 3 robots deliver about 13 pucks) keeps the totals below
the ceiling longer.  H. Hamann, "Towards swarm calculus", ANTS 2012 / Swarm Intelligence
7 (2013), for the density-performance law the default world is chosen to exhibit
(:mod:`lctgames.experiments.density`).
"""

from __future__ import annotations

from lctgames.sim.contract import SimulatorInfo, register_simulator
from lctgames.sim.foraging.acim import train_acim
from lctgames.sim.foraging.config import (
    FUEL_MODELS,
    MAX_AGENTS,
    PRESETS,
    THESIS_FUEL_LIMIT,
    ForagingConfig,
    choice_space,
)
from lctgames.sim.foraging.engine import simulate
from lctgames.sim.foraging.methods import method_key
from lctgames.sim.foraging.result import ForagingResult

__all__ = [
    "THESIS_FUEL_LIMIT",
    "FUEL_MODELS",
    "MAX_AGENTS",
    "PRESETS",
    "ForagingConfig",
    "ForagingResult",
    "SIMULATOR",
    "simulate",
    "choice_space",
    "method_key",
    "train_acim",
]

#: The foraging simulator's registration (:mod:`lctgames.sim.contract`).
SIMULATOR = register_simulator(
    SimulatorInfo(
        name="forage",
        description="TeamBots-style multi-robot foraging (thesis §4.2, §4.3, §6.1)",
        selectors=("rnd", "ei", "ei-team", "aei", "acim", "fixed"),
        method_key=method_key,
        default_selector="rnd",
        simulate=simulate,
        config=ForagingConfig,
        choice_space=choice_space,
        default_weight=0.0,
        output="delivered",
        output_better="higher",
    )
)
