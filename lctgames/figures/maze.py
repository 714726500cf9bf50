"""Multi-state EI in the corridor maze: goals reached in 1000 steps against group size
(thesis Figure 6.4) and the discount γ = 1.0 against γ = 0.2 (Figure 6.5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.plotting import COLUMN_WIDTH, PAGE_WIDTH, method_colors, save_figure
from lctgames.sim.maze import goals_sweep

SELECTORS = ("msl1", "msl2", "ssl", "rnd", "back:3", "wait:5")


def _curves(ax, results, sizes, selectors, styles=None):
    colors = method_colors(selectors)
    for sel in selectors:
        mean = np.array([results[(n, sel)][0] for n in sizes])
        sem = np.array([results[(n, sel)][1] for n in sizes])
        ax.errorbar(
            sizes,
            mean,
            yerr=sem,
            marker="o",
            capsize=2,
            label=sel,
            color=colors[sel],
            **(styles or {}).get(sel, {}),
        )
    ax.set_xlabel("agents")
    ax.set_ylabel("goals reached in 1000 steps")


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    sizes = [4, 12, 20] if quick else [2, 4, 8, 12, 16, 20]
    trials, steps = (4, 300) if quick else (40, 1000)
    paths = []
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.5), sharey=False)
    for ax, maze in zip(axes, ("two", "five"), strict=True):
        res = goals_sweep(maze, sizes, SELECTORS, trials=trials, steps=steps, seed=1)
        _curves(ax, res, sizes, SELECTORS)
        ax.set_title(f"maze '{maze}' ({maze} goals)")
    axes[1].legend(ncol=2, fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "maze__fig6_4")

    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.4))
    colors = method_colors(("msl1", "msl2", "ssl"))
    for gamma, ls in ((1.0, "-"), (0.2, "--")):
        res = goals_sweep(
            "two", sizes, ("msl1", "msl2", "ssl"), trials=trials, steps=steps, seed=2, gamma=gamma
        )
        for sel, c in colors.items():
            ax.plot(
                sizes,
                [res[(n, sel)][0] for n in sizes],
                ls=ls,
                marker="o",
                color=c,
                label=f"{sel} γ={gamma:g}",
            )
    ax.set_xlabel("agents")
    ax.set_ylabel("goals reached in 1000 steps")
    ax.legend(ncol=2, fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "maze__fig6_5")
    return paths
