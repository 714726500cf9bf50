"""``lctgames check``: does a randomly matched population of learners reach an equilibrium?"""

from __future__ import annotations

import argparse
import csv
import io
import json
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, note, types
from lctgames.cli.common import add_game_options, load_game_input, print_json
from lctgames.cli.options import add_ei_learner_options, deprecated
from lctgames.core import budget
from lctgames.core.validation import mix_shares
from lctgames.errors import LctInputError

if TYPE_CHECKING:
    from lctgames.learning.convergence import ConvergenceResult
    from lctgames.learning.dynamics import DynamicsResult
    from lctgames.learning.matching import Trajectory

HELP = COMMANDS["check"]

LEARNER_OPTIONS = ("rho", "gamma", "beta", "choice", "temperature", "s0", "shift", "phi", "w0")


def init_mix(args, m: int):
    """``--init-mix`` as a mix of ``m`` shares (None when not given): the shares normalised
    to sum 1, noted on stderr when they did not (by more than 1e-9)."""
    if args.init_mix is None:
        return None
    x = mix_shares("--init-mix", args.init_mix, m)
    total = float(sum(args.init_mix))
    if abs(total - 1.0) > 1e-9:
        shown = ",".join(f"{v:.4g}" for v in x)
        note(f"--init-mix shares sum to {total:g}, not 1: normalised to {shown}")
    return x


def add_population_options(group, *, unset: bool = False) -> None:
    """The population options ``--agents``, ``--conflict-fraction``, ``--init-mix`` and
    ``--noise``, shared with ``lctgames map``; with ``unset`` their defaults are None
    (the map's points then take the map task's defaults, unless a parameter is varied)."""

    def default(value):
        return None if unset else value

    group.add_argument(
        "--agents",
        type=types.int_range(2),
        default=default(1000),
        metavar="N",
        help="population size (default 1000)",
    )
    group.add_argument(
        "--conflict-fraction",
        type=types.fraction,
        default=default(1.0),
        metavar="F",
        help="share of the agents in a conflict each round (default 1)",
    )
    group.add_argument(
        "--init-mix",
        type=types.number_list(types.NON_NEGATIVE, what="shares"),
        default=None,
        metavar="P1,P2,...",
        help="starting population mix, one share per method (default: the learner's random "
        "start); like the mix: selector's, the shares are weights normalised to sum 1 (1,1,2 "
        "is 0.25,0.25,0.5), with a note on stderr when they did not sum to 1",
    )
    group.add_argument(
        "--noise",
        type=types.non_negative_float,
        default=default(0.0),
        metavar="SD",
        help="Gaussian reward noise s.d. (default 0)",
    )


def add_learner_options(p: argparse.ArgumentParser) -> None:
    """The learner-parameter options (``--rho``, ``--beta``, ...; :data:`LEARNER_OPTIONS`),
    shared with ``lctgames map``; each takes what the learner takes
    (:data:`lctgames.learning.learners.PARAMETER_RULES`)."""
    from lctgames.learning.learners import PARAMETER_RULES as R

    lp = p.add_argument_group("learner parameters (defaults: the learner's)")
    add_ei_learner_options(
        lp,
        defaults=(None, None, None),
        shown={"beta": "q 0.1, fp 0", "rho": "0.1", "gamma": "1"},
        who={"beta": "q, fp", "rho": "q", "gamma": "q"},
    )
    lp.add_argument(
        "--choice", choices=("epsilon", "boltzmann"), help="q: choice rule (default epsilon)"
    )
    lp.add_argument(
        "--temperature",
        type=types.option(R["temperature"]),
        help="q (boltzmann), sfp: logit temperature (default 0.1)",
    )
    lp.add_argument(
        "--s0", type=types.option(R["s0"]), help="erev-roth: initial propensity (default 1)"
    )
    lp.add_argument(
        "--shift",
        type=types.option(R["shift"]),
        help="erev-roth: reinforcement floor above the lowest reward (default 0.1)",
    )
    lp.add_argument(
        "--phi", type=types.option(R["phi"]), help="erev-roth: forgetting in [0, 1) (default 0)"
    )
    lp.add_argument(
        "--w0", type=types.option(R["w0"]), help="fp, sfp: weight of the initial belief (default 1)"
    )


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "check",
        help=HELP,
        description=HELP + ". Every round the agents of each replicate population are "
        "paired at random and anonymously, choose a method with their learner, get a "
        "reward from the game (or -EI resampled from the events of the joint cell) and "
        "update. Prints the equilibria and the verdict: converged (to which equilibrium, "
        "when), converged-elsewhere (a stable point off every equilibrium, with the "
        "shift expected from exploration) or not-converged (with the evidence).",
    )
    p.add_argument(
        "input",
        metavar="GAME.json|EVENTS",
        help="a symmetric JSON (or .nfg) game, or an event log (.csv, .jsonl): its -EI game",
    )
    add_game_options(p)
    r = p.add_argument_group("run")
    r.add_argument(
        "--learner",
        choices=("q", "erev-roth", "fp", "sfp"),
        default="q",
        help="q: EI stateless Q-learning (thesis Alg. 1); erev-roth: cumulative "
        "proportional reinforcement; fp / sfp: (stochastic) fictitious play (default q)",
    )
    add_population_options(r)
    r.add_argument(
        "--rounds", type=types.positive_int, default=2000, metavar="R", help="rounds (default 2000)"
    )
    r.add_argument(
        "--replicates",
        type=types.positive_int,
        default=4,
        metavar="K",
        help="independent populations (default 4)",
    )
    r.add_argument(
        "--seed", type=types.seed, default=0, metavar="S", help="random seed >= 0 (default 0)"
    )
    r.add_argument(
        "--resample-ei",
        action="store_true",
        help="for an event log: reward -EI drawn from the events of the joint cell "
        "(the game's real variability) instead of the cell's mean",
    )
    r.add_argument(
        "--reward",
        choices=("local", "team", "aligned"),
        default="local",
        help="learning reward: local (own -EI, the game's A), team (the pair's total), "
        "aligned (the pair's total minus a counterfactual baseline: a difference reward); "
        "the verdict is judged against the game the learners optimise (default local)",
    )
    r.add_argument(
        "--baseline",
        default=None,
        type=types.baseline,
        metavar="SPEC",
        help="aligned: the counterfactual replacing the robot's method: mix (uniform, "
        "default), mix:P1,P2,..., default:METHOD, or population (the others' current mix)",
    )
    r.add_argument(
        "--team-scope",
        choices=("pair", "population"),
        default="pair",
        help="team: the pair's total (default) or the mean pair total over all the "
        "round's conflicts (one team signal for everyone)",
    )
    add_learner_options(p)
    v = p.add_argument_group("verdict and output")
    tol = v.add_argument(
        "--tv-tol",
        dest="tol",
        type=types.tv_tolerance,
        default=None,
        metavar="D",
        help="absolute total-variation distance between population mixes, in (0, 1), "
        "within which the mix counts as at an equilibrium (default max(0.02, 1/sqrt(N)))",
    )
    deprecated(v, "--tol", tol)
    v.add_argument(
        "--window",
        type=types.positive_int,
        default=None,
        help="rounds judged at the end (default R/5)",
    )
    v.add_argument(
        "--out", "-o", default=None, metavar="TRAJ.csv|TRAJ.json", help="write the trajectory"
    )
    v.add_argument(
        "--every",
        type=types.positive_int,
        default=None,
        metavar="N",
        help="write every N-th round (default: at most 2000 rounds)",
    )
    v.add_argument("--plot", default=None, metavar="FILE.png", help="plot the population mix")
    v.add_argument(
        "--no-predict",
        action="store_true",
        help="skip the predicted landing point of the learner (a second or two; longer "
        "for Q-learning with a small rho or beta)",
    )
    v.add_argument("--json", action="store_true", help="print the result as JSON for scripts")
    v.add_argument(
        "--progress", action="store_true", help="progress bar even if stderr is not a TTY"
    )
    p.set_defaults(func=run)


def _learner(args):
    from lctgames.learning.learners import make_learner

    params = {k: getattr(args, k) for k in LEARNER_OPTIONS if getattr(args, k) is not None}
    return make_learner(args.learner, **params)


def _rewards(gi, args):
    from lctgames.learning.matching import EmpiricalEIRewards, MatrixRewards

    if args.resample_ei:
        if gi.cells is None or gi.kind != "neg-ei":
            raise LctInputError("--resample-ei needs an event log and the -EI game (--game neg-ei)")
        if args.noise:
            raise LctInputError("--resample-ei and --noise cannot be combined")
        return EmpiricalEIRewards.from_cell_stats(gi.cells, fallback=gi.game.A)
    return MatrixRewards(gi.game.A, noise_sd=args.noise)


def _reward_rule(args, game):
    from lctgames.team import RewardRule

    if args.baseline is not None and args.reward != "aligned":
        raise LctInputError("--baseline needs --reward aligned")
    if args.team_scope != "pair" and args.reward != "team":
        raise LctInputError("--team-scope needs --reward team")
    rule = RewardRule(args.reward, args.baseline, args.team_scope)
    rule.bind(game)  # a bad baseline method or mix fails here, before the run
    return rule


def _check_args(args) -> None:
    # the option types checked each value; what is left relates two options
    if args.window is not None and not 1 <= args.window <= args.rounds:
        raise LctInputError(f"--window must be between 1 and --rounds ({args.rounds})")


def _team_line(team: dict, methods) -> str:
    from lctgames.cli.report import fmt

    mix = ", ".join(
        f"{m} {v:.3f}" for m, v in zip(methods, team["optimum_mix"], strict=True) if v > 0
    )
    verdict = "reached" if team["reached"] else "NOT reached"
    ratio = "-" if team["ratio"] is None else fmt(float(team["ratio"]))
    line = (
        f"team optimum ({mix}; pair total {fmt(team['optimum_value'])}): {verdict}; "
        f"final mix's pair total {fmt(team['team_value'])} (gap {fmt(team['gap'])}, "
        f"ratio {ratio}), TV distance {team['distance']:.3g}"
    )
    if not team["discriminates"]:
        p = team["power"]
        line += (
            f"\nWARNING: 'reached' cannot tell the team optimum from {p['between'][1]}: they "
            f"are {p['min_separation']:.3g} apart (TV), within the tolerance "
            f"{p['tolerance']:.3g} (docs/verdicts.md)"
        )
    return line


def trajectory_text(traj: Trajectory, path: str, every: int, result: dict | None = None) -> str:
    """The trajectory (every ``every``-th round) as CSV or JSON text."""
    rows = [r for r in traj.rows() if (r["round"] % every == 0 or r["round"] == traj.rounds[-1])]
    if path.lower().endswith(".json"):
        return json.dumps({"result": result, "trajectory": rows}, indent=1, allow_nan=False) + "\n"
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def plot_trajectory(
    traj: Trajectory,
    result: ConvergenceResult,
    path: str,
    mean_field: DynamicsResult | None = None,
) -> None:
    """Write the ``--plot`` figure (:func:`lctgames.figures.plotting.plot_trajectory`) with the
    file-only Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    from lctgames.figures.plotting import plot_trajectory as draw

    draw(traj, result, path, mean_field)


def run(args: argparse.Namespace) -> int:
    from lctgames.cli.outputs import FIGURE_SUFFIXES, plan_outputs
    from lctgames.cli.report import format_equilibria
    from lctgames.core.io import atomic_write_text
    from lctgames.core.progress import ProgressBar
    from lctgames.equilibria.nash import nash_equilibria
    from lctgames.learning.convergence import check

    _check_args(args)
    plan_outputs(
        "check",
        inputs={"INPUT": args.input},
        files={"--out": (args.out, (".csv", ".json")), "--plot": (args.plot, FIGURE_SUFFIXES)},
    )
    gi = load_game_input(args.input, args)
    game = gi.game
    if not game.is_symmetric:
        raise LctInputError(
            f"{args.input}: population matching needs a symmetric game (B = A.T); this one is not"
        )
    m = game.shape[0]
    # the run's size, before the learner's prediction or any allocation
    names = budget.options("agents", "rounds", "replicates")
    budget.matching(args.agents, args.rounds, args.replicates, m, names).require()
    learner = _learner(args)
    init = init_mix(args, m)
    rewards = _rewards(gi, args)
    rule = _reward_rule(args, game)
    learned = rule.learned_game(game)  # the verdict is judged against its equilibria
    eqs = nash_equilibria(learned)

    pred = None
    if not args.no_predict:
        from lctgames.learning.restpoints import predict

        with ProgressBar(f"predict {learner.name}", args.progress or None, unit="step") as bar:
            pred = predict(
                game, learner, rewards=rewards, init_mix=init, seed=args.seed,
                reward_rule=rule, progress=bar,
            )  # fmt: skip
    with ProgressBar(f"check {learner.name}", args.progress or None, unit="round") as bar:
        res, traj, _ = check(
            game,
            learner,
            agents=args.agents,
            rounds=args.rounds,
            replicates=args.replicates,
            seed=args.seed,
            tol=args.tol,
            window=args.window,
            equilibria=eqs,
            conflict_fraction=args.conflict_fraction,
            rewards=rewards,
            init_mix=init,
            progress=bar,
            reward_rule=rule,
            predict_rest_point=False,
            prediction=pred,
        )
    from lctgames.learning.dynamics import simulation_mean_field
    from lctgames.learning.matching import MatrixRewards

    every = args.every or max(1, args.rounds // 2000)
    data = res.to_dict()
    mf = None
    if isinstance(rewards, MatrixRewards) and not args.noise and rule.static:
        low = rule.bind(game).low(rewards.low)
        found = simulation_mean_field(traj, learned.A, learner, low=low)
        if found is not None:
            mf, data["mean_field_gap"] = found
    # did the population reach the team optimum (of the local game's pair total)?
    from lctgames.learning.convergence import reference_points
    from lctgames.learning.team_outcome import team_outcome

    team = team_outcome(
        res.final_mix, game, tol=res.tolerance, learner=learner, learned=learned,
        references=reference_points(eqs, pred),
    )  # fmt: skip
    data["reward"] = rule.to_dict()
    data["learned_game"] = learned.name
    data["team_optimum"] = team
    if args.out:
        atomic_write_text(args.out, trajectory_text(traj, args.out, every, data))
    if args.plot:
        plot_trajectory(traj, res, args.plot, mf)

    if args.json:
        out = {
            "verdict": res.verdict,
            "equilibrium": res.equilibrium,
            "final_mix": list(res.final_mix),
            "methods": list(game.methods),
            "source": gi.source,
            "equilibria": eqs.to_dict()["equilibria"],
            "rewards": type(rewards).__name__,
            **{
                k: v
                for k, v in data.items()
                if k not in ("verdict", "equilibrium", "final_mix", "methods")
            },
        }
        if args.out:
            out["out"] = args.out
        if args.plot:
            out["plot"] = args.plot
        print_json(out)
        return 0
    print(f"game: {gi.source} ({gi.kind}), methods {', '.join(game.methods)}")
    print(format_equilibria(eqs))
    params = ", ".join(f"{k}={v}" for k, v in learner.params.items())
    print(
        f"learner {learner.name} ({params}); {args.agents} agents x {args.replicates} "
        f"replicate(s), {args.rounds} rounds, seed {args.seed}"
        + (", EI resampled per cell" if args.resample_ei else "")
    )
    if rule.kind != "local":
        print(f"reward: {rule}; judged against the {learned.name}")
    print(res.summary())
    print(_team_line(team, game.methods))
    if "mean_field_gap" in data:
        print(
            "mean-field (replicator in round time) prediction vs simulated mix: largest "
            f"gap {data['mean_field_gap']:.3g} (TV) after the first 10% of rounds"
        )
    if args.out:
        print(f"trajectory written to {args.out}")
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0
