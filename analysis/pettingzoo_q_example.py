"""Independent tabular Q-learners on the PettingZoo foraging environment, then the game of
their log.

Every robot of :class:`lctgames.envs.ForagingEnv` is an independent learner with its own
table ``Q[s, a]``: the state ``s`` is its neighbour count (the observation's second entry,
0, 1, 2 or 3+ robots within the density radius), the action ``a`` the method of its next
conflict, chosen epsilon-greedily (exploration ``--beta``) from the state it observes; when
one of its EI cycles finishes (``info["cycles"]``) the state and action that began it are
updated with the reward ``-EI`` by thesis Algorithm 1's rule
(:func:`lctgames.learning.learners.ei_q_update`, rate ``--rho``, ``gamma = 1``).  The
environment is not told about the learners: it only steps the simulator with their actions.

After ``--episodes`` episodes it prints, per block of episodes, the conflicts, the mean EI
and the method shares; then it builds the -EI game from the log of the last ``--last``
episodes (``lctgames.envs.event_log`` -> :func:`lctgames.events.ei.cell_stats` ->
:func:`lctgames.games.lct.lct_games`), prints it with its ESS
(:func:`lctgames.equilibria.nash_equilibria`) and compares them with the mix the learners
play at the end (their greedy methods, weighted by how often each state occurs).

Usage: ``python analysis/pettingzoo_q_example.py [--episodes 12] [--last 4] [--agents 10]
[--minutes 4] [--beta 0.1] [--rho 0.2] [--seed 0]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from lctgames.envs import ForagingEnv, event_log
from lctgames.equilibria import nash_equilibria
from lctgames.events.ei import cell_stats, event_ei
from lctgames.games.lct import lct_games
from lctgames.learning.learners import ei_q_update, epsilon_greedy
from lctgames.sim.foraging import ForagingConfig

STATES = 4  # neighbour counts 0, 1, 2, 3+


def episode(env: ForagingEnv, Q: np.ndarray, beta: float, rho: float, rng, seed):
    """One episode of learning; returns its infos and the states seen at conflict starts."""
    n = env.config.n_agents
    obs, info = env.reset(seed=seed)
    steps, seen, history = [info], np.zeros(STATES), []
    while env.agents:
        state = np.array([min(int(obs[a][1]), STATES - 1) for a in env.possible_agents])
        history.append(state)
        act = epsilon_greedy(Q[np.arange(n) * STATES + state], beta, rng)
        obs, _, _, _, info = env.step(dict(zip(env.possible_agents, act.tolist(), strict=True)))
        steps.append(info)
        for i, agent in enumerate(env.possible_agents):
            for cycle in info[agent]["cycles"]:
                s = history[int(round(cycle["start"] / env.config.dt))][i]
                seen[s] += 1
                row = np.array([i * STATES + s])
                ei_q_update(Q, row, np.array([cycle["method"]]), np.array([-cycle["ei"]]), rho, 1.0)
    return steps, seen


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=12)
    ap.add_argument("--last", type=int, default=4, help="episodes whose log makes the game")
    ap.add_argument("--agents", type=int, default=10)
    ap.add_argument("--minutes", type=float, default=4.0)
    ap.add_argument("--beta", type=float, default=0.1)
    ap.add_argument("--rho", type=float, default=0.2)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    world = ForagingConfig(n_agents=args.agents, minutes=args.minutes, arena=(8.0, 8.0))
    env = ForagingEnv(world)
    methods = world.methods
    rng = np.random.default_rng(args.seed)
    Q = rng.random((args.agents * STATES, len(methods)))  # thesis Algorithm 1's start
    print(
        f"independent Q-learners on ForagingEnv: {args.agents} robots, 8 m x 8 m, "
        f"{args.minutes:g} min episodes, states = neighbours 0..3+, beta {args.beta:g}, "
        f"rho {args.rho:g}, seed {args.seed}"
    )
    kept, seen_total = [], np.zeros(STATES)
    for ep in range(args.episodes):
        steps, seen = episode(env, Q, args.beta, args.rho, rng, args.seed if ep == 0 else None)
        log = event_log(steps)
        share = [float(np.mean(log.method == m)) for m in methods]
        print(
            f"episode {ep:2d}: {len(log):5d} conflicts, mean EI "
            f"{np.nanmean(event_ei(log, 0.0)):.3f}, shares "
            + ", ".join(f"{m} {v:.2f}" for m, v in zip(methods, share, strict=True))
        )
        if ep >= args.episodes - args.last:
            kept.extend(steps)
            seen_total += seen
    log = event_log(kept)
    cells = cell_stats(log, 0.0, methods)
    game = lct_games(cells).neg_ei
    print()
    print(f"-EI game of the last {args.last} episodes ({len(log)} events, rows own method):")
    width = max(len(m) for m in methods)
    for m, row in zip(methods, game.A, strict=True):
        print(f"  {m:<{width}}  " + "  ".join(f"{v:7.3f}" for v in row))
    for e in nash_equilibria(game).ess():
        print("ESS: " + ", ".join(f"{m} {p:.3f}" for m, p in zip(methods, e.p, strict=True)))
    greedy = np.argmax(Q.reshape(args.agents, STATES, len(methods)), axis=2)
    weight = seen_total / max(seen_total.sum(), 1)
    played = [
        float(np.sum(weight[None, :] * (greedy == k)) / args.agents) for k in range(len(methods))
    ]
    print(
        "learners' greedy mix (states weighted by use): "
        + ", ".join(f"{m} {p:.3f}" for m, p in zip(methods, played, strict=True))
    )


if __name__ == "__main__":
    main()
