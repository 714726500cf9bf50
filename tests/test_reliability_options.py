"""One rule per kind of parameter, everywhere; sizes checked before anything is allocated.

Issue 10, stage 2: the rules of :mod:`lctgames.core.validation` behind the library's checks, the
CLI's option types and the sweep tasks' schemas; ``--seed`` non-negative for every
command; the magnitude bound on real inputs; the budgets of :mod:`lctgames.core.budget` (the
estimate and the limit in one line, before any allocation); trivial games in ``check``.
Each class is checked through the library and the CLI (exit 2, one stderr line naming
the option, field or key, no output file, inputs byte-identical).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.cli import build_parser, types
from lctgames.core import budget, validation
from lctgames.errors import LctInputError
from lctgames.events.synth import synthesize
from lctgames.games import MatrixGame, save_game
from lctgames.games.examples import hawk_dove
from lctgames.sweep import Param, get_task, task_names

RULES = {
    name: getattr(validation, name)
    for name in ("FINITE", "PROBABILITY", "LEARNING_RATE", "SHARE", "WEIGHT", "NON_NEGATIVE",
                 "POSITIVE", "COUNT", "NON_NEGATIVE_INT", "SEED")
}  # fmt: skip


def snapshot(folder):
    return {p: p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def fails_cleanly(cli, folder, argv, *fragments):
    """exit 2, nothing on stdout, one stderr line holding every fragment, no file changed."""
    before = snapshot(folder)
    code, out, err = cli(*map(str, argv))
    assert code == 2 and out == "", (code, out, err)
    assert err.count("\n") == 1 and err.startswith(f"lctgames {argv[0]}: error: "), err
    for f in fragments:
        assert f in err, err
    assert "Traceback" not in err and "Warning" not in err
    assert snapshot(folder) == before
    return err


# -- one rule, the same in the library and in the option types ----------------------------

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-2, 2),
    st.sampled_from([0.0, -0.0, 1.0, 1e100, -1e100, 1.0000001e100, 5e-324]),
)


@given(st.sampled_from(sorted(RULES)), NUMBERS, st.integers(-(10**30), 10**30))
def test_an_option_takes_exactly_what_the_library_takes(name, x, n):
    rule = RULES[name]
    value = n if rule.integer else x
    try:
        lib = rule.check("p", value)
    except LctInputError as exc:
        lib = exc
    try:
        opt = types.option(rule)(repr(value))
    except argparse.ArgumentTypeError as exc:
        opt = exc
    if isinstance(lib, LctInputError):
        assert isinstance(opt, argparse.ArgumentTypeError), (name, value, opt)
    else:
        assert opt == lib, (name, value, opt)
    if not rule.integer and isinstance(lib, float):
        assert math.isfinite(lib) and abs(lib) <= validation.MAX_MAGNITUDE * (1 + 1e-9)


def test_library_messages_name_the_parameter_and_the_range():
    with pytest.raises(LctInputError, match=r"^rho must be a number in \(0, 1\], got 0$"):
        validation.LEARNING_RATE.check("rho", 0)
    with pytest.raises(LctInputError, match=r"^agents must be an integer >= 1, got '3'$"):
        validation.COUNT.check("agents", "3")
    with pytest.raises(LctInputError, match="at most 1e\\+100 in magnitude"):
        validation.FINITE.check("offset", 1e300)
    with pytest.raises(LctInputError, match="at most 1e\\+100 in magnitude"):
        validation.FINITE.check("offset", 10**400)  # beyond the float range: no OverflowError
    with pytest.raises(LctInputError, match="must be a number"):
        validation.WEIGHT.check("weight", True)


def value_options():
    """(command, option, action) for every option of every command that takes a value."""
    subs = build_parser()._defaults["_subparsers"]
    for cmd, sp in subs.items():
        for act in sp._actions:
            if act.option_strings and act.nargs != 0 and act.dest != "help":
                yield cmd, act.option_strings[0], act


def test_no_option_parses_numbers_with_bare_int_or_float():
    # a bare int/float type would take nan, inf, -1 or 1e308 wherever the rule does not
    bare = [(c, o) for c, o, a in value_options() if a.type in (int, float)]
    assert bare == []


NUMERIC = [(c, o) for c, o, a in value_options() if getattr(a.type, "__name__", "") in
           ("number", "integer", "list")]  # fmt: skip


def test_every_numeric_option_of_every_command_is_covered():
    commands = {c for c, _ in NUMERIC}
    assert {"check", "tree", "forage", "maze", "paths", "patrol", "multiforage", "map",
            "fit-density", "demo", "equilibria", "build", "export",
            "sweep"} <= commands  # fmt: skip
    assert len(NUMERIC) > 60


@pytest.mark.parametrize("command,option", NUMERIC)
@pytest.mark.parametrize("text", ["nan", "-inf", "1e400", "abc", ""])
def test_every_numeric_option_refuses_non_numbers_in_one_line(
    cli, tmp_path, monkeypatch, command, option, text
):
    monkeypatch.chdir(tmp_path)
    # the option's type refuses the value while the arguments are parsed: before any
    # input is read, so no input needs to exist
    first = {"figures": [], "claims": ["check"]}.get(command, ["IN"])  # its positionals
    argv = [command, *first, option, text]
    fails_cleanly(cli, tmp_path, argv, f"{option}: expected ")


def seed_commands():
    return sorted({c for c, o, _ in value_options() if o == "--seed"})


def test_every_random_command_has_a_seed():
    assert {"check", "demo", "forage", "maze", "paths", "patrol", "multiforage", "map",
            "fit-density"} <= set(seed_commands())  # fmt: skip


@pytest.mark.parametrize("command", seed_commands())
@pytest.mark.parametrize("seed", ["-1", "-99999999999999999999", "1.5"])
def test_seed_is_a_non_negative_integer_for_every_command(cli, tmp_path, command, seed):
    line = "--seed: expected an integer >= 0" if seed != "1.5" else "--seed: expected an integer"
    fails_cleanly(cli, tmp_path, [command, "IN", "--seed", seed], line)


def test_library_seeds_are_non_negative_integers():
    from lctgames.learning.learners import QLearner
    from lctgames.learning.matching import simulate
    from lctgames.sim.foraging import ForagingConfig
    from lctgames.sim.foraging import simulate as forage
    from lctgames.sim.maze import MazeConfig, simulate_maze
    from lctgames.sim.multiforage import MultiForageConfig, run_teams
    from lctgames.sim.paths import PathConfig, simulate_paths
    from lctgames.sim.patrol import PatrolConfig, simulate_patrol

    runs = {
        "matching": lambda s: simulate(hawk_dove(), QLearner(), agents=4, rounds=2, seed=s),
        "synth": lambda s: synthesize(robots=2, horizon=600, seed=s),
        "forage": lambda s: forage(ForagingConfig(n_agents=2, minutes=0.05), "rnd", seed=s),
        "maze": lambda s: simulate_maze(MazeConfig(n_agents=2, steps=2), "rnd", seed=s),
        "paths": lambda s: simulate_paths(PathConfig(n_agents=2, runs=2), "rnd", seed=s),
        "patrol": lambda s: simulate_patrol(PatrolConfig(n_agents=2, episodes=1), "rnd", seed=s),
        "multiforage": lambda s: run_teams(
            MultiForageConfig(minutes=0.05), "local", 1, trials=1, train=0, evaluate=1, seed=s
        ),
    }
    for name, run in runs.items():
        for bad in (-1, True, "3"):  # an LctInputError, not numpy's ValueError/TypeError
            with pytest.raises(LctInputError, match="seed"):
                run(bad)
        assert run(3) is not None, name


# -- the same rules for the same parameter in every command --------------------------------


@pytest.mark.parametrize(
    "argv,line",
    [
        (["tree", "{model}", "--weight", "-1"], "--weight: expected a number >= 0"),
        (["build", "{log}", "--out", "g.json", "--weight", "-1"],
         "--weight: expected a number >= 0"),
        (["check", "{game}", "--rho", "0"], "--rho: expected a number in (0, 1]"),
        (["maze", "--rho", "0"], "--rho: expected a number in (0, 1]"),
        (["paths", "--rho", "0"], "--rho: expected a number in (0, 1]"),
        (["patrol", "--rho", "0"], "--rho: expected a number in (0, 1]"),
        (["map", "--rho", "0"], "--rho: expected a number in (0, 1]"),
        (["build", "{log}", "--out", "g.json", "--gain", "linear:0"], "--gain"),
        (["build", "{log}", "--out", "g.json", "--gain", "linear:-2"], "--gain"),
        (["build", "{log}", "--out", "g.json", "--gain", "power:0"], "--gain"),
        (["tree", "{model}", "--gain", "linear:0"], "--gain"),
        (["check", "{game}", "--beta", "1.5"], "--beta: expected a number in [0, 1]"),
        (["maze", "--beta", "-0.1"], "--beta: expected a number in [0, 1]"),
        (["multiforage", "--threshold", "2"], "--threshold: expected a number in [0, 1]"),
    ],
)  # fmt: skip
def test_the_same_parameter_has_the_same_rule_everywhere(
    cli, files, tmp_path, monkeypatch, argv, line
):
    monkeypatch.chdir(tmp_path)
    fails_cleanly(cli, tmp_path, [a.format(**files) for a in argv], line)


def test_gains_must_increase_in_the_library():
    from lctgames.games.gains import Gain

    for spec in ("linear:0", "linear:-2", "power:0", "affine:0,1", "linear:nan", "linear:1e300"):
        with pytest.raises(LctInputError):
            Gain.from_spec(spec)
    assert Gain.from_spec("linear:2")(np.array([3.0]))[0] == pytest.approx(6.0)


# -- finite but huge numbers: one clean line, no overflow warnings ------------------------


def test_huge_payoffs_costs_and_times_are_refused_naming_the_field(cli, files, tmp_path):
    game = tmp_path / "huge.json"
    game.write_text(json.dumps({"methods": ["a", "b"], "A": [[1, 1e300], [0, 1]]}))
    for command in ("check", "equilibria", "export"):
        extra = ["--out", tmp_path / "x.nfg"] if command == "export" else []
        fails_cleanly(cli, tmp_path, [command, game, *extra], "at most 1e+100 in magnitude")
    model = tmp_path / "huge-model.json"
    spec = json.loads(files["model"].read_text())
    model.write_text(json.dumps({**spec, "passive": [[3, 1e300], [3.5, 2]]}))
    fails_cleanly(cli, tmp_path, ["tree", model], str(model), "passive", "magnitude")
    log = tmp_path / "huge.csv"
    text = files["log"].read_text().splitlines()
    header = text[0].split(",")
    row = text[1].split(",")
    row[header.index("cost")] = "1e300"
    log.write_text("\n".join([text[0], ",".join(row), *text[2:]]) + "\n")
    fails_cleanly(cli, tmp_path, ["build", log, "--out", tmp_path / "g.json"], "cost", "line 2")


def test_huge_numbers_in_the_library(files):
    from lctgames.extensive.cycle_model import model_from_dict

    with pytest.raises(LctInputError, match=r"A\[0, 1\] must be at most 1e\+100"):
        MatrixGame([[1, 1e300], [0, 1]])
    spec = json.loads(files["model"].read_text())
    with pytest.raises(LctInputError, match="'weight' must be a number >= 0"):
        model_from_dict({**spec, "weight": -1}, "m.json")
    with pytest.raises(LctInputError, match="cost.*magnitude"):
        model_from_dict({**spec, "cost": [[0, 1e300], [0, 0]]}, "m.json")


# -- budgets: estimate and limit in the one line, before anything is allocated -------------


SIZES = [
    (["check", "{game}", "--replicates", "1e9"], "--replicates 1000000000", "memory"),
    (["check", "{game}", "--rounds", "1e12"], "--rounds 1000000000000", "memory"),
    (["check", "{game}", "--agents", "1e9"], "--agents 1000000000", "memory"),
    (["check", "{game}", "--agents", "1e300"], "--agents 1e+300", "memory"),
    (["tree", "{model}", "--horizon", "1e12"], "horizon 1e+12", "would take about"),
    (["forage", "--agents", "50", "--trials", "100000"], "--trials 100000", "memory"),
    (["forage", "--minutes", "10000", "--trials", "1000"], "--minutes 10000", "memory"),
    (["maze", "--steps", "1e12"], "--steps 1000000000000", "would take about"),
    (["paths", "--runs", "1e12"], "--runs 1000000000000", "memory"),
    (["patrol", "--episodes", "1e9"], "--episodes 1000000000", "would take about"),
    (["multiforage", "--trials", "10000", "--train", "100000"], "--trials 10000",
     "would take about"),
    (["multiforage", "--agents", "1-50", "--trials", "5000"], "--agents 1-50", "memory"),
    (["fit-density", "{dens}", "--bootstrap", "1e12"], "--bootstrap 1000000000000", "memory"),
    (["demo", "--data", "synthetic", "--trials", "1e9"], "--trials 1000000000", "memory"),
]  # fmt: skip


@pytest.mark.parametrize("argv,what,kind", SIZES)
def test_oversized_runs_stop_at_once_with_the_estimate_and_the_limit(
    cli, files, tmp_path, monkeypatch, argv, what, kind
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(budget.MEMORY_ENV, "8G")
    monkeypatch.delenv(budget.HOURS_ENV, raising=False)
    argv = [a.format(**files) for a in argv]
    err = fails_cleanly(cli, tmp_path, argv, what, "more than the limit of")
    assert kind in err
    if kind == "memory":
        assert "needs about" in err and "8 GB (LCTGAMES_MAX_MEMORY=8G)" in err
    else:
        assert "24 hours (the default)" in err


def test_library_runs_are_sized_before_they_allocate(monkeypatch):
    from lctgames.experiments.density import fit_density
    from lctgames.learning.learners import QLearner
    from lctgames.learning.matching import simulate
    from lctgames.sim.multiforage import MultiForageConfig, run_teams

    monkeypatch.setenv(budget.MEMORY_ENV, "1G")
    with pytest.raises(budget.BudgetError) as info:
        simulate(hawk_dove(), QLearner(), agents=10**9, rounds=10, replicates=3)
    assert info.value.kind == "memory" and info.value.estimate.bytes > 2**30
    with pytest.raises(budget.BudgetError):
        synthesize(robots=10**6, trials=10**4, horizon=1e6)
    with pytest.raises(budget.BudgetError):
        run_teams(MultiForageConfig(), "local", list(range(1, 51)), trials=10000, train=1)
    n = np.repeat(np.arange(1.0, 7.0), 3)
    with pytest.raises(budget.BudgetError, match="bootstrap"):
        fit_density(n, 2 * n + 1, bootstrap=10**12)


def test_budget_estimates_grow_with_every_size():
    base = budget.multiforage(1, [4], 5, 300, 10, 600)
    for bigger in (
        budget.multiforage(2, [4], 5, 300, 10, 600),
        budget.multiforage(1, [4, 8], 5, 300, 10, 600),
        budget.multiforage(1, [4], 10, 300, 10, 600),
        budget.multiforage(1, [4], 5, 600, 10, 600),
        budget.multiforage(1, [4], 5, 300, 10, 1200),
    ):
        assert bigger.seconds > base.seconds
    assert budget.bootstrap(2000, 50, 2).bytes > budget.bootstrap(1000, 50, 2).bytes
    # a huge integer is shown as a number, not as hundreds of digits
    assert "1e+300" in budget.matching(10**300, 1, 1, 2, budget.options("agents")).what


# -- sweep configs: every task's keys checked when the config loads ------------------------


def wrong_values(param: Param):
    """Values the parameter must refuse: a string for a number, out-of-range numbers."""
    rule = param.rule
    if isinstance(rule, validation.Rule):
        out = ["x", True, [1]]
        if rule.low is not None:
            out.append(rule.low - 1)
        if not rule.integer:
            out.append(1e300)
        else:
            out.append(1.5)
        return out
    return [12345] if "table" in param.what else [{"bogus": [1]}]


#: Keys a task needs in every config (no default).
REQUIRED = {"convergence-map": {"game": {"methods": ["h", "d"], "A": [[0, 3], [1, 2]]}}}

CASES = [
    (task, key, bad)
    for task in task_names()
    if get_task(task).params
    for key, param in get_task(task).params.items()
    for bad in wrong_values(param)
]


def test_every_task_declares_a_schema_a_check_and_an_estimate():
    for name in ("forage", "check", "maze", "patrol", "multiforage", "synth-game", "map"):
        if name not in task_names():
            continue
        task = get_task(name)
        assert task.params, name
        assert task.check is not None and task.estimate is not None, name
    assert len(CASES) > 80


@pytest.mark.parametrize("task,key,bad", CASES, ids=lambda v: str(v)[:20])
def test_sweep_configs_are_checked_against_the_task_schema(cli, tmp_path, task, key, bad):
    cfg = tmp_path / "c.json"
    fixed = {**REQUIRED.get(task, {}), key: bad}
    cfg.write_text(json.dumps({"task": task, "out": "r.jsonl", "fixed": fixed}))
    fails_cleanly(cli, tmp_path, ["sweep", cfg], f"{cfg}: key 'fixed.{key}'")
    assert not (tmp_path / "r.jsonl").exists()


def test_sweep_grid_values_and_combinations_name_the_key(cli, tmp_path):
    cfg = tmp_path / "g.toml"
    cfg.write_text(
        'task = "multiforage"\nout = "r.jsonl"\n[fixed]\ntrain = 0\n[grid]\n'
        "agents = [[1, 2], [2, 2]]\n"
    )
    fails_cleanly(cli, tmp_path, ["sweep", cfg], f"{cfg}: key 'grid.agents' = [2,2]", "repeat")
    cfg.write_text('task = "multiforage"\nout = "r.jsonl"\n[fixed]\ntrials = 5000\n')
    fails_cleanly(cli, tmp_path, ["sweep", cfg], str(cfg), "more than the limit")
    cfg.write_text('task = "multiforage"\nout = "r.jsonl"\nreplicates = 1000000000\n')
    fails_cleanly(cli, tmp_path, ["sweep", cfg, "--workers", "1e23"], "more than the limit")


# -- trivial games converge at once ------------------------------------------------------


@pytest.mark.parametrize(
    "A",
    [[[3.0]], [[0.0]], np.zeros((3, 3)).tolist(), [[2.0, 2.0], [2.0, 2.0]], [[1, 5], [1, 5]]],
    ids=["1x1", "1x1-zero", "all-zero", "constant", "same-per-opponent"],
)
def test_trivial_games_are_judged_converged(cli, tmp_path, A):
    from lctgames.learning.convergence import check
    from lctgames.learning.learners import QLearner

    game = MatrixGame(A)
    res, _, _ = check(game, QLearner(), agents=20, rounds=50, replicates=2, seed=1)
    assert res.verdict == "converged"
    path = tmp_path / "g.json"
    save_game(game, path)
    code, out, err = cli("check", path, "--agents", "20", "--rounds", "100", "--json")
    assert code == 0, err
    assert json.loads(out)["verdict"] == "converged"


def test_a_single_method_log_is_judged_converged(cli, tmp_path):
    path = tmp_path / "one.csv"
    rows = ["trial,robot,start,resolved,method,cost,opponent,opponent_method,horizon"]
    for t in (1, 2):
        for k in range(5):
            s = 10.0 * k
            rows.append(f"{t},r1,{s},{s + 1},noise,0.5,r2,noise,60")
            rows.append(f"{t},r2,{s},{s + 1},noise,0.5,r1,noise,60")
    path.write_text("\n".join(rows) + "\n")
    code, out, err = cli("check", path, "--agents", "10", "--rounds", "50", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["verdict"] == "converged" and doc["methods"] == ["noise"]
