"""Gain functions of passive (task-execution) time, shared by every LCT game model.

A :class:`Gain` is one of a few parametric families (linear, affine, power, log,
saturating).  :meth:`Gain.from_spec` reads the model-file form (``{"type": "power",
"gamma": 0.5}``), the keyed string form (``"power:k=2,gamma=0.5"``) and the short CLI
names ``identity``, ``linear:K``, ``affine:K,C``, ``sqrt``, ``log1p``, ``power:E``.

References
----------
thesis §5.2, eq. 5.1 (``gain(I^p)``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lctgames.core.validation import FINITE, POSITIVE
from lctgames.errors import LctInputError

__all__ = ["Gain"]


_GAIN_PARAMS = {
    "linear": {"k": 1.0},
    "affine": {"k": 1.0, "c": 0.0},
    "power": {"k": 1.0, "gamma": 0.5},
    "log": {"k": 1.0, "s": 1.0},
    "saturating": {"k": 1.0, "s": 1.0},
}


@dataclass(frozen=True)
class Gain:
    """A gain function of passive (task-execution) time, ``gain(x)`` for ``x >= 0``.

    Parameters
    ----------
    kind : {"linear", "affine", "power", "log", "saturating"}
        ``linear``: ``k·x``; ``affine``: ``k·x + c``; ``power``: ``k·x**gamma``;
        ``log``: ``k·log(1 + x/s)``; ``saturating``: ``k·(1 − exp(−x/s))``.
    params : dict
        The parameters of that family (missing ones take the defaults ``k = 1``,
        ``c = 0``, ``gamma = 0.5``, ``s = 1``).

    Raises
    ------
    LctInputError
        Unknown kind or parameter, a value that is no finite number, or a gain that
        would not increase with passive time: ``k``, ``gamma`` and ``s`` must be > 0.

    References
    ----------
    thesis §5.2, eq. 5.1 (``gain(I^p)``; the thesis assumes gains increase with time).
    """

    kind: str = "linear"
    params: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in _GAIN_PARAMS:
            raise LctInputError(
                f"gain type must be one of {sorted(_GAIN_PARAMS)}, got {self.kind!r}"
            )
        full = dict(_GAIN_PARAMS[self.kind])
        for key, value in dict(self.params).items():
            if key not in full:
                raise LctInputError(
                    f"gain {self.kind!r} has parameters {sorted(full)}, got unknown {key!r}"
                )
            # the scale k and the shapes gamma, s must be > 0 for the gain to increase
            # with passive time (thesis §5.2); the offset c may be any number
            rule = FINITE if key == "c" else POSITIVE
            full[key] = rule.check(f"gain {self.kind!r}: parameter {key!r}", value)
        object.__setattr__(self, "params", full)

    def __call__(self, x: Any) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        p = self.params
        if self.kind == "linear":
            return p["k"] * x
        if self.kind == "affine":
            return p["k"] * x + p["c"]
        if self.kind == "power":
            return p["k"] * np.power(x, p["gamma"])
        if self.kind == "log":
            return p["k"] * np.log1p(x / p["s"])
        return p["k"] * -np.expm1(-x / p["s"])

    @property
    def is_identity(self) -> bool:
        """True for ``gain(x) = x`` (the case in which payoff = T·(1 − EI) exactly)."""
        p = self.params
        return self.kind in ("linear", "affine") and p["k"] == 1.0 and p.get("c", 0.0) == 0.0

    def to_dict(self) -> dict:
        """``{"type": kind, **params}`` as in the model JSON file."""
        return {"type": self.kind, **self.params}

    @classmethod
    def from_spec(cls, spec: Any, source: str = "gain") -> Gain:
        """A gain from a dict (model file), a ``Gain``, or a string.

        Strings: ``"power:k=2,gamma=0.5"`` (family and parameters), or the names that
        the CLI's ``--gain`` takes: ``identity``, ``linear:K``,
        ``affine:K,C``, ``sqrt``, ``log1p``, ``power:E``.
        """
        if isinstance(spec, Gain):
            return spec
        if spec is None:
            return cls()
        if isinstance(spec, str):
            legacy = _legacy_gain(spec.strip())
            if legacy is not None:
                return legacy
            kind, _, rest = spec.partition(":")
            params: dict[str, float] = {}
            for item in filter(None, (s.strip() for s in rest.split(","))):
                key, eq, value = item.partition("=")
                try:
                    params[key.strip()] = float(value)
                except ValueError:
                    raise LctInputError(
                        f"{source}: expected key=number in {spec!r}, got {item!r}"
                    ) from None
                if not eq:
                    raise LctInputError(f"{source}: expected key=number in {spec!r}, got {item!r}")
            return cls(kind.strip(), params)
        if isinstance(spec, dict):
            d = dict(spec)
            kind = d.pop("type", "linear")
            try:
                return cls(str(kind), d)
            except LctInputError as exc:
                raise LctInputError(f"{source}: {exc}") from None
        raise LctInputError(f"{source}: expected an object like {{'type': 'linear'}}, got {spec!r}")

    def __str__(self) -> str:
        args = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"{self.kind}({args})"


def _legacy_gain(spec: str) -> Gain | None:
    """Short gain names (``identity``, ``sqrt``, ``linear:K`` ...) as :class:`Gain` objects."""
    fixed = {"identity": Gain(), "sqrt": Gain("power", {"gamma": 0.5}), "log1p": Gain("log")}
    if spec in fixed:
        return fixed[spec]
    name, _, arg = spec.partition(":")
    if name not in ("linear", "affine", "power") or not arg or "=" in arg:
        return None
    try:
        vals = [float(v) for v in arg.split(",")]
    except ValueError:
        raise LctInputError(f"gain {spec!r}: expected numbers after '{name}:'") from None
    keys = {"linear": ["k"], "affine": ["k", "c"], "power": ["gamma"]}[name]
    if len(vals) != len(keys):
        raise LctInputError(f"gain {spec!r}: '{name}' takes {len(keys)} number(s)")
    return Gain(name, dict(zip(keys, vals, strict=True)))
