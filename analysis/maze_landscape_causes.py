"""Why the maze's population game mispredicts its learners: controlled experiments.

Usage::

    python analysis/maze_landscape_causes.py [--workers 2] [--quick] [--refits K]

docs/population-game.md measures the population game of the maze (map ``two``, 10 agents,
1000 steps, methods wait:5, aside:2, back:3) and predicts where its EI learners (thesis
Algorithm 1) land: TV 0.143 between the learned and the predicted landing, against 0.011 in
the foraging world.  This script tests the candidate causes one at a time, each experiment
changing ONE thing against a baseline (every other setting and seed as in the baseline):

- ``base_doc``: the documented run (lattice step 0.25, 5 trials per mix, 10 learner
  trials, seed 0); ``base``: the same landscape, 50 learner trials (the comparison
  baseline); ``base_seed1``, ``base_seed2``: the baseline with other seeds (landscape and
  learners), the spread of TV that chance alone gives;
- (a) the fit: ``a_trials20`` (20 trials per mix), ``a_step0125`` (step 0.125, 45 mixes),
  ``a_both`` (step 0.125 and 10 trials per mix); the learners are the baseline's;
- (b) the learners' lag: ``b_last_quarter`` (the baseline, learned landing taken from the
  last quarter of each trial), ``b_steps3000`` (3000-step trials, for the landscape and
  the learners), ``b_steps3000_quarter`` (that, last quarter);
- (c) the estimator: the learners' own rewards (every Q update of the baseline's learners,
  recorded) against the landscape's estimator (the mean per-event -EI of the same run's
  log), and the payoffs the learners met (their log reduced like a landscape point)
  against the fit at the mix they played;
- (d) exchangeability: in the learners' run, whether a robot's deviation from its trial's
  method shares persists from the third to the fourth quarter of the trial (a robot that
  specialises, e.g. by where it works, keeps its deviation; a permutation of the robots
  within trials is the null) and the over-dispersion of per-robot shares against
  multinomial draws; in a fixed-mix run at the predicted landing, whether a robot's payoff
  in one half predicts its payoff in the other;
- (e) reward correlation: in that fixed-mix run and in the learners' run, the correlation
  of a robot's consecutive rewards (-EI), and of a reward with the robot's next reward from
  the same method (what an estimate is compared with), raw and demeaned per robot and
  trial, with bootstrap intervals over trials.

The landscapes run through :func:`lctgames.experiments.landscape.run_landscape` (records
kept in ``analysis/out/maze_causes/``: a rerun resumes), the analyses through
``Landscape.analyse`` and the learned landings through
:func:`lctgames.experiments.landscape.learned_landing`; results go to
``docs/results/maze_landscape_causes.json`` (``--quick``: a smaller run, written to
``analysis/out/maze_causes/quick.json``).
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import textwrap
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import lctgames.sim.ei_learner as ei_learner_module
from lctgames.core.generated import write_generated_section
from lctgames.core.numeric import t_half_width, tv_distance
from lctgames.events.ei import event_ei
from lctgames.experiments.landscape import late_shares, learned_landing, run_landscape
from lctgames.experiments.landscape_data import point_moments
from lctgames.sim.contract import get_simulator
from lctgames.sim.maze import MazeConfig
from lctgames.sim.selectors import MixSelector, parse_selector

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "analysis" / "out" / "maze_causes"
RESULT = ROOT / "docs" / "results" / "maze_landscape_causes.json"
SIM = "maze"
LEARNER = "ei"
METHODS = "wait:5,aside:2,back:3"


def world(steps: int) -> MazeConfig:
    return MazeConfig(maze="two", n_agents=10, steps=steps, methods=METHODS)


# -- sizes -------------------------------------------------------------------------------

FULL = {
    "trials": 5,
    "learner_trials": 50,
    "doc_learner_trials": 10,
    "a_trials": 20,
    "a_both_trials": 10,
    "long_steps": 3000,
    "refits": 8,
    "diag_trials": 20,
}
QUICK = {
    "trials": 3,
    "learner_trials": 10,
    "doc_learner_trials": 5,
    "a_trials": 6,
    "a_both_trials": 3,
    "long_steps": 1500,
    "refits": 0,
    "diag_trials": 5,
}


# -- shares and distances ----------------------------------------------------------------


def window_shares(log, labels, trials: int, lo: float, hi: float) -> np.ndarray:
    """Per trial, the method shares of the conflicts starting in ``[lo, hi)`` of the trial's
    horizon (``hi = 1`` includes the end); NaN for a trial without any.  ``lo = 0.5,
    hi = 1`` is :func:`late_shares`."""
    return _window_counts(log, labels, trials, None, lo, hi)[1]


def _window_counts(log, labels, trials, n_robots, lo, hi):
    """Counts (trials[, robots], M) of the conflicts starting in the window, and shares."""
    m = len(labels)
    trial = log.index("trial", [str(t) for t in range(trials)])
    own = log.index("method", labels)
    h = log.horizon
    t = log.start / h
    ok = (trial >= 0) & (own >= 0) & (t >= lo) & ((t < hi) | (hi >= 1))
    if n_robots is None:
        counts = np.zeros((trials, m))
        np.add.at(counts, (trial[ok], own[ok]), 1.0)
    else:
        robot = log.index("robot", [str(r) for r in range(n_robots)])
        counts = np.zeros((trials, n_robots, m))
        np.add.at(counts, (trial[ok], robot[ok], own[ok]), 1.0)
    tot = counts.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return counts, np.where(tot > 0, counts / tot, np.nan)


def mean_ci(rows: np.ndarray) -> dict:
    ok = rows[np.all(np.isfinite(rows), axis=1)]
    mean = ok.mean(axis=0)
    half = t_half_width(ok.std(axis=0, ddof=1), len(ok))
    return {
        "mix": mean.tolist(),
        "ci": np.stack([mean - half, mean + half], axis=1).tolist(),
        "trials": int(len(ok)),
    }


def tv_with_ci(rows: np.ndarray, predicted, rng, boot: int = 2000) -> dict:
    """TV(mean of the trials' shares, predicted) with a percentile bootstrap interval over
    the learner trials (the learned side's uncertainty only)."""
    ok = rows[np.all(np.isfinite(rows), axis=1)]
    p = np.asarray(predicted)
    tv = float(tv_distance(ok.mean(axis=0), p))
    idx = rng.integers(0, len(ok), size=(boot, len(ok)))
    draws = np.abs(ok[idx].mean(axis=1) - p).sum(axis=1) / 2  # TV of each resample
    return {"tv": tv, "ci": np.quantile(draws, [0.025, 0.975]).tolist()}


# -- the runs ----------------------------------------------------------------------------


def landscape(tag: str, steps: int, step: float, trials: int, seed: int, workers: int, log):
    t0 = time.perf_counter()
    land = run_landscape(
        SIM, world(steps), step=step, trials=trials, seed=seed, workers=workers,
        out=OUT / f"{tag}.jsonl", log=log,
    )  # fmt: skip
    return land, time.perf_counter() - t0


_ANALYSES: dict = {}


def analyse(key, land, refits: int, seed: int, params: dict | None = None):
    """The landscape's population game and the learners' predicted landing (cached);
    ``params``: the learners' beta, rho (default the thesis's)."""
    key = (key, tuple(sorted((params or {}).items())))
    if key not in _ANALYSES:
        t0 = time.perf_counter()
        learner = parse_selector(LEARNER, SIM, methods=land.methods, **(params or {}))
        an = land.analyse(
            weight=learner.weight, learner=learner, seed=seed, prediction_refits=refits
        )
        _ANALYSES[key] = (an, time.perf_counter() - t0)
    return _ANALYSES[key]


def learners(steps: int, trials: int, seed: int, params: dict | None = None):
    """The learners' run with its event log kept and every Q update recorded (cause c);
    with the default parameters also the library's learned landing, which must agree
    (``learned_landing`` takes no beta or rho)."""
    info = get_simulator(SIM)
    cfg = world(steps)
    labels = info.choice_space(cfg).labels
    sel = parse_selector(LEARNER, SIM, methods=labels, **(params or {}))
    t0 = time.perf_counter()
    with recorded_updates() as updates:
        res = info.simulate(cfg, sel, trials=trials, seed=seed, record_events=True)
    log = res.event_log()
    wall = time.perf_counter() - t0
    half = np.nanmean(late_shares(log, labels, trials), axis=0)
    if not params:
        learned = learned_landing(SIM, cfg, LEARNER, trials=trials, seed=seed)
        assert np.allclose(half, learned.mix), "the rerun differs from learned_landing"
    return {
        "log": log, "updates": updates, "wall": wall, "labels": labels, "trials": trials,
        "seed": seed, "params": params or {},
    }  # fmt: skip


@contextmanager
def recorded_updates():
    """Record (method, reward) of every Q update of the EI learners (thesis Algorithm 1)."""
    original = ei_learner_module.ei_q_update
    acts: list[np.ndarray] = []
    rewards: list[np.ndarray] = []
    out: dict = {}

    def record(Q, agents, actions, r, rho, gamma):
        acts.append(np.array(actions, copy=True))
        rewards.append(np.array(r, dtype=float, copy=True))
        return original(Q, agents, actions, r, rho, gamma)

    ei_learner_module.ei_q_update = record
    try:
        yield out
    finally:
        ei_learner_module.ei_q_update = original
        out["actions"] = np.concatenate(acts) if acts else np.zeros(0, int)
        out["rewards"] = np.concatenate(rewards) if rewards else np.zeros(0)


# -- an experiment: prediction against learned --------------------------------------------


def compare(name, changed, an, an_wall, land_wall, run, lo, rng, land_cost=None) -> dict:
    labels = run["labels"]
    trials = run["trials"]
    rows = window_shares(run["log"], labels, trials, lo, 1.0)
    pred = an.predicted
    learned = mean_ci(rows)
    return {
        "experiment": name,
        "changed": changed,
        "landscape": {
            "step": an.landscape.step,
            "trials": an.landscape.trials,
            "mixes": len(an.landscape.mixes),
            "steps": int(run["log"].horizon.max()),
            "seed": an.landscape.seed,
        },
        "learned_window": [lo, 1.0],
        "learner_trials": trials,
        "learner_seed": run["seed"],
        "learner_params": run["params"],
        "predicted": list(pred.mix),
        "predicted_mc_ci": [list(c) for c in pred.ci],
        "prediction_fit_ci": an.prediction_fit_ci,
        "prediction_refits": [list(x) for x in an.refit_landings],
        "equilibria": [list(e.mix) for e in an.equilibria],
        "fit_r2": an.fit.r2.tolist(),
        "fit_cv_rmse": an.fit.cv_rmse.tolist(),
        "fit_degrees": list(an.fit.degrees),
        "learned": learned,
        "tv_learned_predicted": tv_with_ci(rows, pred.mix, rng),
        "tv_learned_refits": [
            float(tv_distance(np.array(learned["mix"]), np.array(x))) for x in an.refit_landings
        ],
        "cost_s": {
            "landscape": land_wall if land_cost is None else land_cost,
            "analysis": an_wall,
            "learners": run["wall"],
        },
    }


# -- (c) the estimator -------------------------------------------------------------------


def estimator_check(run, an, weight: float, fixed_trials: int, seed: int) -> dict:
    """The learners' own rewards against the landscape's estimator on the same run; the
    payoffs they met against the fit at the mix they played and against a fixed-mix run
    of the world at that mix (measured directly, no fit), with the difference split by
    conflict state into composition (where each method is used) and within-state
    payoff."""
    log, labels = run["log"], run["labels"]
    trials = run["trials"]
    m = len(labels)
    acts, rew = run["updates"]["actions"], run["updates"]["rewards"]
    own = log.index("method", labels)
    ei = event_ei(log, weight)
    by = []
    for i in range(m):
        r = rew[acts == i]
        e = -ei[(own == i) & np.isfinite(ei)]
        by.append(
            {
                "method": labels[i],
                "learner_updates": int(r.size),
                "learner_mean_reward": float(r.mean()),
                "log_events": int(e.size),
                "log_mean_neg_ei": float(e.mean()),
                "difference": float(r.mean() - e.mean()),
                "difference_se": float(np.sqrt(r.var(ddof=1) / r.size + e.var(ddof=1) / e.size)),
            }
        )
    pm = point_moments(log, tuple(labels), trials, np.random.default_rng(0))
    f_met, sd, n = pm.pooled(weight)
    per_trial, _ = pm.method_means(weight)
    half = [float(t_half_width(np.nanstd(c, ddof=1), np.isfinite(c).sum())) for c in per_trial.T]
    x = pm.realised()
    lo, hi = an.fit.band(x)
    flog, fwall = fixed_mix_run(x, fixed_trials, seed, int(log.horizon.max()))
    fm = point_moments(flog, tuple(labels), fixed_trials, np.random.default_rng(0))
    f_fixed, _, _ = fm.pooled(weight)
    fpt, _ = fm.method_means(weight)
    fhalf = [float(t_half_width(np.nanstd(c, ddof=1), np.isfinite(c).sum())) for c in fpt.T]
    return {
        "payoff_fixed_mix": f_fixed.tolist(),
        "payoff_fixed_mix_ci_halfwidth": fhalf,
        "fixed_mix_trials": fixed_trials,
        "fixed_mix_seed": seed,
        "by_state": state_decomposition(log, flog, labels, weight, "state"),
        "by_opponent_method": state_decomposition(log, flog, labels, weight, "opponent_method"),
        "fixed_mix_cost_s": fwall,
        "rewards_vs_log": by,
        "mix_played_whole_trials": x.tolist(),
        "payoff_met": f_met.tolist(),
        "payoff_met_ci_halfwidth": half,
        "fit_at_mix_played": an.fit(x).tolist(),
        "fit_band": np.stack([lo, hi], axis=1).tolist(),
    }


def state_decomposition(learn_log, fixed_log, labels, weight: float, column: str) -> list[dict]:
    """Per method: its conflicts' distribution over the values of ``column`` (the conflict
    state, or the opponent's method: "" when the opponent was not coordinating) and its
    mean reward per value, for the learners (L) and the fixed mix (F); payoff difference
    L - F = composition sum_s (p_L - p_F) f_F + within sum_s p_L (f_L - f_F)."""
    values = [str(v) for v in getattr(learn_log, column).tolist()]
    values += [str(v) for v in getattr(fixed_log, column).tolist()]
    states = sorted(set(values))

    def table(log):
        own = log.index("method", labels)
        st = log.index(column, states)
        r = -event_ei(log, weight)
        k = np.isfinite(r) & (own >= 0) & (st >= 0)
        n = np.zeros((len(labels), len(states)))
        s = np.zeros_like(n)
        np.add.at(n, (own[k], st[k]), 1.0)
        np.add.at(s, (own[k], st[k]), r[k])
        with np.errstate(invalid="ignore", divide="ignore"):
            return n / n.sum(axis=1, keepdims=True), np.where(n > 0, s / n, np.nan), n

    pL, fL, nL = table(learn_log)
    pF, fF, nF = table(fixed_log)
    out = []
    for i, lab in enumerate(labels):
        fFi, fLi = np.nan_to_num(fF[i]), np.nan_to_num(fL[i])
        out.append(
            {
                "method": lab,
                "states": states,
                "share_learners": pL[i].tolist(),
                "share_fixed": pF[i].tolist(),
                "payoff_learners": fL[i].tolist(),
                "payoff_fixed": fF[i].tolist(),
                "events_learners": nL[i].astype(int).tolist(),
                "events_fixed": nF[i].astype(int).tolist(),
                "difference": float(np.sum(pL[i] * fLi) - np.sum(pF[i] * fFi)),
                "composition": float(np.sum((pL[i] - pF[i]) * fFi)),
                "within_state": float(np.sum(pL[i] * (fLi - fFi))),
            }
        )
    return out


# -- (d) exchangeability, (e) reward correlation ------------------------------------------


#: The two windows of the persistence test (fractions of the trial), a gap between them so
#: that a learner's short memory (rho = 0.8) does not carry over by itself.
EARLY, LATE = (0.5, 0.7), (0.8, 1.0)


def _permuted_correlation(a, b, n_robots: int, rng, perms: int):
    """The correlation of two (trial, robot) arrays over their finite cells, and its null:
    ``perms`` correlations with ``b``'s robots permuted within each trial."""
    ok = np.isfinite(a) & np.isfinite(b)
    r = float(np.corrcoef(a[ok], b[ok])[0, 1])
    null = []
    for _ in range(perms):
        pb = np.stack([row[rng.permutation(n_robots)] for row in b])
        k = np.isfinite(a) & np.isfinite(pb)
        null.append(np.corrcoef(a[k], pb[k])[0, 1])
    return r, np.asarray(null)


def persistence(run, n_robots: int, rng, perms: int = 500) -> dict:
    """Does a robot's deviation from its trial's shares in one late window (EARLY) persist
    into a later one (LATE)?  Correlation over (trial, robot), against robots permuted
    within trials; and the over-dispersion of per-robot second-half shares against
    multinomial draws."""
    log, labels = run["log"], run["labels"]
    trials = run["trials"]
    c3, s3 = _window_counts(log, labels, trials, n_robots, *EARLY)
    c4, s4 = _window_counts(log, labels, trials, n_robots, *LATE)
    ch, sh = _window_counts(log, labels, trials, n_robots, 0.5, 1.0)
    out = []
    for i, lab in enumerate(labels):
        d3 = s3[..., i] - np.nanmean(s3[..., i], axis=1, keepdims=True)
        d4 = s4[..., i] - np.nanmean(s4[..., i], axis=1, keepdims=True)
        r, null = _permuted_correlation(d3, d4, n_robots, rng, perms)
        # over-dispersion: between-robot variance of shares within trials against
        # p (1 - p) / n_robot, p the trial's share
        n = ch.sum(axis=-1)
        p = ch[..., i].sum(axis=1, keepdims=True) / n.sum(axis=1, keepdims=True)
        good = n > 0
        var_obs = np.nanmean(((sh[..., i] - p) ** 2)[good])
        var_multi = np.mean((p * (1 - p) / np.where(good, n, 1))[good])
        out.append(
            {
                "method": lab,
                "windows": [list(EARLY), list(LATE)],
                "window_corr": r,
                "null_mean": float(null.mean()),
                "null_95": np.quantile(null, [0.025, 0.975]).tolist(),
                "p_value": float((np.sum(null >= r) + 1) / (perms + 1)),
                "overdispersion": float(var_obs / var_multi),
                "robot_share_sd": float(np.sqrt(var_obs)),
                "multinomial_sd": float(np.sqrt(var_multi)),
            }
        )
    return {"robots": n_robots, "trials": trials, "by_method": out}


def _robot_order(log, trials, n_robots):
    trial = log.index("trial", [str(t) for t in range(trials)])
    robot = log.index("robot", [str(r) for r in range(n_robots)])
    order = np.lexsort((log.start, robot, trial))
    return trial, robot, order


def reward_correlation(log, labels, trials, n_robots, weight, rng, boot: int = 200) -> dict:
    """Correlation of a robot's consecutive rewards (-EI), and of a reward with the
    robot's next reward from the same method; ``raw``: each reward minus its method's mean
    (so that the methods' different means do not count as correlation), ``demeaned``:
    minus the mean of its (trial, robot, method) (a robot's persistent level removed too);
    95% bootstrap intervals over trials."""
    m = len(labels)
    trial, robot, order = _robot_order(log, trials, n_robots)
    own = log.index("method", labels)
    r = -event_ei(log, weight)
    group = trial * n_robots + robot
    fin = np.isfinite(r) & (own >= 0)

    def centred(key, size):
        s, c = np.zeros(size), np.zeros(size)
        np.add.at(s, key[fin], r[fin])
        np.add.at(c, key[fin], 1.0)
        return r - (s / np.maximum(c, 1))[key]

    raw = centred(np.maximum(own, 0), m)
    demeaned = centred(group * m + np.maximum(own, 0), trials * n_robots * m)
    r = np.where(fin, r, np.nan)
    pairs = {"lag1": [], "same_method": []}
    o = order
    same_group = group[o][1:] == group[o][:-1]
    a, b = o[:-1][same_group], o[1:][same_group]
    pairs["lag1"] = (a, b)
    nxt_a, nxt_b = [], []
    for i in range(len(labels)):
        oi = o[own[o] == i]
        sg = group[oi][1:] == group[oi][:-1]
        nxt_a.append(oi[:-1][sg])
        nxt_b.append(oi[1:][sg])
    pairs["same_method"] = (np.concatenate(nxt_a), np.concatenate(nxt_b))

    def corr(x, y, a, b, rows):
        k = rows[a] & np.isfinite(x[a]) & np.isfinite(y[b])
        return float(np.corrcoef(x[a][k], y[b][k])[0, 1])

    out = {}
    for name, (a, b) in pairs.items():
        for kind, v in (("raw", raw), ("demeaned", demeaned)):
            est = corr(v, v, a, b, np.ones(len(log), bool))
            draws = []
            for _ in range(boot):
                pick = rng.integers(0, trials, size=trials)
                # a resampled trial counts as often as it is drawn: repeat its pairs
                idx_a = np.concatenate([a[trial[a] == t] for t in pick])
                idx_b = np.concatenate([b[trial[a] == t] for t in pick])
                k = np.isfinite(v[idx_a]) & np.isfinite(v[idx_b])
                draws.append(np.corrcoef(v[idx_a][k], v[idx_b][k])[0, 1])
            out[f"{name}_{kind}"] = {
                "corr": est,
                "ci": np.quantile(draws, [0.025, 0.975]).tolist(),
                "pairs": int(len(a)),
            }
    return out


def robot_payoff_persistence(log, labels, trials, n_robots, weight, rng, perms=500) -> dict:
    """At a fixed mix: does a robot's mean reward (-EI) in the first half of a trial
    predict its mean reward in the second (deviations from the trial's mean; robots
    permuted within trials as the null)?"""
    trial, robot, _ = _robot_order(log, trials, n_robots)
    r = -event_ei(log, weight)
    t = log.start / log.horizon
    halves = []
    for lo, hi in ((0.0, 0.5), (0.5, 1.01)):
        k = np.isfinite(r) & (t >= lo) & (t < hi)
        s = np.zeros((trials, n_robots))
        n = np.zeros((trials, n_robots))
        np.add.at(s, (trial[k], robot[k]), r[k])
        np.add.at(n, (trial[k], robot[k]), 1.0)
        with np.errstate(invalid="ignore"):
            mean = s / n
        halves.append(mean - np.nanmean(mean, axis=1, keepdims=True))
    d1, d2 = halves
    ok = np.isfinite(d1) & np.isfinite(d2)
    est, null = _permuted_correlation(d1, d2, n_robots, rng, perms)
    return {
        "half1_half2_corr": est,
        "null_95": np.quantile(null, [0.025, 0.975]).tolist(),
        "p_value": float((np.sum(null >= est) + 1) / (perms + 1)),
        "robot_payoff_sd": float(np.nanstd(np.concatenate([d1[ok], d2[ok]]))),
    }


def fixed_mix_run(mix, trials: int, seed: int, steps: int = 1000):
    t0 = time.perf_counter()
    info = get_simulator(SIM)
    res = info.simulate(
        world(steps), MixSelector(tuple(mix)), trials=trials, seed=seed, record_events=True
    )
    return res.event_log(), time.perf_counter() - t0


# -- main --------------------------------------------------------------------------------


SECTION = "maze prediction causes"
PAGE = ROOT / "docs" / "population-game.md"


def _mix(x) -> str:
    return " / ".join(f"{v:.2f}" for v in x)


def _tv(e) -> str:
    tv = e["tv_learned_predicted"]
    return f"{tv['tv']:.3f} [{tv['ci'][0]:.3f}, {tv['ci'][1]:.3f}]"


def render_section(d: dict) -> str:
    """The page's section on these experiments, from the recorded results ``d``."""
    E = {e["experiment"]: e for e in d["experiments"]}
    methods = d["world"]["methods"].split(",")
    rows = [
        "| experiment | changed | predicted | learned | TV learned-predicted [95%] |",
        "|---|---|---|---|---|",
    ]
    for e in d["experiments"]:
        rows.append(
            f"| `{e['experiment']}` | {e['changed']} | {_mix(e['predicted'])} | "
            f"{_mix(e['learned']['mix'])} | {_tv(e)} |"
        )
    tv = {k: e["tv_learned_predicted"]["tv"] for k, e in E.items()}
    seeds = [tv[k] for k in ("base", "base_seed1", "base_seed2")]
    fits = [tv[k] for k in ("a_trials20", "a_step0125", "a_both")]
    lags = [tv[k] for k in ("b_last_quarter", "b_steps3000", "b_steps3000_quarter")]
    rv = d["estimator"]["rewards_vs_log"]
    worst = max(rv, key=lambda r: abs(r["difference"]))
    gap = d["payoff_gap"]
    wait = methods.index("wait:5") if "wait:5" in methods else 0
    pers = d["exchangeability"]["learner_share_persistence"]
    p_wait = {k: v["by_method"][wait] for k, v in pers.items()}
    corr = d["reward_correlation"]["fixed_mix"]["same_method_raw"]

    def g(key, i=wait):
        return f"{gap[key]['gap'][i]:+.3f} ± {gap[key]['gap_ci_halfwidth'][i]:.3f}"

    others = ", ".join(f"{m} {g('base', i)}" for i, m in enumerate(methods) if i != wait)
    intro = (
        f"`python analysis/maze_landscape_causes.py --workers 2` ({d['wall_s'] / 60:.0f} "
        "minutes; results in `docs/results/maze_landscape_causes.json`) changes one thing at "
        f"a time against the baseline (the documented landscape, "
        f"{E['base']['learner_trials']} learner trials; the learned landing from the second "
        "half of each trial unless said otherwise):"
    )
    bullets = [
        f"**The fit** (a) does not explain it: more trials per mix or a finer lattice give TV "
        f"{min(fits):.3f}-{max(fits):.3f}, inside the spread that the seeds alone give "
        f"({min(seeds):.3f}-{max(seeds):.3f}).",
        f"**The learners' lag** (b) explains little: longer trials and later windows give TV "
        f"{min(lags):.3f}-{max(lags):.3f} against {tv['base']:.3f}.",
        f"**The estimator** (c) is the same in both places: the learners' mean reward per "
        f"method equals the log's mean -EI to within {abs(worst['difference']):.4f} "
        f"({worst['method']}, standard error {worst['difference_se']:.4f}).",
        f"**Robots that specialise** (d): a robot's lean towards {methods[wait]} persists "
        f"from the third to the fourth quarter of 1000-step trials (correlation "
        f"{p_wait['base']['window_corr']:.2f}, permutation null "
        f"{p_wait['base']['null_95'][0]:.2f} to {p_wait['base']['null_95'][1]:.2f}) but not "
        f"in 3000-step trials ({p_wait['b_steps3000']['window_corr']:.2f}): learner memory "
        "rather than robots bound to places.",
        f"**Choices correlated with rewards** (e): at the mix the learners play, the payoff "
        f"of the {methods[wait]} conflicts they meet differs by {g('base')} from what the "
        f"same method earns when everyone plays that mix at random (the other methods: "
        f"{others}). In a fixed-mix run at the predicted landing, a robot's next reward from "
        "the same method correlates "
        f"{corr['corr']:.3f} [{corr['ci'][0]:.3f}, {corr['ci'][1]:.3f}] with its last. The "
        "prediction, built on fixed mixes with independent reward noise, cannot carry "
        "this. Less reactive learners shrink the gap and the miss together: rho 0.2 gives "
        f"{g('e_rho0.2')} and TV {tv['e_rho0.2']:.3f}, beta 0.5 gives {g('e_beta0.5')} and "
        f"TV {tv['e_beta0.5']:.3f}. That is consistent evidence, not proof: rho and beta "
        f"also move the landing, and why {methods[wait]} in particular is hit is open.",
    ]
    wrap = functools.partial(textwrap.fill, width=92, break_on_hyphens=False)
    return "\n\n".join(
        [
            "### Why the maze's prediction misses",
            wrap(intro),
            "\n".join(rows),
            "\n".join(wrap(b, initial_indent="- ", subsequent_indent="  ") for b in bullets),
        ]
    )


def render(results_file: Path = RESULT) -> None:
    """Write the page's generated section from ``results_file``."""
    d = json.loads(results_file.read_text(encoding="utf-8"))
    write_generated_section(PAGE, SECTION, render_section(d))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.split("\n")[5:]),
    )  # fmt: skip
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    ap.add_argument("--quick", action="store_true", help="a small run (about a minute)")
    ap.add_argument("--refits", type=int, help="bootstrap refits of the prediction")
    ap.add_argument("--out", type=Path, help="the JSON results file")
    ap.add_argument(
        "--render", action="store_true", help="only render docs/population-game.md's section"
    )
    args = ap.parse_args(argv)
    if args.render:
        render()
        return 0
    size = dict(QUICK if args.quick else FULL)
    if args.refits is not None:
        size["refits"] = args.refits
    out_file = args.out or (OUT / "quick.json" if args.quick else RESULT)
    OUT.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(20261222)
    T, LT, K = size["trials"], size["learner_trials"], size["refits"]
    w = world(1000)
    n_robots = w.n_agents
    t_start = time.perf_counter()
    pref = "quick_" if args.quick else ""

    def say(msg):
        print(f"[{time.perf_counter() - t_start:7.1f} s] {msg}", flush=True)

    def land(tag, steps=1000, step=0.25, trials=T, seed=0):
        return landscape(f"{pref}{tag}", steps, step, trials, seed, args.workers, None)

    exps = []

    def add(name, changed, land_key, landscape_, run, lo=0.5):
        land_obj, land_wall = landscape_
        an, an_wall = analyse(land_key, land_obj, K, land_obj.seed, run["params"])
        e = compare(name, changed, an, an_wall, land_wall, run, lo, rng)
        exps.append(e)
        say(
            f"{name}: predicted {np.round(e['predicted'], 3)} learned "
            f"{np.round(e['learned']['mix'], 3)} TV {e['tv_learned_predicted']['tv']:.3f} "
            f"{np.round(e['tv_learned_predicted']['ci'], 3)}"
        )
        return an

    # baselines
    L0 = land("base")
    run_doc = learners(1000, size["doc_learner_trials"], 0)
    add("base_doc", "documented run", "base", L0, run_doc)
    run0 = learners(1000, LT, 0)
    an0 = add("base", f"{LT} learner trials", "base", L0, run0)
    for s in (1, 2):
        add(
            f"base_seed{s}", f"seed {s} (landscape and learners)", f"base_seed{s}",
            land(f"base_seed{s}", seed=s), learners(1000, LT, s),
        )  # fmt: skip
    # (a) the fit
    add("a_trials20", f"{size['a_trials']} trials per mix", "a_trials",
        land("a_trials", trials=size["a_trials"]), run0)  # fmt: skip
    add("a_step0125", "lattice step 0.125", "a_step", land("a_step", step=0.125), run0)
    add("a_both", f"step 0.125 and {size['a_both_trials']} trials per mix", "a_both",
        land("a_both", step=0.125, trials=size["a_both_trials"]), run0)  # fmt: skip
    # (b) the learners' lag
    add("b_last_quarter", "learned from the last quarter", "base", (L0[0], 0.0), run0, lo=0.75)
    S = size["long_steps"]
    LS = land("b_steps", steps=S)
    run_long = learners(S, LT, 0)
    add(f"b_steps{S}", f"{S}-step trials (landscape and learners)", "b_steps", LS, run_long)
    add(f"b_steps{S}_quarter", f"{S}-step trials, last quarter", "b_steps", (LS[0], 0.0),
        run_long, lo=0.75)  # fmt: skip
    # (e) the learners' memory and exploration: how strongly their choices follow their
    # latest (correlated) rewards; the prediction is for the same parameters
    runs = {"base": (run0, an0), f"b_steps{S}": (run_long, analyse("b_steps", LS[0], K, 0)[0])}
    for par, tag in (({"rho": 0.2}, "rho0.2"), ({"beta": 0.5}, "beta0.5")):
        run = learners(1000, LT, 0, par)
        runs[f"e_{tag}"] = (run, add(f"e_{tag}", f"learners {par}", "base", (L0[0], 0.0), run))
    # (c) the estimator
    t0 = time.perf_counter()
    est = estimator_check(run0, an0, an0.weight, size["diag_trials"], 11)
    est["cost_s"] = time.perf_counter() - t0
    # the payoff gap (met by the learners - the world at their mix) of the other runs
    gaps = {}
    for name, (run, an) in runs.items():
        g = est if name == "base" else estimator_check(run, an, an.weight, size["diag_trials"], 11)
        gaps[name] = {
            "mix_played": g["mix_played_whole_trials"],
            "payoff_met": g["payoff_met"],
            "payoff_fixed_mix": g["payoff_fixed_mix"],
            "fit_at_mix_played": g["fit_at_mix_played"],
            "gap": (np.subtract(g["payoff_met"], g["payoff_fixed_mix"])).tolist(),
            "gap_ci_halfwidth": np.hypot(
                g["payoff_met_ci_halfwidth"], g["payoff_fixed_mix_ci_halfwidth"]
            ).tolist(),
        }
        say(f"gap {name}: {np.round(gaps[name]['gap'], 3)} +- "
            f"{np.round(gaps[name]['gap_ci_halfwidth'], 3)}")  # fmt: skip
    say(f"(c) {[(b['method'], round(b['difference'], 5)) for b in est['rewards_vs_log']]}")
    say(
        f"(c) met {np.round(est['payoff_met'], 3)} fit {np.round(est['fit_at_mix_played'], 3)}"
        f" fixed mix {np.round(est['payoff_fixed_mix'], 3)}"
    )
    for b in est["by_state"] + est["by_opponent_method"]:
        say(f"(c) {b['method']} {b['states'][:2]}: diff {b['difference']:.3f} = composition "
            f"{b['composition']:.3f} + within {b['within_state']:.3f}")  # fmt: skip
    # (d), (e)
    t0 = time.perf_counter()
    pers = {
        "base": persistence(run0, n_robots, rng),
        f"b_steps{S}": persistence(run_long, n_robots, rng),
    }
    for k, v in pers.items():
        say(f"(d) {k}: " + ", ".join(
            f"{b['method']} r={b['window_corr']:.3f} null {np.round(b['null_95'], 3)} "
            f"od={b['overdispersion']:.2f}" for b in v["by_method"]))  # fmt: skip
    flog, fwall = fixed_mix_run(an0.predicted.mix, size["diag_trials"], 7)
    labels = run0["labels"]
    corr_fixed = reward_correlation(flog, labels, size["diag_trials"], n_robots, an0.weight, rng)
    corr_learn = reward_correlation(run0["log"], labels, LT, n_robots, an0.weight, rng)
    robot_pay = robot_payoff_persistence(
        flog, labels, size["diag_trials"], n_robots, an0.weight, rng
    )
    diag_cost = time.perf_counter() - t0
    say(f"(e) fixed mix: { ({k: round(v['corr'], 3) for k, v in corr_fixed.items()}) }")
    say(f"(e) learners: { ({k: round(v['corr'], 3) for k, v in corr_learn.items()}) }")
    say(f"(d) fixed-mix robot payoff persistence {robot_pay}")
    result = {
        "world": {"simulator": SIM, "map": "two", "agents": n_robots, "methods": METHODS},
        "learner": LEARNER,
        "size": size,
        "quick": bool(args.quick),
        "command": "python analysis/maze_landscape_causes.py"
        + (" --quick" if args.quick else "")
        + f" --workers {args.workers}"
        + (f" --refits {args.refits}" if args.refits is not None else ""),
        "experiments": exps,
        "estimator": est,
        "payoff_gap": gaps,
        "exchangeability": {
            "learner_share_persistence": pers,
            "fixed_mix_robot_payoff": robot_pay,
            "fixed_mix": {"mix": list(an0.predicted.mix), "trials": size["diag_trials"], "seed": 7},
        },
        "reward_correlation": {"fixed_mix": corr_fixed, "learners": corr_learn},
        "diagnostics_cost_s": diag_cost + fwall,
        "wall_s": time.perf_counter() - t_start,
    }
    out_file.parent.mkdir(parents=True, exist_ok=True)
    out_file.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    say(f"wrote {out_file}")
    if not args.quick and args.out is None:
        render()
    return 0


if __name__ == "__main__":
    sys.exit(main())
