"""A sweep's output: JSON Lines records appended one run at a time, and the manifest."""

from __future__ import annotations

import os
import platform
import stat
import warnings
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from lctgames.core.io import JSONTextError, parse_json
from lctgames.errors import LctInputError
from lctgames.sweep.keys import canonical_json
from lctgames.sweep.params import is_int

__all__ = [
    "MANIFEST_SUFFIX",
    "manifest_path",
    "scan_records",
    "existing_records",
    "read_records",
    "records_table",
    "RecordFile",
    "MemoryRecords",
]

MANIFEST_SUFFIX = ".manifest.json"


def manifest_path(out: str | Path) -> Path:
    """The manifest next to a sweep output: ``<out>.manifest.json``."""
    out = Path(out)
    return out.with_name(out.name + MANIFEST_SUFFIX)


def _record(line: bytes) -> dict | None:
    """The sweep record on one line, or None if it is no complete record."""
    try:
        rec = parse_json(line.decode("utf-8"))
    except (JSONTextError, UnicodeDecodeError):
        return None
    ok = isinstance(rec, dict) and isinstance(rec.get("params"), dict) and is_int(rec.get("seed"))
    return rec if ok else None


def scan_records(data: bytes, source: str):
    """Parse JSON Lines bytes; returns (records, bytes of complete lines, truncated?).

    A last line without its newline is a complete record when it parses as one (an
    editor or another tool may have dropped the newline): it is kept, and the bytes of
    complete lines include it.  Otherwise it is a line cut off mid-write (a crash): it
    is left out and ``truncated`` is true.
    """
    end = data.rfind(b"\n") + 1
    tail = data[end:]
    last = _record(tail) if tail.strip() else None
    records = []
    for lineno, line in enumerate(data[:end].split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        rec = _record(line)
        if rec is None:
            try:
                parse_json(line.decode("utf-8"))
            except (JSONTextError, UnicodeDecodeError) as exc:
                raise LctInputError(
                    f"{source}, line {lineno}: not a JSON record ({exc}); the sweep output "
                    "is corrupt beyond a truncated last line"
                ) from None
            raise LctInputError(
                f"{source}, line {lineno}: not a sweep record (needs 'params' and 'seed')"
            )
        records.append(rec)
    if last is not None:
        records.append(last)
        end = len(data)
    return records, end, end < len(data) and bool(tail.strip())


def existing_records(out: str | Path) -> list[dict]:
    """The records already in a sweep output (none if it does not exist yet).

    Raises
    ------
    LctInputError
        ``out`` exists but is no regular file (a device such as ``/dev/zero`` would be
        read without end, a FIFO would block), or is corrupt (:func:`scan_records`).
    """
    out = Path(out)
    try:
        st = os.stat(out)
    except FileNotFoundError:
        return []
    except OSError as exc:
        raise LctInputError(f"{out}: cannot use this path: {exc.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise LctInputError(f"{out}: not a regular file; a sweep writes its records to a file")
    return scan_records(out.read_bytes(), str(out))[0]


def read_records(path: str | Path) -> list[dict]:
    """The records of a sweep output, in the order they finished.

    A truncated last line (a crash mid-write) is ignored with a warning; the file is not
    modified (a resumed sweep repairs it).

    Raises
    ------
    LctInputError
        For a corrupt line other than the last, or a line that is not a sweep record.
    """
    path = Path(path)
    records, _, truncated = scan_records(path.read_bytes(), str(path))
    if truncated:
        warnings.warn(f"{path}: ignoring a truncated last line", stacklevel=2)
    return records


def _flatten(d: Mapping, prefix: str, out: dict) -> None:
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping) and v:
            _flatten(v, name + ".", out)
        else:
            out[name] = v


def records_table(records) -> dict[str, list]:
    """Sweep records as columns, for analysis and plots.

    Parameters
    ----------
    records : path or iterable of dict
        A sweep output file (read with :func:`read_records`) or its records.

    Returns
    -------
    dict of str to list
        One equally long list per field, in record order; nested tables become dotted
        names (``"params.agents"``, ``"result.n_ess"``; a result's ``{"ess": [...]}``
        stays a list value).  A field missing from a record is None there.

    Examples
    --------
    >>> t = records_table([{"params": {"n": 2}, "seed": 1, "result": {"k": 3}}])
    >>> t["params.n"], t["result.k"]
    ([2], [3])
    """
    if isinstance(records, str | os.PathLike):
        records = read_records(Path(records))
    rows = []
    for rec in records:
        flat: dict[str, Any] = {}
        _flatten(rec, "", flat)
        rows.append(flat)
    names = list(dict.fromkeys(k for row in rows for k in row))
    return {k: [row.get(k) for row in rows] for k in names}


def package_versions(extra: Iterable[str] = ()) -> dict:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in ("lctgames", "numpy", "scipy", "nashpy", *extra):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


class RecordFile:
    """The output file, opened for appends and locked against a second writer."""

    def __init__(self, path: Path):
        self.path = path
        self.fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_NONBLOCK, 0o644)
        if not stat.S_ISREG(os.fstat(self.fd).st_mode):  # replaced since it was checked
            os.close(self.fd)
            raise LctInputError(f"{path}: not a regular file; a sweep writes its records to a file")
        os.set_blocking(self.fd, True)
        try:
            import fcntl  # POSIX only: imported here so that other systems run without a lock
        except ImportError:  # pragma: no cover - not POSIX: no lock
            return
        else:
            try:
                fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(self.fd)
                raise LctInputError(
                    f"{path}: another sweep is writing to this file; wait for it or use "
                    "another --out"
                ) from None

    def load(self) -> tuple[list[dict], bool]:
        """Existing records; a truncated last line is cut off the file (returns True), and
        a complete last record missing its newline gets one (so the next append starts
        a line of its own)."""
        size = os.fstat(self.fd).st_size
        data = os.pread(self.fd, size, 0) if size else b""
        records, end, truncated = scan_records(data, str(self.path))
        if truncated:
            os.ftruncate(self.fd, end)
            os.fsync(self.fd)
        elif data and not data.endswith(b"\n"):
            os.write(self.fd, b"\n")
            os.fsync(self.fd)
        return records, truncated

    def append(self, record: dict) -> None:
        """Write one record as one line with a single write, then fsync."""
        line = (canonical_json(record) + "\n").encode("utf-8")
        n = os.write(self.fd, line)
        if n != len(line):  # disk full: the next resume drops this partial line
            raise OSError(f"{self.path}: short write ({n} of {len(line)} bytes)")
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)


class MemoryRecords:
    """Records kept in memory (:func:`lctgames.sweep.run_grid` without an output file): the
    interface of :class:`RecordFile`, nothing written."""

    def __init__(self) -> None:
        self.records: list[dict] = []

    def load(self) -> tuple[list[dict], bool]:
        return [], False

    def append(self, record: dict) -> None:
        self.records.append(record)

    def close(self) -> None:
        pass


def manifest_document(config, out, runs_total, sessions, records, status) -> dict:
    return {
        "format": "lctgames-sweep-manifest/1",
        "config_file": config.source,
        "config": config.raw,
        "task": config.task.name,
        "task_ref": config.task.ref
        or f"{config.task.func.__module__}:{config.task.func.__qualname__}",
        "out": str(out),
        "task_defaults": config.task.defaults,
        "grid_axes": {k: len(v) for k, v in config.grid.items()},
        "grid_points": config.points,
        "replicates": config.replicates,
        "runs": runs_total,
        "base_seed": config.base_seed,
        "seed_derivation": "SeedSequence(base_seed, spawn_key=(sha256 uint32 words of "
        "canonical params JSON..., replicate)).generate_state(1, uint64) >> 1",
        "records": records,
        "status": status,
        "started": sessions[0]["started"],
        "finished": sessions[-1].get("finished") if status == "complete" else None,
        "sessions": sessions,
    }


def previous_sessions(path: Path) -> list:
    if not path.is_file():  # none yet (or a FIFO or device: not read, replaced)
        return []
    try:
        old = parse_json(path.read_text(encoding="utf-8"))
        sessions = old.get("sessions", [])
        return sessions if isinstance(sessions, list) else []
    except (OSError, ValueError, AttributeError):  # JSONTextError and bad UTF-8 included
        return []
