"""Names of grid coordination methods: ``KIND`` or ``KIND:STEPS``, and lists of them.

The maze's methods (:mod:`lctgames.sim.maze.methods`) and the patrol's
(:mod:`lctgames.sim.patrol.methods`) are written the same way, ``wait``, ``back:4``, and
given as comma-separated lists; :func:`parse_kind_steps` and :func:`parse_method_list`
read both, each world with its own kinds and default step counts.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Protocol, TypeVar, cast

from lctgames.errors import LctInputError

__all__ = ["GridMethod", "parse_kind_steps", "parse_method_list"]


@dataclass(frozen=True)
class GridMethod:
    """A grid coordination method: ``kind`` run for at most ``steps`` steps."""

    kind: str
    steps: int

    @property
    def label(self) -> str:
        """The canonical name ``KIND:STEPS`` (``"wait"`` is ``"wait:5"`` in the maze)."""
        return f"{self.kind}:{self.steps}"


def parse_kind_steps(text: str, default_steps: dict, what: str) -> tuple[str, int]:
    """``(kind, steps)`` of a grid method name ``KIND`` or ``KIND:STEPS`` (the maze's and
    the patrol's); ``default_steps`` maps each known kind to its default step count.

    Raises
    ------
    LctInputError
        Unknown kind (naming ``what``) or a step count that is not an integer in 1..50.
    """
    s = str(text).strip().lower()
    kind, sep, rest = s.partition(":")
    kind = kind.strip()
    if kind not in default_steps:
        raise LctInputError(
            f"unknown {what} {text!r}; known: {', '.join(default_steps)} "
            "(optionally with a step count, e.g. 'wait:3')"
        )
    if not sep:
        return kind, default_steps[kind]
    try:
        k = int(rest)
    except ValueError:
        raise LctInputError(f"{what} {text!r}: step count {rest!r} is not an integer") from None
    if not 1 <= k <= 50:
        raise LctInputError(f"{what} {text!r}: step count must be in 1..50, got {k}")
    return kind, k


class _Labelled(Protocol):
    """A parsed method: anything with a canonical ``label``."""

    @property
    def label(self) -> str: ...


_Spec = TypeVar("_Spec", bound=_Labelled)


def parse_method_list(
    methods: str | Iterable[str | _Spec],
    spec_type: type[_Spec],
    parse_one: Callable[[str], _Spec],
    domain: str,
) -> tuple[_Spec, ...]:
    """Parse a comma-separated string or a sequence of method names (or ``spec_type``
    objects) with ``parse_one``; no duplicates.

    Raises
    ------
    LctInputError
        An empty list or a method given twice (naming the ``domain``).
    """
    items = (
        [m for m in methods.split(",") if m.strip()] if isinstance(methods, str) else list(methods)
    )
    if not items:
        raise LctInputError(f"at least one {domain} coordination method is needed")
    # Not a spec_type object: a name.  (mypy cannot narrow ``str | _Spec`` by the negative
    # isinstance on a type variable, hence the cast; parse_one reports anything else.)
    specs = tuple(m if isinstance(m, spec_type) else parse_one(cast(str, m)) for m in items)
    labels = [s.label for s in specs]
    dup = {x for x in labels if labels.count(x) > 1}
    if dup:
        raise LctInputError(f"{domain} method given twice: {', '.join(sorted(dup))}")
    return specs
