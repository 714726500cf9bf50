"""Hostile inputs of the command line (issue 24): an ASCII locale, paths too long for the
OS or not UTF-8, Dask addresses where no scheduler answers, messages that would run over
many lines, and signals.  Each gets one line on stderr (or a correct result), never a
traceback, and leaves no file behind.  ``analysis/hostile_cli.py`` runs the full set."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from lctgames.cli import ASCII_SPELLINGS, shorten
from lctgames.errors import LctInputError
from lctgames.sweep.executor import dask_client

ROOT = Path(__file__).resolve().parent.parent
ASCII = {"LANG": "C", "LC_ALL": "C", "PYTHONUTF8": "0", "PYTHONCOERCECLOCALE": "0"}
UNICODE_GAME = {"methods": ["ρ-fast", "évite", "→ø"], "A": [[0, 3, 1], [1, 2, 0], [2, 0, 1]]}
LONG_NAME = "n" * 300  # one component beyond NAME_MAX (255)
LONG_PATH = "/".join(["d" * 200] * 25)  # beyond PATH_MAX (4096)


def lctgames(*argv, cwd, env=None, **kw) -> subprocess.Popen:
    full = {k: v for k, v in os.environ.items() if not k.startswith("LCTGAMES_")}
    full.update(PYTHONPATH=str(ROOT), MPLBACKEND="Agg", **(env or {}))
    return subprocess.Popen(
        [sys.executable, "-m", "lctgames", *map(str, argv)],
        cwd=cwd, env=full, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw,
    )  # fmt: skip


def one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err[-2000:]
    return lines[0]


# -- an ASCII locale --------------------------------------------------------------------------


def test_ascii_locale_prints_unicode_method_names_distinctly(tmp_path):
    (tmp_path / "uni.json").write_text(json.dumps(UNICODE_GAME, ensure_ascii=False), "utf-8")
    proc = lctgames("equilibria", "uni.json", "--json", cwd=tmp_path, env=ASCII)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert out.isascii()  # an ASCII terminal gets ASCII, not a UnicodeEncodeError
    doc = json.loads(out)  # and --json stays JSON (its own \u escapes)
    assert json.dumps(UNICODE_GAME["methods"])[1:-1] in json.dumps(doc)
    proc = lctgames("equilibria", "uni.json", cwd=tmp_path, env=ASCII)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0 and err == b"", err
    text = out.decode("ascii")  # every byte ASCII
    # symbols by their ASCII spelling, other letters escaped: the three names stay distinct
    assert "rho-fast" in text and "\\xe9vite" in text and "->\\xf8" in text
    head, dashes, *_ = text.splitlines()[1:]  # the game's columns stay aligned
    assert len(head) == len(dashes) and head.split() == ["rho-fast", "\\xe9vite", "->\\xf8"]


def test_demo_under_an_ascii_locale(tmp_path):
    proc = lctgames(
        "demo", "--data", "synthetic", "--agents", "6", "--trials", "3", "--minutes", "10",
        cwd=tmp_path, env=ASCII,
    )  # fmt: skip
    out, err = proc.communicate(timeout=180)
    assert proc.returncode == 0 and err == b"", err
    text = out.decode("ascii")
    assert "evolutionarily stable" in text and "rho = 0.1" in text and "\\u" not in text


def test_ascii_spellings_are_ascii():
    assert all(v.isascii() and not k.isascii() for k, v in ASCII_SPELLINGS.items())


# -- paths ------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [LONG_NAME + ".json", LONG_PATH + ".json"])
@pytest.mark.parametrize("command", ["equilibria", "check", "export", "tree", "build"])
def test_input_paths_too_long_for_the_os(cli, tmp_path, monkeypatch, command, bad):
    monkeypatch.chdir(tmp_path)
    name = bad if command != "build" else bad.replace(".json", ".csv")
    extra = {"build": ["--out", "g.json"], "export": ["--json"]}.get(command, [])
    code, out, err = cli(command, name, *extra)
    line = one_line(err)
    assert code == 2 and out == "" and line.startswith(f"lctgames {command}: error: ")
    assert len(line) < 400 and "characters" in line  # the path shown shortened
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("bad", [LONG_NAME, LONG_PATH])
@pytest.mark.parametrize(
    "argv, option, suffix",
    [
        (["build", "{log}"], "--out", ".json"),
        (["export", "{game}"], "--out", ".nfg"),
        (["tree", "{model}"], "--out", ".efg"),
        (["check", "{game}", "--agents", "20", "--rounds", "20", "--no-predict"], "--plot", ".png"),
        (["demo", "--data", "synthetic", "--agents", "4", "--trials", "2"], "--out", ".csv"),
        (["sweep", "{cfg}", "--workers", "0"], "--out", ".jsonl"),
        (["fit-density", "{dens}", "--bootstrap", "5"], "--plot", ".png"),
    ],
)
def test_output_paths_too_long_for_the_os(cli, files, tmp_path, argv, option, suffix, bad):
    before = sorted(os.listdir(tmp_path))
    argv = [a.format(**files) for a in argv]
    code, out, err = cli(*argv, option, str(tmp_path / (bad + suffix)))
    line = one_line(err)
    assert code == 2 and out == "" and option in line and len(line) < 400
    assert sorted(os.listdir(tmp_path)) == before


def test_a_path_with_a_byte_that_is_not_utf8(files, tmp_path):
    bad = os.fsdecode(b"g\xff.json")  # as argv holds it: a surrogate escape
    proc = lctgames("build", files["log"], "--out", bad, cwd=tmp_path)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0 and err == b"", err
    assert b"wrote g\xff.json" in out  # the name as the user typed it, byte for byte
    assert (tmp_path / bad).exists()
    proc = lctgames("equilibria", bad, "--json", cwd=tmp_path)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0 and json.loads(out), err


def test_inputs_whose_names_hold_a_byte_that_is_not_utf8(files, tmp_path):
    # pyarrow encodes file names as UTF-8: such a name is read through Python's open
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    log = tmp_path / os.fsdecode(b"\xfflog.csv")
    log.write_bytes(files["log"].read_bytes())
    rows = ["trial,robot,t,x,y,method"]
    for k in range(21):  # robot a passes robot b
        rows += [f"1,a,{k * 0.5},{k * 0.4},0,noise", f"1,b,{k * 0.5},4,0.1,repel"]
    poses = tmp_path / os.fsdecode(b"\xffposes.csv")
    poses.write_text("\n".join(rows) + "\n")
    table = pa.table(
        {c: [r.split(",")[i] for r in rows[1:]] for i, c in enumerate(rows[0].split(","))}
    )
    table = table.set_column(0, "trial", table["trial"].cast(pa.int64()))
    for c in ("t", "x", "y"):
        table = table.set_column(table.schema.get_field_index(c), c, table[c].cast(pa.float64()))
    pq.write_table(table, tmp_path / "p.parquet")
    (tmp_path / "p.parquet").rename(tmp_path / os.fsdecode(b"\xffp.parquet"))
    for argv in (
        ["build", log.name, "--out", "g.json"],
        ["detect", poses.name, "--radius", "1", "--out", "e.csv"],
        ["detect", os.fsdecode(b"\xffp.parquet"), "--radius", "1", "--out", "e2.csv"],
    ):
        proc = lctgames(*argv, cwd=tmp_path)
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0 and err == b"", (argv, err)
    assert (tmp_path / "g.json").exists()
    assert (tmp_path / "e.csv").read_text() == (tmp_path / "e2.csv").read_text()
    assert (tmp_path / "e.csv").read_text().count("\n") == 3  # header and both rows


def test_the_stream_writes_a_path_byte_back_as_that_byte(tmp_path):
    proc = lctgames("equilibria", os.fsdecode(b"missing\xff.json"), cwd=tmp_path, env=ASCII)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2 and b"missing\xff.json" in err and err.count(b"\n") == 1


# -- Dask addresses ---------------------------------------------------------------------------


def _server(greeting: bytes) -> str:
    """A TCP server that accepts and then says ``greeting`` (or nothing), forever."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    held = []

    def serve():
        while True:
            conn, _ = sock.accept()
            conn.sendall(greeting)
            held.append(conn)

    threading.Thread(target=serve, daemon=True).start()
    return f"tcp://127.0.0.1:{sock.getsockname()[1]}"


@pytest.mark.parametrize(
    "greeting, words",
    [(b"", "sent no Dask greeting within 0.5 s"),
     (b"SSH-2.0-OpenSSH_9.6\r\n", "is not a Dask scheduler")],
)  # fmt: skip
def test_a_server_that_does_not_speak_dask_is_refused_in_time(greeting, words, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr("lctgames.sweep.executor.CONNECT_SECONDS", 0.5)
    address = _server(greeting)
    t0 = time.perf_counter()
    with pytest.raises(LctInputError, match=words):
        dask_client(address)
    assert time.perf_counter() - t0 < 3


def test_nothing_listening_is_refused_at_once():
    pytest.importorskip("distributed")
    with pytest.raises(LctInputError, match="cannot connect to the Dask scheduler"):
        dask_client("tcp://127.0.0.1:1")


def test_a_dask_scheduler_passes_the_probe():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=0, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        client, owned = dask_client(cluster.scheduler_address)
        assert owned
        client.close()


def test_sweep_with_a_silent_scheduler_is_one_line(cli, files, monkeypatch, tmp_path):
    pytest.importorskip("distributed")
    monkeypatch.setattr("lctgames.sweep.executor.CONNECT_SECONDS", 0.5)
    address = _server(b"")
    out = tmp_path / "r.jsonl"
    t0 = time.perf_counter()
    code, _, err = cli("sweep", files["cfg"], "--scheduler", address, "--out", out)
    line = one_line(err)
    assert code == 2 and address in line and "sent no Dask greeting" in line
    assert time.perf_counter() - t0 < 30 and not out.exists()


# -- messages that would run over many lines --------------------------------------------------


def test_a_huge_field_is_shown_shortened(cli, files, tmp_path):
    text = files["log"].read_text().splitlines()
    cells = text[1].split(",")
    cells[4] = "x" * 200_000  # beyond the csv module's default field limit of 131 072
    bad = tmp_path / "field.csv"
    bad.write_text("\n".join([text[0], ",".join(cells), *text[2:]]) + "\n")
    code, _, err = cli("build", bad, "--out", tmp_path / "g.json")
    line = one_line(err)
    assert code == 2 and "field.csv" in line and "[200000 characters]" in line
    assert len(line) < 2000 and not (tmp_path / "g.json").exists()


def test_shorten_keeps_short_words_and_separators():
    assert shorten("a  b\n c") == "a b c"
    long = "y" * 201
    assert shorten(f"({long}, z)") == f"({'y' * 40}...{'y' * 20} [201 characters], z)"


def test_out_of_memory_and_other_multi_line_errors_are_one_line(cli, monkeypatch):
    import lctgames.cli.equilibria as eq

    messages = {
        MemoryError: "Unable to allocate 19.0 GiB for an array\nwith shape (80, 80, 400000)",
        OverflowError: "Python int too large to convert to C long\n(seed)",
        RecursionError: "maximum recursion depth exceeded\nwhile decoding a JSON array",
    }
    for kind, text in messages.items():

        def boom(args, kind=kind, text=text):
            raise kind(text)

        monkeypatch.setattr(eq, "run", boom)
        code, out, err = cli("equilibria", "x.json")
        line = one_line(err)
        assert code == 2 and out == "" and text.split("\n")[0] in line, line


def test_fit_density_on_huge_values_is_one_line(cli, tmp_path):
    dens = tmp_path / "huge.csv"
    rows = "".join(f"{n},{r * 1e300 * n}\n" for n in range(1, 7) for r in (1, 1.5))
    dens.write_text("size,value\n" + rows)
    code, out, err = cli("fit-density", dens, "--bootstrap", "20")
    assert "Warning" not in err and "overflow encountered" not in err
    if code == 0:  # a fit, and at most one note
        assert len(err.splitlines()) <= 1
    else:
        assert code == 2 and out == "" and "huge.csv" in one_line(err)


def test_numerical_warnings_of_a_successful_run_become_one_note(cli, monkeypatch, files):
    import numpy as np

    import lctgames.cli.equilibria as eq

    real = eq.run

    def noisy(args):
        with np.errstate(over="warn"):
            for _ in range(33):
                np.float64(1e308) * np.float64(10)  # noqa: B018 - the warning is the point
        return real(args)

    monkeypatch.setattr(eq, "run", noisy)
    code, out, err = cli("equilibria", files["game"])
    assert code == 0 and "Nash" in out
    assert one_line(err).startswith("lctgames equilibria: warning: 1 numerical warning")


def test_a_sweep_seed_too_large_for_a_c_int(cli, tmp_path):
    cfg = tmp_path / "big.toml"
    cfg.write_text('task = "synth-game"\nout = "b.jsonl"\nseed = ' + "9" * 30 + "\n[fixed]\n")
    code, _, err = cli("sweep", cfg, "--workers", "0", "--out", tmp_path / "b.jsonl")
    if code != 0:  # valid (run seeds derive from it) or refused in one line
        assert code == 2 and "seed" in one_line(err)


# -- signals ----------------------------------------------------------------------------------


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_leaves_no_output_and_no_temporary_file(
    tmp_path, files, sig, status, sigint_default
):
    work = tmp_path / "run"
    work.mkdir()
    # 40 replicates: about a minute on an idle machine (4 took about 6 s, too close to the
    # 4 s wait for the signal to be sure to find the run still going)
    argv = ["check", files["game"], "--agents", "300", "--rounds", "20000", "--replicates", "40",
            "--out", "t.csv", "--plot", "t.png"]  # fmt: skip
    proc = lctgames(*argv, cwd=work, start_new_session=True)
    time.sleep(4)  # imported and running (the run itself takes far longer)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    line = one_line(err.decode())
    assert line.startswith("lctgames check: ") and ("interrupted" in line or "SIGTERM" in line)
    assert os.listdir(work) == []  # no t.csv, no t.png, no .tmp file


LATE_SIGNAL = """
import atexit, os, signal, time

def _late():  # registered first, so it runs last: when lctgames' command is over
    os.kill(os.getpid(), signal.SIG{name})
    time.sleep(0.2)

atexit.register(_late)
"""


@pytest.mark.parametrize("name", ["INT", "TERM"])
def test_a_signal_after_the_command_finished_changes_nothing(tmp_path, files, name):
    """A signal during the interpreter's exit (here from an atexit callback) comes after
    the outputs were committed: the run still exits 0, quietly, its file whole."""
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(LATE_SIGNAL.format(name=name))
    env = {k: v for k, v in os.environ.items() if not k.startswith("LCTGAMES_")}
    env["PYTHONPATH"] = os.pathsep.join((str(site), str(ROOT)))
    out = tmp_path / "g.nfg"
    p = subprocess.run(
        [sys.executable, "-m", "lctgames", "export", files["game"], "--out", out],
        env=env, capture_output=True, text=True, timeout=120, start_new_session=True,
    )  # fmt: skip
    assert (p.returncode, p.stderr) == (0, ""), p.stderr[-2000:]
    assert out.read_text().startswith("NFG 1 R")


def test_the_documented_limits_are_the_code_s():
    from lctgames.cli import LONG_WORD
    from lctgames.sweep.executor import CONNECT_SECONDS

    text = " ".join((ROOT / "docs" / "cli.md").read_text(encoding="utf-8").split())
    assert f"waits at most {CONNECT_SECONDS:g} s for the connection" in text
    assert f"more than {LONG_WORD} characters without a space" in text
