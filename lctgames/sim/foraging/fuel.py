"""Fuel accounting of the foraging robots: the fuel models, one kernel per tick, the tanks.

Unit: one second of motion at full speed (``fuel_rate`` units per second, thesis §4.2:
one unit per TeamBots cycle of motion, 500 units = ``fuel_limit=50`` here).  Each tick a
robot is charged ``share * fuel_rate * dt``, where ``share`` in [0, 1] is the part of a full
tick of motion the fuel model bills (:func:`motion_share`):

``"motion"`` (default; the model of every earlier version, bit for bit)
    Every tick in which a coordinating robot is commanded to move costs a full unit,
    whatever the motion: backing off, pushing on towards its target, a noisy heading, and
    also a move the no-overlap rule undid.  Only aggression's stop phase is free, so the
    fuel of a conflict is nearly its active time for every method.
``"coordinating"``
    Only motion the method imposes costs: ticks in which the method, not the task, sets
    the heading — repel's and the meek aggressor's back-off, noise's perturbed heading.
    Aggression's stop phase and its push phase (it drives on along its task heading, the
    motion the task would make anyway) are free.
``"distance"``
    Fuel in proportion to the distance actually travelled (after sliding along walls and
    undoing moves that would overlap), a full unit per ``speed * dt`` metres.  Each method
    so spends at the rate of what it physically does: repel drives back at full speed
    (about one unit per second), noise moves at random and is often stopped by the robots
    around it, aggression's loser waits (stop phase) and its winner pushes into a robot
    that may not give way.

Task motion (outside conflicts) is free unless ``task_fuel``; with it, it is billed at the
same model's rate (``"coordinating"`` bills task motion like ``"motion"``: a robot on its
task always moves along its task heading).  A method with a *leak* ``l`` spends
``share * l * dt`` more than it reports: the event ``cost`` and the selectors see only the
reported part, the robot's tank loses both.  With a finite ``fuel_limit`` a tick's spending
is scaled down so the tank ends exactly at the limit, and the robot dies at the end of that
tick (it still moves in it).

:func:`charge` is the only place that charges fuel.
"""

from __future__ import annotations

import numpy as np

from lctgames.sim.foraging.config import FUEL_MODELS
from lctgames.sim.foraging.world import Run

__all__ = ["FUEL_MODELS", "Tank", "charge", "motion_share"]


class Tank:
    """Fuel per robot, shape ``(trials, robots)``: ``fuel`` spent (leaks included),
    ``reported`` (leaks excluded), ``task`` (spent outside conflicts) and ``death`` (time
    the tank ran empty, NaN while it has fuel)."""

    def __init__(self, run: Run):
        shape = (run.T, run.N)
        self.fuel = np.zeros(shape)
        self.reported = np.zeros(shape)
        self.task = np.zeros(shape)
        self.death = np.full(shape, np.nan)


def motion_share(run: Run, incf, moving, steered, step) -> np.ndarray:
    """The part of a full tick of motion each robot is billed for this tick.

    Parameters
    ----------
    run : Run
        Its ``cfg.fuel_model`` picks the rule (module notes).
    incf : ndarray of bool, shape (trials, robots)
        In a conflict.
    moving : ndarray of bool
        Commanded to move this tick (speed > 0).
    steered : ndarray of bool
        In a conflict whose method sets the heading this tick (not the task).
    step : ndarray of float
        Distance actually travelled this tick (m).

    Returns
    -------
    ndarray of float, shape (trials, robots)
        In [0, 1]: 1.0 for a full tick of billed motion (exactly, so the ``"motion"``
        model's charges are bit-identical to a per-tick count).
    """
    model = run.cfg.fuel_model
    if model == "motion":
        return moving.astype(float)
    if model == "coordinating":
        return (moving & (steered | ~incf)).astype(float)
    full = run.v * run.dt
    return np.clip(step / full, 0.0, 1.0)


def charge(run: Run, tank: Tank, conflicts, incf, share, alive, now: float) -> None:
    """Charge this tick's motion: robots in a conflict, by their billed ``share`` (and task
    motion if ``task_fuel``).

    Parameters
    ----------
    run : Run
    tank : Tank
        Updated in place; ``death`` is set for robots whose tank runs empty (``now + dt``).
    conflicts : Conflicts
        Its per-conflict ``cost`` (reported), ``true`` (spent) and ``moves`` (billed motion
        ticks) are updated in place.
    incf, alive : ndarray of bool, shape (trials, robots)
        In a conflict, still alive.
    share : ndarray of float, shape (trials, robots)
        Billed part of a full tick of motion, from :func:`motion_share`.
    now : float
        Start time of the tick.
    """
    cfg = run.cfg
    charged = (share > 0) & (incf | cfg.task_fuel)
    if not charged.any():
        return
    leak = np.where(incf, run.leak_m[np.maximum(conflicts.cf, 0)], 0.0)
    want = np.where(charged, (run.unit + leak) * share, 0.0)
    rep = np.where(charged, run.unit * share, 0.0)
    fuel = tank.fuel
    if run.finite_fuel:
        limit = run.limit
        frac = np.where(
            want > 0, np.clip((limit - fuel) / np.where(want > 0, want, 1.0), 0.0, 1.0), 0.0
        )
        want = want * frac
        rep = rep * frac
    fuel += want
    tank.reported += rep
    conflicts.true += np.where(incf, want, 0.0)
    conflicts.cost += np.where(incf, rep, 0.0)
    tank.task += np.where(incf, 0.0, want)
    conflicts.moves += charged & incf
    if run.finite_fuel:
        empty = alive & (fuel >= run.limit * (1 - 1e-12))
        if empty.any():
            fuel[empty] = run.limit  # exact: the last tick was scaled to fill the tank
            tank.death[empty] = now + run.dt
