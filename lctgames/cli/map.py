"""``lctgames map``: where a population of learners lands across a grid of parameters."""

from __future__ import annotations

import argparse
import textwrap

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import add_game_options, load_game_input, print_json
from lctgames.cli.options import add_execution_options, deprecated
from lctgames.errors import LctInputError

HELP = COMMANDS["map"]

EPILOG = """\
axes (--vary, repeatable; the grid is their product):
  PARAM=a:b          5 evenly spaced values from a to b
  PARAM=a:b:n        n evenly spaced values
  PARAM=a:b:log      5 log-spaced values (a > 0); PARAM=a:b:n:log for n
  PARAM=v1,v2,...    the values listed
parameters: the learner's own (q: rho, gamma, beta with --choice epsilon, temperature
with --choice boltzmann; erev-roth: s0, shift, phi; fp: w0, beta; sfp: w0, temperature;
aliases epsilon = beta, tau = temperature) and agents, rounds, conflict_fraction, noise.

examples:
  lctgames map hd.json --learner q --vary rho=0.005:0.8:6:log --plot map.png
  lctgames map hd.json --learner sfp --vary tau=0.02:2:5:log --out sfp.jsonl
  lctgames map hd.json --vary rho=0.05:0.8:3:log --vary beta=0.05,0.2 --plot heat.png
"""


def register(sub: argparse._SubParsersAction) -> None:
    from lctgames.cli.check import add_learner_options, add_population_options

    p = sub.add_parser(
        "map",
        help=HELP,
        description=textwrap.fill(
            HELP + ". For every point of the grid it runs the randomly matched "
            "population (as `lctgames check` does) and the learner's predicted rest point, "
            "as a resumable sweep (local processes or a Dask cluster; one JSON record per "
            "point in --out, and a rerun with the same --out runs only the missing points), "
            "and prints one line per point: landing mix, prediction ± 95% interval, nearest "
            "equilibrium, distances and verdict.",
            88,
        ),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "input",
        metavar="GAME.json|EVENTS",
        help="a symmetric JSON (or .nfg) game, or an event log (.csv, .jsonl): its -EI game",
    )
    add_game_options(p)
    g = p.add_argument_group("grid")
    g.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="PARAM=SPEC",
        help="a varied parameter and its values (see below); repeat for a grid",
    )
    g.add_argument(
        "--learner",
        choices=("q", "erev-roth", "fp", "sfp"),
        default="q",
        help="q: EI stateless Q-learning (thesis Alg. 1); erev-roth; fp / sfp: "
        "(stochastic) fictitious play (default q)",
    )
    r = p.add_argument_group("run of each point (where not varied)")
    add_population_options(r, unset=True)
    r.add_argument(
        "--rounds",
        type=_rounds,
        default=None,
        metavar="R|auto",
        help="rounds; auto: max(2000, 5 x the learner's settling run) (default auto)",
    )
    r.add_argument(
        "--replicates",
        type=types.positive_int,
        default=4,
        metavar="K",
        help="populations per point (default 4)",
    )
    tol = r.add_argument(
        "--tv-tol",
        dest="tol",
        type=types.tv_tolerance,
        default=None,
        metavar="D",
        help="the verdict's total-variation tolerance, in (0, 1) (default max(0.02, 1/sqrt(N)))",
    )
    deprecated(r, "--tol", tol)
    r.add_argument(
        "--seed", type=types.seed, default=0, metavar="S", help="base seed >= 0 (default 0)"
    )
    add_learner_options(p)
    o = p.add_argument_group("execution and output")
    o.add_argument(
        "--out",
        "-o",
        metavar="MAP.jsonl",
        help="records, one per point; rerunning with it continues (default: not kept)",
    )
    add_execution_options(o)
    o.add_argument(
        "--plot",
        metavar="FILE.png",
        help="one varied parameter: landing share vs the parameter with the prediction's "
        "band and the NE; two: heatmaps of the TV distance to the NE and to the prediction",
    )
    share = o.add_argument(
        "--share-of",
        dest="method",
        metavar="METHOD",
        help="method whose share the table (2 methods) and the plot show (default: the "
        "first in the ESS's support, or the first)",
    )
    deprecated(o, "--method", share)
    o.add_argument("--json", action="store_true", help="print the map as JSON")
    o.add_argument(
        "--progress", action="store_true", help="progress bar even if stderr is not a TTY"
    )
    p.set_defaults(func=run)


_RUN_DEFAULTS = {"agents": 1000, "rounds": "auto", "conflict_fraction": 1.0, "noise": 0.0}


def _rounds(text: str):
    """``--rounds``: a whole number >= 1 or ``auto``."""
    if text.strip().lower() == "auto":
        return "auto"
    try:
        return types.positive_int(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number >= 1 or auto, got {text!r}"
        ) from None


def _check_args(args, game) -> set:
    """Check the options; returns the run parameters given explicitly (a varied one may
    not also be set), and fills in the defaults of the others."""
    given = {k for k in _RUN_DEFAULTS if getattr(args, k) is not None}
    for k, v in _RUN_DEFAULTS.items():
        if getattr(args, k) is None:
            setattr(args, k, v)
    if args.scheduler is not None and args.workers is not None:
        raise LctInputError("--workers applies to local runs; a Dask cluster has its own workers")
    if args.method is not None and args.method not in game.methods:
        raise LctInputError(
            f"--share-of {args.method}: not a method of the game; choose one of "
            f"{', '.join(game.methods)}"
        )
    return given


def run(args: argparse.Namespace) -> int:
    import sys

    import numpy as np

    from lctgames.cli.check import LEARNER_OPTIONS
    from lctgames.cli.outputs import FIGURE_SUFFIXES, JSONL_SUFFIXES, FileSpec, plan_outputs
    from lctgames.cli.report import format_equilibria
    from lctgames.core.progress import ProgressBar
    from lctgames.figures.map_plots import save_map_plot
    from lctgames.learning.convergence_map import parse_axis, run_map, validate_axes
    from lctgames.learning.learners import make_learner
    from lctgames.sweep import SweepAborted, manifest_path

    files: dict[str, FileSpec] = {"--plot": (args.plot, FIGURE_SUFFIXES)}
    if args.out is not None:
        # checked, not staged: each finished point is appended at once (resumable)
        files["--out"] = (args.out, JSONL_SUFFIXES, False)
        files["--out (manifest)"] = (manifest_path(args.out), (".json",), False)
    plan_outputs("map", inputs={"INPUT": args.input}, files=files)
    gi = load_game_input(args.input, args)
    game = gi.game
    if not game.is_symmetric:
        raise LctInputError(
            f"{args.input}: population matching needs a symmetric game (B = A.T); this one is not"
        )
    given = _check_args(args, game)
    learner_params = {k: getattr(args, k) for k in LEARNER_OPTIONS if getattr(args, k) is not None}
    # every axis, and --plot's need of one or two, is checked before anything runs
    axes = validate_axes([parse_axis(t) for t in args.vary], args.learner, learner_params, given)
    if args.plot and len(axes) > 2:
        raise LctInputError(f"--plot draws one or two varied parameters, got {len(axes)}")
    from lctgames.cli.check import init_mix

    init = init_mix(args, game.shape[0])
    n = 1
    for a in axes:
        n *= len(a.values)
    try:
        with ProgressBar(f"map {args.learner}", args.progress or None, unit="point") as bar:
            cmap = run_map(
                game, args.learner, axes, learner_params=learner_params, agents=args.agents,
                rounds=args.rounds, replicates=args.replicates,
                conflict_fraction=args.conflict_fraction, noise=args.noise, init_mix=init,
                tol=args.tol, seed=args.seed, out=args.out, workers=args.workers,
                scheduler=args.scheduler, progress=bar, log=bar.write,
            )  # fmt: skip
    except (SweepAborted, RuntimeError) as exc:
        print(f"lctgames map: error: {exc}", file=sys.stderr)
        return 1
    if args.plot:
        save_map_plot(cmap, args.plot, args.method)
    if args.json:
        out = cmap.to_dict()
        out["source"] = gi.source
        if args.plot:
            out["plot"] = args.plot
        print_json(out)
        return 0
    print(f"game: {gi.source} ({gi.kind}), methods {', '.join(game.methods)}")
    print(format_equilibria(cmap.equilibria))
    varied = [a.name for a in axes]
    lp = make_learner(args.learner, **learner_params).params
    params = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in lp.items() if k not in varied)  # fmt: skip
    run_fixed = ", ".join(f"{k} {cmap.fixed[k]}" for k in _RUN_DEFAULTS if k in cmap.fixed)
    print(
        f"learner {args.learner} ({params}); varied: {', '.join(varied)}; {run_fixed}, "
        f"{args.replicates} replicate(s); {n} point(s), base seed {args.seed}"
    )
    print(cmap.table(args.method))
    profiles = [e.p for _, e in cmap.symmetric()]
    notes = {
        p.result["predicted"]["note"]
        for p in cmap.points
        if p.predicted is not None
        and all(0.5 * np.abs(p.predicted - q).sum() > 0.01 for q in profiles)
    }
    for note in sorted(notes):
        print(f"why the prediction is off the equilibrium: {note}")
    s = cmap.sweep
    if s is not None:  # run_map always records its sweep
        print(
            f"{s.total} point(s): {s.skipped} already recorded, {s.ran} ran in "
            f"{s.elapsed:.1f} s ({s.backend})"
        )
    if args.out:
        print(f"records written to {args.out}")
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0
