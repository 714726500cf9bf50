"""A hostile run of the command line: every command fed bad values, missing, unreadable and
odd files, paths too long for the OS or with a non-UTF-8 byte, a deleted working
directory, an ASCII locale, Dask addresses it cannot use and signals at random times.

Each invocation is a fresh ``lctgames`` process (the console script next to this Python,
with ``--code`` first on ``PYTHONPATH``) in its own folder holding copies of the inputs,
and is classified as

- **refusal**: a clean refusal: exit 1 or 2, nothing on stdout, exactly one line on
  stderr starting with ``lctgames`` (naming the option or file where the case says so),
  no file created, changed or left behind;
- **correct**: a valid input that gave a correct result: exit 0 and the case's check of
  its output (a JSON document that parses, the file written and readable, ...); for a
  signal, exit 130 (SIGINT) or 143 (SIGTERM) with at most one line on stderr, no planned
  output and no temporary file left, or a run that finished before the signal came;
- **died**: the process died of the signal itself (its default action, status -N, or
  Python's own KeyboardInterrupt traceback in no function of lctgames) and wrote
  nothing: no file is left, but it is not the tidy one-line exit either. A tree whose
  handlers work shows this only while Python itself starts (site, the standard streams,
  the imports before the handlers), which no Python program can avoid; counted apart;
- **defect**: anything else (a traceback, several lines, a wrong status, a hang past the
  timeout, a file left behind, a valid input refused), with the reason.

It prints the counts per family and overall, and every defect with its first stderr line.
Run it on another tree for a before/after comparison::

    python analysis/hostile_cli.py --code /work/main     # before
    python analysis/hostile_cli.py                       # this tree

Options: ``--jobs N`` (parallel processes, default 2), ``--seed S`` (signal times),
``--only FAMILY`` (repeatable), ``--list`` (the cases, without running them), ``--json
FILE`` (every result).  Old spellings of renamed options are used where both trees take
them; the family ``spelling`` uses the new ones (refused by a tree without them).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import re
import resource
import shutil
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter, defaultdict
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LONG_NAME = "n" * 300  # one path component beyond NAME_MAX (255)
LONG_PATH = "/".join(["d" * 200] * 25)  # beyond PATH_MAX (4096)
BAD_BYTE = "\udcff"  # the byte 0xff in a file name (surrogate-escaped, as argv holds it)
ASCII = {"LANG": "C", "LC_ALL": "C", "PYTHONUTF8": "0", "PYTHONCOERCECLOCALE": "0"}


@dataclass
class Case:
    """One invocation: ``argv`` after ``lctgames``, what it must give, and how to run it."""

    family: str
    argv: list[str]
    expect: str  # "refuse", "ok", "either" (refusal or correct result) or "signal"
    fragment: str | None = None  # the refusal line must hold it (an option or a file)
    check: Callable[[Path, str], str | None] | None = None  # (folder, stdout) -> defect
    env: dict[str, str] = field(default_factory=dict)
    signal: tuple[int, float] | None = None  # (signal, seconds after the start)
    allowed: tuple[str, ...] = ()  # files a signalled run may leave (resumable outputs)
    setup: Callable[[Path], None] | None = None
    gone_cwd: bool = False  # run in a working directory deleted before the start
    memory: int | None = None  # RLIMIT_AS in bytes
    timeout: float = 120.0


@dataclass
class Result:
    case: Case
    outcome: str  # "refusal", "correct", "died" or "defect"
    reason: str
    code: int | None
    stderr: str
    seconds: float


# -- inputs -------------------------------------------------------------------------------

FIXTURE_CODE = r"""
import json, sys
from pathlib import Path
from lctgames.events import write_events
from lctgames.events.synth import synthesize
from lctgames.games import save_game
from lctgames.games.examples import hawk_dove
d = Path(sys.argv[1])
write_events(synthesize(robots=6, trials=3, horizon=600, seed=4), d / "log.csv")
write_events(synthesize(robots=6, trials=3, horizon=600, seed=4), d / "log.jsonl")
save_game(hawk_dove(), d / "hd.json")
"""


def make_fixtures(folder: Path, env: dict[str, str], lctgames: list[str]) -> None:
    """The inputs every case gets a copy of (made by the code under test)."""
    folder.mkdir(parents=True)
    subprocess.run([sys.executable, "-c", FIXTURE_CODE, str(folder)], env=env, check=True)
    text = (folder / "log.csv").read_text(encoding="utf-8")
    methods = sorted({line.split(",")[4] for line in text.splitlines()[1:]})
    uni = text
    for m, new in zip(methods, ("ρ-fast", "évite", "→ø"), strict=False):
        uni = uni.replace(m, new)
    (folder / "uni.csv").write_text(uni, encoding="utf-8")
    head, *rows = text.splitlines()
    cells = rows[0].split(",")
    cells[4] = "x" * 200_000  # beyond the csv module's field limit of 131 072
    (folder / "field.csv").write_text("\n".join([head, ",".join(cells), *rows[1:]]) + "\n")
    games = {
        "uni.json": {"methods": ["ρ-fast", "évite", "→ø"], "A": [[0, 3, 1], [1, 2, 0], [2, 0, 1]]},
        "rps.json": {"methods": ["r", "p", "s"], "A": [[0, -1, 1], [1, 0, -1], [-1, 1, 0]]},
        "asym.json": {"methods": ["a", "b"], "A": [[1, 0], [0, 1]], "B": [[0, 1], [1, 0]]},
    }
    for name, game in games.items():
        (folder / name).write_text(json.dumps(game, ensure_ascii=False), encoding="utf-8")
    (folder / "bigint.json").write_text(
        '{"methods": ["a", "b"], "A": [[1, 1' + "0" * 400 + "], [0, 1]]}"
    )
    (folder / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    model = {"methods": ["a", "b"], "active": [[1, 1], [0.5, 0.5]], "passive": [[3, 3], [3.5, 2]],
             "cost": [[0, 0], [0, 0]], "horizon": 8}  # fmt: skip
    (folder / "model.json").write_text(json.dumps(model))
    (folder / "sweep.toml").write_text(
        'task = "synth-game"\nout = "s.jsonl"\n[fixed]\ntrials = 1\n'
    )
    (folder / "bigseed.toml").write_text(
        'task = "synth-game"\nout = "b.jsonl"\nseed = ' + "9" * 30 + "\n[fixed]\ntrials = 1\n"
    )
    (folder / "q.json").write_text(
        json.dumps({"methods": ["noise", "repel"], "q": [[0.0, 0.0]] * 3})
    )
    (folder / "dens.csv").write_text(
        "size,value\n" + "".join(f"{n},{2 * n + r}\n" for n in range(1, 7) for r in (0.1, 0.3))
    )
    (folder / "dens_huge.csv").write_text(
        "size,value\n" + "".join(f"{n},{r * 1e300 * n}\n" for n in range(1, 7) for r in (1, 1.5))
    )
    poses = ["trial,robot,t,x,y,method"]
    for k in range(21):
        t = k * 0.5
        poses += [f"1,a,{t},{t * 0.8},0,noise", f"1,b,{t},4,0.1,repel"]  # a passes b
    (folder / "poses.csv").write_text("\n".join(poses) + "\n")
    (folder / "pmap.txt").write_text("#########\n#H....o.#\n#.##.##.#\n#...._..H\n#########\n")
    (folder / "maze.txt").write_text("#######\n#G...G#\n#.###.#\n#.....#\n#######\n")
    subprocess.run([*lctgames, "sweep", "sweep.toml", "--workers", "0"], cwd=folder, env=env,
                   check=True, capture_output=True)  # fmt: skip


# -- checks of a correct result -------------------------------------------------------------


def json_out(folder: Path, out: str) -> str | None:
    try:
        json.loads(out)
    except ValueError:
        return "stdout is not one JSON document"
    return None


def wrote(*names: str) -> Callable[[Path, str], str | None]:
    def check(folder: Path, out: str) -> str | None:
        for n in names:
            p = folder / n
            if not p.is_file() or p.stat().st_size == 0:
                return f"{n} was not written"
        return None

    return check


def filled(name: str) -> Callable[[Path, str], str | None]:
    def check(folder: Path, out: str) -> str | None:
        p = folder / name
        return None if p.is_dir() and any(p.iterdir()) else f"{name}/ holds no figure"

    return check


def printed(*texts: str) -> Callable[[Path, str], str | None]:
    def check(folder: Path, out: str) -> str | None:
        missing = [t for t in texts if t not in out]
        return f"stdout lacks {missing[0]!r}" if missing else None

    return check


# -- the cases ------------------------------------------------------------------------------

#: A small valid run of each command (old spellings: both trees take them).
RUNS: dict[str, list[str]] = {
    "build": ["build", "log.csv", "--out", "g.json"],
    "equilibria": ["equilibria", "hd.json"],
    "export": ["export", "hd.json", "--nfg", "x.nfg"],
    "tree": ["tree", "model.json"],
    "check": ["check", "hd.json", "--agents", "40", "--rounds", "60", "--replicates", "1",
              "--no-predict"],
    "map": ["map", "hd.json", "--vary", "rho=0.1,0.2", "--agents", "30", "--rounds", "50",
            "--replicates", "1", "--workers", "0"],
    "demo": ["demo", "--data", "synthetic", "--robots", "6", "--trials", "3", "--minutes", "10"],
    "forage": ["forage", "--agents", "3", "--minutes", "0.3", "--trials", "1"],
    "maze": ["maze", "--agents", "3", "--steps", "40", "--trials", "1"],
    "paths": ["paths", "--runs", "3"],
    "patrol": ["patrol", "--map", "pmap.txt", "--agents", "2", "--episodes", "1", "--trials", "1"],
    "multiforage": ["multiforage", "--agents", "2", "--trials", "1", "--train", "0",
                    "--evaluate", "1", "--minutes", "0.2"],
    "sweep": ["sweep", "sweep.toml", "--workers", "0", "--out", "r.jsonl"],
    "summarize": ["sweep", "summarize", "s.jsonl"],
    "fit-density": ["fit-density", "dens.csv", "--bootstrap", "20"],
    "detect": ["detect", "poses.csv", "--radius", "1", "--out", "e.csv"],
    "landscape": ["landscape", "paths", "--step", "0.5", "--trials", "2", "--runs", "3",
                  "--bootstrap", "0"],
    "figures": ["figures", "--quick", "--only", "population", "--out", "figs"],
}  # fmt: skip

#: Bad values of options: (run, option, values); each must be refused naming the option.
BAD_VALUES = [
    ("build", "--weight", ["-1", "nan", "abc", "1e400"]),
    ("build", "--horizon", ["0", "-inf", "x"]),
    ("build", "--gain", ["linear:0", "power:x", "bogus"]),
    ("equilibria", "--tol", ["0", "1", "nan", "-1e-9"]),
    ("equilibria", "--max-seconds", ["0", "-1", "inf"]),
    ("equilibria", "--max-vertices", ["0", "1.5", "1e400"]),
    ("tree", "--horizon", ["-1", "nan"]),
    ("tree", "--max-nodes", ["0", "1.5"]),
    ("tree", "--schedule", ["0", "x"]),
    ("check", "--agents", ["1", "1e400", "x"]),
    ("check", "--rounds", ["0", "-5"]),
    ("check", "--rho", ["0", "1.5", "-.5", "nan"]),
    ("check", "--beta", ["-0.1", "2"]),
    ("check", "--tol", ["0", "1", "-0.5"]),
    ("check", "--init-mix", ["-0.5,1.5", "a,b", ""]),
    ("check", "--seed", ["-1", "1.5", "-99999999999999999999"]),
    ("map", "--vary", ["rho", "bogus=1,2", "rho=1:0:x"]),
    ("map", "--rounds", ["0", "many"]),
    ("demo", "--robots", ["1", "x"]),
    ("demo", "--minutes", ["0", "-inf"]),
    ("demo", "--weight", ["-1"]),
    ("forage", "--agents", ["0", "1e9"]),
    ("forage", "--minutes", ["0", "nan"]),
    ("forage", "--arena", ["-1,2", "1", "a,b"]),
    ("forage", "--selector", ["bogus", ""]),
    ("forage", "--fuel-limit", ["0", "-1"]),
    ("maze", "--agents", ["0", "100"]),
    ("maze", "--beta", ["-0.1", "x"]),
    ("maze", "--map", ["nowhere"]),
    ("paths", "--lengths", ["-1,5", "-1", "5", "a,b", "1,2,3,4,5,6,7"]),
    ("paths", "--agents", ["1", "0"]),
    ("patrol", "--gamma", ["2", "-0.5"]),
    ("patrol", "--epsilon", ["2"]),
    ("patrol", "--episodes", ["0"]),
    ("multiforage", "--agents", ["0", "8-1", "-1"]),
    ("multiforage", "--reward", ["bogus", ""]),
    ("multiforage", "--threshold", ["2"]),
    ("sweep", "--workers", ["-1", "x"]),
    ("fit-density", "--level", ["0", "1", "-0.5"]),
    ("fit-density", "--bootstrap", ["-1", "1e400"]),
    ("detect", "--radius", ["0", "-1", "nan"]),
    ("landscape", "--step", ["0", "0.3", "-0.5"]),
    ("landscape", "--trials", ["0"]),
]


def replace_option(argv: list[str], option: str, value: str) -> list[str]:
    """``argv`` with ``option`` set to ``value`` (replaced where it is, else appended)."""
    out = list(argv)
    if option in out:
        out[out.index(option) + 1] = value
        return out
    return [*out, option, value]


def bad_value_cases() -> list[Case]:
    cases = []
    for run, option, values in BAD_VALUES:
        for v in values:
            argv = replace_option(RUNS[run], option, v)
            cases.append(Case("bad-value", argv, "refuse", option))
    return cases


#: Commands reading a file: (run, the argument to replace).  A positional is named by its
#: current value in the run.
INPUTS = [
    ("build", "log.csv"), ("equilibria", "hd.json"), ("export", "hd.json"), ("tree", "model.json"),
    ("check", "hd.json"), ("map", "hd.json"), ("fit-density", "dens.csv"), ("sweep", "sweep.toml"),
    ("summarize", "s.jsonl"), ("detect", "poses.csv"), ("patrol", "pmap.txt"),
]  # fmt: skip


def _mkdir(name: str) -> Callable[[Path], None]:
    return lambda folder: (folder / name).mkdir()


def _fifo(name: str) -> Callable[[Path], None]:
    return lambda folder: os.mkfifo(folder / name)


def _loop(name: str) -> Callable[[Path], None]:
    return lambda folder: os.symlink(name, folder / name)


def _copy(src: str, dst: str) -> Callable[[Path], None]:
    return lambda folder: shutil.copyfile(folder / src, folder / dst)


def _write(name: str, data: bytes) -> Callable[[Path], None]:
    return lambda folder: (folder / name).write_bytes(data)


def input_cases() -> list[Case]:
    cases = []
    for run, arg in INPUTS:
        argv = RUNS[run]
        i = argv.index(arg)
        suffix = Path(arg).suffix

        def at(value: str, argv: list[str] = argv, i: int = i) -> list[str]:
            return [*argv[:i], value, *argv[i + 1 :]]

        odd = [
            ("missing" + suffix, None, "refuse"),
            ("folder" + suffix, _mkdir("folder" + suffix), "refuse"),
            ("empty" + suffix, _write("empty" + suffix, b""), "refuse"),
            ("junk" + suffix, _write("junk" + suffix, bytes(range(256)) * 4), "refuse"),
            (arg + ".txt", _copy(arg, arg + ".txt"), "either"),
            (LONG_NAME + suffix, None, "refuse"),
            (LONG_PATH + suffix, None, "refuse"),
            (BAD_BYTE + "missing" + suffix, None, "refuse"),
            (BAD_BYTE + arg, _copy(arg, os.fsdecode(os.fsencode(BAD_BYTE + arg))), "ok"),
            ("fifo" + suffix, _fifo("fifo" + suffix), "refuse"),
            ("/dev/null", None, "refuse"),
            ("loop" + suffix, _loop("loop" + suffix), "refuse"),
        ]
        for value, setup, expect in odd:
            frag = None if value in (LONG_PATH + suffix,) or expect != "refuse" else value[:40]
            if value.startswith(BAD_BYTE):
                frag = None
            cases.append(Case("input", at(value), expect, frag, setup=setup, timeout=60))
        cases.append(Case("input", argv, "refuse", "working directory", gone_cwd=True))
    # payloads in valid-looking files
    for run, arg, name in [
        ("equilibria", "hd.json", "deep.json"), ("check", "hd.json", "deep.json"),
        ("export", "hd.json", "deep.json"), ("tree", "model.json", "deep.json"),
        ("equilibria", "hd.json", "bigint.json"), ("check", "hd.json", "bigint.json"),
        ("build", "log.csv", "field.csv"), ("equilibria", "hd.json", "field.csv"),
        ("check", "hd.json", "field.csv"), ("check", "hd.json", "asym.json"),
    ]:  # fmt: skip
        argv = RUNS[run]
        i = argv.index(arg)
        cases.append(Case("payload", [*argv[:i], name, *argv[i + 1 :]], "refuse", name))
    # values near the float limit: a fit or one line, never a page of RuntimeWarnings
    cases.append(Case("payload", ["fit-density", "dens_huge.csv", "--bootstrap", "20"], "either"))
    # a 30-digit base seed: valid (run seeds derive from it), or refused in one line
    argv = replace_option(RUNS["sweep"], "--out", "b.jsonl")
    cases.append(Case("payload", [argv[0], "bigseed.toml", *argv[2:]], "either"))
    return cases


#: Commands writing a file: (run, option or None for a run that has it already, value).
OUTPUTS = [
    ("build", "--out"), ("export", "--nfg"), ("tree", "--efg"), ("check", "--out"),
    ("check", "--plot"), ("demo", "--out"), ("forage", "--out"), ("maze", "--out"),
    ("paths", "--out"), ("patrol", "--out"), ("multiforage", "--out"), ("sweep", "--out"),
    ("map", "--out"), ("fit-density", "--plot"), ("detect", "--out"), ("landscape", "--out"),
    ("figures", "--out"), ("forage", "--q-out"),
]  # fmt: skip

_SUFFIX = {"--efg": ".efg", "--nfg": ".nfg", "--plot": ".png", "--q-out": ".json"}
_OUT_SUFFIX = {"check": ".csv", "sweep": ".jsonl", "map": ".jsonl", "landscape": ".jsonl",
               "figures": "", "build": ".json"}  # fmt: skip
_INPUT_OF = {"build": "log.csv", "export": "hd.json", "check": "hd.json", "map": "hd.json",
             "sweep": "sweep.toml", "detect": "poses.csv", "tree": "model.json"}  # fmt: skip


def output_cases() -> list[Case]:
    cases = []
    for run, option in OUTPUTS:
        suffix = _SUFFIX.get(option, _OUT_SUFFIX.get(run, ".csv"))
        odd = [
            (LONG_NAME + suffix, "refuse", None),
            (LONG_PATH + suffix, "refuse", None),
            # a missing folder: refused, but made by figures (its --out is a folder)
            ("nowhere/x" + suffix, "ok" if run == "figures" else "refuse", None),
            ("adir" + suffix, "refuse", _mkdir("adir" + suffix)),
            (BAD_BYTE + "out" + suffix, "ok", None),
        ]
        if run in _INPUT_OF and suffix == Path(_INPUT_OF[run]).suffix:
            odd.append((_INPUT_OF[run], "refuse", None))
        if run == "figures":
            odd = [o for o in odd if o[0] != "adir"]
        for value, expect, setup in odd:
            argv = replace_option(RUNS[run], option, value)
            if run == "forage" and option == "--q-out":
                argv = [*argv, "--methods", "noise,repel"]
            check = wrote(os.fsdecode(os.fsencode(value))) if expect == "ok" else None
            if run == "figures" and expect == "ok":
                check = filled(os.fsdecode(os.fsencode(value)))
            frag = option if expect == "refuse" else None
            cases.append(Case("output", argv, expect, frag, check=check, setup=setup))
    return cases


HELP_COMMANDS = ["demo", "detect", "build", "equilibria", "tree", "export", "check", "landscape",
                 "map", "forage", "maze", "paths", "patrol", "multiforage", "sweep",
                 "fit-density", "figures"]  # fmt: skip


def locale_cases() -> list[Case]:
    cases = [Case("locale", [c, "--help"], "ok", env=ASCII) for c in HELP_COMMANDS]
    cases += [
        Case("locale", ["landscape", "patrol", "--help"], "ok", env=ASCII),
        Case("locale", ["--help"], "ok", env=ASCII),
        Case("locale", RUNS["demo"], "ok", env=ASCII, check=printed("evolutionarily stable")),
        Case("locale", ["demo", "--data", "synthetic", "--robots", "6", "--trials", "3",
                        "--minutes", "10"], "ok", env={"PYTHONIOENCODING": "latin-1"}),
        Case("locale", ["equilibria", "uni.json"], "ok", env=ASCII),
        Case("locale", ["equilibria", "uni.json", "--json"], "ok", env=ASCII, check=json_out),
        Case("locale", ["check", "uni.json", "--agents", "30", "--rounds", "40"], "ok", env=ASCII),
        Case("locale", ["build", "uni.csv", "--out", "u.json"], "ok", env=ASCII,
             check=wrote("u.json")),
        Case("locale", ["export", "uni.json", "--nfg", "u.nfg"], "ok", env=ASCII,
             check=wrote("u.nfg")),
        Case("locale", ["tree", "uni.csv"], "ok", env=ASCII),
        Case("locale", ["maze", "--agents", "3", "--steps", "30", "--trials", "1", "--show"], "ok",
             env=ASCII),
        Case("locale", ["patrol", "--map", "pmap.txt", "--agents", "2", "--episodes", "1",
                        "--trials", "1", "--show"], "ok", env=ASCII),
        Case("locale", ["build", "uni.csv", "--out", BAD_BYTE + ".json"], "ok", env=ASCII),
        Case("locale", ["equilibria", "missing" + BAD_BYTE + ".json"], "refuse", env=ASCII),
        Case("locale", ["equilibria", "uni.json", "--tol", "ρ"], "refuse", "--tol", env=ASCII),
    ]  # fmt: skip
    return cases


#: Runs long enough to be interrupted, and the files they may leave (resumable records).
SIGNALLED = [
    (["forage", "--agents", "6", "--minutes", "3", "--trials", "2", "--out", "f.csv",
      "--q-out", "q2.json"], ()),
    (["build", "log.csv", "--out", "g.json"], ()),
    (["demo", "--data", "synthetic", "--out", "d.csv"], ()),
    (["check", "hd.json", "--agents", "200", "--rounds", "3000", "--out", "t.csv"], ()),
    (["patrol", "--agents", "3", "--episodes", "3", "--trials", "2", "--out", "p.csv"], ()),
    (["sweep", "sweep.toml", "--workers", "0", "--out", "r.jsonl"],
     ("r.jsonl", "r.jsonl.manifest.json")),
    (["figures", "--quick", "--only", "population", "--out", "figs"], ()),
    (["equilibria", "rps.json", "--json"], ()),
]  # fmt: skip


def signal_cases(rng: random.Random) -> list[Case]:
    cases = []
    for argv, allowed in SIGNALLED:
        for sig in (signal.SIGINT, signal.SIGTERM):
            for delay in (0.05, 0.25, rng.uniform(0.3, 1.5), rng.uniform(1.5, 5)):
                cases.append(Case("signal", argv, "signal", signal=(sig, delay), allowed=allowed))
    return cases


SCHEDULERS = ["", "1.2.3.4", "inproc://", "tls://127.0.0.1:1", "ucx://127.0.0.1:1",
              "http://127.0.0.1:1", "tcp://127.0.0.1:1", "tcp://", "127.0.0.1:port",
              "a b:1"]  # fmt: skip


#: Addresses of local servers that accept a connection and then say nothing, or speak
#: another protocol (set by :func:`start_servers`): a command must refuse them in time.
SERVERS: list[str] = []


def start_servers() -> None:
    """A silent TCP server and one that greets like SSH, on threads of this process."""

    def serve(sock: socket.socket, greeting: bytes) -> None:
        held = []
        while True:
            conn, _ = sock.accept()
            if greeting:
                conn.sendall(greeting)
            held.append(conn)  # never answer, never close

    for greeting in (b"", b"SSH-2.0-OpenSSH_9.6\r\n"):
        sock = socket.socket()
        sock.bind(("127.0.0.1", 0))
        sock.listen(64)
        threading.Thread(target=serve, args=(sock, greeting), daemon=True).start()
        SERVERS.append(f"tcp://127.0.0.1:{sock.getsockname()[1]}")


def scheduler_cases() -> list[Case]:
    cases = []
    for run in ("sweep", "map", "landscape"):
        argv = [a for a in RUNS[run] if a not in ("--workers", "0")]
        for address in [*(SCHEDULERS if run != "landscape" else SCHEDULERS[:6]), *SERVERS]:
            cases.append(Case("scheduler", [*argv, "--scheduler", address], "refuse", timeout=60))
    return cases


def environment_cases() -> list[Case]:
    big = ["check", "hd.json", "--agents", "3e7", "--rounds", "100", "--replicates", "2",
           "--no-predict"]  # fmt: skip
    return [
        Case("environment", RUNS["check"], "refuse", "LCTGAMES_MAX_MEMORY",
             env={"LCTGAMES_MAX_MEMORY": "lots"}),
        Case("environment", RUNS["check"], "refuse", "LCTGAMES_MAX_HOURS",
             env={"LCTGAMES_MAX_HOURS": "-1"}),
        Case("environment", big, "either", env={"LCTGAMES_MAX_MEMORY": "inf"},
             memory=3 * 2**30),
        Case("environment", RUNS["demo"], "either", gone_cwd=True),
        Case("environment", ["equilibria", "/dev/stdin"], "refuse"),
        Case("environment", ["equilibria", "hd.json", "--json"], "ok", env={"COLUMNS": "5"},
             check=json_out),
    ]  # fmt: skip


def valid_cases() -> list[Case]:
    checks = {
        "build": wrote("g.json"), "export": wrote("x.nfg"), "sweep": wrote("r.jsonl"),
        "detect": wrote("e.csv"), "demo": printed("evolutionarily stable"),
        "equilibria": printed("equilibri"),
    }  # fmt: skip
    cases = [Case("valid", argv, "ok", check=checks.get(run)) for run, argv in RUNS.items()]
    cases += [
        Case("valid", ["equilibria", "hd.json", "--json"], "ok", check=json_out),
        Case("valid", ["check", "hd.json", "--agents", "40", "--rounds", "60", "--json",
                       "--no-predict"], "ok", check=json_out),
        Case("valid", ["paths", "--lengths", "10,11", "--runs", "3", "--json"], "ok",
             check=json_out),
        Case("valid", ["forage", "--agents", "3", "--minutes", "0.3", "--trials", "1", "--json"],
             "ok", check=json_out),
        Case("valid", ["export", "x.nfg", "--json", "y.json"], "ok", setup=_nfg,
             check=wrote("y.json")),
        Case("valid", ["forage", "--q-init", "q.json", "--methods", "noise,repel", "--agents", "3",
                       "--minutes", "0.3", "--trials", "1"], "ok"),
        Case("valid", ["maze", "--map", "maze.txt", "--agents", "2", "--steps", "30",
                       "--trials", "1"], "ok"),
    ]  # fmt: skip
    return cases


def _nfg(folder: Path) -> None:
    (folder / "x.nfg").write_text(
        'NFG 1 R "hd" { "1" "2" } { { "h" "d" } { "h" "d" } }\n""\n'
        '{ { "" -1, -1 } { "" 2, 0 } { "" 0, 2 } { "" 1, 1 } }\n1 2 3 4\n'
    )


def spelling_cases() -> list[Case]:
    """The one spelling of each option (refused by a tree that has the old ones only)."""
    return [
        Case("spelling", ["demo", "--data", "synthetic", "--agents", "6", "--trials", "3",
                          "--minutes", "10", "-o", "d.csv"], "ok", check=wrote("d.csv")),
        Case("spelling", ["export", "hd.json", "--out", "x.nfg", "-o", "x.json"], "ok",
             check=wrote("x.nfg", "x.json")),
        Case("spelling", ["export", "hd.json", "--json"], "ok", check=json_out),
        Case("spelling", ["equilibria", "hd.json", "--payoff-tol", "1e-8"], "ok"),
        Case("spelling", [*RUNS["check"], "--tv-tol", "0.05", "-o", "t.csv"], "ok",
             check=wrote("t.csv")),
        Case("spelling", [*RUNS["map"], "--tv-tol", "0.05"], "ok"),
        Case("spelling", [*RUNS["forage"], "--beta", "0.1", "--rho", "0.5", "--gamma", "0.9",
                          "--weight", "0.5"], "ok"),
        Case("spelling", [*RUNS["patrol"], "--move-gamma", "0.2", "--move-epsilon", "0.1",
                          "--gamma", "0.9"], "ok"),
        Case("spelling", [*RUNS["landscape"], "--learner", "ei", "--beta", "0.1", "--rho",
                          "0.5"], "ok"),
        Case("spelling", ["tree", "model.json", "-o", "t.efg"], "ok", check=wrote("t.efg")),
        Case("spelling", [*RUNS["landscape"], "-j", "0"], "ok"),
        Case("spelling", ["paths", "--lengths", "-1,5"], "refuse", "--lengths"),
    ]  # fmt: skip


FAMILIES: dict[str, Callable[[random.Random], list[Case]]] = {
    "bad-value": lambda rng: bad_value_cases(),
    "input": lambda rng: input_cases(),
    "output": lambda rng: output_cases(),
    "locale": lambda rng: locale_cases(),
    "signal": signal_cases,
    "scheduler": lambda rng: scheduler_cases(),
    "environment": lambda rng: environment_cases(),
    "valid": lambda rng: valid_cases(),
    "spelling": lambda rng: spelling_cases(),
}


# -- running and judging ----------------------------------------------------------------------


def snapshot(folder: Path) -> dict[str, str]:
    """Every regular file under ``folder`` (names as bytes, decoded) and a digest."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in filenames + dirnames:
            p = Path(dirpath) / name
            st = os.lstat(p)
            rel = os.fsdecode(os.path.relpath(p, folder))
            if stat.S_ISREG(st.st_mode):
                out[rel] = hashlib.sha1(p.read_bytes()).hexdigest()
            elif stat.S_ISDIR(st.st_mode):
                out[rel + "/"] = "dir"
            else:
                out[rel] = f"mode {st.st_mode:o}"
    return out


def _child(nbytes: int | None) -> Callable[[], None]:
    """Set up the child as a terminal would: Ctrl-C and SIGTERM at their defaults (a
    background job inherits SIGINT ignored), and the memory limit if any."""

    def apply() -> None:
        for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(s, signal.SIG_DFL)
        if nbytes:
            resource.setrlimit(resource.RLIMIT_AS, (nbytes, nbytes))

    return apply


def run_case(case: Case, lctgames: list[str], fixtures: Path, work: Path, env: dict) -> Result:
    folder = Path(tempfile.mkdtemp(dir=work))
    for p in fixtures.iterdir():
        shutil.copyfile(p, folder / p.name)
    if case.setup is not None:
        case.setup(folder)
    cmd = [*lctgames, *case.argv]
    cwd = folder
    before = snapshot(folder)
    if case.gone_cwd:  # made after the snapshot: the case removes it
        gone = folder / "gone"
        gone.mkdir()
        cmd = ["sh", "-c", 'cd "$0" && rmdir "$0" && exec "$@"', str(gone), *cmd]
    full_env = {k: v for k, v in env.items() if k != "PYTHONIOENCODING"}
    full_env.update(case.env)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=cwd, env=full_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL, start_new_session=True,
        preexec_fn=_child(case.memory),
    )  # fmt: skip
    sent = False
    if case.signal is not None:
        sig, delay = case.signal
        try:
            proc.wait(timeout=delay)
        except subprocess.TimeoutExpired:
            proc.send_signal(sig)
            sent = True
    try:
        out_b, err_b = proc.communicate(timeout=case.timeout)
        code: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out_b, err_b = proc.communicate()
        code = None
    seconds = time.perf_counter() - t0
    out = out_b.decode("utf-8", "backslashreplace")
    err = err_b.decode("utf-8", "backslashreplace")
    after = snapshot(folder)
    outcome, reason = judge(case, code, out, err, before, after, folder, sent)
    shutil.rmtree(folder, ignore_errors=True)
    return Result(case, outcome, reason, code, err, seconds)


def _changes(before: dict, after: dict, allowed: tuple[str, ...] = ()) -> list[str]:
    changed = [k for k in after if before.get(k) != after[k] and k not in allowed]
    changed += [k for k in before if k not in after]
    return sorted(changed)


def judge(case, code, out, err, before, after, folder, sent) -> tuple[str, str]:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if code is None:
        return "defect", f"no answer within {case.timeout:g} s"
    if case.expect == "signal" and sent and _before_lctgames(case, code, err, before, after):
        return "died", "died of the signal, nothing written"
    if "Traceback" in err:
        return "defect", f"traceback ({lines[-1][:80] if lines else ''})"
    if code < 0:
        return "defect", f"killed by signal {-code}"
    temps = [k for k in after if k not in before and Path(k).name.startswith(".")]
    if temps:
        return "defect", f"temporary file left: {temps[0][:60]}"
    if case.expect == "signal":
        return judge_signal(case, code, out, lines, before, after, sent)
    if case.expect == "ok" or (case.expect == "either" and code == 0):
        if code != 0:
            return "defect", f"valid input refused (exit {code}: {lines[-1][:90] if lines else ''})"
        warned = [ln for ln in lines if "Warning:" in ln]
        if warned:
            return "defect", f"warnings on stderr ({len(warned)}: {warned[0][-60:]})"
        if case.check is not None:
            why = case.check(folder, out)
            if why:
                return "defect", why
        return "correct", ""
    return judge_refusal(case, code, out, lines, before, after)


def judge_refusal(case, code, out, lines, before, after) -> tuple[str, str]:
    if code == 0:
        return "defect", "bad input accepted (exit 0)"
    if code not in (1, 2):
        return "defect", f"exit {code}"
    if len(lines) != 1:
        return "defect", f"{len(lines)} lines on stderr"
    if "internal error" in lines[0]:
        return "defect", f"internal error ({lines[0].split('internal error: ')[1][:60]})"
    if not lines[0].startswith("lctgames"):
        return "defect", "the line does not start with 'lctgames'"
    if out.strip():
        return "defect", "output on stdout"
    changed = _changes(before, after)
    if changed:
        return "defect", f"file created or changed: {changed[0][:60]}"
    if case.fragment and case.fragment not in lines[0]:
        return "defect", f"does not name {case.fragment[:40]!r}"
    return "refusal", ""


#: A frame of a traceback: its file and the function it was in.
_FRAME = re.compile(r'^\s*File "(?P<file>[^"]+)", line \d+, in (?P<func>\S+)', re.MULTILINE)


def _before_lctgames(case, code, err, before, after) -> bool:
    """Whether a signal ended the process before lctgames' code could handle it: while
    the interpreter started (site, the standard streams) or imported the modules that
    install the handlers. Such a run died of the signal (status -N, or Python's own
    traceback of KeyboardInterrupt in no function of lctgames) and wrote nothing; no
    program on Python can do otherwise, so it is counted apart, not as a defect."""
    if _changes(before, after, case.allowed):
        return False
    if "Fatal Python error: init_" in err:
        return True
    if not err.rstrip().endswith("KeyboardInterrupt"):
        # lctgames' own line would mean its handler ran
        return code == -case.signal[0] and "lctgames" not in err
    # Python's traceback of an uncaught KeyboardInterrupt (it then dies of SIGINT, -2):
    # before the handlers when no frame is inside a function of lctgames
    frames = _FRAME.findall(err)
    return all(func == "<module>" or "/lctgames/" not in f for f, func in frames)


def judge_signal(case, code, out, lines, before, after, sent) -> tuple[str, str]:
    if code == 0:
        return "correct", "finished before the signal" if not sent else "finished"
    expected = 130 if case.signal[0] == signal.SIGINT else 143
    if code != expected:
        return "defect", f"exit {code} after signal {case.signal[0]} (expected {expected})"
    # the run's own progress lines may precede it; the last line is the interruption's
    if not lines or not re.match(r"^lctgames( [\w-]+)?: (interrupted|terminated)", lines[-1]):
        return "defect", f"last line is not the interruption ({lines[-1][:60] if lines else ''})"
    changed = _changes(before, after, case.allowed)
    if changed:
        return "defect", f"output left after the signal: {changed[0][:60]}"
    return "correct", ""


# -- report -----------------------------------------------------------------------------------


def report(results: list[Result]) -> None:
    per: dict[str, Counter] = defaultdict(Counter)
    for r in results:
        per[r.case.family][r.outcome] += 1
    total = Counter(r.outcome for r in results)
    print(f"{'family':<12} {'cases':>6} {'refusal':>8} {'correct':>8} {'died':>8} {'defect':>7}")
    for fam, c in [*per.items(), ("all", total)]:
        n = sum(c.values())
        print(f"{fam:<12} {n:>6} {c['refusal']:>8} {c['correct']:>8} {c['died']:>8} "
              f"{c['defect']:>7}")  # fmt: skip
    print(
        "(died: ended by the signal itself, nothing written; with lctgames' handlers only "
        "while Python starts)"
    )
    reasons = Counter(_kind(r.reason) for r in results if r.outcome == "defect")
    if reasons:
        print("\ndefects by kind:")
        for why, k in reasons.most_common():
            print(f"  {k:>4}  {why}")
        print("\ndefects:")
    for r in results:
        if r.outcome == "defect":
            argv = " ".join(a if len(a) < 40 else a[:37] + "..." for a in r.case.argv)
            extra = "".join(
                f" {k}={v}" for k, v in r.case.env.items() if k in ("LANG", "PYTHONIOENCODING")
            )
            if r.case.signal:
                extra += f" signal {r.case.signal[0]} at {r.case.signal[1]:.2f} s"
            first = next((ln for ln in r.stderr.splitlines() if ln.strip()), "")
            print(f"- [{r.case.family}] lctgames {argv}{extra}: {r.reason}\n    {first[:150]}")


def _kind(reason: str) -> str:
    for prefix in ("traceback", "killed by", "temporary file", "file created", "valid input",
                   "does not name", "output left", "no answer", "exit",
                   "bad input accepted"):  # fmt: skip
        if reason.startswith(prefix):
            return prefix if prefix != "traceback" else reason[:70]
    return reason.split(":")[0][:60]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--code", default=str(ROOT), help="source tree to test (default: this one)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", action="append", choices=list(FAMILIES))
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    start_servers()
    cases = [c for fam, make in FAMILIES.items() if not args.only or fam in args.only
             for c in make(rng)]  # fmt: skip
    if args.list:
        for c in cases:
            print(c.family, c.expect, " ".join(c.argv)[:150])
        print(len(cases), "cases")
        return 0
    script = Path(sys.executable).with_name("lctgames")
    lctgames = [str(script)] if script.exists() else [sys.executable, "-m", "lctgames"]
    env = dict(os.environ, PYTHONPATH=str(Path(args.code).resolve()), MPLBACKEND="Agg")
    for k in [k for k in env if k.startswith("LCTGAMES_")]:
        del env[k]
    work = Path(tempfile.mkdtemp(prefix="hostile-"))
    try:
        fixtures = work / "fixtures"
        make_fixtures(fixtures, env, lctgames)
        t0 = time.perf_counter()
        with ThreadPoolExecutor(args.jobs) as pool:
            results = list(pool.map(lambda c: run_case(c, lctgames, fixtures, work, env), cases))
        print(f"{len(results)} invocations of {args.code} in {time.perf_counter() - t0:.0f} s\n")
        report(results)
        if args.json:
            rows = [{"family": r.case.family, "argv": r.case.argv, "outcome": r.outcome,
                     "reason": r.reason, "code": r.code, "stderr": r.stderr[-2000:],
                     "seconds": r.seconds} for r in results]  # fmt: skip
            Path(args.json).write_text(json.dumps(rows, indent=1))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
