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

import numpy as np

from lctgames.experiments.density import fit_sweep_cells
from lctgames.experiments.foraging import group_sweep
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    density_legend,
    density_legend_entries,
    density_overlay,
    errors_note,
    mean_se,
    method_colors,
    save_figure,
)
from lctgames.sim.foraging import THESIS_FUEL_LIMIT, ForagingConfig, train_acim

FIG41 = ("noise", "aggression", "repel", "rnd", "ei")
FUEL = ("ei", "ei:0.3", "rnd", "acim:1,0", "acim:0.7,0.3")
#: What the fuel figure calls its selectors (the selector names are code: ``acim:1,0``).
LABELS = {
    "ei": "EI (w = 0: time only)",
    "ei:0.3": "EI (w = 0.3: time + fuel)",
    "rnd": "RND (random method)",
    "acim:1,0": "ACIM (time only)",
    "acim:0.7,0.3": "ACIM (0.7 time + 0.3 fuel)",
}
MARKERS = {"ei": "o", "ei:0.3": "s", "rnd": "^", "acim:1,0": "D", "acim:0.7,0.3": "P"}
LINESTYLES = {"ei": "-", "ei:0.3": "--", "rnd": ":", "acim:1,0": "-.", "acim:0.7,0.3": (0, (5, 1))}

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


def fig4_2_4(res, sizes, minutes: float, trials: int, bootstrap: int):
    """The fuel-limited figure from :func:`group_sweep` cells of the :data:`FUEL`
    selectors: pucks delivered as one small panel per selector (its means ± 1 s.e., its
    fitted Π(N) with band and N*, the other selectors' fits thin and grey behind it),
    and the robots out of fuel of all selectors in one panel (marker and line style per
    selector)."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    colors = method_colors(FUEL)
    fits = fit_sweep_cells(res, "delivered", bootstrap=bootstrap, skip_bad=True)
    fig = plt.figure(figsize=(PAGE_WIDTH, 4.6))
    grid = fig.add_gridspec(2, len(FUEL), height_ratios=(1.0, 1.15), hspace=0.6, wspace=0.12)
    top = [fig.add_subplot(grid[0, 0])]
    top += [fig.add_subplot(grid[0, k], sharey=top[0]) for k in range(1, len(FUEL))]
    for k, (ax, sel) in enumerate(zip(top, FUEL, strict=True)):
        for other, fit in fits.items():  # the others' fits, for comparison
            if other != sel:
                density_overlay(ax, fit, color="0.8", label="_nolegend_", points=False,
                                band=False, mark_best=False)  # fmt: skip
        mean, se = mean_se([res[n, sel]["delivered"] for n in sizes])
        ax.errorbar(sizes, mean, yerr=se, fmt=MARKERS[sel], ms=3, capsize=2, color=colors[sel],
                    label="_nolegend_")  # fmt: skip
        if sel in fits:
            density_overlay(ax, fits[sel], color=colors[sel], label="_nolegend_", points=False)
        ax.set_title(f"({'abcde'[k]}) " + LABELS[sel].replace(" (", "\n("), fontsize=6)
        ax.set_xlabel("robots")
        if k:
            ax.tick_params(labelleft=False)
    top[0].set_ylabel(f"pucks delivered\nin {minutes:g} min")
    dead = fig.add_subplot(grid[1, :3])
    for k, sel in enumerate(FUEL):
        mean, se = mean_se([res[n, sel]["dead"] for n in sizes])
        x = np.asarray(sizes, dtype=float) * (1 + 0.012 * (k - 2))  # apart, not on top
        dead.errorbar(x, mean, yerr=se, fmt=MARKERS[sel], ls=LINESTYLES[sel], lw=0.9, ms=3.5,
                      capsize=2, color=colors[sel], label=LABELS[sel])  # fmt: skip
    dead.plot(sizes, sizes, color="0.6", lw=0.8, ls=":", label="the whole group")
    dead.set_xlabel("robots")
    dead.set_ylabel("robots out of fuel")
    dead.set_title("(f) robots out of fuel, all selectors")
    fig.suptitle(
        f"fuel limit {THESIS_FUEL_LIMIT:g} s of motion (thesis Figs 4.2-4.4 style): "
        "(a)-(e) pucks delivered per selector, the other selectors' fits in grey",
        fontsize=7,
    )
    handles, labels = dead.get_legend_handles_labels()
    extra = density_legend_entries(fits.values())
    extra.insert(1, (Line2D([], [], color="0.8"), "(a)-(e): the other selectors' fits"))
    box = dead.get_position()
    fig.legend(
        handles + [h for h, _ in extra],
        labels + [t for _, t in extra],
        loc="center left",
        bbox_to_anchor=(box.x1 + 0.04, (box.y0 + box.y1) / 2),
        fontsize=6,
        title=f"bars: {errors_note('se', trials)};\n(a)-(e): fit Π(N) = a·N^b·e^(cN)",
        title_fontsize=6,
    )
    return fig


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    sizes = _sizes(quick)
    trials, minutes, boot, workers = (2, 3.0, 50, 1) if quick else (10, 20.0, 1000, 2)
    paths = []
    world = ForagingConfig(minutes=minutes)
    res = group_sweep(world, FIG41, sizes, trials=trials, seed=41, workers=workers)
    paths += save_figure(fig41(res, sizes, minutes, trials, boot), out_dir, "foraging__fig4_1")

    # ACIM is trained off-line as if fuel were free (train_acim ignores the limit).
    table = train_acim(world, group_sizes=sizes, trials=1 if quick else 4, seed=7)
    limited = replace(world, fuel_limit=THESIS_FUEL_LIMIT)
    res = group_sweep(limited, FUEL, sizes, trials=trials, seed=42, table=table, workers=workers)
    paths += save_figure(fig4_2_4(res, sizes, minutes, trials, boot), out_dir, "foraging__fig4_2_4")
    return paths
