"""Reproduce the shapes of thesis Figures 6.1 and 6.2: the conflict distance as part of the method.

Figure 6.1: pucks delivered in 20 minutes against group size for repel and aggression, each
declaring conflicts at 2 and at 8 robot radii (``repel@2``, ``repel@8``, ``aggression@2``,
``aggression@8``).  Claim: the radius clearly changes the curve.

Figure 6.2: EI learning over the product M x R = {repel, aggression} x {2, 8}, random
selection (RND) over it, and each fixed combination.  Claims: EI at least as good as RND and
near the best fixed combination.

World: the simulator's "slow" preset (``ForagingConfig.slow``: the classic 25 m x 25 m world
with 40 pucks that leave the game, ``speed=0.2``, ``goal_radius=0.35``; the classic world
saturates at all 40 pucks from 15 robots up, which hides differences).  Each
(selector, size) cell is a batch of trials seeded from ``--seed`` and the cell's content
(results depend neither on ``--workers`` nor on the order).  The cells are sweep records
in ``<out>/conflict_radius_cells.jsonl``, written as each finishes
(:func:`lctgames.experiments.foraging.group_sweep` through :func:`lctgames.sweep.run_grid`: an
interrupted run resumes; a progress bar shows the cells on a terminal); tables go to stdout
and ``<out>/conflict_radius_tables.md``.

Usage::

    python analysis/conflict_radius_reproduction.py [--trials 16] [--minutes 20] \
        [--sizes 3,5,15,25,35,45] [--workers 2] [--seed 0] [--out analysis/out]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressBar
from lctgames.experiments.foraging import group_sweep
from lctgames.sim.foraging import ForagingConfig

COMBOS = ("repel@2", "repel@8", "aggression@2", "aggression@8")
FIG62 = ("ei", "rnd") + COMBOS


def _ms(values) -> tuple[float, float]:
    a = np.asarray(values, dtype=float)
    return float(a.mean()), float(a.std(ddof=1) / np.sqrt(len(a))) if len(a) > 1 else 0.0


def table(res, selectors, sizes) -> str:
    rows = ["| selector | " + " | ".join(str(s) for s in sizes) + " |"]
    rows.append("|---|" + "---|" * len(sizes))
    for sel in selectors:
        cells = []
        for n in sizes:
            m, se = _ms(res[(n, sel)]["delivered"])
            cells.append(f"{m:5.1f} ± {se:3.1f}")
        rows.append(f"| {sel} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def use_table(res, sizes, sel) -> str:
    rows = [f"| {sel} use | " + " | ".join(str(s) for s in sizes) + " |"]
    rows.append("|---|" + "---|" * len(sizes))
    for m in COMBOS:
        rows.append(
            f"| {m} | "
            + " | ".join(f"{100 * res[(n, sel)]['method_share'][m]:4.0f}%" for n in sizes)
            + " |"
        )
    return "\n".join(rows)


def checks(res, sizes) -> list[str]:
    """Plain-language verdicts on the thesis's qualitative claims."""
    out = []
    for fam in ("repel", "aggression"):
        z = []
        for n in sizes:
            m2, s2 = _ms(res[(n, f"{fam}@2")]["delivered"])
            m8, s8 = _ms(res[(n, f"{fam}@8")]["delivered"])
            z.append((m2 - m8) / max(np.hypot(s2, s8), 1e-9))
        big = sum(abs(v) > 3 for v in z)
        out.append(
            f"6.1 {fam}: (@2 - @8) / se by size = {', '.join(f'{v:+.1f}' for v in z)}; "
            f"differs by > 3 se at {big} of {len(sizes)} sizes -> "
            + ("reproduced" if big >= len(sizes) // 2 else "not reproduced")
        )
    ge = []
    gap = []
    for n in sizes:
        me, se = _ms(res[(n, "ei")]["delivered"])
        mr, sr = _ms(res[(n, "rnd")]["delivered"])
        ge.append(me >= mr - 2 * np.hypot(se, sr))
        best = max(_ms(res[(n, c)]["delivered"])[0] for c in COMBOS)
        gap.append(me / best if best > 0 else np.nan)
    out.append(f"6.2 EI >= RND (within 2 se) at {sum(ge)} of {len(sizes)} sizes")
    out.append("6.2 EI / best fixed combination by size: " + ", ".join(f"{g:.2f}" for g in gap))
    near = sum(g >= 0.9 for g in gap)
    out.append(
        f"6.2 EI within 10% of the best fixed combination at {near} of {len(sizes)} sizes -> "
        + ("reproduced" if sum(ge) == len(sizes) and near >= len(sizes) - 1 else "partly")
    )
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=16)
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--sizes", default="3,5,15,25,35,45")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--speed", type=float, default=0.2, help="robot speed, m/s (slow world)")
    ap.add_argument("--goal-radius", type=float, default=0.35, help="goal radius, m")
    ap.add_argument("--out", default="analysis/out")
    args = ap.parse_args(argv)
    sizes = tuple(int(s) for s in args.sizes.split(","))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = ForagingConfig.slow(
        methods=COMBOS, minutes=args.minutes, speed=args.speed, goal_radius=args.goal_radius
    )
    t0 = time.perf_counter()
    with ProgressBar("conflict-radius cells", unit="cell") as bar:
        res = group_sweep(
            cfg,
            FIG62,
            sizes,
            trials=args.trials,
            seed=args.seed,
            workers=args.workers,
            progress=bar,
            out=out / "conflict_radius_cells.jsonl",
        )
    wall = time.perf_counter() - t0
    for sel in FIG62:
        for n in sizes:
            r = res[(n, sel)]
            print(
                f"{sel:>13} n={n:2d}: {np.mean(r['delivered']):5.1f} pucks ({r['wall']:.1f} s)",
                file=sys.stderr,
            )
    lines = [
        f"# Conflict radius as part of the method ({args.trials} trials per cell, "
        f"{args.minutes:g} min, arena 25 x 25 m, speed {args.speed:g} m/s, goal radius "
        f"{args.goal_radius:g} m, seed {args.seed}, {args.workers} workers, wall {wall:.0f} s)",
        "",
        "## Figure 6.1: pucks delivered, fixed method at conflict distance 2 and 8 radii "
        "(mean ± se)",
        "",
        table(res, COMBOS, sizes),
        "",
        "## Figure 6.2: EI and RND over M x R = {repel, aggression} x {2, 8} and each fixed "
        "combination (mean ± se)",
        "",
        table(res, FIG62, sizes),
        "",
        "## Combination use by EI (share of conflicts)",
        "",
        use_table(res, sizes, "ei"),
        "",
        "## Shape checks",
        "",
    ]
    lines += [f"- {s}" for s in checks(res, sizes)]
    text = "\n".join(lines) + "\n"
    atomic_write_text(out / "conflict_radius_tables.md", text)
    print(text)


if __name__ == "__main__":
    main()
