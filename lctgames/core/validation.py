"""Checks of the values that cross the library's boundary, and run seeds.

One :class:`Rule` per kind of parameter says which values it may take (type and range),
and the same rule checks a value wherever it enters: a library function's argument
(:meth:`Rule.check`), a command-line option (:func:`lctgames.cli.types.option`), a sweep
config key (:class:`lctgames.sweep.Param`).  The named rules below are the project's
conventions, so that, e.g., a learning rate means the same thing in ``check``, ``maze``
and ``paths``:

===================  ===========================  ===========================================
rule                 values                       for
===================  ===========================  ===========================================
``PROBABILITY``      number in [0, 1]             exploration β, discount γ, forgetting φ
``LEARNING_RATE``    number in (0, 1]             learning rate ρ (0 never learns)
``SHARE``            number in (0, 1]             a non-empty share (conflict fraction)
``WEIGHT``           number >= 0                  cost weights w (EI), ACIM weights
``NON_NEGATIVE``     number >= 0                  noise levels, crowding delays
``POSITIVE``         number > 0                   horizons, durations, temperatures, scales
``FINITE``           any finite number            offsets, payoffs
``COUNT``            integer >= 1                 agents, trials, rounds, replicates, steps
``NON_NEGATIVE_INT`` integer >= 0                 bootstrap replicates, workers
``SEED``             integer >= 0                 every random seed
===================  ===========================  ===========================================

Every real number is also bounded in magnitude by :data:`MAX_MAGNITUDE` (``1e100``):
a value from a file or an option is multiplied by another (a weight by a cost, a count
of cycles by a payoff) or squared (variances); below the bound no such product
overflows double precision, so a huge but finite value gives one clean line instead of
overflow warnings and a misleading result.

Every error is an :class:`lctgames.errors.LctInputError` naming the parameter, the bad
value and the valid range (the CLI prints that line and exits 2).  Inner kernels never
re-check.

:func:`concrete_seed` turns any accepted ``seed`` into the integer a result records, so
that a recorded seed always reproduces the run.

Examples
--------
>>> check_unit("beta", 0.2)
0.2
>>> check_unit("rho", 0.0, open_low=True)
Traceback (most recent call last):
    ...
lctgames.errors.LctInputError: rho must be a number in (0, 1], got 0.0
>>> check_positive("horizon", 50)
50.0
>>> check_nonnegative("cost weight w", -1)
Traceback (most recent call last):
    ...
lctgames.errors.LctInputError: cost weight w must be a number >= 0, got -1
>>> COUNT.check("agents", 0)
Traceback (most recent call last):
    ...
lctgames.errors.LctInputError: agents must be an integer >= 1, got 0
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np

from lctgames.errors import LctInputError

__all__ = [
    "SeedLike",
    "MAX_MAGNITUDE",
    "Rule",
    "FINITE",
    "PROBABILITY",
    "LEARNING_RATE",
    "SHARE",
    "WEIGHT",
    "NON_NEGATIVE",
    "POSITIVE",
    "COUNT",
    "NON_NEGATIVE_INT",
    "SEED",
    "check_number",
    "check_unit",
    "check_positive",
    "check_nonnegative",
    "check_magnitudes",
    "check_label",
    "concrete_seed",
    "generator",
]

#: Largest magnitude of a real number accepted from a user (option, file field, config).
#: Products of two such numbers (1e200), and sums of the squares of a billion of them,
#: stay far below the largest double (1.8e308).
MAX_MAGNITUDE = 1e100
# Means and sums of values at the bound may round a few ulps above it.
_LIMIT = MAX_MAGNITUDE * (1 + 1e-9)

#: What a ``seed`` argument accepts (anything :func:`numpy.random.default_rng` takes).
SeedLike: TypeAlias = (
    int
    | np.integer
    | Sequence[int]
    | np.random.SeedSequence
    | np.random.BitGenerator
    | np.random.Generator
    | None
)


def _fmt(x: float) -> str:
    return f"{x:g}"


def _too_large(name: str, value: Any) -> LctInputError:
    shown = value if isinstance(value, str) else repr(value)
    return LctInputError(
        f"{name} must be at most {MAX_MAGNITUDE:g} in magnitude (larger values overflow "
        f"double precision in products and squares), got {shown}"
    )


def check_number(name: str, value: Any) -> float:
    """``value`` as a finite float of magnitude at most :data:`MAX_MAGNITUDE`; a bool, a
    string, a non-number, NaN or infinity is an error.

    >>> check_number("weight", 3)
    3.0
    """
    if isinstance(value, bool | np.bool_ | str | bytes):  # float("0.5") is no number
        raise LctInputError(f"{name} must be a number, got {value!r}")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the float range
        digits = int(abs(int(value)).bit_length() * math.log10(2)) + 1  # str() has a limit
        raise _too_large(name, f"an integer of about {digits} digits") from None
    except (TypeError, ValueError):
        raise LctInputError(f"{name} must be a number, got {value!r:.60}") from None
    if not math.isfinite(x):
        raise LctInputError(f"{name} must be a finite number, got {value!r}")
    if abs(x) > _LIMIT:
        raise _too_large(name, value)
    return x


def check_magnitudes(name: str, values: Any) -> np.ndarray:
    """``values`` as a float array whose entries are finite numbers of magnitude at most
    :data:`MAX_MAGNITUDE`; the error names the first bad entry (``name[i, j]``).

    >>> check_magnitudes("A", [[1, 2], [3, 1e200]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: A[1, 1] must be at most 1e+100 in magnitude (...), got 1e+200
    """
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise LctInputError(f"{name} must hold numbers only") from None
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(arr) <= _LIMIT)  # NaN fails the comparison
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        where = f"{name}[{', '.join(map(str, idx))}]" if idx else name
        v = float(arr[idx])
        if not math.isfinite(v):
            raise LctInputError(f"{where} must be a finite number, got {v}")
        raise _too_large(where, v)
    return arr


@dataclass(frozen=True)
class Rule:
    """The values one parameter may take: a number or an integer, within a range.

    Parameters
    ----------
    integer : bool
        Whole numbers only (an ``int`` or numpy integer; a bool is no integer).
    low, high : float, optional
        Bounds (None: unbounded on that side; real numbers are always bounded in
        magnitude by :data:`MAX_MAGNITUDE`).
    low_open, high_open : bool
        Whether the bound itself is excluded.

    Examples
    --------
    >>> LEARNING_RATE.what
    'a number in (0, 1]'
    >>> LEARNING_RATE.check("rho", 0.8)
    0.8
    >>> Rule(integer=True, low=2, high=12).check("agents", 13)
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: agents must be an integer in [2, 12], got 13
    """

    integer: bool = False
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    @property
    def what(self) -> str:
        """The rule in words: ``"a number in (0, 1]"``, ``"an integer >= 1"``..."""
        kind = "an integer" if self.integer else "a number"
        lo, hi = self.low, self.high
        if lo is not None and hi is not None:
            a, b = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"{kind} in {a}{_fmt(lo)}, {_fmt(hi)}{b}"
        if lo is not None:
            return f"{kind} {'>' if self.low_open else '>='} {_fmt(lo)}"
        if hi is not None:
            return f"{kind} {'<' if self.high_open else '<='} {_fmt(hi)}"
        return kind if self.integer else "a finite number"

    def contains(self, x: float) -> bool:
        """Whether the number ``x`` (already of the right type) is in the range."""
        if self.low is not None and (x < self.low or (self.low_open and x == self.low)):
            return False
        if self.high is not None and (x > self.high or (self.high_open and x == self.high)):
            return False
        return True

    def check(self, name: str, value: Any) -> Any:
        """``value`` as an ``int`` or ``float`` if the rule allows it.

        Raises
        ------
        LctInputError
            ``"NAME must be WHAT, got VALUE"`` (or why the number itself is refused:
            not finite, too large in magnitude).
        """
        x: float | int
        if self.integer:
            if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
                raise LctInputError(f"{name} must be {self.what}, got {value!r:.60}")
            x = int(value)
        else:
            try:
                x = check_number(name, value)
            except LctInputError:
                if not isinstance(value, int | float | np.number) or isinstance(value, bool):
                    raise LctInputError(f"{name} must be {self.what}, got {value!r:.60}") from None
                try:  # a number out of this rule's range says the range
                    out = math.isfinite(float(value)) and not self.contains(float(value))
                except OverflowError:
                    out = False
                if out:
                    raise LctInputError(f"{name} must be {self.what}, got {value!r}") from None
                raise
        if not self.contains(x):
            raise LctInputError(f"{name} must be {self.what}, got {value!r}")
        return x


#: Any finite number (of magnitude at most MAX_MAGNITUDE).
FINITE = Rule()
#: A probability: exploration β, discount γ, forgetting φ (thesis Algorithm 1).
PROBABILITY = Rule(low=0.0, high=1.0)
#: A learning rate ρ in (0, 1]: ρ = 0 would never learn (thesis Algorithm 1).
LEARNING_RATE = Rule(low=0.0, high=1.0, low_open=True)
#: A share in (0, 1] of something that must not be empty.
SHARE = Rule(low=0.0, high=1.0, low_open=True)
#: A finite number >= 0: noise levels, delays, exponents.
NON_NEGATIVE = Rule(low=0.0)
#: A cost weight w >= 0 (EI's ``(I^a + w C)/(I^a + I^p)``, ACIM's weights).
WEIGHT = NON_NEGATIVE
#: A number > 0: horizons, durations, temperatures, scales.
POSITIVE = Rule(low=0.0, low_open=True)
#: A whole number >= 1: agents, trials, rounds, replicates, steps.
COUNT = Rule(integer=True, low=1)
#: A whole number >= 0.
NON_NEGATIVE_INT = Rule(integer=True, low=0)
#: A random seed: what ``numpy.random.default_rng`` accepts as an int.
SEED = NON_NEGATIVE_INT


def check_unit(name: str, value: Any, *, open_low: bool = False) -> float:
    """``value`` as a float in ``[0, 1]`` (``(0, 1]`` with ``open_low``): :data:`PROBABILITY`
    or :data:`LEARNING_RATE`.

    For probabilities and rates: exploration β, learning rate ρ, discount γ (thesis
    Algorithm 1).
    """
    return (LEARNING_RATE if open_low else PROBABILITY).check(name, value)


def check_positive(name: str, value: Any) -> float:
    """``value`` as a positive finite float (a horizon ``T``, a temperature, a scale)."""
    return POSITIVE.check(name, value)


def check_nonnegative(name: str, value: Any) -> float:
    """``value`` as a finite float ``>= 0`` (a cost weight ``w``, a noise level)."""
    return NON_NEGATIVE.check(name, value)


def mix_shares(name: str, values: Any, m: int | None = None) -> np.ndarray:
    """``values`` as a mix: finite shares ``>= 0`` with a positive sum, normalised to 1
    (one per method when ``m`` is given).  ``values`` may be a sequence of numbers or
    their comma-separated text (``"1,1,2"``).

    >>> mix_shares("--mix", "1,1,2").tolist()
    [0.25, 0.25, 0.5]
    """
    if isinstance(values, str):
        try:
            values = [float(v) for v in values.split(",")]
        except ValueError:
            raise LctInputError(f"{name} must be comma-separated numbers, got {values!r}") from None
    x = check_magnitudes(f"{name} share", values).astype(float).ravel()
    if x.size == 0 or np.any(x < 0) or x.sum() <= 0:
        shown = ",".join(f"{v:g}" for v in x)
        raise LctInputError(
            f"{name} needs finite shares >= 0 with a positive sum, got {shown or 'none'}"
        )
    if m is not None and x.size != m:
        shown = ",".join(f"{v:g}" for v in x)
        raise LctInputError(f"{name} needs {m} shares (one per method), got {x.size}: {shown}")
    return x / x.sum()


def concrete_seed(seed: SeedLike) -> int | list[int] | None:
    """The seed a run uses and records in its result: plain JSON data that, passed again,
    gives the same run.

    An integer ``>= 0`` is kept as it is, a sequence of such integers (``[base, cell]``)
    as a list, and ``None`` stays None (fresh entropy, nothing to record).  From anything
    else :func:`numpy.random.default_rng` accepts (a ``Generator``, which advances, a
    ``SeedSequence``, a ``BitGenerator``) one integer below ``2**63`` is drawn.  The run
    then uses ``default_rng(concrete_seed(seed))``; a result never records a generator's
    ``repr``.

    Raises
    ------
    LctInputError
        A negative integer, a bool or a value ``default_rng`` refuses.

    Examples
    --------
    >>> concrete_seed(7)
    7
    >>> concrete_seed((3, 1))
    [3, 1]
    >>> a = concrete_seed(np.random.default_rng(1))
    >>> a == concrete_seed(np.random.default_rng(1)) and isinstance(a, int)
    True
    """
    if seed is None:
        return None
    if isinstance(seed, bool | np.bool_):
        raise LctInputError(f"seed must be an integer >= 0 or a Generator, got {seed!r}")
    if isinstance(seed, int | np.integer):
        if seed < 0:
            raise LctInputError(f"seed must be an integer >= 0, got {seed}")
        return int(seed)
    try:
        rng = np.random.default_rng(seed)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"seed: {seed!r:.60} cannot seed a generator ({exc})") from None
    if isinstance(seed, list | tuple) and all(
        isinstance(s, int | np.integer) and not isinstance(s, bool) for s in seed
    ):
        return [int(s) for s in seed]  # as given: default_rng of it is the same stream
    return int(rng.integers(2**63))


def generator(seed: SeedLike, name: str = "seed") -> np.random.Generator:
    """:func:`numpy.random.default_rng` of ``seed``, with a user's mistake (a negative
    integer, a bool, a string) as an :class:`~lctgames.errors.LctInputError` naming
    ``name`` instead of numpy's ``ValueError``/``TypeError``.  A ``Generator`` is returned
    as it is (it goes on advancing).

    >>> generator(-1)
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: seed must be an integer >= 0, got -1
    """
    if isinstance(seed, bool | np.bool_ | int | np.integer):
        return np.random.default_rng(SEED.check(name, seed))
    try:
        return np.random.default_rng(seed)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"{name}: {seed!r:.60} cannot seed a generator ({exc})") from None


#: Characters no label may hold: the control characters (NUL, tab, newline, carriage
#: return, escape, ...); they break printed tables and the files written from the labels.
LABEL_FORBIDDEN = re.compile("[\x00-\x1f\x7f-\x9f]")


def _kind_of(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return repr(value)[:60]


def check_label(name: str, value: Any) -> str:
    """``value`` as a label (a method, robot, trial or state identifier): a non-empty
    string without control characters, or a number, whose text is the label (``7`` and
    ``7.0`` are ``"7"``).

    A boolean, null, a list or an object is no label (it used to be stored as its
    Python text, ``"True"`` or ``"['a']"``).

    >>> check_label("method", 7.0)
    '7'
    >>> check_label("method", ["a"])
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: method must be a string, got a list
    >>> check_label("robot", "a" + chr(0))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: robot must not hold control characters ..., got 'a\\x00'
    """
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, str | int | float | np.integer | np.floating
    ):
        raise LctInputError(f"{name} must be a string, got {_kind_of(value)}")
    if isinstance(value, float | np.floating):
        if not math.isfinite(value):
            raise LctInputError(f"{name} must be a string, got {value!r}")
        text = str(int(value)) if float(value).is_integer() else repr(float(value))
    elif isinstance(value, int | np.integer):
        if int(value).bit_length() > 1000:  # str() refuses 4300 digits; no label is this long
            raise LctInputError(f"{name} must be a string, got an integer of over 300 digits")
        text = str(int(value))
    else:
        text = value
    if not text.strip():
        raise LctInputError(f"{name} must be a non-empty string, got {text!r}")
    if LABEL_FORBIDDEN.search(text):
        raise LctInputError(
            f"{name} must not hold control characters or line breaks, got {text[:60]!r}"
        )
    return text
