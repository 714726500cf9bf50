"""Reproduce the shapes of thesis Figures 4.14–4.16: foraging with three AIBO robots (§4.3).

The setting is :meth:`lctgames.sim.foraging.ForagingConfig.aibo`: 3 robots in a 2 m x 2 m
arena, 4 stationary pucks removed on delivery, the goal in a corner, trials of up to 10
minutes that end when the last puck is in.  EI starts every trial from the Q tables of a
15-minute preliminary EI run; noise and repel are fixed.  For each of ``--repeats``
independent repetitions (a fresh preliminary run and fresh trials), the script reports

* Figure 4.14: median pucks per minute (delivered / trial length) per method;
* Figure 4.15: mean number of conflicts per trial (and per minute) per method;
* Figure 4.16: learned -EI (final Q, mean over the EI trials) per method per robot.

Thesis claims: repel collects the most pucks per minute, EI is between repel and noise;
the number of conflicts of EI is between repel and noise (repel fewest); the learned -EI
of every robot prefers repel.  The script also checks whether each robot's learned
preference picks the fixed method that did better *in this simulator*.

Usage::

    python analysis/aibo_reproduction.py [--trials 10] [--repeats 5] [--seed 0] \
        [--out analysis/out]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.experiments.foraging import aibo_experiment
from lctgames.sim.foraging import ForagingConfig

SELECTORS = ("ei", "noise", "repel")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10, help="trials per method (thesis ~10)")
    ap.add_argument("--repeats", type=int, default=5, help="independent repetitions")
    ap.add_argument("--prelim-minutes", type=float, default=15.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="analysis/out")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = ForagingConfig.aibo()
    t0 = time.perf_counter()
    reps = [
        aibo_experiment(
            cfg, trials=args.trials, prelim_minutes=args.prelim_minutes, seed=args.seed + k
        )
        for k in range(args.repeats)
    ]
    wall = time.perf_counter() - t0
    methods = cfg.methods
    i_noise, i_repel = methods.index("noise"), methods.index("repel")

    lines = [
        f"# AIBO foraging (thesis §4.3): {cfg.n_agents} robots, {cfg.arena[0]:g} x "
        f"{cfg.arena[1]:g} m, {cfg.n_pucks} pucks, goal radius {cfg.goal_radius:g} m in a "
        f"corner, up to {cfg.minutes:g} min, robot radius {cfg.robot_radius:g} m, speed "
        f"{cfg.speed:g} m/s; {args.trials} trials per method, {args.repeats} repetitions, "
        f"{args.prelim_minutes:g}-min preliminary EI run, seed {args.seed}, wall {wall:.1f} s",
        "",
        "## Figure 4.14: median pucks per minute (mean; trials with all pucks delivered)",
        "",
        "| repetition | EI | noise | repel |",
        "|---|---|---|---|",
    ]
    ppm = {s: [] for s in SELECTORS}
    conf = {s: [] for s in SELECTORS}
    rate = {s: [] for s in SELECTORS}
    for k, r in enumerate(reps):
        cells = []
        for s in SELECTORS:
            p = np.median(r[s]["pucks_per_minute"])
            ppm[s].append(p)
            full = 100 * np.mean(np.asarray(r[s]["delivered"]) == cfg.n_pucks)
            mean = np.mean(r[s]["pucks_per_minute"])
            cells.append(f"{p:.2f} ({mean:.2f}; {full:.0f}%)")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    lines.append("| mean | " + " | ".join(f"{np.mean(ppm[s]):.2f}" for s in SELECTORS) + " |")
    lines += [
        "",
        "## Figure 4.15: mean conflicts per trial (per minute)",
        "",
        "| repetition | EI | noise | repel |",
        "|---|---|---|---|",
    ]
    for k, r in enumerate(reps):
        cells = []
        for s in SELECTORS:
            c = np.mean(r[s]["conflicts"])
            conf[s].append(c)
            per_min = np.sum(r[s]["conflicts"]) / np.sum(r[s]["trial_minutes"])
            rate[s].append(per_min)
            cells.append(f"{c:.1f} ({per_min:.1f})")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    lines.append("| mean | " + " | ".join(f"{np.mean(conf[s]):.1f}" for s in SELECTORS) + " |")
    lines += [
        "",
        "## Figure 4.16: learned -EI per robot at the end of the EI trials "
        "(mean over trials; higher is better), preliminary Q in brackets",
        "",
        "| repetition | robot | -EI noise | -EI repel | prefers |",
        "|---|---|---|---|---|",
    ]
    prefer_repel = 0
    agree = 0
    n_pref = 0
    for k, r in enumerate(reps):
        q = r["ei"]["q"].mean(axis=0)
        better = (
            "repel"
            if np.median(r["repel"]["pucks_per_minute"]) > np.median(r["noise"]["pucks_per_minute"])
            else "noise"
        )
        for i in range(cfg.n_agents):
            pref = "repel" if q[i, i_repel] > q[i, i_noise] else "noise"
            prefer_repel += pref == "repel"
            agree += pref == better
            n_pref += 1
            lines.append(
                f"| {k} | {i} | {q[i, i_noise]:.3f} [{r['q_init'][i, i_noise]:.3f}] | "
                f"{q[i, i_repel]:.3f} [{r['q_init'][i, i_repel]:.3f}] | {pref} |"
            )
    m = {s: np.mean(ppm[s]) for s in SELECTORS}
    c = {s: np.mean(conf[s]) for s in SELECTORS}
    lines += ["", "## Shape checks", ""]
    lines.append(
        f"- 4.14 repel > EI > noise (pucks/min, mean of medians): repel {m['repel']:.2f}, "
        f"EI {m['ei']:.2f}, noise {m['noise']:.2f} -> "
        + ("reproduced" if m["repel"] > m["ei"] > m["noise"] else "not reproduced")
    )
    lines.append(
        f"- 4.15 repel < EI < noise (conflicts per trial): repel {c['repel']:.1f}, "
        f"EI {c['ei']:.1f}, noise {c['noise']:.1f} -> "
        + ("reproduced" if c["repel"] < c["ei"] < c["noise"] else "not reproduced")
    )
    cr = {s: np.mean(rate[s]) for s in SELECTORS}
    lines.append(
        f"- 4.15 per minute instead (trials end early): repel {cr['repel']:.1f}, "
        f"EI {cr['ei']:.1f}, noise {cr['noise']:.1f} -> "
        + ("reproduced" if cr["repel"] < cr["ei"] < cr["noise"] else "not reproduced")
    )
    lines.append(
        f"- 4.16 robots whose learned -EI prefers repel: {prefer_repel} of {n_pref} -> "
        + ("reproduced" if prefer_repel == n_pref else "not reproduced")
    )
    lines.append(
        f"- robots whose learned preference is the fixed method with more pucks per minute "
        f"in the same repetition: {agree} of {n_pref}"
    )
    text = "\n".join(lines) + "\n"
    atomic_write_text(out / "aibo_tables.md", text)
    doc = [
        {
            "repetition": k,
            "q_init": r["q_init"].tolist(),
            **{
                s: {key: np.asarray(v).tolist() for key, v in r[s].items() if v is not None}
                for s in SELECTORS
            },
        }
        for k, r in enumerate(reps)
    ]
    atomic_write_text(out / "aibo_results.json", json.dumps(doc) + "\n")
    print(text)


if __name__ == "__main__":
    main()
