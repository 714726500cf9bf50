"""Benchmark: LCT tree construction and evaluation of stationary profiles.

For |M| = 3 and horizons of 4, 5 and 6 conflicts (about 10^4, 10^5 and 10^6 nodes) it
prints the vectorized builder's rate (nodes per second), the time to evaluate all n²
stationary pure profiles (one pass over the tree, and through the general behaviour-
profile evaluator once per profile), the time of one mixed stationary profile, of both
robots' best responses to it (its regret in the extensive game), and the .efg writing
rate.  The baseline, run in the same process, is the plain recursive Python
builder (:func:`lctgames.testing.reference_tree`, one dict per node) and a Python loop
over its leaves for the same evaluations, on the sizes given by ``--baseline-up-to``.

Usage: ``python analysis/bench_tree.py [--conflicts 4,5,6] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lctgames.extensive import (
    CycleModel,
    build_tree,
    expected_payoffs,
    induced_matrix,
    stationary_behaviour,
    stationary_payoffs,
    tree_regret,
)
from lctgames.gambit import efg_text
from lctgames.testing import reference_stationary_payoffs, reference_tree


def best_of(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_model(n: int, seed: int) -> CycleModel:
    """Cycle length 1 for every joint choice (so T = k gives exactly k conflicts); random
    active times and costs."""
    rng = np.random.default_rng(seed)
    act = rng.uniform(0.1, 0.6, (n, n))
    return CycleModel.symmetric(
        [f"m{i}" for i in range(n)], act, 1.0 - act, rng.uniform(0, 0.3, (n, n)), weight=0.3
    )


def python_stationary_pure(nodes, n):
    """Baseline: payoff of each stationary pure profile by scanning every leaf's path."""
    out = np.zeros((2, n, n))
    for d in nodes:
        if d["player"] != -1:
            continue
        path = d["path"]
        a, b = path[0], path[1]
        if all(path[i] == a and path[i + 1] == b for i in range(0, len(path), 2)):
            out[:, a, b] = d["payoffs"]
    return out


def bench_size(model, k, p, q, repeat, baseline) -> str:
    """One table row: horizon of ``k`` conflicts."""
    n = model.n
    t_build, tree = best_of(lambda: build_tree(model, float(k)), repeat)
    t_pass, G = best_of(lambda: induced_matrix(tree), repeat)
    eye = np.eye(n)

    def all_pure_eval():
        return [
            expected_payoffs(tree, stationary_behaviour(tree, eye[a], eye[b]))
            for a in range(n)
            for b in range(n)
        ]

    t_eval, vals = best_of(all_pure_eval, repeat)
    np.testing.assert_allclose(np.array(vals)[:, 0].reshape(n, n), G.A, atol=1e-9)
    t_mixed, mixed = best_of(lambda: stationary_payoffs(tree, p, q), repeat)
    t_efg, text = best_of(lambda: efg_text(tree), 1)
    size = len(text) / 1e6
    t_reg, _ = best_of(lambda: tree_regret(tree, stationary_behaviour(tree, p, q)), repeat)
    line = (
        f"{k:>2} {tree.n_nodes:>9} {t_build * 1e3:>7.1f}ms {tree.n_nodes / t_build:>10.3g} "
        f"{t_pass * 1e3:>15.2f}ms {t_eval * 1e3:>13.1f}ms {t_mixed * 1e3:>7.1f}ms "
        f"{t_reg * 1e3:>7.1f}ms {size / t_efg:>9.1f}"
    )
    if not baseline:
        return line + " | (baseline skipped)"
    t_py, nodes = best_of(lambda: reference_tree(model, float(k)), 1)
    assert len(nodes) == tree.n_nodes
    t_pp, pure = best_of(lambda: python_stationary_pure(nodes, n), 1)
    np.testing.assert_allclose(pure[0], G.A, atol=1e-9)
    t_pm, pm = best_of(lambda: reference_stationary_payoffs(nodes, p, q), 1)
    np.testing.assert_allclose(pm, mixed, rtol=1e-9)
    return line + (
        f" | {t_py * 1e3:>7.0f}ms {t_py / t_build:>6.0f}x {t_pp * 1e3:>7.0f}ms "
        f"{t_pp / t_pass:>6.0f}x {t_pm * 1e3:>7.0f}ms {t_pm / t_mixed:>6.0f}x"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--methods", type=int, default=3, help="|M| (default 3)")
    ap.add_argument("--conflicts", default="4,5,6", help="horizons in conflicts (default 4,5,6)")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    ap.add_argument(
        "--baseline-up-to",
        type=int,
        default=5,
        help="run the pure-Python baseline for horizons up to this many conflicts",
    )
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    n = args.methods
    model = bench_model(n, args.seed)
    p = np.full(n, 1.0 / n)
    q = np.arange(1, n + 1) / (n * (n + 1) / 2)
    print(f"|M| = {n}, cycle length 1, horizon T = k conflicts; best of {args.repeat}")
    head = (
        f"{'k':>2} {'nodes':>9} {'build':>9} {'nodes/s':>10} {'pure n² (1 pass)':>17} "
        f"{'pure n² (eval)':>15} {'mixed':>9} {'regret':>9} {'efg MB/s':>9} | "
        f"{'py build':>9} {'ratio':>7} {'py pure':>9} {'ratio':>7} {'py mixed':>9} {'ratio':>7}"
    )
    print(head)
    for k in (int(s) for s in args.conflicts.split(",")):
        print(bench_size(model, k, p, q, args.repeat, k <= args.baseline_up_to), flush=True)
    # an irregular tree: cycle lengths 0.7..1.6, leaves at many depths (Figure 5.1)
    rng = np.random.default_rng(args.seed + 1)
    L = rng.uniform(0.7, 1.6, (n, n))
    L = (L + L.T) / 2
    act = rng.uniform(0.1, 0.5, (n, n))
    irregular = CycleModel.symmetric(model.methods, act, L - act, np.zeros((n, n)))
    for T in (4.5, 5.6):
        t_build, tree = best_of(lambda T=T: build_tree(irregular, T), args.repeat)
        s = tree.summary()
        print(
            f"irregular T = {T:g}: {tree.n_nodes} nodes, leaves at depths "
            f"{min(s.leaves_by_depth)}..{max(s.leaves_by_depth)}, built in "
            f"{t_build * 1e3:.1f} ms ({tree.n_nodes / t_build:.3g} nodes/s)"
        )


if __name__ == "__main__":
    main()
