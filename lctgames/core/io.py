"""Small file helpers: atomic writes, input files checked and JSON files read with errors
naming file and line, and results made into plain JSON data.

Every file the library writes goes through :func:`atomic_write_bytes`: the content is
written to a temporary file in the target's folder and moved over the target with
:func:`os.replace`, so a reader never sees a partly written file.  While a *stager* is
installed in :data:`STAGING` (the CLI's :class:`lctgames.cli.outputs.OutputPlan` installs
itself when a command activates it), writes to the paths it stages go to it instead
(written to their temporary file and committed together with the command's other outputs
at the end; see :mod:`lctgames.cli.outputs`).  The dependency runs one way: this module
knows only the small :class:`Stager` protocol.
"""

from __future__ import annotations

import contextvars
import json
import math
import os
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

from lctgames.errors import LctInputError

__all__ = [
    "arrow_can_open",
    "atomic_write_text",
    "atomic_write_bytes",
    "read_json_file",
    "require_file",
    "json_ready",
    "write_temp",
    "Stager",
    "STAGING",
]


def arrow_can_open(path: str | os.PathLike[str]) -> bool:
    """Whether pyarrow can open ``path`` by its name: it encodes names as UTF-8, which a
    name holding a byte that is not UTF-8 (a surrogate escape in Python) cannot be; such
    a file is read through Python's own ``open``."""
    try:
        os.fsdecode(path).encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


class Stager(Protocol):
    """What :func:`atomic_write_bytes` hands a write to while it is installed in
    :data:`STAGING` (for example an active :class:`lctgames.cli.outputs.OutputPlan`)."""

    def stages(self, path: str | os.PathLike[str]) -> bool:
        """Whether a write to ``path`` goes to this stager."""
        ...

    def write_bytes(self, path: str | os.PathLike[str], data: bytes) -> None:
        """Take ``data`` as the new content of ``path``."""
        ...


#: The stager the library's writes currently go through (None: write in place).
STAGING: contextvars.ContextVar[Stager | None] = contextvars.ContextVar(
    "lctgames_staging", default=None
)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_temp(folder: str | Path, name: str, data: bytes | None = None) -> Path:
    """Create a hidden temporary file ``.NAME.XXXX.tmp`` in ``folder`` and write ``data``.

    The file gets the usual mode of a new file (``0o666`` less the umask, where
    :func:`tempfile.mkstemp` would give ``0o600``) and its content is flushed to disk
    (``fsync``) so that a later :func:`os.replace` never exposes an empty file after a
    crash.  On any error the temporary file is removed and the error re-raised.

    Returns
    -------
    Path
        The temporary file (in ``folder``, so that replacing the target with it is atomic).
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=folder)
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            if data:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return Path(tmp)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder.

    The target either keeps its old content or gets the whole new content: a crash or
    an error never leaves a partly written file.  If a stager is installed in
    :data:`STAGING` (an active output plan) and stages ``path``, the write goes there
    instead (committed with the plan).
    """
    stager = STAGING.get()
    if stager is not None and stager.stages(path):
        stager.write_bytes(path, data)
        return
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    tmp = write_temp(folder, path.name, data)
    try:
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write_bytes`."""
    atomic_write_bytes(path, text.encode("utf-8"))


def read_json_file(
    path: str | Path, what: str = "file", error: type[Exception] | None = None
) -> Any:
    """Parse a JSON file; a missing, unreadable or malformed file raises ``error``
    (an :class:`lctgames.errors.LctInputError` subclass) naming the file and the line."""
    error = error or LctInputError
    path = require_file(path, what, error)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:  # removed since the check
        raise error(f"{path}: no such file") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text ({exc.reason})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{path}, line {exc.lineno}: not valid JSON: {exc.msg}") from None


def require_file(
    path: str | os.PathLike[str], what: str = "file", error: type[Exception] | None = None
) -> Path:
    """``path`` as a :class:`~pathlib.Path` if it names an existing file that is not a folder.

    Raises
    ------
    LctInputError
        (or ``error``, a subclass) ``"PATH: no such file"`` or ``"PATH: is a directory,
        expected a WHAT"``.
    """
    error = error or LctInputError
    p = Path(path)
    if p.is_dir():
        raise error(f"{p}: is a directory, expected a {what}")
    if not p.exists():
        raise error(f"{p}: no such file")
    return p


def json_ready(x: Any, where: str = "value") -> Any:
    """``x`` as plain JSON data: NaN and infinities become None (JSON null).

    Mappings (keys as strings), lists, tuples, NumPy arrays and scalars are converted
    recursively; ``None``, bools, ints, floats and strings are kept.

    Raises
    ------
    TypeError
        For anything else, naming ``where`` (e.g. ``result.trace[3]``).

    Examples
    --------
    >>> import numpy as np
    >>> json_ready({"x": np.array([1.0, np.nan]), "n": np.int64(3), "t": (np.inf,)})
    {'x': [1.0, None], 'n': 3, 't': [None]}
    """
    # A NumPy value exists only once NumPy is imported: looked up, not imported, so that
    # the command line's output plan (which imports this module) needs no NumPy.
    np = sys.modules.get("numpy")
    if isinstance(x, Mapping):
        return {str(k): json_ready(v, f"{where}.{k}") for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_ready(v, f"{where}[{i}]") for i, v in enumerate(x)]
    if np is not None and isinstance(x, np.ndarray):
        return json_ready(x.tolist(), where)
    if np is not None and isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if x is None or isinstance(x, bool | int | float | str):
        return x
    raise TypeError(f"{where}: {type(x).__name__} is not JSON data")
