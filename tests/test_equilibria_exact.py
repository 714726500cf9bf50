"""Exact mode: rational equilibria checked against lrsnash and pygambit's rational enummixed.

lrsnash (lrslib, Debian package ``lrslib``) is the C reference for two-player
enumeration in exact arithmetic; tests that need it skip with the reason when it is not
on PATH.  The corpus of the peers' games is checked in test_equilibria_corpus.py against
a brute-force rational enumeration; here the same games and random ones (nondegenerate
integer payoffs 0..999, degenerate payoffs 0..3, duplicated strategies) are compared with
the two independent implementations.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from test_equilibria_corpus import ALL, float_game

from lctgames.equilibria import nash_equilibria
from lctgames.equilibria.exact import exact_payoffs, fraction_text, solve_integer
from lctgames.games import MatrixGame

LRSNASH = shutil.which("lrsnash")
needs_lrsnash = pytest.mark.skipif(
    LRSNASH is None, reason="lrsnash is not installed (Debian/Ubuntu: apt-get install lrslib)"
)


def integer_game(A, B) -> tuple[list[list[int]], list[list[int]]]:
    """Positive integer payoffs with the same equilibria (lrsnash wants integers)."""
    out = []
    for M in (A, B):
        F = [[Fraction(v) for v in row] for row in M]
        lo = min(min(r) for r in F)
        den = 1
        for r in F:
            for x in r:
                den = den * x.denominator // np.gcd(den, x.denominator)
        out.append([[int((x - lo) * den) + 1 for x in r] for r in F])
    return out[0], out[1]


def lrsnash_equilibria(A, B, timeout: float = 120) -> set:
    """Extreme equilibria as printed by lrsnash: blocks of player-2 lines ("2 q... v")
    and player-1 lines ("1 p... v"), each block standing for all their pairs."""
    Ai, Bi = integer_game(A, B)
    m, n = len(Ai), len(Ai[0])
    text = f"{m} {n}\n\n" + "\n".join(" ".join(map(str, r)) for r in Ai)
    text += "\n\n" + "\n".join(" ".join(map(str, r)) for r in Bi) + "\n"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "game.txt"
        path.write_text(text)
        out = subprocess.run(
            [LRSNASH, str(path)], capture_output=True, text=True, timeout=timeout, check=True
        ).stdout
    found = set()
    ps: list = []
    qs: list = []
    for line in out.splitlines() + [""]:
        parts = line.split()
        if parts and parts[0] == "1":
            ps.append(tuple(Fraction(v) for v in parts[1 : 1 + m]))
        elif parts and parts[0] == "2":
            if ps:  # a new block
                found |= {(p, q) for p in ps for q in qs}
                ps, qs = [], []
            qs.append(tuple(Fraction(v) for v in parts[1 : 1 + n]))
        elif not parts and (ps or qs):
            found |= {(p, q) for p in ps for q in qs}
            ps, qs = [], []
    return found


def gambit_rational(A, B) -> set:
    gbt = pytest.importorskip("pygambit", reason="pygambit gives the rational cross-check")
    Ai, Bi = integer_game(A, B)
    g = gbt.Game.from_arrays(np.array(Ai, dtype=object), np.array(Bi, dtype=object))
    players = list(g.players)
    out = set()
    for eq in gbt.nash.enummixed_solve(g, rational=True).equilibria:
        p = tuple(Fraction(str(eq[s])) for s in players[0].strategies)
        q = tuple(Fraction(str(eq[s])) for s in players[1].strategies)
        out.add((p, q))
    return out


def exact_set(A, B) -> set:
    eqs = nash_equilibria(float_game(A, B), exact=True, payoffs=(A, B))
    assert eqs.exact and eqs.complete
    return {(e.p_exact, e.q_exact) for e in eqs}


def random_games(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for k in range(count):
        m, n = (int(v) for v in rng.integers(2, 7, 2))
        hi = (1000, 4, 2)[k % 3]  # nondegenerate, degenerate, very degenerate
        A, B = rng.integers(0, hi, (m, n)), rng.integers(0, hi, (m, n))
        if k % 4 == 3:  # a duplicated row
            A, B = np.vstack([A, A[:1]]), np.vstack([B, B[:1]])
        yield A.tolist(), B.tolist()


@needs_lrsnash
def test_lrsnash_reader_on_a_known_game():
    # von Stengel's 3 x 2 example: (1,0,0)x(1,0), (4/5,1/5,0)x(2/3,1/3), (0,1/3,2/3)x(1/3,2/3)
    got = lrsnash_equilibria([[3, 3], [2, 5], [0, 6]], [[3, 2], [2, 6], [3, 1]])
    F = Fraction
    assert got == {
        ((F(1), F(0), F(0)), (F(1), F(0))),
        ((F(4, 5), F(1, 5), F(0)), (F(2, 3), F(1, 3))),
        ((F(0), F(1, 3), F(2, 3)), (F(1, 3), F(2, 3))),
    }


@needs_lrsnash
@pytest.mark.parametrize("name", list(ALL))
def test_exact_mode_equals_lrsnash_on_the_corpus(name):
    A, B = ALL[name]
    assert exact_set(A, B) == lrsnash_equilibria(A, B)


@needs_lrsnash
def test_exact_mode_equals_lrsnash_on_random_and_degenerate_games():
    for A, B in random_games(60, seed=11):
        assert exact_set(A, B) == lrsnash_equilibria(A, B), (A, B)


def test_exact_mode_equals_gambit_rational_on_random_and_degenerate_games():
    for A, B in random_games(60, seed=12):
        assert exact_set(A, B) == gambit_rational(A, B), (A, B)


def test_exact_mode_on_larger_games_certifies_the_float_vertices():
    rng = np.random.default_rng(3)
    A, B = rng.integers(0, 1000, (2, 9, 9)).tolist()
    eqs = nash_equilibria(float_game(A, B), exact=True)
    assert eqs.engine.endswith("+exact") and eqs.complete
    F = [[Fraction(v) for v in r] for r in A], [[Fraction(v) for v in r] for r in B]
    for e in eqs:
        # the exact profile is an exact equilibrium: every used strategy is a best reply
        Aq = [sum(a * y for a, y in zip(r, e.q_exact, strict=True)) for r in F[0]]
        pB = [sum(F[1][i][j] * e.p_exact[i] for i in range(9)) for j in range(9)]
        assert all(Aq[i] == max(Aq) for i in e.support[0])
        assert all(pB[j] == max(pB) for j in e.support[1])
        assert e.payoffs_exact[0] == max(Aq)
        np.testing.assert_allclose(e.p, [float(x) for x in e.p_exact], atol=1e-12)


def test_exact_json_carries_fractions_as_strings_beside_the_floats():
    hd = MatrixGame.symmetric([[-1, 2], [0, 1]], ["hawk", "dove"])
    data = nash_equilibria(hd, exact=True).to_dict()
    assert data["exact"] is True
    sym = [d for d in data["equilibria"] if d["symmetric"]]
    assert sym[0]["p_exact"] == ["1/2", "1/2"] and sym[0]["p"] == [0.5, 0.5]
    assert sym[0]["payoffs_exact"] == ["1/2", "1/2"]
    assert "p_exact" not in nash_equilibria(hd).to_dict()["equilibria"][0]


def test_float_payoffs_are_taken_at_their_binary_value():
    g = MatrixGame([[0.1, 0.0], [0.0, 0.2]], [[0.2, 0.0], [0.0, 0.1]])
    eqs = nash_equilibria(g, exact=True)
    mixed = [e for e in eqs if not e.pure][0]
    a, b = Fraction(0.1), Fraction(0.2)
    assert mixed.q_exact == (b / (a + b), a / (a + b))  # binary 0.1 and 0.2, not 1/10, 1/5
    dec = nash_equilibria(
        g, exact=True, payoffs=([["0.1", 0], [0, "0.2"]], [["0.2", 0], [0, "0.1"]])
    )
    assert [e for e in dec if not e.pure][0].q_exact == (Fraction(2, 3), Fraction(1, 3))


def test_exact_inputs_are_checked():
    with pytest.raises(ValueError, match=r"A\[0\]\[1\].*not a rational"):
        exact_payoffs([["1", "x"]], (1, 2), "A")
    with pytest.raises(ValueError, match="2 x 2"):
        exact_payoffs([[1, 2, 3]], (2, 2), "A")
    with pytest.raises(ValueError, match="finite"):
        exact_payoffs([[float("inf"), 0]], (1, 2), "B")
    with pytest.raises(ValueError, match="vertex enumeration"):
        nash_equilibria(MatrixGame(np.eye(2)), exact=True, method="support")


def test_integer_solver_and_fraction_text():
    num, den = solve_integer([[2, 1], [1, 3]], [1, 1])
    assert [Fraction(v, den) for v in num] == [Fraction(2, 5), Fraction(1, 5)]
    assert solve_integer([[1, 2], [2, 4]], [1, 1]) is None
    rng = np.random.default_rng(0)
    for _ in range(20):
        M = rng.integers(-9, 10, (4, 4))
        b = rng.integers(-9, 10, 4)
        sol = solve_integer(M.tolist(), b.tolist())
        if sol is None:
            assert round(np.linalg.det(M)) == 0
            continue
        x = [Fraction(v, sol[1]) for v in sol[0]]
        assert [sum(M[i][j] * x[j] for j in range(4)) for i in range(4)] == b.tolist()
    assert fraction_text(Fraction(-6, 4)) == "-3/2"


def test_cli_exact_prints_fractions_and_json_strings(tmp_path, cli):
    import json

    path = tmp_path / "hd.json"
    path.write_text('{"methods": ["hawk", "dove"], "A": [[-0.5, 2], [0, 1]]}')
    code, out, _ = cli("equilibria", path, "--exact")
    assert code == 0 and "exact equilibria (rational arithmetic)" in out
    assert "row (hawk 2/3, dove 1/3)" in out  # -0.5 read as -1/2 from the file's text
    code, out, _ = cli("equilibria", path, "--exact", "--json")
    data = json.loads(out)
    assert data["exact"] is True
    assert ["2/3", "1/3"] in [d["p_exact"] for d in data["equilibria"]]


def test_cli_reads_json_integers_beyond_float_resolution(tmp_path, cli):
    import json

    path = tmp_path / "large.json"
    path.write_text(
        '{"A": [[9999999999999999999, 2], [-1, 10000000000000000000]],'
        ' "B": [[-9999999999999999999, -2], [1, -10000000000000000000]]}'
    )
    code, out, err = cli("equilibria", path)
    assert code == 0 and "beyond float64's resolution" in err and "--exact" in err
    code, out, err = cli("equilibria", path, "--exact", "--json")
    assert code == 0 and "warning" not in err
    (eq,) = json.loads(out)["equilibria"]
    # the exact game's row player is indifferent at q, exactly
    A = [[Fraction(9999999999999999999), Fraction(2)], [Fraction(-1), Fraction(10**19)]]
    q = [Fraction(v) for v in eq["q_exact"]]
    assert A[0][0] * q[0] + A[0][1] * q[1] == A[1][0] * q[0] + A[1][1] * q[1]


def test_cli_nfg_fractions_are_exact(tmp_path, cli):
    import json

    text = (
        'NFG 1 R "thirds" { "1" "2" }\n\n{ { "a" "b" } { "x" "y" } }\n""\n\n'
        '{\n{ "" 1/3, 0 }\n{ "" 0, 1 }\n{ "" 0, 2/7 }\n{ "" 1, 0 }\n}\n1 2 3 4\n'
    )
    path = tmp_path / "thirds.nfg"
    path.write_text(text)
    code, out, _ = cli("equilibria", path, "--exact", "--json")
    assert code == 0
    data = json.loads(out)
    ref = nash_equilibria(
        MatrixGame([[1 / 3, 0.0], [0.0, 1.0]], [[0.0, 2 / 7], [1.0, 0.0]]),
        exact=True,
        payoffs=([["1/3", 0], [0, 1]], [[0, "2/7"], [1, 0]]),
    )
    assert sorted(d["p_exact"] for d in data["equilibria"]) == sorted(
        [fraction_text(x) for x in e.p_exact] for e in ref
    )
