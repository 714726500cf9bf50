"""``lctgames build``: an event log to a game file with per-cell statistics."""

from __future__ import annotations

from pathlib import Path

from lctgames.cli.common import add_game_options, load_game_input
from lctgames.errors import LctInputError

HELP = "build the LCT game (-EI and true-payoff matrices) from a conflict-event log"


def register(sub) -> None:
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


def build_game_dict(gi) -> dict:
    """The game file content for a game built from events (see the README)."""
    lct, cells = gi.lct, gi.cells
    out = gi.game.to_dict()
    out["lct"] = {
        "source": gi.source,
        "game": gi.kind,
        "horizon": lct.horizon,
        "weight": lct.weight,
        "gain": lct.gain,
        "events": len(gi.log),
        "censored": int(cells.censored.sum()),
        "neg_ei_A": lct.neg_ei.A.tolist(),
        "payoff_A": lct.payoff.A.tolist(),
        "K": lct.K.tolist(),
        "statistics": cells.to_dict(),
    }
    return out


def run(args) -> int:
    from lctgames.games import game_from_dict, save_game
    from lctgames.report import format_cells, format_game

    if Path(args.events).suffix.lower() not in (".csv", ".jsonl", ".ndjson"):
        raise LctInputError(f"{args.events}: build needs an event log (.csv or .jsonl)")
    out = Path(args.out)
    if out.parent and not out.parent.exists():
        raise LctInputError(f"{args.out}: folder {out.parent} does not exist")
    gi = load_game_input(args.events, args)
    game = game_from_dict(build_game_dict(gi))
    save_game(game, out)
    print(f"{len(gi.log)} events from {gi.source}, {int(gi.cells.censored.sum())} censored")
    print(format_cells(gi.cells))
    print()
    print(format_game(gi.game))
    print(f"\nwrote {out}")
    return 0
