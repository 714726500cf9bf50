"""The outcome of a batch of multi-foraging teams (:class:`MultiForageResult`): per-team
performance, policy changes and diversity, the per-cell summary and the event log."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from lctgames.errors import LctInputError
from lctgames.events import EventLog, contradictions
from lctgames.sim.multiforage.config import BEHAVIOURS, MultiForageConfig
from lctgames.sim.multiforage.diversity import (
    hierarchic_social_entropy,
    policy_distances,
    social_entropy_at,
)
from lctgames.sim.multiforage.rewards import parse_reward

__all__ = ["DEFAULT_THRESHOLD", "MultiForageResult"]

#: Clustering distance at which the simple social entropy H groups policies: robots
#: whose behaviours differ in at most a quarter of the team's time share a group.
DEFAULT_THRESHOLD = 0.25


@dataclass(frozen=True)
class MultiForageResult:
    """Outcome of :func:`~lctgames.sim.multiforage.run_teams`: one row per team (reward x
    size x environment).

    Attributes
    ----------
    config : MultiForageConfig
    seed : object
        The seed given.
    selector : str
        The reward names, comma-separated (the contract's selector label: here the reward
        is what the robots' learning differs by).
    reward : tuple of str
        Reward name of each team.
    n_agents : ndarray of int, shape (teams,)
        Team size of each team.
    environment : ndarray of int, shape (teams,)
        Index of each team's environment, ``0..trials-1`` (its independent trial).
    delivered_train : ndarray, shape (teams, train)
        Attractors delivered in each training trial.
    delivered : ndarray, shape (teams, evaluate)
        Attractors delivered in each evaluation trial.
    policy_changes : ndarray, shape (teams, robots, train + evaluate)
        Policy changes of each robot in each trial, training trials first (padding
        slots: 0; evaluation trials have changes only with ``config.eval_learning``).
    policies : ndarray of int8, shape (teams, robots, states)
        Greedy behaviour per state at the end (after the evaluation trials).
    visits : ndarray of int, shape (teams, robots, states)
        Steps each robot spent in each state during evaluation.
    q : ndarray, shape (teams, robots, states, behaviours)
        Final Q tables.
    columns : dict of ndarray
        Conflict events of the logged trials (``team``, ``trial`` = trial index within
        the phase, ``phase`` 0 train / 1 evaluation, ``robot``, ``start``, ``resolved``,
        ``behaviour``, ``opponent``, ``opponent_behaviour``, ``state``).
    """

    config: MultiForageConfig
    selector: str
    seed: object
    reward: tuple
    n_agents: np.ndarray
    environment: np.ndarray
    delivered_train: np.ndarray
    delivered: np.ndarray
    policy_changes: np.ndarray
    policies: np.ndarray
    visits: np.ndarray
    q: np.ndarray
    columns: dict
    meta: dict = field(default_factory=dict)

    @property
    def teams(self) -> int:
        """Number of teams: rewards x team sizes x trials."""
        return len(self.reward)

    @property
    def trials(self) -> int:
        """Independent trials (environments, one team each) per (reward, size) cell."""
        return int(len(np.unique(self.environment)))

    def cells(self) -> list[tuple[str, int]]:
        """The distinct (reward, team size) cells, in order of first appearance."""
        seen: dict[tuple[str, int], None] = {}  # an ordered set
        for rw, n in zip(self.reward, self.n_agents.tolist(), strict=True):
            seen.setdefault((rw, int(n)), None)
        return list(seen)

    def select(self, reward: str | None = None, n_agents: int | None = None) -> np.ndarray:
        """Indices of the teams with this reward and/or team size."""
        keep = np.ones(self.teams, dtype=bool)
        if reward is not None:
            keep &= np.array([r == parse_reward(reward).name for r in self.reward])
        if n_agents is not None:
            keep &= self.n_agents == int(n_agents)
        return np.flatnonzero(keep)

    def diversity(
        self, team: int, *, threshold: float = DEFAULT_THRESHOLD, method: str = "complete"
    ) -> tuple[float, float]:
        """Social entropy of one team: ``(H at threshold, hierarchic S)``.

        Policies are compared on the states the team visited in evaluation, each
        weighted by the team's share of time in it
        (:func:`lctgames.sim.multiforage.diversity.policy_distances`).
        """
        n = int(self.n_agents[team])
        if n < 2:
            return 0.0, 0.0
        w = self.visits[team, :n].sum(axis=0).astype(float)
        d = policy_distances(self.policies[team, :n], w)
        return social_entropy_at(d, threshold, method), hierarchic_social_entropy(d, method)

    def event_log(self, teams: Iterable[int] | None = None, phase: str = "eval") -> EventLog:
        """The conflicts of some teams as an :class:`lctgames.events.EventLog`.

        Trials are named ``"<reward>/n<size>/e<environment>/<t|e><k>"`` (training or
        evaluation trial ``k``); the method is the behaviour the robot ran when the
        conflict started, ``state`` its perceptual state, ``cost`` 0 (this world has no
        fuel, so EI is the share of the cycle spent in conflict).  An opponent that has
        no conflict of its own in that trial is written "" (the schema knows only robots
        with rows), and so is the opponent of a row whose ``opponent_method`` (the
        opponent's behaviour when this conflict began) differs from the behaviour of the
        opponent's own overlapping row naming this robot (one conflict spanning two of
        the other's, :func:`lctgames.events.contradictions`).

        Parameters
        ----------
        teams : sequence of int, optional
            Default: all teams.
        phase : {"eval", "train", "all"}
        """
        c = self.columns
        keep = np.ones(len(c["team"]), dtype=bool)
        if teams is not None:
            keep &= np.isin(c["team"], np.asarray(list(teams), dtype=np.int64))
        if phase not in ("eval", "train", "all"):
            raise LctInputError(f"phase must be eval, train or all, got {phase!r}")
        if phase != "all":
            keep &= c["phase"] == (1 if phase == "eval" else 0)
        cols = {k: v[keep] for k, v in c.items()}
        team = cols["team"]
        names = np.array(
            [
                f"{self.reward[t]}/n{self.n_agents[t]}/e{self.environment[t]}/"
                for t in range(self.teams)
            ]
            + [""]
        )
        trial = np.char.add(
            np.char.add(names[team], np.where(cols["phase"] == 1, "e", "t")),
            cols["trial"].astype(str),
        )
        # the schema only knows robots with rows of their own
        key = (team * 2 + cols["phase"]) * 1_000_000 + cols["trial"]
        own = np.unique(key * 1000 + cols["robot"])
        known = np.isin(key * 1000 + cols["opponent"], own)
        # a robot's conflict can span two of its opponent's, whose behaviour changed in
        # between: those rows would read as one conflict seen two ways, so their opponent
        # is left unknown (as the foraging simulator does)
        claim, _ = contradictions(
            key,
            cols["robot"],
            np.where(known, cols["opponent"], -1),
            cols["start"],
            cols["resolved"],
            cols["behaviour"],
            cols["opponent_behaviour"],
        )
        known[claim] = False
        labels = np.array(BEHAVIOURS)
        return EventLog(
            trial=trial,
            robot=cols["robot"].astype(str),
            start=cols["start"],
            resolved=cols["resolved"],
            method=labels[cols["behaviour"]],
            cost=np.zeros(len(team)),
            opponent=np.where(known, cols["opponent"].astype(str), ""),
            opponent_method=labels[cols["opponent_behaviour"]],
            horizon=np.full(len(team), self.config.horizon),
            state=cols["state"].astype(str),
            group_size=self.n_agents[team],
        )

    def summary(
        self,
        *,
        threshold: float = DEFAULT_THRESHOLD,
        confidence: float = 0.95,
        team_curves: bool = False,
    ) -> dict:
        """Per (reward, team size) cell: performance, convergence and diversity.

        Teams (independent trials, one environment each) are the units: each cell's mean
        and its confidence interval (Student's t, :func:`lctgames.events.ei.summarize`) are over
        its teams' values (a team's performance is its mean over evaluation trials).

        Returns
        -------
        dict
            The contract's keys (``simulator``, ``selector``, ``methods`` = the
            behaviours, ``agents`` = the team sizes, ``trials``, ``seed``), ``train``,
            ``evaluate``, ``minutes``, ``threshold`` and ``cells``; each cell has
            ``reward``, ``n_agents``, ``delivered`` (count, mean, std, ci95),
            ``entropy`` (H at ``threshold``), ``hierarchic_entropy`` (S),
            ``changes_train`` (policy changes per robot and trial over all training trials)
            and ``changes_late`` (over the last fifth of them) as summaries, the curves
            ``policy_changes`` (per robot, mean over robots and teams, for every trial,
            training first) and ``delivered_train`` (mean per training trial), and the
            per-team values (``team_*``; with ``team_curves`` also each team's
            ``team_policy_changes`` and ``team_delivered_train`` curves, so that the
            teams of several runs can be pooled).
        """
        # events.ei loads scipy.special (about 0.25 s) for its intervals: only a summary
        # needs it, not a run
        from lctgames.events.ei import summarize

        nonneg = (0.0, None)  # counts and entropies: their intervals stop at 0
        cells = []
        for rw, n in self.cells():
            idx = self.select(rw, n)
            perf = self.delivered[idx].mean(axis=1)
            div = np.array([self.diversity(int(t), threshold=threshold) for t in idx])
            changes = self.policy_changes[idx, :n].mean(axis=1)  # (teams, trials)
            T = self.delivered_train.shape[1]
            late = changes[:, T - max(1, T // 5) : T] if T else changes[:, :0]
            cells.append(
                {
                    "reward": rw,
                    "n_agents": n,
                    "teams": len(idx),
                    "delivered": summarize(perf, confidence, nonneg).to_dict(),
                    "entropy": summarize(div[:, 0], confidence, nonneg).to_dict(),
                    "hierarchic_entropy": summarize(div[:, 1], confidence, nonneg).to_dict(),
                    "changes_train": summarize(
                        changes[:, :T].mean(axis=1) if T else [], confidence, nonneg
                    ).to_dict(),
                    "changes_late": summarize(
                        late.mean(axis=1) if T else [], confidence, nonneg
                    ).to_dict(),
                    "policy_changes": changes.mean(axis=0).tolist(),
                    "policy_changes_sd": (
                        changes.std(axis=0, ddof=1).tolist() if len(idx) > 1 else None
                    ),
                    "delivered_train": self.delivered_train[idx].mean(axis=0).tolist(),
                    "team_delivered": perf.tolist(),
                    "team_entropy": div[:, 0].tolist(),
                    "team_hierarchic_entropy": div[:, 1].tolist(),
                }
            )
            if team_curves:
                cells[-1]["team_policy_changes"] = changes.tolist()
                cells[-1]["team_delivered_train"] = self.delivered_train[idx].tolist()
        sizes = sorted({n for _, n in self.cells()})
        out = {
            "simulator": "multiforage",
            "selector": self.selector,
            "methods": list(BEHAVIOURS),
            "agents": sizes[0] if len(sizes) == 1 else sizes,
            "trials": self.trials,
            "seed": self.meta.get("seed"),
            "train": int(self.delivered_train.shape[1]),
            "evaluate": int(self.delivered.shape[1]),
            "minutes": self.config.minutes,
            "threshold": threshold,
            "cells": cells,
        }
        if len(cells) == 1:  # one learning system: its per-trial metrics at the top
            c = cells[0]
            out["delivered"] = c["team_delivered"]
            out["mean_delivered"] = c["delivered"]["mean"]
            out["hierarchic_entropy"] = c["team_hierarchic_entropy"]
            out["mean_hierarchic_entropy"] = c["hierarchic_entropy"]["mean"]
        return out
