"""How well ``lctgames detect`` recovers the foraging simulator's own conflict log, and why not.

For each world below the simulator runs with ``record_poses`` (the table ``forage
--trajectory-out`` writes), detection runs on the poses with the simulator's conflict
distance between centres as ``--radius``, ``--method-rule longest`` and ``--cost
energy-column:fuel``, and the two logs are compared:

- ``rows``: event rows of the simulator's log and of detection's (each has one row per
  robot per conflict), and their ratio;
- ``one-sided``: the share of the simulator's rows whose opponent was not coordinating
  when the conflict began (its ``opponent_method`` is empty): a conflict only one robot
  declared, which detection, symmetric by construction, turns into two rows;
- ``exact``: the share of the simulator's rows that detection finds with the same robot,
  opponent, start and end;
- per method: EI (w = 0, mean of the events) of the simulator with its 95% interval, and
  of detection;
- ``cells in CI``: joint cells whose detected EI (ratio of means, the value the game
  uses) lies inside the simulator's 95% interval; and the ESS of both -EI games.

The worlds separate the causes of disagreement:

1. ``symmetric``: conflicts with any robot within the distance (``conflict_ahead=False``),
   two noise methods (they end when the robots have parted, like detection), 3 robots:
   the definitions coincide (``tests/test_trajectories_ground_truth.py`` checks it).
2. ``crowded``: the same with 6 and 15 robots: the simulator's noise conflict lasts while
   *any* robot is within the distance and keeps its first opponent, detection's is one
   pair and ends when that pair parts, so a robot among several is split into more,
   shorter conflicts (and a robot already busy is not paired at all).
3. ``timed``: noise, aggression, repel, 3 robots, symmetric: repel and aggression end by
   their timers, detection by distance (when the robots part, usually before the timer).
4. ``ahead``: the default rule (only a robot ahead is a conflict), two noise methods, 3
   robots: one-sided conflicts; detection reads methods from ``cycle_method``.
5. ``default``: the default world (15 robots, noise, aggression, repel, robot ahead).
6. the maze (``maze --trajectory-out``, 10 agents, 4 trials of 1000 steps), detected at
   radius 1 (adjacent cells): a maze conflict is a refused step, which detection cannot
   see; agents in a queue are adjacent without being blocked.

Usage: ``python analysis/detect_ground_truth.py [--trials 16] [--minutes 8] [--seed 1]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from lctgames.equilibria import nash_equilibria
from lctgames.events.detect import detect_conflicts
from lctgames.events.ei import cell_stats, method_stats
from lctgames.games.lct import lct_games
from lctgames.sim.foraging import ForagingConfig, simulate
from lctgames.sim.maze import MazeConfig, simulate_maze

TWO_NOISES = "noise:0,noise:10"
THREE = "noise,aggression,repel"
WORLDS = (
    ("symmetric, 3 robots", dict(n_agents=3, conflict_ahead=False, methods=TWO_NOISES), "method"),
    ("crowded, 6 robots", dict(n_agents=6, conflict_ahead=False, methods=TWO_NOISES), "method"),
    ("crowded, 15 robots", dict(n_agents=15, conflict_ahead=False, methods=TWO_NOISES), "method"),
    ("timed, 3 robots", dict(n_agents=3, conflict_ahead=False, methods=THREE), "method"),
    ("ahead, 3 robots", dict(n_agents=3, methods=TWO_NOISES), "cycle_method"),
    ("default, 15 robots", dict(n_agents=15, methods=THREE), "cycle_method"),
)


def ess(log, methods) -> list[list[float]]:
    """The ESS of the -EI game built from ``log`` (w = 0)."""
    game = lct_games(cell_stats(log, 0.0, methods)).neg_ei
    return [np.round(e.p, 2).tolist() for e in nash_equilibria(game).ess()]


def exact_share(sim, det) -> float:
    """Share of ``sim``'s rows that ``det`` has with the same robot, opponent, start, end."""

    def keys(log):
        return set(
            zip(
                log.trial.tolist(),
                log.robot.tolist(),
                log.opponent.tolist(),
                np.round(log.start, 6).tolist(),
                np.round(log.resolved, 6).tolist(),
                strict=True,
            )
        )

    return len(keys(sim) & keys(det)) / max(len(sim), 1)


def compare(name: str, sim, poses, column: str, radius: float, methods) -> None:
    """Print the agreement of detection on ``poses`` with the simulator's log ``sim``."""
    det = detect_conflicts(
        poses.trajectories(column), radius, method_rule="longest", cost="energy"
    ).log
    one_sided = float(np.mean(sim.opponent_method == ""))
    print(
        f"{name}: rows {len(sim)} -> {len(det)} ({len(det) / len(sim):.3f}), one-sided "
        f"{one_sided:.1%}, exact {exact_share(sim, det):.1%}"
    )
    ms, md = method_stats(sim, 0.0, methods), method_stats(det, 0.0, methods)
    for m, a, b in zip(methods, ms.summaries, md.summaries, strict=True):
        inside = "inside" if a.ci_low <= b.mean <= a.ci_high else "OUTSIDE"
        print(
            f"    {m:<10} EI {a.mean:.3f} [{a.ci_low:.3f}, {a.ci_high:.3f}]  detected "
            f"{b.mean:.3f} ({inside})"
        )
    a, b = cell_stats(sim, 0.0, methods), cell_stats(det, 0.0, methods)
    inside_cells = int(
        np.sum((a.ei_ratio_ci_low <= b.ei_ratio) & (b.ei_ratio <= a.ei_ratio_ci_high))
    )
    print(
        f"    cells in CI {inside_cells}/{a.count.size}; ESS {ess(sim, methods)} -> "
        f"detected {ess(det, methods)}"
    )


def forage(name: str, world: dict, column: str, trials: int, minutes: float, seed: int) -> None:
    cfg = ForagingConfig(minutes=minutes, **world)
    res = simulate(cfg, "rnd", trials=trials, seed=seed, record_poses=True)
    (radius,) = set(cfg.conflict_centres)  # the worlds' methods share one distance
    compare(name, res.event_log(), res.poses, column, radius, cfg.methods)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=16)
    ap.add_argument("--minutes", type=float, default=8.0)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    print(
        f"detect vs the simulator's log: rnd, {args.trials} trials x {args.minutes:g} min, "
        f"seed {args.seed}, radius = the conflict distance between centres"
    )
    for name, world, column in WORLDS:
        forage(name, world, column, args.trials, args.minutes, args.seed)
    # the maze: a conflict is a refused step, not a distance; radius 1 = adjacent cells
    cfg = MazeConfig(n_agents=10, steps=1000)
    res = simulate_maze(cfg, "rnd", trials=4, seed=args.seed, record_events=True, record_poses=True)
    compare(
        "maze (two), 10 agents, radius 1",
        res.event_log(),
        res.poses,
        "cycle_method",
        1.0,
        cfg.labels,
    )


if __name__ == "__main__":
    main()
