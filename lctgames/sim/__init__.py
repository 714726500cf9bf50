"""Built-in simulators of multi-robot coordination, all on one contract.

* :mod:`lctgames.sim.contract` — what a simulator takes (a config, a selector, trials,
  seed, progress) and returns (a result with ``summary()`` and ``event_log()``), and the
  registry of simulators;
* :mod:`lctgames.sim.selectors` — the method selectors of every simulator (fixed, RND, EI
  learning, per-state policy, ACIM) and :func:`~lctgames.sim.selectors.parse_selector`;
* :mod:`lctgames.sim.ei_learner` — the one EI learner (thesis Algorithms 1 and 2);
* :mod:`lctgames.sim.arena` and :mod:`lctgames.sim.grid` — what the continuous worlds
  (disc placement, moves without overlap) and the grid worlds (the step kernels, conflict
  states, method names, ASCII frames) share;
* the simulators, one family each with the same files (``config``, ``world``, ``engine``,
  ``result``, and domain modules such as ``methods``, ``conflicts``, ``learning``):
  :mod:`lctgames.sim.foraging` — TeamBots-style foraging (thesis §4.2, §4.3, §6.1);
  :mod:`lctgames.sim.maze` — the corridor maze (thesis §6.2);
  :mod:`lctgames.sim.paths` — path choice with crowding (thesis §6.3);
  :mod:`lctgames.sim.patrol` — grid patrol with Q-learning (Hernández et al. 2012);
  :mod:`lctgames.sim.multiforage` — Balch's multi-foraging with learned behaviours
  (Balch 1999).  Each family's package is its public face (and registers the simulator
  with the contract, multiforage excepted: its learners differ by reward, not selector).

Studies that run a simulator many times live in :mod:`lctgames.experiments`.
``docs/architecture.md`` explains the contract and how to add a simulator.
"""
