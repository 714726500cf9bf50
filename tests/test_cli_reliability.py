"""Every bad input gets one clean line and exit 2; no command destroys or half-writes a file.

Issue 10, stage 1: one-line argparse errors and option types (lctgames.cli.types), output
plans for every command that writes files (lctgames.cli.outputs), consistent event logs and
``--horizon`` as a horizon column, through the CLI.
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np
import pytest

from lctgames.cli import COMMANDS, one_line_error, types
from lctgames.events import write_events
from lctgames.events.synth import synthesize
from lctgames.games import MatrixGame, save_game
from lctgames.games.examples import coordination


def snapshot(folder):
    return {p: p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def assert_clean_failure(cli, argv, folder, prefix, fragment):
    """exit 2, one stderr line starting with ``prefix``, nothing written or changed."""
    before = snapshot(folder)
    code, out, err = cli(*argv)
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith(prefix), err
    assert fragment in err, err
    assert "Traceback" not in err and "usage:" not in err
    assert snapshot(folder) == before  # inputs byte-identical, no output, no temporary file


# -- argparse: one line, in the option's name --------------------------------------------


@pytest.mark.parametrize(
    "argv,line",
    [
        (["build", "{log}", "--out", "g.json", "--weight", "abc"],
         "lctgames build: error: --weight: expected a number, got 'abc'"),
        (["build", "{log}", "--out", "g.json", "--weight", "-1"],
         "lctgames build: error: --weight: expected a number >= 0, got '-1'"),
        (["tree", "{model}", "--weight", "-1"],
         "lctgames tree: error: --weight: expected a number >= 0, got '-1'"),
        (["tree", "{model}", "--horizon", "nan"],
         "lctgames tree: error: --horizon: expected a finite number, got 'nan'"),
        (["tree", "{model}", "--max-nodes", "1.5"],
         "lctgames tree: error: --max-nodes: expected an integer, got '1.5'"),
        (["equilibria", "{game}", "--payoff-tol", "0"],
         "lctgames equilibria: error: --payoff-tol: expected a number in [1e-14, 0.001], got '0'"),
        (["equilibria", "{game}", "--payoff-tol", "1"],
         "lctgames equilibria: error: --payoff-tol: expected a number in [1e-14, 0.001], got '1'"),
        (["equilibria", "{game}", "--payoff-tol", "nan"],
         "lctgames equilibria: error: --payoff-tol: expected a finite number, got 'nan'"),
        (["export", "{log}", "--out", "x.nfg", "--horizon", "-5"],
         "lctgames export: error: --horizon: expected a number > 0, got '-5'"),
        (["demo", "--seed", "-1"],
         "lctgames demo: error: --seed: expected an integer >= 0, got '-1'"),
        (["demo", "--agents", "1"],
         "lctgames demo: error: --agents: expected an integer >= 2, got '1'"),
        (["check", "{game}", "--seed", "-1"],
         "lctgames check: error: --seed: expected an integer >= 0, got '-1'"),
        (["check", "{game}", "--tv-tol", "1"],
         "lctgames check: error: --tv-tol: expected a number in (0, 1), got '1'"),
        (["check", "{game}", "--rho", "inf"],
         "lctgames check: error: --rho: expected a finite number, got 'inf'"),
        (["check", "{game}", "--game", "bogus"],
         "lctgames check: error: --game: invalid choice: 'bogus' (choose from 'neg-ei', 'payoff')"),
        (["forage", "--trials", "x"],
         "lctgames forage: error: --trials: expected an integer, got 'x'"),
        (["maze", "--beta", "x"], "lctgames maze: error: --beta: expected a number, got 'x'"),
        (["build", "{log}"],
         "lctgames build: error: the following arguments are required: --out/-o"),
        (["build", "{log}", "--out", "g.json", "--bogus"],
         "lctgames build: error: unrecognized arguments: --bogus"),
        (["nope"], "lctgames: error: COMMAND: invalid choice: 'nope'"),
    ],
)  # fmt: skip
def test_option_errors_are_one_line(cli, files, tmp_path, monkeypatch, argv, line):
    monkeypatch.chdir(tmp_path)
    argv = [a.format(**files) for a in argv]
    before = snapshot(tmp_path)
    code, out, err = cli(*argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith(line), err
    assert snapshot(tmp_path) == before


def test_help_stays_complete(cli):
    for name in COMMANDS:
        code, out, _ = cli(name, "--help")
        assert code == 0 and out.startswith("usage: lctgames " + name)
        assert "options:" in out and "--help" in out and out.count("\n") > 5


def test_types_accept_and_reject():
    assert types.non_negative_int("1e3") == 1000 and types.seed("0") == 0
    assert types.positive_float("2.5") == 2.5 and types.unit_interval("1") == 1.0
    assert types.fraction("1") == 1.0 and types.finite_float("-3") == -3.0
    assert types.relative_tolerance("1e-9") == 1e-9
    for fn, text in [
        (types.positive_int, "0"),
        (types.non_negative_int, "1.5"),
        (types.non_negative_int, "1e400"),
        (types.seed, "-1"),
        (types.positive_float, "0"),
        (types.non_negative_float, "-0.1"),
        (types.unit_interval, "1.01"),
        (types.fraction, "0"),
        (types.finite_float, "-inf"),
        (types.tv_tolerance, "1"),
        (types.relative_tolerance, "1e-2"),
        (types.int_range(2, 5), "6"),
    ]:
        with pytest.raises(argparse.ArgumentTypeError, match=f"^expected .*, got '{text}'$"):
            fn(text)


def test_one_line_error_rewrites_argparse_messages():
    assert one_line_error("argument --out/-o: expected one argument") == (
        "--out: expected one argument"
    )
    assert one_line_error("argument --n: invalid int value: 'x'") == (
        "--n: expected an integer, got 'x'"
    )
    assert one_line_error("two\nlines") == "two lines"


# -- --payoff-tol is relative to the payoff range -------------------------------------------


@pytest.mark.parametrize("scale", [1e-8, 1.0, 1e8])
def test_equilibria_are_the_same_for_a_rescaled_game(cli, tmp_path, scale):
    # pure coordination has three pure ESS; with an absolute tolerance a game scaled by
    # 1e-8 lost all three (every payoff then looked like a tie)
    game = coordination(3)
    path = tmp_path / "g.json"
    save_game(MatrixGame.symmetric(game.A * scale, game.methods), path)
    code, text, err = cli("equilibria", path, "--json")
    assert code == 0, err
    eqs = json.loads(text)["equilibria"]
    assert len(eqs) == 7
    assert sorted(tuple(e["p"]) for e in eqs if e["ess"]) == [(0, 0, 1), (0, 1, 0), (1, 0, 0)]


def test_rescaling_never_changes_equilibria_or_ess():
    from lctgames.equilibria import nash_equilibria

    rng = np.random.default_rng(0)
    for _ in range(20):
        A = rng.normal(size=(3, 3))
        ref = [(tuple(np.round(e.p, 6)), e.ess) for e in nash_equilibria(MatrixGame.symmetric(A))]
        for scale in (1e-8, 1e8):
            got = nash_equilibria(MatrixGame.symmetric(A * scale))
            assert [(tuple(np.round(e.p, 6)), e.ess) for e in got] == ref


# -- outputs: planned before computing, never an input, all or none -----------------------


def test_build_refuses_to_write_over_its_input(cli, files, tmp_path):
    link = tmp_path / "log.json"
    os.link(files["log"], link)  # the same file under a game file's name
    assert_clean_failure(
        cli,
        ["build", files["log"], "--out", link],
        tmp_path,
        f"lctgames build: error: --out {link}: is also the input file",
        "refusing to overwrite an input",
    )
    assert_clean_failure(
        cli,
        ["build", files["log"], "--out", files["log"]],
        tmp_path,
        f"lctgames build: error: --out {files['log']}: unknown file type '.csv'",
        "expected a .json file",
    )


@pytest.mark.parametrize(
    "argv,option,fragment",
    [
        (["export", "{game}", "--out", "{game}"], "--out", "is also the input file"),
        (["export", "{game}", "-o", "ok.nfg", "-o", "nodir/x.json"], "--out (2)",
         "does not exist"),
        (["export", "{game}", "--out", "x.txt"], "--out", "unknown file type '.txt'"),
        (["tree", "{model}", "--out", "x.nfg"], "--out", "expected a .efg file"),
        (["tree", "{model}", "-o", "pipe.efg"], "--out", "is a FIFO"),
        (["check", "{game}", "--out", "t.csv", "--plot", "{game}"], "--plot",
         "unknown file type '.json'"),
        (["check", "{game}", "--out", "{game}"], "--out", "is also the input file"),
        (["check", "{game}", "--out", "adir.csv"], "--out", "is a directory"),
        (["demo", "--out", "e.txt"], "--out", "unknown file type '.txt'"),
        (["forage", "--out", "e.csv", "--q-out", "nodir/q.json"], "--q-out", "does not exist"),
        (["forage", "--selector", "ei", "--q-init", "{q}", "--q-out", "{q}"], "--q-out",
         "is also the --q-init file"),
        (["forage", "--out", "e.txt"], "--out", "unknown file type '.txt'"),
        (["maze", "--out", "e.json"], "--out", "unknown file type '.json'"),
        (["paths", "--out", "adir.csv"], "--out", "is a directory"),
        (["figures", "--out", "{log}", "--quick"], "--out", "exists and is not a folder"),
        (["sweep", "{cfg}", "--out", "s.json"], "--out", "unknown file type '.json'"),
        (["sweep", "{cfg}", "--out", "cfglink.jsonl"], "--out", "is also the input file"),
    ],
)  # fmt: skip
def test_every_command_checks_its_outputs_first(
    cli, files, tmp_path, monkeypatch, argv, option, fragment
):
    monkeypatch.chdir(tmp_path)
    os.mkfifo(tmp_path / "pipe.efg")
    (tmp_path / "adir.csv").mkdir()
    os.link(files["cfg"], tmp_path / "cfglink.jsonl")
    argv = [a.format(**files) for a in argv]
    command = argv[0]
    assert_clean_failure(cli, argv, tmp_path, f"lctgames {command}: error: {option} ", fragment)


def test_outputs_of_a_failed_command_are_dropped(cli, files, tmp_path):
    # the .nfg is planned and staged, then building the game fails: nothing is left
    bad = tmp_path / "one.csv"
    strategy = [[1.0, 0.0, 0.0]] + [[0.0, 0.0, 1.0]] * 3
    write_events(synthesize(robots=4, trials=1, horizon=600, seed=1, strategy=strategy), bad)
    out = tmp_path / "x.nfg"
    assert_clean_failure(
        cli,
        ["export", bad, "--out", out, "--out", tmp_path / "x.json"],
        tmp_path,
        "lctgames export: error: ",
        "no usable events",
    )


def test_successful_commands_leave_only_their_outputs(cli, files, tmp_path):
    before = set(snapshot(tmp_path))
    g, nfg, efg = tmp_path / "g.json", tmp_path / "g.nfg", tmp_path / "t.efg"
    assert cli("build", files["log"], "--out", g)[0] == 0
    assert cli("export", g, "--out", nfg, "-o", tmp_path / "g2.json")[0] == 0
    assert cli("tree", files["model"], "--out", efg)[0] == 0
    demo = ("demo", "--data", "synthetic", "--trials", "2", "--out", tmp_path / "d.csv")
    code, text, err = cli(*demo)
    assert code == 0 and "wrote the event log to" in text, err
    made = set(snapshot(tmp_path)) - before
    assert {p.name for p in made} == {"g.json", "g.nfg", "g2.json", "t.efg", "d.csv"}


def test_a_symlinked_output_is_written_through(cli, files, tmp_path):
    real = tmp_path / "run-1.json"
    real.write_text("{}")
    latest = tmp_path / "latest.json"
    latest.symlink_to(real.name)
    assert cli("build", files["log"], "--out", latest)[0] == 0
    assert latest.is_symlink() and "lct" in json.loads(real.read_text())


# -- event logs through the CLI ------------------------------------------------------------


def test_inconsistent_rows_are_refused_by_every_command(cli, tmp_path):
    log = tmp_path / "bad.csv"
    log.write_text(
        "trial,robot,start,resolved,method,cost,opponent,opponent_method\n"
        "1,a,0,2,noise,0,b,repel\n1,b,1,3,noise,0,a,noise\n"
    )
    for argv in (
        ["build", log, "--out", tmp_path / "g.json", "--horizon", "10"],
        ["equilibria", log, "--horizon", "10"],
        ["tree", log, "--horizon", "10"],
        ["export", log, "--out", tmp_path / "g.nfg", "--horizon", "10"],
        ["check", log, "--horizon", "10"],
    ):
        assert_clean_failure(
            cli,
            argv,
            tmp_path,
            f"lctgames {argv[0]}: error: {log}, line 2, field 'opponent_method': ",
            "contradicts the opponent's own row of this conflict (line 3)",
        )


def test_horizon_option_is_a_horizon_column(cli, tmp_path):
    log = synthesize(robots=5, trials=3, horizon=900, seed=8)
    with_col, without = tmp_path / "with.csv", tmp_path / "without.csv"
    write_events(log, with_col)
    text = with_col.read_text().splitlines()
    header = text[0].split(",")
    k = header.index("horizon")
    without.write_text(
        "\n".join(",".join(c for i, c in enumerate(r.split(",")) if i != k) for r in text) + "\n"
    )
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert cli("build", with_col, "--out", a)[0] == 0
    code, out, err = cli("build", without, "--out", b, "--horizon", "900")
    assert code == 0, err
    assert "0 censored" in out
    ga, gb = json.loads(a.read_text())["lct"], json.loads(b.read_text())["lct"]
    for key in ("neg_ei_A", "payoff_A", "K"):
        np.testing.assert_allclose(ga[key], gb[key], rtol=1e-12, err_msg=key)
    last = max(float(r.split(",")[3]) for r in text[1:])
    assert_clean_failure(
        cli,
        ["build", without, "--out", tmp_path / "c.json", "--horizon", f"{last / 2:g}"],
        tmp_path,
        f"lctgames build: error: {without}, line ",
        "field 'resolved': conflict resolved at",
    )
    code, _, err = cli("equilibria", tmp_path / "a.json", "--horizon", "5")
    assert code == 2 and "--horizon applies to event logs" in err
