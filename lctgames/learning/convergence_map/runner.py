"""Running a convergence map: :func:`run_map` runs the points of a grid as a sweep of
the task ``convergence-map`` (:mod:`lctgames.learning.convergence_map.task`) and collects
them into a :class:`~lctgames.learning.convergence_map.model.ConvergenceMap`."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from lctgames.equilibria.nash import nash_equilibria
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.convergence_map.axes import Axis, check_run_value, parse_axis, validate_axes
from lctgames.learning.convergence_map.model import ConvergenceMap, MapPoint
from lctgames.learning.convergence_map.task import MAP_TASK
from lctgames.sweep import expand_runs, parse_config, read_records, record_key, run_sweep

__all__ = ["run_map"]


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
    if not isinstance(game, MatrixGame) or not game.is_symmetric:
        raise LctInputError("a convergence map needs a symmetric MatrixGame (B = A.T)")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise LctInputError(f"seed must be an integer >= 0, got {seed!r}")
    learner_params = {k: v for k, v in (learner_params or {}).items() if v is not None}
    parsed = [a if isinstance(a, Axis) else parse_axis(a) for a in axes]
    if not parsed:
        raise LctInputError("a convergence map needs at least one --vary axis")
    axes = validate_axes(parsed, learner, learner_params)
    fixed = _fixed_parameters(
        game, learner, learner_params, axes, agents=agents, rounds=rounds,
        replicates=replicates, conflict_fraction=conflict_fraction, noise=noise,
        init_mix=init_mix, tol=tol,
    )  # fmt: skip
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
    path, result, points = _run_points(config, axes, out, workers, scheduler, progress, log)
    shown = {k: v for k, v in fixed.items() if k != "game"}
    return ConvergenceMap(
        game, learner, axes, shown, nash_equilibria(game), points, int(seed),
        None if out is None else path, result,
    )  # fmt: skip


def _fixed_parameters(game, learner, learner_params, axes, **run) -> dict:
    """The task parameters shared by every point (those of the axes left out), the run
    parameters checked."""
    rounds = run["rounds"]
    fixed = {
        "game": {"name": game.name, "methods": list(game.methods), "A": game.A.tolist()},
        "learner": learner,
        **learner_params,
        "agents": int(run["agents"]),
        "rounds": rounds if rounds == "auto" else int(rounds),
        "replicates": int(run["replicates"]),
        "conflict_fraction": float(run["conflict_fraction"]),
        "noise": float(run["noise"]),
        "init_mix": None if run["init_mix"] is None else [float(v) for v in run["init_mix"]],
        "tol": None if run["tol"] is None else float(run["tol"]),
    }
    for a in axes:
        fixed.pop(a.name, None)
    for name in ("agents", "rounds", "conflict_fraction", "noise"):
        if name in fixed and fixed[name] != "auto":
            check_run_value(name, fixed[name])
    if run["replicates"] < 1:
        raise LctInputError(f"replicates must be at least 1, got {run['replicates']}")
    return fixed


def _run_points(config, axes, out, workers, scheduler, progress, log):
    """Run the points of ``config`` as a sweep (into ``out``, or a temporary file removed
    afterwards) and read them back: ``(path, SweepResult, points in grid order)``."""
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
    return path, result, points
