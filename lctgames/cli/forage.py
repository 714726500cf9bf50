"""``lctgames forage``: run the built-in foraging simulator and write its conflict events."""

from __future__ import annotations

import math
import sys
import time

from lctgames.errors import LctInputError

HELP = "simulate TeamBots-style multi-robot foraging and write the conflict-event log"

DESCRIPTION = (
    HELP + ". Robots search for pucks and carry them to a central goal; every spatial "
    "conflict is resolved by a coordination method picked by the selector and written as one "
    "event-log row (feeds 'lctgames build'). Selectors: rnd, ei, ei:W (EI learning with fuel "
    "weight W), acim, acim:WT,WF (ACIM baseline, trained off-line before the run), or a "
    "method name (fixed). Methods: noise[:gain], aggression[:p_meek], repel[:radii]. Fuel is "
    "counted in seconds of coordinating motion (the thesis's 500 TeamBots cycles = 50)."
)


def register(sub) -> None:
    p = sub.add_parser("forage", help=HELP, description=DESCRIPTION)
    p.add_argument("--robots", type=int, default=15, help="robots per trial, 1..50 (default 15)")
    p.add_argument("--selector", default="ei", help="method selector (default ei)")
    p.add_argument(
        "--methods",
        default="noise,aggression,repel",
        help="comma-separated coordination methods (default noise,aggression,repel)",
    )
    p.add_argument("--minutes", type=float, default=20.0, help="trial length (default 20)")
    p.add_argument("--trials", type=int, default=10, help="independent trials (default 10)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--out", "-o", metavar="EVENTS.csv", help="write the event log (.csv/.jsonl)")
    p.add_argument(
        "--fuel-limit",
        type=float,
        default=math.inf,
        metavar="F",
        help="fuel per robot in seconds of coordinating motion (default unlimited)",
    )
    p.add_argument(
        "--leak",
        action="append",
        default=[],
        metavar="METHOD=L",
        help="method spends L more fuel per second of motion than it reports (repeatable)",
    )
    p.add_argument(
        "--arena",
        default="25,25",
        metavar="W,H",
        help="arena width and height in metres (default 25,25)",
    )
    p.add_argument("--speed", type=float, default=0.508, help="robot speed in m/s (default 0.508)")
    p.add_argument(
        "--goal-radius", type=float, default=0.5, help="goal region radius in m (default 0.5)"
    )
    p.add_argument("--dt", type=float, default=0.2, help="tick length in seconds (default 0.2)")
    p.add_argument(
        "--acim-trials",
        type=int,
        default=2,
        metavar="K",
        help="trials per group size for training the ACIM table (default 2)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of a table")
    p.add_argument("--progress", action="store_true", help="progress bar even if not a TTY")
    p.set_defaults(func=run)


def _parse_leaks(items) -> dict:
    leaks = {}
    for item in items:
        name, sep, val = item.partition("=")
        if not sep:
            raise LctInputError(f"--leak expects METHOD=L, got {item!r}")
        try:
            leaks[name.strip().lower()] = float(val)
        except ValueError:
            raise LctInputError(f"--leak {item!r}: {val!r} is not a number") from None
    return leaks


def _parse_arena(text: str):
    parts = text.split(",")
    try:
        w, h = (float(p) for p in parts)
    except ValueError:
        raise LctInputError(f"--arena expects W,H in metres, got {text!r}") from None
    return (w, h)


def run(args) -> int:
    import numpy as np

    from lctgames.cli.common import print_json
    from lctgames.events import write_events
    from lctgames.progress import fraction_bar
    from lctgames.sim.foraging import ForagingConfig, simulate, train_acim
    from lctgames.sim.selectors import parse_selector

    if args.trials < 1:
        raise LctInputError(f"--trials must be >= 1, got {args.trials}")
    if args.acim_trials < 1:
        raise LctInputError(f"--acim-trials must be >= 1, got {args.acim_trials}")
    cfg = ForagingConfig(
        n_robots=args.robots,
        methods=args.methods,
        minutes=args.minutes,
        dt=args.dt,
        speed=args.speed,
        goal_radius=args.goal_radius,
        arena=_parse_arena(args.arena),
        fuel_limit=args.fuel_limit,
        leaks=_parse_leaks(args.leak),
    )
    show = args.progress or sys.stderr.isatty()
    rng = np.random.default_rng(args.seed)
    table = None
    if args.selector.strip().lower().startswith("acim"):
        table = train_acim(
            cfg,
            trials=args.acim_trials,
            seed=rng,
            progress=fraction_bar("training ACIM", show),
        )
    selector = parse_selector(args.selector, table)
    t0 = time.perf_counter()
    res = simulate(
        cfg, selector, trials=args.trials, seed=rng, progress=fraction_bar("foraging", show)
    )
    wall = time.perf_counter() - t0
    log = res.event_log()
    if args.out:
        write_events(log, args.out)

    c = res.columns
    per_trial = []
    for t in range(res.trials):
        sel = c["trial"] == t
        per_trial.append(
            {
                "trial": t,
                "delivered": int(res.delivered[t]),
                "dead": int(res.dead[t]),
                "conflicts": int(sel.sum()),
                "mean_fuel": float(res.fuel[t].mean()),
            }
        )
    usage = {m: int(np.sum(c["method"] == m)) for m in cfg.methods}
    if args.json:
        print_json(
            {
                "selector": res.selector,
                "methods": list(cfg.methods),
                "robots": cfg.n_robots,
                "minutes": cfg.minutes,
                "seed": args.seed,
                "fuel_limit": None if math.isinf(cfg.fuel_limit) else cfg.fuel_limit,
                "events": len(log),
                "out": args.out,
                "trials": per_trial,
                "mean_delivered": float(res.delivered.mean()),
                "mean_dead": float(res.dead.mean()),
                "method_use": usage,
                "wall_seconds": wall,
            }
        )
        return 0
    fuel_txt = "unlimited" if math.isinf(cfg.fuel_limit) else f"{cfg.fuel_limit:g} s"
    print(
        f"lctgames forage: {cfg.n_robots} robots, selector {res.selector}, methods "
        f"{', '.join(cfg.methods)}, {cfg.minutes:g} min x {res.trials} trials, fuel "
        f"{fuel_txt}, seed {args.seed} ({wall:.1f} s)"
    )
    print()
    print(f"{'trial':>5}  {'delivered':>9}  {'dead':>4}  {'conflicts':>9}  {'mean fuel':>9}")
    for row in per_trial:
        print(
            f"{row['trial']:>5}  {row['delivered']:>9}  {row['dead']:>4}  "
            f"{row['conflicts']:>9}  {row['mean_fuel']:>9.1f}"
        )
    d = res.delivered
    sd = float(d.std(ddof=1)) if len(d) > 1 else 0.0
    print(f"{'mean':>5}  {d.mean():>9.2f}  {res.dead.mean():>4.1f}  (sd of delivered {sd:.2f})")
    total = max(1, sum(usage.values()))
    print()
    print("method use: " + ", ".join(f"{m} {100 * k / total:.1f}%" for m, k in usage.items()))
    if args.out:
        print(f"wrote {len(log)} events to {args.out}")
    return 0
