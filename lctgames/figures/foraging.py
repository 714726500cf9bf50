"""Foraging with the built-in simulator: pucks delivered in 20 minutes against group size
per selector (thesis Figure 4.1 style), and the fuel-limited runs with dead robots
(Figures 4.2-4.4 style), each with Hamann's density-performance law Π(N) = a·N^b·e^(cN)
fitted per selector (:mod:`lctgames.experiments.density`) and overlaid: the curve, its 95% bootstrap
band and the best group size N* with its interval.

The figures use the simulator's default world (:class:`ForagingConfig`: 15 m x 15 m, 40
pucks that reappear when delivered), in which productivity is not capped by the puck
count and falls again at large groups (interference), so the selectors separate.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from lctgames.experiments.density import fit_sweep_cells
from lctgames.experiments.foraging import group_sweep
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    density_legend,
    density_legend_entries,
    density_overlay,
    errors_note,
    figure_legend,
    mean_se,
    method_colors,
    save_figure,
)
from lctgames.sim.foraging import THESIS_FUEL_LIMIT, ForagingConfig, train_acim

FIG41 = ("noise", "aggression", "repel", "rnd", "ei")
FUEL = ("ei", "ei:0.3", "rnd", "acim:1,0", "acim:0.7,0.3")

#: Figure file stem -> caption (what the figure shows, and where it comes from).
FIGURES = {
    "foraging__fig4_1": "pucks delivered in 20 minutes against group size, unlimited fuel, "
    "per selector (thesis Figure 4.1 style); mean ± 1 s.e. over trials",
    "foraging__fig4_2_4": "fuel limit 50 s of motion (the thesis's 500 cycles): (a) pucks "
    "delivered, (b) robots out of fuel, for EI, EI with w = 0.3, RND and ACIM trained "
    "without fuel (thesis Figures 4.2-4.4 style); mean ± 1 s.e. over trials",
}


def _sizes(quick: bool):
    # at least four sizes: the density law has three parameters
    return (3, 8, 16, 30) if quick else (3, 5, 10, 15, 25, 35, 45, 60, 80, 100)


def _errorbars(ax, results, selectors, sizes, value):
    colors = method_colors(selectors)
    for sel in selectors:
        mean, se = mean_se([results[n, sel][value] for n in sizes])
        ax.errorbar(sizes, mean, yerr=se, fmt="o", ms=3, capsize=2, label=sel, color=colors[sel])
    ax.set_xlabel("robots")


def _overlay(ax, fits):
    colors = method_colors(list(fits))
    for sel, fit in fits.items():
        density_overlay(ax, fit, color=colors[sel], label="_nolegend_", points=False)


def fig41(res, sizes, minutes: float, trials: int, bootstrap: int):
    """The Figure 4.1 panel from :func:`group_sweep` cells of the :data:`FIG41` selectors:
    mean ± 1 s.e. per cell and each selector's fitted Π(N) with its band and N*."""
    import matplotlib.pyplot as plt

    note = errors_note("se", trials)
    fig, ax = plt.subplots(figsize=(PAGE_WIDTH * 0.62, 2.7))
    _errorbars(ax, res, FIG41, sizes, "delivered")
    fits = fit_sweep_cells(res, "delivered", bootstrap=bootstrap, skip_bad=True)
    _overlay(ax, fits)
    ax.set_ylabel(f"pucks delivered in {minutes:g} min")
    ax.set_title("unlimited fuel (Fig. 4.1 style)")
    density_legend(
        ax,
        fits.values(),
        fontsize=5,
        loc="center left",
        bbox_to_anchor=(1.02, 0.5),
        title=f"selector\n(bars: {note})",
        title_fontsize=6,
    )
    fig.tight_layout()
    return fig


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    sizes = _sizes(quick)
    trials, minutes, boot, workers = (2, 3.0, 50, 1) if quick else (10, 20.0, 1000, 2)
    note = errors_note("se", trials)
    paths = []
    world = ForagingConfig(minutes=minutes)
    res = group_sweep(world, FIG41, sizes, trials=trials, seed=41, workers=workers)
    paths += save_figure(fig41(res, sizes, minutes, trials, boot), out_dir, "foraging__fig4_1")

    # ACIM is trained off-line as if fuel were free (train_acim ignores the limit).
    table = train_acim(world, group_sizes=sizes, trials=1 if quick else 4, seed=7)
    limited = replace(world, fuel_limit=THESIS_FUEL_LIMIT)
    res = group_sweep(limited, FUEL, sizes, trials=trials, seed=42, table=table, workers=workers)
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.7))
    _errorbars(axes[0], res, FUEL, sizes, "delivered")
    fits = fit_sweep_cells(res, "delivered", bootstrap=boot, skip_bad=True)
    _overlay(axes[0], fits)
    axes[0].set_ylabel(f"pucks delivered in {minutes:g} min")
    _errorbars(axes[1], res, FUEL, sizes, "dead")
    axes[1].plot(sizes, sizes, color="0.7", lw=0.8, ls=":", label="whole group")
    axes[1].set_ylabel("robots out of fuel")
    limit = f"fuel limit {THESIS_FUEL_LIMIT:g} s of motion"
    axes[0].set_title(f"(a) pucks delivered, {limit}")
    axes[1].set_title(f"(b) robots out of fuel, {limit}")
    fig.tight_layout()
    figure_legend(
        fig,
        axes,
        "below",
        extra=density_legend_entries(fits.values()),
        ncol=5,
        title=f"bars: {note}",
        title_fontsize=6,
    )
    paths += save_figure(fig, out_dir, "foraging__fig4_2_4")
    return paths
