"""Foraging experiments: the AIBO study, group-size sweeps, the demo, the sweep task.

Helpers that run :func:`lctgames.sim.foraging.simulate` several times:
:func:`aibo_preliminary_q` and :func:`aibo_experiment` (thesis §4.3), :func:`group_sweep`
(pucks against group size, thesis Figs 4.1-4.4, 6.1, 6.2) and :func:`default_demo_events`
(the ``lctgames demo`` log); and the ``forage`` sweep task (:func:`forage_task`, registered
with :func:`lctgames.sweep.register_task`).
"""

from __future__ import annotations

import inspect
import math
from dataclasses import replace
from time import perf_counter, process_time

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import COUNT, NON_NEGATIVE, NON_NEGATIVE_INT, POSITIVE, Rule
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.sim.contract import Selector, check_trials
from lctgames.sim.foraging import (
    FUEL_MODELS,
    MAX_AGENTS,
    PRESETS,
    ForagingConfig,
    simulate,
    train_acim,
)
from lctgames.sim.selectors import (
    AcimSelector,
    AcimTable,
    EISelector,
    RandomSelector,
    as_selector,
    parse_selector,
)
from lctgames.sweep import (
    Param,
    fingerprint,
    one_of,
    predicate,
    register_task,
    run_grid,
    table_of,
    text,
)

__all__ = [
    "aibo_preliminary_q",
    "aibo_experiment",
    "group_sweep",
    "default_demo_events",
    "forage_task",
]


def aibo_preliminary_q(
    config: ForagingConfig | None = None,
    *,
    minutes: float = 15.0,
    selector=None,
    seed=None,
    progress: ProgressCallback | None = None,
) -> np.ndarray:
    """Q tables learned in a preliminary EI run of the AIBO setting (thesis §4.3).

    The thesis's robots could not learn within one 10-minute trial, so EI learned for about
    15 minutes first and every trial started from those Q values.  Here the preliminary run
    is a chain of trials of ``config`` (default :meth:`ForagingConfig.aibo`) whose lengths
    add up to ``minutes``: each starts with fresh pucks (the cans put back) and the Q tables
    the previous one ended with; a trial stops early when all pucks are in.

    Parameters
    ----------
    config : ForagingConfig, optional
        The world (default the AIBO preset).
    minutes : float
        Total simulated learning time (default 15).
    selector : EISelector or str, optional
        The learner (default ``EISelector()``, thesis parameters).
    seed : int, Generator or None
    progress : callable, optional
        ``progress(done, total)`` in whole simulated seconds, after each trial.

    Returns
    -------
    ndarray, shape (robots, methods)
        Final Q tables (learned -EI per method per robot), for ``simulate(q_init=...)``.

    References
    ----------
    Thesis §4.3 (preliminary learning of about 15 minutes; its Q values start each trial).
    """
    cfg = ForagingConfig.aibo() if config is None else config
    sel = EISelector() if selector is None else as_selector(selector, "forage", cfg.methods)
    if not sel.learns:
        raise LctInputError(f"selector {sel.label!r} has no Q tables to learn")
    total = Rule(low=0, high=10000, low_open=True).check("minutes", minutes) * 60.0
    left = total
    rng = np.random.default_rng(seed)
    q = None
    while left > 0.5 * cfg.dt:
        c = replace(cfg, minutes=min(cfg.minutes, left / 60.0))
        res = simulate(c, sel, trials=1, seed=rng, q_init=q)
        if res.q is None:  # a learning selector always returns its tables (checked above)
            raise RuntimeError(f"selector {sel.label!r} returned no Q tables")
        q = res.q[0]
        left -= float(res.trial_time[0])
        if progress is not None:
            n = round(total)
            progress(n if left <= 0.5 * cfg.dt else min(round(total - left), n - 1), n)
    if q is None:
        raise LctInputError(f"minutes must cover at least one simulation tick, got {minutes!r}")
    return q


def aibo_experiment(
    config: ForagingConfig | None = None,
    *,
    trials: int = 10,
    prelim_minutes: float = 15.0,
    seed: int = 0,
) -> dict:
    """The AIBO experiment of thesis §4.3: EI (from preliminary Q), noise and repel.

    EI first learns for ``prelim_minutes`` (:func:`aibo_preliminary_q`); then ``trials``
    trials each of EI (every trial starting from those Q values), fixed noise and fixed
    repel.  Seeds derive from ``seed`` and the method, so each method's trials are the same
    whatever else is run.

    Parameters
    ----------
    config : ForagingConfig, optional
        Default :meth:`ForagingConfig.aibo`; its methods must include ``noise`` and
        ``repel`` (the fixed baselines).
    trials : int
        Trials per method (the thesis kept 10 EI, 8 noise and 9 repel trials).
    prelim_minutes : float
        Length of the preliminary learning run.
    seed : int

    Returns
    -------
    dict
        ``q_init`` (robots x methods), ``methods``, and per selector (``"ei"``, ``"noise"``,
        ``"repel"``) its :meth:`ForagingResult.summary` (per trial ``delivered``,
        ``trial_minutes`` — until the last puck or the time limit —, ``pucks_per_minute``,
        ``conflicts``, ...) plus ``q``, the final Q tables as an array (trials x robots x
        methods: learned -EI; None for the fixed methods).

    References
    ----------
    Thesis §4.3, Figures 4.14 (pucks per minute), 4.15 (conflicts), 4.16 (learned -EI).
    """
    cfg = ForagingConfig.aibo() if config is None else config
    for m in ("noise", "repel"):
        if m not in cfg.methods:
            raise LctInputError(f"the AIBO experiment needs method {m!r} among the methods")
    q0 = aibo_preliminary_q(
        cfg, minutes=prelim_minutes, seed=np.random.SeedSequence([int(seed), 0])
    )
    out = {"q_init": q0, "methods": cfg.methods}
    for i, sel in enumerate(("ei", "noise", "repel")):
        res = simulate(
            cfg,
            sel,
            trials=trials,
            seed=np.random.SeedSequence([int(seed), 1 + i]),
            q_init=q0 if sel == "ei" else None,
        )
        out[sel] = {**res.summary(), "q": res.q}
    return out


def _group_cell(params: dict, seed: int) -> dict:
    """One (group size, selector) cell of :func:`group_sweep` (a :func:`run_grid` task)."""
    t0, c0 = perf_counter(), process_time()
    cfg = replace(params["config"], n_agents=params["size"])
    sel = params["parsed"][params["selector"]]
    out = simulate(cfg, sel, trials=params["trials"], seed=seed).summary()
    out["wall"] = perf_counter() - t0
    out["cpu"] = process_time() - c0  # on a shared machine: what an idle core would take
    return out


def group_sweep(
    config: ForagingConfig,
    selectors,
    sizes,
    *,
    trials: int,
    seed: int = 0,
    workers: int = 1,
    table: AcimTable | None = None,
    progress: ProgressCallback | None = None,
    out=None,
    scheduler=None,
) -> dict:
    """Run every (group size, selector) cell of a pucks-vs-group-size figure.

    Each cell is a batch of ``trials`` trials of ``config`` with ``n_agents`` set to the
    size, run through the sweep path (:func:`lctgames.sweep.run_grid`): its seed is
    :func:`lctgames.sweep.run_seed` of ``seed`` and the cell's content (size, selector,
    trials and the fingerprint of the world and the ACIM table), so the result depends
    neither on ``workers``, on the order the cells finish in, nor on where a selector
    sits in the list.

    Parameters
    ----------
    config : ForagingConfig
        The world and methods (``n_agents`` is overridden).
    selectors : sequence of str
        Selector names (see :func:`parse_selector`; ``acim`` selectors need ``table``).
    sizes : sequence of int
        Group sizes.
    trials : int
        Trials per cell.
    seed : int
    workers : int
        Worker processes (1 = in this process).
    table : AcimTable, optional
        The off-line table of the ``acim`` selectors (:func:`train_acim`).
    progress : callable, optional
        ``progress(done, total)`` in cells, as each cell finishes.
    out : path, optional
        Keep the cells as sweep records in this JSON Lines file: a rerun resumes, running
        only the cells without a record.
    scheduler : str or distributed.Client, optional
        Run the cells on a Dask cluster.

    Returns
    -------
    dict
        ``{(size, selector): summary}``: the cell's :meth:`ForagingResult.summary` (per
        trial ``delivered``, ``delivered_half``, ``dead``, ``conflicts``,
        ``trial_minutes``, ...; ``method_share``, ``q_mean``) plus ``wall`` and ``cpu``
        (seconds of wall and of CPU time the cell took), as JSON data (NaN as None).

    References
    ----------
    Thesis §4.2 and §6.1 (Figures 4.1, 6.1 and 6.2: pucks against group size).
    """
    sels = list(dict.fromkeys(str(x) for x in selectors))
    # fails early on a bad name
    parsed = {s: parse_selector(s, "forage", methods=config.methods, table=table) for s in sels}
    trials = check_trials(trials)
    size_rule = Rule(integer=True, low=1, high=MAX_AGENTS)
    sizes = sorted({size_rule.check("group size", n) for n in sizes}, reverse=True)
    records = run_grid(
        _group_cell,
        # big groups first keeps the workers busy to the end
        {"size": sizes, "selector": sels},
        seed=seed,
        fixed={"trials": trials, "world": fingerprint((config, table))},
        context={"config": config, "parsed": parsed},
        workers=0 if workers <= 1 else workers,
        scheduler=scheduler,
        out=out,
        progress=progress,
    )
    return {(r["params"]["size"], r["params"]["selector"]): r["result"] for r in records}


def default_demo_events(seed=0) -> EventLog:
    """A small, informative foraging event log for ``lctgames demo``.

    Ten robots with noise, aggression and repel, chosen at random at every conflict
    (RND, so every joint cell of the 3 x 3 game gets data), four trials of five simulated
    minutes in the default world (:class:`ForagingConfig`: 15 m x 15 m, 40 respawning
    pucks; about 2,200 conflicts, at least 150 in every joint cell).  Runs in a few
    seconds.

    Parameters
    ----------
    seed : int, Generator or None

    Returns
    -------
    lctgames.events.EventLog
    """
    cfg = ForagingConfig(n_agents=10, methods=("noise", "aggression", "repel"), minutes=5.0)
    return simulate(cfg, RandomSelector(), trials=4, seed=seed).event_log()


# ---------------------------------------------------------------------------
# The sweep task


def _arena(value):
    """A square arena's side or ``[width, height]``, as ForagingConfig takes it."""
    return (value, value) if isinstance(value, int | float) else tuple(value)


def _forage_setup(params: dict) -> tuple[ForagingConfig, Selector]:
    """The foraging run's config and selector (an ACIM selector still without its table).

    ForagingConfig validates the world's parameters (its ranges, and those that depend on
    each other: ``n_moving <= n_pucks``, ``speed * dt`` within a robot radius, the methods'
    durations ``>= dt``, a leak only for a method the run simulates).  A world parameter
    left null keeps the preset's value.
    """
    fuel = params["fuel_limit"]
    world = {k: params[k] for k in _FORAGE_WORLD if params[k] is not None}
    if "arena" in world:
        world["arena"] = _arena(world["arena"])
    cfg = ForagingConfig.preset(
        str(params["preset"]),
        n_agents=params["agents"],
        methods=params["methods"],
        minutes=float(params["minutes"]),
        fuel_limit=math.inf if fuel is None else float(fuel),
        fuel_model=params["fuel_model"],
        **world,
    )
    return cfg, parse_selector(str(params["selector"]), "forage", methods=cfg.methods)


def forage_task(params: dict, seed: int) -> dict:
    """Foraging trials: the summary of :meth:`ForagingResult.summary` (thesis Figs 4.1-4.4).

    Parameters (see :class:`lctgames.sim.foraging.ForagingConfig`): ``agents``,
    ``selector`` (``rnd``, ``ei``, ``ei:W``, ``acim``, ``acim:WT,WF`` or a method; an
    ACIM table is trained first, with ``acim_trials`` RND trials per group size),
    ``methods``, ``minutes``, ``trials``, ``fuel_limit`` (null = unlimited),
    ``fuel_model`` (``motion``, ``coordinating``, ``distance``), ``preset`` (the world:
    ``default``, ``classic``, ``slow``, ``aibo``; see
    :data:`lctgames.sim.foraging.PRESETS`), and the world's fields ``leaks`` (method
    label -> extra, unreported fuel per second of motion, e.g. ``{aggression = 0.5}``),
    ``arena`` (a square's side in m, or ``[width, height]``), ``dt``, ``n_moving``,
    ``conflict_distance``, ``max_conflict``, ``aggression_stop``, ``aggression_meek`` and
    ``aggression_push``: their defaults are ForagingConfig's, except that ``arena`` and
    ``n_moving``, which presets set, default to null (the preset's value).  The runs of
    a sweep that leaves them at their defaults are keyed and seeded as before they existed
    (a run's seed derives from the parameters it was given, not from the task's defaults).
    """
    cfg, sel = _forage_setup(params)
    rng = np.random.default_rng(seed)
    if isinstance(sel, AcimSelector):
        sel = sel.with_table(train_acim(cfg, trials=int(params["acim_trials"]), seed=rng))
    return simulate(cfg, sel, trials=int(params["trials"]), seed=rng).summary()


def _forage_estimate(params: dict) -> budget.Estimate:
    cfg, sel = _forage_setup(params)
    runs = [budget.foraging(cfg.n_agents, params["trials"], cfg.minutes, cfg.dt)]
    if isinstance(sel, AcimSelector):  # training: RND trials at each of its group sizes
        sizes = inspect.signature(train_acim).parameters["group_sizes"].default
        for g in sizes:
            runs.append(budget.foraging(g, params["acim_trials"], cfg.minutes, cfg.dt))
    return budget.total(runs, "one forage run")


_FORAGE_PARAMS = {
    "agents": Param(10, COUNT),
    "selector": Param("rnd", text("a selector name")),
    "methods": Param("noise,aggression,repel", text("comma-separated methods")),
    "minutes": Param(20.0, POSITIVE),
    "trials": Param(1, COUNT),
    "fuel_limit": Param(None, POSITIVE, nullable=True),
    "fuel_model": Param("motion", one_of(*FUEL_MODELS)),
    "preset": Param("default", one_of(*PRESETS)),
    "acim_trials": Param(2, COUNT),
}


def _is_arena(v) -> bool:
    def side(x):
        return isinstance(x, int | float) and not isinstance(x, bool) and x > 0

    return side(v) or (isinstance(v, list | tuple) and len(v) == 2 and all(map(side, v)))


#: ForagingConfig fields the task passes through (their own ranges, and the constraints
#: between them, are ForagingConfig's: :func:`_forage_setup` checks every run with it).
_FORAGE_WORLD = {
    "leaks": table_of(NON_NEGATIVE, "method label"),
    "arena": predicate("a square's side in m or [width, height]", _is_arena),
    "dt": POSITIVE,
    "n_moving": NON_NEGATIVE_INT,
    "conflict_distance": NON_NEGATIVE,
    "max_conflict": POSITIVE,
    "aggression_stop": POSITIVE,
    "aggression_meek": POSITIVE,
    "aggression_push": POSITIVE,
}


def _world_param(name: str, rule) -> Param:
    """A ForagingConfig field as a task parameter: a field some preset sets defaults to
    null (the preset's value), any other to ForagingConfig's own default (``leaks``: an
    empty table, no leak)."""
    if any(name in p for p in PRESETS.values()):
        return Param(None, rule, nullable=True)
    default = getattr(ForagingConfig, name)
    return Param(dict(default) if name == "leaks" else default, rule)


_FORAGE_PARAMS.update({k: _world_param(k, rule) for k, rule in _FORAGE_WORLD.items()})
# Result lists with one value per trial (lctgames.sweep.summary pools them over trials).
_FORAGE_PER_TRIAL = (
    "delivered", "delivered_half", "dead", "conflicts", "trial_minutes",
    "pucks_per_minute", "mean_fuel",
)  # fmt: skip
register_task(
    "forage",
    params=_FORAGE_PARAMS,
    check=_forage_setup,
    estimate=_forage_estimate,
    per_trial=_FORAGE_PER_TRIAL,
)(forage_task)
