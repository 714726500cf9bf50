"""Benchmark: the PettingZoo environments against the simulators they step.

In one process, for each world, one trial of the same world and seed runs twice: the
simulator with the fixed selector of the first method (the baseline: its loop on its own)
and the environment stepped to the end with every agent playing action 0, which gives the
same run (``tests/test_envs.py``).  It prints the simulator's ticks (maze steps) per CPU
second, the environment's steps per CPU second (one tick per step) and their ratio: what
the API (action dicts, observations, rewards, infos) costs on top of the simulator.  Each
timing is the best of ``--repeat`` runs in CPU time of this process.

Usage::

    python analysis/bench_envs.py [--sizes 3,15,45] [--minutes 2] [--repeat 3] [--seed 0]

(``--sizes``: robots of the default foraging world; the maze runs map ``two`` with 10 and
``five`` with 20 agents for ``--minutes * 500`` steps.)
"""

from __future__ import annotations

import argparse
import time

from lctgames.envs import ForagingEnv, MazeEnv
from lctgames.sim.foraging import ForagingConfig, simulate
from lctgames.sim.maze import MazeConfig, simulate_maze


def cpu_time(fn) -> float:
    """CPU time of one call of ``fn``."""
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def episode(env, seed: int) -> int:
    """One episode with every agent playing method 0; returns the steps taken."""
    env.reset(seed=seed)
    steps = 0
    while env.agents:
        env.step(dict.fromkeys(env.agents, 0))
        steps += 1
    return steps


def rates(env, run, steps: int, repeat: int, seed: int) -> tuple[float, float]:
    """Steps per CPU second of the simulator (``run(seed)``) and of ``env`` (best of
    ``repeat``), over a trial of ``steps`` steps."""
    assert episode(env, seed) == steps  # one tick per step
    sim = min(cpu_time(lambda: run(seed)) for _ in range(repeat))
    own = min(cpu_time(lambda: episode(env, seed)) for _ in range(repeat))
    return steps / sim, steps / own


def worlds(sizes, minutes: float):
    """(name, environment, simulator run, steps) of every world measured."""
    for n in sizes:
        cfg = ForagingConfig(n_agents=n, minutes=minutes)
        run = lambda s, cfg=cfg: simulate(cfg, cfg.methods[0], seed=s)  # noqa: E731
        yield f"forage, {n} robots", ForagingEnv(cfg), run, cfg.n_ticks
    for name, n in (("two", 10), ("five", 20)):
        mz = MazeConfig(name, n_agents=n, steps=int(minutes * 500))
        run = lambda s, mz=mz: simulate_maze(mz, mz.labels[0], seed=s, record_events=True)  # noqa: E731
        yield f"maze {name}, {n} agents", MazeEnv(mz), run, mz.steps


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="3,15,45")
    ap.add_argument("--minutes", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(
        f"environments vs simulators: every agent method 0, 1 trial, {args.minutes:g} "
        f"simulated minutes (maze: {int(args.minutes * 500)} steps), one tick per step, "
        f"best of {args.repeat} (CPU time)"
    )
    episode(ForagingEnv(ForagingConfig(n_agents=3, minutes=0.1)), 0)  # warm-up
    print(f"{'world':<22}  {'sim steps/s':>11}  {'env steps/s':>11}  {'env/sim':>7}")
    sizes = [int(s) for s in args.sizes.split(",")]
    for name, env, run, steps in worlds(sizes, args.minutes):
        sim, own = rates(env, run, steps, max(1, args.repeat), args.seed)
        print(f"{name:<22}  {sim:>11,.0f}  {own:>11,.0f}  {own / sim:>7.3f}")
