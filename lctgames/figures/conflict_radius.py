"""Conflict distance as part of the method (thesis §6.1): pucks against group size for
repel and aggression at conflict distances 2 and 8 (Figure 6.1), and EI and RND over the
product M x R against each fixed combination (Figure 6.2, as three small panels).

World: the foraging simulator's default world (:class:`ForagingConfig`: 15 m x 15 m, 40
pucks that reappear when delivered), where the totals are not capped by the puck count so
the curves can differ.
"""

from __future__ import annotations

from pathlib import Path

from lctgames.experiments.foraging import group_sweep
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    errors_note,
    legend_outside,
    line_with_band,
    mean_ci,
    method_colors,
    save_figure,
)
from lctgames.sim.foraging import ForagingConfig

COMBOS = ("repel@2", "repel@8", "aggression@2", "aggression@8")
SELECTORS = ("ei", "rnd") + COMBOS
LABELS = {"ei": "EI over M×R", "rnd": "RND over M×R"} | {
    c: c.replace("@", ", conflicts at ") + " radii" for c in COMBOS
}

FIGURES = {
    "conflict_radius__fig6_1": "pucks against group size for repel and aggression declaring "
    "conflicts at 2 and 8 robot radii (thesis Figure 6.1 style); bands: 95% CI of the mean "
    "(Student t)",
    "conflict_radius__fig6_2": "EI learning over methods x conflict distances against RND "
    "over the same product and against each fixed combination, three panels (thesis "
    "Figure 6.2 style); bands: 95% CI of the mean (Student t)",
}


def _curve(ax, res, sizes, sel, color, band=True, **kw):
    # Student t: 2-10 trials per cell, where 1.96 s.e. would be far too narrow
    mean, half = mean_ci([res[(n, sel)]["delivered"] for n in sizes])
    label = LABELS.get(sel, sel)
    if band:
        line_with_band(ax, sizes, mean, mean - half, mean + half, label=label, color=color, **kw)
    else:
        ax.plot(sizes, mean, label=label, color=color, **kw)


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    if quick:
        sizes, trials, minutes, workers = [3, 10, 20], 2, 3.0, 1
    else:
        sizes, trials, minutes, workers = [3, 5, 15, 25, 35, 45], 10, 20.0, 2
    cfg = ForagingConfig(methods=COMBOS, minutes=minutes)
    res = group_sweep(cfg, SELECTORS, sizes, trials=trials, seed=61, workers=workers)
    colors = method_colors(SELECTORS)
    note = errors_note("ci95", trials)
    ylabel = f"pucks delivered in {minutes:g} min"
    paths = []

    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 2.6), sharey=True)
    for ax, fam in zip(axes, ("repel", "aggression"), strict=True):
        for sel, ls in ((f"{fam}@2", "-"), (f"{fam}@8", "--")):
            _curve(ax, res, sizes, sel, colors[sel], ls=ls, marker="o", ms=3)
        ax.set_title(f"({'ab'[fam == 'aggression']}) {fam}: conflict distance 2 vs 8 radii")
        ax.set_xlabel("robots")
        legend_outside(ax, "below", ncol=1, title=note, title_fontsize=6)
    axes[0].set_ylabel(ylabel)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "conflict_radius__fig6_1")

    # Six overlapping bands are unreadable: three panels, EI drawn in each as the anchor.
    fig, axes = plt.subplots(1, 3, figsize=(PAGE_WIDTH, 2.6), sharey=True)
    panels = (
        ("(a) learners over M×R", ("ei", "rnd")),
        ("(b) EI vs fixed repel", ("ei", "repel@2", "repel@8")),
        ("(c) EI vs fixed aggression", ("ei", "aggression@2", "aggression@8")),
    )
    for ax, (title, sels) in zip(axes, panels, strict=True):
        for sel in sels:
            _curve(
                ax,
                res,
                sizes,
                sel,
                colors[sel],
                lw=2.0 if sel == "ei" else 1.0,
                ls="--" if sel.endswith("@8") else "-",
                marker="o",
                ms=3,
            )
        ax.set_title(title)
        ax.set_xlabel("robots")
        legend_outside(ax, "below", ncol=1, title=note, title_fontsize=6)
    axes[0].set_ylabel(ylabel)
    fig.tight_layout()
    paths += save_figure(fig, out_dir, "conflict_radius__fig6_2")
    return paths
