"""The axes of a convergence map: ``PARAM=a:b[:n][:log]`` or ``PARAM=v1,v2,...``
parsed (:func:`parse_axis`) and checked against the learner (:func:`validate_axes`).

Examples
--------
>>> parse_axis("rho=0.01:1:3:log").values
(0.01, 0.1, 1.0)
>>> parse_axis("agents=100,1000").values
(100.0, 1000.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.core.validation import check_nonnegative, check_unit
from lctgames.errors import LctInputError
from lctgames.learning.learners import make_learner

__all__ = [
    "RUN_PARAMETERS",
    "ALIASES",
    "Axis",
    "parse_axis",
    "vary_parameters",
    "check_run_value",
    "validate_axes",
]

#: Run parameters a map can vary (besides the learner's own): name -> requirement.
RUN_PARAMETERS = {
    "agents": "an integer >= 2",
    "rounds": "an integer >= 1",
    "conflict_fraction": "in (0, 1]",
    "noise": "a number >= 0 (s.d. of Gaussian reward noise)",
}

#: Other spellings of parameter names.
ALIASES = {
    "epsilon": "beta",
    "eps": "beta",
    "tau": "temperature",
    "conflict-fraction": "conflict_fraction",
}

_INTEGER = ("agents", "rounds")
_DEFAULT_POINTS = 5
_MAX_POINTS = 10_000


@dataclass(frozen=True)
class Axis:
    """One varied parameter of a map.

    Attributes
    ----------
    name : str
        Canonical parameter name (aliases resolved).
    values : tuple of float
        The grid values, in the order given (integers for ``agents`` and ``rounds``
        once validated).
    log : bool
        Log-spaced (the plots use a log axis).
    spec : str
        The text it was parsed from.
    """

    name: str
    values: tuple
    log: bool = False
    spec: str = ""

    def to_dict(self) -> dict:
        return {"name": self.name, "values": list(self.values), "log": self.log, "spec": self.spec}


def _usage(text: str, why: str) -> LctInputError:
    return LctInputError(
        f"--vary {text}: {why}; expected PARAM=a:b[:n][:log] (n points from a to b, evenly "
        "or log-spaced) or PARAM=v1,v2,..."
    )


def _number(text: str, s: str, what: str) -> float:
    try:
        x = float(s)
    except ValueError:
        raise _usage(text, f"{what} {s!r} is not a number") from None
    if not math.isfinite(x):
        raise _usage(text, f"{what} {s!r} is not a finite number")
    return x


def _round(x: float) -> float:
    """Four significant digits: grid values that read well and hash the same on rerun."""
    return float(f"{x:.4g}")


def parse_axis(text: str) -> Axis:
    """Parse ``PARAM=a:b[:n][:log]`` or ``PARAM=v1,v2,...`` into an :class:`Axis`.

    A range gives ``n`` (default 5) values from ``a`` to ``b`` (``a < b``), evenly spaced
    or, with ``log``, geometrically (``a > 0``); they are rounded to four significant
    digits (to integers for ``agents`` and ``rounds``).  A list gives its values as
    written.  The parameter name is not checked here (:func:`validate_axes` does,
    against the learner).

    Raises
    ------
    LctInputError
        One line naming the text and what is wrong.

    Examples
    --------
    >>> parse_axis("beta=0:0.2:3").values
    (0.0, 0.1, 0.2)
    >>> parse_axis("rho=0.005:0.8:log").values
    (0.005, 0.01778, 0.06325, 0.2249, 0.8)
    """
    name, sep, spec = str(text).partition("=")
    name = name.strip().lower()
    name = ALIASES.get(name, name)
    if not sep or not name or not spec.strip():
        raise _usage(text, "missing PARAM= or its values")
    spec = spec.strip()
    if ":" not in spec:
        values = tuple(_number(text, s.strip(), "value") for s in spec.split(","))
        if len(set(values)) < len(values):
            raise _usage(text, "a value is repeated")
        return Axis(name, values, False, str(text))
    parts = [s.strip() for s in spec.split(":")]
    log = parts[-1].lower() == "log"
    if log:
        parts = parts[:-1]
    if len(parts) not in (2, 3):
        raise _usage(text, "a range has two ends and an optional number of points")
    a = _number(text, parts[0], "start")
    b = _number(text, parts[1], "end")
    n = _DEFAULT_POINTS
    if len(parts) == 3:
        try:
            n = int(parts[2])
        except ValueError:
            raise _usage(text, f"the number of points {parts[2]!r} is not an integer") from None
        if not 2 <= n <= _MAX_POINTS:
            raise _usage(text, f"the number of points must be 2..{_MAX_POINTS}, got {n}")
    if not a < b:
        raise _usage(text, f"the start must be smaller than the end, got {a:g}:{b:g}")
    if log and not a > 0:
        raise _usage(text, f"a log-spaced range needs a start > 0, got {a:g}")
    grid = np.geomspace(a, b, n) if log else np.linspace(a, b, n)
    if name in _INTEGER:  # agents, rounds: the nearest integers
        values = tuple(float(round(v)) for v in grid)
        if len(set(values)) < n:
            raise _usage(text, f"{n} points repeat as integers: use fewer")
    else:
        values = tuple(_round(float(v)) for v in grid)
        if len(set(values)) < n:
            raise _usage(text, f"{n} points are too many for four significant digits")
    return Axis(name, values, log, str(text))


def vary_parameters(learner: str, **learner_params) -> tuple[str, ...]:
    """The parameters a map of ``learner`` (with its fixed parameters, e.g.
    ``choice="boltzmann"``) can vary: the learner's numeric parameters (those it uses:
    Q-learning's ``temperature`` only with Boltzmann choice, its ``beta`` only with
    ε-greedy choice) and :data:`RUN_PARAMETERS`."""
    params = make_learner(learner, **learner_params).params
    own = tuple(k for k, v in params.items() if not isinstance(v, str))
    return own + tuple(RUN_PARAMETERS)


def check_run_value(name: str, value: float):
    """``value`` of the run parameter ``name`` (of :data:`RUN_PARAMETERS`) checked: an
    integer for ``agents`` (>= 2) and ``rounds`` (>= 1), a share in (0, 1] for
    ``conflict_fraction``, a number >= 0 for ``noise``.

    Raises
    ------
    LctInputError
        One line naming the parameter and its requirement.
    """
    if name in _INTEGER:
        low = 2 if name == "agents" else 1
        if value != int(value) or value < low:
            raise LctInputError(f"{name} must be {RUN_PARAMETERS[name]}, got {value:g}")
        return int(value)
    if name == "conflict_fraction":
        return check_unit("conflict_fraction", value, open_low=True)
    return check_nonnegative("noise", value)


def validate_axes(axes, learner: str, learner_params: dict | None = None, fixed=()) -> tuple:
    """Check every axis against the learner: a known parameter, not repeated, not also
    fixed, every value in range.  Returns the axes with run-parameter values as
    integers where needed.

    Parameters
    ----------
    axes : iterable of Axis
    learner : str
        A learner name of :data:`lctgames.learning.learners.LEARNERS`.
    learner_params : dict, optional
        The learner's fixed parameters (they decide which parameters it uses).
    fixed : iterable of str
        Names set explicitly elsewhere (e.g. by ``--rho``): varying them too is an error.

    Raises
    ------
    LctInputError
        One line naming the axis; an unknown parameter lists the valid ones.
    """
    learner_params = {k: v for k, v in (learner_params or {}).items() if v is not None}
    valid = vary_parameters(learner, **learner_params)
    fixed = set(fixed) | set(learner_params)
    seen = set()
    out = []
    for ax in axes:
        if ax.name not in valid:
            raise LctInputError(
                f"--vary {ax.spec}: {ax.name!r} is not a parameter of learner {learner!r}"
                f"{_choice_note(learner, learner_params)}; valid: {', '.join(valid)}"
            )
        if ax.name in seen:
            raise LctInputError(f"--vary {ax.spec}: {ax.name} is varied twice")
        if ax.name in fixed:
            raise LctInputError(
                f"--vary {ax.spec}: {ax.name} also has a fixed value "
                f"(--{ax.name.replace('_', '-')}); give one of them"
            )
        seen.add(ax.name)
        values = []
        for v in ax.values:
            try:
                if ax.name in RUN_PARAMETERS:
                    values.append(check_run_value(ax.name, v))
                else:
                    make_learner(learner, **learner_params, **{ax.name: v})
                    values.append(v)
            except LctInputError as exc:
                raise LctInputError(f"--vary {ax.spec}: {exc}") from None
        out.append(Axis(ax.name, tuple(values), ax.log, ax.spec))
    return tuple(out)


def _choice_note(learner: str, params: dict) -> str:
    if learner == "q":
        return f" with choice {params.get('choice', 'epsilon')}"
    return ""
