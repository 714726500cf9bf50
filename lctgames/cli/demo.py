"""``lctgames demo``: the main job on the built-in default data, with a short report."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.options import LOG_WEIGHT_HELP, deprecated, spelled

if TYPE_CHECKING:
    from lctgames.events import EventLog

HELP = COMMANDS["demo"]


#: Options of the synthetic model: (flag, type, default, help, metavar).
SYNTHETIC_OPTIONS = (
    ("--agents", types.int_range(2), 10, "robots per trial (>= 2)", "N"),
    ("--trials", types.positive_int, 20, "trials (>= 1)", "K"),
    ("--minutes", types.positive_float, 20.0, "trial length in minutes (> 0)", "MIN"),
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help=HELP,
        description=HELP + ". By default the data come from the built-in foraging "
        "simulator: 10 robots choosing noise, aggression or repel at random at each "
        "conflict (4 trials of 5 simulated minutes); --data synthetic draws them from the "
        "built-in synthetic three-method model instead. Times are in seconds; the cost of "
        "a foraging conflict is its fuel, in seconds of billed motion, so with w = 1 a "
        "second of fuel weighs as a second of active time.",
    )
    p.add_argument(
        "--data",
        choices=("foraging", "synthetic"),
        default="foraging",
        help="where the conflict events come from (default foraging)",
    )
    p.add_argument(
        "--seed", type=types.seed, default=0, help="random seed, an integer >= 0 (default 0)"
    )
    p.add_argument("--weight", type=types.weight, default=1.0, metavar="W", help=LOG_WEIGHT_HELP)
    g = p.add_argument_group(
        "synthetic data only",
        "the foraging demo data are fixed; these options are refused with --data foraging "
        "(run `lctgames forage` for other foraging logs)",
    )
    for flag, kind, default, what, metavar in SYNTHETIC_OPTIONS:
        action = g.add_argument(
            flag, type=kind, default=None, help=f"{what} (default {default:g})", metavar=metavar
        )
        if flag == "--agents":
            deprecated(g, "--robots", action)
    p.add_argument(
        "--out", "-o", metavar="EVENTS.csv", help="also write the event log here (.csv/.jsonl)"
    )
    p.set_defaults(func=run)


def demo_events(args: argparse.Namespace) -> tuple[EventLog, str]:
    """The demo's event log and a one-line description of where it came from."""
    from lctgames.errors import LctInputError

    given = {flag: getattr(args, flag.lstrip("-")) for flag, *_ in SYNTHETIC_OPTIONS}
    if args.data == "foraging":
        refused = [spelled(args, f.lstrip("-"), f) for f, v in given.items() if v is not None]
        if refused:
            raise LctInputError(
                f"{', '.join(refused)} only appl{'y' if len(refused) > 1 else 'ies'} to "
                "--data synthetic; the foraging demo data are fixed (10 robots, 4 trials of "
                "5 minutes): use `lctgames forage` for other foraging runs"
            )
        from lctgames.experiments.foraging import default_demo_events

        return (
            default_demo_events(seed=args.seed),
            "foraging simulation, 10 robots, random method per conflict",
        )
    from lctgames.core import budget
    from lctgames.events.synth import default_model, synthesize

    robots, trials, minutes = (
        given[flag] if given[flag] is not None else default
        for flag, _, default, _, _ in SYNTHETIC_OPTIONS
    )
    robots, trials = int(robots), int(trials)  # (integer options: already ints)
    model = default_model()
    names = {"robots": "--agents", "trials": "--trials", "horizon": "horizon (s)"}
    cycle = float((model.active + model.passive).min())
    budget.synthetic_log(robots, trials, minutes * 60, cycle, names).require()
    log = synthesize(model, robots=robots, trials=trials, horizon=minutes * 60, seed=args.seed)
    return log, (f"synthetic model, {robots} robots x {minutes:g} min")


def _default_learner_landing(game, seed, ess) -> str:
    """What the default learner of ``lctgames check`` does on the game: its predicted
    landing point (:func:`lctgames.learning.restpoints.predict`), next to the ESS."""
    import numpy as np

    from lctgames.core.numeric import tv_distance
    from lctgames.learning.learners import QLearner
    from lctgames.learning.restpoints import predict

    learner = QLearner()
    pred = predict(game, learner, seed=seed)
    who = (
        f"The default learner of `lctgames check` (EI Q-learning, ρ = {learner.rho:g}, "
        f"β = {learner.beta:g})"
    )
    if pred.mix is None:
        return f"{who} is predicted to settle nowhere: it keeps moving (see `lctgames check`)."
    mix = ", ".join(f"{m} {x:.0%}" for m, x in zip(game.methods, pred.mix, strict=True))
    gap = min((float(tv_distance(np.asarray(pred.mix), e)) for e in ess), default=1.0)
    if gap <= 0.02:
        return f"{who} is predicted to settle there ({mix}; check it with `lctgames check`)."
    return (
        f"{who} is predicted to settle at {mix} instead: exploration and its noisy, stale "
        "estimates move it off the equilibrium (check it with `lctgames check`)."
    )


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from lctgames.cli.common import GameInput
    from lctgames.cli.equilibria import analyse
    from lctgames.cli.outputs import EVENT_SUFFIXES, plan_outputs
    from lctgames.cli.report import format_method_stats
    from lctgames.events import write_events
    from lctgames.events.ei import cell_stats, method_stats
    from lctgames.games.lct import lct_games

    plan = plan_outputs("demo", files={"--out": (args.out, EVENT_SUFFIXES)})
    t0 = time.perf_counter()
    log, what = demo_events(args)
    if args.out:
        write_events(log, args.out)
    cells = cell_stats(log, weight=args.weight)
    games = lct_games(cells)
    print(
        f"lctgames demo: {len(log)} conflict events in {len(log.trials)} trials ({what}; "
        f"seed {args.seed}); cost weight w = {args.weight:g}\n"
    )
    print("Effectiveness Index per method (lower is better):")
    print(format_method_stats(method_stats(log, weight=args.weight)))
    print()
    gi = GameInput(games.neg_ei, "<demo>", "neg-ei", games.payoff, cells, games, log)
    text, data = analyse(gi)
    print(text)
    print()
    ess = [e for e in data["equilibria"] if e["ess"]]
    landing = _default_learner_landing(games.neg_ei, args.seed, [np.asarray(e["p"]) for e in ess])
    for e in ess:
        mix = ", ".join(
            f"{m} {x:.0%}" for m, x in zip(data["methods"], e["p"], strict=True) if x > 0
        )
        print(f"=> evolutionarily stable population mix: {mix}. {landing}")
    if not ess:
        print(f"=> no ESS: a population of learners need not settle on any equilibrium. {landing}")
    if args.out:
        plan.commit()
        print(f"wrote the event log to {args.out}")
    print(f"(done in {time.perf_counter() - t0:.1f} s)")
    return 0
