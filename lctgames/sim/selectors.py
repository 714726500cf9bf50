"""Method selectors of the foraging simulator: fixed, random (RND), EI learning, ACIM-like.

A selector is a small frozen description (what the user asks for); :meth:`make_state`
turns it into the mutable per-robot state of one batch of trials, vectorized over all
robots of all trials (flat robot index ``trial * n_robots + robot``).  The simulator calls

* ``state.choose(agents, now, density, rng)`` when conflicts start (``agents`` distinct
  flat indices, ``now`` the start time in seconds, ``density`` the number of other robots
  within the density radius) and gets one method index per agent;
* ``state.resolved(agents, end, cost)`` when they end, with the *reported* cost (fuel that
  a leaky method spends without reporting it is not seen here);
* ``state.initial(n, rng)`` once at the start, only when the methods carry different
  conflict distances (``repel@2,repel@8``): the combination each robot holds before its
  first conflict, which sets the distance at which that conflict is declared (fixed: its
  method; RND: uniform; EI: epsilon-greedy on the initial Q; ACIM: its choice at density 0).

Selector specs are parsed from strings by :func:`parse_selector`: ``fixed:<method>``
(or just a method name), ``rnd``, ``ei`` / ``ei:<w>`` (cost weight ``w``), and
``acim`` / ``acim:<wt>,<wf>`` (the ACIM baseline needs a trained :class:`AcimTable`).

References
----------
Thesis Algorithm 1 (EI stateless Q-learning; the update rule is the shared one in
:mod:`lctgames.learners`), thesis §4.2 (RND and ACIM baselines), Rosenfeld et al. 2008
(ACIM: combined coordination cost CCC, estimated off-line against local density).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lctgames.errors import LctInputError
from lctgames.learners import ei_q_update, epsilon_greedy, init_q
from lctgames.sim.coordination import parse_method

__all__ = [
    "FixedSelector",
    "RandomSelector",
    "EISelector",
    "AcimTable",
    "AcimSelector",
    "parse_selector",
]


def _check_unit(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise LctInputError(f"{name} must be in [0, 1], got {value!r}")
    return value


@dataclass(frozen=True)
class FixedSelector:
    """Always use one method (given by its label)."""

    method: str

    @property
    def name(self) -> str:
        return self.method

    def make_state(self, n_agents: int, specs, rng: np.random.Generator):
        want = parse_method(self.method)
        keys = [(s.kind, s.param, s.radius) for s in specs]
        if (want.kind, want.param, want.radius) not in keys:
            raise LctInputError(
                f"fixed selector method {self.method!r} is not among the simulated methods "
                f"{', '.join(s.label for s in specs)}"
            )
        return _FixedState(keys.index((want.kind, want.param, want.radius)))


class _FixedState:
    def __init__(self, index: int):
        self.index = index

    def choose(self, agents, now, density, rng):
        return np.full(len(agents), self.index, dtype=np.int64)

    def initial(self, n, rng):
        return np.full(n, self.index, dtype=np.int64)

    def resolved(self, agents, end, cost):
        pass


@dataclass(frozen=True)
class RandomSelector:
    """RND: a uniformly random method at every conflict (thesis §4.2 baseline)."""

    name: str = "rnd"

    def make_state(self, n_agents: int, specs, rng: np.random.Generator):
        return _RandomState(len(specs))


class _RandomState:
    def __init__(self, m: int):
        self.m = m

    def choose(self, agents, now, density, rng):
        return rng.integers(0, self.m, size=len(agents))

    def initial(self, n, rng):
        return rng.integers(0, self.m, size=n)

    def resolved(self, agents, end, cost):
        pass


@dataclass(frozen=True)
class EISelector:
    """EI stateless Q-learning (thesis Algorithm 1) with cost weight ``weight``.

    At each conflict after the first, the previous cycle is closed with
    ``EI = (t_a + weight * cost) / (t_a + t_p)`` and ``Q[prev] += rho * (-EI - gamma Q[prev])``;
    then the method is chosen epsilon-greedily with exploration ``beta``.
    Defaults are the thesis's (beta 0.2, rho 0.8, gamma 1.0).
    """

    weight: float = 0.0
    beta: float = 0.2
    rho: float = 0.8
    gamma: float = 1.0

    def __post_init__(self):
        w = float(self.weight)
        if not (math.isfinite(w) and w >= 0):
            raise LctInputError(f"EI cost weight must be a finite number >= 0, got {w!r}")
        for n in ("beta", "rho", "gamma"):
            _check_unit(f"EI {n}", getattr(self, n))

    @property
    def name(self) -> str:
        return "ei" if self.weight == 0 else f"ei:{self.weight:g}"

    def make_state(self, n_agents: int, specs, rng: np.random.Generator):
        return _EIState(self, init_q(n_agents, len(specs), rng))


class _EIState:
    def __init__(self, spec: EISelector, Q: np.ndarray):
        self.spec = spec
        n = Q.shape[0]
        self.Q = Q
        self.has_prev = np.zeros(n, dtype=bool)
        self.prev_start = np.zeros(n)
        self.prev_end = np.zeros(n)
        self.prev_cost = np.zeros(n)
        self.prev_method = np.zeros(n, dtype=np.int64)

    def choose(self, agents, now, density, rng):
        s = self.spec
        close = agents[self.has_prev[agents]]
        if len(close):
            ta = self.prev_end[close] - self.prev_start[close]
            tp = now - self.prev_end[close]
            ei = (ta + s.weight * self.prev_cost[close]) / np.maximum(ta + tp, 1e-12)
            ei_q_update(self.Q, close, self.prev_method[close], -ei, s.rho, s.gamma)
        choice = epsilon_greedy(self.Q[agents], s.beta, rng)
        self.prev_method[agents] = choice
        self.prev_start[agents] = now
        return choice

    def initial(self, n, rng):
        return epsilon_greedy(self.Q, self.spec.beta, rng)

    def resolved(self, agents, end, cost):
        self.prev_end[agents] = end
        self.prev_cost[agents] = cost
        self.has_prev[agents] = True


@dataclass(frozen=True)
class AcimTable:
    """Off-line estimates of active time and fuel per method and local-density bin.

    ``time[m, b]`` and ``fuel[m, b]`` are mean active interval (s) and mean reported
    fuel of conflicts resolved by method ``m`` that started with ``b`` other robots within
    the density radius (the last bin collects ``b >= n_bins - 1``); ``count[m, b]`` the
    number of conflicts behind each estimate.  Cells without data hold the value of the
    nearest bin with data for that method.  Build one with
    :func:`lctgames.sim.foraging.train_acim`.
    """

    methods: tuple[str, ...]
    time: np.ndarray
    fuel: np.ndarray
    count: np.ndarray
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        m = len(self.methods)
        for name in ("time", "fuel", "count"):
            a = np.array(getattr(self, name), dtype=float)
            if a.ndim != 2 or a.shape[0] != m or a.shape[1] < 1:
                raise LctInputError(
                    f"AcimTable.{name} must have shape ({m}, n_bins), got {a.shape}"
                )
            if not np.all(np.isfinite(a)) or np.any(a < 0):
                raise LctInputError(f"AcimTable.{name} must be finite and >= 0")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def n_bins(self) -> int:
        return self.time.shape[1]

    def ccc(self, wt: float, wf: float) -> np.ndarray:
        """Combined coordination cost ``wt * time + wf * fuel``, shape (methods, bins)."""
        return wt * self.time + wf * self.fuel


@dataclass(frozen=True)
class AcimSelector:
    """ACIM-like baseline: pick the method with the lowest estimated CCC at this density.

    ``CCC = wt * time + wf * fuel`` from an off-line :class:`AcimTable`; the thesis's
    variants are ``wt=1, wf=0`` (trained as if fuel were free) and ``wt=.7, wf=.3``.
    Ties go to the lowest method index.
    """

    table: AcimTable
    wt: float = 1.0
    wf: float = 0.0

    def __post_init__(self):
        for n in ("wt", "wf"):
            v = float(getattr(self, n))
            if not (math.isfinite(v) and v >= 0):
                raise LctInputError(f"ACIM weight {n} must be a finite number >= 0, got {v!r}")

    @property
    def name(self) -> str:
        return f"acim(t:{self.wt:g},f:{self.wf:g})"

    def make_state(self, n_agents: int, specs, rng: np.random.Generator):
        labels = tuple(s.label for s in specs)
        if labels != tuple(self.table.methods):
            raise LctInputError(
                f"ACIM table was trained for methods {', '.join(self.table.methods)}, "
                f"but the simulation uses {', '.join(labels)}"
            )
        best = np.argmin(self.table.ccc(self.wt, self.wf), axis=0)
        return _AcimState(best)


class _AcimState:
    def __init__(self, best: np.ndarray):
        self.best = best

    def choose(self, agents, now, density, rng):
        b = np.minimum(np.asarray(density, dtype=np.int64), len(self.best) - 1)
        return self.best[b]

    def initial(self, n, rng):
        return np.full(n, self.best[0], dtype=np.int64)

    def resolved(self, agents, end, cost):
        pass


def parse_selector(text: str, table: AcimTable | None = None):
    """Parse a selector name: ``rnd``, ``ei``, ``ei:<w>``, ``acim``, ``acim:<wt>,<wf>``,
    ``fixed:<method>`` or a bare method label (= fixed).

    Raises
    ------
    LctInputError
        Unknown name, bad numbers, or ``acim`` without a trained table.
    """
    s = text.strip().lower()
    head, sep, rest = s.partition(":")
    if s in ("rnd", "random"):
        return RandomSelector()
    if head == "ei":
        if not sep:
            return EISelector()
        try:
            w = float(rest)
        except ValueError:
            raise LctInputError(f"selector {text!r}: weight {rest!r} is not a number") from None
        return EISelector(weight=w)
    if head == "acim":
        wt, wf = 1.0, 0.0
        if sep:
            parts = rest.split(",")
            try:
                wt, wf = (float(p) for p in parts)
            except ValueError:
                raise LctInputError(
                    f"selector {text!r}: expected 'acim:<time weight>,<fuel weight>'"
                ) from None
        if table is None:
            raise LctInputError("the acim selector needs an off-line trained AcimTable")
        return AcimSelector(table=table, wt=wt, wf=wf)
    if head == "fixed":
        if not rest.strip():
            raise LctInputError(f"selector {text!r}: expected 'fixed:<method>'")
        return FixedSelector(rest.strip())
    return FixedSelector(s)
