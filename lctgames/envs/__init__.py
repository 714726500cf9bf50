"""The simulators as PettingZoo environments (``pip install 'lctgames[envs]'``).

:class:`ForagingEnv` is the foraging world (:mod:`lctgames.sim.foraging`), :class:`MazeEnv`
the corridor maze (:mod:`lctgames.sim.maze`, its log from :func:`maze_event_log`), as a
``pettingzoo.ParallelEnv``: each robot an agent whose action is the coordination method
of its next conflict, rewarded with ``-EI`` of each finished conflict cycle (or the team
or aligned reward), with the conflicts in ``info`` so that :func:`event_log` gives the
episode's event log, which ``build``, ``equilibria`` and ``check`` read unchanged.  The
definitions are in :mod:`lctgames.envs.foraging` and :mod:`lctgames.envs.maze`;
``docs/environments.md`` shows a training loop, and ``analysis/pettingzoo_q_example.py``
trains independent Q-learners and builds the game of their log.
"""

from __future__ import annotations

try:
    import pettingzoo  # noqa: F401  (the environments' base class)
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError(
        "lctgames.envs needs PettingZoo: pip install 'lctgames[envs]' (pettingzoo>=1.24)"
    ) from exc

from lctgames.envs.foraging import REWARDS, ForagingEnv, event_log
from lctgames.envs.maze import MazeEnv, maze_event_log

__all__ = ["REWARDS", "ForagingEnv", "MazeEnv", "event_log", "maze_event_log"]
