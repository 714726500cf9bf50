"""A world's landscape: fixed-mix runs over the simplex lattice, its population game,
resumable runs, and the command line.

Two toy worlds are registered here.  In both, every round pairs the robots at random and
each conflict's active time is its EI (cycles of length 1, no cost).  In the *matrix
world* the EI of a robot using i against j is ``a[i, j]`` plus noise, whatever the mix:
its landscape must be flat (the cells the same at every mix) and its population game the
matrix game's.  In the *crowding world* it is ``c_i + d_i * (share of the round's robots
using i)``: a congestion game whose equilibrium is where ``c_i + d_i x_i`` is equal on the
support.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.experiments.landscape import run_landscape
from lctgames.sim.contract import ChoiceSpace, SimulatorInfo, register_simulator
from lctgames.sim.selectors import as_selector, parse_selector

#: Hawk-Dove (V = 2, C = 3) as EI in (0, 1): EI = 0.5 - 0.2 * payoff (lower is better)
HD_EI = 0.5 - 0.2 * np.array([[-0.5, 2.0], [0.0, 1.0]])
CROWD_C = np.array([0.2, 0.3, 0.35])
CROWD_D = np.array([0.6, 0.3, 0.1])


@dataclass(frozen=True)
class ToyConfig:
    n_agents: int = 20
    rounds: int = 60
    methods: tuple = ("hawk", "dove")
    kind: str = "matrix"


@dataclass(frozen=True, eq=False)
class ToyResult:
    config: ToyConfig
    selector: str
    seed: int
    log: EventLog
    q: None = None

    @property
    def trials(self) -> int:
        return len(self.log.trials)

    def summary(self) -> dict:
        share = {m: float(np.mean(self.log.method == m)) for m in self.config.methods}
        return {"simulator": f"toy-{self.config.kind}", "method_share": share,
                "score": [1.0] * self.trials}  # fmt: skip

    def event_log(self) -> EventLog:
        return self.log


def _toy_simulate(config: ToyConfig, selector="rnd", *, trials=1, seed=None, progress=None,
                  q_init=None):  # fmt: skip
    name = f"toy-{config.kind}"
    sel = as_selector(selector, name, config.methods)
    rng = np.random.default_rng(seed)
    N, m = config.n_agents, len(config.methods)
    state = sel.make_state(ChoiceSpace(config.methods), trials * N, rng)
    rows = {k: [] for k in ("trial", "robot", "start", "resolved", "method", "opponent",
                            "opponent_method")}  # fmt: skip
    for t in range(config.rounds):
        agents = np.arange(trials * N)
        act = state.conflict(agents, np.zeros(len(agents), dtype=int), float(t), rng)
        for k in range(trials):
            a = act[k * N : (k + 1) * N]
            perm = rng.permutation(N)
            opp = np.empty(N, dtype=int)
            opp[perm[0::2]], opp[perm[1::2]] = perm[1::2], perm[0::2]
            if config.kind == "matrix":
                ei = HD_EI[a, a[opp]] + rng.normal(0, 0.02, N)
            else:
                share = np.bincount(a, minlength=m) / N
                ei = CROWD_C[a] + CROWD_D[a] * share[a] + rng.normal(0, 0.02, N)
            ei = np.clip(ei, 0.01, 0.99)
            rows["trial"] += [str(k)] * N
            rows["robot"] += [str(i) for i in range(N)]
            rows["start"] += [float(t)] * N
            rows["resolved"] += list(t + ei)
            rows["method"] += [config.methods[j] for j in a]
            rows["opponent"] += [str(o) for o in opp]
            rows["opponent_method"] += [config.methods[j] for j in a[opp]]
    n = len(rows["trial"])
    log = EventLog(**{k: np.array(v) for k, v in rows.items()}, cost=np.zeros(n),
                   horizon=np.full(n, float(config.rounds)))  # fmt: skip
    return ToyResult(config, sel.label, seed, log)


for _kind in ("matrix", "crowd"):
    register_simulator(
        SimulatorInfo(
            name=f"toy-{_kind}",
            description=f"toy {_kind} world of tests/test_landscape.py",
            selectors=("rnd", "ei", "fixed"),
            method_key=str.lower,
            default_selector="rnd",
            simulate=_toy_simulate,
            config=ToyConfig,
            choice_space=lambda c: ChoiceSpace(c.methods),
            default_weight=0.0,
            output="score",
        )
    )


@pytest.fixture(scope="module")
def matrix_landscape():
    return run_landscape("toy-matrix", ToyConfig(), step=0.125, trials=4, seed=3)


def test_a_flat_world_has_the_same_cells_at_every_mix(matrix_landscape):
    an = matrix_landscape.analyse(weight=0.0, bootstrap=40, seed=1)
    for p in an.points:
        c = p["cells"]
        for i in range(2):
            for j in range(2):
                if c["count"][i][j] >= 30:  # a cell the mix visits: its CI holds the truth
                    lo, hi = c["ei_ci_low"][i][j], c["ei_ci_high"][i][j]
                    assert lo - 0.01 <= HD_EI[i, j] <= hi + 0.01, (p["mix"], i, j)


def test_a_flat_world_has_the_matrix_games_symmetric_equilibrium(matrix_landscape):
    an = matrix_landscape.analyse(weight=0.0, bootstrap=40, seed=1)
    assert all(d <= 1 for d in an.fit.degrees)  # f(x) = A x is linear
    (eq,) = an.equilibria
    # Hawk-Dove with V = 2, C = 3: the mixed ESS at V / C hawks
    assert eq.stability == "stable" and eq.mix[0] == pytest.approx(2 / 3, abs=0.03)
    lo, hi = eq.ci[0]
    assert lo - 0.005 <= 2 / 3 <= hi + 0.005
    # its own pairwise game has the same equilibrium: the self-consistent point
    assert any(abs(s.mix[0] - 2 / 3) < 0.04 for s in an.self_consistent)


def test_a_crowded_world_recovers_its_congestion_equilibrium():
    cfg = ToyConfig(methods=("a", "b", "c"), kind="crowd", n_agents=24, rounds=40)
    land = run_landscape("toy-crowd", cfg, step=0.25, trials=4, seed=5)
    an = land.analyse(weight=0.0, bootstrap=60, seed=2)
    # a robot using i sees the share of i-users with itself among them: on average
    # x_i + (1 - x_i) / N, so EI_i = c_i + d_i / N + d_i (1 - 1/N) x_i; equal on the support
    N = cfg.n_agents
    c, d = CROWD_C + CROWD_D / N, CROWD_D * (1 - 1 / N)
    level = (1 + np.sum(c / d)) / np.sum(1 / d)
    truth = (level - c) / d
    stable = [e for e in an.equilibria if e.stability == "stable"]
    assert len(stable) == 1
    x = np.array(stable[0].mix)
    assert np.abs(x - truth).max() < 0.05
    for k, (lo, hi) in enumerate(stable[0].ci):
        assert lo - 0.02 <= truth[k] <= hi + 0.02


def test_a_killed_landscape_resumes_without_repeating_or_losing_mixes(tmp_path):
    out = tmp_path / "land.jsonl"
    full = run_landscape("toy-matrix", ToyConfig(rounds=20), step=0.25, trials=2, seed=1)

    class Stop(Exception):
        pass

    def stop_after_two(done, total):
        if done >= 2:
            raise Stop

    with pytest.raises(Stop):
        run_landscape("toy-matrix", ToyConfig(rounds=20), step=0.25, trials=2, seed=1,
                      out=out, progress=stop_after_two)  # fmt: skip
    kept = [json.loads(line) for line in out.read_text().splitlines()]
    assert 2 <= len(kept) < 5
    again = run_landscape("toy-matrix", ToyConfig(rounds=20), step=0.25, trials=2, seed=1, out=out)
    lines = out.read_text().splitlines()
    assert len(lines) == 5  # every mix once
    mixes = [tuple(json.loads(line)["params"]["mix"]) for line in lines]
    assert len(set(mixes)) == 5
    np.testing.assert_array_equal(again.mixes, full.mixes)
    for a, b in zip(again.moments, full.moments, strict=True):
        np.testing.assert_array_equal(a.method, b.method)  # the same seeds: the same runs


def test_the_same_seed_gives_the_same_landscape():
    a = run_landscape("toy-matrix", ToyConfig(rounds=10), step=0.5, trials=2, seed=4)
    b = run_landscape("toy-matrix", ToyConfig(rounds=10), step=0.5, trials=2, seed=4)
    for x, y in zip(a.moments, b.moments, strict=True):
        np.testing.assert_array_equal(x.cell, y.cell)


def test_the_learners_prediction_in_a_flat_world_is_the_matrix_games():
    from lctgames.events import cell_stats
    from lctgames.games import MatrixGame
    from lctgames.learning.learners import QLearner
    from lctgames.learning.matching import EmpiricalEIRewards
    from lctgames.learning.restpoints import predict

    land = run_landscape("toy-matrix", ToyConfig(rounds=60), step=0.125, trials=6, seed=2)
    sel = parse_selector("ei", "toy-matrix", methods=("hawk", "dove"), rho=0.1, beta=0.1)
    an = land.analyse(weight=0.0, bootstrap=0, learner=sel, seed=3)
    assert an.predicted is not None and an.predicted.mix is not None
    # the same learners on the matrix game, rewards resampled from a large RND log's cells
    log = _toy_simulate(ToyConfig(rounds=200), "rnd", trials=6, seed=2).event_log()
    cells = cell_stats(log, 0.0, methods=("hawk", "dove"))
    game = MatrixGame.symmetric(-np.array(cells.ei_mean), methods=("hawk", "dove"))
    rewards = EmpiricalEIRewards.from_cell_stats(cells)
    ref = predict(game, QLearner(rho=0.1, beta=0.1), rewards=rewards, seed=3)
    # near its landing point this learner's response moves about 7 x the payoff gap's
    # error, so the fit's error of a few thousandths shows as a few hundredths here
    assert an.predicted.mix[0] == pytest.approx(ref.mix[0], abs=0.04)


def test_a_multi_state_learner_gets_no_prediction_and_says_why():
    land = run_landscape("toy-matrix", ToyConfig(rounds=10), step=0.5, trials=2, seed=0)
    from lctgames.sim.selectors import EISelector

    an = land.analyse(weight=0.0, bootstrap=0, learner=EISelector("msl1", 0.0))
    assert an.predicted is None and "multi-state" in an.prediction_note


def test_a_world_without_conflict_choices_is_refused():
    with pytest.raises(LctInputError, match="step"):
        run_landscape("toy-matrix", ToyConfig(), step=0.3, trials=1)


def test_cli_json_table_and_plot(tmp_path, capsys):
    plot = tmp_path / "paths.png"
    args = ["landscape", "paths", "--agents", "4", "--runs", "8", "--step", "0.5",
            "--trials", "2", "--bootstrap", "10", "--learner", "ei", "--compare"]  # fmt: skip
    assert main([*args, "--json", "--plot", str(plot)]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("points", "fit", "equilibria", "self_consistent", "predicted", "learned",
                "tv_learned_predicted"):  # fmt: skip
        assert key in d
    assert len(d["points"]) == 3 and d["methods"] == ["path1", "path2"]
    assert plot.stat().st_size > 10_000
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "population game f(x)" in text and "predicted landing of ei" in text


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--step", "0.3"], "--step must divide 1"),
        (["--compare"], "give --learner"),
        (["--learner", "rnd"], "must be an EI learner"),
    ],
)
def test_cli_mistakes_are_one_line(extra, message, capsys):
    args = ["landscape", "paths", "--agents", "4", "--runs", "4", "--trials", "1", *extra]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


def test_three_method_plot_keeps_corner_labels_off_markers_and_titles():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lctgames.figures.landscape import _CORNERS, landscape_figure

    cfg = ToyConfig(methods=("a", "b", "c"), kind="crowd", n_agents=12, rounds=20)
    an = run_landscape("toy-crowd", cfg, step=0.5, trials=2, seed=5).analyse(
        weight=0.0, bootstrap=10, seed=2
    )
    fig = landscape_figure(an)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes[:2]:
        labels = {t.get_text(): t for t in ax.texts if t.get_text() in cfg.methods}
        assert len(labels) == 3
        title = ax.title.get_window_extent(r)
        for name, corner in zip(cfg.methods, _CORNERS, strict=True):
            box = labels[name].get_window_extent(r)
            assert not box.overlaps(title), name
            x, y = ax.transData.transform(corner)  # the vertex: markers sit there
            gap = max(box.x0 - x, x - box.x1, box.y0 - y, y - box.y1)  # < 0: inside
            assert gap >= 4 * fig.dpi / 72, (name, gap)  # a marker's radius, points
    plt.close(fig)
