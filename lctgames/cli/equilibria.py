"""``lctgames equilibria``: all Nash equilibria of a game, with ESS and stability."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import GameInput, add_game_options, load_game_input, print_json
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
    p.add_argument("--json", action="store_true", help="print the result as JSON for scripts")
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


def analyse(gi: GameInput, tol: float = 1e-9, **budget: Any) -> tuple[str, dict]:
    """Equilibria, dominance, social optimum and agreement of a loaded game.

    ``budget`` (``max_seconds``, ``max_vertices``, ``progress``) is passed to
    :func:`lctgames.equilibria.nash.nash_equilibria`.  Returns the report for people and the
    same content as a JSON-ready dict.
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
    eqs = nash_equilibria(game, tol=tol, **budget)
    dom = {"row": dominated_strategies(game, 0, tol=tol)}
    if not game.is_symmetric:
        dom["column"] = dominated_strategies(game, 1, tol=tol)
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
    for who, d in dom.items():
        for i, why in d.items():
            text.append(f"{who} strategy {labels[who][i]} is {why}")
    text.append(format_social_optimum(so, game))
    if gi.other is not None:
        neg, pay = (game, gi.other) if gi.kind == "neg-ei" else (gi.other, game)
        ag = compare_games(neg, pay, tol=tol)
        text.append(format_agreement(ag))
        data["agreement"] = {
            "agree": ag.agree,
            "same_equilibria": ag.same_equilibria,
            "same_best_responses": ag.same_best_responses,
            "only_neg_ei": [{"p": p, "q": q} for p, q in ag.only_first],
            "only_payoff": [{"p": p, "q": q} for p, q in ag.only_second],
            "best_response_differences": list(ag.best_response_differences),
        }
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


def run(args: argparse.Namespace) -> int:
    gi = load_game_input(args.input, args)
    status = _Status(args.progress or sys.stderr.isatty())
    try:
        text, data = analyse(
            gi,
            args.tol,
            max_seconds=args.max_seconds,
            max_vertices=args.max_vertices,
            progress=status,
        )
    finally:
        status.close()
    if args.json:
        print_json(data)
    else:
        print(text)
    return 0
