"""The region map of a claim: where in the grid of its unstated parameters it holds.

:func:`region_figure` draws a :class:`lctgames.experiments.claims.RegionResult`: with one
swept parameter, the verdict at each value; with two or more, one panel per pair of
parameters (at most three panels: the pairs with the deciding parameter first), each cell
coloured by the mean verdict of the points at those two values (fails 0, inconclusive ½,
holds 1; over the other parameters) and labelled with the counts of holds / fails / inconclusive.
The default point is outlined.  Not a paper-figure family: ``lctgames claims check ID
--region --plot DIR`` writes one per claim.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np

from lctgames.figures.plotting import PAGE_WIDTH, paper_style, write_figure

__all__ = ["region_figure", "region_cells"]

_COLORS = {"holds": "#1b7837", "fails": "#b2182b", "inconclusive": "#bababa"}


def _sorted(values: list) -> list:
    """An axis's values in order where they have one (numbers), else as given."""
    try:
        return sorted(values)
    except TypeError:
        return list(values)


def _label(v) -> str:
    return "null" if v is None else (f"{v:g}" if isinstance(v, float) else str(v))


def region_cells(region, x: str, y: str | None = None) -> dict:
    """Per cell of ``x`` (and ``y``): ``{(xv, yv): {"holds": k, "fails": k,
    "inconclusive": k}}`` over the region's points (``yv`` None without ``y``)."""
    out: dict = {}
    for p in region.points:
        key = (json.dumps(p["values"][x]), None if y is None else json.dumps(p["values"][y]))
        cell = out.setdefault(key, {"holds": 0, "fails": 0, "inconclusive": 0})
        cell[p["verdict"]] = cell.get(p["verdict"], 0) + 1
    return out


def _pairs(region) -> list[tuple[str, str]]:
    names = list(region.axes)
    first = region.deciding if region.deciding in names else names[0]
    pairs = sorted(itertools.combinations(names, 2), key=lambda p: first not in p)
    return pairs[:3]


def _panel(ax, region, x: str, y: str):
    import matplotlib.colors as mcolors

    xs, ys = _sorted(region.axes[x]), _sorted(region.axes[y])
    cells = region_cells(region, x, y)
    share = np.full((len(ys), len(xs)), np.nan)
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            c = cells.get((json.dumps(xv), json.dumps(yv)))
            if c:
                n = sum(c.values())
                share[i, j] = (c["holds"] + 0.5 * c["inconclusive"]) / n
                ax.text(j, i, f"{c['holds']}/{c['fails']}/{c['inconclusive']}", ha="center",
                        va="center", fontsize=7)  # fmt: skip
    cmap = mcolors.LinearSegmentedColormap.from_list(
        "verdict", [_COLORS["fails"], _COLORS["inconclusive"], _COLORS["holds"]]
    )
    im = ax.imshow(share, cmap=cmap, vmin=0, vmax=1, aspect="auto", origin="lower")
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    dx, dy = region.default.get(x), region.default.get(y)
    if dx in xs and dy in ys:
        ax.add_patch(_outline(xs.index(dx), ys.index(dy)))
    return im


def _outline(j: int, i: int):
    from matplotlib.patches import Rectangle

    return Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, lw=1.6, ec="black")


def _strip(ax, region, x: str) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    xs = _sorted(region.axes[x])
    cells = region_cells(region, x)
    bottom = np.zeros(len(xs))
    for verdict in ("holds", "inconclusive", "fails"):
        h = np.array([cells.get((json.dumps(v), None), {}).get(verdict, 0) for v in xs], float)
        ax.bar(range(len(xs)), h, bottom=bottom, color=_COLORS[verdict])
        bottom += h
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_xlabel(x)
    ax.set_ylabel("points")
    handles: list = [Patch(color=_COLORS[v], label=v) for v in ("holds", "inconclusive", "fails")]
    if region.default.get(x) in xs:
        ax.axvline(xs.index(region.default[x]), color="black", lw=1, ls=":")
        handles.append(Line2D([], [], color="black", lw=1, ls=":", label="the default"))
    ax.legend(handles=handles, frameon=False, fontsize=7, loc="upper left",
              bbox_to_anchor=(1.01, 1.0))  # fmt: skip


def region_figure(region, path: str | Path, title: str | None = None) -> Path:
    """Draw a claim's region map and write it to ``path`` (PNG or PDF); returns the path."""
    import matplotlib.pyplot as plt

    names = list(region.axes)
    with paper_style():
        pairs = _pairs(region) if len(names) > 1 else []
        k = max(1, len(pairs))
        fig, axes = plt.subplots(1, k, figsize=(PAGE_WIDTH, 2.9), layout="constrained",
                                 squeeze=False)  # fmt: skip
        if pairs:
            ims = [_panel(ax, region, x, y) for ax, (x, y) in zip(axes[0], pairs, strict=True)]
            label = "mean verdict (fails 0, inconclusive ½, holds 1)"
            fig.colorbar(ims[0], ax=axes[0].tolist(), label=label, shrink=0.85)
        else:
            _strip(axes[0][0], region, names[0])
        sh = region.shares
        head = title or region.id
        fig.suptitle(
            f"{head}: holds at {sh['holds']:.0%} of {len(region.points)} points"
            + (f"; deciding: {region.deciding}" if region.deciding else "")
            + (
                "\n(cells: points holding / failing / inconclusive; outlined: the defaults)"
                if pairs
                else ""
            ),
            fontsize=8,
        )
        out = write_figure(fig, path)
        plt.close(fig)
    return out
