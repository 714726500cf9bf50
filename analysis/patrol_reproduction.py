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
    python analysis/patrol_reproduction.py --record docs/results/patrol_reproduction.json
    python analysis/patrol_reproduction.py --render docs/results/patrol_reproduction.json

``--record FILE.json`` writes the numbers README.md quotes with the run's settings;
``--render FILE.json`` rewrites README.md's generated section on the patrol results from it
(``tests/test_readme_patrol.py`` checks that the two agree).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from lctgames.core.generated import fill_paragraphs, write_generated_section
from lctgames.core.io import atomic_write_text
from lctgames.experiments.patrol import (
    MULTIPLIERS,
    gamma_study,
    mean_band,
    multiplier_study,
    sharing_study,
)
from lctgames.sim.patrol import PatrolConfig, simulate_patrol

README = Path(__file__).resolve().parents[1] / "README.md"
SECTION = "patrol results"
SECTIONS = ("multipliers", "gamma", "team")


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


def band(x) -> list[float]:
    """``[mean, lo, hi]`` of a 1-D sample, as :func:`ci` prints it (for ``--record``)."""
    return [float(v[0]) for v in mean_band(np.asarray(x, dtype=float)[:, None])]


def multipliers(args) -> dict:
    print("\n1. Multipliers of the initial Q values (one agent)")
    out = multiplier_maps(args)
    if args.reseed is not None:
        print(f"\n1b. The same with seed {args.reseed} (is the W/E share's order robust?)")
        out["reseeded"] = {
            "seed": args.reseed,
            **multiplier_maps(argparse.Namespace(**{**vars(args), "seed": args.reseed})),
        }
    return out


def multiplier_maps(args) -> dict:
    """The multiplier study on maps A and B with ``args.seed``: printed, and its numbers."""
    out = {}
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
        rows, rec = {}, {}
        for m in MULTIPLIERS:
            s = study[m]
            steps, comp = s["episode_steps"].astype(float), s["complete"]
            rows[m] = (s["west_east"], later(steps).mean())
            rec[f"{m:g}"] = {
                "west_east": float(s["west_east"]),
                "complete": float(comp.mean()),
                "first": band(steps[:, 0]),
                "later": band(later(steps)),
            }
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
        out[mp] = {
            "multipliers": rec,
            "best": best,
            "order_west_east": order_we,
            "order_performance": order_perf,
        }
    return out


def discounts(args) -> dict:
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
    first, rest, rec = {}, {}, {}
    for g in gs:
        steps = study[g].astype(float)
        first[g], rest[g] = steps[:, 0].mean(), later(steps).mean()
        rec[f"{g:g}"] = {
            "complete": float(study[g, "complete"].mean()),
            "first": band(steps[:, 0]),
            "later": band(later(steps)),
        }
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
    return {
        "gammas": rec,
        "first_shortest": min(first, key=first.get),
        "first_longest": max(first, key=first.get),
        "later_shortest": min(rest, key=rest.get),
    }


def team(args) -> dict:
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
    return {
        "speedup": float(speed),
        "overlap_first": {"shared": float(first[0]), "private": float(first[1])},
        "overlap_later": {"shared": float(last[0]), "private": float(last[1])},
        "complete": {
            "solo": float(solo.complete.mean()),
            "shared": float(sh.complete.mean()),
            "private": float(pr.complete.mean()),
        },
    }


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


def _steps(v: float, cap: int) -> str:
    """Mean steps per episode, or "the cap" when every episode ran out of steps."""
    return "the cap" if v >= cap else f"{v:.0f}"


def _and(words: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return " and ".join([", ".join(words[:-1]), words[-1]]) if len(words) > 1 else "".join(words)


def _band(b: list[float]) -> str:
    return f"{b[0]:.0f} [{b[1]:.0f}, {b[2]:.0f}]"


def _maps(names: list[str]) -> str:
    """Where the West/East share follows the performance order: ``names`` of the maps."""
    if len(names) == 2:
        return "on both maps"
    if not names:
        return "on neither map"
    return f"on map {names[0]} but not on map {'B' if names[0] == 'A' else 'A'}"


def render_section(record: dict) -> str:
    """README's generated sentences on the patrol reproduction, from ``--record``'s JSON."""
    st, mu, ga, tm = record["settings"], record["multipliers"], record["gamma"], record["team"]
    cap = st["cap"]
    bests = {mp: mu[mp]["best"] for mp in ("A", "B")}
    if len(set(bests.values())) == 1:
        best = f"multiplier {bests['A']:g} gives the fewest steps per later episode on both maps"
    else:
        best = (
            f"the fewest steps per later episode come with multiplier {bests['A']:g} on map A "
            f"and {bests['B']:g} on map B"
        )

    def against(mp: str) -> str:
        rows, order = mu[mp]["multipliers"], mu[mp]["order_performance"]
        b = rows[f"{order[0]:g}"]["later"]
        rest = [f"{_steps(rows[f'{m:g}']['later'][0], cap)} for x{m:g}" for m in order[1:]]
        head = _band(b) if b[0] < cap else "the cap"
        return f"{mp}: {head} against {_and(rest)}"

    chose = "as the paper chose" if set(bests.values()) == {100} else "where the paper chose 100"

    def follows(m: dict) -> list[str]:
        return [mp for mp in ("A", "B") if m[mp]["order_west_east"] == m[mp]["order_performance"]]

    again = mu.get("reseeded")
    again_seed = "" if again is None else f"; {again['seed']} for the repeated multiplier study"
    if again is None:
        robust = ""
    elif follows(again) == follows(mu):
        robust = f" (likewise with seed {again['seed']})"
    else:
        robust = (
            f" (and {_maps(follows(again))} with seed {again['seed']}, so the paper's link "
            "between the two is not robust)"
        )
    gs = ga["gammas"]
    g9 = gs["0.9"]["complete"]
    finishes = (
        "never finishes an episode within the cap"
        if g9 == 0
        else f"finishes {g9:.0%} of its episodes within the cap"
    )
    firsts = {g: v["first"][0] for g, v in gs.items()}
    longest = [g for g, v in firsts.items() if v == max(firsts.values())]
    if "0.9" not in longest:
        explores = f"not so here: γ = {_and(longest)} explores most"
    elif len(longest) > 1:
        others = _and([g for g in longest if g != "0.9"])
        explores = f"as here, tied with γ = {others}"
    else:
        explores = "as here"
    shortest = "which is reproduced" if ga["later_shortest"] == 0.9 else "which is not reproduced"
    x100 = mu["A"]["multipliers"]["100"]
    f100, l100 = x100["first"][0], x100["later"][0]
    fall = "fall" if l100 < f100 else "do not fall"
    of, ol = tm["overlap_first"], tm["overlap_later"]
    lower_first = round(of["shared"], 2) < round(of["private"], 2)
    lower_later = round(ol["shared"], 2) < round(ol["private"], 2)
    if round(ol["shared"], 2) == round(ol["private"], 2):
        later_txt = f"{ol['shared']:.2f} both later"
    else:
        later_txt = f"{ol['shared']:.2f} against {ol['private']:.2f} later"
    when = {
        (True, False): "lowers the overlap of the agents' visited cells in the first episode only",
        (True, True): "lowers the overlap of the agents' visited cells in every episode",
        (False, True): "lowers the overlap of the agents' visited cells in later episodes only",
        (False, False): "does not lower the overlap of the agents' visited cells",
    }[lower_first, lower_later]
    return fill_paragraphs(
        f"`analysis/patrol_reproduction.py` measures the paper's claims ({st['trials']} trials, "
        f"{st['episodes']} episodes, {cap}-step cap; means over the trials with 95% t "
        f"intervals): {best} ({against('A')}; {against('B')}), {chose}; the share of west/east "
        f"choices at the T-junction follows the performance order {_maps(follows(mu))}"
        f"{robust}; "
        f"γ = {ga['later_shortest']:g} is best in later episodes and γ = 0.9 {finishes} (the "
        f"paper finds 0.9 explores most in the first episode, {explores}, but then finds the "
        f"shortest path, {shortest}); steps per episode {fall} with learning (A, x100: "
        f"{f100:.0f} in the first episode, {l100:.0f} later); four agents eat all dots "
        f"{tm['speedup']:.1f}x faster than one, and sharing {when} (mean Jaccard "
        f"{of['shared']:.2f} against {of['private']:.2f}; {later_txt}). "
        f"The run (seed {st['seed']}{again_seed}) took {record['cpu_s']:.0f} s of CPU time; "
        "`--record docs/results/patrol_reproduction.json` writes these numbers and `--render` "
        "with that file rewrites this paragraph (`tests/test_readme_patrol.py` checks both)."
    )


def parser() -> argparse.ArgumentParser:
    """The command line; its defaults are the full run README.md quotes."""
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--cap", type=int, default=4000, help="max steps per episode")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument(
        "--reseed",
        type=int,
        default=2027,
        help="also run the multiplier study with this seed (robustness of its orders)",
    )
    p.add_argument("--only", choices=SECTIONS, default=None)
    p.add_argument("--record", metavar="FILE.json", help="write the numbers README.md quotes")
    p.add_argument(
        "--render", metavar="FILE.json", help="only render README.md's patrol results from it"
    )
    return p


def main(argv=None) -> int:
    p = parser()
    args = p.parse_args(argv)
    if args.render:
        record = json.loads(Path(args.render).read_text(encoding="utf-8"))
        write_generated_section(README, SECTION, render_section(record))
        return 0
    if args.record and args.only is not None:
        p.error("--record needs every section: leave out --only")
    t0, c0 = time.perf_counter(), time.process_time()
    print(
        f"seed 001 patrol reproduction: {args.trials} trials, {args.episodes} episodes, "
        f"episode cap {args.cap} steps; γ = 0.1, α = 1/N(s,a), incremental dots = streak"
    )
    record: dict = {
        "settings": {
            "trials": args.trials,
            "episodes": args.episodes,
            "cap": args.cap,
            "seed": args.seed,
            "reseed": args.reseed,
        }
    }
    for name, fn in zip(SECTIONS, (multipliers, discounts, team), strict=True):
        if args.only in (None, name):
            record[name] = fn(args)
            print(f"  [{name} done, {time.perf_counter() - t0:.0f} s]", file=sys.stderr)
    if args.record:
        record["cpu_s"] = time.process_time() - c0
        record["wall_s"] = time.perf_counter() - t0
        atomic_write_text(args.record, json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
