"""``lctgames detect``: robot trajectories (a pose table or a ROS 2 bag) to conflict events."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import input_file
from lctgames.cli.outputs import EVENT_SUFFIXES, plan_outputs
from lctgames.errors import LctInputError

if TYPE_CHECKING:
    from lctgames.events.trajectories import Trajectories

HELP = COMMANDS["detect"]

DESCRIPTION = (
    HELP + ". TRAJ is a table with columns trial, robot, t, x, y (optional method, energy; "
    "CSV, JSON Lines or Parquet) or a ROS 2 bag folder (sqlite3 or mcap; needs "
    "pip install 'lctgames[ros]'). A conflict starts when two robots that are in no other "
    "conflict come within --radius of each other and ends when they are farther apart than "
    "--exit-radius (hysteresis); positions between poses are interpolated, and every time at "
    "which a robot of the trial has a pose is examined. Both robots get a row naming the "
    "other, its method and the trial's horizon, so the output feeds 'lctgames build', "
    "'equilibria' and 'check' as it is. See docs/bring-your-own-data.md for the format and "
    "what detection assumes."
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("detect", help=HELP, description=DESCRIPTION)
    p.add_argument(
        "traj",
        metavar="TRAJ",
        help="pose table (.csv, .jsonl, .ndjson, .parquet) or ROS 2 bag (a folder)",
    )
    p.add_argument(
        "--radius",
        type=types.positive_float,
        required=True,
        metavar="R",
        help="conflict distance: two free robots this close start a conflict (> 0)",
    )
    p.add_argument(
        "--exit-radius",
        type=types.positive_float,
        metavar="R2",
        help="a conflict ends when its robots are farther apart than R2 >= R (default R)",
    )
    p.add_argument(
        "--min-duration",
        type=types.non_negative_float,
        default=0.0,
        metavar="D",
        help="encounters shorter than D are not conflicts (default 0)",
    )
    which = p.add_mutually_exclusive_group()
    which.add_argument(
        "--method-column",
        metavar="C",
        help="the table's column of methods (default 'method')",
    )
    which.add_argument(
        "--method",
        metavar="NAME",
        help="one method for every robot (when the poses record none)",
    )
    p.add_argument(
        "--method-rule",
        choices=("start", "longest"),
        default="start",
        help="a conflict's method: the one in force at its start (default; the first one "
        "recorded during it when none is) or the one run longest during it",
    )
    p.add_argument(
        "--cost",
        default="distance",
        metavar="distance|energy-column:C|time",
        help="a conflict's cost: the distance the robot moved during it (default), the "
        "change of the table's energy column C (energy used or left), or its duration",
    )
    p.add_argument(
        "--horizon",
        type=types.positive_float,
        metavar="T",
        help="every trial's horizon (default: the trial's last pose time)",
    )
    p.add_argument(
        "--ros-pose-topic",
        metavar="PATTERN",
        help="bags: the robots' pose topics, geometry_msgs/PoseStamped or nav_msgs/Odometry "
        "(default '/{robot}/pose'; {robot} is the robot's name)",
    )
    p.add_argument(
        "--ros-method-topic",
        metavar="PATTERN",
        help="bags: the robots' method topics, std_msgs/String (e.g. '/{robot}/behavior')",
    )
    p.add_argument("--out", "-o", required=True, metavar="EVENTS.csv", help="event log to write")
    p.set_defaults(func=run)


def _is_bag(path: Path) -> bool:
    return path.is_dir() or path.suffix.lower() in (".db3", ".mcap")


def _read(args: argparse.Namespace, energy: str | None) -> Trajectories:
    """The poses of TRAJ, with the options that apply to its kind."""
    from lctgames.events.rosbag import DEFAULT_POSE_TOPIC, read_bag
    from lctgames.events.trajectories import TrajectoryError, read_trajectories

    path = Path(args.traj)
    if not os.path.isdir(path):  # a bag is a folder (or one .db3/.mcap file)
        input_file(path, "pose table or ROS 2 bag")
    if _is_bag(path):
        if args.method_column is not None:
            raise LctInputError(
                "--method-column: applies to pose tables; a bag's methods come from "
                "--ros-method-topic"
            )
        if energy is not None:
            raise LctInputError("--cost energy-column: applies to pose tables, not to bags")
        if args.ros_method_topic is None and args.method is None:
            raise LctInputError(
                f"{path}: a bag needs --ros-method-topic PATTERN or --method NAME for the methods"
            )
        return read_bag(
            path,
            pose_topic=args.ros_pose_topic or DEFAULT_POSE_TOPIC,
            method_topic=None if args.method is not None else args.ros_method_topic,
        )
    for option in ("ros_pose_topic", "ros_method_topic"):
        if getattr(args, option) is not None:
            name = "--" + option.replace("_", "-")
            raise LctInputError(f"{name}: applies to ROS 2 bags (a folder), not to {path}")
    column = None if args.method is not None else (args.method_column or "method")
    try:
        return read_trajectories(path, method_column=column, energy_column=energy)
    except TrajectoryError as exc:
        if exc.field == column and args.method_column is None and "missing column" in str(exc):
            hint = "name it with --method-column C or give --method NAME"
            raise LctInputError(f"{exc}; {hint}") from None
        raise


def run(args: argparse.Namespace) -> int:
    from lctgames.events import write_events
    from lctgames.events.detect import detect_conflicts, parse_cost

    try:
        cost, energy = parse_cost(args.cost)
    except LctInputError as exc:
        raise LctInputError(f"--{exc}") from None
    if args.exit_radius is not None and args.exit_radius < args.radius:
        raise LctInputError(
            f"--exit-radius: must be >= --radius {args.radius:g} (hysteresis), "
            f"got {args.exit_radius:g}"
        )
    plan = plan_outputs(
        "detect", inputs={"TRAJ": args.traj}, files={"--out": (args.out, EVENT_SUFFIXES)}
    )
    traj = _read(args, energy)
    found = detect_conflicts(
        traj,
        args.radius,
        exit_radius=args.exit_radius,
        min_duration=args.min_duration,
        method=args.method,
        method_rule=args.method_rule,
        cost=cost,
        horizon=args.horizon,
    )
    dropped = (
        f"{found.open_at_end} still open when a trajectory ended, {found.too_short} shorter "
        f"than --min-duration {args.min_duration:g}"
    )
    if found.conflicts == 0:
        raise LctInputError(
            f"{args.traj}: no conflicts: no two free robots came within --radius "
            f"{args.radius:g} of each other ({dropped}); nothing written"
        )
    write_events(found.log, args.out)
    plan.commit()
    log = found.log
    exit_r = args.radius if args.exit_radius is None else args.exit_radius
    s = "" if found.conflicts == 1 else "s"
    print(
        f"{found.conflicts} conflict{s} ({len(log)} events) in {len(log.trials)} of "
        f"{len(traj.trial_labels)} trials from {args.traj}: radius {args.radius:g}, exit "
        f"radius {exit_r:g}, {found.steps} time steps, {found.points} robot positions"
    )
    counts = {m: int((log.method == m).sum()) for m in log.methods}
    print("events per method: " + ", ".join(f"{m} {k}" for m, k in counts.items()))
    if found.open_at_end or found.too_short:
        print(f"not logged: {dropped}")
    print(f"wrote {args.out}")
    return 0
