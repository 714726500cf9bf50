"""Sweep configs (JSON or TOML): parsed, checked against the task's parameters and
sized before anything runs; their runs."""

from __future__ import annotations

import importlib
import itertools
import math
import tomllib
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lctgames.core import budget
from lctgames.core.io import (
    MAX_JSON_DEPTH,
    json_too_deep,
    read_json_file,
    read_text_file,
    require_file,
)
from lctgames.errors import LctDeprecationWarning, LctInputError
from lctgames.sweep.keys import canonical_json, run_key, run_seed
from lctgames.sweep.params import is_int
from lctgames.sweep.registry import ALLOW_CODE, Task, get_task

__all__ = ["SweepConfig", "Run", "parse_config", "load_config", "expand_runs", "estimate_sweep"]

_CONFIG_KEYS = ("task", "out", "seed", "replicates", "fixed", "grid", "imports", "description")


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


def parse_config(
    data: Mapping,
    source: str = "<config>",
    base_dir: Path | None = None,
    *,
    allow_code: bool = False,
):
    """Validate a config mapping (as read from JSON or TOML) into a :class:`SweepConfig`.

    Imports the modules of ``imports`` and resolves the task (a name, a
    ``"package.module:function"`` reference or a :class:`Task`), so that every mistake
    shows before anything runs.  The grid is sized arithmetically before any of its
    points is visited: a grid whose run list alone would not fit the memory limit of
    :mod:`lctgames.core.budget` is refused at once.

    Parameters
    ----------
    data : mapping
    source : str
        The config file, for messages.
    base_dir : Path, optional
        Relative ``out`` paths are taken from here.
    allow_code : bool
        Let the config run code of its own: import the modules of ``imports`` and call a
        ``"module:function"`` task that is not a registered one (see
        :mod:`lctgames.sweep.registry`: whoever wrote the config then runs code with your
        permissions).  Without it such a config is refused.

    Raises
    ------
    LctInputError
        Naming ``source`` and the key: unknown key, unknown task, unknown parameter, an
        axis that is not a non-empty list or repeats a value, a bad seed or replicate
        count, a value that is not JSON data, code without ``allow_code``.
    lctgames.core.budget.BudgetError
        A grid too large to list.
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
    if imports and not allow_code:
        raise LctInputError(
            f"{source}: key 'imports' imports modules the config names ({imports[0]!r}), "
            f"which runs their code with your permissions: pass {ALLOW_CODE} only for a "
            "config you trust"
        )
    for module in imports:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise LctInputError(
                f"{source}: key 'imports': cannot import {module!r}: {exc}"
            ) from None
    task = data["task"]
    if isinstance(task, Task):  # a task given as an object (run_grid): recorded by name
        data = {**data, "task": task.name}
    else:
        task = get_task(task, f"{source}: key 'task'", allow_code=allow_code)

    seed = data.get("seed", 0)
    if not is_int(seed) or seed < 0:
        raise LctInputError(f"{source}: key 'seed' must be an integer >= 0, got {seed!r}")
    replicates = data.get("replicates", 1)
    if not is_int(replicates) or replicates < 1:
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
        if name in task.aliases:
            new = task.aliases[name]
            if new in fixed or new in grid:
                raise LctInputError(
                    f"{where}: {name!r} is the deprecated name of {new!r}, also given: "
                    f"give {new!r} only"
                )
            warnings.warn(
                f"{source}: parameter {name!r} of task {task.name!r} is deprecated and goes "
                f"in the next release: write {new!r}",
                LctDeprecationWarning,
                stacklevel=3,
            )
            name = new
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
                f"{where}: a grid axis must be a non-empty list of values, got {values!r:.80}"
            )
        if name in fixed:
            raise LctInputError(f"{where}: parameter {name!r} is both fixed and a grid axis")
        seen: set[str] = set()
        for v in values:
            check_param("grid", name, v)
            text = canonical_json(v)
            if text in seen:
                raise LctInputError(f"{where}: the axis repeats the value {text:.80}")
            seen.add(text)
        axes[name] = list(values)
    _check_size(source, task.name, axes, replicates)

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


def _check_size(source: str, task: str, axes: Mapping[str, list], replicates: int) -> None:
    """Refuse a grid whose runs could not even be listed (:data:`RUN_BYTES` each), from
    the axis lengths alone: before any grid point is visited."""
    runs = math.prod(len(v) for v in axes.values()) * int(replicates)
    n = float(runs) if runs < 10**300 else math.inf
    shape = " x ".join(f"{k}({len(v)})" for k, v in axes.items()) or "no axes"
    budget.Estimate(
        f"{source}: {n:.4g} run(s) of task {task!r} [{shape} x {replicates} replicates]",
        RUN_BYTES * n,
        RUN_SECONDS * n,
        f"{n:.3g} runs to list",
    ).require()


def _check_run(check: Callable[[dict], Any], params: dict) -> str | None:
    """The message of a task's check for one run's full parameters, or None if valid."""
    try:
        check(params)
    except (LctInputError, TypeError, ValueError, KeyError) as exc:
        return str(exc)
    return None


def _check_points(config: SweepConfig) -> None:
    """Every grid point through the task's check (:attr:`Task.check`), naming the key at
    fault: the one whose value, put back to its default, makes the point valid."""
    task = config.task
    check = task.check
    if check is None:
        return
    defaults = dict(task.defaults or {})
    names = list(config.grid)
    seen: set[str] = set()
    for values in itertools.product(*(config.grid[n] for n in names)):
        given = {**config.fixed, **dict(zip(names, values, strict=True))}
        params = task.full_params(given)
        msg = _check_run(check, params)
        if msg is None:
            continue
        for key, value in given.items():
            name = task.canonical(key)
            if name in defaults and _check_run(check, {**params, name: defaults[name]}) is None:
                section = "grid" if key in config.grid else "fixed"
                raise LctInputError(
                    f"{config.source}: key '{section}.{key}' = {canonical_json(value)}: {msg}"
                )
        point = canonical_json(given)
        if point not in seen:
            raise LctInputError(f"{config.source}: the run with {point}: {msg}")
        seen.add(point)


#: Memory of one expanded run (its Run record, parameters and key), measured ~0.6 kB.
RUN_BYTES = 1000.0
#: Time to list one run (its seed and key) and check its grid point: ~30 µs measured.
RUN_SECONDS = 5e-5
#: Memory of one local worker process beyond its run: 2.3 MB of private pages measured
#: right after the fork, and an allowance for the parent's pages it copies as it runs
#: (reference counts write to shared pages).
_WORKER_BYTES = 20e6


def estimate_sweep(config: SweepConfig, workers: int = 1, recorded: Iterable[Mapping] = ()):
    """Memory and time of a sweep's runs not yet recorded, ``workers`` at a time.

    The task's per-run estimate (:attr:`Task.estimate`; none: only the memory of the run
    list) of every grid point, times its replicates still to do (``recorded``: the
    output's records), added up with :func:`lctgames.core.budget.total`.  Grid points are
    visited, not runs, so a billion replicates are estimated without listing them.

    Returns
    -------
    lctgames.core.budget.Estimate
    """
    done: dict[str, int] = {}
    for rec in recorded:
        key = canonical_json(rec.get("params", {}))
        done[key] = done.get(key, 0) + 1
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
            one = config.task.estimate(config.task.full_params(params))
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
    memory += RUN_BYTES * config.size + workers_memory
    return budget.Estimate(what, memory, seconds / p, f"{todo:.3g} runs")


def load_config(path: str | Path, *, allow_code: bool = False) -> SweepConfig:
    """Read and validate a sweep config file (``.json`` or ``.toml``, UTF-8).

    Relative ``out`` and the modules of ``imports`` are resolved as in
    :func:`parse_config` (``allow_code`` too); relative ``out`` paths are taken from the
    config file's folder.

    Raises
    ------
    LctInputError
        For a missing or unreadable file, bad JSON/TOML (naming the file, the line and
        the format), or an invalid config.
    """
    path = require_file(path, "sweep config file")
    suffix = path.suffix.lower()
    if suffix == ".json":
        data = read_json_file(path, "sweep config")
    elif suffix == ".toml":
        data = _read_toml(path)
    else:
        raise LctInputError(f"{path}: unknown config type {suffix!r}: expected .json or .toml")
    return parse_config(data, str(path), path.parent, allow_code=allow_code)


def _read_toml(path: Path) -> dict:
    text = read_text_file(path, "sweep config")
    deep = json_too_deep(text)  # tomllib recurses too: the same bound as for JSON
    if deep is not None:
        raise LctInputError(
            f"{path}, line {deep[1]}: arrays or tables nested {deep[0]} levels deep; a config "
            f"is read to a depth of {MAX_JSON_DEPTH}"
        )
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise LctInputError(f"{path}: bad TOML: {exc}") from None
    except (RecursionError, ValueError) as exc:  # nesting, or an integer too long to read
        raise LctInputError(f"{path}: bad TOML: {' '.join(str(exc).split())}") from None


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
    runs: list[Run] = []
    names = list(config.grid)
    for values in itertools.product(*(config.grid[n] for n in names)):
        params = {**config.fixed, **dict(zip(names, values, strict=True))}
        for r in range(config.replicates):
            seed = run_seed(config.base_seed, params, r)
            runs.append(Run(len(runs), params, r, seed, run_key(params, seed)))
    return runs
