"""fit-density's silent wrong answers (issue 28): constant values have no peak, a handful
of bootstrap replicates is no interval, the units of the values do not matter, and the CSV
file is read by a CSV parser."""

import csv
import io
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.errors import LctInputError
from lctgames.experiments.density import (
    density_data,
    fit_density,
    min_replicates,
    read_density,
)

SIZES = np.repeat([2.0, 5, 10, 20, 40], 4)


def peaked(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return 5 * SIZES**0.8 * np.exp(-0.05 * SIZES) * (1 + 0.05 * rng.standard_normal(SIZES.size))


@settings(max_examples=25, deadline=None)
@given(st.floats(-80, 80), st.booleans())
def test_constant_values_have_no_peak_at_any_scale(exponent, offset):
    # main: N* = 10.6 [10.6, 10.6] "in range" from b ~ 7e-6 and c ~ -6e-7 of noise
    value = 7.0 * 10.0**exponent
    fit = fit_density(density_data(SIZES, np.full(SIZES.size, value)), offset=offset,
                      bootstrap=min_replicates(0.95), seed=1)  # fmt: skip
    assert fit.flat and math.isnan(fit.n_star) and math.isnan(fit.peak)
    assert fit.n_star_ci is None and fit.peak_ci is None and not fit.n_star_in_range
    assert fit.lack_of_fit.p_value == 1.0  # a constant fits exactly: not "F = inf, p = 0"


@settings(max_examples=15, deadline=None)
@given(st.floats(-80, 80))
def test_the_units_of_the_values_do_not_change_the_fit(exponent):
    # main: huge values overflowed the fit (N* = 3.6e10 and 33 lines of RuntimeWarning)
    k = 10.0**exponent
    base = fit_density(density_data(SIZES, peaked()), bootstrap=40, seed=2)
    got = fit_density(density_data(SIZES, peaked() * k), bootstrap=40, seed=2)
    assert not got.flat
    assert got.n_star == pytest.approx(base.n_star, rel=1e-6)
    assert got.n_star_ci == pytest.approx(base.n_star_ci, rel=1e-6)
    assert got.params["a"] == pytest.approx(base.params["a"] * k, rel=1e-6)
    assert got.params["b"] == pytest.approx(base.params["b"], rel=1e-6)


@given(st.floats(0.5, 0.999))
def test_min_replicates_is_the_least_b_with_a_replicate_in_each_tail(level):
    b = min_replicates(level)
    assert b * (1 - level) / 2 >= 1 - 1e-9
    assert (b - 1) * (1 - level) / 2 < 1 - 1e-9


def test_too_few_replicates_give_no_interval(cli, tmp_path):
    need = min_replicates(0.95)
    for b, has in [(1, False), (need - 1, False), (need, True)]:
        fit = fit_density(density_data(SIZES, peaked()), bootstrap=b, seed=3)
        assert (fit.ci is not None) == has and (fit.n_star_ci is not None) == has
    path = tmp_path / "d.csv"
    path.write_text(
        "size,value\n" + "".join(f"{s:g},{v:.17g}\n" for s, v in zip(SIZES, peaked(), strict=True))
    )
    code, out, err = cli("fit-density", path, "--bootstrap", 1)
    assert code == 0, err
    assert "too few for 95% intervals (at least 40" in out and "percentile bootstrap" not in out
    flat = tmp_path / "flat.csv"
    flat.write_text("size,value\n" + "".join(f"{s:g},3\n" for s in SIZES))
    code, out, err = cli("fit-density", flat, "--bootstrap", 0)
    assert code == 0, err
    assert "no peak (equal means)" in out and "no peak for" in out


LABEL = st.text(st.characters(blacklist_categories=("Cc", "Cs")), min_size=1, max_size=12).filter(
    lambda s: s.strip() == s
)  # the reader strips labels


@settings(max_examples=40, deadline=None)
@given(st.lists(LABEL, min_size=1, max_size=3, unique=True), st.sampled_from(["\n", "\r\n"]))
def test_csv_labels_read_as_the_csv_module_writes_them(tmp_path_factory, labels, newline):
    # main split the text with str.splitlines(): a U+2028 inside a cell split the row
    buf = io.StringIO(newline="")
    w = csv.writer(buf, lineterminator=newline)
    w.writerow(["size", "value", "series"])
    for label in labels:
        for s in (2, 5, 10, 20):
            w.writerow([s, s * 0.5 + 1, label])
    path = tmp_path_factory.mktemp("csv") / "d.csv"
    path.write_bytes(buf.getvalue().encode("utf-8"))
    data = read_density(path)
    assert list(dict.fromkeys(data.series.tolist())) == labels
    assert data.sizes.tolist() == [2, 5, 10, 20] * len(labels)


def test_a_line_break_inside_a_quoted_label_is_refused_by_line(tmp_path):
    path = tmp_path / "nl.csv"
    path.write_text('size,value,series\n2,1,"a\nb"\n5,2,x\n')
    with pytest.raises(LctInputError, match=r"nl.csv, line \d+, field 'series'.*line breaks"):
        read_density(path)
