"""The foundation CLI: build -> equilibria round trip, errors, demo, --help."""

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lctgames.cli import COMMANDS
from lctgames.events import write_events
from lctgames.events.synth import synthesize
from lctgames.games import save_game
from lctgames.games.examples import hawk_dove


@pytest.fixture
def events(tmp_path):
    path = tmp_path / "events.csv"
    write_events(synthesize(robots=8, trials=4, horizon=1500, seed=2), path)
    return path


def test_build_then_equilibria_json_round_trip(tmp_path, cli, events):
    out = tmp_path / "game.json"
    code, text, err = cli("build", events, "--out", out)
    assert code == 0, err
    assert "wrote" in text
    game = json.loads(out.read_text())
    assert set(game) >= {"methods", "A", "lct"}
    assert "B" not in game  # symmetric
    code, text, err = cli("equilibria", out, "--json")
    assert code == 0, err
    data = json.loads(text)
    assert data["methods"] == game["methods"]
    for e in data["equilibria"]:
        assert {"p", "q", "payoffs", "symmetric", "pure", "ess"} <= set(e)
        A = np.array(game["A"])
        p, q = np.array(e["p"]), np.array(e["q"])
        assert e["payoffs"][0] == pytest.approx(p @ A @ q)
    # The same equilibria straight from the events.
    code, text2, _ = cli("equilibria", events, "--json")
    direct = json.loads(text2)
    np.testing.assert_allclose(
        [e["p"] for e in direct["equilibria"]], [e["p"] for e in data["equilibria"]]
    )
    assert direct["agreement"]["agree"] is True


def test_payoff_game_from_built_file(tmp_path, cli, events):
    out = tmp_path / "game.json"
    cli("build", events, "--out", out, "--weight", "0.3")
    code, text, _ = cli("equilibria", out, "--game", "payoff", "--json")
    data = json.loads(text)
    lct = json.loads(out.read_text())["lct"]
    assert code == 0
    np.testing.assert_allclose(data["game"]["A"], lct["payoff_A"])
    assert lct["weight"] == 0.3


def test_equilibria_of_a_game_file_table(tmp_path, cli):
    path = tmp_path / "hd.json"
    save_game(hawk_dove(2, 3), path)
    code, text, _ = cli("equilibria", path)
    assert code == 0
    assert "hawk:0.667 dove:0.333" in text and "yes" in text


@pytest.mark.parametrize(
    "argv,fragment",
    [
        (["equilibria", "missing.json"], "missing.json: no such file"),
        (["equilibria", "game.txt"], "unknown input type"),
        (["build", "game.json", "--out", "x.json"], "build needs an event log"),
        (["equilibria", "bad.json"], "bad.json, line 1: not valid JSON"),
        (["equilibria", "hd.json", "--game", "payoff"], "--game payoff needs a game built"),
    ],
)
def test_user_mistakes_exit_2_with_one_line(tmp_path, cli, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "game.txt").write_text("x")
    (tmp_path / "game.json").write_text("{}")
    (tmp_path / "bad.json").write_text("{oops")
    save_game(hawk_dove(), tmp_path / "hd.json")
    code, out, err = cli(*argv)
    assert code == 2
    assert fragment in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_build_fails_cleanly_when_cells_are_missing(tmp_path, cli):
    # Robot 0 always plays noise, the others repel: no (noise, noise) conflict exists.
    strategy = [[1.0, 0.0, 0.0]] + [[0.0, 0.0, 1.0]] * 3
    log = synthesize(robots=4, trials=1, horizon=600, seed=1, strategy=strategy)
    path = tmp_path / "one.csv"
    write_events(log, path)
    out = tmp_path / "g.json"
    code, _, err = cli("build", path, "--out", out)
    assert code == 2 and "no usable events in" in err
    assert not out.exists()


def test_help_on_every_command(cli):
    for name in COMMANDS:
        code, out, _ = cli(name, "--help")
        assert code == 0 and "usage: lctgames" in out


def test_bad_option_value_exits_2(cli):
    code, _, err = cli("demo", "--agents", "many")
    assert code == 2 and err == "lctgames demo: error: --agents: expected an integer, got 'many'\n"


def test_demo_runs_fast_as_a_console_script():
    t0 = time.perf_counter()
    script = Path(sys.executable).parent / "lctgames"
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "lctgames"]
    res = subprocess.run([*cmd, "demo", "--seed", "3"], capture_output=True, text=True, timeout=120)
    elapsed = time.perf_counter() - t0
    assert res.returncode == 0, res.stderr
    assert "Nash equilibri" in res.stdout and "=>" in res.stdout
    assert elapsed < 30
