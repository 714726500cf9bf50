"""Ground truth for ``lctgames detect``: the simulators' own trajectories (``--trajectory-out``).

The foraging simulator records every robot's pose, method and fuel per tick; detection run
on those poses is compared with the simulator's own event log.  Where the two definitions of
a conflict coincide (a conflict with any robot within the distance, not only one ahead;
methods that end when the robots have parted, not by a timer; few enough robots that three
rarely meet at once) detection recovers the log: the conflict count within a few percent,
each method's EI inside the log's 95% interval, every joint cell's EI likewise, and the same
ESS of the -EI game.  Where they do not coincide, ``analysis/detect_ground_truth.py``
measures by how much and why (docs/bring-your-own-data.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from lctgames.equilibria import nash_equilibria
from lctgames.events import read_events
from lctgames.events.ei import cell_stats, method_stats
from lctgames.events.trajectories import read_trajectories
from lctgames.games.lct import lct_games
from lctgames.sim.foraging import ForagingConfig, simulate

#: Symmetric, distance-ended, sparse: where the simulator's conflicts are detect's.
WORLD = ForagingConfig(n_agents=3, minutes=8, conflict_ahead=False, methods="noise:0,noise:10")
#: The simulator's conflict distance between centres (2 radii + the edge distance).
RADIUS = WORLD.robot_radius * (2 + WORLD.conflict_distance)
TRIALS, SEED = 16, 1


@pytest.fixture(scope="module")
def truth(tmp_path_factory):
    """The run, its pose file (Parquet) and the events detected from it by the CLI."""
    from lctgames.cli import main

    tmp = tmp_path_factory.mktemp("truth")
    res = simulate(WORLD, "rnd", trials=TRIALS, seed=SEED, record_poses=True)
    poses = tmp / "poses.parquet"
    res.poses.write(poses)
    out = tmp / "detected.csv"
    code = main(
        [
            "detect", str(poses), "--radius", repr(RADIUS), "--method-rule", "longest",
            "--cost", "energy-column:fuel", "--out", str(out),
        ]
    )  # fmt: skip
    assert code == 0
    return res, poses, read_events(out)


def _ess(log, weight):
    game = lct_games(cell_stats(log, weight, WORLD.methods)).neg_ei
    return sorted(tuple(np.round(e.p, 6)) for e in nash_equilibria(game).ess())


def test_poses_are_the_simulators_own_state(truth):
    res, _, _ = truth
    p, c = res.poses, res.columns
    n_ticks, N = WORLD.n_ticks, WORLD.n_agents
    assert len(p) == TRIALS * N * (n_ticks + 1)
    tick = np.round(p["t"] / WORLD.dt).astype(np.int64)
    assert np.array_equal(
        tick.reshape(TRIALS * N, -1), np.tile(np.arange(n_ticks + 1), (TRIALS * N, 1))
    )
    # the method column is the conflict's method at exactly the ticks start..resolved-1
    grid = np.full((TRIALS, N, n_ticks + 1), -1)
    k0 = np.round(c["start"] / WORLD.dt).astype(np.int64)
    k1 = np.round(c["resolved"] / WORLD.dt).astype(np.int64)
    assert np.all(k1 > k0)
    for tr, rb, a, b, m in zip(c["trial"], c["robot"], k0, k1, c["method_index"], strict=True):
        assert np.all(grid[tr, rb, a:b] == -1)  # one conflict at a time
        grid[tr, rb, a:b] = m
    assert np.array_equal(p["method"], grid.reshape(-1))
    # the fuel meter rises by each conflict's cost over it (no leaks, free task motion)
    fuel = p["fuel"].reshape(TRIALS, N, n_ticks + 1)
    spent = fuel[c["trial"], c["robot"], k1] - fuel[c["trial"], c["robot"], k0]
    assert np.allclose(spent, c["cost"], atol=1e-9)
    assert np.allclose(fuel[:, :, -1], res.fuel)


def test_positions_are_the_trace():
    # the pose at tick k + 1 is where the robots are after tick k (the trace's snapshots)
    cfg = ForagingConfig(n_agents=5, minutes=0.5)
    res = simulate(cfg, "rnd", trials=2, seed=3, record_poses=True, trace_every=1)
    x = res.poses["x"].reshape(2, 5, -1)
    y = res.poses["y"].reshape(2, 5, -1)
    assert np.array_equal(x[:, :, 1:], res.trace[..., 0].transpose(0, 2, 1))
    assert np.array_equal(y[:, :, 1:], res.trace[..., 1].transpose(0, 2, 1))


def test_recording_does_not_change_the_run(truth):
    res, _, _ = truth
    plain = simulate(WORLD, "rnd", trials=TRIALS, seed=SEED)
    assert plain.poses is None
    for key, col in plain.columns.items():
        assert np.array_equal(col, res.columns[key]), key
    assert np.array_equal(plain.fuel, res.fuel)
    assert np.array_equal(plain.delivered_curve, res.delivered_curve)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_written_pose_table_reads_back_exactly(truth, tmp_path, suffix):
    res, _, _ = truth
    path = tmp_path / f"poses{suffix}"
    res.poses.write(path)
    back = read_trajectories(path, method_column="method", energy_column="fuel")
    ref = res.poses.trajectories()
    for name in ("t", "x", "y", "energy"):
        assert np.array_equal(getattr(back, name), getattr(ref, name)), name
    for name, labels in (
        ("trial", "trial_labels"),
        ("robot", "robot_labels"),
        ("method", "method_labels"),
    ):
        ours = np.append(getattr(ref, labels), "")[getattr(ref, name)]
        theirs = np.append(getattr(back, labels), "")[getattr(back, name)]
        assert np.array_equal(ours, theirs), name


def test_detect_recovers_the_simulators_log(truth):
    res, _, det = truth
    sim = res.event_log()
    # the conflict count: the log has one row per robot per conflict, as detect does
    assert abs(len(det) / len(sim) - 1) < 0.03, (len(sim), len(det))
    for weight in (0.0, 1.0):
        ms, md = method_stats(sim, weight, WORLD.methods), method_stats(det, weight, WORLD.methods)
        for m, a, b in zip(WORLD.methods, ms.summaries, md.summaries, strict=True):
            assert a.ci_low <= b.mean <= a.ci_high, (m, weight, a, b)
        a, b = cell_stats(sim, weight, WORLD.methods), cell_stats(det, weight, WORLD.methods)
        assert np.all((a.ei_ratio_ci_low <= b.ei_ratio) & (b.ei_ratio <= a.ei_ratio_ci_high))
        assert _ess(sim, weight) == _ess(det, weight)


def test_most_conflicts_are_found_exactly(truth):
    # the same robot, opponent, start, end and cost: detection is exact where it agrees
    res, _, det = truth
    sim = res.event_log()

    def rows(log):
        return {
            (str(tr), str(rb), str(op), round(float(s), 6)): (round(float(e), 6), float(c))
            for tr, rb, op, s, e, c in zip(
                log.trial, log.robot, log.opponent, log.start, log.resolved, log.cost, strict=True
            )
        }

    a, b = rows(sim), rows(det)
    same = [k for k in a.keys() & b.keys() if a[k][0] == b[k][0]]
    assert len(same) >= 0.9 * len(a), (len(same), len(a))
    assert all(abs(a[k][1] - b[k][1]) < 1e-9 for k in same)


def test_forage_writes_its_trajectories(cli, tmp_path):
    poses, events = tmp_path / "poses.csv", tmp_path / "events.csv"
    code, out, err = cli(
        "forage", "--agents", 4, "--minutes", 0.5, "--trials", 2, "--selector", "rnd",
        "--out", events, "--trajectory-out", poses,
    )  # fmt: skip
    assert code == 0, err
    ticks = ForagingConfig(minutes=0.5).n_ticks
    assert f"wrote {2 * 4 * (ticks + 1)} poses to {poses}" in out
    # the command says at which radius detection sees its conflicts: 2 radii + 2 radii
    assert f"lctgames detect {poses} --radius 0.988 " in out
    tr = read_trajectories(poses, method_column="cycle_method", energy_column="fuel")
    assert tr.trial_labels.tolist() == ["0", "1"]
    assert tr.robot_labels.tolist() == ["0", "1", "2", "3"]
    log = read_events(events)
    # the methods the poses record are the log's
    assert set(tr.method_labels) - {""} <= set(log.methods)


def test_the_conflict_distance_between_centres_is_per_method():
    assert WORLD.conflict_centres == pytest.approx((RADIUS, RADIUS))
    radii = ForagingConfig(methods="repel@2,noise,aggression@8", conflict_distance=3.0)
    assert radii.conflict_centres == pytest.approx((4 * 0.247, 5 * 0.247, 10 * 0.247))


def test_forage_refuses_an_unknown_trajectory_type_before_running(cli, tmp_path):
    bad = tmp_path / "poses.json"
    code, out, err = cli("forage", "--agents", 3, "--minutes", 0.1, "--trajectory-out", bad)
    assert code != 0
    assert "--trajectory-out" in err and ".csv or .parquet" in err
    assert not bad.exists() and out == ""


def test_maze_poses_are_the_simulators_own_state():
    from lctgames.sim.maze import MazeConfig, simulate_maze

    cfg = MazeConfig(n_agents=8, steps=200)
    plain = simulate_maze(cfg, "rnd", trials=2, seed=3, record_events=True)
    res = simulate_maze(cfg, "rnd", trials=2, seed=3, record_events=True, record_poses=True)
    assert np.array_equal(plain.goals, res.goals) and np.array_equal(plain.positions, res.positions)
    p, log = res.poses, res.event_log()
    assert len(p) == 2 * 8 * 201
    method = p["method"].reshape(2, 8, -1)
    moves = p["moves"].reshape(2, 8, -1)
    cols, rows = p["x"].reshape(2, 8, -1)[:, :, -1], p["y"].reshape(2, 8, -1)[:, :, -1]
    assert np.array_equal(rows * cfg.maze.shape[1] + cols, res.positions)
    labels = np.array(p.methods)
    closed = log.resolved < cfg.steps  # conflicts still open at the end are cut at T
    assert closed.mean() > 0.95
    for tr, rb, s, e, m, c in zip(
        log.trial.astype(int), log.robot.astype(int), log.start.astype(int),
        log.resolved.astype(int), log.method, log.cost, strict=True,
    ):  # fmt: skip
        if e < cfg.steps:
            # the blocked step is on task; the method runs in steps s+1..e
            assert method[tr, rb, s] == -1
            assert np.all(labels[method[tr, rb, s + 1 : e + 1]] == m)
            assert moves[tr, rb, e + 1] - moves[tr, rb, s + 1] == c


def test_maze_writes_its_trajectories(cli, tmp_path):
    poses = tmp_path / "maze.parquet"
    code, out, err = cli(
        "maze", "--agents", 4, "--steps", 50, "--trials", 2, "--selector", "rnd",
        "--trajectory-out", poses,
    )  # fmt: skip
    assert code == 0, err
    assert f"wrote {2 * 4 * 51} poses to {poses}" in out
    tr = read_trajectories(poses, method_column="method", energy_column="moves")
    assert len(tr) == 2 * 4 * 51 and tr.t.max() == 50
