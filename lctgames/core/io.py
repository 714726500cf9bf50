"""Small file helpers: atomic writes, input files checked, text and JSON read with errors
naming file and line, and results made into plain JSON data.

Every text file is read and written as UTF-8 whatever the locale (:func:`read_text_file`,
:func:`atomic_write_text`), so a file written under one ``LANG`` reads back under any
other.  JSON text is parsed by :func:`parse_json`, which bounds the nesting at
:data:`MAX_JSON_DEPTH` levels *before* a parser sees it (Python's parser recurses, and
pyarrow's crashes the process on a line nested 30 000 levels deep) and names the line of
an integer too long to convert; :func:`read_json_file` reads a JSON file with it.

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

import contextlib
import contextvars
import csv
import json
import math
import os
import re
import sys
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, Protocol

from lctgames.errors import LctInputError

__all__ = [
    "arrow_can_open",
    "atomic_write_text",
    "atomic_write_bytes",
    "MAX_JSON_DEPTH",
    "JSONTextError",
    "json_too_deep",
    "parse_json",
    "read_json_file",
    "read_text_file",
    "csv_fields_unbounded",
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


#: Deepest nesting of arrays and objects (or TOML arrays and tables) read from a file.
#: Real game, model, config and event files nest a few levels; the bound keeps every
#: parser (Python's recursive one, pyarrow's) far from its stack limit.
MAX_JSON_DEPTH = 256

# a JSON string (escapes included) or one bracket: brackets inside strings do not nest
_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]', re.DOTALL)


class JSONTextError(ValueError):
    """JSON text that cannot be read: what is wrong (``message``) and the 1-based
    ``line`` of the text where it is."""

    def __init__(self, message: str, line: int):
        super().__init__(message)
        self.message, self.line = message, line


def json_too_deep(text: str, limit: int = MAX_JSON_DEPTH) -> tuple[int, int] | None:
    """None if the arrays and objects of JSON text nest at most ``limit`` levels deep;
    otherwise their depth and the 1-based line where it first exceeds ``limit``.

    Brackets inside strings do not count.  Text with at most ``limit`` opening brackets
    in all cannot nest deeper, and is not scanned.

    >>> json_too_deep('{"a": [[1], "[[[["]}', limit=3) is None
    True
    >>> json_too_deep("[" * 5 + "]" * 5, limit=3)
    (5, 1)
    """
    if text.count("[") + text.count("{") <= limit:
        return None
    depth = deepest = line = 0
    for m in _JSON_TOKEN.finditer(text):
        c = m.group()
        if c == "[" or c == "{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if depth > limit and not line:
                    line = text.count("\n", 0, m.start()) + 1
        elif c == "]" or c == "}":
            depth -= 1
    return (deepest, line) if line else None


def parse_json(text: str) -> Any:
    """Parse JSON text whose nesting is at most :data:`MAX_JSON_DEPTH` levels deep.

    Raises
    ------
    JSONTextError
        Not JSON, nested deeper than the bound, or an integer with more digits than
        Python converts (naming the line of the text).
    """
    deep = json_too_deep(text)
    if deep is not None:
        depth, line = deep
        raise JSONTextError(
            f"arrays or objects nested {depth} levels deep; JSON data is read to a depth of "
            f"{MAX_JSON_DEPTH}",
            line,
        )
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise JSONTextError(f"not valid JSON: {exc.msg}", exc.lineno) from None
    except ValueError:  # int(): more digits than sys.get_int_max_str_digits()
        limit = sys.get_int_max_str_digits()
        m = re.search(rf"\d{{{limit + 1},}}", text)
        where = text.count("\n", 0, m.start()) + 1 if m else 1
        digits = len(m.group()) if m else limit + 1
        raise JSONTextError(
            f"an integer of {digits} digits: too large for any number here (at most "
            f"{limit} digits are read)",
            where,
        ) from None


def read_text_file(
    path: str | Path, what: str = "file", error: type[Exception] | None = None
) -> str:
    """The text of a file, decoded as UTF-8 (a byte-order mark is dropped) whatever the
    locale; a missing, unreadable or undecodable file raises ``error`` (an
    :class:`lctgames.errors.LctInputError` subclass) naming the file (and the line of a
    byte that is not UTF-8)."""
    error = error or LctInputError
    path = require_file(path, what, error)
    try:
        data = path.read_bytes()
    except FileNotFoundError:  # removed since the check
        raise error(f"{path}: no such file") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise error(f"{path}, line {line}: not UTF-8 text ({exc.reason})") from None


def read_json_file(
    path: str | Path, what: str = "file", error: type[Exception] | None = None
) -> Any:
    """Parse a JSON file (:func:`parse_json`); a missing, unreadable or malformed file
    raises ``error`` (an :class:`lctgames.errors.LctInputError` subclass) naming the file
    and the line."""
    error = error or LctInputError
    text = read_text_file(path, what, error)
    try:
        return parse_json(text)
    except JSONTextError as exc:
        raise error(f"{path}, line {exc.line}: {exc.message}") from None


@contextlib.contextmanager
def csv_fields_unbounded() -> Iterator[None]:
    """Let :mod:`csv` read fields of any length while the block runs.

    The module's default limit (131 072 characters) is not one of the file formats':
    pyarrow's reader has none, and the same file must be accepted whichever reader runs.
    The limit is module-wide, so the previous one is restored on the way out.
    """
    old = csv.field_size_limit()
    csv.field_size_limit(sys.maxsize)
    try:
        yield
    finally:
        csv.field_size_limit(old)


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
