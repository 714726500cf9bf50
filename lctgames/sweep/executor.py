"""The one loop that runs sweep tasks: in this process, in local worker processes, or on a
Dask cluster.

Every parallel run in lctgames goes through :func:`execute`: :func:`lctgames.sweep.run_sweep`
(records, manifest, resume), :func:`lctgames.sweep.run_grid` (results in memory, e.g.
:func:`lctgames.experiments.foraging.group_sweep` and
:func:`lctgames.experiments.maze.goals_sweep`).
Local processes and Dask both appear as a :class:`concurrent.futures.Executor`
(:class:`~concurrent.futures.ProcessPoolExecutor`, or ``distributed.Client.get_executor()``),
so one loop submits, waits and collects for both.  A bounded number of runs is in flight
at any time, so memory stays flat on large grids and an interrupt loses little work.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import signal
import socket
import ssl
import struct
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from lctgames.core.io import json_ready
from lctgames.errors import LctInputError

__all__ = ["Job", "SweepAborted", "execute", "dask_client", "probe_scheduler", "run_task"]


class SweepAborted(RuntimeError):
    """The runs could not go on (a worker process died); finished runs are kept."""


@dataclass(frozen=True)
class Job:
    """One call of a task: ``func(params, seed)``.

    Attributes
    ----------
    params : dict
        The task's parameters (defaults included).
    seed : int
        The run's seed.
    tag : object
        The caller's handle on the job (a sweep :class:`~lctgames.sweep.Run`); handed
        back with the outcome.
    label : str
        The job in words, for messages (``"run 3 {...}"``).
    """

    params: Mapping[str, Any]
    seed: int
    tag: Any = None
    label: str = ""


def run_task(func: Callable, params: Mapping, seed: int) -> tuple[dict, float]:
    """Run one task (in a worker): its JSON-ready result and its wall time in seconds."""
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


def dask_client(scheduler):
    """A connected ``distributed.Client`` for ``scheduler`` (an address or a client), and
    whether the caller owns it (and must close it)."""
    try:
        from distributed import Client  # optional (the dask extra): imported when used
    except ImportError:
        raise LctInputError(
            "--scheduler needs dask.distributed, which is not installed: "
            "pip install 'lctgames[dask]'"
        ) from None
    if isinstance(scheduler, Client):
        return scheduler, False
    probe_scheduler(str(scheduler))
    try:
        return Client(str(scheduler), timeout="10s"), True
    except (OSError, TimeoutError) as exc:
        raise LctInputError(f"cannot connect to the Dask scheduler {scheduler}: {exc}") from None


#: Seconds a scheduler has to accept a connection and send its first message.
SCHEDULER_TIMEOUT = 10.0


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """Refuse, within ``timeout`` seconds (default :data:`SCHEDULER_TIMEOUT`), an address
    where no Dask scheduler answers.

    ``distributed.Client`` bounds the connection by its timeout but not the handshake
    after it, so a server that accepts and never speaks (or speaks another protocol)
    would hang the command.  A Dask scheduler sends its handshake as soon as a TCP
    connection opens: an 8-byte message length and an 8-byte frame count (both small,
    little-endian).  Over ``tls://`` the TLS handshake must complete in time.  Addresses
    of other schemes are left to ``distributed``.

    Raises
    ------
    LctInputError
        Nothing listens there, or what listens does not answer as a Dask scheduler.
    """
    timeout = SCHEDULER_TIMEOUT if timeout is None else timeout
    scheme, sep, rest = address.partition("://")
    host, colon, port = (rest if sep else address).rpartition(":")
    scheme = scheme.lower() if sep else "tcp"
    if scheme not in ("tcp", "tls") or not colon or not port.isdigit():
        return
    host = host.strip("[]")
    where = f"the Dask scheduler {address}"
    try:
        sock = socket.create_connection((host, int(port)), timeout=timeout)
    except (OSError, ValueError) as exc:  # refused, unreachable, no such host, timed out
        raise LctInputError(f"cannot connect to {where}: {exc}") from None
    deadline = time.monotonic() + timeout
    try:
        if scheme == "tls":
            ctx = ssl.create_default_context()
            ctx.check_hostname, ctx.verify_mode = False, ssl.CERT_NONE  # only: does it answer?
            try:
                ssl_sock = ctx.wrap_socket(sock, server_hostname=host)
                ssl_sock.close()
            except ssl.SSLError:
                return  # it answered in TLS (a refusal of this client is distributed's to say)
            except TimeoutError:
                raise LctInputError(
                    f"{where} accepted the connection but did not complete a TLS handshake "
                    f"in {timeout:g} s: is it a Dask scheduler?"
                ) from None
            return
        head = b""
        while len(head) < 16:
            sock.settimeout(max(deadline - time.monotonic(), 0.001))
            chunk = sock.recv(16 - len(head))
            if not chunk:
                break
            head += chunk
    except TimeoutError:
        raise LctInputError(
            f"{where} accepted the connection but sent nothing in {timeout:g} s: "
            "is it a Dask scheduler (not a dashboard or another server)?"
        ) from None
    except OSError as exc:
        raise LctInputError(f"cannot connect to {where}: {exc}") from None
    finally:
        sock.close()
    length, frames = struct.unpack("<QQ", head) if len(head) == 16 else (0, 0)
    if not (0 < length < 2**24 and 1 <= frames <= 64):
        raise LctInputError(f"{where} answered, but not as a Dask scheduler")


class _LocalPool:
    """Worker processes for :func:`execute`, stoppable at once on an interrupt.

    The workers are the children this pool started (``multiprocessing.active_children``
    before and after), so stopping them needs no private attribute of the executor.
    """

    def __init__(self, workers: int):
        self.slots = 2 * workers
        self._before = set(multiprocessing.active_children())
        self.executor: Executor = ProcessPoolExecutor(
            max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),)
        )

    def stop(self) -> None:
        for proc in set(multiprocessing.active_children()) - self._before:
            proc.terminate()  # their runs are lost anyway: nothing half-done is kept
        self.executor.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        self.executor.shutdown(wait=True)


class _DaskPool:
    """A Dask cluster as a :class:`concurrent.futures.Executor`."""

    def __init__(self, client):
        self.slots = max(4, 2 * (sum(client.nthreads().values()) or 1))
        self.executor = client.get_executor(pure=False)

    def stop(self) -> None:
        self.executor.shutdown(wait=False)  # cancels what is queued or running

    def close(self) -> None:
        self.executor.shutdown(wait=True)


def execute(
    func: Callable,
    jobs: Iterable[Job],
    *,
    workers: int = 0,
    client=None,
    preload: Iterable[str] = (),
) -> Iterator[tuple[Job, tuple[dict, float] | None, BaseException | None]]:
    """Run ``func(job.params, job.seed)`` for every job; yield each outcome as it finishes.

    Parameters
    ----------
    func : callable
        ``func(params, seed) -> dict``; picklable (a module-level function) for worker
        processes and importable on the workers for Dask.
    jobs : iterable of Job
        Consumed lazily: only a bounded number of jobs is in flight.
    workers : int
        Local worker processes; 0 runs the jobs here, one after another (in order).
        Ignored with ``client``.
    client : distributed.Client, optional
        Run on this Dask cluster instead.
    preload : iterable of str
        Modules to import in this process before worker processes start (forked workers
        inherit them, so each does not import them again).

    Yields
    ------
    (job, outcome, error)
        ``outcome`` is ``(result, wall seconds)`` (:func:`run_task`) and ``error`` None, or
        ``outcome`` None and ``error`` the exception the task raised.  Jobs finish in any
        order in parallel.

    Raises
    ------
    SweepAborted
        A local worker process died (crashed or killed, e.g. out of memory).

    Notes
    -----
    When the consumer stops early (an exception in its loop, Ctrl-C, or closing the
    generator), queued jobs are cancelled and local workers are stopped at once.
    """
    it = iter(jobs)
    if client is None and workers == 0:
        for job in it:
            try:
                outcome = run_task(func, job.params, job.seed)
            except Exception as exc:  # noqa: BLE001 - a task's failure is reported per job
                yield job, None, exc
            else:
                yield job, outcome, None
        return
    first = next(it, None)
    if first is None:
        return
    for module in preload:
        importlib.import_module(module)
    pool = _DaskPool(client) if client is not None else _LocalPool(workers)
    pending: dict[Future, Job] = {}

    def fill(job: Job | None) -> None:
        while job is not None:
            pending[pool.executor.submit(run_task, func, job.params, job.seed)] = job
            if len(pending) >= pool.slots:
                return
            job = next(it, None)

    try:
        fill(first)
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                job = pending.pop(fut)
                try:
                    outcome = fut.result()
                except BrokenProcessPool:
                    raise SweepAborted(
                        f"a worker process died (crashed or killed, e.g. out of memory) while "
                        f"running {job.label or 'a job'} seed {job.seed}"
                    ) from None
                except Exception as exc:  # noqa: BLE001
                    yield job, None, exc
                else:
                    yield job, outcome, None
            fill(next(it, None))
    except BaseException:
        for fut in pending:
            fut.cancel()
        pool.stop()
        raise
    pool.close()
