"""The validation of an event log: the checks of the module docstring of
:mod:`lctgames.events`, vectorized over the integer codes.

:func:`validate` runs the checks of each value (required, finite, in range, labels
without control characters) and then the checks across rows
(:func:`_validate_structure`), each a named function: no overlapping conflicts of one
robot, per-trial constants, the group size, opponents and the agreement of both rows of
one conflict.  The first violation raises :class:`~lctgames.events.columns.InvalidRow` at
its row; rows that contradict the opponent's own row of their conflict are handled by
the policy asked for (:data:`INCONSISTENT_POLICIES`, :class:`Inconsistency`).  It works on
the encoded columns (the ones :class:`~lctgames.events.EventLog` holds) and returns what it
derived on the way (:class:`Validated`), so it needs no log object.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from lctgames.core.validation import LABEL_FORBIDDEN, MAX_MAGNITUDE
from lctgames.errors import LctInputError
from lctgames.events.columns import (
    MAX_GROUP_SIZE,
    NUMERIC_COLUMNS,
    ROW_REF,
    STRING_COLUMNS,
    InvalidRow,
    stable_order,
)
from lctgames.events.pairs import contradictions, reciprocal_pairs
from lctgames.events.timeline import Intervals, make_intervals

__all__ = ["INCONSISTENT_POLICIES", "Inconsistency", "Validated", "validate", "check_policy"]

#: What to do with a row whose ``opponent_method`` contradicts the opponent's own row of
#: the same conflict (robots that join conflicts asynchronously log such rows: one
#: robot's conflict overlaps two of the other's).  ``error`` refuses the log; ``drop``
#: forgets the contradicted claims (the row keeps its own method, times and cost, and
#: leaves the joint cells: its ``opponent`` and ``opponent_method`` become unknown);
#: ``own`` keeps every row as its robot logged it (each row in the cell of its own
#: account); ``opponent`` believes the opponent: the claim becomes the method of the
#: opponent's row that overlaps the claiming row longest.
INCONSISTENT_POLICIES = ("error", "drop", "own", "opponent")


def check_policy(on_inconsistent: str, name: str = "on_inconsistent") -> str:
    """``on_inconsistent`` if it is one of :data:`INCONSISTENT_POLICIES`.

    Raises
    ------
    LctInputError
    """
    if on_inconsistent not in INCONSISTENT_POLICIES:
        raise LctInputError(
            f"{name} must be one of {', '.join(INCONSISTENT_POLICIES)}, got {on_inconsistent!r}"
        )
    return on_inconsistent


@dataclass(frozen=True, eq=False)
class Inconsistency:
    """The rows whose ``opponent_method`` contradicts the opponent's own row of their
    conflict, and what the policy did with them.

    Attributes
    ----------
    policy : str
        One of :data:`INCONSISTENT_POLICIES` (not ``error``: that raises).
    rows : ndarray of int
        The contradicting rows (sorted row indices).
    methods : ndarray of int
        For ``opponent``: the method code (in the code space of ``validate``'s method
        labels, see :attr:`labels`) each row's claim becomes; -1 elsewhere.
    labels : ndarray of str
        Method labels the codes of ``methods`` index.
    changed : int
        Rows whose claim the policy changed (``drop``: all; ``own``: none; ``opponent``:
        those whose longest-overlapping opponent row used another method).
    """

    policy: str
    rows: np.ndarray
    methods: np.ndarray
    labels: np.ndarray
    changed: int

    def describe(self, option: str = "on_inconsistent") -> str:
        """One line: how many rows, and what was done."""
        done = {
            "drop": "their opponent and opponent_method left out (no joint cell)",
            "own": "kept as each robot logged them",
            "opponent": f"{self.changed} changed to the method of the opponent's row "
            "overlapping them longest",
        }[self.policy]
        return (
            f"{self.rows.size} row(s) contradict the opponent's own row of their conflict; "
            f"{option} {self.policy}: {done}"
        )


@dataclass(frozen=True, eq=False)
class Validated:
    """What the validation derived on the way.

    Attributes
    ----------
    order : ndarray of int
        Row indices sorted by (trial, robot, start).
    intervals : Intervals or None
        The log's intervals (None for an empty log: computed when asked for).
    inconsistent : Inconsistency or None
        Rows that contradict their opponent's row, when a policy other than ``error``
        let them through.
    """

    order: np.ndarray
    intervals: Intervals | None
    inconsistent: Inconsistency | None = None


def _too_large(value: float) -> str:
    return (
        f"must be at most {MAX_MAGNITUDE:g} (larger values overflow double precision in "
        f"the EI and payoff computations; use larger units), got {value:g}"
    )


def _check_labels(codes: Mapping[str, np.ndarray], labels: Mapping[str, np.ndarray]) -> None:
    """No label holds a control character or a line break (they break printed tables and
    the files written from the log); found in one pass over each column's labels."""
    for name in STRING_COLUMNS:
        names = labels[name].tolist()
        sep = "\ue000"  # a private-use character: never in LABEL_FORBIDDEN
        joined = sep.join(names)
        m = LABEL_FORBIDDEN.search(joined)
        if m is None:
            continue
        k = joined.count(sep, 0, m.start())
        bad = np.flatnonzero(codes[name] == k)
        if bad.size:
            raise InvalidRow(
                f"must not hold control characters or line breaks, got {names[k][:60]!r}",
                bad[0],
                name,
            )


def validate(
    codes: Mapping[str, np.ndarray],
    labels: Mapping[str, np.ndarray],
    nums: Mapping[str, np.ndarray],
    on_inconsistent: str = "error",
) -> Validated:
    """Check the encoded columns of a log (every rule of :mod:`lctgames.events`).

    Parameters
    ----------
    codes, labels : mapping column -> ndarray
        Each identifier column as integer codes into its sorted labels (``""``: unknown).
    nums : mapping column -> ndarray
        Each numeric column as floats (NaN: unknown).
    on_inconsistent : str
        What to do with rows that contradict the opponent's own row of their conflict
        (:data:`INCONSISTENT_POLICIES`; ``error`` raises at the first).

    Returns
    -------
    Validated

    Raises
    ------
    InvalidRow
        At the row of the first violation.
    """
    c = nums
    n = len(c["start"])
    _check_labels(codes, labels)
    for name in ("trial", "robot", "method"):
        empty = np.flatnonzero(labels[name] == "")
        if empty.size:
            bad = np.flatnonzero(codes[name] == empty[0])
            if bad.size:
                raise InvalidRow("required value is empty", bad[0], name)
    for name in ("start", "resolved", "cost"):
        bad = np.flatnonzero(~np.isfinite(c[name]))
        if bad.size:
            raise InvalidRow(f"must be a finite number, got {c[name][bad[0]]}", bad[0], name)
    for name in ("horizon", "group_size"):
        bad = np.flatnonzero(np.isinf(c[name]))
        if bad.size:
            raise InvalidRow(f"must be finite, got {c[name][bad[0]]}", bad[0], name)
    start, resolved, cost, horizon, gs = (c[k] for k in NUMERIC_COLUMNS)
    with np.errstate(invalid="ignore"):
        checks = (
            (start < 0, "start", lambda i: f"negative time: start must be >= 0, got {start[i]}"),
            (cost < 0, "cost", lambda i: f"negative cost: cost must be >= 0, got {cost[i]}"),
            (
                resolved < start,
                "resolved",
                lambda i: f"resolution before start: resolved {resolved[i]} < start {start[i]}",
            ),
            (horizon <= 0, "horizon", lambda i: f"horizon must be positive, got {horizon[i]}"),
            *(
                (c[k] > MAX_MAGNITUDE, k, lambda i, k=k: _too_large(c[k][i]))
                for k in ("start", "resolved", "cost", "horizon")
            ),
            (
                horizon < resolved,
                "horizon",
                lambda i: (
                    "conflict resolved after the trial horizon: horizon "
                    f"{horizon[i]} < resolved {resolved[i]}"
                ),
            ),
            (gs < 0, "group_size", lambda i: f"group_size must be >= 0, got {gs[i]}"),
            (
                gs > MAX_GROUP_SIZE,
                "group_size",
                lambda i: f"group_size must be at most {MAX_GROUP_SIZE}, got {gs[i]:g}",
            ),
            (
                np.isfinite(gs) & (gs != np.round(gs)),
                "group_size",
                lambda i: f"group_size must be a whole number, got {gs[i]}",
            ),
        )
        for mask, field, message in checks:
            bad = np.flatnonzero(mask)
            if bad.size:
                raise InvalidRow(message(bad[0]), bad[0], field)
    if not n:
        return Validated(np.zeros(0, dtype=np.intp), None)
    return _validate_structure(codes, labels, nums, on_inconsistent)


class _Keys:
    """The integer codes every check across rows uses (int32: memory matters for 10^6-row
    logs): trial codes and labels, robot and opponent codes in one name space."""

    __slots__ = ("trial", "trials", "names", "robot", "opponent", "width", "n_trials")

    def __init__(self, codes: Mapping[str, np.ndarray], labels: Mapping[str, np.ndarray]):
        self.trial, self.trials = codes["trial"], labels["trial"]
        rc, rl, oc, ol = codes["robot"], labels["robot"], codes["opponent"], labels["opponent"]
        names, inverse = np.unique(np.concatenate([rl, ol]), return_inverse=True)
        inverse = inverse.astype(np.int32)
        self.names = names
        self.robot, self.opponent = inverse[: rl.size][rc], inverse[rl.size :][oc]
        self.width, self.n_trials = len(names), len(self.trials)

    def robot_name(self, i: int) -> str:
        return repr(str(self.names[self.robot[i]]))

    def trial_name(self, i: int) -> str:
        return repr(str(self.trials[self.trial[i]]))


@dataclass(eq=False)
class _Sorted:
    """Rows sorted by (trial, robot, start): the sort order, each sorted row's group
    (trial, robot) code, whether it is the group of the row before, and its start and
    resolution time."""

    order: np.ndarray
    group: np.ndarray
    same: np.ndarray
    start: np.ndarray
    resolved: np.ndarray
    compact: bool  # group // width is the trial code

    def trial(self, keys: _Keys, rows: np.ndarray) -> np.ndarray:
        """Trial code of the sorted rows ``rows``."""
        if self.compact:
            return self.group[rows] // keys.width
        return keys.trial[self.order[rows]]


def _validate_structure(codes, labels, nums, on_inconsistent: str) -> Validated:
    """The checks across rows (module docstring), in order; the first violation raises.

    Derives the order of the rows by trial, robot and start, and the intervals, on the
    way.  Memory matters here (10^6-row logs): int32 codes, and each step's temporaries
    are dropped when it returns.
    """
    c = nums
    keys = _Keys(codes, labels)
    by_start = np.argsort(c["start"])
    rows = _sort_rows(keys, c["start"], c["resolved"], by_start)
    order = rows.order
    _check_no_overlap(keys, rows)
    horizon, group_size = _check_trial_constants(keys, c["horizon"], c["group_size"])
    present, robots = _robots_per_trial(keys, rows)
    if group_size is not None:
        _check_group_size(keys, c["group_size"], group_size, robots)
    intervals = _sorted_intervals(keys, rows, horizon, c["start"], c["resolved"])
    del rows
    found = _check_opponents(codes, labels, nums, keys, present, by_start, on_inconsistent)
    return Validated(order, intervals, found)


def _sort_rows(
    keys: _Keys, start: np.ndarray, resolved: np.ndarray, by_start: np.ndarray
) -> _Sorted:
    """Sort by (trial, robot, start): by start first (numpy's SIMD quicksort: ties only
    matter between rows of different robots, or duplicates, reported in file order),
    then stably by the integer group (a radix sort when it fits in 16 bits)."""
    tc, rc, width = keys.trial, keys.robot, keys.width
    compact = keys.n_trials * width < 2**31  # then group // width is the trial code
    if compact:
        group = tc * np.int32(width) + rc
    else:
        group = np.unique(tc.astype(np.int64) * width + rc, return_inverse=True)[1]
    order = stable_order(group, by_start)
    g = group[order]
    del group
    return _Sorted(order, g, g[1:] == g[:-1], start[order], resolved[order], compact)


def _check_no_overlap(keys: _Keys, rows: _Sorted) -> None:
    """Within one (trial, robot): no two conflicts start together, none starts before
    the previous one is resolved."""
    order, same, s, e = rows.order, rows.same, rows.start, rows.resolved
    dup = np.flatnonzero(same & (s[1:] == s[:-1]))
    if dup.size:
        k = dup[0]
        i, second = sorted((order[k], order[k + 1]))
        raise InvalidRow(
            f"duplicate row: robot {keys.robot_name(i)} of trial {keys.trial_name(i)} "
            f"already has a conflict starting at {s[k]:g} ({ROW_REF})",
            second,
            "start",
            refs=(i,),
        )
    overlap = np.flatnonzero(same & (s[1:] < e[:-1]))
    if overlap.size:
        k = overlap[0]
        i = order[k]
        raise InvalidRow(
            f"next conflict starts at {s[k + 1]:g}, before the previous conflict of robot "
            f"{keys.robot_name(i)} is resolved at {e[k]:g} ({ROW_REF})",
            order[k + 1],
            "start",
            refs=(i,),
        )


def _check_trial_constants(
    keys: _Keys, horizon: np.ndarray, group_size: np.ndarray
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``horizon`` and ``group_size`` are constant within a trial; returns each one's
    value per trial code (-inf where unknown), or None when the column is unknown
    throughout.

    Reduced per trial code in file order: no gathers through the sort order, which are
    slow for shuffled rows.
    """
    tc, n_trials = keys.trial, keys.n_trials
    per_trial: list[np.ndarray | None] = []
    for field, vals in (("horizon", horizon), ("group_size", group_size)):
        if not np.isfinite(vals).any():
            per_trial.append(None)
            continue
        lo, hi = np.full(n_trials, np.inf), np.full(n_trials, -np.inf)
        np.fmin.at(lo, tc, vals)  # fmin/fmax skip NaN (unknown)
        np.fmax.at(hi, tc, vals)
        per_trial.append(hi)
        differs = np.isfinite(lo) & (lo != hi)
        if differs.any():
            first = np.flatnonzero(differs[tc] & np.isfinite(vals))[0]
            rows = np.flatnonzero((tc == tc[first]) & np.isfinite(vals))
            ref = vals[rows[0]]  # the first known value in file order
            k = rows[np.flatnonzero(vals[rows] != ref)[0]]
            raise InvalidRow(
                f"differs within trial {keys.trial_name(k)}: {vals[k]:g} vs {ref:g}", k, field
            )
    return per_trial[0], per_trial[1]


_MAX_PRESENCE = 50_000_000  # trials x robots up to which a boolean presence table is kept


def _robots_per_trial(keys: _Keys, rows: _Sorted) -> tuple[np.ndarray | None, np.ndarray]:
    """Number of robots with rows in each trial, and the (trial, robot) presence table
    (None when it would be too large: the opponent check then looks rows up instead)."""
    tc, rc, n_trials = keys.trial, keys.robot, keys.n_trials
    if n_trials * keys.width <= _MAX_PRESENCE:
        present = np.zeros((n_trials, keys.width), dtype=bool)
        present[tc, rc] = True
        return present, present.sum(axis=1)
    first_of_group = np.flatnonzero(np.r_[True, ~rows.same])
    return None, np.bincount(rows.trial(keys, first_of_group), minlength=n_trials)


def _check_group_size(
    keys: _Keys, group_size: np.ndarray, per_trial: np.ndarray, robots: np.ndarray
) -> None:
    """``group_size`` is at least the number of robots with rows in the trial."""
    tc, rc = keys.trial, keys.robot
    short = np.isfinite(per_trial) & (per_trial < robots)  # -inf where unknown
    if short.any():
        k = np.flatnonzero(short[tc] & np.isfinite(group_size))[0]
        t = tc[k]
        seen = np.unique(rc[tc == t])
        shown = ", ".join(repr(str(x)) for x in keys.names[seen][:6])
        shown += ", ..." if seen.size > 6 else ""
        raise InvalidRow(
            f"group_size {group_size[k]:g} is less than the {robots[t]} robots with rows "
            f"in trial {str(keys.trials[t])!r} ({shown})",
            k,
            "group_size",
        )


def _sorted_intervals(
    keys: _Keys,
    rows: _Sorted,
    horizon: np.ndarray | None,
    start: np.ndarray,
    resolved: np.ndarray,
) -> Intervals:
    """The intervals, from the sorted arrays at hand (docs/pipeline.md §1; see
    :func:`lctgames.events.intervals`)."""
    n = len(start)
    h_trial = np.full(keys.n_trials, np.nan) if horizon is None else horizon
    h_trial = np.where(np.isfinite(h_trial), h_trial, np.nan)
    s, e = rows.start, rows.resolved
    last = np.r_[~rows.same, True]
    passive_sorted = np.empty(n)
    passive_sorted[:-1] = s[1:] - e[:-1]
    t_last = rows.trial(keys, np.flatnonzero(last))
    passive_sorted[last] = h_trial[t_last] - e[last]
    passive = np.empty(n)
    passive[rows.order] = passive_sorted
    del passive_sorted
    return make_intervals(resolved - start, passive)


def _check_opponents(
    codes,
    labels,
    nums,
    keys: _Keys,
    present: np.ndarray | None,
    by_start: np.ndarray,
    on_inconsistent: str,
) -> Inconsistency | None:
    """Opponents are robots of the same trial, never the robot itself, and both rows of
    one conflict agree on each other's method (or the policy says what to do)."""
    tc, rc, oc, names = keys.trial, keys.robot, keys.opponent, keys.names
    n = len(tc)
    opp_unknown = np.flatnonzero(names == "")
    has = oc != opp_unknown[0] if opp_unknown.size else np.ones(n, dtype=bool)
    if not has.any():
        return None
    if present is not None:
        is_robot = present[tc, oc]
    else:
        width = keys.width
        is_robot = np.isin(tc.astype(np.int64) * width + oc, tc.astype(np.int64) * width + rc)
    missing = np.flatnonzero(has & ~is_robot)
    del is_robot
    if missing.size:
        i = missing[0]
        raise InvalidRow(
            f"opponent {str(names[oc[i]])!r} is not a robot of trial {keys.trial_name(i)}",
            i,
            "opponent",
        )
    selfish = np.flatnonzero(has & (oc == rc))
    if selfish.size:
        i = selfish[0]
        raise InvalidRow(f"robot {str(names[oc[i]])!r} cannot be its own opponent", i, "opponent")
    opp = np.where(has, oc, np.int32(-1))
    return _check_reciprocal(codes, labels, nums, tc, rc, opp, by_start, on_inconsistent)


def _check_reciprocal(
    codes, labels, nums, tc, rc, oc, by_start, on_inconsistent: str
) -> Inconsistency | None:
    """Both rows of one conflict must agree on each other's method (module docstring),
    or ``on_inconsistent`` says what to do with those that do not."""
    mc, ml = codes["method"], labels["method"]
    omc, oml = codes["opponent_method"], labels["opponent_method"]
    names, inverse = np.unique(np.concatenate([ml, oml]), return_inverse=True)
    inverse = inverse.astype(np.int32)
    own = inverse[: ml.size][mc]
    unknown = np.flatnonzero(names == "")
    table = inverse[ml.size :]
    if unknown.size:
        table = np.where(table == unknown[0], -1, table)
    opp_m = table[omc]
    start, resolved = nums["start"], nums["resolved"]
    claim, about = contradictions(tc, rc, oc, start, resolved, own, opp_m, by_start)
    if claim.size == 0:
        return None
    rows = np.unique(claim)
    if on_inconsistent == "error":
        i, j = int(claim[0]), int(about[0])
        robot_j = str(labels["robot"][codes["robot"][j]])
        raise InvalidRow(
            f"opponent_method {str(names[opp_m[i]])!r} contradicts the opponent's own row of "
            f"this conflict ({ROW_REF}): robot {robot_j!r} used {str(names[own[j]])!r} "
            f"({rows.size} row(s) of the log disagree so; on_inconsistent=drop|own|opponent "
            "reads such a log)",
            i,
            "opponent_method",
            refs=(j,),
        )
    methods = np.full(rows.size, -1, dtype=np.int64)
    changed = 0 if on_inconsistent == "own" else rows.size
    if on_inconsistent == "opponent":
        methods = _believed_methods(rows, tc, rc, oc, start, resolved, own, by_start)
        changed = int(np.count_nonzero(methods != opp_m[rows]))
    return Inconsistency(on_inconsistent, rows, methods, names, changed)


def _believed_methods(rows, tc, rc, oc, start, resolved, own, by_start) -> np.ndarray:
    """For each row of ``rows``: the method (code) of the opponent's row of the same
    conflict that overlaps it longest (the first such row in file order on a tie)."""
    i, j = reciprocal_pairs(tc, rc, oc, start, resolved, by_start)
    i, j = np.r_[i, j], np.r_[j, i]  # a pair may be listed in one direction only
    keep = np.isin(i, rows)
    i, j = i[keep], j[keep]
    overlap = np.minimum(resolved[i], resolved[j]) - np.maximum(start[i], start[j])
    # longest overlap first, then the earliest row: the first entry of each row wins
    order = np.lexsort((j, -overlap, i))
    i, j = i[order], j[order]
    first = np.r_[True, i[1:] != i[:-1]]
    best = dict(zip(i[first].tolist(), own[j[first]].tolist(), strict=True))
    return np.array([best[int(r)] for r in rows], dtype=np.int64)
