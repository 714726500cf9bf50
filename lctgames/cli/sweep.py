"""``lctgames sweep``: run a parameter grid from a config file, resumably."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from lctgames.cli import COMMANDS, options, sweep_summary
from lctgames.cli.common import input_file
from lctgames.cli.outputs import JSONL_SUFFIXES, plan_outputs
from lctgames.core import budget
from lctgames.core.progress import ProgressBar
from lctgames.errors import LctInputError
from lctgames.sweep import (
    SweepAborted,
    estimate_sweep,
    expand_runs,
    load_config,
    manifest_path,
    record_key,
    run_sweep,
    task_listing,
)
from lctgames.sweep.records import existing_records

HELP = COMMANDS["sweep"]


EPILOG = """\
config (TOML; JSON with the same keys also works):
  task = "synth-game"        # a task below, or "package.module:function" (--allow-code)
  out = "sweep.jsonl"        # relative to the config file; --out overrides
  seed = 1                   # base seed; run seeds derive from it and the run's params
  replicates = 3             # seeds per grid point
  imports = []               # modules to import first, to register tasks (--allow-code)
  [fixed]                    # parameters of every run
  trials = 2
  [grid]                     # axes: every combination is run
  agents = [4, 8, 16]

a config is data: only the registered tasks below run. A "module:function" task or
'imports' makes the config run code it names (e.g. "subprocess:call" runs a command) with
your permissions: that needs --allow-code, for a config you wrote or trust.

tasks:
"""


def _task_lines() -> str:
    lines = []
    for name, description, params in task_listing():
        what = (description or "").rstrip(".")
        if params:
            what += f"; parameters: {', '.join(params)}"
        lines.append(f"  {name:<18} {what}")
    return "\n".join(lines)


def _cpus() -> int:
    return os.cpu_count() or 1


def register(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help=HELP,
        usage=sweep_summary.USAGE,
        description=HELP + ". Each finished run is appended to the output (JSON Lines, one "
        "record per run) at once, so rerunning an interrupted sweep only runs what is missing. "
        "A manifest <out>.manifest.json records package versions, the config, seeds and "
        "times.\n\n" + sweep_summary.DESCRIPTION,
        epilog=EPILOG + _task_lines(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "config",
        metavar="CONFIG",
        help=f"sweep config (.json or .toml), or '{sweep_summary.WORD}' and RESULTS",
    )
    p.add_argument(
        "--out", "-o", metavar="PATH", help="output JSON Lines file (default: the config's 'out')"
    )
    options.add_execution_options(p)
    p.add_argument(
        "--dry-run", action="store_true", help="list the runs (done or pending) and exit"
    )
    p.add_argument(
        "--allow-code",
        action="store_true",
        help="let the config run code of its own: import the modules of 'imports' and run a "
        "'module:function' task that is not a registered one, with your permissions (only "
        "for a config you wrote or trust)",
    )
    p.add_argument(
        "--progress",
        action="store_true",
        default=None,
        help="show the progress bar even when stderr is not a terminal",
    )
    sweep_summary.add_options(p)  # last: the options above are the run's
    p.set_defaults(func=run)


def _dry_run(config, out, workers) -> int:
    # (the config's grid was sized when it loaded: listing its runs fits the limits)
    records = existing_records(out) if out is not None else []
    est = estimate_sweep(config, workers or 1, records)
    runs = expand_runs(config)
    done = {record_key(r) for r in records}
    axes = " x ".join(f"{k}({len(v)})" for k, v in config.grid.items()) or "no axes"
    print(
        f"task {config.task.name}: {config.points} grid points [{axes}] x "
        f"{config.replicates} replicates = {len(runs)} runs, base seed {config.base_seed}"
    )
    print(f"output: {out if out is not None else '(none: set out or --out)'}")
    if config.task.estimate is not None:
        print(
            f"estimate of the runs to do: about {budget.format_bytes(est.bytes)} of memory, "
            f"{budget.format_seconds(est.seconds)} with {workers or 1} worker(s)"
        )
    print(f"{'run':>5} {'rep':>3} {'seed':>20}  status   params")
    n_done = 0
    for r in runs:
        status = "done" if r.key in done else "pending"
        n_done += status == "done"
        params = json.dumps({k: r.params[k] for k in config.grid} or r.params)
        print(f"{r.index:>5} {r.replicate:>3} {r.seed:>20}  {status:<8} {params}")
    print(f"{n_done} done, {len(runs) - n_done} pending")
    return 0


def run(args) -> int:
    if args.config == sweep_summary.WORD:
        return sweep_summary.run(args)
    sweep_summary.refuse_summary_options(args)
    config = load_config(input_file(args.config, "sweep config file"), allow_code=args.allow_code)
    out = Path(args.out) if args.out else config.out
    if out is not None:
        # checked, not staged: the sweep appends each finished run at once (resumable);
        # a dry run checks them too (it reads the output to say what is done)
        plan_outputs(
            "sweep",
            inputs={"CONFIG": args.config},
            files={
                "--out": (out, JSONL_SUFFIXES, False),
                "--out (manifest)": (manifest_path(out), (".json",), False),
            },
        )
    if args.dry_run:
        return _dry_run(config, out, args.workers if args.workers is not None else _cpus())
    if args.scheduler is not None and args.workers is not None:
        raise LctInputError("--workers applies to local runs; a Dask cluster has its own workers")
    try:
        with ProgressBar(f"sweep {config.task.name}", args.progress, unit="run") as bar:
            result = run_sweep(
                config,
                out=out,
                workers=args.workers,
                scheduler=args.scheduler,
                progress=bar,
                log=bar.write,
            )
    except SweepAborted as exc:
        print(f"lctgames sweep: error: {exc}", file=sys.stderr)
        return 1
    print(
        f"sweep {config.task.name}: {result.total} runs, {result.skipped} already recorded, "
        f"{result.ran} ran, {len(result.failed)} failed in {result.elapsed:.1f} s "
        f"({result.backend})"
    )
    print(f"wrote {result.out} and {result.manifest}")
    if result.failed:
        run0, err = result.failed[0]
        print(
            f"{len(result.failed)} run(s) failed (first: run {run0.index}, {err}); rerun to "
            "retry them"
        )
        return 1
    return 0
