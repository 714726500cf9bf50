"""Pieces shared by the subcommands: loading a game from any input (an event log through
:func:`load_event_log`, with its options from :func:`add_log_options`), JSON output."""

from __future__ import annotations

import argparse
import json
import os
import stat
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from lctgames.cli import gone_cwd_message, types
from lctgames.cli.options import LOG_WEIGHT_HELP
from lctgames.cli.outputs import EVENT_SUFFIXES
from lctgames.errors import LctInputError

if TYPE_CHECKING:  # loaded lazily: a command pays only for the modules it uses
    from lctgames.events import EventLog
    from lctgames.events.ei import CellStats
    from lctgames.games.lct import LCTGames
    from lctgames.games.matrix import MatrixGame

__all__ = [
    "as_options",
    "input_file",
    "read_text_input",
    "shown_path",
    "GameInput",
    "load_game_input",
    "load_event_log",
    "add_log_options",
    "add_game_options",
    "print_json",
    "EVENT_SUFFIXES",
]

GAME_KINDS = ("neg-ei", "payoff")
#: Values of ``--on-inconsistent`` (:data:`lctgames.events.checks.INCONSISTENT_POLICIES`;
#: spelled here so that a command's --help needs no import of the events package).
ON_INCONSISTENT = ("error", "drop", "own", "opponent")
_POLICY_PARAM = "on_inconsistent=drop|own|opponent"

#: Paths longer than this are shortened in messages (a path too long for the OS is
#: thousands of characters).
SHOWN_PATH = 160


def shown_path(path: str | os.PathLike[str]) -> str:
    """A path as a message shows it: as given, or its start and end when it is long.

    >>> shown_path("data/" * 1000 + "x.csv")[-30:]
    'a/data/x.csv (5005 characters)'
    """
    text = os.fsdecode(path)
    if len(text) <= SHOWN_PATH:
        return text
    return f"{text[:60]}...{text[-33:]} ({len(text)} characters)"


def input_file(path: str | os.PathLike[str], what: str = "file", option: str = "") -> Path:
    """``path`` as a :class:`~pathlib.Path` if it names a regular file this process may
    read: checked before a reader opens it, so that a FIFO is never read (it would wait
    for a writer), and every failure is one line naming the option and the path.

    Raises
    ------
    LctInputError
        No such file, a directory, a FIFO, device or socket, no permission, or a path
        the system refuses (too long, a loop of symbolic links, ...).
    """
    where = f"{option} {shown_path(path)}" if option else shown_path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        try:
            os.getcwd()
        except FileNotFoundError:
            raise LctInputError(gone_cwd_message()) from None
        raise LctInputError(f"{where}: no such file") from None
    except OSError as exc:
        raise LctInputError(f"{where}: cannot read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise LctInputError(f"{where}: is a directory, expected a {what}")
    if not stat.S_ISREG(st.st_mode):
        kind = "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "a device or socket"
        raise LctInputError(f"{where}: is {kind}, expected a {what}")
    if not os.access(path, os.R_OK):
        raise LctInputError(f"{where}: cannot read: permission denied")
    return Path(path)


@contextmanager
def as_options(names: dict[str, str]) -> Iterator[None]:
    """Errors of the library, re-worded in the command's terms: a message that starts with
    a parameter's name (``"n_agents must be in 1..50, got 80"``) starts with the option's
    instead (``"--agents must be in 1..50, got 80"``).

    The library checks the value (one rule, one place); the command only says which of
    its options the parameter came from.

    >>> from lctgames.errors import LctInputError
    >>> try:
    ...     with as_options({"n_agents": "--agents"}):
    ...         raise LctInputError("n_agents must be in 1..50, got 80")
    ... except LctInputError as exc:
    ...     print(exc)
    --agents must be in 1..50, got 80
    """
    try:
        yield
    except LctInputError as exc:
        msg = str(exc)
        for param in sorted(names, key=len, reverse=True):  # "leak of" before "leak"
            if msg.startswith(param + " ") or msg.startswith(param + ":"):
                raise LctInputError(names[param] + msg[len(param) :]) from None
        raise


@dataclass
class GameInput:
    """A game read from a user's file, with what it was built from.

    ``lct`` (an :class:`lctgames.games.lct.LCTGames`) and ``cells`` are set when the input was an
    event log; ``other`` is the alternative game (payoff game for −EI and vice versa) when
    the input holds both.
    """

    game: MatrixGame
    source: str
    kind: str
    other: MatrixGame | None = None
    cells: CellStats | None = None
    lct: LCTGames | None = None
    log: EventLog | None = None


def add_log_options(g) -> None:
    """The options of reading an event log (every command that reads one adds them, to
    the group of its event-log options)."""
    g.add_argument(
        "--on-inconsistent",
        choices=ON_INCONSISTENT,
        default="error",
        help="rows whose opponent_method contradicts the opponent's own row of the same "
        "conflict (robots joining conflicts asynchronously: one robot's conflict overlaps "
        "two of the other's): 'error' refuses the log (default); 'drop' forgets those "
        "claims (the rows keep their own method, times and cost but join no joint cell); "
        "'own' keeps each row as its robot logged it; 'opponent' takes the method of the "
        "opponent's row that overlaps the row longest. The rows found are counted on stderr",
    )


def read_text_input(path: str | os.PathLike[str], what: str, option: str = "") -> str:
    """The content of a text input (a map), read as UTF-8 whatever the locale; a failure
    is one line naming the option and the file (:func:`input_file`)."""
    p = input_file(path, what, option)
    where = f"{option} {shown_path(path)}" if option else shown_path(path)
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise LctInputError(f"{where}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise LctInputError(f"{where}: cannot read: {exc.strerror or exc}") from None


def add_game_options(p: argparse.ArgumentParser) -> None:
    """Options that say which game to build from an event log or a built game file."""
    g = p.add_argument_group("game from events")
    add_log_options(g)
    g.add_argument(
        "--game",
        choices=GAME_KINDS,
        default="neg-ei",
        help="which game to analyse: the -EI game (default) or the true-payoff "
        "game K*(gain(Ip) - w*C)",
    )
    g.add_argument("--weight", type=types.weight, default=None, metavar="W", help=LOG_WEIGHT_HELP)
    g.add_argument(
        "--horizon",
        type=types.positive_float,
        default=None,
        metavar="T",
        help="task duration T, in the log's time unit, as a horizon column holding T in every "
        "row: it closes each robot's last passive interval and must not precede any "
        "resolution (default: the log's horizon column; needed when the log has none)",
    )
    g.add_argument(
        "--gain",
        type=types.gain,
        default=None,
        help="gain of passive time: identity, linear:K, affine:K,C, sqrt, log1p, "
        "power:E (default identity)",
    )


def load_event_log(
    path: str | Path,
    horizon: float | None = None,
    option: str = "--horizon",
    on_inconsistent: str = "error",
) -> EventLog:
    """Read an event log; with ``horizon``, apply it to every trial as a horizon column
    would (:func:`lctgames.events.with_horizon`).

    ``on_inconsistent`` is ``--on-inconsistent`` (:func:`add_log_options`); the rows it
    let through are counted in one note on stderr.

    Raises
    ------
    LctInputError
        For an unreadable or invalid log (its message naming ``--on-inconsistent`` when
        rows contradict each other), an empty one, or a horizon before some conflict is
        resolved.
    """
    from lctgames.errors import EventDataError
    from lctgames.events import read_events, with_horizon

    try:
        log = read_events(path, on_inconsistent)
    except EventDataError as exc:
        msg = str(exc)
        if _POLICY_PARAM not in msg:
            raise
        raise LctInputError(
            msg.replace(_POLICY_PARAM, "--on-inconsistent drop|own|opponent")
        ) from None
    if log.inconsistent is not None:
        print(f"note: {path}: {log.inconsistent.describe('--on-inconsistent')}", file=sys.stderr)
    if len(log) == 0:
        raise LctInputError(f"{path}: the event log has no rows")
    if horizon is not None:
        log = with_horizon(log, horizon, option)
    return log


def _game_from_events(path: Path, args: argparse.Namespace) -> GameInput:
    from lctgames.events.ei import cell_stats
    from lctgames.games.lct import lct_games

    log = load_event_log(path, args.horizon, on_inconsistent=args.on_inconsistent)
    if not log.has("horizon"):  # the column is optional; a game needs T (K = T / cycle)
        raise LctInputError(
            f"{path}: the log has no 'horizon' column: pass the task duration with "
            "--horizon T (it closes each robot's last passive interval and gives K = T / cycle)"
        )
    weight = 1.0 if args.weight is None else args.weight
    cells = cell_stats(log, weight=weight)
    games = lct_games(cells, gain="identity" if args.gain is None else args.gain)
    main, other = (
        (games.neg_ei, games.payoff) if args.game == "neg-ei" else (games.payoff, games.neg_ei)
    )
    return GameInput(main, str(path), args.game, other, cells, games, log)


def _game_from_file(path: Path, args: argparse.Namespace) -> GameInput:
    from lctgames.games.matrix import MatrixGame, load_game

    if getattr(args, "on_inconsistent", "error") != "error":
        raise LctInputError(f"--on-inconsistent applies to event logs; {path} is a game file")
    for option in ("horizon", "weight", "gain"):
        if getattr(args, option, None) is not None:
            raise LctInputError(
                f"--{option} applies to event logs; {path} is a game file (its payoffs are "
                "already built)"
            )

    if path.suffix.lower() == ".nfg":
        from lctgames.gambit import read_nfg

        return GameInput(read_nfg(path), str(path), "file")
    try:
        game = load_game(path)
    except RecursionError:  # JSON nested beyond the parser's stack
        raise LctInputError(f"{path}: JSON nested too deeply to be a game file") from None
    lct = game.meta.get("lct")
    kind = getattr(args, "game", "neg-ei")
    if isinstance(lct, dict) and "payoff_A" in lct and "neg_ei_A" in lct:
        pay = MatrixGame.symmetric(lct["payoff_A"], game.methods, "LCT payoff game")
        neg = MatrixGame.symmetric(lct["neg_ei_A"], game.methods, "-EI game")
        main, other = (neg, pay) if kind == "neg-ei" else (pay, neg)
        return GameInput(main, str(path), kind, other)
    if kind == "payoff":
        raise LctInputError(
            f"{path}: --game payoff needs a game built from events "
            "(lctgames build), this file holds one game only"
        )
    return GameInput(game, str(path), "file")


def load_game_input(path: str, args: argparse.Namespace) -> GameInput:
    """Read a game from a JSON game file, a Gambit .nfg file or an event log (by suffix).

    Raises
    ------
    LctInputError
        For a file that does not exist, has an unknown type or holds bad data.
    """
    p = input_file(path)
    suffix = p.suffix.lower()
    if suffix in EVENT_SUFFIXES:
        return _game_from_events(p, args)
    if suffix in (".json", ".nfg"):
        return _game_from_file(p, args)
    raise LctInputError(
        f"{path}: unknown input type {suffix!r}: expected a game (.json, .nfg) or an event "
        f"log ({', '.join(EVENT_SUFFIXES)})"
    )


def print_json(data: object) -> None:
    """Print ``data`` as JSON on stdout (NaN and infinities become null)."""
    from lctgames.core.io import json_ready

    json.dump(json_ready(data), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
