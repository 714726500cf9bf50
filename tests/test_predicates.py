"""The predicate language of claims: statistics against scipy, operators on results with
known answers, three-valued logic, expressions and their refusals."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from lctgames.errors import LctInputError
from lctgames.experiments.claim_data import (
    Expression,
    Filter,
    correlation_interval,
    mean_interval,
    ratio_interval,
    rows_of,
    welch_interval,
    wilson_interval,
)
from lctgames.experiments.predicates import kleene_all, kleene_any, parse_predicate

samples = st.lists(
    st.floats(-100, 100, allow_nan=False, allow_infinity=False), min_size=3, max_size=30
).filter(lambda x: np.ptp(x) > 1e-3)


@given(samples, samples, st.sampled_from([0.9, 0.95, 0.99]))
def test_welch_matches_scipy(a, b, conf):
    a, b = np.array(a), np.array(b)
    d, (lo, hi), p = welch_interval(a, b, conf)
    ref = stats.ttest_ind(a, b, equal_var=False, alternative="greater")
    ci = stats.ttest_ind(a, b, equal_var=False).confidence_interval(conf)
    assert d == pytest.approx(a.mean() - b.mean(), abs=1e-9)
    assert p == pytest.approx(ref.pvalue, rel=1e-6, abs=1e-12)
    assert (lo, hi) == pytest.approx((ci.low, ci.high), rel=1e-6, abs=1e-9)


@given(samples, st.sampled_from([0.9, 0.95]))
def test_mean_interval_matches_scipy(x, conf):
    x = np.array(x)
    m, (lo, hi) = mean_interval(x, conf)
    ref = stats.t.interval(conf, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    assert m == pytest.approx(x.mean())
    assert (lo, hi) == pytest.approx(ref, rel=1e-7, abs=1e-9)


def test_intervals_of_constant_and_tiny_samples():
    assert welch_interval(np.array([2.0, 2.0]), np.array([1.0, 1.0]))[1] == (1.0, 1.0)
    assert math.isnan(welch_interval(np.array([1.0]), np.array([1.0, 2.0]))[1][0])
    assert mean_interval(np.array([3.0, 3.0, 3.0]))[1] == (3.0, 3.0)
    assert math.isnan(mean_interval(np.array([3.0]))[1][0])
    assert ratio_interval(np.array([2.0, 2.0]), np.array([1.0, 1.0]))[1] == (2.0, 2.0)
    assert math.isnan(ratio_interval(np.array([-1.0, 1.0]), np.array([1.0, 2.0]))[0])


def test_ratio_interval_covers_the_true_ratio():
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(400):
        a, b = rng.normal(20, 3, 15), rng.normal(10, 2, 12)
        r, (lo, hi) = ratio_interval(a, b)
        assert lo < r < hi
        hits += lo < 2.0 < hi
    assert 0.91 < hits / 400 < 0.99  # nominal 95%


def test_wilson_interval_known_values():
    # Wilson (1927) score interval, e.g. Newcombe (1998) Table I: 8/10 -> 0.4902, 0.9433
    p, (lo, hi) = wilson_interval(8, 10)
    assert (p, round(lo, 4), round(hi, 4)) == (0.8, 0.4902, 0.9433)
    assert wilson_interval(0, 5)[1][0] == 0.0 and wilson_interval(5, 5)[1][1] == 1.0


@given(samples, st.integers(0, 1000))
def test_correlations_match_scipy(x, seed):
    x = np.array(x)
    y = x * np.random.default_rng(seed).normal(1, 0.5) + np.random.default_rng(seed).normal(
        0, 5, len(x)
    )
    if np.ptp(y) < 1e-9 or len(np.unique(x)) < 3:
        return
    r, (lo, hi), p = correlation_interval(x, y, "pearson")
    ref = stats.pearsonr(x, y)
    assert r == pytest.approx(ref.statistic, abs=1e-9)
    assert p == pytest.approx(ref.pvalue, rel=1e-5, abs=1e-12)
    if len(x) > 3 and abs(r) < 1:
        assert lo <= r <= hi
    rs, _, ps = correlation_interval(x, y, "spearman")
    ref = stats.spearmanr(x, y)
    assert rs == pytest.approx(ref.statistic, abs=1e-9)
    assert ps == pytest.approx(ref.pvalue, rel=1e-5, abs=1e-12)


def test_kleene_logic_truth_tables():
    V = ("holds", "fails", "inconclusive")
    for a in V:
        for b in V:
            all_ = kleene_all([a, b])
            any_ = kleene_any([a, b])
            assert all_ == ("fails" if "fails" in (a, b) else "holds" if a == b == "holds"
                            else "inconclusive")  # fmt: skip
            assert any_ == ("holds" if "holds" in (a, b) else "fails" if a == b == "fails"
                            else "inconclusive")  # fmt: skip
    assert kleene_all([]) == kleene_any([]) == "inconclusive"


# --------------------------------------------------------------------------- expressions


def test_expressions_evaluate_per_trial_values():
    row = {
        "dead": [1, 3, 5],
        "agents": 10,
        "steps": [[10, 20, 30], [40, 50, 60]],
        "share": {"noise": 0.25, "repel": 0.75},
        "verdict": "converged",
        "mix": [0.6, 0.4],
        "nan": [1.0, None],
    }
    ev = lambda text: Expression.parse(text, "where")(row, "where")  # noqa: E731
    assert ev("1 - dead / agents").tolist() == [0.9, 0.7, 0.5]
    assert ev("mean(steps[:, 1:], 1)").tolist() == [25.0, 55.0]
    assert ev("steps[:, 0]").tolist() == [10.0, 40.0]
    assert ev("share['repel'] - share['noise']") == 0.5
    assert bool(ev("verdict == 'converged'")) and not bool(ev("not verdict == 'converged'"))
    assert ev("mix[0]") == 0.6
    assert ev("max(dead) > 4 and agents >= 10")
    assert ev("std(dead)") == pytest.approx(2.0)
    assert np.isnan(ev("nan")[1])
    assert Expression.parse("a + mean(b)", "w").names == {"a", "b"}


@pytest.mark.parametrize(
    "text, what",
    [
        ("x.real", "Attribute"),
        ("__import__('os')", "Call"),
        ("mean(x, axis=1)", "Call"),
        ("lambda: 1", "Lambda"),
        ("[1, 2]", "List"),
        ("x if y else z", "IfExp"),
        ("x @ y", "BinOp"),
        ("1 +", "not an expression"),
        ("", "non-empty"),
    ],
)
def test_expressions_refuse_anything_else(text, what):
    with pytest.raises(LctInputError, match=what) as exc:
        Expression.parse(text, "claims.toml: claim 'x': key 'predicate.value'")
    assert str(exc.value).startswith("claims.toml: claim 'x': key 'predicate.value'")


def test_unknown_field_names_the_field():
    with pytest.raises(LctInputError, match="no field 'pucks'"):
        Expression.parse("pucks", "w")({"delivered": [1]}, "claim 'x'")


def test_filters():
    rows = [{"a": a, "s": s} for a in (3, 15, 45) for s in ("ei", "rnd", "noise")]
    assert len(Filter.parse({"a": {"ge": 15}}, "w")(rows)) == 6
    assert len(Filter.parse({"s": ["ei", "rnd"], "a": 3}, "w")(rows)) == 2
    assert len(Filter.parse({"s": {"not_in": ["ei"]}, "a": {"lt": 45, "ne": 3}}, "w")(rows)) == 2
    assert Filter.parse(None, "w")(rows) == rows
    with pytest.raises(LctInputError, match="w.a: bounds are"):
        Filter.parse({"a": {"over": 3}}, "w")


def test_an_extreme_filter_keeps_the_largest_value_present_after_the_other_conditions():
    rows = [{"a": a, "s": s} for a in (3, 15, 45) for s in ("ei", "rnd")]
    rows.append({"a": 99, "s": "noise"})
    largest = Filter.parse({"a": {"extreme": "max"}}, "w")
    assert {r["a"] for r in largest(rows)} == {99}
    # the other conditions first: among the ei rows the largest a is 45
    ei_largest = Filter.parse({"s": "ei", "a": {"extreme": "max"}}, "w")
    assert ei_largest(rows) == [{"a": 45, "s": "ei"}]
    smallest = Filter.parse({"a": {"extreme": "min"}}, "w")
    assert {r["a"] for r in smallest(rows[2:])} == {15}
    assert largest([{"s": "ei"}]) == []  # no row has the field
    assert "a = largest" in largest.text()
    for bad in ({"extreme": "biggest"}, {"extreme": "max", "ge": 3}):
        with pytest.raises(LctInputError, match="w.a: extreme is 'max' or 'min'"):
            Filter.parse({"a": bad}, "w")


def test_rows_of_records_and_unnesting():
    recs = [{"params": {"agents": [1, 2], "seed_like": 1}, "replicate": 0,
             "result": {"cells": [{"n_agents": 1, "v": [1.0]}, {"n_agents": 2, "v": [2.0]}],
                        "other": 5}}]  # fmt: skip
    rows = rows_of(recs, "cells")
    assert [r["n_agents"] for r in rows] == [1, 2] and rows[0]["other"] == 5
    plain = rows_of([{"params": {"selector": "acim:1,0"}, "result": {"selector": "ACIM"}}])
    assert plain[0]["selector"] == "acim:1,0"  # parameters win a name clash
    with pytest.raises(LctInputError, match="no list 'cells'"):
        rows_of([{"params": {}, "result": {}}], "cells")


# ---------------------------------------------------------------------------- operators


def _rows(groups: dict, key="g", field="x"):
    return [{key: k, field: list(v)} for k, v in groups.items()]


def P(**kw):
    return parse_predicate(kw, "predicate")


def test_compare_holds_fails_and_is_inconclusive():
    rng = np.random.default_rng(0)
    high, low = rng.normal(10, 1, 30), rng.normal(5, 1, 30)
    rows = _rows({"a": high, "b": low, "c": rng.normal(10, 1, 30)})
    gt = dict(op="compare", value="x", a={"g": "a"})
    assert P(**gt, b={"g": "b"}).evaluate(rows).verdict == "holds"
    assert P(**gt, b={"g": "b"}, below=0.0).evaluate(rows).verdict == "fails"
    assert P(**gt, b={"g": "c"}).evaluate(rows).verdict == "inconclusive"
    o = P(**gt, b={"g": "b"}, stat="ratio", above=1.5).evaluate(rows)
    assert o.verdict == "holds" and o.statistic == pytest.approx(high.mean() / low.mean())
    assert P(**gt, b={"g": "b"}, stat="ratio", above=2.5).evaluate(rows).verdict == "fails"
    # pick: a against the best of the others
    best = P(**gt, b={"g": ["b", "c"]}, pick="max", stat="ratio", above=0.9).evaluate(rows)
    assert "g=c" in best.label and best.verdict == "holds"
    assert "one-sided Welch p" in P(**gt, b={"g": "b"}).evaluate(rows).detail


def test_mean_and_share():
    rows = [{"x": [0.96, 0.98, 1.0, 0.99, 0.97]}]
    assert P(op="mean", value="x", above=0.95).evaluate(rows).verdict == "holds"
    assert P(op="mean", value="x", below=0.9).evaluate(rows).verdict == "fails"
    assert P(op="mean", value="x", within=[0.9, 1.1]).evaluate(rows).verdict == "holds"
    assert P(op="mean", value="x", within=[0.0, 0.5]).evaluate(rows).verdict == "fails"
    assert P(op="mean", value="x", within=[0.0, 0.975]).evaluate(rows).verdict == "inconclusive"
    many = [{"ok": [True] * 95 + [False] * 5}]
    o = P(op="share", value="ok", above=0.8).evaluate(many)
    assert o.verdict == "holds" and o.statistic == 0.95
    assert P(op="share", value="ok", above=0.96).evaluate(many).verdict == "inconclusive"


def test_peak_best_and_order():
    hump = {n: np.full(5, 100 - (n - 30) ** 2 / 10) + np.arange(5) for n in (5, 15, 30, 60)}
    rows = [{"agents": n, "x": list(v)} for n, v in hump.items()]
    o = P(op="peak", along="agents", value="x").evaluate(rows)
    assert o.verdict == "holds" and o.statistic == 30
    rising = [{"agents": n, "x": [n + 0.1 * k for k in range(5)]} for n in (5, 15, 30, 60)]
    assert P(op="peak", along="agents", value="x").evaluate(rising).verdict == "fails"
    rows = _rows({"m1": [5, 6, 5, 6], "m10": [3, 4, 3, 4], "m100": [1, 2, 1, 2]})
    lower = dict(op="best", by="g", value="x", better="lower")
    assert P(**lower, expect="m100").evaluate(rows).verdict == "holds"
    assert P(**lower, expect="m1").evaluate(rows).verdict == "fails"
    assert P(**lower, expect="m7").evaluate(rows).verdict == "inconclusive"
    assert (
        P(op="order", by="g", order=["m1", "m10", "m100"], value="x").evaluate(rows).verdict
        == "holds"
    )
    assert P(op="order", by="g", order=["m10", "m1"], value="x").evaluate(rows).verdict == "fails"


def test_for_each_quantifiers_and_logic():
    rows = [{"n": n, "g": g, "x": [v, v + 0.1, v - 0.1]}
            for n, vs in {1: (2, 1), 2: (2, 1), 3: (1, 2), 4: (2, 2.05)}.items()
            for g, v in zip("ab", vs, strict=True)]  # fmt: skip
    inner = dict(op="compare", value="x", a={"g": "a"}, b={"g": "b"})
    each = lambda q: P(op="for_each", param="n", quantifier=q, of=inner).evaluate(rows)  # noqa: E731
    assert each("all").verdict == "fails"  # n = 3 fails
    assert each("any").verdict == "holds"
    assert each(0.5).verdict == "holds" and each(0.75).verdict == "inconclusive"
    assert each(0.5).detail == "holds at 2, fails at 1 of 4"
    sub = P(op="for_each", param="n", where={"n": {"le": 2}}, of=inner).evaluate(rows)
    assert sub.verdict == "holds" and len(sub.parts) == 2
    assert P(op="not", of=inner, where={"n": 3}).evaluate(rows).verdict == "holds"
    both = P(op="all", where={"n": [1, 2]}, of=[inner, {**inner, "below": 0.0}]).evaluate(rows)
    assert both.verdict == "fails" and [p.verdict for p in both.parts] == ["holds", "fails"]
    assert P(op="all", of=[inner, {**inner, "below": 0.0}]).evaluate(rows).verdict == (
        "inconclusive"  # pooled over n the two groups are not told apart
    )


def test_correlation_within_groups():
    # across sizes diversity and performance rise together; within each size they oppose
    rows = []
    for n in (2, 4, 6, 8):
        for k, r in enumerate(("local", "global", "shaped")):
            rows.append({"n": n, "reward": r, "div": [n + k], "perf": [10 * n - 2 * k]})
    across = dict(op="correlation", x="div", y="perf", by=["reward", "n"])
    assert P(**across, above=0.0).evaluate(rows).verdict == "holds"
    within = P(**across, within="n", below=0.0).evaluate(rows)
    assert within.verdict == "holds" and within.statistic == pytest.approx(-1.0)


@pytest.mark.parametrize(
    "data, msg",
    [
        ({"op": "median", "value": "x"}, "predicate.op: unknown operator 'median'"),
        ({"op": "mean", "value": "x", "above": 1, "colour": 2}, "predicate.colour: unknown key"),
        ({"op": "mean", "value": "x", "above": 1, "below": 2}, "not both"),
        ({"op": "mean", "value": "x"}, "give 'above' or 'below'"),
        ({"op": "compare", "value": "x", "a": {"g": 1}}, "needs the filters 'a' and 'b'"),
        ({"op": "compare", "value": "x", "a": {"g": 1}, "b": {"g": 2}, "pick": "max"}, "pick"),
        ({"op": "mean", "value": "x", "above": "high"}, "predicate.above must be a finite number"),
        ({"op": "for_each", "param": "n", "quantifier": 2, "of": {}}, "quantifier"),
        ({"op": "all", "of": []}, "predicate.of must be a list"),
        ({"op": "all", "of": [{"op": "mean"}]}, r"predicate.of\[0\].value"),
        ({"op": "mean", "value": "x", "within": [2, 1]}, "within must be"),
        ({"op": "mean", "value": "x", "above": 1, "confidence": 1.5}, "confidence"),
        ("mean", "must be a table"),
    ],
)
def test_predicate_errors_name_the_key(data, msg):
    with pytest.raises(LctInputError, match=msg):
        parse_predicate(data, "predicate")


def test_one_sided_p_of_a_tie_without_spread_is_one():
    rows = [{"g": g, "x": [4000.0] * 5} for g in ("a", "b")]
    for side in ("above", "below"):
        o = P(op="compare", value="x", a={"g": "a"}, b={"g": "b"}, **{side: 0.0}).evaluate(rows)
        assert o.verdict == "inconclusive" and "one-sided Welch p 1," in o.detail
