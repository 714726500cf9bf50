"""Rows, filters, value expressions and interval statistics: what claims' predicates are
evaluated on (the language is described in :mod:`lctgames.experiments.predicates`).

- :func:`rows_of`: sweep records as rows (parameters, result fields, ``replicate``;
  ``unnest`` makes one row per element of a result list);
- :class:`Filter`: rows whose fields match values, lists or bounds;
- :class:`Expression`: a value over a row's fields, parsed (never executed) into a small
  language of numbers, strings, fields, arithmetic, comparisons, indexing and
  :data:`FUNCTIONS`; :func:`group_samples` pools its values over rows;
- the intervals the verdicts are read from: :func:`mean_interval` (Student t),
  :func:`welch_interval`, :func:`ratio_interval` (delta method on the log scale),
  :func:`wilson_interval`, :func:`correlation_interval` (Fisher z).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lctgames.core.numeric import t_half_width
from lctgames.errors import LctInputError

__all__ = [
    "FUNCTIONS",
    "Expression",
    "Filter",
    "rows_of",
    "group_samples",
    "values_of",
    "mean_interval",
    "welch_interval",
    "ratio_interval",
    "wilson_interval",
    "correlation_interval",
]

# ---------------------------------------------------------------------------
# Statistics


def mean_interval(x: np.ndarray, confidence: float = 0.95) -> tuple[float, tuple[float, float]]:
    """Mean and Student-t interval of a sample (NaN interval below two samples; an exact
    interval when every sample is equal)."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n == 0:
        return math.nan, (math.nan, math.nan)
    m = float(x.mean())
    if n < 2:
        return m, (math.nan, math.nan)
    half = float(t_half_width(x.std(ddof=1), n, confidence))
    return m, (m - half, m + half)


def _welch_parts(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """(difference of means, its standard error, Welch–Satterthwaite degrees of freedom)."""
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = math.sqrt(va + vb)
    if se == 0:
        return float(a.mean() - b.mean()), 0.0, math.inf
    den = (va**2 / (a.size - 1) if va else 0.0) + (vb**2 / (b.size - 1) if vb else 0.0)
    return float(a.mean() - b.mean()), se, (va + vb) ** 2 / den


def welch_interval(
    a: np.ndarray, b: np.ndarray, confidence: float = 0.95
) -> tuple[float, tuple[float, float], float]:
    """Mean(a) − mean(b), its Welch interval and the one-sided p of "a > b".

    >>> d, ci, p = welch_interval(np.array([3.0, 4.0, 5.0]), np.array([1.0, 2.0, 3.0]))
    >>> d, round(ci[0], 4), round(p, 4)  # scipy.stats.ttest_ind(equal_var=False) agrees
    (2.0, -0.267, 0.0352)
    """
    from scipy.special import stdtr, stdtrit  # imported where an interval is made

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.size < 2 or b.size < 2:
        d = float(a.mean() - b.mean()) if a.size and b.size else math.nan
        return d, (math.nan, math.nan), math.nan
    d, se, df = _welch_parts(a, b)
    if se == 0:
        return d, (d, d), (0.0 if d > 0 else 1.0)
    df = min(df, 1e9)
    half = float(stdtrit(df, 0.5 + confidence / 2)) * se
    return d, (d - half, d + half), float(1.0 - stdtr(df, d / se))


def ratio_interval(
    a: np.ndarray, b: np.ndarray, confidence: float = 0.95
) -> tuple[float, tuple[float, float]]:
    """Mean(a) / mean(b) with a delta-method interval on the log scale (t quantile with
    Welch degrees of freedom); NaN unless both means are positive."""
    from scipy.special import stdtrit

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.size == 0 or b.size == 0:
        return math.nan, (math.nan, math.nan)
    ma, mb = float(a.mean()), float(b.mean())
    if ma <= 0 or mb <= 0:
        return math.nan, (math.nan, math.nan)
    r = ma / mb
    if a.size < 2 or b.size < 2:
        return r, (math.nan, math.nan)
    va, vb = a.var(ddof=1) / (a.size * ma**2), b.var(ddof=1) / (b.size * mb**2)
    se = math.sqrt(va + vb)
    if se == 0:
        return r, (r, r)
    den = (va**2 / (a.size - 1) if va else 0.0) + (vb**2 / (b.size - 1) if vb else 0.0)
    df = min((va + vb) ** 2 / den, 1e9)
    half = float(stdtrit(df, 0.5 + confidence / 2)) * se
    return r, (r * math.exp(-half), r * math.exp(half))


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, tuple[float, float]]:
    """Share k/n with Wilson's score interval.

    >>> s, (lo, hi) = wilson_interval(8, 10)
    >>> s, round(lo, 3), round(hi, 3)
    (0.8, 0.49, 0.943)
    """
    from scipy.special import ndtri

    if n == 0:
        return math.nan, (math.nan, math.nan)
    z = float(ndtri(0.5 + confidence / 2))
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return p, (max(0.0, centre - half), min(1.0, centre + half))


def correlation_interval(
    x: np.ndarray, y: np.ndarray, method: str = "spearman", confidence: float = 0.95
) -> tuple[float, tuple[float, float], float]:
    """Correlation, its Fisher-z interval and the two-sided p of r = 0 (t test).

    Spearman's interval uses the variance 1.06 / (n − 3) (Fieller, Hartley & Pearson).
    """
    from scipy.special import ndtri, stdtr
    from scipy.stats import rankdata  # imported where a correlation is made

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = x.size
    if n < 3:
        return math.nan, (math.nan, math.nan), math.nan
    if method == "spearman":
        x, y = rankdata(x), rankdata(y)
    sx, sy = x.std(), y.std()
    if sx == 0 or sy == 0:
        return math.nan, (math.nan, math.nan), math.nan
    r = float(np.clip(np.mean((x - x.mean()) * (y - y.mean())) / (sx * sy), -1.0, 1.0))
    if abs(r) == 1.0:
        return r, (r, r), 0.0
    t = r * math.sqrt((n - 2) / (1 - r * r))
    p = float(2 * stdtr(n - 2, -abs(t)))
    if n <= 3:
        return r, (math.nan, math.nan), p
    se = math.sqrt((1.06 if method == "spearman" else 1.0) / (n - 3))
    z, q = math.atanh(r), float(ndtri(0.5 + confidence / 2))
    return r, (math.tanh(z - q * se), math.tanh(z + q * se)), p


# ---------------------------------------------------------------------------
# Expressions


def _mean(x, axis=None):
    return np.mean(x, axis=None if axis is None else int(axis))


#: The functions an expression may call (``mean(x, 1)``: the mean over axis 1).
FUNCTIONS: dict[str, Callable] = {
    "mean": _mean,
    "sum": lambda x, axis=None: np.sum(x, axis=None if axis is None else int(axis)),
    "min": lambda x, axis=None: np.min(x, axis=None if axis is None else int(axis)),
    "max": lambda x, axis=None: np.max(x, axis=None if axis is None else int(axis)),
    "median": lambda x, axis=None: np.median(x, axis=None if axis is None else int(axis)),
    "std": lambda x, axis=None: np.std(x, axis=None if axis is None else int(axis), ddof=1),
    "abs": np.abs,
    "sqrt": np.sqrt,
    "log": np.log,
    "exp": np.exp,
    "len": lambda x: np.shape(x)[0] if np.ndim(x) else 1,
}

_BINOPS: dict[type, Callable] = {
    ast.Add: np.add,
    ast.Sub: np.subtract,
    ast.Mult: np.multiply,
    ast.Div: np.true_divide,
    ast.Pow: np.power,
    ast.Mod: np.mod,
}
_CMPOPS: dict[type, Callable] = {
    ast.Eq: np.equal,
    ast.NotEq: np.not_equal,
    ast.Lt: np.less,
    ast.LtE: np.less_equal,
    ast.Gt: np.greater,
    ast.GtE: np.greater_equal,
}


def _as_array(v: Any) -> Any:
    """A field's value for arithmetic: lists become float arrays (None as NaN) where they
    can, dicts and strings stay as they are."""
    if isinstance(v, list):
        try:
            return np.array([math.nan if e is None else e for e in v], dtype=float)
        except (TypeError, ValueError):
            try:  # lists of lists (trials x episodes)
                return np.array(
                    [[math.nan if e is None else e for e in row] for row in v], dtype=float
                )
            except (TypeError, ValueError):
                return v
    if v is None:
        return math.nan
    return v


@dataclass(frozen=True)
class Expression:
    """A value expression over a row's fields, parsed once (:meth:`parse`) and evaluated
    per row (:meth:`__call__`); nothing is executed."""

    text: str
    tree: ast.Expression = field(repr=False, compare=False)
    names: frozenset[str] = frozenset()

    @classmethod
    def parse(cls, text: Any, where: str) -> Expression:
        """Parse ``text``; an :class:`LctInputError` naming ``where`` for anything outside
        the language (a syntax error, an attribute, an unknown function...)."""
        if not isinstance(text, str) or not text.strip():
            raise LctInputError(f"{where} must be an expression (a non-empty string), got {text!r}")
        try:
            tree = ast.parse(text.strip(), mode="eval")
        except SyntaxError as exc:
            raise LctInputError(f"{where}: not an expression: {text!r} ({exc.msg})") from None
        names: set[str] = set()
        for node in ast.walk(tree):
            ok = isinstance(
                node,
                ast.Expression | ast.BinOp | ast.UnaryOp | ast.BoolOp | ast.Compare
                | ast.Name | ast.Constant | ast.Call | ast.Subscript | ast.Slice | ast.Tuple
                | ast.Load | ast.operator | ast.unaryop | ast.boolop | ast.cmpop,
            )  # fmt: skip
            if isinstance(node, ast.BinOp | ast.Compare):
                ops = [node.op] if isinstance(node, ast.BinOp) else node.ops
                table = _BINOPS if isinstance(node, ast.BinOp) else _CMPOPS
                ok = ok and all(type(o) in table for o in ops)
            if isinstance(node, ast.UnaryOp):
                ok = isinstance(node.op, ast.USub | ast.UAdd | ast.Not)
            if isinstance(node, ast.Call):
                ok = isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS
                ok = ok and not node.keywords
            if isinstance(node, ast.Constant):
                ok = isinstance(node.value, int | float | str | bool)
            if not ok:
                what = type(node).__name__
                raise LctInputError(
                    f"{where}: {what} is not allowed in an expression ({text!r}); "
                    f"expressions use fields, numbers, strings, arithmetic, comparisons, "
                    f"indexing and {', '.join(FUNCTIONS)}"
                )
            if isinstance(node, ast.Name):
                names.add(node.id)
        calls = {
            n.func.id
            for n in ast.walk(tree)
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
        }
        return cls(text.strip(), tree, frozenset(names - calls))

    def __call__(self, row: Mapping, where: str = "") -> Any:
        """The expression's value on one row."""
        return self._eval(self.tree.body, row, where)

    def _eval(self, node: ast.AST, row: Mapping, where: str) -> Any:
        ev = self._eval
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):
            if node.id not in row:
                known = ", ".join(sorted(map(str, row))[:40])
                raise LctInputError(
                    f"{where}: no field {node.id!r} in the records; fields: {known}"
                )
            return _as_array(row[node.id])
        if isinstance(node, ast.BinOp):
            with np.errstate(divide="ignore", invalid="ignore"):
                return _BINOPS[type(node.op)](ev(node.left, row, where), ev(node.right, row, where))
        if isinstance(node, ast.UnaryOp):
            v = ev(node.operand, row, where)
            if isinstance(node.op, ast.Not):
                return np.logical_not(v)
            return np.negative(v) if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BoolOp):
            vals = [ev(v, row, where) for v in node.values]
            fn = np.logical_and if isinstance(node.op, ast.And) else np.logical_or
            acc = vals[0]
            for v in vals[1:]:
                acc = fn(acc, v)
            return acc
        if isinstance(node, ast.Compare):
            left = ev(node.left, row, where)
            out: Any = True
            for op, comp in zip(node.ops, node.comparators, strict=True):
                right = ev(comp, row, where)
                out = np.logical_and(out, _CMPOPS[type(op)](left, right))
                left = right
            return out
        if isinstance(node, ast.Call):
            assert isinstance(node.func, ast.Name)
            return FUNCTIONS[node.func.id](*(ev(a, row, where) for a in node.args))
        if isinstance(node, ast.Subscript):
            base = ev(node.value, row, where)
            key = self._index(node.slice, row, where)
            try:
                return _as_array(base[key])
            except (KeyError, IndexError, TypeError) as exc:
                raise LctInputError(f"{where}: {self.text!r}: cannot index ({exc})") from None
        if isinstance(node, ast.Slice):
            return self._index(node, row, where)
        raise LctInputError(f"{where}: cannot evaluate {self.text!r}")  # pragma: no cover

    def _index(self, node: ast.AST, row: Mapping, where: str) -> Any:
        if isinstance(node, ast.Slice):
            parts = [None if p is None else self._eval(p, row, where) for p in
                     (node.lower, node.upper, node.step)]  # fmt: skip
            return slice(*(None if p is None else int(p) for p in parts))
        if isinstance(node, ast.Tuple):
            return tuple(self._index(e, row, where) for e in node.elts)
        v = self._eval(node, row, where)
        return int(v) if isinstance(v, float) and v.is_integer() else v


def _samples(value: Any, where: str, text: str) -> np.ndarray:
    """A value as a 1-D sample (a scalar is one sample)."""
    arr = np.asarray(value)
    if arr.dtype == object:
        raise LctInputError(f"{where}: {text!r} is not a number or a list of numbers")
    arr = arr.astype(float).ravel() if arr.ndim <= 1 else arr.astype(float)
    if arr.ndim > 1:
        raise LctInputError(
            f"{where}: {text!r} gives a table of shape {arr.shape}, not one number per "
            "trial (reduce it, e.g. mean(x, 1))"
        )
    return arr[np.isfinite(arr)] if arr.dtype != bool else arr


# ---------------------------------------------------------------------------
# Rows and filters


def rows_of(records: Sequence[Mapping], unnest: str | None = None) -> list[dict]:
    """One row per record (``params``, result fields, ``replicate``; parameters win a
    name clash), or with ``unnest`` one row per element of that result list."""
    rows = []
    for rec in records:
        result = dict(rec.get("result") or {})
        params = dict(rec.get("params") or {})
        base = {**result, **params, "replicate": rec.get("replicate", 0)}
        if unnest is None:
            rows.append(base)
            continue
        items = result.get(unnest)
        if not isinstance(items, list):
            raise LctInputError(f"records have no list {unnest!r} to unnest")
        base.pop(unnest, None)
        rows += [{**base, **item} for item in items]
    return rows


_BOUNDS: dict[str, Callable[[Any, Any], bool]] = {
    "ge": lambda v, b: v >= b,
    "gt": lambda v, b: v > b,
    "le": lambda v, b: v <= b,
    "lt": lambda v, b: v < b,
    "ne": lambda v, b: v != b,
    "not_in": lambda v, b: v not in b,
}


def _is_extreme(cond: Any) -> bool:
    return isinstance(cond, Mapping) and "extreme" in cond


@dataclass(frozen=True)
class Filter:
    """Rows whose fields match: a value, a list of values or bounds (``ge``, ``gt``,
    ``le``, ``lt``, ``ne``, ``not_in``), or ``{extreme = "max"}`` (``"min"``): the rows
    whose field has the largest (smallest) value among the rows filtered ("with the
    largest team", whichever sizes the check ran)."""

    conditions: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def parse(cls, data: Any, where: str) -> Filter:
        if data is None:
            return cls()
        if not isinstance(data, Mapping):
            raise LctInputError(f"{where} must be a table of field = value, got {data!r:.60}")
        out = []
        for key, cond in data.items():
            if _is_extreme(cond):
                if dict(cond) not in ({"extreme": "max"}, {"extreme": "min"}):
                    raise LctInputError(
                        f"{where}.{key}: extreme is 'max' or 'min' and stands alone, "
                        f"got {dict(cond)!r}"
                    )
            elif isinstance(cond, Mapping):
                bad = [k for k in cond if k not in _BOUNDS]
                if bad or not cond:
                    raise LctInputError(
                        f"{where}.{key}: bounds are {', '.join(_BOUNDS)}, got {dict(cond)!r}"
                    )
            out.append((str(key), cond))
        return cls(tuple(out))

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.conditions)

    def matches(self, row: Mapping) -> bool:
        """Whether one row meets the conditions a row can be judged on alone (an
        ``extreme`` needs the other rows: :meth:`__call__` applies it)."""
        for key, cond in self.conditions:
            if _is_extreme(cond):
                continue
            if key not in row:
                return False
            v = row[key]
            if isinstance(cond, Mapping):
                try:
                    if not all(_BOUNDS[op](v, b) for op, b in cond.items()):
                        return False
                except TypeError:
                    return False
            elif isinstance(cond, list):
                if v not in cond:
                    return False
            elif v != cond:
                return False
        return True

    def __call__(self, rows: Sequence[Mapping]) -> list[Mapping]:
        extremes = [(k, c["extreme"]) for k, c in self.conditions if _is_extreme(c)]
        out = [r for r in rows if self.matches(r)]  # every condition but the extremes
        for key, pick in extremes:
            present = values_of([r for r in out if key in r], key)
            if not present:
                return []
            target = present[-1] if pick == "max" else present[0]
            out = [r for r in out if key in r and r[key] == target]
        return out

    def text(self) -> str:
        def one(k, c):
            if _is_extreme(c):
                return f"{k} = {'largest' if c['extreme'] == 'max' else 'smallest'}"
            if isinstance(c, Mapping):
                sym = {"ge": ">=", "gt": ">", "le": "<=", "lt": "<", "ne": "!=",
                       "not_in": "not in"}  # fmt: skip
                return ", ".join(f"{k} {sym[o]} {b}" for o, b in c.items())
            return f"{k}={c}" if not isinstance(c, list) else f"{k} in {c}"

        return ", ".join(one(k, c) for k, c in self.conditions)


def group_samples(rows: Sequence[Mapping], value: Expression, where: str) -> np.ndarray:
    """The pooled samples of ``value`` over ``rows``."""
    parts = [_samples(value(r, where), where, value.text) for r in rows]
    return np.concatenate(parts) if parts else np.zeros(0)


def values_of(rows: Sequence[Mapping], key: str) -> list:
    """The distinct values of a field over rows, sorted where they can be."""
    vals: list = []
    for r in rows:
        v = r.get(key)
        if v not in vals:
            vals.append(v)
    try:
        return sorted(vals)
    except TypeError:
        return vals
