"""``lctgames patrol``: Q-learning patrollers on a grid world (Hernández et al. 2012), with EI
at conflicts."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS
from lctgames.cli.common import read_text_input
from lctgames.cli.options import (
    NotedStore,
    add_ei_learner_options,
    check_weight,
    deprecated,
    selector_option,
    weight_help,
)
from lctgames.core import budget
from lctgames.errors import LctInputError

if TYPE_CHECKING:
    from lctgames.sim.patrol import PatrolConfig

HELP = COMMANDS["patrol"]

DESCRIPTION = (
    HELP + ". Agents move N/W/S/E on an ASCII map of corridors and junctions, each learning "
    "its patrol route with Q-learning (state = cell and the orientation it was entered in; "
    "alpha = 1/N(s,a); initial values ordered north, west/east, south, scaled by "
    "--multiplier; reward = dot + incremental dots + eaten/explored). An episode ends when "
    "all dots are eaten. Agents share what they explored (unless --no-share) and go home "
    "to recharge with --battery. Two agents blocking each other are in conflict and pick a "
    "coordination method (wait, back, swap) with the --selector (EI learning by default); "
    "--out writes the conflicts as an event log for 'lctgames build'. Units: times in "
    "steps (one move of every agent), the cost of a conflict in cells moved while "
    "coordinating. The moves' Q-learning has its own --move-gamma and --move-epsilon; "
    "--beta, --rho, --gamma and --weight are the EI learner's, as in every command."
)

#: ``--gamma`` was the moves' discount until this release: it says so when it is used.
GAMMA_CHANGED = {
    "action": NotedStore,
    "message": "--gamma is now the EI learner's discount, as in maze and paths; the moves' "
    "Q-learning discount (--gamma until this release) is --move-gamma",
}


def register(sub: argparse._SubParsersAction) -> None:
    from lctgames.cli.types import non_negative_int, positive_int, seed

    p = sub.add_parser("patrol", help=HELP, description=DESCRIPTION)
    add_world_options(p)
    p.add_argument("--trials", type=positive_int, default=5, help="independent trials (default 5)")
    c = p.add_argument_group("conflicts")
    c.add_argument(
        "--selector", default="ei",
        help="ei (EI learning, thesis Algorithm 1; ei:W with cost weight W), msl1, msl2, rnd, "
        "policy:M0;...;M5, or a method name (default ei)",
    )  # fmt: skip
    ei = add_ei_learner_options(
        c,
        weight=weight_help("steps", "cell moved while coordinating (a swap: one more)"),
        gamma_action=GAMMA_CHANGED,
    )
    deprecated(c, "--ei-gamma", ei["gamma"])
    o = p.add_argument_group("output")
    o.add_argument("--seed", type=seed, default=0, help="random seed >= 0 (default 0)")
    o.add_argument("--out", "-o", metavar="EVENTS.csv", help="write the event log (.csv/.jsonl)")
    o.add_argument("--json", action="store_true", help="print a JSON summary instead of tables")
    o.add_argument(
        "--progress", action="store_true", default=None, help="progress bar even if not a TTY"
    )
    o.add_argument(
        "--show", action="store_true",
        help="print ASCII frames of trial 0 (start and end of each episode) with a legend",
    )  # fmt: skip
    o.add_argument(
        "--show-every", type=non_negative_int, default=0, metavar="K",
        help="with --show, also a frame every K steps",
    )  # fmt: skip
    p.set_defaults(func=run)


def add_world_options(p: argparse.ArgumentParser) -> None:
    """The patrol world's options: the map, the patrollers and their Q-learning of the task,
    and the coordination methods (also those of ``lctgames landscape patrol``)."""
    from lctgames.cli.types import (
        non_negative_int,
        positive_float,
        positive_int,
        unit_interval,
    )

    w = p.add_argument_group("world")
    w.add_argument(
        "--map", default="A", help="built-in map A or B, or a map file (default A; format: "
        "'#' wall, '.' dot, 'o' variable dot, '_' free, 'H' home dock, one per agent)",
    )  # fmt: skip
    w.add_argument("--agents", type=positive_int, default=4, help="agents per trial (default 4)")
    w.add_argument(
        "--episodes", type=positive_int, default=10, help="episodes per trial (default 10)"
    )
    w.add_argument(
        "--max-episode-steps", type=positive_int, default=None, metavar="S",
        help="cap on an episode's steps (default 100 x the free cells)",
    )  # fmt: skip
    w.add_argument(
        "--battery", type=positive_int, default=None, metavar="MOVES",
        help="moves on a full battery; agents go home to recharge (default: unlimited)",
    )  # fmt: skip
    w.add_argument(
        "--reserve",
        type=non_negative_int,
        default=20,
        help="go home at distance + this (default 20)",
    )
    w.add_argument(
        "--charge-steps",
        type=positive_int,
        default=10,
        help="steps to charge from empty (default 10)",
    )
    q = p.add_argument_group("patrol Q-learning of the moves (Hernández et al. 2012)")
    q.add_argument(
        "--multiplier", type=positive_float, default=100.0, metavar="M",
        help="scale of the initial Q values N 3M, W 2M, S M, E 2M (seed: 1, 10, 100, 1000; "
        "default 100)",
    )  # fmt: skip
    q.add_argument(
        "--move-gamma", type=unit_interval, default=0.1, metavar="G",
        help="discount of the moves' Q-learning, in [0, 1] (the paper's 0.1, the default; "
        "--gamma is the EI learner's)",
    )  # fmt: skip
    eps = q.add_argument(
        "--move-epsilon", type=unit_interval, default=0.0, metavar="E",
        help="exploration of the moves' Q-learning (epsilon-greedy), in [0, 1] (default 0)",
    )  # fmt: skip
    deprecated(q, "--epsilon", eps)
    q.add_argument(
        "--incremental", choices=("streak", "episode", "none"), default="streak",
        help="reading of the paper's 'incremental dots': the dots eaten in a row before "
        "(streak, default), earlier in the episode, or none",
    )  # fmt: skip
    q.add_argument(
        "--no-share", dest="share", action="store_false",
        help="agents do not tell each other what they explored",
    )  # fmt: skip
    w.add_argument(
        "--methods", default="wait:4,back:4,swap:3",
        help="coordination methods KIND[:STEPS], kinds wait, back, swap, aside, random "
        "(default wait:4,back:4,swap:3)",
    )  # fmt: skip


def _load_map(text: str):
    from lctgames.sim.patrol.world import MAPS, parse_patrol_map

    if text.strip().upper() in MAPS:
        return text.strip().upper()
    if not os.path.lexists(text):
        raise LctInputError(
            f"--map: {text!r} is neither a built-in map ({', '.join(MAPS)}) nor a file"
        )
    content = read_text_input(text, "patrol map", "--map")
    return parse_patrol_map(content, str(Path(text)))


class _Frames:
    """Collects ASCII frames of trial 0 from the simulator's observer."""

    def __init__(self, pmap, n_agents: int, every: int):
        from lctgames.sim.patrol.world import render_frame

        self.pmap, self.every = pmap, every
        self.frames: list[str] = []
        self.render = render_frame
        self.add(0, "start", pmap.homes[:n_agents], None)

    def add(self, step: int, what: str, positions, f) -> None:
        if f is None:
            text = self.render(self.pmap, positions)
            head = f"step {step}: {what}"
        else:
            text = self.render(
                self.pmap, positions, f["dots_left"][0], busy=f["busy"][0], homing=f["homing"][0]
            )
            head = (
                f"step {step}, episode {int(f['episode'][0]) + 1}: {what}, "
                f"{float(f['coverage'][0]):.0%} of the dots eaten"
            )
        self.frames.append(f"{head}\n{text}")

    def __call__(self, step: int, f) -> None:
        if f["ended"][0]:
            self.add(step, "episode ends", f["positions"][0], f)
        elif self.every and step % self.every == 0:
            self.add(step, "patrolling", f["positions"][0], f)

    def print(self, stream) -> None:
        from lctgames.sim.patrol.world import LEGEND

        print(LEGEND, file=stream)
        for fr in self.frames:
            print(f"\n{fr}", file=stream)


def world_config(args: argparse.Namespace) -> PatrolConfig:
    """The :class:`~lctgames.sim.patrol.PatrolConfig` of the world options; a mistake names
    the option."""
    from lctgames.cli.common import as_options
    from lctgames.sim.patrol import PatrolConfig

    pmap = _load_map(args.map)
    with as_options({"n_agents": "--agents"}):
        return PatrolConfig(
            map=pmap,
            n_agents=args.agents,
            episodes=args.episodes,
            methods=args.methods,
            multiplier=args.multiplier,
            gamma=args.move_gamma,
            epsilon=args.move_epsilon,
            incremental=args.incremental,
            share=args.share,
            battery=args.battery,
            reserve=args.reserve,
            charge_steps=args.charge_steps,
            max_episode_steps=args.max_episode_steps,
        )


def world_budget(cfg: PatrolConfig, trials: int, record: bool = True) -> budget.Estimate:
    """The size of ``trials`` patrol trials of this world (``record``: keeping the events)."""
    opts = budget.options("agents", "trials", "episodes", "max_episode_steps")
    return budget.patrol(cfg.n_agents, trials, cfg.episodes, cfg.max_episode_steps, record, opts)


def run(args: argparse.Namespace) -> int:
    from lctgames.cli.common import print_json
    from lctgames.cli.outputs import EVENT_SUFFIXES, plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.events import write_events
    from lctgames.sim.patrol import simulate_patrol
    from lctgames.sim.selectors import parse_selector

    plan_outputs("patrol", inputs={"--map": args.map}, files={"--out": (args.out, EVENT_SUFFIXES)})
    cfg = world_config(args)
    world_budget(cfg, args.trials, bool(args.out)).require()
    with selector_option():
        selector = parse_selector(
            args.selector, "patrol", methods=cfg.labels, beta=args.beta, rho=args.rho,
            gamma=args.gamma, weight=args.weight,
        )  # fmt: skip
    check_weight(args.weight, selector, args.selector)
    frames = _Frames(cfg.map, cfg.n_agents, args.show_every) if args.show else None
    t0 = time.perf_counter()
    with ProgressBar("patrol", args.progress, unit="episode") as bar:
        res = simulate_patrol(
            cfg,
            selector,
            trials=args.trials,
            seed=args.seed,
            progress=bar,
            record_events=bool(args.out),
            observer=frames,
        )
    wall = time.perf_counter() - t0
    if args.out:
        write_events(res.event_log(), args.out)
    summary = res.summary()
    summary.update(out=args.out, wall_seconds=wall)
    if args.json:
        if frames is not None:
            frames.print(sys.stderr)
        print_json(summary)
        return 0
    if frames is not None:
        frames.print(sys.stdout)
        print()
    _report(cfg, res, summary, args, wall)
    return 0


def _report(cfg, res, summary, args, wall) -> None:
    print(
        f"lctgames patrol: map {cfg.map.name!r} ({cfg.map.n_free} cells, {cfg.map.n_dots} "
        f"dots), {cfg.n_agents} agents, multiplier {cfg.multiplier:g}, move-gamma "
        f"{cfg.gamma:g}, "
        f"{'shared' if cfg.share else 'private'} explored sets, selector {res.selector} over "
        f"{', '.join(cfg.labels)}; {cfg.episodes} episodes x {res.trials} trials, seed "
        f"{args.seed} ({wall:.1f} s)"
    )
    head = ("trial", "first", "last", "mean", "complete", "idle", "worst", "overlap", "conflicts")
    print("\nsteps to eat all dots per episode, idleness of the dot cells (mean, worst),")
    print("overlap of the agents' visited cells (mean Jaccard over episodes):\n")
    print("  ".join(f"{h:>9}" for h in head))
    for b in range(res.trials):
        s = res.episode_steps[b]
        ov = summary["overlap"][b]
        row = (
            b, int(s[0]), int(s[-1]), f"{s.mean():.0f}", f"{res.complete[b].mean():.0%}",
            f"{res.idleness_mean[b]:.1f}", int(res.idleness_worst[b]),
            "-" if ov is None or ov != ov else f"{ov:.2f}", int(res.conflicts[b]),
        )  # fmt: skip
        print("  ".join(f"{v:>9}" for v in row))
    steps = ", ".join(f"{v:.0f}" for v in summary["steps_mean"])
    print(f"\nmean steps per episode over the trials: {steps}")
    if res.conflicts.sum():
        share = ", ".join(f"{k} {v:.0%}" for k, v in summary["method_share"].items())
        print(f"coordination methods used: {share}")
    if cfg.battery is not None:
        print(f"trips home: {sum(summary['homing_trips'])}; stranded: {sum(summary['stranded'])}")
    if args.out:
        print(f"events written to {args.out}")
