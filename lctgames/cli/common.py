"""Pieces shared by the subcommands: loading a game from any input, JSON output."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from lctgames.cli import types
from lctgames.cli.outputs import EVENT_SUFFIXES
from lctgames.errors import LctInputError

if TYPE_CHECKING:  # loaded lazily: a command pays only for the modules it uses
    from lctgames.events import EventLog
    from lctgames.events.ei import CellStats
    from lctgames.games.lct import LCTGames
    from lctgames.games.matrix import MatrixGame

__all__ = [
    "as_options",
    "GameInput",
    "load_game_input",
    "load_event_log",
    "add_game_options",
    "print_json",
    "EVENT_SUFFIXES",
]

GAME_KINDS = ("neg-ei", "payoff")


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


def add_game_options(p: argparse.ArgumentParser) -> None:
    """Options that say which game to build from an event log or a built game file."""
    g = p.add_argument_group("game from events")
    g.add_argument(
        "--game",
        choices=GAME_KINDS,
        default="neg-ei",
        help="which game to analyse: the -EI game (default) or the true-payoff "
        "game K*(gain(Ip) - w*C)",
    )
    g.add_argument(
        "--weight",
        type=types.non_negative_float,
        default=None,
        metavar="W",
        help="cost weight w >= 0 in EI = (Ia + w*C)/(Ia + Ip) (default 1)",
    )
    g.add_argument(
        "--horizon",
        type=types.positive_float,
        default=None,
        metavar="T",
        help="task duration T, as a horizon column holding T in every row: it closes each "
        "robot's last passive interval and must not precede any resolution (default: the "
        "log's horizon column; needed when the log has none)",
    )
    g.add_argument(
        "--gain",
        type=types.gain,
        default=None,
        help="gain of passive time: identity, linear:K, affine:K,C, sqrt, log1p, "
        "power:E (default identity)",
    )


def load_event_log(
    path: str | Path, horizon: float | None = None, option: str = "--horizon"
) -> EventLog:
    """Read an event log; with ``horizon``, apply it to every trial as a horizon column
    would (:func:`lctgames.events.with_horizon`).

    Raises
    ------
    LctInputError
        For an unreadable or invalid log, an empty one, or a horizon before some
        conflict is resolved.
    """
    from lctgames.events import read_events, with_horizon

    log = read_events(path)
    if len(log) == 0:
        raise LctInputError(f"{path}: the event log has no rows")
    if horizon is not None:
        log = with_horizon(log, horizon, option)
    return log


def _game_from_events(path: Path, args: argparse.Namespace) -> GameInput:
    from lctgames.events.ei import cell_stats
    from lctgames.games.lct import lct_games

    log = load_event_log(path, args.horizon)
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

    for option in ("horizon", "weight", "gain"):
        if getattr(args, option, None) is not None:
            raise LctInputError(
                f"--{option} applies to event logs; {path} is a game file (its payoffs are "
                "already built)"
            )

    if path.suffix.lower() == ".nfg":
        from lctgames.gambit import read_nfg

        return GameInput(read_nfg(path), str(path), "file")
    game = load_game(path)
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
    from lctgames.core.io import require_file

    p = require_file(path)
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
