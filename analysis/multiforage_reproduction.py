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

Usage::

    python analysis/multiforage_reproduction.py [--config analysis/multiforage_study.toml] \
        [--workers 2] [--out analysis/out] [--quick]

``--quick`` runs a small version (1, 2 and 4 robots, 6 training trials, 2 environments)
into ``<out>/multiforage_quick.jsonl``, to check the pipeline in a minute.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressBar
from lctgames.experiments.multiforage import SEED_REWARDS, cell_stats, findings, pool
from lctgames.sweep import load_config, parse_config, read_records, run_sweep

HERE = Path(__file__).resolve().parent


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


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(HERE / "multiforage_study.toml"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "out"))
    ap.add_argument("--quick", action="store_true", help="a small study, for checks")
    args = ap.parse_args(argv)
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
    with ProgressBar("multiforage study", None, unit="run") as bar:
        run_sweep(config, out=records_path, workers=args.workers, progress=bar, log=bar.write)
    wall = time.perf_counter() - t0
    records = [r["result"] for r in read_records(records_path)]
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


if __name__ == "__main__":
    main()
