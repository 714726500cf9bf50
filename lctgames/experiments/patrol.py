"""The experiments of Hernández et al. (2012) on the patrol simulator (figures and reproduction).

* :func:`state_visits` — the learning steps taken from one state (a T-junction entered
  facing east), per trial, for the paper's Figures 2-4 ("the first 100 steps of the
  algorithm in state 34 of map B");
* :func:`multiplier_study` — the four multipliers of the initial values on one map: Q
  values at the figure's T-junction, how often west or east is chosen there, and the
  steps per episode (paper §4: "the multiplier affects the frequency of the selection of
  west or east actions.  The bigger the frequency, the better the performance");
* :func:`gamma_study` — steps of the first episode against γ (paper §4: "experiments of one
  episode with values from 0.1 to 0.9");
* :func:`sharing_study` — a team of agents with and without shared explored sets: steps
  per episode and the division of labour;
* :func:`patrol_task` — the ``patrol`` sweep task (one batch of trials per run).

Every function takes a ``seed``; its runs use seeds derived from it and the run's
position in the study (``[seed, i]``), so a study is reproducible and its parts are
independent.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from lctgames.core import budget
from lctgames.core.numeric import t_half_width
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import COUNT, POSITIVE, PROBABILITY, WEIGHT
from lctgames.errors import LctInputError
from lctgames.sim.contract import Selector
from lctgames.sim.patrol import (
    FIGURE_STATES,
    PatrolConfig,
    PatrolMap,
    PatrolResult,
    simulate_patrol,
)
from lctgames.sim.selectors import parse_selector
from lctgames.sweep import Param, flag, register_task, run_seed, text

__all__ = [
    "MULTIPLIERS",
    "state_visits",
    "mean_band",
    "multiplier_study",
    "gamma_study",
    "sharing_study",
    "patrol_task",
]

#: The paper's multipliers of the initial Q values.
MULTIPLIERS = (1.0, 10.0, 100.0, 1000.0)


def state_visits(
    result: PatrolResult, orientation: int, limit: int = 100, agent: int = 0
) -> dict[str, np.ndarray]:
    """The first ``limit`` learning steps of ``agent`` from the watched cell entered with
    ``orientation``, per trial (run the simulation with ``watch=cell``).

    Returns
    -------
    dict
        ``reward``, ``discounted`` (``γ max Q(s')``), ``action`` (-1 where a trial had fewer
        visits), shape (trials, limit); ``q`` (the state's four Q values after each
        update), shape (trials, limit, 4); ``count``, visits per trial (all of them, not
        only the first ``limit``); ``step``, the time step of each visit.
    """
    tr = result.trace
    if tr is None or "visits" not in tr:
        raise LctInputError("this result has no visit log: run with watch=<cell>")
    v = tr["visits"]
    B = result.trials
    out = {
        "reward": np.full((B, limit), np.nan),
        "discounted": np.full((B, limit), np.nan),
        "q": np.full((B, limit, 4), np.nan),
        "action": np.full((B, limit), -1, dtype=np.int64),
        "step": np.full((B, limit), -1, dtype=np.int64),
        "count": np.zeros(B, dtype=np.int64),
    }
    sel = (v["orientation"] == orientation) & (v["agent"] == agent)
    for b in range(B):
        rows = np.flatnonzero(sel & (v["trial"] == b))
        out["count"][b] = rows.size
        rows = rows[:limit]
        n = rows.size
        for k in ("reward", "discounted", "action", "step"):
            out[k][b, :n] = v[k][rows]
        out["q"][b, :n] = v["q"][rows]
    return out


def mean_band(
    x: np.ndarray, min_n: int = 2, kind: str = "ci"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over the first axis (NaN ignored) and a band: ``kind="ci"``, the 95%
    confidence interval of the mean (t quantile); ``kind="spread"``, the 2.5 and 97.5
    percentiles of the values (where single runs lie).  NaN where fewer than ``min_n``
    values are known."""
    x = np.asarray(x, dtype=float)
    ok = np.isfinite(x)
    n = ok.sum(axis=0)
    few = n < min_n
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, np.nansum(x, axis=0) / np.maximum(n, 1), np.nan)
        if kind == "spread":
            fill = np.where(ok, x, np.nan)
            cols = ~few
            lo, hi = np.full(mean.shape, np.nan), np.full(mean.shape, np.nan)
            if cols.any():
                lo[cols], hi[cols] = np.nanpercentile(fill[:, cols], [2.5, 97.5], axis=0)
        elif kind == "ci":
            dev = np.where(ok, x - mean, 0.0)
            sd = np.sqrt((dev**2).sum(axis=0) / np.maximum(n - 1, 1))
            # one value has no interval: a zero-width band (NaN anyway below min_n >= 2)
            half = np.where(n >= 2, t_half_width(sd, n), 0.0)
            lo, hi = mean - half, mean + half
        else:
            raise LctInputError(f"kind must be 'ci' or 'spread', got {kind!r}")
    nan = np.where(few, np.nan, 0.0)
    return mean + nan, lo + nan, hi + nan


def multiplier_study(
    pmap: str | PatrolMap = "B",
    multipliers: Iterable[float] = MULTIPLIERS,
    *,
    trials: int = 20,
    episodes: int = 8,
    max_episode_steps: int | None = 4000,
    limit: int = 100,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    **config: Any,
) -> dict:
    """One agent on ``pmap`` under each multiplier; the figure's T-junction watched.

    Returns
    -------
    dict
        ``{multiplier: {"visits": state_visits(...), "episode_steps": (trials,
        episodes), "complete": ..., "west_east": share of the visits to the T-junction
        (entered facing east) that chose west or east}}`` and ``"state": (cell,
        orientation)``.
    """
    name = pmap if isinstance(pmap, str) else pmap.name
    if name not in FIGURE_STATES:
        raise LctInputError(f"no figure state for map {name!r}; maps: {', '.join(FIGURE_STATES)}")
    cell, ori = FIGURE_STATES[name]
    out: dict[str | float, object] = {"state": (cell, ori)}
    ms = list(multipliers)
    for i, m in enumerate(ms):
        cfg = PatrolConfig(
            pmap, 1, episodes, multiplier=m, max_episode_steps=max_episode_steps, **config
        )
        # seeded by content (the multiplier), never by the position in the list
        cell_seed = run_seed(seed, {"map": name, "multiplier": float(m)}, 0)
        res = simulate_patrol(cfg, trials=trials, seed=cell_seed, watch=cell)
        vis = state_visits(res, ori, limit)
        assert res.trace is not None  # recorded because a cell is watched
        v = res.trace["visits"]
        acts = v["action"][(v["orientation"] == ori) & (v["agent"] == 0)]
        out[m] = {
            "visits": vis,
            "episode_steps": res.episode_steps,
            "complete": res.complete,
            "west_east": float(np.isin(acts, (1, 3)).mean()) if acts.size else float("nan"),
            "choices": np.bincount(acts, minlength=4),
        }
        if progress is not None:
            progress(i + 1, len(ms))
    return out


def gamma_study(
    pmap: str | PatrolMap = "A",
    gammas: Iterable[float] = (0.1, 0.3, 0.5, 0.7, 0.9),
    *,
    trials: int = 20,
    episodes: int = 1,
    multiplier: float = 100.0,
    max_episode_steps: int | None = None,
    seed: int = 0,
    progress: ProgressCallback | None = None,
) -> dict:
    """Steps per episode of one agent against γ: ``{gamma: episode_steps (trials,
    episodes)}`` (with ``"complete"`` per γ under ``(gamma, "complete")``)."""
    out: dict[float | tuple[float, str], np.ndarray] = {}
    gs = list(gammas)
    for i, g in enumerate(gs):
        cfg = PatrolConfig(
            pmap, 1, episodes, multiplier=multiplier, gamma=g, max_episode_steps=max_episode_steps
        )
        res = simulate_patrol(cfg, trials=trials, seed=run_seed(seed, {"gamma": float(g)}, 0))
        out[g] = res.episode_steps
        out[g, "complete"] = res.complete
        if progress is not None:
            progress(i + 1, len(gs))
    return out


def sharing_study(
    pmap: str | PatrolMap = "A",
    n_agents: int = 4,
    *,
    trials: int = 10,
    episodes: int = 10,
    selector: str = "ei",
    seed: int = 0,
    progress: ProgressCallback | None = None,
    **config: Any,
) -> dict[bool, PatrolResult]:
    """A team with shared and with private explored sets: ``{True: result, False:
    result}`` (same seeds, so the two differ only in the sharing)."""
    out: dict[bool, PatrolResult] = {}
    for i, share in enumerate((True, False)):
        cfg = PatrolConfig(pmap, n_agents, episodes, share=share, **config)
        out[share] = simulate_patrol(cfg, selector, trials=trials, seed=[seed, 0])
        if progress is not None:
            progress(i + 1, 2)
    return out


# ---------------------------------------------------------------------------
# The sweep task


def _patrol_setup(params: dict) -> tuple[PatrolConfig, Selector]:
    """The patrol run's config and selector."""
    cfg = PatrolConfig(
        params["map"],
        params["agents"],
        params["episodes"],
        methods=params["methods"],
        multiplier=params["multiplier"],
        gamma=params["gamma"],
        epsilon=params["epsilon"],
        incremental=params["incremental"],
        share=params["share"],
        battery=params["battery"],
        max_episode_steps=params["max_episode_steps"],
    )
    sel = parse_selector(params["selector"], "patrol", methods=cfg.labels, weight=params["weight"])
    return cfg, sel


def patrol_task(params: dict, seed: int) -> dict:
    """Grid patrol trials (Hernández et al. 2012): the summary of
    :meth:`PatrolResult.summary` (steps to eat all dots per episode, idleness, division of
    labour, conflicts).

    Parameters (see :class:`lctgames.sim.patrol.PatrolConfig`): ``map`` (``A``, ``B`` or map
    text), ``agents``, ``episodes``, ``multiplier``, ``gamma``, ``epsilon``,
    ``incremental``, ``share``, ``battery`` (null = unlimited), ``max_episode_steps``
    (null = the default cap), ``methods``, ``selector`` (``ei``, ``msl1``, ``msl2``,
    ``rnd`` or a method), ``weight`` (EI cost weight), ``trials``.
    """
    try:
        cfg, sel = _patrol_setup(params)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"patrol task: {exc}") from None
    return simulate_patrol(cfg, sel, trials=int(params["trials"]), seed=seed).summary()


def _patrol_estimate(params: dict) -> budget.Estimate:
    cfg, _ = _patrol_setup(params)
    return budget.patrol(cfg.n_agents, params["trials"], cfg.episodes, cfg.max_episode_steps,
                         False, free_cells=cfg.map.n_free)  # fmt: skip


_PATROL_PARAMS = {
    "map": Param("A", text("a built-in map (A, B) or a map as text")),
    "agents": Param(4, COUNT),
    "episodes": Param(5, COUNT),
    "multiplier": Param(100.0, POSITIVE),
    "gamma": Param(0.1, PROBABILITY),
    "epsilon": Param(0.0, PROBABILITY),
    "incremental": Param("streak", text("an incremental-reward rule (PatrolConfig)")),
    "share": Param(True, flag),
    "battery": Param(None, COUNT, nullable=True),
    "max_episode_steps": Param(None, COUNT, nullable=True),
    "methods": Param("wait:4,back:4,swap:3", text("comma-separated methods")),
    "selector": Param("ei", text("a selector name")),
    "weight": Param(1.0, WEIGHT),
    "trials": Param(1, COUNT),
}
_PATROL_PER_TRIAL = (
    "episode_steps", "complete", "idleness_mean", "idleness_worst", "overlap", "exclusive",
    "conflicts", "homing_trips", "stranded", "trial_steps_mean",
)  # fmt: skip
register_task(
    "patrol",
    params=_PATROL_PARAMS,
    check=_patrol_setup,
    estimate=_patrol_estimate,
    per_trial=_PATROL_PER_TRIAL,
)(patrol_task)
