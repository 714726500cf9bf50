"""ROS 2 bags as pose tables (:func:`read_bag`), through the pure-Python ``rosbags`` library.

No ROS installation is needed: ``pip install 'lctgames[ros]'`` adds ``rosbags``, which
reads both storage formats of ROS 2 bags (sqlite3 ``.db3`` and ``.mcap``) and the message
definitions stored in them.

One bag is one trial (labelled by the bag folder's name); each robot has its own topic
namespace, given as a pattern with ``{robot}`` standing for the robot's name:

- ``pose_topic`` (default ``'/{robot}/pose'``): ``geometry_msgs/msg/PoseStamped`` or
  ``nav_msgs/msg/Odometry``; each message is one pose (``x``, ``y`` of its position);
- ``method_topic`` (optional, e.g. ``'/{robot}/behavior'``): ``std_msgs/msg/String``; the
  robot runs the method named by a message from that message's time until the next one
  (a pose before the robot's first method message records none).

Times are the bag's record timestamps, in seconds from the bag's first message read (so
``t >= 0``).  Header stamps are not used: each robot may stamp with its own clock, and the
behaviour messages have none; the recorder's clock is one clock for every robot.  The
table then goes through the same checks as a file (:func:`~lctgames.events.trajectories.
pose_table`): two or more poses per robot, two poses of one robot at one time refused,
finite positions; each message names the topic and message number.
"""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.errors import LctInputError
from lctgames.events.trajectories import Trajectories, TrajectoryError, pose_table

__all__ = ["POSE_TYPES", "METHOD_TYPE", "DEFAULT_POSE_TOPIC", "topic_pattern", "read_bag"]

DEFAULT_POSE_TOPIC = "/{robot}/pose"
#: Pose message types and how to get (x, y) from one, with the field names messages use.
POSE_TYPES: dict[str, tuple[str, Callable[[Any], tuple[float, float]]]] = {
    "geometry_msgs/msg/PoseStamped": (
        "pose.position",
        lambda m: (m.pose.position.x, m.pose.position.y),
    ),
    "nav_msgs/msg/Odometry": (
        "pose.pose.position",
        lambda m: (m.pose.pose.position.x, m.pose.pose.position.y),
    ),
}
#: The type of a method (behaviour) topic.
METHOD_TYPE = "std_msgs/msg/String"


def topic_pattern(pattern: str, option: str = "pose topic") -> re.Pattern[str]:
    """The regular expression of a topic pattern with one ``{robot}`` (a name without ``/``).

    >>> topic_pattern("/{robot}/pose").fullmatch("/tb3_1/pose").group("robot")
    'tb3_1'

    Raises
    ------
    LctInputError
        Unless ``{robot}`` appears exactly once.
    """
    if pattern.count("{robot}") != 1:
        raise LctInputError(
            f"{option}: expected a topic with one {{robot}} in it (e.g. '/{{robot}}/pose'), "
            f"got {pattern!r}"
        )
    head, tail = pattern.split("{robot}")
    return re.compile(f"{re.escape(head)}(?P<robot>[^/]+){re.escape(tail)}")


def _rosbags():
    """The parts of rosbags used here (an optional dependency: the ``ros`` extra)."""
    try:
        from rosbags.highlevel import AnyReader, AnyReaderError
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise LctInputError(
            "reading ROS 2 bags needs the rosbags package: pip install 'lctgames[ros]'"
        ) from None
    return AnyReader, AnyReaderError, get_typestore(Stores.LATEST)


def _match(connections, pattern: str, option: str, kinds, source: str, topics) -> dict:
    """``{robot: [connections]}`` of the topics matching ``pattern``; each of a right type."""
    regex = topic_pattern(pattern, option)
    found: dict[str, list] = defaultdict(list)
    for c in connections:
        m = regex.fullmatch(c.topic)
        if m is None:
            continue
        if c.msgtype not in kinds:
            raise TrajectoryError(
                f"has messages of type {c.msgtype}, expected {' or '.join(kinds)}",
                f"{source}, topic {c.topic!r}",
            )
        found[m.group("robot")].append(c)
    if not found:
        have = ", ".join(sorted(topics)) or "none"
        raise TrajectoryError(
            f"no topic matches {option} {pattern!r} (the bag has: {have})", source
        )
    return found


def read_bag(
    path: str | Path,
    *,
    pose_topic: str = DEFAULT_POSE_TOPIC,
    method_topic: str | None = None,
) -> Trajectories:
    """A ROS 2 bag (a folder, sqlite3 or mcap storage) as a pose table of one trial.

    Parameters
    ----------
    path : str or Path
        The bag's folder (with its ``metadata.yaml``).
    pose_topic : str
        Pattern of the robots' pose topics, with ``{robot}`` (see the module docstring).
    method_topic : str, optional
        Pattern of their method topics (``std_msgs/msg/String``).

    Raises
    ------
    TrajectoryError
        For an empty bag, no matching topic, a topic of the wrong type, or poses that
        fail the checks of :func:`~lctgames.events.trajectories.pose_table` (naming the
        topic and message).
    LctInputError
        For a bad pattern, a bag rosbags cannot read, or without rosbags installed.
    FileNotFoundError
        If the bag does not exist.
    """
    path = Path(path)
    source = str(path)
    AnyReader, AnyReaderError, typestore = _rosbags()
    if not path.exists():
        raise FileNotFoundError(2, "No such file or directory", source)
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise TrajectoryError("not a readable ROS 2 bag (the folder has no metadata.yaml)", source)
    stamps: dict[str, list[int]] = defaultdict(list)  # per topic, in the order read
    values: dict[str, list] = defaultdict(list)
    try:
        with AnyReader([path], default_typestore=typestore) as reader:
            conns = reader.connections
            topics = {c.topic for c in conns}
            if not conns or reader.message_count == 0:
                raise TrajectoryError("empty bag: no messages", source)
            poses = _match(conns, pose_topic, "--ros-pose-topic", tuple(POSE_TYPES), source, topics)
            methods = {}
            if method_topic is not None:
                methods = _match(
                    conns, method_topic, "--ros-method-topic", (METHOD_TYPE,), source, topics
                )
            wanted = [c for cs in (*poses.values(), *methods.values()) for c in cs]
            for conn, stamp, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, conn.msgtype)
                stamps[conn.topic].append(stamp)
                if conn.msgtype == METHOD_TYPE:
                    values[conn.topic].append(str(msg.data).strip())
                else:
                    values[conn.topic].append(POSE_TYPES[conn.msgtype][1](msg))
    except (AnyReaderError, FileNotFoundError) as exc:  # a storage file the metadata lists
        detail = " ".join(str(exc).split())
        raise TrajectoryError(f"not a readable ROS 2 bag ({detail})", source) from None
    return _table(source, path.name, poses, methods, stamps, values)


def _table(source, trial, poses, methods, stamps, values) -> Trajectories:
    """The pose table of the messages read (each topic in record-time order)."""
    order = {k: np.argsort(np.asarray(v, dtype=np.int64), kind="stable") for k, v in stamps.items()}
    t0 = min((min(v) for v in stamps.values() if v), default=0)
    cols: dict[str, list] = {c: [] for c in ("robot", "t", "x", "y", "method")}
    where: list[tuple[str, int]] = []
    kinds = {c.msgtype for cs in poses.values() for c in cs}
    prefix = POSE_TYPES[kinds.pop()][0] if len(kinds) == 1 else "position"
    for robot in sorted(poses):
        topic = poses[robot][0].topic  # one topic per robot name
        if topic not in order:
            raise TrajectoryError(
                "has no messages: a trajectory needs two or more poses",
                f"{source}, topic {topic!r}",
            )
        st = np.asarray(stamps[topic], dtype=np.int64)[order[topic]]
        xy = [values[topic][i] for i in order[topic]]
        cols["robot"].extend([robot] * len(st))
        cols["t"].extend(((st - t0) / 1e9).tolist())
        cols["x"].extend(float(p[0]) for p in xy)
        cols["y"].extend(float(p[1]) for p in xy)
        cols["method"].extend(_methods(methods.get(robot, []), stamps, values, order)(st))
        where.extend((topic, k + 1) for k in range(len(st)))

    def locate(i: int) -> str:
        topic, k = where[i]
        return f"{source}, topic {topic!r}, message {k} (t={cols['t'][i]:g} s)"

    return pose_table(
        trial=[trial] * len(where),
        robot=cols["robot"],
        t=cols["t"],
        x=cols["x"],
        y=cols["y"],
        method=cols["method"],
        source=source,
        locate=locate,
        fields={"x": f"{prefix}.x", "y": f"{prefix}.y", "t": "", "robot": "", "trial": ""},
    )


def _methods(conns, stamps, values, order) -> Callable[[np.ndarray], list[str]]:
    """The method in force at each of some record times (``""`` before the first)."""
    topics = sorted({c.topic for c in conns})
    st = np.concatenate(
        [np.asarray(stamps[k], dtype=np.int64)[order[k]] for k in topics if k in order]
        or [np.zeros(0, dtype=np.int64)]
    )
    names = [values[k][i] for k in topics if k in order for i in order[k]]
    by_time = np.argsort(st, kind="stable")
    st = st[by_time]
    names = [names[i] for i in by_time]

    def at(times: np.ndarray) -> list[str]:
        k = np.searchsorted(st, times, "right") - 1
        return [names[j] if j >= 0 else "" for j in k.tolist()]

    return at
