"""ROS 2 bags to conflict events: bags written with rosbags' own writer (sqlite3 and mcap
storage) read back, agree with the same poses as a table, and bad bags are one line."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the ROS 2 bag reader needs rosbags (the ros extra)")

from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from lctgames.errors import LctInputError  # noqa: E402
from lctgames.events import read_events  # noqa: E402
from lctgames.events.detect import detect_conflicts  # noqa: E402
from lctgames.events.rosbag import read_bag, topic_pattern  # noqa: E402
from lctgames.events.trajectories import TrajectoryError, pose_table  # noqa: E402

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types
POSE, ODOM, STRING = "geometry_msgs/msg/PoseStamped", "nav_msgs/msg/Odometry", "std_msgs/msg/String"
EPOCH = 1_700_000_000 * 10**9  # record times as a recorder writes them (ns since 1970)
STORAGE = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}


def message(kind, value, stamp):
    """A message of ``kind``: a pose at ``value = (x, y)`` or a string."""
    if kind == STRING:
        return T[STRING](data=value)
    header = T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=stamp // 10**9, nanosec=stamp % 10**9),
        frame_id="map",
    )
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(value[0]), y=float(value[1]), z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
    )
    if kind == POSE:
        return T[POSE](header=header, pose=pose)
    cov = np.zeros(36)
    twist = T["geometry_msgs/msg/Twist"](
        linear=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
        angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
    )
    return T[ODOM](
        header=header,
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov),
    )


def write_bag(path, topics, storage="sqlite3"):
    """``topics``: ``{topic: (type, [(seconds, value), ...])}``, written in the order given."""
    with Writer(path, version=9, storage_plugin=STORAGE[storage]) as w:
        conns = {
            name: w.add_connection(name, kind, typestore=TS) for name, (kind, _) in topics.items()
        }
        for name, (kind, msgs) in topics.items():
            for sec, value in msgs:
                stamp = EPOCH + round(sec * 1e9)
                w.write(conns[name], stamp, TS.serialize_cdr(message(kind, value, stamp), kind))
    return path


def scene(kind=POSE):
    """a waits at the origin, b drives past it; methods announced on their own topics."""
    ts = np.arange(0.0, 21.0)
    topics = {
        "/a/pose": (kind, [(t, (0.0, 0.0)) for t in ts]),
        "/b/pose": (kind, [(t, (10 - t, 0.5)) for t in ts]),
        "/a/behavior": (STRING, [(0.0, "noise"), (9.5, "repel")]),
        "/b/behavior": (STRING, [(3.0, "aggression")]),
        "/clock": (STRING, [(0.0, "unrelated")]),
    }
    # the same poses as a table: the method in force at each pose time
    a_methods = ["noise" if t < 9.5 else "repel" for t in ts]
    b_methods = ["" if t < 3 else "aggression" for t in ts]
    rows = dict(
        trial=["bag"] * 42,
        robot=["a"] * 21 + ["b"] * 21,
        t=np.r_[ts, ts],
        x=np.r_[np.zeros(21), 10 - ts],
        y=np.r_[np.zeros(21), np.full(21, 0.5)],
        method=a_methods + b_methods,
    )
    return topics, pose_table(**rows)


@pytest.mark.parametrize("storage", sorted(STORAGE))
@pytest.mark.parametrize("kind", [POSE, ODOM])
def test_a_bag_reads_back_as_its_table_and_gives_the_same_events(tmp_path, storage, kind):
    topics, want = scene(kind)
    bag = write_bag(tmp_path / "bag", topics, storage)
    got = read_bag(bag, method_topic="/{robot}/behavior")
    for name in ("trial", "robot", "t", "x", "y", "method"):
        assert getattr(got, name).tolist() == getattr(want, name).tolist(), name
    assert got.robot_labels.tolist() == ["a", "b"] and got.trial_labels.tolist() == ["bag"]
    for rule in ("start", "longest"):
        d, w = (detect_conflicts(x, 2.0, exit_radius=3.0, method_rule=rule) for x in (got, want))
        assert d.log.columns.keys() == w.log.columns.keys()
        for col, values in d.log.columns.items():
            assert values.tolist() == w.log.columns[col].tolist(), col
    d = detect_conflicts(got, 2.0, exit_radius=3.0, method_rule="longest")
    assert d.log.method.tolist() == ["repel", "aggression"]  # a: noise to 9.5, repel to 14


def test_the_command_reads_a_bag(tmp_path, cli):
    bag = write_bag(tmp_path / "run7", scene()[0], "mcap")
    out = tmp_path / "ev.csv"
    code, stdout, err = cli(
        "detect", bag, "--radius", "2", "--exit-radius", "3",
        "--ros-method-topic", "/{robot}/behavior", "--out", out,
    )  # fmt: skip
    assert code == 0, err
    assert stdout.startswith(f"1 conflict (2 events) in 1 of 1 trials from {bag}: ")
    log = read_events(out)
    assert log.trials == ("run7",) and log.method.tolist() == ["noise", "aggression"]
    assert log.start.tolist() == [9.0, 9.0]  # within 2 m of a at t = 9 (b at 1, 0.5)
    code, _, err = cli("detect", bag, "--radius", "2", "--method", "go", "--out", out)
    assert code == 0, err
    assert set(read_events(out).method) == {"go"}


def test_record_times_order_the_messages(tmp_path):
    topics, want = scene()
    kind, msgs = topics["/b/pose"]
    topics["/b/pose"] = (kind, msgs[::-1])  # written backwards: the storage's time order wins
    got = read_bag(write_bag(tmp_path / "bag", topics), method_topic="/{robot}/behavior")
    assert got.x.tolist() == want.x.tolist()


def bad_bag(tmp_path, change):
    topics = scene()[0]
    change(topics)
    return write_bag(tmp_path / "bag", topics)


def nan_pose(topics):
    kind, msgs = topics["/a/pose"]
    topics["/a/pose"] = (
        kind,
        [(t, (math.nan, 0.0) if k == 2 else v) for k, (t, v) in enumerate(msgs)],
    )


def twice(topics):
    kind, msgs = topics["/b/pose"]
    topics["/b/pose"] = (kind, msgs[:4] + [(msgs[3][0], (5.0, 5.0))] + msgs[4:])


BAD = {
    "wrong message type": (
        lambda t: t.update({"/a/pose": (STRING, [(0.0, "x"), (1.0, "y")])}),
        "bag, topic '/a/pose': has messages of type std_msgs/msg/String, expected "
        "geometry_msgs/msg/PoseStamped or nav_msgs/msg/Odometry",
    ),
    "wrong method type": (
        lambda t: t.update({"/b/behavior": (POSE, [(0.0, (1.0, 1.0))])}),
        "bag, topic '/b/behavior': has messages of type geometry_msgs/msg/PoseStamped, "
        "expected std_msgs/msg/String",
    ),
    "no pose topics": (
        lambda t: [t.pop(k) for k in ("/a/pose", "/b/pose")],
        "bag: no topic matches --ros-pose-topic '/{robot}/pose' (the bag has: /a/behavior, "
        "/b/behavior, /clock)",
    ),
    "one pose": (
        lambda t: t.update({"/b/pose": (POSE, [(4.0, (1.0, 1.0))])}),
        "bag, topic '/b/pose', message 1 (t=4 s): robot 'b' of trial 'bag' has a single pose",
    ),
    "no poses": (
        lambda t: t.update({"/b/pose": (POSE, [])}),
        "bag, topic '/b/pose': has no messages: a trajectory needs two or more poses",
    ),
    "NaN position": (
        nan_pose,
        "bag, topic '/a/pose', message 3 (t=2 s), field 'pose.position.x': must be a finite "
        "number, got nan",
    ),
    "duplicate pose": (
        twice,
        "bag, topic '/b/pose', message 5 (t=3 s): duplicate pose: robot 'b' of trial 'bag' "
        "has two poses at t=3.0",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_bags_are_one_line_naming_the_topic_and_nothing_is_written(
    tmp_path, cli, monkeypatch, case
):
    change, message = BAD[case]
    bad_bag(tmp_path, change)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(TrajectoryError) as exc:
        read_bag("bag", method_topic="/{robot}/behavior")
    assert str(exc.value).startswith(message)
    code, stdout, err = cli(
        "detect", "bag", "--radius", "2", "--ros-method-topic", "/{robot}/behavior",
        "--out", "ev.csv",
    )  # fmt: skip
    assert code == 2 and stdout == "" and err == f"lctgames detect: error: {exc.value}\n"
    assert not (tmp_path / "ev.csv").exists()


@pytest.mark.parametrize("storage", sorted(STORAGE))
def test_an_empty_bag(tmp_path, cli, storage):
    empty = write_bag(tmp_path / "empty", {}, storage)
    silent = write_bag(tmp_path / "silent", {"/a/pose": (POSE, [])}, storage)
    for bag in (empty, silent):
        with pytest.raises(TrajectoryError, match=f"^{bag}: empty bag: no messages$"):
            read_bag(bag)
    code, _, err = cli(
        "detect", empty, "--radius", "1", "--method", "m", "--out", tmp_path / "e.csv"
    )
    assert code == 2 and err.count("\n") == 1 and "empty bag" in err


def test_bag_option_mistakes(tmp_path, cli):
    bag = write_bag(tmp_path / "bag", scene()[0])
    out = tmp_path / "ev.csv"
    for extra, message in [
        (["--ros-pose-topic", "/pose", "--method", "m"], "--ros-pose-topic: expected a topic"),
        (["--method-column", "m"], "--method-column: applies to pose tables"),
        (["--method", "m", "--cost", "energy-column:e"], "applies to pose tables, not to bags"),
        ([], "a bag needs --ros-method-topic PATTERN or --method NAME"),
        (["--ros-method-topic", "/{robot}/mode"], "no topic matches --ros-method-topic"),
    ]:
        code, stdout, err = cli("detect", bag, "--radius", "2", *extra, "--out", out)
        assert code == 2 and err.count("\n") == 1 and message in err, (extra, err)
    assert not out.exists()
    (tmp_path / "notabag").mkdir()
    with pytest.raises(TrajectoryError, match="notabag: not a readable ROS 2 bag"):
        read_bag(tmp_path / "notabag")
    with pytest.raises(FileNotFoundError):
        read_bag(tmp_path / "nothing")


def test_topic_patterns():
    rx = topic_pattern("/{robot}/odom")
    assert rx.fullmatch("/tb3_0/odom").group("robot") == "tb3_0"
    assert rx.fullmatch("/a/b/odom") is None and rx.fullmatch("/odom") is None
    assert topic_pattern("/fleet/{robot}.pose").fullmatch("/fleet/r1.pose") is not None
    assert topic_pattern("/fleet/{robot}.pose").fullmatch("/fleet/r1xpose") is None
    with pytest.raises(LctInputError, match="one {robot}"):
        topic_pattern("/{robot}/{robot}")


def test_without_rosbags_the_message_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    with pytest.raises(
        LctInputError, match=r"needs the rosbags package: pip install 'lctgames\[ros\]'"
    ):
        read_bag(tmp_path)
