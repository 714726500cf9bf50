"""Density-performance fits (lctgames.experiments.density): Hamann's Π(N) = a·N^b·e^(cN) (+ d).

Recovery is checked against tolerances derived from the sampling distribution of the
least-squares estimate: a sandwich covariance from a finite-difference Jacobian of Π at the
true parameters (independent of the module's parametrisation), with the delta method for
N* = −b/c.
"""

import doctest
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lctgames.experiments.density
from lctgames.errors import LctInputError
from lctgames.experiments.density import (
    best_size,
    density_data,
    density_from_cells,
    density_from_records,
    fit_density,
    fit_density_series,
    fit_sweep_cells,
    productivity,
    read_density,
)
from lctgames.sweep import parse_config, run_sweep

SIZES = np.array([2, 5, 10, 15, 20, 30, 40, 50, 60], dtype=float)


def truth(b, ratio, peak=50.0, n_max=60.0, d=0.0):
    """(a, b, c, d) with N* = ratio·n_max and Π(N*) − d = peak."""
    c = -b / (ratio * n_max)
    star = -b / c
    a = peak / (star**b * math.exp(c * star))
    return a, b, c, d


def sample(params, trials, rel=None, sd=None, seed=0):
    """Trials at every size of SIZES: multiplicative noise ``rel`` or additive ``sd``."""
    rng = np.random.default_rng(seed)
    n = np.repeat(SIZES, trials)
    mu = productivity(n, *params)
    if rel is not None:
        y = mu * (1 + rel * rng.standard_normal(n.size))
    else:
        y = mu + sd * rng.standard_normal(n.size)
    return n, y


def sandwich_se(params, trials, rel=None, sd=None):
    """Standard errors of (a, b, c[, d]) and N* of least squares over all trials."""
    n = np.repeat(SIZES, trials)
    p = np.array(params, dtype=float)
    k = len(p)
    J = np.empty((n.size, k))
    for i in range(k):
        h = 1e-6 * max(abs(p[i]), 1e-3)
        up, dn = p.copy(), p.copy()
        up[i] += h
        dn[i] -= h
        J[:, i] = (productivity(n, *up) - productivity(n, *dn)) / (2 * h)
    var = (rel * productivity(n, *p)) ** 2 if rel is not None else np.full(n.size, sd**2)
    bread = np.linalg.inv(J.T @ J)
    cov = bread @ (J.T * var) @ J @ bread
    b, c = p[1], p[2]
    grad = np.zeros(k)
    grad[1], grad[2] = -1 / c, b / c**2
    return np.sqrt(np.diag(cov)), float(np.sqrt(grad @ cov @ grad))


# ---------------------------------------------------------------------------------------
# The model


@given(st.floats(0.1, 10), st.floats(0.2, 4.0), st.floats(-2.0, -0.005), st.floats(-5, 5))
def test_best_size_is_the_maximum_of_the_model(a, b, c, d):
    star = best_size(b, c)
    grid = np.linspace(star * 0.5, star * 1.5, 20001)
    values = productivity(grid, a, b, c, d)
    assert abs(grid[np.argmax(values)] - star) <= 2 * (grid[1] - grid[0])
    assert productivity(star, a, b, c, d) >= values.max() - 1e-9 * abs(values.max())


def test_best_size_needs_a_peak():
    with pytest.raises(ValueError, match="b > 0 and c < 0"):
        best_size(1.0, 0.1)


@pytest.mark.parametrize(
    "params",
    [
        (3.0, 1.5, -0.05, 0.0),
        (1e-4, 3.0, -0.1, 0.0),  # tiny scale
        (200.0, 0.4, -0.002, 0.0),  # N* = 200, beyond the sizes
        (2.0, 2.0, -0.08, -7.0),  # with an offset
    ],
)
def test_noiseless_data_recovers_the_parameters_exactly(params):
    n = np.repeat(SIZES, 2)
    y = productivity(n, *params)
    offset = params[3] != 0.0
    fit = fit_density(n, y, offset=offset, bootstrap=0)
    got = [fit.params[k] for k in ("a", "b", "c", "d")[: 4 if offset else 3]]
    want = params[: 4 if offset else 3]
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-8)
    assert fit.n_star == pytest.approx(-params[1] / params[2], rel=1e-5)
    assert fit.r2 == pytest.approx(1.0, abs=1e-9)
    assert fit.rmse < 1e-6 * np.abs(y).max()
    assert fit.n_star_in_range == (SIZES[0] <= fit.n_star <= SIZES[-1])


def test_fit_equals_least_squares_over_all_trials_with_unequal_counts():
    # the module fits group means weighted by counts; an independent least-squares fit
    # over every trial in the natural parameters must land on the same minimum
    from scipy.optimize import least_squares

    rng = np.random.default_rng(9)
    counts = rng.integers(2, 15, SIZES.size)
    n = np.repeat(SIZES, counts)
    params = truth(1.3, 0.6)
    y = productivity(n, *params) * (1 + 0.08 * rng.standard_normal(n.size))
    fit = fit_density(n, y, bootstrap=0)
    ref = least_squares(lambda p: productivity(n, *p) - y, x0=params[:3], xtol=1e-14, ftol=1e-14)
    np.testing.assert_allclose([fit.params[k] for k in "abc"], ref.x, rtol=1e-4)
    assert np.sum(fit.residuals**2) <= 2 * ref.cost * (1 + 1e-9)
    np.testing.assert_array_equal(fit.group_counts, counts)


def test_units_of_group_size_do_not_matter():
    # Π(k·N) with c/k: the same law on rescaled sizes gives N* scaled by k, b unchanged
    n, y = sample(truth(1.5, 0.5), 6, rel=0.05, seed=3)
    f1 = fit_density(n, y, bootstrap=0)
    f2 = fit_density(n * 1000, y, bootstrap=0)
    assert f2.n_star == pytest.approx(1000 * f1.n_star, rel=1e-5)
    assert f2.params["b"] == pytest.approx(f1.params["b"], rel=1e-5)
    assert f2.rmse == pytest.approx(f1.rmse, rel=1e-6)


# ---------------------------------------------------------------------------------------
# Recovery from noisy curves, within derived tolerances


@given(
    b=st.floats(0.5, 3.0),
    ratio=st.floats(0.25, 1.2),
    seed=st.integers(0, 2**32 - 1),
)
def test_fit_recovers_parameters_and_best_size(b, ratio, seed):
    params = truth(b, ratio)
    trials, rel = 10, 0.05
    n, y = sample(params, trials, rel=rel, seed=seed)
    fit = fit_density(n, y, bootstrap=0)
    se, se_star = sandwich_se(params, trials, rel=rel)
    # 5 standard errors: a correct estimator fails this once in ~10^6 examples
    assert abs(fit.params["b"] - params[1]) < 5 * se[1]
    assert abs(fit.params["c"] - params[2]) < 5 * se[2]
    assert abs(fit.n_star - (-params[1] / params[2])) < 5 * se_star
    assert fit.at_bounds == ()


@given(
    b=st.floats(0.7, 2.5),
    ratio=st.floats(0.3, 0.9),
    d=st.floats(-10.0, 10.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_fit_with_offset_recovers_parameters_and_best_size(b, ratio, d, seed):
    params = truth(b, ratio, d=d)
    trials, sd = 10, 1.0
    n, y = sample(params, trials, sd=sd, seed=seed)
    fit = fit_density(n, y, offset=True, bootstrap=0)
    se, se_star = sandwich_se(params, trials, sd=sd)
    assert abs(fit.params["d"] - d) < 5 * se[3]
    assert abs(fit.params["b"] - params[1]) < 5 * se[1]
    assert abs(fit.n_star - (-params[1] / params[2])) < 5 * se_star


@pytest.mark.parametrize("b, ratio", [(1.5, 0.5), (0.8, 1.0), (2.5, 0.3)])
def test_bootstrap_spread_matches_the_sampling_error(b, ratio):
    params = truth(b, ratio)
    trials, rel = 10, 0.05
    n, y = sample(params, trials, rel=rel, seed=11)
    fit = fit_density(n, y, bootstrap=300, seed=5)
    _, se_star = sandwich_se(params, trials, rel=rel)
    stars = -fit.boot_params[:, 1] / fit.boot_params[:, 2]
    assert fit.boot_failed == 0 and len(stars) == 300
    # resampling 10 trials per size shrinks the spread by sqrt(9/10); B = 300 adds ~4 %
    assert 0.7 < stars.std(ddof=1) / se_star < 1.4
    lo, hi = fit.n_star_ci
    assert lo < fit.n_star < hi
    assert hi - lo == pytest.approx(2 * 1.96 * se_star, rel=0.45)
    for k, (lo, hi) in fit.ci.items():
        assert lo <= fit.params[k] <= hi, k


def test_bootstrap_intervals_cover_the_truth():
    params = truth(1.2, 0.6)
    star = -params[1] / params[2]
    covered = 0
    for rep in range(30):
        n, y = sample(params, 6, rel=0.06, seed=100 + rep)
        fit = fit_density(n, y, bootstrap=80, seed=rep)
        covered += fit.n_star_ci[0] <= star <= fit.n_star_ci[1]
    # nominal 95 %: 24 or fewer of 30 has probability < 1 % even at 88 % coverage
    assert covered >= 25


def test_band_brackets_the_fit_and_narrows_with_more_trials():
    params = truth(1.5, 0.5)
    widths = []
    for trials in (4, 16):
        n, y = sample(params, trials, rel=0.05, seed=2)
        fit = fit_density(n, y, bootstrap=150, seed=1)
        x = np.linspace(2, 60, 30)
        lo, hi = fit.band(x)
        assert np.all(lo <= fit.predict(x) + 1e-9) and np.all(fit.predict(x) <= hi + 1e-9)
        widths.append(np.mean(hi - lo))
    assert widths[1] < 0.75 * widths[0]


def test_goodness_of_fit_flags_a_wrong_shape():
    # a U-shaped curve is no Π(N): the lack-of-fit test rejects it, a true Π(N) passes
    rng = np.random.default_rng(4)
    n = np.repeat(SIZES, 8)
    bad = 20 + 0.04 * (n - 30) ** 2 + rng.normal(0, 0.5, n.size)
    fit = fit_density(n, bad, bootstrap=0)
    assert fit.lack_of_fit.p_value < 1e-6 and fit.max_abs_z > 5
    good = fit_density(*sample(truth(1.5, 0.5), 8, rel=0.05, seed=4), bootstrap=0)
    assert good.lack_of_fit.p_value > 1e-3
    assert good.lack_of_fit.df_lof == len(SIZES) - 3
    assert good.lack_of_fit.df_pe == len(SIZES) * 7
    # the sums of squares decompose: pure error + lack of fit = residual sum of squares
    lof = good.lack_of_fit
    assert lof.ss_pe + lof.ss_lof == pytest.approx(np.sum(good.residuals**2), rel=1e-9)
    assert 0 < good.r2 < good.r2_means <= 1


def test_monotone_data_puts_c_at_its_bound_and_leaves_n_star_unidentified():
    n = np.repeat(SIZES, 5)
    rng = np.random.default_rng(0)
    y = 2.0 * n**0.7 * (1 + 0.03 * rng.standard_normal(n.size))  # no interference at all
    fit = fit_density(n, y, bootstrap=40, seed=0)
    assert "c" in fit.at_bounds
    assert fit.n_star == math.inf and not fit.n_star_in_range
    assert fit.params["b"] == pytest.approx(0.7, abs=0.1)


# ---------------------------------------------------------------------------------------
# Reproducibility


def test_same_seed_same_bootstrap_other_seed_other_bootstrap():
    n, y = sample(truth(1.5, 0.5), 5, rel=0.05, seed=1)
    f1 = fit_density(n, y, bootstrap=50, seed=7)
    f2 = fit_density(n, y, bootstrap=50, seed=7)
    f3 = fit_density(n, y, bootstrap=50, seed=8)
    np.testing.assert_array_equal(f1.boot_params, f2.boot_params)
    assert f1.n_star_ci == f2.n_star_ci and f1.seed == 7
    assert not np.array_equal(f1.boot_params, f3.boot_params)
    assert f1.params == f3.params  # the point fit does not use the seed


def test_series_seeds_do_not_depend_on_the_other_series():
    n1, y1 = sample(truth(1.5, 0.5), 4, rel=0.05, seed=1)
    n2, y2 = sample(truth(1.0, 0.8), 4, rel=0.05, seed=2)
    both = density_data(
        np.r_[n2, n1], np.r_[y2, y1], ["q"] * n2.size + ["p"] * n1.size, series_field="sel"
    )
    alone = density_data(n1, y1, ["p"] * n1.size)
    fits = fit_density_series(both, bootstrap=30, seed=3)
    assert list(fits) == ["q", "p"]
    solo = fit_density_series(alone, bootstrap=30, seed=3)["p"]
    np.testing.assert_array_equal(fits["p"].boot_params, solo.boot_params)
    assert fits["p"].series == "p" and fits["q"].n_star != fits["p"].n_star


# ---------------------------------------------------------------------------------------
# Bad data


def test_too_few_distinct_sizes_is_rejected():
    n = np.repeat([2.0, 5.0, 10.0], 4)
    with pytest.raises(LctInputError, match=r"3 distinct group size.*needs at least 4"):
        fit_density(n, productivity(n, 1, 1, -0.1), bootstrap=0)
    n = np.repeat([2.0, 5.0, 10.0, 20.0], 4)
    fit_density(n, productivity(n, 1, 1, -0.1), bootstrap=0)  # 4 sizes: enough
    with pytest.raises(LctInputError, match=r"4 distinct group size.*4 parameters.*at least 5"):
        fit_density(n, productivity(n, 1, 1, -0.1), offset=True, bootstrap=0)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda n, y: (n, np.where(np.arange(y.size) == 2, -1.0, y)), r"row 2.*negative"),
        (lambda n, y: (n, np.where(n == 5, 0.0, y)), r"group size 5: mean performance 0"),
        (lambda n, y: (n, np.where(np.arange(y.size) == 3, np.nan, y)), r"row 3.*finite"),
        (lambda n, y: (n, np.where(np.arange(y.size) == 4, np.inf, y)), r"row 4.*finite"),
        (lambda n, y: (np.where(n == 2, 0.0, n), y), r"row 0, field 'sizes'.*positive"),
        (lambda n, y: (np.where(n == 2, -2.0, n), y), r"positive finite"),
        (lambda n, y: (n, y[:-1]), r"differ in length \(36 vs 35\)"),
        (lambda n, y: ([], []), r"no observations"),
        (lambda n, y: (n.reshape(-1, 4), y), r"one-dimensional"),
    ],
)
def test_bad_values_are_rejected_with_row_and_field(change, message):
    n, y = sample(truth(1.5, 0.5), 4, rel=0.05)
    n, y = change(n, y)
    with pytest.raises(LctInputError, match=message):
        fit_density(n, y, bootstrap=0)


def test_offset_accepts_non_positive_values():
    params = truth(1.5, 0.5, peak=10.0, d=-8.0)
    n, y = sample(params, 5, sd=0.3, seed=1)
    assert (y < 0).any()
    fit = fit_density(n, y, offset=True, bootstrap=0)
    assert fit.params["d"] == pytest.approx(-8.0, abs=1.0)


def test_bootstrap_needs_replicate_trials():
    n = SIZES.copy()
    y = productivity(n, 2.0, 1.5, -0.05)
    with pytest.raises(LctInputError, match=r"group size 2 has 1 trial.*at least 2"):
        fit_density(n, y, bootstrap=10)
    fit = fit_density(n, y, bootstrap=0)
    assert fit.ci is None and fit.lack_of_fit is None and fit.n_star_ci is None


@pytest.mark.parametrize(
    "kw, message", [({"bootstrap": -1}, "bootstrap"), ({"level": 1.5}, "level")]
)
def test_bad_options_are_rejected(kw, message):
    n, y = sample(truth(1.5, 0.5), 3, rel=0.05)
    with pytest.raises(LctInputError, match=message):
        fit_density(n, y, **kw)


# ---------------------------------------------------------------------------------------
# Files


def write_csv(path, n, y, series=None, extra=""):
    lines = ["series,size,value" if series is not None else "size,value"]
    for i in range(len(n)):
        pre = f"{series[i]}," if series is not None else ""
        lines.append(f"{pre}{n[i]:g},{float(y[i])!r}")
    path.write_text("\n".join(lines) + "\n" + extra)
    return path


def test_csv_errors_name_file_line_and_field(tmp_path):
    n, y = sample(truth(1.5, 0.5), 3, rel=0.05)
    path = write_csv(tmp_path / "d.csv", n, y)
    text = path.read_text().splitlines()
    text[3] = "10,abc"
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(LctInputError, match=r"d\.csv, line 4, field 'value': not a number"):
        read_density(path)
    text[3] = "10,-4"
    path.write_text("\n".join(text) + "\n")
    data = read_density(path)
    with pytest.raises(LctInputError, match=r"d\.csv, line 4, field 'value'.*negative"):
        fit_density(data, bootstrap=0)
    text[3] = "0,4"
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(LctInputError, match=r"d\.csv, line 4, field 'size'"):
        read_density(path)
    with pytest.raises(LctInputError, match=r"line 1: no column 'robots'"):
        read_density(path, size="robots")


def test_records_errors_name_record_trial_and_field(tmp_path):
    recs = [
        {"task": "forage", "params": {"agents": k, "selector": "ei"}, "seed": k,
         "result": {"delivered": [k, k + 1, None]}}
        for k in (3, 5)
    ]  # fmt: skip
    with pytest.raises(
        LctInputError, match=r"record 1, trial 3, field 'result\.delivered': missing value"
    ):
        density_from_records(recs)
    with pytest.raises(LctInputError, match=r"no size field 'robots'.*params\.agents"):
        density_from_records(recs, size="robots")
    other = [{"task": "check", "params": {"agents": 2}, "seed": 1, "result": {"regret": 0.1}}]
    with pytest.raises(LctInputError, match="name the size and the value fields"):
        density_from_records(other)
    data = density_from_records(other, size="agents", value="regret")
    assert data.series_names == ["all"] and data.value_field == "result.regret"
    # a sweep with the selector left at the task's default has no selector field
    plain = [{"task": "maze", "params": {"agents": k}, "seed": 1, "result": {"goals": [1.0]}}
             for k in (2, 4)]  # fmt: skip
    data = density_from_records(plain)
    assert data.series_names == ["all"] and data.series_field is None
    with pytest.raises(LctInputError, match="no series field 'learner'"):
        density_from_records(plain, series="learner")


def sweep_records(sizes, selectors, minutes=(20.0,), trials=4, seed=0):
    rng = np.random.default_rng(seed)
    recs = []
    for m in minutes:
        for sel, (b, ratio) in selectors.items():
            params = truth(b, ratio, peak=m)
            for n in sizes:
                mu = productivity(n, *params)
                vals = (mu * (1 + 0.05 * rng.standard_normal(trials))).tolist()
                recs.append(
                    {"task": "forage", "params": {"agents": n, "selector": sel, "minutes": m},
                     "replicate": 0, "seed": 1, "result": {"delivered": vals}}
                )  # fmt: skip
    return recs


def test_records_pool_trials_and_split_series_by_varying_axes():
    recs = sweep_records([2, 5, 10, 20, 40, 60], {"ei": (1.5, 0.5), "rnd": (1.0, 0.8)})
    data = density_from_records(recs)
    assert data.series_names == ["ei", "rnd"] and len(data) == 2 * 6 * 4
    assert data.size_field == "params.agents" and data.notes == ()
    recs = sweep_records([2, 5, 10, 20, 40, 60], {"ei": (1.5, 0.5)}, minutes=(5.0, 20.0))
    data = density_from_records(recs)
    assert data.series_names == ["ei, minutes=5.0", "ei, minutes=20.0"]
    assert "minutes" in data.notes[0]
    fits = fit_density_series(data, bootstrap=0)
    assert fits["ei, minutes=20.0"].peak == pytest.approx(20, rel=0.1)
    assert fits["ei, minutes=5.0"].peak == pytest.approx(5, rel=0.1)


def test_real_maze_sweep_records_are_read(tmp_path):
    cfg = parse_config(
        {
            "task": "maze",
            "seed": 1,
            "fixed": {"steps": 120, "trials": 3},
            "grid": {"agents": [2, 4, 6, 8], "selector": ["rnd", "msl1"]},
        }
    )
    out = tmp_path / "maze.jsonl"
    run_sweep(cfg, out=out, workers=0, log=lambda m: None)
    data = read_density(out)
    assert data.size_field == "params.agents" and data.value_field == "result.goals"
    assert data.series_names == ["rnd", "msl1"] and len(data) == 2 * 4 * 3
    fits = fit_density_series(data, bootstrap=20, seed=1)
    for fit in fits.values():
        assert np.all(np.isfinite(fit.group_means)) and fit.rmse >= 0
        assert list(fit.group_sizes) == [2, 4, 6, 8] and set(fit.group_counts) == {3}


# ---------------------------------------------------------------------------------------
# Result object, plots, docs


def test_result_records_how_it_was_made_and_is_json_ready():
    n, y = sample(truth(1.5, 0.5), 4, rel=0.05)
    fit = fit_density(n, y, bootstrap=20, seed=2, level=0.9)
    d = json.loads(json.dumps(fit.to_dict(trials=True), allow_nan=False))
    assert d["bootstrap"] == 20 and d["seed"] == 2 and d["level"] == 0.9
    assert "curve_fit" in d["method"] and d["model"] == "a*N^b*exp(c*N)"
    assert len(d["groups"]) == len(SIZES) and len(d["trial_residuals"]) == len(y)
    for g in d["groups"]:
        assert g["fitted"] == pytest.approx(float(fit.predict(g["size"])))
    with pytest.raises(AttributeError):
        fit.seed = 3  # frozen


def test_plots_label_band_and_bars(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from lctgames.figures.overlaps import legend_overlaps
    from lctgames.figures.plotting import (  # matplotlib: after the backend is chosen
        density_fit_figure,
        density_overlay,
        paper_style,
    )

    fits = {
        s: fit_density(*sample(truth(b, r), 4, rel=0.05, seed=i), bootstrap=30, series=s)
        for i, (s, b, r) in enumerate([("ei", 1.5, 0.5), ("rnd", 1.0, 0.9)])
    }
    with paper_style():
        fig = density_fit_figure(fits, xlabel="robots", ylabel="pucks")
        top, bottom = fig.axes
        texts = [t.get_text() for t in top.get_legend().get_texts()]
        assert {"ei", "rnd", "mean ± s.e.", "95% bootstrap band"} <= set(texts)
        assert bottom.get_ylabel() == "mean − fit" and bottom.get_xlabel() == "robots"
        fig.savefig(tmp_path / "f.png")

        # six selectors fill the panel: the legend sits beside the curves, not on them
        # (inside the axes, as before, it covered one of them)
        shapes = [(1.5, 0.5), (1.0, 0.9), (2.0, 0.3), (0.8, 0.7), (1.2, 0.2), (1.8, 0.8)]
        many = {
            f"s{i}": fit_density(
                *sample(truth(b, r), 4, rel=0.05, seed=i), bootstrap=10, series=f"s{i}"
            )  # fmt: skip
            for i, (b, r) in enumerate(shapes)
        }
        crowded = density_fit_figure(many, xlabel="robots", ylabel="pucks")
        crowded.canvas.draw()
        assert legend_overlaps(crowded) == []
        import matplotlib.pyplot as plt

        fig2, ax = plt.subplots()
        line = density_overlay(ax, fits["ei"], points=False, label="EI fit")
        assert line.get_label() == "EI fit" and not ax.containers[1:]
        plt.close(fig2)
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"


def test_docstring_examples():
    failures, tried = doctest.testmod(lctgames.experiments.density)
    assert tried > 0 and failures == 0


# ---------------------------------------------------------------------------------------
# CLI


@pytest.fixture
def csv_file(tmp_path):
    n1, y1 = sample(truth(1.5, 0.5), 4, rel=0.05, seed=1)
    n2, y2 = sample(truth(1.0, 0.9), 4, rel=0.05, seed=2)
    series = ["ei"] * n1.size + ["rnd"] * n2.size
    return write_csv(tmp_path / "perf.csv", np.r_[n1, n2], np.r_[y1, y2], series)


def test_cli_table_json_and_plot(cli, csv_file, tmp_path):
    code, out, err = cli("fit-density", csv_file, "--bootstrap", "40", "--seed", "1")
    assert code == 0, err
    assert "N*" in out and "R2 means" in out
    rows = {line.split()[0]: line for line in out.splitlines() if line.startswith(("ei", "rnd"))}
    assert set(rows) == {"ei", "rnd"}
    plot = tmp_path / "fit.png"
    code, out, err = cli(
        "fit-density", csv_file, "--bootstrap", "40", "--seed", "1", "--json", "--plot", plot
    )
    assert code == 0, err
    d = json.loads(out)
    assert [f["series"] for f in d["fits"]] == ["ei", "rnd"]
    ei = d["fits"][0]
    assert ei["n_star"] == pytest.approx(30, rel=0.1)
    assert ei["n_star_ci"][0] < ei["n_star"] < ei["n_star_ci"][1]
    assert d["bootstrap"] == 40 and d["seed"] == 1 and set(ei["params"]) == {"a", "b", "c"}
    assert plot.read_bytes()[:4] == b"\x89PNG"
    # same seed, same numbers
    code, again, _ = cli("fit-density", csv_file, "--bootstrap", "40", "--seed", "1", "--json")
    assert json.loads(again)["fits"] == d["fits"]
    code, out, _ = cli("fit-density", csv_file, "--bootstrap", "0", "--series", "", "--json")
    assert code == 0 and [f["series"] for f in json.loads(out)["fits"]] == ["all"]


def test_cli_reads_sweep_records_with_field_options(cli, tmp_path):
    recs = sweep_records([2, 5, 10, 20, 40, 60], {"ei": (1.5, 0.5), "rnd": (1.0, 0.8)})
    path = tmp_path / "r.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in recs))
    code, out, err = cli("fit-density", path, "--bootstrap", "0", "--offset", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["size_field"] == "params.agents" and d["value_field"] == "result.delivered"
    assert set(d["fits"][0]["params"]) == {"a", "b", "c", "d"}
    code, out, err = cli("fit-density", path, "--bootstrap", "0", "--series", "minutes")
    assert code == 0 and "20.0" in out


@pytest.mark.parametrize(
    "setup, args, message",
    [
        ("few", [], "distinct group size"),
        ("negative", [], "negative"),
        ("ok", ["--plot", "x.txt"], "expected a .png"),
        ("ok", ["--level", "2"], "--level"),
        ("ok", ["--size", "robots"], "no column 'robots'"),
        ("missing", [], "no such file"),
        ("ok", ["--series", "a,b"], "one series column"),
        ("ok", ["--bootstrap", "-1"], "--bootstrap: expected an integer >= 0"),
        ("ok", ["--bootstrap", "1e12"], "--bootstrap 1000000000000 over 1 series: needs about"),
        ("ok", ["--level", "nan"], "--level: expected a finite number"),
        ("ok", ["--seed", "-3"], "--seed: expected an integer >= 0"),
    ],
)
def test_cli_errors_are_one_line_exit_2(cli, tmp_path, setup, args, message):
    n, y = sample(truth(1.5, 0.5), 3, rel=0.05)
    path = tmp_path / "d.csv"
    if setup == "few":
        keep = n <= 5
        write_csv(path, n[keep], y[keep])
    elif setup == "negative":
        write_csv(path, n, np.where(np.arange(y.size) == 5, -1.0, y))
    elif setup == "ok":
        write_csv(path, n, y)
    code, out, err = cli("fit-density", path, "--bootstrap", "5", *args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and message in err, err
    assert "Traceback" not in err


def test_sweep_cells_are_fitted_per_series_like_records():
    """In-memory sweep cells ({(size, series): summary}) give the same fits as the
    equivalent observations, and a series the law cannot describe is skipped or refused."""

    n, y = sample(truth(1.5, 0.5), trials=4, rel=0.03, seed=3)
    cells = {}
    for size in SIZES:
        cells[size, "good"] = {"delivered": y[n == size].tolist()}
        cells[size, "flat0"] = {"delivered": [0.0, 0.0]}  # a zero mean: no positive law
    data = density_from_cells(cells, "delivered")
    assert data.series_names == ["good", "flat0"] and len(data) == len(y) + 2 * len(SIZES)
    assert data.rows[1] == "cell (2.0, good), trial 2"
    direct = fit_density_series(data.select("good"), bootstrap=40, seed=5)["good"]
    with pytest.warns(UserWarning, match="no density fit for 'flat0'"):
        fits = fit_sweep_cells(cells, "delivered", bootstrap=40, seed=5, skip_bad=True)
    assert list(fits) == ["good"]
    assert fits["good"].n_star == direct.n_star
    np.testing.assert_array_equal(fits["good"].boot_params, direct.boot_params)
    assert abs(fits["good"].n_star - 30.0) < 3.0
    with pytest.raises(LctInputError, match="flat0"):
        fit_sweep_cells(cells, "delivered", bootstrap=0)
    with pytest.raises(LctInputError, match="no field 'goals'"):
        density_from_cells(cells, "goals")
    with pytest.raises(LctInputError, match=r"cell \(2.0, bad\), trial 1, field 'goals'"):
        density_from_cells({(2.0, "bad"): {"goals": [float("nan")]}}, "goals")
