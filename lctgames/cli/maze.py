"""``lctgames maze``: run the corridor-maze simulator (thesis §6.2) and write its events."""

from __future__ import annotations

import argparse
import os
import time
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import as_options, read_text_input
from lctgames.cli.options import (
    add_agents_option,
    add_ei_learner_options,
    check_weight,
    selector_option,
    weight_help,
)
from lctgames.core import budget
from lctgames.errors import LctInputError

if TYPE_CHECKING:
    from lctgames.sim.maze import MazeConfig

HELP = COMMANDS["maze"]

DESCRIPTION = (
    HELP + ". Up to 20 agents move N/S/E/W on a grid of walls and narrow corridors, each "
    "walking a shortest path to a random goal and then to another. When its next cell is "
    "blocked by another agent it is in conflict and its selector picks a grid coordination "
    "method (wait:K, aside:K, back:K, random:K). Selectors: ssl (thesis Algorithm 1), msl1, "
    "msl2 (thesis Algorithm 2; the state is corridor/open x head-on/cross/queue), rnd, or a "
    "method name (fixed); ei-team / msl1-team / msl2-team learn from the pair's total EI of "
    "each conflict, -(EI_i + EI_j), and aei / msl1-aei / msl2-aei from the aligned EI "
    "-(EI_i + EI_j) + a counterfactual baseline (--baseline); with ':est' the opponent's EI "
    "is the agent's own estimate from its EI and the opponent's announced method instead of "
    "the simulator's exact value (e.g. msl1-aei:est). Every conflict becomes one event-log "
    "row with its state (feeds 'lctgames build'). Units: times in steps, the cost of a "
    "conflict in cells moved while coordinating."
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("maze", help=HELP, description=DESCRIPTION)
    add_world_options(p)
    p.add_argument(
        "--trials", type=types.positive_int, default=10, help="independent trials (default 10)"
    )
    p.add_argument(
        "--selector",
        default="msl1",
        help="ssl (= ei), msl1, msl2, ei-team, aei, msl1-team, msl1-aei, msl2-team, msl2-aei "
        "(options :est, :W, :est,W), rnd, policy:M0;...;M5, or a method name for a fixed "
        "method (default msl1)",
    )
    p.add_argument(
        "--baseline",
        type=types.baseline,
        metavar="SPEC",
        help="aligned selectors only: the counterfactual replacing the agent's method: mix "
        "(uniform, default), mix:P1,P2,..., default:METHOD or population",
    )
    add_ei_learner_options(
        p.add_argument_group("EI learner (selectors ssl, msl1, msl2 and their -team, -aei)"),
        weight=weight_help("steps", "cell moved while coordinating"),
    )
    p.add_argument("--seed", type=types.seed, default=0, help="random seed >= 0 (default 0)")
    p.add_argument("--out", "-o", metavar="EVENTS.csv", help="write the event log (.csv/.jsonl)")
    p.add_argument(
        "--trajectory-out",
        metavar="POSES.csv",
        help="write every agent's cell (x column, y row), method and coordination moves at "
        "every step (.csv/.parquet): the pose table 'lctgames detect' reads",
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of a table")
    p.add_argument(
        "--progress", action="store_true", default=None, help="progress bar even if not a TTY"
    )
    p.add_argument(
        "--show",
        action="store_true",
        help="print the map with the agents' final positions in trial 0, and a legend",
    )
    p.set_defaults(func=run)


def add_world_options(p: argparse.ArgumentParser) -> None:
    """The maze world's options (also those of ``lctgames landscape maze``)."""
    p.add_argument(
        "--map", default="two", help="built-in map 'two' or 'five', or a text file (default two)"
    )
    add_agents_option(
        p, what="agents per trial (at most the map's free cells less its goals)", low=1,
        high=20, default=10,
    )  # fmt: skip
    p.add_argument(
        "--steps", type=types.positive_int, default=1000, help="steps per trial (default 1000)"
    )
    p.add_argument(
        "--methods",
        default="wait:5,aside:2,back:3,random:2",
        help="comma-separated grid methods KIND[:STEPS] (default wait:5,aside:2,back:3,random:2)",
    )


def _load_map(text: str):
    from pathlib import Path

    from lctgames.sim.maze import MAPS, parse_maze

    if text in MAPS:
        return text
    path = Path(text)
    if not os.path.lexists(text):
        raise LctInputError(
            f"--map: {text!r} is neither a built-in map ({', '.join(MAPS)}) nor a file"
        )
    content = read_text_input(text, "maze map", "--map")
    try:
        return parse_maze(content, path.stem)
    except LctInputError as exc:
        raise LctInputError(f"{text}: {exc}") from None


def world_config(args: argparse.Namespace) -> MazeConfig:
    """The :class:`~lctgames.sim.maze.MazeConfig` of the world options (the map read from
    its file when it is not a built-in one); a mistake names the option."""
    from lctgames.sim.maze import MazeConfig

    maze = _load_map(args.map)
    with as_options({"n_agents": "--agents", "steps": "--steps"}):
        return MazeConfig(maze=maze, n_agents=args.agents, steps=args.steps, methods=args.methods)


def world_budget(cfg: MazeConfig, trials: int, record: bool = True) -> budget.Estimate:
    """The size of ``trials`` maze trials of this world (``record``: keeping the events)."""
    opts = budget.options("agents", "trials", "steps")
    return budget.maze(cfg.n_agents, trials, cfg.steps, record, opts)


def run(args: argparse.Namespace) -> int:
    from lctgames.cli.common import print_json
    from lctgames.cli.outputs import EVENT_SUFFIXES, plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.events import write_events
    from lctgames.sim.maze import simulate_maze
    from lctgames.sim.poses import POSE_SUFFIXES
    from lctgames.sim.selectors import parse_selector

    plan_outputs(
        "maze",
        inputs={"--map": args.map},
        files={
            "--out": (args.out, EVENT_SUFFIXES),
            "--trajectory-out": (args.trajectory_out, POSE_SUFFIXES),
        },
    )
    cfg = world_config(args)
    world_budget(cfg, args.trials, bool(args.out)).require()
    with selector_option():
        selector = parse_selector(
            args.selector, "maze", methods=cfg.labels, beta=args.beta, rho=args.rho,
            gamma=args.gamma, weight=args.weight, baseline=args.baseline,
        )  # fmt: skip
    check_weight(args.weight, selector, args.selector)
    t0 = time.perf_counter()
    with ProgressBar("maze", args.progress, unit="step") as bar:
        res = simulate_maze(
            cfg,
            selector,
            trials=args.trials,
            seed=args.seed,
            record_events=bool(args.out),
            progress=bar,
            record_poses=args.trajectory_out is not None,
        )
    wall = time.perf_counter() - t0
    if args.out:
        write_events(res.event_log(), args.out)
    if args.trajectory_out and res.poses is not None:
        res.poses.write(args.trajectory_out)
    summary = res.summary()
    summary.update(out=args.out, trajectory_out=args.trajectory_out, wall_seconds=wall)
    if args.json:
        print_json(summary)
        return 0
    print(
        f"lctgames maze: map {cfg.maze.name!r}, {cfg.n_agents} agents, selector "
        f"{res.selector}, methods {', '.join(cfg.labels)}, {cfg.steps} steps x "
        f"{args.trials} trials, seed {args.seed} ({wall:.1f} s)"
    )
    print(f"\n{'trial':>5}  {'goals':>6}  {'conflicts':>9}")
    for t in range(args.trials):
        print(f"{t:>5}  {int(res.goals[t]):>6}  {int(res.conflicts[t]):>9}")
    print(f"\ngoals per trial: {summary['goals_mean']:.1f} ± {summary['goals_sem']:.1f} (SE)")
    share = ", ".join(f"{k} {v:.0%}" for k, v in summary["method_share"].items())
    print(f"method use: {share}")
    if args.out:
        print(f"events written to {args.out}")
    if args.trajectory_out and res.poses is not None:
        print(f"wrote {len(res.poses)} poses to {args.trajectory_out}")
    if args.show:
        from lctgames.sim.maze.world import LEGEND

        print(
            f"\n{LEGEND}\n\ntrial 0 after {cfg.steps} steps:\n{cfg.maze.to_text(res.positions[0])}"
        )
    return 0
