"""Gambit .nfg files (strategic games): a two-player :class:`MatrixGame` to text and back.

:func:`write_nfg` writes the *outcome* version (it keeps the strategy labels, i.e. the
coordination methods); :func:`read_nfg` reads both body forms (outcomes or a plain payoff
list) after either strategy header (labels or counts), with Gambit's quoting and its
unique versions of repeated or empty labels (:func:`unique_labels`).  Profiles are listed
with player 1's strategy changing fastest.  The writers and readers implement Gambit's
documented text format directly (no pygambit needed); the tokenizer and the header shared
with .efg files are in :mod:`lctgames.gambit.text`.

Malformed files raise :class:`~lctgames.errors.GameFileError` naming the file, the line
and what is wrong.

References
----------
Gambit documentation, "The strategic game (.nfg) file format" (payoff and outcome
versions); McKelvey, McLennan & Turocy, Gambit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.errors import GameFileError, LctInputError
from lctgames.gambit.text import Tokens, format_number, read_prologue, read_text
from lctgames.games.matrix import MatrixGame

__all__ = ["nfg_text", "write_nfg", "read_nfg", "parse_nfg", "unique_labels"]


def _nfg_quote(label: str, what: str) -> str:
    """A quoted label as Gambit writes it: only ``"`` is escaped (as ``\\"``)."""
    label = str(label)
    if label.endswith("\\"):
        raise LctInputError(
            f"{what} {label!r} ends with a backslash, which the .nfg format cannot quote"
        )
    return '"' + label.replace('"', '\\"') + '"'


def nfg_text(game: MatrixGame, title: str | None = None) -> str:
    """The .nfg (outcome version) text of a two-player matrix game.

    Strategy labels are written as the game holds them; a game read from an .nfg file
    with repeated or empty labels holds Gambit's unique versions (see :func:`parse_nfg`).

    Raises
    ------
    LctInputError
        If a label cannot be quoted in the format (it ends with a backslash).
    """
    m, n = game.shape
    title = game.name if title is None else title
    rows = " ".join(_nfg_quote(x, "strategy label") for x in game.methods)
    cols = " ".join(_nfg_quote(x, "strategy label") for x in game.col_methods)
    out = [
        f'NFG 1 R {_nfg_quote(title, "title")} {{ "Player 1" "Player 2" }}',
        "",
        f"{{ {{ {rows} }}",
        f"{{ {cols} }}",
        "}",
        '""',
        "",
        "{",
    ]
    for j in range(n):
        for i in range(m):
            out.append(f'{{ "" {format_number(game.A[i, j])}, {format_number(game.B[i, j])} }}')
    out.append("}")
    out.append(" ".join(str(k + 1) for k in range(m * n)))
    return "\n".join(out) + "\n"


def write_nfg(game: MatrixGame, path: str | Path, title: str | None = None) -> None:
    """Write ``game`` as a Gambit .nfg file (outcome version, labels kept), atomically."""
    atomic_write_text(path, nfg_text(game, title))


def unique_labels(labels: list[str]) -> list[str]:
    """Gambit's unique, nonempty versions of a player's strategy labels.

    A label that occurs once and is not empty is kept; every other occurrence becomes
    ``label_k`` with the next ``k`` (from 1) not already used, so ``["a", "a", ""]``
    becomes ``["a_1", "a_2", "_1"]``, as Gambit's reader does (and pygambit 16.7).
    """
    counts: dict[str, int] = {}
    for x in labels:
        counts[x] = counts.get(x, 0) + 1
    used = set(labels)
    visited: dict[str, int] = {}
    out = []
    for x in labels:
        if counts[x] == 1 and x != "":
            out.append(x)
            continue
        while True:
            visited[x] = visited.get(x, 0) + 1
            candidate = f"{x}_{visited[x]}"
            if candidate not in used:
                break
        used.add(candidate)
        out.append(candidate)
    return out


def parse_nfg(text: str, source: str = "<nfg>") -> MatrixGame:
    """Parse .nfg text into a :class:`MatrixGame`.

    Accepts what Gambit's reader accepts for two players: the strategies given as label
    lists or as counts, followed by either body form (Gambit documentation, "The
    strategic game (.nfg) file format"):

    - the *payoff version*: the payoffs of every profile, player 1's strategy changing
      fastest (what Gambit writes for a game whose profiles have no named outcomes);
    - the *outcome version*: a list of outcomes ``{ "label" p1, p2 }`` and then one
      outcome index per profile (0: no outcome, payoffs 0).

    An optional quoted comment may follow the strategies.  Labels are quoted; as in
    Gambit, ``\\"`` inside a label is a quote and other backslashes are kept.  Repeated
    or empty strategy labels are made unique as Gambit does (:func:`unique_labels`);
    the file's own labels are kept in ``meta["nfg_strategy_labels"]`` for display.

    Raises
    ------
    GameFileError
        On malformed text (naming ``source`` and the line) or a game with other than
        two players.
    """
    toks = Tokens(text, source, gambit_escapes=True)
    title, players = read_prologue(toks, "NFG", "1")
    if len(players) != 2:
        raise toks.error(
            f"lctgames reads two-player games only; this file has {len(players)} players"
        )
    toks.expect("{", "'{' opening the strategy counts or the strategy lists")
    nxt = toks.peek()
    labels: list[list[str]] | None  # None: the file gives strategy counts only
    if nxt is not None and nxt.kind == "{":
        labels = [toks.string_list(f"strategy list of player {p + 1}") for p in range(2)]
        toks.expect("}", "'}' closing the strategy lists")
        counts = [len(x) for x in labels]
        if min(counts) == 0:
            raise toks.error("a player has no strategies")
    else:
        counts = []
        while (tok := toks.peek()) is not None and tok.kind == "word":
            counts.append(toks.integer("number of strategies", minimum=1))
        toks.expect("}", "'}' closing the strategy counts")
        if len(counts) != 2:
            raise toks.error(f"expected 2 strategy counts (one per player), got {len(counts)}")
        labels = None
    if (tok := toks.peek()) is not None and tok.kind == "str":
        toks.next("comment")
    m, n = counts
    tok = toks.peek()
    if tok is None:
        raise toks.error("unexpected end of file, expected the outcomes or the payoffs")
    if tok.kind == "{":
        A, B = _nfg_outcome_body(toks, m, n)
    elif tok.kind == "word":
        vals = []
        for k in range(2 * m * n):
            toks.skip_commas()
            vals.append(toks.number(f"payoff {k + 1} of {2 * m * n}"))
        v = np.array(vals).reshape(n, m, 2)  # [column, row, player]: player 1 varies fastest
        A, B = v[:, :, 0].T, v[:, :, 1].T
    else:
        raise toks.error(f"expected '{{' opening the outcome list or a payoff, got {tok.value!r}")
    toks.skip_commas()
    if (tok := toks.peek()) is not None:
        raise toks.error(f"unexpected {tok.value!r} after the last profile", tok.line)
    meta: dict = {"source": source}
    rows = cols = None
    if labels is not None:
        unique = [unique_labels(x) for x in labels]
        if unique != labels:
            meta["nfg_strategy_labels"] = {"row": labels[0], "column": labels[1]}
        rows, cols = unique
    try:
        return MatrixGame(A, B, rows, cols, title, meta)
    except ValueError as exc:
        raise GameFileError(f"{source}: {exc}") from None


def _nfg_outcome_body(toks: Tokens, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The outcome list and the outcome index of every profile."""
    toks.expect("{", "'{' opening the outcome list")
    outcomes: list[list[float]] = []
    while (tok := toks.peek()) is not None and tok.kind == "{":
        toks.next("outcome")
        toks.string("outcome label")
        pay = []
        for p in range(2):
            toks.skip_commas()
            pay.append(toks.number(f"payoff of player {p + 1} in outcome {len(outcomes) + 1}"))
        toks.skip_commas()
        toks.expect("}", f"'}}' closing outcome {len(outcomes) + 1} (two payoffs expected)")
        outcomes.append(pay)
    toks.expect("}", "'}' closing the outcome list")
    A = np.zeros((m, n))
    B = np.zeros((m, n))
    for k in range(m * n):
        at = toks.i  # the index token
        idx = toks.integer(f"outcome index of profile {k + 1} of {m * n}")
        if idx > len(outcomes):
            raise toks.error(f"outcome index {idx} but only {len(outcomes)} outcomes defined", at)
        if idx:
            A[k % m, k // m], B[k % m, k // m] = outcomes[idx - 1]
    return A, B


def read_nfg(path: str | Path) -> MatrixGame:
    """Read a Gambit .nfg file (payoff or outcome version) as a :class:`MatrixGame`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    MatrixGame
        Strategy labels from the file (made unique as Gambit does) or ``s0, s1, ...``
        when the file gives counts only; the title becomes :attr:`MatrixGame.name`.

    Raises
    ------
    GameFileError
        Unreadable or malformed file (file, line, what), or not a two-player game.
    """
    return parse_nfg(read_text(path), str(path))
