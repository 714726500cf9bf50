"""Gambit .efg files (extensive games): a :class:`GameTree` to text and back.

:func:`write_efg` writes a :class:`~lctgames.extensive.gametree.GameTree` (for example an
LCT tree) as version-2 EFG: nodes in prefix (depth-first) order, one line each, ``p``
decision nodes with the player, the per-player information-set number and the action
labels, ``t`` terminal nodes with one outcome each carrying the final payoffs.
:func:`read_efg` reads any two-or-more-player EFG file (chance nodes and outcomes at
non-terminal nodes included, whose payoffs add up along a play) into a
:class:`~lctgames.extensive.gametree.GameTree` in breadth-first order.  Writing an LCT
tree and reading it back gives the same arrays.

Reading has two parsers: a fast one for the common layout (one node per line, as
:func:`efg_text` writes it), which gives up on anything unusual, and a token parser for
everything else, which reports errors with line numbers.  Malformed files raise
:class:`~lctgames.errors.GameFileError` naming the file, the line and what is wrong.  The
tokenizer and the header it shares with .nfg files are in :mod:`lctgames.gambit.text`.

Examples
--------
>>> text = '''EFG 2 R "pennies" { "1" "2" }
... ""
... p "" 1 1 "" { "H" "T" } 0
... p "" 2 1 "" { "H" "T" } 0
... t "" 1 "" { 1, -1 }
... t "" 2 "" { -1, 1 }
... p "" 2 1 "" { "H" "T" } 0
... t "" 2 "" { -1, 1 }
... t "" 1 "" { 1, -1 }
... '''
>>> tree = parse_efg(text)
>>> tree.n_nodes, tree.n_infosets, tree.payoffs[tree.leaves].tolist()
(7, 2, [[1.0, -1.0], [-1.0, 1.0], [-1.0, 1.0], [1.0, -1.0]])
>>> parse_efg(efg_text(tree)).payoffs.tolist() == tree.payoffs.tolist()
True

References
----------
Gambit documentation, "The extensive game (.efg) file format"; McKelvey, McLennan &
Turocy, Gambit.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.errors import GameFileError, LctInputError
from lctgames.extensive.gametree import GameTree
from lctgames.extensive.lct_tree import LctTree
from lctgames.gambit.text import Tokens, format_number, quote, read_prologue, read_text

__all__ = ["efg_text", "write_efg", "parse_efg", "read_efg"]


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
    lines = [f"EFG 2 R {quote(title)} {{ {' '.join(quote(p) for p in tree.players)} }}", '""', ""]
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
                acts_cache[acts] = " ".join(quote(a) for a in acts)
            lines.append(
                f'p "" {pl + 1} {local[iset]} {quote(ilabel[iset])} {{ {acts_cache[acts]} }} 0'
            )
        elif pl == -2:
            kids = range(fc[node], fc[node] + nc[node])
            body = " ".join(f'"{k - fc[node] + 1}" {format_number(probs[k])}' for k in kids)
            lines.append(f'c "" {node + 1} "" {{ {body} }} 0')
        else:
            u = ", ".join(format_number(x) for x in pay[node])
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


def _attach(stack: list[list[int]], parent: list[int], action: list[int]) -> None:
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
    ptype: list[int] = []
    parent: list[int] = []
    action: list[int] = []
    ikey: list[int] = []
    inc: list[tuple[float, ...]] = []
    stack: list[list[int]] = []
    label_cache: dict[str, tuple] = {}

    def payoff_tuple(raw: str) -> tuple[float, ...] | None:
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


class _TokenParser:
    """The general .efg parser: reads node after node from a token stream, in preorder,
    into the lists :func:`_bfs_tree` turns into a breadth-first tree.

    Each node records its type (player index, ``-1`` terminal, ``-2`` chance), parent,
    action index, file-order information-set id, outcome payoffs and the chance
    probability of its incoming edge.  ``stack`` holds the open nodes as ``[node, next
    child, n children(, chance probabilities)]``.
    """

    def __init__(self, text: str, source: str):
        self.toks = Tokens(text, source)
        self.title, self.players = read_prologue(self.toks, "EFG", "2")
        self.P = len(self.players)
        if (tok := self.toks.peek()) is not None and tok.kind == "str":
            self.toks.next("comment")
        self.infosets: dict[tuple[int, int], tuple[int, tuple[str, ...]]] = {}
        self.events: dict[int, tuple[tuple[str, ...], tuple[float, ...]]] = {}
        self.outcomes: dict[int, tuple[float, ...]] = {}
        self.ptype: list[int] = []
        self.parent: list[int] = []
        self.action: list[int] = []
        self.ikey: list[int] = []
        self.inc: list[tuple[float, ...]] = []
        self.eprob: list[float] = []
        self.iset_actions: list[tuple[str, ...]] = []
        self.iset_player: list[int] = []
        self.stack: list[list] = []

    def parse(self) -> GameTree:
        """Read every node; the tree in breadth-first order."""
        toks = self.toks
        while (tok := toks.peek()) is not None:
            if not self.stack and self.ptype:
                raise toks.error(
                    f"unexpected {tok.value!r} after the last node of the tree", tok.line
                )
            self._node()
        if not self.ptype:
            raise toks.error("the file has no nodes")
        if self.stack:
            node, done, total = self.stack[-1][:3]
            raise toks.error(
                f"unexpected end of file: node {node + 1} (in file order) has {done} of its "
                f"{total} children"
            )
        return _bfs_tree(
            self.players,
            self.title,
            self.ptype,
            self.parent,
            self.action,
            self.ikey,
            self.inc,
            self.eprob,
            self.iset_actions,
            self.iset_player,
        )

    def _node(self) -> None:
        """Read one node and attach it to the open node on top of the stack."""
        toks = self.toks
        kind = toks.next("a node")
        if kind.kind != "word" or kind.value not in ("p", "c", "t"):
            raise toks.error(f"expected a node type 'p', 'c' or 't', got {kind.value!r}", kind.line)
        toks.string("node name")
        node = len(self.ptype)
        _attach(self.stack, self.parent, self.action)
        self.eprob.append(1.0)
        if kind.value == "p":
            self._record(*self._decision(kind.line))
        elif kind.value == "c":
            probs = self._chance(kind.line)
            self._record(-2, -1, len(probs))
            self.stack[-1].append(probs)
        else:
            self._record(-1, -1, 0)
        # a chance child's edge probability
        up = self.parent[node]
        if up >= 0 and self.ptype[up] == -2:
            frame = next(f for f in reversed(self.stack) if f[0] == up)
            self.eprob[node] = frame[3][self.action[node]]
        while self.stack and self.stack[-1][1] == self.stack[-1][2]:
            self.stack.pop()

    def _record(self, ptype: int, iid: int, n_kids: int) -> None:
        """Store the node just read (its outcome follows in the file) and open it."""
        node = len(self.ptype)
        self.ptype.append(ptype)
        self.ikey.append(iid)
        self.inc.append(self._outcome())
        if n_kids:
            self.stack.append([node, 0, n_kids])

    def _decision(self, line: int) -> tuple[int, int, int]:
        """A decision node's player and information set; returns (player index,
        information-set id, number of actions)."""
        toks, P = self.toks, self.P
        pl = toks.integer("the player number", minimum=1)
        if pl > P:
            raise toks.error(f"player {pl} does not exist (the game has {P})", line)
        num = toks.integer("the information set number", minimum=1)
        key = (pl, num)
        nxt = toks.peek()
        if nxt is not None and nxt.kind == "str":
            toks.next("information set name")
            acts = tuple(toks.string_list(f"action list of information set {num}"))
            if not acts:
                raise toks.error(f"information set {num} of player {pl} has no actions", line)
            if key in self.infosets and self.infosets[key][1] != acts:
                raise toks.error(
                    f"information set {num} of player {pl} is redefined with different actions",
                    line,
                )
            if key not in self.infosets:
                self.infosets[key] = (len(self.iset_actions), acts)
                self.iset_actions.append(acts)
                self.iset_player.append(pl - 1)
        elif key not in self.infosets:
            raise toks.error(
                f"information set {num} of player {pl} first appears without its action list",
                line,
            )
        iid, acts = self.infosets[key]
        return pl - 1, iid, len(acts)

    def _chance(self, line: int) -> tuple[float, ...]:
        """A chance node's event; returns the probabilities of its actions."""
        toks = self.toks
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
                raise toks.error(f"chance event {num} has no actions", line)
            if any(p < 0 for p in probs) or abs(sum(probs) - 1) > 1e-9:
                raise toks.error(
                    f"chance event {num}: probabilities must be >= 0 and sum to 1, got {probs}",
                    line,
                )
            ev = (tuple(labels), tuple(probs))
            if num in self.events and self.events[num] != ev:
                raise toks.error(f"chance event {num} is redefined differently", line)
            self.events[num] = ev
        elif num not in self.events:
            raise toks.error(f"chance event {num} first appears without its actions", line)
        return self.events[num][1]

    def _outcome(self) -> tuple[float, ...]:
        """The outcome after a node's header: its payoffs (the null outcome 0 pays 0)."""
        toks, P = self.toks, self.P
        at = toks.i  # the outcome number's token
        num = toks.integer("an outcome number")
        nxt = toks.peek()
        if nxt is not None and nxt.kind == "str":
            if num == 0:
                raise toks.error("outcome 0 (the null outcome) must not have a name or payoffs", at)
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
                    at,
                )
            pay = tuple(vals)
            if num in self.outcomes and self.outcomes[num] != pay:
                raise toks.error(f"outcome {num} is redefined with different payoffs", at)
            self.outcomes[num] = pay
            return pay
        if num == 0:
            return (0.0,) * P
        if num not in self.outcomes:
            raise toks.error(f"outcome {num} is used before its payoffs are given", at)
        return self.outcomes[num]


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
    return _TokenParser(text, source).parse()


def _bfs_tree(
    players: list[str],
    title: str,
    ptype: list[int],
    parent: list[int],
    action: list[int],
    ikey: list[int],
    inc: list[tuple[float, ...]],
    eprob: list[float],
    iset_actions: list[tuple[str, ...]],
    iset_player: list[int],
) -> GameTree:
    """Reorder preorder node lists into a breadth-first :class:`GameTree`."""
    typ = np.array(ptype, dtype=np.int64)
    par = np.array(parent, dtype=np.int64)
    act = np.array(action, dtype=np.int64)
    iset = np.array(ikey, dtype=np.int64)
    pay = np.array(inc, dtype=float).reshape(len(typ), len(players))
    prob = np.array(eprob)
    N = len(typ)
    depth = np.zeros(N, dtype=np.int64)
    for i in range(1, N):  # preorder: parents first
        depth[i] = depth[par[i]] + 1
    bfs_pos = np.zeros(N, dtype=np.int64)
    layers = [np.array([0])]
    count = 1
    for d in range(1, int(depth.max()) + 1):
        nodes = np.flatnonzero(depth == d)
        key = np.lexsort((act[nodes], bfs_pos[par[nodes]]))
        nodes = nodes[key]
        bfs_pos[nodes] = count + np.arange(nodes.size)
        count += nodes.size
        layers.append(nodes)
    order = np.concatenate(layers)
    new_parent = np.where(par[order] >= 0, bfs_pos[np.maximum(par[order], 0)], -1)
    cum = pay[order].copy()
    for i in range(1, N):  # parents precede children in BFS order too
        cum[i] += cum[new_parent[i]]
    # renumber information sets by first appearance in BFS order
    old = iset[order]
    dec = np.flatnonzero(old >= 0)
    remap = np.full(len(iset_actions), -1, dtype=np.int64)
    seen = 0
    for node in dec.tolist():
        if remap[old[node]] < 0:
            remap[old[node]] = seen
            seen += 1
    inv = np.argsort(remap)
    new_iset = np.full(N, -1, dtype=np.int64)
    new_iset[dec] = remap[old[dec]]  # (a tree of chance and terminal nodes has no sets)
    try:
        return GameTree(
            players=tuple(players),
            parent=new_parent,
            action=act[order],
            player=typ[order],
            infoset=new_iset,
            payoffs=cum,
            edge_prob=prob[order],
            infoset_player=np.array(iset_player, dtype=np.int64)[inv],
            infoset_actions=tuple(iset_actions[i] for i in inv),
            title=title,
        )
    except LctInputError as exc:  # the tree's own checks, with the file's context
        raise GameFileError(f"invalid game tree: {exc}") from None


def read_efg(path: str | Path) -> GameTree:
    """Read a Gambit .efg file as a :class:`~lctgames.extensive.gametree.GameTree`.

    Raises
    ------
    GameFileError
        Unreadable or malformed file (file, line and what).
    """
    try:
        return parse_efg(read_text(path), str(path))
    except GameFileError as exc:
        msg = str(exc)
        if not msg.startswith(str(path)):
            raise GameFileError(f"{path}: {msg}") from None
        raise
