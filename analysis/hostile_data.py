"""A hostile run of the engine and data layer (issue 28): configs that carry code, inputs
whose size the budgets must foresee (patrol maps, grids, games), outputs a dry run must
check, data that gave silent wrong answers (constant or rescaled densities, CSV cells with
line breaks, a string among numbers, a last record without newline, identifiers that are
not text) and errors that must say where.

It reuses the machinery of ``analysis/hostile_cli.py`` (the cases, the run of each in a
fresh ``lctgames`` process in its own folder, and the verdicts refusal / correct /
defect); this file only adds its families.  Run it on two trees for a before/after::

    python analysis/hostile_data.py --code /work/main    # before
    python analysis/hostile_data.py                      # this tree

Options are those of hostile_cli.py (``--jobs``, ``--only FAMILY``, ``--list``, ``--json``).
"""

from __future__ import annotations

import json
import os
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hostile_cli as h  # noqa: E402 - the sibling script, found through the line above
from hostile_cli import Case  # noqa: E402


def _text(name: str, text: str):
    def setup(folder: Path) -> None:
        (folder / name).write_text(text, encoding="utf-8")

    return setup


def _json(name: str, data):
    return _text(name, json.dumps(data, ensure_ascii=False))


def _setups(*fns):
    def setup(folder: Path) -> None:
        for f in fns:
            f(folder)

    return setup


def open_map(n: int) -> str:
    rows = [["."] * n for _ in range(n)]
    rows[0][0] = rows[n - 1][n - 1] = "H"
    return "\n".join("".join(r) for r in rows) + "\n"


def _random_game(name: str, n: int):
    def setup(folder: Path) -> None:
        r = random.Random(n)
        m = [[round(r.gauss(0, 1), 6) for _ in range(n)] for _ in range(n)]
        b = [[round(r.gauss(0, 1), 6) for _ in range(n)] for _ in range(n)]
        (folder / name).write_text(json.dumps({"A": m, "B": b}))

    return setup


def _no_newline(src: str, dst: str):
    def setup(folder: Path) -> None:
        (folder / dst).write_bytes((folder / src).read_bytes().rstrip(b"\n"))

    return setup


def _log_with(name: str, change):
    """The fixture's JSONL log with its first row changed by ``change(row)``."""

    def setup(folder: Path) -> None:
        rows = [json.loads(x) for x in (folder / "log.jsonl").read_text().splitlines()]
        change(rows[0])
        (folder / name).write_text("".join(json.dumps(r) + "\n" for r in rows))

    return setup


def _deep_log(name: str):
    def setup(folder: Path) -> None:
        lines = (folder / "log.jsonl").read_text().splitlines()
        lines[0] = lines[0][:-1] + ', "extra": ' + "[" * 30_000 + "]" * 30_000 + "}"
        (folder / name).write_text("\n".join(lines) + "\n")

    return setup


def _fifo(name: str):
    def setup(folder: Path) -> None:
        os.mkfifo(folder / name)

    return setup


def _mkdir(name: str):
    def setup(folder: Path) -> None:
        (folder / name).mkdir()

    return setup


def _no_peak_values(folder: Path, out: str) -> str | None:
    return None if "no peak" in out else "constant values: no 'no peak' in the table"


DENSITY = "size,value\n" + "".join(
    f"{n},{5 * n**0.8 * 2.718281828 ** (-0.05 * n) * (1 + 0.03 * ((k * 7) % 5 - 2)):.9g}\n"
    for n in (2, 5, 10, 20, 40)
    for k in range(4)
)
CONSTANT = "size,value\n" + "".join(f"{n},7\n" for n in (2, 5, 10, 20, 40) for _ in range(4))


def _scaled(text: str, k: float) -> str:
    head, *rows = text.splitlines()
    return "\n".join([head, *(f"{r.split(',')[0]},{float(r.split(',')[1]) * k!r}" for r in rows)])


def code_cases() -> list[Case]:
    evil = {"task": "subprocess:call", "out": "o.jsonl",
            "fixed": {"args": ["touch", "TOUCHED"], "shell": False}}  # fmt: skip
    imports = {"task": "synth-game", "out": "o.jsonl", "imports": ["os"]}
    ref = {"task": "os.path:join", "out": "o.jsonl"}
    own = {"task": "lctgames.experiments.games:equilibria_random_task", "out": "o.jsonl"}
    return [
        Case("code", ["sweep", "evil.json", "--workers", "0"], "refuse", "evil.json",
             setup=_json("evil.json", evil)),
        Case("code", ["sweep", "evil.json", "--dry-run"], "refuse", "evil.json",
             setup=_json("evil.json", evil)),
        Case("code", ["sweep", "imp.json", "--dry-run"], "refuse", "imports",
             setup=_json("imp.json", imports)),
        Case("code", ["sweep", "ref.json", "--dry-run"], "refuse", "os.path:join",
             setup=_json("ref.json", ref)),
        Case("code", ["sweep", "own.json", "--dry-run"], "ok", setup=_json("own.json", own),
             check=h.printed("1 pending")),
    ]  # fmt: skip


def budget_cases() -> list[Case]:
    small = {"LCTGAMES_MAX_MEMORY": "1G", "LCTGAMES_MAX_HOURS": "0.001"}
    grid4 = [a for p in ("rho", "beta", "gamma", "noise")
             for a in ("--vary", f"{p}=0.01:0.9:1000")]  # fmt: skip
    huge_grid = {
        "task": "synth-game",
        "out": "o.jsonl",
        "grid": {k: list(range(2, 1002)) for k in ("agents", "trials", "minutes")},
    }
    dup = {
        "task": "equilibria-random",
        "out": "o.jsonl",
        "grid": {"n": [*range(2, 100_002), 100_001]},
    }
    inline = {
        "task": "patrol",
        "out": "o.jsonl",
        "fixed": {"map": open_map(120), "agents": 2, "episodes": 1},
    }
    big_n = {"task": "equilibria-random", "out": "o.jsonl", "fixed": {"n": 10**400}}
    dry = ["sweep", "sweep.toml", "--dry-run", "--out"]
    return [
        Case("budget", ["patrol", "--map", "m100.txt", "--agents", "2", "--episodes", "1",
             "--trials", "1"], "refuse", env=small, timeout=30,
             setup=_text("m100.txt", open_map(100))),
        Case("budget", ["patrol", "--map", "m150.txt", "--agents", "2", "--episodes", "1",
             "--trials", "1", "--max-episode-steps", "50"], "refuse", "memory",
             env={"LCTGAMES_MAX_MEMORY": "1G"}, timeout=30,
             setup=_text("m150.txt", open_map(150))),
        Case("budget", ["sweep", "inline.json", "--dry-run"], "ok", timeout=40,
             setup=_json("inline.json", inline), check=h.printed("1 pending")),
        Case("budget", ["map", "hd.json", *grid4], "refuse", timeout=30),
        Case("budget", ["sweep", "huge.json", "--dry-run"], "refuse", "huge.json",
             timeout=30, setup=_json("huge.json", huge_grid)),
        Case("budget", ["sweep", "dup.json", "--dry-run"], "refuse", "repeats the value",
             timeout=40, setup=_json("dup.json", dup)),
        Case("budget", ["sweep", "bign.json", "--workers", "0"], "refuse", "bign.json",
             timeout=30, setup=_text("bign.json", json.dumps(big_n))),
        Case("budget", [*dry, "/dev/zero"], "refuse", "/dev/zero", timeout=30),
        Case("budget", [*dry, "f.jsonl"], "refuse", "f.jsonl", timeout=30, setup=_fifo("f.jsonl")),
        Case("budget", [*dry, "d.jsonl"], "refuse", "d.jsonl", timeout=30, setup=_mkdir("d.jsonl")),
        Case("budget", ["equilibria", "g50.json", "--max-seconds", "5"], "either", timeout=25,
             setup=_random_game("g50.json", 50)),
        Case("budget", ["equilibria", "g200.json", "--max-vertices", "1"], "either", timeout=25,
             setup=_random_game("g200.json", 200)),
        Case("budget", ["equilibria", "g30.json"], "either", timeout=25,
             env={"LCTGAMES_MAX_MEMORY": "1G"}, setup=_random_game("g30.json", 30)),
    ]  # fmt: skip


def wrong_answer_cases() -> list[Case]:
    quoted = 'size,value,series\n' + "".join(
        f'{n},{n * 0.5 + k},"{s}"\n' for s in ("a,b", "p\u2028q") for n in (2, 5, 10, 20)
        for k in range(2)
    )  # fmt: skip
    broken = 'size,value,series\n2,1,"a\nb"\n5,2,"a\nb"\n10,3,"a\nb"\n20,2,"a\nb"\n'
    records = []
    for i in range(12):
        records.append({"task": "t", "params": {"g": i % 2}, "seed": i,
                        "result": {"n_ess": "three" if i == 4 else i % 3}})  # fmt: skip
    mixed = "".join(json.dumps(r) + "\n" for r in records)
    fit = ["fit-density", "--bootstrap", "0"]
    # N* of DENSITY itself with --bootstrap 40: any rescaled copy must print the same
    n_star = h.printed("16 [15.6, 16.4]")
    return [
        Case("wrong", [*fit, "const.csv"], "ok", setup=_text("const.csv", CONSTANT),
             check=_no_peak_values),
        Case("wrong", ["fit-density", "dens2.csv", "--bootstrap", "1"], "ok",
             setup=_text("dens2.csv", DENSITY), check=h.printed("too few")),
        Case("wrong", ["fit-density", "big.csv", "--bootstrap", "40"], "ok",
             setup=_text("big.csv", _scaled(DENSITY, 1e90)), check=n_star),
        Case("wrong", ["fit-density", "tiny.csv", "--bootstrap", "40"], "ok",
             setup=_text("tiny.csv", _scaled(DENSITY, 1e-90)), check=n_star),
        Case("wrong", [*fit, "quoted.csv"], "ok", setup=_text("quoted.csv", quoted),
             check=h.printed("a,b")),
        Case("wrong", [*fit, "broken.csv"], "refuse", "line", setup=_text("broken.csv", broken)),
        Case("wrong", ["sweep", "summarize", "mixed.jsonl"], "ok",
             setup=_text("mixed.jsonl", mixed), check=h.printed("n_ess", "note:")),
        Case("wrong", ["sweep", "sweep.toml", "--workers", "0"], "ok",
             setup=_no_newline("s.jsonl", "s.jsonl"), check=h.printed("0 ran")),
        Case("wrong", ["build", "lst.jsonl", "--out", "g.json"], "refuse", "lst.jsonl",
             setup=_log_with("lst.jsonl", lambda r: r.update(method=["a"]))),
        Case("wrong", ["build", "bool.jsonl", "--out", "g.json"], "refuse", "bool.jsonl",
             setup=_log_with("bool.jsonl", lambda r: r.update(robot=True))),
        Case("wrong", ["build", "nul.jsonl", "--out", "g.json"], "refuse", "nul.jsonl",
             setup=_log_with("nul.jsonl", lambda r: r.update(method="a\u0000b"))),
        Case("wrong", ["build", "deep.jsonl", "--out", "g.json"], "refuse", "deep.jsonl",
             setup=_deep_log("deep.jsonl")),
        Case("wrong", ["build", "field.csv", "--out", "g.json"], "refuse", "field.csv"),
    ]  # fmt: skip


def where_cases() -> list[Case]:
    return [
        Case("where", ["sweep", "toml.json", "--dry-run"], "refuse", "toml.json",
             setup=_text("toml.json", 'task = "synth-game"\n')),
        Case("where", ["sweep", "bad.toml", "--dry-run"], "refuse", "bad.toml",
             setup=_text("bad.toml", "task = \n")),
        Case("where", ["equilibria", "lab.json"], "refuse", "methods",
             setup=_json("lab.json", {"A": [[1]], "methods": ["a", "b"]})),
        Case("where", ["equilibria", "huge.json"], "refuse", "huge.json",
             setup=_json("huge.json", {"A": [[1e308, 1], [0, 1]]})),
        Case("where", ["sweep", "bigint.toml", "--dry-run"], "refuse", "bigint.toml",
             setup=_text("bigint.toml", 'task = "synth-game"\nseed = 1' + "0" * 5000 + "\n")),
    ]  # fmt: skip


FAMILIES = {
    "code": lambda rng: code_cases(),
    "budget": lambda rng: budget_cases(),
    "wrong": lambda rng: wrong_answer_cases(),
    "where": lambda rng: where_cases(),
    "scheduler": lambda rng: h.scheduler_cases(),  # the connection is the executor's
}

if __name__ == "__main__":
    h.FAMILIES.clear()
    h.FAMILIES.update(FAMILIES)
    sys.exit(h.main())
