"""Gambit interoperability: .nfg and .efg files, and cross-checks with pygambit's solvers.

The writers and readers implement Gambit's documented text formats directly (no
pygambit needed):

- **.nfg** (strategic games).  :func:`write_nfg` writes the *outcome* version (it keeps
  the strategy labels, i.e. the coordination methods); :func:`read_nfg` reads both the
  outcome and the *payoff* version.  Profiles are listed with player 1's strategy
  changing fastest.
- **.efg** (extensive games).  :func:`write_efg` writes a :class:`~lctgames.extensive.GameTree`
  (for example an LCT tree) as version-2 EFG: nodes in prefix (depth-first) order, one
  line each, ``p`` decision nodes with the player, the per-player information-set number
  and the action labels, ``t`` terminal nodes with one outcome each carrying the final
  payoffs.  :func:`read_efg` reads any two-or-more-player EFG file (chance nodes and
  outcomes at non-terminal nodes included, whose payoffs add up along a play) into a
  :class:`~lctgames.extensive.GameTree` in breadth-first order.  Writing an LCT tree and
  reading it back gives the same arrays.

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

import numpy as np

from lctgames.errors import GameFileError
from lctgames.extensive import GameTree, LctTree
from lctgames.games import MatrixGame
from lctgames.io import atomic_write_text

__all__ = [
    "nfg_text",
    "write_nfg",
    "read_nfg",
    "parse_nfg",
    "efg_text",
    "write_efg",
    "read_efg",
    "parse_efg",
    "have_pygambit",
    "to_pygambit",
    "gambit_equilibria",
    "compare_with_gambit",
    "GambitComparison",
]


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

    def __init__(self, text: str, source: str):
        self.source = source
        self.text = text
        kinds, values, starts = [], [], []
        for m in _TOKEN.finditer(text):
            s, brace, comma, word, bad = m.groups()
            if s is not None:
                kinds.append("str")
                values.append(re.sub(r"\\(.)", r"\1", s, flags=re.S) if "\\" in s else s)
            elif word is not None:
                kinds.append("word")
                values.append(word)
            elif bad is not None:
                self.i = None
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


def nfg_text(game: MatrixGame, title: str | None = None) -> str:
    """The .nfg (outcome version) text of a two-player matrix game."""
    m, n = game.shape
    title = game.name if title is None else title
    rows = " ".join(_quote(s) for s in game.methods)
    cols = " ".join(_quote(s) for s in game.col_methods)
    out = [
        f'NFG 1 R {_quote(title)} {{ "Player 1" "Player 2" }}',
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


def parse_nfg(text: str, source: str = "<nfg>") -> MatrixGame:
    """Parse .nfg text (payoff or outcome version) into a :class:`MatrixGame`.

    Raises
    ------
    GameFileError
        On malformed text (naming ``source`` and the line) or a game with other than
        two players.
    """
    toks = _Tokens(text, source)
    title, players = _prologue(toks, "NFG", "1")
    if len(players) != 2:
        raise toks.error(
            f"lctgames reads two-player games only; this file has {len(players)} players"
        )
    toks.expect("{", "'{' opening the strategy counts or the strategy lists")
    nxt = toks.peek()
    if nxt is not None and nxt.kind == "{":
        labels = [toks.string_list(f"strategy list of player {p + 1}") for p in range(2)]
        toks.expect("}", "'}' closing the strategy lists")
        counts = [len(x) for x in labels]
        if min(counts) == 0:
            raise toks.error("a player has no strategies")
        if (tok := toks.peek()) is not None and tok.kind == "str":
            toks.next("comment")
        m, n = counts
        toks.expect("{", "'{' opening the outcome list")
        outcomes = []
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
            tok = toks.peek()
            idx = toks.integer(f"outcome index of profile {k + 1} of {m * n}")
            if idx > len(outcomes):
                raise toks.error(
                    f"outcome index {idx} but only {len(outcomes)} outcomes defined", tok.line
                )
            if idx:
                A[k % m, k // m], B[k % m, k // m] = outcomes[idx - 1]
    else:
        counts = []
        while (tok := toks.peek()) is not None and tok.kind == "word":
            counts.append(toks.integer("number of strategies", minimum=1))
        toks.expect("}", "'}' closing the strategy counts")
        if len(counts) != 2:
            raise toks.error(f"expected 2 strategy counts (one per player), got {len(counts)}")
        if (tok := toks.peek()) is not None and tok.kind == "str":
            toks.next("comment")
        m, n = counts
        labels = [None, None]
        vals = []
        for k in range(2 * m * n):
            toks.skip_commas()
            vals.append(toks.number(f"payoff {k + 1} of {2 * m * n}"))
        v = np.array(vals).reshape(n, m, 2)  # [column, row, player]: player 1 varies fastest
        A, B = v[:, :, 0].T, v[:, :, 1].T
    toks.skip_commas()
    if (tok := toks.peek()) is not None:
        raise toks.error(f"unexpected {tok.value!r} after the last profile", tok.line)
    try:
        return MatrixGame(A, B, labels[0], labels[1], title, {"source": source})
    except ValueError as exc:
        raise GameFileError(f"{source}: {exc}") from None


def read_nfg(path: str | Path) -> MatrixGame:
    """Read a Gambit .nfg file (payoff or outcome version) as a :class:`MatrixGame`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    MatrixGame
        Strategy labels from the file (outcome version) or ``s0, s1, ...``; the title
        becomes :attr:`MatrixGame.name`.

    Raises
    ------
    GameFileError
        Unreadable or malformed file (file, line, what), or not a two-player game.
    """
    return parse_nfg(_read_text(path), str(path))


# --------------------------------------------------------------------------- .efg


def _preorder(tree: GameTree) -> np.ndarray:
    """Node indices in prefix (depth-first) order, computed level by level."""
    N = tree.n_nodes
    off = tree.level_offsets
    size = np.ones(N, dtype=np.int64)
    for d in range(len(off) - 2, 0, -1):
        lo, hi = off[d], off[d + 1]
        np.add.at(size, tree.parent[lo:hi], size[lo:hi])
    pos = np.zeros(N, dtype=np.int64)
    for d in range(1, len(off) - 1):
        lo, hi = off[d], off[d + 1]
        par = tree.parent[lo:hi]
        before = np.cumsum(size[lo:hi]) - size[lo:hi]
        group_start = before[tree.first_child[par] - lo]
        pos[lo:hi] = pos[par] + 1 + before - group_start
    order = np.empty(N, dtype=np.int64)
    order[pos] = np.arange(N)
    return order


def efg_text(tree: GameTree, title: str | None = None) -> str:
    """The .efg (version 2) text of ``tree``; terminal outcomes carry the final payoffs."""
    order = _preorder(tree)
    iplayer = tree.infoset_player
    # Gambit numbers information sets per player, from 1
    local = np.zeros(tree.n_infosets, dtype=np.int64)
    for p in range(len(tree.players)):
        mine = iplayer == p
        local[mine] = np.arange(1, int(mine.sum()) + 1)
    # labels must be unique per player in Gambit
    names = [str(p) for p in tree.players]
    if isinstance(tree, LctTree) and tree.conflict is not None:
        dec = tree.player >= 0
        conf = np.zeros(tree.n_infosets, dtype=np.int64)
        conf[tree.infoset[dec]] = tree.conflict[dec]
        ilabel = [
            f"{names[p]} conflict {c} set {k}"
            for p, c, k in zip(iplayer.tolist(), conf.tolist(), local.tolist(), strict=True)
        ]
    else:
        ilabel = [
            f"{names[p]} set {k}" for p, k in zip(iplayer.tolist(), local.tolist(), strict=True)
        ]
    acts_cache: dict[tuple, str] = {}
    leaf_number = np.cumsum(tree.player == -1)
    title = tree.title if title is None else title
    lines = [f"EFG 2 R {_quote(title)} {{ {' '.join(_quote(p) for p in tree.players)} }}", '""', ""]
    player = tree.player.tolist()
    infoset = tree.infoset.tolist()
    fc = tree.first_child.tolist()
    nc = tree.n_children.tolist()
    probs = tree.edge_prob
    pay = tree.payoffs
    for node in order.tolist():
        pl = player[node]
        if pl >= 0:
            iset = infoset[node]
            acts = tree.infoset_actions[iset]
            if acts not in acts_cache:
                acts_cache[acts] = " ".join(_quote(a) for a in acts)
            lines.append(
                f'p "" {pl + 1} {local[iset]} {_quote(ilabel[iset])} {{ {acts_cache[acts]} }} 0'
            )
        elif pl == -2:
            kids = range(fc[node], fc[node] + nc[node])
            body = " ".join(f'"{k - fc[node] + 1}" {_fmt(probs[k])}' for k in kids)
            lines.append(f'c "" {node + 1} "" {{ {body} }} 0')
        else:
            u = ", ".join(_fmt(x) for x in pay[node])
            lines.append(f't "" {leaf_number[node]} "" {{ {u} }}')
    return "\n".join(lines) + "\n"


def write_efg(tree: GameTree, path: str | Path, title: str | None = None) -> None:
    """Write ``tree`` as a Gambit .efg file, atomically (no partial file on failure)."""
    atomic_write_text(path, efg_text(tree, title))


_Q = r'"((?:[^"\\]|\\.)*)"'  # a quoted label, captured
_S = r'"(?:[^"\\]|\\.)*"'  # a quoted label
_EFG_HEAD = re.compile(r"\s*EFG\s+2\s+R\s+" + _Q + r"\s*\{((?:\s*" + _S + r")*)\s*\}\s*$")
_EFG_P = re.compile(
    r"p\s+" + _S + r"\s+(\d+)\s+(\d+)(?:\s+" + _S + r"\s*\{((?:\s*" + _S + r")*)\s*\})?"
    r"\s+(\d+)(?:\s+" + _S + r"\s*\{([^}]*)\})?\s*$"
)
_EFG_T = re.compile(r"t\s+" + _S + r"\s+(\d+)(?:\s+" + _S + r"\s*\{([^}]*)\})?\s*$")
_LABELS = re.compile(_Q)


def _unescape(label: str) -> str:
    return re.sub(r"\\(.)", r"\1", label, flags=re.S) if "\\" in label else label


def _attach(stack: list, parent: list, action: list) -> None:
    """Record the next node read in preorder as the next child of the open node on top
    of ``stack`` (or as the root)."""
    if stack:
        top = stack[-1]
        parent.append(top[0])
        action.append(top[1])
        top[1] += 1
    else:
        parent.append(-1)
        action.append(-1)


def _parse_efg_lines(text: str) -> GameTree | None:
    """Fast path for the common layout (header line, optional comment line, one node per
    line, no chance nodes).  Returns None whenever anything is unusual or wrong, so that
    the token parser handles the file and reports errors with line numbers."""
    lines = text.splitlines()
    if not lines:
        return None
    head = _EFG_HEAD.match(lines[0])
    if head is None:
        return None
    title = _unescape(head.group(1))
    players = [_unescape(x) for x in _LABELS.findall(head.group(2))]
    P = len(players)
    body = [ln for ln in lines[1:] if ln.strip()]
    if body and body[0].lstrip().startswith('"'):
        if not re.fullmatch(r"\s*" + _Q + r"\s*", body[0]):
            return None
        body = body[1:]
    if not body or P == 0:
        return None
    infosets: dict = {}
    outcomes: dict = {0: (0.0,) * P}
    iset_actions: list = []
    iset_player: list = []
    ptype, parent, action, ikey, inc = [], [], [], [], []
    stack: list[list[int]] = []
    label_cache: dict[str, tuple] = {}

    def payoff_tuple(raw: str):
        vals = raw.replace(",", " ").split()
        if len(vals) != P:
            return None
        try:
            return tuple(float(Fraction(v)) if "/" in v else float(v) for v in vals)
        except (ValueError, ZeroDivisionError):
            return None

    for node, ln in enumerate(body):
        if not stack and node:
            return None  # trailing nodes
        ln = ln.strip()
        kind = ln[:1]
        if kind == "p":
            m = _EFG_P.match(ln)
            if m is None:
                return None
            pl, num, acts, out, pay = m.groups()
            pl, num, out = int(pl), int(num), int(out)
            if not 1 <= pl <= P or num < 1:
                return None
            key = (pl, num)
            if acts is not None:
                labels = label_cache.get(acts)
                if labels is None:
                    labels = tuple(_unescape(a) for a in _LABELS.findall(acts))
                    label_cache[acts] = labels
                if not labels:
                    return None
                if key in infosets:
                    if infosets[key][1] != labels:
                        return None
                else:
                    infosets[key] = (len(iset_actions), labels)
                    iset_actions.append(labels)
                    iset_player.append(pl - 1)
            elif key not in infosets:
                return None
            iid, labels = infosets[key]
            typ, nkids = pl - 1, len(labels)
        elif kind == "t":
            m = _EFG_T.match(ln)
            if m is None:
                return None
            out, pay = m.groups()
            out, iid, typ, nkids = int(out), -1, -1, 0
        else:
            return None
        if pay is not None:
            vals = payoff_tuple(pay)
            if vals is None or out == 0 or outcomes.get(out, vals) != vals:
                return None
            outcomes[out] = vals
        elif out not in outcomes:
            return None
        _attach(stack, parent, action)
        ptype.append(typ)
        ikey.append(iid)
        inc.append(outcomes[out])
        if nkids:
            stack.append([node, 0, nkids])
        while stack and stack[-1][1] == stack[-1][2]:
            stack.pop()
    if stack:
        return None
    try:
        return _bfs_tree(
            players,
            title,
            ptype,
            parent,
            action,
            ikey,
            inc,
            [1.0] * len(ptype),
            iset_actions,
            iset_player,
        )
    except GameFileError:
        return None


def parse_efg(text: str, source: str = "<efg>") -> GameTree:
    """Parse .efg text into a :class:`GameTree` (breadth-first order).

    Information sets are renumbered globally by first appearance in breadth-first order;
    a node's payoffs are the sum of the outcomes from the root to it.

    Raises
    ------
    GameFileError
        Malformed text: naming ``source``, the line and what is wrong (bad header,
        unknown node type, missing action list, redefined information set or outcome
        that does not match, wrong payoff count, probabilities not summing to 1,
        truncated tree, trailing text).
    """
    fast = _parse_efg_lines(text)
    if fast is not None:
        return fast
    toks = _Tokens(text, source)
    title, players = _prologue(toks, "EFG", "2")
    P = len(players)
    if (tok := toks.peek()) is not None and tok.kind == "str":
        toks.next("comment")
    infosets: dict[tuple[int, int], tuple[int, tuple[str, ...]]] = {}  # key -> (id, actions)
    events: dict[int, tuple[tuple[str, ...], tuple[float, ...]]] = {}
    outcomes: dict[int, tuple[float, ...]] = {}
    # preorder arrays
    ptype: list[int] = []  # player index, -1 terminal, -2 chance
    parent: list[int] = []
    action: list[int] = []
    ikey: list[int] = []  # file-order infoset id (or -1)
    inc: list[tuple[float, ...]] = []
    eprob: list[float] = []
    iset_actions: list[tuple[str, ...]] = []
    iset_player: list[int] = []
    stack: list[list[int]] = []  # [node, next child index, n children]

    def outcome() -> tuple[float, ...]:
        tok = toks.peek()
        num = toks.integer("an outcome number")
        nxt = toks.peek()
        if nxt is not None and nxt.kind == "str":
            if num == 0:
                raise toks.error(
                    "outcome 0 (the null outcome) must not have a name or payoffs", tok.line
                )
            toks.next("outcome name")
            toks.expect("{", f"'{{' opening the payoffs of outcome {num}")
            vals = []
            while (t := toks.peek()) is not None and t.kind in ("word", ","):
                if t.kind == ",":
                    toks.next(",")
                    continue
                vals.append(toks.number(f"payoff in outcome {num}"))
            toks.expect("}", f"'}}' closing the payoffs of outcome {num}")
            if len(vals) != P:
                raise toks.error(
                    f"outcome {num} has {len(vals)} payoffs, expected {P} (one per player)",
                    tok.line,
                )
            pay = tuple(vals)
            if num in outcomes and outcomes[num] != pay:
                raise toks.error(f"outcome {num} is redefined with different payoffs", tok.line)
            outcomes[num] = pay
            return pay
        if num == 0:
            return (0.0,) * P
        if num not in outcomes:
            raise toks.error(f"outcome {num} is used before its payoffs are given", tok.line)
        return outcomes[num]

    while True:
        tok = toks.peek()
        if tok is None:
            break
        if not stack and ptype:
            raise toks.error(f"unexpected {tok.value!r} after the last node of the tree", tok.line)
        kind = toks.next("a node")
        if kind.kind != "word" or kind.value not in ("p", "c", "t"):
            raise toks.error(f"expected a node type 'p', 'c' or 't', got {kind.value!r}", kind.line)
        toks.string("node name")
        node = len(ptype)
        _attach(stack, parent, action)
        eprob.append(1.0)
        if kind.value == "p":
            pl = toks.integer("the player number", minimum=1)
            if pl > P:
                raise toks.error(f"player {pl} does not exist (the game has {P})", kind.line)
            num = toks.integer("the information set number", minimum=1)
            key = (pl, num)
            nxt = toks.peek()
            if nxt is not None and nxt.kind == "str":
                toks.next("information set name")
                acts = tuple(toks.string_list(f"action list of information set {num}"))
                if not acts:
                    raise toks.error(
                        f"information set {num} of player {pl} has no actions", kind.line
                    )
                if key in infosets and infosets[key][1] != acts:
                    raise toks.error(
                        f"information set {num} of player {pl} is redefined with different actions",
                        kind.line,
                    )
                if key not in infosets:
                    infosets[key] = (len(iset_actions), acts)
                    iset_actions.append(acts)
                    iset_player.append(pl - 1)
            elif key not in infosets:
                raise toks.error(
                    f"information set {num} of player {pl} first appears without its action list",
                    kind.line,
                )
            iid, acts = infosets[key]
            ptype.append(pl - 1)
            ikey.append(iid)
            inc.append(outcome())
            stack.append([node, 0, len(acts)])
        elif kind.value == "c":
            num = toks.integer("the chance event number", minimum=1)
            nxt = toks.peek()
            if nxt is not None and nxt.kind == "str":
                toks.next("event name")
                toks.expect("{", f"'{{' opening the actions of chance event {num}")
                labels, probs = [], []
                while (t := toks.peek()) is not None and t.kind == "str":
                    labels.append(toks.next("action").value)
                    probs.append(toks.number(f"probability of chance action {len(labels)}"))
                toks.expect("}", f"'}}' closing the actions of chance event {num}")
                if not labels:
                    raise toks.error(f"chance event {num} has no actions", kind.line)
                if any(p < 0 for p in probs) or abs(sum(probs) - 1) > 1e-9:
                    raise toks.error(
                        f"chance event {num}: probabilities must be >= 0 and sum to 1, got {probs}",
                        kind.line,
                    )
                ev = (tuple(labels), tuple(probs))
                if num in events and events[num] != ev:
                    raise toks.error(f"chance event {num} is redefined differently", kind.line)
                events[num] = ev
            elif num not in events:
                raise toks.error(f"chance event {num} first appears without its actions", kind.line)
            ptype.append(-2)
            ikey.append(-1)
            inc.append(outcome())
            stack.append([node, 0, len(events[num][0])])
            stack[-1].append(events[num][1])
        else:
            ptype.append(-1)
            ikey.append(-1)
            inc.append(outcome())
        # a chance child's edge probability
        if parent[node] >= 0 and ptype[parent[node]] == -2:
            frame = next(f for f in reversed(stack) if f[0] == parent[node])
            eprob[node] = frame[3][action[node]]
        while stack and stack[-1][1] == stack[-1][2]:
            stack.pop()
    if not ptype:
        raise toks.error("the file has no nodes")
    if stack:
        node, done, total = stack[-1][:3]
        raise toks.error(
            f"unexpected end of file: node {node + 1} (in file order) has {done} of its {total} "
            "children"
        )
    return _bfs_tree(
        players, title, ptype, parent, action, ikey, inc, eprob, iset_actions, iset_player
    )


def _bfs_tree(players, title, ptype, parent, action, ikey, inc, eprob, iset_actions, iset_player):
    """Reorder preorder node lists into a breadth-first :class:`GameTree`."""
    ptype = np.array(ptype, dtype=np.int64)
    parent = np.array(parent, dtype=np.int64)
    action = np.array(action, dtype=np.int64)
    ikey = np.array(ikey, dtype=np.int64)
    inc = np.array(inc, dtype=float).reshape(len(ptype), len(players))
    eprob = np.array(eprob)
    N = len(ptype)
    depth = np.zeros(N, dtype=np.int64)
    for i in range(1, N):  # preorder: parents first
        depth[i] = depth[parent[i]] + 1
    bfs_pos = np.zeros(N, dtype=np.int64)
    order = [np.array([0])]
    count = 1
    for d in range(1, int(depth.max()) + 1):
        nodes = np.flatnonzero(depth == d)
        key = np.lexsort((action[nodes], bfs_pos[parent[nodes]]))
        nodes = nodes[key]
        bfs_pos[nodes] = count + np.arange(nodes.size)
        count += nodes.size
        order.append(nodes)
    order = np.concatenate(order)
    new_parent = np.where(parent[order] >= 0, bfs_pos[np.maximum(parent[order], 0)], -1)
    cum = inc[order].copy()
    for i in range(1, N):  # parents precede children in BFS order too
        cum[i] += cum[new_parent[i]]
    # renumber information sets by first appearance in BFS order
    old = ikey[order]
    dec = np.flatnonzero(old >= 0)
    remap = np.full(len(iset_actions), -1, dtype=np.int64)
    seen = 0
    for node in dec.tolist():
        if remap[old[node]] < 0:
            remap[old[node]] = seen
            seen += 1
    inv = np.argsort(remap)
    new_iset = np.where(old >= 0, remap[np.maximum(old, 0)], -1)
    try:
        return GameTree(
            players=tuple(players),
            parent=new_parent,
            action=action[order],
            player=ptype[order],
            infoset=new_iset,
            payoffs=cum,
            edge_prob=eprob[order],
            infoset_player=np.array(iset_player, dtype=np.int64)[inv],
            infoset_actions=tuple(iset_actions[i] for i in inv),
            title=title,
        )
    except ValueError as exc:
        raise GameFileError(f"invalid game tree: {exc}") from None


def read_efg(path: str | Path) -> GameTree:
    """Read a Gambit .efg file as a :class:`~lctgames.extensive.GameTree`.

    Raises
    ------
    GameFileError
        Unreadable or malformed file (file, line and what).
    """
    try:
        return parse_efg(_read_text(path), str(path))
    except GameFileError as exc:
        msg = str(exc)
        if not msg.startswith(str(path)):
            raise GameFileError(f"{path}: {msg}") from None
        raise


# --------------------------------------------------------------------------- pygambit


def have_pygambit() -> bool:
    """True when pygambit can be imported."""
    try:
        import pygambit  # noqa: F401
    except ImportError:
        return False
    return True


def _gbt():
    try:
        import pygambit as gbt
    except ImportError:
        raise ImportError(
            "pygambit is not installed: pip install 'lctgames[gambit]' (pygambit==16.7.0)"
        ) from None
    return gbt


def to_pygambit(obj: MatrixGame | GameTree):
    """A :class:`pygambit.Game` for a matrix game or a tree (through the text formats)."""
    gbt = _gbt()
    if isinstance(obj, MatrixGame):
        return gbt.read_nfg(io.StringIO(nfg_text(obj)))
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


def _contains(pairs, p, q, tol) -> bool:
    return any(np.allclose(p, a, atol=tol) and np.allclose(q, b, atol=tol) for a, b in pairs)


def compare_with_gambit(
    game: MatrixGame, method: str = "enummixed", *, tol: float = 1e-6, rational: bool = False
) -> GambitComparison:
    """Compare :func:`lctgames.equilibria.nash_equilibria` with a Gambit solver.

    ``logit`` returns an approximate equilibrium; it is matched with tolerance
    ``max(tol, 1e-4)``.
    """
    from lctgames.equilibria import nash_equilibria

    ours = [(e.p, e.q) for e in nash_equilibria(game).equilibria]
    theirs = gambit_equilibria(game, method, rational=rational)
    t = max(tol, 1e-4) if method == "logit" else tol
    missing = [(p, q) for p, q in theirs if not _contains(ours, p, q, t)]
    extra = [(p, q) for p, q in ours if not _contains(theirs, p, q, t)]
    return GambitComparison(method, ours, theirs, missing, extra, t)
