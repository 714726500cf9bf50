"""Benchmark of the foraging simulator: simulated robot-seconds per second, and the cost of
the full Figure 4.1 sweep.

Measures 45 robots in one trial and in a batch of 30 trials (the batch dimension) and
prints both rates and their ratio; then times one 30-trial batch per group size of the
sweep (3 ... 100 robots, the default world) and estimates the full sweep (sizes x
selectors x 30 trials x 20 simulated minutes) on one core and on two worker processes.

Every timing is the best of ``--repeat`` runs, in wall time and in CPU time of this
process.  On a shared machine the CPU time is the better estimate of what an idle core
would take (the wall time includes waiting for the other sessions' processes).  Runs are
scaled from ``--minutes`` simulated minutes to 20 (the cost per tick hardly depends on the
time since the start).

Usage::

    python analysis/bench_foraging.py [--minutes 2] [--selector rnd] [--seed 0] [--repeat 2]
        [--sizes 3,5,10,15,25,35,45,60,80,100] [--selectors 6]
"""

from __future__ import annotations

import argparse
import time

from lctgames.sim.foraging import ForagingConfig, simulate

SIZES = (3, 5, 10, 15, 25, 35, 45, 60, 80, 100)


def rate(n_agents: int, trials: int, minutes: float, selector: str, seed: int, repeat: int):
    """Best-of-``repeat`` wall and CPU time of one run, and robot-seconds per CPU second."""
    cfg = ForagingConfig(n_agents=n_agents, minutes=minutes)
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        simulate(cfg, selector, trials=trials, seed=seed)
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, n_agents * trials * cfg.horizon / cpu


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=2.0, help="simulated minutes per run")
    ap.add_argument("--selector", default="rnd")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=2, help="repetitions (best is kept)")
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--selectors", type=int, default=6, help="selectors in the full sweep")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    m, k = args.minutes, max(1, args.repeat)
    scale = 20.0 / m

    print(f"foraging benchmark: default world, {m:g} simulated minutes per run, selector "
          f"{args.selector}, best of {k}")  # fmt: skip
    rate(5, 2, 0.2, args.selector, args.seed, 1)  # warm-up
    w1, c1, r1 = rate(45, 1, m, args.selector, args.seed, k)
    w30, c30, r30 = rate(45, 30, m, args.selector, args.seed, k)
    print(f"45 robots,  1 trial : {w1:7.2f} s wall, {c1:7.2f} s CPU, {r1:12,.0f} robot-s / CPU-s")
    print(
        f"45 robots, 30 trials: {w30:7.2f} s wall, {c30:7.2f} s CPU, {r30:12,.0f} robot-s / CPU-s"
    )
    print(f"batching speed-up (30-trial batch vs single trial, CPU): {r30 / r1:.1f}x")
    print()
    print("one 30-trial batch per group size, scaled to 20 simulated minutes:")
    wall_total = cpu_total = 0.0
    for g in sizes:
        w, c, r = rate(g, 30, m, args.selector, args.seed, k)
        wall_total += w * scale
        cpu_total += c * scale
        print(
            f"  {g:3d} robots: {w * scale:7.1f} s wall, {c * scale:7.1f} s CPU "
            f"({r:,.0f} robot-s/CPU-s)"
        )
    sel = args.selectors
    print()
    print(
        f"estimated full Figure 4.1 sweep ({len(sizes)} sizes x {sel} selectors x 30 trials x "
        f"20 min): {sel * cpu_total:.0f} s on one idle core (CPU time), about "
        f"{sel * cpu_total / 2:.0f} s with 2 worker processes (target: 600 s); this machine "
        f"now: {sel * wall_total / 2:.0f} s of wall time with 2 workers"
    )


if __name__ == "__main__":
    main()
