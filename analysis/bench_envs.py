"""Benchmark: the PettingZoo foraging environment against the simulator it steps.

In one process, for each group size, one trial of the same world and seed runs twice:
``simulate(config, "noise", trials=1)`` (the baseline: the tick loop on its own) and
:class:`lctgames.envs.ForagingEnv` stepped to the end with every agent playing action 0
(``noise``), which gives the same run (``tests/test_envs.py``).  It prints the simulator's
ticks per CPU second, the environment's steps per CPU second (one tick per step) and their
ratio: what the API (action dicts, observations, rewards, infos) costs on top of the
ticks.  Each timing is the best of ``--repeat`` runs in CPU time of this process.

Usage::

    python analysis/bench_envs.py [--sizes 3,15,45] [--minutes 2] [--repeat 3] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

from lctgames.envs import ForagingEnv
from lctgames.sim.foraging import ForagingConfig, simulate


def cpu_time(fn) -> float:
    """CPU time of one call of ``fn``."""
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def episode(env: ForagingEnv, seed: int) -> int:
    """One episode with every agent playing method 0; returns the steps taken."""
    env.reset(seed=seed)
    steps = 0
    while env.agents:
        env.step(dict.fromkeys(env.agents, 0))
        steps += 1
    return steps


def rates(n: int, minutes: float, repeat: int, seed: int) -> tuple[float, float]:
    """Ticks per CPU second of ``simulate`` and steps per CPU second of the environment,
    on one trial of the default world with ``n`` robots (best of ``repeat``)."""
    cfg = ForagingConfig(n_agents=n, minutes=minutes)
    env = ForagingEnv(cfg)
    assert episode(env, seed) == cfg.n_ticks  # one tick per step
    sim = min(cpu_time(lambda: simulate(cfg, cfg.methods[0], seed=seed)) for _ in range(repeat))
    own = min(cpu_time(lambda: episode(env, seed)) for _ in range(repeat))
    return cfg.n_ticks / sim, cfg.n_ticks / own


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="3,15,45")
    ap.add_argument("--minutes", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(
        f"ForagingEnv vs simulate: default world, every robot noise, 1 trial x "
        f"{args.minutes:g} simulated minutes, one tick per step, best of {args.repeat} "
        "(CPU time)"
    )
    rates(3, 0.1, 1, 0)  # warm-up
    print(f"{'robots':>6}  {'sim ticks/s':>11}  {'env steps/s':>11}  {'env/sim':>7}")
    for n in (int(s) for s in args.sizes.split(",")):
        sim, env = rates(n, args.minutes, max(1, args.repeat), args.seed)
        print(f"{n:>6}  {sim:>11,.0f}  {env:>11,.0f}  {env / sim:>7.3f}")
