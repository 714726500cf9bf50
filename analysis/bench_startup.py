"""Start-up cost of the command line, in CPU seconds against ``python -c "import numpy"``.

Usage::

    python analysis/bench_startup.py [--repeat N]

Each command runs ``N`` times (default 15) as a child process of this one, interleaved with
the baseline so that load from other jobs falls on both alike; a run's CPU time is the
user + system time of the child (``os.wait4``).  The table gives the medians and the ratio
of each command's median to the baseline's.  The targets of the redesign (issue 22) are
``lctgames --help`` at most 1.5x and ``lctgames equilibria`` on a 2x2 game file at most 2.5x.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

PY = sys.executable


def cpu_seconds(cmd: list[str]) -> float:
    """User + system CPU seconds of one run of ``cmd`` (its output discarded)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"bench_startup: {' '.join(cmd)} failed")
    return usage.ru_utime + usage.ru_stime


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs per command (default 15)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        game = Path(tmp) / "hawk_dove.json"
        game.write_text(json.dumps({"A": [[-0.5, 2.0], [0.0, 1.0]], "methods": ["hawk", "dove"]}))
        commands = {
            'python -c "import numpy"': [PY, "-c", "import numpy"],
            "lctgames --help": [PY, "-m", "lctgames", "--help"],
            "lctgames equilibria (2x2)": [PY, "-m", "lctgames", "equilibria", str(game)],
            "lctgames equilibria --help": [PY, "-m", "lctgames", "equilibria", "--help"],
            "lctgames forage --help": [PY, "-m", "lctgames", "forage", "--help"],
        }
        times: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(args.repeat):
            for name, cmd in commands.items():
                times[name].append(cpu_seconds(cmd))
    base = statistics.median(times['python -c "import numpy"'])
    print(f"{'command':32s} {'median CPU s':>12s} {'ratio':>7s}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:32s} {med:12.3f} {med / base:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
