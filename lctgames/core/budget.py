"""Memory and time a run will need, estimated before it allocates, and the limits it must fit.

Every entry point that allocates or loops in proportion to a user's numbers (population
size, rounds, replicates, trials, simulated minutes, steps, a tree's horizon, bootstrap
replicates, the runs of a sweep) first asks one function here for an :class:`Estimate`
and calls :meth:`Estimate.require`, which raises :class:`BudgetError` (an
:class:`~lctgames.errors.LctInputError`: the CLI prints it as one line and exits 2) when
the run would not fit.  So ``check --agents 1000000000`` stops at once saying how much
memory it would need and what the limit is, instead of a ``MemoryError`` traceback, a kill
by the operating system or a run of weeks.

Limits
------
=====================  =====================================  ==============================
limit                  default                                change it with
=====================  =====================================  ==============================
memory                 half of this machine's physical RAM    ``LCTGAMES_MAX_MEMORY=64G``
time                   24 hours (estimated, one process)      ``LCTGAMES_MAX_HOURS=100``
=====================  =====================================  ==============================

``LCTGAMES_MAX_MEMORY`` takes a number of bytes with an optional suffix ``K``, ``M``,
``G`` or ``T`` (powers of 1024) or ``inf``; ``LCTGAMES_MAX_HOURS`` a number of hours or
``inf``.  Both are read when a run is checked, so a test or a script may set them.

The estimates are deliberately simple formulas with constants measured on a 2-core
x86-64 machine (numpy 2, Python 3.11): they are meant to be right within a factor of a few,
which is what telling a ten-minute run from a ten-week run needs.  Each estimator's
docstring states its formula.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from lctgames.errors import LctInputError

__all__ = [
    "MEMORY_ENV",
    "HOURS_ENV",
    "DEFAULT_HOURS",
    "BudgetError",
    "Estimate",
    "memory_limit",
    "time_limit",
    "parse_size",
    "format_bytes",
    "format_seconds",
    "options",
    "matching",
    "foraging",
    "maze",
    "paths",
    "patrol",
    "patrol_distances",
    "multiforage",
    "tree_paths",
    "tree_nodes",
    "synthetic_log",
    "bootstrap",
    "equilibria",
    "equilibria_vertices",
    "total",
]

MEMORY_ENV = "LCTGAMES_MAX_MEMORY"
HOURS_ENV = "LCTGAMES_MAX_HOURS"
#: Default time limit, in hours of estimated computing time.
DEFAULT_HOURS = 24.0
#: Default memory limit, as a share of the machine's physical memory.
DEFAULT_MEMORY_SHARE = 0.5
#: Fallback when the physical memory cannot be read (not POSIX).
_FALLBACK_MEMORY = 8 * 1024**3

_SUFFIX = {"": 1, "B": 1, "K": 1024, "M": 1024**2, "G": 1024**3, "T": 1024**4}


class BudgetError(LctInputError):
    """A run that would need more memory or time than the limit allows.

    Attributes
    ----------
    estimate : Estimate
    kind : {"memory", "time"}
    limit : float
        The limit exceeded (bytes or seconds).
    """

    def __init__(self, message: str, estimate: Estimate, kind: str, limit: float):
        super().__init__(message)
        self.estimate = estimate
        self.kind = kind
        self.limit = limit


def format_bytes(n: float) -> str:
    """``1.5 GB``-style text (powers of 1024).

    >>> format_bytes(3 * 1024**3)
    '3 GB'
    """
    if not math.isfinite(n):
        return "unlimited" if n > 0 else str(n)
    for unit, size in (("TB", 1024**4), ("GB", 1024**3), ("MB", 1024**2), ("kB", 1024)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def format_seconds(s: float) -> str:
    """``3.2 hours``-style text.

    >>> format_seconds(90000)
    '25 hours'
    """
    if not math.isfinite(s):
        return "unlimited" if s > 0 else str(s)
    for unit, size in (("years", 3.156e7), ("days", 86400), ("hours", 3600), ("minutes", 60)):
        if s >= 2 * size or (unit == "hours" and s >= size):
            return f"{s / size:.3g} {unit}"
    return f"{s:.2g} s"


def parse_size(text: str, source: str = MEMORY_ENV) -> float:
    """Bytes from ``"64G"``, ``"512M"``, ``"1e9"`` or ``"inf"``.

    >>> parse_size("2G")
    2147483648.0

    Raises
    ------
    LctInputError
        Naming ``source`` for text that is no size.
    """
    t = str(text).strip().upper()
    if t in ("INF", "UNLIMITED"):
        return math.inf
    unit = t[-1] if t and t[-1] in _SUFFIX else ""
    try:
        value = float(t[: len(t) - len(unit)] if unit else t)
    except ValueError:
        value = math.nan
    if not (value > 0 and math.isfinite(value)):
        raise LctInputError(
            f"{source}: expected a size such as 16G, 512M or inf, got {text!r}"
        ) from None
    return value * _SUFFIX[unit]


def _physical_memory() -> float:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return float(_FALLBACK_MEMORY)


def memory_limit() -> tuple[float, str]:
    """The memory limit in bytes, and where it comes from (for messages)."""
    text = os.environ.get(MEMORY_ENV)
    if text:
        return parse_size(text), f"{MEMORY_ENV}={text}"
    phys = _physical_memory()
    return DEFAULT_MEMORY_SHARE * phys, f"half of this machine's {format_bytes(phys)}"


def time_limit() -> tuple[float, str]:
    """The time limit in seconds, and where it comes from (for messages)."""
    text = os.environ.get(HOURS_ENV)
    if text:
        try:
            hours = float(text)
        except ValueError:
            hours = math.nan
        if not hours > 0:
            raise LctInputError(f"{HOURS_ENV}: expected a number of hours > 0, got {text!r}")
        return hours * 3600.0, f"{HOURS_ENV}={text}"
    return DEFAULT_HOURS * 3600.0, "the default"


@dataclass(frozen=True)
class Estimate:
    """Memory and computing time a run is expected to need.

    Attributes
    ----------
    what : str
        The run in the user's terms (``"--agents 1000000 x --replicates 4"``).
    bytes : float
        Peak memory.
    seconds : float
        Computing time of one process.
    work : str
        The work in its own unit (``"8e+09 agent-rounds"``), for messages.
    """

    what: str
    bytes: float
    seconds: float
    work: str = ""

    def require(self) -> Estimate:
        """Return ``self`` if it fits both limits.

        Raises
        ------
        BudgetError
            Saying the estimate, the limit and how to raise it.
        """
        mem, mem_from = memory_limit()
        if not self.bytes <= mem:
            need = (
                f"about {format_bytes(self.bytes)}"
                if math.isfinite(self.bytes)
                else "an unbounded amount"
            )
            raise BudgetError(
                f"{self.what}: needs {need} of memory, more than "
                f"the limit of {format_bytes(mem)} ({mem_from}); set {MEMORY_ENV} (e.g. "
                f"{MEMORY_ENV}=64G) to allow more, or make the run smaller",
                self,
                "memory",
                mem,
            )
        sec, sec_from = time_limit()
        if not self.seconds <= sec:
            work = f" ({self.work})" if self.work else ""
            takes = (
                f"would take about {format_seconds(self.seconds)}"
                if math.isfinite(self.seconds)
                else "would never finish"
            )
            raise BudgetError(
                f"{self.what}: {takes}{work}, more "
                f"than the limit of {format_seconds(sec)} ({sec_from}); set {HOURS_ENV} to "
                "allow longer runs, or make the run smaller",
                self,
                "time",
                sec,
            )
        return self

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {"what": self.what, "bytes": self.bytes, "seconds": self.seconds, "work": self.work}


def options(*names: str) -> dict[str, str]:
    """Labels for :func:`_describe` that name command-line options: ``agents`` is shown
    as ``--agents`` (underscores become dashes).

    >>> options("agents", "fuel_limit")
    {'agents': '--agents', 'fuel_limit': '--fuel-limit'}
    """
    return {n: "--" + n.replace("_", "-") for n in names}


def _describe(values: Mapping[str, float | str], names: Mapping[str, str] | None) -> str:
    names = names or {}
    parts = []
    for key, v in values.items():
        label = names.get(key, key)
        text = f"{v:g}" if isinstance(v, float) else str(v)
        if len(text) > 15 and text.lstrip("-").isdigit():  # a huge int: 1e+300, not 301 digits
            text = f"{_n(v):.3g}" if math.isfinite(_n(v)) else f"10^{len(text) - 1}"
        parts.append(f"{label} {text}" if label.startswith("-") else f"{label}={text}")
    return " x ".join(parts)


def _n(x) -> float:
    """A size as a float (huge ints stay finite or become inf, never OverflowError)."""
    try:
        return float(x)
    except OverflowError:
        return math.inf


# ---------------------------------------------------------------------------------------
# Estimators (constants measured with the scripts' sizes in the docstrings)


def matching(
    agents: int,
    rounds: int,
    replicates: int,
    methods: int,
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """Population learning under random matching (:func:`lctgames.learning.matching.simulate`).

    Memory: ``K·N·(48 + 40·m)`` bytes of learner state and per-round arrays (measured
    84-164 bytes per agent at m = 3 over the four learners) plus ``4·R·K·(2m + 1)·8``
    for the recorded mixes and the verdict's copies of them.  Time: ``R·(3e-4 s +
    K·N·4e-7 s·(1 + m/4))`` (measured 1.8-6e6 agent-rounds/s, 3-5e3 rounds/s overhead).
    """
    N, R, K, m = _n(agents), _n(rounds), _n(replicates), _n(methods)
    memory = K * N * (48 + 40 * m) + 4 * R * K * (2 * m + 1) * 8
    seconds = R * (3e-4 + K * N * 4e-7 * (1 + m / 4))
    what = _describe({"agents": agents, "rounds": rounds, "replicates": replicates}, names)
    return Estimate(what, memory, seconds, f"{R * K * N:.3g} agent-rounds")


def foraging(
    agents: int,
    trials: int,
    minutes: float,
    dt: float,
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """Foraging trials simulated together (:func:`lctgames.sim.foraging.simulate`).

    Ticks ``n = 60·minutes/dt``.  Time: ``n·(3e-3 s + 2e-5 s·T·N + 3e-7 s·T·N²)``
    (measured 2.7-18 ms per tick for 5-45 robots and 1-50 trials).  Memory:
    ``12·8·T·N²`` bytes of pairwise arrays plus 150 bytes per event at up to 20
    events per robot-minute (measured 2-10 in the default arena).
    """
    N, T = _n(agents), _n(trials)
    ticks = 60.0 * _n(minutes) / float(dt)
    seconds = ticks * (3e-3 + 2e-5 * T * N + 3e-7 * T * N * N)
    memory = 96 * T * N * N + 150 * 20 * T * N * _n(minutes) + 16 * T * ticks / 10
    what = _describe({"agents": agents, "trials": trials, "minutes": minutes}, names)
    return Estimate(what, memory, seconds, f"{ticks * T * N:.3g} robot-ticks")


def maze(
    agents: int,
    trials: int,
    steps: int,
    record_events: bool = True,
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """Corridor-maze trials (:func:`lctgames.sim.maze.engine.simulate_maze`).

    Time: ``S·(5e-3 s + 5e-6 s·N·T)`` (measured 3-8 ms per step, 30-40 µs per
    agent-step in large batches).  Memory: 150 bytes per event at up to one event per
    agent-step when events are recorded (measured 0.2-0.25).
    """
    N, T, S = _n(agents), _n(trials), _n(steps)
    seconds = S * (5e-3 + 5e-6 * N * T)
    memory = (150 * N * T * S if record_events else 0.0) + 64 * N * T * 100
    what = _describe({"agents": agents, "trials": trials, "steps": steps}, names)
    return Estimate(what, memory, seconds, f"{N * T * S:.3g} agent-steps")


def patrol(
    agents: int,
    trials: int,
    episodes: int,
    max_episode_steps: int,
    record_events: bool = True,
    names: Mapping[str, str] | None = None,
    free_cells: int = 0,
) -> Estimate:
    """Grid-patrol trials (:func:`lctgames.sim.patrol.simulation.simulate_patrol`), at most
    ``E·S`` steps (episodes times the step cap; measured episodes end after a tenth of
    the default cap).  Time: ``E·S·(1.5e-3 s + 1.2e-5 s·N·T)`` (measured 1.6-4 ms per
    step for 5-50 trials of 4 agents).  Memory: 100 kB per agent-trial of learning state
    (measured 65 kB) and, with events, 2 bytes per agent-step at the cap (measured 0.001
    events of 150 bytes per agent-step).  With ``free_cells``, the map's distance table
    (:func:`patrol_distances`) is added."""
    N, T, E, S = _n(agents), _n(trials), _n(episodes), _n(max_episode_steps)
    seconds = E * S * (1.5e-3 + 1.2e-5 * N * T)
    memory = (2 * N * T * E * S if record_events else 0.0) + 1e5 * N * T
    if free_cells:
        table = patrol_distances(free_cells, "")
        seconds, memory = seconds + table.seconds, memory + table.bytes
    what = _describe(
        {"agents": agents, "trials": trials, "episodes": episodes,
         "max_episode_steps": max_episode_steps},
        names,
    )  # fmt: skip
    if free_cells:  # the table alone may not fit: say it is counted
        what += f" on a map of {free_cells} free cells (their distance table included)"
    return Estimate(what, memory, seconds, f"up to {E * S * N * T:.3g} agent-steps")


def patrol_distances(free_cells: int, what: str) -> Estimate:
    """The all-pairs distance table of a patrol map of ``F`` free cells
    (:attr:`lctgames.sim.patrol.world.PatrolMap.dist`): ``8·F²`` bytes of ``int64``
    distances plus one block of scipy's ``float64`` rows and their temporaries (about
    100 MB), and ``F²·2.5e-7 s`` of scipy's
    breadth-first searches (measured 1-5e-7 s per pair for 1 000-10 000 cells, the
    higher values on a loaded machine).
    """
    F = _n(free_cells)
    memory = 8.0 * F * F + 3 * 8.0 * min(F * F, 2.0**22)
    return Estimate(
        f"{what}: distances between its {free_cells} free cells",
        memory,
        2.5e-7 * F * F,
        f"{F * F:.3g} cell pairs",
    )


def multiforage(
    rewards: int,
    agents: Iterable[int],
    trials: int,
    train: int,
    evaluate: int,
    steps: int,
    log_events: str = "none",
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """Learning multi-foraging teams (:func:`lctgames.sim.multiforage.simulation.run_teams`): one
    team per reward, team size and trial, all ``train + evaluate`` trials of ``steps``
    steps in one batch.

    With ``R`` robots in all (rewards x the sum of the sizes x trials) and ``B·N`` robot
    slots (teams x the largest size): time ``(train + evaluate)·steps·(2.5e-3 s +
    7e-6 s·R)`` (measured 2.3-4.4 ms per step for 1-320 robots); memory 60 kB per slot
    (Q tables, visit counts, per-trial records; measured 56-57 kB) and, for the logged
    trials, 150 bytes per event at up to 0.5 events per robot-step (measured 0.16 at 8
    robots).
    """
    sizes = [_n(n) for n in agents]
    Rw, E, T, K, S = _n(rewards), _n(trials), _n(train), _n(evaluate), _n(steps)
    robots = Rw * sum(sizes) * E
    slots = Rw * len(sizes) * E * max(sizes, default=0.0)
    seconds = (T + K) * S * (2.5e-3 + 7e-6 * robots)
    logged = {"all": T + K, "eval": K}.get(log_events, 0.0)
    memory = 6e4 * slots + 150 * 0.5 * robots * S * logged
    span = f"{min(sizes):g}-{max(sizes):g}" if len(sizes) > 1 else f"{max(sizes, default=0):g}"
    what = _describe({"agents": span, "trials": trials, "train": train}, names)
    return Estimate(what, memory, seconds, f"{(T + K) * S * robots:.3g} robot-steps")


def paths(
    agents: int,
    trials: int,
    runs: int,
    n_paths: int,
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """Path-choice experiments (:func:`lctgames.sim.paths.simulation.simulate_paths`).

    Time: ``R·(5e-3 s + 5e-6 s·N·T)`` (measured 2-5 ms per run, 2-4 µs per agent-run in
    large batches).  Memory: ``(120 + 16·P)`` bytes per agent-run (the records and the
    event log, one row per agent-run).
    """
    N, T, R = _n(agents), _n(trials), _n(runs)
    seconds = R * (5e-3 + 5e-6 * N * T)
    memory = (120 + 16 * _n(n_paths)) * N * T * R
    what = _describe({"agents": agents, "trials": trials, "runs": runs}, names)
    return Estimate(what, memory, seconds, f"{N * T * R:.3g} agent-runs")


def tree_paths(conflicts: float, n_methods: int, what: str) -> Estimate:
    """Simulating every stationary path of an LCT game
    (:func:`lctgames.extensive.lct_tree.path_payoffs`): one vectorized step per conflict,
    ``conflicts·(1e-4 s + n²·1e-8 s)`` (measured 40-80 µs per conflict for n = 3)."""
    c = _n(conflicts)
    seconds = c * (1e-4 + _n(n_methods) ** 2 * 1e-8)
    return Estimate(what, 0.0, seconds, f"{c:.3g} conflicts per path")


def tree_nodes(nodes: float, what: str) -> Estimate:
    """An LCT game tree (:func:`lctgames.extensive.lct_tree.build_tree`): 200 bytes and
    1.5 µs per node (measured 176-186 bytes and 0.9-1.3 µs)."""
    n = _n(nodes)
    return Estimate(what, 200.0 * n, 1.5e-6 * n, f"{n:.3g} nodes")


def synthetic_log(
    robots: int,
    trials: int,
    horizon: float,
    cycle: float,
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """A synthetic event log (:func:`lctgames.events.synth.synthesize`) of about
    ``robots·trials·horizon/cycle`` events (``cycle``: the shortest mean cycle of the
    model): 800 bytes and 150 µs per event (measured 713-716 bytes, 138-146 µs)."""
    events = _n(robots) * _n(trials) * _n(horizon) / float(cycle)
    what = _describe({"robots": robots, "trials": trials, "horizon": horizon}, names)
    return Estimate(what, 800.0 * events, 1.5e-4 * events, f"about {events:.3g} events")


def bootstrap(
    replicates: int,
    observations: int,
    series: int,
    names: Mapping[str, str] | None = None,
) -> Estimate:
    """Bootstrap refits of the density law (:func:`lctgames.experiments.density.fit_density`):
    ``B·S·(2e-3 s + n·2e-6 s)`` for ``S`` series of ``n`` observations in all, and
    ``16·B·n`` bytes for the resampled indices and means plus ``64·B·S`` of kept
    parameters."""
    B, n, S = _n(replicates), _n(observations), _n(series)
    seconds = B * S * (2e-3 + n * 2e-6)
    memory = 16 * B * n + 64 * B * S
    what = _describe({"bootstrap": replicates}, names) + f" over {series} series"
    return Estimate(what, memory, seconds, f"{B * S:.3g} fits")


def equilibria_vertices(m: int, n: int) -> float:
    """Expected vertices of one best-response polytope of a random ``m x n`` game:
    ``12.2 * 2.16^(s - 4)`` with ``s = (m + n) / 2`` (measured on random square games:
    12, 50, 270, 1100, 5000, 28000, 127000 vertices at n = 4, 6, ..., 16), at most the
    ``C(m + n, m)`` bases."""
    M, N = _n(m), _n(n)
    s = (M + N) / 2
    try:
        bases = float(math.comb(int(M + N), int(M))) if M + N < 10_000 else math.inf
    except (OverflowError, ValueError):
        bases = math.inf
    e = s - 4  # beyond 900 the power overflows a float (2.16^920 ~ 1e308)
    return min(bases, 12.2 * 2.16**e if e < 900 else math.inf)


def equilibria(
    m: int,
    n: int,
    *,
    max_seconds: float | None = None,
    symmetric: bool = False,
    what: str | None = None,
) -> Estimate:
    """All extreme equilibria of an ``m x n`` game
    (:func:`lctgames.equilibria.nash.nash_equilibria`).

    With ``V`` = :func:`equilibria_vertices` and ``s = (m + n) / 2``: time ``V·(1e-7 s·s²
    + 2e-6 s)`` for each polytope enumerated plus 1 ms (qhull measured 10 ms, 72 ms, 0.7 s
    and 3-8 s at n = 10, 12, 14, 16 on a loaded 2-core machine), counted 1.5 times for a
    bimatrix game (one qhull polytope and the partner solves) and once for a symmetric
    one; memory ``200·s·V`` bytes (qhull's facets and neighbours, the vertices and their
    labels; measured 35 MB at n = 12 and 58 MB at n = 14, where this gives 34 and 78).
    With ``max_seconds`` the engine stops within about twice that and holds
    its pivoting tableaux under the memory limit (it is passed the limit), so the time
    is at most ``2 * max_seconds`` and the memory that of the vertices found by then.
    """
    V = equilibria_vertices(m, n)
    s = (_n(m) + _n(n)) / 2
    polytopes = 1.0 if symmetric else 1.5
    seconds = 1e-3 + polytopes * V * (1e-7 * s * s + 2e-6)
    memory = 200.0 * s * V
    if max_seconds is not None:
        rate = seconds / max(memory, 1.0)
        seconds = min(seconds, 2.0 * float(max_seconds))
        memory = min(memory, seconds / rate if rate > 0 else memory)
    label = what or f"equilibria of a {m} x {n} game"
    return Estimate(label, memory, seconds, f"about {polytopes * V:.3g} polytope vertices")


def total(estimates: Iterable[Estimate], what: str, parallel: int = 1) -> Estimate:
    """Many runs, ``parallel`` at a time: their time adds up (divided by ``parallel``),
    and the memory is that of the ``parallel`` largest runs together."""
    est = list(estimates)
    p = max(1, int(parallel))
    seconds = sum(e.seconds for e in est) / p
    biggest = sorted((e.bytes for e in est), reverse=True)[:p]
    return Estimate(what, float(sum(biggest)), seconds, f"{len(est)} runs")
