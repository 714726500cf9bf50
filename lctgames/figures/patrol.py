"""The grid patrol of Hernández et al. (2012): Q values at a T-junction under the four
multipliers (their Fig. 2), reward, γ·max Q(s') and Q over the first 100 steps in a
T-junction of Map A (their Fig. 3) and of Map B (their Fig. 4), and the division of
labour of a team of four, with and without shared explored sets.

The paper's "first 100 steps of the algorithm in state 34" are read as the first 100
learning steps taken *from* that state (entered facing east).  Figures 2-4 show means
over trials with the 2.5-97.5 percentiles of the trials shaded (the paper shows single
runs); the division of labour shows means with 95% confidence bands.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.experiments.patrol import MULTIPLIERS, mean_band, multiplier_study, sharing_study
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    figure_legend,
    line_with_band,
    method_colors,
    save_figure,
)

FIGURES = {
    "patrol__fig2": "grid patrol (Hernández et al. 2012, their Fig. 2): Q(s, W) and Q(s, E) "
    "at a T-junction of map B over the visits, for initial-value multipliers 1, 10, 100 and "
    "1000; mean over trials, 2.5-97.5th percentile of the trials shaded",
    "patrol__fig3": "grid patrol (their Fig. 3): reward, discounted max Q(s') and Q at a "
    "T-junction of map A over the first learning steps; mean, 2.5-97.5th percentile shaded",
    "patrol__fig4": "grid patrol (their Fig. 4): the same at a T-junction of map B",
    "patrol__division": "division of labour of four patrolling agents with shared and with "
    "private explored sets: each cell's most frequent visitor, overlap of visited cells and "
    "steps per episode; mean and 95% CI over trials",
}

_WE = ((1, "Q(s, W)"), (3, "Q(s, E)"))


def _sizes(quick: bool) -> dict:
    if quick:
        return dict(trials=2, episodes=1, max_episode_steps=500, limit=30)
    return dict(trials=20, episodes=8, max_episode_steps=4000, limit=100)


def _band(ax, y, label, color, min_n=2, start=1):
    mean, lo, hi = mean_band(y, min_n, kind="spread")
    x = np.arange(start, start + y.shape[1])
    line_with_band(ax, x, mean, lo, hi, label=label, color=color)


def _fig2(study: dict, out_dir: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(PAGE_WIDTH, 2.3))
    colors = method_colors(["W", "E"])
    for ax, m in zip(axes, MULTIPLIERS, strict=True):
        s = study[m]
        q = s["visits"]["q"]
        for a, name in _WE:
            _band(ax, q[:, :, a], name, colors[name[-2]])
        seen = int((s["visits"]["count"] > 0).sum())
        ax.set_title(
            f"initial values x{m:g}\nW/E at {s['west_east']:.0%} of visits\n"
            f"({seen} of {q.shape[0]} trials visit)",
            fontsize=7,
        )
    for ax in axes:
        ax.set_yscale("symlog", linthresh=1.0)
    axes[0].set_ylabel(
        "Q value (mean over trials,\n2.5–97.5th percentile of trials\nshaded; symmetric log scale)"
    )
    fig.supxlabel("visit to state 34 of map B (entered facing E)", fontsize=8, y=0.1)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, bbox_to_anchor=(0.5, -0.01))
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return save_figure(fig, out_dir, "patrol__fig2")


def _fig34(s: dict, map_name: str, state: int, out_dir: Path, name: str) -> list[Path]:
    """Reward, γ·max Q(s') and the Q values after each update, each on its own linear axis
    (they differ by orders of magnitude: on one axis, or a symmetric log scale, their
    sizes cannot be compared), and below (b) and (c) the same from the visit where the
    optimistic initial values (x100) are spent, on a linear axis of its own."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    v = s["visits"]
    seen = int(np.isfinite(v["reward"]).any(axis=0).sum())  # visits with data
    k0 = max(2, min(10, seen // 3))
    fig, axes = plt.subplots(2, 3, figsize=(PAGE_WIDTH, 4.0))
    c = method_colors(["r", "g", "W", "E"])
    q_we = [(v["q"][:, :, a], label, c[label[-2]]) for a, label in _WE]
    panels = (
        (axes[0, 0], [(v["reward"], "reward r", c["r"])], "reward r of the step", "(a) reward"),
        (axes[0, 1], [(v["discounted"], "γ·max Q(s', a)", c["g"])], "γ·max Q(s', a)",
         "(b) discounted next-state value"),
        (axes[0, 2], q_we, "Q value after the update", "(c) Q at the junction"),
        (axes[1, 1], [(v["discounted"], "_nolegend_", c["g"])], "γ·max Q(s', a)",
         f"(d) γ·max Q(s', a) from visit {k0}"),
        (axes[1, 2], [(y, "_nolegend_", col) for y, _, col in q_we], "Q value after the update",
         f"(e) Q at the junction from visit {k0}"),
    )  # fmt: skip
    for ax, series, ylabel, title in panels:
        first = 1 if ax in axes[0] else k0
        for y, label, color in series:
            _band(ax, y[:, first - 1 :], label, color, start=first)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.set_xlabel(f"visit to state {state} (facing E)")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        low, high = ax.get_ylim()
        ax.set_ylim(min(low, 0.0), max(high, 0.0))  # zero in view: sizes read true
    n = v["reward"].shape[0]
    fig.suptitle(
        f"map {map_name}, T-junction state {state}, initial values x100, γ = 0.1; linear scales",
        fontsize=7,
    )
    fig.tight_layout()
    # one legend for the figure, in the free cell under (a)
    free = axes[1, 0].get_position()
    axes[1, 0].remove()
    figure_legend(
        fig, axes[0], loc="center", ncol=1, fontsize=6, title_fontsize=6,
        bbox_to_anchor=((free.x0 + free.x1) / 2, (free.y0 + free.y1) / 2),
        title=f"mean over {n} trials,\n2.5–97.5th percentile\nof the trials shaded",
    )  # fmt: skip
    return save_figure(fig, out_dir, name)


def _territory(ax, pmap, visits, title):
    from matplotlib.colors import ListedColormap

    H, W = pmap.shape
    N = visits.shape[0]
    img = np.full(H * W, -2.0)  # wall
    owner = np.where(visits.sum(axis=0) > 0, visits.argmax(axis=0), -1)
    img[pmap.cells] = owner
    palette = method_colors([f"agent {k}" for k in range(N)])
    cmap = ListedColormap(["#404040", "#ffffff", *palette.values()])
    ax.imshow(img.reshape(H, W) + 2, cmap=cmap, vmin=0, vmax=N + 1, interpolation="nearest")
    for h in pmap.homes[:N]:
        r, col = pmap.position(h)
        ax.text(col, r, "H", ha="center", va="center", fontsize=5, color="black")
    ax.set_xticks([])
    ax.set_yticks([])
    for sp in ax.spines.values():
        sp.set_visible(False)
    ax.set_title(title)
    return palette


def _division(study: dict, out_dir: Path) -> list[Path]:
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    fig = plt.figure(figsize=(PAGE_WIDTH, 3.7))
    grid = fig.add_gridspec(
        2, 2, height_ratios=(0.85, 1), left=0.1, right=0.8, top=0.83, bottom=0.14, hspace=0.5,
        wspace=0.55,
    )  # fmt: skip
    shared, private = study[True], study[False]
    pm = shared.config.map
    for j, (res, what) in enumerate(((shared, "shared"), (private, "private"))):
        palette = _territory(
            fig.add_subplot(grid[0, j]), pm, res.visits[0],
            f"{what} explored sets:\neach cell's most frequent visitor (trial 0)",
        )  # fmt: skip
    handles = [Patch(color=col, label=lab) for lab, col in palette.items()]
    handles.append(Patch(fc="#ffffff", ec="0.5", label="not visited"))
    handles.append(Patch(color="#404040", label="wall (H: home dock)"))
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.81, 0.72), fontsize=6)
    c = method_colors(["shared", "private"])
    E = shared.config.episodes
    x = np.arange(1, E + 1)
    axes = [fig.add_subplot(grid[1, j]) for j in range(2)]
    for res, what in ((shared, "shared"), (private, "private")):
        mean, lo, hi = mean_band(res.overlap)
        line_with_band(axes[0], x, mean, lo, hi, label=f"{what}: mean, 95% CI", color=c[what])
        mean, lo, hi = mean_band(res.episode_steps.astype(float))
        line_with_band(axes[1], x, mean, lo, hi, label=f"{what}: mean, 95% CI", color=c[what])
    axes[0].set_ylabel("overlap of visited cells\n(mean pairwise Jaccard)")
    axes[1].set_ylabel("steps to eat all dots\n(an episode stopped at the\ncap counts the cap)")
    for ax in axes:
        ax.set_xlabel("episode")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.28), fontsize=6)
    fig.suptitle(
        f"map {pm.name}, {shared.config.n_agents} agents, EI at conflicts, {shared.trials} trials"
    )
    return save_figure(fig, out_dir, "patrol__division")


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    kw = _sizes(quick)
    b = multiplier_study("B", MULTIPLIERS, seed=1, **kw)
    a = multiplier_study("A", (100.0,), seed=2, **kw)
    paths = _fig2(b, out_dir)
    paths += _fig34(a[100.0], "A", 13, out_dir, "patrol__fig3")
    paths += _fig34(b[100.0], "B", 34, out_dir, "patrol__fig4")
    trials, episodes, cap = (2, 2, 1500) if quick else (10, 10, 4000)
    share = sharing_study("A", 4, trials=trials, episodes=episodes, seed=3, max_episode_steps=cap)
    paths += _division(share, out_dir)
    return paths
