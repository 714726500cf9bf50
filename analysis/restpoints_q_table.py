"""Where constant-step Q-learning lands: population against prediction (issue 13).

For ε-greedy stateless Q-learning (thesis Algorithm 1, β = 0.1, γ = 1) on Hawk–Dove
(V = 2, C = 3; mixed ESS at 2/3 hawks) with the learning rate ρ log-spaced from 0.005 to
0.8, and on a 3 x 3 game with an interior ESS at (5/12, 1/4, 1/3) for ρ in {0.8, 0.1,
0.01}, this script runs

* the population: ``--replicates`` populations of ``--agents`` agents under random
  anonymous matching (:func:`lctgames.learning.matching.simulate`) for ``max(3000, 5 run)``
  rounds, ``run = M / (ρ β)`` the settling run; the landing point is the mean mix of the
  second half, with a 95% t-interval over replicates;
* the prediction: the fixed point of the frozen-mix response ``x = F(x)``
  (:func:`lctgames.learning.restpoints.predict`, its default sizes unless ``--learners``), with
  its 95% interval over independent batches;

and prints one row per ρ: landing point, prediction ± half-width, their gap in units of
the combined half-width (``z95``: below 1 means the two intervals overlap), and the Nash
equilibrium.  ``--csv`` writes the rows.

Usage::

    python analysis/restpoints_q_table.py [--agents 2000] [--replicates 4] [--seed 1]
        [--points 8] [--learners N] [--csv analysis/out/restpoints_q.csv]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

from lctgames.games import MatrixGame
from lctgames.games.examples import hawk_dove
from lctgames.learning.learners import QLearner
from lctgames.learning.matching import simulate
from lctgames.learning.restpoints import predict, settling_rounds

G3 = MatrixGame.symmetric([[-1.0, 3.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, -1.0]], ["a", "b", "c"])


def row(game, ne, rho, args, seed):
    L = QLearner(rho=rho, beta=0.1)
    m = game.shape[0]
    run = settling_rounds(L, m)[1]
    rounds = max(3000, 5 * run)
    t0 = time.perf_counter()
    kw = {} if args.learners is None else {"learners": args.learners}
    pred = predict(game, L, seed=seed, **kw)
    t_pred = time.perf_counter() - t0
    t0 = time.perf_counter()
    traj = simulate(
        game, L, agents=args.agents, rounds=rounds, replicates=args.replicates, seed=seed + 1
    )
    t_pop = time.perf_counter() - t0
    xk = traj.actions[rounds // 2 :].mean(axis=0)
    K = args.replicates
    pop = xk.mean(axis=0)
    pop_hw = stats.t.ppf(0.975, K - 1) * xk.std(axis=0, ddof=1) / math.sqrt(K)
    mix, hw = np.array(pred.mix), np.array(pred.halfwidth)
    z = np.abs(pop - mix) / np.maximum(hw + pop_hw, 1e-12)
    return {
        "game": game.name or "3x3",
        "rho": rho,
        "rounds": rounds,
        "population": pop.tolist(),
        "population_hw": pop_hw.tolist(),
        "predicted": mix.tolist(),
        "predicted_hw": hw.tolist(),
        "z95": float(z.max()),
        "ne": list(ne),
        "limit": list(pred.limit[0].mix) if pred.limit else None,
        "seconds_prediction": t_pred,
        "seconds_population": t_pop,
    }


def fmt(v, k=3):
    return "(" + ", ".join(f"{x:.{k}f}" for x in v) + ")"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--agents", type=int, default=2000)
    p.add_argument("--replicates", type=int, default=4)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--points", type=int, default=8, help="rho values for Hawk-Dove")
    p.add_argument("--learners", type=int, default=None, help="learners per batch")
    p.add_argument("--csv", default=None)
    args = p.parse_args(argv)
    rows = []
    hd = hawk_dove(2.0, 3.0)
    print(
        f"e-greedy Q (beta 0.1, gamma 1), {args.agents} agents x {args.replicates} "
        "replicates; landing = mean mix of the second half (95% t over replicates)"
    )
    print("\nHawk-Dove (V=2, C=3): share of hawks")
    print("   rho   rounds  population        predicted          z95   NE     s(pred) s(pop)")
    for i, rho in enumerate(np.geomspace(0.005, 0.8, args.points)):
        r = row(hd, (2 / 3, 1 / 3), float(rho), args, args.seed + 10 * i)
        rows.append(r)
        print(
            f"{rho:6.3f} {r['rounds']:7d}  {r['population'][0]:.4f} ± {r['population_hw'][0]:.4f}"
            f"   {r['predicted'][0]:.4f} ± {r['predicted_hw'][0]:.4f}  {r['z95']:5.2f}  "
            f"0.667  {r['seconds_prediction']:6.1f} {r['seconds_population']:6.1f}",
            flush=True,
        )
    print("\n3x3 game with an interior ESS (5/12, 1/4, 1/3)")
    for i, rho in enumerate((0.8, 0.1, 0.01)):
        r = row(G3, (5 / 12, 1 / 4, 1 / 3), rho, args, args.seed + 100 + 10 * i)
        rows.append(r)
        print(
            f"rho {rho:5.2f}: population {fmt(r['population'], 4)} ± "
            f"{max(r['population_hw']):.4f}; predicted {fmt(r['predicted'], 4)} ± "
            f"{max(r['predicted_hw']):.4f}; z95 {r['z95']:.2f}; ESS {fmt(r['ne'])} "
            f"({r['seconds_prediction']:.1f} s + {r['seconds_population']:.1f} s)",
            flush=True,
        )
    if args.csv:
        path = Path(args.csv)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            for r in rows:
                w.writerow(
                    {
                        k: (v if not isinstance(v, list) else " ".join(map(str, v)))
                        for k, v in r.items()
                    }
                )
        print(f"\nrows written to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
