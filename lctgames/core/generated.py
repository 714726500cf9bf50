"""Generated sections of documentation pages: text between two HTML comments,

    <!-- begin generated: NAME -->
    ...
    <!-- end generated -->

rendered by an ``analysis/`` script from a committed results file, so that every number a
reader sees in README.md or docs/ comes from code.  The scripts write a section with
:func:`write_generated_section`; tests read it back with :func:`generated_section` and
compare it with what the results file renders to.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from lctgames.core.io import atomic_write_text
from lctgames.errors import LctInputError

__all__ = [
    "END",
    "begin_marker",
    "fill_paragraphs",
    "generated_section",
    "replace_generated_section",
    "write_generated_section",
]

END = "<!-- end generated -->"


def begin_marker(name: str) -> str:
    """The comment that opens the generated section ``name``."""
    return f"<!-- begin generated: {name} -->"


def fill_paragraphs(text: str, width: int = 92) -> str:
    """Wrap each paragraph of ``text`` (blocks between blank lines) at ``width`` columns, as
    the hand-written pages are; tables (blocks whose first line starts with ``|``) and
    indented blocks are kept as they are."""
    out = []
    for block in text.strip("\n").split("\n\n"):
        if block.startswith(("|", " ")):
            out.append(block)
        else:
            out.append(textwrap.fill(" ".join(block.split()), width, break_on_hyphens=False,
                                     break_long_words=False))  # fmt: skip
    return "\n\n".join(out)


def _split(text: str, name: str, where: str) -> tuple[str, str, str]:
    begin = begin_marker(name)
    if text.count(begin) != 1:
        raise LctInputError(f"{where}: expected one '{begin}', found {text.count(begin)}")
    head, _, rest = text.partition(begin)
    body, found, tail = rest.partition(END)
    if not found:
        raise LctInputError(f"{where}: '{begin}' has no '{END}' after it")
    return head, body, tail


def generated_section(text: str, name: str, where: str = "page") -> str:
    """The body of the generated section ``name`` of ``text``, without its leading and
    trailing newlines.

    Raises
    ------
    LctInputError
        When the section is missing, repeated or not closed (``where`` names the page).
    """
    return _split(text, name, where)[1].strip("\n")


def replace_generated_section(text: str, name: str, body: str, where: str = "page") -> str:
    """``text`` with the body of its generated section ``name`` replaced by ``body``."""
    head, _, tail = _split(text, name, where)
    return f"{head}{begin_marker(name)}\n{body.strip(chr(10))}\n{END}{tail}"


def write_generated_section(path: str | Path, name: str, body: str) -> None:
    """Replace the generated section ``name`` of the page at ``path`` (atomically)."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    atomic_write_text(path, replace_generated_section(text, name, body, where=str(path)))
