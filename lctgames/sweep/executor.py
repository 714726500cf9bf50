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
import struct
import threading
import time
import urllib.parse
from collections.abc import Callable, Iterable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from lctgames.core.io import json_ready
from lctgames.errors import LctInputError

__all__ = ["Job", "SweepAborted", "execute", "dask_client", "scheduler_address", "run_task"]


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


#: Seconds to wait for a TCP connection, and then for a Dask scheduler's greeting.
CONNECT_SECONDS = 5.0
#: The scheduler's default port (said in messages).
_DASK_PORT = 8786
_EXPECTED = f"expected tcp://HOST:PORT (a scheduler listens on port {_DASK_PORT} by default)"


def scheduler_address(address: str) -> tuple[str, str, int | None]:
    """``(scheme, host, port)`` of a Dask scheduler address; ``HOST:PORT`` is TCP.

    The schemes taken are ``tcp://``, ``tls://``, ``ws://``, ``wss://`` (the port is
    optional but for TCP) and ``inproc://`` (a scheduler inside this Python process, such
    as a ``LocalCluster(processes=False)``: the host is then the whole location).

    Raises
    ------
    LctInputError
        An empty address, no port, an unknown scheme, or one that is no scheduler's
        address (``ucx://``, ``http://``), saying what to give.
    """
    text = str(address).strip()
    if not text:
        raise LctInputError(f"Dask scheduler: empty address; {_EXPECTED}")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    scheme = scheme.lower()
    if scheme == "inproc":
        return scheme, rest, None
    refused = {
        "ucx": "needs UCX networking (distributed-ucxx), which lctgames does not support",
        "http": "is a web address (a scheduler's dashboard?), not the scheduler's",
        "https": "is a web address (a scheduler's dashboard?), not the scheduler's",
    }
    if scheme in refused:
        raise LctInputError(f"Dask scheduler {text!r}: {scheme}:// {refused[scheme]}; {_EXPECTED}")
    if scheme not in ("tcp", "tls", "ws", "wss"):
        raise LctInputError(
            f"Dask scheduler {text!r}: unknown scheme {scheme!r} (tcp, tls, ws or wss); {_EXPECTED}"
        )
    parts = urllib.parse.urlsplit(f"//{rest}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        raise LctInputError(f"Dask scheduler {text!r}: not a port number; {_EXPECTED}") from None
    if not host or parts.path not in ("", "/"):
        raise LctInputError(f"Dask scheduler {text!r}: not HOST:PORT; {_EXPECTED}")
    if port is None and scheme == "tcp":
        raise LctInputError(f"Dask scheduler {text!r}: no port; {_EXPECTED}")
    return scheme, host, port


def _probe(address: str, host: str, port: int, greeted: bool) -> None:
    """Check that a server listens at ``host:port``, within seconds; with ``greeted``
    (plain TCP), that it is a Dask scheduler: one greets a new connection at once (a
    length-prefixed handshake), where another kind of server stays silent (an HTTP
    server waits for a request) or says something else."""
    try:
        sock = socket.create_connection((host, port), timeout=CONNECT_SECONDS)
    except ConnectionRefusedError:
        raise LctInputError(
            f"cannot connect to the Dask scheduler {address}: nothing listens on "
            f"{host}:{port} (connection refused); is the scheduler running?"
        ) from None
    except TimeoutError:
        raise LctInputError(
            f"cannot connect to the Dask scheduler {address}: no answer from {host}:{port} "
            f"within {CONNECT_SECONDS:g} s"
        ) from None
    except OSError as exc:
        raise LctInputError(
            f"cannot connect to the Dask scheduler {address}: {exc.strerror or exc}"
        ) from None
    if not greeted:  # TLS and websockets: the client speaks first
        sock.close()
        return
    try:
        sock.settimeout(CONNECT_SECONDS)
        greeting = b""
        while len(greeting) < 8:
            chunk = sock.recv(8 - len(greeting))
            if not chunk:
                break
            greeting += chunk
    except TimeoutError:
        raise LctInputError(
            f"the server at {address} accepted the connection but sent no Dask greeting "
            f"within {CONNECT_SECONDS:g} s: it is not a Dask scheduler (a web server, such "
            f"as a scheduler's dashboard on port 8787, waits silently; the scheduler's port "
            f"is usually {_DASK_PORT})"
        ) from None
    except OSError as exc:
        raise LctInputError(f"cannot talk to the Dask scheduler {address}: {exc}") from None
    finally:
        sock.close()
    size = struct.unpack("<Q", greeting)[0] if len(greeting) == 8 else 0
    if not 0 < size <= 1 << 20:  # a handshake is a few hundred bytes
        shown = greeting.decode("ascii", "backslashreplace")
        raise LctInputError(
            f"the server at {address} is not a Dask scheduler: it answered {shown!r} instead "
            "of a Dask handshake"
        )


def _check_inproc(address: str, location: str) -> None:
    """An ``inproc://`` scheduler must be one of this process's (none is, from the CLI)."""
    from distributed.comm.inproc import global_manager  # with distributed (dask_client)

    try:
        found = global_manager.get_listener_for(location)
    except ValueError:  # not an inproc location at all
        found = None
    if found is None:
        raise LctInputError(
            f"Dask scheduler {address!r}: no scheduler of this Python process listens there "
            f"(inproc:// reaches a scheduler inside the same process only); {_EXPECTED}"
        )


def dask_client(scheduler):
    """A connected ``distributed.Client`` for ``scheduler`` (an address or a client), and
    whether the caller owns it (and must close it).

    An address is checked first (:func:`scheduler_address`), and a TCP one probed with a
    timeout: a refused connection, a server that accepts but never speaks Dask, or one
    that speaks something else (HTTP) is reported at once, in one line.

    Raises
    ------
    LctInputError
        Dask is not installed, or the scheduler cannot be reached (saying why).
    """
    try:
        from distributed import Client  # optional (the dask extra): imported when used
    except ImportError:
        raise LctInputError(
            "--scheduler needs dask.distributed, which is not installed: "
            "pip install 'lctgames[dask]'"
        ) from None
    if isinstance(scheduler, Client):
        return scheduler, False
    scheme, host, port = scheduler_address(scheduler)
    text = str(scheduler).strip()
    address = text if "://" in text else f"tcp://{text}"
    if scheme == "inproc":
        _check_inproc(address, host)
    if port is not None:
        _probe(address, host, port, greeted=scheme == "tcp")
    try:
        return Client(address, timeout=f"{2 * CONNECT_SECONDS:g}s"), True
    except Exception as exc:  # noqa: BLE001 - distributed raises many kinds here
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise LctInputError(f"cannot connect to the Dask scheduler {address}: {detail}") from None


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
