"""When selfish EI fails the team, and whether aligned EI recovers team output (issue 17).

Three parts, each printed as a table with its trial counts and 95% intervals:

1. **A social dilemma in the stationary world of its game**
   (:func:`lctgames.experiments.team.pairwise_world`): EI(own | opponent) of a
   Prisoner's-Dilemma-like pair of methods, the simulators' EI learner driven through
   the simulator contract.  Selfish EI should settle on the equilibrium (everyone
   pushes), the team and aligned rewards on the team optimum (everyone yields).
2. **Games from data**: each world's −EI game measured from an RND log exactly as
   ``lctgames build`` does, its ESS, team optimum and prices of anarchy and stability
   (:func:`lctgames.experiments.team.data_game_prices`; ratio = team EI at the worst
   symmetric equilibrium over team EI at the best symmetric mix).
3. **Selectors side by side** (:func:`lctgames.experiments.team.compare_selectors`):
   ``ei`` (selfish), ``ei-team``, ``aei`` and the estimated ``:est`` variants (and the
   MSL1 versions in the maze), with RND and fixed methods for reference, on the same
   worlds and seeds: team output (pucks delivered, goals reached), team EI (mean EI per
   conflict), coordination overhead (fraction of robot time spent coordinating) and the
   oracle's partner term against the estimate.  Differences to selfish EI get Welch 95%
   intervals.

Usage::

    python analysis/aligned_ei_experiments.py              # full (several minutes)
    python analysis/aligned_ei_experiments.py --quick      # small sizes, a check
    python analysis/aligned_ei_experiments.py --only maze --json out.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from lctgames.experiments.claim_data import welch_interval
from lctgames.experiments.team import (
    OUTPUT,
    SOCIAL_DILEMMA,
    compare_selectors,
    data_game_prices,
    pairwise_world,
)
from lctgames.games import MatrixGame
from lctgames.sim.foraging import ForagingConfig
from lctgames.sim.maze import MazeConfig
from lctgames.sim.pair_rewards import TeamReward
from lctgames.sim.selectors import EISelector
from lctgames.team import team_analysis

DILEMMA = SOCIAL_DILEMMA

MAZE_SELECTORS = (
    "rnd",
    "back:3",
    "ssl",
    "ei-team",
    "aei",
    "aei:est",
    "msl1",
    "msl1-team",
    "msl1-aei",
    "msl1-aei:est",
)
FORAGE_SELECTORS = (
    "rnd",
    "noise",
    "aggression",
    "repel",
    "ei",
    "ei-team",
    "aei",
    "ei-team:est",
    "aei:est",
)
#: Selector -> the selfish learner it is compared with.
SELFISH = {
    "ei-team": "ei",
    "aei": "ei",
    "ei-team:est": "ei",
    "aei:est": "ei",
    "msl1-team": "msl1",
    "msl1-aei": "msl1",
    "msl1-aei:est": "msl1",
}


def settings(quick: bool) -> list[tuple[str, str, object]]:
    """(simulator, name, config) of every world of part 2 and 3."""
    steps = 300 if quick else 1000
    minutes = 3.0 if quick else 20.0
    return [
        ("maze", "maze two, 10 agents", MazeConfig("two", 10, steps)),
        ("maze", "maze two, 16 agents (congested)", MazeConfig("two", 16, steps)),
        ("maze", "maze five, 12 agents", MazeConfig("five", 12, steps)),
        ("forage", "forage default world, 10 robots", ForagingConfig(n_agents=10, minutes=minutes)),
        (
            "forage",
            "forage default world, 30 robots (congested)",
            ForagingConfig(n_agents=30, minutes=minutes),
        ),
    ]


def welch(a, b) -> tuple[float, float, float]:
    """Mean difference ``a - b`` and its Welch 95% interval (the claims' test)."""
    d, (lo, hi), _ = welch_interval(a, b)
    return d, lo, hi


def part_dilemma(quick: bool, seed: int) -> dict:
    methods = ("yield", "push")
    game = MatrixGame(-DILEMMA, methods=methods, name="dilemma")
    ta = team_analysis(game)
    print("\n1. A social dilemma in the stationary world of its game")
    print(f"   EI(own | opponent), rows/cols {methods}: {DILEMMA.tolist()}")
    print(
        f"   team optimum {ta.optimum.mix.tolist()} (pair EI {-ta.optimum.symmetric_value:.2f}); "
        f"price of anarchy {ta.anarchy['symmetric'].ratio:.3f} (all push, pair EI 1.4)"
    )
    seeds = 4 if quick else 20
    rounds = 200 if quick else 400
    specs = {"ei": EISelector("ssl", 0.0, beta=0.1, rho=0.2)}
    for kind, partner, name in (
        ("team", "oracle", "ei-team"),
        ("aligned", "oracle", "aei"),
        ("team", "estimated", "ei-team:est"),
        ("aligned", "estimated", "aei:est"),
    ):
        specs[name] = EISelector("ssl", 0.0, beta=0.1, rho=0.2, reward=TeamReward(kind, partner))
    print(f"   20 agents, {rounds} rounds, beta 0.1, rho 0.2; {seeds} seeds each")
    print(f"   {'selector':<12} {'yield share (last 50 rounds)':>30} {'team EI':>9}")
    out = {}
    for name, spec in specs.items():
        y, t = [], []
        for s in range(seeds):
            run = pairwise_world(spec, DILEMMA, methods, rounds=rounds, seed=[seed, s])
            y.append(run.shares[-50:, 0].mean())
            t.append(run.team_ei[-50:].mean())
        m, sd = float(np.mean(y)), float(np.std(y, ddof=1))
        print(f"   {name:<12} {m:>22.3f} ± {sd:.3f} (sd) {np.mean(t):>9.3f}")
        out[name] = {"yield_share": y, "team_ei": t}
    return {"game": DILEMMA.tolist(), "price_of_anarchy": ta.anarchy["symmetric"].ratio, **out}


def _fmt_ci(s: dict, f: str = ".1f") -> str:
    lo, hi = s["ci95"]
    return f"{s['mean']:{f}} [{lo:{f}}, {hi:{f}}]"


def part_games(worlds, quick: bool, seed: int) -> dict:
    print("\n2. Games from data (-EI game of an RND log, as 'lctgames build')")
    trials = 4 if quick else 20
    out = {}
    for sim, name, cfg in worlds:
        d = data_game_prices(sim, cfg, trials=trials, seed=[seed, 1])
        ta, g = d["analysis"], d["game"]
        poa, pos = ta.anarchy["symmetric"], ta.stability["symmetric"]
        ess = [e.p.round(2).tolist() for e in d["equilibria"] if e.ess]
        print(f"   {name}: {d['events']} events from {trials} RND trials, methods {g.methods}")
        print(
            f"     team optimum mix {ta.optimum.mix.round(2).tolist()} (team EI per conflict "
            f"{-ta.optimum.symmetric_value / 2:.3f}); ESS {ess}"
        )
        print(
            f"     price of anarchy {poa.ratio:.3f} (gap {poa.gap:.3f}), of stability "
            f"{pos.ratio:.3f}; over ESS {ta.anarchy['ess'] and ta.anarchy['ess'].ratio}"
        )
        out[name] = {"methods": list(g.methods), "A": g.A.tolist(), **ta.to_dict()}
    return out


def part_selectors(worlds, quick: bool, seed: int, trials: int | None) -> dict:
    print("\n3. Selectors side by side (same worlds, same seeds)")
    out = {}
    for sim, name, cfg in worlds:
        n = trials or (4 if quick else (40 if sim == "maze" else 16))
        sels = MAZE_SELECTORS if sim == "maze" else FORAGE_SELECTORS
        t0 = time.perf_counter()
        res = compare_selectors(sim, cfg, sels, trials=n, seed=seed)
        what = OUTPUT[sim][1]
        print(f"\n   {name}: {n} trials per selector ({time.perf_counter() - t0:.0f} s)")
        print(
            f"   {'selector':<14} {what + ' [95% CI]':>24} {'team EI':>20} {'overhead':>20}  "
            f"method shares"
        )
        by = {o.selector: o for o in res}
        rows = []
        for o in res:
            d = o.to_dict()
            shares = " ".join(f"{k} {v:.2f}" for k, v in o.shares.items())
            print(
                f"   {o.selector:<14} {_fmt_ci(d['output_summary']):>24} "
                f"{_fmt_ci(d['team_ei_summary'], '.3f'):>20} "
                f"{_fmt_ci(d['overhead_summary'], '.3f'):>20}  {shares}"
            )
            rows.append(d)
        print(f"   difference to the selfish learner ({what}, Welch 95% CI):")
        for o in res:
            base = SELFISH.get(o.selector)
            if base == "ei" and "ei" not in by:
                base = "ssl"  # the maze's selfish SSL learner is named ssl
            if base is None or base not in by:
                continue
            dlt, lo, hi = welch(o.output, by[base].output)
            verdict = "better" if lo > 0 else ("worse" if hi < 0 else "no clear difference")
            ci = f"[{lo:+.1f}, {hi:+.1f}]"
            print(f"     {o.selector:<14} - {base:<5} {dlt:+7.1f} {ci}  {verdict}")
        print("   oracle partner term (exact EI of the opponent's cycle) against the estimate:")
        for o in res:
            ps = o.pair_stats
            if ps is None or ps["partner"] != "oracle":
                continue
            n_r = max(ps["rewards"], 1)
            print(
                f"     {o.selector:<14} {ps['rewards']} updates, {ps['waited'] / n_r:.1%} waited, "
                f"{ps['imputed'] / n_r:.1%} imputed; |oracle - estimate| "
                f"{ps['mean_abs_diff']:.3f}, means {ps['oracle_mean']:.3f} vs "
                f"{ps['estimate_mean']:.3f}, correlation {ps['correlation']:.2f}"
            )
        out[name] = rows
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (a check, ~1 minute)")
    ap.add_argument("--trials", type=int, help="trials per selector (default 40 maze, 16 forage)")
    ap.add_argument("--seed", type=int, default=17, help="base seed (default 17)")
    ap.add_argument("--only", choices=("dilemma", "maze", "forage"), help="one part or domain")
    ap.add_argument("--json", metavar="OUT", help="write every number as JSON")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    worlds = [w for w in settings(args.quick) if args.only in (None, w[0])]
    out = {"quick": args.quick, "seed": args.seed}
    if args.only in (None, "dilemma"):
        out["dilemma"] = part_dilemma(args.quick, args.seed)
    if args.only != "dilemma":
        out["games"] = part_games(worlds, args.quick, args.seed)
        out["selectors"] = part_selectors(worlds, args.quick, args.seed, args.trials)
    print(f"\n({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    if args.json:
        from lctgames.core.io import atomic_write_text, json_ready

        atomic_write_text(args.json, json.dumps(json_ready(out, "results"), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
