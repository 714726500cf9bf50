"""The −EI game measured from conflict-event data, as a heatmap with equilibria marked;
and the same drawing of any one game (``lctgames equilibria GAME --plot OUT.png``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.equilibria.nash import nash_equilibria
from lctgames.events import EventLog
from lctgames.events.ei import CellStats, cell_stats
from lctgames.figures.plotting import (
    COLUMN_WIDTH,
    PAGE_WIDTH,
    game_heatmap,
    paper_style,
    save_figure,
    write_figure,
)
from lctgames.games.lct import lct_games

__all__ = ["FIGURES", "data_log", "ei_half_widths", "game_figure", "save_game_plot", "make"]

FIGURES = {
    "game_heatmap": "the -EI game and the payoff game K(I^p - wC) estimated from foraging "
    "data (random method per conflict): pure equilibria circled, the symmetric mixed "
    "equilibrium (ESS) drawn as probability bars beside the matrix; -EI cells with 95% CI "
    "half-widths (delta method), payoff cells as point estimates",
}

#: Colour-bar label per kind of game (the ``kind`` of a game the CLI loaded).
VALUE_LABELS = {"neg-ei": "-EI (ratio of cell means)", "payoff": "K(Ip - wC)"}


def ei_half_widths(cells: CellStats) -> np.ndarray:
    """Half-widths of the cells' 95% delta-method intervals of EI (the ratio of cell
    means), which are those of the −EI game's cells."""
    return (cells.ei_ratio_ci_high - cells.ei_ratio_ci_low) / 2


def game_figure(game, equilibria, cell_ci=None, title: str | None = None, kind: str = ""):
    """One game as the family's heatmap (:func:`lctgames.figures.plotting.game_heatmap`):
    pure equilibria circled, symmetric mixed ones as probability bars beside it, and with
    ``cell_ci`` each cell's 95% CI half-width under its value.

    Parameters
    ----------
    game : MatrixGame
    equilibria : EquilibriumSet
    cell_ci : ndarray, optional
        Half-widths of the cells' 95% intervals (:func:`ei_half_widths` for a −EI game
        built from an event log); without them the cells are called point estimates.
    title : str, optional
        Default: the game's name.
    kind : str
        ``"neg-ei"``, ``"payoff"`` or anything else (a game file): names the values.

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    m, n = game.shape
    side = min(PAGE_WIDTH, max(COLUMN_WIDTH, 0.45 * max(m, n) + 1.8))
    fig, ax = plt.subplots(figsize=(side * 1.25, side * 0.95))
    game_heatmap(
        game, equilibria, ax=ax, title=title, cell_ci=cell_ci,
        value_label=VALUE_LABELS.get(kind, "row player's payoff"),
    )  # fmt: skip
    fig.tight_layout()
    return fig


def save_game_plot(path: str | Path, game, equilibria, cells=None, kind: str = "", title=None):
    """Write :func:`game_figure` to ``path`` (PNG, PDF or SVG) in the paper style; the
    cells' intervals are drawn for a −EI game built from an event log (``cells`` given,
    ``kind == "neg-ei"``)."""
    import matplotlib.pyplot as plt

    ci = ei_half_widths(cells) if cells is not None and kind == "neg-ei" else None
    with paper_style():
        fig = game_figure(game, equilibria, ci, title, kind)
        write_figure(fig, path, dpi=150 if str(path).lower().endswith(".png") else None)
        plt.close(fig)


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
    fig, axes = plt.subplots(1, 2, figsize=(2 * COLUMN_WIDTH, COLUMN_WIDTH * 0.95))
    panels = (
        (axes[0], games.neg_ei, "(a) -EI game", ei_half_widths(cells), "neg-ei"),
        (axes[1], games.payoff, "(b) payoff game K(Ip - wC)", None, "payoff"),
    )
    for ax, game, label, ci, what in panels:
        game_heatmap(
            game,
            nash_equilibria(game),
            ax=ax,
            title=f"{label}, {kind} data",
            cell_ci=ci,
            value_label=VALUE_LABELS[what],
        )
    fig.tight_layout(w_pad=2.0)
    return save_figure(fig, out_dir, "game_heatmap")
