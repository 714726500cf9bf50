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
    resolved as in the maze (the grid kernel of :mod:`lctgames.sim.grid`: of several claims
    on a cell a random one wins; chains advance; head-on swaps are refused), so agents
    never share a cell.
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

Conflicts and coordination (methods: :func:`~lctgames.sim.patrol.methods.parse_patrol_method`)
    An agent whose move (patrolling or homing) is refused is in conflict with the agent
    that blocked it; its state is the maze's ``<place>/<relation>`` (corridor or open
    cell x head-on, cross or queue; :data:`lctgames.sim.grid.STATE_LABELS`) and its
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

Code: :mod:`~lctgames.sim.patrol.config` (:class:`PatrolConfig`),
:mod:`~lctgames.sim.patrol.world` (the maps), :mod:`~lctgames.sim.patrol.methods`,
:mod:`~lctgames.sim.patrol.learning` (the patrollers' Q-learning),
:mod:`~lctgames.sim.patrol.engine` (:func:`simulate_patrol`: the step loop) and
:mod:`~lctgames.sim.patrol.result` (:class:`PatrolResult`); the paper's studies are in
:mod:`lctgames.experiments.patrol`.  The simulator follows the contract of
:mod:`lctgames.sim.contract` and is registered as ``"patrol"``.

References
----------
Hernández et al. (2012) (§2 problem, §3 Q-learning, §4 initial values, γ, reward and α;
Figures 2-4 on Maps A and B; the team of four).  The maps here are new designs in the
spirit of the paper's Maps A and B (Figure 1 is not legible in the source): in ``A`` state
13 is a T-junction whose west branch is a one-cell stub and whose east branch runs 22 cells
to the next junction; in ``B`` state 34 is a T-junction with 4 cells to the next junction
west and east, as the paper describes them.  Thesis Algorithm 1 (EI learning); Chevaleyre
2004 (idleness).
"""

from lctgames.sim.contract import SimulatorInfo, register_simulator
from lctgames.sim.grid import N_STATES, STATE_LABELS
from lctgames.sim.patrol.config import PatrolConfig, choice_space
from lctgames.sim.patrol.engine import run_patrol, simulate_patrol
from lctgames.sim.patrol.methods import (
    DEFAULT_METHODS,
    METHOD_KINDS,
    PatrolMethod,
    method_key,
    parse_patrol_method,
    parse_patrol_methods,
)
from lctgames.sim.patrol.result import PatrolResult, division_of_labour
from lctgames.sim.patrol.world import (
    FIGURE_STATES,
    MAPS,
    PatrolMap,
    load_patrol_map,
    parse_patrol_map,
    render_frame,
)

__all__ = [
    "MAPS",
    "DEFAULT_METHODS",
    "METHOD_KINDS",
    "STATE_LABELS",
    "N_STATES",
    "FIGURE_STATES",
    "SIMULATOR",
    "PatrolMap",
    "PatrolMethod",
    "PatrolConfig",
    "PatrolResult",
    "parse_patrol_map",
    "load_patrol_map",
    "parse_patrol_method",
    "parse_patrol_methods",
    "method_key",
    "render_frame",
    "division_of_labour",
    "choice_space",
    "simulate_patrol",
    "run_patrol",
]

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
        output="trial_steps_mean",
        output_better="lower",
    )
)
