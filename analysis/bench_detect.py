"""Benchmark: trajectories to conflict events on 10⁶ pose rows (``lctgames detect``).

The pose table is a synthetic foraging-like run: ``--trials`` trials of ``--robots`` robots
in a 15 m x 15 m arena, every robot's pose at every tick (0.1 s), a random walk at 0.3 m/s
that reflects off the walls, each robot switching among three methods now and then.  In one
process it times, best of ``--repeat``:

1. reading: :func:`lctgames.events.trajectories.read_trajectories` (pyarrow + validation)
   against a bare standard-library ``csv.reader`` pass over the same file;
2. detection: :func:`lctgames.events.detect.detect_conflicts` (one k-d tree over every
   step, one heap pass over the encounters, methods and costs) against a simple per-step
   reference loop (per trial and tick: the robots' distance matrix with numpy, then the
   hysteresis and the closest-pair-first pairing in Python), and checks that both find the
   same conflicts (trial, robots, start, end).

It prints rows per second of each and the ratios.  Usage: ``python analysis/bench_detect.py
[--rows 1000000] [--robots 10] [--radius 0.5] [--exit-radius 0.8] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import csv
import os
import tempfile
import time

import numpy as np

from lctgames.events.detect import detect_conflicts
from lctgames.events.trajectories import read_trajectories

METHODS = np.array(["noise", "aggression", "repel"])
DT, SPEED, ARENA = 0.1, 0.3, 15.0


def make_poses(rows: int, robots: int, seed: int) -> dict[str, np.ndarray]:
    """Columns of the pose table, one block per (trial, tick): every robot at every tick."""
    rng = np.random.default_rng(seed)
    ticks = 1000
    trials = max(1, rows // (robots * ticks))
    shape = (trials, ticks, robots)
    heading = (
        np.cumsum(rng.normal(0, 0.3, shape), axis=1)
        + rng.uniform(0, 2 * np.pi, shape[::2])[:, None, :]
    )
    start = rng.uniform(0, ARENA, (trials, 1, robots, 2))
    step = SPEED * DT * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    free = start + np.cumsum(step, axis=1)
    pos = ARENA - np.abs(ARENA - np.mod(free, 2 * ARENA))  # reflect off the walls
    switch = rng.random(shape) < 0.01
    switch[:, 0] = True
    method = np.take_along_axis(
        rng.integers(0, 3, shape),
        np.maximum.accumulate(np.where(switch, np.arange(ticks)[:, None], 0), axis=1),
        axis=1,
    )
    tr, tk, rb = np.meshgrid(np.arange(trials), np.arange(ticks), np.arange(robots), indexing="ij")
    return {
        "trial": tr.ravel(),
        "robot": rb.ravel(),
        "t": np.round(tk.ravel() * DT, 6),
        "x": pos[..., 0].ravel(),
        "y": pos[..., 1].ravel(),
        "method": METHODS[method.ravel()],
        "positions": pos,  # (trials, ticks, robots, 2) for the reference loop
    }


def write_csv(path: str, cols: dict[str, np.ndarray]) -> None:
    names = ("trial", "robot", "t", "x", "y", "method")
    text = [
        cols[c].astype(str) if c != "x" and c != "y" else np.char.mod("%.6f", cols[c])
        for c in names
    ]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(names) + "\n")
        fh.writelines(",".join(row) + "\n" for row in zip(*text, strict=True))


def csv_pass(path: str) -> int:
    with open(path, encoding="utf-8", newline="") as fh:
        return sum(1 for _ in csv.reader(fh)) - 1


def reference_loop(pos: np.ndarray, radius: float, exit_radius: float) -> set:
    """Per trial and tick: distances, ends beyond the exit radius, then free robots within
    the radius paired closest first; a conflict open at the last tick is not logged."""
    found = set()
    trials, ticks, robots, _ = pos.shape
    iu = np.triu_indices(robots, 1)
    for trial in range(trials):
        partner = [-1] * robots
        since = [0] * robots
        for k in range(ticks):
            p = pos[trial, k]
            d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
            for a in range(robots):
                b = partner[a]
                if b > a and d[a, b] > exit_radius:
                    found.add((trial, a, b, since[a], k))
                    partner[a] = partner[b] = -1
            near = np.flatnonzero(d[iu] <= radius)
            if not near.size:
                continue
            cand = sorted(
                zip(d[iu][near].tolist(), iu[0][near].tolist(), iu[1][near].tolist(), strict=True)
            )
            for _, a, b in cand:
                if partner[a] < 0 and partner[b] < 0:
                    partner[a], partner[b] = b, a
                    since[a] = since[b] = k
    return found


def best(fn, repeat: int):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=1_000_000)
    ap.add_argument("--robots", type=int, default=10)
    ap.add_argument("--radius", type=float, default=0.5)
    ap.add_argument("--exit-radius", type=float, default=0.8)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cols = make_poses(args.rows, args.robots, args.seed)
    n = len(cols["t"])
    fd, path = tempfile.mkstemp(suffix=".csv")
    os.close(fd)
    try:
        write_csv(path, cols)
        size = os.path.getsize(path) / 1e6
        t_csv, _ = best(lambda: csv_pass(path), args.repeat)
        t_read, traj = best(lambda: read_trajectories(path, method_column="method"), args.repeat)
    finally:
        os.unlink(path)

    def detect():
        return detect_conflicts(traj, args.radius, exit_radius=args.exit_radius)

    t_det, found = best(detect, args.repeat)
    t_ref, ref = best(lambda: reference_loop(cols["positions"], args.radius, args.exit_radius), 1)
    log = found.log
    rows = zip(
        log.trial.astype(int), log.robot.astype(int), log.opponent.astype(int),
        np.round(log.start / DT).astype(int), np.round(log.resolved / DT).astype(int),
        strict=True,
    )  # fmt: skip
    mine = {(int(tr), int(r), int(o), int(s), int(e)) for tr, r, o, s, e in rows if r < o}
    trials = n // args.robots // 1000
    print(f"{n} pose rows ({size:.0f} MB CSV): {args.robots} robots x {trials} trials x 1000 ticks")
    same = "the same" if mine == ref else "DIFFERENT"
    print(f"conflicts: {found.conflicts} detected, {len(ref)} by the reference loop: {same}")
    print(f"  ({found.open_at_end} open at a trial's end, {found.steps} steps)")
    lines = [
        ("read   csv.reader pass", t_csv, ""),
        ("read   read_trajectories", t_read, f"{t_read / t_csv:.2f}x the csv pass"),
        ("detect reference loop", t_ref, ""),
        ("detect detect_conflicts", t_det, f"{t_ref / t_det:.1f}x faster than the loop"),
        ("read + detect", t_read + t_det, ""),
    ]
    for name, sec, note in lines:
        print(f"{name:28s} {sec:7.2f} s {n / sec:12,.0f} rows/s  {note}".rstrip())


if __name__ == "__main__":
    main()
