"""A grid maze of narrow corridors: agents walk between goals and coordinate when blocked.

The domain of thesis §6.2 (Figure 6.3), vectorized over agents and independent trials.

World
-----
A grid of walls (``#``) and passable cells (``.``), with 2 or 5 goal cells (``G``).
Two built-in maps (:data:`MAPS`) with the character of Figure 6.3 — narrow one-cell
corridors between small open areas:

``two`` (10 x 23, 115 passable cells, 2 goals)::

    #######################
    #.....#...........#...#
    #..G..#.#########.#.G.#
    #.........#...#.......#
    #.....#.#.#.#.#.#.....#
    ###.###.#...#...#.#####
    #.........#####.......#
    #.###.#.#.......#.###.#
    #.....#...#####.......#
    #######################

Two goal rooms joined by four corridors of different lengths (the top one long,
the middle ones winding, the bottom ones sharing a bottleneck).

``five`` (15 x 25, 185 passable cells, 5 goals)::

    #########################
    #G....#.....#.....#....G#
    #.###.#.###.#.###.#.###.#
    #.#.......#...#.......#.#
    #.#.#####.#.#.#.#####.#.#
    #...#...#...#...#...#...#
    ###.#.#.###...###.#.#.###
    #.....#.....G.....#.....#
    ###.#.#.###...###.#.#.###
    #...#...#...#...#...#...#
    #.#.#####.#.#.#.#####.#.#
    #.#.......#...#.......#.#
    #.###.#.###.#.###.#.###.#
    #G....#.....#.....#....G#
    #########################

Four corner goals and one in the central hall, joined by a symmetric maze of
corridors with many junctions.

Agents and motion
-----------------
Up to :data:`MAX_AGENTS` agents start on distinct random passable non-goal cells, each
with a random goal.  Each step every agent moves at most one cell N/S/E/W.  An agent on
task takes a shortest-path step towards its goal (BFS distance fields per goal,
precomputed; among equally short next cells it prefers one not occupied now, ties
broken at random).  When it steps onto its goal the goal is counted and it draws
another goal uniformly among the others.

Moves are resolved simultaneously: of several agents claiming one cell a random one
wins; a winner moves if its target cell is empty, or is vacated this step by an agent
that itself moves (chains, e.g. a queue advancing).  Cyclic moves — in particular
head-on swaps of two agents — are refused.  So agents never share a cell and never
enter walls.

Conflicts
---------
An agent on task whose step towards its goal is refused is **in conflict** (its next
cell is blocked by another agent).  Its opponent is the agent it is blocked by: the
claim winner if it lost a claim, else the agent occupying its target cell.  The
observed **state** (local observation, used by MSL1/MSL2; recorded for every learner)
is ``<place>/<relation>`` with

* place: ``corridor`` (the agent's cell has at most 2 passable neighbours) or ``open``
  (3 or 4: junction or room);
* relation: ``head-on`` (the opponent wants to move into the agent's cell), ``cross``
  (both claimed the same free cell and the agent lost), ``queue`` (the opponent stays:
  it is blocked or coordinating itself).

The conflict starts at that step ``t``; the selector picks a coordination method, which
runs from step ``t + 1`` for at most its ``k`` steps; the conflict is resolved at the
step the method ends, ``t + d`` (``1 <= d <= k``), and the agent is back on task from the
next step (a new conflict can start at ``t + d + 1`` at the earliest).  Coordination
moves obey the same no-overlap rule; a refused coordination move just leaves the agent
in place (it is not a new conflict).  The **cost** of a conflict (event column ``cost``)
is the number of cells the agent moved while coordinating (the ``Cost`` of thesis
Algorithm 2: moves spend energy).  EI is ``(I^a + w C) / (I^a + I^p)`` with default
cost weight ``w = 1``.  The weight matters (``analysis/maze_reproduction.py``): with
``w = 1`` MSL1 > MSL2 > SSL by wide margins but no learner beats RND; with ``w = 0``
(time only; backing off then looks cheap, since the cells walked back are re-walked as
passive time) all three learners beat RND and are close to each other.

Coordination methods (:func:`parse_maze_method`)
------------------------------------------------
``wait:k``     stay in place until the blocked cell is free, at most ``k`` steps
               (default 5);
``aside:k``    step to a free neighbouring cell other than the blocked one (stay if
               there is none), then stay; ``k`` steps in all (default 2);
``back:k``     back off along the path: each of ``k`` steps (default 3) move to a
               neighbour one cell *farther* from the goal (free ones preferred); with
               ``MazeConfig(back_stop=True)`` it ends early on reaching an open cell;
``random:k``   ``k`` random moves (default 2): a uniformly random direction each step,
               refused into walls or agents.

The set was designed so that the right method depends on the state: in a corridor
there is no cell to step aside to and only backing off clears a head-on block; in the
open, stepping aside is cheap; in a queue waiting is.  Measured under RND (10 agents,
``two``, ``w = 1``), the lowest mean EI is aside/random in corridor states and wait in
open states.  Yet that per-state choice, used by everyone, jams the maze (measured:
about 4 goals in 1000 steps for 6 to 20 agents): the conflicts are symmetric
coordination games, and two agents that both wait at a head-on block stay blocked.
Individually cheap choices are collectively bad here; backing off (individually the
most expensive, ``back:3`` has the highest EI in every state) is the best fixed method
from 8 agents up.

Randomness: one ``numpy.random.Generator`` per call; per step one array of uniforms
``(3, agents)`` (next-cell tie-break and coordination moves, claim priority, next goal)
plus the selector's draws.  Same inputs and seed, same result.

Code: :mod:`~lctgames.sim.maze.config` (:class:`MazeConfig`),
:mod:`~lctgames.sim.maze.world` (the maps and the agents), :mod:`~lctgames.sim.maze.methods`
(the coordination methods), :mod:`~lctgames.sim.maze.engine` (:func:`simulate_maze`: the
step loop over the grid kernels of :mod:`lctgames.sim.grid`) and
:mod:`~lctgames.sim.maze.result` (:class:`MazeResult`); the sweeps of Figures 6.4 and 6.5
are :func:`lctgames.experiments.maze.goals_sweep`.  The simulator follows the contract of
:mod:`lctgames.sim.contract` and is registered as ``"maze"``; its learners (SSL, MSL1,
MSL2) are :class:`lctgames.sim.ei_learner.EILearner`.

References
----------
Thesis §6.2 and Figure 6.3 (maze domain, up to 20 agents, N/S/E/W moves, goals chosen
at random; the maps here are new designs of the same character, the thesis's exact
maps being unreadable in the source).
"""

from lctgames.sim.contract import SimulatorInfo, register_simulator
from lctgames.sim.grid import N_STATES, STATE_LABELS
from lctgames.sim.maze.config import MazeConfig, choice_space
from lctgames.sim.maze.engine import simulate_maze
from lctgames.sim.maze.methods import (
    DEFAULT_METHODS,
    METHOD_KINDS,
    MazeMethod,
    method_key,
    parse_maze_method,
    parse_maze_methods,
)
from lctgames.sim.maze.result import MazeResult
from lctgames.sim.maze.world import MAPS, MAX_AGENTS, Maze, load_maze, parse_maze

__all__ = [
    "MAPS",
    "MAX_AGENTS",
    "METHOD_KINDS",
    "DEFAULT_METHODS",
    "STATE_LABELS",
    "N_STATES",
    "SIMULATOR",
    "Maze",
    "MazeMethod",
    "MazeConfig",
    "MazeResult",
    "parse_maze",
    "load_maze",
    "parse_maze_method",
    "parse_maze_methods",
    "method_key",
    "choice_space",
    "simulate_maze",
]

#: The maze simulator's registration (:mod:`lctgames.sim.contract`).
SIMULATOR = register_simulator(
    SimulatorInfo(
        name="maze",
        description="agents walking between goals in a corridor maze (thesis §6.2)",
        selectors=("rnd", "ei", "msl1", "msl2", "ei-team", "aei", "policy", "fixed"),
        method_key=method_key,
        default_selector="msl1",
        simulate=simulate_maze,
        config=MazeConfig,
        choice_space=choice_space,
        default_weight=1.0,
        output="goals",
        output_better="higher",
    )
)
