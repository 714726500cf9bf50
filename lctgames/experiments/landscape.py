"""A world's landscape: its payoffs at every mix of a simplex lattice, and what they predict.

The game measured from one log is one slice of a world: the −EI of each joint cell at the
mix the robots happened to use.  :func:`run_landscape` runs a built-in world with the
fixed-mix selector (``mix:P1,...``) at every point of the simplex lattice of a step,
endpoints included, as one resumable run of the sweep path (:func:`lctgames.sweep.run_grid`:
content-derived seeds, local processes or Dask, records kept in a JSON Lines file); each
point's event log is reduced to EI moments (:mod:`lctgames.experiments.landscape_data`).
:meth:`Landscape.analyse` then measures, at each point, every joint cell's EI, each
method's payoff ``f_i(x)`` (its events' mean −EI, the learners' own reward), the team's EI,
the world's output and the −EI game as ``lctgames build`` makes it with its ESS, and builds
the population game of the world (:mod:`lctgames.learning.population_game`): the fit, its
equilibria and their stability, the self-consistent points (a mix that is an ESS of its own
pairwise game), and where the world's EI learners are predicted to land.
:func:`learned_landing` runs those learners in the same world to compare.

References
----------
W. H. Sandholm, *Population Games and Evolutionary Dynamics*, MIT Press 2010 (population
games); thesis ch. 5 (the stationarity assumption this measures the failure of).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from time import perf_counter, process_time

import numpy as np

from lctgames.core.numeric import t_half_width, t_interval, tv_distance
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import check_nonnegative
from lctgames.equilibria import is_ess, nash_equilibria
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.experiments.landscape_data import PointMoments, point_moments
from lctgames.games import MatrixGame
from lctgames.learning.learners import QLearner
from lctgames.learning.population_game import (
    PayoffFit,
    PayoffObservations,
    PopulationRewards,
    fit_payoffs,
    population_equilibria,
    predict_landing,
    simplex_lattice,
)
from lctgames.learning.restpoints import Prediction, RestPoint
from lctgames.sim.contract import SimulatorInfo, check_trials, get_simulator
from lctgames.sim.selectors import EISelector, MixSelector, parse_selector
from lctgames.sweep import fingerprint, run_grid

__all__ = [
    "Landscape",
    "LandscapeAnalysis",
    "Learned",
    "run_landscape",
    "learned_landing",
    "landscape_from_records",
]


def _simulate(info: SimulatorInfo, config, selector, trials: int, seed):
    kw = {}
    if "record_events" in inspect.signature(info.simulate).parameters:
        kw["record_events"] = True  # the grid worlds keep their events only when asked
    return info.simulate(config, selector, trials=trials, seed=seed, **kw)


def _point(params: dict, seed: int) -> dict:
    """One lattice point: the world at a fixed mix (a :func:`run_grid` task)."""
    t0, c0 = perf_counter(), process_time()
    info = get_simulator(params["simulator"])
    methods = tuple(params["methods"])
    res = _simulate(
        info, params["config"], MixSelector(tuple(params["mix"])), params["trials"], seed
    )
    summary = res.summary()
    moments = point_moments(
        res.event_log(), methods, params["trials"], np.random.default_rng([seed, 1])
    )
    out = summary.get(info.output) if info.output else None
    return {
        "moments": moments.to_dict(),
        "output": None if out is None else [float(v) for v in out],
        "method_share": summary.get("method_share"),
        "wall": perf_counter() - t0,
        "cpu": process_time() - c0,
    }


@dataclass(frozen=True, eq=False)
class Landscape:
    """The measured landscape of a world: the lattice mixes and what each point's run
    measured.

    Attributes
    ----------
    simulator : str
    methods : tuple of str
    step : float
    trials : int
        Trials per point.
    seed : int
    mixes : ndarray (P, M)
    moments : tuple of PointMoments
    outputs : ndarray (P, T)
        The world's output per point and trial (NaN when the simulator names none).
    output_name : str or None
        Which summary field the outputs are (``delivered``, ``goals``, ...).
    world : str
        Fingerprint of the world config.
    """

    simulator: str
    methods: tuple[str, ...]
    step: float
    trials: int
    seed: int
    mixes: np.ndarray
    moments: tuple[PointMoments, ...]
    outputs: np.ndarray
    output_name: str | None
    world: str

    def observations(self, weight: float) -> PayoffObservations:
        """Each method's payoff (mean −EI of its events) per point and trial at cost
        weight ``weight``."""
        vals, counts = zip(*(pm.method_means(weight) for pm in self.moments), strict=True)
        return PayoffObservations(self.methods, self.mixes, np.stack(vals), np.stack(counts))

    def cell_observations(self, weight: float) -> list[PayoffObservations]:
        """Per own method ``i``, the −EI of cell ``(i, j)`` (ratio estimator, per trial)
        against every opponent method ``j``, as observations over the mixes."""
        m = len(self.methods)
        out = []
        for i in range(m):
            vals = np.full((len(self.mixes), self.trials, m), np.nan)
            cnt = np.zeros_like(vals)
            for p, pm in enumerate(self.moments):
                s = pm.cell_sums[:, i, :, :]  # (T, M, 3)
                n = pm.cell[:, i, :, 0]
                with np.errstate(invalid="ignore", divide="ignore"):
                    ratio = (s[..., 0] + weight * s[..., 1]) / s[..., 2]
                ok = (n > 0) & (s[..., 2] > 0)
                vals[p] = np.where(ok, -ratio, np.nan)
                cnt[p] = np.where(ok, n, 0.0)
            labels = tuple(f"{self.methods[i]}|{b}" for b in self.methods)
            out.append(PayoffObservations(labels, self.mixes, vals, cnt))
        return out

    def analyse(
        self,
        *,
        weight: float,
        bootstrap: int = 200,
        max_degree: int = 3,
        learner: EISelector | None = None,
        prediction_settings: dict | None = None,
        prediction_refits: int = 0,
        seed: int = 0,
        progress: ProgressCallback | None = None,
    ) -> LandscapeAnalysis:
        """The population game of the landscape at cost weight ``weight``.

        Parameters
        ----------
        weight : float
            The EI cost weight (the learners' own when a learner is given).
        bootstrap : int
            Bootstrap refits (trials resampled within points) for bands and intervals.
        max_degree : int
            Largest polynomial degree of the fit.
        learner : EISelector, optional
            A single-state EI selector (``ei``, ``ei:W``): its predicted landing, from the
            fitted payoffs and the per-event reward spread measured at the points.
        prediction_settings : dict, optional
            Passed to :func:`lctgames.learning.population_game.predict_landing`.
        prediction_refits : int
            Also predict on this many bootstrap refits of the payoffs: the spread of their
            landings is the prediction's uncertainty from the fit (each costs a prediction).
        seed : int
            Seeds the bootstrap and the prediction's Monte Carlo.
        progress : callable, optional
            Progress of the prediction.
        """
        w = check_nonnegative("weight", weight)
        obs = self.observations(w)
        fit = fit_payoffs(obs, max_degree=max_degree, bootstrap=bootstrap, seed=seed)
        equilibria = population_equilibria(fit)
        cells = [
            fit_payoffs(o, max_degree=max_degree, bootstrap=0, seed=seed)
            for o in self.cell_observations(w)
        ]
        predicted, note, refit_landings = None, "", ()
        if learner is not None:
            predicted, note, refit_landings = _predict(
                self, fit, learner, w, seed, prediction_settings, progress, prediction_refits
            )
        return LandscapeAnalysis(
            landscape=self,
            weight=w,
            fit=fit,
            equilibria=equilibria,
            cell_fits=tuple(cells),
            self_consistent=_self_consistent(cells, len(self.methods)),
            points=tuple(_point_table(self, p, w) for p in range(len(self.mixes))),
            predicted=predicted,
            prediction_note=note,
            refit_landings=refit_landings,
            learner=None if learner is None else learner.label,
        )


#: Learners per batch of the landing prediction's frozen-mix responses (q_rest_points'
#: own default, 80,000 / the settling run, is 400 for the thesis's learner: too few for
#: a world's noisy rewards, whose refinement then can stop short of the root).
PREDICTION_LEARNERS = 2000
#: The largest TV residual |F(x) - x| of an accepted landing point.
RESIDUAL_TOLERANCE = 0.02


def _predict(land, fit, learner, weight, seed, settings, progress, refits):
    """The learner's predicted landing, and the landings on ``refits`` bootstrap refits of
    the payoffs (the prediction's uncertainty from the fit; its own interval is the Monte
    Carlo error of the frozen-mix response only)."""
    if learner.variant != "ssl" or learner.reward is not None:
        return (
            None,
            (
                f"{learner.label}: the prediction is for single-state EI learners with their own "
                "-EI as reward (ei, ei:W); multi-state learners keep one Q table per conflict "
                "state and measure their cycles per state, and team rewards are not the payoffs "
                "measured here"
            ),
            (),
        )
    deviations = np.stack([pm.deviations(weight) for pm in land.moments])
    q = QLearner(rho=learner.rho, gamma=learner.gamma, beta=learner.beta)
    kw = {"learners": PREDICTION_LEARNERS, **(settings or {})}

    def landing(f: PayoffFit, s: int, progress=None) -> Prediction:
        rewards = PopulationRewards(f, land.mixes, deviations)
        pred = predict_landing(f, q, rewards, seed=s, progress=progress, **kw)
        # a refinement that stopped short (its root's residual above the tolerance) is
        # run once more with twice the learners and fresh random numbers
        if pred.index is not None and pred.candidates[pred.index].residual > RESIDUAL_TOLERANCE:
            more = {**kw, "learners": 2 * kw["learners"]}
            pred = predict_landing(f, q, rewards, seed=s + 1000, progress=progress, **more)
        return pred

    pred = landing(fit, seed, progress)
    others = []
    for k, b in enumerate(fit.bootstrap[:refits]):
        p = landing(b, seed + 1 + k)
        if p.mix is not None:
            others.append(tuple(p.mix))
    return (
        pred,
        (
            "constant-step Q (thesis Algorithm 1) against the fitted payoffs, with the rewards' "
            "deviations resampled from the events measured at the nearest lattice mixes"
        ),
        tuple(others),
    )


def _self_consistent(cells: Sequence[PayoffFit], m: int) -> tuple[RestPoint, ...]:
    """Mixes x that are symmetric equilibria of their own fitted pairwise −EI game G(x),
    with whether x is an ESS of G(x) (in ``note``)."""

    def game(X: np.ndarray) -> np.ndarray:  # (P, M, M)
        return np.stack([c(X) for c in cells], axis=-2)

    def f(X: np.ndarray) -> np.ndarray:
        X2 = np.atleast_2d(X)
        out = np.einsum("pij,pj->pi", game(X2), X2)
        return out[0] if np.ndim(X) == 1 else out

    points = []
    for e in population_equilibria(f, m):
        x = np.array(e.mix)
        ess = is_ess(game(x[None])[0], x)
        points.append(
            replace(
                e,
                kind="self-consistent",
                note="ESS of its own game" if ess else "not an ESS of its own game",
            )
        )
    return tuple(points)


def _point_table(land: Landscape, p: int, weight: float) -> dict:
    pm = land.moments[p]
    per_trial, n = pm.method_means(weight)
    f, sd, count = pm.pooled(weight)
    half = np.array([_half(per_trial[:, i]) for i in range(len(f))])
    team_trials = -np.nansum(per_trial * n, axis=1) / np.maximum(n.sum(axis=1), 1)
    team_trials = np.where(n.sum(axis=1) > 0, team_trials, np.nan)
    cells = pm.cell_table(weight)
    game, ess = _point_game(land.methods, cells)
    out = land.outputs[p]
    return {
        "mix": land.mixes[p].tolist(),
        "realised": pm.realised().tolist(),
        "events": int(count.sum()),
        "censored": pm.censored,
        "f": f.tolist(),
        "f_ci": np.stack([f - half, f + half], axis=1).tolist(),
        "f_sd": sd.tolist(),
        "f_count": count.astype(int).tolist(),
        "team_ei": _mean_ci(team_trials),
        "output": _mean_ci(out) if np.isfinite(out).any() else None,
        "cells": {
            key: np.where(np.isfinite(v), v, np.nan).tolist()
            if key != "count"
            else v.astype(int).tolist()
            for key, v in cells.items()
        },
        "game": game,
        "ess": ess,
    }


def _half(values: np.ndarray) -> float:
    """Half-width of the 95% t-interval of the mean of the finite values (NaN for fewer
    than two)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(t_half_width(v.std(ddof=1), v.size)) if v.size > 1 else float("nan")


def _mean_ci(values: np.ndarray) -> dict:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"mean": None, "ci": [None, None], "count": 0}
    mean, half = float(v.mean()), _half(v)
    return {"mean": mean, "ci": [mean - half, mean + half], "count": int(v.size)}


def _point_game(methods: Sequence[str], cells: dict) -> tuple[dict | None, list]:
    """The −EI game at a point on the methods whose cells all have data (the ratio
    estimator of ``lctgames build``), and its ESS."""
    ratio = cells["ei_ratio"]
    m = len(methods)
    keep = [i for i in range(m) if cells["count"][i].sum() > 0]
    while keep:  # drop the method with the most empty cells until the game is complete
        holes = [
            int(np.sum(~np.isfinite(ratio[i, keep])) + np.sum(~np.isfinite(ratio[keep, i])))
            for i in keep
        ]
        if max(holes) == 0:
            break
        keep.pop(int(np.argmax(holes)))
    if not keep:
        return None, []
    A = -ratio[np.ix_(keep, keep)]
    names = tuple(methods[i] for i in keep)
    eqs = nash_equilibria(MatrixGame.symmetric(A, methods=names))
    ess = []
    for e in eqs.equilibria:
        if e.symmetric and e.ess:
            full = np.zeros(m)
            full[keep] = e.p
            ess.append(full.tolist())
    return {"methods": list(names), "A": A.tolist()}, ess


@dataclass(frozen=True, eq=False)
class LandscapeAnalysis:
    """The population game of a landscape: see :meth:`Landscape.analyse`.

    Attributes
    ----------
    landscape : Landscape
    weight : float
    fit : PayoffFit
        ``f̂(x)``, one polynomial per method, with bootstrap refits.
    equilibria : tuple of RestPoint
        Every equilibrium of ``f̂`` with its replicator stability and bootstrap interval.
    cell_fits : tuple of PayoffFit
        Row ``i``: the fitted −EI of cell ``(i, j)`` over the mixes (ratio estimator).
    self_consistent : tuple of RestPoint
        Mixes that are symmetric equilibria of their own fitted pairwise game (``note``
        says whether they are its ESS).
    points : tuple of dict
        Per lattice point: ``mix``, ``realised`` shares, ``f`` with ``f_ci`` (95%
        t-interval over trials) and ``f_sd`` (per-event spread), ``team_ei``, ``output``,
        ``cells`` (EI mean with CI, ratio and count per joint cell; missing cells NaN),
        ``game`` (the −EI game of ``build`` on the methods with complete cells) and
        its ``ess``.
    predicted : Prediction or None
        Its ``ci`` is the Monte Carlo error of the learners' response only.
    prediction_note : str
    refit_landings : tuple of mixes
        The predicted landing on bootstrap refits of the payoffs (see
        :attr:`prediction_fit_ci`).
    learner : str or None
    learned : Learned or None
        Filled by :meth:`with_learned`.
    """

    landscape: Landscape
    weight: float
    fit: PayoffFit
    equilibria: tuple[RestPoint, ...]
    cell_fits: tuple[PayoffFit, ...]
    self_consistent: tuple[RestPoint, ...]
    points: tuple[dict, ...]
    predicted: Prediction | None = None
    prediction_note: str = ""
    refit_landings: tuple = ()
    learner: str | None = None
    learned: Learned | None = None

    def with_learned(self, learned: Learned) -> LandscapeAnalysis:
        return replace(self, learned=learned)

    @property
    def prediction_fit_ci(self) -> list | None:
        """The 2.5-97.5 percentile interval of each share over :attr:`refit_landings`
        (None with fewer than two)."""
        if len(self.refit_landings) < 2:
            return None
        a = np.asarray(self.refit_landings)
        lo, hi = np.quantile(a, 0.025, axis=0), np.quantile(a, 0.975, axis=0)
        return [[float(x), float(y)] for x, y in zip(lo, hi, strict=True)]

    @property
    def tv_learned_predicted(self) -> float | None:
        if self.learned is None or self.predicted is None or self.predicted.mix is None:
            return None
        return float(tv_distance(np.array(self.learned.mix), np.array(self.predicted.mix)))

    def to_dict(self) -> dict:
        land = self.landscape
        learned = None
        if self.learned is not None:
            learned = self.learned.to_dict()
            learned["tv_to_equilibria"] = [
                float(tv_distance(np.array(self.learned.mix), np.array(e.mix)))
                for e in self.equilibria
            ]
        return {
            "simulator": land.simulator,
            "methods": list(land.methods),
            "step": land.step,
            "trials": land.trials,
            "seed": land.seed,
            "weight": self.weight,
            "world": land.world,
            "output_name": land.output_name,
            "points": list(self.points),
            "fit": self.fit.to_dict(),
            "equilibria": [e.to_dict() for e in self.equilibria],
            "self_consistent": [e.to_dict() for e in self.self_consistent],
            "learner": self.learner,
            "predicted": None if self.predicted is None else self.predicted.to_dict(),
            "prediction_note": self.prediction_note,
            "prediction_refits": [list(x) for x in self.refit_landings],
            "prediction_fit_ci": self.prediction_fit_ci,
            "learned": learned,
            "tv_learned_predicted": self.tv_learned_predicted,
        }


@dataclass(frozen=True)
class Learned:
    """Where a world's learners landed: the shares of the methods over the conflicts of
    the second half of each trial, their mean over trials and its 95% t-interval.

    Attributes
    ----------
    selector : str
    mix : tuple of float
    ci : tuple of (float, float)
    per_trial : tuple of tuple of float
    trials : int
    seed : int
    """

    selector: str
    mix: tuple[float, ...]
    ci: tuple[tuple[float, float], ...]
    per_trial: tuple[tuple[float, ...], ...]
    trials: int
    seed: int
    output: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "selector": self.selector,
            "mix": list(self.mix),
            "ci": [list(c) for c in self.ci],
            "per_trial": [list(t) for t in self.per_trial],
            "trials": self.trials,
            "seed": self.seed,
            "output": self.output,
        }


def late_shares(log: EventLog, methods: Sequence[str], trials: int) -> np.ndarray:
    """Per trial, the shares of the methods among the conflicts that start in the second
    half of the trial (its horizon, or its last conflict's end); NaN for a trial without
    such conflicts.  Shape (trials, M)."""
    m = len(methods)
    trial = log.index("trial", [str(t) for t in range(trials)])
    own = log.index("method", methods)
    horizon = log.horizon if log.has("horizon") else np.full(len(log), np.nan)
    end = np.zeros(trials)
    for t in range(trials):
        rows = trial == t
        if rows.any():
            h = horizon[rows]
            end[t] = np.nanmax(h) if np.isfinite(h).any() else float(log.resolved[rows].max())
    late = (trial >= 0) & (own >= 0) & (log.start >= 0.5 * end[np.maximum(trial, 0)])
    counts = np.zeros((trials, m))
    np.add.at(counts, (trial[late], own[late]), 1.0)
    tot = counts.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(tot > 0, counts / tot, np.nan)


def learned_landing(
    simulator: str,
    config,
    selector: str,
    *,
    trials: int,
    seed: int = 0,
) -> Learned:
    """Run a world's learners (``selector``, e.g. ``ei``) for ``trials`` trials and measure
    where they land (:func:`late_shares`)."""
    info = get_simulator(simulator)
    labels = info.choice_space(config).labels
    sel = parse_selector(selector, simulator, methods=labels)
    trials = check_trials(trials)
    res = _simulate(info, config, sel, trials, seed)
    shares = late_shares(res.event_log(), labels, trials)
    ok = shares[np.all(np.isfinite(shares), axis=1)]
    if len(ok) == 0:
        raise LctInputError(f"{selector}: no conflicts in the second half of any trial")
    mean = ok.mean(axis=0)
    # shares: the interval is clipped to [0, 1] (NaN from a single trial)
    low, high = t_interval(
        mean, ok.std(axis=0, ddof=1) if len(ok) > 1 else 0.0, len(ok), bounds=(0, 1)
    )
    summary = res.summary()
    out = summary.get(info.output) if info.output else None
    return Learned(
        selector=sel.label,
        mix=tuple(float(v) for v in mean),
        ci=tuple((float(a), float(b)) for a, b in zip(low, high, strict=True)),
        per_trial=tuple(tuple(float(v) for v in row) for row in shares),
        trials=trials,
        seed=seed,
        output={} if out is None else _mean_ci(np.asarray(out, dtype=float)),
    )


def run_landscape(
    simulator: str,
    config,
    *,
    step: float,
    trials: int,
    seed: int = 0,
    workers: int = 0,
    scheduler=None,
    out=None,
    progress: ProgressCallback | None = None,
    log: Callable[[str], None] | None = None,
) -> Landscape:
    """Run a world at every mix of the simplex lattice of ``step``.

    Parameters
    ----------
    simulator : str
        A registered simulator whose robots pick a method at each conflict (``forage``,
        ``maze``, ``patrol``, ``paths``).
    config
        Its world config; its methods are the landscape's.
    step : float
        Lattice step (``1 / step`` a whole number): 3 methods and ``0.25`` give 15 points.
    trials : int
        Trials per point (simulated together).
    seed : int
        Base seed: each point's seed derives from it and the point's content
        (:func:`lctgames.sweep.run_seed`), so a resumed or reordered run gives the same
        numbers.
    workers, scheduler
        Local worker processes, or a Dask scheduler address / client.
    out : path, optional
        Keep the points as sweep records in this JSON Lines file: a rerun resumes,
        running only the points without a record.
    progress : callable, optional
        ``progress(done, total)`` in points.
    log : callable, optional
        One line per note of the sweep (resumed points, ...).
    """
    info = get_simulator(simulator)
    if "rnd" not in info.selectors:
        raise LctInputError(f"{simulator}: its robots do not choose a method at a conflict")
    methods = tuple(info.choice_space(config).labels)
    X = simplex_lattice(len(methods), step)
    trials = check_trials(trials)
    records = run_grid(
        _point,
        {"mix": [[round(float(v), 12) for v in x] for x in X]},
        seed=seed,
        fixed={
            "simulator": info.name,
            "methods": list(methods),
            "trials": trials,
            "world": fingerprint(config),
        },
        context={"config": config},
        workers=workers,
        scheduler=scheduler,
        out=out,
        progress=progress,
        log=log,
    )
    return landscape_from_records(records, step=step, seed=seed)


def landscape_from_records(records: Sequence[dict], *, step: float, seed: int) -> Landscape:
    """A :class:`Landscape` from the sweep records of its points (in lattice order)."""
    if not records:
        raise LctInputError("a landscape needs at least one point")
    first = records[0]["params"]
    methods = tuple(first["methods"])
    info = get_simulator(first["simulator"])
    recs = sorted(records, key=lambda r: tuple(-v for v in r["params"]["mix"]))
    trials = int(first["trials"])
    outputs = np.full((len(recs), trials), np.nan)
    for p, r in enumerate(recs):
        if r["result"].get("output") is not None:
            outputs[p] = r["result"]["output"]
    return Landscape(
        simulator=info.name,
        methods=methods,
        step=float(step),
        trials=trials,
        seed=int(seed),
        mixes=np.array([r["params"]["mix"] for r in recs], dtype=float),
        moments=tuple(PointMoments.from_dict(r["result"]["moments"]) for r in recs),
        outputs=outputs,
        output_name=info.output,
        world=str(first["world"]),
    )
