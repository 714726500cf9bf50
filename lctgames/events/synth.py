"""Synthetic conflict-event logs with known ground truth.

A :class:`SynthModel` gives, for every joint cell (own method, opponent method), the
distributions of the active time, the passive time that follows and the coordination
cost.  :func:`synthesize` draws a valid event log of ``robots`` robots over a horizon
``T``: at each of its conflicts a robot draws its own method from its strategy and meets
an opponent picked at random among the other robots of its trial, whose method is drawn
from that robot's strategy; the intervals and the cost then come from the cell's
distributions.  Each robot's timeline is drawn on its own (the opponent's row of the same
encounter is not cross-linked in time), so every cell's intervals follow the model
exactly, which is what makes the log ground truth for the estimators.  A conflict that
would end after ``T`` is not recorded; the robot's last passive interval then runs to
``T`` (the last cycle is truncated at the horizon).  Since the two robots of an
encounter are not cross-linked, a row never has its opponent's row: where a row naming
``b`` happens to overlap a row of ``b`` naming this robot (which a log reads as the two
rows of one conflict), both are written without an opponent name.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core import budget
from lctgames.core.validation import COUNT, POSITIVE, Rule, generator
from lctgames.errors import LctInputError
from lctgames.events.log import EventLog
from lctgames.events.pairs import reciprocal_pairs

__all__ = ["Dist", "SynthModel", "synthesize", "default_model"]

_FAMILIES = ("gamma", "lognormal", "exponential", "uniform", "fixed")


@dataclass(frozen=True)
class Dist:
    """A non-negative distribution given by its family, mean and coefficient of variation.

    Parameters
    ----------
    family : {"gamma", "lognormal", "exponential", "uniform", "fixed"}
        "exponential" ignores ``cv`` (it is 1); "uniform" is on
        ``[mean (1 - sqrt(3) cv), mean (1 + sqrt(3) cv)]`` and needs ``cv <= 1/sqrt(3)``.
    mean : float
        Mean (>= 0).
    cv : float
        Standard deviation divided by the mean (>= 0).
    """

    family: str
    mean: float
    cv: float = 0.5

    def __post_init__(self):
        if self.family not in _FAMILIES:
            raise LctInputError(f"family must be one of {_FAMILIES}, got {self.family!r}")
        if not (np.isfinite(self.mean) and self.mean >= 0):
            raise LctInputError(f"mean must be a finite number >= 0, got {self.mean!r}")
        if not (np.isfinite(self.cv) and self.cv >= 0):
            raise LctInputError(f"cv must be a finite number >= 0, got {self.cv!r}")
        if self.family == "uniform" and self.cv > 1 / np.sqrt(3):
            raise LctInputError(f"a uniform distribution needs cv <= 0.577, got {self.cv}")

    def sample(self, rng: np.random.Generator, mean_scale: np.ndarray) -> np.ndarray:
        """Draws with means ``self.mean * mean_scale`` (one per entry)."""
        mu = self.mean * np.asarray(mean_scale, dtype=float)
        size = mu.shape
        if self.family == "fixed" or self.cv == 0 or self.mean == 0:
            return mu.copy()
        if self.family == "exponential":
            return rng.exponential(1.0, size) * mu
        if self.family == "gamma":
            k = 1.0 / self.cv**2
            return rng.gamma(k, 1.0 / k, size) * mu
        if self.family == "lognormal":
            s2 = np.log1p(self.cv**2)
            return rng.lognormal(-s2 / 2, np.sqrt(s2), size) * mu
        half = np.sqrt(3) * self.cv
        return rng.uniform(1 - half, 1 + half, size) * mu


@dataclass(frozen=True, init=False)
class SynthModel:
    """Per-cell distributions of active time, passive time and cost.

    Parameters
    ----------
    methods : tuple of str
    active, passive, cost : ndarray, shape (n, n)
        Means per cell ``[own method, opponent method]``.
    family : str
        Distribution family of all three quantities (see :class:`Dist`).
    cv : float
        Coefficient of variation of all three quantities.
    """

    # The fields hold the checked values (read-only float tables); __init__ takes what
    # the parameters above allow, so it is written out.
    methods: tuple[str, ...]
    active: np.ndarray
    passive: np.ndarray
    cost: np.ndarray
    family: str
    cv: float

    def __init__(
        self,
        methods: Sequence[str],
        active: ArrayLike,
        passive: ArrayLike,
        cost: ArrayLike,
        family: str = "gamma",
        cv: float = 0.5,
    ) -> None:
        n = len(methods)
        object.__setattr__(self, "methods", tuple(str(m) for m in methods))
        object.__setattr__(self, "family", family)
        object.__setattr__(self, "cv", cv)
        for name, values in (("active", active), ("passive", passive), ("cost", cost)):
            arr = np.array(values, dtype=float)
            if arr.shape != (n, n):
                raise LctInputError(f"{name} must have shape ({n}, {n}), got {arr.shape}")
            if not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise LctInputError(f"{name} means must be finite and >= 0")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.active + self.passive <= 0):
            raise LctInputError("every cell needs a positive mean cycle (active + passive)")
        Dist(self.family, 1.0, self.cv)  # validates family and cv

    def true_ei(self, weight: float = 1.0) -> np.ndarray:
        """EI of the cell means, ``(a + w c) / (a + p)``: what the −EI game estimates."""
        return (self.active + weight * self.cost) / (self.active + self.passive)


def default_model() -> SynthModel:
    """The built-in three-method model (noise, aggression, repel).

    Times in seconds, cost in fuel units.  Aggression is a hawk: it resolves quickly
    against yielding methods but two aggressive robots push for long; repel is a dove
    that backs away; noise sits between.  The −EI game has a mixed equilibrium.
    """
    methods = ("noise", "aggression", "repel")
    # rows: own method, columns: opponent method
    active = [[6.0, 9.0, 5.0], [4.0, 16.0, 2.0], [7.0, 9.0, 6.0]]
    passive = [[40.0, 34.0, 42.0], [44.0, 30.0, 46.0], [38.0, 36.0, 39.0]]
    cost = [[2.0, 3.0, 1.5], [1.5, 8.0, 1.0], [3.0, 4.0, 2.5]]
    return SynthModel(methods, active, passive, cost, "gamma", 0.6)


def strategy_matrix(strategy, n_robots: int, n_methods: int) -> np.ndarray:
    """Every robot's mixed strategy over the methods, as an ``(n_robots, n_methods)`` array.

    Parameters
    ----------
    strategy : array_like or None
        One probability vector for all robots (shape ``(n_methods,)``), one per robot
        (``(n_robots, n_methods)``), or None for the uniform mix.
    n_robots, n_methods : int

    Raises
    ------
    LctInputError
        On another shape, or rows that are not probability vectors.
    """
    if strategy is None:
        return np.full((n_robots, n_methods), 1.0 / n_methods)
    s = np.array(strategy, dtype=float)
    if s.ndim == 1:
        s = np.broadcast_to(s, (n_robots, n_methods)).copy()
    if s.shape != (n_robots, n_methods):
        raise LctInputError(
            f"strategy must have shape ({n_methods},) or ({n_robots}, {n_methods}), got {s.shape}"
        )
    if not np.all(np.isfinite(s)) or np.any(s < 0) or np.any(np.abs(s.sum(axis=1) - 1) > 1e-9):
        raise LctInputError("each strategy must be a probability vector over the methods")
    return s


def synthesize(
    model: SynthModel | None = None,
    *,
    robots: int = 10,
    horizon: float = 1200.0,
    trials: int = 1,
    strategy=None,
    seed=None,
) -> EventLog:
    """Draw a synthetic event log (see the module docstring).

    Parameters
    ----------
    model : SynthModel, optional
        Default: :func:`default_model`.
    robots : int
        Robots per trial (>= 2).
    horizon : float
        Trial length ``T``.
    trials : int
        Independent trials.
    strategy : array_like, optional
        Method probabilities, shape ``(n_methods,)`` for all robots or
        ``(robots, n_methods)`` per robot; uniform by default.
    seed : int or numpy.random.Generator, optional

    Returns
    -------
    EventLog
        With ``opponent``, ``opponent_method``, ``horizon`` and ``group_size``.
    """
    model = default_model() if model is None else model
    robots = Rule(integer=True, low=2).check("robots", robots)
    trials = COUNT.check("trials", trials)
    horizon = POSITIVE.check("horizon", horizon)
    shortest = float((model.active + model.passive).min())
    budget.synthetic_log(robots, trials, horizon, shortest).require()
    rng = generator(seed)
    n = len(model.methods)
    cum = np.cumsum(strategy_matrix(strategy, robots, n), axis=1)
    dist = Dist(model.family, 1.0, model.cv)

    batch = trials * robots
    robot_of = np.tile(np.arange(robots), trials)
    trial_of = np.repeat(np.arange(trials), robots)
    # The first conflict comes after an initial passive stretch drawn like a cycle's.
    t = rng.uniform(0, 1, batch) * model.passive.mean()
    out: dict[str, list[np.ndarray]] = {
        k: [] for k in ("trial", "robot", "start", "resolved", "own", "opp", "opponent", "cost")
    }
    alive = np.ones(batch, dtype=bool)
    while alive.any():
        idx = np.flatnonzero(alive)
        k = idx.size
        own = (rng.random((k, 1)) > cum[robot_of[idx]]).sum(axis=1)
        opponent = (robot_of[idx] + rng.integers(1, robots, k)) % robots
        opp = (rng.random((k, 1)) > cum[opponent]).sum(axis=1)
        own = np.minimum(own, n - 1)
        opp = np.minimum(opp, n - 1)
        active = dist.sample(rng, model.active[own, opp])
        passive = dist.sample(rng, model.passive[own, opp])
        cost = dist.sample(rng, model.cost[own, opp])
        start = t[idx]
        resolved = start + active
        fits = resolved <= horizon
        keep = idx[fits]
        for key, val in (
            ("trial", trial_of[keep]),
            ("robot", robot_of[keep]),
            ("start", start[fits]),
            ("resolved", resolved[fits]),
            ("own", own[fits]),
            ("opp", opp[fits]),
            ("opponent", opponent[fits]),
            ("cost", cost[fits]),
        ):
            out[key].append(val)
        t[idx] = resolved + passive
        alive[idx[~fits]] = False
        alive &= t < horizon
    cols = {k: np.concatenate(v) if v else np.zeros(0) for k, v in out.items()}
    order = np.lexsort((cols["start"], cols["robot"], cols["trial"]))
    cols = {k: v[order] for k, v in cols.items()}
    counts = np.bincount(
        cols["trial"].astype(int) * robots + cols["robot"].astype(int), minlength=batch
    )
    if np.any(counts == 0):
        b = int(np.flatnonzero(counts == 0)[0])
        raise LctInputError(
            f"horizon {horizon:g} is too short: robot r{b % robots} of trial {b // robots} had "
            "no complete conflict; use a longer horizon"
        )
    methods = np.array(model.methods)
    m = len(order)
    opponent_names = np.char.add("r", cols["opponent"].astype(int).astype(str))
    # Timelines are drawn apart, so a row naming b that overlaps one of b's rows naming
    # this robot describes no real conflict of both (they would be one conflict with
    # two independently drawn method pairs): such rows get no opponent name.
    i, j = reciprocal_pairs(
        cols["trial"], cols["robot"], cols["opponent"], cols["start"], cols["resolved"]
    )
    opponent_names[np.r_[i, j]] = ""
    return EventLog(
        trial=cols["trial"].astype(int).astype(str),
        robot=np.char.add("r", cols["robot"].astype(int).astype(str)),
        start=cols["start"],
        resolved=cols["resolved"],
        method=methods[cols["own"].astype(int)],
        cost=cols["cost"],
        opponent=opponent_names,
        opponent_method=methods[cols["opp"].astype(int)],
        horizon=np.full(m, float(horizon)),
        group_size=np.full(m, robots),
        source="<synthetic>",
    )
