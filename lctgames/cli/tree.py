"""``lctgames tree``: the LCT extensive-form game of a cycle model or an event log, its
summary and the Assumption-1 reduction check."""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import EVENT_SUFFIXES, input_file, load_event_log, print_json
from lctgames.cli.options import LOG_WEIGHT_HELP, deprecated, spelled
from lctgames.cli.outputs import EFG_SUFFIXES, plan_outputs
from lctgames.core.validation import check_positive
from lctgames.errors import LctInputError, TreeTooLargeError
from lctgames.events import cell_stats
from lctgames.extensive.cycle_model import (
    CycleModel,
    load_model,
    model_from_cells,
    model_from_events,
)
from lctgames.extensive.lct_tree import build_tree
from lctgames.extensive.reduction import reduction_check
from lctgames.gambit import write_efg
from lctgames.games.gains import Gain

if TYPE_CHECKING:
    from lctgames.events.ei import CellStats

HELP = COMMANDS["tree"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tree",
        help=HELP,
        description=HELP + ". INPUT is a cycle-model JSON file (methods; active, passive "
        "and cost per joint choice; optional per-conflict schedule and gain; see "
        "lctgames.extensive.cycle_model) or an event log, whose per-cell means become a stationary "
        "model. Prints depth, node, leaf and information-set counts, and compares the "
        "tree's stationary payoffs with the matrix K*u (difference, equilibria). Trees "
        "beyond --max-nodes are not built; the check then simulates the stationary paths.",
    )
    p.add_argument("input", metavar="MODEL.json|EVENTS", help="cycle model (.json) or event log")
    p.add_argument(
        "--horizon",
        type=types.positive_float,
        default=None,
        metavar="T",
        help="task duration T (default: the model's 'horizon' or the log's horizon column); "
        "for an event log it acts as a horizon column holding T: it closes each robot's "
        "last passive interval and must not precede any resolution",
    )
    p.add_argument(
        "--observed",
        action="store_true",
        help="robots observe the joint choice after each cycle (default: never, as in the thesis)",
    )
    efg = p.add_argument(
        "--out", "-o", dest="efg", metavar="OUT.efg", help="write the tree as a Gambit .efg file"
    )
    deprecated(p, "--efg", efg)
    p.add_argument(
        "--basis",
        choices=("mean", "first"),
        default="mean",
        help="fixed values Assumption 1 assumes for a non-stationary model: the mean over "
        "the schedule (default) or the first conflict's",
    )
    p.add_argument(
        "--max-nodes",
        type=types.positive_int,
        default=2_000_000,
        metavar="N",
        help="largest tree to build (default 2000000)",
    )
    g = p.add_argument_group("model from events")
    g.add_argument(
        "--schedule",
        type=types.positive_int,
        default=None,
        metavar="S",
        help="draw a per-conflict-index schedule from the log: means over each robot's "
        "j-th conflict for j < S-1, and over all later ones for the last entry (default: "
        "one stationary model from all events)",
    )
    g.add_argument("--weight", type=types.weight, default=1.0, metavar="W", help=LOG_WEIGHT_HELP)
    g.add_argument(
        "--gain",
        type=types.gain,
        default=None,
        help="gain of passive time: identity, linear:K, affine:K,C, sqrt, log1p, power:E or "
        "FAMILY:key=value,... (default: the model's gain, else identity)",
    )
    p.add_argument(
        "--latex",
        action="store_true",
        help="also print the thesis's Tables 5.1-5.3 for this model and the derivation of "
        "K*u for its gain, as LaTeX",
    )
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def _load(args: argparse.Namespace) -> tuple[CycleModel, float | None, list[str], CellStats | None]:

    path = input_file(args.input, "cycle model or event log")
    suffix = path.suffix.lower()
    notes: list[str] = []
    if suffix == ".json":
        if args.schedule is not None:
            raise LctInputError("--schedule applies to event logs; a model file has its own")
        try:
            model, horizon = load_model(path)
        except RecursionError:  # JSON nested beyond the parser's stack
            raise LctInputError(f"{path}: JSON nested too deeply to be a cycle model") from None
        if args.gain is not None:
            model = replace(model, gain=Gain.from_spec(args.gain, "--gain"))
        return model, horizon, notes, None
    if suffix not in EVENT_SUFFIXES:
        raise LctInputError(
            f"{args.input}: unknown input type {suffix!r}: expected a cycle model (.json) or an "
            f"event log ({', '.join(EVENT_SUFFIXES)})"
        )
    log = load_event_log(path, args.horizon)
    cells = cell_stats(log, weight=args.weight)
    model = model_from_events(
        log,
        weight=args.weight,
        gain=Gain.from_spec(args.gain, "--gain"),
        schedule=args.schedule,
        name=path.stem,
    )
    what = (
        "per-cell means as a stationary model"
        if args.schedule is None
        else f"per-cell means per conflict index as a schedule of {args.schedule} ({model.name})"
    )
    notes.append(f"{len(log)} events, {int(cells.censored.sum())} censored; {what}")
    if model.cycle_adjustment > 0:
        notes.append(
            "the two robots' mean cycles differ per joint choice; reconciled to their mean "
            f"(largest passive-time change {model.cycle_adjustment:.4g})"
        )
    horizon = cells.horizon if cells.horizon == cells.horizon else None  # NaN: unknown
    return model, horizon, notes, cells


def run(args: argparse.Namespace) -> int:

    plan = plan_outputs(
        "tree",
        inputs={"INPUT": args.input},
        files={spelled(args, "efg", "--out"): (args.efg, EFG_SUFFIXES)},
    )
    model, file_horizon, notes, cells = _load(args)
    T = args.horizon if args.horizon is not None else file_horizon
    if T is None:
        raise LctInputError(
            f"{args.input}: no horizon: pass --horizon T (the input has no horizon field)"
        )
    T = check_positive("--horizon" if args.horizon is not None else "horizon", T)
    tree = None
    try:
        tree = build_tree(model, T, observed=args.observed, max_nodes=args.max_nodes)
    except TreeTooLargeError as exc:
        if args.efg:
            raise
        notes.append(
            f"tree not built: {exc}; the reduction check simulates each stationary path instead"
        )
    basis = args.basis
    if cells is not None and args.schedule is not None:
        # Assumption 1 applied to these data: the all-events cell means
        basis = model_from_cells(cells, model.gain, args.weight, name="all events")
        notes.append("Assumption-1 basis: the per-cell means over all events")
    try:
        rep = reduction_check(model, T, tree=tree, basis=basis)
    except LctInputError as exc:  # e.g. payoffs beyond the magnitude bound: name the input
        msg = str(exc)
        raise LctInputError(msg if msg.startswith(args.input) else f"{args.input}: {msg}") from None
    if args.efg:
        assert tree is not None  # with --out a failed build is raised above
        write_efg(tree, args.efg)
        plan.commit()
        notes.append(f"wrote {args.efg}")
    if args.json:
        s = tree.summary() if tree is not None else None
        print_json(
            {
                "input": args.input,
                "methods": list(model.methods),
                "horizon": T,
                "observed": args.observed,
                "stationary": model.is_stationary,
                "tree": None
                if s is None
                else {
                    "nodes": s.n_nodes,
                    "leaves": s.n_leaves,
                    "decision_nodes": s.n_decision,
                    "depth": s.depth,
                    "leaves_by_depth": s.leaves_by_depth,
                    "infosets": s.infosets_by_player,
                    "max_infoset_size": s.max_infoset_size,
                    "conflicts": None if s.n_conflicts is None else list(s.n_conflicts),
                },
                "reduction": {
                    "basis": rep.basis,
                    "source": rep.source,
                    "tree_A": rep.tree_game.A,
                    "tree_B": rep.tree_game.B,
                    "reduced_A": rep.reduced_game.A,
                    "reduced_B": rep.reduced_game.B,
                    "max_abs_difference": rep.max_abs_difference,
                    "relative_difference": rep.relative_difference,
                    "within_truncation": rep.within_truncation,
                    "pure_tree": [[model.methods[i], model.methods[j]] for i, j in rep.pure_tree],
                    "pure_reduced": [
                        [model.methods[i], model.methods[j]] for i, j in rep.pure_reduced
                    ],
                    "equilibria_changed": rep.equilibria_changed,
                    "extensive_regrets": [
                        {"from": label, "p": eq.p, "q": eq.q, "regret": reg}
                        for label, eq, reg in rep.extensive_regrets
                    ],
                },
                "notes": notes,
            }
        )
        return 0
    kind = "observed after each cycle" if args.observed else "unobserved (thesis)"
    print(
        f"LCT game of {args.input}: methods {', '.join(model.methods)}; horizon T = {T:g}; "
        f"choices {kind}; gain {model.gain}; cost weight {model.weight:g}; "
        + (
            "stationary model"
            if model.is_stationary
            else f"schedule of {model.n_schedule} conflict indices"
        )
    )
    for note in notes:
        if not note.startswith("wrote"):
            print(f"  {note}")
    if tree is not None:
        print(str(tree.summary()))
    print()
    print(rep.summary())
    if args.latex:
        # sympy (about 1 s): imported only when --latex asks for the derivation
        from lctgames.extensive.symbolic import derive_payoff, thesis_tables

        print()
        print(thesis_tables(model, T, basis).latex())
        if isinstance(model.gain, Gain):
            print()
            print(derive_payoff(model.gain).latex())
    for note in notes:
        if note.startswith("wrote"):
            print(f"\n{note}")
    return 0
