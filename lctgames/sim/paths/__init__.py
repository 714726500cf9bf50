"""Task-oriented EI: agents choose one of P paths to a target (thesis §6.3, Figure 6.7).

K agents repeat a trip to a common target.  Before each run every agent chooses one of
P paths (the "method" is a task decision, not a coordination method: the coordination is
implicit, through crowding).  Vectorized over agents and independent repetitions.

Travel-time model
-----------------
Agent ``i`` on path ``p`` shared by ``n_p`` agents (itself included) arrives after::

    T_i = (L_p + c * (n_p - 1) ** e) / s_i

``L_p`` the base (free-flow) travel time of the path, ``c`` the crowding delay per extra
agent on the same path (``e`` its exponent, default 1: linear), and ``s_i`` the agent's
speed factor in this run, uniform in ``(1 - jitter, 1]`` (the thesis: "the actual
movement velocity of the robots is not always the same, and varies slightly from one
run to the next").  A slower run never beats the free-flow time: ``T_i >= L_p``.

Intervals and EI
----------------
A run is one conflict cycle of fixed length ``R`` (the run period, default twice the
worst-case travel time): all agents start together at ``j * R``.  The **active
interval** of agent ``i`` is the time the path choice cost it — its travel time minus the
free-flow time of the shortest path, ``I^a = T_i - min_p L_p`` (detour plus crowding plus
slowness) — and the **passive interval** is the rest of the run, ``I^p = R - I^a``.  So
``EI = I^a / R`` (no other resources: cost 0), and ranking paths by ``-EI`` is ranking
them by travel time.  Each agent learns ``Q[path]`` with thesis Algorithm 1 (the shared
:func:`lctgames.learning.learners.ei_q_update`,
:func:`~lctgames.learning.learners.epsilon_greedy`,
:func:`~lctgames.learning.learners.init_q`), the EI of run ``j`` closing cycle ``j``; the Q values
carry over from run to run (the thesis saved its EI values between its 21 runs).  The
learner is the simulators' one (:class:`lctgames.sim.ei_learner.EILearner`, SSL): each run
is a conflict at ``j R`` resolved at ``j R + I^a``, the next run's conflict closes its
cycle, and the last cycle is closed at the horizon ``runs * R``.  The selectors are those
of the simulator contract (:mod:`lctgames.sim.contract`, registered as ``"paths"``):
``ei``, ``rnd`` and ``fixed:<path number>`` (1-based) or ``path<p>``.

The corresponding game is the K-player congestion game with cost ``L_p + c (n_p - 1)^e``
(the speed noise multiplies every agent's time by a factor with the same distribution,
so it does not change best responses in expectation); :func:`congestion_equilibria`
enumerates all ``P^K`` pure profiles and returns the pure Nash equilibria.

Code: :mod:`~lctgames.sim.paths.config` (:class:`PathConfig`, the path names),
:mod:`~lctgames.sim.paths.world` (:func:`travel_times`), :mod:`~lctgames.sim.paths.game`
(the congestion game), :mod:`~lctgames.sim.paths.engine` (:func:`simulate_paths`) and
:mod:`~lctgames.sim.paths.result` (:class:`PathResult`).

References
----------
Thesis §6.3 and Figure 6.7 (four VR-Forces robots, two paths, path 1 slightly shorter;
21 runs with EI carried over; three robots settle on path 1, the fourth alternates);
Rosenthal, R. W. (1973), "A class of games possessing pure-strategy Nash equilibria",
International Journal of Game Theory 2:65–67 (congestion games).
"""

from lctgames.sim.contract import SimulatorInfo, register_simulator
from lctgames.sim.paths.config import PathConfig, choice_space, method_key
from lctgames.sim.paths.engine import simulate_paths
from lctgames.sim.paths.game import CongestionEquilibria, congestion_equilibria, split_text
from lctgames.sim.paths.result import PathResult
from lctgames.sim.paths.world import travel_times

__all__ = [
    "SIMULATOR",
    "PathConfig",
    "PathResult",
    "travel_times",
    "congestion_equilibria",
    "CongestionEquilibria",
    "split_text",
    "choice_space",
    "method_key",
    "simulate_paths",
]

#: The path-choice simulator's registration (:mod:`lctgames.sim.contract`).
SIMULATOR = register_simulator(
    SimulatorInfo(
        name="paths",
        description="agents choosing between paths with crowding delays (thesis §6.3)",
        selectors=("rnd", "ei", "fixed"),
        method_key=method_key,
        default_selector="ei",
        simulate=simulate_paths,
        config=PathConfig,
        choice_space=choice_space,
        default_weight=0.0,
        output="trial_mean_time",
        output_better="lower",
    )
)
