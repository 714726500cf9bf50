"""Coordination methods of the foraging simulator: names, parameters and parsing.

A method is named by a string, optionally with one numeric parameter after a colon:

``noise`` / ``noise:g``
    Virtual repulsion from nearby robots plus a random heading vector of gain ``g``
    (default 1.0), until no robot is within the conflict distance (Balch & Arkin 1998).
``aggression`` / ``aggression:p``
    Stop for a moment, then at random be *meek* (back away from the opponent for a while,
    probability ``p``, default 0.5) or *aggressive* (push on towards the task target for a
    while) (Vaughan et al. 2000).
``repel`` / ``repel:d``
    Back away from the opponent for ``d`` robot radii (default 3; the thesis uses
    1, 2, 3, 5, 7 and 10), then resume the task (Rosenfeld et al. 2008).

Conflict distance as part of the method (thesis §6.1): a suffix ``@x`` gives the method its
own conflict distance ``x`` in robot radii (edge to edge, like
``ForagingConfig.conflict_distance``), e.g. ``repel@8``, ``aggression:0.3@2`` or
``noise:2@4``.  A set such as ``repel@2,repel@8,aggression@2,aggression@8`` is the product
M x R of methods and conflict definitions, and every selector (fixed, RND, EI, ACIM) works on
it unchanged.  A method without ``@`` uses the world's ``conflict_distance``.  How the
simulator decides *when* to declare a conflict when the radii differ is documented in
:mod:`lctgames.sim.foraging` (a robot watches at the radius of the combination it holds:
the one chosen at its previous conflict).

The label written into event logs is the name as given, lower-cased (``"repel"`` and
``"repel:5"`` are different labels; ``"repel"`` and ``"repel:3"`` are the same method and
may not both appear in one method set; ``"repel@8"`` and ``"repel:3@8"`` likewise).

References
----------
Thesis §2.1 (the three method families), §4.2 (their use in TeamBots foraging) and §6.1
(conflict definitions folded into the methods: ``m_x`` is method ``m`` at distance ``x``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from lctgames.errors import LctInputError

__all__ = ["MethodSpec", "parse_method", "parse_methods", "method_key", "KINDS", "DEFAULT_PARAMS"]

#: Method families, in the order of their integer codes inside the simulator.
KINDS = ("noise", "aggression", "repel")

#: Default parameter of each family (noise gain, meek probability, repel distance in radii).
DEFAULT_PARAMS = {"noise": 1.0, "aggression": 0.5, "repel": 3.0}

_PARAM_RANGE = {
    "noise": (0.0, 100.0, "a noise gain in [0, 100]"),
    "aggression": (0.0, 1.0, "a meek probability in [0, 1]"),
    "repel": (0.0, 100.0, "a back-away distance in robot radii in (0, 100]"),
}


@dataclass(frozen=True)
class MethodSpec:
    """One parameterized coordination method.

    Attributes
    ----------
    label : str
        The name used in event logs and tables (as given, lower-cased).
    kind : str
        One of :data:`KINDS`.
    param : float
        Noise gain, meek probability, or repel distance in robot radii.
    radius : float or None
        The method's own conflict distance in robot radii (``@x``), or None to use the
        world's ``conflict_distance``.
    """

    label: str
    kind: str
    param: float
    radius: float | None = None

    def conflict_distance(self, default: float) -> float:
        """The conflict distance (robot radii) this method declares conflicts at."""
        return default if self.radius is None else self.radius

    @property
    def code(self) -> int:
        """Integer code of the family (index into :data:`KINDS`)."""
        return KINDS.index(self.kind)

    @property
    def key(self) -> tuple:
        """The method's identity: family, parameter and conflict distance (labels that
        differ only in spelling, ``"repel"`` and ``"repel:3"``, have the same key)."""
        return (self.kind, self.param, self.radius)


def parse_method(text: str) -> MethodSpec:
    """Parse one method name such as ``"noise"``, ``"repel:5"``, ``"aggression:0.3"`` or,
    with its own conflict distance in robot radii, ``"repel@8"`` / ``"repel:5@8"``.

    Raises
    ------
    LctInputError
        Unknown family, a parameter that is not a number, or one out of range.
    """
    if not isinstance(text, str):
        raise LctInputError(f"method name must be a string, got {text!r}")
    label = text.strip().lower()
    body, at, rad_text = label.partition("@")
    radius = None
    if at:
        try:
            radius = float(rad_text)
        except ValueError:
            raise LctInputError(
                f"method {text!r}: conflict distance {rad_text!r} after '@' is not a number "
                "(expected robot radii in [0, 100], e.g. 'repel@8')"
            ) from None
        if not (math.isfinite(radius) and 0.0 <= radius <= 100.0):
            raise LctInputError(
                f"method {text!r}: conflict distance {radius:g} out of range (expected [0, 100])"
            )
        base = parse_method(body)
        return MethodSpec(
            label=f"{base.label}@{rad_text.strip()}",
            kind=base.kind,
            param=base.param,
            radius=radius,
        )
    kind, sep, rest = label.partition(":")
    kind = kind.strip()
    if kind not in KINDS:
        raise LctInputError(
            f"unknown coordination method {text!r}; known: {', '.join(KINDS)} "
            "(optionally with a parameter, e.g. 'repel:5')"
        )
    if not sep:
        return MethodSpec(label=kind, kind=kind, param=DEFAULT_PARAMS[kind])
    lo, hi, what = _PARAM_RANGE[kind]
    try:
        value = float(rest)
    except ValueError:
        raise LctInputError(
            f"method {text!r}: parameter {rest!r} is not a number (expected {what})"
        ) from None
    bad = not math.isfinite(value) or value < lo or value > hi
    if kind == "repel" and value <= 0:
        bad = True
    if bad:
        raise LctInputError(f"method {text!r}: parameter {value:g} out of range (expected {what})")
    return MethodSpec(label=f"{kind}:{rest.strip()}", kind=kind, param=value)


def parse_methods(methods: str | Iterable[str | MethodSpec]) -> tuple[MethodSpec, ...]:
    """Parse a comma-separated string or a sequence of names (or specs) into specs.

    Raises
    ------
    LctInputError
        An empty set, an invalid name, or the same method given twice.
    """
    items: list[str | MethodSpec]
    if isinstance(methods, str):
        items = [m for m in methods.split(",") if m.strip()]
    else:
        items = list(methods)
    if not items:
        raise LctInputError("at least one coordination method is needed, got none")
    specs = tuple(m if isinstance(m, MethodSpec) else parse_method(m) for m in items)
    seen: dict[tuple, str] = {}
    for s in specs:
        key = s.key
        if key in seen:
            raise LctInputError(
                f"coordination method {s.label!r} given twice (same as {seen[key]!r})"
            )
        seen[key] = s.label
    return specs


def method_key(name: str) -> tuple:
    """Identity of a foraging method name (``"repel"`` and ``"repel:3"`` are one method)."""
    return parse_method(name).key
