"""LCT extensive-form games for two robots, and the Assumption-1 reduction.

An LCT task seen by two robots is a sequence of conflicts (thesis §5.1, Figure 5.1).  At
each conflict both robots choose a coordination method simultaneously; the joint choice
``(α, β)`` is executed for the robots' *active* times, then the robots go back to the task
for their *passive* times, and the next conflict starts at the end of the cycle.  The game
ends when the total time ``T`` runs out; the last cycle is truncated at ``T``.  Robot ``r``
earns ``gain(passive time) − w·cost`` per cycle.

Cycle model
-----------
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
in :func:`lctgames.lct.lct_games`.

**Truncation.**  Conflict ``j`` starts at ``t_j`` (the first at time 0).  If the cycle
fits, ``T − t_j ≥ L``, robot ``r`` earns ``gain_scale_j·gain(I^p_r) − w·C^c_r``; otherwise
the active phase is cut at ``T`` (cost prorated over the active time) and the passive time
is what is left, ``min(I^p_r, max(0, T − t_j − I^a_r))``, with no gain when nothing is left.
A next conflict exists only when ``T − t_j − L > 10⁻⁹·T`` (so float round-off in the clock
never creates an extra, empty conflict).

Information structures
----------------------
``observed=False`` (the thesis's): a robot never observes the other's choices; it
remembers its own past choices (perfect recall) and knows the conflict index.  Robot 1's
information set at conflict ``j`` is its own past choices; robot 2's likewise (so robot 2
does not see robot 1's simultaneous choice either).  ``observed=True``: both robots observe
the joint choice after each cycle; robot 1's information sets are single nodes and robot
2's group the ``|M|`` nodes that follow one robot-1 node (simultaneous move).

Tree storage
------------
A :class:`GameTree` stores the tree as flat NumPy arrays in breadth-first order (children
of a node are contiguous and in action order, levels are contiguous): ``parent``,
``action`` (index of the action leading to the node), ``player`` (0, 1, ...; ``-1``
terminal, ``-2`` chance), ``infoset`` (global id, ``-1`` if none), ``payoffs`` (cumulative
payoff from the root, so at a leaf the final payoff), ``edge_prob`` (chance probability of
the edge into the node), plus per-infoset ``infoset_player`` and action labels.  The LCT
builder (:func:`build_tree`) grows it level by level with vectorized NumPy, so trees of
10^6 nodes take well under a second; no Python object per node.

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

References
----------
thesis §5.1–5.2, Figure 5.1, Assumption 1, Tables 5.1–5.3, eqs. 5.1–5.8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.errors import LctInputError
from lctgames.gains import Gain
from lctgames.games import MatrixGame

__all__ = [
    "Gain",
    "CycleModel",
    "GameTree",
    "LctTree",
    "TreeSummary",
    "ReductionReport",
    "build_tree",
    "expected_payoffs",
    "stationary_behaviour",
    "best_response",
    "tree_regret",
    "stationary_payoffs",
    "induced_matrix",
    "path_payoffs",
    "assumption1_game",
    "reduction_check",
    "model_from_dict",
    "load_model",
    "model_from_cells",
    "model_from_events",
    "DEFAULT_MAX_NODES",
]

#: Refuse to build trees larger than this unless ``max_nodes`` is raised.
DEFAULT_MAX_NODES = 5_000_000

# Relative slack on the clock: a conflict needs more than this fraction of T left.
_CLOCK_EPS = 1e-9


# --------------------------------------------------------------------------- cycle model


def _table(values: Any, name: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise LctInputError(f"{name} must be an array of numbers, got {values!r}") from None
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise LctInputError(f"{name}{list(bad)} must be finite, got {arr[bad]}")
    if np.any(arr < 0):
        bad = tuple(int(i) for i in np.argwhere(arr < 0)[0])
        raise LctInputError(f"{name}{list(bad)} must be >= 0, got {arr[bad]}")
    return arr


def reconcile_cycles(active: np.ndarray, passive: np.ndarray, rule: str = "strict"):
    """Make both robots' cycle lengths equal per joint choice (``[j, r, α, β]`` arrays).

    Returns ``(passive, cycle, max_adjustment)``.  ``rule="strict"`` raises if the two
    cycles differ by more than ``1e-9`` relative; ``rule="mean"`` sets ``L`` to the mean
    of the two cycles (at least the longer active time) and each passive time to
    ``L − I^a_r``.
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


@dataclass(frozen=True, eq=False)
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

    methods: tuple[str, ...]
    active: np.ndarray
    passive: np.ndarray
    cost: np.ndarray
    gain: Any = None
    weight: float = 1.0
    gain_scale: np.ndarray | None = None
    cycle: str = "strict"
    name: str = ""
    cycle_length: np.ndarray = field(init=False, repr=False)
    cycle_adjustment: float = field(init=False, default=0.0)

    def __post_init__(self) -> None:
        methods = tuple(str(m) for m in self.methods)
        n = len(methods)
        if n == 0 or len(set(methods)) != n:
            raise LctInputError(f"methods must be non-empty and unique, got {list(methods)}")
        arrs = {}
        for key in ("active", "passive", "cost"):
            arr = _table(getattr(self, key), key)
            if arr.ndim == 3:
                arr = arr[None]
            if arr.ndim != 4 or arr.shape[1:] != (2, n, n) or arr.shape[0] == 0:
                raise LctInputError(
                    f"{key} must have shape (S, 2, {n}, {n}) or (2, {n}, {n}), got "
                    f"{np.shape(getattr(self, key))}"
                )
            arrs[key] = arr
        shapes = {a.shape[0] for a in arrs.values()}
        if len(shapes) != 1:
            raise LctInputError(
                "active, passive and cost must have the same number of conflict indices, got "
                + ", ".join(f"{k}: {a.shape[0]}" for k, a in arrs.items())
            )
        S = arrs["active"].shape[0]
        passive, L, adj = reconcile_cycles(arrs["active"], arrs["passive"], self.cycle)
        if np.any(L <= 0):
            j, a, b = (int(i) for i in np.argwhere(L <= 0)[0])
            raise LctInputError(
                f"cycle length I^a + I^p must be > 0, got 0 at conflict index {j}, joint choice "
                f"({methods[a]}, {methods[b]})"
            )
        scale = np.ones(S) if self.gain_scale is None else _table(self.gain_scale, "gain_scale")
        if scale.ndim != 1 or scale.size == 0:
            raise LctInputError(
                f"gain_scale must be a 1-D list of numbers, got shape {scale.shape}"
            )
        if scale.size != S:
            # the shorter schedule repeats its last entry
            S = max(S, scale.size)
            scale = np.concatenate([scale, np.repeat(scale[-1:], S - scale.size)])
            arrs = {
                k: np.concatenate([a, np.repeat(a[-1:], S - a.shape[0], axis=0)])
                for k, a in arrs.items()
            }
            passive = np.concatenate(
                [passive, np.repeat(passive[-1:], S - passive.shape[0], axis=0)]
            )
            L = np.concatenate([L, np.repeat(L[-1:], S - L.shape[0], axis=0)])
        w = self.weight
        if isinstance(w, bool) or not isinstance(w, int | float) or not math.isfinite(w):
            raise LctInputError(f"weight must be a finite number, got {w!r}")
        gain = self.gain if callable(self.gain) else Gain.from_spec(self.gain)
        for key, arr in (("active", arrs["active"]), ("passive", passive), ("cost", arrs["cost"])):
            arr = np.ascontiguousarray(arr)
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        L.setflags(write=False)
        scale.setflags(write=False)
        object.__setattr__(self, "methods", methods)
        object.__setattr__(self, "gain", gain)
        object.__setattr__(self, "weight", float(w))
        object.__setattr__(self, "gain_scale", scale)
        object.__setattr__(self, "cycle_length", L)
        object.__setattr__(self, "cycle_adjustment", adj)

    @classmethod
    def symmetric(
        cls,
        methods,
        active,
        passive,
        cost,
        gain=None,
        weight: float = 1.0,
        gain_scale=None,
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
        return cls(methods, *tabs, gain, weight, gain_scale, cycle, name)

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

    def basis(self, how: Any = "mean") -> CycleModel:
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

    def to_dict(self) -> dict:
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


def _model_tables(data: dict, key: str, symmetric: bool, n: int, where: str) -> np.ndarray:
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
    if not isinstance(value, list) or len(value) != n:
        raise LctInputError(f"{where} must be a list of {n} rows, got {value!r:.80}")
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != n:
            raise LctInputError(f"{where} row {i} must be a list of {n} numbers, got {row!r:.80}")
        for j, v in enumerate(row):
            ok = isinstance(v, int | float) and not isinstance(v, bool)
            if not ok or not math.isfinite(v) or v < 0:
                raise LctInputError(
                    f"{where} row {i} column {j} must be a finite number >= 0, got {v!r}"
                )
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
        scale = entry.get("gain_scale", 1.0)
        if (
            isinstance(scale, bool)
            or not isinstance(scale, int | float)
            or not math.isfinite(scale)
        ):
            raise LctInputError(f"{where}'gain_scale' must be a finite number, got {scale!r}")
        scales.append(float(scale))
    weight = data.get("weight", 1.0)
    if isinstance(weight, bool) or not isinstance(weight, int | float):
        raise LctInputError(f"{source}: field 'weight' must be a number, got {weight!r}")
    try:
        return CycleModel(
            methods,
            np.stack(tabs["active"]),
            np.stack(tabs["passive"]),
            np.stack(tabs["cost"]),
            Gain.from_spec(data.get("gain"), f"{source}: field 'gain'"),
            weight,
            np.array(scales),
            str(data.get("cycle", "strict")),
            str(data.get("name", "")),
        )
    except LctInputError as exc:
        msg = str(exc)
        raise LctInputError(msg if msg.startswith(source) else f"{source}: {msg}") from None


def load_model(path: str | Path) -> tuple[CycleModel, float | None]:
    """Read a model JSON file; returns the model and its ``horizon`` field (or None)."""
    from lctgames.io import read_json_file

    path = Path(path)
    data = read_json_file(path, "model file")
    model = model_from_dict(data, str(path))
    horizon = data.get("horizon")
    if horizon is not None:
        horizon = _check_horizon(horizon, f"{path}: field 'horizon'")
    return model, horizon


def model_from_cells(cells: Any, gain=None, weight: float = 1.0, name: str = "") -> CycleModel:
    """A stationary symmetric model from per-cell means (e.g. :func:`lctgames.ei.cell_stats`).

    ``cells`` needs ``methods``, ``mean_active``, ``mean_passive`` and ``mean_cost``
    (``[own, opponent]`` arrays).  Measured cycles of the two robots in a cell never agree
    exactly, so they are reconciled with ``cycle="mean"``; see
    :attr:`CycleModel.cycle_adjustment`.  Cells without data (NaN) are an error.
    """
    arrays = []
    for key in ("mean_active", "mean_passive", "mean_cost"):
        arr = np.asarray(getattr(cells, key), dtype=float)
        if not np.all(np.isfinite(arr)):
            i, j = (int(v) for v in np.argwhere(~np.isfinite(arr))[0])
            raise LctInputError(
                f"cell ({cells.methods[i]}, {cells.methods[j]}) has no uncensored events "
                f"({key} is {arr[i, j]}); every joint choice needs data to build a tree"
            )
        arrays.append(arr)
    return CycleModel.symmetric(
        cells.methods, *arrays, gain=gain, weight=weight, cycle="mean", name=name
    )


def model_from_events(
    log: Any,
    *,
    weight: float = 1.0,
    gain=None,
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
    from lctgames.ei import cell_stats
    from lctgames.events import intervals

    try:
        cells = cell_stats(log, weight=weight)
    except ValueError as exc:
        raise LctInputError(str(exc)) from None
    base = model_from_cells(cells, gain, weight, name)
    if schedule is None:
        return base
    if isinstance(schedule, bool) or not isinstance(schedule, int) or schedule < 1:
        raise LctInputError(f"schedule must be a whole number >= 1, got {schedule!r}")
    methods = cells.methods
    n = len(methods)
    index = {m: i for i, m in enumerate(methods)}
    own = np.array([index.get(m, -1) for m in log.method])
    opp = np.array([index.get(m, -1) for m in log.opponent_method])
    iv = intervals(log)
    usable = (own >= 0) & (opp >= 0) & ~iv.censored
    order = np.lexsort((log.start, log.robot, log.trial))
    t, r = log.trial[order], log.robot[order]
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
        label += f" ({fills} of {size} schedule cells had no events: overall cell means used)"
    return CycleModel.symmetric(methods, *tabs, gain=gain, weight=weight, cycle="mean", name=label)


def _check_horizon(horizon: Any, where: str = "horizon") -> float:
    ok = isinstance(horizon, int | float | np.floating | np.integer) and not isinstance(
        horizon, bool
    )
    if not ok or not math.isfinite(horizon) or horizon <= 0:
        raise LctInputError(f"{where} must be a positive finite number, got {horizon!r}")
    return float(horizon)


# --------------------------------------------------------------------------- trees


@dataclass(frozen=True)
class TreeSummary:
    """Sizes of a game tree: nodes, leaves, depth, information sets."""

    n_nodes: int
    n_leaves: int
    n_decision: int
    depth: int
    leaves_by_depth: dict
    infosets_by_player: dict
    max_infoset_size: int
    n_conflicts: tuple[int, int] | None = None

    def __str__(self) -> str:
        lines = [
            f"nodes {self.n_nodes}, leaves {self.n_leaves}, decision nodes {self.n_decision}, "
            f"depth {self.depth} (plies)",
            "leaves by depth: " + ", ".join(f"{d}: {c}" for d, c in self.leaves_by_depth.items()),
            "information sets: "
            + ", ".join(f"{p}: {c}" for p, c in self.infosets_by_player.items())
            + f" (largest has {self.max_infoset_size} nodes)",
        ]
        if self.n_conflicts is not None:
            lo, hi = self.n_conflicts
            lines.append(
                f"conflicts per play: {lo}..{hi}" if lo != hi else f"conflicts per play: {lo}"
            )
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class GameTree:
    """A finite extensive-form game stored as flat arrays in breadth-first order.

    Attributes
    ----------
    players : tuple of str
    parent : int64 array, shape (N,)
        Parent index (``-1`` for the root, node 0).  ``parent[i] < i``.
    action : int32 array
        Index of the action (child position) leading to the node (``-1`` at the root).
    player : int32 array
        Player index at decision nodes; ``-1`` terminal; ``-2`` chance.
    infoset : int64 array
        Global information-set id of decision nodes (``-1`` otherwise).
    payoffs : float array, shape (N, n_players)
        Cumulative payoff from the root to the node (at leaves: the final payoff).
    edge_prob : float array
        Chance probability of the edge into the node (1 where the parent is not chance).
    infoset_player : int32 array, shape (I,)
    infoset_actions : tuple of tuple of str, length I
        Action labels per information set.
    level_offsets : int64 array
        Nodes of depth ``d`` are ``level_offsets[d]:level_offsets[d+1]``.
    title : str
    """

    players: tuple[str, ...]
    parent: np.ndarray
    action: np.ndarray
    player: np.ndarray
    infoset: np.ndarray
    payoffs: np.ndarray
    edge_prob: np.ndarray
    infoset_player: np.ndarray
    infoset_actions: tuple
    title: str = ""
    level_offsets: np.ndarray = field(init=False, repr=False)
    first_child: np.ndarray = field(init=False, repr=False)
    n_children: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        parent = np.asarray(self.parent, dtype=np.int64)
        N = parent.shape[0]
        if (
            N == 0
            or parent[0] != -1
            or np.any(parent[1:] < 0)
            or np.any(parent[1:] >= np.arange(1, N))
        ):
            raise ValueError("parent must start with -1 (root) and satisfy 0 <= parent[i] < i")
        # parents are non-decreasing in breadth-first order: children are contiguous
        if N > 1:
            if np.any(np.diff(parent[1:]) < 0):
                raise ValueError("nodes must be in breadth-first order (children contiguous)")
            starts = np.flatnonzero(np.r_[True, np.diff(parent[1:]) != 0]) + 1
            fc = np.full(N, -1, dtype=np.int64)
            nc = np.zeros(N, dtype=np.int64)
            fc[parent[starts]] = starts
            nc[parent[starts]] = np.diff(np.r_[starts, N])
        else:
            fc = np.full(1, -1, dtype=np.int64)
            nc = np.zeros(1, dtype=np.int64)
        # level d+1 is the children of level d, contiguous right after it
        offsets = [0, 1]
        lo, hi = 0, 1
        while hi < N:
            kids = fc[lo:hi][fc[lo:hi] >= 0]
            if kids.size == 0:
                break
            nxt = int(kids[-1] + nc[lo:hi][fc[lo:hi] >= 0][-1])
            if int(kids[0]) != hi:
                raise ValueError("nodes must be sorted by depth (breadth-first order)")
            lo, hi = hi, nxt
            offsets.append(hi)
        if hi != N:
            raise ValueError("nodes must be sorted by depth (breadth-first order)")
        player = np.asarray(self.player, dtype=np.int32)
        infoset = np.asarray(self.infoset, dtype=np.int64)
        payoffs = np.asarray(self.payoffs, dtype=float)
        edge_prob = np.asarray(self.edge_prob, dtype=float)
        action = np.asarray(self.action, dtype=np.int32)
        iplayer = np.asarray(self.infoset_player, dtype=np.int32)
        for name, arr in (
            ("action", action),
            ("player", player),
            ("infoset", infoset),
            ("edge_prob", edge_prob),
        ):
            if arr.shape != (N,):
                raise ValueError(f"{name} must have shape ({N},), got {arr.shape}")
        if payoffs.shape != (N, len(self.players)):
            raise ValueError(
                f"payoffs must have shape ({N}, {len(self.players)}), got {payoffs.shape}"
            )
        if np.any((player == -1) != (nc == 0)):
            raise ValueError(
                "terminal nodes (player -1) must be exactly the nodes without children"
            )
        dec = player >= 0
        if np.any(infoset[dec] < 0) or np.any(infoset[dec] >= iplayer.shape[0]):
            raise ValueError("every decision node needs an information set id in range")
        if np.any(iplayer[infoset[dec]] != player[dec]):
            raise ValueError("a node's player must own its information set")
        nact = np.array([len(a) for a in self.infoset_actions], dtype=np.int64)
        if nact.shape[0] != iplayer.shape[0] or np.any(nact[infoset[dec]] != nc[dec]):
            raise ValueError(
                "a decision node must have one child per action of its information set"
            )
        for name, arr in (
            ("parent", parent),
            ("action", action),
            ("player", player),
            ("infoset", infoset),
            ("payoffs", payoffs),
            ("edge_prob", edge_prob),
            ("infoset_player", iplayer),
            ("level_offsets", np.array(offsets)),
            ("first_child", fc),
            ("n_children", nc),
        ):
            arr = np.asarray(arr)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    # -- sizes
    @property
    def n_nodes(self) -> int:
        return int(self.parent.shape[0])

    @property
    def n_infosets(self) -> int:
        return int(self.infoset_player.shape[0])

    @property
    def depth(self) -> np.ndarray:
        """Depth (plies from the root) of every node."""
        return np.repeat(np.arange(len(self.level_offsets) - 1), np.diff(self.level_offsets))

    @property
    def leaves(self) -> np.ndarray:
        """Indices of the terminal nodes, in breadth-first order."""
        return np.flatnonzero(self.player == -1)

    def infoset_members(self) -> list[np.ndarray]:
        """Node indices of every information set (list indexed by global infoset id)."""
        dec = np.flatnonzero(self.player >= 0)
        order = np.argsort(self.infoset[dec], kind="stable")
        nodes = dec[order]
        cuts = np.searchsorted(self.infoset[nodes], np.arange(self.n_infosets + 1))
        return [nodes[cuts[i] : cuts[i + 1]] for i in range(self.n_infosets)]

    def summary(self) -> TreeSummary:
        """Depth, node, leaf and information-set counts."""
        leaves = self.player == -1
        ldepth = self.depth[leaves]
        counts = np.bincount(ldepth)
        sizes = np.bincount(self.infoset[self.player >= 0], minlength=self.n_infosets)
        per_player = np.bincount(self.infoset_player, minlength=len(self.players))
        return TreeSummary(
            n_nodes=self.n_nodes,
            n_leaves=int(leaves.sum()),
            n_decision=int((self.player >= 0).sum()),
            depth=len(self.level_offsets) - 2,
            leaves_by_depth={int(d): int(c) for d, c in enumerate(counts) if c},
            infosets_by_player={p: int(per_player[i]) for i, p in enumerate(self.players)},
            max_infoset_size=int(sizes.max()) if sizes.size else 0,
        )

    def paths(self, nodes: Any) -> list[tuple[int, ...]]:
        """Action-index paths from the root to ``nodes`` (for cross-checks, small trees)."""
        out = []
        for node in np.atleast_1d(nodes):
            path = []
            node = int(node)
            while node > 0:
                path.append(int(self.action[node]))
                node = int(self.parent[node])
            out.append(tuple(reversed(path)))
        return out


@dataclass(frozen=True, eq=False)
class LctTree(GameTree):
    """The LCT game tree of a :class:`CycleModel` (built by :func:`build_tree`).

    Extra attributes: ``model``, ``horizon``, ``observed`` and per node ``conflict`` (the
    conflict index at decision nodes; the number of conflicts played at leaves) and
    ``time`` (start of the conflict at decision nodes; end of play at leaves).
    """

    model: CycleModel | None = None
    horizon: float = 0.0
    observed: bool = False
    conflict: np.ndarray | None = None
    time: np.ndarray | None = None

    def summary(self) -> TreeSummary:
        base = super().summary()
        played = self.conflict[self.player == -1]
        return TreeSummary(
            **{**base.__dict__, "n_conflicts": (int(played.min()), int(played.max()))}
        )


def _first_appearance_ids(keys: np.ndarray) -> tuple[np.ndarray, int]:
    """Dense ids for ``keys`` numbered by first appearance; returns (ids, count)."""
    if keys.size == 0:
        return keys.astype(np.int64), 0
    _, first, inv = np.unique(keys, return_index=True, return_inverse=True)
    rank = np.empty(first.size, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)
    return rank[inv.ravel()], int(first.size)


def _cycle_outcome(model: CycleModel, j: int, R: np.ndarray, eps: float):
    """Payoffs of the cycle at conflict ``j`` with time ``R`` left before ``T``.

    ``R`` broadcasts against ``(n, n)``; returns ``(u, complete)`` with ``u`` of shape
    ``R.shape[:-2] + (2, n, n)``: the full cycle's payoff where it fits
    (``R >= L − eps``), else the truncated one (module docstring, *Truncation*).
    """
    s = min(j, model.n_schedule - 1)
    L = model.cycle_length[s]
    complete = np.broadcast_to(R >= L - eps, np.broadcast_shapes(np.shape(R), L.shape))
    lead = complete.shape[:-2]
    u = np.broadcast_to(model.cycle_payoffs(j), (*lead, 2, *L.shape))
    if complete.all():
        return u, complete
    act, pas, cst = model.active[s], model.passive[s], model.cost[s]
    Rb = np.asarray(R)[..., None, :, :]
    frac = np.where(act > 0, np.minimum(act, Rb) / np.where(act > 0, act, 1.0), 1.0)
    pas_eff = np.clip(Rb - act, 0.0, pas)
    gain_eff = np.where(pas_eff > 0, model.gain_scale[s] * np.asarray(model.gain(pas_eff)), 0.0)
    partial = gain_eff - model.weight * cst * frac
    return np.where(complete[..., None, :, :], u, partial), complete


def build_tree(
    model: CycleModel,
    horizon: float,
    *,
    observed: bool = False,
    max_nodes: int = DEFAULT_MAX_NODES,
) -> LctTree:
    """Build the LCT extensive-form game of ``model`` over total time ``horizon``.

    Parameters
    ----------
    model : CycleModel
    horizon : float
        Total task time ``T`` (time 0 is the first conflict).
    observed : bool
        False: choices are never observed (thesis); True: the joint choice is observed
        after each cycle.  See the module docstring.
    max_nodes : int
        Raise :class:`LctInputError` before allocating a tree larger than this.

    Returns
    -------
    LctTree
        Breadth-first flat arrays; children of a decision node are its actions in
        ``model.methods`` order.

    Raises
    ------
    LctInputError
        Bad horizon, or the tree would exceed ``max_nodes`` nodes.

    References
    ----------
    thesis §5.1, Figure 5.1.
    """
    T = _check_horizon(horizon)
    n = model.n
    eps = _CLOCK_EPS * T
    # per-level pieces, concatenated at the end
    P, A, PL, IS, U, TM, CF = (
        [np.array([-1])],
        [np.array([-1])],
        [np.array([0])],
        [np.array([0])],
        [np.zeros((1, 2))],
        [np.array([0.0])],
        [np.array([0])],
    )
    iplayer = [np.array([0])]
    n_nodes, n_inf = 1, 1
    front = np.array([0], dtype=np.int64)  # node indices of robot-1 nodes at conflict j
    t = np.array([0.0])
    cum = np.zeros((1, 2))
    inf1 = np.array([0], dtype=np.int64)  # robot 1's local infoset id at conflict j
    h2 = np.array([0], dtype=np.int64)  # robot 2's own-history key
    j = 0
    while front.size:
        F = front.size
        if n_nodes + F * n + F * n * n > max_nodes:
            raise LctInputError(
                f"the tree would exceed {max_nodes} nodes at conflict {j + 1} "
                f"(|M| = {n}, horizon {T:g}); lower the horizon or raise max_nodes"
            )
        # robot-2 nodes (k, a): one per robot-1 node and robot-1 action
        base2 = n_nodes
        if observed:
            inf2, c2 = np.arange(F, dtype=np.int64), F
        else:
            inf2, c2 = _first_appearance_ids(h2)
        P.append(np.repeat(front, n))
        A.append(np.tile(np.arange(n), F))
        PL.append(np.ones(F * n, dtype=np.int64))
        IS.append(np.repeat(n_inf + inf2, n))
        U.append(np.repeat(cum, n, axis=0))
        TM.append(np.repeat(t, n))
        CF.append(np.full(F * n, j))
        iplayer.append(np.ones(c2, dtype=np.int64))
        n_inf += c2
        n_nodes += F * n
        # outcome nodes (k, a, b): the cycle of joint choice (a, b) is played
        L = model.cycle_length[min(j, model.n_schedule - 1)]
        R = T - t
        u, complete = _cycle_outcome(model, j, R[:, None, None], eps)
        t_next = t[:, None, None] + L[None]
        live = (complete & (R[:, None, None] - L[None] > eps)).ravel()
        cum_next = (cum[:, :, None, None] + u).transpose(0, 2, 3, 1).reshape(F * n * n, 2)
        m = F * n * n
        P.append(np.repeat(base2 + np.arange(F * n), n))
        A.append(np.tile(np.arange(n), F * n))
        PL.append(np.where(live, 0, -1))
        U.append(cum_next)
        TM.append(np.minimum(t_next.ravel(), T))
        CF.append(np.full(m, j + 1))
        # next frontier: the live outcome nodes, with their robots' own histories
        live_idx = np.flatnonzero(live)
        k_idx, rem = np.divmod(live_idx, n * n)
        a_idx, b_idx = np.divmod(rem, n)
        if observed:
            new_inf1, c1 = np.arange(live_idx.size, dtype=np.int64), live_idx.size
            h2 = np.arange(live_idx.size, dtype=np.int64)
        else:
            new_inf1, c1 = _first_appearance_ids(inf1[k_idx] * n + a_idx)
            h2 = inf2[k_idx] * n + b_idx
        isets = np.full(m, -1, dtype=np.int64)
        isets[live_idx] = n_inf + new_inf1
        IS.append(isets)
        iplayer.append(np.zeros(c1, dtype=np.int64))
        n_inf += c1
        front = n_nodes + live_idx
        n_nodes += m
        t = t_next.ravel()[live_idx]
        cum = cum_next[live_idx]
        inf1 = new_inf1
        j += 1
    methods = model.methods
    return LctTree(
        players=("robot1", "robot2"),
        parent=np.concatenate(P),
        action=np.concatenate(A),
        player=np.concatenate(PL),
        infoset=np.concatenate(IS),
        payoffs=np.concatenate(U),
        edge_prob=np.ones(n_nodes),
        infoset_player=np.concatenate(iplayer),
        infoset_actions=(methods,) * n_inf,
        title=f"LCT game {model.name}".strip()
        + f", T={T:g}, "
        + ("choices observed after each cycle" if observed else "choices unobserved"),
        model=model,
        horizon=T,
        observed=observed,
        conflict=np.concatenate(CF),
        time=np.concatenate(TM),
    )


# --------------------------------------------------------------------------- evaluation


def _reach(tree: GameTree, sigma: np.ndarray) -> np.ndarray:
    """Probability of reaching every node under behaviour profile ``sigma``."""
    reach = np.empty(tree.n_nodes)
    reach[0] = 1.0
    if tree.n_nodes == 1:
        return reach
    par = tree.parent[1:]
    act = tree.action[1:]
    pl = tree.player[par]
    iset = np.where(pl >= 0, tree.infoset[par], 0)
    step = np.where(pl >= 0, sigma[iset, np.minimum(act, sigma.shape[1] - 1)], tree.edge_prob[1:])
    off = tree.level_offsets
    for d in range(1, len(off) - 1):
        lo, hi = off[d], off[d + 1]
        reach[lo:hi] = reach[tree.parent[lo:hi]] * step[lo - 1 : hi - 1]
    return reach


def _check_sigma(tree: GameTree, sigma: Any) -> np.ndarray:
    nact = np.array([len(a) for a in tree.infoset_actions])
    width = int(nact.max()) if nact.size else 1
    sig = np.asarray(sigma, dtype=float)
    if sig.shape != (tree.n_infosets, width):
        raise LctInputError(
            f"behaviour profile must have shape ({tree.n_infosets}, {width}) "
            f"(information sets x actions), got {sig.shape}"
        )
    if not np.all(np.isfinite(sig)) or np.any(sig < -1e-12):
        raise LctInputError("behaviour profile probabilities must be finite and >= 0")
    mask = np.arange(width)[None, :] < nact[:, None]
    sums = np.where(mask, sig, 0.0).sum(axis=1)
    if np.any(np.abs(sums - 1) > 1e-9):
        i = int(np.argmax(np.abs(sums - 1)))
        raise LctInputError(f"behaviour profile at information set {i} sums to {sums[i]}, not 1")
    return sig


def expected_payoffs(tree: GameTree, sigma: Any) -> np.ndarray:
    """Expected payoff of every player under a behaviour-strategy profile.

    Parameters
    ----------
    tree : GameTree
    sigma : array_like, shape (n_infosets, max actions)
        ``sigma[i, a]``: probability of action ``a`` at information set ``i``.

    Returns
    -------
    ndarray, shape (n_players,)
    """
    sig = _check_sigma(tree, sigma)
    reach = _reach(tree, sig)
    leaves = tree.player == -1
    return reach[leaves] @ tree.payoffs[leaves]


def _reach_without(tree: GameTree, sigma: np.ndarray, player: int) -> np.ndarray:
    """Reach probabilities counting everyone's moves except ``player``'s."""
    reach = np.empty(tree.n_nodes)
    reach[0] = 1.0
    if tree.n_nodes == 1:
        return reach
    par = tree.parent[1:]
    pl = tree.player[par]
    iset = np.where(pl >= 0, tree.infoset[par], 0)
    step = np.where(
        pl >= 0, sigma[iset, np.minimum(tree.action[1:], sigma.shape[1] - 1)], tree.edge_prob[1:]
    )
    step = np.where(pl == player, 1.0, step)
    off = tree.level_offsets
    for d in range(1, len(off) - 1):
        lo, hi = off[d], off[d + 1]
        reach[lo:hi] = reach[tree.parent[lo:hi]] * step[lo - 1 : hi - 1]
    return reach


def best_response(tree: GameTree, sigma: Any, player: int) -> tuple[float, np.ndarray]:
    """A pure best response of ``player`` to the others' behaviour strategies in ``sigma``.

    Bottom-up over the levels: at the player's information set ``I`` the action
    maximizing ``Σ_{h ∈ I} π_{-i}(h) v(h·a)`` (the others' reach probability times the
    continuation value) is chosen; with perfect recall this is a best response.

    Returns
    -------
    (value, sigma_br)
        The player's expected payoff when best-responding, and ``sigma`` with the
        player's rows replaced by the pure best response.
    """
    sig = _check_sigma(tree, sigma)
    if not 0 <= player < len(tree.players):
        raise LctInputError(f"player must be in 0..{len(tree.players) - 1}, got {player}")
    width = sig.shape[1]
    reach_o = _reach_without(tree, sig, player)
    v = tree.payoffs[:, player].astype(float).copy()
    best = np.zeros(tree.n_infosets, dtype=np.int64)
    off = tree.level_offsets
    for d in range(len(off) - 3, -1, -1):
        lo, hi, nxt = off[d], off[d + 1], off[d + 2]
        nodes = np.arange(lo, hi)
        inner = tree.n_children[lo:hi] > 0
        if not inner.any():
            continue
        kids = np.arange(hi, nxt)
        par = tree.parent[kids]
        ppl = tree.player[par]
        own = ppl == player
        # others' and chance nodes: expectation over their moves
        step = np.where(
            ppl >= 0,
            sig[np.where(ppl >= 0, tree.infoset[par], 0), np.minimum(tree.action[kids], width - 1)],
            tree.edge_prob[kids],
        )
        contrib = np.where(own, 0.0, step * v[kids])
        v[lo:hi][inner] = np.add.reduceat(contrib, tree.first_child[nodes[inner]] - hi)
        if own.any():
            key = tree.infoset[par[own]] * width + tree.action[kids[own]]
            score = np.bincount(
                key, weights=reach_o[par[own]] * v[kids[own]], minlength=tree.n_infosets * width
            ).reshape(-1, width)
            nact = np.array([len(a) for a in tree.infoset_actions])
            score = np.where(np.arange(width)[None, :] < nact[:, None], score, -np.inf)
            isets = np.unique(tree.infoset[par[own]])
            best[isets] = np.argmax(score[isets], axis=1)
            mine = np.flatnonzero(tree.player[lo:hi] == player) + lo
            v[mine] = v[tree.first_child[mine] + best[tree.infoset[mine]]]
    out = sig.copy()
    rows = np.flatnonzero(tree.infoset_player == player)
    out[rows] = 0.0
    out[rows, best[rows]] = 1.0
    return float(v[0]), out


def tree_regret(tree: GameTree, sigma: Any) -> np.ndarray:
    """Per player, the gain from a best response in the extensive game (0 at a Nash
    equilibrium of the tree)."""
    sig = _check_sigma(tree, sigma)
    u = expected_payoffs(tree, sig)
    return np.array([best_response(tree, sig, i)[0] - u[i] for i in range(len(tree.players))])


def stationary_behaviour(tree: GameTree, p: Any, q: Any) -> np.ndarray:
    """The behaviour profile where robot 1 plays ``p`` and robot 2 ``q`` at every infoset."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    return np.where((tree.infoset_player == 0)[:, None], p[None, :], q[None, :])


def stationary_payoffs(tree: GameTree, p: Any, q: Any) -> np.ndarray:
    """Expected payoffs when each robot always plays the same mixed strategy (p, q)."""
    return expected_payoffs(tree, stationary_behaviour(tree, p, q))


def induced_matrix(tree: LctTree) -> MatrixGame:
    """The matrix game of stationary pure profiles: ``A[α, β]`` = robot 1's tree payoff when
    robot 1 always plays ``α`` and robot 2 always ``β`` (``B`` likewise for robot 2).

    One vectorized pass over the tree: a node is on the stationary path of ``(α, β)`` when
    every joint choice above it is ``(α, β)``.
    """
    n = tree.model.n
    sig = np.full(tree.n_nodes, -1, dtype=np.int64)
    sig[0] = -2  # root: any joint choice may follow
    off = tree.level_offsets
    for d in range(2, len(off) - 1, 2):
        lo, hi = off[d], off[d + 1]
        r2 = tree.parent[lo:hi]
        r1 = tree.parent[r2]
        code = tree.action[r2].astype(np.int64) * n + tree.action[lo:hi]
        prev = sig[r1]
        sig[lo:hi] = np.where((prev == -2) | (prev == code), code, -1)
    hit = np.flatnonzero((tree.player == -1) & (sig >= 0))
    A = np.full(n * n, np.nan)
    B = np.full(n * n, np.nan)
    A[sig[hit]] = tree.payoffs[hit, 0]
    B[sig[hit]] = tree.payoffs[hit, 1]
    return MatrixGame(
        A.reshape(n, n),
        B.reshape(n, n),
        tree.model.methods,
        name=f"stationary pure profiles of the LCT tree, T={tree.horizon:g}",
    )


def path_payoffs(model: CycleModel, horizon: float) -> tuple[np.ndarray, np.ndarray]:
    """Payoffs of every stationary pure profile by simulating its single path (no tree).

    Returns ``(payoffs, conflicts)``: payoffs of shape (2, n, n) (``[robot, α, β]``) and
    the number of conflicts each path plays.  Vectorized over the ``n²`` joint choices;
    works for horizons far beyond what a tree can hold.
    """
    T = _check_horizon(horizon)
    eps = _CLOCK_EPS * T
    n = model.n
    t = np.zeros((n, n))
    total = np.zeros((2, n, n))
    count = np.zeros((n, n), dtype=np.int64)
    live = np.ones((n, n), dtype=bool)
    j = 0
    while live.any():
        L = model.cycle_length[min(j, model.n_schedule - 1)]
        R = T - t
        u, complete = _cycle_outcome(model, j, R, eps)
        total += np.where(live, u, 0.0)
        count += live
        live = live & complete & (R - L > eps)
        t = t + L
        j += 1
    return total, count


def assumption1_game(model: CycleModel, horizon: float, basis: Any = "mean") -> MatrixGame:
    """The Assumption-1 matrix game ``K(α,β)·u_r(α,β)`` with ``K = T / (I^a + I^p)``.

    Uses :meth:`CycleModel.basis` (``"mean"``, ``"first"`` or a stationary model) for a
    non-stationary model.

    References
    ----------
    thesis §5.2, Table 5.2, eq. 5.2.
    """
    T = _check_horizon(horizon)
    base = model.basis(basis)
    K = T / base.cycle_length[0]
    u = base.cycle_payoffs(0)
    return MatrixGame(
        K * u[0],
        K * u[1],
        model.methods,
        name=f"Assumption-1 game K·u, T={T:g}",
        meta={"K": K.tolist()},
    )


def _pure_nash(game: MatrixGame, tol: float = 1e-9) -> list[tuple[int, int]]:
    A, B = game.A, game.B
    scale = tol * max(1.0, float(np.abs(A).max()), float(np.abs(B).max()))
    return [
        (int(i), int(j))
        for i, j in np.argwhere(
            (A >= A.max(axis=0) - scale) & (B >= B.max(axis=1, keepdims=True) - scale)
        )
    ]


@dataclass(frozen=True, eq=False)
class ReductionReport:
    """Tree payoffs of stationary pure profiles against the Assumption-1 matrix ``K·u``.

    Attributes
    ----------
    tree_game, reduced_game : MatrixGame
        Stationary-profile payoffs of the tree; the Assumption-1 game.
    difference : ndarray, shape (2, n, n)
        ``tree − reduced`` per robot and joint choice.
    truncation_bound : ndarray, shape (2, n, n)
        For a stationary model, ``|difference| <= gain(I^p) + w·C`` per cell (one cycle's
        worth: the reduced game counts a fractional last cycle, the tree a truncated one).
    stationary : bool
    exact_cycles : ndarray of bool, shape (n, n)
        Cells where ``T`` is a whole number of cycles (difference 0 when stationary).
    pure_tree, pure_reduced : list of (int, int)
        Pure Nash equilibria of both games.
    equilibria_tree, equilibria_reduced : EquilibriumSet or None
        From :func:`lctgames.equilibria.nash_equilibria` (None if unavailable).
    equilibria_changed : bool
    extensive_regrets : list of (str, Equilibrium, ndarray)
        When a tree was given: for each equilibrium of the K·u game ("K*u") and of the
        tree's stationary game ("tree"), the per-robot regret of playing it stationarily
        in the extensive game (:func:`tree_regret`; 0 means it is a Nash equilibrium of
        the tree, where robots could also play non-stationary strategies).
    """

    model: CycleModel
    horizon: float
    basis: str
    tree_game: MatrixGame
    reduced_game: MatrixGame
    difference: np.ndarray
    truncation_bound: np.ndarray
    stationary: bool
    exact_cycles: np.ndarray
    pure_tree: list
    pure_reduced: list
    equilibria_tree: Any
    equilibria_reduced: Any
    equilibria_changed: bool
    unmatched_tree: list
    unmatched_reduced: list
    source: str
    extensive_regrets: list = field(default_factory=list)

    @property
    def max_abs_difference(self) -> float:
        return float(np.abs(self.difference).max())

    @property
    def relative_difference(self) -> float:
        """Max ``|difference|`` over the largest ``|K·u|`` entry."""
        scale = max(
            float(np.abs(self.reduced_game.A).max()), float(np.abs(self.reduced_game.B).max())
        )
        return self.max_abs_difference / scale if scale > 0 else self.max_abs_difference

    @property
    def within_truncation(self) -> bool:
        """True when every cell's difference is within the one-cycle truncation bound."""
        return bool(np.all(np.abs(self.difference) <= self.truncation_bound * (1 + 1e-9) + 1e-12))

    def summary(self) -> str:
        """A plain-text report of the reduction check."""
        m = self.model.methods
        lines = [
            f"Reduction check (Assumption 1), horizon T = {self.horizon:g}, "
            f"{'stationary' if self.stationary else 'NON-stationary'} model"
            + ("" if self.stationary else f" (Assumption-1 basis: {self.basis})")
            + f"; tree payoffs from {self.source}",
            f"  max |tree - K*u| = {self.max_abs_difference:.6g} "
            f"(relative {self.relative_difference:.3g}); "
            + (
                "within the one-cycle truncation bound"
                if self.within_truncation
                else "EXCEEDS the one-cycle truncation bound"
            ),
        ]
        if self.stationary and np.all(self.exact_cycles):
            lines.append(
                "  T is a whole number of cycles in every cell: the reduction should be exact"
            )
        width = max(len(s) for s in m) + 2
        lines.append(
            "  robot-1 payoffs   tree | K*u   (rows: robot 1's method, columns: robot 2's)"
        )
        for i, a in enumerate(m):
            cells = "  ".join(
                f"{self.tree_game.A[i, j]:10.4g} | {self.reduced_game.A[i, j]:<10.4g}"
                for j in range(len(m))
            )
            lines.append(f"    {a:<{width}}{cells}")

        def fmt(pairs):
            return ", ".join(f"({m[i]}, {m[j]})" for i, j in pairs) or "none"

        lines.append(f"  pure equilibria: tree {fmt(self.pure_tree)}; K*u {fmt(self.pure_reduced)}")
        if self.equilibria_tree is not None:
            lines.append(
                f"  all equilibria: tree {len(self.equilibria_tree.equilibria)}, "
                f"K*u {len(self.equilibria_reduced.equilibria)}"
            )
            for label, eqs in (
                ("only in tree", self.unmatched_tree),
                ("only in K*u", self.unmatched_reduced),
            ):
                for eq in eqs:
                    p, q = np.round(eq.p, 4).tolist(), np.round(eq.q, 4).tolist()
                    lines.append(f"    {label}: p = {p}, q = {q}")
        if self.extensive_regrets:
            lines.append("  stationary play in the extensive game (regret of a best response):")
            scale = max(1.0, float(np.abs(self.tree_game.A).max()))
            for label, eq, reg in self.extensive_regrets:
                p, q = np.round(eq.p, 4).tolist(), np.round(eq.q, 4).tolist()
                verdict = (
                    "an equilibrium of the tree"
                    if reg.max() <= 1e-9 * scale
                    else "NOT an equilibrium of the tree"
                )
                lines.append(
                    f"    {label} p = {p}, q = {q}: regret {reg[0]:.4g}, {reg[1]:.4g} ({verdict})"
                )
        lines.append(
            "  EQUILIBRIA CHANGE: the reduction does not preserve the equilibria"
            if self.equilibria_changed
            else "  equilibria unchanged by the reduction"
        )
        return "\n".join(lines)


def _match(a_eqs, b_eqs, tol):
    unmatched = []
    for ea in a_eqs:
        if not any(
            np.allclose(ea.p, eb.p, atol=tol) and np.allclose(ea.q, eb.q, atol=tol) for eb in b_eqs
        ):
            unmatched.append(ea)
    return unmatched


def reduction_check(
    model: CycleModel,
    horizon: float,
    *,
    tree: LctTree | None = None,
    basis: Any = "mean",
    equilibria: bool = True,
    tol: float = 1e-6,
) -> ReductionReport:
    """Compare the tree's stationary payoffs with the Assumption-1 matrix ``K·u``.

    Parameters
    ----------
    model : CycleModel
    horizon : float
    tree : LctTree, optional
        When given, stationary payoffs are read from the tree (:func:`induced_matrix`);
        otherwise each stationary path is simulated (:func:`path_payoffs`; same numbers).
    basis : {"mean", "first"} or CycleModel
        Which fixed values Assumption 1 assumes for a non-stationary model (see
        :meth:`CycleModel.basis`).
    equilibria : bool
        Also compare the full equilibrium sets (:func:`lctgames.equilibria.nash_equilibria`);
        pure equilibria are always compared.
    tol : float
        Tolerance for matching equilibrium strategies.

    Returns
    -------
    ReductionReport

    References
    ----------
    thesis §5.2, Assumption 1, Tables 5.1–5.2.
    """
    T = _check_horizon(horizon)
    if tree is not None:
        tree_game = induced_matrix(tree)
        source = "the tree"
    else:
        pay, _ = path_payoffs(model, T)
        tree_game = MatrixGame(
            pay[0], pay[1], model.methods, name=f"stationary pure profiles of the LCT game, T={T:g}"
        )
        source = "stationary paths"
    reduced = assumption1_game(model, T, basis)
    diff = np.stack([tree_game.A - reduced.A, tree_game.B - reduced.B])
    base = model.basis(basis)
    bound = (
        np.abs(base.gain_scale[0] * np.asarray(base.gain(base.passive[0])))
        + abs(base.weight) * base.cost[0]
    )
    cycles = T / base.cycle_length[0]
    exact = np.abs(cycles - np.round(cycles)) <= 1e-9 * np.maximum(1.0, cycles)
    pure_t, pure_r = _pure_nash(tree_game), _pure_nash(reduced)
    eq_t = eq_r = None
    un_t: list = []
    un_r: list = []
    changed = sorted(pure_t) != sorted(pure_r)
    if equilibria:
        from lctgames.equilibria import nash_equilibria

        eq_t = nash_equilibria(tree_game)
        eq_r = nash_equilibria(reduced)
        un_t = _match(eq_t.equilibria, eq_r.equilibria, tol)
        un_r = _match(eq_r.equilibria, eq_t.equilibria, tol)
        changed = changed or bool(un_t or un_r)
    regrets = []
    if tree is not None and eq_t is not None:
        for label, eqs in (("K*u", eq_r), ("tree", eq_t)):
            for eq in eqs.equilibria:
                regrets.append(
                    (label, eq, tree_regret(tree, stationary_behaviour(tree, eq.p, eq.q)))
                )
    return ReductionReport(
        model=model,
        horizon=T,
        basis=basis if isinstance(basis, str) else (basis.name or "given stationary model"),
        tree_game=tree_game,
        reduced_game=reduced,
        difference=diff,
        truncation_bound=bound,
        stationary=model.is_stationary,
        exact_cycles=exact,
        pure_tree=pure_t,
        pure_reduced=pure_r,
        equilibria_tree=eq_t,
        equilibria_reduced=eq_r,
        equilibria_changed=changed,
        unmatched_tree=un_t,
        unmatched_reduced=un_r,
        source=source,
        extensive_regrets=regrets,
    )


def reference_tree(model: CycleModel, horizon: float, *, observed: bool = False) -> list[dict]:
    """Slow pure-Python recursive builder, one dict per node (reference for tests/benchmarks).

    Returns the nodes in breadth-first order (sorted by depth, then path), each a dict with
    ``path`` (action indices from the root), ``player`` (0, 1 or -1), ``payoffs`` (cumulative,
    a pair) and ``key`` (a hashable information-set key: nodes with equal keys share an
    information set).  Written from the definitions, independently of :func:`build_tree`.
    """
    T = _check_horizon(horizon)
    eps = _CLOCK_EPS * T
    n = model.n
    nodes: list[dict] = []

    def cycle(j: int, t: float, a: int, b: int) -> tuple[list[float], float, bool]:
        s = min(j, model.n_schedule - 1)
        L = float(model.cycle_length[s, a, b])
        R = T - t
        out = []
        for r in range(2):
            act = float(model.active[s, r, a, b])
            pas = float(model.passive[s, r, a, b])
            cst = float(model.cost[s, r, a, b])
            scale = float(model.gain_scale[s])
            if R >= L - eps:
                g = scale * float(model.gain(pas))
                out.append(g - model.weight * cst)
            else:
                frac = min(act, R) / act if act > 0 else 1.0
                left = min(pas, max(0.0, R - act))
                g = scale * float(model.gain(left)) if left > 0 else 0.0
                out.append(g - model.weight * cst * frac)
        return out, t + L, R >= L - eps and R - L > eps

    def grow(path, j, t, pay, own1, own2):
        key1 = ("r1", tuple(path)) if observed else ("r1", j, tuple(own1))
        nodes.append({"path": tuple(path), "player": 0, "payoffs": tuple(pay), "key": key1})
        for a in range(n):
            p2 = [*path, a]
            key2 = ("r2", tuple(path)) if observed else ("r2", j, tuple(own2))
            nodes.append({"path": tuple(p2), "player": 1, "payoffs": tuple(pay), "key": key2})
            for b in range(n):
                u, t2, more = cycle(j, t, a, b)
                new = [pay[0] + u[0], pay[1] + u[1]]
                if more:
                    grow([*p2, b], j + 1, t2, new, [*own1, a], [*own2, b])
                else:
                    nodes.append(
                        {"path": (*p2, b), "player": -1, "payoffs": tuple(new), "key": None}
                    )

    grow([], 0, 0.0, [0.0, 0.0], [], [])
    nodes.sort(key=lambda d: (len(d["path"]), d["path"]))
    return nodes


def reference_stationary_payoffs(nodes: list[dict], p, q) -> np.ndarray:
    """Slow reference: expected payoffs of the stationary profile ``(p, q)``, leaf by leaf.

    ``nodes`` come from :func:`reference_tree`; robot 1 moves at even plies, robot 2 at
    odd ones.
    """
    total = np.zeros(2)
    for d in nodes:
        if d["player"] == -1:
            prob = 1.0
            for ply, a in enumerate(d["path"]):
                prob *= p[a] if ply % 2 == 0 else q[a]
            total += prob * np.asarray(d["payoffs"], dtype=float)
    return total
