"""Multi-state EI in the corridor maze: goals reached against group size (thesis
Figure 6.4) and the discount γ = 1.0 against γ = 0.2 on the two-goal map (Figure 6.5)."""

from __future__ import annotations

from pathlib import Path

from lctgames.experiments.maze import goals_sweep
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    errors_note,
    figure_legend,
    legend_outside,
    method_colors,
    save_figure,
    selector_label,
)

SELECTORS = ("msl1", "msl2", "ssl", "rnd", "back:3", "wait:5")
LEARNERS = ("msl1", "msl2", "ssl")
GOALS = {"two": 2, "five": 5}

FIGURES = {
    "maze__fig6_4": "goals reached against the number of agents for multi-state (MSL1, "
    "MSL2) and single-state (SSL) EI learning, random choice and two fixed methods, on the "
    "built-in maps 'two' and 'five' (thesis Figure 6.4 style); mean ± 1 s.e. over trials",
    "maze__fig6_5": "discount γ = 1.0 against γ = 0.2 for MSL1, MSL2 and SSL on the built-in "
    "map 'two' (thesis Figure 6.5 style); mean ± 1 s.e. over trials",
}


def _curves(ax, results, sizes, selectors, label=None, **kw):
    colors = method_colors(selectors)
    for sel in selectors:
        mean = [results[(n, sel)]["goals_mean"] for n in sizes]
        sem = [results[(n, sel)]["goals_sem"] for n in sizes]
        ax.errorbar(
            sizes,
            mean,
            yerr=sem,
            marker="o",
            capsize=2,
            label=label(sel) if label else selector_label(sel),
            color=colors[sel],
            **kw,
        )
    ax.set_xlabel("agents")


def figure_results(sizes: list[int], trials: int, steps: int) -> dict[str, dict]:
    """The cells of both figures, by panel: ``two``, ``five`` (Figure 6.4) and
    ``two, gamma 1`` / ``two, gamma 0.2`` (Figure 6.5).

    The learners' default discount is γ = 1.0, so Figure 6.5's γ = 1.0 curves are Figure
    6.4's cells on map 'two' (one run, not a second one with other seeds, which showed the
    same condition at different values); the γ = 0.2 cells have the same base seed.
    """
    out = {maze: goals_sweep(maze, sizes, SELECTORS, trials=trials, steps=steps, seed=1)
           for maze in GOALS}  # fmt: skip
    out["two, gamma 1"] = out["two"]
    out["two, gamma 0.2"] = goals_sweep(
        "two", sizes, LEARNERS, trials=trials, steps=steps, seed=1, gamma=0.2
    )
    return out


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    sizes = [4, 12, 20] if quick else [2, 4, 8, 12, 16, 20]
    trials, steps = (4, 300) if quick else (40, 1000)
    note = errors_note("se", trials)
    ylabel = f"goals reached in {steps} steps"
    paths = []
    results = figure_results(sizes, trials, steps)
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.5), sharey=False)
    for ax, maze in zip(axes, GOALS, strict=True):
        _curves(ax, results[maze], sizes, SELECTORS)
        ax.set_title(f"({'ab'[maze == 'five']}) map '{maze}' ({GOALS[maze]} goals)")
        ax.set_ylabel(ylabel)
    fig.tight_layout()
    figure_legend(fig, axes[:1], "below", ncol=3, title=note, title_fontsize=6)
    paths += save_figure(fig, out_dir, "maze__fig6_4")

    learners = LEARNERS
    fig, ax = plt.subplots(figsize=(PAGE_WIDTH * 0.62, 2.4))
    for gamma, ls in ((1.0, "-"), (0.2, "--")):
        res = results[f"two, gamma {gamma:g}"]
        _curves(
            ax,
            res,
            sizes,
            learners,
            label=lambda s, g=gamma: f"{selector_label(s)}, γ = {g:g}",
            ls=ls,
        )
    ax.set_ylabel(ylabel)
    ax.set_title(f"map 'two' ({GOALS['two']} goals): discount γ = 1.0 vs 0.2")
    legend_outside(ax, "right", title=note, title_fontsize=6)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "maze__fig6_5")
    return paths
