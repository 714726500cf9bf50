"""Benchmark: population learning under random anonymous matching.

Times :func:`lctgames.learning.matching.simulate` for 10^6 agents and |M| = 3 (agent-updates
per second: agents in a conflict x rounds / wall time, best of 3 runs, with the
process CPU time per update) for both pairings (exact Fisher–Yates "shuffle", the
default, and "sort", drawn ahead in a worker thread), beside two per-agent
pure-Python loops of the same learner in the same process, timed on fewer agents and
scaled per update:

* "reference": :func:`lctgames.testing.simulate_reference`, the step-for-step
  equal loop (per-agent choice, pairing and update on numpy's bulk random draws);
* "plain": Algorithm 1 written directly with the stdlib ``random`` and lists (the
  leanest Python loop);
* "numpy helpers": a per-agent loop calling the shared single-population helpers
  (``epsilon_greedy`` / ``ei_q_update``) on one row at a time.

It prints the ratios and measures the peak memory of a 10^6-agent run with
``tracemalloc`` (every numpy buffer is traced) and the maximum resident set size.
The machine may be shared: the load average is printed before and after.

Targets (issue 4): >= 3e7 agent-updates/s, >= 100x the loop, peak < 500 MB.  The
plain loop runs about 1e6 updates/s, so 100x it would be 1e8/s: above what one
random permutation of 10^6 agents per round (about 8 ms of CPU in numpy) allows.

Usage::

    python analysis/bench_matching.py [--agents 1000000] [--rounds 30] [--check]
"""

from __future__ import annotations

import argparse
import os
import random
import resource
import sys
import time
import tracemalloc

import numpy as np

from lctgames.games import MatrixGame
from lctgames.learning.learners import (
    ErevRoth,
    FictitiousPlay,
    QLearner,
    ei_q_update,
    epsilon_greedy,
    init_q,
)
from lctgames.learning.matching import simulate
from lctgames.testing import simulate_reference

# A 3-method symmetric game (Hawk-Dove-Retaliator-like payoffs; the values do not
# affect the speed).
GAME = MatrixGame.symmetric(
    [[-0.5, 2.0, -0.5], [0.0, 1.0, 0.9], [-0.5, 1.1, 1.0]], ["hawk", "dove", "retaliator"]
)


def rate_vectorized(learner, agents, rounds, replicates=1, seed=0, repeats=3, pairing="auto"):
    """Best of ``repeats`` runs (the machine may be shared), in agent-updates/s of wall
    time, and the process CPU time per agent-update of that run."""
    kw = dict(agents=agents, replicates=replicates, seed=seed, pairing=pairing)
    simulate(GAME, learner, rounds=2, **kw)
    best, cpu = float("inf"), float("nan")
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        simulate(GAME, learner, rounds=rounds, **kw)
        wall, c = time.perf_counter() - t0, time.process_time() - c0
        if wall < best:
            best, cpu = wall, c
    n = agents * replicates * rounds
    return n / best, cpu / n


def plain_python_q(A, agents, rounds, rho, gamma, beta, seed=0):
    """Thesis Algorithm 1 in a population, written as a plain per-agent Python loop
    (stdlib ``random``, lists): the baseline the issue asks for."""
    rnd = random.Random(seed)
    A = [list(map(float, row)) for row in A]
    m = len(A)
    Q = [[rnd.random() for _ in range(m)] for _ in range(agents)]
    order = list(range(agents))
    act = [0] * agents
    for _ in range(rounds):
        for i in range(agents):
            q = Q[i]
            if rnd.random() < beta:
                act[i] = rnd.randrange(m)
            else:
                act[i] = max(range(m), key=q.__getitem__)
        rnd.shuffle(order)
        for j in range(0, agents - 1, 2):
            a, b = order[j], order[j + 1]
            ia, ib = act[a], act[b]
            qa, qb = Q[a], Q[b]
            qa[ia] += rho * (A[ia][ib] - gamma * qa[ia])
            qb[ib] += rho * (A[ib][ia] - gamma * qb[ib])
    return Q


def numpy_per_agent_q(A, agents, rounds, rho, gamma, beta, seed=0):
    """The same learner as a per-agent loop over the shared single-population helpers
    (``epsilon_greedy`` / ``ei_q_update`` called on one agent's row at a time): the
    loop a user of those helpers would write first."""
    rng = np.random.default_rng(seed)
    A = np.asarray(A, dtype=float)
    Q = init_q(agents, A.shape[0], rng)
    act = np.zeros(agents, dtype=np.intp)
    for _ in range(rounds):
        for i in range(agents):
            act[i] = epsilon_greedy(Q[i : i + 1], beta, rng)[0]
        order = rng.permutation(agents)
        for j in range(0, agents - 1, 2):
            a, b = order[j], order[j + 1]
            ei_q_update(Q, np.array([a]), act[[a]], np.array([A[act[a], act[b]]]), rho, gamma)
            ei_q_update(Q, np.array([b]), act[[b]], np.array([A[act[b], act[a]]]), rho, gamma)
    return Q


def _best_rate(run, updates, repeats=3):
    """Best of ``repeats`` timings (like the vectorized runs), in updates/s."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - t0)
    return updates / best


def rate_plain(agents, rounds, rho=0.1, gamma=1.0, beta=0.1):
    return _best_rate(
        lambda: plain_python_q(GAME.A, agents, rounds, rho, gamma, beta), agents * rounds
    )


def rate_numpy_loop(agents, rounds, rho=0.1, gamma=1.0, beta=0.1):
    return _best_rate(
        lambda: numpy_per_agent_q(GAME.A, agents, rounds, rho, gamma, beta), agents * rounds
    )


def rate_loop(learner, agents, rounds, seed=0):
    return _best_rate(
        lambda: simulate_reference(GAME, learner, agents=agents, rounds=rounds, seed=seed),
        agents * rounds,
    )


def peak_memory(learner, agents, rounds):
    tracemalloc.start()
    simulate(GAME, learner, agents=agents, rounds=rounds, seed=1)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, default=1_000_000)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--loop-agents", type=int, default=2000)
    ap.add_argument("--loop-rounds", type=int, default=10)
    ap.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = ap.parse_args(argv)

    learners = [
        ("q (eps-greedy, thesis Alg. 1)", QLearner(rho=0.1, gamma=1.0, beta=0.1)),
        ("erev-roth", ErevRoth()),
        ("fp", FictitiousPlay()),
    ]
    print(f"game: |M| = {GAME.shape[0]}, agents = {args.agents:,}, rounds = {args.rounds}")
    print("agent-updates per second; 'reference' is simulate_reference (per-agent Python")
    print("choice/pairing/update on numpy's bulk random draws, step-for-step equal)")
    print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores; other jobs slow this down)")
    print(
        f"{'learner':30s} {'pairing':8s} {'vectorized':>11s} {'cpu ns/upd':>10s} "
        f"{'reference':>11s} {'ratio':>6s}"
    )
    ok = True
    q_vec = 0.0
    for label, learner in learners:
        loop = rate_loop(learner, args.loop_agents, args.loop_rounds)
        for pairing in ("shuffle", "sort"):
            vec, cpu = rate_vectorized(learner, args.agents, args.rounds, pairing=pairing)
            shown = "sort+thr" if pairing == "sort" else pairing
            print(
                f"{label:30s} {shown:8s} {vec:11.3e} {cpu * 1e9:10.1f} {loop:11.3e} "
                f"{vec / loop:6.0f}"
            )
            if learner.name == "q" and vec > q_vec:
                q_vec, q_ref = vec, loop
    plain = rate_plain(args.loop_agents, args.loop_rounds)
    per_agent_np = rate_numpy_loop(args.loop_agents // 4, args.loop_rounds)
    q_ratio = q_vec / plain
    print(
        f"q, plain Python loop (stdlib random, lists), {args.loop_agents} agents: "
        f"{plain:.3e}/s; vectorized / plain = {q_ratio:.0f}x "
        f"(vs reference {q_vec / q_ref:.0f}x)"
    )
    print(
        f"q, per-agent loop over the numpy helpers (epsilon_greedy/ei_q_update per row), "
        f"{args.loop_agents // 4} agents: {per_agent_np:.3e}/s; vectorized / that = "
        f"{q_vec / per_agent_np:.0f}x"
    )
    batch = rate_vectorized(QLearner(), 100_000, args.rounds, replicates=10)[0]
    small = rate_vectorized(QLearner(), 10, 200, replicates=1)[0]
    print(f"q, 10 replicates x 100,000 agents: {batch:.3e} agent-updates/s")
    print(f"q, 10 agents (overhead-bound):     {small:.3e} agent-updates/s")

    peak = peak_memory(QLearner(), args.agents, 5)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(f"peak traced memory, q, {args.agents:,} agents: {peak / 2**20:.1f} MiB")
    print(f"max resident set size of this process:  {rss / 2**20:.1f} MiB")
    print(f"load average after: {os.getloadavg()[0]:.2f}")

    checks = [
        ("q agent-updates/s >= 3e7", q_vec >= 3e7),
        ("q ratio vs reference loop >= 100", q_vec / q_ref >= 100),
        ("q ratio vs plain Python loop >= 100", q_ratio >= 100),
        ("q ratio vs per-agent numpy-helper loop >= 100", q_vec / per_agent_np >= 100),
        ("peak traced memory < 500 MB", peak < 500e6),
    ]
    for name, passed in checks:
        print(f"  [{'ok' if passed else 'MISSED'}] {name}")
        ok &= passed
    return 0 if (ok or not args.check) else 1


if __name__ == "__main__":
    sys.exit(main())
