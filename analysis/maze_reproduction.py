"""Reproduce thesis Figures 6.4 and 6.5: goals reached in the maze against group size.

Figure 6.4: goals reached by the group in ``--steps`` (thesis: 1000) steps against the
number of agents, for multi-state EI learning (MSL1, MSL2), single-state EI learning
(SSL, thesis Algorithm 1), random method selection (RND) and each fixed method, on both
maps.  Figure 6.5: the learners with discount γ = 1.0 against γ = 0.2 (two-goal map).

Every table cell is the mean over ``--trials`` independent trials (± its standard
error); each trial starts from random Q values.  The verdict lines are computed from the
numbers printed above them.

Usage::

    python analysis/maze_reproduction.py                 # full (a few minutes)
    python analysis/maze_reproduction.py --trials 10 --agents 5,10,20 --steps 500
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from lctgames.events import intervals
from lctgames.experiments.density import fit_sweep_cells
from lctgames.experiments.maze import goals_sweep
from lctgames.sim.maze import DEFAULT_METHODS, STATE_LABELS, MazeConfig, load_maze, simulate_maze

LEARNERS = ("msl1", "msl2", "ssl")


def mean_sem_sweep(*args, **kwargs) -> dict:
    """:func:`goals_sweep` reduced to ``{(n, selector): (mean goals, standard error)}``."""
    cells = goals_sweep(*args, **kwargs)
    return {k: (v["goals_mean"], v["goals_sem"]) for k, v in cells.items()}


def table(title, rows, cols, cells):
    print(f"\n{title}")
    head = "agents " + " ".join(f"{c:>13}" for c in cols)
    print(head)
    print("-" * len(head))
    for n in rows:
        print(f"{n:6d} " + " ".join(f"{cells[n, c][0]:7.1f}±{cells[n, c][1]:<5.1f}" for c in cols))


def verdict(label, cells, rows, a, b, min_n=1):
    """Count group sizes where a beats b by more than 2 standard errors."""
    sizes = [n for n in rows if n >= min_n]
    wins = [
        n
        for n in sizes
        if cells[n, a][0] - cells[n, b][0] > 2 * math.hypot(cells[n, a][1], cells[n, b][1])
    ]
    losses = [
        n
        for n in sizes
        if cells[n, b][0] - cells[n, a][0] > 2 * math.hypot(cells[n, a][1], cells[n, b][1])
    ]
    print(
        f"  {label}: {a} > {b} (by > 2 SE) at {len(wins)}/{len(sizes)} sizes {wins}; "
        f"{a} < {b} at {losses}"
    )
    return len(wins), len(losses), len(sizes)


def ei_by_state(args, n=10):
    """Mean EI per observed state and method under RND (all methods sampled everywhere)."""

    cfg = MazeConfig("two", n, args.steps)
    res = simulate_maze(
        cfg, "rnd", trials=max(args.trials // 4, 5), seed=[args.seed, 7], record_events=True
    )
    log = res.event_log()
    iv = intervals(log)
    ei = (iv.active + args.weight * log.cost) / (iv.active + iv.passive)
    ok = ~iv.censored
    print(
        f"\nEI (cost weight {args.weight:g}) per state and method under RND, map 'two', {n} agents"
    )
    print(f"{'state':18s} " + " ".join(f"{m:>13}" for m in cfg.labels) + "   share of conflicts")
    for s in STATE_LABELS:
        row = []
        for m in cfg.labels:
            sel = ok & (log.state == s) & (log.method == m)
            row.append(f"{ei[sel].mean():5.2f}±{ei[sel].std():4.2f}  " if sel.any() else " " * 13)
        share = np.mean(log.state == s)
        print(f"{s:18s} " + " ".join(f"{x:>13}" for x in row) + f"   {share:.2f}")
    # the per-state lowest-EI method, used by every agent as a fixed policy
    best = []
    for s in STATE_LABELS:
        means = [ei[ok & (log.state == s) & (log.method == m)].mean() for m in cfg.labels]
        best.append(cfg.labels[int(np.nanargmin(means))])
    pol = "policy:" + ";".join(best)
    sizes = (6, 12, 20)
    cells = mean_sem_sweep(
        "two",
        sizes,
        [pol, "rnd"],
        trials=max(args.trials // 2, 5),
        steps=args.steps,
        seed=args.seed * 10 + 33,
        weight=args.weight,
    )
    print(f"per-state lowest-EI policy ({'; '.join(best)}) used by all, goals:")
    for n in sizes:
        print(f"  {n:2d} agents: policy {cells[n, pol][0]:6.1f}   rnd {cells[n, 'rnd'][0]:6.1f}")


def fit_table(full, sels, bootstrap: int, seed: int) -> None:
    """Hamann's density-performance law Π(N) = a·N^b·e^(cN) fitted to the trials of each
    selector (goals against agents): N* with its bootstrap interval, R² of the group means,
    the lack-of-fit p value and the largest |mean − fit| / s.e."""
    fits = fit_sweep_cells(full, "goals", bootstrap=bootstrap, seed=seed, skip_bad=True)
    print("density fit Π(N) = a·N^b·e^(cN) per selector (goals against agents):")
    for sel in sels:
        f = fits.get(sel)
        if f is None:
            print(f"  {sel:>9}: no fit")
            continue
        ci = "" if f.n_star_ci is None else f" ({f.n_star_ci[0]:.1f}–{f.n_star_ci[1]:.1f})"
        lof = f.lack_of_fit
        print(
            f"  {sel:>9}: N* {f.n_star:6.1f}{ci}{'' if f.n_star_in_range else ' outside'}, "
            f"R² (means) {f.r2_means:.2f}, lack-of-fit p "
            f"{'-' if lof is None else f'{lof.p_value:.2g}'}, max |z| {f.max_abs_z:.1f}"
        )


def traffic(maze, sizes, trials, steps, seed) -> None:
    """Why goals against agents has the shape it has: under RND, per group size, the goals
    per agent, the share of agent-steps that move, conflicts per agent, the share of
    head-on conflicts and the share of agent-steps on a shortest route between two goals
    (the lanes every agent's path follows)."""

    mz = load_maze(maze)
    goals = mz.goals
    route = np.zeros(mz.dist.shape[1], bool)
    for a in range(goals.size):
        for b in range(a + 1, goals.size):
            route |= mz.dist[a] + mz.dist[b] == mz.dist[a][goals[b]]
    head_on = np.array([lab.endswith("head-on") for lab in STATE_LABELS])
    print(f"traffic under RND, map {maze!r} ({trials} trials, {steps} steps):")
    print("  agents  goals/agent  moving  conflicts/agent  head-on  on a goal-goal route")
    for k, n in enumerate(sizes):
        acc = {"moved": 0, "on": 0, "steps": 0, "prev": None}

        def watch(t, pos, goal, acc=acc):
            if acc["prev"] is not None:
                acc["moved"] += int((pos != acc["prev"]).sum())
            acc["on"] += int(route[pos].sum())
            acc["steps"] += pos.size
            acc["prev"] = pos.copy()

        res = simulate_maze(
            MazeConfig(maze, n, steps), "rnd", trials=trials, seed=[seed, k], observer=watch
        )
        sc = res.state_counts.sum(0)
        print(
            f"  {n:6d} {res.goals.mean() / n:12.1f} {acc['moved'] / acc['steps']:7.2f} "
            f"{res.conflicts.mean() / n:16.1f} {sc[head_on].sum() / max(sc.sum(), 1):8.2f} "
            f"{acc['on'] / acc['steps']:21.2f}"
        )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--trials", type=int, default=40)
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--agents", default="2,4,6,8,10,12,14,16,18,20")
    p.add_argument("--maps", default="two,five")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--weight", type=float, default=1.0, help="EI cost weight (default 1)")
    p.add_argument("--skip-65", action="store_true", help="only Figure 6.4")
    p.add_argument("--bootstrap", type=int, default=500, help="replicates of the fits")
    args = p.parse_args(argv)
    sizes = [int(x) for x in args.agents.split(",")]
    maps = [m.strip() for m in args.maps.split(",")]
    sels = LEARNERS + ("rnd",) + DEFAULT_METHODS
    t0 = time.perf_counter()
    print(
        f"Figure 6.4: goals reached in {args.steps} steps, mean ± SE over {args.trials} "
        f"trials; beta=0.2 rho=0.8 gamma=1.0, cost weight {args.weight:g}"
    )
    fig64 = {}
    for k, mz in enumerate(maps):
        full = goals_sweep(
            mz,
            sizes,
            sels,
            trials=args.trials,
            steps=args.steps,
            seed=args.seed * 10 + k,
            weight=args.weight,
        )
        cells = {key: (v["goals_mean"], v["goals_sem"]) for key, v in full.items()}
        fig64[mz] = cells
        print(f"  [{mz}] done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
        table(f"map {mz!r}", sizes, sels, cells)
        fit_table(full, sels, args.bootstrap, args.seed)
        traffic(mz, sizes, max(args.trials // 2, 5), args.steps, args.seed * 10 + k + 7)
        print("verdicts:")
        verdict("multi-state vs single-state", cells, sizes, "msl1", "ssl", 4)
        verdict("multi-state vs single-state", cells, sizes, "msl2", "ssl", 4)
        verdict("MSL1 vs MSL2", cells, sizes, "msl1", "msl2", 4)
        verdict("learning vs random", cells, sizes, "msl1", "rnd", 4)
        verdict("learning vs random", cells, sizes, "ssl", "rnd", 4)
        ctrl = mean_sem_sweep(
            mz,
            sizes,
            ("msl1", "msl2"),
            trials=args.trials,
            steps=args.steps,
            seed=args.seed * 10 + k + 5,
            weight=args.weight,
            random_states=True,
        )
        print("  control, learners told random states (same sizes):")
        for s in ("msl1", "msl2"):
            vals = " ".join(f"{ctrl[n, s][0]:6.1f}" for n in sizes)
            gap = np.mean([cells[n, s][0] - ctrl[n, s][0] for n in sizes])
            print(f"    {s}-random-states: {vals}   mean(observed - random) {gap:+.1f}")
        best = {n: max(DEFAULT_METHODS, key=lambda s: cells[n, s][0]) for n in sizes}
        print("  best fixed method per size: " + ", ".join(f"{n}:{best[n]}" for n in sizes))
        wins = [n for n in sizes if cells[n, "msl1"][0] >= cells[n, best[n]][0]]
        print(f"  MSL1 at least as good as the best fixed method at sizes {wins}")
    ei_by_state(args)
    if not args.skip_65:
        print(f"\nFigure 6.5: gamma = 1.0 against gamma = 0.2 (map 'two', {args.trials} trials)")
        cells = {}
        cols = [f"{s}/g{g:g}" for s in LEARNERS for g in (1.0, 0.2)]
        for k, g in enumerate((1.0, 0.2)):
            if g == 1.0 and "two" in fig64:
                # the learners' default discount: Figure 6.4's cells, not a second run
                part = {key: v for key, v in fig64["two"].items() if key[1] in LEARNERS}
            else:
                part = mean_sem_sweep(
                    "two",
                    sizes,
                    LEARNERS,
                    trials=args.trials,
                    steps=args.steps,
                    seed=args.seed * 10 + 65 + k,
                    gamma=g,
                    weight=args.weight,
                )
            for (n, s), v in part.items():
                cells[n, f"{s}/g{g:g}"] = v
        print(f"  [6.5] done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
        table("map 'two'", sizes, cols, cells)
        print("verdicts:")
        for s in LEARNERS:
            verdict(f"{s} discount", cells, sizes, f"{s}/g1", f"{s}/g0.2", 4)
        diff = np.mean(
            [cells[n, f"{s}/g1"][0] - cells[n, f"{s}/g0.2"][0] for n in sizes for s in LEARNERS]
        )
        print(f"  mean goals(gamma=1) - goals(gamma=0.2) over sizes and learners: {diff:+.1f}")
    print(f"\ntotal time {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
