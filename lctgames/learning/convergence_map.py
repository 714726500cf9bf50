"""Convergence maps: where a population of learners lands across a grid of parameters.

For every point of a grid over learner parameters (ρ, β, τ, ...) and run parameters
(agents, conflict fraction, reward noise, rounds), a convergence map runs the randomly
matched population of :func:`lctgames.learning.convergence.check` and the learner's predicted
rest point (:func:`lctgames.learning.restpoints.predict`), and records where the population
landed, the prediction with its 95% interval, the distances to the Nash equilibria and
the verdict.  The points run as a sweep (:mod:`lctgames.sweep`, task
``convergence-map``), so they run on local processes or a Dask cluster, one JSON Lines
record per point, and a rerun with the same output file continues where it stopped.

The map makes the learning artefacts of docs/pipeline.md §5 visible at a glance: constant-step
ε-greedy Q-learning on Hawk–Dove lands far below the mixed ESS for large ρ and
approaches it only as ρ → 0 (its stale estimates of the method it rarely exploits),
while its predicted rest point (the fixed point of the frozen-mix response) follows the
population at every ρ; stochastic fictitious play lands on the logit QRE of its
temperature, not on the equilibrium.

Axes are written ``PARAM=a:b[:n][:log]`` (``n`` points from ``a`` to ``b``, evenly or
log-spaced; 5 by default) or ``PARAM=v1,v2,...`` (:func:`parse_axis`).

Examples
--------
>>> parse_axis("rho=0.01:1:3:log").values
(0.01, 0.1, 1.0)
>>> parse_axis("agents=100,1000").values
(100.0, 1000.0)
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, cast

import numpy as np

from lctgames.core.validation import (
    COUNT,
    NON_NEGATIVE,
    SHARE,
    Rule,
    check_nonnegative,
    check_unit,
)
from lctgames.errors import LctInputError
from lctgames.learning.learners import LEARNERS, PARAMETER_RULES, make_learner
from lctgames.sweep import Param, list_of, one_of, register_task

if TYPE_CHECKING:  # imported lazily (only a map run needs them)
    from lctgames.equilibria.nash import EquilibriumSet
    from lctgames.games.matrix import MatrixGame
    from lctgames.sweep import SweepResult

__all__ = [
    "MAP_TASK",
    "RUN_PARAMETERS",
    "ALIASES",
    "Axis",
    "parse_axis",
    "vary_parameters",
    "validate_axes",
    "auto_rounds",
    "map_task",
    "MapPoint",
    "ConvergenceMap",
    "run_map",
    "default_method",
    "plot_landing",
    "plot_tv_heatmaps",
    "map_figure",
    "save_map_plot",
]

#: Name of the sweep task that runs one point of a map.
MAP_TASK = "convergence-map"

#: Run parameters a map can vary (besides the learner's own): name -> requirement.
RUN_PARAMETERS = {
    "agents": "an integer >= 2",
    "rounds": "an integer >= 1",
    "conflict_fraction": "in (0, 1]",
    "noise": "a number >= 0 (s.d. of Gaussian reward noise)",
}

#: Other spellings of parameter names.
ALIASES = {
    "epsilon": "beta",
    "eps": "beta",
    "tau": "temperature",
    "conflict-fraction": "conflict_fraction",
}

_INTEGER = ("agents", "rounds")
_DEFAULT_POINTS = 5
_MAX_POINTS = 10_000
_LEARNER_FIELDS = tuple(sorted({f.name for cls in LEARNERS.values() for f in fields(cls)}))


# ---------------------------------------------------------------------------
# Axes


@dataclass(frozen=True)
class Axis:
    """One varied parameter of a map.

    Attributes
    ----------
    name : str
        Canonical parameter name (aliases resolved).
    values : tuple of float
        The grid values, in the order given (integers for ``agents`` and ``rounds``
        once validated).
    log : bool
        Log-spaced (the plots use a log axis).
    spec : str
        The text it was parsed from.
    """

    name: str
    values: tuple
    log: bool = False
    spec: str = ""

    def to_dict(self) -> dict:
        return {"name": self.name, "values": list(self.values), "log": self.log, "spec": self.spec}


def _usage(text: str, why: str) -> LctInputError:
    return LctInputError(
        f"--vary {text}: {why}; expected PARAM=a:b[:n][:log] (n points from a to b, evenly "
        "or log-spaced) or PARAM=v1,v2,..."
    )


def _number(text: str, s: str, what: str) -> float:
    try:
        x = float(s)
    except ValueError:
        raise _usage(text, f"{what} {s!r} is not a number") from None
    if not math.isfinite(x):
        raise _usage(text, f"{what} {s!r} is not a finite number")
    return x


def _round(x: float) -> float:
    """Four significant digits: grid values that read well and hash the same on rerun."""
    return float(f"{x:.4g}")


def parse_axis(text: str) -> Axis:
    """Parse ``PARAM=a:b[:n][:log]`` or ``PARAM=v1,v2,...`` into an :class:`Axis`.

    A range gives ``n`` (default 5) values from ``a`` to ``b`` (``a < b``), evenly spaced
    or, with ``log``, geometrically (``a > 0``); they are rounded to four significant
    digits (to integers for ``agents`` and ``rounds``).  A list gives its values as
    written.  The parameter name is not checked here (:func:`validate_axes` does,
    against the learner).

    Raises
    ------
    LctInputError
        One line naming the text and what is wrong.

    Examples
    --------
    >>> parse_axis("beta=0:0.2:3").values
    (0.0, 0.1, 0.2)
    >>> parse_axis("rho=0.005:0.8:log").values
    (0.005, 0.01778, 0.06325, 0.2249, 0.8)
    """
    name, sep, spec = str(text).partition("=")
    name = name.strip().lower()
    name = ALIASES.get(name, name)
    if not sep or not name or not spec.strip():
        raise _usage(text, "missing PARAM= or its values")
    spec = spec.strip()
    if ":" not in spec:
        values = tuple(_number(text, s.strip(), "value") for s in spec.split(","))
        if len(set(values)) < len(values):
            raise _usage(text, "a value is repeated")
        return Axis(name, values, False, str(text))
    parts = [s.strip() for s in spec.split(":")]
    log = parts[-1].lower() == "log"
    if log:
        parts = parts[:-1]
    if len(parts) not in (2, 3):
        raise _usage(text, "a range has two ends and an optional number of points")
    a = _number(text, parts[0], "start")
    b = _number(text, parts[1], "end")
    n = _DEFAULT_POINTS
    if len(parts) == 3:
        try:
            n = int(parts[2])
        except ValueError:
            raise _usage(text, f"the number of points {parts[2]!r} is not an integer") from None
        if not 2 <= n <= _MAX_POINTS:
            raise _usage(text, f"the number of points must be 2..{_MAX_POINTS}, got {n}")
    if not a < b:
        raise _usage(text, f"the start must be smaller than the end, got {a:g}:{b:g}")
    if log and not a > 0:
        raise _usage(text, f"a log-spaced range needs a start > 0, got {a:g}")
    grid = np.geomspace(a, b, n) if log else np.linspace(a, b, n)
    if name in _INTEGER:  # agents, rounds: the nearest integers
        values = tuple(float(round(v)) for v in grid)
        if len(set(values)) < n:
            raise _usage(text, f"{n} points repeat as integers: use fewer")
    else:
        values = tuple(_round(float(v)) for v in grid)
        if len(set(values)) < n:
            raise _usage(text, f"{n} points are too many for four significant digits")
    return Axis(name, values, log, str(text))


def vary_parameters(learner: str, **learner_params) -> tuple[str, ...]:
    """The parameters a map of ``learner`` (with its fixed parameters, e.g.
    ``choice="boltzmann"``) can vary: the learner's numeric parameters (those it uses:
    Q-learning's ``temperature`` only with Boltzmann choice, its ``beta`` only with
    ε-greedy choice) and :data:`RUN_PARAMETERS`."""
    params = make_learner(learner, **learner_params).params
    own = tuple(k for k, v in params.items() if not isinstance(v, str))
    return own + tuple(RUN_PARAMETERS)


def _check_run_value(name: str, value: float):
    if name in _INTEGER:
        low = 2 if name == "agents" else 1
        if value != int(value) or value < low:
            raise LctInputError(f"{name} must be {RUN_PARAMETERS[name]}, got {value:g}")
        return int(value)
    if name == "conflict_fraction":
        return check_unit("conflict_fraction", value, open_low=True)
    return check_nonnegative("noise", value)


def validate_axes(axes, learner: str, learner_params: dict | None = None, fixed=()) -> tuple:
    """Check every axis against the learner: a known parameter, not repeated, not also
    fixed, every value in range.  Returns the axes with run-parameter values as
    integers where needed.

    Parameters
    ----------
    axes : iterable of Axis
    learner : str
        A learner name of :data:`lctgames.learning.learners.LEARNERS`.
    learner_params : dict, optional
        The learner's fixed parameters (they decide which parameters it uses).
    fixed : iterable of str
        Names set explicitly elsewhere (e.g. by ``--rho``): varying them too is an error.

    Raises
    ------
    LctInputError
        One line naming the axis; an unknown parameter lists the valid ones.
    """
    learner_params = {k: v for k, v in (learner_params or {}).items() if v is not None}
    valid = vary_parameters(learner, **learner_params)
    fixed = set(fixed) | set(learner_params)
    seen = set()
    out = []
    for ax in axes:
        if ax.name not in valid:
            raise LctInputError(
                f"--vary {ax.spec}: {ax.name!r} is not a parameter of learner {learner!r}"
                f"{_choice_note(learner, learner_params)}; valid: {', '.join(valid)}"
            )
        if ax.name in seen:
            raise LctInputError(f"--vary {ax.spec}: {ax.name} is varied twice")
        if ax.name in fixed:
            raise LctInputError(
                f"--vary {ax.spec}: {ax.name} also has a fixed value "
                f"(--{ax.name.replace('_', '-')}); give one of them"
            )
        seen.add(ax.name)
        values = []
        for v in ax.values:
            try:
                if ax.name in RUN_PARAMETERS:
                    values.append(_check_run_value(ax.name, v))
                else:
                    make_learner(learner, **learner_params, **{ax.name: v})
                    values.append(v)
            except LctInputError as exc:
                raise LctInputError(f"--vary {ax.spec}: {exc}") from None
        out.append(Axis(ax.name, tuple(values), ax.log, ax.spec))
    return tuple(out)


def _choice_note(learner: str, params: dict) -> str:
    if learner == "q":
        return f" with choice {params.get('choice', 'epsilon')}"
    return ""


# ---------------------------------------------------------------------------
# The sweep task: one point of a map


def auto_rounds(learner, methods: int, conflict_fraction: float = 1.0) -> int:
    """Rounds a point runs with ``rounds="auto"``: ``max(2000, 5 run)``, ``run`` the
    rounds a constant-step learner needs for its rarely exploited estimates to refresh
    (:func:`lctgames.learning.restpoints.settling_rounds`, divided by the conflict fraction), so
    that the verdict's last-fifth window spans a settling run."""
    from lctgames.learning.restpoints import settling_rounds

    run = settling_rounds(learner, methods)[1]
    return int(max(2000, 5 * math.ceil(run / conflict_fraction)))


def _task_game(spec):
    from lctgames.games.matrix import MatrixGame, game_from_dict, load_game

    game = load_game(spec) if isinstance(spec, str) else game_from_dict(spec, "parameter 'game'")
    if not game.is_symmetric:
        raise LctInputError("parameter 'game': population matching needs a symmetric game")
    return MatrixGame.symmetric(game.A, game.methods, game.name)


def map_task(params: dict, seed: int) -> dict:
    """One point of a convergence map: the population's landing point, the predicted rest
    point and the verdict (:func:`lctgames.learning.convergence.check`).

    Parameters: ``game`` (a game as a dict ``{"methods", "A", "name"}`` or a JSON game
    file), ``learner`` and its parameters (``rho``, ``gamma``, ``beta``, ``choice``,
    ``temperature``, ``s0``, ``shift``, ``phi``, ``w0``; null: the learner's default),
    ``agents``, ``rounds`` (an integer or ``"auto"``: :func:`auto_rounds`),
    ``replicates``, ``conflict_fraction``, ``noise`` (reward noise s.d.),
    ``init_mix`` (null: the learner's random start), ``tol`` (null: the verdict's
    default).  The population and the prediction use the run's seed.
    """
    from lctgames.learning.convergence import check
    from lctgames.learning.matching import MatrixRewards
    from lctgames.learning.restpoints import predict

    game, learner, rounds = _map_setup(params)
    frac = float(params["conflict_fraction"])
    rewards = MatrixRewards(game.A, noise_sd=float(params["noise"]))
    init = params["init_mix"]
    pred = predict(game, learner, rewards=rewards, init_mix=init, seed=seed)
    res, _, eqs = check(
        game, learner, agents=int(params["agents"]), rounds=rounds,
        replicates=int(params["replicates"]), seed=seed, tol=params["tol"],
        conflict_fraction=frac, rewards=rewards, init_mix=init, prediction=pred,
    )  # fmt: skip
    sym = [d for d in res.distances if d is not None]
    ess = [d for d, e in zip(res.distances, eqs, strict=True) if e.ess and d is not None]
    return {
        "learner_params": learner.params,
        "rounds": rounds,
        "window": res.window,
        "tolerance": res.tolerance,
        "verdict": res.verdict,
        "equilibrium": res.equilibrium,
        "nearest_equilibrium": res.nearest_equilibrium,
        "final_mix": list(res.final_mix),
        "final_mix_ci_low": list(res.final_mix_ci_low),
        "final_mix_ci_high": list(res.final_mix_ci_high),
        "distances": list(res.distances),
        "tv_to_nearest": min(sym) if sym else None,
        "tv_to_ess": min(ess) if ess else None,
        "predicted": res.predicted,
        "tv_to_predicted": res.tv_to_predicted,
        "at_predicted": res.at_predicted,
        "evidence": list(res.evidence),
    }


def _map_setup(params: dict):
    """A point's game, learner and rounds (what the task and its check build)."""
    game = _task_game(params["game"])
    learner = make_learner(params["learner"], **{k: params[k] for k in _LEARNER_FIELDS})
    rounds = params["rounds"]
    if rounds == "auto":
        rounds = auto_rounds(learner, game.shape[0], float(params["conflict_fraction"]))
    return game, learner, int(rounds)


def _map_estimate(params: dict):
    from lctgames.core import budget
    from lctgames.learning.restpoints import prediction_estimate

    game, learner, rounds = _map_setup(params)
    m = game.shape[0]
    run = budget.matching(params["agents"], rounds, params["replicates"], m)
    return budget.total([run, prediction_estimate(learner, m)], "one map point")


class _Described(Protocol):
    """A :class:`~lctgames.sweep.Param` rule function with the words it is listed by."""

    what: str

    def __call__(self, name: str, value: object) -> None: ...


def _game_spec(name: str, value: object) -> None:
    if not isinstance(value, str | dict):
        raise LctInputError(f"{name} must be a JSON game file or a game table, got {value!r:.60}")


def _rounds_spec(name: str, value: object) -> None:
    if value != "auto":
        COUNT.check(name, value)


# A function takes attributes at run time; the casts only let mypy see the protocol.
cast(_Described, _game_spec).what = "a JSON game file or a game table"
cast(_Described, _rounds_spec).what = "an integer >= 1 or 'auto'"
_CHOICE = one_of("epsilon", "boltzmann")
_CONVERGENCE_MAP_PARAMS = {
    "game": Param(None, _game_spec),
    "learner": Param("q", one_of(*LEARNERS)),
    **{
        k: Param(None, _CHOICE if k == "choice" else PARAMETER_RULES[k], nullable=True)
        for k in _LEARNER_FIELDS
    },
    "agents": Param(1000, Rule(integer=True, low=2)),
    "rounds": Param("auto", _rounds_spec),
    "replicates": Param(4, COUNT),
    "conflict_fraction": Param(1.0, SHARE),
    "noise": Param(0.0, NON_NEGATIVE),
    "init_mix": Param(None, list_of(NON_NEGATIVE), nullable=True),
    "tol": Param(None, Rule(low=0.0, high=1.0, low_open=True, high_open=True), nullable=True),
}
register_task(
    "convergence-map",
    params=_CONVERGENCE_MAP_PARAMS,
    check=_map_setup,
    estimate=_map_estimate,
    preload=("lctgames.learning.convergence", "lctgames.learning.restpoints"),
)(map_task)


# ---------------------------------------------------------------------------
# Running a map


@dataclass(frozen=True)
class MapPoint:
    """One point of a map: the varied values, the run's seed and its record's result
    (see :func:`map_task`)."""

    values: dict
    seed: int
    result: dict

    @property
    def landing(self) -> np.ndarray:
        return np.asarray(self.result["final_mix"], dtype=float)

    @property
    def landing_ci(self) -> tuple[np.ndarray, np.ndarray]:
        r = self.result
        return np.asarray(r["final_mix_ci_low"], float), np.asarray(r["final_mix_ci_high"], float)

    @property
    def predicted(self) -> np.ndarray | None:
        p = self.result.get("predicted") or {}
        return None if p.get("mix") is None else np.asarray(p["mix"], dtype=float)

    @property
    def predicted_ci(self) -> tuple[np.ndarray, np.ndarray] | None:
        p = self.result.get("predicted") or {}
        if p.get("ci") is None:
            return None
        ci = np.asarray(p["ci"], dtype=float)
        return ci[:, 0], ci[:, 1]

    def to_dict(self) -> dict:
        return {"values": dict(self.values), "seed": self.seed, **self.result}


@dataclass(frozen=True)
class ConvergenceMap:
    """A finished convergence map.

    Attributes
    ----------
    game : MatrixGame
    learner : str
    axes : tuple of Axis
    fixed : dict
        The parameters shared by every point (the task's, game excluded).
    equilibria : EquilibriumSet
        Of ``game``.
    points : tuple of MapPoint
        In grid order (last axis fastest).
    seed : int
        Base seed (each point's seed derives from it and the point's parameters).
    out : Path or None
        The JSON Lines records (None: a temporary file, removed).
    sweep : SweepResult
        What this session ran (``skipped``: points already recorded).
    """

    game: MatrixGame
    learner: str
    axes: tuple[Axis, ...]
    fixed: dict
    equilibria: EquilibriumSet
    points: tuple[MapPoint, ...]
    seed: int
    out: Path | None
    sweep: SweepResult | None = None

    @property
    def methods(self) -> tuple:
        return tuple(self.game.methods)

    def symmetric(self):
        """``[(index, Equilibrium)]`` of the symmetric equilibria (indices as
        ``lctgames equilibria`` numbers them)."""
        return [(i, e) for i, e in enumerate(self.equilibria) if e.symmetric]

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {
            "game": {"name": self.game.name, "methods": list(self.methods), "A": self.game.A},
            "learner": self.learner,
            "vary": [a.to_dict() for a in self.axes],
            "fixed": dict(self.fixed),
            "seed": self.seed,
            "equilibria": self.equilibria.to_dict()["equilibria"],
            "points": [p.to_dict() for p in self.points],
            "out": None if self.out is None else str(self.out),
            "ran": None if self.sweep is None else self.sweep.ran,
            "skipped": None if self.sweep is None else self.sweep.skipped,
        }

    def table(self, method: str | None = None) -> str:
        """One line per point: parameters, landing point ± 95% interval, prediction ±
        95% interval, the nearest symmetric equilibrium, TV distances and verdict.
        With two methods the shares are those of ``method``
        (default :func:`default_method`); otherwise whole mixes."""
        methods = self.methods
        two = len(methods) == 2
        j = methods.index(method or default_method(self))
        sym = dict(self.symmetric())
        names = [a.name for a in self.axes]
        rows = []
        for p in self.points:
            r = p.result
            lo, hi = p.landing_ci
            pred = "none"
            if p.predicted is not None:
                pci = p.predicted_ci  # None: a prediction without an interval
                half = np.zeros_like(p.predicted) if pci is None else (pci[1] - pci[0]) / 2
                pred = _mix_pm(p.predicted, half, j, two)
            k = r["nearest_equilibrium"]
            ne = "-"
            if k is not None:
                e = sym[k]
                ne = f"{_mix_text(e.p, j, two)} ({'ESS' if e.ess else (e.stability or 'NE')})"
            rows.append(
                [f"{p.values[n]:.4g}" for n in names]
                + [
                    str(r["rounds"]),
                    _mix_pm(p.landing, (hi - lo) / 2, j, two),
                    pred,
                    ne,
                    "-" if r["tv_to_nearest"] is None else f"{r['tv_to_nearest']:.3f}",
                    "-" if r["tv_to_predicted"] is None else f"{r['tv_to_predicted']:.3f}",
                    r["verdict"],
                ]
            )
        head = [
            *names,
            "rounds",
            "landing",
            "predicted",
            "nearest NE",
            "TV→NE",
            "TV→pred",
            "verdict",
        ]
        width = [max(len(c) for c in col) for col in zip(head, *rows, strict=True)]
        left = {len(names) + 1, len(names) + 2, len(names) + 3, len(head) - 1}  # text columns

        def fmt(cells):
            return "  ".join(
                f"{c:<{w}}" if i in left else f"{c:>{w}}"
                for i, (c, w) in enumerate(zip(cells, width, strict=True))
            ).rstrip()

        unit = f"share of {methods[j]}" if two else "mix (" + "/".join(methods) + ")"
        lines = [
            f"{unit}; landing: mean mix of the last window over replicates ± 95% t-interval; "
            "predicted ± 95% interval",
            fmt(head),
            *(fmt(r) for r in rows),
        ]
        return "\n".join(lines)


def _mix_text(x, j, two) -> str:
    return f"{x[j]:.3f}" if two else "/".join(f"{v:.2f}" for v in x)


def _mix_pm(x, hw, j, two) -> str:
    h = float(hw[j]) if two else float(np.max(hw))
    return _mix_text(x, j, two) + (f" ± {h:.3f}" if h > 0 else "")


def default_method(cmap: ConvergenceMap) -> str:
    """The method a one-parameter plot shows: the first method in the support of the
    first ESS, or the first method when there is no ESS."""
    for e in cmap.equilibria:
        if e.ess:
            return cmap.methods[int(np.flatnonzero(e.p > 1e-9)[0])]
    return cmap.methods[0]


def run_map(
    game,
    learner: str,
    axes,
    *,
    learner_params: dict | None = None,
    agents: int = 1000,
    rounds: int | str = "auto",
    replicates: int = 4,
    conflict_fraction: float = 1.0,
    noise: float = 0.0,
    init_mix=None,
    tol: float | None = None,
    seed: int = 0,
    out=None,
    workers: int | None = None,
    scheduler=None,
    progress=None,
    log=None,
) -> ConvergenceMap:
    """Run a convergence map over the grid of ``axes`` (their cartesian product).

    Each point is one run of the sweep task ``convergence-map`` (:func:`map_task`):
    ``replicates`` populations of ``agents`` learners under random anonymous matching
    and the learner's predicted rest point, with the parameters of the point.

    Parameters
    ----------
    game : MatrixGame
        A symmetric game.
    learner : str
        ``q``, ``erev-roth``, ``fp`` or ``sfp``.
    axes : iterable of Axis or str
        The varied parameters (:func:`parse_axis` texts are parsed); validated with
        :func:`validate_axes`.
    learner_params : dict, optional
        Fixed learner parameters (the learner's defaults otherwise).
    agents, rounds, replicates, conflict_fraction, noise, init_mix, tol
        As :func:`lctgames.learning.convergence.check` (``rounds="auto"``: :func:`auto_rounds`
        at each point; ``noise``: s.d. of Gaussian reward noise) — the values of the
        points where they are not varied.
    seed : int
        Base seed (>= 0); each point's seed derives from it and the point's
        parameters (:func:`lctgames.sweep.run_seed`): same seed, same records.
    out : path, optional
        JSON Lines records, one per point; rerunning with the same file runs only the
        points it lacks.  Default: a temporary file, removed afterwards.
    workers, scheduler, progress, log
        As :func:`lctgames.sweep.run_sweep` (``progress(done, total)`` in points).

    Returns
    -------
    ConvergenceMap

    Raises
    ------
    LctInputError
        For a bad axis, parameter or output path.
    RuntimeError
        When points failed (their error is in the message; rerun to retry them).
    """
    from lctgames.equilibria.nash import nash_equilibria
    from lctgames.games.matrix import MatrixGame
    from lctgames.sweep import expand_runs, parse_config, read_records, record_key, run_sweep

    if not isinstance(game, MatrixGame) or not game.is_symmetric:
        raise LctInputError("a convergence map needs a symmetric MatrixGame (B = A.T)")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise LctInputError(f"seed must be an integer >= 0, got {seed!r}")
    learner_params = {k: v for k, v in (learner_params or {}).items() if v is not None}
    parsed = [a if isinstance(a, Axis) else parse_axis(a) for a in axes]
    if not parsed:
        raise LctInputError("a convergence map needs at least one --vary axis")
    axes = validate_axes(parsed, learner, learner_params)
    fixed = {
        "game": {"name": game.name, "methods": list(game.methods), "A": game.A.tolist()},
        "learner": learner,
        **learner_params,
        "agents": int(agents),
        "rounds": rounds if rounds == "auto" else int(rounds),
        "replicates": int(replicates),
        "conflict_fraction": float(conflict_fraction),
        "noise": float(noise),
        "init_mix": None if init_mix is None else [float(v) for v in init_mix],
        "tol": None if tol is None else float(tol),
    }
    for a in axes:
        fixed.pop(a.name, None)
    for name in ("agents", "rounds", "conflict_fraction", "noise"):
        if name in fixed and fixed[name] != "auto":
            _check_run_value(name, fixed[name])
    if replicates < 1:
        raise LctInputError(f"replicates must be at least 1, got {replicates}")
    config = parse_config(
        {
            "task": MAP_TASK,
            "seed": int(seed),
            "replicates": 1,
            "fixed": fixed,
            "grid": {a.name: list(a.values) for a in axes},
        },
        "convergence map",
    )
    tmp = None
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix="lctgames-map-")
        path = Path(tmp.name) / "map.jsonl"
    else:
        path = Path(out)
    try:
        result = run_sweep(
            config, out=path, workers=workers, scheduler=scheduler, progress=progress, log=log
        )
        if result.failed:
            run, err = result.failed[0]
            at = ", ".join(f"{a.name}={run.params[a.name]}" for a in axes)
            raise RuntimeError(
                f"{len(result.failed)} of {result.total} map points failed (first: {at}: "
                f"{err}); rerun to retry them"
            )
        runs = expand_runs(config)
        by_key = {record_key(r): r for r in read_records(path)}
    finally:
        if tmp is not None:
            tmp.cleanup()
    points = tuple(
        MapPoint({a.name: r.params[a.name] for a in axes}, r.seed, by_key[r.key]["result"])
        for r in runs
    )
    shown = {k: v for k, v in fixed.items() if k != "game"}
    return ConvergenceMap(
        game, learner, axes, shown, nash_equilibria(game), points, int(seed),
        None if out is None else path, result,
    )  # fmt: skip


# ---------------------------------------------------------------------------
# Plots

_VERDICT_STYLE = {  # marker, face (None: the series colour), label
    "converged": ("o", None, "converged"),
    "converged-elsewhere": ("o", "white", "converged elsewhere"),
    "not-converged": ("X", None, "not converged"),
}


def _axis_label(axis: Axis) -> str:
    symbols = {
        "rho": "learning rate ρ",
        "beta": "exploration β",
        "gamma": "discount γ",
        "temperature": "temperature τ",
        "agents": "agents",
        "rounds": "rounds",
        "conflict_fraction": "conflict fraction",
        "noise": "reward noise s.d.",
    }
    return symbols.get(axis.name, axis.name) + (" (log scale)" if axis.log else "")


def _prediction_label(cmap: ConvergenceMap) -> str:
    methods = {(p.result.get("predicted") or {}).get("method") for p in cmap.points}
    kind = {
        "frozen-mix-fixed-point": "fixed point of the frozen-mix response;\n"
        "band: its 95% CI (Monte Carlo)",
        "logit-qre": "logit QRE at the learner's τ (exact)",
        "perturbed-best-response": "perturbed best-response equilibrium (exact)",
        "replicator-rest-point": "replicator rest point (exact)",
    }
    text = " / ".join(kind.get(m, str(m)) for m in sorted(m for m in methods if m is not None))
    return f"predicted rest point: {text}" if text else "predicted rest point"


def plot_landing(ax, cmap: ConvergenceMap, method: str | None = None, *, legend: bool = True):
    """One varied parameter: the landing share of ``method`` (mean over replicates with
    its 95% t-interval) against the parameter, the predicted rest point with its 95%
    band, the symmetric Nash equilibria as labelled reference lines, and the small-step
    limit of Q-learning where it differs from them.  The legend goes below the axes."""
    if len(cmap.axes) != 1:
        raise LctInputError(f"a landing plot shows one varied parameter, got {len(cmap.axes)}")
    axis = cmap.axes[0]
    method = method or default_method(cmap)
    j = cmap.methods.index(method)
    order = np.argsort([p.values[axis.name] for p in cmap.points])
    pts = [cmap.points[i] for i in order]
    x = np.array([p.values[axis.name] for p in pts], dtype=float)

    pred = np.array([np.nan if p.predicted is None else p.predicted[j] for p in pts])
    plo = np.array([np.nan if p.predicted_ci is None else p.predicted_ci[0][j] for p in pts])
    phi = np.array([np.nan if p.predicted_ci is None else p.predicted_ci[1][j] for p in pts])
    ax.fill_between(x, plo, phi, color="0.55", alpha=0.35, lw=0)
    ax.plot(x, pred, color="0.25", lw=1.0, marker="s", ms=2.5, label=_prediction_label(cmap))

    for k, e in cmap.symmetric():
        kind = "ESS" if e.ess else f"{e.stability or 'NE'}"
        ax.axhline(
            e.p[j], color="#D55E00", ls="--" if e.ess else ":", lw=0.9,
            label=f"Nash equilibrium {k} ({kind}): {e.p[j]:.3f}",
        )  # fmt: skip
    limit = _limit_shares(pts, j, [e.p for _, e in cmap.symmetric()])
    if limit is not None:
        ax.plot(x, limit, color="#009E73", ls="-.", lw=0.9, label="small-step limit (ρ → 0)")

    y = np.array([p.landing[j] for p in pts])
    lo = np.array([p.landing_ci[0][j] for p in pts])
    hi = np.array([p.landing_ci[1][j] for p in pts])
    reps = cmap.fixed.get("replicates", "K")
    color = "#0072B2"
    ax.errorbar(x, y, yerr=[y - lo, hi - y], fmt="none", ecolor=color, elinewidth=0.9, capsize=2)
    verdicts = [p.result["verdict"] for p in pts]
    for v, (marker, face, text) in _VERDICT_STYLE.items():
        sel = [i for i, vi in enumerate(verdicts) if vi == v]
        if sel:
            ax.plot(
                x[sel], y[sel], ls="none", marker=marker, ms=4.5, color=color,
                mfc=face or color, mew=1.0,
                label=f"population landing point, {text};\nbars: 95% t-CI over {reps} replicates",
            )  # fmt: skip
    if axis.log:
        ax.set_xscale("log")
        if len(x) <= 10:  # the grid values as plain numbers, not powers of ten
            ax.set_xticks(x, [f"{v:.3g}" for v in x])
            ax.minorticks_off()
    ax.set_xlabel(_axis_label(axis))
    ax.set_ylabel(f"share of {method}")
    ax.set_ylim(-0.02, 1.02)
    if legend:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=1, fontsize=6.5)
    return ax


def _limit_shares(pts, j, profiles):
    """Share of method ``j`` at Q-learning's small-step limit point nearest to each
    prediction, when some differs from every symmetric equilibrium (else None)."""
    out = []
    for p in pts:
        lim = [c for c in (p.result.get("predicted") or {}).get("limit", []) if c]
        lim = [np.asarray(c["mix"]) for c in lim if c.get("stability") == "stable"] or [
            np.asarray(c["mix"]) for c in lim
        ]
        if not lim:
            out.append(np.nan)
            continue
        ref = p.predicted if p.predicted is not None else p.landing
        out.append(min(lim, key=lambda c: float(np.abs(c - ref).sum()))[j])
    out = np.array(out, dtype=float)
    if np.all(np.isnan(out)):
        return None
    differs = [not any(abs(v - q[j]) < 5e-3 for q in profiles) for v in out[~np.isnan(out)]]
    return out if any(differs) else None


_VERDICT_LETTER = {"converged": "C", "converged-elsewhere": "E", "not-converged": "N"}


def plot_tv_heatmaps(axes, cmap: ConvergenceMap, *, colorbar: bool = True):
    """Two varied parameters: heatmaps of the total-variation distance of the landing
    point to the nearest symmetric Nash equilibrium (left) and to the predicted rest
    point (right), on one colour scale; each cell is annotated with the distance and the
    verdict (C converged, E converged elsewhere, N not converged)."""
    if len(cmap.axes) != 2:
        raise LctInputError(f"a heatmap shows two varied parameters, got {len(cmap.axes)}")
    ay, ax_ = cmap.axes
    ys, xs = list(ay.values), list(ax_.values)
    ne = np.full((len(ys), len(xs)), np.nan)
    pr = np.full_like(ne, np.nan)
    letters = np.full(ne.shape, "", dtype=object)
    for p in cmap.points:
        iy, ix = ys.index(p.values[ay.name]), xs.index(p.values[ax_.name])
        r = p.result
        ne[iy, ix] = np.nan if r["tv_to_nearest"] is None else r["tv_to_nearest"]
        pr[iy, ix] = np.nan if r["tv_to_predicted"] is None else r["tv_to_predicted"]
        letters[iy, ix] = _VERDICT_LETTER.get(r["verdict"], "?")
    vmax = max(0.05, float(np.nanmax(np.concatenate([ne.ravel(), pr.ravel(), [0.0]]))))
    titles = ("TV distance: landing to nearest NE", "TV distance: landing to prediction")
    for a, data, title in zip(axes, (ne, pr), titles, strict=True):
        im = a.imshow(data, origin="lower", cmap="viridis", vmin=0, vmax=vmax, aspect="auto")
        a.set_facecolor("0.85")  # no prediction: grey
        for iy in range(len(ys)):
            for ix in range(len(xs)):
                v = data[iy, ix]
                text = ("–" if np.isnan(v) else f"{v:.2f}") + f"\n{letters[iy, ix]}"
                light = np.isnan(v) or v > 0.6 * vmax
                a.text(ix, iy, text, ha="center", va="center", fontsize=6,
                       color="black" if light else "white")  # fmt: skip
        a.set_xticks(range(len(xs)), [f"{v:.3g}" for v in xs])
        a.set_yticks(range(len(ys)), [f"{v:.3g}" for v in ys])
        a.set_xlabel(_axis_label(ax_).replace(" (log scale)", ""))
        a.set_title(title)
    axes[0].set_ylabel(_axis_label(ay).replace(" (log scale)", ""))
    if colorbar:
        fig = axes[0].figure
        cb = fig.colorbar(im, ax=list(axes), fraction=0.05, pad=0.02)
        cb.set_label("total-variation distance")
    return axes


def _title(cmap: ConvergenceMap) -> str:
    f = cmap.fixed
    lp = {k: v for k, v in f.items() if k in _LEARNER_FIELDS and v is not None}
    learner = make_learner(cmap.learner, **lp)
    params = ", ".join(
        f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
        for k, v in learner.params.items()
        if k not in {a.name for a in cmap.axes}
    )
    run = [f"{k} {f[k]}" for k in ("agents", "replicates") if k in f]
    if "rounds" in f:
        r = sorted({p.result["rounds"] for p in cmap.points})
        span = f"{r[0]}" if len(r) == 1 else f"{r[0]}-{r[-1]}"
        run.append(f"rounds {span}" + (" (auto)" if f["rounds"] == "auto" else ""))
    return (
        f"{cmap.game.name or 'game'}: {_LEARNER_NAMES.get(cmap.learner, cmap.learner)}"
        + (f" ({params})\n" if params else "\n")
        + ", ".join(run)
    )


_LEARNER_NAMES = {
    "q": "stateless Q-learning",
    "erev-roth": "Erev–Roth",
    "fp": "fictitious play",
    "sfp": "stochastic fictitious play",
}


def map_figure(cmap: ConvergenceMap, method: str | None = None):
    """The figure of a map: :func:`plot_landing` for one varied parameter,
    :func:`plot_tv_heatmaps` for two."""
    import matplotlib.pyplot as plt

    n = len(cmap.axes)
    if n == 1:
        fig, ax = plt.subplots(figsize=(4.8, 4.4))
        plot_landing(ax, cmap, method)
        ax.set_title(_title(cmap), fontsize=7)
    elif n == 2:
        fig, axes = plt.subplots(1, 2, figsize=(7.4, 3.4), sharey=True, layout="constrained")
        plot_tv_heatmaps(axes, cmap)
        fig.suptitle(
            _title(cmap) + "; cells: C converged, E converged elsewhere, N not converged",
            fontsize=7,
        )
    else:
        raise LctInputError(f"--plot draws one or two varied parameters, got {n}")
    return fig


def save_map_plot(cmap: ConvergenceMap, path, method: str | None = None) -> Path:
    """Draw :func:`map_figure` in the paper style and write it to ``path`` (PNG, PDF or
    SVG by suffix), atomically."""
    import io

    import matplotlib.pyplot as plt

    from lctgames.core.io import atomic_write_bytes
    from lctgames.figures.plotting import paper_style

    path = Path(path)
    with paper_style():
        fig = map_figure(cmap, method)
        buf = io.BytesIO()
        fig.savefig(buf, format=path.suffix.lstrip(".").lower(), dpi=150)
        plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path
