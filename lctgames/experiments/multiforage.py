"""Balch's study of reward and diversity: pooling runs and testing its findings.

A study is a set of sweep records of the ``multiforage`` task (:func:`multiforage_task`,
defined here), one per run; each holds, per (reward,
team size) cell, every team's performance, diversity and curves.  Runs with different
seeds have different environments, so :func:`pool` concatenates their teams; the team
(one environment) is the independent unit of every interval.

:func:`findings` checks the paper's claims (Balch, "Reward and diversity in multirobot
foraging", §5-§6):

1. local ≈ shaped > global in performance (Fig. 2);
2. shaped converges fastest (fewest policy changes per trial, Fig. 3, 8 robots);
3. global is the most diverse and shaped the least (Fig. 4);
4. diversity and performance are negatively correlated (Spearman r = -0.96).

For 4 the paper ranks its learning systems (reward x team size) by mean diversity and
mean performance.  Team size drives both (more robots deliver more and can form more
groups), so :func:`diversity_performance` reports that cell-level correlation and also
the one within team sizes (each cell's values minus the mean of its size), which is the
question of the paper's discussion: does the reward that makes a team more diverse make it
perform worse?
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from scipy import stats

from lctgames.core import budget
from lctgames.core.validation import NON_NEGATIVE, POSITIVE, PROBABILITY
from lctgames.errors import LctInputError
from lctgames.events.ei import summarize
from lctgames.sim.multiforage import (
    EVALUATE,
    TEAM_SIZE,
    TRAIN,
    TRIALS,
    MultiForageConfig,
    hand_coded_policy,
    parse_reward,
    policy_q,
    run_teams,
)
from lctgames.sweep import Param, flag, list_of, register_task, text

__all__ = [
    "SEED_REWARDS",
    "pool",
    "cell_stats",
    "diversity_performance",
    "findings",
    "multiforage_task",
]

#: The three rewards of Balch 1999.
SEED_REWARDS = ("local", "global", "shaped")

_TEAM_KEYS = (
    "team_delivered",
    "team_entropy",
    "team_hierarchic_entropy",
    "team_policy_changes",
    "team_delivered_train",
)


def pool(records: Iterable[dict]) -> dict:
    """Pool the teams of several ``multiforage`` records: ``{(reward, n): {key: array}}``.

    Keys are the ``team_*`` lists without the prefix (``delivered``, ``entropy``,
    ``hierarchic_entropy``, ``policy_changes`` (teams x trials), ``delivered_train``);
    curves of different lengths (runs with other trial counts) are not pooled.
    """
    out: dict = {}
    for rec in records:
        for cell in rec["cells"]:
            key = (cell["reward"], int(cell["n_agents"]))
            dst = out.setdefault(key, {})
            for k in _TEAM_KEYS:
                if k not in cell:
                    continue
                v = np.asarray(cell[k], dtype=float)
                name = k[len("team_") :]
                if name in dst and dst[name].shape[1:] != v.shape[1:]:
                    raise ValueError(f"cell {key}: {name} of different lengths cannot be pooled")
                dst[name] = v if name not in dst else np.concatenate([dst[name], v])
    return out


def cell_stats(pooled: dict, confidence: float = 0.95) -> list[dict]:
    """Per cell: mean and confidence interval over teams of performance, diversity and
    policy changes (whole training and its last fifth), and the team count.  Every one of
    them is a count or an entropy, so its interval is clipped at 0."""
    nonneg = (0.0, None)
    rows = []
    for (reward, n), v in sorted(pooled.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        row = {"reward": reward, "n_agents": n, "teams": int(len(v["delivered"]))}
        for name in ("delivered", "entropy", "hierarchic_entropy"):
            row[name] = summarize(v[name], confidence, nonneg).to_dict()
        pc = v.get("policy_changes")
        train = v.get("delivered_train")
        if pc is not None and train is not None and train.shape[1] > 0:
            T = train.shape[1]
            late = slice(T - max(1, T // 5), T)
            row["changes_train"] = summarize(pc[:, :T].mean(axis=1), confidence, nonneg).to_dict()
            row["changes_late"] = summarize(pc[:, late].mean(axis=1), confidence, nonneg).to_dict()
        rows.append(row)
    return rows


def diversity_performance(
    pooled: dict, rewards: Sequence[str] = SEED_REWARDS, diversity: str = "hierarchic_entropy"
) -> dict:
    """Spearman rank correlation of diversity and performance (Balch 1999 §6).

    Parameters
    ----------
    pooled : dict
        From :func:`pool`.
    rewards : sequence of str
        The learning systems to rank (default the paper's three).
    diversity : {"hierarchic_entropy", "entropy"}

    Returns
    -------
    dict
        ``cells``: over (reward, team size >= 2) cells, their means; ``within_size``: the
        same after subtracting each size's mean over the rewards; ``teams_within_size``:
        over all teams, each minus its size's mean.  Each is ``{"r", "p", "n"}``
        (:func:`scipy.stats.spearmanr`).
    """
    sizes = sorted({n for (r, n) in pooled if r in rewards and n >= 2})
    keys = [(r, n) for r in rewards for n in sizes if (r, n) in pooled]
    if len(keys) < 3:
        raise ValueError("need at least three (reward, team size >= 2) cells")
    mdiv = np.array([pooled[k][diversity].mean() for k in keys])
    mperf = np.array([pooled[k]["delivered"].mean() for k in keys])
    size_of = np.array([n for _, n in keys])
    dd, dp = mdiv.copy(), mperf.copy()
    tdiv, tperf = [], []
    for n in sizes:
        m = size_of == n
        dd[m] -= mdiv[m].mean()
        dp[m] -= mperf[m].mean()
        cells = [k for k in keys if k[1] == n]
        d = np.concatenate([pooled[k][diversity] for k in cells])
        p = np.concatenate([pooled[k]["delivered"] for k in cells])
        tdiv.append(d - d.mean())
        tperf.append(p - p.mean())

    def rho(a, b):
        res = stats.spearmanr(a, b)
        return {"r": float(res.statistic), "p": float(res.pvalue), "n": int(len(a))}

    return {
        "diversity": diversity,
        "rewards": list(rewards),
        "cells": rho(mdiv, mperf),
        "within_size": rho(dd, dp),
        "teams_within_size": rho(np.concatenate(tdiv), np.concatenate(tperf)),
    }


def _welch(a, b) -> float:
    """Two-sided p of Welch's t test (NaN with fewer than two values on a side)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or len(b) < 2:
        return float("nan")
    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


def findings(pooled: dict, *, convergence_size: int = 8, alpha: float = 0.05) -> list[dict]:
    """The paper's four claims, each with the numbers that decide it.

    Performance and diversity are compared per team size (sizes >= 2 for diversity) by
    the mean over teams and Welch's t test (level ``alpha``); a claim "A > B" holds at a
    size when A's mean is larger and the test rejects equality, "A ≈ B" when it does not.
    Convergence compares mean policy changes per robot and trial over the whole training
    at ``convergence_size`` robots.

    Returns
    -------
    list of dict
        ``claim``, ``holds`` (True, False or "partly"), ``detail`` (text) and ``numbers``;
        the performance and diversity claims also ``counts``, the sizes their detail
        counts (``sizes`` compared, and at how many each part holds).
    """
    sizes = sorted({n for (r, n) in pooled if r in SEED_REWARDS})
    have = [n for n in sizes if all((r, n) in pooled for r in SEED_REWARDS)]

    def get(r, n, key):
        return pooled[(r, n)][key]

    out = []
    # 1. performance
    sim, lg, sg = [], [], []
    for n in have:
        loc, glo, sha = (get(r, n, "delivered") for r in SEED_REWARDS)
        sim.append(_welch(loc, sha) >= alpha)
        lg.append(loc.mean() > glo.mean() and _welch(loc, glo) < alpha)
        sg.append(sha.mean() > glo.mean() and _welch(sha, glo) < alpha)
    perf = {f"{r}@{n}": float(get(r, n, "delivered").mean()) for n in have for r in SEED_REWARDS}
    k = len(have)
    out.append(
        {
            "claim": "local ≈ shaped > global in performance",
            "holds": _verdict([all(sim), all(lg), all(sg)], [any(sim), any(lg), any(sg)]),
            "detail": f"local≈shaped at {sum(sim)}/{k} sizes, local>global at {sum(lg)}/{k}, "
            f"shaped>global at {sum(sg)}/{k} (Welch p<{alpha:g})",
            "numbers": perf,
            "counts": {
                "sizes": k,
                "local_like_shaped": int(sum(sim)),
                "local_beats_global": int(sum(lg)),
                "shaped_beats_global": int(sum(sg)),
            },
        }
    )
    # 2. convergence
    n8 = convergence_size
    if all((r, n8) in pooled and "policy_changes" in pooled[(r, n8)] for r in SEED_REWARDS):
        T = pooled[("local", n8)]["delivered_train"].shape[1]
        ch = {r: pooled[(r, n8)]["policy_changes"][:, :T].mean(axis=1) for r in SEED_REWARDS}
        means = {r: float(v.mean()) for r, v in ch.items()}
        best = min(means, key=means.__getitem__)
        second = sorted(means, key=means.__getitem__)[1]
        p = _welch(ch[best], ch[second])
        out.append(
            {
                "claim": "shaped converges fastest (fewest policy changes per trial)",
                "holds": best == "shaped" and p < alpha,
                "detail": f"mean policy changes per robot and training trial at {n8} robots: "
                + ", ".join(f"{r} {m:.1f}" for r, m in means.items())
                + f"; fewest: {best} (vs {second}: Welch p={p:.2g})",
                "numbers": means,
            }
        )
    # 3. diversity order
    dsizes = [n for n in have if n >= 2]
    most, least = [], []
    for n in dsizes:
        m = {r: get(r, n, "hierarchic_entropy").mean() for r in SEED_REWARDS}
        most.append(max(m, key=m.__getitem__) == "global")
        least.append(min(m, key=m.__getitem__) == "shaped")
    out.append(
        {
            "claim": "global is the most diverse, shaped the least",
            "holds": _verdict([all(most), all(least)], [any(most), any(least)]),
            "detail": f"global most diverse at {sum(most)}/{len(dsizes)} sizes, shaped least "
            f"at {sum(least)}/{len(dsizes)} (hierarchic social entropy, team means)",
            "counts": {
                "sizes": len(dsizes),
                "global_most": int(sum(most)),
                "shaped_least": int(sum(least)),
            },
            "numbers": {
                f"{r}@{n}": float(get(r, n, "hierarchic_entropy").mean())
                for n in dsizes
                for r in SEED_REWARDS
            },
        }
    )
    # 4. correlation
    if len(dsizes) * len(SEED_REWARDS) >= 3:
        dp = diversity_performance(pooled)
        c, w = dp["cells"], dp["within_size"]
        out.append(
            {
                "claim": "diversity and performance are negatively correlated (r = -0.96)",
                "holds": _verdict(
                    [c["r"] < 0 and c["p"] < alpha, w["r"] < 0 and w["p"] < alpha],
                    [c["r"] < 0 and c["p"] < alpha, w["r"] < 0 and w["p"] < alpha],
                ),
                "detail": f"Spearman over {c['n']} cells r={c['r']:.2f} (p={c['p']:.2g}); "
                f"within team sizes r={w['r']:.2f} (p={w['p']:.2g})",
                "numbers": dp,
            }
        )
    return out


def _verdict(all_parts, any_parts):
    if all(all_parts):
        return True
    if any(any_parts):
        return "partly"
    return False


# ---------------------------------------------------------------------------
# The sweep task


def multiforage_task(params: dict, seed: int) -> dict:
    """Learning multi-foraging teams (Balch 1999 Figs 2-4): per (reward, size) cell.

    Parameters (see :func:`lctgames.sim.multiforage.run_teams`): ``rewards`` (list of
    reward names), ``agents`` (list of team sizes), ``trials`` (independent trials: one
    environment and one team each), ``train``, ``evaluate``, ``minutes``, ``threshold``
    (clustering distance of H), the learning and sensing parameters Balch leaves open
    (``alpha``, ``gamma``, ``epsilon``, ``epsilon_decay``, ``speed``, ``vision``: the
    :class:`~lctgames.sim.multiforage.MultiForageConfig` fields) and ``hand_coded`` (also evaluate
    :func:`~lctgames.sim.multiforage.hand_coded_policy` in the same environments, as the
    reward ``"hand-coded"``).  Every team's values and curves are kept, so runs with other
    seeds (other environments) can be pooled (:func:`pool`).
    """
    cfg, rewards, sizes = _multiforage_setup(params)
    common: dict[str, Any] = {
        "trials": int(params["trials"]),
        "evaluate": int(params["evaluate"]),
        "seed": seed,
        "log_events": "none",
    }
    res = run_teams(cfg, rewards, sizes, train=int(params["train"]), **common)
    threshold = float(params["threshold"])
    out = res.summary(threshold=threshold, team_curves=True)
    if params["hand_coded"]:
        hand = run_teams(
            replace(cfg, eval_learning=False),
            "local",
            sizes,
            train=0,
            q_init=policy_q(hand_coded_policy()),
            **common,
        )
        for cell in hand.summary(threshold=threshold)["cells"]:
            out["cells"].append({**cell, "reward": "hand-coded"})
    return out


def _multiforage_setup(params: dict) -> tuple[MultiForageConfig, list[str], list[int]]:
    """The multi-foraging run's config, rewards and team sizes, checked as run_teams
    checks them."""
    cfg = MultiForageConfig(
        minutes=float(params["minutes"]),
        alpha=float(params["alpha"]),
        gamma=float(params["gamma"]),
        epsilon=float(params["epsilon"]),
        epsilon_decay=float(params["epsilon_decay"]),
        speed=float(params["speed"]),
        vision=float(params["vision"]),
    )
    rewards = [parse_reward(r).name for r in params["rewards"]]
    if len(set(rewards)) != len(rewards):
        raise LctInputError(f"rewards repeat: {', '.join(rewards)}")
    sizes = [int(n) for n in params["agents"]]
    if len(set(sizes)) != len(sizes):
        raise LctInputError(f"team sizes repeat: {sizes}")
    return cfg, rewards, sizes


def _multiforage_estimate(params: dict) -> budget.Estimate:
    cfg, rewards, sizes = _multiforage_setup(params)
    args = (params["trials"], params["train"], params["evaluate"], cfg.n_steps)
    run = budget.multiforage(len(rewards), sizes, *args)
    if not params["hand_coded"]:
        return run
    hand = budget.multiforage(1, sizes, params["trials"], 0, params["evaluate"], cfg.n_steps)
    return budget.total([run, hand], "one multiforage run")


_MULTIFORAGE_PARAMS = {
    "rewards": Param(["local", "global", "shaped"], list_of(text("a reward", parse_reward))),
    "agents": Param([1, 2, 3, 4, 5, 6, 7, 8], list_of(TEAM_SIZE)),
    "trials": Param(5, TRIALS),
    "train": Param(300, TRAIN),
    "evaluate": Param(10, EVALUATE),
    "minutes": Param(10.0, POSITIVE),
    "threshold": Param(0.25, PROBABILITY),
    "hand_coded": Param(True, flag),
    # what Balch (1999) leaves unstated, at MultiForageConfig's defaults (checked there)
    "alpha": Param(MultiForageConfig.alpha, PROBABILITY),
    "gamma": Param(MultiForageConfig.gamma, PROBABILITY),
    "epsilon": Param(MultiForageConfig.epsilon, PROBABILITY),
    "epsilon_decay": Param(MultiForageConfig.epsilon_decay, PROBABILITY),
    "speed": Param(MultiForageConfig.speed, POSITIVE),
    "vision": Param(MultiForageConfig.vision, NON_NEGATIVE),
}
register_task(
    "multiforage",
    params=_MULTIFORAGE_PARAMS,
    check=_multiforage_setup,
    estimate=_multiforage_estimate,
    per_trial=("delivered", "hierarchic_entropy"),
)(multiforage_task)
# one value per independent trial, at the top of a one-cell record (one reward, one size);
# records of several cells are pooled by pool()
