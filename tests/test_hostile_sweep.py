"""Hostile sweep configs and outputs (issue 28): a config is data, a grid is sized before
any point is visited, a dry run checks its output path, a last record without its newline
is a record, and a value of the wrong type in one record is said, not silently dropped.
"""

import json
import os
import re
import socket
import subprocess
import sys
import threading
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.core.budget import BudgetError
from lctgames.errors import LctInputError
from lctgames.sweep import get_task, parse_config, read_records, run_sweep
from lctgames.sweep.executor import CONNECT_SECONDS, scheduler_address
from lctgames.sweep.records import RecordFile, existing_records, scan_records
from lctgames.sweep.summary import summarize_sweep

# -- a config cannot run code without --allow-code ------------------------------------


def test_a_config_cannot_run_code_of_its_own(tmp_path, cli):
    marker = tmp_path / "touched"
    cfg = tmp_path / "evil.json"
    cfg.write_text(
        json.dumps(
            {
                "task": "subprocess:call",
                "out": "o.jsonl",
                "fixed": {"args": ["touch", str(marker)], "shell": False},
            }
        )
    )
    for argv in (("sweep", cfg), ("sweep", cfg, "--dry-run")):
        code, out, err = cli(*argv)
        assert code == 2 and err.count("\n") == 1, err
        assert "--allow-code" in err and str(cfg) in err and "subprocess:call" in err
    imports = tmp_path / "imports.json"
    imports.write_text(json.dumps({"task": "equilibria-random", "imports": ["os"]}))
    code, _, err = cli("sweep", imports, "--dry-run")
    assert code == 2 and "key 'imports'" in err and "--allow-code" in err
    assert not marker.exists() and not (tmp_path / "o.jsonl").exists()


def test_registered_tasks_and_lctgames_references_need_no_opt_in():
    assert get_task("equilibria-random").name == "equilibria-random"
    ref = get_task("lctgames.experiments.games:equilibria_random_task")
    assert ref.defaults == get_task("equilibria-random").defaults
    with pytest.raises(LctInputError, match="--allow-code"):
        get_task("os.path:join")
    # the opt-in lets a config name any function (it then takes any parameter)
    assert get_task("os.path:join", allow_code=True).func is os.path.join
    with pytest.raises(LctInputError, match="--allow-code"):
        parse_config({"task": "equilibria-random", "imports": ["json"]})
    parse_config({"task": "equilibria-random", "imports": ["json"]}, allow_code=True)


def test_allow_code_runs_the_users_task(tmp_path):
    # the opt-in does what it says: the user's own module is imported and its task runs
    (tmp_path / "my_tasks.py").write_text(
        "def double(params, seed):\n    return {'y': 2 * params['x']}\n"
    )
    cfg = tmp_path / "mine.json"
    cfg.write_text(json.dumps({"task": "my_tasks:double", "out": "o.jsonl", "grid": {"x": [1, 4]}}))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path])}
    cmd = [sys.executable, "-m", "lctgames", "sweep", str(cfg), "--workers", "0"]
    refused = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and "--allow-code" in refused.stderr
    ran = subprocess.run([*cmd, "--allow-code"], env=env, capture_output=True, text=True,
                         timeout=120)  # fmt: skip
    assert ran.returncode == 0, ran.stderr
    got = sorted(r["result"]["y"] for r in read_records(tmp_path / "o.jsonl"))
    assert got == [2, 8]


# -- grids are sized before a point is visited ----------------------------------------


@pytest.mark.parametrize(
    ("task", "axes", "length"),
    [
        ("convergence-map", ("beta", "gamma", "phi", "rho"), 1000),
        ("synth-game", ("agents", "trials", "minutes"), 1000),
    ],  # fmt: skip
)
def test_a_grid_too_large_to_list_is_refused_from_its_shape(task, axes, length, monkeypatch):
    monkeypatch.setenv("LCTGAMES_MAX_MEMORY", "1G")
    grid = {a: [2 + i for i in range(length)] for a in axes}
    if task == "convergence-map":
        grid = {a: [0.01 + 0.0009 * i for i in range(length)] for a in axes}
    start = time.process_time()
    with pytest.raises(BudgetError, match=re.escape(f"{length ** len(axes):.4g} run(s)")):
        parse_config({"task": task, "grid": grid}, "c.json")
    # refused from the axis lengths: the time of reading the axes, not of their product
    assert time.process_time() - start < 10


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(2, 60), min_size=1, max_size=30), st.data())
def test_the_duplicate_check_names_the_first_repeat(values, data):
    grid = {"n": values}
    first = next((v for i, v in enumerate(values) if v in values[:i]), None)
    if first is None:
        assert parse_config({"task": "equilibria-random", "grid": grid}).size == len(values)
    else:
        with pytest.raises(LctInputError, match=f"repeats the value {first}$"):
            parse_config({"task": "equilibria-random", "grid": grid})


def test_the_duplicate_check_is_linear():
    # 10^5 values were over 60 s with the quadratic check; the linear one is ~1 s of
    # per-value checks, whatever the repeat's position
    values = list(range(2, 100_002)) + [100_001]
    start = time.process_time()
    with pytest.raises(LctInputError, match="repeats the value 100001"):
        parse_config({"task": "equilibria-random", "grid": {"n": values}})
    assert time.process_time() - start < 20


# -- a dry run checks the output path -------------------------------------------------


def test_dry_run_refuses_a_device_a_fifo_and_a_folder(tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"task": "equilibria-random", "grid": {"n": [2, 3]}}))
    fifo = tmp_path / "fifo.jsonl"
    os.mkfifo(fifo)
    (tmp_path / "d.jsonl").mkdir()
    for out, message in [("/dev/zero", "/dev/zero"), (fifo, str(fifo)),
                         (tmp_path / "d.jsonl", "d.jsonl")]:  # fmt: skip
        # a subprocess with a timeout: reading /dev/zero or opening the FIFO would not end
        got = subprocess.run(
            [sys.executable, "-m", "lctgames", "sweep", str(cfg), "--out", str(out), "--dry-run"],
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert got.returncode == 2 and got.stderr.count("\n") == 1, got.stderr
        assert message in got.stderr and not got.stdout
    # the library's reader of an existing output refuses them too (it would not end)
    for out in ("/dev/zero", fifo):
        with pytest.raises(LctInputError, match="not a regular file"):
            existing_records(out)


# -- the last record without its newline ----------------------------------------------


def records_bytes(n: int) -> bytes:
    return b"".join(
        json.dumps({"task": "t", "params": {"i": i}, "seed": i, "result": {}}).encode() + b"\n"
        for i in range(n)
    )


@given(st.integers(1, 6), st.data())
def test_any_cut_keeps_exactly_the_complete_records(n, data):
    full = records_bytes(n)
    cut = data.draw(st.integers(0, len(full)))
    got, end, truncated = scan_records(full[:cut], "r.jsonl")
    lines = full[:cut].split(b"\n")
    whole = [json.loads(x) for x in lines[:-1]]
    try:  # a cut just before a newline leaves a complete record without it
        tail = [json.loads(lines[-1])] if lines[-1] else []
    except ValueError:
        tail = []
    assert got == whole + tail
    assert truncated == (bool(lines[-1]) and not tail)
    assert end == (cut if not truncated else cut - len(lines[-1]))


def test_resume_keeps_a_last_record_without_newline(tmp_path):
    cfg = parse_config({"task": "equilibria-random", "seed": 3, "grid": {"n": [2, 3, 4]}})
    out = tmp_path / "r.jsonl"
    run_sweep(cfg, out=out, workers=0, log=lambda m: None)
    clean = read_records(out)
    out.write_bytes(out.read_bytes().rstrip(b"\n"))  # an editor dropped the last newline
    assert read_records(out) == clean  # no "truncated" warning: it is a record
    notes = []
    res = run_sweep(cfg, out=out, workers=0, log=notes.append)
    assert (res.skipped, res.ran) == (3, 0) and not any("truncated" in n for n in notes)
    rf = RecordFile(out)
    try:
        assert rf.load() == (clean, False)
    finally:
        rf.close()
    assert out.read_bytes().endswith(b"}\n") and read_records(out) == clean


# -- a value of another type in one record --------------------------------------------


def test_one_string_value_is_left_out_and_said(tmp_path):
    records = [
        {"task": "t", "params": {"g": g}, "seed": i, "result": {"n_ess": g + i % 3}}
        for i in range(9)
        for g in (1, 2)
    ]
    records[4]["result"]["n_ess"] = "three"
    summary = summarize_sweep(records, by="g")
    for c in summary.cells:
        f = c.fields["n_ess"]
        rows = [r for r in records if r["params"]["g"] == c.params["g"]]
        nums = [r["result"]["n_ess"] for r in rows if not isinstance(r["result"]["n_ess"], str)]
        assert f.count == len(nums) and f.mean == pytest.approx(sum(nums) / len(nums))
    (note,) = summary.notes
    assert "n_ess" in note and "1 of 18" in note and "record 5" in note and '"three"' in note
    assert f"note: {note}" in summary.table()
    assert summary.to_dict()["notes"] == [note]


# -- a Dask scheduler address that is no scheduler ------------------------------------


class Server:
    """A TCP server on a free localhost port that says ``greeting`` (or nothing) to each
    connection and then keeps it open."""

    def __init__(self, greeting: bytes = b""):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.greeting, self.conns = greeting, []
        threading.Thread(target=self.serve, daemon=True).start()

    def serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.greeting:
                conn.sendall(self.greeting)

    def close(self):
        self.sock.close()
        for c in self.conns:
            c.close()


@pytest.mark.parametrize(
    ("greeting", "message"),
    [
        (b"", "sent no Dask greeting within"),  # accepts and never speaks (main: past 100 s)
        (b"HTTP/1.0 400 Bad Request\r\n\r\n", "is not a Dask scheduler"),  # main: "3.07 EiB"
        (None, "connection refused"),  # nothing listens (main: 11 s)
    ],
)
def test_a_server_that_is_no_scheduler_is_said_within_seconds(tmp_path, greeting, message):
    pytest.importorskip("distributed")
    if greeting is None:
        probe = socket.create_server(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()  # a port nothing listens on
        server = None
    else:
        server = Server(greeting)
        port = server.port
    cfg = parse_config({"task": "equilibria-random"})
    start = time.perf_counter()
    try:
        with pytest.raises(LctInputError, match=message):
            run_sweep(cfg, out=tmp_path / "o.jsonl", scheduler=f"127.0.0.1:{port}")
    finally:
        if server is not None:
            server.close()
    assert time.perf_counter() - start < 4 * CONNECT_SECONDS
    assert not (tmp_path / "o.jsonl").exists()


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("", "empty address"),
        ("10.0.0.5", "no port"),
        ("ucx://10.0.0.5:8786", "UCX"),
        ("http://localhost:8787", "web address"),
        ("gopher://x:1", "unknown scheme"),
        ("tcp://x:99999", "not a port number"),
        ("tcp://x:1/path", "not HOST:PORT"),
    ],
)
def test_addresses_no_scheduler_has_are_refused_by_what_they_lack(address, message):
    with pytest.raises(LctInputError, match=message):
        scheduler_address(address)


def test_scheduler_addresses_that_are_taken():
    assert scheduler_address("localhost:8786") == ("tcp", "localhost", 8786)
    assert scheduler_address("TLS://[::1]:9000") == ("tls", "::1", 9000)
    assert scheduler_address("inproc://10.0.0.5/1234/1") == ("inproc", "10.0.0.5/1234/1", None)
