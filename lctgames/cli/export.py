"""``lctgames export``: write a game in Gambit's .nfg format (or a .nfg as a JSON game)."""

from __future__ import annotations

import argparse
from pathlib import Path

from lctgames.cli import COMMANDS, note
from lctgames.cli.common import add_game_options, load_game_input, print_json
from lctgames.cli.options import deprecated, spelled
from lctgames.cli.outputs import GAME_SUFFIXES, NFG_SUFFIXES, FileSpec, plan_outputs
from lctgames.errors import LctInputError
from lctgames.gambit import write_nfg
from lctgames.games.matrix import save_game

HELP = COMMANDS["export"]


class _JsonFlag(argparse.Action):
    """``--json`` prints the game as JSON (as every command's ``--json`` prints); the old
    ``--json FILE`` still writes FILE, with a deprecation note, for one release."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        if values is None:
            namespace.json = True
            return
        note("--json FILE is deprecated and goes in the next release: write --out FILE")
        namespace.out = [*(namespace.out or []), values]
        namespace.json_files = [*getattr(namespace, "json_files", []), values]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help=HELP,
        description=HELP + ". The .nfg is Gambit's strategic-game format (outcome version, "
        "strategy labels kept), readable by Gambit and pygambit.read_nfg.",
    )
    p.add_argument("input", metavar="GAME.json|GAME.nfg|EVENTS", help="a game file or an event log")
    out = p.add_argument(
        "--out",
        "-o",
        action="append",
        metavar="OUT.nfg|OUT.json",
        help="write the game here: a Gambit .nfg file or a JSON game file, by the suffix "
        "(repeat for both)",
    )
    p.add_argument(
        "--json",
        action=_JsonFlag,
        nargs="?",
        default=False,
        metavar="FILE",
        help="print the game as a JSON game file on stdout (--json FILE, which wrote FILE, "
        "is deprecated: write --out FILE)",
    )
    deprecated(p, "--nfg", out, "--nfg is deprecated and goes in the next release: write --out")
    add_game_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    outs = list(args.out or [])
    if not outs and not args.json:
        raise LctInputError("nothing to do: give --out OUT.nfg (or OUT.json), or --json")
    files: dict[str, FileSpec] = {}
    nfg = spelled(args, "out", "--out") == "--nfg"  # a message names what the user wrote
    for k, path in enumerate(outs):
        if path in getattr(args, "json_files", []):
            option = "--json"
        elif nfg and Path(path).suffix.lower() in NFG_SUFFIXES:
            option = "--nfg"
        else:
            option = "--out"
        key = option if option not in files else f"{option} ({k + 1})"
        files[key] = (path, NFG_SUFFIXES + GAME_SUFFIXES)
    plan = plan_outputs("export", inputs={"INPUT": args.input}, files=files)
    gi = load_game_input(args.input, args)
    game = gi.game
    m, n = game.shape
    for path in outs:
        if Path(path).suffix.lower() in NFG_SUFFIXES:
            write_nfg(game, path)
        else:
            save_game(game, path)
    written = plan.commit()
    if args.json:
        print_json(game.to_dict())
        return 0
    for path in written:
        print(f"wrote {path} ({m}x{n} game, {gi.kind} from {gi.source})")
    return 0
