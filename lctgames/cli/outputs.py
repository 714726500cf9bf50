"""Outputs that never destroy data: plan every output of a command, then commit them together.

A command (or any script) that writes files first *plans* them, before it computes
anything, with an :class:`OutputPlan`:

- each output path is checked at once: its folder exists and is writable (a temporary
  file is created there, which proves it), the file type is one the writer knows (an
  unknown extension is refused rather than written in some default format), the path
  is not one of the command's inputs (resolved paths compared, and
  :func:`os.path.samefile` for hard links) nor another output of the same command, and
  what is there now is a regular file or nothing (a directory, FIFO, device or socket is
  never replaced);
- while the plan is active, every write the library makes to a planned path (all of them
  go through :func:`lctgames.core.io.atomic_write_bytes`) goes to that output's temporary file
  in the target's folder;
- :meth:`OutputPlan.commit` moves all of them into place with :func:`os.replace`; if one
  move fails, the ones already made are rolled back (the old file is restored from a hard
  link taken just before), so either all outputs are new or none is;
  :meth:`OutputPlan.abort` (an error, Ctrl-C) removes the temporary files and leaves every
  target as it was.

Messages always name the path the user gave, never a temporary file.

Symbolic links are written *through*: the link stays and the file it points to is
replaced (atomically, by a temporary file in that file's folder).  The checks apply to
the file pointed to, so a link to an input, to a directory or to a FIFO is refused like
the thing itself, and a link must point to a file of the same type (a ``.csv`` link to a
``.json`` file is refused).  Replacing the link itself would silently turn a link the
user made on purpose into a plain file; refusing links would forbid a common layout
(``latest.csv -> run-7.csv``).

Typical use::

    with OutputPlan("build", inputs={"EVENTS": events}) as plan:
        plan.file(out, "--out", GAME_SUFFIXES)
        ...compute...
        save_game(game, out)      # staged; committed when the block exits cleanly

The CLI activates a plan at the top of each command (:func:`plan_outputs`) and commits
it after the command succeeded (:func:`finish_active`); a command may commit earlier to
print "wrote ..." only once the files are in place.
"""

from __future__ import annotations

import os
import secrets
import stat
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from lctgames.core.io import STAGING, write_temp
from lctgames.errors import LctInputError

#: A file or folder path as callers give it.
PathArg = str | os.PathLike[str]
#: A planned output file: ``(path, suffixes)`` or ``(path, suffixes, staged)`` (see
#: :func:`plan_outputs`; a None path was not asked for).
FileSpec = (
    tuple[PathArg | None, Iterable[str] | None] | tuple[PathArg | None, Iterable[str] | None, bool]
)

__all__ = [
    "OutputPlan",
    "plan_outputs",
    "active_plan",
    "finish_active",
    "EVENT_SUFFIXES",
    "GAME_SUFFIXES",
    "JSON_SUFFIXES",
    "NFG_SUFFIXES",
    "EFG_SUFFIXES",
    "FIGURE_SUFFIXES",
    "JSONL_SUFFIXES",
]

#: File types per writer (lower case, with the dot).
EVENT_SUFFIXES = (".csv", ".jsonl", ".ndjson")
GAME_SUFFIXES = (".json",)
JSON_SUFFIXES = (".json",)
NFG_SUFFIXES = (".nfg",)
EFG_SUFFIXES = (".efg",)
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
JSONL_SUFFIXES = (".jsonl", ".ndjson")


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _suffix_list(suffixes: Iterable[str]) -> str:
    s = list(suffixes)
    return s[0] if len(s) == 1 else ", ".join(s[:-1]) + " or " + s[-1]


def _same_file(a: Path, b: Path) -> bool:
    """Whether two paths name the same file (resolved names, or the same inode)."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (yet)
        return False


def _strerror(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _input_words(label: str) -> str:
    """An input named in a refusal: an option's file (``the --map file``), or the input
    file (a positional argument: its metavar, ``INPUT``, would read as a placeholder)."""
    return f"the {label} file" if label.startswith("-") else "the input file"


@dataclass
class _File:
    option: str  # the option or argument that named it, e.g. "--out"
    given: str  # the path as the user wrote it
    target: Path  # the file that will be replaced (symlinks followed)
    staged: bool
    tmp: Path | None = None  # reserved temporary file in target.parent
    written: bool = False


@dataclass
class _Folder:
    option: str
    given: str
    target: Path
    created: list[Path] = field(default_factory=list)  # folders made by the plan
    files: dict[Path, _File] = field(default_factory=dict)


class OutputPlan:
    """The outputs of one command: checked up front, written to temporary files, committed
    together (see the module docstring).

    Parameters
    ----------
    command : str
        Name used in messages (e.g. ``"build"``).
    inputs : mapping of str to path, optional
        The command's input files by label (``{"EVENTS": "log.csv"}``); ``None`` values
        are skipped.  No output may be one of them.

    Notes
    -----
    Use it as a context manager (commit on a clean exit, abort on an exception), or call
    :meth:`activate`, :meth:`commit` and :meth:`abort` yourself.
    """

    def __init__(
        self,
        command: str = "lctgames",
        inputs: Mapping[str, PathArg | list[PathArg] | tuple[PathArg, ...] | None] | None = None,
    ) -> None:
        self.command = command
        self._inputs: list[tuple[str, Path]] = []
        self._files: dict[Path, _File] = {}
        self._folders: list[_Folder] = []
        self._token = None
        self._closed = False
        for label, path in (inputs or {}).items():
            self.input(path, label)

    # -- planning ------------------------------------------------------------------------
    def input(
        self, path: PathArg | list[PathArg] | tuple[PathArg, ...] | None, label: str = "input"
    ) -> None:
        """Register an input file (``None`` is ignored; a list registers each entry)."""
        if path is None:
            return
        if isinstance(path, list | tuple):
            for one in path:
                self.input(one, label)
            return
        p = Path(path)
        for f in self._files.values():
            if _same_file(f.target, p):
                raise LctInputError(
                    f"{f.option} {f.given}: is also {_input_words(label)} ({path}); refusing to "
                    "overwrite an input: choose another output file"
                )
        self._inputs.append((label, p))

    def file(
        self,
        path: PathArg | None,
        option: str,
        suffixes: Iterable[str] | None,
        *,
        staged: bool = True,
    ) -> Path | None:
        """Plan the output file ``path`` given by ``option``; ``None`` (not asked for) is
        ignored.

        Parameters
        ----------
        path : str or Path or None
        option : str
            How the user named it, for messages (``"--out"``).
        suffixes : sequence of str or None
            File types the writer knows (``(".csv", ".jsonl")``); None accepts any.
        staged : bool
            Whether writes are staged and committed with the plan (default).  False only
            checks the path: for files a command appends to as it goes (a resumable sweep
            log), where holding the content back would defeat the purpose.

        Returns
        -------
        Path or None
            The path as given.

        Raises
        ------
        LctInputError
            Naming the option and the path: unknown type, missing or unwritable folder,
            an input of the command, another output, or not a regular file.
        """
        if path is None:
            return None
        given = str(path)
        where = f"{option} {given}"
        if not given.strip():
            raise LctInputError(f"{option}: expected a file name, got an empty path")
        p = Path(given)
        suffixes = tuple(s.lower() for s in suffixes) if suffixes is not None else None
        if suffixes is not None and p.suffix.lower() not in suffixes:
            what = f"file type {p.suffix!r}" if p.suffix else "file name without an extension"
            expected = _suffix_list(suffixes)
            raise LctInputError(f"{where}: unknown {what}: expected a {expected} file")
        target = Path(os.path.realpath(p))
        if os.path.islink(p) and suffixes is not None and target.suffix.lower() != p.suffix.lower():
            raise LctInputError(
                f"{where}: is a symbolic link to {target}, a file of another type; "
                "refusing to write through it"
            )
        try:
            st = os.stat(target)
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise LctInputError(f"{where}: cannot use this path: {_strerror(exc)}") from None
        if st is not None and not stat.S_ISREG(st.st_mode):
            kind = _kind(st.st_mode)
            raise LctInputError(f"{where}: is {kind}, not a file; refusing to replace it")
        if st is not None and not os.access(target, os.W_OK):
            raise LctInputError(f"{where}: the file is read-only; refusing to replace it")
        folder = target.parent
        if not folder.is_dir():
            shown = p.parent if str(p.parent) not in ("", ".") else Path(".")
            if os.path.islink(p):
                shown = folder
            raise LctInputError(f"{where}: folder {shown} does not exist")
        for label, ipath in self._inputs:
            if _same_file(target, ipath):
                raise LctInputError(
                    f"{where}: is also {_input_words(label)}; refusing to overwrite an input: "
                    "choose another output file"
                )
        for other in self._all_files():
            if _same_file(target, other.target):
                raise LctInputError(f"{where}: is also the output of {other.option}")
        entry = _File(option, given, target, staged)
        # Creating the temporary file now proves the folder is writable (permissions,
        # read-only file systems, quotas) before any computing starts.
        try:
            tmp = write_temp(folder, target.name)
        except OSError as exc:
            raise LctInputError(f"{where}: cannot write in its folder: {_strerror(exc)}") from None
        if staged:
            entry.tmp = tmp
        else:
            os.unlink(tmp)
        self._files[target] = entry
        return p

    def folder(self, path: PathArg | None, option: str) -> Path | None:
        """Plan an output folder: every file written inside it is staged and committed with
        the plan.  A missing folder is created now (and removed again on abort, if it
        stayed empty).  ``None`` is ignored.

        Raises
        ------
        LctInputError
            If the path is an existing non-folder, or the folder cannot be created or
            written to.
        """
        if path is None:
            return None
        given = str(path)
        where = f"{option} {given}"
        if not given.strip():
            raise LctInputError(f"{option}: expected a folder name, got an empty path")
        target = Path(os.path.realpath(given))
        try:
            if target.exists() and not target.is_dir():
                raise LctInputError(f"{where}: exists and is not a folder")
        except OSError as exc:  # a path too long for the system, ...
            raise LctInputError(f"{where}: cannot use this path: {_strerror(exc)}") from None
        created = []
        missing = []
        probe = target
        while not os.path.lexists(probe):
            missing.append(probe)
            probe = probe.parent
        try:
            for d in reversed(missing):
                d.mkdir()
                created.append(d)
            os.unlink(write_temp(target, "probe"))
        except OSError as exc:
            for d in reversed(created):
                try:
                    d.rmdir()
                except OSError:
                    pass
            raise LctInputError(f"{where}: cannot write in this folder: {_strerror(exc)}") from None
        self._folders.append(_Folder(option, given, target, created))
        return Path(given)

    def _all_files(self):
        yield from self._files.values()
        for f in self._folders:
            yield from f.files.values()

    # -- staging -------------------------------------------------------------------------
    def _entry(self, path: PathArg) -> _File | None:
        target = Path(os.path.realpath(path))
        entry = self._files.get(target)
        if entry is not None:
            return entry if entry.staged else None
        for folder in self._folders:
            if target.is_relative_to(folder.target):
                found = folder.files.get(target)
                if found is None:
                    rel = target.relative_to(folder.target)
                    given = str(Path(folder.given) / rel)
                    for label, ipath in self._inputs:
                        if _same_file(target, ipath):
                            raise LctInputError(
                                f"{folder.option} {given}: is also {_input_words(label)}; refusing "
                                "to overwrite an input"
                            )
                    found = _File(folder.option, given, target, True)
                    folder.files[target] = found
                return found
        return None

    def stages(self, path: PathArg) -> bool:
        """Whether a write to ``path`` goes through this plan (a planned, staged output)."""
        if self._closed:
            return False
        return self._entry(path) is not None

    def write_bytes(self, path: PathArg, data: bytes) -> None:
        """Stage ``data`` as the new content of the planned output ``path``.

        Raises
        ------
        LctInputError
            If ``path`` is not a planned output, or writing fails (naming the user's path).
        """
        entry = self._entry(path)
        if entry is None or self._closed:
            raise LctInputError(f"{path}: not an output planned for {self.command}")
        try:
            if entry.tmp is not None and entry.tmp.exists():
                with open(entry.tmp, "wb") as fh:
                    fh.write(data)
                    fh.flush()
                    os.fsync(fh.fileno())
            else:
                entry.tmp = write_temp(entry.target.parent, entry.target.name, data)
        except OSError as exc:
            where = f"{entry.option} {entry.given}"
            raise LctInputError(f"{where}: cannot write: {_strerror(exc)}") from None
        entry.written = True

    def write_text(self, path: PathArg, text: str) -> None:
        """Stage ``text`` (UTF-8) for ``path``; see :meth:`write_bytes`."""
        self.write_bytes(path, text.encode("utf-8"))

    # -- commit / abort ------------------------------------------------------------------
    def commit(self) -> list[str]:
        """Move every written output into place, all or none; returns the paths (as given).

        Planned outputs that were never written are left as they were.

        Raises
        ------
        LctInputError
            If a move fails; the outputs already moved are rolled back first.
        """
        if self._closed:
            return []
        pending = [f for f in self._all_files() if f.staged and f.written]
        for f in self._all_files():
            if f.tmp is not None and not f.written:
                _unlink(f.tmp)
                f.tmp = None
        done: list[tuple[_File, Path | None]] = []
        try:
            for f in pending:
                backup = None
                if f.target.exists():
                    backup = f.target.with_name(f".{f.target.name}.{secrets.token_hex(4)}.bak")
                    try:
                        os.link(f.target, backup)
                    except OSError:  # no hard links here: no roll-back for this one
                        backup = None
                try:
                    os.replace(f.tmp, f.target)
                except OSError:
                    if backup is not None:
                        _unlink(backup)
                    raise
                done.append((f, backup))
        except OSError as exc:
            for f, backup in reversed(done):
                try:
                    if backup is not None:
                        os.replace(backup, f.target)
                    else:
                        os.unlink(f.target)
                except OSError:
                    pass
            failed = pending[len(done)]
            self.abort()
            raise LctInputError(
                f"{failed.option} {failed.given}: cannot write: {_strerror(exc)}; "
                "no output of this command was written"
            ) from None
        for _, backup in done:
            if backup is not None:
                _unlink(backup)
        self._close()
        return [f.given for f in pending]

    def abort(self) -> None:
        """Remove every temporary file and the folders the plan created (if empty)."""
        if self._closed:
            return
        for f in self._all_files():
            if f.tmp is not None:
                _unlink(f.tmp)
                f.tmp = None
        for folder in self._folders:
            for d in reversed(folder.created):
                try:
                    d.rmdir()
                except OSError:
                    break
        self._close()

    def _close(self) -> None:
        self._closed = True
        if STAGING.get() is self:
            STAGING.set(None)

    # -- activation ----------------------------------------------------------------------
    def activate(self) -> OutputPlan:
        """Make this the plan the library's writes go through (installed as the stager of
        :data:`lctgames.core.io.STAGING`); returns ``self``.

        Raises
        ------
        RuntimeError
            If another plan is active and not yet committed or aborted (plans do not nest).
        """
        current = active_plan()
        if current is not None and current is not self and not current._closed:
            raise RuntimeError(f"an output plan of {current.command!r} is still active")
        STAGING.set(self)
        return self

    def __enter__(self) -> OutputPlan:
        return self.activate()

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()


def _unlink(path: Path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def plan_outputs(
    command: str,
    *,
    inputs: Mapping[str, PathArg | list[PathArg] | tuple[PathArg, ...] | None] | None = None,
    files: Mapping[str, FileSpec] | None = None,
    folders: Mapping[str, PathArg | None] | None = None,
) -> OutputPlan:
    """Check every output of a command and activate its plan (see :class:`OutputPlan`).

    Parameters
    ----------
    command : str
    inputs : mapping label -> path (or list of paths, or None)
    files : mapping option -> ``(path, suffixes)`` or ``(path, suffixes, staged)``
        ``path`` None means the output was not asked for.
    folders : mapping option -> path
        Output folders (every file written inside is staged).

    Returns
    -------
    OutputPlan
        Active: the library's writes to the planned paths are staged until
        :meth:`OutputPlan.commit` (the CLI commits after the command returns 0).

    Raises
    ------
    LctInputError
        For the first output that fails a check (nothing is left behind).
    """
    plan = OutputPlan(command, inputs)
    try:
        for option, spec in (files or {}).items():
            path, suffixes, *rest = spec
            plan.file(path, option, suffixes, staged=rest[0] if rest else True)
        for option, path in (folders or {}).items():
            plan.folder(path, option)
    except BaseException:
        plan.abort()
        raise
    return plan.activate()


def active_plan() -> OutputPlan | None:
    """The plan the library's writes currently go through, if any."""
    stager = STAGING.get()
    return stager if isinstance(stager, OutputPlan) else None


def finish_active(ok: bool) -> None:
    """Commit (``ok``) or abort the active plan, if any, and deactivate it (used by the CLI
    after each command)."""
    plan = active_plan()
    if plan is None:
        return
    try:
        if ok:
            plan.commit()
        else:
            plan.abort()
    finally:
        STAGING.set(None)
