"""``lctgames landscape SIMULATOR``: a world's payoffs at every mix, its population game,
and where its learners land."""

from __future__ import annotations

import argparse
import importlib
import math

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import print_json
from lctgames.cli.options import (
    add_ei_learner_options,
    add_execution_options,
    deprecated,
    selector_option,
    weight_help,
)
from lctgames.cli.patrol import GAMMA_CHANGED
from lctgames.errors import LctInputError

HELP = COMMANDS["landscape"]

#: Simulators with a landscape: their command modules provide the world's options.
SIMULATORS = ("forage", "maze", "patrol", "paths")

DESCRIPTION = (
    HELP + ". Runs the world with the fixed-mix selector (mix:P1,P2,...: every conflict an "
    "independent draw) at every mix of the simplex lattice of --step (endpoints included; "
    "3 methods and --step 0.25 give 15 mixes), as one resumable sweep (--out keeps the "
    "points; a rerun runs only the missing ones). At each mix it measures every joint cell's "
    "EI, each method's payoff f_i(x) (the mean -EI of its events: the learners' own reward), "
    "the team's EI, the world's output and the -EI game as 'lctgames build' makes it, with "
    "its ESS. It fits f(x) by polynomials in the shares (degree by cross-validation, "
    "bootstrap bands over trials), finds every equilibrium of that population game with its "
    "stability under the replicator dynamic, the self-consistent mixes (an ESS of their own "
    "pairwise game), and with --learner the predicted landing of the world's EI learners "
    "(fixed points of their frozen-mix response to f(x) with the measured reward noise); "
    "--compare runs those learners in the same world and reports where they land. Give the "
    "simulator's world options after its name (lctgames landscape forage --help lists them)."
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("landscape", help=HELP, description=DESCRIPTION)
    worlds = p.add_subparsers(dest="simulator", metavar="SIMULATOR", required=True)
    for name in SIMULATORS:
        module = importlib.import_module(f"lctgames.cli.{name}")
        w = worlds.add_parser(
            name,
            help=f"the {name} world (its options as in 'lctgames {name}')",
            description=DESCRIPTION,
        )
        module.add_world_options(w)
        _add_landscape_options(w, name)
        w.set_defaults(func=run, world_module=name)


def _add_landscape_options(p: argparse.ArgumentParser, world: str) -> None:
    g = p.add_argument_group("landscape")
    g.add_argument(
        "--step", type=types.float_range(0, 1, low_open=True), default=0.25, metavar="H",
        help="lattice step, 1/H a whole number (default 0.25)",
    )  # fmt: skip
    g.add_argument(
        "--trials", type=types.positive_int, default=5, help="trials per mix (default 5)"
    )
    g.add_argument("--seed", type=types.seed, default=0, help="random seed >= 0 (default 0)")
    g.add_argument(
        "--learner", metavar="SELECTOR",
        help="predict where these learners land: ei, ei:W (single-state EI learning, thesis "
        "Algorithm 1; --beta, --rho and --gamma set its parameters)",
    )  # fmt: skip
    ei = add_ei_learner_options(
        g, defaults=(None, None, None), shown={"beta": "0.2", "rho": "0.8", "gamma": "1"},
        who="--learner",
        weight=weight_help(
            "the world's time units", "unit of its cost", "from --learner ei:W, else the world's"
        ),
        gamma_action=GAMMA_CHANGED if world == "patrol" else None,
    )  # fmt: skip
    for name in ("beta", "rho", "gamma"):
        deprecated(g, f"--learner-{name}", ei[name])
    g.add_argument(
        "--compare", action="store_true",
        help="also run the --learner selector in the same world and report where it lands "
        "(the second half of each trial)",
    )  # fmt: skip
    g.add_argument(
        "--compare-trials", type=types.positive_int, default=None, metavar="T",
        help="trials of the --compare run (default --trials)",
    )  # fmt: skip
    g.add_argument(
        "--bootstrap", type=types.non_negative_int, default=200, metavar="B",
        help="bootstrap refits over trials for bands and intervals (default 200)",
    )  # fmt: skip
    g.add_argument(
        "--prediction-refits", type=types.non_negative_int, default=0, metavar="K",
        help="also predict on K bootstrap refits of the payoffs, for the prediction's "
        "interval from the fit (each costs one prediction; default 0: Monte Carlo only)",
    )  # fmt: skip
    g.add_argument(
        "--max-degree", type=types.non_negative_int, default=3, metavar="D",
        help="largest polynomial degree of the fit (default 3)",
    )  # fmt: skip
    add_execution_options(g, in_process=True, runs="the mixes")
    g.add_argument(
        "--out", "-o", metavar="FILE.jsonl",
        help="keep the mixes' records here (resumable: a rerun runs only the missing mixes)",
    )  # fmt: skip
    g.add_argument("--json", action="store_true", help="print the results as JSON")
    g.add_argument("--plot", metavar="FILE.png", help="draw the landscape (2 or 3 methods)")
    g.add_argument(
        "--progress", action="store_true", default=None, help="progress bar even if not a TTY"
    )


def run(args: argparse.Namespace) -> int:
    from lctgames.cli.outputs import FIGURE_SUFFIXES, JSONL_SUFFIXES, FileSpec, plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.experiments.landscape import learned_landing, run_landscape
    from lctgames.sim.contract import get_simulator
    from lctgames.sim.selectors import EISelector, parse_selector
    from lctgames.sweep import manifest_path

    files: dict[str, FileSpec] = {"--plot": (args.plot, FIGURE_SUFFIXES)}
    if args.out is not None:
        # checked, not staged: each finished mix is appended at once (resumable)
        files["--out"] = (args.out, JSONL_SUFFIXES, False)
        files["--out (manifest)"] = (manifest_path(args.out), (".json",), False)
    plan_outputs("landscape", files=files)
    module = importlib.import_module(f"lctgames.cli.{args.world_module}")
    config = module.world_config(args)
    info = get_simulator(args.simulator)
    labels = info.choice_space(config).labels
    learner: EISelector | None = None
    if args.learner is not None:
        with selector_option("--learner"):
            parsed = parse_selector(
                args.learner, args.simulator, methods=labels, beta=args.beta,
                rho=args.rho, gamma=args.gamma, weight=args.weight,
            )  # fmt: skip
        if not isinstance(parsed, EISelector):
            raise LctInputError(f"--learner must be an EI learner (ei, ei:W), not {args.learner!r}")
        learner = parsed
    elif args.compare:
        raise LctInputError("--compare runs the --learner selector: give --learner")
    _landscape_budget(module, config, len(labels), args).require()
    if args.plot and len(labels) not in (2, 3):
        raise LctInputError(f"--plot draws two or three methods, the world has {len(labels)}")
    weight = args.weight
    if weight is None:
        weight = learner.weight if learner is not None else info.default_weight
    with ProgressBar("landscape", args.progress, unit="mix") as bar:
        land = run_landscape(
            args.simulator, config, step=args.step, trials=args.trials, seed=args.seed,
            workers=args.workers, scheduler=args.scheduler, out=args.out, progress=bar,
            log=bar.write,
        )  # fmt: skip
    with ProgressBar("predicting", args.progress, unit="stage") as bar:
        analysis = land.analyse(
            weight=weight, bootstrap=args.bootstrap, max_degree=args.max_degree,
            learner=learner, seed=args.seed, progress=bar,
            prediction_refits=args.prediction_refits,
        )  # fmt: skip
    if args.compare and learner is not None:
        learned = learned_landing(
            args.simulator, config, learner.label if args.learner is None else args.learner,
            trials=args.compare_trials or args.trials, seed=args.seed,
        )  # fmt: skip
        analysis = analysis.with_learned(learned)
    if args.plot:
        from lctgames.figures.landscape import save_landscape_plot

        save_landscape_plot(analysis, args.plot)
    if args.json:
        print_json(analysis.to_dict())
        return 0
    _report(analysis, args)
    return 0


def _landscape_budget(module, config, m: int, args):
    """The whole landscape's size: one batch of --trials per mix (at most --workers in
    memory at once), and the --compare run."""
    from lctgames.core import budget
    from lctgames.learning.population_game import MAX_LATTICE, lattice_size

    points = lattice_size(m, args.step)
    if points > MAX_LATTICE:
        raise LctInputError(
            f"--step {args.step:g} gives {points} mixes of {m} methods, more than "
            f"{MAX_LATTICE}: use a larger step"
        )
    one = module.world_budget(config, args.trials)
    runs = points + (1 if args.compare else 0)
    return budget.Estimate(
        f"{points} mixes x --trials {args.trials} ({one.what})",
        one.bytes * max(1, args.workers),
        one.seconds * runs,
        one.work,
    )


def _mix(x) -> str:
    return (
        "(" + ", ".join("-" if v is None or not math.isfinite(v) else f"{v:.3f}" for v in x) + ")"
    )


def _ci(ci) -> str:
    if ci is None:
        return ""
    return " " + ", ".join(f"[{a:.3f}, {b:.3f}]" for a, b in ci)


def _report(analysis, args, out=None) -> None:
    land = analysis.landscape
    names = land.methods
    print(
        f"lctgames landscape {land.simulator}: {len(land.mixes)} mixes of {', '.join(names)} "
        f"(step {land.step:g}) x {land.trials} trials, seed {land.seed}, EI weight "
        f"{analysis.weight:g}",
        file=out,
    )
    head = (
        ["mix", "realised"]
        + [f"f {n}" for n in names]
        + ["team EI", land.output_name or "output", "ESS of its game"]
    )
    rows = []
    for p in analysis.points:
        out_mean = p["output"]["mean"] if p["output"] else None
        ess = "; ".join(_mix(e) for e in p["ess"]) or "none"
        rows.append(
            [_mix(p["mix"]), _mix(p["realised"])]
            + ["-" if not math.isfinite(v) else f"{v:.3f}" for v in p["f"]]
            + [
                "-" if p["team_ei"]["mean"] is None else f"{p['team_ei']['mean']:.3f}",
                "-" if out_mean is None else f"{out_mean:.1f}",
                ess,
            ]
        )
    widths = [max(len(str(r[k])) for r in [head, *rows]) for k in range(len(head))]
    for r in [head, *rows]:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)), file=out)
    fit = analysis.fit
    print(
        "\npopulation game f(x): "
        + "; ".join(
            f"{n} degree {d}, R2 {r:.3f}, CV RMSE {c:.3g}"
            for n, d, r, c in zip(names, fit.degrees, fit.r2, fit.cv_rmse, strict=True)
        ),
        file=out,
    )
    print("its equilibria (replicator stability; 95% bootstrap interval):", file=out)
    for e in analysis.equilibria:
        print(f"  {_mix(e.mix)} {e.stability}{_ci(e.ci)}  {e.note}", file=out)
    print("self-consistent mixes (equilibria of their own pairwise -EI game):", file=out)
    for e in analysis.self_consistent or ():
        print(f"  {_mix(e.mix)} {e.stability}, {e.note}", file=out)
    if not analysis.self_consistent:
        print("  none", file=out)
    if analysis.learner is not None:
        pred = analysis.predicted
        if pred is None or pred.mix is None:
            why = analysis.prediction_note if pred is None else pred.note
            print(f"predicted landing of {analysis.learner}: none ({why})", file=out)
        else:
            print(
                f"predicted landing of {analysis.learner}: {_mix(pred.mix)}{_ci(pred.ci)}", file=out
            )
    if analysis.learned is not None:
        L = analysis.learned
        print(
            f"learned ({L.selector}, {L.trials} trials, second halves): {_mix(L.mix)}{_ci(L.ci)}",
            file=out,
        )
        tv = analysis.tv_learned_predicted
        if tv is not None:
            print(f"TV distance learned - predicted: {tv:.3f}", file=out)
        d = analysis.to_dict()["learned"]["tv_to_equilibria"]
        for e, t in zip(analysis.equilibria, d, strict=True):
            print(f"TV distance learned - equilibrium {_mix(e.mix)}: {t:.3f}", file=out)
