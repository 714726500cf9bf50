"""Slow step-by-step reference implementations, for the tests and the benchmarks.

Each reference computes what a vectorized library kernel computes, one node or one agent
at a time in pure Python, written from the definitions rather than from the kernel, so
that agreement between the two is evidence for both.  Where randomness is involved the
reference consumes the same random numbers, so the two must agree exactly.

* :func:`reference_tree` and :func:`reference_stationary_payoffs`: the LCT game tree
  (:func:`lctgames.extensive.build_tree`) as one dict per node, and stationary-profile
  payoffs leaf by leaf (:func:`lctgames.extensive.stationary_payoffs`).
* :func:`simulate_reference`: population learning under random anonymous matching
  (:func:`lctgames.learning.matching.simulate`), agent by agent with the learners' ``ref_choose``
  and ``ref_update``, reward rules included.
* :func:`simulate_maze_reference`: the maze simulator (:mod:`lctgames.sim.maze.engine`) with the
  per-agent step and move-resolution kernels :func:`maze_step_reference` and
  :func:`maze_resolve_reference`.
* :func:`simulate_patrol_reference`: the patrol simulator (:mod:`lctgames.sim.patrol.simulation`)
  with the per-agent Q-learning kernels :func:`patrol_choose_reference` and
  :func:`patrol_update_reference` and the maze's per-agent grid kernels.

Nothing in the library calls these; ``analysis/bench_tree.py``,
``analysis/bench_matching.py``, ``analysis/bench_maze.py`` and ``analysis/bench_patrol.py``
use them as the baselines of their ratios.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import SeedLike, check_positive, concrete_seed
from lctgames.extensive.cycle_model import CycleModel
from lctgames.extensive.lct_tree import CLOCK_EPS
from lctgames.games.matrix import MatrixGame
from lctgames.learning.matching import (
    EmpiricalEIRewards,
    MatrixRewards,
    pairing_method,
    prepare_run,
    random_pairing,
)
from lctgames.team import RewardRule

if TYPE_CHECKING:
    from lctgames.sim.contract import Selector
    from lctgames.sim.maze import Maze, MazeConfig, MazeResult
    from lctgames.sim.patrol import PatrolConfig, PatrolResult
    from lctgames.team import BoundRewardRule

__all__ = [
    "reference_tree",
    "reference_stationary_payoffs",
    "simulate_reference",
    "simulate_maze_reference",
    "maze_step_reference",
    "maze_resolve_reference",
    "simulate_patrol_reference",
    "patrol_choose_reference",
    "patrol_update_reference",
]


# --------------------------------------------------------------------------- LCT tree


def reference_tree(
    model: CycleModel, horizon: float, *, observed: bool = False
) -> list[dict[str, Any]]:
    """Slow pure-Python recursive builder, one dict per node (reference for tests/benchmarks).

    Returns the nodes in breadth-first order (sorted by depth, then path), each a dict with
    ``path`` (action indices from the root), ``player`` (0, 1 or -1), ``payoffs`` (cumulative,
    a pair) and ``key`` (a hashable information-set key: nodes with equal keys share an
    information set).  Written from the definitions (thesis §5.1), independently of
    :func:`lctgames.extensive.build_tree`.
    """
    T = check_positive("horizon", horizon)
    eps = CLOCK_EPS * T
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
                g = scale * float(model.gain(np.asarray(pas)))
                out.append(g - model.weight * cst)
            else:
                frac = min(act, R) / act if act > 0 else 1.0
                left = min(pas, max(0.0, R - act))
                g = scale * float(model.gain(np.asarray(left))) if left > 0 else 0.0
                out.append(g - model.weight * cst * frac)
        return out, t + L, R >= L - eps and R - L > eps

    def grow(path: list, j: int, t: float, pay: list, own1: list, own2: list) -> None:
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


def reference_stationary_payoffs(
    nodes: list[dict[str, Any]], p: ArrayLike, q: ArrayLike
) -> np.ndarray:
    """Slow reference: expected payoffs of the stationary profile ``(p, q)``, leaf by leaf.

    ``nodes`` come from :func:`reference_tree`; robot 1 moves at even plies, robot 2 at
    odd ones.
    """
    pa, qa = np.asarray(p), np.asarray(q)
    total = np.zeros(2)
    for d in nodes:
        if d["player"] == -1:
            prob = 1.0
            for ply, a in enumerate(d["path"]):
                prob *= pa[a] if ply % 2 == 0 else qa[a]
            total += prob * np.asarray(d["payoffs"], dtype=float)
    return total


# --------------------------------------------------------------------------- matching


def simulate_reference(
    game: MatrixGame | ArrayLike,
    learner: Any,
    *,
    agents: int,
    rounds: int,
    replicates: int = 1,
    seed: SeedLike = None,
    conflict_fraction: float = 1.0,
    rewards: MatrixRewards | EmpiricalEIRewards | None = None,
    init_mix: ArrayLike | None = None,
    pairing: str = "auto",
    reward_rule: RewardRule | str | None = None,
) -> tuple[list[np.ndarray], np.ndarray]:
    """Slow per-agent reference of :func:`lctgames.learning.matching.simulate` (pure Python loops).

    Takes the same arguments (but no recording options) and draws the same random
    numbers as :func:`~lctgames.learning.matching.simulate` (in bulk, in the same order)
    and then chooses, pairs, rewards and updates one agent at a time with the
    learner's ``ref_choose`` / ``ref_update``.  The learning reward of a
    ``reward_rule`` is formed agent by agent from the definitions (the pair's total;
    its mean over the round's conflicts; minus the baseline of the default method,
    the fixed mix or the other agents' mix).  For tests and benchmarks only.

    Returns
    -------
    actions : list of ndarray, one (K, N) array of realised actions per round
    state : ndarray, shape (K, N, M)
        The final learner state.
    """
    game, ctx, rewards, n_pair, init_mix, rule = prepare_run(
        game, agents, rounds, replicates, conflict_fraction, rewards, init_mix, reward_rule
    )
    rng = np.random.default_rng(concrete_seed(seed))
    pair_rng = rng.spawn(1)[0]
    N, K = int(agents), int(replicates)
    state0 = learner.init_state(ctx, (K, N), rng, init_mix)
    rows = [[list(map(float, state0[k, i])) for i in range(N)] for k in range(K)]
    history = []
    for _ in range(int(rounds)):
        u = rng.random((K, N))
        act = np.empty((K, N), dtype=np.intp)
        for k in range(K):
            for i in range(N):
                act[k, i] = learner.ref_choose(ctx, rows[k][i], float(u[k, i]))[0]
        z = rewards.noise((K, N), rng)
        perm = random_pairing(pair_rng, K, N, pairing_method(pairing))
        for k in range(K):
            # (agent, own action, opponent action, own reward, partner's reward) in pair order
            played = []
            for j in range(0, n_pair, 2):
                a, b = int(perm[k, j]), int(perm[k, j + 1])
                ia, ib = int(act[k, a]), int(act[k, b])
                ra = rewards.ref_value(ia, ib, None if z is None else z[k, a])
                rb = rewards.ref_value(ib, ia, None if z is None else z[k, b])
                played += [(a, ia, ib, ra, rb), (b, ib, ia, rb, ra)]
            learn = _ref_learning_rewards(rule, played, N, n_pair)
            for (agent, own, opp, _, _), r in zip(played, learn, strict=True):
                learner.ref_update(ctx, rows[k][agent], own, r, opp)
        history.append(act)
    return history, np.array(rows, dtype=float).reshape(K, N, -1)


def _ref_learning_rewards(
    rule: BoundRewardRule, played: list[tuple[int, int, int, float, float]], N: int, n_pair: int
) -> list[float]:
    """The learning rewards of one replicate's conflicts, agent by agent (reference).

    ``played`` lists ``(agent, own, opp, r_own, r_partner)`` in pair order.  The only
    sums over agents (the round's mean pair total; the counts of methods) follow the
    vectorized code's order, so that both agree bit for bit: the mean is numpy's over
    the totals in agent order when every agent plays (pair order otherwise), and a
    baseline adds the methods' contributions one method after another.
    """
    kind = rule.kind
    if kind == "local":
        return [r for _, _, _, r, _ in played]
    totals = [r + rp for _, _, _, r, rp in played]
    if kind == "team":
        if rule.rule.scope == "pair":
            return totals
        if n_pair == N:  # agent order, as simulate keeps it
            ordered = [0.0] * N
            for (agent, *_), t in zip(played, totals, strict=True):
                ordered[agent] = t
        else:
            ordered = totals
        mean = float(np.asarray(ordered).mean())
        return [mean] * len(played)
    S = rule.S
    m = S.shape[0]
    out = []
    if rule.c is not None:  # a fixed default method or mix
        for (_, _, opp, _, _), t in zip(played, totals, strict=True):
            out.append(t - float(rule.c[opp]))
        return out
    counts = [0] * m
    for _, own, _, _, _ in played:
        counts[own] += 1
    for (_, own, opp, _, _), t in zip(played, totals, strict=True):
        cs = counts[0] * float(S[0, opp])
        for a in range(1, m):
            cs = cs + counts[a] * float(S[a, opp])
        # the other agents' mix: leave this agent's own action out
        out.append(t - (cs - float(S[own, opp])) / (n_pair - 1))
    return out


# --------------------------------------------------------------------------- maze


def maze_step_reference(
    maze: Maze,
    pos_l: np.ndarray,
    gpos: np.ndarray,
    goal: np.ndarray,
    coord: np.ndarray,
    kind: np.ndarray,
    phase: np.ndarray,
    avoid: np.ndarray,
    occ: np.ndarray,
    u: np.ndarray,
    B: int,
    C: int,
) -> np.ndarray:
    """Targets of all agents, one agent at a time in pure Python."""
    A = len(pos_l)
    nbr = maze.nbr.tolist()
    dist = maze.dist
    out = np.empty(A, dtype=np.int64)
    for a in range(A):
        p = int(pos_l[a])
        base = int(gpos[a]) - p
        nb = nbr[p]
        dg = dist[goal[a]]
        dh = int(dg[p])
        free = [n >= 0 and occ[n + base] < 0 for n in nb]
        choices = None
        if not coord[a]:
            closer = [k for k in range(4) if nb[k] >= 0 and dg[nb[k]] == dh - 1]
            cf = [k for k in closer if free[k]]
            choices = cf or closer
        elif kind[a] == 1 and phase[a] == 0:
            choices = [k for k in range(4) if free[k] and nb[k] != avoid[a]]
        elif kind[a] == 2:
            far = [k for k in range(4) if nb[k] >= 0 and dg[nb[k]] == dh + 1]
            ff = [k for k in far if free[k]]
            choices = ff or far
        elif kind[a] == 3:
            k = min(int(u[0][a] * 4), 3)
            out[a] = nb[k] if nb[k] >= 0 else p
            continue
        if choices:
            k = min(int(u[0][a] * len(choices)), len(choices) - 1)
            out[a] = nb[choices[k]]
        else:
            out[a] = p
    return out


def maze_resolve_reference(
    gpos: np.ndarray, gtgt: np.ndarray, prio: np.ndarray, occ: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Move resolution one agent at a time (claims by priority, then chains)."""
    A = len(gpos)
    claim: dict[int, int] = {}
    for a in range(A):
        if gtgt[a] != gpos[a]:
            t = int(gtgt[a])
            if t not in claim or (prio[a], a) < (prio[claim[t]], claim[t]):
                claim[t] = a
    ok = np.zeros(A, dtype=bool)
    opp = np.full(A, -1, dtype=np.int64)
    lost = np.zeros(A, dtype=bool)
    state: dict[int, bool] = {}

    def moves(a: int, seen: frozenset[int]) -> bool:
        if a in state:
            return state[a]
        if gtgt[a] == gpos[a] or claim[int(gtgt[a])] != a or a in seen:
            return False
        o = int(occ[gtgt[a]])
        r = True if o < 0 else moves(o, seen | {a})
        state[a] = r
        return r

    for a in range(A):
        if gtgt[a] == gpos[a]:
            continue
        w = claim[int(gtgt[a])]
        if w != a:
            opp[a], lost[a] = w, True
        elif moves(a, frozenset()):
            ok[a] = True
        else:
            opp[a] = occ[gtgt[a]]
    return ok, opp, lost


def simulate_maze_reference(
    config: MazeConfig,
    selector: str | Selector = "msl1",
    *,
    trials: int = 1,
    seed: SeedLike = None,
    **kw: Any,
) -> MazeResult:
    """:func:`lctgames.sim.maze.engine.simulate_maze` with the per-agent kernels in pure Python.

    Same arguments (``q_init``, ``record_events``; no ``progress`` or ``observer``) and,
    for the same inputs and seed, exactly the same result as the vectorized simulator.
    """
    from lctgames.sim.maze.engine import run_maze

    return run_maze(
        config,
        selector,
        trials=trials,
        seed=seed,
        q_init=kw.get("q_init"),
        record_events=kw.get("record_events", False),
        step_fn=maze_step_reference,
        resolve_fn=maze_resolve_reference,
    )


def patrol_choose_reference(
    q: np.ndarray,
    valid: np.ndarray,
    u_tie: np.ndarray,
    epsilon: float = 0.0,
    u_explore: np.ndarray | None = None,
    u_action: np.ndarray | None = None,
) -> np.ndarray:
    """Greedy patrol actions (random among ties; ε-greedy), one agent at a time."""
    if epsilon > 0 and (u_explore is None or u_action is None):
        raise TypeError("patrol_choose_reference needs u_explore and u_action when epsilon > 0")
    out = np.empty(len(q), dtype=np.int64)
    for i in range(len(q)):
        open_ = [a for a in range(4) if valid[i][a]]
        if (
            u_explore is not None
            and u_action is not None
            and epsilon > 0
            and u_explore[i] < epsilon
        ):
            choices = open_
            u = u_action[i]
        else:
            best = max(q[i][a] for a in open_)
            choices = [a for a in open_ if q[i][a] == best]
            u = u_tie[i]
        out[i] = choices[min(int(u * len(choices)), len(choices) - 1)]
    return out


def patrol_update_reference(
    Q: np.ndarray,
    N: np.ndarray,
    agents: np.ndarray,
    cells: np.ndarray,
    oris: np.ndarray,
    acts: np.ndarray,
    rewards: np.ndarray,
    next_cells: np.ndarray,
    terminal: np.ndarray,
    gamma: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One Q-learning step with ``α = 1/N(s, a)``, one agent at a time."""
    k = len(agents)
    target, discounted = np.empty(k), np.empty(k)
    for i in range(k):
        a, c, o, act = int(agents[i]), int(cells[i]), int(oris[i]), int(acts[i])
        nxt = max(float(v) for v in Q[a, int(next_cells[i]), act])
        d = 0.0 if terminal[i] else gamma * nxt
        t = float(rewards[i]) + d
        N[a, c, o, act] += 1
        Q[a, c, o, act] += (t - Q[a, c, o, act]) / N[a, c, o, act]
        target[i], discounted[i] = t, d
    return target, discounted


def simulate_patrol_reference(
    config: PatrolConfig,
    selector: str | Selector = "ei",
    *,
    trials: int = 1,
    seed: SeedLike = None,
    **kw: Any,
) -> PatrolResult:
    """:func:`lctgames.sim.patrol.simulation.simulate_patrol` with per-agent kernels in pure Python:
    the Q-learning choice and update, and the maze's target and move-resolution kernels.

    Same arguments and, for the same inputs and seed, exactly the same result as the
    vectorised simulator.
    """
    from lctgames.sim.patrol.engine import run_patrol

    return run_patrol(
        config,
        selector,
        trials=trials,
        seed=seed,
        choose_fn=patrol_choose_reference,
        update_fn=patrol_update_reference,
        step_fn=maze_step_reference,
        resolve_fn=maze_resolve_reference,
        **kw,
    )
