"""Reward functions of the multi-foraging robots (Balch 1999 §4), and EI-based rewards.

Each robot is rewarded once per movement step for what happened in that step (the paper's
"at time t-1": the reward of step ``t`` is credited to the behaviour chosen at ``t``):

``R_local``
    +1 if the robot delivered an attractor (into the bin of its colour), else -1.
``R_global``
    +1 to every robot of the team if *any* of them delivered, else -1 (the paper implements
    it by the robots telling each other their rewards).
``R_shaped = R_event + R_progress`` (Mataric 1997, with the paper's values)
    ``R_event``: +1 delivered, +1 picked up an attractor, -3 dropped one outside its bin,
    else -1 (first matching case; the paper uses -1 rather than Mataric's 0 in the default
    case).  ``R_progress``: +0.5 while carrying and moving towards the bin of the
    carried colour, -0.5 carrying and moving away, else 0.  ``R_intruder`` is not used,
    as in the paper (the behaviours already avoid other robots).

EI-based rewards (lctgames, not in the paper) plug in beside these.  A robot's conflicts
(another robot ahead within the conflict distance, as in :mod:`lctgames.sim.foraging`)
form EI cycles (docs/pipeline.md, thesis ch. 3): when a robot's next conflict starts, its
previous cycle closes with ``EI = (I^a + w C) / (I^a + I^p)``.  A reward ``BASE+ei:L``
adds ``-L * EI`` in the step where a cycle closes (an EI penalty on top of the paper's
reward); ``ei:L`` is that penalty alone (0 in every other step).  ``L`` defaults to 1.

References
----------
Balch, "Reward and diversity in multirobot foraging" (Balch 1999) §4 (R_local, R_global,
R_shaped, R_event, R_progress); Mataric 1997, "Reinforcement learning in the multi-robot
domain", Autonomous Robots 4:73-83 (shaped reinforcement); thesis ch. 3 (EI).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import check_nonnegative
from lctgames.errors import LctInputError

__all__ = [
    "BASES",
    "RewardSpec",
    "parse_reward",
    "r_local",
    "r_global",
    "r_event",
    "r_progress",
    "r_shaped",
    "step_rewards",
]

#: Base rewards, in the order of their integer codes; "none" is the EI-only reward.
BASES = ("local", "global", "shaped", "none")


@dataclass(frozen=True)
class RewardSpec:
    """A reward function: one of :data:`BASES` plus an EI penalty of weight ``ei``."""

    base: str = "local"
    ei: float = 0.0

    def __post_init__(self):
        if self.base not in BASES:
            raise LctInputError(f"unknown base reward {self.base!r}; choose {', '.join(BASES)}")
        w = check_nonnegative("EI penalty weight", self.ei)
        if self.base == "none" and w == 0:
            raise LctInputError("a reward needs a base (local, global, shaped) or an EI part")
        object.__setattr__(self, "ei", w)

    @property
    def code(self) -> int:
        """Index of the base in :data:`BASES`."""
        return BASES.index(self.base)

    @property
    def name(self) -> str:
        """Canonical text form, as accepted by :func:`parse_reward`."""
        ei = "" if self.ei == 0 else ("ei" if self.ei == 1 else f"ei:{self.ei:g}")
        if self.base == "none":
            return ei
        return self.base + ("+" + ei if ei else "")


def parse_reward(text: str | RewardSpec) -> RewardSpec:
    """Parse ``local``, ``global``, ``shaped``, ``ei[:L]`` or ``BASE+ei[:L]``.

    Raises
    ------
    LctInputError
        Naming the text and the valid forms.

    Examples
    --------
    >>> parse_reward("shaped+ei:0.5")
    RewardSpec(base='shaped', ei=0.5)
    >>> parse_reward("ei").name
    'ei'
    """
    if isinstance(text, RewardSpec):
        return text
    raw = str(text).strip().lower()
    forms = "local, global, shaped, ei[:L] or local|global|shaped+ei[:L]"
    base, plus, rest = raw.partition("+")
    if not plus and base.startswith("ei"):
        base, rest = "none", raw
    elif not plus:
        rest = ""
    if base not in BASES[:3] and base != "none":
        raise LctInputError(f"unknown reward {text!r}; use {forms}")
    weight = 0.0
    if rest:
        name, colon, val = rest.partition(":")
        if name != "ei":
            raise LctInputError(f"unknown reward {text!r}; use {forms}")
        weight = 1.0
        if colon:
            try:
                weight = float(val)
            except ValueError:
                raise LctInputError(f"reward {text!r}: EI weight {val!r} is not a number") from None
        if weight <= 0:
            raise LctInputError(f"reward {text!r}: the EI weight must be > 0")
    return RewardSpec(base, weight)


def r_local(delivered: ArrayLike) -> np.ndarray:
    """``R_local``: +1 where the robot delivered an attractor this step, else -1."""
    return np.where(np.asarray(delivered, dtype=bool), 1.0, -1.0)


def r_global(delivered: ArrayLike, active: ArrayLike | None = None) -> np.ndarray:
    """``R_global``: +1 to every robot of a team where any team member delivered, else -1.

    Parameters
    ----------
    delivered : array_like of bool, shape (teams, robots)
    active : array_like of bool, shape (teams, robots), optional
        Robots that exist (padding slots of smaller teams are False); their deliveries
        are ignored and their reward is set anyway (it is never used).
    """
    d = np.asarray(delivered, dtype=bool)
    if active is not None:
        d = d & np.asarray(active, dtype=bool)
    anyone = d.any(axis=-1, keepdims=True)
    return np.where(np.broadcast_to(anyone, d.shape), 1.0, -1.0)


def r_event(delivered: ArrayLike, picked: ArrayLike, dropped: ArrayLike) -> np.ndarray:
    """``R_event``: +1 delivered, +1 picked up, -3 dropped outside its bin, else -1."""
    d = np.asarray(delivered, dtype=bool)
    p = np.asarray(picked, dtype=bool)
    x = np.asarray(dropped, dtype=bool)
    return np.where(d | p, 1.0, np.where(x, -3.0, -1.0))


def r_progress(
    carrying: ArrayLike, dist_before: ArrayLike, dist_after: ArrayLike, tol: float = 1e-9
) -> np.ndarray:
    """``R_progress``: +0.5 carrying and moving towards the bin, -0.5 away, else 0.

    Parameters
    ----------
    carrying : array_like of bool
        The robot held an attractor during the step.
    dist_before, dist_after : array_like of float
        Distance to the bin of the carried colour before and after the step's move.
    tol : float
        A change of at most ``tol`` (a robot that did not move) counts as neither.
    """
    c = np.asarray(carrying, dtype=bool)
    delta = np.asarray(dist_after, dtype=float) - np.asarray(dist_before, dtype=float)
    return np.where(c & (delta < -tol), 0.5, np.where(c & (delta > tol), -0.5, 0.0))


def r_shaped(
    delivered: ArrayLike,
    picked: ArrayLike,
    dropped: ArrayLike,
    carrying: ArrayLike,
    dist_before: ArrayLike,
    dist_after: ArrayLike,
) -> np.ndarray:
    """``R_shaped = R_event + R_progress`` (Balch 1999 §4; ``R_intruder`` unused)."""
    return r_event(delivered, picked, dropped) + r_progress(carrying, dist_before, dist_after)


def step_rewards(
    codes: ArrayLike,
    ei_weight: ArrayLike,
    *,
    delivered: ArrayLike,
    picked: ArrayLike,
    dropped: ArrayLike,
    carrying: ArrayLike,
    dist_before: ArrayLike,
    dist_after: ArrayLike,
    closed_ei: ArrayLike,
    active: ArrayLike | None = None,
) -> np.ndarray:
    """The reward of every robot of every team for one step, each team its own reward.

    Parameters
    ----------
    codes : array_like of int, shape (teams,)
        Base reward of each team (index into :data:`BASES`).
    ei_weight : array_like of float, shape (teams,)
        Weight ``L`` of the EI penalty of each team (0: none).
    delivered, picked, dropped, carrying : array_like of bool, shape (teams, robots)
        What each robot did this step (see the module notes).
    dist_before, dist_after : array_like of float, shape (teams, robots)
        Distance to the bin of the carried colour before and after the move (any value
        where not carrying).
    closed_ei : array_like of float, shape (teams, robots)
        EI of the conflict cycle the robot closed this step; NaN where none closed.
    active : array_like of bool, shape (teams, robots), optional
        Robots that exist (for ``R_global``).

    Returns
    -------
    ndarray, shape (teams, robots)
    """
    code = np.asarray(codes, dtype=np.int64)[:, None]
    lam = np.asarray(ei_weight, dtype=float)[:, None]
    base = np.where(
        code == 0,
        r_local(delivered),
        np.where(
            code == 1,
            r_global(delivered, active),
            np.where(
                code == 2,
                r_shaped(delivered, picked, dropped, carrying, dist_before, dist_after),
                0.0,
            ),
        ),
    )
    ei = np.asarray(closed_ei, dtype=float)
    return base - lam * np.where(np.isnan(ei), 0.0, ei)
