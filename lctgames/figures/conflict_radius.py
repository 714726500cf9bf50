"""Conflict distance as part of the method (thesis §6.1): pucks against group size for
repel and aggression at conflict distances 2 and 8 (Figure 6.1), and EI and RND over the
product M x R against each fixed combination (Figure 6.2).

World: the foraging simulator's slow world (``speed=0.2``, ``goal_radius=0.35``), where
20-minute totals stay below the 40-puck ceiling so the curves can differ.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.plotting import COLUMN_WIDTH, PAGE_WIDTH, line_with_band, method_colors, save_figure
from lctgames.sim.foraging import ForagingConfig, group_sweep

COMBOS = ("repel@2", "repel@8", "aggression@2", "aggression@8")
SELECTORS = ("ei", "rnd") + COMBOS
LABELS = {"ei": "EI over M×R", "rnd": "RND over M×R"}


def _curve(ax, res, sizes, sel, color, **kw):
    d = [np.asarray(res[(n, sel)]["delivered"], dtype=float) for n in sizes]
    mean = np.array([a.mean() for a in d])
    se = np.array([a.std(ddof=1) / np.sqrt(len(a)) if len(a) > 1 else 0.0 for a in d])
    line_with_band(
        ax,
        sizes,
        mean,
        mean - 1.96 * se,
        mean + 1.96 * se,
        label=LABELS.get(sel, sel),
        color=color,
        marker="o",
        ms=3,
        **kw,
    )


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    if quick:
        sizes, trials, minutes, workers = [3, 10, 20], 2, 3.0, 1
    else:
        sizes, trials, minutes, workers = [3, 5, 15, 25, 35, 45], 10, 20.0, 2
    cfg = ForagingConfig(methods=COMBOS, minutes=minutes, speed=0.2, goal_radius=0.35)
    res = group_sweep(cfg, SELECTORS, sizes, trials=trials, seed=61, workers=workers)
    colors = method_colors(SELECTORS)
    paths = []

    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.5), sharey=True)
    for ax, fam in zip(axes, ("repel", "aggression"), strict=True):
        for sel, ls in ((f"{fam}@2", "-"), (f"{fam}@8", "--")):
            _curve(ax, res, sizes, sel, colors[sel], ls=ls)
        ax.set_title(f"({'ab'[fam == 'aggression']}) {fam}: conflict distance 2 vs 8 radii")
        ax.set_xlabel("robots")
        ax.legend(fontsize=6)
    axes[0].set_ylabel(f"pucks delivered in {minutes:g} min")
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "conflict_radius__fig6_1")

    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.6))
    for sel in SELECTORS:
        _curve(ax, res, sizes, sel, colors[sel], lw=2.0 if sel == "ei" else 1.0)
    ax.set_xlabel("robots")
    ax.set_ylabel(f"pucks delivered in {minutes:g} min")
    ax.legend(ncol=2, fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "conflict_radius__fig6_2")
    return paths
