"""Benchmark: read, validate and build the game from a 10⁶-row conflict-event log.

The log has both rows of every conflict (10 robots x 100 trials by default, robots
paired at random at each round of conflicts, three methods), about 58 MB of CSV.  In one
process it times

1. the baseline: a bare standard-library ``csv.reader`` pass over the file (counting
   rows), and
2. ``read_events`` (parse + every validation, the consistency checks of both rows of a
   conflict included) + ``cell_stats`` + ``lct_games`` (the game),

interleaved, best of ``--repeat``, and prints their ratio and the memory: the process's
peak resident set (``resource.getrusage``; the file is generated in a child process so
it does not count), the peak of Python/numpy allocations during one read+build
(``tracemalloc``) and pyarrow's pool peak.

``--order natural`` (default) writes rows as a logger would, trial by trial in time
order; ``--order shuffled`` permutes them at random (the worst case for the sorts).

Usage: ``python analysis/bench_events.py [--rows 1000000] [--format csv|jsonl]
[--order natural|shuffled] [--repeat 3] [--file PATH]``.  To measure another checkout
(e.g. main before a change), run it with ``PYTHONPATH=/path/to/checkout``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np
import pyarrow as pa

import lctgames

METHODS = ("noise", "aggression", "repel")


def write_log(path: str, rows: int, robots: int, trials: int, order: str, seed: int) -> None:
    """Write the benchmark log: each round, the robots of a trial are paired at random and
    each pair has one conflict (same start, own resolution time, consistent methods)."""
    rng = np.random.default_rng(seed)
    per_robot = max(1, rows // (robots * trials))
    pairs = robots // 2
    horizon = per_robot * 10.0 + 10.0
    jsonl = path.endswith(".jsonl")
    header = "trial,robot,start,resolved,method,cost,opponent,opponent_method,horizon,group_size"
    chunks = []
    with open(path, "w", encoding="utf-8", newline="") as fh:
        if not jsonl:
            fh.write(header + "\n")
        for t in range(trials):
            perm = np.argsort(rng.random((per_robot, robots)), axis=1)
            a, b = perm[:, 0 : 2 * pairs : 2].ravel(), perm[:, 1 : 2 * pairs : 2].ravel()
            k = np.repeat(np.arange(per_robot), pairs)
            start = k * 10.0 + rng.uniform(0, 1, k.size).round(3)
            ma, mb = rng.integers(0, 3, k.size), rng.integers(0, 3, k.size)
            ea = start + rng.uniform(0.5, 3, k.size).round(3)
            eb = start + rng.uniform(0.5, 3, k.size).round(3)
            ca, cb = rng.uniform(0, 1, k.size).round(3), rng.uniform(0, 1, k.size).round(3)
            cols = [
                np.r_[a, b],
                np.r_[start, start],
                np.r_[ea, eb],
                np.r_[ma, mb],
                np.r_[ca, cb],
                np.r_[b, a],
                np.r_[mb, ma],
            ]
            srt = np.argsort(cols[1], kind="stable")  # time order within the trial
            r, s, e, m, c, o, om = (x[srt].tolist() for x in cols)
            if jsonl:
                lines = [
                    json.dumps(
                        {
                            "trial": f"t{t}",
                            "robot": f"r{r_}",
                            "start": s_,
                            "resolved": e_,
                            "method": METHODS[m_],
                            "cost": c_,
                            "opponent": f"r{o_}",
                            "opponent_method": METHODS[om_],
                            "horizon": horizon,
                            "group_size": robots,
                        }
                    )
                    + "\n"
                    for r_, s_, e_, m_, c_, o_, om_ in zip(r, s, e, m, c, o, om, strict=True)
                ]
            else:
                lines = [
                    f"t{t},r{r_},{s_:.3f},{e_:.3f},{METHODS[m_]},{c_:.3f},r{o_},"
                    f"{METHODS[om_]},{horizon:g},{robots}\n"
                    for r_, s_, e_, m_, c_, o_, om_ in zip(r, s, e, m, c, o, om, strict=True)
                ]
            if order == "shuffled":
                chunks.extend(lines)
            else:
                fh.writelines(lines)
        if order == "shuffled":
            rng.shuffle(chunks)
            fh.writelines(chunks)


def csv_pass(path: str) -> int:
    """Baseline: a bare csv.reader pass (rows counted, nothing converted)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return sum(1 for _ in csv.reader(fh))


def json_pass(path: str) -> int:
    """Baseline for JSON Lines: json.loads of every line."""
    with open(path, encoding="utf-8") as fh:
        return sum(1 for line in fh if json.loads(line) is not None)


def read_and_build(path: str):
    """read_events + cell_stats + lct_games: the game from the log."""
    from lctgames.events import read_events
    from lctgames.events.ei import cell_stats
    from lctgames.games.lct import lct_games

    log = read_events(path)
    return len(log), lct_games(cell_stats(log))


STRING_COLUMNS = ("trial", "robot", "method", "opponent", "opponent_method")
FLOAT_COLUMNS = ("start", "resolved", "cost", "horizon", "group_size")


def compare_readers(path: str, repeat: int) -> None:
    """Time the columnar readers that could back ``read_events`` on this CSV (parse into
    columns only, no validation), against the csv.reader pass: the measurement behind the
    choice of pyarrow (see the lctgames.events.readers docstring)."""
    import pyarrow.compute as pc
    import pyarrow.csv as pcsv

    types = {c: pa.string() for c in STRING_COLUMNS} | {c: pa.float64() for c in FLOAT_COLUMNS}

    def arrow_table():
        return pcsv.read_csv(path, convert_options=pcsv.ConvertOptions(column_types=types))

    def arrow_dictionary():
        dict_types = {c: pa.dictionary(pa.int32(), pa.string()) for c in STRING_COLUMNS}
        options = pcsv.ConvertOptions(column_types={**types, **dict_types})
        return pcsv.read_csv(path, convert_options=options)

    def arrow_stream():  # what lctgames.events.readers does: 1 MB blocks, codes per block
        reader = pcsv.open_csv(
            path,
            read_options=pcsv.ReadOptions(block_size=1 << 20),
            convert_options=pcsv.ConvertOptions(column_types=types),
        )
        return [[pc.dictionary_encode(b.column(c)) for c in STRING_COLUMNS] for b in reader]

    dtype = [
        ("trial", "U8"), ("robot", "U4"), ("start", "f8"), ("resolved", "f8"),
        ("method", "U10"), ("cost", "f8"), ("opponent", "U4"), ("opponent_method", "U10"),
        ("horizon", "f8"), ("group_size", "f8"),
    ]  # fmt: skip
    candidates = [
        ("csv.reader pass (baseline)", lambda: csv_pass(path)),
        ("pyarrow.csv.read_csv, string columns", arrow_table),
        ("pyarrow.csv.read_csv, dictionary columns", arrow_dictionary),
        ("pyarrow.csv.open_csv, 1 MB blocks + codes", arrow_stream),
        ("numpy.loadtxt, structured dtype", lambda: np.loadtxt(path, dtype, delimiter=",",
                                                               skiprows=1)),  # fmt: skip
        ("numpy.genfromtxt, structured dtype",
         lambda: np.genfromtxt(path, dtype, delimiter=",", skip_header=1)),
    ]  # fmt: skip
    try:
        import pandas as pd

        candidates[4:4] = [
            ("pandas.read_csv, C engine", lambda: pd.read_csv(path)),
            ("pandas.read_csv, pyarrow engine", lambda: pd.read_csv(path, engine="pyarrow")),
        ]
    except ImportError:
        print("(pandas is not installed: skipped)")
    for name, fn in candidates:
        best = np.inf
        for _ in range(1 if "genfromtxt" in name else repeat):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        print(f"{name:<46}{best:8.3f} s")


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", type=float, default=1e6)
    ap.add_argument("--robots", type=int, default=10)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--format", choices=("csv", "jsonl"), default="csv")
    ap.add_argument("--order", choices=("natural", "shuffled"), default="natural")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--file", help="use (or, with --write-only, write) this log file")
    ap.add_argument("--write-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument(
        "--readers", action="store_true", help="also time pyarrow, pandas and numpy readers"
    )
    args = ap.parse_args(argv)
    if args.write_only:
        write_log(args.file, int(args.rows), args.robots, args.trials, args.order, args.seed)
        return 0
    tmp = None
    path = args.file
    if path is None:
        tmp = tempfile.TemporaryDirectory()
        path = os.path.join(tmp.name, f"events.{args.format}")
        t0 = time.perf_counter()
        cmd = [sys.executable, __file__, "--write-only", "--file", path]
        cmd += ["--rows", str(args.rows), "--robots", str(args.robots)]
        cmd += ["--trials", str(args.trials), "--order", args.order, "--seed", str(args.seed)]
        subprocess.run(cmd, check=True)
        print(f"generated {path} in {time.perf_counter() - t0:.1f} s (child process)")
    size = os.path.getsize(path) / 1e6
    baseline = json_pass if path.endswith(".jsonl") else csv_pass
    # warm up imports (scipy, pyarrow.compute) outside the timings
    read_and_build_small(path)
    rss_before = _rss_mb()
    t_base, t_ours = np.inf, np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        n_rows = baseline(path) - (0 if path.endswith(".jsonl") else 1)
        t_base = min(t_base, time.perf_counter() - t0)
        t0 = time.perf_counter()
        n_log, games = read_and_build(path)
        t_ours = min(t_ours, time.perf_counter() - t0)
        del games
    rss_after = _rss_mb()
    tracemalloc.start()
    read_and_build(path)
    _, traced = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    pool = pa.default_memory_pool().max_memory() / 1e6
    print(f"lctgames from {os.path.dirname(lctgames.__file__)}")
    fmt = "jsonl" if path.endswith(".jsonl") else "csv"
    how = f", {args.order} order" if args.file is None else ""
    print(f"log: {n_rows} rows ({n_log} events), {size:.1f} MB, {fmt}{how}")
    name = "json.loads per line" if path.endswith(".jsonl") else "csv.reader pass"
    print(f"{'baseline: ' + name:<42}{t_base:8.3f} s")
    print(f"{'read + validate + build the game':<42}{t_ours:8.3f} s")
    print(f"{'ratio (lower is better; target <= 2)':<42}{t_ours / t_base:8.2f}")
    print(f"{'peak RSS of the process':<42}{rss_after:8.0f} MB (before the runs {rss_before:.0f})")
    print(f"{'peak traced Python/numpy allocations':<42}{traced / 1e6:8.0f} MB")
    print(f"{'peak of the pyarrow memory pool':<42}{pool:8.0f} MB")
    if args.readers and not path.endswith(".jsonl"):
        print("\ncolumnar readers on the same file (parse only, best of --repeat):")
        compare_readers(path, args.repeat)
    if tmp is not None:
        tmp.cleanup()
    return 0


def read_and_build_small(path: str) -> None:
    """Import and warm up the readers on the first rows of the file."""
    with open(path, encoding="utf-8") as fh:
        head = [next(fh) for _ in range(2000)]
    with tempfile.TemporaryDirectory() as d:
        small = os.path.join(d, os.path.basename(path))
        with open(small, "w", encoding="utf-8") as fh:
            fh.writelines(head)
        try:
            read_and_build(small)
        except ValueError:  # the head may miss a joint cell: only imports matter here
            pass


if __name__ == "__main__":
    sys.exit(main())
