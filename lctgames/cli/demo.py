"""``lctgames demo``: the main job on the built-in default data, with a short report."""

from __future__ import annotations

import time

HELP = "built-in data -> EI -> the -EI game -> equilibria, with a short report"


def register(sub) -> None:
    p = sub.add_parser(
        "demo",
        help=HELP,
        description=HELP + ". The data are synthetic conflict events "
        "drawn from the built-in three-method model (noise, aggression, repel).",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--robots", type=int, default=10, help="robots per trial (default 10)")
    p.add_argument("--trials", type=int, default=20, help="trials (default 20)")
    p.add_argument("--minutes", type=float, default=20.0, help="trial length (default 20)")
    p.add_argument("--out", metavar="EVENTS.csv", help="also write the event log here")
    p.set_defaults(func=run)


def run(args) -> int:
    from lctgames.cli.common import GameInput
    from lctgames.cli.equilibria import analyse
    from lctgames.ei import cell_stats, method_stats
    from lctgames.errors import LctInputError
    from lctgames.events import write_events
    from lctgames.lct import lct_games
    from lctgames.report import format_method_stats
    from lctgames.synth import synthesize

    t0 = time.perf_counter()
    try:
        log = synthesize(
            robots=args.robots, trials=args.trials, horizon=args.minutes * 60, seed=args.seed
        )
    except ValueError as exc:
        raise LctInputError(str(exc)) from None
    if args.out:
        write_events(log, args.out)
    cells = cell_stats(log)
    games = lct_games(cells)
    print(
        f"lctgames demo: {len(log)} conflict events, {args.trials} trials x {args.robots} "
        f"robots x {args.minutes:g} min (synthetic, seed {args.seed})\n"
    )
    print("Effectiveness Index per method (lower is better):")
    print(format_method_stats(method_stats(log)))
    print()
    gi = GameInput(games.neg_ei, "<demo>", "neg-ei", games.payoff, cells, games, log)
    text, data = analyse(gi)
    print(text)
    ess = [e for e in data["equilibria"] if e["ess"]]
    print()
    if ess:
        for e in ess:
            mix = ", ".join(
                f"{m} {x:.0%}" for m, x in zip(data["methods"], e["p"], strict=True) if x > 0
            )
            print(
                f"=> evolutionarily stable population mix: {mix}. Stateless learners "
                "matched at random should settle near it."
            )
    else:
        print("=> no ESS: a population of learners need not settle on any equilibrium.")
    print(f"(done in {time.perf_counter() - t0:.1f} s)")
    return 0
