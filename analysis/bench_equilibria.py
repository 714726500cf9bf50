"""Benchmark: lctgames.nash_equilibria against QuantEcon and Gambit on the same games.

For each size n and kind of game, the same n x n bimatrix games are solved in this one
process by

- lctgames ``nash_equilibria`` (complete: extreme equilibria and maximal Nash subsets),
- QuantEcon ``vertex_enumeration`` (qhull on both polytopes; assumes a nondegenerate
  game, so on degenerate games its count can differ),
- pygambit's float ``enummixed`` (only up to ``--gambit-max-n``: it is slow).

Kinds: "random" (uniform payoffs, nondegenerate) and "degenerate" (integer payoffs in
{0, 1, 2}: ties everywhere).  It prints the median time per game, the ratios
lctgames / QuantEcon and lctgames / Gambit (below 1: lctgames is faster) and the median
equilibrium counts, plus for lctgames how many games each engine solved.  Each game goes
through every solver before the next game (so that the machine's load affects them
alike), timed as the best of ``--repeat`` runs; the ratio is the median of the per-game
ratios.

``--agreement N`` instead compares lctgames with Gambit's *rational* enummixed on N
small random games (2-6 strategies, half of them degenerate) and prints how many agree.

Usage::

    pip install -e ".[bench,gambit]"
    python analysis/bench_equilibria.py --sizes 4,6,8,10,12,14,16 --games 5
    python analysis/bench_equilibria.py --agreement 1000
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from lctgames.equilibria import nash_equilibria
from lctgames.games import MatrixGame


def best_time(fn, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def make_game(kind: str, n: int, rng) -> MatrixGame:
    if kind == "random":
        return MatrixGame(rng.random((n, n)), rng.random((n, n)))
    return MatrixGame(rng.integers(0, 3, (n, n)), rng.integers(0, 3, (n, n)))


def solvers(gambit_max_n: int):
    """The peers that are installed: name -> (function of a MatrixGame, max n)."""
    out = {}
    try:
        from quantecon.game_theory import NormalFormGame, Player, vertex_enumeration

        def qe(g):
            game = NormalFormGame((Player(np.array(g.A)), Player(np.array(g.B.T))))
            return len(vertex_enumeration(game))

        qe(MatrixGame(np.eye(2)))  # compile numba before timing
        out["quantecon"] = (qe, 10**9)
    except ImportError:
        print("quantecon not installed (pip install -e '.[bench]'): skipped")
    try:
        import pygambit as gbt

        def gambit(g):
            game = gbt.Game.from_arrays(np.array(g.A), np.array(g.B))
            return len(gbt.nash.enummixed_solve(game, rational=False).equilibria)

        out["gambit-float"] = (gambit, gambit_max_n)
    except ImportError:
        print("pygambit not installed (pip install -e '.[gambit]'): skipped")
    return out


def bench(args) -> None:
    peers = solvers(args.gambit_max_n)
    head = f"{'kind':<10} {'n':>3} {'lctgames':>11} {'eq':>5}  engines"
    for name in peers:
        head += f" | {name:>12} {'eq':>5} {'ratio':>6}"
    print(head)
    rng = np.random.default_rng(args.seed)
    for kind in args.kinds.split(","):
        for n in (int(s) for s in args.sizes.split(",")):
            times = {name: [] for name in ("lctgames", *peers)}
            counts = {name: [] for name in times}
            engines: dict[str, int] = {}
            for _ in range(args.games):
                g = make_game(kind, n, rng)
                # one game at a time through every solver, so that the machine's load
                # affects them alike
                t, eqs = best_time(lambda g=g: nash_equilibria(g), args.repeat)
                assert eqs.complete
                times["lctgames"].append(t)
                counts["lctgames"].append(len(eqs))
                engines[eqs.engine] = engines.get(eqs.engine, 0) + 1
                for name, (fn, max_n) in peers.items():
                    if n > max_n:
                        continue
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        t, c = best_time(lambda g=g, fn=fn: fn(g), args.repeat)
                    times[name].append(t)
                    counts[name].append(c)
            ml = float(np.median(times["lctgames"]))
            line = f"{kind:<10} {n:>3} {ml * 1e3:>9.1f}ms {np.median(counts['lctgames']):>5.0f}  "
            line += ",".join(f"{k}:{v}" for k, v in sorted(engines.items()))
            for name in peers:
                if not times[name]:
                    line += f" | {'-':>12} {'-':>5} {'-':>6}"
                    continue
                mp = float(np.median(times[name]))
                # ratio of the per-game ratios' median: robust to games of unequal size
                ratio = float(np.median(np.array(times["lctgames"]) / np.array(times[name])))
                line += f" | {mp * 1e3:>10.1f}ms {np.median(counts[name]):>5.0f} {ratio:>6.2f}"
            print(line, flush=True)


def agreement(args) -> None:
    from lctgames.gambit import compare_with_gambit

    rng = np.random.default_rng(args.seed)
    agree = degenerate = 0
    t0 = time.perf_counter()
    for k in range(args.agreement):
        m, n = (int(v) for v in rng.integers(2, 7, 2))
        if k % 2:
            g = MatrixGame(rng.integers(0, 3, (m, n)), rng.integers(0, 3, (m, n)))
        else:
            g = MatrixGame(rng.random((m, n)), rng.random((m, n)))
        comp = compare_with_gambit(g, "enummixed", rational=bool(k % 2), tol=1e-6)
        agree += comp.agree
        degenerate += nash_equilibria(g).degenerate
        if not comp.agree:
            print("disagree:", g.A.tolist(), g.B.tolist(), comp.summary())
    print(
        f"{agree} of {args.agreement} games agree with Gambit's enummixed "
        f"({degenerate} degenerate; {time.perf_counter() - t0:.0f} s)"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=5, help="games per size and kind (default 5)")
    ap.add_argument("--sizes", default="4,6,8,10,12,14,16", help="comma-separated sizes n")
    ap.add_argument("--kinds", default="random,degenerate", help="random and/or degenerate")
    ap.add_argument("--repeat", type=int, default=1, help="time each game as best of K runs")
    ap.add_argument("--gambit-max-n", type=int, default=10, help="largest n for Gambit")
    ap.add_argument("--agreement", type=int, default=0, metavar="N", help="agreement check")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    if args.agreement:
        agreement(args)
    else:
        bench(args)


if __name__ == "__main__":
    main()
