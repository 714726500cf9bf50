"""The three-robot AIBO setting (thesis §4.3): pucks per minute (Figure 4.14), conflicts
per trial (Figure 4.15) and the learned -EI per method per robot (Figure 4.16) for EI
(starting from a preliminary run's Q), noise and repel."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.experiments.foraging import aibo_experiment
from lctgames.figures.plotting import (
    COLUMN_WIDTH,
    errors_note,
    legend_outside,
    mean_se,
    method_colors,
    save_figure,
)
from lctgames.sim.foraging import ForagingConfig

SELECTORS = ("ei", "noise", "repel")
LABELS = {"ei": "EI", "noise": "Noise", "repel": "Repel"}

FIGURES = {
    "aibo__fig4_14": "pucks per minute in the three-robot AIBO setting for EI, noise and "
    "repel (thesis Figure 4.14 style); bars: median over trials, dots: single trials",
    "aibo__fig4_15": "conflicts per trial in the AIBO setting (thesis Figure 4.15 style); "
    "mean ± 1 s.e. over trials",
    "aibo__fig4_16": "learned -EI per method for each robot at the end of the EI trials "
    "(thesis Figure 4.16 style); mean ± 1 s.e. over trials",
}


def _dots(ax, values):
    rng = np.random.default_rng(0)  # jitter only: fixed so the figure is reproducible
    for k, s in enumerate(SELECTORS):
        v = np.asarray(values[s], dtype=float)
        ax.scatter(k + rng.uniform(-0.15, 0.15, len(v)), v, s=6, color="k", alpha=0.5, lw=0)


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    trials, prelim = (4, 5.0) if quick else (10, 15.0)
    cfg = ForagingConfig.aibo()
    r = aibo_experiment(cfg, trials=trials, prelim_minutes=prelim, seed=43)
    colors = method_colors(SELECTORS)
    x = np.arange(len(SELECTORS))
    names = [LABELS[s] for s in SELECTORS]
    note = errors_note("se", trials)
    paths = []

    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.3))
    ppm = {s: r[s]["pucks_per_minute"] for s in SELECTORS}
    med = [np.median(ppm[s]) for s in SELECTORS]
    ax.bar(x, med, color=[colors[s] for s in SELECTORS], width=0.6)
    _dots(ax, ppm)
    ax.set_xticks(x, names)
    ax.set_xlabel("coordination method")
    ax.set_ylabel(f"pucks per minute\n({errors_note('median', trials)})")
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "aibo__fig4_14")

    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.3))
    mean, se = mean_se([r[s]["conflicts"] for s in SELECTORS])
    ax.bar(x, mean, yerr=se, capsize=3, color=[colors[s] for s in SELECTORS], width=0.6)
    ax.set_xticks(x, names)
    ax.set_xlabel("coordination method")
    ax.set_ylabel(f"conflicts per trial\n({note})")
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "aibo__fig4_15")

    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.5))
    q = r["ei"]["q"]  # trials x robots x methods: learned -EI
    robots = np.arange(cfg.n_agents)
    w = 0.8 / len(cfg.methods)
    for j, m in enumerate(cfg.methods):
        mean, se = mean_se(q[:, :, j].T)
        ax.bar(
            robots + (j - (len(cfg.methods) - 1) / 2) * w,
            mean,
            width=w,
            yerr=se,
            capsize=2,
            color=colors.get(m),
            label=LABELS.get(m, m),
        )
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(robots, [f"robot {i + 1}" for i in robots])
    ax.set_ylabel(f"learned −EI (higher is better)\n({note})")
    legend_outside(ax, "above", ncol=len(cfg.methods))
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "aibo__fig4_16")
    return paths
