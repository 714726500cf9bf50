"""The ``lctgames`` command line.

Each subcommand lives in its own module of this package with a ``register(subparsers)``
function that adds its parser and sets ``func`` (called with the parsed arguments,
returning an exit status).  A user's mistake (:class:`lctgames.errors.LctInputError`,
a missing file, a bad option value) prints one line and exits with status 2, never a
traceback or a usage block; ``--help`` stays complete.  An unexpected error is one line
too (status 1, ``LCTGAMES_DEBUG=1`` shows its traceback); Ctrl-C exits 130, SIGTERM 143
and SIGHUP 129, like Ctrl-C; stdout and stderr never fail on a character their encoding
lacks (an ASCII locale, a file name that is not UTF-8).

Outputs: a command plans its output files at its start
(:func:`lctgames.cli.outputs.plan_outputs`); :func:`main` commits the active plan when the
command returns 0 and discards it otherwise, so a failed command leaves no output behind.
"""

from __future__ import annotations

import argparse
import codecs
import csv
import importlib
import io
import os
import re
import signal
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import NoReturn

from lctgames.errors import LctDeprecationWarning, LctInputError

# Subcommands, in the order ``--help`` lists them, with their one-line help (the module of
# each is the name with "-" as "_"; it uses this line as its parser's ``help``).
COMMANDS: dict[str, str] = {
    "demo": "built-in data -> EI -> the -EI game -> equilibria, with a short report",
    "detect": (
        "detect the conflicts in robot trajectories (a pose table or a ROS 2 bag) as an event log"
    ),
    "build": "build the LCT game (-EI and true-payoff matrices) from a conflict-event log",
    "equilibria": (
        "all Nash equilibria of a game (JSON, .nfg) or of the game built from an event log"
    ),
    "tree": "build the LCT extensive-form game tree and check the Assumption-1 reduction",
    "export": (
        "export a game (JSON, .nfg or built from an event log) as a Gambit .nfg or JSON game file"
    ),
    "check": (
        "simulate a population of learners under random anonymous matching and judge convergence"
    ),
    "landscape": (
        "a world's payoffs at every population mix, its population game and where its learners land"
    ),
    "map": (
        "a grid over learner parameters: where the population lands, against the NE and "
        "the predicted rest point"
    ),
    "forage": "simulate TeamBots-style multi-robot foraging and write the conflict-event log",
    "maze": (
        "simulate agents walking between goals in a corridor maze (SSL / MSL1 / MSL2 EI learning)"
    ),
    "paths": "simulate agents choosing between paths with crowding delays, learning by EI",
    "patrol": (
        "simulate Q-learning patrollers eating the dots of a grid world (Hernández et al."
        " 2012), EI at conflicts"
    ),
    "multiforage": "train robot teams to multi-forage with local, global, shaped or EI rewards",
    "sweep": "run a parameter sweep (grid of task runs) from a JSON/TOML config, resumably",
    "fit-density": "fit the density-performance law a*N^b*exp(c*N) (+d) to results, per selector",
    "figures": "regenerate the paper figures (vector PDF and PNG) into a folder",
    "claims": (
        "check the sources' claims (thesis, Balch 1999, Hernández et al. 2012): verdicts at "
        "the defaults and over the region of unstated parameters"
    ),
}

_ARGUMENT = re.compile(r"^argument (?P<name>[^:]+?): (?P<msg>.*)$", re.DOTALL)
_BUILTIN_TYPES = {"float": "a number", "int": "an integer"}
_INVALID = re.compile(r"^invalid (?P<type>\w+) value: (?P<value>.*)$", re.DOTALL)
#: Arguments that look like options but are values: negative numbers argparse does not
#: take for numbers ("-1,5", "-1e3", "-inf").
_VALUE_LIKE = re.compile(r"^-(\d|\.\d|inf(inity)?\b|nan\b)", re.IGNORECASE)


def one_line_error(message: str) -> str:
    """argparse's message in the CLI's format: ``--opt: expected <what>, got '<text>'``.

    ``argument --out/-o: ...`` names the option by its first spelling; the messages of
    the builtin ``int``/``float`` types are rephrased the same way as those of
    :mod:`lctgames.cli.types` (``invalid choice: ... (choose from ...)`` is kept).
    """
    m = _ARGUMENT.match(message)
    if m is None:
        return " ".join(message.split())
    name = m.group("name").split("/")[0]
    msg = m.group("msg")
    inv = _INVALID.match(msg)
    if inv is not None and inv.group("type") in _BUILTIN_TYPES:
        msg = f"expected {_BUILTIN_TYPES[inv.group('type')]}, got {inv.group('value')}"
    return " ".join(f"{name}: {msg}".split())


class Parser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are one line (``prog: error: ...``)
    and exit with status 2; every subparser is one too (argparse makes subparsers of the
    parent's class)."""

    def error(self, message: str) -> NoReturn:  # noqa: D102 - argparse's hook
        self.exit(2, f"{self.prog}: error: {one_line_error(message)}\n")

    def _parse_optional(self, arg_string):
        # argparse reads "-1,5" (a list option's value) or "-inf" as an unknown option and
        # then says "expected one argument": they are values, which the option's type
        # then checks and, where wrong, refuses in its own words
        if _VALUE_LIKE.match(arg_string) and arg_string.split("=")[0] not in (
            self._option_string_actions
        ):
            return None
        return super()._parse_optional(arg_string)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser.

    With ``command=None`` every subcommand is registered in full (its module imported); with
    a command name only that one is, and the others are listed by their one-line help, so
    that ``lctgames --help`` and ``lctgames COMMAND`` import no other command's module (and
    no simulator behind it).
    """
    from lctgames import __version__

    parser = Parser(
        prog="lctgames",
        description="Game-theoretic analysis of multi-robot coordination with the "
        "Effectiveness Index (EI).",
    )
    parser.add_argument("--version", action="version", version=f"lctgames {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, help_line in COMMANDS.items():
        if command is None or name == command:
            importlib.import_module(f"lctgames.cli.{name.replace('-', '_')}").register(sub)
        else:
            sub.add_parser(name, help=help_line, add_help=False)
    parser.set_defaults(_subparsers=sub.choices)
    return parser


def command_of(argv: list[str]) -> str:
    """The subcommand an argument list runs: its first word that is not an option ('' if
    there is none, as in ``lctgames --help``)."""
    return next((a for a in argv if not a.startswith("-")), "")


def _parse(parser: argparse.ArgumentParser, argv):
    args, extra = parser.parse_known_args(argv)
    if extra:
        # Report unknown arguments under the subcommand's name ("lctgames build: ...").
        owner = getattr(args, "_subparsers", {}).get(getattr(args, "command", None), parser)
        owner.error(f"unrecognized arguments: {' '.join(extra)}")
    return args


# -- deprecated spellings ----------------------------------------------------------------

#: Notes of the run (deprecated spellings used), printed on stderr when it succeeds.
NOTES: list[str] = []


def note(text: str) -> None:
    """Queue a one-line note for stderr (printed once, after the command succeeded, so that
    a refusal stays one line)."""
    if text not in NOTES:
        NOTES.append(text)


# -- signals and streams -------------------------------------------------------------------


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread like Ctrl-C's KeyboardInterrupt, so that
    the same clean-up runs (planned outputs dropped, temporary files removed); the exit
    status is 128 + the signal's number."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _on_signal(signum: int, frame) -> None:
    if os.getpid() != _PID[0]:
        # a forked worker inherited the handler: die of the signal as it would have
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        return
    for s in _SIGNALS:  # a second signal must not interrupt the clean-up
        signal.signal(s, signal.SIG_IGN)
    raise Terminated(signum)


def _signal_of(exc: KeyboardInterrupt) -> int | None:
    """The signal behind an interruption: a :class:`Terminated`'s, or that of the
    ``KeyboardInterrupt("signal N")`` a sweep's own SIGTERM handler raises (None: Ctrl-C)."""
    if isinstance(exc, Terminated):
        return exc.signum
    m = re.fullmatch(r"signal (\d+)", str(exc))
    return int(m.group(1)) if m and int(m.group(1)) != signal.SIGINT else None


_PID = [0]
_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


def _interrupted_at_start(kind, value, tb) -> None:
    """``sys.excepthook`` of the console script until :func:`main` runs: Ctrl-C or SIGTERM
    while the interpreter is still importing is one line and the usual exit status, not a
    traceback (nothing has been planned or written yet)."""
    if issubclass(kind, KeyboardInterrupt):
        signum = _signal_of(value)
        what = "interrupted" if signum is None else f"terminated ({signal.Signals(signum).name})"
        sys.stderr.write(f"lctgames: {what}\n")
        sys.stderr.flush()
        os._exit(130 if signum is None else 128 + signum)
    sys.__excepthook__(kind, value, tb)


def _run_as_script() -> bool:
    """Whether this process is the ``lctgames`` console script or ``python -m lctgames``."""
    arg0 = sys.argv[0] if sys.argv else ""
    return os.path.basename(arg0) == "lctgames" or arg0.endswith(
        os.path.join("lctgames", "__main__.py")
    )


if _run_as_script():  # a library import leaves the process's hooks alone
    _PID[0] = os.getpid()
    sys.excepthook = _interrupted_at_start
    for _s in _SIGNALS:
        if signal.getsignal(_s) == signal.SIG_DFL:
            signal.signal(_s, _on_signal)


@contextmanager
def _signals_handled() -> Iterator[None]:
    """SIGTERM and SIGHUP handled like Ctrl-C while a command runs (unless the caller
    ignores them, as ``nohup`` does SIGHUP); every handler is restored after."""
    saved = {}
    _PID[0] = os.getpid()
    try:
        for s in (signal.SIGINT, *_SIGNALS):
            saved[s] = signal.getsignal(s)
        for s in _SIGNALS:
            if saved[s] == signal.SIG_DFL:
                signal.signal(s, _on_signal)
    except ValueError:  # not the main thread: leave the signals alone
        saved = {}
    try:
        yield
    finally:
        if not _run_as_script():  # the script keeps them ignored to its exit (_settled)
            for s, h in saved.items():
                signal.signal(s, h if h is not None else signal.SIG_DFL)


def _settled() -> None:
    """The console script's command is over (its outputs committed or dropped): a signal
    from now on cannot change what it did, so it is ignored through the interpreter's
    exit, which restores the default action of a Python handler and would otherwise let
    a late SIGTERM kill a finished run (status -15 with its outputs written)."""
    if _run_as_script():
        _ignore_signals()


def _ignore_signals() -> None:
    """Ignore Ctrl-C and SIGTERM while an interrupted command says so and exits."""
    for s in (signal.SIGINT, *_SIGNALS):
        try:
            signal.signal(s, signal.SIG_IGN)
        except ValueError:  # not the main thread
            return


#: How the symbols of lctgames' own reports read where the terminal cannot show them
#: (an ASCII locale): their usual ASCII spellings.
ASCII_SPELLINGS = {
    "·": "*", "−": "-", "—": "--", "–": "-", "→": "->", "←": "<-", "±": "+/-", "×": "x",
    "≥": ">=", "≤": "<=", "≈": "~", "≠": "!=", "∞": "inf", "√": "sqrt", "…": "...",
    "²": "^2", "µ": "u", "α": "alpha", "β": "beta", "γ": "gamma", "δ": "delta",
    "Δ": "Delta", "ε": "epsilon", "κ": "kappa", "λ": "lambda", "ρ": "rho", "σ": "sigma",
    "Σ": "Sigma", "τ": "tau", "φ": "phi", "Π": "Pi", "∈": " in ", "‘": "'", "’": "'",
    "“": '"', "”": '"',
}  # fmt: skip


def _unencodable(exc: UnicodeError) -> tuple[str | bytes, int]:
    """Error handler of stdout and stderr: a byte of a file name that is not UTF-8 (held
    as a surrogate escape) is written back as that byte; a symbol the stream's encoding
    lacks (an ASCII locale) as its ASCII spelling (``ρ`` as ``rho``), any other character
    as a backslash escape (``\\xe9``), so that distinct names stay distinct."""
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    ch = exc.object[exc.start]
    if "\udc80" <= ch <= "\udcff":
        return bytes([ord(ch) - 0xDC00]), exc.start + 1
    if ch in ASCII_SPELLINGS:
        return ASCII_SPELLINGS[ch], exc.start + 1
    return ch.encode("ascii", "backslashreplace").decode("ascii"), exc.start + 1


codecs.register_error("lctgames", _unencodable)


def shown_len(text: str) -> int:
    """How many characters ``text`` takes on stdout: its length, or that of its ASCII
    spellings and escapes where stdout's encoding lacks some of its characters (so that
    the columns of a table stay aligned under an ASCII locale)."""
    encoding = getattr(sys.stdout, "encoding", None) or "utf-8"
    try:
        text.encode(encoding)
    except UnicodeEncodeError:
        return len(text.encode(encoding, "lctgames").decode(encoding, "replace"))
    except LookupError:  # an encoding Python does not know: assume one per character
        pass
    return len(text)


@contextmanager
def _streams_escaped() -> Iterator[None]:
    """stdout and stderr never raise UnicodeEncodeError while a command runs."""
    saved = []
    for stream in (sys.stdout, sys.stderr):
        if isinstance(stream, io.TextIOWrapper):
            saved.append((stream, stream.errors))
            stream.reconfigure(errors="lctgames")
    try:
        yield
    finally:
        for stream, errors in saved:
            try:
                stream.reconfigure(errors=errors)
            except (ValueError, OSError):  # closed (a broken pipe)
                pass


# -- errors --------------------------------------------------------------------------------


def _os_message(exc: OSError) -> str:
    """An OSError as ``path: reason``, saying so when the working directory is gone (the
    usual cause of an ENOENT without a path)."""
    try:
        os.getcwd()
    except FileNotFoundError:
        return gone_cwd_message()
    if exc.filename is not None:
        return f"{os.fsdecode(exc.filename)}: {exc.strerror or type(exc).__name__}"
    return str(exc)


def gone_cwd_message() -> str:
    """What to say when the working directory was deleted under the command."""
    where = os.environ.get("PWD")
    return (
        f"the working directory {where + ' ' if where else ''}no longer exists (deleted?); "
        "change to an existing folder and run the command again"
    )


def _error_line(exc: BaseException) -> tuple[str, int] | None:
    """The one-line message and exit status of an exception that ends a command (None for
    the ones :func:`main` handles itself)."""
    if isinstance(exc, LctInputError):
        return str(exc), 2
    if isinstance(exc, BrokenPipeError):
        return None
    if isinstance(exc, OSError):
        return _os_message(exc), 2
    if isinstance(exc, MemoryError | OverflowError | FloatingPointError | RecursionError):
        # a size, a number or a nesting beyond what the budgets, the magnitude bound and
        # the readers foresaw: still one line (lctgames.core.budget stops the runs it
        # can estimate)
        what = {
            MemoryError: "out of memory",
            RecursionError: "data nested too deeply",
        }.get(type(exc), "a number too large for double precision")
        detail = f" ({exc})" if str(exc) else ""
        return f"{what}{detail}; make the input or the run smaller", 2
    if isinstance(exc, csv.Error | UnicodeDecodeError):
        return f"unreadable input: {exc}", 2
    if isinstance(exc, Exception):
        return (
            f"internal error: {type(exc).__name__}: {exc} (a bug of lctgames: please report "
            f"it with the command line; {DEBUG_ENV}=1 shows the traceback)",
            1,
        )
    return None


#: Set to 1 to let an unexpected exception through, with its traceback.
DEBUG_ENV = "LCTGAMES_DEBUG"


#: A word of a message longer than this (a 200 000-character CSV field, a path too long
#: for the OS) is shown by its start, its end and its length.
LONG_WORD = 200


def shorten(text: str, limit: int = LONG_WORD) -> str:
    """``text`` on one line, each run of characters without a space or punctuation mark
    longer than ``limit`` shortened.

    >>> shorten("bad (" + "x" * 1000 + ", a)")[-40:]
    'xxxxxxxxxxxxxxxxxx [1000 characters], a)'
    """
    return re.sub(
        r"[^\s,;()\[\]{}'\"]{" + str(limit + 1) + ",}",
        lambda m: f"{m[0][:40]}...{m[0][-20:]} [{len(m[0])} characters]",
        " ".join(text.split()),
    )


def _say(command: str, text: str) -> None:
    prefix = f"lctgames {command}" if command else "lctgames"
    print(f"{prefix}: {shorten(text)}", file=sys.stderr)


@contextmanager
def _numerical_warnings_noted() -> Iterator[None]:
    """numpy's and scipy's RuntimeWarnings (overflow, invalid value, ...) of a command
    become one note, printed if it succeeds (two lines per warning of source text would
    bury the result or the one-line error); other warnings are shown as usual."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        yield
    numerical = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    for w in caught:
        if issubclass(w.category, LctDeprecationWarning):  # a deprecated spelling
            note(str(w.message))
        elif not issubclass(w.category, RuntimeWarning):
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    if numerical:
        kinds = list(dict.fromkeys(str(w.message) for w in numerical))
        note(
            f"{len(numerical)} numerical warning{'s' if len(numerical) > 1 else ''} during "
            f"the run ({'; '.join(kinds[:3])}{'; ...' if len(kinds) > 3 else ''}): check the "
            "results for overflow or lost precision"
        )


def _run(argv: list[str], command: str) -> int:
    from lctgames.cli.outputs import active_plan, finish_active

    try:
        parser = build_parser(command)
        args = _parse(parser, argv)
        if getattr(args, "func", None) is None:
            parser.print_help()
            return 2
        try:
            os.getcwd()
        except FileNotFoundError:
            raise LctInputError(gone_cwd_message()) from None
        with _numerical_warnings_noted():
            code = int(args.func(args) or 0)
        finish_active(code == 0)  # commit the command's outputs (or drop them)
        _settled()
        if code == 0:
            for line in NOTES:
                _say(command, f"warning: {line}")
        return code
    except BrokenPipeError:
        # The reader went away (``lctgames ... | head``): stop quietly, but say by the
        # status when planned outputs were dropped because the command did not finish.
        dropped = active_plan() is not None
        sys.stderr.close()
        return 1 if dropped else 0
    except Exception as exc:
        found = _error_line(exc)
        if found is None or (found[1] == 1 and os.environ.get(DEBUG_ENV) == "1"):
            raise
        _say(command, f"error: {found[0]}")
        return found[1]
    finally:
        finish_active(False)  # no-op after a commit; removes temporary files otherwise
        _settled()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``lctgames`` console script; returns the exit status.

    Whatever happens after it starts (the imports of the command's modules included),
    the user sees at most one line on stderr: a mistake exits 2, an unexpected error 1,
    Ctrl-C 130 and SIGTERM 143 (SIGHUP 129), with the planned outputs dropped and the
    temporary files removed.
    """
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    command = command_of(argv)
    command = command if command in COMMANDS else ""
    NOTES.clear()
    with _signals_handled(), _streams_escaped():
        try:
            return _run(argv, command)
        except KeyboardInterrupt as exc:
            _ignore_signals()  # restored by _signals_handled (kept by the script)
            signum = _signal_of(exc)
            if signum is not None:
                _say(command, f"terminated ({signal.Signals(signum).name})")
                return 128 + signum
            _say(command, "interrupted")
            return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
