"""Sweeps: resume after a real kill, truncated-line repair, Dask = local, seeds, errors."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lctgames.core.progress import ProgressBar, part
from lctgames.errors import LctInputError
from lctgames.sweep import (
    SweepAborted,
    canonical_json,
    expand_runs,
    get_task,
    load_config,
    manifest_path,
    parse_config,
    read_records,
    record_key,
    records_table,
    register_task,
    run_seed,
    run_sweep,
)
from lctgames.sweep.records import RecordFile

VOLATILE = ("wall_time", "finished")

# A task module outside the package, imported by the sweep through the config's
# ``imports`` key (as a user's own simulator would be).
SLOW_TASK = '''
import time

import numpy as np

from lctgames.sweep import register_task


@register_task("slow-square", defaults={"x": 0, "delay": 0.0})
def slow_square(params, seed):
    """x squared after a pause, plus a draw from the run's seed."""
    time.sleep(params["delay"])
    rng = np.random.default_rng(seed)
    return {"y": params["x"] ** 2, "draw": float(rng.random())}
'''


def stable(records):
    """Records as a set of canonical JSON with the fields that vary between reruns removed."""
    return {canonical_json({k: v for k, v in r.items() if k not in VOLATILE}) for r in records}


def write_config(path: Path, **data) -> Path:
    path.write_text(json.dumps(data))
    return path


@pytest.fixture
def task_dir(tmp_path):
    d = tmp_path / "tasks"
    d.mkdir()
    (d / "sweep_slow_task.py").write_text(SLOW_TASK)
    sys.path.insert(0, str(d))
    yield d
    sys.path.remove(str(d))
    sys.modules.pop("sweep_slow_task", None)


def live_group_members(pgid: int) -> list[int]:
    """Pids of the running (not zombie) processes of a process group."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2 :].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:
            pids.append(int(entry.name))
    return pids


def sweep_cli(*args, env_path=None, **kw):
    """``lctgames sweep ARGS`` in a new process; with ``env_path`` (a folder of the user's
    own task modules, imported through the config's ``imports``) ``--allow-code`` too."""
    env = dict(os.environ)
    if env_path is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(env_path), env.get("PYTHONPATH", "")])
        args = (*args, "--allow-code")
    return subprocess.Popen(
        [sys.executable, "-m", "lctgames", "sweep", *map(str, args)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def test_killed_sweep_resumes_to_the_records_of_a_clean_run(tmp_path, task_dir):
    cfg = write_config(
        tmp_path / "slow.json",
        task="slow-square",
        imports=["sweep_slow_task"],
        seed=7,
        replicates=2,
        fixed={"delay": 0.04},
        grid={"x": list(range(20))},
    )
    clean = tmp_path / "clean.jsonl"
    p = sweep_cli(cfg, "--out", clean, "--workers", "2", env_path=task_dir)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    clean_records = read_records(clean)
    assert len(clean_records) == 40

    out = tmp_path / "killed.jsonl"
    # Its own process group, to find its workers (and clean up whatever is left).
    p = sweep_cli(cfg, "--out", out, "--workers", "2", env_path=task_dir, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if out.exists() and out.read_bytes().count(b"\n") >= 6:
                break
            time.sleep(0.01)
        assert len(live_group_members(p.pid)) == 3  # the parent and two workers
        os.kill(p.pid, signal.SIGKILL)  # the parent only, as `kill -9 PID` does
        p.wait(timeout=10)
        assert p.returncode == -signal.SIGKILL
        # The orphaned workers notice and exit instead of running on.
        deadline = time.monotonic() + 5
        while live_group_members(p.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert live_group_members(p.pid) == []
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    partial = read_records(out)
    assert 6 <= len(partial) < 40, "the kill must land midway"
    assert manifest_path(out).exists()
    assert json.loads(manifest_path(out).read_text())["status"] == "running"

    p = sweep_cli(cfg, "--out", out, "--workers", "2", env_path=task_dir)
    text, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert f"{len(partial)} already recorded" in text
    assert f"{40 - len(partial)} ran" in text
    final = read_records(out)
    assert len(final) == 40
    assert len({record_key(r) for r in final}) == 40  # no duplicates
    assert stable(final) == stable(clean_records)
    man = json.loads(manifest_path(out).read_text())
    assert man["status"] == "complete"
    assert [s["status"] for s in man["sessions"]] == ["running", "complete"]
    assert man["sessions"][1]["skipped"] == len(partial)


def test_truncated_last_line_is_dropped_and_rerun(tmp_path):
    cfg = parse_config(
        {"task": "equilibria-random", "seed": 3, "grid": {"n": [2, 3, 4]}, "replicates": 2}
    )
    out = tmp_path / "r.jsonl"
    res = run_sweep(cfg, out=out, workers=0, log=lambda m: None)
    assert res.ran == 6 and res.complete
    clean = read_records(out)
    data = out.read_bytes()
    # A crash in the middle of writing the last record.
    cut = data.rstrip(b"\n").rfind(b"\n") + 1 + 25
    out.write_bytes(data[:cut])
    with pytest.warns(UserWarning, match="truncated last line"):
        assert len(read_records(out)) == 5
    notes = []
    res = run_sweep(cfg, out=out, workers=0, log=notes.append)
    assert any("truncated" in n for n in notes)
    assert (res.skipped, res.ran) == (5, 1)
    assert out.read_bytes().endswith(b"\n")
    assert stable(read_records(out)) == stable(clean)
    # A complete sweep reruns nothing.
    res = run_sweep(cfg, out=out, workers=0, log=notes.append)
    assert (res.skipped, res.ran) == (6, 0)
    assert len(read_records(out)) == 6


def test_corrupt_middle_line_is_an_error(tmp_path):
    out = tmp_path / "r.jsonl"
    out.write_text('{"params": {}, "seed": 1}\nnot json\n{"params": {}, "seed": 2}\n')
    with pytest.raises(LctInputError, match="line 2"):
        read_records(out)


def test_dask_local_cluster_gives_the_local_records(tmp_path):
    distributed = pytest.importorskip("distributed")
    cfg = parse_config(
        {
            "task": "synth-game",
            "seed": 11,
            "fixed": {"trials": 2, "minutes": 20},
            "grid": {"agents": [6, 10], "weight": [0.5, 1.0]},
            "replicates": 2,
        }
    )
    local = tmp_path / "local.jsonl"
    run_sweep(cfg, out=local, workers=2, log=lambda m: None)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        dask_out = tmp_path / "dask.jsonl"
        res = run_sweep(cfg, out=dask_out, scheduler=cluster.scheduler_address, log=print)
    assert res.backend.startswith("dask:") and res.complete
    assert len(read_records(dask_out)) == 8
    assert stable(read_records(dask_out)) == stable(read_records(local))
    versions = json.loads(manifest_path(dask_out).read_text())["sessions"][0]["versions"]
    assert versions["distributed"] == distributed.__version__


def test_seeds_do_not_depend_on_run_order_or_grid(tmp_path):
    a = parse_config({"task": "equilibria-random", "seed": 5, "grid": {"n": [2, 3]}})
    b = parse_config(
        {"task": "equilibria-random", "seed": 5, "grid": {"n": [4, 3, 2]}, "replicates": 2}
    )
    seeds_a = {canonical_json(r.params): r.seed for r in expand_runs(a)}
    seeds_b = {canonical_json(r.params): r.seed for r in expand_runs(b) if r.replicate == 0}
    assert all(seeds_b[k] == s for k, s in seeds_a.items())
    # Fixed or a one-value axis: the same run, the same seed.
    c = parse_config({"task": "equilibria-random", "seed": 5, "fixed": {"n": 3}})
    assert expand_runs(c)[0].seed == seeds_a['{"n":3}']
    # Replicates, points and base seeds all give distinct seeds.
    seeds = [r.seed for r in expand_runs(b)]
    assert len(set(seeds)) == len(seeds)
    assert run_seed(6, {"n": 3}, 0) != run_seed(5, {"n": 3}, 0)
    assert all(0 <= s < 2**63 for s in seeds)
    # Executing in another order (a pool of 2 vs one by one) gives the same records.
    serial, pooled = tmp_path / "s.jsonl", tmp_path / "p.jsonl"
    run_sweep(b, out=serial, workers=0, log=lambda m: None)
    run_sweep(b, out=pooled, workers=2, log=lambda m: None)
    assert stable(read_records(serial)) == stable(read_records(pooled))


def test_random_game_task_laws():
    # Every generic symmetric 2x2 game has one or two ESS; a nondegenerate game has an
    # odd number of equilibria (Shapley 1974).
    task = get_task("equilibria-random")
    for seed in range(40):
        two = task.func({"n": 2, "payoffs": "normal"}, seed)
        assert two["n_ess"] in (1, 2), seed
        for n in (3, 4):
            r = task.func({"n": n, "payoffs": "normal"}, seed)
            assert not r["degenerate"]
            assert r["n_equilibria"] % 2 == 1, (n, seed)
            assert r["n_pure_ess"] <= r["n_ess"] <= r["n_symmetric"] <= r["n_equilibria"]
    assert task.func({"n": 3, "payoffs": "uniform"}, 1) == task.func(
        {"n": 3, "payoffs": "uniform"}, 1
    )


def test_synth_game_task_recovers_the_true_ess_with_enough_data():
    task = get_task("synth-game")
    params = {**task.defaults, "agents": 8, "trials": 2, "minutes": 60}
    r = task.func(params, 4)
    assert r["events"] > 500 and r["ess_supports_match"]
    assert r["ess_error"] < 0.1
    true = r["true_ess"][0]
    assert sum(true.values()) == pytest.approx(1)
    assert r["methods"] == ["noise", "aggression", "repel"]
    assert task.func(params, 4) == r


def test_failed_runs_have_no_record_and_are_retried(tmp_path):
    calls = []

    @register_task("flaky-test", defaults={"x": 0})
    def flaky(params, seed):
        calls.append(params["x"])
        if params["x"] == 2 and calls.count(2) == 1:
            raise RuntimeError("first attempt fails")
        return {"x": params["x"], "arr": np.arange(2), "nan": float("nan")}

    cfg = parse_config({"task": "flaky-test", "grid": {"x": [1, 2, 3]}})
    out = tmp_path / "f.jsonl"
    notes = []
    res = run_sweep(cfg, out=out, workers=0, log=notes.append)
    assert (res.ran, len(res.failed)) == (2, 1) and not res.complete
    assert "first attempt fails" in res.failed[0][1]
    assert json.loads(manifest_path(out).read_text())["status"] == "incomplete"
    res = run_sweep(cfg, out=out, workers=0, log=notes.append)
    assert (res.skipped, res.ran, len(res.failed)) == (2, 1, 0)
    recs = read_records(out)
    assert sorted(r["result"]["x"] for r in recs) == [1, 2, 3]
    assert recs[0]["result"]["arr"] == [0, 1] and recs[0]["result"]["nan"] is None


def test_manifest_contents(tmp_path):
    cfg_path = tmp_path / "c.toml"
    cfg_path.write_text(
        'task = "equilibria-random"\nout = "o.jsonl"\nseed = 9\nreplicates = 3\n'
        '[grid]\nn = [2, 3]\npayoffs = ["normal", "uniform"]\n'
    )
    cfg = load_config(cfg_path)
    assert cfg.out == tmp_path / "o.jsonl"
    res = run_sweep(cfg, workers=0, log=lambda m: None)
    man = json.loads(res.manifest.read_text())
    assert man["runs"] == 12 and man["grid_points"] == 4 and man["base_seed"] == 9
    assert man["config"]["grid"]["n"] == [2, 3]
    assert man["status"] == "complete" and man["records"] == 12
    versions = man["sessions"][0]["versions"]
    assert set(versions) >= {"lctgames", "numpy", "scipy", "nashpy", "python"}
    assert versions["numpy"] == np.__version__
    assert man["started"] <= man["finished"]
    # A resumed session with a changed config shows up in the history.
    cfg_path.write_text(cfg_path.read_text().replace("[2, 3]", "[2, 3, 4]"))
    run_sweep(load_config(cfg_path), workers=0, log=lambda m: None)
    man = json.loads(res.manifest.read_text())
    assert [s["skipped"] for s in man["sessions"]] == [0, 12]
    assert man["sessions"][0]["config_sha256"] != man["sessions"][1]["config_sha256"]
    assert man["runs"] == man["records"] == 18


def test_second_writer_is_refused(tmp_path):
    out = tmp_path / "x.jsonl"
    first = RecordFile(out)
    try:
        with pytest.raises(LctInputError, match="another sweep"):
            RecordFile(out)
    finally:
        first.close()
    RecordFile(out).close()  # free again


def test_records_of_another_task_are_refused(tmp_path):
    out = tmp_path / "x.jsonl"
    run_sweep(parse_config({"task": "equilibria-random"}), out=out, workers=0, log=print)
    cfg = parse_config({"task": "synth-game", "fixed": {"minutes": 10}})
    with pytest.raises(LctInputError, match="records of task 'equilibria-random'"):
        run_sweep(cfg, out=out, workers=0, log=print)


def test_lazy_tasks_are_not_imported_until_used():
    code = (
        "import sys, lctgames.sweep as s; "
        "print(sorted(m for m in sys.modules if m.startswith(('lctgames.sim', "
        "'lctgames.learning.matching', 'lctgames.learning.convergence')))); print(s.task_names())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    mods, names = out.stdout.splitlines()
    assert mods == "[]"
    # a listing reads the same before and after the built-in tasks' modules are imported
    code = (
        "import lctgames.sweep as s; b = [t[:2] for t in s.task_listing()]; s.tasks(); "
        "print(b == [t[:2] for t in s.task_listing()])"
    )
    same = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert same.stdout.strip() == "True", same.stderr
    assert "forage" in names and "check" in names
    with pytest.raises(LctInputError, match="no_such_module"):
        get_task("lctgames.no_such_module:task")
    with pytest.raises(LctInputError, match="has no attribute 'no_such_task'"):
        get_task("lctgames.sweep:no_such_task")
    # A reference to a registered function keeps its declaration.
    task = get_task("lctgames.experiments.games:equilibria_random_task")
    assert task.defaults == get_task("equilibria-random").defaults
    assert task.func({"n": 2, "payoffs": "normal"}, 0)["n_ess"] in (1, 2)


BAD_CONFIGS = [
    ({"task": "no-such-task"}, "key 'task': unknown task 'no-such-task'"),
    ({"task": "equilibria-random", "grid": {"size": [2]}}, "key 'grid.size': unknown parameter"),
    ({"task": "equilibria-random", "fixed": {"size": 2}}, "key 'fixed.size': unknown parameter"),
    ({"task": "equilibria-random", "grid": {"n": 3}}, "key 'grid.n': a grid axis must be"),
    ({"task": "equilibria-random", "grid": {"n": []}}, "key 'grid.n': a grid axis must be"),
    ({"task": "equilibria-random", "grid": {"n": [2, 2]}}, "repeats the value 2"),
    ({"task": "equilibria-random", "seed": -1}, "key 'seed' must be an integer >= 0"),
    ({"task": "equilibria-random", "seed": "x"}, "key 'seed' must be an integer >= 0"),
    ({"task": "equilibria-random", "seed": 1.5}, "key 'seed' must be an integer >= 0"),
    ({"task": "equilibria-random", "replicates": 0}, "key 'replicates'"),
    ({"task": "equilibria-random", "grids": {}}, "unknown key 'grids'"),
    ({"grid": {}}, "missing key 'task'"),
    ({"task": "lctgames.sweep:nope"}, "has no attribute 'nope'"),
    ({"task": "equilibria-random", "imports": ["no_such_mod_xyz"]}, "key 'imports'"),
    ({"task": "equilibria-random", "fixed": {"n": 2}, "grid": {"n": [2]}}, "both fixed"),
]


@pytest.mark.parametrize(("data", "message"), BAD_CONFIGS)
def test_bad_config_exits_2_with_one_line(tmp_path, cli, data, message):
    cfg = write_config(tmp_path / "bad.json", out="o.jsonl", **data)
    code, out, err = cli("sweep", cfg)
    assert code == 2
    assert err.count("\n") == 1, err
    assert str(cfg) in err and message in err
    assert "Traceback" not in err
    assert not (tmp_path / "o.jsonl").exists()


def test_cli_file_errors_and_dry_run(tmp_path, cli):
    code, _, err = cli("sweep", tmp_path / "none.toml")
    assert code == 2 and "no such file" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("task = \n")
    code, _, err = cli("sweep", bad)
    assert code == 2 and "bad TOML" in err and err.count("\n") == 1
    cfg = write_config(tmp_path / "c.json", task="equilibria-random", grid={"n": [2, 3]})
    code, _, err = cli("sweep", cfg)
    assert code == 2 and "no output file" in err
    code, _, err = cli("sweep", cfg, "--out", tmp_path / "nodir" / "o.jsonl")
    assert code == 2 and "does not exist" in err
    out = tmp_path / "o.jsonl"
    code, text, _ = cli("sweep", cfg, "--out", out, "--dry-run")
    assert code == 0 and "2 runs" in text and "0 done, 2 pending" in text
    assert not out.exists()
    code, text, err = cli("sweep", cfg, "--out", out, "--workers", "0")
    assert code == 0, err
    assert "2 ran" in text
    code, text, _ = cli("sweep", cfg, "--out", out, "--dry-run")
    assert "2 done, 0 pending" in text
    code, _, err = cli("sweep", cfg, "--out", out, "--scheduler", "tcp://x:1", "--workers", "1")
    assert code == 2 and "--workers" in err


def test_example_config_is_valid():
    cfg = load_config(Path(__file__).parent.parent / "analysis" / "sweep_example.toml")
    assert cfg.task.name == "synth-game" and cfg.size == len(expand_runs(cfg)) > 1


def test_progress_bar(capsys):
    with ProgressBar("demo", enabled=False) as bar:
        bar(2, 4)
    assert capsys.readouterr().err == ""
    with ProgressBar("demo", enabled=True) as bar:
        bar(1, 4)  # a resumed count starts at 1
        bar(2, 4)
        bar.write("a note")
        bar(5, 4)  # capped at the total; the line ends
        bar(4, 4)  # a repeated final call draws nothing
    err = capsys.readouterr().err
    assert "a note\n" in err and "4/4" in err and "100%" in err and err.endswith("\n")
    assert err.count("4/4") == 1 and "demo" in err
    # one count over several phases
    calls = []
    for i in range(3):
        sub = part(lambda d, t: calls.append((d, t)), i, 3)
        sub(0, 10)
        sub(10, 10)
    assert calls == [(0, 30), (10, 30), (10, 30), (20, 30), (20, 30), (30, 30)]
    assert part(None, 0, 2) is None


def test_progress_flag_draws_the_bar(tmp_path, cli):
    cfg = write_config(tmp_path / "c.json", task="equilibria-random", grid={"n": [2, 3, 4]})
    code, _, err = cli("sweep", cfg, "--out", tmp_path / "o.jsonl", "--workers", "0", "--progress")
    assert code == 0 and "3/3" in err and "100%" in err
    code, _, err = cli("sweep", cfg, "--out", tmp_path / "o2.jsonl", "--workers", "0")
    assert "%" not in err  # not a terminal


def test_sigterm_stops_the_sweep_cleanly(tmp_path, task_dir):
    cfg = write_config(
        tmp_path / "slow.json",
        task="slow-square",
        imports=["sweep_slow_task"],
        fixed={"delay": 0.1},
        grid={"x": list(range(30))},
    )
    out = tmp_path / "t.jsonl"
    p = sweep_cli(cfg, "--out", out, "--workers", "2", env_path=task_dir, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        while not (out.exists() and out.read_bytes().count(b"\n") >= 2):
            assert time.monotonic() < deadline
            time.sleep(0.01)
        os.kill(p.pid, signal.SIGTERM)
        _, err = p.communicate(timeout=20)
        assert p.returncode == 143  # 128 + SIGTERM, as the command line says for SIGTERM
        assert err.strip().endswith("terminated (SIGTERM)") and "Traceback" not in err
        assert live_group_members(p.pid) == []
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    man = json.loads(manifest_path(out).read_text())
    assert man["status"] == "interrupted"
    assert 2 <= len(read_records(out)) < 30


@register_task("crash-test", defaults={"x": 0})
def crash_task(params, seed):
    if params["x"] == 3:
        os._exit(1)  # a segfault or the OOM killer, as the pool sees it
    return {"x": params["x"]}


def test_dead_worker_aborts_with_a_clear_error_and_keeps_records(tmp_path):
    cfg = parse_config({"task": "crash-test", "grid": {"x": [0, 1, 2, 3]}})
    out = tmp_path / "c.jsonl"
    with pytest.raises(SweepAborted, match="worker process died.*run 3"):
        run_sweep(cfg, out=out, workers=1, log=lambda m: None)
    assert sorted(r["result"]["x"] for r in read_records(out)) == [0, 1, 2]
    assert json.loads(manifest_path(out).read_text())["status"] == "interrupted"


def test_records_table(tmp_path):
    cfg = parse_config({"task": "equilibria-random", "grid": {"n": [2, 3]}, "replicates": 2})
    out = tmp_path / "t.jsonl"
    run_sweep(cfg, out=out, workers=0, log=lambda m: None)
    t = records_table(out)
    assert len(t["seed"]) == 4 and sorted(t["params.n"]) == [2, 2, 3, 3]
    assert all(isinstance(v, int) for v in t["result.n_ess"])
    assert {"task", "replicate", "result.degenerate", "wall_time"} <= set(t)


def test_scheduler_without_dask_is_an_input_error(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails
    cfg = parse_config({"task": "equilibria-random"})
    with pytest.raises(LctInputError, match=r"lctgames\[dask\]"):
        run_sweep(cfg, out=tmp_path / "o.jsonl", scheduler="tcp://127.0.0.1:1")
    assert not (tmp_path / "o.jsonl").exists()


def test_a_deprecated_task_parameter_name_warns_and_keeps_its_runs(tmp_path):
    """synth-game's ``robots`` is the old name of ``agents``: it still parses (one
    deprecation warning naming the new name), the task gets it as ``agents``, and the runs
    are keyed and seeded as written, so a sweep recorded with the old name resumes."""
    from lctgames.errors import LctDeprecationWarning

    old = {"task": "synth-game", "seed": 3, "fixed": {"trials": 1, "minutes": 5}}
    with pytest.warns(LctDeprecationWarning, match="'robots'.*write 'agents'"):
        cfg = parse_config({**old, "grid": {"robots": [3]}})
    out = tmp_path / "old.jsonl"
    first = run_sweep(cfg, out=out, workers=0, log=lambda m: None)
    assert first.ran == 1
    (rec,) = read_records(out)
    assert rec["params"]["robots"] == 3
    new = parse_config({**old, "grid": {"agents": [3]}})
    run_sweep(new, out=tmp_path / "new.jsonl", workers=0, log=lambda m: None)
    (rec_new,) = read_records(tmp_path / "new.jsonl")
    assert rec_new["params"] == {"trials": 1, "minutes": 5, "agents": 3}
    # the task got 3 robots under the old name (not the default 10)
    task = get_task("synth-game")
    direct = task.func({**task.defaults, "trials": 1, "minutes": 5, "agents": 3}, rec["seed"])
    assert json.loads(json.dumps(direct)) == rec["result"]
    with pytest.warns(LctDeprecationWarning):  # resumes: nothing left to run
        again = run_sweep(
            parse_config({**old, "grid": {"robots": [3]}}), out=out, workers=0, log=lambda m: None
        )
    assert (again.ran, again.skipped) == (0, 1)
    with pytest.raises(LctInputError, match="deprecated name of 'agents', also given"):
        parse_config({**old, "grid": {"robots": [3], "agents": [4]}})
