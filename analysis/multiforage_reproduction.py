"""Reproduce Balch's findings on reward and diversity in multirobot foraging.

Runs the study of ``analysis/multiforage_study.toml`` through ``lctgames.sweep`` (two
worker processes, resumable: a rerun only does what is missing), pools the teams of all
runs and prints and writes

* the performance table (attractors delivered in 10 minutes, mean and 95% CI over teams,
  per reward and team size; seed Fig. 2), with the hand-coded strategy;
* policy changes per robot and training trial (seed Fig. 3, 8 robots);
* social entropy H and hierarchic social entropy S per reward and team size (Fig. 4);
* the Spearman correlations of diversity and performance (seed: r = -0.96);
* a verdict on each of the paper's four claims (:func:`lctgames.experiments.multiforage.findings`).

Outputs go to ``<out>/multiforage_tables.md`` and ``<out>/multiforage_findings.json``.
``--record FILE.json`` also writes every number README.md's Balch section quotes, with the
teams they come from and the study's settings (``docs/results/multiforage_study.json``);
``--render FILE.json`` rewrites that generated section of README.md from such a file, and
``--from-records`` records the runs already in the records file without running the missing
ones.  ``tests/test_readme_balch.py`` checks the section against the file.

Usage::

    python analysis/multiforage_reproduction.py [--config analysis/multiforage_study.toml] \
        [--workers 2] [--out analysis/out] [--quick] [--record FILE.json [--from-records]]
    python analysis/multiforage_reproduction.py --render docs/results/multiforage_study.json

``--quick`` runs a small version (1, 2 and 4 robots, 6 training trials, 2 environments)
into ``<out>/multiforage_quick.jsonl``, to check the pipeline in a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from lctgames.core.generated import fill_paragraphs, write_generated_section
from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressBar
from lctgames.experiments.multiforage import SEED_REWARDS, cell_stats, findings, pool
from lctgames.sweep import load_config, parse_config, read_records, run_sweep

HERE = Path(__file__).resolve().parent
README = HERE.parent / "README.md"
SECTION = "balch1999 multiforage study"
#: the team sizes of README's table of deliveries (the script's own tables show all)
README_SIZES = (1, 2, 4, 8)
#: the team values a record keeps per cell (pool()'s names; changes_train per team)
TEAM_VALUES = ("delivered", "hierarchic_entropy", "entropy", "changes_train")


def _ci(s: dict, fmt: str = "{:.1f}") -> str:
    lo, hi = s["ci95"]
    if s["mean"] is None:
        return ""
    if lo is None or hi is None:
        return fmt.format(s["mean"])
    return f"{fmt.format(s['mean'])} [{fmt.format(lo)}, {fmt.format(hi)}]"


def tables(rows, sizes, rewards) -> str:
    by = {(r["reward"], r["n_agents"]): r for r in rows}
    parts = []
    for key, title, fmt in (
        ("delivered", "Attractors delivered in 10 minutes (mean [95% CI] over teams)", "{:.1f}"),
        ("hierarchic_entropy", "Hierarchic social entropy S (mean [95% CI])", "{:.2f}"),
        ("entropy", "Social entropy H at clustering distance 0.25 (mean [95% CI])", "{:.2f}"),
        ("changes_train", "Policy changes per robot and training trial (mean [95% CI])", "{:.1f}"),
        ("changes_late", "Policy changes per robot and trial, last fifth of training", "{:.1f}"),
    ):
        head = "| reward | " + " | ".join(f"{n} robot{'s' if n > 1 else ''}" for n in sizes) + " |"
        lines = [f"### {title}", "", head, "|---|" + "---|" * len(sizes)]
        for rw in rewards:
            cells = [
                _ci(by[(rw, n)][key], fmt) if (rw, n) in by and key in by[(rw, n)] else ""
                for n in sizes
            ]
            if any(cells):
                lines.append(f"| {rw} | " + " | ".join(cells) + " |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts)


# --- the recorded study (--record) and README's generated section (--render)


def teams_of(pooled: dict) -> dict:
    """Every team's values the README's numbers come from: ``{reward: {n: {name: list}}}``
    (``changes_train``: the team's policy changes per robot and trial over the training)."""
    out: dict = {}
    for (reward, n), v in sorted(pooled.items()):
        cell = {k: v[k].tolist() for k in TEAM_VALUES[:3]}
        if "policy_changes" in v and "delivered_train" in v:  # learning teams only
            T = v["delivered_train"].shape[1]
            cell["changes_train"] = v["policy_changes"][:, :T].mean(axis=1).tolist()
        out.setdefault(reward, {})[str(n)] = cell
    return out


def pooled_of(teams: dict) -> dict:
    """:func:`teams_of`'s values as :func:`pool`'s cells again: a training of one trial whose
    policy changes are each team's mean, so :func:`measures` gives the recorded numbers."""
    out = {}
    for reward, by_size in teams.items():
        for n, cell in by_size.items():
            v = {k: np.asarray(cell[k], dtype=float) for k in TEAM_VALUES[:3]}
            if "changes_train" in cell:
                v["policy_changes"] = np.asarray(cell["changes_train"], dtype=float)[:, None]
                v["delivered_train"] = np.zeros((len(v["delivered"]), 1))
            out[(reward, int(n))] = v
    return out


def measures(pooled: dict) -> dict:
    """The numbers README's Balch section quotes, all from :func:`cell_stats` and
    :func:`findings` of the pooled teams."""
    rows = cell_stats(pooled)
    sizes = sorted({n for (_, n) in pooled})
    n8 = max(sizes)
    found = findings(pooled, convergence_size=n8)
    if len(found) != 4:
        raise ValueError(f"findings decided {len(found)} of the 4 claims: too few cells")
    perf, conv, div, corr = found
    pc, dc = perf["counts"], div["counts"]
    mean = perf["numbers"]
    at_max = np.concatenate([
        pooled[(r, n)]["entropy"] >= math.log2(n) - 1e-9
        for (r, n) in pooled if n >= 2 and r != "hand-coded"
    ])  # fmt: skip
    delivered = {
        r: [mean_of(rows, r, n, "delivered") for n in sizes] for r in {r for r, _ in pooled}
    }
    converges_at = [
        n for n in sizes
        if findings({c: v for c, v in pooled.items() if c[1] == n}, convergence_size=n)[1]["holds"]
        is True
    ]  # fmt: skip
    return {
        "sizes": sizes,
        "cells": [
            {k_: row[k_] for k_ in ("reward", "n_agents", "teams", *TEAM_VALUES) if k_ in row}
            for row in rows
        ],
        "findings": [{k_: f[k_] for k_ in ("claim", "holds", "detail")} for f in found],
        "performance": {
            "holds": perf["holds"],
            "sizes": pc["sizes"],
            "local_like_shaped": pc["local_like_shaped"],
            "local_beats_global": pc["local_beats_global"],
            "shaped_beats_global": pc["shaped_beats_global"],
            "local_mean_above_global": [
                n for n in sizes if mean[f"local@{n}"] > mean[f"global@{n}"]
            ],
            "shaped_minus_local": [mean[f"shaped@{n}"] - mean[f"local@{n}"] for n in sizes],
        },
        "convergence": {
            "holds": conv["holds"],
            "size": n8,
            "changes": conv["numbers"],
            "holds_at": converges_at,
        },
        "diversity": {
            "holds": div["holds"],
            "sizes": dc["sizes"],
            "global_most": dc["global_most"],
            "shaped_least": dc["shaped_least"],
            "size": n8,
            "S": {r: div["numbers"][f"{r}@{n8}"] for r in SEED_REWARDS},
        },
        "correlation": {
            "holds": corr["holds"],
            "within_size": corr["numbers"]["within_size"],
            "cells": corr["numbers"]["cells"],
        },
        "entropy_at_log2_n": {"share_of_teams": float(at_max.mean()), "teams": int(at_max.size)},
        "ei_least_at": [
            n
            for i, n in enumerate(sizes)
            if "ei" in delivered
            and all(delivered["ei"][i] < delivered[r][i] for r in delivered if r != "ei")
        ],  # fmt: skip
    }


def mean_of(rows, reward, n, key):
    """The mean of ``key`` in the cell_stats row of (reward, n)."""
    (row,) = [r for r in rows if r["reward"] == reward and r["n_agents"] == n]
    return row[key]["mean"]


def study_record(runs: list[dict], config, quick: bool) -> dict:
    """The recorded study (sweep records ``runs``): its settings, every team's values and
    :func:`measures`."""
    settings = runs[0]["params"]
    if any(r["params"] != settings for r in runs):
        raise SystemExit("the records file holds runs of different settings: not one study")
    pooled = pool(r["result"] for r in runs)
    return {
        "study": "analysis/multiforage_study.toml" + (" (--quick)" if quick else ""),
        "quick": quick,
        "settings": settings,
        "seed": config.base_seed,
        "replicates": config.replicates,
        "runs": len(runs),
        "run_replicates": [r["replicate"] for r in runs],
        "run_seeds": [r["seed"] for r in runs],
        "run_wall_s": [r["wall_time"] for r in runs],
        "teams": teams_of(pooled),
        **measures(pooled),
    }


def _minus(text: str) -> str:
    return text.replace("-", "−")


def _p(p: float) -> str:
    if p >= 1e-3:
        return f"{p:.2g}"
    mant, exp = f"{p:.0e}".split("e")
    sup = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
    return f"{mant}·10{str(int(exp)).translate(sup)}"


def _ranges(sizes: list[int]) -> str:
    """``[1, 2, 3, 5]`` -> ``1–3 and 5``."""
    parts, run = [], []
    for n in sizes:
        if run and n != run[-1] + 1:
            parts.append(run)
            run = []
        run.append(n)
    if run:
        parts.append(run)
    txt = [f"{r[0]}" if len(r) == 1 else f"{r[0]}–{r[-1]}" for r in parts]
    return " and ".join([", ".join(txt[:-1]), txt[-1]]) if len(txt) > 1 else "".join(txt)


def _of(x: int, k: int) -> str:
    return f"all {k}" if x == k else f"none of the {k}" if x == 0 else f"{x} of {k}"


VERDICT = {True: "yes", False: "no", "partly": "partly"}


def render_section(record: dict) -> str:
    """README's generated Balch section (the study's sentence, the table of deliveries, the
    claims table and the sentence on H), from ``--record``'s JSON."""
    st = record["settings"]
    runs, trials = record["runs"], st["trials"]
    teams = {c["teams"] for c in record["cells"]}
    walls = [w / 60 for w in record["run_wall_s"]]
    lo, hi = f"{min(walls):.2g}", f"{max(walls):.2g}"
    wall = lo if lo == hi else f"{lo}–{hi}"
    subset = ""
    if record["quick"]:
        subset = " This is the script's --quick study, not the full one."
    elif runs < record["replicates"]:
        subset = (
            f" The study's config has {record['replicates']} runs; {runs} of them "
            f"{'was' if runs == 1 else 'were'} run and recorded, so every cell has "
            f"{'/'.join(str(t) for t in sorted(teams))} teams."
        )
    intro = fill_paragraphs(
        f"Results of the study ({'/'.join(str(t) for t in sorted(teams))} teams per cell, one "
        f"random environment each: {runs} run{'s' if runs > 1 else ''} × {trials}; "
        f"{st['train']} training and {st['evaluate']} evaluation trials of {st['minutes']:g} "
        f"minutes per team; means with 95% Student-t intervals over the teams; each run took "
        f"{wall} minutes of wall time, one worker per run, which bounds its processor time; "
        "`python "
        f"analysis/multiforage_reproduction.py --record docs/results/multiforage_study.json` "
        f"records the numbers, `--render` writes this section from them).{subset}"
    )
    by = {(c["reward"], c["n_agents"]): c for c in record["cells"]}
    sizes = [n for n in README_SIZES if n in record["sizes"]]
    rewards = list(st["rewards"]) + (["hand-coded"] if st.get("hand_coded") else [])
    head = "| attractors delivered | " + " | ".join(
        f"{n} robot{'s' if n > 1 else ''}" for n in sizes
    ) + " |"  # fmt: skip
    table = [head, "|---|" + "---|" * len(sizes)]
    for rw in rewards:
        table.append(f"| {rw} | " + " | ".join(_ci(by[(rw, n)]["delivered"]) for n in sizes) + " |")

    pf, cv, dv, co = (record[k] for k in ("performance", "convergence", "diversity", "correlation"))
    k = pf["sizes"]
    gap = pf["shaped_minus_local"]
    above = pf["local_mean_above_global"]
    gap_txt = (
        f"shaped delivers {min(gap):.0f}–{max(gap):.0f} more" if min(gap) > 0
        else _minus(f"shaped − local from {min(gap):.1f} to {max(gap):.1f}")
    )  # fmt: skip
    perf = (
        f"{VERDICT[pf['holds']]}: shaped beats global at {_of(pf['shaped_beats_global'], k)} "
        f"sizes, local beats global significantly at {_of(pf['local_beats_global'], k)} "
        f"(local's mean higher at {_ranges(above) + ' robots' if above else 'no size'}), "
        f"local ≈ shaped at {_of(pf['local_like_shaped'], k)} ({gap_txt})"
    )
    order = sorted(cv["changes"], key=cv["changes"].__getitem__)
    conv = (
        f"{VERDICT[cv['holds']]} at the paper's {cv['size']} robots (policy changes per robot "
        "and training trial: " + ", ".join(f"{r} {cv['changes'][r]:.0f}" for r in order)
        + "); shaped fewest and significantly so (Welch p < 0.05) at "
        + (f"{_ranges(cv['holds_at'])} robots" if cv["holds_at"] else "no team size")
    )  # fmt: skip
    kd = dv["sizes"]
    if dv["global_most"] == dv["shaped_least"] == kd:
        div = f"yes at all {kd} team sizes"
    else:
        div = (
            f"{VERDICT[dv['holds']]}: global most diverse at {_of(dv['global_most'], kd)} team "
            f"sizes, shaped least at {_of(dv['shaped_least'], kd)}"
        )
    order = sorted(dv["S"], key=dv["S"].__getitem__, reverse=True)
    div += (
        f" (hierarchic S at {dv['size']} robots: "
        + ", ".join(f"{r} {dv['S'][r]:.2f}" for r in order) + ")"
    )  # fmt: skip
    w, c = co["within_size"], co["cells"]
    corr = _minus(
        f"{VERDICT[co['holds']]}: within team sizes r = {w['r']:.2f} (p = {_p(w['p'])}, "
        f"{w['n']} cells); over cells with the size left in r = {c['r']:+.2f} (p = {_p(c['p'])}"
        + ("; bigger teams deliver more and differ more)" if c["r"] > 0 else ")")
    )
    claims = [
        "| Balch 1999 claim | here |",
        "|---|---|",
        f"| local ≈ shaped > global in performance | {perf} |",
        f"| shaped converges fastest | {conv} |",
        f"| global most diverse, shaped least | {div} |",
        f"| diversity and performance negatively correlated (r = −0.96) | {corr} |",
    ]
    share = record["entropy_at_log2_n"]["share_of_teams"]
    least = record["ei_least_at"]
    where = "every team size" if least == record["sizes"] else f"{_ranges(least)} robots"
    ei = f"; `ei` alone, which delivers the least at {where}, makes robots avoid conflicts "
    after = fill_paragraphs(
        f"H at distance {st['threshold']:g} reaches log2 N (every robot its own group) for "
        f"{share:.0%} of the learning teams of 2 or more robots, so S carries the comparison"
        + (f"{ei}rather than forage." if least else ".")
    )
    return "\n\n".join([intro, "\n".join(table), "\n".join(claims), after])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(HERE / "multiforage_study.toml"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "out"))
    ap.add_argument("--quick", action="store_true", help="a small study, for checks")
    ap.add_argument(
        "--record", metavar="FILE.json", help="write README's numbers, their teams and settings"
    )
    ap.add_argument(
        "--from-records",
        action="store_true",
        help="use the finished runs in the records file; do not run the missing ones",
    )
    ap.add_argument(
        "--render", metavar="FILE.json", help="only rewrite README.md's Balch section from it"
    )
    args = ap.parse_args(argv)
    if args.render:
        record = json.loads(Path(args.render).read_text(encoding="utf-8"))
        write_generated_section(README, SECTION, render_section(record))
        return
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    config = load_config(args.config)
    data = dict(config.raw)
    if args.quick:
        data["fixed"] = {**data["fixed"], "agents": [1, 2, 4], "train": 6, "evaluate": 2}
        data["fixed"]["trials"] = 2
        data["out"] = str(out / "multiforage_quick.jsonl")
        config = parse_config(data, f"{args.config} (quick)")
    records_path = Path(data["out"]) if args.quick else config.out
    t0 = time.perf_counter()
    if not args.from_records:
        with ProgressBar("multiforage study", None, unit="run") as bar:
            run_sweep(config, out=records_path, workers=args.workers, progress=bar, log=bar.write)
    wall = time.perf_counter() - t0
    runs = list(read_records(records_path))
    if not runs:
        raise SystemExit(f"{records_path}: no finished runs")
    records = [r["result"] for r in runs]
    pooled = pool(records)
    rows = cell_stats(pooled)
    fixed = config.fixed
    sizes = sorted({n for (_, n) in pooled})
    rewards = list(fixed["rewards"]) + (["hand-coded"] if fixed.get("hand_coded") else [])
    text = [
        "## Balch 1999 reproduction: reward and diversity in multirobot foraging",
        "",
        f"{len(records)} runs x {fixed['trials']} independent trials (environments) = "
        f"{len(records) * fixed['trials']} teams per (reward, team size); "
        f"{fixed['train']} training + {fixed['evaluate']} evaluation trials of "
        f"{fixed['minutes']:g} minutes per team (sweep wall time this session {wall:.0f} s).",
        "",
        tables(rows, sizes, rewards),
        "",
        "### Findings",
        "",
        "| Balch 1999 claim | reproduced | numbers |",
        "|---|---|---|",
    ]
    found = findings(pooled, convergence_size=max(sizes))
    for f in found:
        verdict = {True: "yes", False: "no", "partly": "partly"}[f["holds"]]
        text.append(f"| {f['claim']} | {verdict} | {f['detail']} |")
    md = "\n".join(text) + "\n"
    print(md)
    atomic_write_text(out / "multiforage_tables.md", md)
    doc = {"cells": rows, "findings": found, "seed_rewards": list(SEED_REWARDS)}
    atomic_write_text(out / "multiforage_findings.json", json.dumps(doc, indent=1) + "\n")
    print(f"wrote {out / 'multiforage_tables.md'} and multiforage_findings.json", file=sys.stderr)
    if args.record:
        record = study_record(runs, config, args.quick)
        atomic_write_text(args.record, json.dumps(record, indent=1, ensure_ascii=False) + "\n")
        print(f"wrote {args.record}", file=sys.stderr)


if __name__ == "__main__":
    main()
