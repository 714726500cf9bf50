"""Matplotlib figures in one consistent style, sized for a two-column paper.

Every figure function takes data objects of lctgames (games, equilibria, trees,
trajectories) and draws on a :class:`matplotlib.axes.Axes` or returns a
:class:`matplotlib.figure.Figure`.

- :func:`paper_style` is a style context (rcParams only).  It never selects a backend,
  so it is safe in a Jupyter kernel: inline plots keep working.  Commands that only
  write files (``lctgames figures``, ``lctgames check --plot``) select the Agg backend
  themselves at their entry point.
- :func:`save_figure` / :func:`write_figure` write PDF, PNG or SVG atomically and
  byte-reproducibly: no creation date in the metadata (or the date of
  ``SOURCE_DATE_EPOCH`` when that is set), a fixed SVG hash salt, so two runs on the same
  data give identical files and a diff of figures means something.
- Every band or error bar says what it is (:func:`errors_note`: "mean ± 1 s.e. over 30
  trials", "95% CI", "min–max over 10 replicates") in a legend or an axis label;
  legends go outside the axes (:func:`legend_outside`, :func:`figure_legend`), and
  :func:`lctgames.figures.overlaps.legend_overlaps` checks, in display coordinates, that
  no legend covers data or another legend.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.core.numeric import t_half_width
from lctgames.figures.information_sets import draw_information_sets, information_set_lanes

__all__ = [
    "COLUMN_WIDTH",
    "PAGE_WIDTH",
    "paper_style",
    "method_colors",
    "selector_label",
    "learner_label",
    "game_label",
    "save_figure",
    "write_figure",
    "errors_note",
    "mean_se",
    "mean_ci",
    "legend_outside",
    "figure_legend",
    "game_heatmap",
    "line_with_band",
    "equilibrium_label",
    "population_mix",
    "plot_trajectory",
    "tree_figure",
    "density_overlay",
    "density_legend",
    "density_legend_entries",
    "density_residuals",
    "density_fit_figure",
]

#: Widths in inches of one column and of the full page of a two-column paper.
COLUMN_WIDTH = 3.4
PAGE_WIDTH = 7.0

_STYLE = {
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "legend.fontsize": 7,
    "legend.frameon": False,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": False,
    "lines.linewidth": 1.2,
    "lines.markersize": 3.5,
    "savefig.dpi": 300,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
    "pdf.fonttype": 42,  # embed TrueType: editable text in the PDF
    "ps.fonttype": 42,
    "svg.hashsalt": "lctgames",  # fixed element ids: reproducible SVG
    "figure.dpi": 100,
}

_PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"]


@contextlib.contextmanager
def paper_style():
    """Context manager applying the lctgames paper style (rcParams only).

    It changes no backend: inside a Jupyter kernel figures still display inline.
    """
    import matplotlib as mpl

    with mpl.rc_context(_STYLE):
        yield


def method_colors(methods) -> dict[str, str]:
    """A fixed colour per method label (colour-blind-safe palette, stable order)."""
    return {m: _PALETTE[k % len(_PALETTE)] for k, m in enumerate(methods)}


# --------------------------------------------------------------------------- names

#: What the figures call the selectors and learners (their names are code: ``back:3``).
SELECTOR_NAMES = {
    "rnd": "RND (random method)",
    "ssl": "single-state EI (SSL)",
    "msl1": "multi-state EI (MSL1)",
    "msl2": "multi-state EI (MSL2)",
}
#: The fixed coordination methods (maze: :mod:`lctgames.sim.maze.methods`; foraging).
_FIXED = {"back": "back off", "wait": "wait", "aside": "step aside", "random": "random moves",
          "noise": "noise", "repel": "repel", "aggression": "aggression"}  # fmt: skip
LEARNER_NAMES = {
    "q": "stateless Q-learning",
    "erev-roth": "Erev–Roth",
    "fp": "fictitious play",
    "sfp": "stochastic fictitious play",
}


def selector_label(code: str) -> str:
    """A selector's name in a legend: ``"back:3"`` -> ``"fixed: back off 3 steps"``,
    ``"msl1"`` -> ``"multi-state EI (MSL1)"``; a code it does not know is returned as is."""
    if code in SELECTOR_NAMES:
        return SELECTOR_NAMES[code]
    kind, _, steps = code.partition(":")
    if kind in _FIXED and (not steps or steps.isdigit()):
        n = f" {steps} step{'s' if steps != '1' else ''}" if steps else ""
        return f"fixed: {_FIXED[kind]}{n}"
    return code


def learner_label(code: str) -> str:
    """A learner's name in a title: ``"q"`` -> ``"stateless Q-learning"``."""
    return LEARNER_NAMES.get(code, code)


def game_label(name: str | None, methods=()) -> str:
    """A game's name in a title: its own, else its methods (``"hawk–dove game"``)."""
    if name:
        return name
    return f"{'–'.join(methods)} game" if methods else "game"


# --------------------------------------------------------------------------- writing


def _metadata(fmt: str) -> dict:
    """Metadata that does not change from run to run.

    PDF: no ``CreationDate`` unless ``SOURCE_DATE_EPOCH`` is set, in which case
    matplotlib writes that date (the reproducible-builds convention).  SVG: no date.
    """
    if fmt == "pdf":
        return {} if os.environ.get("SOURCE_DATE_EPOCH") else {"CreationDate": None}
    if fmt == "svg":
        return {"Date": None}
    return {}


def write_figure(fig, path: str | Path, dpi: float | None = None) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix: pdf, png, svg), atomically and
    reproducibly.  The figure stays open."""
    from lctgames.core.io import atomic_write_bytes

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower()
    buf = io.BytesIO()
    kw = {} if dpi is None else {"dpi": dpi}
    with paper_style() if fmt == "svg" else contextlib.nullcontext():
        fig.savefig(buf, format=fmt, metadata=_metadata(fmt), **kw)
    atomic_write_bytes(path, buf.getvalue())
    return path


#: Called with the file stem after :func:`save_figure` wrote a figure (see
#: :func:`observe_saved_figures`); a context variable, so nested or threaded runs of the
#: figure families do not see each other's figures.
_SAVED: ContextVar[Callable[[str], None] | None] = ContextVar("figure_saved", default=None)


@contextlib.contextmanager
def observe_saved_figures(callback: Callable[[str], None]) -> Iterator[None]:
    """Call ``callback(name)`` each time :func:`save_figure` writes a figure in this block.

    This is how :func:`lctgames.figures.make_all` counts a family's progress without every
    family passing a callback through its plotting code.
    """
    token = _SAVED.set(callback)
    try:
        yield
    finally:
        _SAVED.reset(token)


def save_figure(fig, out_dir: str | Path, name: str) -> list[Path]:
    """Write ``fig`` as ``name.pdf`` and ``name.png`` in ``out_dir`` (atomically,
    reproducibly).  Returns the paths written; the figure is closed afterwards."""
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [write_figure(fig, out_dir / f"{name}.{ext}") for ext in ("pdf", "png")]
    plt.close(fig)
    observer = _SAVED.get()
    if observer is not None:
        observer(name)
    return paths


# --------------------------------------------------------------------------- conventions


def errors_note(kind: str, n: int | None = None, unit: str = "trials") -> str:
    """The words that say what a band or an error bar is.

    Parameters
    ----------
    kind : {"se", "ci95", "range", "pct10_90", "pct95", "median"}
        ``se``: mean ± 1 standard error; ``ci95``: mean and Student-t 95% confidence
        interval of the mean (:func:`mean_ci`); ``range``: min–max over
        replicates; ``pct10_90`` / ``pct95``: 10th–90th / 2.5th–97.5th percentile band;
        ``median``: bars are medians, dots single trials.
    n : int, optional
        Sample size, printed as "over n trials".
    unit : str
        What ``n`` counts.
    """
    over = f" over {n} {unit}" if n is not None else ""
    notes = {
        "se": f"mean ± 1 s.e.{over}",
        "ci95": f"mean, 95% CI band (Student t){over}",
        "range": f"mean, band min–max{over}",
        "pct10_90": f"mean; error bars 10th–90th percentile{over}",
        "pct95": f"mean, 2.5–97.5th percentile band{over}",
        "median": f"bars: median{over}; dots: single {unit}",
    }
    if kind not in notes:
        raise ValueError(f"unknown error-bar kind {kind!r}; choose from {', '.join(notes)}")
    return notes[kind]


def mean_se(samples) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error (``sd / sqrt(n)``, ddof 1; 0 for one value) of each
    sample in a sequence of samples."""
    arrays = [np.asarray(v, dtype=float) for v in samples]
    mean = np.array([a.mean() for a in arrays])
    se = np.array([a.std(ddof=1) / np.sqrt(a.size) if a.size > 1 else 0.0 for a in arrays])
    return mean, se


def mean_ci(samples, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Mean and Student-t confidence-interval half-width
    (:func:`lctgames.core.numeric.t_half_width`) of each sample in a sequence of samples;
    half-width 0 for a single value, as in :func:`mean_se`."""
    arrays = [np.asarray(v, dtype=float) for v in samples]
    mean, se = mean_se(arrays)
    n = np.array([a.size for a in arrays])
    return mean, np.nan_to_num(t_half_width(se * np.sqrt(n), n, confidence))


def legend_outside(ax, where: str = "right", **kw):
    """A legend outside the axes, so it covers no data: ``right`` of the axes, ``below``
    the x-axis label (offset in points, whatever the axes' size) or ``above`` the axes
    (under the title's space)."""
    from matplotlib.transforms import ScaledTranslation

    fig = ax.figure
    if where == "right":
        opts = {"loc": "center left", "bbox_to_anchor": (1.02, 0.5)}
    elif where == "below":
        # below the tick labels and the x label: about 30 points under the axes
        shift = ScaledTranslation(0, -30 / 72, fig.dpi_scale_trans)
        opts = {
            "loc": "upper center",
            "bbox_to_anchor": (0.5, 0.0),
            "bbox_transform": ax.transAxes + shift,
        }
    elif where == "above":
        opts = {"loc": "lower center", "bbox_to_anchor": (0.5, 1.02)}
    else:
        raise ValueError(f"where must be 'right', 'below' or 'above', got {where!r}")
    return ax.legend(**{**opts, "borderaxespad": 0.0, **kw})


def figure_legend(fig, axes=None, where: str = "below", extra=(), **kw):
    """One legend for the whole figure, below (or above) the panels, from the labelled
    artists of ``axes`` (all axes by default; duplicate labels are merged) followed by
    the ``(handle, label)`` pairs of ``extra`` (e.g. :func:`density_legend_entries`)."""
    handles, labels = [], []
    pairs = [
        pair
        for ax in (axes if axes is not None else fig.axes)
        for pair in zip(*ax.get_legend_handles_labels(), strict=True)
    ]
    for h, lab in [*pairs, *extra]:
        if lab not in labels:
            handles.append(h)
            labels.append(lab)
    opts: dict[str, object]
    if where == "below":
        opts = {"loc": "upper center", "bbox_to_anchor": (0.5, 0.0)}
    elif where == "above":
        opts = {"loc": "lower center", "bbox_to_anchor": (0.5, 1.0)}
    else:
        raise ValueError(f"where must be 'below' or 'above', got {where!r}")
    opts.update({"ncol": min(len(labels), 4) or 1, **kw})
    return fig.legend(handles, labels, **opts)


# --------------------------------------------------------------------------- games


def game_heatmap(
    game,
    equilibria=None,
    ax=None,
    title: str | None = None,
    cmap="viridis",
    cell_ci=None,
    value_label: str = "payoff",
    annotate: bool | None = None,
):
    """Heatmap of the row player's payoffs with the equilibria marked in the picture.

    Pure equilibria are circled in their cell (symmetric ones in orange, asymmetric in
    yellow).  Symmetric mixed equilibria are drawn beside the matrix as bars of their
    probabilities, one bar per own method (orange for an ESS, grey otherwise), so the
    mix is part of the picture and not only of the title.

    Parameters
    ----------
    game : MatrixGame
    equilibria : EquilibriumSet, optional
    ax : Axes, optional
    title : str, optional
        Default: the game's name.  The number of equilibria and ESS is appended.
    cell_ci : ndarray, optional
        Half-widths of 95% confidence intervals of the cells; printed under each value
        and named in the colour-bar label.  Without it the colour-bar label says the
        cells are point estimates.
    value_label : str
        What the cells are (colour-bar label).
    annotate : bool, optional
        Print each cell's value (and half-width); default when the game has at most 12
        methods a side.  Without the values the colour-bar label gives the largest
        half-width.

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    A = game.A
    m, n = A.shape
    if ax is None:
        fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, COLUMN_WIDTH * 0.8))
    else:
        fig = ax.figure
    im = ax.imshow(A, cmap=cmap)
    span = np.ptp(A) or 1.0
    annotate = max(m, n) <= 12 if annotate is None else annotate
    for i in range(m if annotate else 0):
        for j in range(n):
            light = (A[i, j] - A.min()) / span > 0.6
            text = f"{A[i, j]:.3g}"
            if cell_ci is not None:
                text += f"\n±{cell_ci[i, j]:.2g}"
            ax.text(
                j,
                i,
                text,
                ha="center",
                va="center",
                fontsize=6 if cell_ci is not None else 7,
                color="black" if light else "white",
            )
    ax.set_xticks(range(n), game.col_methods, rotation=30, ha="right")
    ax.set_yticks(range(m), game.methods)
    ax.set_xlabel("opponent's method")
    ax.set_ylabel("own method")
    mixed = []
    if equilibria is not None:
        mixed = [e for e in equilibria if e.symmetric and not e.pure]
    # Beside the matrix (dividing the axes' own space, so layouts keep working): the
    # mixed equilibria as probability bars, then the colour bar.
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    divider = make_axes_locatable(ax)
    if mixed:
        side = divider.append_axes("right", size="38%", pad=0.08)
        k = len(mixed)
        h = 0.8 / k
        for r, e in enumerate(mixed):
            y = np.arange(m) - 0.4 + h * (r + 0.5)
            side.barh(y, e.p, height=h * 0.9, color="#D55E00" if e.ess else "0.6")
            for i in range(m):
                if e.p[i] > 0:
                    x_text = e.p[i] + 0.04 if e.p[i] < 0.6 else e.p[i] - 0.04
                    side.text(
                        x_text,
                        y[i],
                        f"{e.p[i]:.2f}",
                        va="center",
                        ha="left" if e.p[i] < 0.6 else "right",
                        fontsize=6,
                        color="black" if e.p[i] < 0.6 else "white",
                    )
        kinds = sorted({"ESS" if e.ess else "NE" for e in mixed})
        side.set_ylim(m - 0.5, -0.5)
        side.set_xlim(0, 1)
        side.set_yticks([])
        side.set_xticks([0, 1])
        side.set_xlabel(" / ".join(kinds) + " mix\n(share)", fontsize=6)
        side.spines["left"].set_visible(False)
    cax = divider.append_axes("right", size="6%", pad=0.08)
    if cell_ci is None:
        unit = f"{value_label}\n(point estimates)"
    elif annotate:
        unit = f"{value_label}\n(±: 95% CI half-width)"
    else:
        unit = f"{value_label}\n(95% CI half-widths ≤ {np.nanmax(cell_ci):.2g})"
    fig.colorbar(im, cax=cax, label=unit)
    if equilibria is not None:
        for e in equilibria:
            if e.pure:
                i, j = e.support[0][0], e.support[1][0]
                color = "#D55E00" if e.symmetric else "#E69F00"
                ax.add_patch(plt.Circle((j, i), 0.42, fill=False, lw=1.5, color=color))
        ess = [e for e in equilibria if e.ess]
        n_pure = sum(1 for e in equilibria if e.pure)
        note = f"{len(equilibria)} NE ({n_pure} pure, circled), {len(ess)} ESS"
        if mixed:
            note += " (mix: bars)"
        head = title or game.name
        ax.set_title(f"{head}\n{note}" if head else note)
    elif title or game.name:
        ax.set_title(title or game.name)
    return fig


def line_with_band(ax, x, mean, low, high, label=None, color=None, **kw):
    """A mean line with a shaded band between ``low`` and ``high``."""
    (line,) = ax.plot(x, mean, label=label, color=color, **kw)
    ax.fill_between(x, low, high, color=line.get_color(), alpha=0.25, lw=0)
    return line


# --------------------------------------------------------------------------- populations


def equilibrium_label(p, methods, ess: bool) -> str:
    """Legend text of a symmetric equilibrium: "ESS: hawk 0.67, dove 0.33" or "NE (not
    ESS): ..." (methods played with probability 0 left out)."""
    mix = ", ".join(f"{m} {v:.2f}" for m, v in zip(methods, p, strict=True) if v > 1e-9)
    return f"{'ESS' if ess else 'NE (not ESS)'}: {mix}"


def population_mix(
    ax,
    traj,
    A=None,
    equilibria=None,
    mean_field=None,
    band: str = "range",
    methods=None,
    predicted=None,
):
    """Population mix over rounds with the equilibria as labelled reference lines.

    Parameters
    ----------
    ax : Axes
    traj : lctgames.learning.matching.Trajectory
        Realised shares per round and replicate.
    A : array_like, optional
        The row payoffs; with it each equilibrium is labelled ESS or "NE (not ESS)"
        (:func:`lctgames.equilibria.nash.is_ess`), without it "NE".
    equilibria : iterable of array_like, optional
        Symmetric equilibrium mixes to draw (default: ``traj.equilibria``).  Each is a
        dashed (ESS) or dotted (not an ESS) line per method at its share, in the
        method's colour, with one legend entry per equilibrium.
    mean_field : DynamicsResult, optional
        A mean-dynamics prediction (``.t``, ``.x``), drawn dash-dotted in black.
    band : {"range", "pct95"}
        The band around the replicate mean: min–max over replicates, or the 2.5–97.5th
        percentile band.  The legend title says which.
    methods : sequence of str, optional
        Which methods to draw (default all; a two-method game needs only one).
    predicted : array_like, optional
        The learner's predicted landing point (``ConvergenceResult.predicted["mix"]``,
        :func:`lctgames.learning.restpoints.predict`), drawn dash-dotted in each method's colour
        and labelled in the legend.

    Returns
    -------
    str
        What the band is ("mean, band min–max over 10 replicates"): give it to the
        legend as its title (every artist is labelled; call :func:`legend_outside`).
    """
    from matplotlib.lines import Line2D

    from lctgames.equilibria.nash import is_ess

    t = traj.rounds
    names = list(traj.methods)
    show = names if methods is None else list(methods)
    colors = method_colors(names)
    K = traj.actions.shape[1]
    for m in show:
        j = names.index(m)
        share = traj.actions[:, :, j]
        if band == "range":
            lo, hi = share.min(axis=1), share.max(axis=1)
        elif band == "pct95":
            lo, hi = np.percentile(share, [2.5, 97.5], axis=1)
        else:
            raise ValueError(f"band must be 'range' or 'pct95', got {band!r}")
        line_with_band(ax, t, share.mean(axis=1), lo, hi, label=m, color=colors[m])
        if mean_field is not None:
            ax.plot(mean_field.t, mean_field.x[:, j], ls="-.", color="k", lw=0.8)
    if mean_field is not None:
        ax.plot([], [], ls="-.", color="k", lw=0.8, label="mean-field ODE")
    profiles = traj.equilibria if equilibria is None else equilibria
    for p in np.asarray(profiles, dtype=float).reshape(-1, len(names)):
        ess = bool(A is not None and is_ess(np.asarray(A, dtype=float), p))
        ls = "--" if ess else ":"
        for m in show:
            j = names.index(m)
            ax.axhline(p[j], color=colors[m], ls=ls, lw=0.9, alpha=0.9)
        label = (
            equilibrium_label(p, names, ess)
            if A is not None
            else equilibrium_label(p, names, False).replace("NE (not ESS)", "NE")
        )
        ax.add_line(Line2D([], [], color="0.3", ls=ls, lw=0.9, label=label))
    if predicted is not None:
        e = np.asarray(predicted, dtype=float)
        for m in show:
            ax.axhline(e[names.index(m)], color=colors[m], ls=(0, (4, 1, 1, 1)), lw=0.9)
        mix = ", ".join(f"{m} {v:.2f}" for m, v in zip(names, e, strict=True) if v > 1e-9)
        ax.add_line(
            Line2D([], [], color="0.3", ls=(0, (4, 1, 1, 1)), lw=0.9, label=f"predicted: {mix}")
        )
    ax.set_xlabel("round")
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("population share")
    return errors_note(band, K, "replicates")


def plot_trajectory(traj, result, path: str, mean_field=None) -> None:
    """The ``lctgames check --plot`` figure: mix of each method over rounds (mean and
    min–max band over replicates), greedy intentions black dotted, the symmetric equilibria
    as labelled reference lines (ESS dashed, others dotted), the learner's predicted
    landing point when the result has one, the mean-field prediction dash-dotted in
    black, written to ``path`` (PNG, PDF or SVG)."""
    import matplotlib.pyplot as plt

    A = result.game.get("A") if isinstance(result.game, dict) else None
    predicted = getattr(result, "predicted", None) or {}
    with paper_style():
        fig, ax = plt.subplots(figsize=(PAGE_WIDTH * 0.75, 3.0))
        note = population_mix(ax, traj, A=A, mean_field=mean_field, predicted=predicted.get("mix"))
        greedy = traj.greedy.mean(axis=1)  # (rounds, methods)
        if np.isfinite(greedy).any():
            # black dots on top: the greedy mix often lies on the realised one (a small
            # exploration rate), where a line in the method's colour would not show
            style: dict[str, Any] = {"color": "black", "lw": 0.9, "ls": (0, (1, 1.5)), "zorder": 3}
            for j in range(len(traj.methods)):
                ax.plot(traj.rounds, greedy[:, j], **style)
            ax.plot([], [], label="greedy intentions", **style)
        name = result.game.get("name") if isinstance(result.game, dict) else None
        ax.set_title(
            f"{game_label(name, traj.methods)}, {learner_label(result.learner)}\n"
            f"{result.agents} agents × {result.replicates} replicates: {result.verdict}"
        )
        legend_outside(ax, "right", title=note, title_fontsize=7)
        fig.tight_layout()
        write_figure(fig, path, dpi=150 if str(path).lower().endswith(".png") else None)
        plt.close(fig)


# --------------------------------------------------------------------------- trees


def tree_figure(tree, ax=None, max_leaves: int = 64, title: str | None = None):
    """Draw a small extensive-form game tree (Figure 5.1 style).

    Decision nodes are coloured by player; the nodes of an information set are joined by
    a dashed line in the player's colour, at their level when they are neighbours, else
    on a lane just above or below it with a tick to each node, so that sets never
    overlap (:mod:`lctgames.figures.information_sets`).  Leaves are labelled with their
    payoffs; the legend sits beside the tree.

    Raises
    ------
    ValueError
        If the tree has more than ``max_leaves`` leaves (it would be unreadable).
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    leaves = np.flatnonzero(tree.player == -1)
    if len(leaves) > max_leaves:
        raise ValueError(f"the tree has {len(leaves)} leaves; draw at most {max_leaves}")
    N = len(tree.parent)
    depth = np.zeros(N, dtype=int)
    for i in range(1, N):
        depth[i] = depth[tree.parent[i]] + 1
    # Breadth-first order keeps siblings contiguous, so leaves in index order are in
    # left-to-right order once each subtree is laid out under its parent.
    x = np.zeros(N)
    children: list[list[int]] = [[] for _ in range(N)]
    for i in range(1, N):
        children[tree.parent[i]].append(i)
    counter = [0]

    def place(v):
        if not children[v]:
            x[v] = counter[0]
            counter[0] += 1
        else:
            for c in children[v]:
                place(c)
            x[v] = np.mean([x[c] for c in children[v]])

    place(0)
    if ax is None:
        width = min(PAGE_WIDTH, max(COLUMN_WIDTH, 0.35 * len(leaves)))
        fig, ax = plt.subplots(figsize=(width, 0.7 * (depth.max() + 1) + 0.6))
    else:
        fig = ax.figure
    colors = ["#0072B2", "#D55E00", "#009E73", "#CC79A7"]
    for i in range(1, N):
        p = tree.parent[i]
        ax.plot([x[p], x[i]], [-depth[p], -depth[i]], color="0.5", lw=0.7, zorder=1)
        iset = tree.infoset[p]
        label = tree.infoset_actions[iset][tree.action[i]] if iset >= 0 else ""
        if len(leaves) <= 16 and label:
            # edges into leaves are the most crowded: label them nearer the leaf
            f = 0.72 if tree.player[i] == -1 else 0.5
            ax.text(
                x[p] + f * (x[i] - x[p]),
                -(depth[p] + f * (depth[i] - depth[p])),
                label,
                fontsize=5,
                ha="center",
                va="center",
                color="0.3",
                bbox={"fc": "white", "ec": "none", "pad": 0.3},
            )
    dec = tree.player >= 0
    for pl in np.unique(tree.player[dec]):
        sel = tree.player == pl
        ax.scatter(
            x[sel],
            -depth[sel],
            s=18,
            color=colors[pl % len(colors)],
            zorder=3,
            label=f"{tree.players[pl]} decides",
        )
    # Information sets: a dashed line at the level where the nodes are neighbours, else a
    # lane above or below it with ticks to the nodes (sets of a level may interleave).
    lanes = information_set_lanes(x, depth, tree.infoset)
    owner = [colors[tree.infoset_player[lane.infoset] % len(colors)] for lane in lanes]
    draw_information_sets(ax, lanes, owner)
    shown = len(lanes)
    ax.scatter(x[leaves], -depth[leaves], s=6, color="black", zorder=3, label="leaf (payoffs)")
    if len(leaves) <= 16:
        for v in leaves:
            pay = ", ".join(f"{u:.3g}" for u in tree.payoffs[v])
            ax.text(
                x[v], -depth[v] - 0.25, f"({pay})", fontsize=5, ha="center", va="top", rotation=90
            )
    ax.set_axis_off()
    handles, labels = ax.get_legend_handles_labels()
    if shown:
        handles.append(Line2D([], [], ls="--", lw=0.8, color="0.2"))
        labels.append("information set (nodes its\nplayer cannot tell apart)")
    ax.legend(
        handles,
        labels,
        loc="upper left",
        bbox_to_anchor=(1.0, 1.0),
        borderaxespad=0.0,
        fontsize=6,
        title="exact payoffs, no sampling",
        title_fontsize=6,
    )
    if title or getattr(tree, "title", ""):
        ax.set_title(title or tree.title)
    return fig


# ---------------------------------------------------------------------------------------
# Density-performance fits (lctgames.experiments.density)

#: Legend text of the error bars and the band drawn by :func:`density_overlay`.
DENSITY_BARS_LABEL = "mean ± s.e."
DENSITY_BAND_LABEL = "{level:.0%} bootstrap band"


def density_overlay(
    ax,
    fit,
    *,
    color=None,
    label: str | None = None,
    points: bool = True,
    band: bool = True,
    mark_best: bool = True,
    grid=None,
):
    """Draw a fitted Π(N) (:class:`lctgames.experiments.density.DensityFit`) on ``ax``.

    The fitted curve with its pointwise percentile bootstrap band (shaded) and, with
    ``points``, the group means with ± 1 standard error bars; with ``mark_best`` the best
    group size N* as a marker at the peak with its bootstrap interval as a horizontal bar,
    when it lies within the plotted sizes.  The band and bars are explained in the legend
    entries :data:`DENSITY_BAND_LABEL` and :data:`DENSITY_BARS_LABEL` that
    :func:`density_legend` adds.  Use ``points=False`` to overlay the fit on a figure that
    already shows the data (the Fig. 4.1 family).

    Parameters
    ----------
    ax : matplotlib Axes
    fit : DensityFit
    color : colour, optional
    label : str, optional
        Legend label of the curve (default: the series name).
    points, band, mark_best : bool
    grid : array-like, optional
        Sizes to draw the curve at (default: 200 points over the measured sizes).

    Returns
    -------
    matplotlib Line2D
        The fitted curve.
    """
    sizes = fit.group_sizes
    x = np.linspace(sizes.min(), sizes.max(), 200) if grid is None else np.asarray(grid, float)
    y = fit.predict(x)
    label = fit.series if label is None else label
    if band and len(fit.boot_params):
        lo, hi = fit.band(x)
        line = line_with_band(ax, x, y, lo, hi, label=label, color=color)
    else:
        (line,) = ax.plot(x, y, label=label, color=color)
    c = line.get_color()
    if points:
        sem = np.nan_to_num(fit.group_sems)
        ax.errorbar(sizes, fit.group_means, yerr=sem, fmt="o", color=c, capsize=2, ms=3)
    if mark_best and x.min() <= fit.n_star <= x.max():
        xerr = None
        if fit.n_star_ci is not None:
            lo_n, hi_n = fit.n_star_ci
            xerr = [[fit.n_star - max(lo_n, x.min())], [min(hi_n, x.max()) - fit.n_star]]
        ax.errorbar([fit.n_star], [fit.peak], xerr=xerr, fmt="v", color=c, ms=4, capsize=2, lw=0.8)
    return line


def density_legend(ax, fits, **kw):
    """A legend of the curves on ``ax`` plus entries saying what the band, bars and
    N* marker drawn by :func:`density_overlay` are (:func:`density_legend_entries`)."""
    handles, labels = ax.get_legend_handles_labels()
    extra = density_legend_entries(fits)
    return ax.legend(handles + [h for h, _ in extra], labels + [t for _, t in extra], **kw)


def density_legend_entries(fits) -> list:
    """``(handle, label)`` pairs saying what the bars, the band and the N* marker drawn
    by :func:`density_overlay` are (confidence level from the first fit; no band entry
    when no fit was bootstrapped)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fits = list(fits)
    level = fits[0].level if fits else 0.95
    extra = [
        (Line2D([], [], color="0.4", marker="o", ls="none", ms=3), DENSITY_BARS_LABEL),
        (Patch(color="0.4", alpha=0.25, lw=0), DENSITY_BAND_LABEL.format(level=level)),
        (
            Line2D([], [], color="0.4", marker="v", ls="none", ms=4),
            f"N* = −b/c ({level:.0%} CI)",
        ),
    ]
    if not any(len(f.boot_params) for f in fits):
        extra = [extra[0], (extra[2][0], "N* = −b/c")]
    return extra


def density_residuals(ax, fit, *, color=None, label: str | None = None, dodge: float = 0.0):
    """Residual plot of a :class:`lctgames.experiments.density.DensityFit`: group mean − fit with
    ± 1 s.e. bars against group size, the trials' residuals as faint dots, and a zero line.

    ``dodge`` shifts the points right by that fraction of the size range (to keep several
    series apart).  Returns the error-bar container.
    """
    sizes = fit.group_sizes
    shift = dodge * float(np.ptp(sizes) or 1.0)
    bars = ax.errorbar(
        sizes + shift,
        fit.group_residuals,
        yerr=np.nan_to_num(fit.group_sems),
        fmt="o",
        color=color,
        capsize=2,
        ms=3,
        label=fit.series if label is None else label,
    )
    ax.scatter(fit.sizes + shift, fit.residuals, s=2, color=bars[0].get_color(), alpha=0.25, lw=0)
    ax.axhline(0.0, color="0.5", lw=0.7, ls=":")
    return bars


def density_fit_figure(
    fits,
    *,
    xlabel: str = "group size N",
    ylabel: str = "performance",
    title: str | None = None,
):
    """Fits and residuals of several series: the curves with bootstrap bands over the group
    means (top) and the residuals of the group means (bottom), one colour per series.

    Parameters
    ----------
    fits : mapping of str to DensityFit, or sequence of DensityFit
    xlabel, ylabel, title : str

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    fits = list(fits.values()) if hasattr(fits, "values") else list(fits)
    colors = method_colors([f.series for f in fits])
    fig, (top, bottom) = plt.subplots(
        2,
        1,
        figsize=(COLUMN_WIDTH * 1.75, 4.2),
        sharex=True,
        gridspec_kw={"height_ratios": [2.2, 1.0]},
    )
    k = len(fits)
    for i, fit in enumerate(fits):
        density_overlay(top, fit, color=colors[fit.series])
        density_residuals(bottom, fit, color=colors[fit.series], dodge=0.008 * (i - (k - 1) / 2))
    offset = any(f.offset for f in fits)
    model = "Π(N) = a·N^b·e^(cN)" + (" + d" if offset else "")
    top.set_ylabel(ylabel)
    top.set_title(title if title is not None else model)
    # beside the axes: curves of several selectors fill the panel, so inside it a legend
    # always covers one of them
    density_legend(top, fits, fontsize=6, loc="center left", bbox_to_anchor=(1.02, 0.5))
    bottom.set_xlabel(xlabel)
    bottom.set_ylabel("mean − fit")
    fig.tight_layout()
    return fig
