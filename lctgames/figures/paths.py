"""Task-oriented EI for path choice (thesis Figure 6.7): how often each of four agents
takes the shorter path over 21 runs, against the pure equilibria of the congestion game."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.figures.plotting import COLUMN_WIDTH, errors_note, legend_outside, save_figure
from lctgames.sim.paths import (
    PathConfig,
    congestion_equilibria,
    simulate_paths,
    split_text,
)

FIGURES = {
    "paths__fig6_7": "runs (of 21) on the shorter path 1 per agent, agents ranked by their "
    "use of it, against the congestion game's pure equilibria (thesis Figure 6.7 style); "
    "bars: mean, error bars: 10th-90th percentile over repetitions of the 21-run experiment",
}


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    cfg = PathConfig()
    reps = 200 if quick else 2000
    ranked = simulate_paths(cfg, trials=reps, seed=3).ranked_path_counts()
    eqs = congestion_equilibria(cfg)
    runs = cfg.runs
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH * 1.5, 2.3))
    agents = [chr(ord("A") + k) for k in range(ranked.shape[1])]
    x = np.arange(len(agents))
    mean = ranked.mean(axis=0)
    lo, hi = np.percentile(ranked, [10, 90], axis=0)
    ax.bar(
        x,
        mean,
        yerr=[mean - lo, hi - mean],
        capsize=3,
        color="#0072B2",
        width=0.6,
        label=errors_note("pct10_90", reps, "repetitions\nof the 21-run experiment"),
    )
    markers = ("_", "x", "+")
    for k, split in enumerate(eqs.splits):
        # At a pure equilibrium held in every run, the agents ranked by use of path 1
        # take it in all runs (the first split[0] of them) or in none.
        ref = np.where(x < split[0], runs, 0)
        ax.plot(
            x,
            ref,
            ls="",
            marker=markers[k % 3],
            ms=14,
            mew=1.6,
            color="#D55E00",
            label=f"pure equilibrium held every run\n({split_text(split)})",
        )
    ax.axhline(runs / 2, color="0.6", lw=0.8, ls="--", label="half of the runs")
    ax.set_xticks(x, agents)
    ax.set_ylabel(f"runs on path 1 (of {runs})")
    ax.set_xlabel("agent (ranked by use of path 1)")
    ax.set_ylim(-0.8, runs + 1.5)
    lengths = " vs ".join(f"{v:g}" for v in cfg.lengths)
    ax.set_title(f"{cfg.n_agents} agents, free-flow times {lengths}")
    legend_outside(ax, "right")
    fig.tight_layout()
    return save_figure(fig, out_dir, "paths__fig6_7")
