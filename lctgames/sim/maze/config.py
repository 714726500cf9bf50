"""The maze world's parameters (:class:`MazeConfig`) and the selectors' view of them."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from lctgames.core.validation import COUNT, Rule
from lctgames.sim.contract import ChoiceSpace
from lctgames.sim.grid import N_STATES
from lctgames.sim.maze.methods import DEFAULT_METHODS, MazeMethod, method_key, parse_maze_methods
from lctgames.sim.maze.world import MAX_AGENTS, Maze, load_maze

__all__ = ["MazeConfig", "choice_space"]


@dataclass(frozen=True, init=False)
class MazeConfig:
    """One maze world (the selector and its learning parameters are not part of it).

    Parameters
    ----------
    maze : str or Maze
        A built-in map name (``"two"``, ``"five"``), ASCII text, or a parsed maze.
    n_agents : int
        1 .. :data:`MAX_AGENTS` (and at most the number of free non-goal cells).
    steps : int
        Steps per trial (thesis: 1000).
    methods : str or sequence
        Coordination methods (default :data:`DEFAULT_METHODS`).
    back_stop : bool
        End ``back`` early when the agent reaches an open cell (degree >= 3).
    random_states : bool
        Control experiment: the learners are told a uniformly random state instead of
        the observed one (the event log still records the observed state).  If MSL does
        as well with random states, its edge over SSL does not come from the states.
    """

    # The fields hold the parsed values; __init__ takes the wider inputs documented above
    # (a map name or text, a method list as text), so it is written out.
    maze: Maze
    n_agents: int
    steps: int
    methods: tuple[MazeMethod, ...]
    back_stop: bool
    random_states: bool

    def __init__(
        self,
        maze: str | Maze = "two",
        n_agents: int = 10,
        steps: int = 1000,
        methods: str | Iterable[str | MazeMethod] = DEFAULT_METHODS,
        back_stop: bool = False,
        random_states: bool = False,
    ) -> None:
        set_ = object.__setattr__  # frozen
        mz = maze if isinstance(maze, Maze) else load_maze(maze)
        set_(self, "maze", mz)
        set_(self, "methods", parse_maze_methods(methods))
        cap = min(MAX_AGENTS, mz.n_free - mz.goals.size)
        set_(self, "n_agents", Rule(integer=True, low=1, high=cap).check("n_agents", n_agents))
        set_(self, "steps", COUNT.check("steps", steps))
        set_(self, "back_stop", back_stop)
        set_(self, "random_states", random_states)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(m.label for m in self.methods)


def choice_space(config: MazeConfig) -> ChoiceSpace:
    """The selectors' view of a maze: its methods and the six states of
    :data:`~lctgames.sim.grid.STATE_LABELS`."""
    return ChoiceSpace(config.labels, N_STATES, method_key)
