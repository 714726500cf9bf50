"""The LCT cycle model: per-conflict intervals and costs of every joint choice of two robots.

An LCT task seen by two robots is a sequence of conflicts (thesis §5.1, Figure 5.1).  At
each conflict both robots choose a coordination method simultaneously; the joint choice
``(α, β)`` is executed for the robots' *active* times, then the robots go back to the task
for their *passive* times, and the next conflict starts at the end of the cycle.  Robot
``r`` earns ``gain(passive time) − w·cost`` per cycle.  This module holds the data of that
description and its constructors (arrays, the model JSON file, per-cell means, an event
log); :mod:`lctgames.extensive.lct_tree` builds the game tree from it and
:mod:`lctgames.extensive.reduction` checks the Assumption-1 reduction.

A :class:`CycleModel` holds, per conflict index ``j`` (a *schedule*; a single entry is the
stationary model of Assumption 1), per robot ``r`` and per joint choice ``(α, β)`` (``α``
is robot 1's method, ``β`` robot 2's), the active time ``I^a``, passive time ``I^p`` and
non-time cost ``C^c``; arrays are indexed ``[j, r, α, β]``.  After the last schedule entry
the last entry repeats.  An optional ``gain_scale[j]`` multiplies the gain at conflict
``j`` (e.g. gains falling as the pucks near the goal run out).

**Cycle length of a joint choice.**  Both robots enter every conflict together (thesis
§5.1: conflicts always involve the two robots, who enter them at the same time), so the
next conflict of robot 1 *is* the next conflict of robot 2 and the cycle length
``L(α, β) = I^a_r(α, β) + I^p_r(α, β)`` is a property of the joint choice, the same for both
robots.  A model whose two robots' cycles disagree is rejected (``cycle="strict"``) or
reconciled (``cycle="mean"``: ``L`` is the mean of the two cycles, raised to the longer
active time if needed, and each robot's passive time becomes ``L − I^a_r``; used for
per-cell means measured from event data, where the two robots' cycles never agree
exactly).  With that, ``K(α, β) = T / (I^a + I^p)`` is the same number for both robots, as
in :func:`lctgames.games.lct.lct_games`.


Model JSON file (``lctgames tree MODEL.json``)
----------------------------------------------
::

    {
      "methods": ["noise", "repel"],
      "symmetric": true,
      "active":  [[1.0, 2.0], [1.5, 3.0]],
      "passive": [[9.0, 8.0], [8.5, 7.0]],
      "cost":    [[0.5, 0.2], [0.3, 0.1]],
      "weight": 1.0,
      "gain": {"type": "linear", "k": 1.0},
      "cycle": "strict",
      "schedule": [{"gain_scale": 1.0}, {"passive": [[...], [...]], "gain_scale": 0.8}],
      "horizon": 50.0
    }

- ``symmetric`` (default ``true``): ``active``/``passive``/``cost`` are one robot's tables
  ``[own method][opponent's method]``; robot 2 uses the transposed tables (homogeneous
  robots).  With ``false`` each is ``{"robot1": [[...]], "robot2": [[...]]}``, both indexed
  ``[robot 1's method][robot 2's method]``.
- ``gain``: ``{"type": ..., params}`` with types ``linear`` (``k·x``), ``affine``
  (``k·x + c``), ``power`` (``k·x^gamma``), ``log`` (``k·log(1 + x/s)``) and ``saturating``
  (``k·(1 − exp(−x/s))``); default ``linear`` with ``k = 1``.
- ``weight``: the cost weight ``w`` (default 1).  ``cycle``: ``"strict"`` or ``"mean"``
  (see above).
- ``schedule`` (optional): a list, one entry per conflict index, each an object that may
  override ``active``, ``passive``, ``cost`` (same layout as the top-level tables) and set
  ``gain_scale`` (default 1).  The top-level tables are the defaults for missing fields;
  after the last entry, the last entry repeats.
- ``horizon`` (optional): default ``T`` for the CLI (``--horizon`` overrides).


Examples
--------
>>> model = model_from_dict({
...     "methods": ["noise", "repel"],
...     "active": [[1.0, 2.0], [2.0, 3.0]],
...     "passive": [[9.0, 8.0], [8.0, 7.0]],
...     "cost": [[0.5, 0.2], [0.2, 0.1]],
... })
>>> model.cycle_length[0].tolist()
[[10.0, 10.0], [10.0, 10.0]]
>>> model.cycle_payoffs(0)[0].tolist()   # robot 1: gain(I^p) - w·C
[[8.5, 7.8], [7.8, 6.9]]

References
----------
thesis §5.1–5.2, Figure 5.1, Assumption 1, Tables 5.1–5.3, eqs. 5.1–5.8.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.io import read_json_file
from lctgames.core.validation import (
    NON_NEGATIVE,
    POSITIVE,
    WEIGHT,
    check_label,
    check_magnitudes,
    check_positive,
)
from lctgames.errors import LctInputError
from lctgames.events import CellStats, EventLog, cell_stats, intervals
from lctgames.games.gains import Gain

__all__ = [
    "CycleModel",
    "reconcile_cycles",
    "model_from_dict",
    "load_model",
    "model_from_cells",
    "model_from_events",
    "joint_cells",
]

#: A gain: a :class:`Gain`, its JSON dict or string spec, or a vectorized callable.
GainLike = Gain | dict | str | Callable[[np.ndarray], np.ndarray] | None


def _table(values: ArrayLike, name: str) -> np.ndarray:
    """``values`` as a float array of finite numbers >= 0."""
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise LctInputError(f"{name} must be an array of numbers, got {values!r:.80}") from None
    check_magnitudes(name, arr)  # finite, and small enough for K * u to stay finite
    if np.any(arr < 0):
        bad = tuple(int(i) for i in np.argwhere(arr < 0)[0])
        raise LctInputError(f"{name}{list(bad)} must be >= 0, got {arr[bad]}")
    return arr


def reconcile_cycles(
    active: np.ndarray, passive: np.ndarray, rule: str = "strict"
) -> tuple[np.ndarray, np.ndarray, float]:
    """Make both robots' cycle lengths equal per joint choice (``[j, r, α, β]`` arrays).

    Returns ``(passive, cycle, max_adjustment)``, ``cycle`` of shape ``(S, n, n)``.
    ``rule="strict"`` raises if the two cycles differ by more than ``1e-9`` relative;
    ``rule="mean"`` sets ``L`` to the mean of the two cycles (at least the longer active
    time) and each passive time to ``L − I^a_r``.
    """
    cyc = active + passive
    L = cyc.mean(axis=1)
    if rule == "strict":
        gap = np.abs(cyc[:, 0] - cyc[:, 1])
        bad = gap > 1e-9 * np.maximum(1.0, L)
        if np.any(bad):
            j, a, b = (int(i) for i in np.argwhere(bad)[0])
            raise LctInputError(
                f"the two robots' cycles I^a + I^p differ at conflict index {j}, joint choice "
                f"({a}, {b}): {cyc[j, 0, a, b]:g} vs {cyc[j, 1, a, b]:g}; both robots enter "
                "each conflict together, so they must agree (use cycle='mean' to reconcile)"
            )
        return passive, L, 0.0
    if rule != "mean":
        raise LctInputError(f"cycle rule must be 'strict' or 'mean', got {rule!r}")
    L = np.maximum(L, active.max(axis=1))
    new_passive = L[:, None] - active
    return new_passive, L, float(np.max(np.abs(new_passive - passive)))


@dataclass(frozen=True, eq=False, init=False)
class CycleModel:
    """Per-conflict active/passive times and costs of every joint choice, for two robots.

    Parameters
    ----------
    methods : sequence of str
        The coordination methods ``M`` (the same for both robots).
    active, passive, cost : array_like, shape (S, 2, n, n) or (2, n, n)
        ``[conflict index j, robot r, robot 1's method α, robot 2's method β]``; a 3-D array
        is a stationary model (``S = 1``).  Non-negative, finite.
    gain : Gain, dict, str or callable, optional
        Gain of passive time (default ``gain(x) = x``).  A callable must be vectorized.
    weight : float
        Cost weight ``w`` in ``gain(I^p) − w·C^c`` (thesis uses 0.3 for fuel).
    gain_scale : array_like, shape (S',), optional
        Multiplier of the gain at each conflict index (default 1).  If its length differs
        from the tables', the shorter of the two repeats its last entry.
    cycle : {"strict", "mean"}
        How the two robots' cycle lengths are made equal (module docstring).
    name : str
        Carried into reports.

    Attributes
    ----------
    cycle_length : ndarray, shape (S, n, n)
        ``L(α, β)`` per conflict index, the same for both robots.
    cycle_adjustment : float
        Largest change to a passive time made by ``cycle="mean"`` (0 when strict).

    Raises
    ------
    LctInputError
        Bad shapes, negative or non-finite values, zero cycle length, disagreeing cycles.
    """

    # The fields hold the checked values (read-only arrays of shape (S, 2, n, n), the gain
    # as a callable); __init__ takes what the parameters above allow, so it is written out.
    methods: tuple[str, ...]
    active: np.ndarray
    passive: np.ndarray
    cost: np.ndarray
    gain: Gain | Callable[[np.ndarray], np.ndarray]
    weight: float
    gain_scale: np.ndarray
    cycle: str
    name: str
    cycle_length: np.ndarray = field(repr=False)
    cycle_adjustment: float = 0.0

    def __init__(
        self,
        methods: Sequence[str],
        active: ArrayLike,
        passive: ArrayLike,
        cost: ArrayLike,
        gain: GainLike = None,
        weight: float = 1.0,
        gain_scale: ArrayLike | None = None,
        cycle: str = "strict",
        name: str = "",
    ) -> None:
        given = {"active": active, "passive": passive, "cost": cost}
        names = tuple(check_label(f"methods[{k}]", m) for k, m in enumerate(methods))
        n = len(names)
        if n == 0 or len(set(names)) != n:
            raise LctInputError(f"methods must be non-empty and unique, got {list(names)}")
        arrs = {}
        for key in ("active", "passive", "cost"):
            arr = _table(given[key], key)
            if arr.ndim == 3:
                arr = arr[None]
            if arr.ndim != 4 or arr.shape[1:] != (2, n, n) or arr.shape[0] == 0:
                raise LctInputError(
                    f"{key} must have shape (S, 2, {n}, {n}) or (2, {n}, {n}), got "
                    f"{np.shape(given[key])}"
                )
            arrs[key] = arr
        shapes = {a.shape[0] for a in arrs.values()}
        if len(shapes) != 1:
            raise LctInputError(
                "active, passive and cost must have the same number of conflict indices, got "
                + ", ".join(f"{k}: {a.shape[0]}" for k, a in arrs.items())
            )
        S = arrs["active"].shape[0]
        passive_r, L, adj = reconcile_cycles(arrs["active"], arrs["passive"], cycle)
        if np.any(L <= 0):
            j, a, b = (int(i) for i in np.argwhere(L <= 0)[0])
            raise LctInputError(
                f"cycle length I^a + I^p must be > 0, got 0 at conflict index {j}, joint choice "
                f"({names[a]}, {names[b]})"
            )
        scale = np.ones(S) if gain_scale is None else _table(gain_scale, "gain_scale")
        if scale.ndim != 1 or scale.size == 0:
            raise LctInputError(
                f"gain_scale must be a 1-D list of numbers, got shape {scale.shape}"
            )
        if scale.size != S:
            # the shorter schedule repeats its last entry
            S = max(S, scale.size)
            scale = _repeat_last(scale, S)
            arrs = {k: _repeat_last(a, S) for k, a in arrs.items()}
            passive_r, L = _repeat_last(passive_r, S), _repeat_last(L, S)
        w = WEIGHT.check("weight", weight)
        g = gain if callable(gain) else Gain.from_spec(gain)
        for key, arr in (
            ("active", arrs["active"]),
            ("passive", passive_r),
            ("cost", arrs["cost"]),
        ):
            arr = np.ascontiguousarray(arr)
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        L.setflags(write=False)
        scale.setflags(write=False)
        object.__setattr__(self, "methods", names)
        object.__setattr__(self, "gain", g)
        object.__setattr__(self, "weight", w)
        object.__setattr__(self, "gain_scale", scale)
        object.__setattr__(self, "cycle", cycle)
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "cycle_length", L)
        object.__setattr__(self, "cycle_adjustment", adj)

    @classmethod
    def symmetric(
        cls,
        methods: Sequence[str],
        active: ArrayLike,
        passive: ArrayLike,
        cost: ArrayLike,
        gain: GainLike = None,
        weight: float = 1.0,
        gain_scale: ArrayLike | None = None,
        cycle: str = "strict",
        name: str = "",
    ) -> CycleModel:
        """A model of homogeneous robots from one robot's tables ``[own, opponent]``.

        ``active`` etc. have shape ``(n, n)`` (stationary) or ``(S, n, n)`` (schedule);
        robot 2 at joint choice ``(α, β)`` uses the entry ``[β, α]``.
        """
        tabs = []
        for key, values in (("active", active), ("passive", passive), ("cost", cost)):
            arr = _table(values, key)
            if arr.ndim == 2:
                arr = arr[None]
            if arr.ndim != 3:
                raise LctInputError(f"{key} must be an (n, n) or (S, n, n) table, got {arr.shape}")
            tabs.append(np.stack([arr, np.swapaxes(arr, 1, 2)], axis=1))
        act, pas, cst = tabs
        return cls(methods, act, pas, cst, gain, weight, gain_scale, cycle, name)

    @property
    def n(self) -> int:
        """Number of methods ``|M|``."""
        return len(self.methods)

    @property
    def n_schedule(self) -> int:
        """Number of conflict indices in the schedule (1 = stationary model)."""
        return self.active.shape[0]

    @property
    def is_stationary(self) -> bool:
        """True when every conflict index has the same values (Assumption 1 holds)."""
        return all(
            bool(np.all(arr == arr[:1])) for arr in (self.active, self.passive, self.cost)
        ) and bool(np.all(self.gain_scale == self.gain_scale[0]))

    def cycle_payoffs(self, j: int) -> np.ndarray:
        """Per-robot payoff of one complete cycle at conflict ``j``, shape (2, n, n)."""
        s = min(j, self.n_schedule - 1)
        return (
            self.gain_scale[s] * np.asarray(self.gain(self.passive[s])) - self.weight * self.cost[s]
        )

    def basis(self, how: str | CycleModel = "mean") -> CycleModel:
        """The stationary model Assumption 1 would assume.

        ``how="mean"``: every quantity averaged over the schedule entries; ``"first"``:
        the first conflict's values; a stationary :class:`CycleModel` with the same
        methods is used as it is (e.g. the all-events cell means of a log whose schedule
        was drawn per conflict index).  A stationary model is its own basis.
        """
        if isinstance(how, CycleModel):
            if how.methods != self.methods or how.n_schedule != 1:
                raise LctInputError(
                    "a basis model must be stationary and have the same methods, got "
                    f"{how.n_schedule} schedule entries and methods {list(how.methods)}"
                )
            return how
        if self.n_schedule == 1 and how in ("mean", "first"):
            return self
        if how == "first":
            sl = slice(0, 1)
            pick = (self.active[sl], self.passive[sl], self.cost[sl], self.gain_scale[sl])
        elif how == "mean":
            pick = tuple(
                arr.mean(axis=0, keepdims=True)
                for arr in (self.active, self.passive, self.cost, self.gain_scale)
            )
        else:
            raise LctInputError(f"basis must be 'mean' or 'first', got {how!r}")
        return CycleModel(
            self.methods,
            pick[0],
            pick[1],
            pick[2],
            self.gain,
            self.weight,
            pick[3],
            "mean",
            self.name,
        )

    def to_dict(self) -> dict[str, Any]:
        """The model JSON structure (per-robot layout, schedule when non-stationary)."""
        if not isinstance(self.gain, Gain):
            raise LctInputError("a model with a Python callable gain cannot be written as JSON")

        def tabs(s: int) -> dict:
            return {
                key: {"robot1": arr[s, 0].tolist(), "robot2": arr[s, 1].tolist()}
                for key, arr in (
                    ("active", self.active),
                    ("passive", self.passive),
                    ("cost", self.cost),
                )
            }

        out: dict[str, Any] = {"methods": list(self.methods), "symmetric": False, **tabs(0)}
        out["weight"] = self.weight
        out["gain"] = self.gain.to_dict()
        if self.n_schedule > 1 or self.gain_scale[0] != 1.0:
            out["schedule"] = [
                {**tabs(s), "gain_scale": float(self.gain_scale[s])} for s in range(self.n_schedule)
            ]
        if self.name:
            out["name"] = self.name
        return out


def _model_tables(
    data: dict[str, Any], key: str, symmetric: bool, n: int, where: str
) -> np.ndarray:
    """One of active/passive/cost from the JSON structure, as (2, n, n)."""
    value = data[key]
    if symmetric:
        arr = _check_matrix(value, f"{where}'{key}'", n)
        return np.stack([arr, arr.T])
    if not isinstance(value, dict) or set(value) != {"robot1", "robot2"}:
        raise LctInputError(
            f"{where}'{key}' must be an object with 'robot1' and 'robot2' tables when "
            "'symmetric' is false"
        )
    return np.stack(
        [_check_matrix(value[r], f"{where}'{key}'.{r}", n) for r in ("robot1", "robot2")]
    )


def _check_matrix(value: Any, where: str, n: int) -> np.ndarray:
    """An ``n x n`` JSON table (list of lists) of finite numbers >= 0."""
    if not isinstance(value, list) or len(value) != n:
        raise LctInputError(f"{where} must be a list of {n} rows, got {value!r:.80}")
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != n:
            raise LctInputError(f"{where} row {i} must be a list of {n} numbers, got {row!r:.80}")
        for j, v in enumerate(row):
            NON_NEGATIVE.check(f"{where} row {i} column {j}", v)
    return np.array(value, dtype=float)


def model_from_dict(data: Any, source: str = "<model>") -> CycleModel:
    """Build a :class:`CycleModel` from the model JSON structure (module docstring).

    Raises
    ------
    LctInputError
        Naming ``source`` and the field at fault.
    """
    if not isinstance(data, dict):
        raise LctInputError(f"{source}: a model file must hold a JSON object")
    known = {
        "methods",
        "symmetric",
        "active",
        "passive",
        "cost",
        "weight",
        "gain",
        "cycle",
        "schedule",
        "horizon",
        "name",
        "format",
    }
    unknown = sorted(set(data) - known)
    if unknown:
        raise LctInputError(f"{source}: unknown field(s) {unknown}; known: {sorted(known)}")
    methods = data.get("methods")
    if not isinstance(methods, list) or not methods:
        raise LctInputError(f"{source}: field 'methods' must be a non-empty list of names")
    for k, m in enumerate(methods):
        check_label(f"{source}: field 'methods[{k}]'", m)
    n = len(methods)
    symmetric = data.get("symmetric", True)
    if not isinstance(symmetric, bool):
        raise LctInputError(f"{source}: field 'symmetric' must be true or false")
    schedule = data.get("schedule")
    if schedule is not None and (not isinstance(schedule, list) or not schedule):
        raise LctInputError(f"{source}: field 'schedule' must be a non-empty list of objects")
    entries = schedule if schedule is not None else [{}]
    base = {}
    for key in ("active", "passive", "cost"):
        if key in data:
            base[key] = _model_tables(data, key, symmetric, n, f"{source}: field ")
    tabs: dict[str, list] = {"active": [], "passive": [], "cost": []}
    scales = []
    for j, entry in enumerate(entries):
        where = f"{source}: schedule[{j}] field "
        if not isinstance(entry, dict):
            raise LctInputError(f"{source}: schedule[{j}] must be an object")
        extra = sorted(set(entry) - {"active", "passive", "cost", "gain_scale"})
        if extra:
            raise LctInputError(f"{source}: schedule[{j}] has unknown field(s) {extra}")
        for key in tabs:
            if key in entry:
                tabs[key].append(_model_tables(entry, key, symmetric, n, where))
            elif key in base:
                tabs[key].append(base[key])
            else:
                raise LctInputError(f"{source}: missing field '{key}' (top level or schedule[{j}])")
        scales.append(POSITIVE.check(f"{where}'gain_scale'", entry.get("gain_scale", 1.0)))
    weight = WEIGHT.check(f"{source}: field 'weight'", data.get("weight", 1.0))
    try:
        return CycleModel(
            methods,
            np.stack(tabs["active"]),
            np.stack(tabs["passive"]),
            np.stack(tabs["cost"]),
            Gain.from_spec(data.get("gain"), f"{source}: field 'gain'"),
            weight,
            np.array(scales),
            _text_field(data, "cycle", "strict", source),
            _text_field(data, "name", "", source),
        )
    except LctInputError as exc:
        msg = str(exc)
        raise LctInputError(msg if msg.startswith(source) else f"{source}: {msg}") from None


def _text_field(data: dict, key: str, default: str, source: str) -> str:
    value = data.get(key, default)
    if not isinstance(value, str):
        raise LctInputError(f"{source}: field '{key}' must be a string, got {value!r:.60}")
    return value


def load_model(path: str | Path) -> tuple[CycleModel, float | None]:
    """Read a model JSON file; returns the model and its ``horizon`` field (or None)."""
    path = Path(path)
    data = read_json_file(path, "model file")
    model = model_from_dict(data, str(path))
    horizon = data.get("horizon")
    if horizon is not None:
        horizon = check_positive(f"{path}: field 'horizon'", horizon)
    return model, horizon


def model_from_cells(
    cells: CellStats, gain: GainLike = None, weight: float = 1.0, name: str = ""
) -> CycleModel:
    """A stationary symmetric model from per-cell means (e.g.
    :func:`lctgames.events.ei.cell_stats`).

    ``cells`` needs ``methods``, ``mean_active``, ``mean_passive`` and ``mean_cost``
    (``[own, opponent]`` arrays).  Measured cycles of the two robots in a cell never agree
    exactly, so they are reconciled with ``cycle="mean"``; see
    :attr:`CycleModel.cycle_adjustment`.

    Raises
    ------
    LctInputError
        A cell without data (NaN means), naming the cells' source (the event log).
    """
    arrays = []
    for key in ("mean_active", "mean_passive", "mean_cost"):
        arr = np.asarray(getattr(cells, key), dtype=float)
        if not np.all(np.isfinite(arr)):
            i, j = (int(v) for v in np.argwhere(~np.isfinite(arr))[0])
            raise LctInputError(
                f"{getattr(cells, 'source', '<cells>')}: cell ({cells.methods[i]}, "
                f"{cells.methods[j]}) has no uncensored events ({key} is {arr[i, j]}); "
                "every joint choice needs data to build a tree"
            )
        arrays.append(arr)
    act, pas, cst = arrays
    return CycleModel.symmetric(
        cells.methods, act, pas, cst, gain=gain, weight=weight, cycle="mean", name=name
    )


def joint_cells(log: EventLog, methods: Sequence[str]):
    """Each event's joint cell and whether it is usable for cell means.

    Returns ``(own, opp, intervals, usable)``: the indices of the event's method and of
    its opponent's in ``methods`` (-1 where unknown), the log's
    :func:`~lctgames.events.intervals`, and ``usable`` (both methods known, not censored).
    """
    own = log.index("method", methods)
    opp = log.index("opponent_method", methods)
    iv = intervals(log)
    return own, opp, iv, (own >= 0) & (opp >= 0) & ~iv.censored


def model_from_events(
    log: EventLog,
    *,
    weight: float = 1.0,
    gain: GainLike = None,
    schedule: int | None = None,
    name: str = "",
) -> CycleModel:
    """A symmetric cycle model from a conflict-event log.

    Parameters
    ----------
    log : lctgames.events.EventLog
        Needs ``opponent_method`` (joint cells).
    weight : float
        Cost weight ``w``.
    gain : Gain, dict or str, optional
    schedule : int, optional
        ``None``: a stationary model from the per-cell means (:func:`model_from_cells`).
        ``S``: a schedule drawn from the data: entry ``j < S - 1`` holds the per-cell
        means over the events that are their robot's ``j``-th conflict of the trial
        (``j = 0`` first), entry ``S - 1`` those of every later conflict.  A cell with no
        usable event at some index takes that cell's overall mean; the model's ``name``
        then says how many schedule cells were filled.  The two robots' cycles are
        reconciled with ``cycle="mean"`` as in :func:`model_from_cells`.
    name : str

    Raises
    ------
    LctInputError
        Missing joint cells, a cell without any usable event, bad ``schedule``.
    """
    cells = cell_stats(log, weight=weight)
    base = model_from_cells(cells, gain, weight, name)
    if schedule is None:
        return base
    if isinstance(schedule, bool) or not isinstance(schedule, int) or schedule < 1:
        raise LctInputError(f"schedule must be a whole number >= 1, got {schedule!r}")
    methods = cells.methods
    n = len(methods)
    own, opp, iv, usable = joint_cells(log, methods)
    order = log.order  # by (trial, robot, start)
    t, r = log.codes("trial")[0][order], log.codes("robot")[0][order]
    new_group = np.ones(len(log), dtype=bool)
    new_group[1:] = (t[1:] != t[:-1]) | (r[1:] != r[:-1])
    starts = np.flatnonzero(new_group)
    rank = np.arange(len(log)) - np.repeat(starts, np.diff(np.r_[starts, len(log)]))
    conflict = np.empty(len(log), dtype=np.int64)
    conflict[order] = np.minimum(rank, schedule - 1)
    key = (conflict * n + own) * n + opp
    size = schedule * n * n
    rows = np.flatnonzero(usable)
    cnt = np.bincount(key[rows], minlength=size).astype(float)
    tabs = []
    fills = 0
    overall = (cells.mean_active, cells.mean_passive, cells.mean_cost)
    for values, fallback in zip((iv.active, iv.passive, log.cost), overall, strict=True):
        tot = np.bincount(key[rows], weights=np.asarray(values, dtype=float)[rows], minlength=size)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = (tot / cnt).reshape(schedule, n, n)
        empty = (cnt == 0).reshape(schedule, n, n)
        fills = int(empty.sum())
        tabs.append(np.where(empty, fallback[None], mean))
    label = name or "events"
    if fills:
        label += f"; {fills} of {size} schedule cells had no events, overall cell means used"
    act, pas, cst = tabs
    return CycleModel.symmetric(
        methods, act, pas, cst, gain=gain, weight=weight, cycle="mean", name=label
    )


def _repeat_last(arr: np.ndarray, size: int) -> np.ndarray:
    """``arr`` extended along axis 0 to ``size`` entries by repeating its last entry."""
    return np.concatenate([arr, np.repeat(arr[-1:], size - arr.shape[0], axis=0)])
