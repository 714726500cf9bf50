"""Selfish against team and aligned EI in the simulators: team output side by side, and
the prices of anarchy of the games measured from their logs.

Two questions of issue 17, answered on simulator data:

* **Is selfish EI's equilibrium worse for the team than the team optimum?**
  :func:`data_game_prices` runs a simulator (RND by default: every joint cell gets data),
  builds the −EI game from its event log exactly as ``lctgames build`` does
  (:func:`lctgames.events.ei.cell_stats`, :func:`lctgames.games.lct.lct_games`) and reports its
  equilibria, ESS, team optimum and prices (:func:`lctgames.team.team_analysis`).
* **Does aligned EI recover team output?**  :func:`compare_selectors` runs several
  selectors on the same world with the same seeds (``ei``, ``ei-team``, ``aei`` and their
  estimated variants, baselines such as ``rnd`` or a fixed method) and summarises per
  trial the team output (pucks delivered in foraging, goals reached in the maze), the
  team EI (mean EI per conflict over the whole team, with the learners' cost weight) and
  the method shares, with Student-t 95% intervals over the trials
  (:func:`lctgames.events.ei.summarize`), and, for the oracle team selectors, how their
  estimated partner term compares with the exact one
  (:meth:`lctgames.sim.pair_rewards.PairRewards.stats`).

A third, :func:`pairwise_world`, is the stationary world of the game itself, driven
through the simulator contract: every round the robots are matched at random in pairs
that meet in a mutual conflict whose cycle has exactly the game's EI.  There the
population-level claim of :mod:`lctgames.team` (aligned learners reach the team optimum,
selfish ones the equilibrium) can be checked on the simulators' own learner, with its
cycle bookkeeping, its delayed oracle updates and its estimates.

The analysis script ``analysis/aligned_ei_experiments.py``, the figure family
:mod:`lctgames.figures.team` and notebook 04 call these functions.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import SeedLike
from lctgames.equilibria.nash import nash_equilibria
from lctgames.errors import LctInputError
from lctgames.events.ei import cell_stats, event_ei, summarize
from lctgames.games.lct import lct_games
from lctgames.sim.contract import ChoiceSpace, Selector, SelectorState, get_simulator
from lctgames.sim.selectors import as_selector, parse_selector
from lctgames.team import team_analysis

__all__ = [
    "OUTPUT",
    "SOCIAL_DILEMMA",
    "SelectorOutcome",
    "compare_selectors",
    "data_game_prices",
    "PairwiseRun",
    "pairwise_world",
]

#: EI(own | opponent) of two methods, "yield" and "push": pushing is dominant for the
#: pusher (0.2 < 0.3, 0.7 < 0.8), everyone yielding is best for the pair (pair EI 0.6
#: against 1.4 when both push) — a Prisoner's Dilemma in −EI, price of anarchy 7/3.
SOCIAL_DILEMMA = np.array([[0.3, 0.8], [0.2, 0.7]])
SOCIAL_DILEMMA.setflags(write=False)

#: The team output of each simulator: its summary key and what it counts.
OUTPUT = {"forage": ("delivered", "pucks delivered"), "maze": ("goals", "goals reached")}

#: Simulate keywords a simulator needs so that its result has an event log.
_LOG_KW = {"maze": {"record_events": True}}


class _Capture:
    """A selector that keeps the state it makes (to read a team reward's statistics)."""

    def __init__(self, inner: Selector) -> None:
        self.inner, self.label, self.learns = inner, inner.label, inner.learns
        self.state: SelectorState | None = None

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        state = self.inner.make_state(space, n_agents, rng, q_init=q_init)
        self.state = state
        return state


@dataclass(frozen=True, eq=False)
class SelectorOutcome:
    """One selector's trials on one world.

    Attributes
    ----------
    selector : str
        Its label.
    output : ndarray, shape (trials,)
        Team output per trial (:data:`OUTPUT`).
    team_ei : ndarray, shape (trials,)
        Mean EI per conflict over the team, per trial (what the learners average).
    overhead : ndarray, shape (trials,)
        The team's coordination overhead: ``Σ (I^a + w C) / (N T)`` over all its
        conflicts, the fraction of robot time (plus weighted costs) spent coordinating —
        each robot's EI over the whole task (its cycles' EI weighted by their lengths),
        averaged over the team.
    conflicts : ndarray, shape (trials,)
    shares : dict
        Fraction of all conflicts per method.
    pair_stats : dict or None
        :meth:`~lctgames.sim.pair_rewards.PairRewards.stats` of a team selector.
    """

    selector: str
    output: np.ndarray
    team_ei: np.ndarray
    overhead: np.ndarray
    conflicts: np.ndarray
    shares: dict
    pair_stats: dict | None

    def to_dict(self) -> dict:
        """Plain-JSON form: per-trial lists and their summaries (mean, 95% CI)."""
        return {
            "selector": self.selector,
            "trials": int(self.output.size),
            "output": self.output.tolist(),
            "output_summary": summarize(self.output).to_dict(),
            "team_ei": self.team_ei.tolist(),
            "team_ei_summary": summarize(self.team_ei).to_dict(),
            "overhead": self.overhead.tolist(),
            "overhead_summary": summarize(self.overhead).to_dict(),
            "conflicts": self.conflicts.tolist(),
            "shares": dict(self.shares),
            "pair_stats": self.pair_stats,
        }


def _per_trial(log, weight: float, trials: int, n_agents: int):
    """Per trial: mean EI per conflict, coordination overhead, number of conflicts."""
    ei = event_ei(log, weight=weight)
    trial = log.trial.astype(np.int64)
    ok = np.isfinite(ei)
    n = np.bincount(trial[ok], minlength=trials)
    s = np.bincount(trial[ok], weights=ei[ok], minlength=trials)
    spent = (log.resolved - log.start) + weight * log.cost
    horizon = np.zeros(trials)
    horizon[trial] = log.horizon
    tot = np.bincount(trial, weights=spent, minlength=trials)
    over = np.divide(tot, n_agents * horizon, out=np.zeros(trials), where=horizon > 0)
    mean_ei = np.where(n > 0, s / np.maximum(n, 1), np.nan)
    return mean_ei, over, np.bincount(trial, minlength=trials)


def compare_selectors(
    simulator: str,
    config: Any,
    selectors: Iterable[str | Selector],
    *,
    trials: int,
    seed: int = 0,
    weight: float | None = None,
    baseline: str | None = None,
    progress: ProgressCallback | None = None,
) -> list[SelectorOutcome]:
    """Run ``selectors`` on one world, each with the same ``trials`` and ``seed``.

    Parameters
    ----------
    simulator : {"forage", "maze"}
    config : ForagingConfig or MazeConfig
    selectors : sequence of str or Selector
        Names (parsed with the simulator's default cost weight, or ``weight``) or specs.
    trials, seed : int
        Every selector runs ``trials`` trials from ``seed`` (common random numbers for
        the world's start; the runs diverge as the selectors choose differently).
    weight : float, optional
        Cost weight of the learners and of the team EI (default: the simulator's).
    baseline : str, optional
        Baseline of the aligned selectors given by name.
    progress : callable, optional
        ``progress(done, total)`` in selectors.

    Returns
    -------
    list of SelectorOutcome

    Raises
    ------
    LctInputError
        A simulator without a team output, or a bad selector name.
    """
    if simulator not in OUTPUT:
        raise LctInputError(f"team output is defined for {', '.join(OUTPUT)}, not {simulator!r}")
    info = get_simulator(simulator)
    w = info.default_weight if weight is None else float(weight)
    methods = info.choice_space(config).labels
    key = OUTPUT[simulator][0]
    out = []
    selectors = list(selectors)
    if progress is not None:
        progress(0, len(selectors))
    for k, sel in enumerate(selectors):
        if isinstance(sel, str):
            head = sel.split(":")[0]
            b = baseline if (head == "aei" or head.endswith("-aei")) else None
            sel = parse_selector(sel, simulator, methods=methods, weight=w, baseline=b)
        cap = _Capture(as_selector(sel, simulator, methods))
        res = info.simulate(config, cap, trials=trials, seed=seed, **_LOG_KW.get(simulator, {}))
        log = res.event_log()
        team_ei, overhead, conflicts = _per_trial(log, w, trials, config.n_agents)
        labels, counts = np.unique(log.method, return_counts=True)
        share = dict.fromkeys(methods, 0.0)
        share.update(zip(labels.tolist(), (counts / max(counts.sum(), 1)).tolist(), strict=True))
        pairs = getattr(cap.state, "pairs", None)
        out.append(
            SelectorOutcome(
                res.selector,
                np.asarray(res.summary()[key], dtype=float),
                team_ei,
                overhead,
                conflicts,
                share,
                None if pairs is None else pairs.stats(),
            )
        )
        if progress is not None:
            progress(k + 1, len(selectors))
    return out


def data_game_prices(
    simulator: str,
    config: Any,
    selector: str = "rnd",
    *,
    trials: int,
    seed: int = 0,
    weight: float | None = None,
) -> dict:
    """The −EI game measured from a simulator's log, its equilibria and team prices.

    Parameters
    ----------
    simulator : str
    config : world config
    selector : str
        Who generates the data (default ``rnd``: every joint cell is visited).
    trials, seed : int
    weight : float, optional
        EI cost weight of the game (default: the simulator's learners' weight).

    Returns
    -------
    dict
        ``game`` (the :class:`~lctgames.games.matrix.MatrixGame`), ``analysis``
        (:class:`~lctgames.team.TeamAnalysis`), ``equilibria`` (the equilibrium set),
        ``events`` (number of conflicts) and ``weight``.

    Raises
    ------
    LctInputError
        A joint cell without data (:func:`lctgames.games.lct.lct_games`).
    """
    info = get_simulator(simulator)
    w = info.default_weight if weight is None else float(weight)
    methods = info.choice_space(config).labels
    sel = parse_selector(selector, simulator, methods=methods, weight=w)
    res = info.simulate(config, sel, trials=trials, seed=seed, **_LOG_KW.get(simulator, {}))
    log = res.event_log()
    game = lct_games(cell_stats(log, weight=w)).neg_ei
    eqs = nash_equilibria(game)
    return {
        "game": game,
        "analysis": team_analysis(game, eqs),
        "equilibria": eqs,
        "events": len(log),
        "weight": w,
    }


@dataclass(frozen=True, eq=False)
class PairwiseRun:
    """What :func:`pairwise_world` returns.

    Attributes
    ----------
    selector : str
    shares : ndarray, shape (rounds, methods)
        The population's method shares in each round.
    team_ei : ndarray, shape (rounds,)
        Mean EI per conflict in each round.
    pair_stats : dict or None
        The team reward's statistics (:meth:`PairRewards.stats`).
    """

    selector: str
    shares: np.ndarray
    team_ei: np.ndarray
    pair_stats: dict | None


def pairwise_world(
    selector: Selector,
    ei: ArrayLike,
    methods: Sequence[str],
    *,
    agents: int = 20,
    rounds: int = 300,
    period: float = 10.0,
    noise: float = 0.0,
    seed: SeedLike = None,
) -> PairwiseRun:
    """EI learners in the stationary world of a −EI game, through the simulator contract.

    Each round ``k`` the ``agents`` (an even number) are matched at random in pairs; each
    pair has a mutual conflict at ``period * k`` (one ``conflict`` call for everyone,
    with the partners as ``opponents``) that is resolved after
    ``period * ei[a, b] + noise * U(0, 1)`` (``a`` the agent's method, ``b`` its
    partner's), at no cost; the next round closes the cycle, so its EI is
    ``ei[a, b] + noise * U / period`` (thesis Assumption 1 holds exactly).

    Parameters
    ----------
    selector : Selector
        A spec (e.g. ``EISelector(reward=TeamReward())``).
    ei : array_like, shape (m, m)
        ``EI(own | opponent)``, in [0, 1).
    methods : sequence of str
    agents, rounds : int
    period, noise : float
    seed : int or Generator

    Returns
    -------
    PairwiseRun

    Raises
    ------
    LctInputError
        An odd number of agents, or EI values outside [0, 1).
    """
    E = np.asarray(ei, dtype=float)
    m = len(methods)
    if E.shape != (m, m) or not np.all((E >= 0) & (E < 1)):
        raise LctInputError(f"ei must be an ({m}, {m}) array of values in [0, 1)")
    if agents < 2 or agents % 2:
        raise LctInputError(f"agents must be an even number >= 2, got {agents}")
    if not (period > 0 and 0 <= noise and period * E.max() + noise <= period):
        raise LctInputError("need period > 0 and period * max(ei) + noise <= period")
    rng = np.random.default_rng(seed)
    st = selector.make_state(ChoiceSpace(tuple(methods)), agents, rng)
    who = np.arange(agents)
    shares = np.zeros((rounds, m))
    team = np.zeros(rounds)
    for k in range(rounds):
        perm = rng.permutation(agents)
        opp = np.empty(agents, dtype=np.int64)
        opp[perm[0::2]], opp[perm[1::2]] = perm[1::2], perm[0::2]
        a = np.asarray(st.conflict(who, np.zeros(agents, np.int64), period * k, rng, opponents=opp))
        ta = E[a, a[opp]] * period + noise * rng.random(agents)
        st.resolved(who, period * k + ta, np.zeros(agents))
        shares[k] = np.bincount(a, minlength=m) / agents
        team[k] = ta.mean() / period
    pairs = getattr(st, "pairs", None)
    return PairwiseRun(selector.label, shares, team, None if pairs is None else pairs.stats())
