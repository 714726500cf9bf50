"""The LCT extensive-form game of a cycle model: the tree builder and its stationary paths.

The game of two robots working on a LCT task (thesis §5.1, Figure 5.1): at each conflict
robot 1 and then robot 2 choose a method (simultaneously: robot 2 never sees robot 1's
choice of the same conflict), the joint choice's cycle of the
:class:`~lctgames.extensive.cycle_model.CycleModel` is played, and the next conflict
follows until the total time ``T`` runs out.  :func:`build_tree` grows the whole tree as a
:class:`~lctgames.extensive.gametree.GameTree` level by level with vectorized NumPy, so
trees of 10^6 nodes take well under a second, with no Python object per node;
:func:`path_payoffs` follows only the ``n²`` stationary paths, for horizons far beyond
what a tree can hold.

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

Examples
--------
>>> from lctgames.extensive.cycle_model import CycleModel
>>> model = CycleModel.symmetric(
...     ["a", "b"], [[1.0, 1.0], [1.0, 1.0]], [[3.0, 3.0], [3.0, 3.0]], [[0.0, 0.5], [0.5, 1.0]]
... )
>>> tree = build_tree(model, 8.0)         # two conflicts of 4 time units
>>> tree.summary().n_leaves, tree.summary().n_conflicts
(16, (2, 2))
>>> induced_matrix(tree).A.tolist()       # stationary pure profiles: 2 · (3 − C)
[[6.0, 5.0], [5.0, 4.0]]
>>> build_tree(model, 40.0, max_nodes=10_000)  # doctest: +ELLIPSIS
Traceback (most recent call last):
    ...
lctgames.errors.TreeTooLargeError: the tree would exceed 10000 nodes at conflict 7 ...

References
----------
thesis §5.1, Figure 5.1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lctgames.core import budget
from lctgames.core.validation import check_positive
from lctgames.errors import TreeTooLargeError
from lctgames.extensive.cycle_model import CycleModel
from lctgames.extensive.gametree import GameTree, TreeSummary
from lctgames.games.matrix import MatrixGame

__all__ = [
    "LctTree",
    "build_tree",
    "induced_matrix",
    "path_payoffs",
    "largest_horizon",
    "full_tree_nodes",
    "DEFAULT_MAX_NODES",
    "CLOCK_EPS",
]

#: Refuse to build trees larger than this unless ``max_nodes`` is raised.
DEFAULT_MAX_NODES = 5_000_000

#: Relative slack on the clock: a conflict needs more than this fraction of T left.
CLOCK_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class LctTree(GameTree):
    """The LCT game tree of a :class:`CycleModel` (built by :func:`build_tree`).

    Extra attributes: ``model``, ``horizon``, ``observed`` and per node ``conflict`` (the
    conflict index at decision nodes; the number of conflicts played at leaves) and
    ``time`` (start of the conflict at decision nodes; end of play at leaves).
    """

    # keyword-only and required: the base class's fields end with defaults
    model: CycleModel = field(kw_only=True)
    horizon: float = field(kw_only=True)
    observed: bool = field(kw_only=True)
    conflict: np.ndarray = field(kw_only=True)
    time: np.ndarray = field(kw_only=True)

    def summary(self) -> TreeSummary:
        """Sizes as :meth:`GameTree.summary`, with the range of conflicts per play."""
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


def _cycle_outcome(
    model: CycleModel, j: int, R: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray]:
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


@dataclass
class _Levels:
    """The node arrays of a tree under construction, one chunk per level."""

    parent: list[np.ndarray] = field(default_factory=lambda: [np.array([-1])])
    action: list[np.ndarray] = field(default_factory=lambda: [np.array([-1])])
    player: list[np.ndarray] = field(default_factory=lambda: [np.array([0])])
    infoset: list[np.ndarray] = field(default_factory=lambda: [np.array([0])])
    payoffs: list[np.ndarray] = field(default_factory=lambda: [np.zeros((1, 2))])
    time: list[np.ndarray] = field(default_factory=lambda: [np.array([0.0])])
    conflict: list[np.ndarray] = field(default_factory=lambda: [np.array([0])])
    infoset_player: list[np.ndarray] = field(default_factory=lambda: [np.array([0])])
    n_nodes: int = 1
    n_infosets: int = 1

    def add(
        self,
        parent: np.ndarray,
        action: np.ndarray,
        player: np.ndarray,
        infoset: np.ndarray,
        payoffs: np.ndarray,
        time: np.ndarray,
        conflict: np.ndarray,
    ) -> int:
        """Append one level's nodes; returns the index of its first node."""
        first = self.n_nodes
        for chunks, arr in (
            (self.parent, parent),
            (self.action, action),
            (self.player, player),
            (self.infoset, infoset),
            (self.payoffs, payoffs),
            (self.time, time),
            (self.conflict, conflict),
        ):
            chunks.append(arr)
        self.n_nodes += len(parent)
        return first

    def tree(self, model: CycleModel, horizon: float, observed: bool) -> LctTree:
        """The finished tree (every decision node's actions are the model's methods)."""
        kind = "choices observed after each cycle" if observed else "choices unobserved"
        return LctTree(
            players=("robot1", "robot2"),
            parent=np.concatenate(self.parent),
            action=np.concatenate(self.action),
            player=np.concatenate(self.player),
            infoset=np.concatenate(self.infoset),
            payoffs=np.concatenate(self.payoffs),
            edge_prob=np.ones(self.n_nodes),
            infoset_player=np.concatenate(self.infoset_player),
            infoset_actions=(model.methods,) * self.n_infosets,
            title=f"LCT game {model.name}".strip() + f", T={horizon:g}, {kind}",
            model=model,
            horizon=horizon,
            observed=observed,
            conflict=np.concatenate(self.conflict),
            time=np.concatenate(self.time),
        )

    def new_infosets(self, player: int, count: int) -> int:
        """Open ``count`` information sets of ``player``; returns the first global id."""
        first = self.n_infosets
        self.infoset_player.append(np.full(count, player, dtype=np.int64))
        self.n_infosets += count
        return first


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
        after each cycle.  See :mod:`lctgames.extensive` (information structures).
    max_nodes : int
        Raise :class:`~lctgames.errors.TreeTooLargeError` before allocating a tree larger
        than this.

    Returns
    -------
    LctTree
        Breadth-first flat arrays; children of a decision node are its actions in
        ``model.methods`` order.

    Raises
    ------
    LctInputError
        Bad horizon.
    TreeTooLargeError
        The tree would exceed ``max_nodes`` nodes (a subclass of ``LctInputError``).

    References
    ----------
    thesis §5.1, Figure 5.1.
    """
    T = check_positive("horizon", horizon)
    n = model.n
    eps = CLOCK_EPS * T
    lv = _Levels()
    front = np.array([0], dtype=np.int64)  # node indices of robot-1 nodes at conflict j
    t = np.array([0.0])  # their clock
    cum = np.zeros((1, 2))  # their cumulative payoffs
    inf1 = np.array([0], dtype=np.int64)  # robot 1's local infoset id at conflict j
    h2 = np.array([0], dtype=np.int64)  # robot 2's own-history key
    j = 0
    while front.size:
        F = front.size
        if lv.n_nodes + F * n + F * n * n > max_nodes:
            k, fits = largest_horizon(model, max_nodes)
            raise TreeTooLargeError(
                f"the tree would exceed {max_nodes} nodes at conflict {j + 1} "
                f"(|M| = {n}, horizon {T:g}); a horizon up to {fits:g} fits ({k} "
                "conflicts of the shortest cycle), or raise max_nodes",
                max_nodes=max_nodes,
                conflict=j + 1,
            )
        try:  # a raised max_nodes must still fit in memory
            budget.tree_nodes(
                lv.n_nodes + F * n + F * n * n, f"the tree at conflict {j + 1} (horizon {T:g})"
            ).require()
        except budget.BudgetError as exc:
            raise TreeTooLargeError(str(exc), max_nodes=max_nodes, conflict=j + 1) from None
        # robot-2 nodes (k, a): one per robot-1 node and robot-1 action
        if observed:
            inf2, c2 = np.arange(F, dtype=np.int64), F
        else:
            inf2, c2 = _first_appearance_ids(h2)
        first2 = lv.new_infosets(1, c2)
        base2 = lv.add(
            np.repeat(front, n),
            np.tile(np.arange(n), F),
            np.ones(F * n, dtype=np.int64),
            np.repeat(first2 + inf2, n),
            np.repeat(cum, n, axis=0),
            np.repeat(t, n),
            np.full(F * n, j),
        )
        # outcome nodes (k, a, b): the cycle of joint choice (a, b) is played
        L = model.cycle_length[min(j, model.n_schedule - 1)]
        R = T - t
        u, complete = _cycle_outcome(model, j, R[:, None, None], eps)
        t_next = t[:, None, None] + L[None]
        live = (complete & (R[:, None, None] - L[None] > eps)).ravel()
        cum_next = (cum[:, :, None, None] + u).transpose(0, 2, 3, 1).reshape(F * n * n, 2)
        # the next frontier: the live outcome nodes, with their robots' own histories
        live_idx = np.flatnonzero(live)
        k_idx, rem = np.divmod(live_idx, n * n)
        a_idx, b_idx = np.divmod(rem, n)
        if observed:
            new_inf1, c1 = np.arange(live_idx.size, dtype=np.int64), live_idx.size
            h2 = np.arange(live_idx.size, dtype=np.int64)
        else:
            new_inf1, c1 = _first_appearance_ids(inf1[k_idx] * n + a_idx)
            h2 = inf2[k_idx] * n + b_idx
        isets = np.full(F * n * n, -1, dtype=np.int64)
        isets[live_idx] = lv.new_infosets(0, c1) + new_inf1
        base = lv.add(
            np.repeat(base2 + np.arange(F * n), n),
            np.tile(np.arange(n), F * n),
            np.where(live, 0, -1),
            isets,
            cum_next,
            np.minimum(t_next.ravel(), T),
            np.full(F * n * n, j + 1),
        )
        front = base + live_idx
        t = t_next.ravel()[live_idx]
        cum = cum_next[live_idx]
        inf1 = new_inf1
        j += 1
    return lv.tree(model, T, observed)


def full_tree_nodes(n: int, conflicts: int) -> int:
    """Nodes of the complete tree of ``conflicts`` conflicts over ``n`` methods: every
    conflict adds a robot-1 level, a robot-2 level (``n`` children each), so
    ``1 + n + n² + … + n^(2k)``."""
    if n == 1:
        return 2 * conflicts + 1
    return (n ** (2 * conflicts + 1) - 1) // (n - 1)


def largest_horizon(model: CycleModel, max_nodes: int = DEFAULT_MAX_NODES) -> tuple[int, float]:
    """The longest horizon whose tree is sure to fit in ``max_nodes`` nodes.

    A play has at most ``k`` conflicts when ``T <= k · L_min`` (``L_min``: the shortest
    cycle of any joint choice at any conflict index; a next conflict needs more than
    ``L`` left), so its tree is at most the complete tree of ``k`` conflicts
    (:func:`full_tree_nodes`).  Returns ``(k, T_k)`` for the largest such ``k``, with
    ``T_k = k · L_min`` rounded down to 4 significant digits (so that it prints as a
    bound; ``(0, 0.0)`` when not even one conflict fits).

    Examples
    --------
    >>> from lctgames.extensive.cycle_model import CycleModel
    >>> model = CycleModel.symmetric(["a", "b"], [[1.0, 1.0], [1.0, 1.0]],
    ...                              [[3.0, 3.0], [3.0, 3.0]], [[0.0, 0.5], [0.5, 1.0]])
    >>> largest_horizon(model, 10_000)   # 8,191 nodes for 6 conflicts, 32,767 for 7
    (6, 24.0)
    """
    if model.n == 1:
        k = max(0, (int(max_nodes) - 1) // 2)
    else:
        k = 0
        while full_tree_nodes(model.n, k + 1) <= max_nodes:
            k += 1
    return k, _round_down(k * float(model.cycle_length.min()))


def _round_down(x: float, digits: int = 4) -> float:
    """``x`` rounded down to ``digits`` significant digits (a bound stays a bound)."""
    if x <= 0:
        return 0.0
    exponent = math.floor(math.log10(x)) - digits + 1
    mantissa = math.floor(x / 10.0**exponent * (1 + 1e-12))
    return float(f"{mantissa}e{exponent}")  # the decimal it prints as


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
    T = check_positive("horizon", horizon)
    eps = CLOCK_EPS * T
    n = model.n
    shortest = float(model.cycle_length.min())
    with np.errstate(over="ignore", divide="ignore"):
        conflicts = T / shortest if shortest > 0 else np.inf
    budget.tree_paths(
        conflicts, n, f"horizon {T:g} with a shortest cycle of {shortest:g}"
    ).require()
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
