"""``lctgames build``: an event log to a game file with per-cell statistics."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS
from lctgames.cli.common import EVENT_SUFFIXES, GameInput, add_game_options, load_game_input
from lctgames.cli.outputs import GAME_SUFFIXES, plan_outputs
from lctgames.cli.report import format_cells, format_game
from lctgames.errors import LctInputError
from lctgames.games.matrix import game_from_dict, save_game

if TYPE_CHECKING:
    from lctgames.events import EventLog
    from lctgames.events.ei import CellStats
    from lctgames.games.lct import LCTGames

HELP = COMMANDS["build"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "build",
        help=HELP,
        description=HELP + ". Writes a JSON game file whose 'A' is the "
        "chosen game (the -EI game by default) and whose 'lct' section holds both matrices, "
        "the cycle counts K and the per-cell statistics.",
    )
    p.add_argument("events", metavar="EVENTS", help="event log (.csv or .jsonl)")
    p.add_argument("--out", "-o", required=True, metavar="GAME.json", help="game file to write")
    add_game_options(p)
    p.set_defaults(func=run)


def _event_parts(gi: GameInput) -> tuple[LCTGames, CellStats, EventLog]:
    """The LCT games, cell statistics and log of a game built from events."""
    if gi.lct is None or gi.cells is None or gi.log is None:
        raise LctInputError(f"{gi.source}: build needs an event log (.csv or .jsonl)")
    return gi.lct, gi.cells, gi.log


def build_game_dict(gi: GameInput) -> dict:
    """The game file content for a game built from events (see the README)."""
    lct, cells, log = _event_parts(gi)
    out = gi.game.to_dict()
    out["lct"] = {
        "source": gi.source,
        "game": gi.kind,
        "horizon": lct.horizon,
        "weight": lct.weight,
        "gain": lct.gain,
        "events": len(log),
        "censored": int(cells.censored.sum()),
        "neg_ei_A": lct.neg_ei.A.tolist(),
        "payoff_A": lct.payoff.A.tolist(),
        "K": lct.K.tolist(),
        "statistics": cells.to_dict(),
    }
    return out


def run(args: argparse.Namespace) -> int:

    if Path(args.events).suffix.lower() not in EVENT_SUFFIXES:
        raise LctInputError(f"{args.events}: build needs an event log (.csv or .jsonl)")
    plan = plan_outputs(
        "build", inputs={"EVENTS": args.events}, files={"--out": (args.out, GAME_SUFFIXES)}
    )
    gi = load_game_input(args.events, args)
    _, cells, log = _event_parts(gi)
    game = game_from_dict(build_game_dict(gi))
    save_game(game, args.out)
    plan.commit()
    print(f"{len(log)} events from {gi.source}, {int(cells.censored.sum())} censored")
    print(format_cells(cells))
    print()
    print(format_game(gi.game))
    print(f"\nwrote {args.out}")
    return 0
