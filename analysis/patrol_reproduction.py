"""Reproduce the claims of seed 001 (multi-robot patrol with Q-learning) on the patrol simulator.

The seed's claims, in its words, and what is measured here:

1. Multipliers (§4, Fig. 2): "the multiplier affects the frequency of the selection of
   west or east actions.  The bigger the frequency, the better the performance of the
   algorithm.  Nevertheless, when a different action is selected every step, the
   performance decreases.  Based on this results we have selected the multiplier 100."
   Measured: for multipliers 1, 10, 100, 1000 on both maps, one agent, the share of the
   learning steps from the figure's T-junction (entered facing east) that chose west or
   east, and the steps to eat all dots per episode (mean and 95% CI over trials).
2. Discount (§4): "experiments of one episode with values from 0.1 to 0.9 ... γ = 0.9
   gets the shortest path, however, it performs a high exploration in the first
   episode, in contrast with γ = 0.1 in which explorations take a number of steps
   similar to the shortest path."  Measured: steps of the first episode and of the later
   ones against γ on map A.
3. The team (§4): "a team of four agents with different initial position ... each agent
   defines a policy that allows it to patrol in different areas of the environment and
   design a special division of labor in which negotiation is not needed."  Measured:
   one agent against four, and four with shared against private explored sets: steps
   per episode, idleness, overlap of the visited cells; and the conflicts of the team as
   an LCT game (EI at conflicts, the lctgames pipeline).

Every number is a mean over ``--trials`` independent trials with its 95% confidence
interval (t quantile).  The verdict lines are computed from the numbers above them.

Usage::

    python analysis/patrol_reproduction.py              # full (several minutes)
    python analysis/patrol_reproduction.py --trials 6 --episodes 4 --cap 2000
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from lctgames.experiments.patrol import (
    MULTIPLIERS,
    gamma_study,
    mean_band,
    multiplier_study,
    sharing_study,
)
from lctgames.sim.patrol import PatrolConfig, simulate_patrol


def ci(x) -> str:
    """``mean [lo, hi]`` of a 1-D sample (NaN ignored)."""
    x = np.asarray(x, dtype=float)[:, None]
    m, lo, hi = (float(v[0]) for v in mean_band(x))
    n = int(np.isfinite(x).sum())
    return f"{m:7.0f} [{lo:6.0f}, {hi:6.0f}] (n={n})" if n > 1 else f"{m:7.0f} (n={n})"


def later(steps: np.ndarray) -> np.ndarray:
    """Per trial: the mean steps of the episodes after the first (capped ones count at
    the cap: they did not eat all dots)."""
    return steps[:, 1:].mean(axis=1) if steps.shape[1] > 1 else steps[:, 0]


def multipliers(args) -> None:
    print("\n1. Multipliers of the initial Q values (one agent)")
    for k, mp in enumerate(("A", "B")):
        study = multiplier_study(
            mp,
            MULTIPLIERS,
            trials=args.trials,
            episodes=args.episodes,
            max_episode_steps=args.cap,
            seed=args.seed * 10 + k,
        )
        cell, ori = study["state"]
        print(
            f"\n  map {mp}: T-junction state {cell + 1} entered facing E; "
            f"{args.episodes} episodes, cap {args.cap} steps"
        )
        print(
            f"  {'mult':>6}  {'W/E share':>9}  {'visits':>6}  {'complete':>8}  "
            f"{'first episode steps':>30}  {'later episodes steps':>30}"
        )
        rows = {}
        for m in MULTIPLIERS:
            s = study[m]
            steps, comp = s["episode_steps"].astype(float), s["complete"]
            rows[m] = (s["west_east"], later(steps).mean())
            print(
                f"  {m:6g}  {s['west_east']:9.0%}  {int(s['choices'].sum()):6d}  "
                f"{comp.mean():8.0%}  {ci(steps[:, 0]):>30}  {ci(later(steps)):>30}"
            )
        best = min(rows, key=lambda m: rows[m][1])
        order_we = sorted(MULTIPLIERS, key=lambda m: -rows[m][0])
        order_perf = sorted(MULTIPLIERS, key=lambda m: rows[m][1])
        print(
            f"  verdict: fewest steps in later episodes with multiplier {best:g} (the seed "
            f"chose 100); W/E share order {order_we}, performance order {order_perf} "
            f"({'the same' if order_we == order_perf else 'not the same'} order)"
        )


def discounts(args) -> None:
    print(f"\n2. Discount γ (map A, one agent, multiplier 100, {args.episodes} episodes)")
    gs = (0.1, 0.3, 0.5, 0.7, 0.9)
    study = gamma_study(
        "A",
        gs,
        trials=args.trials,
        episodes=args.episodes,
        max_episode_steps=args.cap,
        seed=args.seed * 10 + 5,
    )
    print(f"  {'gamma':>5}  {'complete':>8}  {'first episode steps':>30}  {'later episodes':>30}")
    first, rest = {}, {}
    for g in gs:
        steps = study[g].astype(float)
        first[g], rest[g] = steps[:, 0].mean(), later(steps).mean()
        print(
            f"  {g:5.1f}  {study[g, 'complete'].mean():8.0%}  {ci(steps[:, 0]):>30}  "
            f"{ci(later(steps)):>30}"
        )
    print(
        f"  verdict: first episode shortest at γ = {min(first, key=first.get):g}, longest at "
        f"γ = {max(first, key=first.get):g}; later episodes shortest at γ = "
        f"{min(rest, key=rest.get):g} (seed: 0.9 shortest path but most exploration in "
        "the first episode, 0.1 chosen)"
    )


def team(args) -> None:
    print(f"\n3. The team (map A, EI at conflicts, {args.episodes} episodes)")
    solo = simulate_patrol(
        PatrolConfig("A", 1, args.episodes, max_episode_steps=args.cap),
        trials=args.trials,
        seed=[args.seed, 30],
    )
    study = sharing_study(
        "A",
        4,
        trials=args.trials,
        episodes=args.episodes,
        seed=args.seed * 10 + 7,
        max_episode_steps=args.cap,
    )
    print(
        f"  {'agents':>6}  {'explored sets':>13}  {'complete':>8}  {'steps per episode':>30}  "
        f"{'idleness mean':>13}  {'worst':>7}  {'overlap':>7}  {'conflicts':>9}"
    )
    for label, res, share in (
        ("1", solo, "-"),
        ("4", study[True], "shared"),
        ("4", study[False], "private"),
    ):
        steps = res.episode_steps.astype(float).mean(axis=1)
        ov = np.nanmean(res.overlap) if res.config.n_agents > 1 else float("nan")
        print(
            f"  {label:>6}  {share:>13}  {res.complete.mean():8.0%}  {ci(steps):>30}  "
            f"{res.idleness_mean.mean():13.1f}  {res.idleness_worst.mean():7.0f}  "
            f"{ov:7.2f}  {res.conflicts.mean():9.0f}"
        )
    sh, pr = study[True], study[False]
    first = (sh.overlap[:, 0].mean(), pr.overlap[:, 0].mean())
    last = (np.nanmean(sh.overlap[:, 1:]), np.nanmean(pr.overlap[:, 1:]))
    speed = solo.episode_steps.mean() / sh.episode_steps.mean()
    print(
        f"  verdict: four agents eat all dots {speed:.1f}x faster than one; overlap of "
        f"visited cells shared/private {first[0]:.2f}/{first[1]:.2f} in the first "
        f"episode, {last[0]:.2f}/{last[1]:.2f} later (1 = every agent covers the same "
        "cells, 0 = disjoint territories)"
    )
    conflict_game(args)


def conflict_game(args) -> None:
    from lctgames.equilibria import nash_equilibria
    from lctgames.events.ei import cell_stats
    from lctgames.games.lct import lct_games

    cfg = PatrolConfig("A", 4, args.episodes, max_episode_steps=args.cap)
    res = simulate_patrol(cfg, "rnd", trials=args.trials, seed=[args.seed, 40], record_events=True)
    log = res.event_log()
    games = lct_games(cell_stats(log, weight=1.0))
    eqs = nash_equilibria(games.neg_ei)
    print(
        f"\n  conflicts of 4 patrollers under RND ({len(log)} events, {args.trials} trials) as "
        f"the -EI game over {', '.join(cfg.labels)}:"
    )
    for i, m in enumerate(games.neg_ei.methods):
        row = "  ".join(f"{v:7.3f}" for v in games.neg_ei.A[i])
        print(f"    {m:>7}  {row}")
    names = games.neg_ei.methods
    for e in eqs:
        if not e.symmetric:
            continue
        mix = ", ".join(f"{m} {p:.2f}" for m, p in zip(names, e.p, strict=True) if p > 1e-9)
        print(f"    symmetric equilibrium: {mix} ({'ESS' if e.ess else 'not an ESS'})")
    print(f"    ({sum(not e.symmetric for e in eqs)} asymmetric equilibria not listed)")
    ei = simulate_patrol(cfg, "ei", trials=args.trials, seed=[args.seed, 41])
    share = ei.summary()["method_share"]
    print(
        "    EI learners (thesis Algorithm 1) used: "
        + ", ".join(f"{k} {v:.0%}" for k, v in share.items())
    )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--cap", type=int, default=4000, help="max steps per episode")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--only", choices=("multipliers", "gamma", "team"), default=None)
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    print(
        f"seed 001 patrol reproduction: {args.trials} trials, {args.episodes} episodes, "
        f"episode cap {args.cap} steps; γ = 0.1, α = 1/N(s,a), incremental dots = streak"
    )
    for name, fn in (("multipliers", multipliers), ("gamma", discounts), ("team", team)):
        if args.only in (None, name):
            fn(args)
            print(f"  [{name} done, {time.perf_counter() - t0:.0f} s]", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
