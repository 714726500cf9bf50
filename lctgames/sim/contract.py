"""The simulator contract: what a simulator takes, what it plugs in, what it returns.

Every simulator of :mod:`lctgames.sim` (foraging, maze, paths, and the ones to come) has
the same shape:

``simulate_x(config, selector=<default>, *, trials=1, seed=None, progress=None,
q_init=None, **domain_options) -> result``

* ``config`` — a frozen, validated dataclass of the *world* (sizes, the coordination
  methods or other choices, timing); ``n_agents`` is its group size.  It holds no learner
  parameters: those belong to the selector.
* ``selector`` — what chooses a method at each conflict: a :class:`Selector` (a frozen
  spec) or its name, parsed by :func:`lctgames.sim.selectors.parse_selector` for this
  simulator.  The simulator builds the selector's mutable :class:`SelectorState` for
  all ``trials * n_agents`` agents of the batch at once (flat agent index
  ``trial * n_agents + agent``) and calls it vectorised over the agents whose conflicts
  begin or end at a step.
* ``trials`` — independent trials simulated together (the batch dimension).
* ``seed`` — passed once to ``numpy.random.default_rng``; same inputs, same result.
* ``progress`` — a :data:`lctgames.core.progress.ProgressCallback`, ``progress(done, total)``.
* ``q_init`` — initial values of a learning selector (e.g. the ``q`` of an earlier result).

The result is a frozen dataclass satisfying :class:`SimResult` (``config``, ``selector``
label, ``seed``, ``trials``, ``q`` and a JSON-ready :meth:`~SimResult.summary`) and, for a
domain with conflicts, :class:`ConflictResult` (an :meth:`~ConflictResult.event_log` in the
lctgames schema, which feeds ``build``, ``equilibria`` and ``check``).

A simulator registers itself with :func:`register_simulator` (a :class:`SimulatorInfo`:
name, accepted selector kinds, how its method names are parsed, its default selector);
the CLI, :func:`~lctgames.sim.selectors.parse_selector` and sweeps look it up by name with
:func:`get_simulator`.  ``docs/architecture.md`` walks through adding one.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.progress import ProgressCallback
from lctgames.errors import LctInputError

if TYPE_CHECKING:
    from lctgames.events import EventLog

__all__ = [
    "ChoiceSpace",
    "Selector",
    "SelectorState",
    "SimResult",
    "ConflictResult",
    "Simulate",
    "SimulatorInfo",
    "register_simulator",
    "get_simulator",
    "simulators",
    "check_trials",
    "flat_q_init",
]


def _lower(name: str) -> str:
    return str(name).strip().lower()


@dataclass(frozen=True)
class ChoiceSpace:
    """What a selector chooses among in one simulation.

    Attributes
    ----------
    labels : tuple of str
        The methods (or other choices, e.g. paths) in index order; these are the
        ``method`` labels of the event log.
    n_states : int
        Number of observed states a conflict can be in (1: the domain has no states;
        the states passed to :meth:`SelectorState.conflict` are then all 0).
    key : callable
        Maps a method name to its identity: two names with the same key are the same
        method (``"repel"`` and ``"repel:3"`` in foraging, ``"wait"`` and ``"wait:5"`` in
        the maze).  Raises :class:`LctInputError` for a name that is no method of the
        domain.
    """

    labels: tuple[str, ...]
    n_states: int = 1
    key: Callable[[str], Hashable] = _lower

    def __post_init__(self):
        object.__setattr__(self, "labels", tuple(self.labels))
        if not self.labels:
            raise LctInputError("a choice space needs at least one method")
        if int(self.n_states) < 1:
            raise LctInputError(f"n_states must be >= 1, got {self.n_states}")

    @property
    def n_methods(self) -> int:
        return len(self.labels)

    def index(self, name: str) -> int:
        """Index of method ``name`` (compared by :attr:`key`).

        Raises
        ------
        LctInputError
            ``name`` is not among :attr:`labels`; the message lists them.
        """
        want = self.key(name)
        for i, label in enumerate(self.labels):
            if self.key(label) == want:
                return i
        raise LctInputError(
            f"method {name!r} is not among the simulated methods {', '.join(self.labels)}"
        )


@runtime_checkable
class SelectorState(Protocol):
    """The mutable per-batch state a :class:`Selector` creates (one per simulation).

    All calls are vectorised over distinct flat agent indices (``trial * n_agents +
    agent``).  A simulator calls :meth:`resolved` for an agent's conflict before it calls
    :meth:`conflict` for that agent again, and conflict times of one agent increase
    strictly.

    Attributes
    ----------
    q : ndarray or None
        Learned values, shape ``(n_agents, S, n_methods)`` (``S`` = 1 for a single-state
        learner), or None for a selector that does not learn.
    """

    @property
    def q(self) -> np.ndarray | None:
        """Learned values (see the class notes); read only: simulators never assign it."""
        ...

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """The method each of the ``n`` agents holds before its first conflict (a
        simulator whose methods change *when* a conflict is declared needs it)."""
        ...

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        """Conflicts of ``agents`` begin at ``now`` in observed ``states`` (ints in
        ``0..n_states-1``); returns the method index chosen for each.

        ``opponents`` (optional) is the flat index of each agent's opponent in the same
        batch (the other robot of the conflict, as the event log's ``opponent``; -1 for
        none).  A simulator that knows its conflicts' opponents passes them; selectors
        with a team reward need them (:mod:`lctgames.sim.pair_rewards`), the others
        ignore them.  All agents of one call choose simultaneously: an opponent whose
        conflict begins in the same call is coordinating, with the method it chooses."""
        ...

    def resolved(self, agents: np.ndarray, now: ArrayLike, cost: ArrayLike) -> None:
        """The conflicts in progress of ``agents`` ended at ``now`` having spent ``cost``
        (the reported non-time resources, ``C^c`` of EI)."""
        ...

    def close(self, agents: np.ndarray, now: ArrayLike) -> None:
        """The task of ``agents`` ends at ``now``: close their open EI cycles there (the
        passive interval runs to the horizon).  Thesis Algorithm 1 learns only at
        conflicts, so simulators that follow it literally never call this."""
        ...


@runtime_checkable
class Selector(Protocol):
    """A frozen description of a method selector (what the user asks for).

    Built by :func:`lctgames.sim.selectors.parse_selector` from a name such as ``"ei"``,
    ``"msl1"``, ``"rnd"`` or a method label.
    """

    @property
    def label(self) -> str:
        """Name written into results and tables."""
        ...

    @property
    def learns(self) -> bool:
        """Whether its state has Q tables (and so accepts ``q_init``)."""
        ...

    def make_state(
        self,
        space: ChoiceSpace,
        n_agents: int,
        rng: np.random.Generator,
        *,
        q_init: np.ndarray | None = None,
    ) -> SelectorState:
        """The mutable state for ``n_agents`` flat agents choosing in ``space``."""
        ...


@runtime_checkable
class SimResult(Protocol):
    """What every simulator returns (a frozen dataclass in practice).

    ``selector`` is the selector's label, ``seed`` the seed as given, ``q`` the final
    tables of a learning selector per trial (``(trials, agents, [S,] methods)``) or None.
    """

    config: Any
    selector: str
    seed: Any
    q: np.ndarray | None

    @property
    def trials(self) -> int: ...

    def summary(self) -> dict:
        """JSON-ready summary: at least ``simulator``, ``selector``, ``methods``,
        ``agents``, ``trials`` and ``seed``, then the domain's per-trial metrics (lists,
        one value per trial) and their means."""
        ...


@runtime_checkable
class ConflictResult(SimResult, Protocol):
    """A result of a domain with conflicts."""

    def event_log(self) -> EventLog:
        """The conflicts as a validated :class:`lctgames.events.EventLog`."""
        ...


class Simulate(Protocol):
    """The call signature of a simulator (domain options are extra keywords)."""

    def __call__(
        self,
        config: Any,
        selector: str | Selector = ...,
        *,
        trials: int = 1,
        seed: Any = None,
        progress: ProgressCallback | None = None,
        q_init: np.ndarray | None = None,
    ) -> SimResult: ...


@dataclass(frozen=True)
class SimulatorInfo:
    """How a simulator registers itself (:func:`register_simulator`).

    Attributes
    ----------
    name : str
        Registry key and CLI command (``"forage"``, ``"maze"``, ``"paths"``).
    description : str
        One line for listings.
    selectors : tuple of str
        Selector kinds it accepts (see :data:`lctgames.sim.selectors.SELECTOR_SYNTAX`):
        ``"rnd"``, ``"fixed"``, ``"ei"``, ``"msl1"``, ``"msl2"``, ``"policy"``, ``"acim"``,
        and the team rewards ``"ei-team"`` and ``"aei"`` (only for a simulator that passes
        ``opponents`` to :meth:`SelectorState.conflict`).
    method_key : callable
        Parses one of its method names into the method's identity (see
        :attr:`ChoiceSpace.key`); raises :class:`LctInputError` for other names.
    default_selector : str
        The selector of ``simulate`` and the CLI when none is given.
    simulate : callable
        The simulator (:class:`Simulate`).
    config : type
        Its config class.
    choice_space : callable
        ``choice_space(config) -> ChoiceSpace``: the methods and states its selectors
        choose among in a world.
    default_weight : float
        The EI cost weight ``w`` of its learners when the selector names none.
    output : str or None
        The summary field that holds the team's task output, one number per trial
        (``"delivered"`` pucks, ``"goals"``, ...), and ``output_better`` whether more is
        better (``"higher"``) or less (``"lower"``, e.g. steps per episode).
    """

    name: str
    description: str
    selectors: tuple[str, ...]
    method_key: Callable[[str], Hashable]
    default_selector: str
    simulate: Callable[..., Any]
    config: type
    choice_space: Callable[[Any], ChoiceSpace]
    default_weight: float = 0.0
    output: str | None = None
    output_better: str = "higher"


_REGISTRY: dict[str, SimulatorInfo] = {}
#: Built-in simulators, imported on first lookup.
_BUILTIN = {
    "forage": "lctgames.sim.foraging",
    "maze": "lctgames.sim.maze",
    "paths": "lctgames.sim.paths",
    "patrol": "lctgames.sim.patrol",
}


def register_simulator(info: SimulatorInfo) -> SimulatorInfo:
    """Add a simulator to the registry (call it at the end of the simulator's module).

    Raises
    ------
    ValueError
        Another simulator already has this name.
    """
    old = _REGISTRY.get(info.name)
    if old is not None and old.simulate is not info.simulate:
        raise ValueError(f"a simulator named {info.name!r} is already registered")
    _REGISTRY[info.name] = info
    return info


def get_simulator(name: str | SimulatorInfo) -> SimulatorInfo:
    """The registered simulator ``name`` (a :class:`SimulatorInfo` is returned as is).

    Raises
    ------
    LctInputError
        No simulator has that name; the message lists them.
    """
    if isinstance(name, SimulatorInfo):
        return name
    if name not in _REGISTRY and name in _BUILTIN:
        importlib.import_module(_BUILTIN[name])
    try:
        return _REGISTRY[name]
    except KeyError:
        raise LctInputError(
            f"unknown simulator {name!r}; known: {', '.join(sorted(simulators()))}"
        ) from None


def simulators() -> dict[str, SimulatorInfo]:
    """All registered simulators by name (the built-ins included)."""
    for name, module in _BUILTIN.items():
        if name not in _REGISTRY:
            importlib.import_module(module)
    return dict(_REGISTRY)


def check_trials(trials: int, name: str = "trials", hi: int = 100_000) -> int:
    """``trials`` as an int in ``1..hi`` (numpy integers accepted, bools and floats not).

    Raises
    ------
    LctInputError
    """
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)):
        raise LctInputError(f"{name} must be an integer, got {trials!r}")
    if not 1 <= trials <= hi:
        raise LctInputError(f"{name} must be in 1..{hi}, got {trials}")
    return int(trials)


def flat_q_init(q_init: ArrayLike | None, n_agents: int, n_methods: int) -> np.ndarray | None:
    """Initial Q tables given per trial, ``(trials, agents, [S,] methods)``, as the
    ``(n_agents, S, methods)`` a selector state takes (``n_agents`` counts all trials).

    Raises
    ------
    LctInputError
        Not numbers, or a size that does not fit.
    """
    if q_init is None:
        return None
    try:
        return np.asarray(q_init, dtype=float).reshape(n_agents, -1, n_methods)
    except (TypeError, ValueError):
        raise LctInputError(
            f"q_init must have shape (trials, agents, [states,] methods) with {n_agents} "
            f"agents in all and {n_methods} methods"
        ) from None
