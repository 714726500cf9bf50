"""Sweep summaries: t-intervals against scipy, units of replication, grouping, bad input."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from lctgames.errors import LctInputError
from lctgames.sweep import get_task, parse_config, run_sweep
from lctgames.sweep.summary import summarize_sweep


def t_interval(x, confidence=0.95):
    """Student t interval for the mean, straight from scipy.stats.t."""
    x = np.asarray(x, dtype=float)
    n = x.size
    half = stats.t.ppf(0.5 + confidence / 2, n - 1) * x.std(ddof=1) / math.sqrt(n)
    return x.mean(), x.mean() - half, x.mean() + half


def make_records(seed=0, replicates=3):
    """Hand-made records of an unregistered task: grid a x b, fixed c, varying trials."""
    rng = np.random.default_rng(seed)
    recs = []
    for a in (10, 2):  # 2 sorts before 10 (numbers in numeric order)
        for b in ("y", "x"):
            for r in range(replicates):
                trials = 2 + r  # per-trial lists of different lengths per run
                recs.append(
                    {
                        "task": "hand-made",
                        "params": {"a": a, "b": b, "c": 7},
                        "replicate": r,
                        "seed": 100 + len(recs),
                        "result": {
                            "a": a,  # an echo of a parameter
                            "seed": int(rng.integers(1 << 30)),
                            "trials": trials,
                            "v": float(rng.normal(a, 1.0)),
                            "per": rng.normal(a, 2.0, trials).tolist(),
                            "flag": bool(rng.random() < 0.5),
                            "mix": [0.25 * r, 1 - 0.25 * r],  # per method, not per trial
                            "tab": {"u": float(rng.random()), "w": r},
                            "name": "text",
                        },
                        "wall_time": 0.1 * (r + 1),
                    }
                )
    return recs


def cell(summary, **params):
    (c,) = [c for c in summary.cells if c.params == params]
    return c


def test_intervals_match_scipy_per_run_and_pooled_per_trial():
    recs = make_records()
    s = summarize_sweep(recs)
    assert s.by == ("a", "b")  # the parameters that vary; c is fixed
    assert [tuple(c.params.values()) for c in s.cells] == [
        (2, "x"), (2, "y"), (10, "x"), (10, "y"),
    ]  # fmt: skip
    assert s.fields["v"] == "run" and s.fields["per"] == "trial"
    for c in s.cells:
        mine = [r for r in recs if {k: r["params"][k] for k in ("a", "b")} == c.params]
        assert c.runs == len(mine) == 3
        # per run: one observation per record
        v = [r["result"]["v"] for r in mine]
        f = c.fields["v"]
        assert (f.unit, f.count, f.missing) == ("run", 3, 0)
        assert (f.mean, f.ci_low, f.ci_high) == pytest.approx(t_interval(v), rel=1e-12)
        assert f.std == pytest.approx(np.std(v, ddof=1))
        # per trial: the trials of all runs pooled (2 + 3 + 4)
        per = np.concatenate([r["result"]["per"] for r in mine])
        f = c.fields["per"]
        assert (f.unit, f.count) == ("trial", 9)
        assert (f.mean, f.ci_low, f.ci_high) == pytest.approx(t_interval(per), rel=1e-12)
        # booleans: a proportion; tables: one field per entry
        assert c.fields["flag"].mean == pytest.approx(np.mean([r["result"]["flag"] for r in mine]))
        assert c.fields["tab.w"].mean == pytest.approx(1.0)
    # echoes, the seed and lists that are not per trial are left out by default
    assert set(s.left_out) == {"a", "seed", "trials", "mix"}
    assert not {"a", "seed", "trials", "mix", "name", "wall_time"} & set(s.fields)


def test_group_by_a_subset_pools_the_other_parameters():
    recs = make_records()
    s = summarize_sweep(recs, by="a", fields=["v", "per"])
    assert s.by == ("a",) and len(s.cells) == 2
    for c in s.cells:
        mine = [r for r in recs if r["params"]["a"] == c.params["a"]]
        assert c.runs == 6
        v = [r["result"]["v"] for r in mine]
        assert (c.fields["v"].count, c.fields["v"].ci_high) == (6, pytest.approx(t_interval(v)[2]))
        per = np.concatenate([r["result"]["per"] for r in mine])
        assert c.fields["per"].count == 18
        assert c.fields["per"].ci_low == pytest.approx(t_interval(per)[1])
    pooled = summarize_sweep(recs, by=(), fields="v")
    (only,) = pooled.cells
    assert only.runs == 12 and only.params == {}
    assert only.fields["v"].mean == pytest.approx(np.mean([r["result"]["v"] for r in recs]))


def test_named_fields_lists_per_run_element_by_element_and_record_fields():
    recs = make_records()
    s = summarize_sweep(recs, fields="mix,tab,wall_time,a")
    assert s.fields == {
        "mix[0]": "run", "mix[1]": "run", "tab.u": "run", "tab.w": "run",
        "wall_time": "run", "a": "run",
    }  # fmt: skip
    c = cell(s, a=2, b="x")
    assert c.fields["mix[0]"].mean == pytest.approx(0.25)  # 0, 0.25, 0.5
    assert c.fields["mix[1]"].ci_low == pytest.approx(t_interval([1, 0.75, 0.5])[1])
    assert c.fields["wall_time"].mean == pytest.approx(0.2)
    assert c.fields["a"].std == 0 and c.fields["a"].ci_low == c.fields["a"].ci_high == 2


def test_nulls_are_left_out_and_counted_never_averaged():
    recs = make_records()
    recs[0]["result"]["v"] = None  # a NaN in the run, written as null
    recs[1]["result"]["per"][0] = None
    recs[2]["result"]["per"] = None  # a whole list null: its 4 trials are missing
    s = summarize_sweep(recs, fields="v,per")
    c = cell(s, a=10, b="y")
    assert (c.fields["v"].count, c.fields["v"].missing) == (2, 0 + 1)
    assert c.fields["v"].mean == pytest.approx(
        np.mean([recs[1]["result"]["v"], recs[2]["result"]["v"]])
    )
    good = recs[0]["result"]["per"] + recs[1]["result"]["per"][1:]
    assert (c.fields["per"].count, c.fields["per"].missing) == (len(good), 1 + 4)
    assert c.fields["per"].mean == pytest.approx(np.mean(good))
    text = s.table()
    assert "null" in text.splitlines()[2]  # the column appears when there are nulls


def test_one_observation_has_no_interval_and_json_is_plain():
    recs = make_records(replicates=1)
    s = summarize_sweep(recs, fields="v")
    f = s.cells[0].fields["v"]
    assert f.count == 1 and math.isinf(f.ci_low) and math.isnan(f.std)
    d = s.to_dict()
    json.dumps(d, allow_nan=False)  # no NaN or infinity
    assert d["cells"][0]["fields"]["v"]["ci"] == [None, None]
    assert d["by"] == ["a", "b"] and d["fields"] == {"v": "run"}
    row = [ln for ln in s.table().splitlines() if ln.startswith("2 ")][0]
    assert row.rstrip().endswith("-")


@given(
    st.lists(
        st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=2, max_size=6),
        min_size=1,
        max_size=4,
    )
)
def test_any_cell_data_gives_scipy_interval(groups):
    recs = [
        {"params": {"g": g}, "seed": j, "result": {"x": x}}
        for g, xs in enumerate(groups)
        for j, x in enumerate(xs)
    ]
    s = summarize_sweep(recs, by="g")
    assert len(s.cells) == len(groups)
    for c in s.cells:
        xs = groups[c.params["g"]]
        f = c.fields["x"]
        m, lo, hi = t_interval(xs)
        assert f.count == len(xs)
        assert f.mean == pytest.approx(m, rel=1e-9, abs=1e-6)
        assert f.ci_low == pytest.approx(lo, rel=1e-9, abs=1e-6)
        assert f.ci_high == pytest.approx(hi, rel=1e-9, abs=1e-6)
        assert f.ci_low <= f.mean <= f.ci_high


def test_declared_per_trial_fields_beat_the_length_rule():
    """The patrol's steps_mean has one value per episode: with episodes == trials the
    length rule would take it for a per-trial list; the task's declaration does not."""
    rec = {
        "task": "patrol",
        "params": {"episodes": 2, "trials": 2},
        "seed": 1,
        "result": {"trials": 2, "steps_mean": [5.0, 7.0], "episode_steps": [[4, 6], [6, 8]]},
    }
    s = summarize_sweep([rec, {**rec, "seed": 2}])
    assert "steps_mean" in s.left_out and "steps_mean" not in s.fields
    assert s.fields == {"episode_steps[0]": "trial", "episode_steps[1]": "trial"}
    f = s.cells[0].fields["episode_steps[1]"]
    assert (f.count, f.mean) == (4, 7.0)
    undeclared = summarize_sweep([{**rec, "task": "someone-else"}])
    assert undeclared.fields["steps_mean"] == "trial"  # the length rule, as documented


@pytest.mark.parametrize(
    ("task", "params"),
    [
        ("maze", {"steps": 40, "agents": 2}),
        ("forage", {"minutes": 0.5, "agents": 2}),
        ("patrol", {"episodes": 2, "agents": 2, "max_episode_steps": 150}),
    ],
)
def test_simulator_tasks_declare_exactly_their_per_trial_lists(task, params):
    t = get_task(task)
    res = t.func({**t.defaults, **params, "trials": 5}, 5)  # 5: no other list is that long
    lists = {k for k, v in res.items() if isinstance(v, list) and len(v) == 5}
    assert set(t.per_trial) == lists


def test_a_real_sweep_groups_by_the_manifest_grid(tmp_path):
    config = parse_config(
        {
            "task": "maze",
            "seed": 3,
            "replicates": 2,
            "fixed": {"steps": 30, "trials": 2},
            "grid": {"agents": [2, 3], "selector": ["rnd"]},  # one value: still an axis
        }
    )
    out = tmp_path / "maze.jsonl"
    run_sweep(config, out=out, workers=0)
    s = summarize_sweep(out)
    assert s.by == ("agents", "selector") and len(s.cells) == 2
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    for c in s.cells:
        goals = [
            g
            for r in recs
            if r["params"]["agents"] == c.params["agents"]
            for g in r["result"]["goals"]
        ]
        f = c.fields["goals"]
        assert (f.unit, f.count) == ("trial", 4)
        assert (f.mean, f.ci_low, f.ci_high) == pytest.approx(t_interval(goals))
    assert {"agents", "trials", "steps", "seed"} <= set(s.left_out)


# ---------------------------------------------------------------------------------------
# bad input


def write_jsonl(path, records, tail=""):
    path.write_text("".join(json.dumps(r) + "\n" for r in records) + tail)
    return path


def test_library_errors_name_the_file_line_and_field(tmp_path):
    with pytest.raises(LctInputError, match="nothere.jsonl: no such file"):
        summarize_sweep(tmp_path / "nothere.jsonl")
    with pytest.raises(LctInputError, match="empty.jsonl: no sweep records"):
        summarize_sweep(write_jsonl(tmp_path / "empty.jsonl", []))
    recs = make_records()
    bad = tmp_path / "bad.jsonl"
    bad.write_text(json.dumps(recs[0]) + "\n{oops\n" + json.dumps(recs[1]) + "\n")
    with pytest.raises(LctInputError, match="bad.jsonl, line 2: not a JSON record"):
        summarize_sweep(bad)
    good = write_jsonl(tmp_path / "good.jsonl", recs)
    with pytest.raises(
        LctInputError, match="good.jsonl: unknown field 'nope'; numeric fields: .*per"
    ):
        summarize_sweep(good, fields="v,nope")
    with pytest.raises(LctInputError, match="field 'name' is not numeric"):
        summarize_sweep(good, fields="name")
    with pytest.raises(LctInputError, match="cannot group by 'd'.*parameters: a, b, c"):
        summarize_sweep(good, by="a,d")
    with pytest.raises(LctInputError, match="confidence"):
        summarize_sweep(good, confidence=1.0)


def test_cli_table_and_json(tmp_path, cli):
    path = write_jsonl(tmp_path / "res.jsonl", make_records())
    code, out, err = cli("sweep", "summarize", path)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith(f"{path}: 12 records of task hand-made, 4 cells (by a, b)")
    assert lines[2].split() == ["a", "b", "runs", "field", "unit", "n", "mean", "95%", "CI"]
    assert lines[3].split()[:6] == ["2", "x", "3", "v", "run", "3"]
    assert any("not shown" in ln and "mix" in ln for ln in lines)
    code, out, err = cli("sweep", "summarize", path, "--by", "b", "--fields", "per", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data == json.loads(json.dumps(summarize_sweep(path, by="b", fields="per").to_dict()))
    assert [c["fields"]["per"]["n"] for c in data["cells"]] == [18, 18]


def test_cli_warns_about_a_truncated_last_line(tmp_path, cli):
    recs = make_records()
    path = write_jsonl(tmp_path / "res.jsonl", recs[:4], tail=json.dumps(recs[4])[:30])
    code, out, err = cli("sweep", "summarize", path, "--fields", "v")
    assert code == 0
    assert "4 records" in out
    assert (
        err.strip() == f"lctgames sweep summarize: warning: {path}: ignoring a truncated last line"
    )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["summarize"], "summarize needs RESULTS"),
        (["summarize", "{d}/missing.jsonl"], "missing.jsonl: no such file"),
        (["summarize", "{d}/res.toml"], "expected a sweep's JSON Lines output"),
        (["summarize", "{d}/bad.jsonl"], "bad.jsonl, line 2: not a JSON record"),
        (["summarize", "{d}/empty.jsonl"], "empty.jsonl: no sweep records"),
        (["summarize", "{d}/res.jsonl", "--fields", "v,nope"], "unknown field 'nope'"),
        (["summarize", "{d}/res.jsonl", "--fields", "v,"], "--fields: expected comma-separated"),
        (["summarize", "{d}/res.jsonl", "--by", "zz"], "cannot group by 'zz'"),
        (["summarize", "{d}/res.jsonl", "--workers", "2"], "--workers applies to running"),
        (["summarize", "{d}/res.jsonl", "--dry-run"], "--dry-run applies to running"),
        (["{d}/cfg.json", "--json"], "--json applies to 'lctgames sweep summarize"),
        (["{d}/cfg.json", "{d}/res.jsonl"], "unexpected argument"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, cli, argv, message):
    write_jsonl(tmp_path / "res.jsonl", make_records(replicates=2))
    (tmp_path / "res.toml").write_text('task = "maze"\n')
    (tmp_path / "bad.jsonl").write_text('{"params": {}, "seed": 1}\nnot json\n')
    (tmp_path / "empty.jsonl").write_text("")
    (tmp_path / "cfg.json").write_text(json.dumps({"task": "equilibria-random"}))
    code, out, err = cli("sweep", *(a.format(d=tmp_path) for a in argv))
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and message in err, err


def test_cli_help_explains_both_forms_and_sweep_config_still_runs(tmp_path, cli):
    code, out, _ = cli("sweep", "--help")
    assert code == 0
    assert "lctgames sweep [-h] CONFIG" in out and "lctgames sweep summarize RESULTS" in out
    assert "--fields" in out and "--by" in out and "--workers" in out
    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps({"task": "equilibria-random", "grid": {"n": [2, 3]}}))
    code, out, err = cli("sweep", "--workers", "0", cfg, "--out", tmp_path / "r.jsonl")
    assert code == 0, err
    code, out, err = cli("sweep", "summarize", tmp_path / "r.jsonl", "--fields", "n_equilibria")
    assert code == 0, err
    assert out.splitlines()[0].endswith("2 cells (by n)")


def test_records_of_two_tasks_are_grouped_by_task_too():
    recs = [
        {"task": t, "params": {"n": n}, "seed": s, "result": {t + "_x": float(s)}}
        for t in ("one", "two")
        for n in (1, 2)
        for s in range(3)
    ]
    s = summarize_sweep(recs)
    assert s.by == ("task", "n") and s.tasks == ("one", "two")
    assert [tuple(c.params.values()) for c in s.cells] == [
        ("one", 1), ("one", 2), ("two", 1), ("two", 2),
    ]  # fmt: skip
    for c in s.cells:  # a field another task's records lack is absent, not missing
        assert list(c.fields) == [c.params["task"] + "_x"]
        assert c.fields[c.params["task"] + "_x"].missing == 0
