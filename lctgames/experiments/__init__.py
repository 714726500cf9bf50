"""Studies: code that runs a simulator or a learner many times, and the sweep tasks.

* :mod:`~lctgames.experiments.foraging` — the AIBO study, pucks against group size, the
  demo log, and the ``forage`` sweep task;
* :mod:`~lctgames.experiments.maze` — goals against group size, the ``maze`` task;
* :mod:`~lctgames.experiments.patrol` — the studies of Hernández et al. (2012), the
  ``patrol`` task;
* :mod:`~lctgames.experiments.multiforage` — Balch's findings on reward and diversity, the
  ``multiforage`` task;
* :mod:`~lctgames.experiments.population` — the ``check`` task (population learning);
* :mod:`~lctgames.experiments.games` — the ``synth-game`` and ``equilibria-random`` tasks;
* :mod:`~lctgames.experiments.density` and :mod:`~lctgames.experiments.density_data` —
  fits of the density-performance law and their observations;
* :mod:`~lctgames.experiments.team` — selfish against team and aligned EI in the
  simulators.

:data:`lctgames.sweep.BUILTIN_TASKS` names the module of each built-in task.
"""
