"""The path-choice experiment's parameters (:class:`PathConfig`), the path names and the
selectors' view of them."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import COUNT, MAX_MAGNITUDE, NON_NEGATIVE, POSITIVE, Rule
from lctgames.errors import LctInputError
from lctgames.sim.contract import ChoiceSpace

__all__ = ["PathConfig", "method_key", "choice_space"]


@dataclass(frozen=True, init=False)
class PathConfig:
    """One path-choice experiment.

    Parameters
    ----------
    n_agents : int
        K (2..12; the game enumeration has ``P^K`` profiles).
    lengths : sequence of float
        Free-flow travel time of each path (default ``(10, 11)``: path 1 slightly shorter).
    crowding : float
        Delay ``c`` per extra agent on the same path (default 0.4).
    exponent : float
        ``e`` in ``c (n - 1)^e`` (default 1).
    jitter : float in [0, 1)
        Speed factors are uniform in ``(1 - jitter, 1]`` (default 0.05).
    runs : int
        Runs per experiment (thesis: 21).
    period : float, optional
        Run period ``R``; default twice the worst-case travel time.
    """

    # The fields hold the checked values (the period always set); __init__ takes what the
    # parameters above allow, so it is written out.
    n_agents: int
    lengths: tuple[float, ...]
    crowding: float
    exponent: float
    jitter: float
    runs: int
    period: float

    def __init__(
        self,
        n_agents: int = 4,
        lengths: Sequence[float] = (10.0, 11.0),
        crowding: float = 0.4,
        exponent: float = 1.0,
        jitter: float = 0.05,
        runs: int = 21,
        period: float | None = None,
    ) -> None:
        set_ = object.__setattr__  # frozen
        K = Rule(integer=True, low=2, high=12).check("n_agents", n_agents)
        set_(self, "n_agents", K)
        try:
            L = tuple(POSITIVE.check("lengths", x) for x in lengths)
        except TypeError:
            raise LctInputError(f"lengths must be a sequence of numbers, got {lengths!r}") from None
        if not 2 <= len(L) <= 6:
            raise LctInputError(f"lengths must be 2..6 positive numbers, got {lengths}")
        set_(self, "lengths", L)
        set_(self, "crowding", NON_NEGATIVE.check("crowding", crowding))
        set_(self, "exponent", NON_NEGATIVE.check("exponent", exponent))
        set_(self, "jitter", Rule(low=0.0, high=1.0, high_open=True).check("jitter", jitter))
        set_(self, "runs", COUNT.check("runs", runs))
        try:
            worst = self.worst_time
        except OverflowError:
            worst = math.inf
        if not worst <= MAX_MAGNITUDE:
            raise LctInputError(
                "lengths, crowding, exponent: the worst-case travel time (longest length + "
                f"crowding * (n_agents - 1)^exponent) / (1 - jitter) is too large ({worst:g}); "
                "shorten the paths or lower the crowding delay or its exponent"
            )
        if period is None:
            R = 2.0 * worst
        else:
            R = POSITIVE.check("period", period)
            if R < worst:
                raise LctInputError(
                    f"period must be at least the worst-case travel time {worst:g}, got {R:g}"
                )
        set_(self, "period", R)

    @property
    def n_paths(self) -> int:
        return len(self.lengths)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(f"path{p + 1}" for p in range(self.n_paths))

    @property
    def worst_time(self) -> float:
        K = self.n_agents
        return (max(self.lengths) + self.crowding * (K - 1) ** self.exponent) / (1 - self.jitter)

    def delay(self, n: ArrayLike) -> np.ndarray:
        """Crowding delay ``c (n - 1)^e`` for ``n >= 1`` agents on a path."""
        k = np.asarray(n, dtype=float)
        return self.crowding * np.maximum(k - 1.0, 0.0) ** self.exponent


def method_key(name: str) -> str:
    """Identity of a path name: ``"path<p>"`` or the path number ``"<p>"`` (1-based).

    Raises
    ------
    LctInputError
        Anything else.
    """
    s = str(name).strip().lower()
    num = s[4:] if s.startswith("path") else s
    if not num.isdigit() or int(num) < 1:
        raise LctInputError(f"path {name!r}: expected a path number (1, 2, ...) or 'path<p>'")
    return f"path{int(num)}"


def choice_space(config: PathConfig) -> ChoiceSpace:
    """The selectors' view of a path experiment: the paths, no states."""
    return ChoiceSpace(config.labels, 1, method_key)
