"""Conflict-event data: one row per conflict of one robot.

Columns (CSV header names; JSON Lines objects use the same keys):

=================  ========  ===============================================================
column             required  meaning
=================  ========  ===============================================================
``trial``          yes       trial (run) identifier
``robot``          yes       robot identifier, unique within a trial
``start``          yes       time the conflict started, ``c_ij`` (>= 0)
``resolved``       yes       time it was resolved, ``t_ij`` (>= ``start``)
``method``         yes       coordination method used
``cost``           yes       non-time resources spent coordinating, ``C^c_ij`` (>= 0)
``opponent``       no        the other robot in the conflict (a robot of the same trial)
``opponent_method`` no       the method the opponent used
``horizon``        no        trial end time ``T`` (the same for every row of a trial)
``state``          no        the robot's state at the conflict (multi-state learning)
``group_size``     no        number of robots in the trial
=================  ========  ===============================================================

Empty optional cells mean "unknown".  From the rows, :func:`intervals` derives the active
interval ``I^a = resolved - start`` and the passive interval ``I^p = next start -
resolved``; the last conflict of a robot runs to the horizon when it is known and is
*censored* (kept out of EI, and counted) when it is not (thesis ch. 3; docs/pipeline.md).

Consistency rules (checked when a log is built, with the file, line and field of the
first violation):

- within one (trial, robot) conflicts do not overlap: the next conflict starts at or after
  this one is resolved;
- ``horizon`` and ``group_size`` are constant within a trial, and every conflict is
  resolved by the horizon;
- an ``opponent`` is a robot with rows of its own in the same trial, never the robot
  itself;
- **both rows of one conflict agree**: when robot ``a``'s row names ``b`` as opponent and
  ``b``'s row names ``a``, and their intervals overlap (share some time, or start at the
  same instant), they describe the same conflict, so ``a``'s ``opponent_method`` must be
  ``b``'s ``method`` and vice versa (a contradiction would put the conflict in two
  different joint cells);
- ``group_size`` is *at least* the number of robots with rows in the trial.  Not equal:
  a robot that never met a conflict in a trial has no row, so the robots seen are only a
  lower bound on the group (the foraging simulator writes the full group size).

:func:`with_horizon` applies a task horizon given from outside (the CLI's ``--horizon``)
exactly like a horizon column: it closes every robot's last passive interval and is
refused if a conflict is resolved after it.

The package has one module per concern, in import order (each imports only the ones
listed before it); this face re-exports their public names, so
``from lctgames.events import read_events`` (or ``cell_stats``, ``synthesize``) works:

- :mod:`~lctgames.events.columns`: column names and their encoding (integer codes into
  sorted labels);
- :mod:`~lctgames.events.pairs`: the two rows of one conflict (:func:`reciprocal_pairs`,
  :func:`contradictions`);
- :mod:`~lctgames.events.timeline`: :class:`Intervals` and the passive intervals of sorted
  rows;
- :mod:`~lctgames.events.checks`: the validation (the rules above), one named check
  each, on the encoded columns;
- :mod:`~lctgames.events.log`: the data object, :class:`EventLog`, its
  :func:`intervals` and :func:`with_horizon`;
- :mod:`~lctgames.events.readers`: :func:`read_events` (pyarrow streaming, with the
  reference readers of the standard library, :func:`read_csv_reference` and
  :func:`read_jsonl_reference`, as the definition of validity; its docstring has the
  measurements behind the choice of reader);
- :mod:`~lctgames.events.writer`: :func:`write_events`;
- :mod:`~lctgames.events.ei`: the Effectiveness Index per event, method and joint cell
  (:func:`event_ei`, :func:`summarize`, :func:`method_stats`, :func:`cell_stats`);
- :mod:`~lctgames.events.synth`: synthetic logs with known ground truth
  (:func:`synthesize`, :class:`SynthModel`, :class:`Dist`, :func:`default_model`).
"""

from __future__ import annotations

from lctgames.events.columns import (
    ALL_COLUMNS,
    EVENT_SUFFIXES,
    OPTIONAL_COLUMNS,
    REQUIRED_COLUMNS,
    Column,
)
from lctgames.events.ei import (
    CellStats,
    MethodStats,
    Summary,
    cell_stats,
    event_ei,
    method_stats,
    summarize,
)
from lctgames.events.log import EventLog, intervals, with_horizon
from lctgames.events.pairs import contradictions, reciprocal_pairs
from lctgames.events.readers import read_csv_reference, read_events, read_jsonl_reference
from lctgames.events.synth import Dist, SynthModel, default_model, synthesize
from lctgames.events.timeline import Intervals
from lctgames.events.writer import write_events

__all__ = [
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "ALL_COLUMNS",
    "EVENT_SUFFIXES",
    "Column",
    "EventLog",
    "Intervals",
    "read_events",
    "read_csv_reference",
    "read_jsonl_reference",
    "write_events",
    "intervals",
    "with_horizon",
    "reciprocal_pairs",
    "contradictions",
    "event_ei",
    "Summary",
    "summarize",
    "MethodStats",
    "CellStats",
    "method_stats",
    "cell_stats",
    "Dist",
    "SynthModel",
    "synthesize",
    "default_model",
]
