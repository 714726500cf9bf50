"""Balch's multi-robot multi-foraging with learned behaviour selection (Balch 1999).

The task (Balch 1999 §2): a 10 m x 10 m field holds 40 attractors, 20 red and 20 blue, and
five obstacles of 1 m² each (discs of radius 0.564 m, 5% of the field), at random.  A home
zone of radius 3 m holds two colour-coded delivery areas (bins, 1 m squares).  One to eight
disc robots collect the attractors and put each into the bin of its colour; performance
is the number of attractors properly delivered in a 10-minute trial (delivered ones leave
the field; nothing is replaced).

Behaviours (Balch 1999 §3), motor schemas in the style of Arkin's: each one adds a task
vector to avoidance vectors (obstacles, other robots, walls: a repulsion that grows
linearly inside a sphere of influence) and a little noise; the robot moves at its speed
along the sum.

===================  ==============================================================  =======
behaviour            task vector                                                     gripper
===================  ==============================================================  =======
``wander``           keep going, turning at random (a random walk of the heading)    open
``stay_near_home``   wander plus an attraction to the homebase (as strong as the     open
                     wander vector at the home-zone edge)
``acquire_red``      towards the nearest visible red attractor (wander if none)      grasps
``acquire_blue``     towards the nearest visible blue attractor (wander if none)     grasps
``deliver_red``      towards the red bin                                             closed
``deliver_blue``     towards the blue bin                                            closed
===================  ==============================================================  =======

An open gripper releases what it holds (seed: "when close enough to deposit the attractor
in the delivery area, most agents learn to open their gripper and transition to one of the
wander assemblages"): into the bin of its colour it is *delivered*; anywhere else (the
other bin included) it is *dropped* and lies there to be picked up again.  An acquire
behaviour grasps the nearest visible attractor of its colour once it is within reach
(robot radius + 0.1 m); two robots reaching for one attractor in one step: the lower index
gets it.  Hard contact: a move that would overlap an obstacle or another robot is undone
(:func:`lctgames.sim.arena.undo_overlaps`, as in :mod:`lctgames.sim.foraging`); robots
stay inside the walls.

Perceptual state (Balch 1999 Table 1), nine bits, bit ``k`` of the state number is
``FEATURES[k]``: red/blue attractor visible (a free attractor within ``vision`` metres,
no occlusion), visible outside the home zone, red/blue in the gripper, within the home
zone, close enough to the red/blue bin to drop into it (robot centre within the reach of
the bin square).

Learning: each robot has its own Q table over (512 states, 6 behaviours), uniform random
in [0, 1) at the start ("random policies"), and at every movement step selects a
behaviour epsilon-greedily and applies one-step Q-learning,
``Q[s,a] += alpha (r + gamma max_b Q[s',b] - Q[s,a])``, with the reward ``r`` of
:mod:`lctgames.sim.multiforage.rewards`.  Exploration decays per trial,
``epsilon * epsilon_decay ** trial``.  A team learns for ``train`` trials in one random
*environment* (obstacles, attractors and the robots' starting points, restored at the
start of every trial; the paper trains 300 trials in each of five environments), then is
evaluated for ``evaluate`` trials without exploration (``eval_epsilon = 0``), still
learning (``eval_learning``): a robot that meets a state it rarely saw in training
would otherwise keep a random initial choice there, and a greedy choice that leads
nowhere (parking in the wrong bin) would trap it for the rest of the trial, while
learning lowers that choice's value until another one wins.  Parameter values
(``alpha``, ``gamma``, ``epsilon``, speed, vision, avoidance gains) are not given by the
seed; the defaults are documented choices, not fitted to its figures.

Modules: :mod:`~lctgames.sim.multiforage.config` (:class:`MultiForageConfig`),
:mod:`~lctgames.sim.multiforage.world` (layouts, perception, the physics of a step),
:mod:`~lctgames.sim.multiforage.conflicts`, :mod:`~lctgames.sim.multiforage.rewards`,
:mod:`~lctgames.sim.multiforage.learning` (the Q tables),
:mod:`~lctgames.sim.multiforage.policies` (fixed policies),
:mod:`~lctgames.sim.multiforage.engine` (:func:`run_teams`: the trials of a batch of teams),
:mod:`~lctgames.sim.multiforage.result` (:class:`MultiForageResult`) and
:mod:`~lctgames.sim.multiforage.diversity` (social entropy); the study of Balch's findings
is :mod:`lctgames.experiments.multiforage`.

Metrics: attractors delivered per trial; *policy changes* per robot and trial (Q updates
that change the greedy behaviour of the updated state, seed §5); the greedy policies and
the states visited in evaluation, from which :mod:`~lctgames.sim.multiforage.diversity`
computes social entropy.  Conflicts (another robot ahead within ``conflict_distance``
robot radii, edge to edge, as in :mod:`lctgames.sim.foraging`) are logged in the lctgames
event schema with the behaviour as the "method", the opponent's behaviour, and the
perceptual state, so ``lctgames build``, ``equilibria`` and ``check`` apply.

Vectorisation: every array has shape ``(teams, robots, ...)``; teams of every reward,
size and environment run together in one batch (smaller teams are padded with inactive
robot slots far outside the field), one step of all of them per NumPy pass.

References
----------
Balch, T., "Reward and diversity in multirobot foraging" (Balch 1999), §2-§6 and Table 1;
Balch 1998 (PhD thesis, Georgia Tech); Arkin 1989 (motor schemas); Watkins & Dayan 1992
(Q-learning); Mataric 1997 (shaped reinforcement).
"""

from lctgames.sim.multiforage.config import (
    BEHAVIOURS,
    EVALUATE,
    FEATURES,
    N_STATES,
    TEAM_SIZE,
    TRAIN,
    TRIALS,
    MultiForageConfig,
)
from lctgames.sim.multiforage.engine import run_teams, simulate
from lctgames.sim.multiforage.policies import hand_coded_policy, policy_q
from lctgames.sim.multiforage.result import DEFAULT_THRESHOLD, MultiForageResult
from lctgames.sim.multiforage.rewards import RewardSpec, parse_reward
from lctgames.sim.multiforage.world import Environment, make_environments, perceive, state_bits

__all__ = [
    "BEHAVIOURS",
    "FEATURES",
    "N_STATES",
    "DEFAULT_THRESHOLD",
    "MultiForageConfig",
    "Environment",
    "make_environments",
    "perceive",
    "state_bits",
    "RewardSpec",
    "parse_reward",
    "MultiForageResult",
    "run_teams",
    "simulate",
    "TEAM_SIZE",
    "TRIALS",
    "TRAIN",
    "EVALUATE",
    "hand_coded_policy",
    "policy_q",
]
