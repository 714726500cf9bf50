"""The foraging world as a PettingZoo environment (``lctgames.envs``): the PettingZoo API
and seed tests, identity with the simulator it steps, the rewards and the event log."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from lctgames.envs import ForagingEnv, MazeEnv, event_log, maze_event_log  # noqa: E402
from lctgames.errors import LctInputError  # noqa: E402
from lctgames.events.ei import event_ei  # noqa: E402
from lctgames.sim.foraging import ForagingConfig, simulate  # noqa: E402
from lctgames.sim.maze import MazeConfig, simulate_maze  # noqa: E402

#: A small, crowded world: many conflicts in few ticks.
SMALL = ForagingConfig(n_agents=5, arena=(4.0, 4.0), n_pucks=6, n_moving=2, minutes=0.5)
#: A short, crowded maze.
MAZE = MazeConfig("two", n_agents=8, steps=300)


def play(env, policy, seed):
    """One episode: ``policy(step, agent_index)`` gives each action; returns the infos,
    the rewards and the observations of every step."""
    obs, info = env.reset(seed=seed)
    infos, rewards, observations = [info], [], [obs]
    k = 0
    while env.agents:
        actions = {a: policy(k, i) for i, a in enumerate(env.agents)}
        obs, rew, term, trunc, info = env.step(actions)
        infos.append(info)
        rewards.append(rew)
        observations.append(obs)
        k += 1
    return infos, rewards, observations


def same_log(a, b):
    for col in ("trial", "robot", "start", "resolved", "method", "cost", "opponent", "state"):
        assert np.array_equal(getattr(a, col), getattr(b, col)), col
    assert np.array_equal(a.opponent_method, b.opponent_method)
    assert np.array_equal(a.horizon, b.horizon)


def test_pettingzoo_parallel_api():
    parallel_api_test(ForagingEnv(SMALL), num_cycles=1000)
    # also with methods that carry their own conflict distance, and a team reward
    radii = ForagingConfig(
        n_agents=4, arena=(4.0, 4.0), n_pucks=4, n_moving=0, minutes=0.3, methods="repel@2,repel@8"
    )
    parallel_api_test(ForagingEnv(radii, reward="aligned", ticks_per_step=2), num_cycles=100)


def test_pettingzoo_seed_test():
    parallel_seed_test(lambda: ForagingEnv(SMALL), num_cycles=200)


@pytest.mark.parametrize("method", SMALL.methods)
def test_a_constant_action_is_the_fixed_selector(method):
    # the environment is the simulator: same seed, same world, same log, same fuel
    m = SMALL.methods.index(method)
    env = ForagingEnv(SMALL)
    infos, _, _ = play(env, lambda k, i: m, seed=11)
    res = simulate(SMALL, method, trials=1, seed=11)
    same_log(event_log(infos), res.event_log())
    assert np.array_equal(env.engine.tank.fuel, res.fuel)


@dataclass(frozen=True)
class ByAgent:
    """A test selector: agent ``i`` always uses method ``i mod M``."""

    label: str = "by-agent"
    learns = False

    def make_state(self, space, n_agents, rng, *, q_init=None):
        return _ByAgentState(space.n_methods)


class _ByAgentState:
    q = None

    def __init__(self, m):
        self.m = m

    def conflict(self, agents, states, now, rng, opponents=None):
        return np.asarray(agents) % self.m

    def resolved(self, agents, now, cost):
        pass

    def initial(self, n, rng):
        return np.arange(n) % self.m

    def close(self, agents, now):
        pass


@pytest.mark.parametrize("ticks", [1, 4])
def test_mixed_actions_are_the_simulator_with_the_same_choices(ticks):
    env = ForagingEnv(SMALL, ticks_per_step=ticks)
    infos, _, _ = play(env, lambda k, i: i % 3, seed=5)
    res = simulate(SMALL, ByAgent(), trials=1, seed=5)
    same_log(event_log(infos), res.event_log())
    assert len(infos) - 1 == -(-SMALL.n_ticks // ticks)


def test_actions_count_only_when_a_conflict_starts():
    infos, _, _ = play(ForagingEnv(SMALL), lambda k, i: 1, seed=2)
    ref = event_log(infos)
    starts = {(int(r), int(round(s / SMALL.dt))) for r, s in zip(ref.robot, ref.start, strict=True)}
    noise = np.random.default_rng(0)
    # any action at every other step: nothing changes
    other, _, _ = play(
        ForagingEnv(SMALL),
        lambda k, i: 1 if (i, k) in starts else int(noise.integers(0, 3)),
        seed=2,
    )
    same_log(event_log(other), ref)
    # another action where one conflict starts: that conflict has it
    first = min(starts, key=lambda x: x[1])
    changed, _, _ = play(ForagingEnv(SMALL), lambda k, i: 2 if (i, k) == first else 1, seed=2)
    log = event_log(changed)
    row = np.flatnonzero((log.robot == str(first[0])) & np.isclose(log.start, first[1] * SMALL.dt))
    assert log.method[row[0]] == SMALL.methods[2]


def test_selfish_rewards_are_minus_the_ei_of_each_finished_cycle():
    env = ForagingEnv(SMALL, weight=0.5)
    infos, rewards, _ = play(env, lambda k, i: (k + i) % 3, seed=8)
    log = event_log(infos)
    ei = event_ei(log, 0.5)
    for i, agent in enumerate(env.possible_agents):
        got = sum(r[agent] for r in rewards)
        assert got == pytest.approx(-ei[log.robot == str(i)].sum(), abs=1e-9)
    # each step's reward is minus the EI of the cycles its info reports as finished
    for rew, info in zip(rewards, infos[1:], strict=True):
        for agent, r in rew.items():
            assert r == pytest.approx(-sum(c["ei"] for c in info[agent]["cycles"]), abs=1e-12)
    # a cycle finishes when the next conflict starts: the last one at the horizon
    cycles = [(a, c) for info in infos for a in info for c in info[a]["cycles"]]
    assert len(cycles) == len(log)
    # each names the method and start of its conflict
    rows = {
        (str(r), round(float(t), 6)): m
        for r, t, m in zip(log.robot, log.start, log.method, strict=True)
    }
    for agent, c in cycles:
        assert SMALL.methods[c["method"]] == rows[(agent.split("_")[1], round(c["start"], 6))]


def test_team_reward_of_mutual_conflicts_doubles_the_selfish_one():
    # two robots that see each other in every direction, methods that end when they part:
    # every conflict is mutual and simultaneous, so the pair's total is both robots' EI
    world = ForagingConfig(
        n_agents=2, arena=(2.5, 2.5), n_pucks=3, n_moving=0, minutes=1.0,
        conflict_ahead=False, methods="noise:0,noise:10",
    )  # fmt: skip

    def policy(k, i):
        return (k // 7 + i) % 2

    selfish = play(ForagingEnv(world), policy, seed=4)
    team = play(ForagingEnv(world, reward="team"), policy, seed=4)
    same_log(event_log(selfish[0]), event_log(team[0]))
    total_selfish = sum(sum(r.values()) for r in selfish[1])
    total_team = sum(sum(r.values()) for r in team[1])
    assert len(event_log(selfish[0])) > 10
    assert total_team == pytest.approx(2 * total_selfish, rel=1e-12)


def test_team_and_aligned_rewards_follow_the_pair_rewards():
    policy = lambda k, i: (k // 5 + i) % 3  # noqa: E731
    selfish = play(ForagingEnv(SMALL), policy, seed=3)
    team = play(ForagingEnv(SMALL, reward="team", partner="estimated"), policy, seed=3)
    aligned = play(ForagingEnv(SMALL, reward="aligned", baseline="default:noise"), policy, seed=3)
    for agent in ForagingEnv(SMALL).possible_agents:
        s = sum(r[agent] for r in selfish[1])
        t = sum(r[agent] for r in team[1])
        a = sum(r[agent] for r in aligned[1])
        assert t < s < 0  # the partner's EI comes on top of the robot's own
        assert a != t and np.isfinite(a)


def test_observations_say_what_the_simulator_state_is():
    env = ForagingEnv(SMALL)
    infos, _, observations = play(env, lambda k, i: i % 3, seed=6)
    log = event_log(infos)
    space = env.observation_space("robot_0")
    # at the end every conflict is closed (at the horizon)
    assert all(o[0] == 0.0 for o in observations[-1].values())
    for k, obs in enumerate(observations[:-1]):
        # after k ticks: the conflicts of tick k - 1 (tick k decides its own when it runs)
        tau, now = (k - 1) * SMALL.dt + 1e-9, k * SMALL.dt
        for i, agent in enumerate(env.possible_agents):
            o = obs[agent]
            assert space.contains(o)
            mine = log.robot == str(i)
            inside = mine & (log.start <= tau) & (log.resolved > tau)
            assert bool(o[0]) == bool(inside.any()), (k, agent)
            begun = mine & (log.start <= tau)
            if inside.any():
                assert o[2] == 0.0
            elif (mine & (log.resolved <= tau)).any():
                assert o[2] == pytest.approx(now - log.resolved[mine & (log.resolved <= tau)].max())
            else:
                assert o[2] == pytest.approx(now)
            last = SMALL.methods.index(str(log.method[begun][-1])) if begun.any() else -1
            assert o[3] == last


def test_episodes_are_trials_of_one_log():
    env = ForagingEnv(SMALL)
    first, _, _ = play(env, lambda k, i: 0, seed=1)
    second, _, _ = play(env, lambda k, i: 0, seed=None)  # the stream goes on
    log = event_log(first + second)
    assert set(log.trial.tolist()) == {"0", "1"}
    assert np.array_equal(log.horizon, np.full(len(log), SMALL.horizon))


def test_bad_use_is_refused_in_one_line():
    with pytest.raises(LctInputError, match="stop_when_done"):
        ForagingEnv(ForagingConfig.aibo())
    with pytest.raises(LctInputError, match="reward must be one of"):
        ForagingEnv(SMALL, reward="greedy")
    env = ForagingEnv(SMALL)
    with pytest.raises(LctInputError, match="before reset"):
        env.step({})
    env.reset(seed=0)
    with pytest.raises(LctInputError, match="method index 0..2"):
        env.step({"robot_0": 3})
    with pytest.raises(LctInputError, match="unknown agent"):
        env.step({"robot_9": 0})
    with pytest.raises(LctInputError, match="method index"):
        env.step({"robot_0": "repel"})
    with pytest.raises(LctInputError, match="for the team and aligned"):
        ForagingEnv(SMALL, partner="estimated")
    with pytest.raises(LctInputError, match="no conflict events"):
        event_log([{"robot_0": {"events": []}}])


def test_the_docs_example_runs():
    import re
    from pathlib import Path

    from lctgames.events import EventLog

    doc = Path(__file__).parent.parent / "docs" / "environments.md"
    foraging, maze = re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.S)
    for code in (foraging, maze):
        namespace: dict = {}
        exec(compile(code, str(doc), "exec"), namespace)
        log = namespace["log"]
        assert isinstance(log, EventLog) and len(log) > 100


def test_the_docs_q_example_output_is_the_scripts(capsys):
    # docs/environments.md shows analysis/pettingzoo_q_example.py's output (seed 0): every
    # line it shows is a line the script prints now
    import re
    import runpy
    from pathlib import Path

    root = Path(__file__).parent.parent
    doc = (root / "docs" / "environments.md").read_text()
    (block,) = re.findall(r"```\n(episode  0:.*?)```", doc, flags=re.S)
    shown = [line for line in block.splitlines() if line.strip() not in ("", "...")]
    script = runpy.run_path(str(root / "analysis" / "pettingzoo_q_example.py"))
    script["main"]([])
    printed = capsys.readouterr().out.splitlines()
    assert len(shown) >= 10
    assert [line for line in shown if line not in printed] == []


# --------------------------------------------------------------------------- the maze


def test_maze_pettingzoo_parallel_api():
    parallel_api_test(MazeEnv(MAZE), num_cycles=1000)
    parallel_api_test(MazeEnv(MAZE, reward="aligned", ticks_per_step=3), num_cycles=100)
    parallel_seed_test(lambda: MazeEnv(MAZE))


@pytest.mark.parametrize("method", MAZE.labels)
def test_a_constant_maze_action_is_the_fixed_selector(method):
    env = MazeEnv(MAZE)
    m = MAZE.labels.index(method)
    infos, _, _ = play(env, lambda k, i: m, seed=11)
    res = simulate_maze(MAZE, method, trials=1, seed=11, record_events=True)
    same_log(maze_event_log(infos), res.event_log())
    assert np.array_equal(env.engine.a.reached, res.agent_goals[0])
    assert np.array_equal(env.engine.a.pos_l, res.positions[0])


@pytest.mark.parametrize("ticks", [1, 3])
def test_mixed_maze_actions_are_the_simulator_with_the_same_choices(ticks):
    world = MazeConfig("five", n_agents=10, steps=200, random_states=True)
    infos, _, _ = play(MazeEnv(world, ticks_per_step=ticks), lambda k, i: i % 4, seed=5)
    res = simulate_maze(world, ByAgent(), trials=1, seed=5, record_events=True)
    same_log(maze_event_log(infos), res.event_log())
    assert len(infos) - 1 == -(-world.steps // ticks)


def test_maze_rewards_are_minus_the_ei_of_each_finished_cycle():
    env = MazeEnv(MAZE)
    infos, rewards, observations = play(env, lambda k, i: (k // 3 + i) % 4, seed=8)
    second, more, _ = play(env, lambda k, i: (k + i) % 4, seed=None)
    log = maze_event_log(infos + second)
    assert set(log.trial.tolist()) == {"0", "1"}
    ei = event_ei(log, 1.0)  # the maze's weight
    for i, agent in enumerate(env.possible_agents):
        got = sum(r[agent] for r in rewards + more)
        assert got == pytest.approx(-ei[log.robot == str(i)].sum(), abs=1e-9)
    cycles = [c for info in infos + second for a in info for c in info[a]["cycles"]]
    assert len(cycles) == len(log) > 50
    # observations: the agents next to each one, counted from the positions
    space = env.observation_space("robot_0")
    nbr = MAZE.maze.nbr
    for obs in observations[1:]:
        assert all(space.contains(o) for o in obs.values())
    env.reset(seed=8)
    for _ in range(40):
        obs, *_ = env.step(dict.fromkeys(env.agents, 0))
        cells = set(env.engine.a.pos_l.tolist())
        for i, agent in enumerate(env.possible_agents):
            near = sum(c >= 0 and c in cells for c in nbr[env.engine.a.pos_l[i]])
            assert obs[agent][1] == near
            assert obs[agent][0] == env.engine.a.coord[i]


def test_maze_bad_use_is_refused_in_one_line():
    with pytest.raises(LctInputError, match="must be a MazeConfig"):
        MazeEnv(SMALL)
    with pytest.raises(LctInputError, match="method index 0..3"):
        env = MazeEnv(MAZE)
        env.reset(seed=0)
        env.step({"robot_0": 4})
    with pytest.raises(LctInputError, match="no conflict events"):
        maze_event_log([{"robot_0": {"events": []}}])


@pytest.mark.parametrize("make", [lambda: ForagingEnv(SMALL), lambda: MazeEnv(MAZE)])
def test_an_episodes_log_feeds_the_commands_unchanged(make, cli, tmp_path):
    from lctgames.events import read_events, write_events

    env = make()
    to_log = event_log if isinstance(env, ForagingEnv) else maze_event_log
    pick = np.random.default_rng(0)
    infos = []
    for seed in (9, None):  # two episodes: two trials
        infos += play(env, lambda k, i: int(pick.integers(0, len(env.labels))), seed=seed)[0]
    log = to_log(infos)
    path = tmp_path / "episode.csv"
    write_events(log, path)
    same_log(read_events(path), log)
    game = tmp_path / "game.json"
    code, out, err = cli("build", path, "--out", game)
    assert code == 0, err
    code, out, err = cli("equilibria", game, "--json")
    assert code == 0 and '"ess"' in out.lower(), err
