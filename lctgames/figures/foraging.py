"""Foraging with the built-in simulator: pucks delivered in 20 minutes against group size
per selector (thesis Figure 4.1 style), and the fuel-limited runs with dead robots
(Figures 4.2-4.4 style).

The figures use the simulator's "slow" world (robot speed 0.2 m/s, goal radius 0.35 m):
in the default world every selector delivers all 40 pucks from 15 robots on, which hides
the differences between them.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from lctgames.plotting import PAGE_WIDTH, method_colors, save_figure
from lctgames.sim.foraging import THESIS_FUEL_LIMIT, ForagingConfig, group_sweep, train_acim

WORLD = {"speed": 0.2, "goal_radius": 0.35}
FIG41 = ("noise", "aggression", "repel", "rnd", "ei")
FUEL = ("ei", "ei:0.3", "rnd", "acim:1,0", "acim:0.7,0.3")


def _sizes(quick: bool):
    return (3, 15, 45) if quick else (3, 5, 15, 25, 35, 45)


def _errorbars(ax, results, selectors, sizes, value):
    colors = method_colors(selectors)
    for sel in selectors:
        vals = [np.asarray(results[n, sel][value], dtype=float) for n in sizes]
        mean = np.array([v.mean() for v in vals])
        sem = np.array([v.std(ddof=1) / np.sqrt(v.size) if v.size > 1 else 0.0 for v in vals])
        ax.errorbar(sizes, mean, yerr=sem, marker="o", capsize=2, label=sel, color=colors[sel])
    ax.set_xlabel("robots")


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    sizes = _sizes(quick)
    trials, minutes = (2, 4.0) if quick else (30, 20.0)
    paths = []
    world = ForagingConfig(minutes=minutes, **WORLD)
    res = group_sweep(world, FIG41, sizes, trials=trials, seed=41)
    fig, ax = plt.subplots(figsize=(PAGE_WIDTH / 2, 2.5))
    _errorbars(ax, res, FIG41, sizes, "delivered")
    ax.set_ylabel(f"pucks delivered in {minutes:g} min")
    ax.set_title("unlimited fuel (Fig. 4.1 style)")
    ax.legend(fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "foraging__fig4_1")

    # ACIM is trained off-line as if fuel were free (train_acim ignores the limit).
    table = train_acim(world, group_sizes=sizes, trials=1 if quick else 4, seed=7)
    limited = replace(world, fuel_limit=THESIS_FUEL_LIMIT)
    res = group_sweep(limited, FUEL, sizes, trials=trials, seed=42, table=table)
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.5))
    _errorbars(axes[0], res, FUEL, sizes, "delivered")
    axes[0].set_ylabel(f"pucks delivered in {minutes:g} min")
    _errorbars(axes[1], res, FUEL, sizes, "dead")
    axes[1].plot(sizes, sizes, color="0.7", lw=0.8, ls=":", label="whole group")
    axes[1].set_ylabel("robots out of fuel")
    for ax in axes:
        ax.set_title(f"fuel limit {THESIS_FUEL_LIMIT:g} s of motion (Figs. 4.2-4.4 style)")
    axes[1].legend(fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "foraging__fig4_2_4")
    return paths
