"""``lctgames tree`` and ``lctgames export``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lctgames.cli import COMMANDS
from lctgames.events import write_events
from lctgames.events.synth import synthesize
from lctgames.gambit import read_efg, read_nfg
from lctgames.games import MatrixGame, save_game

PUCKS = {
    "methods": ["slow", "fast"],
    "active": [[1.0, 1.0], [0.2, 0.2]],
    "passive": [[4.0, 4.0], [4.8, 1.8]],
    "cost": [[0.0, 0.0], [0.0, 0.0]],
    "schedule": [{"gain_scale": 0.5**j} for j in range(6)],
    "horizon": 10,
}


@pytest.fixture
def model_file(tmp_path):
    path = tmp_path / "pucks.json"
    path.write_text(json.dumps(PUCKS))
    return path


@pytest.fixture
def events(tmp_path):
    path = tmp_path / "events.csv"
    write_events(synthesize(robots=6, trials=2, horizon=300, seed=1), path)
    return path


@pytest.fixture
def short_events(tmp_path):
    """A log of an 80 s task: its tree (T = 80) is small enough to enumerate."""
    path = tmp_path / "short.csv"
    write_events(synthesize(robots=6, trials=30, horizon=80, seed=0), path)
    return path


def test_registered():
    assert "tree" in COMMANDS and "export" in COMMANDS


def test_tree_summary_reduction_and_efg(tmp_path, cli, model_file):
    out = tmp_path / "pucks.efg"
    code, text, err = cli("tree", model_file, "--out", out)
    assert code == 0, err
    assert "nodes 139, leaves 70" in text
    assert "information sets: robot1: 11, robot2: 11" in text
    assert "NON-stationary" in text and "EQUILIBRIA CHANGE" in text
    tree = read_efg(out)
    assert tree.summary().n_leaves == 70


def test_tree_observed_json(cli, model_file):
    code, text, err = cli("tree", model_file, "--observed", "--horizon", "10", "--json")
    assert code == 0, err
    data = json.loads(text)
    assert data["observed"] and not data["stationary"]
    assert data["tree"]["infosets"] == {"robot1": 23, "robot2": 23}
    assert data["tree"]["max_infoset_size"] == 2
    red = data["reduction"]
    assert red["equilibria_changed"]
    assert sorted(red["pure_tree"]) == [["fast", "slow"], ["slow", "fast"]]
    assert red["pure_reduced"] == [["fast", "fast"]]


def test_stationary_model_reduction_exact(tmp_path, cli):
    model = {**PUCKS, "passive": [[4.0, 4.0], [4.8, 4.8]]}
    model["active"] = [[1.0, 1.0], [0.2, 0.2]]
    del model["schedule"]
    path = tmp_path / "stat.json"
    path.write_text(json.dumps(model))
    code, text, err = cli("tree", path, "--json")
    assert code == 0, err
    red = json.loads(text)["reduction"]
    assert red["max_abs_difference"] < 1e-12 and not red["equilibria_changed"]


def test_tree_from_events_with_small_horizon(cli, short_events):
    code, text, err = cli("tree", short_events)
    assert code == 0, err
    assert "per-cell means as a stationary model" in text and "T = 80" in text
    assert "leaves by depth" in text and "Reduction check" in text
    code, again, err = cli("tree", short_events, "--horizon", "80")
    assert code == 0 and again == text  # --horizon T is the horizon column T


def test_tree_horizon_is_a_horizon_column(cli, events):
    # the log's conflicts run to 300 s: a horizon of 60 s would cut them
    code, text, err = cli("tree", events, "--horizon", "60")
    assert code == 2 and text == ""
    assert "--horizon 60" in err and "field 'resolved'" in err and ", line " in err
    assert len(err.splitlines()) == 1


def test_tree_too_large_falls_back_to_paths_but_not_for_efg(tmp_path, cli, events):
    code, text, err = cli("tree", events, "--max-nodes", "1000")
    assert code == 0, err
    assert "tree not built" in text and "stationary paths" in text
    code, text, err = cli("tree", events, "--max-nodes", "1000", "-o", tmp_path / "x.efg")
    assert code == 2 and "would exceed 1000 nodes" in err
    assert not (tmp_path / "x.efg").exists()


@pytest.mark.parametrize(
    "patch,args,match",
    [
        ({"horizon": None}, [], "no horizon"),
        ({"passive": [[4.0, 1.0], [4.8, 1.8]]}, [], "cycles I\\^a \\+ I\\^p differ"),
        ({}, ["--horizon", "-1"], "--horizon: expected a number > 0, got '-1'"),
        ({}, ["--gain", "cubic"], "gain type"),
    ],
)
def test_tree_errors_exit_2_one_line(tmp_path, cli, patch, args, match):
    data = {k: v for k, v in {**PUCKS, **patch}.items() if v is not None}
    path = tmp_path / "m.json"
    path.write_text(json.dumps(data))
    code, text, err = cli("tree", path, *args)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert __import__("re").search(match, err), err


def test_tree_unknown_suffix_and_missing_file(tmp_path, cli):
    bad = tmp_path / "m.txt"
    bad.write_text("x")
    assert cli("tree", bad)[0] == 2
    code, _, err = cli("tree", tmp_path / "absent.json")
    assert code == 2 and "no such file" in err


def test_tree_from_events_with_an_empty_cell_names_the_file(tmp_path, cli):
    # Robot 0 always plays noise, the others repel: no (noise, noise) conflict exists.
    strategy = [[1.0, 0.0, 0.0]] + [[0.0, 0.0, 1.0]] * 3
    log = synthesize(robots=4, trials=1, horizon=600, seed=1, strategy=strategy)
    path = tmp_path / "one.csv"
    write_events(log, path)
    for cmd, what in (
        (["tree", path], "cell (noise, noise) has no uncensored events"),
        (["equilibria", path], "no usable events in 1 joint cell(s): (noise, noise)"),
    ):
        code, _, err = cli(*cmd)
        assert code == 2 and len(err.strip().splitlines()) == 1, err
        assert f"error: {path}: {what}" in err, err


def test_export_nfg_round_trip(tmp_path, cli):
    game = MatrixGame.symmetric([[-0.5, 2.0], [0.0, 1.0]], ["hawk", "dove"], name="HD")
    src = tmp_path / "hd.json"
    save_game(game, src)
    out = tmp_path / "hd.nfg"
    code, text, err = cli("export", src, "--out", out)
    assert code == 0, err
    assert "wrote" in text
    back = read_nfg(out)
    np.testing.assert_array_equal(back.A, game.A)
    np.testing.assert_array_equal(back.B, game.B)
    assert back.methods == ("hawk", "dove")
    # and the .nfg back to JSON; lctgames equilibria reads the .nfg directly
    code, _, err = cli("export", out, "--json", tmp_path / "again.json")
    assert code == 0, err
    code, text, err = cli("equilibria", out, "--json")
    assert code == 0, err
    assert len(json.loads(text)["equilibria"]) == 3


def test_export_from_events_payoff_game(tmp_path, cli, events):
    out = tmp_path / "pay.nfg"
    code, text, err = cli("export", events, "--game", "payoff", "--horizon", "300", "--out", out)
    assert code == 0, err
    assert read_nfg(out).shape == (3, 3)


def test_export_errors(tmp_path, cli):
    game = tmp_path / "g.json"
    save_game(MatrixGame.symmetric([[1.0]], ["a"]), game)
    code, _, err = cli("export", game)
    assert code == 2 and "nothing to do" in err
    code, _, err = cli("export", game, "-o", tmp_path / "nope" / "g.nfg")
    assert code == 2 and "does not exist" in err
    bad = tmp_path / "bad.nfg"
    bad.write_text('NFG 1 R "t" { "a" "b" }\n{ 2 2 }\n1 2')
    code, _, err = cli("export", bad, "--json", tmp_path / "o.json")
    assert code == 2 and "line 3" in err


def test_tree_schedule_from_events(cli, short_events, tmp_path):
    code, text, err = cli("tree", short_events, "--schedule", "3")
    assert code == 0, err
    assert "schedule of 3" in text and "per-cell means over all events" in text
    model = tmp_path / "m.json"
    model.write_text(json.dumps(PUCKS))
    code, _, err = cli("tree", model, "--schedule", "3")
    assert code == 2 and "--schedule applies to event logs" in err


def test_tree_latex_tables_and_derivation(cli, model_file):
    code, text, err = cli("tree", model_file, "--latex")
    assert code == 0, err
    assert text.count("\\begin{tabular}") == 3
    assert "\\begin{align*}" in text and "EI" in text
