"""``lctgames forage``: run the built-in foraging simulator and write its conflict events."""

from __future__ import annotations

import argparse
import math
import time
from argparse import ArgumentTypeError
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import as_options, input_file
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
    from numpy.typing import ArrayLike

    from lctgames.sim.foraging import ForagingConfig

HELP = COMMANDS["forage"]

DESCRIPTION = (
    HELP + ". Robots search for pucks and carry them to a central goal; every spatial "
    "conflict is resolved by a coordination method picked by the selector and written as one "
    "event-log row (feeds 'lctgames build'). Selectors: rnd, ei, ei:W (EI learning with fuel "
    "weight W), ei-team (learns from the pair's total EI of each conflict, -(EI_i + EI_j)), "
    "aei (aligned EI: -(EI_i + EI_j) + a counterfactual baseline, see --baseline); with "
    "':est' the opponent's EI is the robot's own estimate from its EI and the opponent's "
    "announced method instead of the simulator's exact value (e.g. aei:est,0.3); acim, "
    "acim:WT,WF (ACIM baseline, trained off-line before the run), or a method name "
    "(fixed). Methods: noise[:gain], aggression[:p_meek], repel[:radii], each "
    "optionally with its own conflict distance in robot radii after '@' (thesis 6.1), e.g. "
    "--methods repel@2,repel@8,aggression@2,aggression@8 --selector ei learns over the "
    "product M x R (a robot declares a conflict at the distance of the combination it chose "
    "at its previous conflict). Fuel is counted in seconds of billed motion (the thesis's "
    "500 TeamBots cycles = 50); --fuel-model says which motion is billed: 'motion' (every "
    "tick a coordinating robot moves), 'coordinating' (only ticks in which the method, not "
    "the task, sets the heading) or 'distance' (in proportion to the distance travelled). "
    "The default world is 15 m x 15 m with 40 pucks that reappear elsewhere when delivered "
    "(the supply never runs out, so large groups show interference instead of a ceiling). "
    "Presets: 'classic' = the earlier default (25 m x 25 m, 40 pucks that leave the game: "
    "saturates from about 15 robots), 'slow' = classic at 0.2 m/s with a 0.35 m goal, "
    "'aibo' = thesis 4.3 (3 robots, 2 m x 2 m, 4 pucks removed on delivery, goal in a "
    "corner, up to 10 minutes, noise and repel); explicit options override the preset."
)

#: World options of the command -> ForagingConfig fields (None: the preset's value).
_WORLD = {
    "agents": "n_agents",
    "methods": "methods",
    "minutes": "minutes",
    "arena": "arena",
    "speed": "speed",
    "goal_radius": "goal_radius",
    "dt": "dt",
    "pucks": "n_pucks",
    "moving_pucks": "n_moving",
    "respawn": "respawn",
    "fuel_model": "fuel_model",
}

#: Group size when neither --agents nor a preset gives one.
DEFAULT_AGENTS = 15


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("forage", help=HELP, description=DESCRIPTION)
    add_world_options(p)
    p.add_argument(
        "--selector",
        default="ei",
        help="method selector: rnd, ei, ei:W, ei-team, aei (options :est, :W, :est,W), "
        "acim, acim:WT,WF or a method name (default ei)",
    )
    add_ei_learner_options(
        p.add_argument_group("EI learner (selectors ei, ei-team, aei)"),
        weight=weight_help(
            "seconds", "second of billed motion (fuel)", "from --selector ei:W, else 0"
        ),
    )
    p.add_argument(
        "--baseline",
        type=types.baseline,
        metavar="SPEC",
        help="aei only: the counterfactual replacing the robot's method: mix (uniform, "
        "default), mix:P1,P2,..., default:METHOD or population (the opponents' methods seen)",
    )
    p.add_argument(
        "--trials", type=types.positive_int, default=10, help="independent trials (default 10)"
    )
    p.add_argument("--seed", type=types.seed, default=0, help="random seed >= 0 (default 0)")
    p.add_argument("--out", "-o", metavar="EVENTS.csv", help="write the event log (.csv/.jsonl)")
    p.add_argument(
        "--trajectory-out",
        metavar="POSES.csv",
        help="write every robot's pose, method and fuel at every tick (.csv/.parquet): the "
        "pose table 'lctgames detect' reads (--cost energy-column:fuel)",
    )
    p.add_argument(
        "--q-init",
        metavar="Q.json",
        help="EI only: start from these Q tables (a --q-out file: 'q' of shape robots x "
        "methods, or trials x robots x methods with 1 or --trials rows)",
    )
    p.add_argument(
        "--q-out",
        metavar="Q.json",
        help="write the final Q tables (learned -EI per method per robot) as JSON",
    )
    p.add_argument(
        "--pretrain",
        type=types.positive_float,
        metavar="MIN",
        help="EI only: first learn for MIN simulated minutes (chained trials with fresh "
        "pucks, thesis 4.3's 15-minute preliminary run) and start every trial from that Q",
    )
    p.add_argument(
        "--acim-trials",
        type=types.positive_int,
        default=2,
        metavar="K",
        help="trials per group size for training the ACIM table (default 2)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of a table")
    p.add_argument(
        "--progress", action="store_true", default=None, help="progress bar even if not a TTY"
    )
    p.set_defaults(func=run)


def add_world_options(p: argparse.ArgumentParser) -> None:
    """The foraging world's options (also those of ``lctgames landscape forage``)."""
    p.add_argument(
        "--preset",
        choices=("classic", "slow", "aibo"),
        help="a documented world: 'classic' (earlier default, saturates), 'slow', 'aibo' = "
        "thesis 4.3 (other world options override it)",
    )
    add_agents_option(
        p, what="robots per trial", low=1, high=200, default=None,
        note=f"{DEFAULT_AGENTS}; aibo preset 3",
    )  # fmt: skip
    p.add_argument(
        "--methods",
        help="comma-separated coordination methods, METHOD[:PARAM][@RADII] (default "
        "noise,aggression,repel; aibo preset noise,repel)",
    )
    p.add_argument(
        "--minutes",
        type=types.positive_float,
        help="trial length (default 20; aibo preset 10, ends early when all pucks are in)",
    )
    p.add_argument(
        "--fuel-limit",
        type=types.positive_float,
        default=math.inf,
        metavar="F",
        help="fuel per robot in seconds of billed motion (default unlimited)",
    )
    p.add_argument(
        "--fuel-model",
        metavar="MODEL",
        help="which motion costs fuel: motion (default: every tick a coordinating robot "
        "moves), coordinating (ticks the method sets the heading), distance (distance "
        "travelled)",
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
        type=types.number_list(types.POSITIVE, min_len=2, max_len=2, what="sizes"),
        metavar="W,H",
        help="arena width and height in metres (default 15,15; classic/slow 25,25; aibo 2,2)",
    )
    p.add_argument(
        "--pucks",
        type=types.non_negative_int,
        help="pucks in the arena (default 40; aibo preset 4); the preset's share of them "
        "moves (half; aibo none) unless --moving-pucks says otherwise",
    )
    p.add_argument(
        "--moving-pucks",
        type=types.non_negative_int,
        help="how many of the pucks move (default 20; aibo 0)",
    )
    p.add_argument(
        "--respawn",
        action=argparse.BooleanOptionalAction,
        help="delivered pucks reappear elsewhere (default yes; classic/slow/aibo: no)",
    )
    p.add_argument(
        "--speed",
        type=types.positive_float,
        help="robot speed in m/s (default 0.508; slow 0.2; aibo 0.1)",
    )
    p.add_argument(
        "--goal-radius",
        type=types.positive_float,
        help="goal region radius in m (default 0.5; slow 0.35)",
    )
    p.add_argument("--dt", type=types.positive_float, help="tick length in seconds (default 0.2)")


def _parse_leaks(items) -> dict:
    leaks = {}
    for item in items:
        name, sep, val = item.partition("=")
        if not sep or not name.strip():
            raise LctInputError(f"--leak expects METHOD=L, got {item!r}")
        try:
            leaks[name.strip().lower()] = types.non_negative_float(val)
        except ArgumentTypeError as exc:
            raise LctInputError(f"--leak {item!r}: {exc}") from None
    return leaks


#: The library's names of the world options, as this command spells them.
_OPTION_NAMES = {
    "n_agents": "--agents",
    "n_pucks": "--pucks",
    "n_moving": "--moving-pucks",
    "fuel_model": "--fuel-model",
    "minutes": "--minutes",
    "arena width": "--arena width",
    "arena height": "--arena height",
    "arena": "--arena",
    "speed": "--speed",
    "goal_radius": "--goal-radius",
    "dt": "--dt",
    "fuel_limit": "--fuel-limit",
    "leak of": "--leak of",
}


def world_config(args: argparse.Namespace) -> ForagingConfig:
    """The :class:`~lctgames.sim.foraging.ForagingConfig` of the world options (a preset and
    the options that override it); a mistake names the option."""
    from lctgames.sim.foraging import PRESETS, ForagingConfig

    kw = {field: getattr(args, opt) for opt, field in _WORLD.items()}
    kw = {k: v for k, v in kw.items() if v is not None}
    preset = getattr(args, "preset", None) or "default"
    if "n_pucks" in kw and "n_moving" not in kw:
        # keep the preset's share of moving pucks (half by default, none for aibo)
        base = ForagingConfig.preset(preset)
        kw["n_moving"] = kw["n_pucks"] * base.n_moving // max(base.n_pucks, 1)
    if "n_agents" not in PRESETS[preset]:
        kw.setdefault("n_agents", DEFAULT_AGENTS)
    kw.update(fuel_limit=args.fuel_limit, leaks=_parse_leaks(args.leak))
    with as_options(_OPTION_NAMES):
        cfg = ForagingConfig.preset(preset, **kw)
    return cfg


def world_budget(cfg: ForagingConfig, trials: int, record: bool = True) -> budget.Estimate:
    """The size of ``trials`` foraging trials of this world (checked before a run)."""
    opts = budget.options("agents", "trials", "minutes")
    return budget.foraging(cfg.n_agents, trials, cfg.minutes, cfg.dt, opts)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from lctgames.cli.common import print_json
    from lctgames.cli.outputs import EVENT_SUFFIXES, JSON_SUFFIXES, plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.events import write_events
    from lctgames.experiments.foraging import aibo_preliminary_q
    from lctgames.sim.foraging import simulate, train_acim
    from lctgames.sim.poses import POSE_SUFFIXES
    from lctgames.sim.selectors import AcimSelector, parse_selector

    plan_outputs(
        "forage",
        inputs={"--q-init": args.q_init},
        files={
            "--out": (args.out, EVENT_SUFFIXES),
            "--q-out": (args.q_out, JSON_SUFFIXES),
            "--trajectory-out": (args.trajectory_out, POSE_SUFFIXES),
        },
    )
    cfg = world_config(args)
    # the run's size before anything is simulated (or trained, or pretrained)
    world_budget(cfg, args.trials).require()
    if args.pretrain is not None:
        names = {"minutes": "--pretrain"}
        budget.foraging(cfg.n_agents, 1, args.pretrain, cfg.dt, names).require()
    with selector_option():
        selector = parse_selector(
            args.selector, "forage", methods=cfg.methods, baseline=args.baseline,
            beta=args.beta, rho=args.rho, gamma=args.gamma, weight=args.weight,
        )  # fmt: skip
    check_weight(args.weight, selector, args.selector)
    for opt, given_opt in (("--q-out", args.q_out), ("--q-init", args.q_init)):
        if given_opt is not None and not selector.learns:
            raise LctInputError(f"{opt} is for the ei selector, not {args.selector!r}")
    rng = np.random.default_rng(args.seed)
    q_init: ArrayLike | None = None
    if args.q_init is not None:
        q_init = _read_q(args.q_init, cfg.methods)
    if args.pretrain is not None:
        if args.q_init is not None:
            raise LctInputError("give either --q-init or --pretrain, not both")
        if not selector.learns:
            raise LctInputError(f"--pretrain is for the ei selector, not {args.selector!r}")
        with ProgressBar("pretraining EI", args.progress, unit="s") as bar:
            q_init = aibo_preliminary_q(
                cfg, minutes=args.pretrain, selector=selector, seed=rng, progress=bar
            )
    if isinstance(selector, AcimSelector):
        with ProgressBar("training ACIM", args.progress, unit="tick") as bar:
            table = train_acim(cfg, trials=args.acim_trials, seed=rng, progress=bar)
        selector = selector.with_table(table)
    t0 = time.perf_counter()
    with ProgressBar("foraging", args.progress, unit="tick") as bar:
        res = simulate(
            cfg,
            selector,
            trials=args.trials,
            seed=rng,
            progress=bar,
            q_init=q_init,
            record_poses=args.trajectory_out is not None,
        )
    wall = time.perf_counter() - t0
    log = res.event_log()
    if args.out:
        write_events(log, args.out)
    if args.q_out:
        _write_q(args.q_out, res)
    if args.trajectory_out and res.poses is not None:
        res.poses.write(args.trajectory_out)

    summary = res.summary()
    if args.json:
        summary.update(
            seed=args.seed,
            events=len(log),
            out=args.out,
            trajectory_out=args.trajectory_out,
            preset=args.preset,
            q=None if res.q is None else res.q.tolist(),
            wall_seconds=wall,
        )
        print_json(summary)
        return 0
    fuel_txt = "unlimited" if math.isinf(cfg.fuel_limit) else f"{cfg.fuel_limit:g} s"
    print(
        f"lctgames forage: {cfg.n_agents} robots, selector {res.selector}, methods "
        f"{', '.join(cfg.methods)}, {cfg.minutes:g} min x {res.trials} trials, fuel "
        f"{fuel_txt} ({cfg.fuel_model} model), seed {args.seed} ({wall:.1f} s)"
    )
    pucks = f"{cfg.n_pucks} pucks" + (" (respawning)" if cfg.respawn else "")
    print(
        f"world: {args.preset or 'default'}, {cfg.arena[0]:g} m x {cfg.arena[1]:g} m, {pucks}, "
        f"speed {cfg.speed:g} m/s, goal radius {cfg.goal_radius:g} m"
    )
    print()
    print(
        f"{'trial':>5}  {'delivered':>9}  {'dead':>4}  {'conflicts':>9}  {'fuel (s)':>9}  "
        f"{'minutes':>7}  {'pucks/min':>9}"
    )
    for t in range(res.trials):
        print(
            f"{t:>5}  {summary['delivered'][t]:>9}  {summary['dead'][t]:>4}  "
            f"{summary['conflicts'][t]:>9}  {summary['mean_fuel'][t]:>9.1f}  "
            f"{summary['trial_minutes'][t]:>7.2f}  {summary['pucks_per_minute'][t]:>9.2f}"
        )
    d = res.delivered
    sd = float(d.std(ddof=1)) if len(d) > 1 else 0.0
    print(f"{'mean':>5}  {d.mean():>9.2f}  {res.dead.mean():>4.1f}  (sd of delivered {sd:.2f})")
    print()
    print(
        "method share: "
        + ", ".join(f"{m} {100 * v:.1f}%" for m, v in summary["method_share"].items())
    )
    if res.q is not None:
        print(
            "learned -EI (Q, mean over trials): "
            + "; ".join(
                f"robot {i}: "
                + ", ".join(f"{m} {v:.3f}" for m, v in zip(cfg.methods, row, strict=True))
                for i, row in enumerate(res.q.mean(axis=0))
            )
        )
    if args.out:
        print(f"wrote {len(log)} events to {args.out}")
    if args.q_out:
        print(f"wrote Q tables to {args.q_out}")
    if args.trajectory_out and res.poses is not None:
        print(f"wrote {len(res.poses)} poses to {args.trajectory_out}")
        reach = sorted(set(cfg.conflict_centres))
        radius = " or ".join(f"{r:.4g}" for r in reach)
        print(
            f"  conflicts as detection sees them: lctgames detect {args.trajectory_out} "
            f"--radius {radius} --method-column cycle_method --cost energy-column:fuel "
            "(the radius: the conflict distance between centres"
            + (", per method)" if len(reach) > 1 else ")")
        )
    return 0


def _read_q(path: str, methods) -> list:
    """Q tables from a --q-out JSON file, checked against the run's methods."""
    import json

    try:
        with open(input_file(path, "Q file", "--q-init"), encoding="utf-8") as fh:
            data = json.load(fh)
    except UnicodeDecodeError as e:
        raise LctInputError(f"--q-init {path}: not UTF-8 text ({e.reason})") from None
    except RecursionError:
        raise LctInputError(f"--q-init {path}: JSON nested too deeply") from None
    except OSError as e:
        raise LctInputError(f"--q-init {path}: cannot read ({e.strerror})") from None
    except json.JSONDecodeError as e:
        raise LctInputError(f"--q-init {path}: not JSON ({e.msg}, line {e.lineno})") from None
    if not isinstance(data, dict) or "q" not in data:
        raise LctInputError(f"--q-init {path}: expected an object with 'methods' and 'q'")
    if "methods" in data and list(data["methods"]) != list(methods):
        raise LctInputError(
            f"--q-init {path}: Q tables are for methods {', '.join(map(str, data['methods']))}, "
            f"but the run uses {', '.join(methods)}"
        )
    return data["q"]


def _write_q(path: str, res) -> None:
    import json

    from lctgames.core.io import atomic_write_text

    doc = {
        "methods": list(res.config.methods),
        "selector": res.selector,
        "note": "Q[trial][robot][method] = learned -EI (thesis Algorithm 1)",
        "q": res.q.tolist(),
    }
    atomic_write_text(path, json.dumps(doc, indent=1) + "\n")
