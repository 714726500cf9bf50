"""Benchmark: lctgames.nash_equilibria against nashpy on random symmetric games.

Prints, per game size, the median time per game of lctgames' vertex enumeration and of
nashpy's vertex and support enumeration (run in the same process), their ratio, and how
many equilibria each found.  Usage: ``python analysis/bench_equilibria.py [--games 5]``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from lctgames.equilibria import nash_equilibria
from lctgames.games import MatrixGame


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=5, help="random games per size")
    ap.add_argument("--sizes", default="3,6,8", help="comma-separated game sizes")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    print(
        f"{'n':>3} {'lctgames':>10} {'nashpy vertex':>14} {'ratio':>7} "
        f"{'nashpy support':>15} {'ratio':>7}  equilibria (lct / vertex / support)"
    )
    for n in (int(s) for s in args.sizes.split(",")):
        t_l, t_v, t_s, counts = [], [], [], []
        for _ in range(args.games):
            g = MatrixGame.symmetric(rng.random((n, n)))
            ng = g.to_nashpy()
            tl, eq = timed(lambda g=g: nash_equilibria(g))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tv, v = timed(lambda ng=ng: list(ng.vertex_enumeration()))
                ts, s = (
                    timed(lambda ng=ng: list(ng.support_enumeration())) if n <= 8 else (np.nan, [])
                )
            t_l.append(tl)
            t_v.append(tv)
            t_s.append(ts)
            counts.append(f"{len(eq)}/{len(v)}/{len(s)}")
        ml, mv, ms = np.median(t_l), np.median(t_v), np.median(t_s)
        print(
            f"{n:>3} {ml * 1e3:>8.2f}ms {mv * 1e3:>12.2f}ms {mv / ml:>6.1f}x "
            f"{ms * 1e3:>13.2f}ms {ms / ml:>6.1f}x  {' '.join(counts)}"
        )


if __name__ == "__main__":
    main()
