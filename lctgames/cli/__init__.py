"""The ``lctgames`` command line.

Each subcommand lives in its own module of this package with a ``register(subparsers)``
function that adds its parser and sets ``func`` (called with the parsed arguments,
returning an exit status).  A user's mistake (:class:`lctgames.errors.LctInputError`,
a missing file, a bad option value) prints one line and exits with status 2, never a
traceback or a usage block; ``--help`` stays complete.

Outputs: a command plans its output files at its start
(:func:`lctgames.cli.outputs.plan_outputs`); :func:`main` commits the active plan when the
command returns 0 and discards it otherwise, so a failed command leaves no output behind.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from typing import NoReturn

from lctgames.errors import LctInputError

# Subcommands, in the order ``--help`` lists them, with their one-line help (the module of
# each is the name with "-" as "_"; it uses this line as its parser's ``help``).
COMMANDS: dict[str, str] = {
    "demo": "built-in data -> EI -> the -EI game -> equilibria, with a short report",
    "detect": (
        "detect the conflicts in robot trajectories (a pose table or a ROS 2 bag) as an event log"
    ),
    "build": "build the LCT game (-EI and true-payoff matrices) from a conflict-event log",
    "equilibria": (
        "all Nash equilibria of a game (JSON, .nfg) or of the game built from an event log"
    ),
    "tree": "build the LCT extensive-form game tree and check the Assumption-1 reduction",
    "export": (
        "export a game (JSON, .nfg or built from an event log) as a Gambit .nfg or JSON game file"
    ),
    "check": (
        "simulate a population of learners under random anonymous matching and judge convergence"
    ),
    "landscape": (
        "a world's payoffs at every population mix, its population game and where its learners land"
    ),
    "map": (
        "a grid over learner parameters: where the population lands, against the NE and "
        "the predicted rest point"
    ),
    "forage": "simulate TeamBots-style multi-robot foraging and write the conflict-event log",
    "maze": (
        "simulate agents walking between goals in a corridor maze (SSL / MSL1 / MSL2 EI learning)"
    ),
    "paths": "simulate agents choosing between paths with crowding delays, learning by EI",
    "patrol": (
        "simulate Q-learning patrollers eating the dots of a grid world (Hernández et al."
        " 2012), EI at conflicts"
    ),
    "multiforage": "train robot teams to multi-forage with local, global, shaped or EI rewards",
    "sweep": "run a parameter sweep (grid of task runs) from a JSON/TOML config, resumably",
    "fit-density": "fit the density-performance law a*N^b*exp(c*N) (+d) to results, per selector",
    "figures": "regenerate the paper figures (vector PDF and PNG) into a folder",
}

_ARGUMENT = re.compile(r"^argument (?P<name>[^:]+?): (?P<msg>.*)$", re.DOTALL)
_BUILTIN_TYPES = {"float": "a number", "int": "an integer"}
_INVALID = re.compile(r"^invalid (?P<type>\w+) value: (?P<value>.*)$", re.DOTALL)


def one_line_error(message: str) -> str:
    """argparse's message in the CLI's format: ``--opt: expected <what>, got '<text>'``.

    ``argument --out/-o: ...`` names the option by its first spelling; the messages of
    the builtin ``int``/``float`` types are rephrased the same way as those of
    :mod:`lctgames.cli.types` (``invalid choice: ... (choose from ...)`` is kept).
    """
    m = _ARGUMENT.match(message)
    if m is None:
        return " ".join(message.split())
    name = m.group("name").split("/")[0]
    msg = m.group("msg")
    inv = _INVALID.match(msg)
    if inv is not None and inv.group("type") in _BUILTIN_TYPES:
        msg = f"expected {_BUILTIN_TYPES[inv.group('type')]}, got {inv.group('value')}"
    return " ".join(f"{name}: {msg}".split())


class Parser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are one line (``prog: error: ...``)
    and exit with status 2; every subparser is one too (argparse makes subparsers of the
    parent's class)."""

    def error(self, message: str) -> NoReturn:  # noqa: D102 - argparse's hook
        self.exit(2, f"{self.prog}: error: {one_line_error(message)}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser.

    With ``command=None`` every subcommand is registered in full (its module imported); with
    a command name only that one is, and the others are listed by their one-line help, so
    that ``lctgames --help`` and ``lctgames COMMAND`` import no other command's module (and
    no simulator behind it).
    """
    from lctgames import __version__

    parser = Parser(
        prog="lctgames",
        description="Game-theoretic analysis of multi-robot coordination with the "
        "Effectiveness Index (EI).",
    )
    parser.add_argument("--version", action="version", version=f"lctgames {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, help_line in COMMANDS.items():
        if command is None or name == command:
            importlib.import_module(f"lctgames.cli.{name.replace('-', '_')}").register(sub)
        else:
            sub.add_parser(name, help=help_line, add_help=False)
    parser.set_defaults(_subparsers=sub.choices)
    return parser


def command_of(argv: list[str]) -> str:
    """The subcommand an argument list runs: its first word that is not an option ('' if
    there is none, as in ``lctgames --help``)."""
    return next((a for a in argv if not a.startswith("-")), "")


def _parse(parser: argparse.ArgumentParser, argv):
    args, extra = parser.parse_known_args(argv)
    if extra:
        # Report unknown arguments under the subcommand's name ("lctgames build: ...").
        owner = getattr(args, "_subparsers", {}).get(getattr(args, "command", None), parser)
        owner.error(f"unrecognized arguments: {' '.join(extra)}")
    return args


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``lctgames`` console script; returns the exit status."""
    from lctgames.cli.outputs import active_plan, finish_active

    parser = build_parser(command_of(sys.argv[1:] if argv is None else argv))
    args = _parse(parser, argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        code = int(args.func(args) or 0)
        finish_active(code == 0)  # commit the command's outputs (or drop them)
        return code
    except (LctInputError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        msg = str(exc)
        if isinstance(exc, OSError) and exc.filename is not None:
            msg = f"{exc.filename}: {exc.strerror}"
        print(f"lctgames {args.command}: error: {' '.join(msg.split())}", file=sys.stderr)
        return 2
    except (MemoryError, OverflowError, FloatingPointError) as exc:
        # a size or a number beyond what the budgets and the magnitude bound foresaw: still
        # one line (the budgets of lctgames.core.budget stop the runs they can estimate)
        what = (
            "out of memory"
            if isinstance(exc, MemoryError)
            else "a number too large for double precision"
        )
        detail = f" ({' '.join(str(exc).split())})" if str(exc) else ""
        print(
            f"lctgames {args.command}: error: {what}{detail}; make the input or the run smaller",
            file=sys.stderr,
        )
        return 2
    except BrokenPipeError:
        # The reader went away (``lctgames ... | head``): stop quietly, but say by the
        # status when planned outputs were dropped because the command did not finish.
        dropped = active_plan() is not None
        sys.stderr.close()
        return 1 if dropped else 0
    except KeyboardInterrupt:
        print(f"lctgames {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        finish_active(False)  # no-op after a commit; removes temporary files otherwise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
