"""Reward and diversity in learning multi-foraging teams (Balch 1999 Figs 2-4).

Performance against team size per reward with the hand-coded strategy (Fig. 2), policy
changes per trial of 8-robot teams (Fig. 3), social entropy against team size (Fig. 4),
and diversity against performance over the (reward, size) cells with Spearman's r.  Every
interval is a 95% Student-t confidence interval over the teams (one per environment).

The full figures use the study of ``analysis/multiforage_study.toml`` (run through
:mod:`lctgames.sweep`, so records already there are reused); ``quick`` runs a tiny study
in this process.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.ticker import MaxNLocator

from lctgames.errors import LctInputError
from lctgames.experiments.multiforage import (
    SEED_REWARDS,
    diversity_performance,
    multiforage_task,
    pool,
)
from lctgames.figures.plotting import (
    COLUMN_WIDTH,
    PAGE_WIDTH,
    figure_legend,
    line_with_band,
    mean_ci,
    method_colors,
    save_figure,
)

STUDY = Path(__file__).resolve().parents[2] / "analysis" / "multiforage_study.toml"
QUICK = {
    "rewards": ["local", "global", "shaped", "local+ei"],
    "agents": [1, 2, 4],
    "trials": 2,
    "train": 4,
    "evaluate": 1,
    "minutes": 2.0,
    "threshold": 0.25,
    "hand_coded": True,
}
STYLE = {"hand-coded": {"ls": "--", "marker": "s", "color": "0.3"}}


def quick_params() -> dict:
    """The tiny study's full parameters: the sweep task's declared defaults updated with
    :data:`QUICK`, as a sweep hands them to the task (so a parameter the task gains
    later cannot break the quick figures)."""
    from lctgames.sweep import get_task

    defaults = get_task("multiforage").defaults or {}
    return {**defaults, **QUICK}


def study_records(quick: bool) -> list[dict]:
    """The study's task records: a tiny one computed here, or the full sweep's."""
    if quick:
        return [multiforage_task(quick_params(), seed=3)]
    from lctgames.sweep import load_config, read_records, run_sweep

    config = load_config(STUDY)
    if config.out is None:
        raise LctInputError(f"{STUDY}: the study's sweep config names no 'out' file")
    config.out.parent.mkdir(parents=True, exist_ok=True)
    run_sweep(config, workers=2)
    return [r["result"] for r in read_records(config.out)]


FIGURES = {
    "multiforage__fig2_performance": "learning multi-foraging teams (Balch 1999, his Fig. 2): "
    "attractors delivered in a 10-minute evaluation trial against team size, per reward "
    "(local, global, shaped, EI-based) and a hand-coded team; mean and 95% CI over teams",
    "multiforage__fig3_policy_changes": "his Fig. 3: policy changes per robot and training "
    "trial for the largest team, per reward; mean, 95% CI band over teams",
    "multiforage__fig4_entropy": "his Fig. 4: (a) Balch's hierarchic social entropy S, "
    "(b) social entropy H at clustering distance 0.25, against team size per reward; mean "
    "and 95% CI over teams",
    "multiforage__diversity_performance": "diversity (S) against performance per "
    "(reward, team size) cell with Spearman's r over cells and within sizes (his §6); "
    "points are team means, no error bars",
}


def _ci(values):
    """Mean and 95% Student-t half-width of one sample (0 for a single team)."""
    mean, half = mean_ci([values])
    return float(mean[0]), float(half[0])


def _rewards(pooled):
    names = list(dict.fromkeys(r for r, _ in pooled))
    return [r for r in SEED_REWARDS if r in names] + [r for r in names if r not in SEED_REWARDS]


def _vs_size(ax, pooled, key, rewards, colors, min_size=1):
    sizes = sorted({n for _, n in pooled if n >= min_size})
    for k, rw in enumerate(rewards):
        pts = [(n, *_ci(pooled[(rw, n)][key])) for n in sizes if (rw, n) in pooled]
        if not pts:
            continue
        n, m, h = (np.array(c) for c in zip(*pts, strict=True))
        style = {"marker": "o", "color": colors[rw], **STYLE.get(rw, {})}
        # deliveries and entropies are >= 0: the t-interval of a few teams is clipped there
        yerr = [np.minimum(h, m), h]
        # small offsets keep overlapping error bars apart
        ax.errorbar(n + 0.06 * (k - len(rewards) / 2), m, yerr=yerr, capsize=2, label=rw, **style)
    ax.set_xlabel("robots on the team")
    ax.set_xticks(sizes)


def _teams(pooled, rw, n):
    return len(pooled[(rw, n)]["delivered"])


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    pooled = pool(study_records(quick))
    rewards = _rewards(pooled)
    colors = method_colors(rewards)
    colors["hand-coded"] = "0.3"
    sizes = sorted({n for _, n in pooled})
    big = max(sizes)
    n_teams = _teams(pooled, rewards[0], big)
    paths = []

    # Fig. 2: performance vs team size
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH * 1.45, 2.5))
    _vs_size(ax, pooled, "delivered", rewards, colors)
    minutes = "10" if not quick else f"{QUICK['minutes']:g}"
    ax.set_ylabel(f"attractors delivered in {minutes} min\n(mean, 95% CI over {n_teams} teams)")
    ax.set_title("performance vs team size (Balch 1999 Fig. 2)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "multiforage__fig2_performance")

    # Fig. 3: policy changes per trial, the largest teams
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH * 1.45, 2.5))
    for rw in rewards:
        cell = pooled.get((rw, big))
        if cell is None or cell.get("delivered_train", np.zeros((0, 0))).shape[1] == 0:
            continue
        T = cell["delivered_train"].shape[1]
        pc = cell["policy_changes"][:, :T]
        m = pc.mean(axis=0)
        half = np.array([_ci(pc[:, t])[1] for t in range(T)])
        low = np.maximum(m - half, 0.0)  # counts are >= 0: the t-band is clipped there
        line_with_band(ax, np.arange(1, T + 1), m, low, m + half, label=rw, color=colors[rw])
    ax.set_yscale("log")
    locator = ax.xaxis.get_major_locator()
    if isinstance(locator, MaxNLocator):  # the default (AutoLocator) is one
        locator.set_params(integer=True)
    ax.set_xlabel("training trial")
    ax.set_ylabel("policy changes per robot and trial\n(mean, band: 95% CI over teams)")
    ax.set_title(f"convergence, {big} robots (Balch 1999 Fig. 3)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "multiforage__fig3_policy_changes")

    # Fig. 4: social entropy vs team size (hierarchic S and H at the threshold)
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.5))
    _vs_size(axes[0], pooled, "hierarchic_entropy", rewards, colors, min_size=2)
    axes[0].set_ylabel("hierarchic social entropy S\n(mean, 95% CI over teams)")
    axes[0].set_title("(a) hierarchic social entropy S (Balch 1999 Fig. 4)")
    _vs_size(axes[1], pooled, "entropy", rewards, colors, min_size=2)
    axes[1].set_ylabel("social entropy H\n(mean, 95% CI over teams)")
    axes[1].set_title("(b) H of the groups at clustering distance 0.25")
    axes[1].plot(
        sizes[1:] if sizes[0] == 1 else sizes,
        np.log2(sizes[1:] if sizes[0] == 1 else sizes),
        color="0.6",
        lw=0.8,
        ls=":",
        label="log2(robots): all differ",
    )
    fig.tight_layout()
    figure_legend(fig, axes, fontsize=6, ncol=min(len(rewards) + 1, 4))
    paths += save_figure(fig, out_dir, "multiforage__fig4_entropy")

    # Diversity vs performance over the cells, Spearman's r (Balch 1999 §6)
    learned = [r for r in rewards if r != "hand-coded"]
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH * 1.45, 2.6))
    for rw in learned:
        pts = [
            (pooled[(rw, n)]["hierarchic_entropy"].mean(), pooled[(rw, n)]["delivered"].mean(), n)
            for n in sizes
            if n >= 2 and (rw, n) in pooled
        ]
        if not pts:
            continue
        d, p, n = zip(*pts, strict=True)
        ax.plot(d, p, marker="o", ls="-", lw=0.6, color=colors[rw], label=rw)
        for xi, yi, ni in zip(d, p, n, strict=True):
            ax.annotate(str(ni), (xi, yi), fontsize=5, xytext=(2, 2), textcoords="offset points")
    title = "diversity vs performance (cells: reward x team size, labels: robots)"
    try:
        dp = diversity_performance(pooled)
        title += (
            f"\nSpearman, Balch's three rewards: over cells r={dp['cells']['r']:.2f} "
            f"(p={dp['cells']['p']:.2g}); within sizes r={dp['within_size']['r']:.2f} "
            f"(p={dp['within_size']['p']:.2g}); paper: r=-0.96"
        )
    except ValueError:
        pass
    ax.set_title(title, fontsize=6)
    ax.set_xlabel("hierarchic social entropy S\n(team means: point estimates, no error bars)")
    ax.set_ylabel("attractors delivered (mean over teams)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "multiforage__diversity_performance")
    return paths
