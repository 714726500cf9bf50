"""Method selectors of every simulator: fixed, random (RND), EI learning, policy, ACIM.

A selector is a small frozen spec (:class:`~lctgames.sim.contract.Selector`: what the user
asks for); :meth:`make_state` turns it into the mutable state of one batch of trials
(:class:`~lctgames.sim.contract.SelectorState`), vectorised over all agents of all trials
(flat agent index ``trial * n_agents + agent``).  The simulator calls

* ``state.conflict(agents, states, now, rng, opponents=None)`` when conflicts start
  (``agents`` distinct flat indices, ``states`` the observed state of each — the maze's
  corridor/open x head-on/cross/queue, the foraging density — ``now`` the start time and
  ``opponents`` the flat index of each one's opponent, -1 for none, where the simulator
  knows them) and gets one method index per agent;
* ``state.resolved(agents, now, cost)`` when they end, with the *reported* cost (fuel that
  a leaky method spends without reporting it is not seen here);
* ``state.initial(n, rng)`` when a simulator needs the method each agent holds before its
  first conflict (foraging with per-method conflict distances: fixed gives its method, RND
  a uniform one, EI the ε-greedy choice on its initial Q, ACIM its choice at state 0);
* ``state.close(agents, now)`` at the end of the task, if the domain closes the last EI
  cycle at its horizon (paths).

Names (:func:`parse_selector`, :data:`SELECTOR_SYNTAX`); which kinds a simulator accepts
is part of its registration (:class:`~lctgames.sim.contract.SimulatorInfo`):

``rnd``
    a uniformly random method at every conflict (thesis §4.2 baseline);
``mix:<p1>,<p2>,...``
    a fixed mix: every conflict's method an independent draw with probabilities
    ``p_i / sum p`` in the order of the methods (``rnd`` is the mix of equal shares);
    accepted wherever ``rnd`` is, it measures a world at one population mix
    (:mod:`lctgames.experiments.landscape`);
``fixed:<method>`` or a bare method name
    always that method;
``ei`` / ``ei:<w>`` (also spelt ``ssl`` / ``ssl:<w>``)
    single-state EI learning, thesis Algorithm 1, with cost weight ``w``;
``msl1`` / ``msl2`` (``:<w>`` optional)
    multi-state EI learning, thesis Algorithm 2 (:mod:`lctgames.sim.ei_learner`);
``ei-team`` / ``aei`` (and ``msl1-team``, ``msl1-aei``, ``msl2-team``, ``msl2-aei``;
options ``:est``, ``:<w>``, ``:est,<w>``)
    the same learners with the pair's team reward ``-(EI_i + EI_j)`` or the aligned
    (difference) reward ``-(EI_i + EI_j) + b_i`` (:mod:`lctgames.sim.pair_rewards`); the
    opponent's EI is the oracle's actual one, or with ``est`` the robot's own estimate
    from its EI and the opponent's announced method; the aligned baseline is the
    ``baseline`` keyword of :func:`parse_selector` (default the uniform mix);
``policy:<m0>;<m1>;...``
    a fixed per-state policy (method ``m_s`` in state ``s``);
``acim`` / ``acim:<wt>,<wf>``
    the ACIM-like baseline: the method of least estimated combined coordination cost
    ``wt * time + wf * fuel`` at the current state (local density), from a table trained
    off-line (:class:`AcimTable`).

References
----------
Thesis Algorithms 1 and 2 (EI learning; :mod:`lctgames.sim.ei_learner`), thesis §4.2 (RND
and ACIM baselines), Rosenfeld et al. 2008 (ACIM: combined coordination cost CCC,
estimated off-line against local density).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import mix_shares
from lctgames.errors import LctInputError
from lctgames.sim.contract import ChoiceSpace, Selector, SelectorState, SimulatorInfo, get_simulator
from lctgames.sim.ei_learner import VARIANTS, EILearner, check_learner_params
from lctgames.sim.pair_rewards import TeamReward
from lctgames.team import Baseline

__all__ = [
    "SELECTOR_SYNTAX",
    "FixedSelector",
    "RandomSelector",
    "MixSelector",
    "EISelector",
    "PolicySelector",
    "AcimTable",
    "AcimSelector",
    "parse_selector",
    "as_selector",
]

#: The name of each selector kind as written on the command line.
SELECTOR_SYNTAX = {
    "rnd": "rnd",
    "mix": "mix:P1,P2,... (a fixed mix, shares in the order of the methods)",
    "ei": "ei, ei:W (W = EI cost weight)",
    "msl1": "msl1[:W]",
    "msl2": "msl2[:W]",
    "ei-team": "ei-team, ei-team:est, ei-team:W, ei-team:est,W (the pair's total EI; also "
    "msl1-team, msl2-team where msl1/msl2 exist)",
    "aei": "aei, aei:est, aei:W, aei:est,W (aligned EI; also msl1-aei, msl2-aei where "
    "msl1/msl2 exist)",
    "policy": "policy:M0;M1;... (one method per state)",
    "acim": "acim, acim:WT,WF",
    "fixed": "fixed:METHOD or a method name",
}


#: Name suffix of a team reward after a variant (``msl1-team``, ``msl1-aei``).
_REWARD_SUFFIX = {"team": "-team", "aligned": "-aei"}


def _no_q(selector, q_init) -> None:
    if q_init is not None:
        raise LctInputError(
            f"initial Q tables are only for a learning selector (ei, msl1, msl2), "
            f"not {selector.label!r}"
        )


class _Stateless:
    """Shared no-ops of the selector states that neither learn nor track cycles."""

    q: np.ndarray | None = None

    def resolved(self, agents: np.ndarray, now: ArrayLike, cost: ArrayLike) -> None:
        pass

    def close(self, agents: np.ndarray, now: ArrayLike) -> None:
        pass


@dataclass(frozen=True)
class FixedSelector:
    """Always use one method (given by its name; matched by the domain's method key)."""

    method: str
    learns = False

    @property
    def label(self) -> str:
        return self.method

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        _no_q(self, q_init)
        return _FixedState(space.index(self.method))


class _FixedState(_Stateless):
    def __init__(self, index: int) -> None:
        self.index = index

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        return np.full(len(agents), self.index, dtype=np.int64)

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return np.full(n, self.index, dtype=np.int64)


@dataclass(frozen=True)
class RandomSelector:
    """RND: a uniformly random method at every conflict (thesis §4.2 baseline)."""

    label: str = "rnd"
    learns = False

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        _no_q(self, q_init)
        return _RandomState(space.n_methods)


class _RandomState(_Stateless):
    def __init__(self, m: int) -> None:
        self.m = m

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        return rng.integers(0, self.m, size=len(agents))

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return rng.integers(0, self.m, size=n)


@dataclass(frozen=True)
class MixSelector:
    """A fixed mix: every conflict's method an independent draw from ``shares``.

    ``shares`` are checked and normalised when the selector is made (finite, ``>= 0``,
    positive sum), one per method in the simulator's order (checked when a run starts).
    ``MixSelector((1, 1, 1))`` draws like :class:`RandomSelector` (the same distribution,
    not the same random numbers).
    """

    shares: tuple[float, ...]
    learns = False

    def __post_init__(self) -> None:
        x = mix_shares("mix selector shares", self.shares)
        object.__setattr__(self, "shares", tuple(float(v) for v in x))

    @property
    def label(self) -> str:
        return "mix:" + ",".join(f"{v:.6g}" for v in self.shares)

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        _no_q(self, q_init)
        if len(self.shares) != space.n_methods:
            raise LctInputError(
                f"{self.label} has {len(self.shares)} shares but the run has "
                f"{space.n_methods} methods ({', '.join(space.labels)})"
            )
        return _MixState(np.cumsum(self.shares))


class _MixState(_Stateless):
    def __init__(self, cumulative: np.ndarray) -> None:
        self.cum = cumulative
        self.last = len(cumulative) - 1

    def _draw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        # side="right" skips methods of share 0 (a draw on their boundary goes past them)
        k = np.searchsorted(self.cum, rng.random(n), side="right")
        return np.minimum(k, self.last).astype(np.int64)

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        return self._draw(len(agents), rng)

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self._draw(n, rng)


@dataclass(frozen=True)
class EISelector:
    """EI learning (thesis Algorithm 1 for ``ssl``, Algorithm 2 for ``msl1``/``msl2``).

    At each conflict after the first, the previous cycle is closed with
    ``EI = (t_a + weight * cost) / (t_a + t_p)`` and ``Q[prev] += rho * (-EI - gamma Q[prev])``;
    then the method is chosen ε-greedily with exploration ``beta``
    (:class:`~lctgames.sim.ei_learner.EILearner`).  Defaults are the thesis's (beta 0.2,
    rho 0.8, gamma 1.0).

    Parameters
    ----------
    variant : {"ssl", "msl1", "msl2"}
    weight : float >= 0
        Cost weight ``w`` of EI.
    beta, rho, gamma : float in [0, 1]
    name : str, optional
        The label; default ``"ei"`` / ``"ei:<w>"`` for SSL (``w`` shown when not 0) and
        the variant (with ``:<w>`` when not 0) otherwise, ``-team`` / ``-aei`` for a team
        reward (``ei-team``, ``aei``, ``msl1-aei:est``).  :func:`parse_selector` keeps the
        name as written (``"ssl"`` stays ``"ssl"``); a baseline other than the uniform
        mix is appended (``aei[default:wait:5]``).
    reward : TeamReward, optional
        Learn from the pair's team reward or the aligned reward instead of ``-EI``
        (:mod:`lctgames.sim.pair_rewards`); needs a simulator that names the opponents.
    """

    variant: str = "ssl"
    weight: float = 0.0
    beta: float = 0.2
    rho: float = 0.8
    gamma: float = 1.0
    name: str = ""
    reward: TeamReward | None = None
    learns = True

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise LctInputError(f"unknown EI variant {self.variant!r}; choose one of {VARIANTS}")
        b, r, g, w = check_learner_params(self.beta, self.rho, self.gamma, self.weight)
        for k, v in (("beta", b), ("rho", r), ("gamma", g), ("weight", w)):
            object.__setattr__(self, k, v)
        if self.reward is not None and not isinstance(self.reward, TeamReward):
            raise LctInputError(f"reward must be a TeamReward, got {self.reward!r}")

    @property
    def label(self) -> str:
        tail = "" if self.reward is None else self.reward.suffix()
        if self.name:
            return self.name + tail
        head = "ei" if self.variant == "ssl" else self.variant
        opts = []
        if self.reward is not None:
            head = {
                ("ssl", "aligned"): "aei",
                ("ssl", "team"): "ei-team",
            }.get((self.variant, self.reward.kind), head + _REWARD_SUFFIX[self.reward.kind])
            if self.reward.partner == "estimated":
                opts.append("est")
        if self.weight != 0:
            opts.append(f"{self.weight:g}")
        return head + (":" + ",".join(opts) if opts else "") + tail

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> EILearner:
        return EILearner(
            self.variant,
            n_agents,
            space.n_states,
            space.n_methods,
            beta=self.beta,
            rho=self.rho,
            gamma=self.gamma,
            weight=self.weight,
            rng=rng,
            q_init=q_init,
            reward=self.reward,
            labels=space.labels,
            key=space.key,
        )


@dataclass(frozen=True)
class PolicySelector:
    """A fixed per-state policy: method ``methods[s]`` in state ``s`` (a baseline)."""

    methods: tuple[str, ...]
    learns = False

    def __post_init__(self):
        object.__setattr__(self, "methods", tuple(self.methods))
        if not self.methods:
            raise LctInputError("a policy needs at least one method")

    @property
    def label(self) -> str:
        return "policy:" + ";".join(self.methods)

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        _no_q(self, q_init)
        if len(self.methods) != space.n_states:
            raise LctInputError(
                f"a policy needs one method per state ({space.n_states}), got {len(self.methods)}"
            )
        return _PolicyState(np.array([space.index(m) for m in self.methods], dtype=np.int64))


class _PolicyState(_Stateless):
    def __init__(self, table: np.ndarray) -> None:
        self.table = table

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        return self.table[np.asarray(states, dtype=np.int64)]

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return np.full(n, self.table[0], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class AcimTable:
    """Off-line estimates of active time and fuel per method and local-density bin.

    ``time[m, b]`` and ``fuel[m, b]`` are mean active interval (s) and mean reported
    fuel of conflicts resolved by method ``m`` that started with ``b`` other robots within
    the density radius (the last bin collects ``b >= n_bins - 1``); ``count[m, b]`` the
    number of conflicts behind each estimate.  Cells without data hold the value of the
    nearest bin with data for that method.  Build one with
    :func:`lctgames.sim.foraging.train_acim`.  Tables compare by identity.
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
    Ties go to the lowest method index.  The state a conflict is in is the local density
    (other robots within the density radius).  A spec without a table (as parsed from
    ``"acim"``) must get one (:meth:`with_table`) before it can run.
    """

    table: AcimTable | None = None
    wt: float = 1.0
    wf: float = 0.0
    learns = False

    def __post_init__(self):
        for n in ("wt", "wf"):
            v = float(getattr(self, n))
            if not (math.isfinite(v) and v >= 0):
                raise LctInputError(f"ACIM weight {n} must be a finite number >= 0, got {v!r}")

    @property
    def label(self) -> str:
        return f"acim(t:{self.wt:g},f:{self.wf:g})"

    def with_table(self, table: AcimTable) -> AcimSelector:
        """The same selector with its off-line table."""
        return replace(self, table=table)

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        _no_q(self, q_init)
        if self.table is None:
            raise LctInputError(
                "the acim selector needs a table trained off-line "
                "(lctgames.sim.foraging.train_acim)"
            )
        if space.labels != tuple(self.table.methods):
            raise LctInputError(
                f"ACIM table was trained for methods {', '.join(self.table.methods)}, "
                f"but the simulation uses {', '.join(space.labels)}"
            )
        return _AcimState(np.argmin(self.table.ccc(self.wt, self.wf), axis=0))


class _AcimState(_Stateless):
    def __init__(self, best: np.ndarray) -> None:
        self.best = best

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        b = np.minimum(np.asarray(states, dtype=np.int64), len(self.best) - 1)
        return self.best[b]

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return np.full(n, self.best[0], dtype=np.int64)


def _syntax(info: SimulatorInfo) -> str:
    kinds = [k for k in info.selectors for k in ((k, "mix") if k == "rnd" else (k,))]
    return "; ".join(SELECTOR_SYNTAX[k] for k in kinds)


def _weight(text: str, rest: str) -> float:
    try:
        return float(rest)
    except ValueError:
        raise LctInputError(f"selector {text!r}: weight {rest!r} is not a number") from None


def parse_selector(
    text: str,
    simulator: str | SimulatorInfo,
    *,
    methods: Sequence[str] | None = None,
    table: AcimTable | None = None,
    beta: float | None = None,
    rho: float | None = None,
    gamma: float | None = None,
    weight: float | None = None,
    baseline: str | Baseline | None = None,
) -> Selector:
    """Parse a selector name for ``simulator`` (see the module notes for the names).

    Parameters
    ----------
    text : str
        ``rnd``, ``mix:<p1>,...``, ``ei``, ``ei:<w>``, ``ssl``, ``msl1``, ``msl2``,
        ``ei-team``, ``aei``, ``msl1-team``, ``msl1-aei`` (..., with options ``:est``,
        ``:<w>``, ``:est,<w>``), ``policy:<m0>;...``, ``acim``, ``acim:<wt>,<wf>``,
        ``fixed:<method>`` or a bare method name — those of the kinds the simulator accepts.
    simulator : str or SimulatorInfo
        ``"forage"``, ``"maze"``, ``"paths"`` or a registered simulator.
    methods : sequence of str, optional
        The simulated methods: a fixed or policy method must be among them.
    table : AcimTable, optional
        The off-line table of an ``acim`` selector (without it, the spec must get one
        with :meth:`AcimSelector.with_table` before it runs).
    beta, rho, gamma, weight : float, optional
        Learner parameters (default: the thesis's 0.2, 0.8, 1.0 and the simulator's
        cost weight); a weight in the name (``ei:0.3``) wins over ``weight``.
    baseline : str or Baseline, optional
        Counterfactual of an aligned selector (``aei``, ``msl1-aei``, ...):
        ``mix`` (uniform, the default), ``mix:P1,P2,...``, ``default:METHOD`` or
        ``population`` (:class:`lctgames.team.Baseline`); refused for other selectors.

    Returns
    -------
    FixedSelector, RandomSelector, MixSelector, EISelector, PolicySelector or AcimSelector

    Raises
    ------
    LctInputError
        An empty or unknown name (the message lists the simulator's selectors), a kind
        the simulator does not accept, bad numbers, or a method not among ``methods``.
    """
    info = get_simulator(simulator)
    s = str(text).strip().lower()
    head, sep, rest = s.partition(":")
    rest = rest.strip()

    def refuse(why: str) -> LctInputError:
        return LctInputError(
            f"{why}; selectors of {info.name}: {_syntax(info)}"
            + (f" (methods: {', '.join(methods)})" if methods is not None else "")
        )

    if not s:
        raise refuse("empty selector name")
    kind, team = _reward_kind(head)
    if kind in ("rnd", "ei", "msl1", "msl2", "policy", "acim", "fixed") and (
        kind not in info.selectors or (team is not None and _TEAM_KIND[team] not in info.selectors)
    ):
        raise refuse(f"{info.name} has no selector {text!r}")
    if baseline is not None and team != "aligned":
        raise LctInputError(
            f"a baseline only applies to the aligned selectors (aei, msl1-aei, msl2-aei), "
            f"not {text!r}"
        )
    if kind == "rnd" and not sep:
        return RandomSelector()
    if kind == "mix":
        if "rnd" not in info.selectors:
            raise refuse(f"{info.name} has no selector {text!r}")
        if not rest:
            raise refuse(f"selector {text!r}: expected 'mix:P1,P2,...'")
        x = mix_shares(f"selector {text!r}", rest, None if methods is None else len(methods))
        return MixSelector(tuple(float(v) for v in x))
    if kind in ("ei", "msl1", "msl2"):
        w, partner = _ei_options(text, rest if sep else None, team is not None)
        if w is None:
            w = info.default_weight if weight is None else weight
        variant = "ssl" if kind == "ei" else kind
        defaults = EISelector()
        reward = None
        if team is not None:
            b = None if team == "team" else Baseline.parse(baseline)
            if b is not None and b.kind == "default":
                assert b.method is not None  # a default baseline without one is refused
                b = Baseline("default", method=_method(info, b.method, methods, refuse))
            reward = TeamReward(team, partner, b)
        return EISelector(
            variant,
            w,
            beta=defaults.beta if beta is None else beta,
            rho=defaults.rho if rho is None else rho,
            gamma=defaults.gamma if gamma is None else gamma,
            name=s,
            reward=reward,
        )
    if kind == "acim":
        wt, wf = 1.0, 0.0
        if sep:
            try:
                wt, wf = (float(p) for p in rest.split(","))
            except ValueError:
                raise LctInputError(
                    f"selector {text!r}: expected 'acim:<time weight>,<fuel weight>'"
                ) from None
        return AcimSelector(table=table, wt=wt, wf=wf)
    if kind == "policy" and sep:
        return PolicySelector(
            tuple(_method(info, m.strip(), methods, refuse) for m in rest.split(";"))
        )
    if kind == "fixed":
        if not rest:
            raise refuse(f"selector {text!r}: expected 'fixed:<method>'")
        return FixedSelector(_method(info, rest, methods, refuse))
    if "fixed" not in info.selectors:
        raise refuse(f"unknown selector {text!r}")
    return FixedSelector(_method(info, s, methods, refuse, bare=True))


#: The registered selector kind of each team reward.
_TEAM_KIND = {"team": "ei-team", "aligned": "aei"}


def _reward_kind(head: str) -> tuple[str, str | None]:
    """``(EI kind, team reward or None)`` of a selector name's head: ``aei`` ->
    ``("ei", "aligned")``, ``msl1-team`` -> ``("msl1", "team")``; other heads unchanged."""
    if head == "aei":
        return "ei", "aligned"
    variant, dash, tail = head.rpartition("-")
    variant = {"ssl": "ei"}.get(variant, variant)
    if dash and tail in ("team", "aei") and variant in ("ei", "msl1", "msl2"):
        return variant, "team" if tail == "team" else "aligned"
    return {"ssl": "ei"}.get(head, head), None


def _ei_options(text: str, rest: str | None, team: bool) -> tuple[float | None, str]:
    """The weight (None: not given) and the partner term of an EI selector's options:
    ``W`` for every EI selector, and ``est`` / ``oracle`` (comma-separated) for a team
    reward."""
    if rest is None:
        return None, "oracle"
    if not team:
        return _weight(text, rest), "oracle"
    w, partner = None, None
    for tok in (t.strip() for t in rest.split(",")):
        word = {"est": "estimated", "estimated": "estimated", "oracle": "oracle"}.get(tok)
        if word is not None and partner is None:
            partner = word
        elif word is None and w is None:
            w = _weight(text, tok)
        else:
            raise LctInputError(
                f"selector {text!r}: options are at most one of est/oracle and one weight, "
                f"comma-separated (e.g. 'aei:est,0.3')"
            )
    return w, partner or "oracle"


def _method(info: SimulatorInfo, name: str, methods, refuse, bare: bool = False) -> str:
    """A fixed method name, checked against the domain (and the simulated methods)."""
    try:
        key = info.method_key(name)
    except LctInputError as exc:
        raise (refuse(f"unknown selector {name!r}") if bare else exc) from None
    if methods is not None:
        for m in methods:
            if info.method_key(m) == key:
                return m
        raise refuse(f"method {name!r} is not among the simulated methods")
    return name


def as_selector(
    selector: str | Selector, simulator: str | SimulatorInfo, methods: Sequence[str] | None = None
) -> Selector:
    """A selector object from a name (:func:`parse_selector`) or an object passed through.

    Raises
    ------
    LctInputError
        A bad name, or an object without ``make_state``.
    """
    if isinstance(selector, str):
        return parse_selector(selector, simulator, methods=methods)
    if not hasattr(selector, "make_state") or not hasattr(selector, "label"):
        raise LctInputError(f"not a selector: {selector!r}")
    return selector
