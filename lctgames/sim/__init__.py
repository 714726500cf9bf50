"""Built-in simulators of multi-robot coordination, all on one contract.

* :mod:`lctgames.sim.contract` — what a simulator takes (a config, a selector, trials,
  seed, progress) and returns (a result with ``summary()`` and ``event_log()``), and the
  registry of simulators;
* :mod:`lctgames.sim.selectors` — the method selectors of every simulator (fixed, RND, EI
  learning, per-state policy, ACIM) and :func:`~lctgames.sim.selectors.parse_selector`;
* :mod:`lctgames.sim.ei_learner` — the one EI learner (thesis Algorithms 1 and 2);
* :mod:`lctgames.sim.foraging` — TeamBots-style foraging (thesis §4.2, §4.3, §6.1), with
  its coordination methods in :mod:`lctgames.sim.foraging.methods`;
* :mod:`lctgames.sim.maze.engine` — the corridor maze (thesis §6.2), its world in
  :mod:`lctgames.sim.maze.world`;
* :mod:`lctgames.sim.paths.simulation` — path choice with crowding (thesis §6.3).

``docs/architecture.md`` explains the contract and how to add a simulator.
"""
