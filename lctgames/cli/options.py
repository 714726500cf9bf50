"""Options that several commands share, spelled one way (the rules: docs/cli.md).

- :func:`add_execution_options`: ``--workers`` and ``--scheduler`` of the commands that run
  many simulations (local processes or a Dask cluster);
- :func:`add_ei_learner_options`: ``--beta``, ``--rho``, ``--gamma`` and ``--weight`` of the
  EI learner (thesis Algorithm 1): the same names, types and words in every command;
- :func:`weight_help`: the cost weight ``--weight`` and its unit;
- :func:`deprecated`: an old spelling of a renamed option, kept for one release: it still
  works (the same type and destination as the new one), is hidden from ``--help`` and
  says once on stderr what to write instead (:func:`lctgames.cli.note`, printed after the
  command succeeded, so that a refusal stays one line);
- :class:`NotedStore`: an option whose meaning changed, which says so when it is used.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from lctgames.cli import note, types
from lctgames.errors import LctInputError

__all__ = [
    "add_agents_option",
    "add_execution_options",
    "DeprecatedAlias",
    "NotedStore",
    "add_ei_learner_options",
    "check_weight",
    "selector_option",
    "deprecated",
    "spelled",
    "weight_help",
    "LOG_WEIGHT_HELP",
]


def weight_help(time: str, cost: str, default: str = "1") -> str:
    """The help of ``--weight``: the cost weight w of EI = (Ia + w*C)/(Ia + Ip) and its
    unit, ``time`` of active time per ``cost`` (w*C is added to the active time Ia)."""
    return (
        f"cost weight w >= 0 in EI = (Ia + w*C)/(Ia + Ip), in {time} of active time per "
        f"{cost} (default {default})"
    )


#: ``--weight`` of the commands that build a game from an event log.
LOG_WEIGHT_HELP = weight_help(
    "the log's time units",
    "unit of its cost: with w = 1 one unit of cost (a joule, a metre) counts as one unit of "
    "time (a second)",
)


class DeprecatedAlias(argparse.Action):
    """The old spelling of an option: parsed by the new option's own action (same type,
    same destination), hidden from ``--help``, and noted once on stderr."""

    def __init__(self, option_strings, dest, *, target: argparse.Action, message: str, **kw):
        super().__init__(option_strings, dest, **kw)
        self.target = target
        self.message = message

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        note(self.message)
        if isinstance(self.target, NotedStore):  # the old spelling meant the new meaning
            setattr(namespace, self.dest, values)
        else:
            self.target(parser, namespace, values, self.target.option_strings[0])
        spellings = getattr(namespace, SPELLED, None) or {}
        setattr(namespace, SPELLED, {**spellings, self.dest: option_string})


#: Attribute of the parsed arguments: the deprecated spelling used, by destination.
SPELLED = "_spelled"


def spelled(args: argparse.Namespace, dest: str, new: str) -> str:
    """How the user spelled the option of ``dest``: ``new``, or the deprecated spelling
    they typed (so that a message names what they wrote)."""
    return (getattr(args, SPELLED, None) or {}).get(dest, new)


def deprecated(
    container: Any, old: str, target: argparse.Action, message: str | None = None
) -> argparse.Action:
    """Keep ``old`` as a deprecated spelling of the option ``target`` for one release.

    Parameters
    ----------
    container : ArgumentParser or argument group
        Where ``target`` was added.
    old : str
        The old spelling, e.g. ``"--robots"``.
    target : argparse.Action
        The new option (what ``add_argument`` returned).
    message : str, optional
        The note (default: "OLD is deprecated and goes in the next release: write NEW").
    """
    new = target.option_strings[0]
    return container.add_argument(
        old,
        action=DeprecatedAlias,
        dest=target.dest,
        nargs=target.nargs,
        const=target.const,
        type=target.type,
        choices=target.choices,
        metavar=target.metavar,
        default=argparse.SUPPRESS,
        help=argparse.SUPPRESS,
        target=target,
        message=message or f"{old} is deprecated and goes in the next release: write {new}",
    )


class NotedStore(argparse.Action):
    """``store``, and a note on stderr when the option is used (its meaning changed)."""

    def __init__(self, option_strings, dest, *, message: str, **kw):
        super().__init__(option_strings, dest, **kw)
        self.message = message

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        note(self.message)
        setattr(namespace, self.dest, values)


def add_ei_learner_options(
    container: Any,
    *,
    defaults: tuple[float | None, float | None, float | None] = (0.2, 0.8, 1.0),
    shown: dict[str, str] | None = None,
    who: str | dict[str, str] = "EI learner",
    weight: str | None = None,
    weight_default: float | None = None,
    gamma_action: dict[str, Any] | None = None,
) -> dict[str, argparse.Action]:
    """Add the EI learner's parameters ``--beta``, ``--rho`` and ``--gamma`` (and, with a
    ``weight`` help text, ``--weight``), with the library's rules.

    Parameters
    ----------
    container : ArgumentParser or argument group
    defaults : (beta, rho, gamma)
        Their defaults (None: the learner's own, shown from ``shown``).
    shown : dict, optional
        The default to print per name when it is not the value (``{"rho": "0.1"}``).
    who : str or dict
        Whose parameters they are, for the help (``"EI learner"``; per name: ``{"beta":
        "q, fp", ...}``).
    weight : str, optional
        The help of ``--weight`` (:func:`weight_help`); None: no ``--weight`` here.
    weight_default : float, optional
    gamma_action : dict, optional
        Extra ``add_argument`` keywords of ``--gamma`` (a :class:`NotedStore`).

    Returns
    -------
    dict
        The actions by name (``"beta"``, ``"rho"``, ``"gamma"``, ``"weight"``), for
        :func:`deprecated` spellings of them.
    """
    shown = dict(shown or {})
    beta, rho, gamma = defaults
    whose = who if isinstance(who, dict) else dict.fromkeys(("beta", "rho", "gamma"), who)

    def dflt(name: str, value: float | None) -> str:
        return shown.get(name, f"{value:g}" if value is not None else "the learner's")

    out = {
        "beta": container.add_argument(
            "--beta", type=types.unit_interval, default=beta, metavar="B",
            help=f"{whose['beta']}: exploration, the probability of a random method at a "
            f"conflict, in [0, 1] (default {dflt('beta', beta)})",
        ),
        "rho": container.add_argument(
            "--rho", type=types.learning_rate, default=rho, metavar="R",
            help=f"{whose['rho']}: learning rate, in (0, 1] (default {dflt('rho', rho)})",
        ),
        "gamma": container.add_argument(
            "--gamma", type=types.unit_interval, default=gamma, metavar="G",
            help=f"{whose['gamma']}: discount, in [0, 1] (default {dflt('gamma', gamma)})",
            **(gamma_action or {}),
        ),
    }  # fmt: skip
    if weight is not None:
        out["weight"] = container.add_argument(
            "--weight", type=types.weight, default=weight_default, metavar="W", help=weight
        )
    return out


def check_weight(weight: float | None, selector: object, text: str) -> None:
    """Refuse ``--weight W`` next to a selector whose name gives another weight
    (``ei:0.3``): the weight is given once (the name would win without a word)."""
    own = getattr(selector, "weight", None)
    if weight is not None and own is not None and float(own) != float(weight):
        raise LctInputError(
            f"--weight {weight:g} and the selector {text!r} (weight {float(own):g}) disagree: "
            "give the cost weight once"
        )


@contextmanager
def selector_option(option: str = "--selector") -> Iterator[None]:
    """Errors of :func:`lctgames.sim.selectors.parse_selector` named by the option they
    came from (``--selector: unknown selector 'x'; ...``; a baseline's by ``--baseline``)."""
    try:
        yield
    except LctInputError as exc:
        msg = str(exc)
        if msg.startswith(option) or msg.startswith("--"):
            raise
        who = "--baseline" if msg.startswith("a baseline") else option
        raise LctInputError(f"{who}: {msg}") from None


def add_agents_option(
    container: Any, *, what: str, low: int, high: int, default: int | None, note: str = ""
) -> argparse.Action:
    """``--agents N`` of a simulator command: one type (whole numbers in ``[low, high]``,
    checked at the option, so every command words a bad value the same way:
    ``--agents: expected an integer in [1, 20], got '0'``) and one help wording.

    ``low``/``high`` are the simulator config's own bounds (``tests/test_cli_spelling.py``
    checks that they agree); ``note`` follows the default in the help (with no default:
    says what it is).
    """
    shown = " ".join(str(x) for x in (default, note) if x not in (None, ""))
    return container.add_argument(
        "--agents",
        type=types.int_range(low, high),
        default=default,
        metavar="N",
        help=f"{what}, {low}..{high} (default {shown})",
    )


def add_execution_options(container: Any, *, in_process: bool = False, runs: str = "") -> None:
    """``--workers N`` and ``--scheduler ADDRESS``: where a command's runs go, one type and
    one wording in every command.

    ``--workers`` defaults to the number of CPUs (the executor's rule), or with
    ``in_process`` to 0 (this process); ``runs`` names what goes to the cluster in the
    help ("the mixes")."""
    workers_help = (
        "local worker processes (default 0: in this process)"
        if in_process
        else "local worker processes (default: the number of CPUs; 0 = in this process)"
    )
    container.add_argument(
        "--workers", "-j", type=types.non_negative_int, default=0 if in_process else None,
        metavar="N", help=workers_help,
    )  # fmt: skip
    what = f"{runs} " if runs else ""
    container.add_argument(
        "--scheduler", type=types.scheduler_address, metavar="ADDRESS",
        help=f"run {what}on the Dask distributed cluster at ADDRESS, [tcp://|tls://]HOST:PORT "
        "(e.g. tcp://host:8786); needs the 'dask' extra",
    )  # fmt: skip
