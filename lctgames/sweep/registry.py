"""Sweep tasks by name: :func:`register_task` and :func:`get_task`.

There is one way to declare a task: decorate ``func(params: dict, seed: int) -> dict`` with
:func:`register_task`, giving its parameters (:class:`~lctgames.sweep.params.Param`), its
per-run check and estimate.  The built-in tasks are declared so in
:mod:`lctgames.experiments` (one module per domain) and :mod:`lctgames.learning.convergence_map`;
:data:`BUILTIN_TASKS` says
which module declares which, so a module is imported only when a sweep uses one of its
tasks.  A config may also name a function as ``"package.module:function"`` (a decorated
one keeps its declaration; any other takes any parameter).

**A config is data, not code.**  By default only registered tasks run: a name, or a
reference to a function of lctgames that :func:`register_task` declared.  Any other
``"module:function"`` reference imports a module the config names and calls a function
of it with the config's parameters: whoever wrote the config can then run any code with
your permissions (``"subprocess:call"`` runs a shell command).  That needs
``allow_code=True`` (``lctgames sweep --allow-code``), for configs you wrote or trust,
such as one naming your own simulator's task.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from lctgames.errors import LctInputError
from lctgames.sweep.params import Param

__all__ = [
    "ALLOW_CODE",
    "Task",
    "BUILTIN_TASKS",
    "register_task",
    "get_task",
    "task_names",
    "task_listing",
    "tasks",
]

#: Built-in task -> (the module that registers it, one line for listings).
BUILTIN_TASKS: dict[str, tuple[str, str]] = {
    "synth-game": (
        "lctgames.experiments.games",
        "synthetic events -> LCT game -> equilibria and ESS",
    ),
    "equilibria-random": (
        "lctgames.experiments.games",
        "random symmetric games -> equilibria and ESS",
    ),
    "forage": ("lctgames.experiments.foraging", "foraging simulator runs"),
    "check": ("lctgames.experiments.population", "population learning verdicts"),
    "maze": ("lctgames.experiments.maze", "corridor-maze runs"),
    "patrol": ("lctgames.experiments.patrol", "grid-patrol runs (Hernández et al. 2012)"),
    "multiforage": ("lctgames.experiments.multiforage", "learning multi-foraging teams"),
    "convergence-map": ("lctgames.learning.convergence_map", "convergence map points"),
}


@dataclass(frozen=True)
class Task:
    """A named sweep task.

    Attributes
    ----------
    name : str
    func : callable
        ``func(params, seed) -> dict``.
    ref : str
        ``"package.module:function"``: where the function lives (recorded in a sweep's
        manifest; how a Dask worker finds it).
    defaults : dict or None
        Default value of every parameter the task accepts; None accepts any parameter.
    description : str
    preload : tuple of str
        Modules the task imports, imported once in the parent before local worker
        processes are forked so that each worker does not import them again.
    params : dict of str to Param, or None
        The task's parameter schema (defaults, types, ranges); None: only
        ``defaults``, whose values are not checked.
    check : callable or None
        ``check(params)`` for one run's full parameters: builds what the task would
        build (configs, selectors) without running, raising
        :class:`~lctgames.errors.LctInputError` for combinations the keys' rules cannot
        see (a selector naming a method the run does not simulate).
    estimate : callable or None
        ``estimate(params)`` -> :class:`lctgames.core.budget.Estimate` of one run.
    per_trial : tuple of str or None
        Result fields that are lists with one value per trial
        (:mod:`lctgames.sweep.summary` pools them over trials); None: not declared.
    aliases : dict of str to str
        Deprecated parameter names, old -> new, kept for one release.  A config may
        still write the old name (it warns once on stderr, naming the new one); the run's
        parameters are recorded, keyed and seeded as written, so the records of a sweep
        made with the old name stay valid, and the task receives them under the new name
        (:meth:`full_params`).
    """

    name: str
    func: Callable
    ref: str
    defaults: Mapping | None = None
    description: str = ""
    preload: tuple[str, ...] = ()
    params: Mapping[str, Param] | None = None
    check: Callable[[dict], Any] | None = None
    estimate: Callable[[dict], Any] | None = None
    per_trial: tuple[str, ...] | None = None
    aliases: Mapping[str, str] = field(default_factory=dict)

    def canonical(self, name: str) -> str:
        """The parameter's current name (``name`` itself unless it is a deprecated alias)."""
        return self.aliases.get(name, name)

    def full_params(self, given: Mapping, base: Mapping | None = None) -> dict:
        """The task's defaults (or ``base``) updated with ``given``, aliases renamed."""
        out = dict(self.defaults or {}) if base is None else dict(base)
        out.update({self.canonical(k): v for k, v in given.items()})
        return out


_REGISTRY: dict[str, Task] = {}


def register_task(
    name: str,
    *,
    params: Mapping[str, Param] | None = None,
    defaults: Mapping | None = None,
    description: str | None = None,
    preload: Iterable[str] = (),
    check: Callable[[dict], Any] | None = None,
    estimate: Callable[[dict], Any] | None = None,
    per_trial: Iterable[str] | None = None,
    aliases: Mapping[str, str] | None = None,
):
    """Decorator registering ``func(params: dict, seed: int) -> dict`` as sweep task ``name``.

    Parameters
    ----------
    name : str
        The name a config's ``task`` key uses.
    params : mapping of str to Param, optional
        The task's parameters: default and rule of each (:class:`Param`).  The task
        receives the defaults updated with the run's parameters; a config naming any
        other parameter, or a value a rule refuses, is rejected when it loads.  Without
        it (and without ``defaults``), any parameter is passed through unchecked.
    defaults : mapping, optional
        Defaults only, without rules: the parameters the task takes, unchecked
        (``params`` wins).
    description : str, optional
        One line for listings; default: a built-in task's line in :data:`BUILTIN_TASKS`
        (so a listing reads the same before and after the task's module is imported),
        else the first line of the function's docstring.
    preload : iterable of str, optional
        Modules the task imports lazily; a local sweep imports them before starting its
        worker processes (which then share them instead of importing them each).
    check : callable, optional
        ``check(params)``: validate one run's full parameters without running it
        (:attr:`Task.check`).
    estimate : callable, optional
        ``estimate(params)``: memory and time of one run (:attr:`Task.estimate`), so a
        sweep too large for the limits of :mod:`lctgames.core.budget` stops before it starts.
    per_trial : iterable of str, optional
        Result fields with one value per trial (:attr:`Task.per_trial`).
    aliases : mapping of str to str, optional
        Deprecated parameter names, old -> new (:attr:`Task.aliases`).

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.

    Examples
    --------
    >>> from lctgames.core.validation import POSITIVE
    >>> @register_task("square-demo", params={"x": Param(1.0, POSITIVE)})
    ... def square(params, seed):
    ...     return {"y": params["x"] ** 2}
    >>> get_task("square-demo").defaults
    {'x': 1.0}
    """

    def decorate(func: Callable) -> Callable:
        if not callable(func):
            raise TypeError(f"a sweep task must be callable, got {type(func).__name__}")
        doc = (func.__doc__ or "").strip().splitlines()
        line = description
        if line is None:
            line = BUILTIN_TASKS[name][1] if name in BUILTIN_TASKS else (doc[0] if doc else "")
        known = None if defaults is None else dict(defaults)
        if params is not None:
            for key, par in params.items():
                if not isinstance(par, Param):
                    raise TypeError(f"sweep task {name!r}: parameter {key!r} must be a Param")
            known = {k: par.default for k, par in params.items()}
        for old_name, new_name in (aliases or {}).items():
            if known is None or new_name not in known or old_name in known:
                raise TypeError(f"sweep task {name!r}: alias {old_name!r} of no parameter")
        _REGISTRY[name] = Task(
            name=name,
            func=func,
            ref=f"{func.__module__}:{func.__qualname__}",
            defaults=known,
            description=line,
            preload=tuple(preload),
            params=None if params is None else dict(params),
            check=check,
            estimate=estimate,
            per_trial=None if per_trial is None else tuple(per_trial),
            aliases=dict(aliases or {}),
        )
        return func

    return decorate


def task_names() -> list[str]:
    """Names of the registered and the built-in tasks, sorted (imports nothing)."""
    return sorted({*_REGISTRY, *BUILTIN_TASKS})


def task_listing() -> list[tuple[str, str, tuple[str, ...] | None]]:
    """``(name, description, parameter names or None)`` of every task, sorted, without
    importing anything: a built-in task not yet imported shows its one line only."""
    out: list[tuple[str, str, tuple[str, ...] | None]] = []
    for name in task_names():
        task = _REGISTRY.get(name)
        if task is None:
            out.append((name, BUILTIN_TASKS[name][1], None))
        else:
            out.append((name, task.description, tuple(task.defaults or ()) or None))
    return out


def tasks() -> list[Task]:
    """Every registered and built-in task, sorted by name (imports the built-in modules)."""
    return [get_task(name) for name in task_names()]


#: How a message says how to let a config run code of its own.
ALLOW_CODE = "--allow-code (allow_code=True)"


def _trusted(module_name: str) -> bool:
    """A module of lctgames itself (importing it runs no code a config brought)."""
    return module_name == "lctgames" or module_name.startswith("lctgames.")


def _resolve_ref(ref: str, where: str, allow_code: bool) -> Task:
    module_name, sep, attr = ref.partition(":")
    if not sep or not module_name or not attr:
        raise LctInputError(
            f"{where}: a task reference must look like 'package.module:function', got {ref!r}"
        )
    if not (allow_code or _trusted(module_name)):
        raise LctInputError(
            f"{where}: task {ref!r} is code named by the config (module {module_name!r}), not "
            f"a registered task; running it runs that code with your permissions: pass "
            f"{ALLOW_CODE} only for a config you trust"
        )
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise LctInputError(f"{where}: task {ref!r} is not available: {exc}") from None
    obj: Any = module
    for part in attr.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            raise LctInputError(
                f"{where}: task {ref!r} is not available: module {module_name!r} has no "
                f"attribute {attr!r} (not in this version of it?)"
            )
    if not callable(obj):
        raise LctInputError(f"{where}: task {ref!r} is not a function")
    for task in _REGISTRY.values():
        if task.func is obj:  # a decorated function keeps its declaration
            return replace(task, name=ref)
    if not allow_code:
        raise LctInputError(
            f"{where}: task {ref!r} is a function that is not a registered task; running "
            f"it runs code named by the config: pass {ALLOW_CODE} only for a config you trust"
        )
    doc = (obj.__doc__ or "").strip().splitlines()
    return Task(name=ref, func=obj, ref=ref, description=doc[0] if doc else "")


def get_task(name: str, where: str = "<config>", *, allow_code: bool = False) -> Task:
    """The task called ``name`` (a registered or built-in name, or
    ``"package.module:function"``), importing the module that declares it if need be.

    Parameters
    ----------
    name : str
    where : str
        Where the name came from, for messages (the config file and key).
    allow_code : bool
        Let a ``"module:function"`` reference name any module and function (module
        notes); without it only registered tasks and lctgames' own modules resolve.

    Raises
    ------
    LctInputError
        For an unknown name, a module or function that is not available, or code of
        the config's own without ``allow_code``; the message starts with ``where``.
    """
    if not isinstance(name, str) or not name:
        raise LctInputError(f"{where}: the task must be a non-empty string, got {name!r}")
    if name not in _REGISTRY and name in BUILTIN_TASKS:
        importlib.import_module(BUILTIN_TASKS[name][0])  # registers it
    task = _REGISTRY.get(name)
    if task is not None:
        return task
    if ":" in name:
        return _resolve_ref(name, where, allow_code)
    raise LctInputError(
        f"{where}: unknown task {name!r}; known tasks: {', '.join(task_names())} "
        "(or give 'package.module:function')"
    )
