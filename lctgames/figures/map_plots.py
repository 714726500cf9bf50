"""The plots of a convergence map (:mod:`lctgames.learning.convergence_map`).

:func:`plot_landing` (one varied parameter: the landing share against it, with the
prediction's band and the Nash equilibria), :func:`plot_tv_heatmaps` (two varied
parameters: TV distances to the nearest equilibrium and to the prediction, verdict in
each cell), :func:`map_figure` (the one that fits the map) and :func:`save_map_plot`
(drawn in the paper style, written atomically).  ``lctgames map --plot`` and the figure
family :mod:`lctgames.figures.convergence_map` use them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.errors import LctInputError
from lctgames.figures.plotting import game_label, learner_label, paper_style, write_figure
from lctgames.learning.convergence_map import (
    LEARNER_FIELDS,
    Axis,
    ConvergenceMap,
    default_method,
)
from lctgames.learning.learners import make_learner

__all__ = ["plot_landing", "plot_tv_heatmaps", "map_figure", "save_map_plot"]

_VERDICT_STYLE = {  # marker, face (None: the series colour), label
    "converged": ("o", None, "converged"),
    "converged-elsewhere": ("o", "white", "converged elsewhere"),
    "not-converged": ("X", None, "not converged"),
}


def _axis_label(axis: Axis) -> str:
    symbols = {
        "rho": "learning rate ρ",
        "beta": "exploration β",
        "gamma": "discount γ",
        "temperature": "temperature τ",
        "agents": "agents",
        "rounds": "rounds",
        "conflict_fraction": "conflict fraction",
        "noise": "reward noise s.d.",
    }
    return symbols.get(axis.name, axis.name) + (" (log scale)" if axis.log else "")


def _prediction_label(cmap: ConvergenceMap) -> str:
    methods = {(p.result.get("predicted") or {}).get("method") for p in cmap.points}
    kind = {
        "frozen-mix-fixed-point": "fixed point of the frozen-mix response;\n"
        "band: its 95% CI (Monte Carlo)",
        "logit-qre": "logit QRE at the learner's τ (exact)",
        "perturbed-best-response": "perturbed best-response equilibrium (exact)",
        "replicator-rest-point": "replicator rest point (exact)",
    }
    text = " / ".join(kind.get(m, str(m)) for m in sorted(m for m in methods if m is not None))
    return f"predicted rest point: {text}" if text else "predicted rest point"


def plot_landing(ax, cmap: ConvergenceMap, method: str | None = None, *, legend: bool = True):
    """One varied parameter: the landing share of ``method`` (mean over replicates with
    its 95% t-interval) against the parameter, the predicted rest point with its 95%
    band, the symmetric Nash equilibria as labelled reference lines, and the small-step
    limit of Q-learning where it differs from them.  The legend goes below the axes."""
    if len(cmap.axes) != 1:
        raise LctInputError(f"a landing plot shows one varied parameter, got {len(cmap.axes)}")
    axis = cmap.axes[0]
    method = method or default_method(cmap)
    j = cmap.methods.index(method)
    order = np.argsort([p.values[axis.name] for p in cmap.points])
    pts = [cmap.points[i] for i in order]
    x = np.array([p.values[axis.name] for p in pts], dtype=float)

    pred = np.array([np.nan if p.predicted is None else p.predicted[j] for p in pts])
    plo = np.array([np.nan if p.predicted_ci is None else p.predicted_ci[0][j] for p in pts])
    phi = np.array([np.nan if p.predicted_ci is None else p.predicted_ci[1][j] for p in pts])
    ax.fill_between(x, plo, phi, color="0.55", alpha=0.35, lw=0)
    ax.plot(x, pred, color="0.25", lw=1.0, marker="s", ms=2.5, label=_prediction_label(cmap))

    for k, e in cmap.symmetric():
        kind = "ESS" if e.ess else f"{e.stability or 'NE'}"
        ax.axhline(
            e.p[j], color="#D55E00", ls="--" if e.ess else ":", lw=0.9,
            label=f"Nash equilibrium {k} ({kind}): {e.p[j]:.3f}",
        )  # fmt: skip
    limit = _limit_shares(pts, j, [e.p for _, e in cmap.symmetric()])
    if limit is not None:
        ax.plot(x, limit, color="#009E73", ls="-.", lw=0.9, label="small-step limit (ρ → 0)")

    y = np.array([p.landing[j] for p in pts])
    lo = np.array([p.landing_ci[0][j] for p in pts])
    hi = np.array([p.landing_ci[1][j] for p in pts])
    reps = cmap.fixed.get("replicates", "K")
    color = "#0072B2"
    ax.errorbar(x, y, yerr=[y - lo, hi - y], fmt="none", ecolor=color, elinewidth=0.9, capsize=2)
    verdicts = [p.result["verdict"] for p in pts]
    for v, (marker, face, text) in _VERDICT_STYLE.items():
        sel = [i for i, vi in enumerate(verdicts) if vi == v]
        if sel:
            ax.plot(
                x[sel], y[sel], ls="none", marker=marker, ms=4.5, color=color,
                mfc=face or color, mew=1.0,
                label=f"population landing point, {text};\nbars: 95% t-CI over {reps} replicates",
            )  # fmt: skip
    if axis.log:
        ax.set_xscale("log")
        if len(x) <= 10:  # the grid values as plain numbers, not powers of ten
            ax.set_xticks(x, [f"{v:.3g}" for v in x])
            ax.minorticks_off()
    ax.set_xlabel(_axis_label(axis))
    ax.set_ylabel(f"share of {method}")
    ax.set_ylim(-0.02, 1.02)
    if legend:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=1, fontsize=6.5)
    return ax


def _limit_shares(pts, j, profiles):
    """Share of method ``j`` at Q-learning's small-step limit point nearest to each
    prediction, when some differs from every symmetric equilibrium (else None)."""
    out = []
    for p in pts:
        lim = [c for c in (p.result.get("predicted") or {}).get("limit", []) if c]
        lim = [np.asarray(c["mix"]) for c in lim if c.get("stability") == "stable"] or [
            np.asarray(c["mix"]) for c in lim
        ]
        if not lim:
            out.append(np.nan)
            continue
        ref = p.predicted if p.predicted is not None else p.landing
        out.append(min(lim, key=lambda c: float(np.abs(c - ref).sum()))[j])
    out = np.array(out, dtype=float)
    if np.all(np.isnan(out)):
        return None
    differs = [not any(abs(v - q[j]) < 5e-3 for q in profiles) for v in out[~np.isnan(out)]]
    return out if any(differs) else None


_VERDICT_LETTER = {"converged": "C", "converged-elsewhere": "E", "not-converged": "N"}


def plot_tv_heatmaps(axes, cmap: ConvergenceMap, *, colorbar: bool = True):
    """Two varied parameters: heatmaps of the total-variation distance of the landing
    point to the nearest symmetric Nash equilibrium (left) and to the predicted rest
    point (right), on one colour scale; each cell is annotated with the distance and the
    verdict (C converged, E converged elsewhere, N not converged)."""
    if len(cmap.axes) != 2:
        raise LctInputError(f"a heatmap shows two varied parameters, got {len(cmap.axes)}")
    ay, ax_ = cmap.axes
    ys, xs = list(ay.values), list(ax_.values)
    ne = np.full((len(ys), len(xs)), np.nan)
    pr = np.full_like(ne, np.nan)
    letters = np.full(ne.shape, "", dtype=object)
    for p in cmap.points:
        iy, ix = ys.index(p.values[ay.name]), xs.index(p.values[ax_.name])
        r = p.result
        ne[iy, ix] = np.nan if r["tv_to_nearest"] is None else r["tv_to_nearest"]
        pr[iy, ix] = np.nan if r["tv_to_predicted"] is None else r["tv_to_predicted"]
        letters[iy, ix] = _VERDICT_LETTER.get(r["verdict"], "?")
    vmax = max(0.05, float(np.nanmax(np.concatenate([ne.ravel(), pr.ravel(), [0.0]]))))
    titles = ("TV distance: landing to nearest NE", "TV distance: landing to prediction")
    for a, data, title in zip(axes, (ne, pr), titles, strict=True):
        im = a.imshow(data, origin="lower", cmap="viridis", vmin=0, vmax=vmax, aspect="auto")
        a.set_facecolor("0.85")  # no prediction: grey
        for iy in range(len(ys)):
            for ix in range(len(xs)):
                v = data[iy, ix]
                text = ("–" if np.isnan(v) else f"{v:.2f}") + f"\n{letters[iy, ix]}"
                light = np.isnan(v) or v > 0.6 * vmax
                a.text(ix, iy, text, ha="center", va="center", fontsize=6,
                       color="black" if light else "white")  # fmt: skip
        a.set_xticks(range(len(xs)), [f"{v:.3g}" for v in xs])
        a.set_yticks(range(len(ys)), [f"{v:.3g}" for v in ys])
        a.set_xlabel(_axis_label(ax_).replace(" (log scale)", ""))
        a.set_title(title)
    axes[0].set_ylabel(_axis_label(ay).replace(" (log scale)", ""))
    if colorbar:
        fig = axes[0].figure
        cb = fig.colorbar(im, ax=list(axes), fraction=0.05, pad=0.02)
        cb.set_label("total-variation distance")
    return axes


def _title(cmap: ConvergenceMap) -> str:
    f = cmap.fixed
    lp = {k: v for k, v in f.items() if k in LEARNER_FIELDS and v is not None}
    learner = make_learner(cmap.learner, **lp)
    params = ", ".join(
        f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
        for k, v in learner.params.items()
        if k not in {a.name for a in cmap.axes}
    )
    run = [f"{k} {f[k]}" for k in ("agents", "replicates") if k in f]
    if "rounds" in f:
        r = sorted({p.result["rounds"] for p in cmap.points})
        span = f"{r[0]}" if len(r) == 1 else f"{r[0]}-{r[-1]}"
        run.append(f"rounds {span}" + (" (auto)" if f["rounds"] == "auto" else ""))
    return (
        f"{game_label(cmap.game.name, cmap.game.methods)}: {learner_label(cmap.learner)}"
        + (f" ({params})\n" if params else "\n")
        + ", ".join(run)
    )


def map_figure(cmap: ConvergenceMap, method: str | None = None):
    """The figure of a map: :func:`plot_landing` for one varied parameter,
    :func:`plot_tv_heatmaps` for two."""
    import matplotlib.pyplot as plt  # heavy, optional: imported when a figure is drawn

    n = len(cmap.axes)
    if n == 1:
        fig, ax = plt.subplots(figsize=(4.8, 4.4))
        plot_landing(ax, cmap, method)
        ax.set_title(_title(cmap), fontsize=7)
    elif n == 2:
        fig, axes = plt.subplots(1, 2, figsize=(7.4, 3.4), sharey=True, layout="constrained")
        plot_tv_heatmaps(axes, cmap)
        fig.suptitle(
            _title(cmap) + "; cells: C converged, E converged elsewhere, N not converged",
            fontsize=7,
        )
    else:
        raise LctInputError(f"--plot draws one or two varied parameters, got {n}")
    return fig


def save_map_plot(cmap: ConvergenceMap, path, method: str | None = None) -> Path:
    """Draw :func:`map_figure` in the paper style and write it to ``path`` (PNG, PDF or
    SVG by suffix), atomically and reproducibly (:func:`lctgames.figures.plotting.write_figure`)."""
    import matplotlib.pyplot as plt  # heavy, optional: imported when a figure is drawn

    with paper_style():
        fig = map_figure(cmap, method)
        try:
            return write_figure(fig, path, dpi=150)
        finally:
            plt.close(fig)
