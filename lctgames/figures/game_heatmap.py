"""The −EI game measured from conflict-event data, as a heatmap with equilibria marked."""

from __future__ import annotations

from pathlib import Path

from lctgames.equilibria.nash import nash_equilibria
from lctgames.events import EventLog
from lctgames.events.ei import cell_stats
from lctgames.figures.plotting import COLUMN_WIDTH, game_heatmap, save_figure
from lctgames.games.lct import lct_games

FIGURES = {
    "game_heatmap": "the -EI game and the payoff game K(I^p - wC) estimated from foraging "
    "data (random method per conflict): pure equilibria circled, the symmetric mixed "
    "equilibrium (ESS) drawn as probability bars beside the matrix; -EI cells with 95% CI "
    "half-widths (delta method), payoff cells as point estimates",
}


def data_log(quick: bool, seed: int = 0) -> tuple[EventLog, str]:
    """The event log the figure is made from: foraging data when the simulator is
    available, else the built-in synthetic model."""
    try:
        from lctgames.experiments.foraging import default_demo_events
    except ImportError:
        pass
    else:
        return default_demo_events(seed=seed), "foraging"
    from lctgames.events.synth import synthesize

    return synthesize(robots=10, trials=5 if quick else 30, horizon=1200, seed=seed), "synthetic"


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    log, kind = data_log(quick)
    cells = cell_stats(log)
    games = lct_games(cells)
    half = (cells.ei_ratio_ci_high - cells.ei_ratio_ci_low) / 2
    fig, axes = plt.subplots(1, 2, figsize=(2 * COLUMN_WIDTH, COLUMN_WIDTH * 0.95))
    panels = (
        (axes[0], games.neg_ei, "(a) -EI game", half, "-EI (ratio of cell means)"),
        (axes[1], games.payoff, "(b) payoff game K(Ip - wC)", None, "K(Ip - wC)"),
    )
    for ax, game, label, ci, what in panels:
        game_heatmap(
            game,
            nash_equilibria(game),
            ax=ax,
            title=f"{label}, {kind} data",
            cell_ci=ci,
            value_label=what,
        )
    fig.tight_layout(w_pad=2.0)
    return save_figure(fig, out_dir, "game_heatmap")
