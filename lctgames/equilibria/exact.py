"""Exact (rational) equilibria: the float enumeration's result certified in integers.

:func:`lctgames.equilibria.nash.nash_equilibria` with ``exact=True`` calls
:func:`certify`.  The payoffs are taken as exact rationals (given as integers,
``Fraction``, or strings such as ``"2/3"``; float payoffs are taken at their exact binary
value) and each player's are scaled to positive integers (an affine map, which changes no
equilibrium).  Then:

1. **Games of at most six bases (2 x 2), or games float64 does not resolve** (the
   float payoffs are not the exact ones, or a resolution note was raised): every basis
   of both polytopes is solved in integer arithmetic (:func:`exact_vertices`), which is
   complete by construction.
2. **Otherwise** the float enumeration (the same engines as without ``exact``) gives the
   extreme equilibria with their vertices' label sets; each vertex is solved again in
   integers from those labels, and the pair is checked exactly: feasible, and every
   strategy either unused or a best reply.  Every exact label set must equal the float
   one: a mismatch means float64 misjudged a tie, and the game goes through step 1 (or,
   if it is too large for that, the equilibria that certified are kept and the result
   says it may be incomplete).

Integer systems are solved by fraction-free Gauss-Jordan elimination (Bareiss 1968; the
"Montante" form), whose intermediate values are minors of the matrix, so no fraction is
reduced until the end.

References
----------
Bareiss, E. H. (1968), "Sylvester's identity and multistep integer-preserving Gaussian
elimination", Math. Comp. 22:565-578.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from numpy.typing import ArrayLike

from lctgames.games.matrix import MatrixGame

__all__ = [
    "ExactVertex",
    "exact_payoffs",
    "integer_payoffs",
    "solve_integer",
    "exact_vertices",
    "exact_pairs",
    "fraction_text",
    "vertex_from_labels",
    "game_fractions",
    "exact_equilibria",
    "ExactSet",
    "q_labels",
    "q_order",
    "EXACT_BASES",
]

#: Largest number of bases per polytope solved one by one in integers (step 1 above):
#: about 2 ms per basis at 6 x 6 in pure Python.
EXACT_BASES = 2_000

Rational = Fraction


def fraction_text(x: Fraction) -> str:
    """``"2/3"``, or ``"1"`` for integers (the form Gambit and lrsnash print).

    >>> fraction_text(Fraction(4, 6)), fraction_text(Fraction(3))
    ('2/3', '3')
    """
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def _fraction(v: object, where: str) -> Fraction:
    if isinstance(v, bool):
        raise ValueError(f"{where}: expected a number, got {v!r}")
    if isinstance(v, (int, Fraction)):
        return Fraction(v)
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            raise ValueError(f"{where}: payoffs must be finite, got {v!r}")
        return Fraction(float(v))  # the float's exact binary value
    if isinstance(v, np.integer):
        return Fraction(int(v))
    if isinstance(v, str):
        try:
            out = Fraction(v.strip())
        except (ValueError, ZeroDivisionError):
            raise ValueError(f"{where}: {v!r} is not a rational number") from None
        return out
    raise ValueError(f"{where}: expected a number, got {type(v).__name__}")


def exact_payoffs(values: ArrayLike, shape: tuple[int, int], name: str) -> list[list[Fraction]]:
    """A payoff matrix as exact fractions.

    Integers, ``Fraction`` and strings (``"2/3"``, ``"0.1"`` = 1/10) are exact; floats are
    taken at their exact binary value (``0.1`` is 3602879701896397/36028797018963968).

    Raises
    ------
    ValueError
        Naming the matrix and the cell, for a value that is no finite rational or a
        matrix of another shape.
    """
    rows: list = values.tolist() if isinstance(values, np.ndarray) else list(values)  # type: ignore[arg-type]
    if len(rows) != shape[0] or any(len(r) != shape[1] for r in rows):
        raise ValueError(f"{name}: expected a {shape[0]} x {shape[1]} matrix of payoffs")
    return [
        [_fraction(v, f"{name}[{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(rows)
    ]


def integer_payoffs(M: Sequence[Sequence[Fraction]]) -> list[list[int]]:
    """The positive integer image ``L (M - min) + 1`` of a rational matrix (``L``: the
    common denominator), which has the same best replies."""
    flat = [x for row in M for x in row]
    lo = min(flat)
    den = math.lcm(*(x.denominator for x in flat))
    return [[int((x - lo) * den) + 1 for x in row] for row in M]


def solve_integer(M: list[list[int]], b: list[int]) -> tuple[list[int], int] | None:
    """``x = num / den`` with ``M x = b`` exactly, or None if ``M`` is singular.

    Fraction-free Gauss-Jordan (Bareiss) elimination: every intermediate value is an
    integer minor of ``[M | b]``.

    >>> solve_integer([[2, 1], [1, 3]], [1, 1])
    ([2, 1], 5)
    """
    n = len(M)
    T = [list(row) + [bi] for row, bi in zip(M, b, strict=True)]
    prev = 1
    for k in range(n):
        p = next((i for i in range(k, n) if T[i][k]), None)
        if p is None:
            return None
        if p != k:
            T[k], T[p] = T[p], T[k]
        rk = T[k]
        akk = rk[k]
        for i in range(n):
            if i == k:
                continue
            ri = T[i]
            aik = ri[k]
            for j in range(n + 1):
                if j != k:
                    ri[j] = (akk * ri[j] - aik * rk[j]) // prev
            ri[k] = 0
        prev = akk
    den = prev
    num = [T[i][n] for i in range(n)]
    if den < 0:
        den, num = -den, [-v for v in num]
    return num, den


@dataclass(frozen=True)
class ExactVertex:
    """A vertex ``z = num / den`` of ``{z >= 0 : M.T z <= 1}`` (integer ``M``) and its
    tight labels (``i < d``: ``z_i = 0``; ``d + j``: column ``j`` tight)."""

    num: tuple[int, ...]
    den: int
    labels: frozenset[int]

    def strategy(self) -> tuple[Fraction, ...]:
        """The normalised mixed strategy."""
        total = sum(self.num)
        return tuple(Fraction(v, total) for v in self.num)


def _vertex(M: list[list[int]], support: list[int], cols: list[int]) -> ExactVertex | None:
    """The point with support ``support`` where columns ``cols`` are tight, if it is a
    feasible vertex of ``{z >= 0 : M.T z <= 1}``."""
    d, k = len(M), len(M[0])
    sol = solve_integer([[M[i][j] for i in support] for j in cols], [1] * len(cols))
    if sol is None:
        return None
    xs, den = sol
    if any(v < 0 for v in xs):
        return None
    num = [0] * d
    for i, v in zip(support, xs, strict=True):
        num[i] = v
    labels = {i for i in range(d) if num[i] == 0}
    for j in range(k):
        s = sum(M[i][j] * num[i] for i in support)
        if s > den:
            return None
        if s == den:
            labels.add(d + j)
    return ExactVertex(tuple(num), den, frozenset(labels))


def vertex_from_labels(M: list[list[int]], labels: Sequence[int]) -> ExactVertex | None:
    """The exact vertex whose tight labels include ``labels`` (a float vertex's label
    set), or None if no feasible point has them: the support is the coordinates not
    labelled zero, and a square nonsingular set of the labelled columns is solved."""
    d = len(M)
    support = [i for i in range(d) if i not in set(labels)]
    cols = sorted(j - d for j in labels if j >= d)
    if not support:
        return ExactVertex((0,) * d, 1, frozenset(range(d)))
    s = len(support)
    for pick in itertools.combinations(cols, s):
        v = _vertex(M, support, list(pick))
        if v is not None:
            return v
    return None


def exact_vertices(M: list[list[int]]) -> list[ExactVertex]:
    """Every vertex of ``{z >= 0 : M.T z <= 1}`` (the origin included), one basis at a
    time in integers (a degenerate vertex, reached from several bases, is listed once)."""
    d, k = len(M), len(M[0])
    out: dict[tuple[int, ...], ExactVertex] = {}
    origin = ExactVertex((0,) * d, 1, frozenset(range(d)))
    out[_key(origin)] = origin
    for s in range(1, min(d, k) + 1):
        for support in itertools.combinations(range(d), s):
            for cols in itertools.combinations(range(k), s):
                v = _vertex(M, list(support), list(cols))
                if v is not None:
                    out.setdefault(_key(v), v)
    return list(out.values())


def _key(v: ExactVertex) -> tuple[int, ...]:
    """A hashable identity of the point ``num / den`` (reduced)."""
    g = math.gcd(v.den, *v.num)
    return (v.den // g, *(x // g for x in v.num))


def q_labels(labels: frozenset[int], m: int, n: int) -> frozenset[int]:
    """A vertex of Q's labels in Q's order (``j < n``: ``y_j = 0``; ``n + i``: row ``i``
    a best reply) read in game order (``i < m``: row ``i``; ``m + j``: column ``j``)."""
    return frozenset((j + m) if j < n else (j - n) for j in labels)


def q_order(labels: Iterable[int], m: int, n: int) -> list[int]:
    """Game-order labels of a vertex of Q in Q's own order (inverse of :func:`q_labels`)."""
    return sorted((i + n) if i < m else (i - m) for i in labels)


def exact_pairs(
    VP: Sequence[ExactVertex], VQ: Sequence[ExactVertex], m: int, n: int
) -> list[tuple[int, int]]:
    """Index pairs of vertices of P (labels: rows zero, then columns best) and Q (labels
    in Q's own order: columns zero, then rows best) whose labels cover every strategy,
    the origins excluded: the extreme equilibria."""
    full = frozenset(range(m + n))
    LQ = [q_labels(v.labels, m, n) for v in VQ]
    out = []
    for a, vp in enumerate(VP):
        if not any(vp.num):
            continue
        for b, vq in enumerate(VQ):
            if any(vq.num) and vp.labels | LQ[b] == full:
                out.append((a, b))
    return out


@dataclass(frozen=True)
class ExactSet:
    """Exact extreme equilibria: vertex pairs, their ids and how they were found.

    ``strategies[k]`` is ``(p, q)`` as fractions, ``payoffs[k]`` the two expected payoffs
    (in the original payoffs), ``ids[k]`` the vertex ids (equal ids: equal points; one
    id space in a symmetric game), ``overlap[k]`` whether the pair is degenerate.
    """

    strategies: list[tuple[tuple[Fraction, ...], tuple[Fraction, ...]]]
    payoffs: list[tuple[Fraction, Fraction]]
    ids: np.ndarray
    overlap: list[bool]
    complete: bool
    engine: str
    notes: list[str]


def _transpose(M: list[list[int]]) -> list[list[int]]:
    return [list(col) for col in zip(*M, strict=True)]


def _certified(Bi, AiT, LP, LQ, m: int, n: int):
    """Exact vertex pairs from the float label sets (rows of the bool arrays ``LP``,
    ``LQ``, game order), or None as soon as one does not certify: its exact labels
    differ from the float ones or do not cover every strategy."""
    full = frozenset(range(m + n))
    out = []
    for lp, lq in zip(LP, LQ, strict=True):
        want_p = frozenset(np.flatnonzero(lp).tolist())
        want_q = frozenset(np.flatnonzero(lq).tolist())
        vx = vertex_from_labels(Bi, sorted(want_p))
        vy = vertex_from_labels(AiT, q_order(want_q, m, n))
        if vx is None or vy is None:
            return None
        got_q = q_labels(vy.labels, m, n)
        if vx.labels != want_p or got_q != want_q or (vx.labels | got_q) != full:
            return None
        out.append((vx, vy))
    return out


def exact_equilibria(
    game: MatrixGame,
    payoffs,
    LP: np.ndarray,
    LQ: np.ndarray,
    *,
    complete: bool,
    engine: str,
    brute: bool,
) -> ExactSet:
    """The extreme equilibria in rational arithmetic (the module docstring's two ways).

    Parameters
    ----------
    game : MatrixGame
    payoffs : (array_like, array_like) or None
        Exact payoffs ``(A, B)`` (default: the game's floats at their binary values).
    LP, LQ : ndarray of bool, shape (E, m + n)
        The float enumeration's label sets of each extreme equilibrium's two vertices.
    complete : bool
        Whether the float enumeration was complete.
    engine : str
        Its engine.
    brute : bool
        Solve every basis in integers whatever the float result (small games, or
        games float64 does not resolve).
    """
    m, n = game.shape
    Af, Bf, same = game_fractions(game, payoffs)
    Ai, Bi = integer_payoffs(Af), integer_payoffs(Bf)
    AiT = _transpose(Ai)
    notes: list[str] = []
    pairs = None
    if not same:
        notes.append(
            "the float payoffs differ from the exact ones (beyond float64's resolution): "
            "every basis was solved exactly"
        )
        brute = True
    if not brute:
        pairs = _certified(Bi, AiT, LP, LQ, m, n)
        if pairs is None:
            notes.append(
                "the float labels did not all certify in rational arithmetic: every basis "
                "was solved exactly"
            )
            brute = True
    fits = math.comb(m + n, m) <= EXACT_BASES
    if brute and fits:
        VP, VQ = exact_vertices(Bi), exact_vertices(AiT)
        pairs = [(VP[a], VQ[b]) for a, b in exact_pairs(VP, VQ, m, n)]
        engine, complete = "exact-bases", True
    elif pairs is None:
        # too large to solve every basis: keep the pairs that certify one by one
        pairs = [p for k in range(len(LP)) if (p := _one(Bi, AiT, LP[k], LQ[k], m, n))]
        complete = False
        notes.append(
            f"too large to solve all {math.comb(m + n, m)} bases exactly: the "
            "equilibria that certified are listed, the list may be incomplete"
        )
    else:
        engine += "+exact"
    return _exact_set(pairs, Af, Bf, game.is_symmetric, complete, engine, notes, m, n)


def _one(Bi, AiT, lp, lq, m, n):
    got = _certified(Bi, AiT, lp[None, :], lq[None, :], m, n)
    return got[0] if got else None


def _exact_set(pairs, Af, Bf, symmetric, complete, engine, notes, m, n) -> ExactSet:
    strategies, pays, overlap = [], [], []
    id_p: dict[tuple, int] = {}
    id_q: dict[tuple, int] = id_p if symmetric else {}
    ids = []
    seen = set()
    for vx, vy in pairs:
        p, q = vx.strategy(), vy.strategy()
        if (p, q) in seen:
            continue
        seen.add((p, q))
        strategies.append((p, q))
        cells = [(i, j) for i in range(m) if p[i] for j in range(n) if q[j]]
        pays.append(
            (
                sum((p[i] * Af[i][j] * q[j] for i, j in cells), Fraction(0)),
                sum((p[i] * Bf[i][j] * q[j] for i, j in cells), Fraction(0)),
            )
        )
        overlap.append(bool(vx.labels & q_labels(vy.labels, m, n)))
        ids.append((id_p.setdefault(p, len(id_p)), id_q.setdefault(q, len(id_q))))
    arr = np.array(ids, dtype=np.intp).reshape(-1, 2)
    return ExactSet(strategies, pays, arr, overlap, complete, engine, notes)


def game_fractions(game: MatrixGame, payoffs=None):
    """``(A, B, same)``: the exact payoffs as fractions (given, or the game's floats at
    their binary values) and whether the game's floats equal them exactly."""
    m, n = game.shape
    src = (game.A, game.B) if payoffs is None else payoffs
    A = exact_payoffs(src[0], (m, n), "A")
    B = exact_payoffs(src[1], (m, n), "B")
    same = all(
        Fraction(float(game.A[i, j])) == A[i][j] and Fraction(float(game.B[i, j])) == B[i][j]
        for i in range(m)
        for j in range(n)
    )
    return A, B, same
