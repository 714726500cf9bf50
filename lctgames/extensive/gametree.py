"""Finite extensive-form games stored as flat arrays, and their evaluation.

A :class:`GameTree` stores the tree as flat NumPy arrays in breadth-first order (children
of a node are contiguous and in action order, levels are contiguous): ``parent``,
``action`` (index of the action leading to the node), ``player`` (0, 1, ...; ``-1``
terminal, ``-2`` chance), ``infoset`` (global id, ``-1`` if none), ``payoffs`` (cumulative
payoff from the root, so at a leaf the final payoff), ``edge_prob`` (chance probability of
the edge into the node), plus per-infoset ``infoset_player`` and action labels.  Nothing
here knows about LCT tasks: the LCT builder (:mod:`lctgames.extensive.lct_tree`) and the
.efg reader (:mod:`lctgames.gambit.efg`) both produce a :class:`GameTree`.

Evaluation works on *behaviour profiles* ``sigma[i, a]`` (probability of action ``a`` at
information set ``i``), level by level with vectorized NumPy: expected payoffs
(:func:`expected_payoffs`), a pure best response by backward induction over information
sets (:func:`best_response`, exact under perfect recall) and the regret of a profile
(:func:`tree_regret`, zero exactly at a Nash equilibrium of the tree).

Examples
--------
The matching-pennies tree (robot 2 does not see robot 1's move):

>>> import numpy as np
>>> tree = GameTree(
...     players=("robot1", "robot2"),
...     parent=[-1, 0, 0, 1, 1, 2, 2],
...     action=[-1, 0, 1, 0, 1, 0, 1],
...     player=[0, 1, 1, -1, -1, -1, -1],
...     infoset=[0, 1, 1, -1, -1, -1, -1],
...     payoffs=[[0, 0], [0, 0], [0, 0], [1, -1], [-1, 1], [-1, 1], [1, -1]],
...     edge_prob=np.ones(7),
...     infoset_player=[0, 1],
...     infoset_actions=(("H", "T"), ("H", "T")),
... )
>>> tree.summary().n_leaves
4
>>> expected_payoffs(tree, [[0.5, 0.5], [0.5, 0.5]]).tolist()
[0.0, 0.0]
>>> tree_regret(tree, [[1.0, 0.0], [0.5, 0.5]]).tolist()
[0.0, 1.0]

References
----------
Kuhn (1953), perfect recall and behaviour strategies; thesis §5.1, Figure 5.1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError

__all__ = [
    "GameTree",
    "TreeSummary",
    "expected_payoffs",
    "best_response",
    "tree_regret",
    "stationary_behaviour",
    "stationary_payoffs",
]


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


def _children_and_levels(parent: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """First child and number of children of every node, and the level offsets.

    Raises :class:`LctInputError` unless ``parent`` describes a tree in breadth-first order
    (root first, children of a node contiguous, levels contiguous).
    """
    N = parent.shape[0]
    if N == 0 or parent[0] != -1 or np.any(parent[1:] < 0) or np.any(parent[1:] >= np.arange(1, N)):
        raise LctInputError("parent must start with -1 (root) and satisfy 0 <= parent[i] < i")
    # parents are non-decreasing in breadth-first order: children are contiguous
    fc = np.full(N, -1, dtype=np.int64)
    nc = np.zeros(N, dtype=np.int64)
    if N > 1:
        if np.any(np.diff(parent[1:]) < 0):
            raise LctInputError("nodes must be in breadth-first order (children contiguous)")
        starts = np.flatnonzero(np.r_[True, np.diff(parent[1:]) != 0]) + 1
        fc[parent[starts]] = starts
        nc[parent[starts]] = np.diff(np.r_[starts, N])
    # level d+1 is the children of level d, contiguous right after it
    offsets = [0, 1]
    lo, hi = 0, 1
    while hi < N:
        inner = fc[lo:hi] >= 0
        kids = fc[lo:hi][inner]
        if kids.size == 0:
            break
        if int(kids[0]) != hi:
            raise LctInputError("nodes must be sorted by depth (breadth-first order)")
        lo, hi = hi, int(kids[-1] + nc[lo:hi][inner][-1])
        offsets.append(hi)
    if hi != N:
        raise LctInputError("nodes must be sorted by depth (breadth-first order)")
    return fc, nc, offsets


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
    first_child, n_children : int64 array
        The children of node ``k`` are ``first_child[k] : first_child[k] + n_children[k]``.
    title : str

    Raises
    ------
    LctInputError
        Nodes not in breadth-first order, arrays of the wrong shape, non-finite payoffs,
        edge probabilities outside [0, 1], decision nodes without a matching information
        set or with a different number of children than its actions.
    """

    players: tuple[str, ...]
    parent: np.ndarray
    action: np.ndarray
    player: np.ndarray
    infoset: np.ndarray
    payoffs: np.ndarray
    edge_prob: np.ndarray
    infoset_player: np.ndarray
    infoset_actions: tuple[tuple[str, ...], ...]
    title: str = ""
    level_offsets: np.ndarray = field(init=False, repr=False)
    first_child: np.ndarray = field(init=False, repr=False)
    n_children: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        parent = np.asarray(self.parent, dtype=np.int64)
        N = parent.shape[0]
        fc, nc, offsets = _children_and_levels(parent)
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
                raise LctInputError(f"{name} must have shape ({N},), got {arr.shape}")
        if payoffs.shape != (N, len(self.players)):
            raise LctInputError(
                f"payoffs must have shape ({N}, {len(self.players)}), got {payoffs.shape}"
            )
        if not np.all(np.isfinite(payoffs)):
            node = int(np.argwhere(~np.isfinite(payoffs))[0][0])
            raise LctInputError(
                f"payoffs must be finite, got {payoffs[node].tolist()} at node {node}"
            )
        if not np.all((edge_prob >= 0) & (edge_prob <= 1)):
            node = int(np.flatnonzero(~((edge_prob >= 0) & (edge_prob <= 1)))[0])
            raise LctInputError(
                f"edge_prob must be in [0, 1], got {edge_prob[node]} at node {node}"
            )
        if np.any((player == -1) != (nc == 0)):
            raise LctInputError(
                "terminal nodes (player -1) must be exactly the nodes without children"
            )
        dec = player >= 0
        if np.any(infoset[dec] < 0) or np.any(infoset[dec] >= iplayer.shape[0]):
            raise LctInputError("every decision node needs an information set id in range")
        if np.any(iplayer[infoset[dec]] != player[dec]):
            raise LctInputError("a node's player must own its information set")
        nact = np.array([len(a) for a in self.infoset_actions], dtype=np.int64)
        if nact.shape[0] != iplayer.shape[0] or np.any(nact[infoset[dec]] != nc[dec]):
            raise LctInputError(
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

    def paths(self, nodes: ArrayLike) -> list[tuple[int, ...]]:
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


# --------------------------------------------------------------------------- evaluation


def _edge_steps(tree: GameTree, sigma: np.ndarray) -> np.ndarray:
    """Probability of the edge into every non-root node (``[k - 1]`` for node ``k``) under
    ``sigma``: the mover's action probability, or the chance probability."""
    par = tree.parent[1:]
    pl = tree.player[par]
    iset = np.where(pl >= 0, tree.infoset[par], 0)
    act = np.minimum(tree.action[1:], sigma.shape[1] - 1)
    return np.where(pl >= 0, sigma[iset, act], tree.edge_prob[1:])


def _reach(tree: GameTree, step: np.ndarray) -> np.ndarray:
    """Probability of reaching every node, the product of the edge ``step`` s above it."""
    reach = np.empty(tree.n_nodes)
    reach[0] = 1.0
    off = tree.level_offsets
    for d in range(1, len(off) - 1):
        lo, hi = off[d], off[d + 1]
        reach[lo:hi] = reach[tree.parent[lo:hi]] * step[lo - 1 : hi - 1]
    return reach


def _check_sigma(tree: GameTree, sigma: ArrayLike) -> np.ndarray:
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


def expected_payoffs(tree: GameTree, sigma: ArrayLike) -> np.ndarray:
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
    reach = _reach(tree, _edge_steps(tree, sig))
    leaves = tree.player == -1
    return reach[leaves] @ tree.payoffs[leaves]


def best_response(tree: GameTree, sigma: ArrayLike, player: int) -> tuple[float, np.ndarray]:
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
    step = _edge_steps(tree, sig)
    reach_o = _reach(tree, np.where(tree.player[tree.parent[1:]] == player, 1.0, step))
    v = tree.payoffs[:, player].astype(float).copy()
    best = np.zeros(tree.n_infosets, dtype=np.int64)
    off = tree.level_offsets
    for d in range(len(off) - 3, -1, -1):
        lo, hi, nxt = off[d], off[d + 1], off[d + 2]
        nodes = np.arange(lo, hi)
        inner = tree.n_children[lo:hi] > 0
        if not inner.any():
            continue
        kids = np.arange(hi, nxt)  # the next level: contiguous, so sliced below
        par = tree.parent[hi:nxt]
        ppl = tree.player[par]
        own = ppl == player
        # others' and chance nodes: expectation over their moves
        contrib = np.where(own, 0.0, step[hi - 1 : nxt - 1] * v[hi:nxt])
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


def tree_regret(tree: GameTree, sigma: ArrayLike) -> np.ndarray:
    """Per player, the gain from a best response in the extensive game (0 at a Nash
    equilibrium of the tree)."""
    sig = _check_sigma(tree, sigma)
    u = expected_payoffs(tree, sig)
    return np.array([best_response(tree, sig, i)[0] - u[i] for i in range(len(tree.players))])


def stationary_behaviour(tree: GameTree, p: ArrayLike, q: ArrayLike) -> np.ndarray:
    """The behaviour profile where robot 1 plays ``p`` and robot 2 ``q`` at every infoset."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    return np.where((tree.infoset_player == 0)[:, None], p[None, :], q[None, :])


def stationary_payoffs(tree: GameTree, p: ArrayLike, q: ArrayLike) -> np.ndarray:
    """Expected payoffs when each robot always plays the same mixed strategy (p, q)."""
    return expected_payoffs(tree, stationary_behaviour(tree, p, q))
