"""Population-mix trajectories of randomly matched learners against the mean dynamics
(Erev-Roth mean field), with every symmetric equilibrium as a labelled reference line (ESS
dashed, others dotted).

Panels (a) and (b) show each method's share, mean and min-max band over replicates:
there the replicates move together.  On the unstable rock-paper-scissors of panel (c) the
replicates cycle out of phase, so their min-max band fills [0, 1] and their mean sits
near the equilibrium whatever each replicate does; the panel shows instead each
replicate's total-variation distance to the equilibrium (thin lines) and the mean
distance with its 95% Student-t band.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.core.numeric import t_half_width, tv_distance
from lctgames.equilibria.nash import is_ess
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    equilibrium_label,
    legend_outside,
    line_with_band,
    population_mix,
    save_figure,
)
from lctgames.games.examples import coordination, hawk_dove, rock_paper_scissors
from lctgames.learning.convergence import check
from lctgames.learning.dynamics import erev_roth_mean_field
from lctgames.learning.learners import ErevRoth, FictitiousPlay

FIGURES = {
    "population": "population mix of randomly matched learners over rounds: (a) Hawk-Dove "
    "with Erev-Roth against its mean field and the mixed ESS, (b) a coordination game from "
    "a 30/70 start, mean and min-max band over replicates; (c) fictitious play on an "
    "unstable rock-paper-scissors, whose replicates cycle out of phase: each replicate's "
    "TV distance to the equilibrium and the mean distance with its 95% CI band (Student "
    "t); equilibria as labelled reference lines",
}


def distance_panel(ax, traj, A, equilibrium) -> str:
    """Each replicate's total-variation distance to ``equilibrium`` over rounds (thin
    grey lines) and the mean distance with its 95% Student-t band over replicates.

    For out-of-phase replicates (cycles) a band of the shares fills [0, 1] and the mean
    share says nothing; the distance is the same quantity in every phase.  Returns the
    legend title that says what the band is.
    """
    p = np.asarray(equilibrium, dtype=float)
    d = tv_distance(traj.actions, p)  # (rounds, replicates)
    t, K = traj.rounds, d.shape[1]
    for k in range(K):
        label = f"single replicates ({K})" if k == 0 else "_nolegend_"
        ax.plot(t, d[:, k], color="0.65", lw=0.5, label=label)
    mean = d.mean(axis=1)
    half = np.nan_to_num(t_half_width(d.std(axis=1, ddof=1), K)) if K > 1 else 0 * mean
    top = 1.0 - float(p.min())  # the distance of the farthest mix: a pure strategy
    # the t-band of a few replicates can leave [0, top], where no distance lies: clipped
    low, high = np.clip(mean - half, 0.0, top), np.clip(mean + half, 0.0, top)
    line_with_band(ax, t, mean, low, high, label="mean distance", color="#0072B2")
    ess = is_ess(np.asarray(A, dtype=float), p)
    label = equilibrium_label(p, traj.methods, ess)
    ax.axhline(0.0, color="0.3", ls="--" if ess else ":", lw=0.9, label=f"0 = {label}")
    ax.axhline(top, color="0.3", ls=(0, (1, 2)), lw=0.7, label=f"{top:.2f} = a pure strategy")
    ax.set_xlabel("round")
    ax.set_ylabel("TV distance to the equilibrium")
    ax.set_ylim(-0.02, top * 1.1)
    return (
        f"mean, 95% CI band (Student t) over {K} replicates\n"
        f"(band clipped to [0, {top:.2f}], the range of a distance)"
    )


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    agents, rounds, reps = (300, 800, 3) if quick else (2000, 8000, 10)
    games = (
        ("(a) Hawk-Dove (V=2, C=3), Erev-Roth", hawk_dove(2, 3), None, ErevRoth()),
        (
            "(b) coordination from 30/70, Erev-Roth",
            coordination(2, [2.0, 1.0], methods=["high", "low"]),
            [0.3, 0.7],
            ErevRoth(),
        ),
        ("(c) RPS (win 1 < loss 2), fict. play", rock_paper_scissors(1, 2), None, FictitiousPlay()),
    )
    fig, axes = plt.subplots(1, 3, figsize=(PAGE_WIDTH, 3.0))
    for ax, (title, game, start, learner) in zip(axes, games, strict=True):
        res, traj, _ = check(
            game, learner, agents=agents, rounds=rounds, replicates=reps, seed=11, init_mix=start
        )
        if len(game.methods) > 2:  # (c): the interior equilibrium the cycles leave
            interior = max(traj.equilibria, key=lambda e: int((e > 1e-9).sum()))
            note = distance_panel(ax, traj, game.A, interior)
        else:  # two methods: the second share is one minus the first, so draw the first
            mf = erev_roth_mean_field(game, traj.rounds, init_mix=start)
            note = population_mix(ax, traj, A=game.A, mean_field=mf, methods=game.methods[:1])
        ax.set_title(f"{title}\nverdict: {res.verdict}", fontsize=7)
        legend_outside(ax, "below", fontsize=6, handlelength=1.8, title=note, title_fontsize=6)
    fig.tight_layout()
    return save_figure(fig, out_dir, "population")
