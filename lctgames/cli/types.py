"""Option types for argparse: each checks one value where it enters and says what it expected.

Every function here takes the option's text and returns the value, or raises
:class:`argparse.ArgumentTypeError` with a message ``expected <what>, got '<text>'``; the
CLI's parser prints it as one line naming the option::

    lctgames build: error: --weight: expected a number >= 0, got '-1'

Use them as ``type=`` of ``add_argument``.  Each is built from a rule of
:mod:`lctgames.core.validation` with :func:`option`, so an option takes exactly what the library
takes for the same parameter; :func:`float_range`, :func:`int_range` and
:func:`number_list` build types for other ranges.
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable
from typing import TYPE_CHECKING, NoReturn, cast

from lctgames.core.validation import (
    COUNT,
    FINITE,
    LEARNING_RATE,
    MAX_MAGNITUDE,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    PROBABILITY,
    SEED,
    SHARE,
    WEIGHT,
    Rule,
)

if TYPE_CHECKING:
    from lctgames.games.gains import Gain
    from lctgames.team import Baseline

__all__ = [
    "NON_NEGATIVE",
    "POSITIVE",
    "option",
    "integer_option",
    "number_list",
    "gain",
    "weight",
    "learning_rate",
    "finite_float",
    "positive_float",
    "non_negative_float",
    "unit_interval",
    "fraction",
    "non_negative_int",
    "positive_int",
    "seed",
    "relative_tolerance",
    "tv_tolerance",
    "float_range",
    "int_range",
    "name_list",
    "scheduler_address",
    "TOLERANCE_RANGE",
    "SCHEDULER_SCHEMES",
]

#: Valid range of a relative payoff tolerance (``equilibria --payoff-tol``): below 1e-14 rounding
#: error of double precision exceeds it; above 1e-3 distinct payoffs start to count as ties
#: and profiles with a visible regret as equilibria.
TOLERANCE_RANGE = (1e-14, 1e-3)


def _fail(what: str, text: str) -> NoReturn:
    raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")


def _number(text: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        _fail("a number", text)
    if not math.isfinite(value):
        _fail("a finite number", text)
    return value


def _integer(text: str) -> int:
    try:
        return int(text)
    except (TypeError, ValueError):
        try:
            f = float(text)
        except (TypeError, ValueError):
            f = math.nan
        if not (math.isfinite(f) and f == int(f)):
            _fail("an integer", text)
        return int(f)


def option(rule: Rule) -> Callable[[str], float | int]:
    """The argparse type of a :class:`lctgames.core.validation.Rule`: the option takes exactly
    the values the library takes for that parameter, and says so in the same words.

    Integers may be written as float literals with an integral value (``1e6``), since
    that is how large counts are often written.

    >>> option(LEARNING_RATE)("0.8")
    0.8
    >>> option(COUNT)("1e3")
    1000
    """

    def parse(text: str) -> float | int:
        value = _integer(text) if rule.integer else _number(text)
        if not rule.contains(value):
            _fail(rule.what, text)
        if not rule.integer and abs(value) > MAX_MAGNITUDE:  # the library's bound too
            _fail(f"a number of magnitude at most {MAX_MAGNITUDE:g}", text)
        return value

    parse.__name__ = "integer" if rule.integer else "number"
    parse.__doc__ = f"{rule.what[0].upper()}{rule.what[1:]}."
    return parse


def float_range(
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> Callable[[str], float]:
    """A type for finite numbers in a range (``None``: unbounded on that side).

    >>> float_range(0, 1, low_open=True)("0.5")
    0.5
    """
    return option(Rule(False, low, high, low_open, high_open))


def int_range(low: int | None = None, high: int | None = None) -> Callable[[str], int]:
    """A type for whole numbers in ``[low, high]`` (``None``: unbounded).

    >>> int_range(1)("1e3")
    1000
    """
    return integer_option(Rule(True, low, high))


def integer_option(rule: Rule) -> Callable[[str], int]:
    """:func:`option` of an integer rule (typed: its values are ``int``).

    >>> integer_option(COUNT)("12")
    12
    """
    if not rule.integer:
        raise ValueError(f"integer_option needs an integer rule, not {rule.what!r}")
    # the parser of an integer rule returns what _integer returns, an int
    return cast(Callable[[str], int], option(rule))


def number_list(
    rule: Rule = FINITE, *, min_len: int = 1, max_len: int | None = None, what: str = "numbers"
) -> Callable[[str], tuple]:
    """A type for comma-separated values of one rule, e.g. ``--lengths 10,11``.

    >>> number_list(POSITIVE, min_len=2)("10, 11")
    (10.0, 11.0)
    """
    if max_len == min_len:
        count = f"{min_len} "
    elif max_len is None:
        count = f"{min_len} or more " if min_len > 1 else ""
    else:
        count = f"{min_len} to {max_len} "
    desc = f"{count}comma-separated {what}, each {rule.what}"
    one = option(rule)

    def parse(text: str) -> tuple:
        parts = [t.strip() for t in str(text).split(",")]
        if not (min_len <= len(parts) <= (max_len or len(parts))) or "" in parts:
            _fail(desc, text)
        try:
            return tuple(one(t) for t in parts)
        except argparse.ArgumentTypeError:
            _fail(desc, text)

    parse.__name__ = "list"
    return parse


def baseline(text: str) -> Baseline:
    """An aligned reward's counterfactual (:meth:`lctgames.team.Baseline.parse`), checked
    as the option is read, so its error names ``--baseline``."""
    from lctgames.errors import LctInputError
    from lctgames.team import Baseline

    try:
        return Baseline.parse(text)
    except LctInputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def gain(text: str) -> Gain:
    """A gain of passive time (:meth:`lctgames.games.gains.Gain.from_spec`), checked at once."""
    from lctgames.errors import LctInputError
    from lctgames.games.gains import Gain

    try:
        return Gain.from_spec(text, "gain")
    except LctInputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


#: Any finite number.
finite_float = option(FINITE)
#: A finite number > 0.
positive_float = option(POSITIVE)
#: A finite number >= 0.
non_negative_float = option(NON_NEGATIVE)
#: A cost weight w >= 0 (the same rule as the library's).
weight = option(WEIGHT)
#: A probability or rate in [0, 1] (exploration beta, discount gamma).
unit_interval = option(PROBABILITY)
#: A learning rate rho in (0, 1].
learning_rate = option(LEARNING_RATE)
#: A share in (0, 1].
fraction = option(SHARE)
#: A whole number >= 0.
non_negative_int = integer_option(NON_NEGATIVE_INT)
#: A whole number >= 1.
positive_int = integer_option(COUNT)
#: A random seed: what ``numpy.random.default_rng`` accepts as an int (>= 0).
seed = integer_option(SEED)
#: A payoff tolerance relative to the game's payoff range.
relative_tolerance = float_range(*TOLERANCE_RANGE)
relative_tolerance.__doc__ = (
    "A payoff tolerance relative to the payoff range, in [1e-14, 1e-3] (TOLERANCE_RANGE)."
)
#: A total-variation distance between two mixes: (0, 1).
tv_tolerance = float_range(0, 1, low_open=True, high_open=True)
tv_tolerance.__doc__ = "A total-variation distance between population mixes, in (0, 1)."


def name_list(text: str) -> tuple[str, ...]:
    """Comma-separated names (``agents,selector``): a tuple of distinct, non-empty names.

    >>> name_list("agents, selector,agents")
    ('agents', 'selector')
    """
    names = tuple(n.strip() for n in str(text).split(","))
    if not names or any(not n for n in names):
        _fail("comma-separated names", text)
    return tuple(dict.fromkeys(names))


#: Schemes of a Dask scheduler address that a command can connect to (``inproc://`` lives
#: inside one process; ``ucx://`` and ``ws://`` need extra packages and are not supported).
SCHEDULER_SCHEMES = ("tcp", "tls")
_HOST = re.compile(r"^(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9]([A-Za-z0-9._-]*[A-Za-z0-9])?)$")


def scheduler_address(text: str) -> str:
    """A Dask scheduler's address, ``[tcp://|tls://]HOST:PORT`` (HOST a name, an IPv4
    address or an ``[IPv6]`` address; PORT in 1..65535), checked where it enters: an
    address the connection could not use (empty, no port, another scheme) is refused
    at the option.

    >>> scheduler_address("tcp://10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    >>> scheduler_address("localhost:8786")
    'tcp://localhost:8786'
    """
    what = "a Dask scheduler address [tcp://|tls://]HOST:PORT"
    s = str(text).strip()
    scheme, sep, rest = s.partition("://")
    if not sep:
        scheme, rest = "tcp", s
    if scheme.lower() not in SCHEDULER_SCHEMES:
        _fail(f"{what} (not {scheme}://)", text)
    host, colon, port = rest.rpartition(":")
    if (
        not colon
        or not _HOST.match(host)
        or not (port.isascii() and port.isdigit() and 1 <= int(port) <= 65535)
    ):
        _fail(what, text)
    return f"{scheme.lower()}://{host}:{int(port)}"
