"""What the grid worlds share: the maze (:mod:`lctgames.sim.maze`) and the patrol
(:mod:`lctgames.sim.patrol`) run on one kernel.

* :mod:`~lctgames.sim.grid.kernels` — one step of every agent: where it wants to go
  (:func:`step_targets`), simultaneous moves without overlap (:func:`resolve_moves`);
* :mod:`~lctgames.sim.grid.conflicts` — the observed conflict states
  (:data:`STATE_LABELS`), the rows kept per conflict and their event log;
* :mod:`~lctgames.sim.grid.methods` — coordination method names ``KIND:STEPS``;
* :mod:`~lctgames.sim.grid.frames` — ASCII frames and legends of ``--show``.
"""

from lctgames.sim.grid.conflicts import (
    N_STATES,
    STATE_LABELS,
    ConflictRows,
    conflict_event_log,
    conflict_states,
)
from lctgames.sim.grid.frames import AGENT_SYMBOLS, agent_range, draw_frame, legend
from lctgames.sim.grid.kernels import GridMap, pick_true, resolve_moves, step_targets
from lctgames.sim.grid.methods import GridMethod, parse_kind_steps, parse_method_list

__all__ = [
    "AGENT_SYMBOLS",
    "agent_range",
    "draw_frame",
    "legend",
    "GridMap",
    "pick_true",
    "resolve_moves",
    "step_targets",
    "STATE_LABELS",
    "N_STATES",
    "conflict_states",
    "ConflictRows",
    "conflict_event_log",
    "GridMethod",
    "parse_kind_steps",
    "parse_method_list",
]
