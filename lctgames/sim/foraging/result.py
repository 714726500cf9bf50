"""The outcome of a batch of foraging trials (:class:`ForagingResult`) and its summary."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.events import EventLog, contradictions
from lctgames.sim.foraging.config import ForagingConfig
from lctgames.sim.poses import PoseTable

__all__ = ["ForagingResult", "conflict_log"]


@dataclass(frozen=True)
class ForagingResult:
    """Outcome of a batch of trials.

    Attributes
    ----------
    config : ForagingConfig
    selector : str
        Name of the selector.
    seed : object
        The seed given to :func:`simulate`.
    delivered : ndarray, shape (trials,)
        Pucks delivered to the goal by the end.
    in_play : ndarray, shape (trials,)
        Pucks not delivered (free or carried) at the end (all of them with
        ``config.respawn``).
    times : ndarray, shape (samples,)
        Sample times (s) of ``delivered_curve``.
    delivered_curve : ndarray, shape (trials, samples)
        Pucks delivered by each sample time.
    fuel : ndarray, shape (trials, robots)
        Fuel actually spent (leaks included).
    fuel_reported : ndarray, shape (trials, robots)
        Fuel the methods reported (leaks excluded).
    task_fuel : ndarray, shape (trials, robots)
        Part of ``fuel`` spent outside conflicts (zero unless ``config.task_fuel``).
    death_time : ndarray, shape (trials, robots)
        Time the robot ran out of fuel, NaN if it did not.
    columns : dict of ndarray
        The event log as columns (``trial, robot, start, resolved, method, cost,
        opponent, opponent_method, horizon, group_size``) plus the simulator's own
        per-event ``true_cost`` (leaks included), ``motion_ticks``, ``density`` and
        ``method_index`` (position of the method in ``config.methods``).
    trace : ndarray, shape (trials, snapshots, robots, 2), or None
        Robot positions after every ``trace_every``-th tick, if asked for.
    q : ndarray, shape (trials, robots, methods), or None
        The EI selector's final Q tables (learned -EI per method per robot); None for
        selectors without Q tables.
    finish_time : ndarray, shape (trials,), or None
        Time (s) the last puck was delivered, NaN if some were left.
    poses : PoseTable or None
        With ``record_poses``: every robot's pose, method and fuel (column ``fuel``) at
        every tick (:mod:`lctgames.sim.poses`).
    """

    config: ForagingConfig
    selector: str
    seed: object
    delivered: np.ndarray
    in_play: np.ndarray
    times: np.ndarray
    delivered_curve: np.ndarray
    fuel: np.ndarray
    fuel_reported: np.ndarray
    task_fuel: np.ndarray
    death_time: np.ndarray
    columns: dict
    trace: np.ndarray | None = None
    q: np.ndarray | None = None
    finish_time: np.ndarray | None = None
    poses: PoseTable | None = None

    @property
    def trials(self) -> int:
        return len(self.delivered)

    @property
    def trial_time(self) -> np.ndarray:
        """Length (s) of each trial: its finish time if it ended early
        (``config.stop_when_done``), else the horizon."""
        h = np.full(self.trials, self.config.horizon)
        if self.config.stop_when_done and self.finish_time is not None:
            h = np.where(np.isnan(self.finish_time), h, self.finish_time)
        return h

    @property
    def dead(self) -> np.ndarray:
        """Robots out of fuel at the end, per trial."""
        return np.sum(~np.isnan(self.death_time), axis=1)

    def summary(self) -> dict:
        """JSON-ready summary of the batch: per-trial lists (one value per trial) and means.

        Keys: ``simulator`` ("forage"), ``selector``, ``methods``, ``agents``, ``trials``,
        ``minutes`` (configured trial length), ``fuel_limit`` (null = unlimited),
        ``fuel_model``, ``arena``, ``pucks``, ``respawn``, ``seed``;
        per trial ``delivered``, ``delivered_half`` (pucks delivered by half the trial
        length, thesis Figs 4.6/4.7 read runs at 10 of 20 minutes; null when the run has
        no delivery samples), ``dead`` (robots out of fuel), ``conflicts``,
        ``trial_minutes`` (until the last puck when the trial ends early),
        ``pucks_per_minute``, ``mean_fuel`` (fuel spent, mean over robots); then
        ``method_share`` (the realised fraction of conflicts per method; also under its
        earlier name ``method_use``, deprecated), ``q_mean`` (mean final Q per
        robot and method over the trials, or null), ``mean_delivered`` and ``mean_dead``.
        """
        cfg = self.config
        c = self.columns
        minutes = self.trial_time / 60.0
        half = None
        if self.times.size:
            k = max(int(np.searchsorted(self.times, self.times[-1] / 2, side="right")) - 1, 0)
            half = self.delivered_curve[:, k].tolist()
        n_events = len(c["method"])
        share = {m: float(np.mean(c["method"] == m)) if n_events else 0.0 for m in cfg.methods}
        return {
            "simulator": "forage",
            "selector": self.selector,
            "methods": list(cfg.methods),
            "agents": cfg.n_agents,
            "trials": self.trials,
            "minutes": cfg.minutes,
            "fuel_limit": None if math.isinf(cfg.fuel_limit) else cfg.fuel_limit,
            "fuel_model": cfg.fuel_model,
            "arena": list(cfg.arena),
            "pucks": cfg.n_pucks,
            "respawn": cfg.respawn,
            "seed": self.seed,
            "delivered": self.delivered.tolist(),
            "delivered_half": half,
            "dead": self.dead.tolist(),
            "conflicts": np.bincount(c["trial"], minlength=self.trials).tolist(),
            "trial_minutes": minutes.tolist(),
            "pucks_per_minute": (self.delivered / minutes).tolist(),
            "mean_fuel": self.fuel.mean(axis=1).tolist(),
            "method_share": share,
            "method_use": share,
            "q_mean": None if self.q is None else self.q.mean(axis=0).tolist(),
            "mean_delivered": float(self.delivered.mean()),
            "mean_dead": float(self.dead.mean()),
        }

    def event_log(self) -> EventLog:
        """The conflicts as an :class:`lctgames.events.EventLog` (validated); see
        :func:`conflict_log`."""
        return conflict_log(self.columns, self.config.n_agents)


def conflict_log(columns: dict, n_agents: int) -> EventLog:
    """The event log of a foraging batch's event columns (:attr:`ForagingResult.columns`,
    or rows collected from :mod:`lctgames.envs`), validated.

    The event schema only knows robots that have rows of their own, so an opponent
    that never declared a conflict itself in that trial (it was hit, but never had a
    robot ahead within its conflict distance) is written as "" (unknown).  So is the
    opponent of a row whose ``opponent_method`` (the opponent's method when this
    conflict began) differs from the method of the opponent's own overlapping row
    naming this robot: that happens when one robot's conflict spans two of the other's,
    and the log would read the two rows as one conflict seen two ways.

    Parameters
    ----------
    columns : dict of ndarray
        ``trial, robot, start, resolved, method, cost, opponent, opponent_method,
        horizon, group_size`` (trial and robot integer indices, methods as text).
    n_agents : int
        Robots per trial.
    """
    c = columns
    n = n_agents
    trials = int(np.max(c["trial"])) + 1 if len(c["trial"]) else 0
    has_rows = np.zeros(trials * n, dtype=bool)
    has_rows[c["trial"] * n + c["robot"]] = True
    known = has_rows[c["trial"] * n + c["opponent"]]
    labels, codes = np.unique(np.r_[c["method"], c["opponent_method"]], return_inverse=True)
    m = len(c["method"])
    om = np.where(c["opponent_method"] == "", -1, codes[m:])
    claim, _ = contradictions(
        c["trial"], c["robot"], np.where(known, c["opponent"], -1), c["start"],
        c["resolved"], codes[:m], om,
    )  # fmt: skip
    known[claim] = False
    opponent = np.where(known, c["opponent"].astype(str), "")
    return EventLog(
        trial=c["trial"],
        robot=c["robot"],
        start=c["start"],
        resolved=c["resolved"],
        method=c["method"],
        cost=c["cost"],
        opponent=opponent,
        opponent_method=c["opponent_method"],
        horizon=c["horizon"],
        group_size=c["group_size"],
    )
