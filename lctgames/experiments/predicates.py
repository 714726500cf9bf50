"""The predicate language of claims: tests on sweep records with a three-valued verdict.

A claim (:mod:`lctgames.experiments.claims`) says what its experiment must show as a
*predicate*, a TOML table with an ``op`` key, evaluated on the experiment's sweep records.
Every predicate gives an :class:`Outcome`: ``holds``, ``fails`` or ``inconclusive``, with
its statistic and confidence interval.  A test *holds* when the interval lies entirely on
the claimed side of its threshold, *fails* when it lies entirely on the other side, and is
*inconclusive* when it straddles it (or there are too few samples for an interval).
Combinations use Kleene's three-valued logic: ``all`` fails as soon as one part fails and
holds only when every part holds.

Rows
    Each record becomes one row: its parameters, its result fields and ``replicate``
    (``unnest = "cells"`` makes one row per element of that result list instead, the
    element's fields over the record's).  A *value* is an expression over a row's fields
    (``"delivered"``, ``"1 - dead / agents"``, ``"mean(episode_steps[:, 1:], 1)"``,
    ``"method_share['repel']"``, ``"verdict == 'converged'"``); a per-trial list gives one
    sample per trial, a scalar one sample per row, and a group's samples are those of its
    rows pooled (trials are independent simulations; :mod:`lctgames.sweep.summary` pools
    them the same way).  Expressions are parsed, never executed: numbers, strings, field
    names, arithmetic, comparisons, ``and``/``or``/``not``, indexing and slicing, and the
    functions of :data:`FUNCTIONS`.
Filters
    ``{selector = "ei", agents = {ge = 15}, fuel_model = ["motion", "distance"]}``: a
    value, a list of values, or bounds ``ge``, ``gt``, ``le``, ``lt``, ``ne`` and
    ``not_in`` (a list); ``{n_agents = {extreme = "max"}}`` keeps the rows of the largest
    value present (the largest team of whichever sizes the check ran), ``"min"`` the
    smallest.

Operators (``op``), each with ``value`` (the expression) where it compares numbers:

``compare``
    ``a`` against ``b`` (filters): ``stat = "diff"`` (mean(a) − mean(b), Welch interval)
    or ``"ratio"`` (mean(a) / mean(b), delta method on the log scale), claimed ``above``
    (default 0 for a difference, 1 for a ratio) or ``below`` a threshold.  ``pick = "max"``
    or ``"min"`` makes ``b`` the group of ``b``'s listed values with the highest (lowest)
    mean ("EI against the best other method").  The one-sided Welch p value is reported.
``mean``
    The mean of ``where``'s samples (Student t interval) ``above``, ``below`` or
    ``within = [lo, hi]``.
``share``
    The share of samples where a boolean ``value`` is true (Wilson interval), ``above`` or
    ``below`` a threshold.
``correlation``
    Spearman (default) or Pearson correlation of the group means of ``x`` and ``y`` over
    the groups of ``by`` (a list of fields), optionally centred ``within`` the groups of
    one field; Fisher-z interval; ``above`` or ``below``.
``peak``
    Along the field ``along``, the group with the highest mean is interior and
    significantly above both ends (holds), or at an end (fails).
``best``
    The group ``by = expect`` beats every other group of ``by`` (``better = "higher"``
    or ``"lower"``): Kleene ``all`` of the pairwise ``compare``.
``order``
    ``by``'s groups in the listed ``order`` from best to worst: ``all`` of the
    consecutive pairwise ``compare``.
``all``, ``any``, ``not``
    Of the predicates listed in ``of`` (``not``: one table).
``for_each``
    The predicate ``of`` in each group of the field ``param`` (after ``where``), with
    ``quantifier`` ``"all"`` (default), ``"any"`` or a share q in (0, 1] (holds when at
    least q of the groups hold, fails when more than 1 − q fail).

Every operator also takes ``where`` (a filter applied first) and ``confidence`` (of its
intervals; default 0.95, so a one-sided decision at 0.025).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from lctgames.errors import LctInputError
from lctgames.experiments.claim_data import (
    Expression,
    Filter,
    correlation_interval,
    group_samples,
    mean_interval,
    ratio_interval,
    values_of,
    welch_interval,
    wilson_interval,
)

__all__ = [
    "VERDICTS",
    "Outcome",
    "Predicate",
    "parse_predicate",
    "kleene_all",
    "kleene_any",
]

#: The three verdicts, in the order a report lists them.
VERDICTS = ("holds", "fails", "inconclusive")

# ---------------------------------------------------------------------------
# Outcomes and three-valued logic


@dataclass(frozen=True)
class Outcome:
    """The verdict of one predicate on a set of rows.

    Attributes
    ----------
    verdict : str
        ``"holds"``, ``"fails"`` or ``"inconclusive"``.
    statistic : float or None
        The number the verdict is read from (a difference, a ratio, a share...).
    ci : (float, float) or None
        Its confidence interval.
    label : str
        What was tested, in words (``"mean(ei) - mean(rnd), agents=15"``).
    detail : str
        The numbers behind the verdict in one line.
    parts : tuple of Outcome
        The outcomes a combination was made of.
    """

    verdict: str
    statistic: float | None = None
    ci: tuple[float, float] | None = None
    label: str = ""
    detail: str = ""
    parts: tuple[Outcome, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready (NaN as None)."""

        def num(v):
            return None if v is None or not math.isfinite(v) else float(v)

        out: dict[str, Any] = {
            "verdict": self.verdict,
            "statistic": num(self.statistic),
            "ci": None if self.ci is None else [num(self.ci[0]), num(self.ci[1])],
            "label": self.label,
            "detail": self.detail,
        }
        if self.parts:
            out["parts"] = [p.to_dict() for p in self.parts]
        return out

    @classmethod
    def from_dict(cls, data: Mapping) -> Outcome:
        """The inverse of :meth:`to_dict` (None as NaN)."""

        def num(v):
            return math.nan if v is None else float(v)

        ci = data.get("ci")
        return cls(
            verdict=str(data["verdict"]),
            statistic=None if data.get("statistic") is None else float(data["statistic"]),
            ci=None if ci is None else (num(ci[0]), num(ci[1])),
            label=str(data.get("label", "")),
            detail=str(data.get("detail", "")),
            parts=tuple(cls.from_dict(p) for p in data.get("parts", ())),
        )

    def lines(self, indent: str = "") -> list[str]:
        """The outcome and its parts as indented text lines."""
        head = f"{indent}{self.verdict}: {self.label}" + (
            f" ({self.detail})" if self.detail else ""
        )
        out = [head]
        for p in self.parts:
            out += p.lines(indent + "  ")
        return out


def kleene_all(verdicts: Sequence[str]) -> str:
    """Three-valued AND: fails if any fails, holds if all hold, else inconclusive."""
    if any(v == "fails" for v in verdicts):
        return "fails"
    if verdicts and all(v == "holds" for v in verdicts):
        return "holds"
    return "inconclusive"


def kleene_any(verdicts: Sequence[str]) -> str:
    """Three-valued OR: holds if any holds, fails if all fail, else inconclusive."""
    if any(v == "holds" for v in verdicts):
        return "holds"
    if verdicts and all(v == "fails" for v in verdicts):
        return "fails"
    return "inconclusive"


def _side(ci: tuple[float, float], threshold: float, above: bool) -> str:
    """holds / fails / inconclusive of "the statistic is above (below) threshold"."""
    lo, hi = ci
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "inconclusive"
    if above:
        return "holds" if lo > threshold else ("fails" if hi < threshold else "inconclusive")
    return "holds" if hi < threshold else ("fails" if lo > threshold else "inconclusive")


def _g(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "nan"
    return f"{x:.4g}"


def _ci_text(ci: tuple[float, float] | None, confidence: float) -> str:
    if ci is None:
        return ""
    return f" [{_g(ci[0])}, {_g(ci[1])}] ({confidence:.0%} CI)"


# ---------------------------------------------------------------------------
# Predicates


class Predicate:
    """A parsed predicate; :meth:`evaluate` gives its :class:`Outcome` on rows."""

    op = ""
    keys: tuple[str, ...] = ()
    where: Filter
    confidence: float
    label: str

    def evaluate(self, rows: Sequence[Mapping], context: str = "") -> Outcome:
        return self._evaluate(self.where(rows), context)

    def _evaluate(self, rows: Sequence[Mapping], context: str) -> Outcome:  # pragma: no cover
        raise NotImplementedError

    def filter_keys(self) -> set[str]:
        """The fields this predicate's filters name (checked against a task's parameters)."""
        return set(self.where.keys)


_COMMON = ("op", "where", "confidence", "label")


def _table(data: Any, where: str, keys: Sequence[str]) -> Mapping:
    if not isinstance(data, Mapping):
        raise LctInputError(f"{where} must be a table with an 'op' key, got {data!r:.60}")
    unknown = [k for k in data if k not in (*_COMMON, *keys)]
    if unknown:
        op = data.get("op")
        raise LctInputError(
            f"{where}.{unknown[0]}: unknown key of a {op!r} predicate; it takes "
            f"{', '.join((*_COMMON[1:], *keys))}"
        )
    return data


def _number(data: Mapping, key: str, where: str, default: float | None = None) -> float | None:
    v = data.get(key, default)
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise LctInputError(f"{where}.{key} must be a finite number, got {v!r}")
    return float(v)


def _side_of(data: Mapping, where: str, default_above: float | None) -> tuple[float, bool]:
    above, below = _number(data, "above", where), _number(data, "below", where)
    if above is not None and below is not None:
        raise LctInputError(f"{where}: give 'above' or 'below', not both")
    if below is not None:
        return below, False
    if above is None:
        if default_above is None:
            raise LctInputError(f"{where}: give 'above' or 'below' (the claimed side)")
        above = default_above
    return above, True


def _base(pred: Predicate, data: Mapping, where: str) -> None:
    pred.where = Filter.parse(data.get("where"), f"{where}.where")
    conf = _number(data, "confidence", where, 0.95)
    assert conf is not None
    if not 0.5 <= conf < 1:
        raise LctInputError(f"{where}.confidence must be in [0.5, 1), got {conf:g}")
    pred.confidence = conf
    pred.label = str(data.get("label", ""))


class _Compare(Predicate):
    op = "compare"
    keys = ("a", "b", "value", "stat", "above", "below", "pick")

    def __init__(self, data: Mapping, where: str):
        _base(self, data, where)
        self.a = Filter.parse(data.get("a"), f"{where}.a")
        self.b = Filter.parse(data.get("b"), f"{where}.b")
        if not self.a.conditions or not self.b.conditions:
            raise LctInputError(f"{where}: a 'compare' needs the filters 'a' and 'b'")
        self.value = Expression.parse(data.get("value"), f"{where}.value")
        self.stat = data.get("stat", "diff")
        if self.stat not in ("diff", "ratio"):
            raise LctInputError(f"{where}.stat must be 'diff' or 'ratio', got {self.stat!r}")
        self.threshold, self.above = _side_of(data, where, 0.0 if self.stat == "diff" else 1.0)
        self.pick = data.get("pick")
        if self.pick not in (None, "max", "min"):
            raise LctInputError(f"{where}.pick must be 'max' or 'min', got {self.pick!r}")
        if self.pick is not None and not any(isinstance(c, list) for _, c in self.b.conditions):
            raise LctInputError(f"{where}.pick needs a list of values in 'b' to pick from")
        self.where_text = where

    def filter_keys(self):
        return super().filter_keys() | set(self.a.keys) | set(self.b.keys)

    def _pick_b(self, rows, where) -> tuple[Filter, np.ndarray]:
        if self.pick is None:
            return self.b, group_samples(self.b(rows), self.value, where)
        key, choices = next((k, c) for k, c in self.b.conditions if isinstance(c, list))
        best: tuple[float, Filter, np.ndarray] | None = None
        for c in choices:
            f = Filter(tuple((k, c if k == key else v) for k, v in self.b.conditions))
            s = group_samples(f(rows), self.value, where)
            if s.size == 0:
                continue
            m = float(s.mean()) * (1 if self.pick == "max" else -1)
            if best is None or m > best[0]:
                best = (m, f, s)
        if best is None:
            return self.b, np.zeros(0)
        return best[1], best[2]

    def _evaluate(self, rows, context):
        where = f"{context}{self.where_text}"
        sa = group_samples(self.a(rows), self.value, where)
        fb, sb = self._pick_b(rows, where)
        name = f"{self.value.text}: {self.a.text()} vs {fb.text()}"
        sym = ">" if self.above else "<"
        if self.stat == "diff":
            d, ci, p = welch_interval(sa, sb, self.confidence)
            label = self.label or f"{name}, difference {sym} {_g(self.threshold)}"
            pside = p if self.above else welch_interval(sb, sa, self.confidence)[2]
            ptext = "< 1e-15" if math.isfinite(pside) and pside < 1e-15 else _g(pside)
            detail = (
                f"{_g(float(sa.mean()) if sa.size else None)} vs "
                f"{_g(float(sb.mean()) if sb.size else None)}, difference {_g(d)}"
                f"{_ci_text(ci, self.confidence)}, one-sided Welch p {ptext}, "
                f"n {sa.size}/{sb.size}"
            )
        else:
            d, ci = ratio_interval(sa, sb, self.confidence)
            label = self.label or f"{name}, ratio {sym} {_g(self.threshold)}"
            detail = (
                f"{_g(float(sa.mean()) if sa.size else None)} / "
                f"{_g(float(sb.mean()) if sb.size else None)} = {_g(d)}"
                f"{_ci_text(ci, self.confidence)}, n {sa.size}/{sb.size}"
            )
        return Outcome(_side(ci, self.threshold, self.above), d, ci, label, detail)


class _Mean(Predicate):
    op = "mean"
    keys = ("value", "above", "below", "within")

    def __init__(self, data, where):
        _base(self, data, where)
        self.value = Expression.parse(data.get("value"), f"{where}.value")
        within = data.get("within")
        if within is not None:
            ok = isinstance(within, list) and len(within) == 2
            ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in within)
            if not ok or within[0] > within[1]:
                raise LctInputError(f"{where}.within must be [low, high], got {within!r}")
            if "above" in data or "below" in data:
                raise LctInputError(f"{where}: give 'within' or 'above'/'below', not both")
            self.within = (float(within[0]), float(within[1]))
        else:
            self.within = None
            self.threshold, self.above = _side_of(data, where, None)
        self.where_text = where

    def _evaluate(self, rows, context):
        s = group_samples(rows, self.value, f"{context}{self.where_text}")
        m, ci = mean_interval(s, self.confidence)
        head = f"mean of {self.value.text}" + (
            f" ({self.where.text()})" if self.where.text() else ""
        )
        detail = f"{_g(m)}{_ci_text(ci, self.confidence)}, n {s.size}"
        if self.within is not None:
            lo, hi = self.within
            if not all(map(math.isfinite, ci)):
                verdict = "inconclusive"
            elif lo <= ci[0] and ci[1] <= hi:
                verdict = "holds"
            elif ci[1] < lo or ci[0] > hi:
                verdict = "fails"
            else:
                verdict = "inconclusive"
            label = self.label or f"{head} within [{_g(lo)}, {_g(hi)}]"
            return Outcome(verdict, m, ci, label, detail)
        sym = ">" if self.above else "<"
        label = self.label or f"{head} {sym} {_g(self.threshold)}"
        return Outcome(_side(ci, self.threshold, self.above), m, ci, label, detail)


class _Share(Predicate):
    op = "share"
    keys = ("value", "above", "below")

    def __init__(self, data, where):
        _base(self, data, where)
        self.value = Expression.parse(data.get("value"), f"{where}.value")
        self.threshold, self.above = _side_of(data, where, None)
        self.where_text = where

    def _evaluate(self, rows, context):
        s = group_samples(rows, self.value, f"{context}{self.where_text}")
        k = int(np.count_nonzero(s))
        p, ci = wilson_interval(k, s.size, self.confidence)
        sym = ">" if self.above else "<"
        label = self.label or f"share of {self.value.text} {sym} {_g(self.threshold)}"
        detail = f"{k} of {s.size} = {_g(p)}{_ci_text(ci, self.confidence)}"
        return Outcome(_side(ci, self.threshold, self.above), p, ci, label, detail)


class _Correlation(Predicate):
    op = "correlation"
    keys = ("x", "y", "by", "within", "method", "above", "below")

    def __init__(self, data, where):
        _base(self, data, where)
        self.x = Expression.parse(data.get("x"), f"{where}.x")
        self.y = Expression.parse(data.get("y"), f"{where}.y")
        by = data.get("by")
        if not isinstance(by, list) or not by or not all(isinstance(b, str) for b in by):
            raise LctInputError(f"{where}.by must be a list of field names, got {by!r}")
        self.by = tuple(by)
        self.within = data.get("within")
        if self.within is not None and self.within not in self.by:
            raise LctInputError(f"{where}.within must be one of 'by' ({', '.join(by)})")
        self.method = data.get("method", "spearman")
        if self.method not in ("spearman", "pearson"):
            raise LctInputError(f"{where}.method must be 'spearman' or 'pearson'")
        self.threshold, self.above = _side_of(data, where, None)
        self.where_text = where

    def _evaluate(self, rows, context):
        where = f"{context}{self.where_text}"
        groups: dict[tuple, list] = {}
        for r in rows:
            groups.setdefault(tuple(r.get(b) for b in self.by), []).append(r)
        keys = sorted(groups, key=repr)
        mx = np.array([group_samples(groups[k], self.x, where).mean() for k in keys])
        my = np.array([group_samples(groups[k], self.y, where).mean() for k in keys])
        if self.within is not None:
            j = self.by.index(self.within)
            for v in {k[j] for k in keys}:
                m = np.array([k[j] == v for k in keys])
                mx[m] -= mx[m].mean()
                my[m] -= my[m].mean()
        ok = np.isfinite(mx) & np.isfinite(my)
        r, ci, p = correlation_interval(mx[ok], my[ok], self.method, self.confidence)
        sym = ">" if self.above else "<"
        within = f", within {self.within}" if self.within else ""
        label = self.label or (
            f"{self.method} r of {self.x.text} and {self.y.text} over {'/'.join(self.by)} "
            f"groups{within} {sym} {_g(self.threshold)}"
        )
        detail = f"r {_g(r)}{_ci_text(ci, self.confidence)}, p {_g(p)}, n {int(ok.sum())}"
        return Outcome(_side(ci, self.threshold, self.above), r, ci, label, detail)


def _pair(key: str, a, b, value: Expression, confidence: float, higher: bool) -> _Compare:
    """The compare "group ``key=a`` is better than group ``key=b``"."""
    side = "above" if higher else "below"
    data = {"a": {key: a}, "b": {key: b}, "value": value.text, side: 0.0}
    return _Compare({**data, "confidence": confidence}, "")


def _groups(pred, data, where) -> None:
    """The keys of a predicate over the groups of one field: ``by``, ``value``, ``better``."""
    _base(pred, data, where)
    pred.by = data.get("by")
    if not isinstance(pred.by, str):
        raise LctInputError(f"{where}.by must be a field name, got {pred.by!r}")
    pred.value = Expression.parse(data.get("value"), f"{where}.value")
    better = data.get("better", "higher")
    if better not in ("higher", "lower"):
        raise LctInputError(f"{where}.better must be 'higher' or 'lower', got {better!r}")
    pred.higher = better == "higher"


class _Best(Predicate):
    op = "best"
    keys = ("by", "expect", "value", "better")

    def __init__(self, data, where):
        _groups(self, data, where)
        if "expect" not in data:
            raise LctInputError(f"{where}: a 'best' needs 'expect' (the group that wins)")
        self.expect = data["expect"]

    def filter_keys(self):
        return super().filter_keys() | {self.by}

    def _evaluate(self, rows, context):
        others = [v for v in values_of(rows, self.by) if v != self.expect]
        parts = [
            _pair(self.by, self.expect, o, self.value, self.confidence, self.higher).evaluate(
                rows, context
            )
            for o in others
        ]
        if not any(r.get(self.by) == self.expect for r in rows):
            parts = []
        verdict = kleene_all([p.verdict for p in parts]) if parts else "inconclusive"
        margins = [p.statistic for p in parts if p.statistic is not None]
        stat = (min(margins) if self.higher else max(margins)) if margins else None
        word = "highest" if self.higher else "lowest"
        label = self.label or f"{self.by}={self.expect} has the {word} {self.value.text}"
        return Outcome(
            verdict, stat, None, label, f"against {len(others)} other groups", tuple(parts)
        )


class _Order(Predicate):
    op = "order"
    keys = ("by", "order", "value", "better")

    def __init__(self, data, where):
        _groups(self, data, where)
        order = data.get("order")
        if not isinstance(order, list) or len(order) < 2:
            raise LctInputError(f"{where}.order must list two or more groups, got {order!r}")
        self.order = order

    def filter_keys(self):
        return super().filter_keys() | {self.by}

    def _evaluate(self, rows, context):
        parts = tuple(
            _pair(self.by, a, b, self.value, self.confidence, self.higher).evaluate(rows, context)
            for a, b in zip(self.order, self.order[1:], strict=False)
        )
        sym = " > " if self.higher else " < "
        label = self.label or f"{self.value.text}: " + sym.join(map(str, self.order))
        return Outcome(kleene_all([p.verdict for p in parts]), None, None, label, "", parts)


class _Peak(Predicate):
    op = "peak"
    keys = ("along", "value")

    def __init__(self, data, where):
        _base(self, data, where)
        self.along = data.get("along")
        if not isinstance(self.along, str):
            raise LctInputError(f"{where}.along must be a field name, got {self.along!r}")
        self.value = Expression.parse(data.get("value"), f"{where}.value")
        self.where_text = where

    def filter_keys(self):
        return super().filter_keys() | {self.along}

    def _evaluate(self, rows, context):
        where = f"{context}{self.where_text}"
        xs = values_of(rows, self.along)
        means = [group_samples([r for r in rows if r.get(self.along) == x], self.value, where)
                 for x in xs]  # fmt: skip
        label = self.label or f"{self.value.text} peaks inside the range of {self.along}"
        if len(xs) < 3 or any(s.size == 0 for s in means):
            return Outcome("inconclusive", None, None, label, f"{len(xs)} values of {self.along}")
        k = int(np.argmax([s.mean() for s in means]))
        detail = f"peak {_g(float(means[k].mean()))} at {self.along}={xs[k]}"
        if k in (0, len(xs) - 1):
            return Outcome("fails", float(xs[k]), None, label, detail + " (an end)")
        parts = tuple(
            _pair(self.along, xs[k], xs[j], self.value, self.confidence, True).evaluate(rows)
            for j in (0, len(xs) - 1)
        )
        verdict = "holds" if all(p.verdict == "holds" for p in parts) else "inconclusive"
        return Outcome(verdict, float(xs[k]), None, label, detail, parts)


class _Logic(Predicate):
    keys = ("of",)

    def __init__(self, data, where):
        _base(self, data, where)
        self.op = data["op"]
        of = data.get("of")
        if self.op == "not":
            self.parts = (parse_predicate(of, f"{where}.of"),)
        else:
            if not isinstance(of, list) or not of:
                raise LctInputError(f"{where}.of must be a list of predicates")
            self.parts = tuple(parse_predicate(p, f"{where}.of[{i}]") for i, p in enumerate(of))

    def filter_keys(self):
        return set().union(super().filter_keys(), *(p.filter_keys() for p in self.parts))

    def _evaluate(self, rows, context):
        parts = tuple(p.evaluate(rows, context) for p in self.parts)
        verdicts = [p.verdict for p in parts]
        if self.op == "not":
            flip = {"holds": "fails", "fails": "holds"}
            v = flip.get(verdicts[0], "inconclusive")
            return Outcome(v, parts[0].statistic, parts[0].ci, self.label or "not", "", parts)
        v = kleene_all(verdicts) if self.op == "all" else kleene_any(verdicts)
        n = sum(x == "holds" for x in verdicts)
        return Outcome(v, None, None, self.label or self.op, f"{n} of {len(parts)} hold", parts)


class _ForEach(Predicate):
    op = "for_each"
    keys = ("param", "quantifier", "of")

    def __init__(self, data, where):
        _base(self, data, where)
        self.param = data.get("param")
        if not isinstance(self.param, str):
            raise LctInputError(f"{where}.param must be a field name, got {self.param!r}")
        q = data.get("quantifier", "all")
        if q not in ("all", "any") and not (
            isinstance(q, int | float) and not isinstance(q, bool) and 0 < q <= 1
        ):
            raise LctInputError(f"{where}.quantifier must be 'all', 'any' or a share in (0, 1]")
        self.quantifier = q
        self.inner = parse_predicate(data.get("of"), f"{where}.of")

    def filter_keys(self):
        return super().filter_keys() | {self.param} | self.inner.filter_keys()

    def _evaluate(self, rows, context):
        parts = []
        for v in values_of(rows, self.param):
            sub = [r for r in rows if r.get(self.param) == v]
            o = self.inner.evaluate(sub, context)
            parts.append(Outcome(o.verdict, o.statistic, o.ci, f"{self.param}={v}: {o.label}",
                                 o.detail, o.parts))  # fmt: skip
        verdicts = [p.verdict for p in parts]
        n, k = len(verdicts), sum(v == "holds" for v in verdicts)
        f = sum(v == "fails" for v in verdicts)
        q = self.quantifier
        if not parts:
            verdict = "inconclusive"
        elif q == "all":
            verdict = kleene_all(verdicts)
        elif q == "any":
            verdict = kleene_any(verdicts)
        else:
            verdict = "holds" if k >= q * n else ("fails" if f > (1 - q) * n else "inconclusive")
        label = self.label or f"for {q if q in ('all', 'any') else f'{q:.0%} of'} {self.param}"
        if self.where.text():
            label += f" ({self.where.text()})"
        detail = f"holds at {k}, fails at {f} of {n}"
        return Outcome(verdict, k / n if n else None, None, label, detail, tuple(parts))


_OPS: dict[str, type[Predicate]] = {
    "compare": _Compare,
    "mean": _Mean,
    "share": _Share,
    "correlation": _Correlation,
    "peak": _Peak,
    "best": _Best,
    "order": _Order,
    "all": _Logic,
    "any": _Logic,
    "not": _Logic,
    "for_each": _ForEach,
}


def parse_predicate(data: Any, where: str = "predicate") -> Predicate:
    """A predicate from its table; an :class:`LctInputError` naming ``where`` and the key
    for an unknown operator, an unknown key, a bad expression or a bad threshold.

    >>> p = parse_predicate({"op": "mean", "value": "x", "above": 1})
    >>> p.evaluate([{"x": [2.0, 2.5, 3.0]}]).verdict
    'holds'
    >>> parse_predicate({"op": "median"}, "c.toml: key predicate")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    lctgames.errors.LctInputError: c.toml: key predicate.op: unknown operator 'median'; ...
    """
    if not isinstance(data, Mapping):
        raise LctInputError(f"{where} must be a table with an 'op' key, got {data!r:.60}")
    op = data.get("op")
    cls = _OPS.get(op) if isinstance(op, str) else None
    if cls is None:
        raise LctInputError(f"{where}.op: unknown operator {op!r}; operators: {', '.join(_OPS)}")
    _table(data, where, cls.keys)
    return cls(data, where)  # type: ignore[call-arg]
