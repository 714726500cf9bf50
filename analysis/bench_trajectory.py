"""Benchmark: the cost of recording trajectories in the foraging simulator (``--trajectory-out``).

In one process, for each group size, it runs the same world and seed with and without
``record_poses`` and prints ticks per CPU second of both, their ratio, and the time to write
the pose table as CSV and as Parquet (rows per second).  Each timing is the best of
``--repeat`` runs, in CPU time of this process (on a shared machine the wall time includes
waiting for other processes).

Usage::

    python analysis/bench_trajectory.py [--sizes 3,15,45] [--trials 10] [--minutes 2]
        [--repeat 3] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from lctgames.sim.foraging import ForagingConfig, simulate


def best(fn, repeat: int) -> tuple[float, object]:
    """Best CPU time of ``repeat`` calls of ``fn`` and the last result."""
    cpu, out = float("inf"), None
    for _ in range(repeat):
        c0 = time.process_time()
        out = fn()
        cpu = min(cpu, time.process_time() - c0)
    return cpu, out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="3,15,45")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--minutes", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    k = max(1, args.repeat)
    print(
        f"trajectory recording: default world, rnd, {args.trials} trials x {args.minutes:g} "
        f"simulated minutes, best of {k} (CPU time)"
    )
    simulate(ForagingConfig(n_agents=3, minutes=0.1), "rnd", seed=0)  # warm-up
    print(
        f"{'robots':>6}  {'ticks/s off':>11}  {'ticks/s on':>10}  {'on/off':>6}  "
        f"{'rows':>9}  {'CSV rows/s':>11}  {'Parquet rows/s':>14}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in args.sizes.split(",")):
            cfg = ForagingConfig(n_agents=n, minutes=args.minutes)

            def run(record: bool, cfg=cfg):
                return simulate(cfg, "rnd", trials=args.trials, seed=args.seed, record_poses=record)

            off, _ = best(lambda: run(False), k)
            on, res = best(lambda: run(True), k)
            poses = res.poses
            csv_s, _ = best(lambda p=poses: p.write(os.path.join(tmp, "p.csv")), k)
            pq_s, _ = best(lambda p=poses: p.write(os.path.join(tmp, "p.parquet")), k)
            ticks = cfg.n_ticks
            print(
                f"{n:>6}  {ticks / off:>11,.0f}  {ticks / on:>10,.0f}  {off / on:>6.3f}  "
                f"{len(poses):>9,}  {len(poses) / csv_s:>11,.0f}  {len(poses) / pq_s:>14,.0f}"
            )


if __name__ == "__main__":
    main()
