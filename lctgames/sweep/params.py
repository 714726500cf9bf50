"""The parameters of sweep tasks: a default and a rule per key, checked when a config
loads (:class:`Param` and the rule helpers)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from lctgames.core.validation import Rule
from lctgames.errors import LctInputError

__all__ = [
    "is_int", "Param", "predicate", "one_of", "text", "flag", "table", "table_of", "list_of",
]  # fmt: skip


def is_int(x) -> bool:
    """An integer (a Python or numpy one), not a bool."""
    return isinstance(x, int | np.integer) and not isinstance(x, bool)


def _kind(rule) -> str:
    return rule.what if isinstance(rule, Rule) else getattr(rule, "what", "a valid value")


@dataclass(frozen=True)
class Param:
    """One parameter of a sweep task: its default and the values it may take.

    A config's value for it is checked when the config loads, so a string where a number
    belongs, a count of 0 or an unknown choice is refused, naming the config file and the
    key, before any run, record or manifest.

    Parameters
    ----------
    default : object
        The value a run gets when the config does not set it.
    rule : Rule or callable
        A :class:`lctgames.core.validation.Rule` (type and range; the project's rules, so a
        sweep takes what the library and the CLI take), or ``rule(name, value)`` raising
        :class:`~lctgames.errors.LctInputError` (see :func:`one_of`, :func:`text`,
        :func:`flag`, :func:`list_of`, :func:`table`).
    nullable : bool
        ``None`` (null in JSON, omitted in TOML) is allowed: the task's own choice.
    """

    default: Any
    rule: Any
    nullable: bool = False

    def check(self, name: str, value: Any) -> None:
        """Raise :class:`~lctgames.errors.LctInputError` ``"NAME must be ..."`` for a value
        the parameter does not take."""
        if value is None:
            if not self.nullable:
                raise LctInputError(f"{name} must be {_kind(self.rule)}, got null")
            return
        if isinstance(self.rule, Rule):
            self.rule.check(name, value)
        else:
            self.rule(name, value)

    @property
    def what(self) -> str:
        """The values in words (for listings)."""
        return _kind(self.rule) + (" or null" if self.nullable else "")


@dataclass(frozen=True)
class _Check:
    """A rule as a callable ``rule(name, value)`` that says in ``what`` which values it
    takes (for listings and messages)."""

    what: str
    check: Callable[[str, Any], None]

    def __call__(self, name: str, value: Any) -> None:
        self.check(name, value)


def predicate(what: str, ok: Callable[[Any], bool]) -> _Check:
    """A rule: ``ok(value)`` is true; ``what`` says which values in words."""

    def check(name, value):
        if not ok(value):
            raise LctInputError(f"{name} must be {what}, got {value!r:.80}")

    return _Check(what, check)


def one_of(*choices):
    """A rule: one of these values (strings, numbers).

    >>> one_of("q", "fp")("key 'fixed.learner'", "sarsa")
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: key 'fixed.learner' must be one of 'q', 'fp', got 'sarsa'
    """
    return predicate("one of " + ", ".join(map(repr, choices)), lambda v: v in choices)


def text(what: str = "a string", parse: Callable[[str], Any] | None = None):
    """A rule: a non-empty string; with ``parse`` (e.g. a selector or gain parser) the
    string must also parse (its error is reported under the key)."""
    base = predicate(what, lambda v: isinstance(v, str) and bool(v.strip()))

    def check(name, value):
        base(name, value)
        if parse is not None:
            try:
                parse(value)
            except LctInputError as exc:
                raise LctInputError(f"{name}: {exc}") from None

    return _Check(what, check)


#: A rule: true or false.
flag = predicate("true or false", lambda v: isinstance(v, bool))
#: A rule: a table (a JSON object) of named values.
table = predicate("a table of named values", lambda v: isinstance(v, Mapping))


def list_of(rule, min_len: int = 1):
    """A rule: a list of at least ``min_len`` values, each taken by ``rule``."""
    what = f"a list of {min_len} or more values, each {_kind(rule)}"

    def check(name, value):
        if not isinstance(value, list) or len(value) < min_len:
            raise LctInputError(f"{name} must be {what}, got {value!r:.80}")
        for i, v in enumerate(value):
            Param(None, rule).check(f"{name}[{i}]", v)

    return _Check(what, check)


def table_of(rule, keys: str = "name"):
    """A rule: a table (a JSON object, an inline table in TOML) whose values are each taken
    by ``rule``; which keys it may have is left to the task's check (they may depend on the
    run's other parameters).

    >>> from lctgames.core.validation import NON_NEGATIVE
    >>> table_of(NON_NEGATIVE, "method label").what
    'a table of method label -> a number >= 0'
    >>> table_of(NON_NEGATIVE, "method label")("key 'fixed.leaks'", {"noise": -1})
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: key 'fixed.leaks'.noise must be a number >= 0, got -1
    """
    what = f"a table of {keys} -> {_kind(rule)}"

    def check(name, value):
        if not isinstance(value, Mapping):
            raise LctInputError(f"{name} must be {what}, got {value!r:.80}")
        for k, v in value.items():
            Param(None, rule).check(f"{name}.{k}", v)

    return _Check(what, check)
