"""A regression corpus of games from the peers' test suites, with exact truth.

The games come from the test suites of nashpy, QuantEcon and Gambit and from Gambit's
catalog of games (written here as payoff matrices: ``A`` is the row player's payoff,
``B`` the column player's, both indexed ``[row, column]``), plus constructed hard
cases: von Stengel's 6 x 6 game with 75 equilibria with a row or a column duplicated,
near ties at 1e-8 ... 1e-12, QuantEcon's epsilon-perturbed prisoner's dilemma, and
payoffs beyond float64's resolution (Gambit's large-payoff game).

Truth is computed here, in rational arithmetic, by a brute-force enumeration written
independently of the engine (every basis of both best-response polytopes solved by
Gaussian elimination over ``Fraction``), and checked against pygambit's rational
``enummixed`` and lrsnash where they are installed (see test_equilibria_exact.py).
Every engine and every budget must give the exact set: in float mode wherever float64
resolves the payoffs, in exact mode everywhere.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest

from lctgames.equilibria import nash_equilibria, regret
from lctgames.games import MatrixGame

EPS_PD = Fraction(1, 10**8)

#: name -> (A, B); numbers are exact (ints, or strings of fractions).
CORPUS: dict[str, tuple[list, list]] = {
    # --- QuantEcon's test suite -------------------------------------------------------
    "quantecon 3x2 (von Stengel 2007)": ([[3, 3], [2, 5], [0, 6]], [[3, 2], [2, 6], [3, 1]]),
    "quantecon 3x2 degenerate": ([[3, 3], [2, 5], [0, 6]], [[3, 3], [2, 6], [3, 1]]),
    "quantecon 3x2 continuum": ([[1, -1], [-1, 1], [0, 0]], [[1, 0], [0, 0], [0, 0]]),
    "quantecon lemke-howson cycling (row index)": (
        [[0, 0, 0], [0, 1, 1], [1, 1, 0]],
        [[1, 1, 0], [0, 1, 0], [1, 0, 2]],
    ),
    "quantecon lemke-howson cycling (variable index)": (
        [[0, 0, 0], [1, 0, 1], [0, 1, 1]],
        [[0, 0, 2], [1, 1, 0], [0, 1, 0]],
    ),
    "quantecon epsilon prisoner's dilemma": (
        [[1, -2], [1 + EPS_PD, 0]],
        [[1, 1 + EPS_PD], [-2, 0]],
    ),
    "quantecon matching pennies": ([[1, -1], [-1, 1]], [[-1, 1], [1, -1]]),
    "quantecon prisoner's dilemma": ([[1, -2], [3, 0]], [[1, 3], [-2, 0]]),
    "quantecon battle of the sexes": ([[3, 1], [0, 2]], [[2, 0], [1, 3]]),
    # --- nashpy's test suite ----------------------------------------------------------
    "nashpy 4x3": (
        [[160, 205, 44], [175, 180, 45], [201, 204, 50], [120, 207, 49]],
        [[2, 2, 2], [1, 0, 0], [3, 4, 1], [4, 1, 2]],
    ),
    "nashpy 2x2 coordination": ([[2, 1], [0, 2]], [[2, 0], [1, 2]]),
    "nashpy rock-paper-scissors": (
        [[0, 1, -1], [-1, 0, 1], [1, -1, 0]],
        [[0, -1, 1], [1, 0, -1], [-1, 1, 0]],
    ),
    "nashpy 2x2": ([[1, 0], [-2, 3]], [[3, 2], [-1, 0]]),
    "nashpy 2x3": ([[1, 0, 2], [-2, 3, 9]], [[3, 2, 1], [-1, 0, 2]]),
    "nashpy 3x2": ([[1, 0], [-2, 3], [2, 1]], [[3, 2], [-1, 0], [5, 2]]),
    "nashpy zero-sum 3x3": (
        [[0, 1, -1], [1, 0, 1], [-1, 1, 0]],
        [[0, -1, 1], [-1, 0, -1], [1, -1, 0]],
    ),
    # --- Gambit's tests and catalog (contrib/games) -----------------------------------
    "gambit deg1": ([[1, 3, 2], [2, 2, 2], [3, 1, 2]], [[1, 2, 3], [3, 2, 1], [2, 2, 2]]),
    "gambit deg2": ([[1, 3, 2], [2, 2, 2], [3, 1, 2]], [[2, 2, 2], [1, 2, 3], [3, 2, 1]]),
    "gambit todd1": (
        [[8, -4, 8], [6, 3, 6], [12, 0, 0], [0, 0, 12], [0, 4, 0]],
        [[4, 0, 0], [0, 0, 4], [0, 4, 0], [0, 4, 0], [0, 1, 0]],
    ),
    "gambit todd2": (
        [[8, -4, 8], [6, 1, 6], [12, 0, 0], [0, 0, 12], [0, 4, 0]],
        [[4, 0, 0], [0, 0, 4], [0, 4, 0], [0, 4, 0], [0, 1, 0]],
    ),
    "gambit todd3": (
        [
            [1, 0, 0, 0],
            [0, 1, 0, 0],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            ["2/7", "2/7", "2/7", "2/7"],
            ["3/19", "6/19", "6/19", "6/19"],
            ["7/38", "7/38", "7/19", "7/19"],
        ],
        [
            [1, 0, 0, 0],
            [1, 0, 0, 0],
            [1, 0, 0, 0],
            [1, 0, 0, 0],
            [0, 1, 0, 0],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
        ],
    ),
    "gambit winkels (12 extreme equilibria)": (
        [[1, 3], [1, 3], [3, 1], [3, 1], ["5/2", "5/2"], ["5/2", "5/2"]],
        [[1, 2], [0, -1], [-2, 2], [4, -1], [-1, 6], [6, -1]],
    ),
    "gambit yamamoto": (
        [[1, 0, -9], [0, 0, -7], [-9, -7, -7]],
        [[1, 0, -9], [0, 0, -7], [-9, -6, -7]],
    ),
    "gambit e02 (Selten)": ([[1, 1], [0, 0], [0, 2]], [[1, 1], [2, 3], [2, 0]]),
    "gambit sh3 (Wilson, inaccessible)": (
        [[0, 3, 0], [2, 2, 0], [3, 0, 1]],
        [[0, 2, 3], [3, 2, 0], [0, 0, 1]],
    ),
    "gambit vd (burning a dollar)": (
        [[2, 2, -1, -1], [-1, -1, 0, 0], [3, 0, 3, 0], [0, 1, 0, 1]],
        [[1, 1, 0, 0], [0, 0, 3, 3], [1, 0, 1, 0], [0, 3, 0, 3]],
    ),
    "gambit perfect1": (
        [[3, "3/2", 0], [0, 2, 0], [0, "3/2", 3]],
        [[1, 1, 1], [0, 2, 0], [1, 1, 1]],
    ),
    "gambit coordination 4x4": (np.eye(4, dtype=int).tolist(), np.eye(4, dtype=int).tolist()),
    "gambit all-zero 2x2": ([[0, 0], [0, 0]], [[0, 0], [0, 0]]),
    "gambit mixdom (zero-sum 4x4)": (
        [[6, 2, 1, 4], [7, 1, 2, 5], [5, 4, 6, 7], [1, 3, 7, 2]],
        [[-6, -2, -1, -4], [-7, -1, -2, -5], [-5, -4, -6, -7], [-1, -3, -7, -2]],
    ),
    "gambit oneill (zero-sum 4x4)": (
        [[1, -1, -1, -1], [-1, -1, 1, 1], [-1, 1, -1, 1], [-1, 1, 1, -1]],
        [[-1, 1, 1, 1], [1, 1, -1, -1], [1, -1, 1, -1], [1, -1, -1, 1]],
    ),
}

STENGEL_A = [
    [9504, -660, 19976, -20526, 1776, -8976],
    [-111771, 31680, -130944, 168124, -8514, 52764],
    [397584, -113850, 451176, -586476, 29216, -178761],
    [171204, -45936, 208626, -263076, 14124, -84436],
    [1303104, -453420, 1227336, -1718376, 72336, -461736],
    [737154, -227040, 774576, -1039236, 48081, -300036],
]
STENGEL_B = [
    [72336, 48081, 29216, 14124, 1776, -8514],
    [-461736, -300036, -178761, -84436, -8976, 52764],
    [1227336, 774576, 451176, 208626, 19976, -130944],
    [-1718376, -1039236, -586476, -263076, -20526, 168124],
    [1303104, 737154, 397584, 171204, 9504, -111771],
    [-453420, -227040, -113850, -45936, -660, 31680],
]
#: von Stengel (1999): the 6 x 6 game with 75 equilibria (Gambit's stengel.nfg) and the
#: degenerate variants made by duplicating a column or a row.
HARD: dict[str, tuple[list, list]] = {
    "von Stengel 6x6 (75 equilibria)": (STENGEL_A, STENGEL_B),
    "von Stengel 6x7 (column duplicated)": (
        [row + row[:1] for row in STENGEL_A],
        [row + row[:1] for row in STENGEL_B],
    ),
    "von Stengel 7x6 (row duplicated)": (STENGEL_A + STENGEL_A[2:3], STENGEL_B + STENGEL_B[2:3]),
}
#: A degenerate 6 x 6 game (payoffs 0..1) with two near ties of 1e-8: the pivoting
#: engine's tableaux, updated along the search, carried more rounding than a basis's own
#: band and it listed 76 "equilibria" (infeasible bases, label sets of no vertex) where
#: there are 30; every basis found is now solved afresh.
_T8 = Fraction(1, 10**8)
HARD["near ties 1e-8, degenerate 6x6 (pivot drift)"] = (
    [[0, 1, 1, 1, 1, 1], [0, 1, 1, 0, 1, 1], [0, 1, 1, 1, 0, 0],
     [1, -_T8, 0, 0, 0, 0], [1, 0, 0, 1, 0, 0], [0, 1, 0, 0, 1, 0]],
    [[1, 1 + _T8, 1, 0, 1, 0], [0, 0, 0, 0, 0, 1], [1, 0, 1, 0, 1, 0],
     [0, 0, 1, 1, 1, 1], [0, 0, 0, 1, 0, 0], [1, 1, 0, 1, 0, 0]],
)  # fmt: skip
#: Near ties that one basis's band reads as ties while a better-conditioned basis of the
#: same point resolves them: the wider label set was kept as a vertex of its own and
#: gave an equilibrium of regret 2**-23 (the symmetric game, which hypothesis found) and
#: equilibria of regret 1e-8 and 5e-9, one listed twice (the 3 x 3 game: 2, not 5).
_F23 = Fraction(1, 2**23)
_W = [[0, -1, _F23], [_F23, 0, _F23], [_F23, _F23, _F23]]
HARD["near tie 2**-23, symmetric 3x3 (a wide band's label)"] = (
    _W,
    [[_W[j][i] for j in range(3)] for i in range(3)],  # B = A.T
)
HARD["near ties 1e-8, 3x3 (a wide band's label)"] = (
    [[1, 1, 0], [0, 1 - _T8, 0], [1, 0, -_T8]],
    [[1, -_T8, 1], [1 + _T8, 0, 0], [0, 1, 1]],
)
for _k in (8, 10, 12):
    _e = Fraction(1, 10**_k)
    CORPUS[f"near tie 1e-{_k}"] = ([[1, 0], [1 - _e, 0]], [[1, 0], [0, 1]])
    CORPUS[f"near tie 1e-{_k}, 3x3"] = (
        [[1, 0, 2], [1 - _e, 0, 2], [0, 1, 0]],
        [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
    )
#: Gambit's large-payoff game (a chance move between payoffs of 1e19 and +-1), reduced
#: to its strategic form: payoffs of 5e18 with differences of 1/2 that float64 drops.
LARGE = (
    [[Fraction(10**19 - 1, 2), 1], [Fraction(-1, 2), 5 * 10**18]],
    [[Fraction(1 - 10**19, 2), -1], [Fraction(1, 2), -5 * 10**18]],
)


def fractions(M) -> list[list[Fraction]]:
    return [[Fraction(v) for v in row] for row in M]


def float_game(A, B) -> MatrixGame:
    return MatrixGame(
        np.array([[float(Fraction(v)) for v in r] for r in A]),
        np.array([[float(Fraction(v)) for v in r] for r in B]),
    )


# ---------------------------------------------------------------------------------------
# The reference: every basis solved over Fraction (slow, independent of the engine)


def _solve(M: list[list[Fraction]], b: list[Fraction]) -> list[Fraction] | None:
    """Gaussian elimination with partial pivoting on nonzero entries, over Fraction."""
    n = len(M)
    T = [row[:] + [bi] for row, bi in zip(M, b, strict=True)]
    for c in range(n):
        piv = next((r for r in range(c, n) if T[r][c] != 0), None)
        if piv is None:
            return None
        T[c], T[piv] = T[piv], T[c]
        for r in range(n):
            if r != c and T[r][c] != 0:
                f = T[r][c] / T[c][c]
                T[r] = [x - f * y for x, y in zip(T[r], T[c], strict=True)]
    return [T[i][n] / T[i][i] for i in range(n)]


def _polytope(M: list[list[Fraction]]) -> dict[tuple, frozenset]:
    """Vertices ``z`` (d coordinates) of ``{z >= 0 : M.T z <= 1}`` -> tight labels."""
    d, k = len(M), len(M[0])
    out = {tuple([Fraction(0)] * d): frozenset(range(d))}
    for s in range(1, min(d, k) + 1):
        for S in itertools.combinations(range(d), s):
            for C in itertools.combinations(range(k), s):
                x = _solve([[M[i][j] for i in S] for j in C], [Fraction(1)] * s)
                if x is None or min(x) < 0:
                    continue
                z = [Fraction(0)] * d
                for i, v in zip(S, x, strict=True):
                    z[i] = v
                load = [sum(M[i][j] * z[i] for i in range(d)) for j in range(k)]
                if max(load) > 1:
                    continue
                labels = {i for i in range(d) if z[i] == 0} | {
                    d + j for j in range(k) if load[j] == 1
                }
                out[tuple(z)] = frozenset(labels)
    return out


def reference_equilibria(A, B) -> set[tuple[tuple[Fraction, ...], tuple[Fraction, ...]]]:
    """Every extreme Nash equilibrium of ``(A, B)`` in rational arithmetic."""
    A, B = fractions(A), fractions(B)
    m, n = len(A), len(A[0])

    def positive(M):
        lo = min(min(r) for r in M)
        return [[x - lo + 1 for x in r] for r in M]

    P = _polytope(positive(B))  # x in R^m: labels i (x_i = 0), m + j (column j best)
    AT = [list(c) for c in zip(*positive(A), strict=True)]
    Q = _polytope(AT)  # y in R^n: labels j (y_j = 0), n + i (row i best)
    full = frozenset(range(m + n))
    out = set()
    for x, lx in P.items():
        if not any(x):
            continue
        for y, ly in Q.items():
            if any(y) and lx | {(j + m) if j < n else (j - n) for j in ly} == full:
                sx, sy = sum(x), sum(y)
                out.add((tuple(v / sx for v in x), tuple(v / sy for v in y)))
    return out


def exact_regret(A, B, p, q) -> Fraction:
    A, B = fractions(A), fractions(B)
    Aq = [sum(a * y for a, y in zip(row, q, strict=True)) for row in A]
    pB = [sum(B[i][j] * p[i] for i in range(len(p))) for j in range(len(q))]
    return max(
        max(Aq) - sum(x * v for x, v in zip(p, Aq, strict=True)),
        max(pB) - sum(v * y for v, y in zip(pB, q, strict=True)),
    )


_TRUTH: dict[str, set] = {}


def truth(name: str, A, B) -> set:
    if name not in _TRUTH:
        _TRUTH[name] = reference_equilibria(A, B)
    return _TRUTH[name]


def same_profiles(eqs, exact: set, atol: float = 1e-6) -> bool:
    """A one-to-one match of the float equilibria with the exact ones, within ``atol``
    (float64 gives von Stengel's ill-conditioned game about 8 digits)."""
    left = [(np.array([float(v) for v in p]), np.array([float(v) for v in q])) for p, q in exact]
    if len(left) != len(eqs):
        return False
    for e in eqs:
        close = [np.allclose(p, e.p, atol=atol) and np.allclose(q, e.q, atol=atol) for p, q in left]
        if not any(close):
            return False
        left.pop(close.index(True))
    return True


ALL = {**CORPUS, **HARD}
RUNS = [
    {},
    {"engine": "qhull"},
    {"engine": "pivot"},
    {"engine": "exhaustive"},
    {"max_seconds": 1000.0},
    {"max_vertices": 10**9},
    {"engine": "pivot", "max_seconds": 1000.0},
]


def test_the_corpus_has_every_source():
    sources = {name.split()[0] for name in ALL}
    assert {"quantecon", "nashpy", "gambit", "von", "near"} <= sources
    assert len(ALL) >= 40


@pytest.mark.parametrize("name", list(ALL))
def test_reference_equilibria_are_exact_equilibria(name):
    A, B = ALL[name]
    t = truth(name, A, B)
    assert t, "every game has an equilibrium"
    for p, q in t:
        assert exact_regret(A, B, p, q) == 0
        assert sum(p) == 1 and sum(q) == 1 and min(p) >= 0 and min(q) >= 0


@pytest.mark.parametrize(
    "run", RUNS, ids=lambda r: ",".join(f"{k}={v}" for k, v in r.items()) or "default"
)
@pytest.mark.parametrize("name", list(ALL))
def test_every_engine_and_budget_finds_the_exact_set(name, run):
    A, B = ALL[name]
    eqs = nash_equilibria(float_game(A, B), **run)
    assert eqs.complete
    assert same_profiles(eqs, truth(name, A, B))
    for e in eqs:
        assert regret(eqs.game, e.p, e.q) <= 1e-9 * max(1.0, float(np.ptp(eqs.game.A)))


@pytest.mark.parametrize("name", list(ALL))
def test_exact_mode_finds_the_exact_set_as_fractions(name):
    A, B = ALL[name]
    eqs = nash_equilibria(float_game(A, B), exact=True, payoffs=(A, B))
    assert eqs.exact and eqs.complete
    assert {(e.p_exact, e.q_exact) for e in eqs} == truth(name, A, B)
    data = eqs.to_dict()["equilibria"]
    assert all(isinstance(x, str) for d in data for x in d["p_exact"] + d["q_exact"])


def test_von_stengel_counts():
    six = nash_equilibria(float_game(*HARD["von Stengel 6x6 (75 equilibria)"]))
    assert len(six) == 75 and len(six.components) == 75 and not six.degenerate
    for name in ("von Stengel 6x7 (column duplicated)", "von Stengel 7x6 (row duplicated)"):
        for run in RUNS:
            eqs = nash_equilibria(float_game(*HARD[name]), **run)
            assert eqs.degenerate and eqs.complete
            assert len(eqs.components) == 75, (name, run)
    seven = nash_equilibria(float_game(*HARD["von Stengel 6x7 (column duplicated)"]))
    assert len(seven) == 113


def test_epsilon_prisoners_dilemma_has_one_nondegenerate_equilibrium():
    A, B = CORPUS["quantecon epsilon prisoner's dilemma"]
    for run in RUNS:
        eqs = nash_equilibria(float_game(A, B), **run)
        assert len(eqs) == 1 and not eqs.degenerate
        assert eqs[0].p.tolist() == [0.0, 1.0] and eqs[0].q.tolist() == [0.0, 1.0]


@pytest.mark.parametrize("k", [8, 10, 12])
def test_near_ties_give_three_extreme_equilibria_under_every_engine(k):
    A, B = CORPUS[f"near tie 1e-{k}"]
    counts = {len(nash_equilibria(float_game(A, B), **run)) for run in RUNS}
    assert counts == {3}


def test_payoffs_beyond_float_resolution():
    A, B = LARGE
    g = float_game(A, B)
    # float64 keeps 5e18 and drops the halves: the float game is another game, solved
    # as such (one equilibrium, with zero regret up to the rounding of 5e18)
    assert len(nash_equilibria(g)) == 1
    eqs = nash_equilibria(g, exact=True, payoffs=(A, B))
    assert eqs.engine == "exact-bases"
    assert any("beyond float64's resolution" in n for n in eqs.notes)
    assert {(e.p_exact, e.q_exact) for e in eqs} == reference_equilibria(A, B)
    (e,) = eqs
    assert e.q_exact == (Fraction(5 * 10**18 - 1, 10**19 - 1), Fraction(5 * 10**18, 10**19 - 1))
    # a difference float64 keeps but the enumeration cannot resolve gets a note
    tiny = MatrixGame([[1.0, 0.0], [1.0 - 2**-52, 0.0]], [[1.0, 0.0], [0.0, 1.0]])
    assert any("below float64's resolution" in n for n in nash_equilibria(tiny).notes)


def test_second_order_near_ties_get_a_note():
    # payoffs 1e-10 apart, and an equilibrium candidate that weighs them by a probability
    # of 1e-10: in the exact game (the decimal payoffs) column 0 falls short of columns 2
    # and 3 by 1e-20 at p = (0, 0, 1e-10, 1 - 1e-10), below float64's resolution, so the
    # float set has that pair (with q = e0) and the exact set does not
    A = [["1", "0", "1", "1"], ["1e-10", "0", "1", "0"], ["1", "1", "1", "1.0000000001"],
         ["1", "0", "1", "1"]]  # fmt: skip
    B = [["1", "1", "1", "1"], ["0", "1", "1", "0"], ["0.9999999999", "0", "1", "1"],
         ["1", "1.0000000001", "1", "1"]]  # fmt: skip
    g = MatrixGame(np.array(A, dtype=float), np.array(B, dtype=float))
    eqs, exact = nash_equilibria(g), nash_equilibria(g, exact=True, payoffs=(A, B))
    assert (len(eqs), len(exact)) == (7, 6)
    assert any("float64 does not resolve the products" in n for n in eqs.notes)
    # exact mode solves every basis and says so, without advising exact mode
    at_binary = nash_equilibria(g, exact=True)
    assert at_binary.engine == "exact-bases"
    assert any("float vertices were not used" in n for n in at_binary.notes)
    assert not any("use exact=True" in n for n in exact.notes + at_binary.notes)
    # payoffs 1e-5 apart are resolved, products and all: no note
    clean = MatrixGame([[1.0, 0.0], [1.0 - 1e-5, 0.0]], [[1.0, 0.0], [0.0, 1.0]])
    assert not any("exact=True" in n for n in nash_equilibria(clean).notes)


def test_near_ties_below_the_rounding_of_a_nearly_singular_basis_get_a_note():
    # rows nearly equal up to 1e-10: the basis of rows 1 and 2 has condition number 1e10,
    # its rounding (1e-4 of the range) cannot tell whether row 0 is violated, and the
    # float set has a point (p = e0, q = (1/2, 1/2, 0)) that is no extreme equilibrium
    A = [[0, 0, 0], [0, -1e-10, 1], [-1e-10, 0, 0]]
    B = [[0, 0, 0], [0, 1e-10, 1], [1, 0, 1 - 1e-10]]
    eqs = nash_equilibria(MatrixGame(A, B))
    assert any("below the regret accepted" in n and "exact=True" in n for n in eqs.notes)
    assert len(nash_equilibria(MatrixGame(A, B), exact=True)) == 4
    # well-conditioned games never get it, integer or not
    rng = np.random.default_rng(0)
    for g in (MatrixGame(rng.integers(0, 4, (5, 5)), rng.integers(0, 4, (5, 5))),
              MatrixGame(rng.normal(size=(6, 6)), rng.normal(size=(6, 6)))):  # fmt: skip
        assert not any("regret accepted" in n for n in nash_equilibria(g).notes)
