"""The patrollers' coordination methods: the maze's ``wait``, ``aside``, ``back`` and
``random``, run by the grid kernel with the opponent's cell as the goal, and the patrol's
own ``swap`` (the rules are in :mod:`lctgames.sim.patrol`)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from lctgames.sim.grid.methods import GridMethod, parse_kind_steps, parse_method_list

__all__ = [
    "METHOD_KINDS",
    "DEFAULT_METHODS",
    "PatrolMethod",
    "parse_patrol_method",
    "parse_patrol_methods",
    "method_key",
]

#: Coordination methods of patrollers in conflict (see :mod:`lctgames.sim.patrol`).
_DEFAULT_STEPS = {"wait": 4, "back": 4, "swap": 3, "aside": 2, "random": 2}
METHOD_KINDS = tuple(_DEFAULT_STEPS)
DEFAULT_METHODS = ("wait:4", "back:4", "swap:3")
#: Kind code of each method in the grid kernel (:func:`lctgames.sim.grid.step_targets`:
#: wait 0, aside 1, back 2, random 3); a swap holds still there (code 0) and is carried
#: out by the patrol simulator.
_KERNEL_CODE = {"wait": 0, "aside": 1, "back": 2, "random": 3, "swap": 0}


@dataclass(frozen=True)
class PatrolMethod(GridMethod):
    """A coordination method of a patroller: ``kind`` (:data:`METHOD_KINDS`) for ``steps``.

    ``wait``, ``aside``, ``back`` and ``random`` are the maze's methods
    (:mod:`lctgames.sim.maze.methods`), run by the grid kernel with the opponent's cell in
    place of the goal (``back`` moves away from the opponent); ``swap`` is the patrol's own.
    """

    @property
    def kernel_code(self) -> int:
        return _KERNEL_CODE[self.kind]


def parse_patrol_method(text: str) -> PatrolMethod:
    """Parse ``wait``, ``wait:3``, ``back:6``, ``swap``, ``aside:2``, ``random:2`` ...

    Raises
    ------
    LctInputError
        An unknown kind, or a step count that is not an integer in 1..50.
    """
    return PatrolMethod(*parse_kind_steps(text, _DEFAULT_STEPS, "patrol method"))


def parse_patrol_methods(
    methods: str | Iterable[str | PatrolMethod],
) -> tuple[PatrolMethod, ...]:
    """Parse a comma-separated string or a sequence of method names (no duplicates)."""
    return parse_method_list(methods, PatrolMethod, parse_patrol_method, "patrol")


def method_key(name: str) -> str:
    """The identity of a method name (its canonical label: ``"wait"`` is ``"wait:4"``)."""
    return parse_patrol_method(name).label
