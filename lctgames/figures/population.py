"""Population-mix trajectories of randomly matched learners (mean and min-max band over
replicates) against the mean dynamics (Erev-Roth mean field), with every symmetric
equilibrium as a labelled reference line (ESS dashed, others dotted)."""

from __future__ import annotations

from pathlib import Path

from lctgames.figures.plotting import PAGE_WIDTH, legend_outside, population_mix, save_figure
from lctgames.games.examples import coordination, hawk_dove, rock_paper_scissors
from lctgames.learning.convergence import check
from lctgames.learning.dynamics import erev_roth_mean_field
from lctgames.learning.learners import ErevRoth, FictitiousPlay

FIGURES = {
    "population": "population mix of randomly matched learners over rounds: (a) Hawk-Dove "
    "with Erev-Roth against its mean field and the mixed ESS, (b) a coordination game from "
    "a 30/70 start, (c) fictitious play on an unstable rock-paper-scissors; mean and "
    "min-max band over replicates, equilibria as labelled reference lines",
}


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    agents, rounds, reps = (300, 800, 3) if quick else (2000, 8000, 10)
    games = (
        ("(a) Hawk-Dove (V=2, C=3), Erev-Roth", hawk_dove(2, 3), None, ErevRoth()),
        (
            "(b) coordination from 30/70, Erev-Roth",
            coordination(2, [2.0, 1.0]),
            [0.3, 0.7],
            ErevRoth(),
        ),
        ("(c) RPS (win 1 < loss 2), fict. play", rock_paper_scissors(1, 2), None, FictitiousPlay()),
    )
    fig, axes = plt.subplots(1, 3, figsize=(PAGE_WIDTH, 3.0), sharey=True)
    for ax, (title, game, start, learner) in zip(axes, games, strict=True):
        res, traj, _ = check(
            game, learner, agents=agents, rounds=rounds, replicates=reps, seed=11, init_mix=start
        )
        mf = (
            erev_roth_mean_field(game, traj.rounds, init_mix=start)
            if isinstance(learner, ErevRoth)
            else None
        )
        # two methods: the second share is one minus the first, so draw only the first
        shown = game.methods[:1] if len(game.methods) == 2 else None
        note = population_mix(ax, traj, A=game.A, mean_field=mf, methods=shown)
        ax.set_title(f"{title}\nverdict: {res.verdict}", fontsize=7)
        legend_outside(ax, "below", fontsize=6, handlelength=1.8, title=note, title_fontsize=6)
        if ax is not axes[0]:
            ax.set_ylabel("")
    fig.tight_layout()
    return save_figure(fig, out_dir, "population")
