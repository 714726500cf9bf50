"""The patrol world's parameters and the patrollers' Q-learning (:class:`PatrolConfig`),
and the conflict selectors' view of them."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from lctgames.core.validation import COUNT, NON_NEGATIVE_INT, check_positive, check_unit
from lctgames.errors import LctInputError
from lctgames.sim.contract import ChoiceSpace
from lctgames.sim.grid import N_STATES
from lctgames.sim.patrol.learning import INCREMENTAL
from lctgames.sim.patrol.methods import (
    DEFAULT_METHODS,
    PatrolMethod,
    method_key,
    parse_patrol_methods,
)
from lctgames.sim.patrol.world import PatrolMap, load_patrol_map

__all__ = ["PatrolConfig", "choice_space"]


@dataclass(frozen=True, init=False)
class PatrolConfig:
    """One patrol world and the patrollers' Q-learning (the conflict selector is apart).

    Parameters
    ----------
    map : str or PatrolMap
        ``"A"``, ``"B"``, map text, or a parsed map.
    n_agents : int
        1 .. number of home docks of the map.
    episodes : int
        Episodes per trial (each ends when all dots are eaten).
    methods : str or sequence
        Coordination methods (default :data:`DEFAULT_METHODS`: wait:4, back:4, swap:3).
    multiplier : float > 0
        Scale of the initial Q values (seed: 1, 10, 100, 1000; it chose 100).
    gamma : float in [0, 1]
        Discount of the patrol Q-learning (seed: 0.1).
    epsilon : float in [0, 1]
        ε-greedy exploration (seed: none, 0).
    incremental : {"streak", "episode", "none"}
        Reading of the paper's "incrementalDots" (see
        :func:`~lctgames.sim.patrol.learning.shaped_reward`).
    share : bool
        The agents share what they explored (a team-wide explored set and dot map).
    battery : int or None
        Moves on a full battery (None: unlimited, no homing).
    reserve : int >= 0
        Go home when the battery is down to the distance home plus this.
    charge_steps : int >= 1
        Steps on the dock from empty to full.
    variable_values : (int, int)
        Range (inclusive) of the value of a variable dot, drawn per dot and episode.
    max_episode_steps : int or None
        Cap on an episode's steps (default 100 x the number of free cells).
    """

    # The fields hold the checked values (the parsed map and methods, ints, a step cap);
    # __init__ takes what the parameters above allow, so it is written out.
    map: PatrolMap
    n_agents: int
    episodes: int
    methods: tuple[PatrolMethod, ...]
    multiplier: float
    gamma: float
    epsilon: float
    incremental: str
    share: bool
    battery: int | None
    reserve: int
    charge_steps: int
    variable_values: tuple[int, int]
    max_episode_steps: int

    def __init__(
        self,
        map: str | PatrolMap = "A",
        n_agents: int = 1,
        episodes: int = 10,
        methods: str | Iterable[str | PatrolMethod] = DEFAULT_METHODS,
        multiplier: float = 100.0,
        gamma: float = 0.1,
        epsilon: float = 0.0,
        incremental: str = "streak",
        share: bool = True,
        battery: int | None = None,
        reserve: int = 20,
        charge_steps: int = 10,
        variable_values: tuple[int, int] = (2, 5),
        max_episode_steps: int | None = None,
    ) -> None:
        pm = map if isinstance(map, PatrolMap) else load_patrol_map(map)
        set_ = object.__setattr__  # frozen
        set_(self, "map", pm)
        set_(self, "methods", parse_patrol_methods(methods))
        n = COUNT.check("n_agents", n_agents)
        if n > pm.homes.size:
            raise LctInputError(
                f"n_agents must be in 1..{pm.homes.size} (map {pm.name!r} has "
                f"{pm.homes.size} home docks 'H', one per agent), got {n}"
            )
        set_(self, "n_agents", n)
        set_(self, "episodes", COUNT.check("episodes", episodes))
        set_(self, "multiplier", check_positive("multiplier", multiplier))
        set_(self, "gamma", check_unit("gamma", gamma))
        set_(self, "epsilon", check_unit("epsilon", epsilon))
        if incremental not in INCREMENTAL:
            raise LctInputError(
                f"incremental must be one of {', '.join(INCREMENTAL)}, got {incremental!r}"
            )
        set_(self, "incremental", incremental)
        set_(self, "share", bool(share))
        set_(self, "battery", None if battery is None else COUNT.check("battery", battery))
        set_(self, "reserve", NON_NEGATIVE_INT.check("reserve", reserve))
        set_(self, "charge_steps", COUNT.check("charge_steps", charge_steps))
        try:
            lo, hi = (int(v) for v in variable_values)
        except (TypeError, ValueError):
            raise LctInputError(
                f"variable_values must be two integers (low, high), got {variable_values!r}"
            ) from None
        if not 1 <= lo <= hi:
            raise LctInputError(f"variable_values must satisfy 1 <= low <= high, got {lo}, {hi}")
        set_(self, "variable_values", (lo, hi))
        cap = 100 * pm.n_free if max_episode_steps is None else max_episode_steps
        set_(self, "max_episode_steps", COUNT.check("max_episode_steps", cap))

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(m.label for m in self.methods)


def choice_space(config: PatrolConfig) -> ChoiceSpace:
    """The conflict selectors' view of a patrol: its methods and the grid worlds' six
    conflict states (:data:`lctgames.sim.grid.STATE_LABELS`)."""
    return ChoiceSpace(config.labels, N_STATES, method_key)
