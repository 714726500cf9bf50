"""Population-mix trajectories of randomly matched learners, with 95% bands over
replicates, against the mean dynamics (replicator / Erev-Roth mean field)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.convergence import check
from lctgames.dynamics import erev_roth_mean_field
from lctgames.examples import coordination, hawk_dove, rock_paper_scissors
from lctgames.learners import ErevRoth, FictitiousPlay
from lctgames.plotting import PAGE_WIDTH, line_with_band, method_colors, save_figure


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    agents, rounds, reps = (300, 800, 3) if quick else (2000, 8000, 10)
    games = (
        ("Hawk-Dove V=2, C=3; Erev-Roth", hawk_dove(2, 3), None, ErevRoth()),
        (
            "coordination, start 30/70; Erev-Roth",
            coordination(2, [2.0, 1.0]),
            [0.3, 0.7],
            ErevRoth(),
        ),
        ("RPS win 1 < loss 2; fict. play", rock_paper_scissors(1, 2), None, FictitiousPlay()),
    )
    fig, axes = plt.subplots(1, 3, figsize=(PAGE_WIDTH, 2.2), sharey=True)
    for ax, (title, game, start, learner) in zip(axes, games, strict=True):
        res, traj, _ = check(
            game, learner, agents=agents, rounds=rounds, replicates=reps, seed=11, init_mix=start
        )
        mf = (
            erev_roth_mean_field(game, traj.rounds, init_mix=start)
            if isinstance(learner, ErevRoth)
            else None
        )
        for j, (m, c) in enumerate(method_colors(game.methods).items()):
            share = traj.actions[:, :, j]
            lo, hi = np.percentile(share, [2.5, 97.5], axis=1)
            line_with_band(ax, traj.rounds, share.mean(axis=1), lo, hi, label=m, color=c)
            if mf is not None:
                ax.plot(mf.t, mf.x[:, j], ls="--", color=c, lw=0.8)
        ax.set_title(f"{title}\nverdict: {res.verdict}")
        ax.set_xlabel("round")
        ax.legend(loc="best", fontsize=6, handlelength=1.2)
    axes[0].set_ylabel("population share\n(dashed: Erev-Roth mean field)")
    fig.tight_layout()
    return save_figure(fig, out_dir, "population")
