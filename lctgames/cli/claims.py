"""``lctgames claims``: list, check and report the claims of the thesis and the other sources."""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from lctgames.cli import COMMANDS, options
from lctgames.cli.outputs import JSON_SUFFIXES, plan_outputs
from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressBar
from lctgames.errors import LctInputError
from lctgames.experiments.claims import (
    RunOptions,
    check_claim,
    claim_by_id,
    load_claims,
    load_results,
    record_results,
    region_claim,
)
from lctgames.experiments.claims_report import findings_markdown
from lctgames.figures.claims import region_figure

HELP = COMMANDS["claims"]

DESCRIPTION = """\
Every reproduced or refuted claim is a check: a sentence of a source, an experiment (a sweep
task with its parameters) and a predicate on its records, with the parameters the source
leaves unstated and their plausible ranges (lctgames/data/claims/*.toml).

  lctgames claims list                       the claims, their sources and recorded verdicts
  lctgames claims check ID... [--quick]      run claims at the defaults: holds / fails /
                                             inconclusive, with the statistic and its CI
  lctgames claims check ID --region          sweep the unstated parameters: the share of
                                             the region where the claim holds, the deciding
                                             parameter, and a map (--plot DIR)
  lctgames claims report --out findings.md   the findings page from the recorded results

ID may be 'all'. --out FILE records the results (merged into FILE, e.g. the package's
lctgames/data/claims/results.json); --records DIR keeps the sweeps' records, so an
interrupted check resumes and claims sharing an experiment share its runs."""


def register(sub) -> None:
    p = sub.add_parser(
        "claims",
        help=HELP,
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("action", choices=("list", "check", "report"), help="what to do")
    p.add_argument("ids", nargs="*", metavar="ID", help="claim ids ('all': every claim)")
    p.add_argument("--quick", action="store_true", help="the small version of each check")
    p.add_argument("--region", action="store_true", help="sweep the unstated parameters")
    options.add_execution_options(p)
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument(
        "--out",
        "-o",
        metavar="FILE",
        help="check: merge the results into this JSON results file; report: the Markdown file",
    )
    p.add_argument(
        "--results",
        metavar="FILE",
        help="list/report: the results file to read (default: the package's recorded results)",
    )
    p.add_argument("--records", metavar="DIR", help="keep the sweep records here (resumable)")
    p.add_argument("--plot", metavar="DIR", help="--region: write a map figure per claim here")
    p.add_argument(
        "--claims",
        metavar="FILE",
        action="append",
        help="a claim file to use instead of the built-in ones (repeatable)",
    )
    p.add_argument(
        "--progress",
        action="store_true",
        default=None,
        help="show the progress bar even when stderr is not a terminal",
    )
    p.set_defaults(func=run)


def _refuse(args, allowed: set[str]) -> None:
    for opt in ("quick", "region", "workers", "scheduler", "records", "plot", "json", "out"):
        val = getattr(args, opt)
        if opt not in allowed and val not in (None, False):
            raise LctInputError(f"--{opt} does not apply to 'claims {args.action}'")


def _list(args, files) -> int:
    _refuse(args, {"json"})
    recorded = load_results(args.results)["claims"]
    rows = []
    for f in files:
        for c in f.claims:
            rec = recorded.get(c.id, {})
            region = rec.get("region")
            rows.append({
                "id": c.id,
                "source": c.source,
                "task": c.task.name,
                "verdict": rec.get("default", {}).get("verdict"),
                "quick": rec.get("quick", {}).get("verdict"),
                "region_holds": None if region is None else region["shares"]["holds"],
                "deciding": None if region is None else region["deciding"],
                "pending": c.pending,
                "unstated": [a.param for a in c.unstated],
            })  # fmt: skip
    if args.json:
        print(json.dumps(rows, indent=1, ensure_ascii=False))
        return 0
    for r in rows:
        region = "" if r["region_holds"] is None else f", region {r['region_holds']:.0%}"
        verdict = r["verdict"] or "not checked"
        print(f"{r['id']:<42} {verdict:<12} {r['source']}{region}")
    return 0


def _print_outcome(claim, res, quick: bool) -> None:
    mode = "quick version" if quick else "at the defaults"
    print(f"{claim.id} ({claim.source}), {mode}: {res.outcome.verdict}")
    for line in res.outcome.lines("  ")[:40]:
        print(line)
    for name, num in res.numbers.items():
        print(f"  {name} = {num['text']}")
    print(f"  ({res.runs} runs, {res.cpu_seconds:.1f} s of CPU)")


def _print_region(claim, reg) -> None:
    sh = reg.shares
    print(
        f"{claim.id}: region of {len(reg.points)} points over "
        + ", ".join(f"{k} ({len(v)})" for k, v in reg.axes.items())
        + f": holds at {sh['holds']:.0%}, fails at {sh['fails']:.0%}, inconclusive at "
        f"{sh['inconclusive']:.0%}"
    )
    if reg.default_verdict is not None:
        print(
            f"  at the point of the defaults ({json.dumps(reg.default)}; the region's own "
            f"runs): {reg.default_verdict}"
        )
    if reg.deciding is not None:
        print(f"  deciding parameter: {reg.deciding} ({reg.effects[reg.deciding]:.0%} of the "
              "verdict's variation)")  # fmt: skip
        for k, v in reg.by_value[reg.deciding].items():
            print(f"    {reg.deciding} = {k}: holds at {v['holds']:.0%}, fails at {v['fails']:.0%}")
    else:
        print("  the verdict is the same at every point")
    for p, why in reg.pending.items():
        print(f"  pending: {p}: {why}")


def _check(args, files) -> int:
    if not args.ids:
        raise LctInputError("claims check: name the claims (ids, or 'all')")
    if args.plot is not None and not args.region:
        raise LctInputError("--plot draws a region: use it with --region")
    if args.scheduler is not None and args.workers is not None:
        raise LctInputError("--workers applies to local runs; a Dask cluster has its own workers")
    claims = claim_by_id(files, args.ids)
    if args.region:
        for c in claims:
            if c.pending is not None:
                raise LctInputError(f"{c.where}: pending, so no region: {c.pending}")
    plan_outputs(
        "claims",
        inputs={"--claims": args.claims},
        files={"--out": (args.out, JSON_SUFFIXES)},
        folders={"--plot": args.plot},
    )
    if args.records is not None and not Path(args.records).is_dir():
        raise LctInputError(f"--records: folder {args.records} does not exist")
    mode = "quick" if args.quick else "default"
    entries: dict = {}
    out_json = []
    with tempfile.TemporaryDirectory(prefix="lctgames-claims-") as tmp:
        records = args.records if args.records is not None else tmp
        for c in claims:
            with ProgressBar(f"claim {c.id}", args.progress, unit="run") as bar:
                opt = RunOptions(args.workers, args.scheduler, records, bar, bar.write)
                reg = region_claim(c, mode, opt) if args.region else None
                res = None if args.region else check_claim(c, mode, opt)
            if reg is not None:
                entries[c.id] = {"region" if mode == "default" else "quick-region": reg.to_dict()}
                out_json.append({"id": c.id, "region": reg.to_dict()})
                if not args.json:
                    _print_region(c, reg)
                if args.plot is not None:
                    path = Path(args.plot) / f"{c.id}.png"
                    region_figure(reg, path, title=f"{c.id} ({c.source})")
                    if not args.json:
                        print(f"  map: {path}")
            else:
                assert res is not None
                entries[c.id] = {mode: res.to_dict()}
                out_json.append({"id": c.id, mode: res.to_dict()})
                if not args.json:
                    _print_outcome(c, res, args.quick)
    if args.json:
        print(json.dumps(out_json, indent=1, ensure_ascii=False))
    if args.out is not None:
        record_results(args.out, entries)
        if not args.json:
            print(f"recorded in {args.out}")
    return 0


def _report(args, files) -> int:
    _refuse(args, {"out"})
    if args.ids:
        raise LctInputError("claims report takes no claim ids (it reports every claim)")
    text = findings_markdown(files, load_results(args.results))
    if args.out is None:
        print(text, end="")
        return 0
    plan_outputs(
        "claims",
        inputs={"--results": args.results, "--claims": args.claims},
        files={"--out": (args.out, (".md",))},
    )
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}")
    return 0


def run(args) -> int:
    files = load_claims(args.claims)
    if args.action == "list":
        if args.ids:
            raise LctInputError("claims list takes no claim ids")
        return _list(args, files)
    if args.action == "report":
        return _report(args, files)
    return _check(args, files)
