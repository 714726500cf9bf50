"""``lctgames multiforage``: Balch's learning multi-foraging teams (Balch 1999)."""

from __future__ import annotations

import argparse
import time

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import as_options
from lctgames.cli.options import deprecated
from lctgames.core import budget
from lctgames.errors import LctInputError
from lctgames.sim.multiforage.config import EVALUATE, TEAM_SIZE, TRAIN, TRIALS

HELP = COMMANDS["multiforage"]

DESCRIPTION = (
    HELP + " (Balch 1999). A 10 m x 10 m field with 20 red and 20 blue attractors and "
    "five obstacles; robots pick one of six behaviours (wander, stay_near_home, "
    "acquire_red/blue, deliver_red/blue) at every step from a nine-bit perceptual state and "
    "learn by Q-learning from random tables. Each (reward, team size) trains one team in "
    "each of --trials independent trials (random environments) for --train 10-minute "
    "trials, then runs --evaluate evaluation trials without exploration; prints attractors "
    "delivered per trial with 95% intervals over the teams, policy changes per trial, and "
    "social entropy (H at the clustering distance --threshold, and Balch's hierarchic S). "
    "Rewards: local, global, shaped (R_event + R_progress), ei[:L] (-L*EI at every closed "
    "conflict cycle), or BASE+ei[:L] (the EI penalty added). --out writes the robots' "
    "conflicts as an event log (behaviour = method) for 'lctgames build'; --log all adds "
    "the training trials, whose exploration gives every (behaviour, opponent behaviour) "
    "cell data."
)


def team_sizes(text: str) -> list[int]:
    """Team sizes from ``4``, ``1,2,4`` or ``1-8``, each 1..50, distinct (an argparse
    type: every bound is checked before a range is expanded)."""
    expected = "team sizes 1..50: a number, a list 1,2,4 or a range 1-8"
    one = types.integer_option(TEAM_SIZE)
    sizes: list[int] = []
    try:
        for part in str(text).split(","):
            lo, dash, hi = part.strip().partition("-")
            if dash:
                a, b = one(lo), one(hi)
                if a > b:
                    raise argparse.ArgumentTypeError(f"range {part.strip()} is empty")
                sizes.extend(range(a, b + 1))
            else:
                sizes.append(one(part))
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if len(set(sizes)) != len(sizes):
        raise argparse.ArgumentTypeError(f"expected distinct team sizes, got {text!r}")
    return sizes


def reward_list(text: str) -> list[str]:
    """Comma-separated distinct rewards, each checked by
    :func:`lctgames.sim.multiforage.rewards.parse_reward` (an argparse type)."""
    from lctgames.sim.multiforage.rewards import parse_reward

    names = [r.strip() for r in str(text).split(",")]
    if not names or "" in names:
        raise argparse.ArgumentTypeError(f"expected comma-separated rewards, got {text!r}")
    for r in names:
        try:
            parse_reward(r)
        except LctInputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"expected distinct rewards, got {text!r}")
    return names


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("multiforage", help=HELP, description=DESCRIPTION)
    agents = p.add_argument(
        "--agents",
        type=team_sizes,
        default=[4],
        metavar="N[,N..]",
        help="team size(s), 1..50: a number, a list 1,2,4 or a range 1-8 (default 4)",
    )
    deprecated(p, "--robots", agents)
    p.add_argument(
        "--reward",
        type=reward_list,
        default=["local"],
        metavar="R[,R..]",
        help="reward(s): local, global, shaped, ei[:L], BASE+ei[:L] (default local)",
    )
    p.add_argument(
        "--trials",
        type=types.option(TRIALS),
        default=5,
        help="independent trials: random environments, one team each per reward and size "
        "(1..10000, default 5, Balch 1999)",
    )
    p.add_argument(
        "--train",
        type=types.option(TRAIN),
        default=300,
        help="training trials per team, 0..100000 (default 300, Balch 1999)",
    )
    p.add_argument(
        "--evaluate",
        type=types.option(EVALUATE),
        default=10,
        help="evaluation trials per team, 1..100000 (default 10)",
    )
    p.add_argument(
        "--minutes",
        type=types.positive_float,
        default=10.0,
        help="trial length in simulated minutes (default 10)",
    )
    p.add_argument(
        "--threshold",
        type=types.unit_interval,
        default=None,
        help="clustering distance of the social entropy H, in [0, 1] (default 0.25)",
    )
    p.add_argument("--seed", type=types.seed, default=0, help="random seed >= 0 (default 0)")
    p.add_argument("--out", "-o", metavar="EVENTS.csv", help="write the event log (.csv/.jsonl)")
    p.add_argument(
        "--log",
        choices=("eval", "all"),
        default="eval",
        help="conflicts of which trials go to --out: evaluation (default) or all",
    )
    p.add_argument(
        "--q-out", metavar="Q.npz", help="write the final Q tables (teams x robots x states x 6)"
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of a table")
    p.add_argument(
        "--progress", action="store_true", default=None, help="progress bar even if not a TTY"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from lctgames.cli.common import print_json
    from lctgames.cli.outputs import EVENT_SUFFIXES, plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.events import write_events
    from lctgames.sim.multiforage import DEFAULT_THRESHOLD, MultiForageConfig, run_teams

    plan_outputs(
        "multiforage",
        files={"--out": (args.out, EVENT_SUFFIXES), "--q-out": (args.q_out, (".npz",))},
    )
    rewards, sizes = args.reward, args.agents
    threshold = DEFAULT_THRESHOLD if args.threshold is None else args.threshold
    with as_options({"minutes": "--minutes"}):
        cfg = MultiForageConfig(minutes=args.minutes)
    log_events = "all" if args.log == "all" else ("eval" if args.out else "none")
    opts = budget.options("agents", "trials", "train")
    steps = cfg.n_steps
    est = budget.multiforage(
        len(rewards), sizes, args.trials, args.train, args.evaluate, steps, log_events, opts
    )
    est.require()  # before any environment or table is made
    t0 = time.perf_counter()
    names = {"trials": "--trials", "train": "--train", "evaluate": "--evaluate"}
    with ProgressBar("multiforage", args.progress, unit="trial") as bar, as_options(names):
        res = run_teams(
            cfg,
            rewards,
            sizes,
            trials=args.trials,
            train=args.train,
            evaluate=args.evaluate,
            seed=args.seed,
            log_events=log_events,
            progress=bar,
        )
    wall = time.perf_counter() - t0
    summary = res.summary(threshold=threshold)
    log = None
    if args.out:
        log = res.event_log(phase=args.log)
        write_events(log, args.out)
    if args.q_out:
        from io import BytesIO

        from lctgames.core.io import atomic_write_bytes

        buf = BytesIO()
        np.savez_compressed(
            buf,
            q=res.q,
            reward=np.array(res.reward),
            n_agents=res.n_agents,
            environment=res.environment,
        )
        atomic_write_bytes(args.q_out, buf.getvalue())
    if args.json:
        summary.update(
            rewards=list(dict.fromkeys(r for r, _ in res.cells())),
            events=None if log is None else len(log),
            out=args.out,
            wall_seconds=wall,
        )
        print_json(summary)
        return 0
    print(
        f"lctgames multiforage: {args.trials} independent trials (environments) x "
        f"{args.train} training + {args.evaluate} evaluation trials of {cfg.minutes:g} min, "
        f"seed {args.seed} ({wall:.1f} s)"
    )
    print()
    print(
        f"{'reward':>14}  {'agents':>6}  {'delivered (95% CI)':>20}  {'changes/trial':>13}  "
        f"{f'H({threshold:g})':>7}  {'S':>6}"
    )
    for c in summary["cells"]:
        d = c["delivered"]
        lo, hi = d["ci95"]
        ci = "" if lo is None or hi is None else f" [{lo:.1f}, {hi:.1f}]"
        late = c["changes_late"]["mean"]
        print(
            f"{c['reward']:>14}  {c['n_agents']:>6}  {d['mean']:>6.1f}{ci:<14}  "
            f"{'-' if late is None else f'{late:.1f}':>13}  {c['entropy']['mean']:>7.2f}  "
            f"{c['hierarchic_entropy']['mean']:>6.3f}"
        )
    print()
    print(
        f"delivered: attractors per {cfg.minutes:g}-minute evaluation trial (mean over teams); "
        "changes: "
        "policy changes per robot and trial over the last fifth of training; H, S: social "
        "entropy and hierarchic social entropy of the final policies"
    )
    if log is not None:
        print(f"wrote {len(log)} events to {args.out}")
    if args.q_out:
        print(f"wrote Q tables to {args.q_out}")
    return 0
