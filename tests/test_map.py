"""Convergence maps (lctgames.learning.convergence_map, ``lctgames map``): the grid parser, runs
through the sweep (records, resume, determinism), plots, and the CLI."""

import json
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from lctgames.errors import LctInputError
from lctgames.figures.map_plots import save_map_plot
from lctgames.games.examples import hawk_dove
from lctgames.learning.convergence import check
from lctgames.learning.convergence_map import (
    Axis,
    auto_rounds,
    parse_axis,
    run_map,
    validate_axes,
    vary_parameters,
)
from lctgames.learning.learners import QLearner, StochasticFictitiousPlay
from lctgames.sweep import read_records

HD = hawk_dove(2, 3)
TINY = {"agents": 20, "rounds": 200, "replicates": 2, "workers": 0}

# ---------------------------------------------------------------------------
# the grid parser


def test_range_is_evenly_spaced_with_its_ends():
    ax = parse_axis("beta=0:0.2:5")
    assert ax == Axis("beta", (0.0, 0.05, 0.1, 0.15, 0.2), False, "beta=0:0.2:5")
    assert len(parse_axis("beta=0:1").values) == 5  # default number of points


def test_log_range_is_geometric_to_four_digits():
    ax = parse_axis("rho=0.005:0.8:6:log")
    v = np.array(ax.values)
    assert ax.log and v[0] == 0.005 and v[-1] == 0.8 and len(v) == 6
    ratios = v[1:] / v[:-1]
    assert np.allclose(ratios, (0.8 / 0.005) ** (1 / 5), rtol=1e-3)
    assert all(float(f"{x:.4g}") == x for x in v)
    assert len(parse_axis("tau=0.1:10:log").values) == 5


def test_lists_aliases_and_integer_ranges():
    assert parse_axis("epsilon=0.3,0.1").values == (0.3, 0.1)  # as written, in order
    assert parse_axis("epsilon=0.3,0.1").name == "beta"
    assert parse_axis("tau=1").name == "temperature"
    assert parse_axis("conflict-fraction=0.5,1").name == "conflict_fraction"
    assert parse_axis("agents=10:1000:3:log").values == (10.0, 100.0, 1000.0)
    assert parse_axis("rounds=100:300:3").values == (100.0, 200.0, 300.0)


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("rho", "missing PARAM="),
        ("rho=", "missing PARAM="),
        ("=0.1:1", "missing PARAM="),
        ("rho=a:1", "start 'a' is not a number"),
        ("rho=0.1:inf", "not a finite number"),
        ("rho=0.1:1:x", "not an integer"),
        ("rho=0.1:1:1", "must be 2.."),
        ("rho=0.8:0.1", "start must be smaller"),
        ("rho=0:0.8:log", "log-spaced range needs a start > 0"),
        ("rho=0.1:0.2:3:4:log", "two ends"),
        ("rho=0.1,0.1", "repeated"),
        ("rho=0.1,x", "not a number"),
        ("agents=2:4:10", "repeat as integers"),
        ("rho=0.1:0.1001:50", "too many for four significant digits"),
    ],
)
def test_bad_axes_are_one_line_errors(text, why):
    with pytest.raises(LctInputError, match="PARAM=a:b") as exc:
        parse_axis(text)
    assert why in str(exc.value) and "\n" not in str(exc.value)
    assert str(exc.value).startswith(f"--vary {text}:")


def test_valid_parameters_follow_the_learner():
    assert set(vary_parameters("q")) == {
        "rho", "gamma", "beta", "agents", "rounds", "conflict_fraction", "noise",
    }  # fmt: skip
    assert "temperature" in vary_parameters("q", choice="boltzmann")
    assert "beta" not in vary_parameters("q", choice="boltzmann")
    assert set(vary_parameters("sfp")) >= {"temperature", "w0"}
    assert "beta" not in vary_parameters("sfp")  # sfp's logit choice ignores it
    with pytest.raises(LctInputError, match="valid: rho, gamma, beta, agents"):
        validate_axes([parse_axis("temperature=0.1,1")], "q")
    with pytest.raises(LctInputError, match="'rho' is not a parameter of learner 'sfp'"):
        validate_axes([parse_axis("rho=0.1,1")], "sfp")


def test_values_out_of_range_and_conflicts_are_refused():
    with pytest.raises(
        LctInputError, match=r"--vary rho=0.5:1.5:3: rho must be a number in \(0, 1\]"
    ):
        validate_axes([parse_axis("rho=0.5:1.5:3")], "q")
    with pytest.raises(LctInputError, match="agents must be an integer >= 2, got 10.5"):
        validate_axes([parse_axis("agents=10.5,20")], "q")
    with pytest.raises(LctInputError, match="conflict_fraction must be a number in"):
        validate_axes([parse_axis("conflict_fraction=0:1:3")], "q")
    with pytest.raises(LctInputError, match="varied twice"):
        validate_axes([parse_axis("rho=0.1,0.2"), parse_axis("rho=0.3,0.4")], "q")
    with pytest.raises(LctInputError, match="also has a fixed value"):
        validate_axes([parse_axis("rho=0.1,0.2")], "q", {"rho": 0.5})
    axes = validate_axes([parse_axis("agents=10,20")], "q")
    assert axes[0].values == (10, 20) and all(isinstance(v, int) for v in axes[0].values)


def test_auto_rounds_span_the_settling_run():
    # run = M / (rho beta) = 2 / (0.005 * 0.1) = 4000 rounds: 5 runs
    assert auto_rounds(QLearner(rho=0.005, beta=0.1), 2) == 20_000
    assert auto_rounds(QLearner(rho=0.005, beta=0.1), 2, 0.5) == 40_000
    assert auto_rounds(QLearner(rho=0.8), 2) == 2000
    assert auto_rounds(StochasticFictitiousPlay(), 2) == 2000


# ---------------------------------------------------------------------------
# runs through the sweep


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("map") / "map.jsonl"
    cmap = run_map(HD, "q", ["rho=0.5,0.8", "agents=20"], seed=3, out=out, **TINY)
    return cmap, out


def test_tiny_map_writes_one_record_per_point(tiny):
    cmap, out = tiny
    records = read_records(out)
    assert len(records) == 2 == len(cmap.points)
    assert {r["task"] for r in records} == {"convergence-map"}
    assert [p.values for p in cmap.points] == [
        {"rho": 0.5, "agents": 20},
        {"rho": 0.8, "agents": 20},
    ]
    for p in cmap.points:
        r = p.result
        assert r["verdict"] in ("converged", "converged-elsewhere", "not-converged")
        assert math.isclose(sum(r["final_mix"]), 1.0)
        assert r["rounds"] == 200 and r["learner_params"]["rho"] == p.values["rho"]
        assert r["predicted"]["method"] == "frozen-mix-fixed-point"
        assert r["tv_to_nearest"] == pytest.approx(
            0.5 * np.abs(p.landing - np.array([2 / 3, 1 / 3])).sum()
        )


def test_a_point_is_the_check_run_with_its_seed(tiny):
    # the sweep passes the point's parameters and seed through unchanged
    cmap, _ = tiny
    p = cmap.points[1]
    res, _, _ = check(
        HD, QLearner(rho=0.8), agents=20, rounds=200, replicates=2, seed=p.seed,
        predict_rest_point=False,
    )  # fmt: skip
    assert res.final_mix == tuple(p.result["final_mix"])
    assert res.verdict == p.result["verdict"]


def test_rerun_resumes_without_recomputing(tiny):
    cmap, out = tiny
    before = out.read_bytes()
    again = run_map(HD, "q", ["rho=0.5,0.8", "agents=20"], seed=3, out=out, **TINY)
    assert again.sweep.ran == 0 and again.sweep.skipped == 2
    assert out.read_bytes() == before
    assert [p.result for p in again.points] == [p.result for p in cmap.points]
    # a grid that grows runs only the new point
    more = run_map(HD, "q", ["rho=0.5,0.8,0.65", "agents=20"], seed=3, out=out, **TINY)
    assert more.sweep.ran == 1 and more.sweep.skipped == 2
    assert len(read_records(out)) == 3
    assert [p.values["rho"] for p in more.points] == [0.5, 0.8, 0.65]


def test_same_seed_same_records_other_seed_other_runs(tiny, tmp_path):
    cmap, _ = tiny
    same = run_map(HD, "q", ["rho=0.5,0.8", "agents=20"], seed=3, out=tmp_path / "b.jsonl", **TINY)
    assert [(p.seed, p.result) for p in same.points] == [(p.seed, p.result) for p in cmap.points]
    other = run_map(HD, "q", ["rho=0.8", "agents=20"], seed=4, **TINY)
    assert other.points[0].seed != cmap.points[1].seed
    assert other.points[0].result["final_mix"] != cmap.points[1].result["final_mix"]


def test_plots_are_written(tiny, tmp_path):
    cmap, _ = tiny
    heat = save_map_plot(cmap, tmp_path / "heat.png")
    one = replace(cmap, axes=cmap.axes[:1])  # the agents axis has one value: a line
    line = save_map_plot(one, tmp_path / "line.png", "dove")
    pdf = save_map_plot(one, tmp_path / "line.pdf")
    for path in (heat, line):
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert pdf.read_bytes()[:4] == b"%PDF"
    three = replace(cmap, axes=(*cmap.axes, Axis("beta", (0.1,))))
    with pytest.raises(LctInputError, match="one or two varied parameters, got 3"):
        save_map_plot(three, tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_constant_step_q_lands_on_its_prediction_not_on_the_ess():
    """DESIGN.md §7: ε-greedy Q on Hawk-Dove settles well below the ESS (2/3 hawks) at
    large rho, where the frozen-mix fixed point predicts it."""
    cmap = run_map(HD, "q", ["rho=0.3,0.8"], agents=300, replicates=2, seed=5, workers=0)
    for p in cmap.points:
        r = p.result
        assert r["verdict"] == "converged-elsewhere"
        assert r["at_predicted"] and r["tv_to_predicted"] < r["tolerance"]
        assert r["tv_to_ess"] > 0.2
    hawks = [p.landing[0] for p in cmap.points]
    assert hawks[1] < hawks[0] < 2 / 3  # further off the ESS with the larger step
    assert "0.667 (ESS)" in cmap.table() and "converged-elsewhere" in cmap.table()


def test_library_refuses_bad_input():
    with pytest.raises(LctInputError, match="at least one --vary"):
        run_map(HD, "q", [], **TINY)
    with pytest.raises(LctInputError, match="seed must be an integer >= 0"):
        run_map(HD, "q", ["rho=0.5"], seed=-1, **TINY)
    with pytest.raises(LctInputError, match="agents must be an integer >= 2"):
        run_map(HD, "q", ["rho=0.5"], **{**TINY, "agents": 1})


# ---------------------------------------------------------------------------
# the command


@pytest.fixture
def hd_file(tmp_path):
    path = tmp_path / "hd.json"
    path.write_text(json.dumps(HD.to_dict()))
    return path


def test_cli_json_plot_and_resume(cli, hd_file, tmp_path):
    out, plot = tmp_path / "m.jsonl", tmp_path / "m.png"
    args = ["map", hd_file, "--vary", "rho=0.5,0.8", "--agents", 20, "--rounds", 200,
            "--replicates", 2, "--workers", 0, "--out", out, "--plot", plot]  # fmt: skip
    code, text, err = cli(*args, "--json")
    assert code == 0, err
    data = json.loads(text)
    assert data["ran"] == 2 and data["skipped"] == 0 and data["plot"] == str(plot)
    assert [p["values"]["rho"] for p in data["points"]] == [0.5, 0.8]
    for p in data["points"]:
        assert {"final_mix", "predicted", "tv_to_predicted", "verdict"} <= set(p)
    assert plot.stat().st_size > 20_000
    code, text, err = cli(*args)
    assert code == 0, err
    assert "resuming, 2 of 2 runs already recorded" in err
    assert "2 point(s): 2 already recorded, 0 ran" in text
    assert "share of hawk" in text and "0.667 (ESS)" in text


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--vary", "rho=0:1"], "rho must be a number in (0, 1], got 0.0"),
        (["--vary", "temperature=0.1,1"], "valid: rho, gamma, beta, agents"),
        (["--vary", "rho=0.1,0.2", "--rho", "0.3"], "also has a fixed value (--rho)"),
        (["--vary", "agents=10,20", "--agents", "30"], "also has a fixed value (--agents)"),
        (["--vary", "rho=0.1,0.2", "--method", "owl"], "choose one of hawk, dove"),
        (
            ["--vary", "rho=0.1", "--vary", "beta=0.1", "--vary", "agents=9", "--plot", "p.png"],
            "one or two varied parameters, got 3",
        ),  # fmt: skip
        (
            ["--vary", "rho=0.1", "--rounds", "many"],
            "--rounds: expected a whole number >= 1 or auto",
        ),
        (["--vary", "rho=0.1", "--plot", "p.gif"], "p.gif"),
    ],
)
def test_cli_errors_are_one_line_before_anything_runs(cli, hd_file, tmp_path, extra, message):
    out = tmp_path / "m.jsonl"
    code, text, err = cli("map", hd_file, "--out", out, *extra)
    assert code == 2 and message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


# ---------------------------------------------------------------------------
# what the README says about verdicts and the demo

README = Path(__file__).parent.parent / "README.md"


def _verdict_block() -> str:
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), flags=re.S)
    return next(b for b in blocks if "> hd.json" in b)


def test_readme_verdict_examples_give_their_verdicts(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    block = _verdict_block()
    for name, text in re.findall(r"echo '(.*?)' > (\S+)", block):
        (tmp_path / text).write_text(name)
    runs = re.findall(r"^lctgames (check .*?)\s+# (converged|converged-elsewhere|not-converged):",
                      block, flags=re.M)  # fmt: skip
    assert [v for _, v in runs] == ["converged", "converged-elsewhere", "not-converged"]
    for command, verdict in runs:
        # the prediction is evidence only: the verdict does not depend on it
        code, out, err = cli(*command.split(), "--no-predict", "--json")
        assert code == 0, err
        data = json.loads(out)
        assert data["verdict"] == verdict, command
        assert data["predicted"] is None and data["tv_to_predicted"] is None


def test_readme_demo_closing_line_holds():
    """The README quotes the demo's closing line on the default data (seed 0) and the
    check of that data: the default learner lands where the line says."""
    from lctgames.cli.demo import _default_learner_landing
    from lctgames.equilibria import nash_equilibria
    from lctgames.events.ei import cell_stats
    from lctgames.experiments.foraging import default_demo_events
    from lctgames.games.lct import lct_games

    text = " ".join(README.read_text().split())
    claim = re.search(r"ESS (noise \d+%, repel \d+%), the learner at (aggression \d+%, "
                      r"noise \d+%, repel \d+%)", text)  # fmt: skip
    assert claim, "the README no longer quotes the demo's closing line"
    game = lct_games(cell_stats(default_demo_events(seed=0))).neg_ei
    ess = [e.p for e in nash_equilibria(game).ess()]
    assert len(ess) == 1
    shown = ", ".join(f"{m} {x:.0%}" for m, x in zip(game.methods, ess[0], strict=True) if x > 0)
    assert shown == claim.group(1)
    line = _default_learner_landing(game, 0, ess)
    assert f"settle at {claim.group(2)} instead" in line
    res, _, _ = check(game, QLearner(), agents=1000, rounds=2000, replicates=2, seed=0)
    assert res.verdict == "converged-elsewhere" and res.at_predicted
    quoted = re.search(r"`converged-elsewhere` at aggression (\d\.\d+), noise (\d\.\d+), "
                       r"repel (\d\.\d+)", text)  # fmt: skip
    assert np.allclose(res.final_mix, [float(v) for v in quoted.groups()], atol=0.01)


def test_table_says_why_a_point_has_no_prediction_and_marks_blind_verdicts(tiny):
    cmap, _ = tiny
    p0, p1 = cmap.points
    unstable = {"mix": [1.0, 0.0], "stability": "unstable", "residual": 0.95}
    none = {**p0.result["predicted"], "mix": None, "ci": None, "candidates": [unstable]}
    blind = {"tolerance": 0.5, "min_separation": 0.2, "between": ["a", "b"]}
    points = (
        replace(p0, result={**p0.result, "predicted": none}),
        replace(p1, result={**p1.result, "discriminates": False, "power": blind}),
    )
    table = replace(cmap, points=points).table()
    rows = table.splitlines()
    assert rows[2].split()[:2] == ["0.5", "20"] and "none" in rows[2].split()
    assert rows[3].endswith("*")
    assert (
        "no prediction at rho = 0.5, agents = 20: none of the 1 rest point(s) found is "
        "stable ([1.000, 0.000] unstable, residual 0.95)" in table
    )
    assert "* the verdict's tolerance cannot tell its reference points apart" in table
    assert "no prediction" not in cmap.table()  # both real points were predicted


def test_plot_title_names_the_game_and_the_learner_even_when_the_game_has_no_name(tiny):
    import matplotlib.pyplot as plt

    from lctgames.figures.map_plots import map_figure

    cmap, _ = tiny
    one = replace(cmap, axes=cmap.axes[:1])
    unnamed = replace(one, game=replace(HD, name=""))  # a game file without a "name"
    for c, game in ((one, HD.name), (unnamed, "hawk–dove game")):
        fig = map_figure(c)
        title = fig.axes[0].get_title()
        plt.close(fig)
        assert title.startswith(f"{game}: stateless Q-learning"), title
