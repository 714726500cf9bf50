"""Reproducible parameter sweeps that resume where they stopped.

A sweep runs one *task* over the cartesian product of *grid axes*, with *fixed*
parameters and a number of *replicates* per grid point.  A config file (JSON or TOML)
says which::

    task = "synth-game"          # a registered task name, or "package.module:function"
    out = "synth_sweep.jsonl"    # relative to the config file (``--out`` overrides)
    seed = 20240601              # base seed (integer >= 0)
    replicates = 3               # seeds per grid point (default 1)
    imports = []                 # modules to import first (they may call register_task)

    [fixed]
    trials = 2

    [grid]
    agents = [4, 8, 16]
    minutes = [10, 30]

A task is a function ``task(params: dict, seed: int) -> dict`` returning a record of
JSON-serialisable results (numpy scalars and arrays are converted; NaN and infinities
become null).  The seed of a run is derived from the base seed, the run's parameters
and its replicate index with :class:`numpy.random.SeedSequence` (the parameters' hash and
the replicate index are its ``spawn_key``), so it does not depend on the order in which
runs execute, on the other grid points or on the number of workers.

Runs execute in this process, in local worker processes
(:class:`concurrent.futures.ProcessPoolExecutor`) or on a Dask distributed cluster
(optional extra ``lctgames[dask]``), all through one executor loop
(:func:`lctgames.sweep.executor.execute`).  The parent process
appends each finished run to the output as one JSON Lines record with a single
``write`` followed by ``fsync``, so an interrupted sweep loses no finished run; rerunning
the same config skips every run whose key (canonical JSON of parameters and seed) already
has a record, and drops a truncated last line left by a crash mid-write.  A manifest
``<out>.manifest.json`` records package versions, the config, the grid size, the base
seed and the start and finish time of every session.

Library code sweeps through the same path with :func:`run_grid` (records in memory, or in
a resumable file), so every sweep in lctgames has the same seeds, executor and records.

The package's modules, one concern each: :mod:`~lctgames.sweep.params` (a task's
parameters and their rules), :mod:`~lctgames.sweep.registry` (tasks by name),
:mod:`~lctgames.sweep.keys` (run identity and seeds), :mod:`~lctgames.sweep.config`
(configs and their runs), :mod:`~lctgames.sweep.records` (the output and manifest),
:mod:`~lctgames.sweep.executor` (the executor loop) and :mod:`~lctgames.sweep.runner`
(:func:`run_sweep`, :func:`run_grid`).  The built-in tasks are in
:mod:`lctgames.experiments` (one module per domain).
"""

from lctgames.sweep.config import (
    Run,
    SweepConfig,
    estimate_sweep,
    expand_runs,
    load_config,
    parse_config,
)
from lctgames.sweep.executor import SweepAborted
from lctgames.sweep.keys import canonical_json, fingerprint, record_key, run_key, run_seed
from lctgames.sweep.params import (
    Param,
    flag,
    list_of,
    one_of,
    predicate,
    table,
    table_of,
    text,
)
from lctgames.sweep.records import (
    MANIFEST_SUFFIX,
    manifest_path,
    read_records,
    records_table,
    scan_records,
)
from lctgames.sweep.registry import (
    BUILTIN_TASKS,
    Task,
    get_task,
    register_task,
    task_listing,
    task_names,
    tasks,
)
from lctgames.sweep.runner import SweepResult, run_grid, run_sweep

__all__ = [
    "Param",
    "predicate",
    "one_of",
    "text",
    "flag",
    "table",
    "table_of",
    "list_of",
    "estimate_sweep",
    "Task",
    "BUILTIN_TASKS",
    "SweepConfig",
    "Run",
    "SweepResult",
    "register_task",
    "get_task",
    "task_names",
    "task_listing",
    "tasks",
    "canonical_json",
    "run_seed",
    "fingerprint",
    "run_key",
    "load_config",
    "parse_config",
    "expand_runs",
    "read_records",
    "scan_records",
    "record_key",
    "records_table",
    "run_sweep",
    "run_grid",
    "manifest_path",
    "MANIFEST_SUFFIX",
    "SweepAborted",
]
