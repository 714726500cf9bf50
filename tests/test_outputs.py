"""Output plans: checked before computing, staged, committed all or none (lctgames.cli.outputs)."""

from __future__ import annotations

import os

import pytest

from lctgames.cli.outputs import OutputPlan, active_plan, plan_outputs
from lctgames.core.io import atomic_write_text
from lctgames.errors import LctInputError


def listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_staged_writes_appear_only_at_commit(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.csv"
    b.write_text("old")
    with OutputPlan("t") as plan:
        plan.file(a, "--a", (".json",))
        plan.file(b, "--b", (".csv",))
        atomic_write_text(a, "A")  # the library's writer goes through the plan
        atomic_write_text(b, "B")
        assert not a.exists() and b.read_text() == "old"
    assert a.read_text() == "A" and b.read_text() == "B"
    assert listing(tmp_path) == ["a.json", "b.csv"]  # no temporary file left
    assert active_plan() is None


def test_an_error_leaves_every_target_as_it_was(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.csv"
    b.write_text("old")
    with pytest.raises(RuntimeError), OutputPlan("t") as plan:
        plan.file(a, "--a", (".json",))
        plan.file(b, "--b", (".csv",))
        atomic_write_text(a, "A")
        atomic_write_text(b, "B")
        raise RuntimeError("the computation failed")
    assert listing(tmp_path) == ["b.csv"] and b.read_text() == "old"


def test_a_failed_move_rolls_back_the_moves_already_made(tmp_path, monkeypatch):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text("old a")
    plan = OutputPlan("t").activate()
    plan.file(a, "--a", (".json",))
    plan.file(b, "--b", (".json",))
    atomic_write_text(a, "new a")
    atomic_write_text(b, "new b")
    real = os.replace
    calls = []

    def flaky(src, dst):
        calls.append(dst)
        if str(dst) == str(b):
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", flaky)
    with pytest.raises(LctInputError) as info:
        plan.commit()
    monkeypatch.setattr(os, "replace", real)
    msg = str(info.value)
    assert msg.startswith(f"--b {b}: cannot write: No space left on device")
    assert ".tmp" not in msg and "no output of this command was written" in msg
    assert a.read_text() == "old a" and not b.exists()
    assert listing(tmp_path) == ["a.json"]


@pytest.mark.parametrize("kind", ["same", "hardlink", "symlink", "dotted"])
def test_an_input_is_never_an_output(tmp_path, kind):
    src = tmp_path / "log.csv"
    src.write_text("trial\n1\n")
    out = {
        "same": src,
        "hardlink": tmp_path / "copy.csv",
        "symlink": tmp_path / "link.csv",
        "dotted": tmp_path / "sub" / ".." / "log.csv",
    }[kind]
    if kind == "hardlink":
        os.link(src, out)
    if kind == "symlink":
        out.symlink_to(src)
    if kind == "dotted":
        (tmp_path / "sub").mkdir()
    with pytest.raises(LctInputError, match="is also the input file"):
        plan_outputs("t", inputs={"EVENTS": src}, files={"--out": (out, (".csv",))})
    assert src.read_text() == "trial\n1\n" and active_plan() is None
    assert not [p for p in tmp_path.rglob("*.tmp")]


def test_paths_that_are_not_regular_files_are_refused(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    (tmp_path / "dir.csv").mkdir()
    cases = [
        (fifo, "is a FIFO"),
        (tmp_path / "dir.csv", "is a directory"),
        (tmp_path / "nodir" / "x.csv", f"folder {tmp_path / 'nodir'} does not exist"),
        (tmp_path / "x.txt", "unknown file type '.txt': expected a .csv or .jsonl file"),
        (tmp_path / "x", "file name without an extension"),
        ("", "expected a file name"),
    ]
    for path, fragment in cases:
        plan = OutputPlan("t")
        with pytest.raises(LctInputError) as info:
            plan.file(path, "--out", (".csv", ".jsonl"))
        plan.abort()
        assert fragment in str(info.value) and str(info.value).startswith("--out"), path
    with pytest.raises(LctInputError, match="is a device"):
        OutputPlan("t").file("/dev/null", "--out", None)


def test_two_outputs_may_not_be_one_file(tmp_path):
    plan = OutputPlan("t")
    plan.file(tmp_path / "a.json", "--json", (".json",))
    with pytest.raises(LctInputError, match="is also the output of --json"):
        plan.file(tmp_path / "." / "a.json", "--out", (".json",))
    plan.abort()
    assert listing(tmp_path) == []


def test_a_symlink_is_written_through(tmp_path):
    real = tmp_path / "run-7.csv"
    real.write_text("old")
    link = tmp_path / "latest.csv"
    link.symlink_to(real.name)
    with OutputPlan("t") as plan:
        plan.file(link, "--out", (".csv",))
        atomic_write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    other = tmp_path / "data.json"
    other.write_text("{}")
    (tmp_path / "bad.csv").symlink_to(other.name)
    with pytest.raises(LctInputError, match="symbolic link to .*another type"):
        OutputPlan("t").file(tmp_path / "bad.csv", "--out", (".csv",))


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_folder_and_read_only_file(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(LctInputError, match="cannot write in its folder"):
            OutputPlan("t").file(ro / "x.csv", "--out", (".csv",))
    finally:
        ro.chmod(0o700)
    locked = tmp_path / "locked.csv"
    locked.write_text("keep")
    locked.chmod(0o400)
    with pytest.raises(LctInputError, match="read-only"):
        OutputPlan("t").file(locked, "--out", (".csv",))


def test_write_failures_name_the_users_path(tmp_path, monkeypatch):
    out = tmp_path / "g.json"
    plan = OutputPlan("t").activate()
    plan.file(out, "--out", (".json",))

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device", "/somewhere/.g.json.abc.tmp")

    monkeypatch.setattr("builtins.open", full)
    with pytest.raises(LctInputError) as info:
        atomic_write_text(out, "x")
    monkeypatch.undo()
    plan.abort()
    assert str(info.value) == f"--out {out}: cannot write: No space left on device"


def test_output_folder_collects_every_file_and_is_removed_if_it_was_made(tmp_path):
    folder = tmp_path / "figs" / "new"
    plan = OutputPlan("figures").activate()
    plan.folder(folder, "--out")
    assert folder.is_dir()
    atomic_write_text(folder / "a.pdf", "pdf")
    atomic_write_text(folder / "a.png", "png")
    assert sorted(p.name for p in folder.iterdir() if not p.name.startswith(".")) == []
    plan.abort()
    assert not (tmp_path / "figs").exists()
    with OutputPlan("figures") as plan:
        plan.folder(folder, "--out")
        atomic_write_text(folder / "a.pdf", "pdf")
    assert listing(folder) == ["a.pdf"]
    (tmp_path / "file").write_text("x")
    with pytest.raises(LctInputError, match="exists and is not a folder"):
        OutputPlan("figures").folder(tmp_path / "file", "--out")


def test_unstaged_outputs_are_only_checked(tmp_path):
    out = tmp_path / "sweep.jsonl"
    with OutputPlan("sweep") as plan:
        plan.file(out, "--out", (".jsonl",), staged=False)
        assert not plan.stages(out)
        atomic_write_text(out, "line\n")  # written at once (an append-only log)
        assert out.read_text() == "line\n"
    assert listing(tmp_path) == ["sweep.jsonl"]


def test_the_folder_is_proved_writable_before_computing(tmp_path, monkeypatch):
    import lctgames.cli.outputs as outputs

    def denied(folder, name, data=None):
        raise PermissionError(13, "Permission denied", str(folder / f".{name}.x.tmp"))

    monkeypatch.setattr(outputs, "write_temp", denied)  # the plan's probe of the folder
    with pytest.raises(LctInputError) as info:
        plan_outputs("t", files={"--out": (tmp_path / "x.csv", (".csv",))})
    expected = f"--out {tmp_path / 'x.csv'}: cannot write in its folder: Permission denied"
    assert str(info.value) == expected
    assert active_plan() is None


def test_plans_do_not_nest(tmp_path):
    with OutputPlan("outer") as outer:
        outer.file(tmp_path / "a.json", "--a", (".json",))
        with pytest.raises(RuntimeError, match="'outer' is still active"):
            OutputPlan("inner").activate()
    assert active_plan() is None and listing(tmp_path) == []


def test_a_plan_is_the_stager_of_core_io_while_it_is_active(tmp_path):
    from lctgames.core.io import STAGING

    out = tmp_path / "a.json"
    assert STAGING.get() is None
    with OutputPlan("t") as plan:
        plan.file(out, "--out", (".json",))
        assert STAGING.get() is plan and active_plan() is plan
        atomic_write_text(out, "{}")
        assert not out.exists()  # staged by the plan, not written in place
    assert STAGING.get() is None and out.read_text() == "{}"


def test_core_io_writes_through_any_stager(tmp_path):
    from lctgames.core.io import STAGING

    class Recorder:
        def __init__(self):
            self.got = {}

        def stages(self, path):
            return str(path).endswith(".staged")

        def write_bytes(self, path, data):
            self.got[str(path)] = data

    rec = Recorder()
    token = STAGING.set(rec)
    try:
        atomic_write_text(tmp_path / "x.staged", "s")
        atomic_write_text(tmp_path / "y.txt", "t")
        assert active_plan() is None  # a stager that is not an output plan
    finally:
        STAGING.reset(token)
    assert rec.got == {str(tmp_path / "x.staged"): b"s"}
    assert listing(tmp_path) == ["y.txt"] and (tmp_path / "y.txt").read_text() == "t"
