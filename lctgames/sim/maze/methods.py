"""The maze's coordination methods: ``wait``, ``aside``, ``back``, ``random``, each for
``k`` steps (their rules are in :mod:`lctgames.sim.maze`)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from lctgames.sim.grid.methods import GridMethod, parse_kind_steps, parse_method_list

__all__ = [
    "METHOD_KINDS",
    "DEFAULT_METHODS",
    "MazeMethod",
    "parse_maze_method",
    "parse_maze_methods",
    "method_key",
]

METHOD_KINDS = ("wait", "aside", "back", "random")
_DEFAULT_STEPS = {"wait": 5, "aside": 2, "back": 3, "random": 2}
DEFAULT_METHODS = ("wait:5", "aside:2", "back:3", "random:2")


@dataclass(frozen=True)
class MazeMethod(GridMethod):
    """A maze coordination method: ``kind`` (:data:`METHOD_KINDS`) run for ``steps``."""

    @property
    def code(self) -> int:
        return METHOD_KINDS.index(self.kind)


def parse_maze_method(text: str) -> MazeMethod:
    """Parse ``wait``, ``wait:3``, ``aside``, ``back:4``, ``random:2`` ...

    Raises
    ------
    LctInputError
        Unknown kind or a step count that is not an integer in 1..50.
    """
    return MazeMethod(*parse_kind_steps(text, _DEFAULT_STEPS, "maze method"))


def parse_maze_methods(methods: str | Iterable[str | MazeMethod]) -> tuple[MazeMethod, ...]:
    """Parse a comma-separated string or a sequence of method names (no duplicates)."""
    return parse_method_list(methods, MazeMethod, parse_maze_method, "maze")


def method_key(name: str) -> str:
    """Identity of a maze method name: its canonical label (``"wait"`` is ``"wait:5"``)."""
    return parse_maze_method(name).label
