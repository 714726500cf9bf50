"""Benchmark: what the predicted rest point costs next to the run it is compared with.

Issue 13 asks the prediction of ``lctgames check`` to stay modest (a second or two at the
default settings).  For each learner on Hawk–Dove (2 methods) and on a 3-method game, this
times :func:`lctgames.learning.restpoints.predict` and the population run of ``check`` at its
default settings (1000 agents x 4 replicates x 2000 rounds, :func:`lctgames.learning.matching.
simulate`) in the same process, best of ``--repeat``, and prints both and their ratio
(prediction / run).  For constant-step Q-learning the prediction's cost grows with the
settling run ``M / (ρ β)``, so it is also timed for smaller ρ.  The machine may be shared:
the load average is printed before and after.

Usage::

    python analysis/bench_restpoints.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from lctgames.games import MatrixGame
from lctgames.games.examples import hawk_dove
from lctgames.learning.learners import ErevRoth, FictitiousPlay, QLearner, StochasticFictitiousPlay
from lctgames.learning.matching import simulate
from lctgames.learning.restpoints import predict

G3 = MatrixGame.symmetric([[-1.0, 3.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, -1.0]], ["a", "b", "c"])


def best(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args(argv)
    print(f"load average before: {os.getloadavg()}")
    cases = [
        ("q rho=0.1 beta=0.1 (default)", QLearner()),
        ("q rho=0.8 beta=0.1", QLearner(rho=0.8)),
        ("q rho=0.01 beta=0.1", QLearner(rho=0.01)),
        ("q boltzmann tau=0.1", QLearner(choice="boltzmann")),
        ("sfp tau=0.1", StochasticFictitiousPlay()),
        ("fp", FictitiousPlay()),
        ("erev-roth", ErevRoth()),
    ]
    print(f"{'game':10s} {'learner':30s} {'predict s':>10s} {'run s':>8s} {'ratio':>7s}")
    for gname, game in (("hawk-dove", hawk_dove()), ("3x3", G3)):
        for name, L in cases:
            t_pred = best(lambda L=L, game=game: predict(game, L, seed=1), args.repeat)
            t_run = best(
                lambda L=L, game=game: simulate(
                    game, L, agents=1000, rounds=2000, replicates=4, seed=1
                ),
                1 if name.startswith("q rho=0.01") else args.repeat,
            )
            print(
                f"{gname:10s} {name:30s} {t_pred:10.2f} {t_run:8.2f} {t_pred / t_run:7.2f}",
                flush=True,
            )
    print(f"load average after: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
