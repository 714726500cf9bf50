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
    robots = [4, 8, 16]
    minutes = [10, 30]

A task is a function ``task(params: dict, seed: int) -> dict`` returning a record of
JSON-serialisable results (numpy scalars and arrays are converted; NaN and infinities
become null).  The seed of a run is derived from the base seed, the run's parameters
and its replicate index with :class:`numpy.random.SeedSequence` (the parameters' hash and
the replicate index are its ``spawn_key``), so it does not depend on the order in which
runs execute, on the other grid points or on the number of workers.

Runs execute in local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`)
or on a Dask distributed cluster (optional extra ``lctgames[dask]``).  The parent process
appends each finished run to the output as one JSON Lines record with a single
``write`` followed by ``fsync``, so an interrupted sweep loses no finished run; rerunning
the same config skips every run whose key (canonical JSON of parameters and seed) already
has a record, and drops a truncated last line left by a crash mid-write.  A manifest
``<out>.manifest.json`` records package versions, the config, the grid size, the base
seed and the start and finish time of every session.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import json
import math
import os
import platform
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.errors import LctInputError
from lctgames.io import atomic_write_text, json_ready, read_json_file, require_file
from lctgames.progress import ProgressCallback
from lctgames.validation import COUNT, NON_NEGATIVE, POSITIVE, WEIGHT, Rule

__all__ = [
    "Param",
    "one_of",
    "text",
    "flag",
    "table",
    "list_of",
    "estimate_sweep",
    "Task",
    "SweepConfig",
    "Run",
    "SweepResult",
    "register_task",
    "register_lazy_task",
    "get_task",
    "task_names",
    "canonical_json",
    "run_seed",
    "run_key",
    "load_config",
    "parse_config",
    "expand_runs",
    "read_records",
    "record_key",
    "records_table",
    "run_sweep",
    "manifest_path",
    "SweepAborted",
]

MANIFEST_SUFFIX = ".manifest.json"
_CONFIG_KEYS = ("task", "out", "seed", "replicates", "fixed", "grid", "imports", "description")

# ---------------------------------------------------------------------------------------
# Task registry


def _kind(rule) -> str:
    return rule.what if isinstance(rule, Rule) else getattr(rule, "what", "a valid value")


@dataclass(frozen=True)
class Param:
    """One parameter of a sweep task: its default and the values it may take.

    A config's value for it is checked when the config loads, so a string where a number
    belongs, a count of 0 or an unknown choice is refused, naming the config file and the
    key, before any run, record or manifest.

    Parameters
    ----------
    default : object
        The value a run gets when the config does not set it.
    rule : Rule or callable
        A :class:`lctgames.validation.Rule` (type and range; the project's rules, so a
        sweep takes what the library and the CLI take), or ``rule(name, value)`` raising
        :class:`~lctgames.errors.LctInputError` (see :func:`one_of`, :func:`text`,
        :func:`flag`, :func:`list_of`, :func:`table`).
    nullable : bool
        ``None`` (null in JSON, omitted in TOML) is allowed: the task's own choice.
    """

    default: Any
    rule: Any
    nullable: bool = False

    def check(self, name: str, value: Any) -> None:
        """Raise :class:`~lctgames.errors.LctInputError` ``"NAME must be ..."`` for a value
        the parameter does not take."""
        if value is None:
            if not self.nullable:
                raise LctInputError(f"{name} must be {_kind(self.rule)}, got null")
            return
        if isinstance(self.rule, Rule):
            self.rule.check(name, value)
        else:
            self.rule(name, value)

    @property
    def what(self) -> str:
        """The values in words (for listings)."""
        return _kind(self.rule) + (" or null" if self.nullable else "")


def _checker(what: str, ok: Callable[[Any], bool]):
    def check(name, value):
        if not ok(value):
            raise LctInputError(f"{name} must be {what}, got {value!r:.80}")

    check.what = what
    return check


def one_of(*choices):
    """A rule: one of these values (strings, numbers).

    >>> one_of("q", "fp")("key 'fixed.learner'", "sarsa")
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: key 'fixed.learner' must be one of 'q', 'fp', got 'sarsa'
    """
    return _checker("one of " + ", ".join(map(repr, choices)), lambda v: v in choices)


def text(what: str = "a string", parse: Callable[[str], Any] | None = None):
    """A rule: a non-empty string; with ``parse`` (e.g. a selector or gain parser) the
    string must also parse (its error is reported under the key)."""
    base = _checker(what, lambda v: isinstance(v, str) and bool(v.strip()))

    def check(name, value):
        base(name, value)
        if parse is not None:
            try:
                parse(value)
            except LctInputError as exc:
                raise LctInputError(f"{name}: {exc}") from None

    check.what = what
    return check


#: A rule: true or false.
flag = _checker("true or false", lambda v: isinstance(v, bool))
#: A rule: a table (a JSON object) of named values.
table = _checker("a table of named values", lambda v: isinstance(v, Mapping))


def list_of(rule, min_len: int = 1):
    """A rule: a list of at least ``min_len`` values, each taken by ``rule``."""
    what = f"a list of {min_len} or more values, each {_kind(rule)}"

    def check(name, value):
        if not isinstance(value, list) or len(value) < min_len:
            raise LctInputError(f"{name} must be {what}, got {value!r:.80}")
        for i, v in enumerate(value):
            Param(None, rule).check(f"{name}[{i}]", v)

    check.what = what
    return check


@dataclass(frozen=True)
class Task:
    """A named sweep task.

    Attributes
    ----------
    name : str
    func : callable or None
        ``func(params, seed) -> dict``; None for a lazy entry not yet imported.
    ref : str or None
        ``"package.module:attribute"`` a lazy entry resolves to.
    defaults : dict or None
        Default value of every parameter the task accepts; None accepts any parameter.
    description : str
    preload : tuple of str
        Modules the task imports, imported once in the parent before local worker
        processes are forked so that each worker does not import them again.
    params : dict of str to Param, or None
        The task's parameter schema (defaults, types, ranges); None: only
        ``defaults``, whose values are not checked.
    check : callable or None
        ``check(params)`` for one run's full parameters: builds what the task would
        build (configs, selectors) without running, raising
        :class:`~lctgames.errors.LctInputError` for combinations the keys' rules cannot
        see (a selector naming a method the run does not simulate).
    estimate : callable or None
        ``estimate(params)`` -> :class:`lctgames.budget.Estimate` of one run.
    """

    name: str
    func: Callable | None
    ref: str | None = None
    defaults: Mapping | None = None
    description: str = ""
    preload: tuple[str, ...] = ()
    params: Mapping[str, Param] | None = None
    check: Callable[[dict], Any] | None = None
    estimate: Callable[[dict], Any] | None = None


_REGISTRY: dict[str, Task] = {}


class SweepAborted(RuntimeError):
    """The sweep could not go on (a worker process died); finished runs are recorded."""


def register_task(
    name: str,
    *,
    params: Mapping[str, Param] | None = None,
    defaults: Mapping | None = None,
    description: str | None = None,
    preload: Iterable[str] = (),
    check: Callable[[dict], Any] | None = None,
    estimate: Callable[[dict], Any] | None = None,
):
    """Decorator registering ``func(params: dict, seed: int) -> dict`` as sweep task ``name``.

    Parameters
    ----------
    name : str
        The name a config's ``task`` key uses.
    params : mapping of str to Param, optional
        The task's parameters: default and rule of each (:class:`Param`).  The task
        receives the defaults updated with the run's parameters; a config naming any
        other parameter, or a value a rule refuses, is rejected when it loads.
    defaults : mapping, optional
        Defaults only, without rules (older form; ``params`` wins).  Without either, any
        parameter is passed through.
    description : str, optional
        One line for listings; default: the first line of the function's docstring.
    preload : iterable of str, optional
        Modules the task imports lazily; a local sweep imports them before starting its
        worker processes (which then share them instead of importing them each).
    check : callable, optional
        ``check(params)``: validate one run's full parameters without running it
        (:attr:`Task.check`).
    estimate : callable, optional
        ``estimate(params)``: memory and time of one run (:attr:`Task.estimate`), so a
        sweep too large for the limits of :mod:`lctgames.budget` stops before it starts.

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.

    Examples
    --------
    >>> from lctgames.validation import POSITIVE
    >>> @register_task("square-demo", params={"x": Param(1.0, POSITIVE)})
    ... def square(params, seed):
    ...     return {"y": params["x"] ** 2}
    >>> get_task("square-demo").defaults
    {'x': 1.0}
    """

    def decorate(func: Callable) -> Callable:
        if not callable(func):
            raise TypeError(f"a sweep task must be callable, got {type(func).__name__}")
        doc = (func.__doc__ or "").strip().splitlines()
        desc = description if description is not None else (doc[0] if doc else "")
        _REGISTRY[name] = _make_task(
            name, func, None, desc, preload, params, defaults, check, estimate
        )
        return func

    return decorate


def _make_task(name, func, ref, description, preload, params, defaults, check, estimate):
    """A :class:`Task`; with a schema its defaults come from the schema."""
    if params is not None:
        params = dict(params)
        for key, par in params.items():
            if not isinstance(par, Param):
                raise TypeError(f"sweep task {name!r}: parameter {key!r} must be a Param")
        defaults = {k: par.default for k, par in params.items()}
    return Task(
        name, func, ref, None if defaults is None else dict(defaults), description,
        tuple(preload), params, check, estimate,
    )  # fmt: skip


def register_lazy_task(name: str, ref: str, description: str = "") -> None:
    """Register task ``name`` as ``"package.module:attribute"``, imported on first use.

    The module is imported only when a sweep uses the task.  If importing it registers a
    task of the same name (with :func:`register_task`), that registration is used;
    otherwise the attribute is the task function, whose optional attributes declare what
    :func:`register_task` takes: ``sweep_params`` (a dict of :class:`Param`; or
    ``sweep_defaults``, defaults only), ``sweep_check``, ``sweep_estimate`` and
    ``sweep_preload``.
    """
    _check_ref(ref)
    _REGISTRY[name] = Task(name, None, ref, None, description)


def task_names() -> list[str]:
    """Names of the registered tasks (lazy ones included), sorted."""
    return sorted(_REGISTRY)


def _check_ref(ref: str) -> tuple[str, str]:
    module, sep, attr = str(ref).partition(":")
    if not sep or not module or not attr:
        raise ValueError(f"a task reference must look like 'package.module:function', got {ref!r}")
    return module, attr


def _resolve_ref(name: str, ref: str, where: str) -> Task:
    module_name, attr = _check_ref(ref)
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise LctInputError(
            f"{where}: task {name!r} needs {ref}, which is not available: {exc}"
        ) from None
    registered = _REGISTRY.get(name)
    if registered is not None and registered.func is not None and registered.ref is None:
        return registered  # the module registered itself
    obj = module
    for part in attr.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            raise LctInputError(
                f"{where}: task {name!r} needs {ref}, which is not available: module "
                f"{module_name!r} has no attribute {attr!r} (not in this version of it?)"
            )
    if not callable(obj):
        raise LctInputError(f"{where}: task {name!r}: {ref} is not a function")
    doc = (obj.__doc__ or "").strip().splitlines()
    return _make_task(
        name, obj, ref, doc[0] if doc else "", getattr(obj, "sweep_preload", ()),
        getattr(obj, "sweep_params", None), getattr(obj, "sweep_defaults", None),
        getattr(obj, "sweep_check", None), getattr(obj, "sweep_estimate", None),
    )  # fmt: skip


def get_task(name: str, where: str = "<config>") -> Task:
    """The task called ``name`` (a registered name or ``"package.module:function"``),
    importing a lazy entry's module now.

    Raises
    ------
    LctInputError
        For an unknown name or a lazy entry whose module or attribute is not available;
        the message starts with ``where`` (the config file and key).
    """
    if not isinstance(name, str) or not name:
        raise LctInputError(f"{where}: the task must be a non-empty string, got {name!r}")
    task = _REGISTRY.get(name)
    if task is None:
        if ":" in name:
            return _resolve_ref(name, name, where)
        raise LctInputError(
            f"{where}: unknown task {name!r}; known tasks: {', '.join(task_names())} "
            "(or give 'package.module:function')"
        )
    if task.func is None:
        resolved = _resolve_ref(name, task.ref, where)
        if resolved.ref is not None:  # keep the lazy entry lazy in the registry
            from dataclasses import replace

            return replace(resolved, name=name, ref=task.ref)
        return resolved
    return task


# ---------------------------------------------------------------------------------------
# Keys and seeds


def canonical_json(obj) -> str:
    """Compact JSON with sorted keys: the same data always gives the same text."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def run_seed(base_seed: int, params: Mapping, replicate: int) -> int:
    """The seed of one run: a child of ``base_seed`` identified by its parameters.

    ``SeedSequence(base_seed, spawn_key=(sha256 words of the canonical parameters...,
    replicate))`` generates a 63-bit integer, so the seed depends only on these three
    things, never on the order runs execute in or on the rest of the grid.

    Parameters
    ----------
    base_seed : int
        >= 0.
    params : mapping
        The run's parameters (JSON-serialisable).
    replicate : int
        Replicate index (>= 0).

    Returns
    -------
    int
        In ``[0, 2**63)``.
    """
    digest = hashlib.sha256(canonical_json(dict(params)).encode("utf-8")).digest()
    words = np.frombuffer(digest, dtype="<u4").tolist()
    ss = np.random.SeedSequence(int(base_seed), spawn_key=(*words, int(replicate)))
    return int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def run_key(params: Mapping, seed: int) -> str:
    """The identity of a run: canonical JSON of its parameters and seed."""
    return canonical_json({"params": dict(params), "seed": int(seed)})


def record_key(record: Mapping) -> str:
    """The run key of a record read from a sweep's output."""
    return run_key(record["params"], record["seed"])


# ---------------------------------------------------------------------------------------
# Config


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep config.

    Attributes
    ----------
    source : str
        The config file (or ``"<config>"``).
    task : Task
        The resolved task.
    fixed : dict
        Parameters shared by every run.
    grid : dict of str to list
        Axes in the order given; the runs are their cartesian product.
    base_seed : int
    replicates : int
    out : Path or None
        Output file (relative paths resolved against the config file's folder).
    imports : tuple of str
    raw : dict
        The config as read (for the manifest).
    """

    source: str
    task: Task
    fixed: dict
    grid: dict
    base_seed: int
    replicates: int
    out: Path | None
    imports: tuple[str, ...] = ()
    raw: dict = field(default_factory=dict)

    @property
    def points(self) -> int:
        """Number of grid points (product of the axis lengths; 1 without axes)."""
        return math.prod(len(v) for v in self.grid.values())

    @property
    def size(self) -> int:
        """Number of runs: grid points times replicates."""
        return self.points * self.replicates


def _is_int(x) -> bool:
    return isinstance(x, int | np.integer) and not isinstance(x, bool)


def parse_config(data: Mapping, source: str = "<config>", base_dir: Path | None = None):
    """Validate a config mapping (as read from JSON or TOML) into a :class:`SweepConfig`.

    Imports the modules of ``imports`` and resolves the task (lazy entries included), so
    that every mistake shows before anything runs.

    Raises
    ------
    LctInputError
        Naming ``source`` and the key: unknown key, unknown task, unknown parameter, an
        axis that is not a non-empty list or repeats a value, a bad seed or replicate
        count, a value that is not JSON data.
    """
    if not isinstance(data, Mapping):
        raise LctInputError(f"{source}: a sweep config must be a table/object of keys")
    unknown = [k for k in data if k not in _CONFIG_KEYS]
    if unknown:
        raise LctInputError(
            f"{source}: unknown key {unknown[0]!r}; a sweep config has {', '.join(_CONFIG_KEYS)}"
        )
    if "task" not in data:
        raise LctInputError(f"{source}: missing key 'task' (the task to run)")
    imports = data.get("imports", [])
    if not isinstance(imports, list) or not all(isinstance(m, str) and m for m in imports):
        raise LctInputError(f"{source}: key 'imports' must be a list of module names")
    for module in imports:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise LctInputError(
                f"{source}: key 'imports': cannot import {module!r}: {exc}"
            ) from None
    task = get_task(data["task"], f"{source}: key 'task'")

    seed = data.get("seed", 0)
    if not _is_int(seed) or seed < 0:
        raise LctInputError(f"{source}: key 'seed' must be an integer >= 0, got {seed!r}")
    replicates = data.get("replicates", 1)
    if not _is_int(replicates) or replicates < 1:
        raise LctInputError(
            f"{source}: key 'replicates' must be an integer >= 1, got {replicates!r}"
        )
    fixed = data.get("fixed", {})
    if not isinstance(fixed, Mapping):
        raise LctInputError(f"{source}: key 'fixed' must be a table of parameter values")
    grid = data.get("grid", {})
    if not isinstance(grid, Mapping):
        raise LctInputError(f"{source}: key 'grid' must be a table of parameter lists")

    def check_param(section, name, value):
        where = f"{source}: key '{section}.{name}'"
        if task.defaults is not None and name not in task.defaults:
            known = ", ".join(sorted(task.defaults)) or "none"
            raise LctInputError(
                f"{where}: unknown parameter {name!r} of task {task.name!r}; known: {known}"
            )
        try:
            canonical_json(value)
        except (TypeError, ValueError) as exc:
            raise LctInputError(f"{where}: not JSON data ({exc})") from None
        if task.params is not None:
            task.params[name].check(where, value)

    for name, value in fixed.items():
        check_param("fixed", name, value)
    axes = {}
    for name, values in grid.items():
        where = f"{source}: key 'grid.{name}'"
        if not isinstance(values, list) or not values:
            raise LctInputError(
                f"{where}: a grid axis must be a non-empty list of values, got {values!r}"
            )
        if name in fixed:
            raise LctInputError(f"{where}: parameter {name!r} is both fixed and a grid axis")
        for v in values:
            check_param("grid", name, v)
        texts = [canonical_json(v) for v in values]
        repeated = next((t for t in texts if texts.count(t) > 1), None)
        if repeated is not None:
            raise LctInputError(f"{where}: the axis repeats the value {repeated}")
        axes[name] = list(values)

    out = data.get("out")
    if out is not None:
        if not isinstance(out, str) or not out:
            raise LctInputError(f"{source}: key 'out' must be a file path, got {out!r}")
        out = Path(out)
        if not out.is_absolute() and base_dir is not None:
            out = base_dir / out
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise LctInputError(f"{source}: key 'description' must be a string")
    config = SweepConfig(
        source, task, dict(fixed), axes, int(seed), int(replicates), out, tuple(imports), dict(data)
    )
    if task.check is not None:
        _check_points(config)
    return config


def _check_run(task: Task, params: dict) -> str | None:
    """The message of the task's check for one run's full parameters, or None if valid."""
    try:
        task.check(params)
    except (LctInputError, TypeError, ValueError, KeyError) as exc:
        return str(exc)
    return None


def _check_points(config: SweepConfig) -> None:
    """Every grid point through the task's check (:attr:`Task.check`), naming the key at
    fault: the one whose value, put back to its default, makes the point valid."""
    task = config.task
    defaults = dict(task.defaults or {})
    names = list(config.grid)
    seen: set[str] = set()
    for values in itertools.product(*(config.grid[n] for n in names)):
        given = {**config.fixed, **dict(zip(names, values, strict=True))}
        params = {**defaults, **given}
        msg = _check_run(task, params)
        if msg is None:
            continue
        for key, value in given.items():
            if key in defaults and _check_run(task, {**params, key: defaults[key]}) is None:
                section = "grid" if key in config.grid else "fixed"
                raise LctInputError(
                    f"{config.source}: key '{section}.{key}' = {canonical_json(value)}: {msg}"
                )
        point = canonical_json(given)
        if point not in seen:
            raise LctInputError(f"{config.source}: the run with {point}: {msg}")
        seen.add(point)


#: Memory of one expanded run (its Run record, parameters and key), measured ~0.6 kB.
_RUN_BYTES = 1000.0
#: Memory of one local worker process beyond its run: 2.3 MB of private pages measured
#: right after the fork, and an allowance for the parent's pages it copies as it runs
#: (reference counts write to shared pages).
_WORKER_BYTES = 20e6


def estimate_sweep(config: SweepConfig, workers: int = 1, recorded: Iterable[Mapping] = ()):
    """Memory and time of a sweep's runs not yet recorded, ``workers`` at a time.

    The task's per-run estimate (:attr:`Task.estimate`; none: only the memory of the run
    list) of every grid point, times its replicates still to do (``recorded``: the
    output's records), added up with :func:`lctgames.budget.total`.  Grid points are
    visited, not runs, so a billion replicates are estimated without listing them.

    Returns
    -------
    lctgames.budget.Estimate
    """
    from lctgames import budget

    done: dict[str, int] = {}
    for rec in recorded:
        key = canonical_json(rec.get("params", {}))
        done[key] = done.get(key, 0) + 1
    defaults = dict(config.task.defaults or {})
    names = list(config.grid)
    seconds, sizes, todo = 0.0, [], 0.0
    p = max(1, min(int(workers), config.size))  # no more workers than runs are started
    for values in itertools.product(*(config.grid[n] for n in names)):
        params = {**config.fixed, **dict(zip(names, values, strict=True))}
        left = max(0, config.replicates - done.get(canonical_json(params), 0))
        if not left:
            continue
        todo += left
        if config.task.estimate is not None:
            one = config.task.estimate({**defaults, **params})
            seconds += one.seconds * left
            sizes.append((one.bytes, left))  # (memory of a run, how many such runs)
    # the p largest runs at once: count multiplicities, never list the runs
    memory, slots = 0.0, p
    for size, count in sorted(sizes, reverse=True):
        memory += size * min(count, slots)
        slots -= min(count, slots)
        if not slots:
            break
    what = (
        f"{config.source}: {config.size} run(s) of task {config.task.name!r}"
        + (f" ({todo:.0f} to do)" if todo < config.size else "")
        + (f", {p} at a time" if p > 1 else "")
    )
    workers_memory = _WORKER_BYTES * p if p > 1 else 0.0
    memory += _RUN_BYTES * config.size + workers_memory
    return budget.Estimate(what, memory, seconds / p, f"{todo:.3g} runs")


def load_config(path: str | Path) -> SweepConfig:
    """Read and validate a sweep config file (``.json`` or ``.toml``).

    Relative ``out`` and the modules of ``imports`` are resolved as in
    :func:`parse_config`; relative ``out`` paths are taken from the config file's folder.

    Raises
    ------
    LctInputError
        For a missing or unreadable file, bad JSON/TOML, or an invalid config.
    """
    path = require_file(path, "sweep config file")
    suffix = path.suffix.lower()
    try:
        if suffix == ".toml":
            import tomllib

            with open(path, "rb") as fh:
                data = tomllib.load(fh)
        elif suffix == ".json":
            data = read_json_file(path, "sweep config")
        else:
            raise LctInputError(f"{path}: unknown config type {suffix!r}: expected .json or .toml")
    except UnicodeDecodeError as exc:
        raise LctInputError(f"{path}: not UTF-8 text ({exc.reason})") from None
    except ValueError as exc:  # tomllib.TOMLDecodeError
        if isinstance(exc, LctInputError):
            raise
        raise LctInputError(f"{path}: bad TOML: {exc}") from None
    return parse_config(data, str(path), path.parent)


# ---------------------------------------------------------------------------------------
# Runs


@dataclass(frozen=True)
class Run:
    """One run of a sweep: a grid point, a replicate index and its derived seed."""

    index: int
    params: dict
    replicate: int
    seed: int
    key: str


def expand_runs(config: SweepConfig) -> list[Run]:
    """Every run of a sweep, in grid order (last axis fastest, replicates innermost)."""
    runs = []
    names = list(config.grid)
    for values in itertools.product(*(config.grid[n] for n in names)):
        params = {**config.fixed, **dict(zip(names, values, strict=True))}
        for r in range(config.replicates):
            seed = run_seed(config.base_seed, params, r)
            runs.append(Run(len(runs), params, r, seed, run_key(params, seed)))
    return runs


def _execute(func: Callable, params: dict, seed: int) -> tuple[dict, float]:
    """Run one task (in a worker); returns its JSON-ready result and wall time."""
    t0 = time.perf_counter()
    result = func(dict(params), int(seed))
    wall = time.perf_counter() - t0
    if not isinstance(result, Mapping):
        raise TypeError(f"a sweep task must return a dict, got {type(result).__name__}")
    return json_ready(result, "result"), wall


def _worker_init(parent: int) -> None:
    """Initialise a local worker process.

    Ctrl-C goes to the whole process group: only the parent handles it.  A worker whose
    parent died (killed) exits too, instead of running on unrecorded as an orphan.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="lctgames-sweep-orphan-watch", daemon=True).start()


def _interrupt(signum, frame):
    # SIGTERM stops a sweep like Ctrl-C: workers stopped, manifest marked interrupted.
    raise KeyboardInterrupt(f"signal {signum}")


# ---------------------------------------------------------------------------------------
# Output: records and manifest


def manifest_path(out: str | Path) -> Path:
    """The manifest next to a sweep output: ``<out>.manifest.json``."""
    out = Path(out)
    return out.with_name(out.name + MANIFEST_SUFFIX)


def _scan(data: bytes, source: str):
    """Parse JSON Lines bytes; returns (records, bytes of complete lines, truncated?)."""
    end = data.rfind(b"\n") + 1
    truncated = end < len(data)
    records = []
    for lineno, line in enumerate(data[:end].split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise LctInputError(
                f"{source}, line {lineno}: not a JSON record ({exc}); the sweep output is "
                "corrupt beyond a truncated last line"
            ) from None
        if (
            not isinstance(rec, dict)
            or not isinstance(rec.get("params"), dict)
            or not _is_int(rec.get("seed"))
        ):
            raise LctInputError(
                f"{source}, line {lineno}: not a sweep record (needs 'params' and 'seed')"
            )
        records.append(rec)
    return records, end, truncated


def read_records(path: str | Path) -> list[dict]:
    """The records of a sweep output, in the order they finished.

    A truncated last line (a crash mid-write) is ignored with a warning; the file is not
    modified (a resumed sweep repairs it).

    Raises
    ------
    LctInputError
        For a corrupt line other than the last, or a line that is not a sweep record.
    """
    path = Path(path)
    records, _, truncated = _scan(path.read_bytes(), str(path))
    if truncated:
        warnings.warn(f"{path}: ignoring a truncated last line", stacklevel=2)
    return records


def _flatten(d: Mapping, prefix: str, out: dict) -> None:
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping) and v:
            _flatten(v, name + ".", out)
        else:
            out[name] = v


def records_table(records) -> dict[str, list]:
    """Sweep records as columns, for analysis and plots.

    Parameters
    ----------
    records : path or iterable of dict
        A sweep output file (read with :func:`read_records`) or its records.

    Returns
    -------
    dict of str to list
        One equally long list per field, in record order; nested tables become dotted
        names (``"params.robots"``, ``"result.n_ess"``; a result's ``{"ess": [...]}``
        stays a list value).  A field missing from a record is None there.

    Examples
    --------
    >>> t = records_table([{"params": {"n": 2}, "seed": 1, "result": {"k": 3}}])
    >>> t["params.n"], t["result.k"]
    ([2], [3])
    """
    if isinstance(records, str | os.PathLike):
        records = read_records(records)
    rows = []
    for rec in records:
        flat = {}
        _flatten(rec, "", flat)
        rows.append(flat)
    names = list(dict.fromkeys(k for row in rows for k in row))
    return {k: [row.get(k) for row in rows] for k in names}


def _versions(extra: Iterable[str] = ()) -> dict:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in ("lctgames", "numpy", "scipy", "nashpy", *extra):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


class _Output:
    """The output file, opened for appends and locked against a second writer."""

    def __init__(self, path: Path):
        self.path = path
        self.fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            fcntl = None
        if fcntl is not None:
            try:
                fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(self.fd)
                raise LctInputError(
                    f"{path}: another sweep is writing to this file; wait for it or use "
                    "another --out"
                ) from None

    def load(self) -> tuple[list[dict], bool]:
        """Existing records; a truncated last line is cut off the file (returns True)."""
        size = os.fstat(self.fd).st_size
        data = os.pread(self.fd, size, 0) if size else b""
        records, end, truncated = _scan(data, str(self.path))
        if truncated:
            os.ftruncate(self.fd, end)
            os.fsync(self.fd)
        return records, truncated

    def append(self, record: dict) -> None:
        """Write one record as one line with a single write, then fsync."""
        line = (canonical_json(record) + "\n").encode("utf-8")
        n = os.write(self.fd, line)
        if n != len(line):  # disk full: the next resume drops this partial line
            raise OSError(f"{self.path}: short write ({n} of {len(line)} bytes)")
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)


@dataclass(frozen=True)
class SweepResult:
    """What one :func:`run_sweep` call did.

    Attributes
    ----------
    out, manifest : Path
    total : int
        Runs in the grid.
    skipped : int
        Runs that already had a record.
    ran : int
        Runs finished and recorded in this session.
    failed : tuple of (Run, str)
        Runs whose task raised, with the error; they have no record and run again on
        the next resume.
    elapsed : float
        Wall time of this session in seconds.
    backend : str
    """

    out: Path
    manifest: Path
    total: int
    skipped: int
    ran: int
    failed: tuple
    elapsed: float
    backend: str

    @property
    def complete(self) -> bool:
        """True when every run of the grid has a record."""
        return self.skipped + self.ran == self.total


def _manifest(config, out, runs_total, sessions, records, status) -> dict:
    return {
        "format": "lctgames-sweep-manifest/1",
        "config_file": config.source,
        "config": config.raw,
        "task": config.task.name,
        "task_ref": config.task.ref
        or f"{config.task.func.__module__}:{config.task.func.__qualname__}",
        "out": str(out),
        "task_defaults": config.task.defaults,
        "grid_axes": {k: len(v) for k, v in config.grid.items()},
        "grid_points": config.points,
        "replicates": config.replicates,
        "runs": runs_total,
        "base_seed": config.base_seed,
        "seed_derivation": "SeedSequence(base_seed, spawn_key=(sha256 uint32 words of "
        "canonical params JSON..., replicate)).generate_state(1, uint64) >> 1",
        "records": records,
        "status": status,
        "started": sessions[0]["started"],
        "finished": sessions[-1].get("finished") if status == "complete" else None,
        "sessions": sessions,
    }


def _previous_sessions(path: Path) -> list:
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
        sessions = old.get("sessions", [])
        return sessions if isinstance(sessions, list) else []
    except (OSError, ValueError, AttributeError):
        return []


# ---------------------------------------------------------------------------------------
# Backends


def _run_local(task, defaults, todo, workers, handle):
    func = task.func
    if workers == 0:  # in this process, one after another
        for run in todo:
            try:
                outcome = _execute(func, {**defaults, **run.params}, run.seed)
            except Exception as exc:  # noqa: BLE001 - a task's failure is reported per run
                handle(run, None, exc)
            else:
                handle(run, outcome, None)
        return
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    if not todo:
        return
    for module in task.preload:  # forked workers inherit what the parent imported
        importlib.import_module(module)
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(todo)) or 1, initializer=_worker_init, initargs=(os.getpid(),)
    )
    pending = {}
    it = iter(todo)
    try:

        def fill():
            # A bounded number of runs in flight keeps memory flat for large grids.
            while len(pending) < 2 * workers:
                run = next(it, None)
                if run is None:
                    return
                params = {**defaults, **run.params}
                pending[pool.submit(_execute, func, params, run.seed)] = run

        fill()
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                run = pending.pop(fut)
                try:
                    outcome = fut.result()
                except BrokenProcessPool:
                    raise SweepAborted(
                        f"a worker process died (crashed or killed, e.g. out of memory) while "
                        f"running run {run.index} {canonical_json(run.params)} seed {run.seed}; "
                        "the finished runs are recorded, rerun to resume"
                    ) from None
                except Exception as exc:  # noqa: BLE001
                    handle(run, None, exc)
                else:
                    handle(run, outcome, None)
            fill()
    except BaseException:
        for fut in pending:
            fut.cancel()
        # Stop the workers now (their runs are lost anyway: nothing half-done is written),
        # then let the executor notice and shut down cleanly.
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _dask_client(scheduler):
    try:
        from distributed import Client
    except ImportError:
        raise LctInputError(
            "--scheduler needs dask.distributed, which is not installed: "
            "pip install 'lctgames[dask]'"
        ) from None
    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(str(scheduler), timeout="10s"), True
    except (OSError, TimeoutError, ValueError, TypeError) as exc:  # ValueError: no address
        raise LctInputError(f"cannot connect to the Dask scheduler {scheduler}: {exc}") from None


def _run_dask(func, defaults, todo, client, handle):
    from distributed import as_completed

    threads = sum(client.nthreads().values()) or 1
    limit = max(4, 2 * threads)
    it = iter(todo)
    runs = {}
    futures = {}
    queue = as_completed()

    def submit():
        run = next(it, None)
        if run is None:
            return
        key = f"lctgames-sweep-{run.index}-{run.seed:x}"
        params = {**defaults, **run.params}
        fut = client.submit(_execute, func, params, run.seed, key=key, pure=False)
        runs[key] = run
        futures[key] = fut
        queue.add(fut)

    for _ in range(limit):
        submit()
    try:
        for fut in queue:
            run = runs.pop(fut.key)
            futures.pop(fut.key)
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001
                handle(run, None, exc)
            else:
                handle(run, outcome, None)
            fut.release()
            submit()
    except BaseException:
        client.cancel(list(futures.values()))
        raise


# ---------------------------------------------------------------------------------------
# The sweep


def run_sweep(
    config: SweepConfig,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler=None,
    progress: ProgressCallback | None = None,
    log: Callable[[str], None] | None = None,
) -> SweepResult:
    """Run every run of ``config`` that has no record yet, appending one record per run.

    Parameters
    ----------
    config : SweepConfig
        From :func:`load_config` or :func:`parse_config`.
    out : path, optional
        Output JSON Lines file; default: the config's ``out``.
    workers : int, optional
        Local worker processes (default ``os.cpu_count()``); 0 runs the tasks in this
        process.  Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        Address of a Dask distributed scheduler (or a connected client): runs go to the
        cluster instead.  The task function must be importable on the workers.
    progress : callable, optional
        ``progress(done, total)`` in runs (runs recorded earlier count as done), e.g. a
        :class:`lctgames.progress.ProgressBar`.
    log : callable, optional
        Receives one-line notes (resume, repairs, failures); default: print to stderr
        (give ``ProgressBar.write`` to keep a bar intact).

    Returns
    -------
    SweepResult

    Raises
    ------
    LctInputError
        No output path, its folder missing, the output holds another task's records or
        is corrupt, another sweep is writing it, or Dask is missing or unreachable.
    lctgames.budget.BudgetError
        The runs still to do would need more memory or time than the limits of
        :mod:`lctgames.budget` allow (for a task with an estimate; nothing is written).
    SweepAborted
        A local worker process died (the finished runs are recorded).
    KeyboardInterrupt
        On Ctrl-C or SIGTERM (the finished runs are recorded; the manifest says
        "interrupted").

    Notes
    -----
    Each record is ``{"task", "params", "replicate", "seed", "result", "wall_time",
    "finished"}`` (``wall_time`` and ``finished`` vary between reruns).  A run whose task
    raises gets no record; it is reported in ``failed`` and retried on the next call.
    """
    if log is None:

        def log(msg):
            print(msg, file=sys.stderr)

    out = Path(out) if out is not None else config.out
    if out is None:
        raise LctInputError(f"{config.source}: no output file: set key 'out' or pass --out")
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise LctInputError(f"{out}: folder {folder} does not exist")
    if isinstance(progress, bool):
        raise TypeError(
            "run_sweep(progress=...) takes a progress(done, total) callback such as "
            "lctgames.progress.ProgressBar(...), not a bool"
        )
    if workers is None:
        workers = os.cpu_count() or 1
    if _is_int(workers) is False or workers < 0:
        raise LctInputError(f"workers must be an integer >= 0, got {workers!r}")

    client = None
    own_client = False
    if scheduler is not None:
        client, own_client = _dask_client(scheduler)
        backend = f"dask:{client.scheduler.address}"
    else:
        backend = "in-process" if workers == 0 else f"local:{workers}"

    # the runs still to do must fit the limits, before they are listed and before a file
    # is created or touched
    recorded = _scan(out.read_bytes(), str(out))[0] if out.is_file() else []
    estimate_sweep(config, workers or 1, recorded).require()
    runs = expand_runs(config)
    keys = {r.key for r in runs}
    mpath = manifest_path(out)
    try:
        output = _Output(out)
    except BaseException:
        if own_client:
            client.close()
        raise
    t0 = time.perf_counter()
    try:
        records, repaired = output.load()
        if repaired:
            log(f"{out}: dropped a truncated last line (a run interrupted mid-write)")
        other = {r.get("task") for r in records} - {config.task.name}
        if other:
            raise LctInputError(
                f"{out}: holds records of task {sorted(map(str, other))[0]!r}, not "
                f"{config.task.name!r}; use another --out"
            )
        done = set()
        for rec in records:
            k = record_key(rec)
            if k in done:
                log(f"{out}: duplicate record for {k} (kept the first)")
            done.add(k)
        stray = len(done - keys)
        if stray:
            log(f"{out}: {stray} record(s) are not runs of this grid (kept)")
        todo = [r for r in runs if r.key not in done]
        skipped = len(runs) - len(todo)
        if skipped:
            log(f"{out}: resuming, {skipped} of {len(runs)} runs already recorded")

        extra = ("dask", "distributed") if client is not None else ()
        session = {
            "started": _now(),
            "finished": None,
            "backend": backend,
            "config_sha256": hashlib.sha256(canonical_json(config.raw).encode()).hexdigest(),
            "host": platform.node(),
            "versions": _versions(extra),
            "skipped": skipped,
            "ran": 0,
            "failed": 0,
            "status": "running",
        }
        sessions = [*_previous_sessions(mpath), session]
        n_records = len(records)

        def write_manifest(status):
            atomic_write_text(
                mpath,
                json.dumps(_manifest(config, out, len(runs), sessions, n_records, status), indent=2)
                + "\n",
            )

        write_manifest("running")
        failed = []
        task_name = config.task.name

        def handle(run, outcome, exc):
            nonlocal n_records
            if exc is not None:
                failed.append((run, f"{type(exc).__name__}: {exc}"))
                if len(failed) <= 3:
                    emit(f"run {run.index} (seed {run.seed}) failed: {type(exc).__name__}: {exc}")
            else:
                result, wall = outcome
                output.append(
                    {
                        "task": task_name,
                        "params": run.params,
                        "replicate": run.replicate,
                        "seed": run.seed,
                        "result": result,
                        "wall_time": round(wall, 6),
                        "finished": _now(),
                    }
                )
                n_records += 1
                session["ran"] += 1
            finished[0] += 1
            if progress is not None:
                progress(finished[0], len(runs))

        status = "interrupted"
        old_term = None
        if threading.current_thread() is threading.main_thread():
            old_term = signal.signal(signal.SIGTERM, _interrupt)
        try:
            finished = [skipped]
            emit = log
            if progress is not None:
                progress(skipped, len(runs))
            defaults = dict(config.task.defaults or {})
            if client is not None:
                _run_dask(config.task.func, defaults, todo, client, handle)
            else:
                _run_local(config.task, defaults, todo, workers, handle)
            status = "complete" if not failed else "incomplete"
        finally:
            if old_term is not None:
                signal.signal(signal.SIGTERM, old_term)
            session["finished"] = _now()
            session["failed"] = len(failed)
            session["status"] = status
            write_manifest(status)
    finally:
        output.close()
        if own_client:
            client.close()
    if len(failed) > 3:
        log(f"... {len(failed)} runs failed in all")
    return SweepResult(
        out, mpath, len(runs), skipped, session["ran"], tuple(failed),
        time.perf_counter() - t0, backend,
    )  # fmt: skip


# ---------------------------------------------------------------------------------------
# Built-in tasks


def _is_list(v) -> bool:
    return isinstance(v, list)


def _family(name: str):
    from lctgames.synth import Dist

    return Dist(name, 1.0, 0.0)


def _gain_spec(text: str):
    from lctgames.gains import Gain

    return Gain.from_spec(text)


#: Parameters of the synth-game task.
SYNTH_GAME_PARAMS = {
    "robots": Param(10, Rule(integer=True, low=2)),
    "trials": Param(1, COUNT),
    "minutes": Param(20.0, POSITIVE),
    "weight": Param(1.0, WEIGHT),
    "game": Param("neg-ei", one_of("neg-ei", "payoff")),
    "gain": Param("identity", text("a gain (identity, linear:K, power:E, ...)", _gain_spec)),
    "family": Param(None, text("a distribution family (lctgames.synth.Dist)", _family), True),
    "cv": Param(None, NON_NEGATIVE, nullable=True),
    # a list of method probabilities, or one per robot: checked by _synth_setup
    "strategy": Param(None, _checker("a list of method probabilities", _is_list), True),
}
SYNTH_GAME_DEFAULTS = {k: par.default for k, par in SYNTH_GAME_PARAMS.items()}


def _synth_setup(params: dict):
    """The synth-game run's model and horizon (what the task and its check build)."""
    from dataclasses import replace

    from lctgames.synth import _strategy_matrix, default_model

    model = default_model()
    if params["family"] is not None:
        model = replace(model, family=params["family"])
    if params["cv"] is not None:
        model = replace(model, cv=float(params["cv"]))
    if params["strategy"] is not None:
        _strategy_matrix(params["strategy"], int(params["robots"]), len(model.methods))
    return model, 60.0 * float(params["minutes"])


def _synth_estimate(params: dict):
    from lctgames import budget

    model, horizon = _synth_setup(params)
    cycle = float((model.active + model.passive).min())
    return budget.synthetic_log(params["robots"], params["trials"], horizon, cycle)


def _mix(p, methods) -> dict:
    return {m: float(x) for m, x in zip(methods, p, strict=True)}


_GAME_MODULES = ("lctgames.ei", "lctgames.equilibria", "lctgames.lct", "lctgames.synth")


@register_task(
    "synth-game",
    params=SYNTH_GAME_PARAMS,
    preload=_GAME_MODULES,
    check=_synth_setup,
    estimate=_synth_estimate,
)
def synth_game_task(params: dict, seed: int) -> dict:
    """Synthetic events -> per-cell EI -> LCT game -> its equilibria and ESS.

    Draws an event log from :func:`lctgames.synth.default_model` (``family`` and ``cv``
    override the model's noise) for ``robots`` robots over ``trials`` trials of
    ``minutes`` minutes, builds the ``game`` ("neg-ei" or "payoff") with
    :func:`lctgames.lct.lct_games`, and finds its equilibria.  The ESS of the game built
    from the model's true means are recorded alongside, with ``ess_error``: the largest
    total-variation distance from a true ESS to the nearest estimated one (null when
    either set is empty).
    """
    from lctgames.ei import cell_stats
    from lctgames.equilibria import nash_equilibria
    from lctgames.games import MatrixGame
    from lctgames.lct import lct_games, reduced_payoff
    from lctgames.synth import synthesize

    for key in ("game", "weight"):  # library callers skip parse_config
        SYNTH_GAME_PARAMS[key].check(f"parameter {key!r}", params[key])
    model, horizon = _synth_setup(params)
    weight = float(params["weight"])
    log = synthesize(
        model,
        robots=params["robots"],
        horizon=horizon,
        trials=params["trials"],
        strategy=params["strategy"],
        seed=seed,
    )
    cells = cell_stats(log, weight=weight, methods=model.methods)  # the model's order
    games = lct_games(cells, horizon=horizon, gain=params["gain"])
    game = games.neg_ei if params["game"] == "neg-ei" else games.payoff
    eqs = nash_equilibria(game)

    if params["game"] == "neg-ei":
        true_A = -model.true_ei(weight)
    else:
        cycle = model.active + model.passive
        true_A = reduced_payoff(
            horizon, cycle, model.passive, model.cost, gain=params["gain"], weight=weight
        )
    true_eqs = nash_equilibria(MatrixGame.symmetric(true_A, model.methods))
    ess = [e.p for e in eqs.ess()]
    true_ess = [e.p for e in true_eqs.ess()]
    error = None
    if ess and true_ess:
        error = max(min(0.5 * np.abs(t - e).sum() for e in ess) for t in true_ess)
    return {
        "events": len(log),
        "censored": int(cells.censored.sum()),
        "methods": list(model.methods),
        "n_equilibria": len(eqs),
        "n_symmetric": len(eqs.symmetric_equilibria()),
        "n_ess": len(ess),
        "ess": [_mix(p, model.methods) for p in ess],
        "complete": eqs.complete,
        "degenerate": eqs.degenerate,
        "true_ess": [_mix(p, model.methods) for p in true_ess],
        "ess_supports_match": sorted(tuple(np.flatnonzero(p)) for p in ess)
        == sorted(tuple(np.flatnonzero(p)) for p in true_ess),
        "ess_error": error,
    }


#: Parameters of the equilibria-random task.
EQUILIBRIA_RANDOM_PARAMS = {
    "n": Param(3, COUNT),
    "payoffs": Param("normal", one_of("normal", "uniform", "integers")),
}
EQUILIBRIA_RANDOM_DEFAULTS = {k: par.default for k, par in EQUILIBRIA_RANDOM_PARAMS.items()}


@register_task("equilibria-random", params=EQUILIBRIA_RANDOM_PARAMS, preload=_GAME_MODULES)
def equilibria_random_task(params: dict, seed: int) -> dict:
    """A random symmetric n x n game -> its numbers of equilibria and ESS.

    ``payoffs``: "normal" (standard normal entries), "uniform" (on [0, 1)) or
    "integers" (uniform on -5..5, often degenerate).
    """
    from lctgames.equilibria import nash_equilibria
    from lctgames.games import MatrixGame

    for key, par in EQUILIBRIA_RANDOM_PARAMS.items():  # library callers skip parse_config
        par.check(f"parameter {key!r}", params[key])
    n = params["n"]
    rng = np.random.default_rng(seed)
    kind = params["payoffs"]
    if kind == "normal":
        A = rng.standard_normal((n, n))
    elif kind == "uniform":
        A = rng.random((n, n))
    else:
        A = rng.integers(-5, 6, (n, n)).astype(float)
    eqs = nash_equilibria(MatrixGame.symmetric(A))
    ess = eqs.ess()
    return {
        "n_equilibria": len(eqs),
        "n_symmetric": len(eqs.symmetric_equilibria()),
        "n_pure": len(eqs.pure_equilibria()),
        "n_ess": len(ess),
        "n_pure_ess": sum(1 for e in ess if e.pure),
        "complete": eqs.complete,
        "degenerate": eqs.degenerate,
    }


# Tasks of modules built elsewhere, imported only when a sweep uses them.
register_lazy_task("forage", "lctgames.sweep_tasks:forage_task", "foraging simulator runs")
register_lazy_task("check", "lctgames.sweep_tasks:check_task", "population learning verdicts")
register_lazy_task("maze", "lctgames.sweep_tasks:maze_task", "corridor-maze runs")
register_lazy_task(
    "patrol", "lctgames.sweep_tasks:patrol_task", "grid-patrol runs (Hernández et al. 2012)"
)
register_lazy_task("convergence-map", "lctgames.convergence_map:map_task", "convergence map points")
register_lazy_task(
    "multiforage", "lctgames.sweep_tasks:multiforage_task", "learning multi-foraging teams"
)
