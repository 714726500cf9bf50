"""A sweep's output: JSON Lines records appended one run at a time, and the manifest."""

from __future__ import annotations

import json
import os
import platform
import warnings
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from lctgames.errors import LctInputError
from lctgames.sweep.keys import canonical_json
from lctgames.sweep.params import is_int

__all__ = [
    "MANIFEST_SUFFIX",
    "manifest_path",
    "scan_records",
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


def scan_records(data: bytes, source: str):
    """Parse JSON Lines bytes; returns (records, bytes of complete lines, truncated?)."""
    end = data.rfind(b"\n") + 1
    truncated = end < len(data)
    records = []
    for lineno, line in enumerate(data[:end].split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise LctInputError(
                f"{source}, line {lineno}: not a JSON record ({exc}); the sweep output is "
                "corrupt beyond a truncated last line"
            ) from None
        if (
            not isinstance(rec, dict)
            or not isinstance(rec.get("params"), dict)
            or not is_int(rec.get("seed"))
        ):
            raise LctInputError(
                f"{source}, line {lineno}: not a sweep record (needs 'params' and 'seed')"
            )
        records.append(rec)
    return records, end, truncated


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
        names (``"params.robots"``, ``"result.n_ess"``; a result's ``{"ess": [...]}``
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
        self.fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o644)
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
        """Existing records; a truncated last line is cut off the file (returns True)."""
        size = os.fstat(self.fd).st_size
        data = os.pread(self.fd, size, 0) if size else b""
        records, end, truncated = scan_records(data, str(self.path))
        if truncated:
            os.ftruncate(self.fd, end)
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
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
        sessions = old.get("sessions", [])
        return sessions if isinstance(sessions, list) else []
    except (OSError, ValueError, AttributeError):
        return []
