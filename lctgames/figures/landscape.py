"""The figure of a world's landscape (``lctgames landscape --plot``).

Two methods: each method's payoff ``f_i(x)`` against the first method's share, the fitted
curves with their bootstrap bands, the measured points with their 95% intervals, the
population game's equilibria (filled: stable under the replicator dynamic, open:
unstable), the predicted and the learned landing; below, the world's output at each mix.
Three methods: a ternary plot coloured by the best method and its payoff advantage over
the second best, with the equilibria, arrows from each lattice mix to the ESS of the
−EI game measured there, and the predicted and learned landing; beside it, the world's
output at each mix.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D

from lctgames.errors import LctInputError
from lctgames.experiments.landscape import LandscapeAnalysis
from lctgames.figures.plotting import (
    PAGE_WIDTH,
    line_with_band,
    method_colors,
    paper_style,
    write_figure,
)

__all__ = ["landscape_figure", "save_landscape_plot"]

# the corners of the ternary plot: method 0 bottom left, 1 bottom right, 2 top
_CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]])


def _xy(X) -> np.ndarray:
    return np.atleast_2d(np.asarray(X, dtype=float)) @ _CORNERS


def _marker(stability: str) -> dict:
    filled = stability == "stable"
    return {"marker": "o", "ms": 7, "mfc": "black" if filled else "white", "mec": "black"}


def _output_label(analysis: LandscapeAnalysis) -> str:
    name = analysis.landscape.output_name or "output"
    return f"{name.replace('_', ' ')} per trial"


def _two_methods(analysis: LandscapeAnalysis):
    land = analysis.landscape
    names = land.methods
    colors = method_colors(names)
    fig, (ax, ax2) = plt.subplots(
        2, 1, figsize=(PAGE_WIDTH * 0.8, 4.6), sharex=True, height_ratios=(3, 1.3)
    )
    grid = np.linspace(0, 1, 201)
    X = np.stack([grid, 1 - grid], axis=1)
    fhat = analysis.fit(X)
    lo, hi = analysis.fit.band(X)
    pts = analysis.points
    share = np.array([p["mix"][0] for p in pts])
    for i, name in enumerate(names):
        line_with_band(
            ax, grid, fhat[:, i], lo[:, i], hi[:, i], label=f"{name}: fit", color=colors[name]
        )
        f = np.array([p["f"][i] for p in pts], dtype=float)
        ci = np.array([p["f_ci"][i] for p in pts], dtype=float)
        ok = np.isfinite(f)
        err = np.abs(ci[ok].T - f[ok])
        ax.errorbar(
            share[ok],
            f[ok],
            yerr=np.nan_to_num(err),
            fmt="o",
            ms=3.5,
            color=colors[name],
            capsize=2,
            lw=0.8,
        )
    for k, e in enumerate(analysis.equilibria):
        x0 = e.mix[0]
        v = analysis.fit(np.array(e.mix))[list(e.support or range(len(names)))].max()
        label = (
            f"{e.stability} equilibrium"
            if k == 0 or e.stability != analysis.equilibria[0].stability
            else None
        )
        ax.plot([x0], [v], ls="none", zorder=5, clip_on=False, label=label, **_marker(e.stability))
    _landing_lines(ax, analysis)
    ax.set_ylabel("payoff −EI")
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    out = land.outputs
    m_out = np.nanmean(out, axis=1) if np.isfinite(out).any() else None
    if m_out is not None:
        half = np.array(
            [
                p["output"]["ci"][1] - p["output"]["mean"]
                if p["output"] and p["output"]["ci"][1] is not None
                else 0.0
                for p in pts
            ]
        )
        ax2.errorbar(share, m_out, yerr=half, fmt="s-", ms=3, color="0.3", capsize=2, lw=0.8)
        ax2.set_ylabel(_output_label(analysis), fontsize=7)
    ax2.set_xlabel(f"share of {names[0]} in the population (the rest {names[1]})")
    ax2.set_xlim(-0.03, 1.03)
    fig.subplots_adjust(right=0.7, hspace=0.12)
    return fig


def _landing_lines(ax, analysis: LandscapeAnalysis) -> None:
    pred, learned = analysis.predicted, analysis.learned
    if pred is not None and pred.mix is not None:
        ax.axvline(pred.mix[0], color="0.2", ls="--", lw=1, label=f"predicted ({analysis.learner})")
        if pred.ci is not None:
            ax.axvspan(pred.ci[0][0], pred.ci[0][1], color="0.2", alpha=0.12, lw=0)
    if learned is not None:
        ax.axvline(learned.mix[0], color="#CC79A7", lw=1.5, label=f"learned ({learned.selector})")
        if np.all(np.isfinite(learned.ci[0])):
            ax.axvspan(learned.ci[0][0], learned.ci[0][1], color="#CC79A7", alpha=0.2, lw=0)


#: Offset (points) of a corner label from its vertex, away from the triangle and clear of
#: the largest marker drawn there (the output scatter's, radius about 4 points).
_LABEL_OFFSET = 7.0
#: Title pad (points) above a panel's top vertex: the label's offset and its height.
_TITLE_PAD = _LABEL_OFFSET + 18.0


def _simplex_frame(ax, names) -> None:
    tri = np.vstack([_CORNERS, _CORNERS[:1]])
    ax.plot(tri[:, 0], tri[:, 1], color="black", lw=0.8)
    d = _LABEL_OFFSET
    # in points, not data units: the same gap on panels of any size
    offs = [((0, -d), "center", "top"), ((0, -d), "center", "top"), ((0, d), "center", "bottom")]
    for (x, y), (xytext, ha, va), name in zip(_CORNERS, offs, names, strict=True):
        ax.annotate(name, (x, y), xytext=xytext, textcoords="offset points", ha=ha, va=va,
                    fontsize=8, annotation_clip=False)  # fmt: skip
    ax.set_aspect("equal")
    ax.axis("off")


def _advantage_image(ax, analysis: LandscapeAnalysis, pixels: int = 300) -> None:
    """The simplex coloured by the best method, its saturation by the payoff advantage
    over the second best (relative to the largest advantage on the simplex): a raster in
    barycentric coordinates, transparent outside the triangle."""
    names = analysis.landscape.methods
    colors = method_colors(names)
    h = np.sqrt(3) / 2
    xs, ys = np.meshgrid(np.linspace(0, 1, pixels), np.linspace(0, h, int(pixels * h)))
    b2 = ys / h
    b1 = xs - 0.5 * b2
    B = np.stack([1 - b1 - b2, b1, b2], axis=-1)  # barycentric: methods 0, 1, 2
    inside = np.all(B >= -1e-9, axis=-1)
    X = np.clip(B[inside], 0, None)
    X /= X.sum(axis=1, keepdims=True)
    f = analysis.fit(X)
    order = np.sort(f, axis=1)
    adv = order[:, -1] - order[:, -2]
    strength = adv / adv.max() if adv.max() > 0 else np.ones_like(adv)
    base = np.array([to_rgb(colors[n]) for n in names])[np.argmax(f, axis=1)]
    img = np.ones((*xs.shape, 4))
    img[..., 3] = 0.0
    img[inside, :3] = 1 - (1 - base) * (0.15 + 0.7 * strength[:, None])  # pale: nearly tied
    img[inside, 3] = 1.0
    ax.imshow(img, origin="lower", extent=(0, 1, 0, h), interpolation="nearest", zorder=0)


def _three_methods(analysis: LandscapeAnalysis):
    land = analysis.landscape
    names = land.methods
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(PAGE_WIDTH, 4.0), width_ratios=(1.25, 1))
    _advantage_image(ax, analysis)
    _simplex_frame(ax, names)
    for p in analysis.points:
        if p["ess"]:
            a, b = _xy(p["mix"])[0], _xy(p["ess"][0])[0]
            if np.linalg.norm(b - a) > 1e-6:
                ax.annotate(
                    "",
                    xy=b,
                    xytext=a,
                    zorder=4,
                    arrowprops={
                        "arrowstyle": "->",
                        "lw": 0.8,
                        "color": "0.1",
                        "shrinkA": 3,
                        "shrinkB": 4,
                    },
                )
    mix = _xy([p["mix"] for p in analysis.points])
    ax.plot(mix[:, 0], mix[:, 1], "k.", ms=3, zorder=3)
    for e in analysis.equilibria:
        xy = _xy(e.mix)[0]
        ax.plot([xy[0]], [xy[1]], ls="none", zorder=5, clip_on=False, **_marker(e.stability))
    if analysis.predicted is not None and analysis.predicted.mix is not None:
        xy = _xy(analysis.predicted.mix)[0]
        ax.plot([xy[0]], [xy[1]], "D", ms=6, mfc="none", mec="0.1", mew=1.2, zorder=6)
    if analysis.learned is not None:
        xy = _xy(analysis.learned.mix)[0]
        ax.plot([xy[0]], [xy[1]], "*", ms=11, color="#CC79A7", mec="black", mew=0.5, zorder=6)
    colors = method_colors(names)
    handles = [
        Line2D([], [], ls="none", marker="h", ms=8, color=colors[n], label=f"{n} pays most")
        for n in names
    ]
    handles += [
        Line2D([], [], ls="none", label="stable equilibrium", **_marker("stable")),
        Line2D([], [], ls="none", label="unstable equilibrium", **_marker("unstable")),
        Line2D([], [], color="0.15", lw=0.8, label="→ ESS of the −EI game measured there"),
    ]
    if analysis.predicted is not None and analysis.predicted.mix is not None:
        handles.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="D",
                mfc="none",
                mec="0.1",
                label=f"predicted ({analysis.learner})",
            )
        )
    if analysis.learned is not None:
        handles.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="*",
                ms=10,
                color="#CC79A7",
                label=f"learned ({analysis.learned.selector})",
            )
        )
    fig.legend(handles=handles, fontsize=6.5, loc="lower center", ncol=3, frameon=False)
    fig.subplots_adjust(bottom=0.25, wspace=0.35, top=0.88)
    out = np.nanmean(land.outputs, axis=1)
    _simplex_frame(ax2, names)
    if np.isfinite(out).any():
        sc = ax2.scatter(mix[:, 0], mix[:, 1], c=out, s=60, cmap="viridis", edgecolor="k", lw=0.3)
        cb = fig.colorbar(sc, ax=ax2, shrink=0.7, pad=0.2)  # clear of the corner label
        cb.set_label(_output_label(analysis), fontsize=7)
    ax2.set_title("the world's output at each mix", fontsize=8, pad=_TITLE_PAD)
    ax.set_title("the population game f(x)", fontsize=8, pad=_TITLE_PAD)
    return fig


def landscape_figure(analysis: LandscapeAnalysis):
    """The landscape figure (a matplotlib Figure) for two or three methods."""
    m = len(analysis.landscape.methods)
    with paper_style():
        if m == 2:
            return _two_methods(analysis)
        if m == 3:
            return _three_methods(analysis)
    raise LctInputError(f"--plot draws two or three methods, the landscape has {m}")


def save_landscape_plot(analysis: LandscapeAnalysis, path: str | Path) -> Path:
    """Write the landscape figure to ``path`` (PNG, PDF or SVG)."""
    fig = landscape_figure(analysis)
    try:
        return write_figure(fig, path)
    finally:
        plt.close(fig)
