"""Running a sweep: every run without a record, through the one executor loop, each
recorded as it finishes (:func:`run_sweep` to a file, :func:`run_grid` for library code)."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressCallback
from lctgames.errors import LctInputError
from lctgames.sweep.config import Run, SweepConfig, estimate_sweep, expand_runs, parse_config
from lctgames.sweep.executor import Job, SweepAborted, dask_client, execute
from lctgames.sweep.keys import canonical_json, record_key
from lctgames.sweep.records import (
    MemoryRecords,
    RecordFile,
    existing_records,
    manifest_document,
    manifest_path,
    package_versions,
    previous_sessions,
    read_records,
    utc_now,
)
from lctgames.sweep.registry import Task

__all__ = ["SweepResult", "run_sweep", "run_grid"]


@dataclass(frozen=True)
class SweepResult:
    """What one :func:`run_sweep` call did.

    Attributes
    ----------
    out, manifest : Path or None
        None for a sweep kept in memory (:func:`run_grid` without ``out``).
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
    records : tuple of dict
        The records of a sweep kept in memory (empty for a file: read it with
        :func:`lctgames.sweep.read_records`).
    """

    out: Path | None
    manifest: Path | None
    total: int
    skipped: int
    ran: int
    failed: tuple
    elapsed: float
    backend: str
    records: tuple = ()

    @property
    def complete(self) -> bool:
        """True when every run of the grid has a record."""
        return self.skipped + self.ran == self.total


def _interrupt(signum, frame):
    # SIGTERM stops a sweep like Ctrl-C: workers stopped, manifest marked interrupted.
    raise KeyboardInterrupt(f"signal {signum}")


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr)


def _check_workers(workers) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise LctInputError(f"workers must be an integer >= 0, got {workers!r}")
    return workers


def _runs_to_do(config: SweepConfig, records: list, out, log) -> tuple[list[Run], list[Run]]:
    """Every run of the grid, and those without a record (duplicates and strays noted)."""
    other = {r.get("task") for r in records} - {config.task.name}
    if other:
        raise LctInputError(
            f"{out}: holds records of task {sorted(map(str, other))[0]!r}, not "
            f"{config.task.name!r}; use another --out"
        )
    runs = expand_runs(config)
    done: set[str] = set()
    for rec in records:
        k = record_key(rec)
        if k in done:
            log(f"{out}: duplicate record for {k} (kept the first)")
        done.add(k)
    stray = len(done - {r.key for r in runs})
    if stray:
        log(f"{out}: {stray} record(s) are not runs of this grid (kept)")
    todo = [r for r in runs if r.key not in done]
    if len(todo) < len(runs):
        log(f"{out}: resuming, {len(runs) - len(todo)} of {len(runs)} runs already recorded")
    return runs, todo


class _Session:
    """This session's entry in the manifest, rewritten (atomically) as its status changes."""

    def __init__(self, config, out, mpath, runs, skipped, records, backend, extra):
        self.config, self.out, self.mpath, self.runs = config, out, mpath, runs
        self.records = records
        self.entry = {
            "started": utc_now(),
            "finished": None,
            "backend": backend,
            "config_sha256": hashlib.sha256(canonical_json(config.raw).encode()).hexdigest(),
            "host": platform.node(),
            "versions": package_versions(extra),
            "skipped": skipped,
            "ran": 0,
            "failed": 0,
            "status": "running",
        }
        self.sessions = [*previous_sessions(mpath), self.entry] if mpath is not None else []

    def write(self, status: str) -> None:
        if self.mpath is None:
            return
        doc = manifest_document(
            self.config, self.out, self.runs, self.sessions, self.records, status
        )
        atomic_write_text(self.mpath, json.dumps(doc, indent=2) + "\n")

    def finish(self, status: str, failed: int) -> None:
        self.entry.update(finished=utc_now(), failed=failed, status=status)
        self.write(status)


def _execute_runs(
    config, todo, output, session, *, workers, client, context, progress, log, fail_fast
):
    """Run ``todo`` through :func:`execute`, appending a record per finished run
    (``fail_fast``: the first task error stops the runs and is raised)."""
    task = config.task
    defaults = {**(task.defaults or {}), **(context or {})}
    jobs = (
        Job(
            task.full_params(run.params, defaults),
            run.seed,
            run,
            f"run {run.index} {canonical_json(run.params)}",
        )
        for run in todo
    )
    failed = []
    finished = session.entry["skipped"]
    workers = min(workers, len(todo))  # never more worker processes than runs
    for job, outcome, exc in execute(
        task.func, jobs, workers=workers, client=client, preload=task.preload
    ):
        run = job.tag
        if exc is not None and fail_fast:
            raise exc
        if exc is not None:
            failed.append((run, f"{type(exc).__name__}: {exc}"))
            if len(failed) <= 3:
                log(f"run {run.index} (seed {run.seed}) failed: {type(exc).__name__}: {exc}")
        else:
            result, wall = outcome
            output.append(
                {
                    "task": task.name,
                    "params": run.params,
                    "replicate": run.replicate,
                    "seed": run.seed,
                    "result": result,
                    "wall_time": round(wall, 6),
                    "finished": utc_now(),
                }
            )
            session.records += 1
            session.entry["ran"] += 1
        finished += 1
        if progress is not None:
            progress(finished, session.runs)
    return failed


def _sweep(config, out, open_output, *, workers, scheduler, progress, log, context, fail_fast):
    """The sweep of :func:`run_sweep` and :func:`run_grid`; ``open_output()`` gives the
    records (opened once the cluster, if any, is reached: nothing is created before)."""
    client, own_client = dask_client(scheduler) if scheduler is not None else (None, False)
    try:
        output = open_output()
    except BaseException:
        if own_client:
            client.close()
        raise
    try:
        backend = (
            f"dask:{client.scheduler.address}"
            if client is not None
            else ("in-process" if workers == 0 else f"local:{workers}")
        )
        t0 = time.perf_counter()
        records, repaired = output.load()
        if repaired:
            log(f"{out}: dropped a truncated last line (a run interrupted mid-write)")
        runs, todo = _runs_to_do(config, records, out, log)
        skipped = len(runs) - len(todo)
        mpath = manifest_path(out) if out is not None else None
        extra = ("dask", "distributed") if client is not None else ()
        session = _Session(config, out, mpath, len(runs), skipped, len(records), backend, extra)
        session.write("running")
        status, failed = "interrupted", []
        old_term = None
        if threading.current_thread() is threading.main_thread():
            old_term = signal.signal(signal.SIGTERM, _interrupt)
        try:
            if progress is not None:
                progress(skipped, len(runs))
            try:
                failed = _execute_runs(
                    config, todo, output, session, workers=workers, client=client,
                    context=context, progress=progress, log=log, fail_fast=fail_fast,
                )  # fmt: skip
            except SweepAborted as exc:
                if out is None:
                    raise
                raise SweepAborted(
                    f"{exc}; the finished runs are recorded, rerun to resume"
                ) from None
            status = "complete" if not failed else "incomplete"
        finally:
            if old_term is not None:
                signal.signal(signal.SIGTERM, old_term)
            session.finish(status, len(failed))
    finally:
        output.close()
        if own_client:
            client.close()
    if len(failed) > 3:
        log(f"... {len(failed)} runs failed in all")
    kept = tuple(output.records) if isinstance(output, MemoryRecords) else ()
    return SweepResult(
        out, mpath, len(runs), skipped, session.entry["ran"], tuple(failed),
        time.perf_counter() - t0, backend, kept,
    )  # fmt: skip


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
        :class:`lctgames.core.progress.ProgressBar`.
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
    lctgames.core.budget.BudgetError
        The runs still to do would need more memory or time than the limits of
        :mod:`lctgames.core.budget` allow (for a task with an estimate; nothing is written).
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
    return _run(config, out, workers, scheduler, progress, log, None, fail_fast=False)


def _run(config, out, workers, scheduler, progress, log, context, *, fail_fast, memory=False):
    log = _stderr if log is None else log
    if isinstance(progress, bool):
        raise TypeError(
            "progress=... takes a progress(done, total) callback such as "
            "lctgames.core.progress.ProgressBar(...), not a bool"
        )
    workers = _check_workers(workers)
    out = Path(out) if out is not None else config.out
    if memory and out is None:
        estimate_sweep(config, workers or 1, []).require()
        return _sweep(config, None, MemoryRecords, workers=workers, scheduler=scheduler,
                      progress=progress, log=log, context=context, fail_fast=fail_fast)  # fmt: skip
    if out is None:
        raise LctInputError(f"{config.source}: no output file: set key 'out' or pass --out")
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise LctInputError(f"{out}: folder {folder} does not exist")
    # the runs still to do must fit the limits, before they are listed and before a file
    # is created or touched
    recorded = existing_records(out)  # refuses a device or a FIFO, which it would not end
    estimate_sweep(config, workers or 1, recorded).require()
    return _sweep(config, out, lambda: RecordFile(out), workers=workers, scheduler=scheduler,
                  progress=progress, log=log, context=context, fail_fast=fail_fast)  # fmt: skip


def run_grid(
    func: Callable[[dict, int], Mapping],
    grid: Mapping[str, Iterable],
    *,
    seed: int = 0,
    fixed: Mapping[str, Any] | None = None,
    context: Mapping[str, Any] | None = None,
    replicates: int = 1,
    out: str | Path | None = None,
    workers: int = 0,
    scheduler=None,
    progress: ProgressCallback | None = None,
    log: Callable[[str], None] | None = None,
    preload: Iterable[str] = (),
) -> list[dict]:
    """Run ``func(params, seed)`` over a grid, as a sweep, and return every record.

    The sweep path for library code (:func:`lctgames.experiments.foraging.group_sweep`,
    :func:`lctgames.experiments.maze.goals_sweep`): the same seeds (:func:`~lctgames.sweep.run_seed`
    of ``seed`` and each run's parameters: independent of the order, of the other grid
    points and of ``workers``), the same executor loop and, with ``out``, the same
    resumable records and manifest as :func:`run_sweep`.

    Parameters
    ----------
    func : callable
        ``func(params, seed) -> dict``; a module-level function for worker processes.
    grid : mapping of str to iterable
        Axes; their cartesian product is run (last axis fastest).  JSON values.
    seed : int
        Base seed (>= 0).
    fixed : mapping, optional
        JSON parameters shared by every run: recorded, and part of each run's seed.
    context : mapping, optional
        Objects handed to every run with its parameters (a world config, a trained
        table) but neither recorded nor seeded: put what identifies them in ``fixed``
        when the records are kept in ``out``.
    replicates : int
        Runs (seeds) per grid point.
    out : path, optional
        Keep the records in this JSON Lines file (resumable, with a manifest); default:
        in memory.
    workers : int
        Local worker processes (0: here, one after another).
    scheduler : str or distributed.Client, optional
        A Dask cluster instead (``func`` must be importable there).
    progress : callable, optional
        ``progress(done, total)`` in runs.
    log : callable, optional
        One-line notes (resume, failures); default stderr.
    preload : iterable of str
        Modules to import before worker processes start.

    Returns
    -------
    list of dict
        The records of every run of the grid, in grid order: ``params``, ``replicate``,
        ``seed``, ``result`` (and ``wall_time``).

    Raises
    ------
    LctInputError
        Bad grid or parameters (as :func:`~lctgames.sweep.parse_config` says).
    Exception
        The first error a run raised (the other runs are stopped).
    """
    ref = f"{func.__module__}:{func.__qualname__}"
    task = Task(name=ref, func=func, ref=ref, preload=tuple(preload))
    data = {
        "task": task,
        "seed": seed,
        "replicates": replicates,
        "fixed": dict(fixed or {}),
        "grid": {k: list(v) for k, v in grid.items()},
    }
    config = parse_config(data, f"<grid of {func.__qualname__}>")
    res = _run(config, out, workers, scheduler, progress, log, context, fail_fast=True, memory=True)
    records = res.records if out is None else read_records(out)
    by_key = {record_key(r): r for r in records}
    return [by_key[r.key] for r in expand_runs(config)]
