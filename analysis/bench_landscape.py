"""The cost of a world's landscape (issue 23's benchmark), against bare simulations.

Usage::

    python analysis/bench_landscape.py [--workers 2] [--agents 10] [--minutes 5] [--trials 5]
        [--step 0.25]

Runs a 3-method foraging landscape (noise, aggression, repel) of the default world: every
mix of the lattice of ``--step`` (15 mixes at 0.25), ``--trials`` trials of ``--minutes``
each, on ``--workers`` local processes, then its analysis (fit, equilibria, bootstrap).
The baseline is the same simulations called one after another in this process with the
fixed-mix selector (no sweep path, no reduction), so the ratio shows what the landscape
adds to the simulations themselves; with two workers it is below 1.  The issue's target:
the 15-mix landscape at 10 robots, 5 trials of 5 minutes, in under 10 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from lctgames.experiments.landscape import run_landscape
from lctgames.learning.population_game import simplex_lattice
from lctgames.sim.foraging import ForagingConfig, simulate
from lctgames.sim.selectors import MixSelector


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--agents", type=int, default=10)
    ap.add_argument("--minutes", type=float, default=5.0)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--step", type=float, default=0.25)
    args = ap.parse_args(argv)
    cfg = ForagingConfig(n_agents=args.agents, minutes=args.minutes)
    mixes = simplex_lattice(3, args.step)

    t0 = time.perf_counter()
    for k, x in enumerate(mixes):
        simulate(cfg, MixSelector(tuple(x)), trials=args.trials, seed=k).event_log()
    bare = time.perf_counter() - t0

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        land = run_landscape(
            "forage", cfg, step=args.step, trials=args.trials, seed=0, workers=args.workers,
            out=Path(tmp) / "landscape.jsonl",
        )  # fmt: skip
        sweep = time.perf_counter() - t0
    t0 = time.perf_counter()
    analysis = land.analyse(weight=0.0, bootstrap=200, seed=0)
    analyse = time.perf_counter() - t0
    total = sweep + analyse
    print(
        f"{len(mixes)} mixes x {args.trials} trials x {args.minutes:g} min at {args.agents} "
        f"robots, {args.workers} workers"
    )
    print(f"{'bare simulations (1 process)':34s} {bare:8.1f} s")
    print(f"{'landscape runs (sweep path)':34s} {sweep:8.1f} s   ratio {sweep / bare:5.2f}")
    print(f"{'analysis (fit, equilibria, bootstrap)':34s} {analyse:8.1f} s")
    print(f"{'landscape in all':34s} {total:8.1f} s   ratio {total / bare:5.2f}")
    print(f"equilibria of f(x): {[tuple(round(v, 3) for v in e.mix) for e in analysis.equilibria]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
