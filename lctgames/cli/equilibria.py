"""``lctgames equilibria``: all Nash equilibria of a game, with ESS and stability."""

from __future__ import annotations

import argparse
import json
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import GameInput, add_game_options, load_game_input, print_json
from lctgames.cli.figures import add_plot_option, plan_game_plot, write_game_plot
from lctgames.cli.options import deprecated

HELP = COMMANDS["equilibria"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "equilibria",
        help=HELP,
        description=HELP + ". Reports which equilibria are "
        "symmetric, pure, ESS and stable, dominated strategies, the social optimum, the team "
        "optimum with the prices of anarchy and stability and, for event logs, whether the "
        "-EI game and the true-payoff game agree.",
    )
    p.add_argument(
        "input",
        metavar="GAME.json|GAME.nfg|EVENTS",
        help="a JSON game file, a Gambit .nfg file, or an event log (.csv, .jsonl)",
    )
    add_game_options(p)
    tol = p.add_argument(
        "--payoff-tol",
        dest="tol",
        type=types.relative_tolerance,
        default=1e-9,
        metavar="EPS",
        help="payoff tolerance relative to the game's payoff range (largest minus smallest "
        "payoff), in [1e-14, 1e-3] (default 1e-9)",
    )
    deprecated(p, "--tol", tol)
    b = p.add_argument_group(
        "budget",
        "the enumeration is complete by default, at any size; a budget stops it early and "
        "the result says so (complete: false, incomplete_reason)",
    )
    b.add_argument(
        "--max-seconds",
        type=types.positive_float,
        default=None,
        metavar="S",
        help="stop enumerating vertices after about S seconds",
    )
    b.add_argument(
        "--max-vertices",
        type=types.positive_int,
        default=None,
        metavar="K",
        help="stop after visiting K polytope vertices (bases)",
    )
    b.add_argument(
        "--progress",
        action="store_true",
        help="show the enumeration's progress on stderr (default: when stderr is a terminal)",
    )
    p.add_argument(
        "--exact",
        action="store_true",
        help="compute the equilibria in rational arithmetic and print them as fractions "
        '(JSON: strings such as "2/3" beside the floats). A JSON game\'s numbers are '
        "read exactly as written (integers of any size, 0.1 as 1/10); a .nfg game's are "
        "read as the simplest fraction of denominator at most 10^6 that gives the same "
        "float (1/3 stays 1/3), else at the float's exact binary value; a game built "
        "from an event log is taken at its floats' exact binary values",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON for scripts")
    add_plot_option(p)
    p.set_defaults(func=run)


class _Status:
    """``progress(stage, bases)`` callback: one status line on stderr, redrawn <= 5x/s."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.last = 0.0
        self.drawn = False
        self.start = time.perf_counter()

    def __call__(self, stage: str, bases: int) -> None:
        now = time.perf_counter()
        if not self.enabled or now - self.last < 0.2:
            return
        self.last = now
        polytope = "row" if stage == "P" else "column"
        sys.stderr.write(
            f"\requilibria: {bases:,} vertices visited ({polytope} polytope), "
            f"{now - self.start:.1f} s"
        )
        sys.stderr.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            sys.stderr.write("\n")
            sys.stderr.flush()


def analyse(
    gi: GameInput, tol: float = 1e-9, *, exact: bool = False, **budget: Any
) -> tuple[str, dict]:
    """Equilibria, dominance, social optimum and agreement of a loaded game.

    ``budget`` (``max_seconds``, ``max_vertices``, ``progress``, ``max_bytes``) is passed
    to :func:`lctgames.equilibria.nash.nash_equilibria`; ``exact`` computes the equilibria
    in rational arithmetic from the file's exact numbers (:func:`exact_payoffs_of`).
    Returns the report for people and the same content as a JSON-ready dict.
    """
    from lctgames.cli.report import (
        format_agreement,
        format_equilibria,
        format_game,
        format_social_optimum,
    )
    from lctgames.equilibria import (
        compare_games,
        dominated_strategies,
        nash_equilibria,
        social_optimum,
    )

    game = gi.game
    start = time.perf_counter()
    if exact:
        eqs = nash_equilibria(game, tol=tol, exact=True, payoffs=exact_payoffs_of(gi), **budget)
    else:
        eqs = nash_equilibria(game, tol=tol, **budget)
    seconds = budget.get("max_seconds")
    # the dominance LPs get what is left of 1.6 times the time budget: the rest of twice
    # the budget is for starting the program, reading the game and writing the report
    deadline = None if seconds is None else start + 1.6 * seconds
    dom = {"row": dominated_strategies(game, 0, tol=tol, deadline=deadline)}
    if not game.is_symmetric:
        dom["column"] = dominated_strategies(game, 1, tol=tol, deadline=deadline)
    dominance_cut = deadline is not None and time.perf_counter() > deadline
    so = social_optimum(game, eqs, tol=tol)
    data = eqs.to_dict()
    data["game"] = {
        "name": game.name,
        "kind": gi.kind,
        "source": gi.source,
        "A": game.A.tolist(),
        "B": game.B.tolist(),
    }
    labels = {"row": game.methods, "column": game.col_methods}
    data["dominated"] = {
        who: {labels[who][i]: why for i, why in d.items()} for who, d in dom.items()
    }
    data["social_optimum"] = {
        "value": so.value,
        "cells": [[game.methods[i], game.col_methods[j]] for i, j in so.cells],
        "reached_by": list(so.reached_by),
    }
    text = [format_game(game), "", format_equilibria(eqs)]
    if eqs.exact:
        text += _exact_lines(eqs)
    for who, d in dom.items():
        for i, why in d.items():
            text.append(f"{who} strategy {labels[who][i]} is {why}")
    if dominance_cut:
        text.append("note: --max-seconds reached: domination by mixed strategies not fully tested")
        data["dominance_complete"] = False
    text.append(format_social_optimum(so, game))
    if gi.other is not None:
        neg, pay = (game, gi.other) if gi.kind == "neg-ei" else (gi.other, game)
        ag = compare_games(neg, pay, tol=tol, **budget)
        text.append(format_agreement(ag))
        data["agreement"] = {
            "agree": ag.agree,
            "same_equilibria": ag.same_equilibria,
            "same_best_responses": ag.same_best_responses,
            "only_neg_ei": [{"p": p, "q": q} for p, q in ag.only_first],
            "only_payoff": [{"p": p, "q": q} for p, q in ag.only_second],
            "best_response_differences": list(ag.best_response_differences),
        }
    if deadline is not None and time.perf_counter() > deadline:
        # the team optimum is an optimisation of its own (minutes at 200 x 200): a time
        # budget that is used up leaves it out rather than run past twice the time asked
        text.append("note: --max-seconds reached: team optimum and prices not computed")
        data["team_skipped"] = True
    else:
        team_text, team_data = _team_block(gi, eqs, tol)
        text += team_text
        data.update(team_data)
    return "\n".join(text), data


def _team_block(gi: GameInput, eqs, tol: float) -> tuple[list[str], dict]:
    """Team optimum and prices of anarchy and stability (issue 17).

    The analysed game's equilibria are measured by its own pair total (for the -EI game:
    team EI) and, for an event log or a built game file, by the other game's (for the
    -EI game: the true team payoff, key ``team_true_payoff``; for the payoff game: team
    EI, key ``team_neg_ei``).
    """
    from lctgames.cli.report import format_team
    from lctgames.team import team_analysis

    game = gi.game
    ta = team_analysis(game, eqs, tol=tol)
    text = ["", format_team(ta)]
    data = ta.to_dict()
    if gi.other is not None and gi.other.shape == game.shape:
        other = team_analysis(game, eqs, measure=gi.other, tol=tol)
        key = "team_true_payoff" if gi.kind == "neg-ei" else "team_neg_ei"
        what = "true payoff" if gi.kind == "neg-ei" else "-EI"
        text += [
            "",
            format_team(
                other,
                f"the {game.name}'s equilibria measured in team {what} "
                f"(the pair's total in the {gi.other.name})",
            ),
        ]
        data[key] = other.to_dict()
    return text, data


def _exact_lines(eqs) -> list[str]:
    """The equilibria as fractions, one line each (numbered as in the table above)."""
    from lctgames.equilibria.exact import fraction_text

    g = eqs.game
    out = ["", "exact equilibria (rational arithmetic):"]
    for k, e in enumerate(eqs):

        def mix(x, labels) -> str:
            return ", ".join(f"{labels[i]} {fraction_text(v)}" for i, v in enumerate(x) if v)

        pay = " / ".join(fraction_text(v) for v in e.payoffs_exact)
        out.append(
            f"  {k}: row ({mix(e.p_exact, g.methods)}), column ({mix(e.q_exact, g.col_methods)})"
            f", payoffs {pay}"
        )
    return out


def exact_payoffs_of(gi: GameInput) -> tuple[list, list] | None:
    """The game file's payoffs as exact numbers, or None to take the game's floats at
    their binary values (a game built from an event log).

    A JSON file is read again with its numbers kept as written (integers of any size,
    decimals as decimal fractions); a .nfg file's floats are read as the simplest fraction
    of denominator at most 10^6 with the same float (the fractions such files hold).
    """
    game = gi.game
    if gi.kind != "file":
        return None
    path = Path(gi.source)
    if path.suffix.lower() == ".json":
        data = json.loads(path.read_text(encoding="utf-8"), parse_float=Fraction)
        A = data["A"]
        B = data.get("B")
        if B is None:  # a symmetric game: the column player's payoff is A transposed
            B = [list(col) for col in zip(*A, strict=True)]
        return A, B

    def simplest(x: float) -> Fraction:
        r = Fraction(x).limit_denominator(10**6)
        return r if float(r) == x else Fraction(x)

    return (
        [[simplest(float(v)) for v in row] for row in game.A],
        [[simplest(float(v)) for v in row] for row in game.B],
    )


def _check_budget(gi: GameInput, args: argparse.Namespace) -> float:
    """Refuse up front a game whose complete enumeration would not fit the limits (one
    line: the estimate and how to raise the limit or set --max-seconds); the memory
    limit, which the engine itself also honours, is returned."""
    from lctgames.core import budget

    m, n = gi.game.shape
    what = f"{gi.source}: the equilibria of a {m} x {n} game"
    if args.max_seconds is None and args.max_vertices is None:
        what += " (set --max-seconds to stop early)"
    est = budget.equilibria(
        m, n, max_seconds=args.max_seconds, symmetric=gi.game.is_symmetric, what=what
    )
    if args.max_vertices is not None:  # bases visited bound the work as a time budget does
        vert = budget.equilibria(m, n, symmetric=gi.game.is_symmetric, what=what)
        per = vert.seconds / max(budget.equilibria_vertices(m, n), 1.0)
        est = budget.Estimate(
            what, min(est.bytes, vert.bytes), min(est.seconds, args.max_vertices * per), est.work
        )
    est.require()
    return budget.memory_limit()[0]


def run(args: argparse.Namespace) -> int:
    plan_game_plot(args)
    gi = load_game_input(args.input, args)
    max_bytes = _check_budget(gi, args)
    exact_payoffs = exact_payoffs_of(gi) if not args.exact else None
    if exact_payoffs is not None and _rounded(gi, exact_payoffs):
        print(
            f"warning: {gi.source}: payoffs beyond float64's resolution were rounded "
            "(integers over 2^53); the float result is that of the rounded game: use --exact",
            file=sys.stderr,
        )
    status = _Status(args.progress or sys.stderr.isatty())
    try:
        text, data = analyse(
            gi,
            args.tol,
            exact=args.exact,
            max_seconds=args.max_seconds,
            max_vertices=args.max_vertices,
            progress=status,
            max_bytes=max_bytes,
        )
    finally:
        status.close()
    from lctgames.cli.tree import tree_model_line

    line, data["tree_model"] = tree_model_line(gi, args.gain)  # why `lctgames tree` differs
    text += f"\n{line}" if line else ""
    if args.json:
        print_json(data)
    else:
        print(text)
    write_game_plot(args, gi, data)
    return 0


def _rounded(gi: GameInput, payoffs: tuple[list, list]) -> bool:
    """Whether some integer payoff of the file is not the float the game holds."""
    A, B = payoffs
    for exact, floats in ((A, gi.game.A), (B, gi.game.B)):
        for row, frow in zip(exact, floats, strict=True):
            for v, f in zip(row, frow, strict=True):
                if isinstance(v, int) and not isinstance(v, bool) and v != int(f):
                    return True  # int(f) is exact: a float64 holding an integer value
    return False
