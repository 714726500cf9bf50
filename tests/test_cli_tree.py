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
    assert code == 0 and again == text  # the log's own horizon: the same tree


def _without_horizon(src, dst):
    """``src`` (a CSV log) with its horizon column removed, written to ``dst``."""
    rows = src.read_text().splitlines()
    k = rows[0].split(",").index("horizon")
    dst.write_text(
        "\n".join(",".join(c for i, c in enumerate(r.split(",")) if i != k) for r in rows) + "\n"
    )
    return dst


def test_tree_horizon_is_the_trees_and_a_shorter_tree_is_built_from_the_log(cli, events):
    # the log's conflicts run to 300 s; the tree of 60 s is built from its stationary model
    code, text, err = cli("tree", events, "--horizon", "60", "--json")
    assert code == 0, err
    short = json.loads(text)
    assert short["horizon"] == 60 and short["log_horizon"] == 300
    assert short["tree"] is not None and short["tree"]["nodes"] > 1
    code, text, err = cli("tree", events, "--json")
    assert code == 0, err
    full = json.loads(text)
    assert full["horizon"] == 300 and full["tree"] is None  # too large: stationary paths
    # the same model at both horizons: K*u = (T / L) u scales with T
    np.testing.assert_allclose(
        np.array(short["reduction"]["reduced_A"]) * 5, full["reduction"]["reduced_A"], rtol=1e-12
    )
    assert any("only measures its intervals" in n for n in short["notes"])


def test_log_horizon_is_the_logs_own(cli, events):
    # --log-horizon acts as the horizon column: 60 s would cut the log's conflicts
    code, text, err = cli("tree", events, "--log-horizon", "60")
    assert code == 2 and text == ""
    assert "--log-horizon 60" in err and "field 'resolved'" in err and ", line " in err
    assert len(err.splitlines()) == 1
    code, text, err = cli("tree", events, "--log-horizon", "400", "--horizon", "60", "--json")
    assert code == 0, err
    data = json.loads(text)
    assert data["log_horizon"] == 400 and data["horizon"] == 60


def test_log_without_horizon_column_keeps_the_old_meaning_of_horizon(cli, events, tmp_path):
    bare = _without_horizon(events, tmp_path / "bare.csv")
    code, text, err = cli("tree", bare)
    assert code == 2 and "no 'horizon' column" in err
    assert "--horizon T" in err and "--log-horizon T_LOG" in err
    # --horizon alone closes the last intervals too (as scripts rely on) ...
    code, old, err = cli("tree", bare, "--horizon", "300", "--json")
    assert code == 0, err
    code, new, err = cli("tree", bare, "--log-horizon", "300", "--horizon", "300", "--json")
    assert code == 0, err
    a, b = json.loads(old), json.loads(new)
    assert a["reduction"] == b["reduction"]
    assert any("also closes each robot's last passive interval" in n for n in a["notes"])
    # ... and a tree shorter than the log then names the option that separates them
    code, text, err = cli("tree", bare, "--horizon", "60")
    assert code == 2 and len(err.splitlines()) == 1
    assert "--log-horizon T_LOG" in err and "field 'resolved'" in err
    code, text, err = cli("tree", bare, "--log-horizon", "300", "--horizon", "60")
    assert code == 0, err


def test_model_out_exports_the_logs_cycle_model(cli, events, tmp_path):
    model = tmp_path / "model.json"
    code, text, err = cli("tree", events, "--horizon", "60", "--model-out", model, "--json")
    assert code == 0, err
    from_log = json.loads(text)
    written = json.loads(model.read_text())
    assert written["horizon"] == 300  # the log's task length
    code, text, err = cli("tree", model, "--horizon", "60", "--json")
    assert code == 0, err
    from_file = json.loads(text)
    for key in ("tree_A", "tree_B", "reduced_A", "reduced_B"):
        np.testing.assert_allclose(from_file["reduction"][key], from_log["reduction"][key])
    assert from_file["tree"] == from_log["tree"]


def test_tree_advice_for_a_tree_too_large_works_as_written(cli, events):
    import re

    code, text, err = cli("tree", events, "--max-nodes", "20000")
    assert code == 0, err
    advice = re.search(r"--horizon ([0-9.]+) or less fits \((\d+) conflicts", text)
    assert advice, text
    code, text, err = cli("tree", events, "--max-nodes", "20000", "--horizon", advice[1], "--json")
    assert code == 0, err
    data = json.loads(text)
    assert data["tree"] is not None and data["tree"]["nodes"] <= 20000
    assert data["tree"]["conflicts"][1] <= int(advice[2])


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


def test_tree_and_equilibria_say_why_their_games_differ_on_the_demo_log(cli, tmp_path):
    """Issue 24: the same log gave two K*u games with nothing saying why."""
    from lctgames.cli.common import load_event_log
    from lctgames.equilibria.nash import nash_equilibria
    from lctgames.events import cell_stats

    demo = tmp_path / "demo.csv"
    assert cli("demo", "--out", demo)[0] == 0
    code, tree_text, err = cli("tree", demo)
    assert code == 0, err
    code, eq_text, err = cli("equilibria", demo, "--game", "payoff")
    assert code == 0, err
    code, tree_json, _ = cli("tree", demo, "--json")
    code, eq_json, _ = cli("equilibria", demo, "--game", "payoff", "--json")
    tree, eq = json.loads(tree_json), json.loads(eq_json)
    # the documented relation, computed independently from the cell means: equilibria's
    # payoff game gives each robot its own cycle, tree's K*u one cycle per joint choice
    cells = cell_stats(load_event_log(demo))
    T = cells.horizon
    act, pas, cst = cells.mean_active, cells.mean_passive, cells.mean_cost
    own = act + pas
    shared = np.maximum((own + own.T) / 2, np.maximum(act, act.T))
    np.testing.assert_allclose(eq["game"]["A"], T / own * (pas - cst), rtol=1e-12)
    np.testing.assert_allclose(
        tree["reduction"]["reduced_A"], T / shared * (shared - act - cst), rtol=1e-12
    )
    # so their mixed equilibria differ, and both outputs say so and why
    gap = tree["measured_game"]
    diff = np.abs(np.array(tree["reduction"]["reduced_A"]) - eq["game"]["A"]).max()
    assert gap["max_abs_difference"] == pytest.approx(diff)
    assert eq["tree_model"]["max_abs_difference"] == pytest.approx(diff)
    mixed, model = (
        [e.p for e in nash_equilibria(MatrixGame.symmetric(A)).equilibria if e.symmetric]
        for A in (eq["game"]["A"], tree["reduction"]["reduced_A"])
    )
    assert float(np.abs(mixed[0] - model[0]).max()) > 0.1  # 0.672 vs 0.858 noise on the demo
    assert f"up to {diff:.4g}" in tree_text and f"up to {diff:.4g}" in eq_text
    assert "share one cycle" in tree_text and "share one cycle" in eq_text
    for x in (mixed[0], model[0]):
        assert f"noise {x[1]:.3f}" in tree_text


def test_every_command_names_the_option_for_a_log_without_a_horizon_column(cli, tmp_path):
    """The horizon column is optional (README): a game needs T, and the message says how."""
    log = tmp_path / "log.csv"
    write_events(synthesize(robots=4, trials=2, horizon=200, seed=3), log)
    bare = _without_horizon(log, tmp_path / "bare.csv")
    runs = {
        "build": ["--out", tmp_path / "g.json"],
        "equilibria": [],
        "export": ["--out", tmp_path / "g.nfg"],
        "check": ["--agents", "20", "--rounds", "50", "--no-predict"],
        "map": ["--vary", "rho=0.5", "--agents", "20", "--rounds", "50", "--workers", "0"],
    }
    for command, extra in runs.items():
        code, text, err = cli(command, bare, *extra)
        assert code == 2 and text == "", command
        assert err.count("\n") == 1 and "no 'horizon' column" in err, err
        assert "pass the task duration with --horizon T" in err, err
        code, text, err = cli(command, bare, *extra, "--horizon", "200")
        assert code == 0, (command, err)
    code, text, err = cli("tree", bare)
    assert code == 2 and "--horizon T" in err and "--log-horizon T_LOG" in err
