"""``lctgames paths``: task-oriented EI for choosing a path (thesis §6.3, Figure 6.7)."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import as_options
from lctgames.cli.options import add_agents_option, add_ei_learner_options, selector_option
from lctgames.core import budget

if TYPE_CHECKING:
    from lctgames.sim.paths import PathConfig

HELP = COMMANDS["paths"]

DESCRIPTION = (
    HELP + ". K agents repeat a trip to a target; before each run each picks a path "
    "(EI learning, thesis Algorithm 1, with Q values carried over between runs). Travel "
    "time = (base length + crowding * (agents on the path - 1)^exponent) / speed, speed "
    "uniform in (1 - jitter, 1]. Active interval = travel time minus the free-flow time of "
    "the shortest path; a run lasts the fixed period R. Prints per-agent path counts and the "
    "pure equilibria of the congestion game; --out writes the runs as an event log."
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("paths", help=HELP, description=DESCRIPTION)
    add_world_options(p)
    p.add_argument(
        "--trials", type=types.positive_int, default=1, help="independent experiments (default 1)"
    )
    p.add_argument("--selector", default="ei", help="ei, rnd or fixed:<path number> (default ei)")
    add_ei_learner_options(p.add_argument_group("EI learner (selector ei)"))
    p.add_argument("--seed", type=types.seed, default=0, help="random seed >= 0 (default 0)")
    p.add_argument("--out", "-o", metavar="EVENTS.csv", help="write the event log (.csv/.jsonl)")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of a table")
    p.add_argument(
        "--progress", action="store_true", default=None, help="progress bar even if not a TTY"
    )
    p.set_defaults(func=run)


def add_world_options(p: argparse.ArgumentParser) -> None:
    """The paths world's options (also those of ``lctgames landscape paths``)."""
    add_agents_option(p, what="agents", low=2, high=12, default=4)
    p.add_argument(
        "--lengths",
        type=types.number_list(types.POSITIVE, min_len=2, max_len=6, what="times"),
        default=(10.0, 11.0),
        help="free-flow time of each path (default 10,11)",
    )
    p.add_argument(
        "--crowding",
        type=types.non_negative_float,
        default=0.4,
        help="delay per extra agent (default 0.4)",
    )
    p.add_argument(
        "--exponent", type=types.non_negative_float, default=1.0, help="delay exponent (default 1)"
    )
    p.add_argument(
        "--jitter",
        type=types.float_range(0, 1, high_open=True),
        default=0.05,
        help="speed jitter (default 0.05)",
    )
    p.add_argument(
        "--runs", type=types.positive_int, default=21, help="runs per experiment (default 21)"
    )


def world_config(args: argparse.Namespace) -> PathConfig:
    """The :class:`~lctgames.sim.paths.PathConfig` of the world options; a mistake names
    the option."""
    from lctgames.sim.paths import PathConfig

    names = {
        "n_agents": "--agents",
        "lengths, crowding, exponent": "--lengths, --crowding, --exponent",
    }
    with as_options(names):
        return PathConfig(
            n_agents=args.agents,
            lengths=args.lengths,
            crowding=args.crowding,
            exponent=args.exponent,
            jitter=args.jitter,
            runs=args.runs,
        )


def world_budget(cfg: PathConfig, trials: int, record: bool = True) -> budget.Estimate:
    """The size of ``trials`` path-choice experiments of this world."""
    opts = budget.options("agents", "trials", "runs")
    return budget.paths(cfg.n_agents, trials, cfg.runs, cfg.n_paths, opts)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from lctgames.cli.common import print_json
    from lctgames.cli.outputs import EVENT_SUFFIXES, plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.events import write_events
    from lctgames.sim.paths import (
        congestion_equilibria,
        simulate_paths,
        split_text,
    )
    from lctgames.sim.selectors import parse_selector

    plan_outputs("paths", files={"--out": (args.out, EVENT_SUFFIXES)})
    cfg = world_config(args)
    world_budget(cfg, args.trials).require()
    with selector_option():
        selector = parse_selector(
            args.selector, "paths", methods=cfg.labels, beta=args.beta, rho=args.rho,
            gamma=args.gamma,
        )  # fmt: skip
    t0 = time.perf_counter()
    with ProgressBar("paths", args.progress, unit="run") as bar:
        res = simulate_paths(cfg, selector, trials=args.trials, seed=args.seed, progress=bar)
    eq = congestion_equilibria(cfg)
    wall = time.perf_counter() - t0
    if args.out:
        write_events(res.event_log(), args.out)
    counts = res.path_counts()  # (trials, K, P)
    mean_counts = counts.mean(axis=0)
    late = res.splits()[:, cfg.runs // 2 :, :]
    splits, freq = np.unique(late.reshape(-1, cfg.n_paths), axis=0, return_counts=True)
    split_share = {
        ",".join(str(int(x)) for x in s): float(f / freq.sum())
        for s, f in zip(splits, freq, strict=True)
    }
    summary = res.summary()
    summary.update(
        path_runs_per_agent=mean_counts.tolist(),
        equilibrium_splits=[list(s) for s in eq.splits],
        n_equilibrium_profiles=len(eq.profiles),
        optimum_split=list(eq.optimum_split),
        late_split_share=split_share,
        out=args.out,
        wall_seconds=wall,
    )
    if args.json:
        print_json(summary)
        return 0
    print(
        f"lctgames paths: {cfg.n_agents} agents, paths {cfg.lengths}, crowding {cfg.crowding:g}, "
        f"{cfg.runs} runs x {args.trials} experiments, selector {res.selector}, seed {args.seed}"
    )
    head = "agent  " + "  ".join(f"{lab:>6}" for lab in cfg.labels)
    print(f"\nruns on each path (mean over experiments)\n{head}")
    for k in range(cfg.n_agents):
        print(f"{chr(65 + k):>5}  " + "  ".join(f"{x:6.1f}" for x in mean_counts[k]))
    print(
        f"\npure Nash equilibria: {len(eq.profiles)} of the {eq.n_profiles} profiles, with "
        + "; or ".join(split_text(sp) for sp in eq.splits)
    )
    print(f"least total travel time: {split_text(eq.optimum_split)}")
    top = sorted(zip(freq / freq.sum(), splits.tolist(), strict=True), key=lambda t: -t[0])
    print("most common splits in the second half of the runs:")
    for share, sp in top[:8]:
        print(f"  {share:4.0%}  {split_text(sp)}")
    if args.out:
        print(f"events written to {args.out}")
    return 0
