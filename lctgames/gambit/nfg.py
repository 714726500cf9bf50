"""Gambit interoperability: .nfg and .efg files, and cross-checks with pygambit's solvers.

The writers and readers implement Gambit's documented text formats directly (no
pygambit needed):

- **.nfg** (strategic games).  :func:`write_nfg` writes the *outcome* version (it keeps
  the strategy labels, i.e. the coordination methods); :func:`read_nfg` reads both body
  forms (outcomes or a plain payoff list) after either strategy header (labels or
  counts), with Gambit's quoting and its unique versions of repeated or empty labels.
  Profiles are listed with player 1's strategy changing fastest.
- **.efg** (extensive games): :mod:`lctgames.gambit.efg` (:func:`~lctgames.gambit.efg.write_efg`,
  :func:`~lctgames.gambit.efg.read_efg`), which shares this module's tokenizer; the names can
  still be imported from here.

Malformed files raise :class:`~lctgames.errors.GameFileError` naming the file, the line
and what is wrong.

When pygambit is installed, :func:`gambit_equilibria` solves an lctgames game with
Gambit's ``enummixed``, ``lcp`` or ``logit`` and :func:`compare_with_gambit` checks
lctgames' own equilibria against them.

References
----------
Gambit documentation, "The extensive game (.efg) file format" and "The strategic game
(.nfg) file format" (payoff and outcome versions); McKelvey, McLennan & Turocy, Gambit.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.errors import GameFileError, LctInputError
from lctgames.extensive.gametree import GameTree
from lctgames.games.matrix import MatrixGame

if TYPE_CHECKING:
    import pygambit

__all__ = [
    "nfg_text",
    "write_nfg",
    "read_nfg",
    "parse_nfg",
    "unique_labels",
    "to_pygambit",
    "gambit_equilibria",
    "compare_with_gambit",
    "GambitComparison",
]


_EFG_NAMES = ("efg_text", "write_efg", "read_efg", "parse_efg")


def __getattr__(name: str):
    """The .efg functions moved to :mod:`lctgames.gambit.efg`; importing them from here still
    works (``from lctgames.gambit.nfg import read_efg``)."""
    if name in _EFG_NAMES:
        import lctgames.gambit.efg

        return getattr(lctgames.gambit.efg, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --------------------------------------------------------------------------- tokens


_TOKEN = re.compile(r'"((?:[^"\\]|\\.)*)"|([{}])|(,)|([^\s{},"]+)|(\S)', re.S)


class _Tok:
    """One token: kind ("str", "{", "}", ",", "word"), value and token index ``line``
    (turned into a line number only when an error is reported)."""

    __slots__ = ("kind", "value", "line")

    def __init__(self, kind: str, value: str, line: int):
        self.kind, self.value, self.line = kind, value, line


_KINDS = {"{": "{", "}": "}", ",": ","}


class _Tokens:
    """A token stream over Gambit text; line numbers are computed only for errors."""

    def __init__(self, text: str, source: str, gambit_escapes: bool = False):
        self.source = source
        self.text = text
        kinds: list[str] = []
        values: list[str] = []
        starts: list[int] = []
        for m in _TOKEN.finditer(text):
            s, brace, comma, word, bad = m.groups()
            if s is not None:
                kinds.append("str")
                if "\\" not in s:
                    values.append(s)
                elif gambit_escapes:
                    # Gambit's lexer: \" is a quote, every other backslash stays as it is
                    values.append(s.replace('\\"', '"'))
                else:
                    values.append(re.sub(r"\\(.)", r"\1", s, flags=re.S))
            elif word is not None:
                kinds.append("word")
                values.append(word)
            elif bad is not None:
                raise self._error_at(
                    m.start(), f"unexpected character {bad!r} (unterminated quoted label?)"
                )
            else:
                tok = brace or comma
                kinds.append(tok)
                values.append(tok)
            starts.append(m.start())
        self.kinds, self.values, self.starts = kinds, values, starts
        self.n = len(kinds)
        self.i = 0

    def _error_at(self, offset: int, what: str) -> GameFileError:
        line = self.text.count("\n", 0, offset) + 1
        return GameFileError(f"{self.source}, line {line}: {what}")

    def error(self, what: str, at: int | None = None) -> GameFileError:
        """An error at token index ``at`` (default: the current token)."""
        if at is not None:
            return self._error_at(self.starts[at], what)
        # at the end of the file, point at the last token's line
        offset = self.starts[min(self.i, self.n - 1)] if self.n else 0
        return self._error_at(offset, what)

    def peek(self) -> _Tok | None:
        i = self.i
        if i >= self.n:
            return None
        return _Tok(self.kinds[i], self.values[i], i)

    def peek_kind(self) -> str | None:
        return self.kinds[self.i] if self.i < self.n else None

    def next(self, what: str) -> _Tok:
        i = self.i
        if i >= self.n:
            raise self.error(f"unexpected end of file, expected {what}")
        self.i = i + 1
        return _Tok(self.kinds[i], self.values[i], i)

    def expect(self, kind: str, what: str) -> _Tok:
        i = self.i
        if i >= self.n:
            raise self.error(f"unexpected end of file, expected {what}")
        if self.kinds[i] != kind:
            raise self.error(f"expected {what}, got {self.values[i]!r}")
        self.i = i + 1
        return _Tok(kind, self.values[i], i)

    def string(self, what: str) -> str:
        return self.expect("str", f"{what} (a quoted label)").value

    def integer(self, what: str, minimum: int = 0) -> int:
        tok = self.expect("word", what)
        try:
            value = int(tok.value)
        except ValueError:
            raise self.error(f"expected {what} (an integer), got {tok.value!r}", tok.line) from None
        if value < minimum:
            raise self.error(f"{what} must be >= {minimum}, got {value}", tok.line)
        return value

    def number(self, what: str) -> float:
        tok = self.expect("word", what)
        return _number(tok.value, lambda msg: self.error(f"{what}: {msg}", tok.line))

    def skip_commas(self) -> None:
        while (tok := self.peek()) is not None and tok.kind == ",":
            self.i += 1

    def string_list(self, what: str) -> list[str]:
        self.expect("{", f"'{{' opening the {what}")
        out = []
        while (tok := self.peek()) is not None and tok.kind == "str":
            out.append(self.next(what).value)
        self.expect("}", f"'}}' closing the {what}")
        return out


def _number(text: str, err) -> float:
    try:
        # float() rounds decimals correctly; rationals such as 1/3 need Fraction
        value = float(Fraction(text)) if "/" in text else float(text)
    except (ValueError, ZeroDivisionError):
        raise err(f"not a number: {text!r}") from None
    if not np.isfinite(value):
        raise err(f"number out of range: {text!r}")
    return value


def _fmt(x: float) -> str:
    """Shortest decimal that reads back to the same float (Gambit accepts exponents)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def _quote(label: str) -> str:
    return '"' + str(label).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _read_text(path: str | Path) -> str:
    try:
        return Path(path).read_text()
    except OSError as exc:
        raise GameFileError(f"{path}: cannot read file: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise GameFileError(f"{path}: not a text file (cannot decode as UTF-8)") from None


def _prologue(toks: _Tokens, magic: str, version: str) -> tuple[str, list[str]]:
    head = toks.next(f"the {magic} header")
    if head.kind != "word" or head.value != magic:
        raise toks.error(
            f"not a Gambit {magic} file: expected '{magic}', got {head.value!r}", head.line
        )
    ver = toks.expect("word", "the format version")
    if ver.value != version:
        raise toks.error(
            f"unsupported {magic} version {ver.value!r} (expected {version})", ver.line
        )
    kind = toks.expect("word", "the number type 'R'")
    if kind.value not in ("R", "D"):
        raise toks.error(f"expected 'R' after the version, got {kind.value!r}", kind.line)
    title = toks.string("the game title")
    players = toks.string_list("player list")
    if not players:
        raise toks.error("the player list is empty")
    return title, players


# --------------------------------------------------------------------------- .nfg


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
            out.append(f'{{ "" {_fmt(game.A[i, j])}, {_fmt(game.B[i, j])} }}')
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
    toks = _Tokens(text, source, gambit_escapes=True)
    title, players = _prologue(toks, "NFG", "1")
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


def _nfg_outcome_body(toks: _Tokens, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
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
    return parse_nfg(_read_text(path), str(path))


# --------------------------------------------------------------------------- pygambit


def _gbt():
    try:
        import pygambit as gbt
    except ImportError:
        raise ImportError(
            "pygambit is not installed: pip install 'lctgames[gambit]' (pygambit==16.7.0)"
        ) from None
    return gbt


def to_pygambit(obj: MatrixGame | GameTree) -> pygambit.Game:
    """A :class:`pygambit.Game` for a matrix game or a tree (through the text formats)."""
    gbt = _gbt()
    if isinstance(obj, MatrixGame):
        return gbt.read_nfg(io.StringIO(nfg_text(obj)))
    from lctgames.gambit.efg import efg_text

    return gbt.read_efg(io.StringIO(efg_text(obj)))


def gambit_equilibria(
    game: MatrixGame, method: str = "enummixed", *, rational: bool = False
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Equilibria of ``game`` from pygambit (``enummixed``, ``lcp`` or ``logit``).

    Parameters
    ----------
    game : MatrixGame
    method : {"enummixed", "lcp", "logit"}
        ``enummixed``: all extreme equilibria; ``lcp``: Lemke–Howson paths (a subset);
        ``logit``: the limit of the principal branch of logit QRE (one equilibrium).
    rational : bool
        Exact rational arithmetic (enummixed, lcp).  Float payoffs are converted exactly
        through their shortest decimal representation.

    Returns
    -------
    list of (p, q)
    """
    gbt = _gbt()
    g = to_pygambit(game)
    if method == "enummixed":
        res = gbt.nash.enummixed_solve(g, rational=rational)
    elif method == "lcp":
        res = gbt.nash.lcp_solve(g, rational=rational)
    elif method == "logit":
        res = gbt.nash.logit_solve(g)
    else:
        raise ValueError(f"method must be 'enummixed', 'lcp' or 'logit', got {method!r}")
    out = []
    for eq in res.equilibria:
        p, q = ([float(eq[s]) for s in player.strategies] for player in g.players)
        out.append((np.array(p), np.array(q)))
    return out


@dataclass(frozen=True, eq=False)
class GambitComparison:
    """lctgames' equilibria against one of Gambit's solvers.

    ``missing``: Gambit equilibria lctgames did not list; ``extra``: lctgames equilibria
    Gambit did not list.  For ``enummixed`` both must be empty (the same set of extreme
    equilibria); for ``lcp`` and ``logit`` (subsets) only ``missing`` must be.
    """

    method: str
    ours: list
    theirs: list
    missing: list
    extra: list
    tol: float

    @property
    def agree(self) -> bool:
        if self.method == "enummixed":
            return not self.missing and not self.extra
        return not self.missing

    def summary(self) -> str:
        verdict = "agree" if self.agree else "DISAGREE"
        return (
            f"lctgames vs Gambit {self.method}: {verdict} (lctgames {len(self.ours)}, "
            f"Gambit {len(self.theirs)}, missing {len(self.missing)}, extra {len(self.extra)})"
        )


def compare_with_gambit(
    game: MatrixGame, method: str = "enummixed", *, tol: float = 1e-6, rational: bool = False
) -> GambitComparison:
    """Compare :func:`lctgames.equilibria.nash.nash_equilibria` with a Gambit solver.

    ``logit`` returns an approximate equilibrium; it is matched with tolerance
    ``max(tol, 1e-4)``.
    """
    from lctgames.equilibria.nash import nash_equilibria, unmatched

    ours = [(e.p, e.q) for e in nash_equilibria(game).equilibria]
    theirs = gambit_equilibria(game, method, rational=rational)
    t = max(tol, 1e-4) if method == "logit" else tol
    missing = unmatched(theirs, ours, atol=t)
    extra = unmatched(ours, theirs, atol=t)
    return GambitComparison(method, ours, theirs, missing, extra, t)
