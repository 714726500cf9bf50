"""``lctgames export``: write a game in Gambit's .nfg format (or a .nfg as a JSON game)."""

from __future__ import annotations

from pathlib import Path

from lctgames.cli.common import add_game_options, load_game_input
from lctgames.errors import LctInputError

HELP = "export a game (JSON, .nfg or built from an event log) as a Gambit .nfg or JSON game file"


def register(sub) -> None:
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


def _check_out(path: str) -> None:
    out = Path(path)
    if out.parent and not out.parent.exists():
        raise LctInputError(f"{path}: folder {out.parent} does not exist")
    if out.is_dir():
        raise LctInputError(f"{path}: is a directory")


def run(args) -> int:
    from lctgames.games import save_game
    from lctgames.interop import write_nfg

    if not args.nfg and not args.json:
        raise LctInputError("nothing to do: give --nfg OUT.nfg and/or --json OUT.json")
    for out in filter(None, (args.nfg, args.json)):
        _check_out(out)
    gi = load_game_input(args.input, args)
    game = gi.game
    m, n = game.shape
    if args.nfg:
        write_nfg(game, args.nfg)
        print(f"wrote {args.nfg} ({m}x{n} game, {gi.kind} from {gi.source})")
    if args.json:
        save_game(game, args.json)
        print(f"wrote {args.json} ({m}x{n} game, {gi.kind} from {gi.source})")
    return 0
