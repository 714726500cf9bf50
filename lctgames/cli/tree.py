"""``lctgames tree``: the LCT extensive-form game of a cycle model or an event log, its
summary and the Assumption-1 reduction check."""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import (
    EVENT_SUFFIXES,
    GameInput,
    add_log_options,
    input_file,
    load_event_log,
    print_json,
)
from lctgames.cli.options import LOG_WEIGHT_HELP, deprecated, spelled
from lctgames.cli.outputs import EFG_SUFFIXES, JSON_SUFFIXES, plan_outputs
from lctgames.core.io import atomic_write_text, json_ready
from lctgames.core.validation import check_positive
from lctgames.errors import EventDataError, LctInputError, TreeTooLargeError
from lctgames.events import cell_stats, with_horizon
from lctgames.extensive.cycle_model import (
    CycleModel,
    load_model,
    model_from_cells,
    model_from_events,
)
from lctgames.extensive.lct_tree import build_tree, largest_horizon
from lctgames.extensive.measured import equilibrium_uncertainty, reconciliation_gap
from lctgames.extensive.reduction import ReductionReport, reduction_check
from lctgames.gambit import write_efg
from lctgames.games.gains import Gain

if TYPE_CHECKING:
    from lctgames.events import EventLog
    from lctgames.events.ei import CellStats

HELP = COMMANDS["tree"]

#: A model file's numbers are exact: a shift of the equilibria within this TV distance
#: (their printed precision) is no change (``--tv-tol``).
MODEL_SHIFT_TOL = 0.01
#: Resamples of a log's events for the sampling uncertainty of K*u's equilibria.
RESAMPLES = 200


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
        help="the tree's horizon: the task duration T of the game (default: the model's "
        "'horizon' field, or the event log's horizon). For an event log the tree is built "
        "from the log's stationary model, so T may be shorter than the log (see "
        "docs/tree-horizon.md); the log's own horizon is --log-horizon",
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
        "--model-out",
        metavar="MODEL.json",
        default=None,
        help="write the cycle model the tree is built from (for an event log: its per-cell "
        "means, cycles shared per joint choice) as a model JSON file, with the log's "
        "horizon; `lctgames tree MODEL.json` then reads it",
    )
    shift = p.add_argument(
        "--tv-tol",
        dest="shift_tol",
        type=types.tv_tolerance,
        default=None,
        metavar="TV",
        help="TV distance within which equilibria of the same supports that moved count as "
        "preserved (default: for an event log, the 95%% sampling uncertainty of K*u's "
        "equilibria over those of 200 resamples of its events with the same supports; for "
        "a model file or when no resample has them, "
        f"{MODEL_SHIFT_TOL:g})",
    )
    deprecated(p, "--shift-tol", shift)
    p.add_argument(
        "--seed", type=types.seed, default=0, metavar="S",
        help="seed of the resampling (default 0)",
    )  # fmt: skip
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
    add_log_options(g)
    g.add_argument(
        "--log-horizon",
        type=types.positive_float,
        default=None,
        metavar="T_LOG",
        help="the log's task duration, as a horizon column holding T_LOG (replacing the "
        "log's own): it closes each robot's last passive interval and must not precede "
        "any resolution. It only measures the log's intervals (default: the log's "
        "horizon column; without one, --horizon T, as before)",
    )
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


@dataclass
class _Input:
    """What ``tree`` read: the model, the input's own horizon (the model's field or the
    log's), notes for the report, and for an event log its cells and the log."""

    model: CycleModel
    horizon: float | None
    notes: list[str]
    cells: CellStats | None = None
    log: EventLog | None = None


def _read_log(path: Path, args: argparse.Namespace, notes: list[str]) -> EventLog:
    """The event log, its horizon set by --log-horizon or, for a log without a horizon
    column, by --horizon (which then closes its last intervals, as it always did)."""
    if args.log_horizon is not None:
        return load_event_log(path, args.log_horizon, "--log-horizon", args.on_inconsistent)
    log = load_event_log(path, on_inconsistent=args.on_inconsistent)
    if log.has("horizon") or args.horizon is None:
        return log
    try:
        log = with_horizon(log, args.horizon, "--horizon")
    except EventDataError as exc:
        raise LctInputError(
            f"{exc}; the log has no horizon column, so --horizon also closes its last "
            "intervals: give the log's task duration with --log-horizon T_LOG (the tree's "
            "--horizon may then be shorter)"
        ) from None
    notes.append(
        "the log has no horizon column: --horizon T also closes each robot's last passive "
        "interval (--log-horizon T_LOG sets the log's own)"
    )
    return log


def _load(args: argparse.Namespace) -> _Input:
    path = input_file(args.input, "cycle model or event log")
    suffix = path.suffix.lower()
    notes: list[str] = []
    if suffix == ".json":
        for option, value in (("--schedule", args.schedule), ("--log-horizon", args.log_horizon)):
            if value is not None:
                raise LctInputError(f"{option} applies to event logs; {args.input} is a model file")
        try:
            model, horizon = load_model(path)
        except RecursionError:  # JSON nested beyond the parser's stack
            raise LctInputError(f"{path}: JSON nested too deeply to be a cycle model") from None
        if args.gain is not None:
            model = replace(model, gain=Gain.from_spec(args.gain, "--gain"))
        return _Input(model, horizon, notes)
    if suffix not in EVENT_SUFFIXES:
        raise LctInputError(
            f"{args.input}: unknown input type {suffix!r}: expected a cycle model (.json) or an "
            f"event log ({', '.join(EVENT_SUFFIXES)})"
        )
    log = _read_log(path, args, notes)
    if not log.has("horizon"):  # optional in a log, but a game needs T (K = T / cycle)
        raise LctInputError(
            f"{args.input}: the log has no 'horizon' column: pass the task duration with "
            "--horizon T (it then also closes each robot's last passive interval), or the "
            "log's with --log-horizon T_LOG"
        )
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
    notes.insert(0, f"{len(log)} events, {int(cells.censored.sum())} censored; {what}")
    horizon = cells.horizon if cells.horizon == cells.horizon else None  # NaN: unknown
    return _Input(model, horizon, notes, cells, log)


def _horizon(args: argparse.Namespace, inp: _Input) -> float:
    """The tree's horizon: --horizon, else the input's own."""
    if args.horizon is not None:
        if inp.log is not None and inp.horizon is not None and inp.horizon != args.horizon:
            inp.notes.append(
                f"the tree's horizon T = {args.horizon:g} (--horizon), built from the log's "
                f"stationary model; the log's own horizon, {inp.horizon:g}, only measures "
                "its intervals"
            )
        return args.horizon
    if inp.horizon is not None:
        return check_positive("horizon", inp.horizon)
    raise LctInputError(
        f"{args.input}: no horizon: pass --horizon T (the model file has no 'horizon' field)"
    )


def _build(args: argparse.Namespace, model: CycleModel, T: float, notes: list[str]):
    """The tree, or None (with a note saying why and which --horizon would fit) when it
    would exceed --max-nodes; with --efg that is an error."""
    try:
        return build_tree(model, T, observed=args.observed, max_nodes=args.max_nodes)
    except TreeTooLargeError as exc:
        k, fits = largest_horizon(model, args.max_nodes)
        advice = (
            f"--horizon {fits:g} or less fits ({k} conflicts of the shortest "
            f"cycle, {float(model.cycle_length.min()):.4g}), or raise --max-nodes"
            if k
            else "raise --max-nodes"
        )
        what = str(exc).split(";")[0]
        if args.efg:
            raise LctInputError(f"{args.input}: {what}: {advice}") from None
        notes.append(
            f"tree not built: {what}; {advice}; the reduction check simulates each "
            "stationary path instead"
        )
        return None


def _mixes(mixes, methods) -> str:
    return (
        " / ".join(
            ", ".join(f"{m} {v:.3f}" for m, v in zip(methods, x, strict=True) if v > 5e-4)
            for x in mixes
        )
        or "none"
    )


def _measured_note(args: argparse.Namespace, inp: _Input, T: float) -> dict | None:
    """For an event log: how the K*u of its cycle model differs from the log's own payoff
    game (a note, and the JSON entry)."""
    if inp.cells is None:
        return None
    gain = inp.model.gain
    assert isinstance(gain, Gain)  # a log's model has the --gain spec's
    gap = reconciliation_gap(inp.cells, T, gain, args.weight)
    if not gap.differs:
        return gap.to_dict()
    measured, model = gap.symmetric_equilibria()
    methods = inp.model.methods
    inp.notes.append(
        "K*u is the cycle model's: the two robots of a joint choice share one cycle, the "
        "mean of their measured cycles (largest passive-time change "
        f"{gap.cycle_adjustment:.4g}); the log's own payoff game (`lctgames equilibria "
        f"{args.input} --game payoff`: each robot's own cycle) differs from it by up to "
        f"{gap.max_abs_difference:.4g} (relative {gap.relative_difference:.2g}); symmetric "
        f"equilibria: the log's game {_mixes(measured, methods)}, K*u {_mixes(model, methods)}"
    )
    out = gap.to_dict()
    out["measured_symmetric_equilibria"] = [x.tolist() for x in measured]
    out["model_symmetric_equilibria"] = [x.tolist() for x in model]
    return out


def tree_model_line(gi: GameInput, gain: Gain | None) -> tuple[str | None, dict | None]:
    """For ``lctgames equilibria LOG``: the line saying how ``lctgames tree LOG``'s K*u
    differs from this log's payoff game (None when the input is no log, or they agree),
    and its JSON entry; ``gain`` is the payoff game's (``--gain``; None: identity)."""
    if gi.cells is None or gi.lct is None:
        return None, None
    gap = reconciliation_gap(gi.cells, gi.lct.horizon, gain, gi.lct.weight)
    data = {k: v for k, v in gap.to_dict().items() if not k.endswith("_A")}
    if not gap.differs:
        return None, data
    line = (
        "`lctgames tree` on this log builds K*u from its cycle model, in which the two robots "
        "of a joint choice share one cycle, the mean of their measured cycles (largest "
        f"passive-time change {gap.cycle_adjustment:.4g}): its payoffs differ from this "
        f"payoff game's by up to {gap.max_abs_difference:.4g} (relative "
        f"{gap.relative_difference:.2g}), so its equilibria can differ (docs/tree-horizon.md)"
    )
    return line, data


def run(args: argparse.Namespace) -> int:
    plan = plan_outputs(
        "tree",
        inputs={"INPUT": args.input},
        files={
            spelled(args, "efg", "--out"): (args.efg, EFG_SUFFIXES),
            "--model-out": (args.model_out, JSON_SUFFIXES),
        },
    )
    inp = _load(args)
    model, notes, cells = inp.model, inp.notes, inp.cells
    T = _horizon(args, inp)
    tree = _build(args, model, T, notes)
    basis = args.basis
    if cells is not None and args.schedule is not None:
        # Assumption 1 applied to these data: the all-events cell means
        basis = model_from_cells(cells, model.gain, args.weight, name="all events")
        notes.append("Assumption-1 basis: the per-cell means over all events")
    measured = _measured_note(args, inp, T)
    try:
        rep = reduction_check(model, T, tree=tree, basis=basis)
    except LctInputError as exc:  # e.g. payoffs beyond the magnitude bound: name the input
        msg = str(exc)
        raise LctInputError(msg if msg.startswith(args.input) else f"{args.input}: {msg}") from None
    rep, uncertainty = _judge(args, inp, rep, T)
    if args.efg:
        assert tree is not None  # with --out a failed build is raised above
        write_efg(tree, args.efg)
    if args.model_out:
        atomic_write_text(args.model_out, _model_text(model, inp.horizon))
    if args.efg or args.model_out:
        plan.commit()
        notes += [f"wrote {f}" for f in (args.efg, args.model_out) if f]
    if args.json:
        out = _json(args, inp, T, tree, rep)
        out["uncertainty"] = None if uncertainty is None else uncertainty.to_dict()
        out["measured_game"] = measured
        out["notes"] = notes
        print_json(out)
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


def _judge(args: argparse.Namespace, inp: _Input, rep: ReductionReport, T: float):
    """The report with its equilibria judged against --tv-tol, or for an event log the
    sampling uncertainty of K*u's equilibria (resampled only when they moved within the
    same supports), or for a model file :data:`MODEL_SHIFT_TOL`; and that uncertainty."""
    if args.shift_tol is not None:
        return rep.with_shift_tolerance(
            args.shift_tol, spelled(args, "shift_tol", "--tv-tol")
        ), None
    if inp.log is None:
        return rep.with_shift_tolerance(MODEL_SHIFT_TOL, "the model-file tolerance"), None
    if rep.structure_changed or not rep.equilibria_shift or rep.equilibria_reduced is None:
        return rep, None  # nothing a tolerance could judge
    unc = equilibrium_uncertainty(
        inp.log, rep.equilibria_reduced, horizon=T, gain=inp.model.gain,
        weight=args.weight, resamples=RESAMPLES, seed=args.seed,
    )  # fmt: skip
    if not math.isfinite(unc.shift):  # no resample with the same supports
        return rep.with_shift_tolerance(
            MODEL_SHIFT_TOL,
            f"the model-file tolerance: none of the {unc.resamples} resamples of the log's "
            "events has K*u's supports, so the data give no tolerance",
        ), unc
    return rep.with_shift_tolerance(unc.shift, unc.basis()), unc


def _model_text(model: CycleModel, horizon: float | None) -> str:
    """The ``--model-out`` file: the model JSON structure with the input's horizon."""
    data = model.to_dict()
    if horizon is not None:
        data["horizon"] = horizon
    return json.dumps(json_ready(data), indent=1, allow_nan=False) + "\n"


def _json(args: argparse.Namespace, inp: _Input, T: float, tree, rep: ReductionReport) -> dict:
    """The ``--json`` output (without the notes)."""
    model = inp.model
    s = tree.summary() if tree is not None else None
    methods = model.methods
    return {
        "input": args.input,
        "methods": list(methods),
        "horizon": T,
        "log_horizon": inp.horizon if inp.log is not None else None,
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
            "pure_tree": [[methods[i], methods[j]] for i, j in rep.pure_tree],
            "pure_reduced": [[methods[i], methods[j]] for i, j in rep.pure_reduced],
            "equilibria_changed": rep.equilibria_changed,
            "structure_changed": rep.structure_changed,
            "equilibria_shift": rep.equilibria_shift,
            "shift_tolerance": rep.shift_tolerance,
            "shift_basis": rep.shift_basis,
            "extensive_regrets": [
                {"from": label, "p": eq.p, "q": eq.q, "regret": reg}
                for label, eq, reg in rep.extensive_regrets
            ],
        },
    }
