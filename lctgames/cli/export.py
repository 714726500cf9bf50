"""``lctgames export``: write a game in Gambit's .nfg format (or a .nfg as a JSON game)."""

from __future__ import annotations

import argparse

from lctgames.cli import COMMANDS
from lctgames.cli.common import add_game_options, load_game_input
from lctgames.cli.outputs import GAME_SUFFIXES, NFG_SUFFIXES, plan_outputs
from lctgames.errors import LctInputError
from lctgames.gambit import write_nfg
from lctgames.games.matrix import save_game

HELP = COMMANDS["export"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help=HELP,
        description=HELP + ". The .nfg is Gambit's strategic-game format (outcome version, "
        "strategy labels kept), readable by Gambit and pygambit.read_nfg.",
    )
    p.add_argument("input", metavar="GAME.json|GAME.nfg|EVENTS", help="a game file or an event log")
    p.add_argument("--nfg", metavar="OUT.nfg", default=None, help="write a Gambit .nfg file")
    p.add_argument("--json", metavar="OUT.json", default=None, help="write a JSON game file")
    add_game_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:

    if not args.nfg and not args.json:
        raise LctInputError("nothing to do: give --nfg OUT.nfg and/or --json OUT.json")
    plan = plan_outputs(
        "export",
        inputs={"INPUT": args.input},
        files={"--nfg": (args.nfg, NFG_SUFFIXES), "--json": (args.json, GAME_SUFFIXES)},
    )
    gi = load_game_input(args.input, args)
    game = gi.game
    m, n = game.shape
    if args.nfg:
        write_nfg(game, args.nfg)
    if args.json:
        save_game(game, args.json)
    for path in plan.commit():
        print(f"wrote {path} ({m}x{n} game, {gi.kind} from {gi.source})")
    return 0
