"""A finished convergence map: its points (:class:`MapPoint`) and the map
(:class:`ConvergenceMap`) with its table; the plots are
:mod:`lctgames.figures.map_plots`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lctgames.equilibria.nash import EquilibriumSet
from lctgames.games.matrix import MatrixGame
from lctgames.learning.convergence_map.axes import Axis
from lctgames.sweep import SweepResult

__all__ = ["MapPoint", "ConvergenceMap", "default_method", "no_prediction_reason"]


@dataclass(frozen=True)
class MapPoint:
    """One point of a map: the varied values, the run's seed and its record's result
    (see :func:`map_task`)."""

    values: dict
    seed: int
    result: dict

    @property
    def landing(self) -> np.ndarray:
        return np.asarray(self.result["final_mix"], dtype=float)

    @property
    def landing_ci(self) -> tuple[np.ndarray, np.ndarray]:
        r = self.result
        return np.asarray(r["final_mix_ci_low"], float), np.asarray(r["final_mix_ci_high"], float)

    @property
    def predicted(self) -> np.ndarray | None:
        p = self.result.get("predicted") or {}
        return None if p.get("mix") is None else np.asarray(p["mix"], dtype=float)

    @property
    def predicted_ci(self) -> tuple[np.ndarray, np.ndarray] | None:
        p = self.result.get("predicted") or {}
        if p.get("ci") is None:
            return None
        ci = np.asarray(p["ci"], dtype=float)
        return ci[:, 0], ci[:, 1]

    def to_dict(self) -> dict:
        return {"values": dict(self.values), "seed": self.seed, **self.result}


@dataclass(frozen=True)
class ConvergenceMap:
    """A finished convergence map.

    Attributes
    ----------
    game : MatrixGame
    learner : str
    axes : tuple of Axis
    fixed : dict
        The parameters shared by every point (the task's, game excluded).
    equilibria : EquilibriumSet
        Of ``game``.
    points : tuple of MapPoint
        In grid order (last axis fastest).
    seed : int
        Base seed (each point's seed derives from it and the point's parameters).
    out : Path or None
        The JSON Lines records (None: a temporary file, removed).
    sweep : SweepResult
        What this session ran (``skipped``: points already recorded).
    """

    game: MatrixGame
    learner: str
    axes: tuple[Axis, ...]
    fixed: dict
    equilibria: EquilibriumSet
    points: tuple[MapPoint, ...]
    seed: int
    out: Path | None
    sweep: SweepResult | None = None

    @property
    def methods(self) -> tuple:
        return tuple(self.game.methods)

    def symmetric(self):
        """``[(index, Equilibrium)]`` of the symmetric equilibria (indices as
        ``lctgames equilibria`` numbers them)."""
        return [(i, e) for i, e in enumerate(self.equilibria) if e.symmetric]

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {
            "game": {"name": self.game.name, "methods": list(self.methods), "A": self.game.A},
            "learner": self.learner,
            "vary": [a.to_dict() for a in self.axes],
            "fixed": dict(self.fixed),
            "seed": self.seed,
            "equilibria": self.equilibria.to_dict()["equilibria"],
            "points": [p.to_dict() for p in self.points],
            "out": None if self.out is None else str(self.out),
            "ran": None if self.sweep is None else self.sweep.ran,
            "skipped": None if self.sweep is None else self.sweep.skipped,
        }

    def table(self, method: str | None = None) -> str:
        """One line per point: parameters, landing point ± 95% interval, prediction ±
        95% interval, the nearest symmetric equilibrium, TV distances and verdict.
        With two methods the shares are those of ``method``
        (default :func:`default_method`); otherwise whole mixes."""
        methods = self.methods
        two = len(methods) == 2
        j = methods.index(method or default_method(self))
        sym = dict(self.symmetric())
        names = [a.name for a in self.axes]
        rows = []
        for p in self.points:
            r = p.result
            lo, hi = p.landing_ci
            pred = "none"
            if p.predicted is not None:
                pci = p.predicted_ci  # None: a prediction without an interval
                half = np.zeros_like(p.predicted) if pci is None else (pci[1] - pci[0]) / 2
                pred = _mix_pm(p.predicted, half, j, two)
            k = r["nearest_equilibrium"]
            ne = "-"
            if k is not None:
                e = sym[k]
                ne = f"{_mix_text(e.p, j, two)} ({'ESS' if e.ess else (e.stability or 'NE')})"
            rows.append(
                [f"{p.values[n]:.4g}" for n in names]
                + [
                    str(r["rounds"]),
                    _mix_pm(p.landing, (hi - lo) / 2, j, two),
                    pred,
                    ne,
                    "-" if r["tv_to_nearest"] is None else f"{r['tv_to_nearest']:.3f}",
                    "-" if r["tv_to_predicted"] is None else f"{r['tv_to_predicted']:.3f}",
                    r["verdict"] + ("*" if r.get("discriminates") is False else ""),
                ]
            )
        head = [
            *names,
            "rounds",
            "landing",
            "predicted",
            "nearest NE",
            "TV→NE",
            "TV→pred",
            "verdict",
        ]
        width = [max(len(c) for c in col) for col in zip(head, *rows, strict=True)]
        left = {len(names) + 1, len(names) + 2, len(names) + 3, len(head) - 1}  # text columns

        def fmt(cells):
            return "  ".join(
                f"{c:<{w}}" if i in left else f"{c:>{w}}"
                for i, (c, w) in enumerate(zip(cells, width, strict=True))
            ).rstrip()

        unit = f"share of {methods[j]}" if two else "mix (" + "/".join(methods) + ")"
        lines = [
            f"{unit}; landing: mean mix of the last window over replicates ± 95% t-interval; "
            "predicted ± 95% interval",
            fmt(head),
            *(fmt(r) for r in rows),
        ]
        blind = [p.result["power"] for p in self.points if p.result.get("discriminates") is False]
        if blind:
            d = min(b["min_separation"] for b in blind)
            lines.append(
                f"* the verdict's tolerance cannot tell its reference points apart (closest "
                f"pair {d:.3g} apart (TV), within the tolerance): more agents or a smaller "
                "--tv-tol (docs/verdicts.md)"
            )
        for p in self.points:
            if p.predicted is None:
                at = ", ".join(f"{n} = {p.values[n]:.4g}" for n in names)
                lines.append(f"no prediction at {at}: {no_prediction_reason(p.result)}")
        return "\n".join(lines)


def no_prediction_reason(result: dict) -> str:
    """Why a point's record has no predicted landing point (the table prints it)."""
    pred = result.get("predicted")
    if not pred:
        return "no prediction was made"
    cands = pred.get("candidates") or []
    if not cands:
        return pred.get("note") or "no rest point was found"
    stable = [c for c in cands if c.get("stability") == "stable"]
    if stable:
        return (
            f"{len(stable)} of its {len(cands)} rest point(s) are stable, but its mean "
            "dynamics reaches none of them from the start"
        )
    found = "; ".join(
        "["
        + ", ".join(f"{v:.3f}" for v in c["mix"])
        + f"] {c.get('stability')}"
        + ("" if c.get("residual") is None else f", residual {c['residual']:.3g}")
        for c in cands
    )
    return f"none of the {len(cands)} rest point(s) found is stable ({found})"


def _mix_text(x, j, two) -> str:
    return f"{x[j]:.3f}" if two else "/".join(f"{v:.2f}" for v in x)


def _mix_pm(x, hw, j, two) -> str:
    h = float(hw[j]) if two else float(np.max(hw))
    return _mix_text(x, j, two) + (f" ± {h:.3f}" if h > 0 else "")


def default_method(cmap: ConvergenceMap) -> str:
    """The method a one-parameter plot shows: the first method in the support of the
    first ESS, or the first method when there is no ESS."""
    for e in cmap.equilibria:
        if e.ess:
            return cmap.methods[int(np.flatnonzero(e.p > 1e-9)[0])]
    return cmap.methods[0]
