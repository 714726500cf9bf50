"""Plain-text tables for people: games, EI statistics and equilibria."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from lctgames.cli import shown_len
from lctgames.equilibria.compare import Agreement, SocialOptimum
from lctgames.equilibria.nash import EquilibriumSet
from lctgames.events.ei import CellStats, MethodStats
from lctgames.games.matrix import MatrixGame

if TYPE_CHECKING:  # lctgames.team imports this module
    from lctgames.team import TeamAnalysis

__all__ = [
    "table",
    "format_matrix",
    "format_game",
    "format_method_stats",
    "format_cells",
    "format_equilibria",
    "format_agreement",
    "format_social_optimum",
    "format_team",
    "fmt",
]


def fmt(x: object, digits: int = 4) -> str:
    """A number for a table: ``-`` for missing, ``g`` format otherwise."""
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "-"
    if isinstance(x, float | np.floating):
        return f"{x:.{digits}g}"
    return str(x)


def table(header: list[str], rows: list[list], align: str | None = None) -> str:
    """A fixed-width text table; ``align`` has one 'l' or 'r' per column."""
    cells = [[str(c) for c in header]] + [[fmt(c) for c in r] for r in rows]
    widths = [max(shown_len(r[k]) for r in cells) for k in range(len(header))]
    align = align or "l" + "r" * (len(header) - 1)
    lines = []
    for n, r in enumerate(cells):
        pads = [" " * (w - shown_len(c)) for c, w in zip(r, widths, strict=True)]
        lines.append(
            "  ".join(
                c + pad if a == "l" else pad + c for c, pad, a in zip(r, pads, align, strict=True)
            ).rstrip()
        )
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_matrix(M: np.ndarray, rows: Sequence[str], cols: Sequence[str], corner: str = "") -> str:
    """A labelled matrix."""
    return table([corner, *cols], [[r, *map(float, M[i])] for i, r in enumerate(rows)])


def format_game(game: MatrixGame) -> str:
    """The row player's payoffs, and the column player's when the game is not symmetric."""
    out = [f"{game.name or 'game'} (row player's payoff; rows: own method, columns: opponent)"]
    out.append(format_matrix(game.A, game.methods, game.col_methods))
    if not game.is_symmetric:
        out.append("column player's payoff")
        out.append(format_matrix(game.B, game.methods, game.col_methods))
    return "\n".join(out)


def format_method_stats(ms: MethodStats) -> str:
    """EI per method with 95% confidence intervals."""
    rows = []
    for m, s, c in zip(ms.methods, ms.summaries, ms.censored, strict=True):
        rows.append([m, s.count, s.mean, s.std, s.ci_low, s.ci_high, int(c)])
    return table(["method", "events", "mean EI", "std", "ci95 low", "ci95 high", "censored"], rows)


def format_cells(cells: CellStats) -> str:
    """EI per joint cell with confidence intervals."""
    rows = []
    n = len(cells.methods)
    for i in range(n):
        for j in range(n):
            rows.append(
                [
                    cells.methods[i],
                    cells.methods[j],
                    int(cells.count[i, j]),
                    float(cells.mean_active[i, j]),
                    float(cells.mean_passive[i, j]),
                    float(cells.mean_cost[i, j]),
                    float(cells.ei_ratio[i, j]),
                    float(cells.ei_ratio_ci_low[i, j]),
                    float(cells.ei_ratio_ci_high[i, j]),
                    int(cells.censored[i, j]),
                ]
            )
    return table(
        [
            "method",
            "vs",
            "events",
            "mean Ia",
            "mean Ip",
            "mean C",
            "EI",
            "ci95 low",
            "ci95 high",
            "censored",
        ],
        rows,
        "ll" + "r" * 8,
    )


def _mix(v, labels) -> str:
    parts = [f"{labels[k]}:{v[k]:.3f}" for k in np.flatnonzero(v > 0)]
    return " ".join(parts)


def format_equilibria(eqs: EquilibriumSet) -> str:
    """One line per equilibrium, with its kind, payoffs, ESS and stability."""
    g = eqs.game
    rows = []
    for k, e in enumerate(eqs):
        kind = ("symmetric " if e.symmetric else "") + ("pure" if e.pure else "mixed")
        ess = "-" if e.ess is None else ("yes" if e.ess else "no")
        rows.append(
            [
                k,
                kind,
                _mix(e.p, g.methods),
                _mix(e.q, g.col_methods),
                float(e.payoffs[0]),
                float(e.payoffs[1]),
                ess,
                e.stability or "-",
            ]
        )
    head = (
        f"{len(eqs)} Nash equilibri{'um' if len(eqs) == 1 else 'a'} "
        f"({eqs.method}{', complete' if eqs.complete else ', may be incomplete'}"
        f"{', degenerate game' if eqs.degenerate else ''})"
    )
    body = table(
        [
            "#",
            "kind",
            "row strategy",
            "column strategy",
            "row payoff",
            "col payoff",
            "ESS",
            "stability",
        ],
        rows,
        "rllllrrl",
    )
    notes = "".join(f"\nnote: {n}" for n in eqs.notes)
    return f"{head}\n{body}{notes}"


def format_social_optimum(so: SocialOptimum, game: MatrixGame) -> str:
    """The cells with the largest payoff sum and whether an equilibrium reaches it."""
    cells = ", ".join(f"({game.methods[i]}, {game.col_methods[j]})" for i, j in so.cells)
    reach = (
        f"reached by equilibrium {', '.join(map(str, so.reached_by))}"
        if so.reached_by
        else "no equilibrium reaches it"
    )
    return f"social optimum: sum of payoffs {so.value:.4g} at {cells}; {reach}"


def format_agreement(ag: Agreement, first: str = "-EI game", second: str = "payoff game") -> str:
    """Whether two games have the same equilibria and best responses, and where not."""
    if ag.agree:
        return f"the {first} and the {second} agree: same equilibria and same best responses"
    lines = [f"the {first} and the {second} DISAGREE:"]
    for p, q in ag.only_first:
        lines.append(
            f"  equilibrium only in the {first}: p={np.round(p, 3).tolist()}, "
            f"q={np.round(q, 3).tolist()}"
        )
    for p, q in ag.only_second:
        lines.append(
            f"  equilibrium only in the {second}: p={np.round(p, 3).tolist()}, "
            f"q={np.round(q, 3).tolist()}"
        )
    lines += [f"  {d}" for d in ag.best_response_differences]
    return "\n".join(lines)


def format_team(ta: TeamAnalysis, title: str | None = None) -> str:
    """The team optimum and the prices of anarchy and stability of a
    :class:`lctgames.team.TeamAnalysis` (one row per class of equilibria)."""
    opt = ta.optimum
    methods, cols = opt.methods, opt.col_methods
    head = title or f"team measure: the pair's total payoff in the {opt.measure}"
    lines = [head]
    if opt.symmetric_value is not None:
        mixes = "; ".join(_mix(x, methods) for x in opt.symmetric_mixes)
        lines.append(
            f"team optimum of a symmetric population: {mixes} (pair total "
            f"{fmt(opt.symmetric_value)}{'' if opt.exact else ', local optimum'})"
        )
    cells = ", ".join(f"({methods[i]}, {cols[j]})" for i, j in opt.joint_cells)
    lines.append(f"best joint profile: {cells} (pair total {fmt(opt.joint_value)})")
    rows = []
    names = {"symmetric": "symmetric equilibria", "ess": "ESS", "nash": "all equilibria"}
    for kind, prices in (("anarchy", ta.anarchy), ("stability", ta.stability)):
        for over, p in prices.items():
            if p is None:
                continue
            ratio = "undefined" if p.ratio is None else fmt(float(p.ratio))
            ref = "best symmetric mix" if p.reference == "symmetric" else "best joint profile"
            rows.append([kind, names[over], ref, ratio, p.gap, p.equilibrium, p.value])
    if rows:
        lines.append(
            table(
                ["price of", "over", "against", "ratio", "gap", "equilibrium", "pair total"],
                rows,
                "lllrrrr",
            )
        )
    else:
        lines.append("no equilibria to price")
    lines.append(f"convention: {ta.convention}")
    lines += [f"note: {n}" for n in ta.notes]
    return "\n".join(lines)
