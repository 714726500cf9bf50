"""Benchmark: lctgames.nash_equilibria against QuantEcon, pygambit and lrsnash on the same games.

For each size n the same n x n games are solved in this one process, each game by every
solver before the next game (so that the machine's load affects them alike), each timed
as the best of ``--repeat`` runs in CPU time (``time.process_time``, plus the CPU time of
the child process for lrsnash: a shared, loaded machine inflates wall time unevenly), by

- lctgames ``nash_equilibria`` (complete: extreme equilibria and maximal Nash subsets;
  the column "engine" counts the engines that served the games),
- QuantEcon ``vertex_enumeration`` (qhull on both polytopes and numba; it assumes a
  nondegenerate game, so on degenerate games its count can differ),
- pygambit's ``enummixed_solve`` in floats (up to ``--gambit-max-n``: it is slow),
- lrsnash (lrslib, exact arithmetic in C) when it is on PATH: one run of the program on
  a prepared input file, as a user pays it (the child's start-up included).

Kinds: "random" (integer payoffs 0..999: nondegenerate in practice) and "degenerate"
(integer payoffs 0..3: ties everywhere).  The table gives median milliseconds per game,
the median equilibrium counts and the medians of the per-game ratios lctgames / peer
(below 1: lctgames is faster).  ``--exact`` times ``nash_equilibria(exact=True)``
against lrsnash and pygambit's rational enummixed, and checks that the three give the
same sets.  ``--scale 16,18,20`` compares with QuantEcon at large sizes (QuantEcon needs
minutes at n = 20), three games each by default.  ``--profile`` prints, per size and
kind, the Python function calls per lctgames game and where its time goes (cProfile).

Usage::

    pip install -e ".[bench,gambit]"; apt-get install lrslib
    python analysis/bench_equilibria.py                     # n = 2..16, random + degenerate
    python analysis/bench_equilibria.py --exact --sizes 2,4,6,8,10
    python analysis/bench_equilibria.py --scale 16,18,20 --games 3
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import resource
import shutil
import subprocess
import tempfile
import time
import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np

from lctgames.core.generated import fill_paragraphs, write_generated_section
from lctgames.core.io import atomic_write_text
from lctgames.equilibria import nash_equilibria
from lctgames.games import MatrixGame

LRSNASH = shutil.which("lrsnash")
README = Path(__file__).resolve().parents[1] / "README.md"
SECTION = "equilibria benchmark"
PEER_NAMES = {"quantecon": "QuantEcon", "lrsnash": "lrsnash", "gambit-float": "Gambit (float)",
              "gambit-rational": "Gambit (rational)"}  # fmt: skip


def cpu_seconds() -> float:
    """CPU time of this process and of its finished children (lrsnash runs)."""
    child = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + child.ru_utime + child.ru_stime


def best_time(fn, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = cpu_seconds()
        out = fn()
        best = min(best, cpu_seconds() - t0)
    return best, out


def profile(games, exact: bool, top: int = 12) -> str:
    """Calls per game and the functions taking the most time (cumulative) over ``games``."""
    for g in games:  # warm caches and imports first
        nash_equilibria(g, exact=exact)
    prof = cProfile.Profile()
    prof.enable()
    for g in games:
        nash_equilibria(g, exact=exact)
    prof.disable()
    out = io.StringIO()
    stats = pstats.Stats(prof, stream=out)
    head = f"  {stats.total_calls / len(games):.0f} Python calls per game (cProfile)\n"
    stats.sort_stats("tottime").print_stats(top)
    body = [ln for ln in out.getvalue().splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(body) if ln.lstrip().startswith("ncalls"))
    return head + "\n".join("  " + ln for ln in body[start:])


def make_game(kind: str, n: int, rng) -> MatrixGame:
    hi = 1000 if kind == "random" else 4
    return MatrixGame(
        rng.integers(0, hi, (n, n)).astype(float), rng.integers(0, hi, (n, n)).astype(float)
    )


def lrs_input(g: MatrixGame, folder: Path, k: int) -> Path:
    """The game in lrsnash's format (integer payoffs made positive)."""
    m, n = g.shape
    A = (g.A - g.A.min() + 1).astype(np.int64)
    B = (g.B - g.B.min() + 1).astype(np.int64)
    text = f"{m} {n}\n\n" + "\n".join(" ".join(map(str, r)) for r in A)
    text += "\n\n" + "\n".join(" ".join(map(str, r)) for r in B) + "\n"
    path = folder / f"game{k}.txt"
    path.write_text(text)
    return path


def lrs_run(path: Path) -> set:
    """lrsnash's extreme equilibria (blocks of "2 q.." and "1 p.." lines: all their pairs)."""
    out = subprocess.run([LRSNASH, str(path)], capture_output=True, text=True, check=True).stdout
    found, ps, qs = set(), [], []
    for line in out.splitlines() + [""]:
        parts = line.split()
        if parts and parts[0] in ("1", "2"):
            if parts[0] == "2" and ps:
                found |= {(p, q) for p in ps for q in qs}
                ps, qs = [], []
            vals = tuple(Fraction(v) for v in parts[1:-1])
            (ps if parts[0] == "1" else qs).append(vals)
        elif not parts and (ps or qs):
            found |= {(p, q) for p in ps for q in qs}
            ps, qs = [], []
    return found


def peers(gambit_max_n: int, rational: bool = False):
    """The installed peers: name -> (function of (game, lrs input path), max n)."""
    out = {}
    try:
        from quantecon.game_theory import NormalFormGame, Player, vertex_enumeration

        def qe(g, _path):
            game = NormalFormGame((Player(np.array(g.A)), Player(np.array(g.B.T))))
            return len(vertex_enumeration(game))

        qe(MatrixGame(np.eye(2)), None)  # compile numba before timing
        if not rational:
            out["quantecon"] = (qe, 10**9)
    except ImportError:
        print("quantecon not installed (pip install -e '.[bench]'): skipped")
    if LRSNASH:
        out["lrsnash"] = (lambda g, path: len(lrs_run(path)), 10**9)
    else:
        print("lrsnash not on PATH (apt-get install lrslib): skipped")
    try:
        import pygambit as gbt

        def gambit(g, _path):
            A, B = (
                (np.array(g.A), np.array(g.B))
                if not rational
                else (g.A.astype(int).astype(object), g.B.astype(int).astype(object))
            )
            game = gbt.Game.from_arrays(A, B)
            return len(gbt.nash.enummixed_solve(game, rational=rational).equilibria)

        out["gambit-rational" if rational else "gambit-float"] = (gambit, gambit_max_n)
    except ImportError:
        print("pygambit not installed (pip install -e '.[gambit]'): skipped")
    return out


def table(args, sizes, kinds, exact: bool) -> list[dict]:
    """Print the benchmark table and return its rows (medians per kind and size)."""
    solvers = peers(args.gambit_max_n, rational=exact)
    rows = []
    head = f"{'kind':<10} {'n':>3} {'games':>5} {'lctgames':>10} {'eq':>5}  {'engines':<26}"
    for name in solvers:
        head += f" | {name:>15} {'eq':>5} {'lct/' + name[:6]:>11}"
    print(head)
    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        for kind in kinds:
            for n in sizes:
                games = args.games if n < 14 else min(args.games, 3)
                times: dict[str, list] = {name: [] for name in ("lctgames", *solvers)}
                counts = {name: [] for name in times}
                engines: dict[str, int] = {}
                played = []
                for k in range(games):
                    g = make_game(kind, n, rng)
                    played.append(g)
                    path = lrs_input(g, Path(tmp), k)
                    t, eqs = best_time(lambda g=g: nash_equilibria(g, exact=exact), args.repeat)
                    assert eqs.complete
                    times["lctgames"].append(t)
                    counts["lctgames"].append(len(eqs))
                    engines[eqs.engine] = engines.get(eqs.engine, 0) + 1
                    if exact and LRSNASH:
                        ours = {(e.p_exact, e.q_exact) for e in eqs}
                        assert ours == lrs_run(path), (
                            f"exact set differs from lrsnash: {g.A}, {g.B}"
                        )
                    for name, (fn, max_n) in solvers.items():
                        if n > max_n:
                            continue
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore")
                            t, c = best_time(lambda g=g, fn=fn, p=path: fn(g, p), args.repeat)
                        times[name].append(t)
                        counts[name].append(c)
                if exact and "lrsnash" in solvers:  # checked set by set above
                    assert counts["lrsnash"] == counts["lctgames"], (n, counts)
                ml = float(np.median(times["lctgames"]))
                row = {"kind": kind, "n": n, "games": games, "lctgames_ms": ml * 1e3, "peers": {}}
                rows.append(row)
                eng = ",".join(f"{e}:{c}" for e, c in sorted(engines.items()))
                line = f"{kind:<10} {n:>3} {games:>5} {ml * 1e3:>8.2f}ms "
                line += f"{np.median(counts['lctgames']):>5.0f}  {eng:<26}"
                for name in solvers:
                    if not times[name]:
                        line += f" | {'-':>15} {'-':>5} {'-':>11}"
                        continue
                    mp = float(np.median(times[name]))
                    k = len(times[name])
                    ratio = float(
                        np.median(np.array(times["lctgames"][:k]) / np.array(times[name]))
                    )
                    # "*": a count that differs from lctgames' in some game (QuantEcon assumes
                    # nondegenerate games; Gambit's enummixed lists some degenerate
                    # equilibria more than once)
                    odd = "*" if counts[name] != counts["lctgames"][:k] else " "
                    line += f" | {mp * 1e3:>13.2f}ms {np.median(counts[name]):>4.0f}{odd}"
                    line += f" {ratio:>11.2f}"
                    row["peers"][name] = {
                        "ms": mp * 1e3,
                        "ratio": ratio,
                        "counts_differ": odd == "*",
                    }
                print(line, flush=True)
                if args.profile:
                    print(profile(played, exact), flush=True)
    return rows


def render_section(record: dict) -> str:
    """README's generated benchmark table, from ``--record``'s JSON: per kind and size the
    median times of lctgames and of each peer that ran, and the median per-game ratio."""
    rows = record["rows"]
    names = [p for p in PEER_NAMES if any(p in r["peers"] for r in rows)]
    lines = [
        f"Measured with `python analysis/bench_equilibria.py {record['arguments']}`: median "
        f"CPU milliseconds per game ({rows[0]['games']} games per size, each timed as the best "
        f"of {record['repeat']} runs, every solver in the one process) and the median "
        "per-game ratio lctgames / peer (above 1: lctgames is slower).",
        "",
        "| kind | n | lctgames ms | "
        + " | ".join(f"{PEER_NAMES[p]} ms | ratio" for p in names)
        + " |",
        "|---|---|---|" + "---|---|" * len(names),
    ]
    for r in rows:
        cells = [r["kind"], str(r["n"]), f"{r['lctgames_ms']:.2f}"]
        for p in names:
            q = r["peers"].get(p)
            cells += ["–", "–"] if q is None else [
                f"{q['ms']:.2f}{'*' if q['counts_differ'] else ''}", f"{q['ratio']:.2f}"
            ]  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    for kind in dict.fromkeys(r["kind"] for r in rows):
        qe = [(r["n"], r["peers"].get("quantecon")) for r in rows if r["kind"] == kind]
        # only where QuantEcon gives the same answer (a wrong count is no comparison)
        ratios = {n: q["ratio"] for n, q in qe if q is not None and not q["counts_differ"]}
        if ratios:
            slower = [n for n, q in ratios.items() if q > 1]
            faster = [n for n, q in ratios.items() if q < 1]
            lines.append(
                f"On {kind} games lctgames is slower than QuantEcon {_at(slower)} and "
                f"faster {_at(faster)}."
            )
    if any(q["counts_differ"] for r in rows for q in r["peers"].values()):
        lines.append(
            "\n\\* the peer's equilibrium count differs from lctgames' on some of these games "
            "(QuantEcon assumes a nondegenerate game; Gambit's enummixed lists some degenerate "
            "equilibria more than once), so its time is not that of the same answer."
        )
    if "lrsnash" in names:
        lines.append(
            "\nlrsnash (exact arithmetic in C) is timed as one run of the program, process "
            "start included, as a user pays it."
        )
    return fill_paragraphs("\n".join(lines)) + "\n"


def _at(ns: list[int]) -> str:
    if not ns:
        return "at none of the sizes measured"
    return "at n = " + ", ".join(map(str, sorted(set(ns))))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--games", type=int, default=10, help="games per size and kind (default 10; 3 from n = 14)"
    )
    ap.add_argument(
        "--sizes", default=",".join(map(str, range(2, 17))), help="comma-separated sizes n"
    )
    ap.add_argument("--kinds", default="random,degenerate", help="random and/or degenerate")
    ap.add_argument("--repeat", type=int, default=3, help="time each game as best of K runs")
    ap.add_argument("--gambit-max-n", type=int, default=8, help="largest n for pygambit")
    ap.add_argument(
        "--exact", action="store_true", help="exact mode against lrsnash and Gambit rational"
    )
    ap.add_argument(
        "--scale", default="", metavar="N,..", help="large sizes against QuantEcon only"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--profile", action="store_true", help="cProfile lctgames on each size's games")
    ap.add_argument(
        "--record", metavar="FILE.json", help="also write the rows as JSON (docs/results/)"
    )
    ap.add_argument(
        "--render",
        metavar="FILE.json",
        help="only render README.md's generated benchmark table from a --record file",
    )
    args = ap.parse_args(argv)
    if args.render:
        record = json.loads(Path(args.render).read_text(encoding="utf-8"))
        write_generated_section(README, SECTION, render_section(record))
        return
    if args.scale:
        args.gambit_max_n = 0
        global LRSNASH
        LRSNASH = None  # lrsnash needs hours at these sizes
        table(args, [int(s) for s in args.scale.split(",")], ["random"], exact=False)
        return
    rows = table(args, [int(s) for s in args.sizes.split(",")], args.kinds.split(","), args.exact)
    if args.record:
        shown = (
            f"--sizes {args.sizes} --kinds {args.kinds} --games {args.games} --seed {args.seed} "
            f"--gambit-max-n {args.gambit_max_n}"
        )
        record = {"arguments": shown, "repeat": args.repeat, "rows": rows}
        atomic_write_text(args.record, json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
