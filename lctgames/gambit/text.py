"""The text layer of Gambit's file formats, shared by .nfg and .efg: tokens, numbers,
quoting and the common header.

:class:`Tokens` splits Gambit text into quoted labels, braces, commas and words, keeping
only offsets, so that a line number is computed only for an error message
(:class:`~lctgames.errors.GameFileError` naming the file and the line).
:func:`read_prologue` reads the header both formats start with; :func:`format_number` and
:func:`quote` write numbers and labels back.

References
----------
Gambit documentation, "The extensive game (.efg) file format" and "The strategic game
(.nfg) file format".
"""

from __future__ import annotations

import re
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path

import numpy as np

from lctgames.core.io import read_text_file
from lctgames.errors import GameFileError

__all__ = [
    "Token",
    "Tokens",
    "parse_number",
    "format_number",
    "quote",
    "read_text",
    "read_prologue",
]


_TOKEN = re.compile(r'"((?:[^"\\]|\\.)*)"|([{}])|(,)|([^\s{},"]+)|(\S)', re.S)


class Token:
    """One token: kind ("str", "{", "}", ",", "word"), value and token index ``line``
    (turned into a line number only when an error is reported)."""

    __slots__ = ("kind", "value", "line")

    def __init__(self, kind: str, value: str, line: int):
        self.kind, self.value, self.line = kind, value, line


class Tokens:
    """A token stream over Gambit text; line numbers are computed only for errors.

    Parameters
    ----------
    text : str
        The file's text.
    source : str
        The file name, for messages.
    gambit_escapes : bool
        Read backslashes in quoted labels as Gambit's .nfg lexer does (only ``\\"`` is an
        escape); otherwise a backslash escapes any character (the .efg labels).

    Raises
    ------
    GameFileError
        On a character no token can start with (naming the line).
    """

    def __init__(self, text: str, source: str, gambit_escapes: bool = False):
        self.source = source
        self.text = text
        kinds: list[str] = []
        values: list[str] = []
        starts: list[int] = []
        for m in _TOKEN.finditer(text):
            s, brace, comma, word, bad = m.groups()
            if s is not None:
                kinds.append("str")
                if "\\" not in s:
                    values.append(s)
                elif gambit_escapes:
                    # Gambit's lexer: \" is a quote, every other backslash stays as it is
                    values.append(s.replace('\\"', '"'))
                else:
                    values.append(re.sub(r"\\(.)", r"\1", s, flags=re.S))
            elif word is not None:
                kinds.append("word")
                values.append(word)
            elif bad is not None:
                raise self._error_at(
                    m.start(), f"unexpected character {bad!r} (unterminated quoted label?)"
                )
            else:
                tok = brace or comma
                kinds.append(tok)
                values.append(tok)
            starts.append(m.start())
        self.kinds, self.values, self.starts = kinds, values, starts
        self.n = len(kinds)
        self.i = 0

    def _error_at(self, offset: int, what: str) -> GameFileError:
        line = self.text.count("\n", 0, offset) + 1
        return GameFileError(f"{self.source}, line {line}: {what}")

    def error(self, what: str, at: int | None = None) -> GameFileError:
        """An error at token index ``at`` (default: the current token)."""
        if at is not None:
            return self._error_at(self.starts[at], what)
        # at the end of the file, point at the last token's line
        offset = self.starts[min(self.i, self.n - 1)] if self.n else 0
        return self._error_at(offset, what)

    def peek(self) -> Token | None:
        """The current token (None at the end), not consumed."""
        i = self.i
        if i >= self.n:
            return None
        return Token(self.kinds[i], self.values[i], i)

    def peek_kind(self) -> str | None:
        """The current token's kind (None at the end)."""
        return self.kinds[self.i] if self.i < self.n else None

    def next(self, what: str) -> Token:
        """Consume the current token; at the end, an error saying ``what`` was expected."""
        i = self.i
        if i >= self.n:
            raise self.error(f"unexpected end of file, expected {what}")
        self.i = i + 1
        return Token(self.kinds[i], self.values[i], i)

    def expect(self, kind: str, what: str) -> Token:
        """Consume the current token, which must be of ``kind`` (else an error naming
        ``what``)."""
        i = self.i
        if i >= self.n:
            raise self.error(f"unexpected end of file, expected {what}")
        if self.kinds[i] != kind:
            raise self.error(f"expected {what}, got {self.values[i]!r}")
        self.i = i + 1
        return Token(kind, self.values[i], i)

    def string(self, what: str) -> str:
        """Consume a quoted label and return its text."""
        return self.expect("str", f"{what} (a quoted label)").value

    def integer(self, what: str, minimum: int = 0) -> int:
        """Consume an integer of at least ``minimum``."""
        tok = self.expect("word", what)
        try:
            value = int(tok.value)
        except ValueError:
            raise self.error(f"expected {what} (an integer), got {tok.value!r}", tok.line) from None
        if value < minimum:
            raise self.error(f"{what} must be >= {minimum}, got {value}", tok.line)
        return value

    def number(self, what: str) -> float:
        """Consume a finite number (decimal, exponent or rational ``p/q``)."""
        tok = self.expect("word", what)
        return parse_number(tok.value, lambda msg: self.error(f"{what}: {msg}", tok.line))

    def skip_commas(self) -> None:
        """Consume any commas (Gambit allows them between payoffs)."""
        while (tok := self.peek()) is not None and tok.kind == ",":
            self.i += 1

    def string_list(self, what: str) -> list[str]:
        """Consume ``{ "a" "b" ... }`` and return the labels."""
        self.expect("{", f"'{{' opening the {what}")
        out = []
        while (tok := self.peek()) is not None and tok.kind == "str":
            out.append(self.next(what).value)
        self.expect("}", f"'}}' closing the {what}")
        return out


def parse_number(text: str, err: Callable[[str], Exception]) -> float:
    """A Gambit number (decimal, exponent or rational ``p/q``) as a float.

    Raises
    ------
    Exception
        ``err(message)`` for text that is not a number or is out of range.
    """
    try:
        # float() rounds decimals correctly; rationals such as 1/3 need Fraction
        value = float(Fraction(text)) if "/" in text else float(text)
    except (ValueError, ZeroDivisionError):
        raise err(f"not a number: {text!r}") from None
    if not np.isfinite(value):
        raise err(f"number out of range: {text!r}")
    return value


def format_number(x: float) -> str:
    """Shortest decimal that reads back to the same float (Gambit accepts exponents)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def quote(label: str) -> str:
    """``label`` quoted, with ``\\`` and ``"`` escaped by a backslash (.efg labels)."""
    return '"' + str(label).replace("\\", "\\\\").replace('"', '\\"') + '"'


def read_text(path: str | Path) -> str:
    """The text of a game file.

    Raises
    ------
    GameFileError
        If it cannot be read or is not UTF-8 text (naming the file).
    """
    return read_text_file(path, "game file", GameFileError)  # UTF-8 whatever the locale


def read_prologue(toks: Tokens, magic: str, version: str) -> tuple[str, list[str]]:
    """The header shared by .nfg and .efg files: ``MAGIC VERSION R "title" { players }``.

    Parameters
    ----------
    toks : Tokens
        At the start of the file.
    magic, version : str
        ``"NFG", "1"`` or ``"EFG", "2"``.

    Returns
    -------
    title : str
    players : list of str
        Nonempty.

    Raises
    ------
    GameFileError
        On another header (naming the line and what is wrong).
    """
    head = toks.next(f"the {magic} header")
    if head.kind != "word" or head.value != magic:
        raise toks.error(
            f"not a Gambit {magic} file: expected '{magic}', got {head.value!r}", head.line
        )
    ver = toks.expect("word", "the format version")
    if ver.value != version:
        raise toks.error(
            f"unsupported {magic} version {ver.value!r} (expected {version})", ver.line
        )
    kind = toks.expect("word", "the number type 'R'")
    if kind.value not in ("R", "D"):
        raise toks.error(f"expected 'R' after the version, got {kind.value!r}", kind.line)
    title = toks.string("the game title")
    players = toks.string_list("player list")
    if not players:
        raise toks.error("the player list is empty")
    return title, players
