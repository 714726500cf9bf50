"""Path choice (thesis §6.3): travel-time model, congestion equilibria, learning, logs."""

import itertools
import json
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.events import read_events
from lctgames.events.ei import cell_stats, event_ei
from lctgames.games.lct import lct_games
from lctgames.learning.learners import ei_q_update, epsilon_greedy, init_q
from lctgames.sim.paths import (
    PathConfig,
    congestion_equilibria,
    simulate_paths,
    split_text,
    travel_times,
)
from lctgames.sim.selectors import parse_selector


def test_travel_time_model():
    cfg = PathConfig(n_agents=4, lengths=(10, 11), crowding=0.4, exponent=1.0)
    T, counts = travel_times(cfg, np.array([[0, 0, 0, 1], [1, 1, 1, 1], [0, 1, 0, 1]]))
    np.testing.assert_allclose(T[0], [10.8, 10.8, 10.8, 11.0])
    np.testing.assert_allclose(T[1], [12.2] * 4)
    np.testing.assert_allclose(T[2], [10.4, 11.4, 10.4, 11.4])
    np.testing.assert_array_equal(counts, [[3, 1], [0, 4], [2, 2]])
    sq = PathConfig(n_agents=4, crowding=0.5, exponent=2.0)
    np.testing.assert_allclose(travel_times(sq, np.array([0, 0, 0, 1]))[0], [12, 12, 12, 11])
    # speed factors divide; never faster than free flow
    speed = np.array([0.5, 1.0, 0.8, 1.0])
    Ts, _ = travel_times(cfg, np.array([0, 0, 0, 1]), speed)
    np.testing.assert_allclose(Ts, T[0] / speed)
    r = simulate_paths(PathConfig(jitter=0.1), trials=50, seed=1)
    base, _ = travel_times(r.config, r.choices)
    ratio = r.times / base
    assert np.all(ratio >= 1.0) and np.all(ratio < 1 / 0.9)
    # delay rises with the number of agents on the path
    for n in range(1, 4):
        assert cfg.delay(n + 1) > cfg.delay(n)


def _ne_python(cfg):
    K, P = cfg.n_agents, cfg.n_paths
    L = cfg.lengths
    out = []
    for prof in itertools.product(range(P), repeat=K):
        n = [prof.count(p) for p in range(P)]
        ok = True
        for i in range(K):
            mine = L[prof[i]] + float(cfg.delay(n[prof[i]]))
            for q in range(P):
                if q != prof[i] and L[q] + float(cfg.delay(n[q] + 1)) < mine - 1e-12:
                    ok = False
        if ok:
            out.append(prof)
    return out


@pytest.mark.parametrize(
    "kw",
    [
        dict(),
        dict(crowding=0.2),
        dict(crowding=1.5),
        dict(n_agents=5, lengths=(10, 10.5, 12), crowding=0.7),
        dict(n_agents=6, lengths=(5, 6), crowding=0.3, exponent=2),
    ],
)
def test_congestion_equilibria_enumeration(kw):
    cfg = PathConfig(**kw)
    eq = congestion_equilibria(cfg)
    assert eq.n_profiles == cfg.n_paths**cfg.n_agents
    assert sorted(map(tuple, eq.profiles.tolist())) == sorted(_ne_python(cfg))
    assert len(eq.profiles) >= 1  # Rosenthal: a pure equilibrium exists


def test_known_equilibrium_split():
    # c in (1/3, 1): exactly the 3-on-path-1 profiles (4 of them)
    eq = congestion_equilibria(PathConfig(crowding=0.4))
    assert eq.splits == ((3, 1),) and len(eq.profiles) == 4
    # c < 1/3: all four on path 1
    assert congestion_equilibria(PathConfig(crowding=0.3)).splits == ((4, 0),)
    # c > 1: two on each path
    assert congestion_equilibria(PathConfig(crowding=1.5)).splits == ((2, 2),)


def test_learning_matches_algorithm_1_by_hand():
    """One repetition replayed with the shared rule and the same random numbers."""
    cfg = PathConfig(runs=8)
    sel = parse_selector("ei", "paths", beta=0.3)
    res = simulate_paths(cfg, sel, trials=1, seed=42)
    rng = np.random.default_rng(42)
    Q = init_q(4, 2, rng)
    R, Lmin = cfg.period, min(cfg.lengths)
    for j in range(cfg.runs):
        c = epsilon_greedy(Q, sel.beta, rng)
        speed = 1 - cfg.jitter * rng.random((1, 4))
        T = (np.array(cfg.lengths)[c] + cfg.delay(np.bincount(c, minlength=2)[c])) / speed[0]
        np.testing.assert_array_equal(res.choices[0, j], c)
        np.testing.assert_allclose(res.times[0, j], T)
        np.testing.assert_allclose(res.ei[0, j], (T - Lmin) / R)
        ei_q_update(Q, np.arange(4), c, -(T - Lmin) / R, sel.rho, sel.gamma)
        rng.integers(0, 3, size=(1, 4))  # the opponent draw
    # the last run's cycle is closed at the horizon: every run is learned from
    np.testing.assert_allclose(res.q[0], Q, rtol=1e-12)


def test_figure_6_7_shape():
    """Three agents mostly on path 1, the fourth alternating (many repetitions)."""
    res = simulate_paths(PathConfig(), trials=400, seed=7)
    ranked = np.sort(res.path_counts()[..., 0], axis=1)[:, ::-1].mean(axis=0)
    assert ranked[2] > 14 and 6 < ranked[3] < 14
    # the modal split of the late runs is the equilibrium split (3, 1)
    late = res.splits()[:, 10:, 0].ravel()
    assert np.argmax(np.bincount(late, minlength=5)) == 3


def test_same_seed_and_events():
    cfg = PathConfig(runs=5)
    a, b = simulate_paths(cfg, trials=3, seed=9), simulate_paths(cfg, trials=3, seed=9)
    np.testing.assert_array_equal(a.choices, b.choices)
    np.testing.assert_array_equal(a.times, b.times)
    c = simulate_paths(cfg, trials=3, seed=10)
    assert not np.array_equal(a.times, c.times)
    log = a.event_log()
    assert len(log) == 3 * 5 * 4
    assert set(log.methods) == {"path1", "path2"}

    # EI of the log = EI the learners saw
    ei = event_ei(log, weight=1.0)
    order = np.lexsort((log.start, log.robot.astype(int), log.trial.astype(int)))
    want = np.transpose(a.ei, (0, 2, 1)).ravel()
    np.testing.assert_allclose(ei[order], want)

    log20 = simulate_paths(cfg, trials=20, seed=1).event_log()
    assert lct_games(cell_stats(log20)).neg_ei.shape == (2, 2)
    s = a.summary()
    assert s["agents"] == 4 and s["trials"] == 3 and s["simulator"] == "paths"
    assert s["selector"] == "ei" and s["methods"] == ["path1", "path2"]


def test_bad_config():
    with pytest.raises(LctInputError, match="n_agents"):
        PathConfig(n_agents=1)
    with pytest.raises(LctInputError, match="lengths"):
        PathConfig(lengths=(10,))
    with pytest.raises(LctInputError, match="period"):
        PathConfig(period=1.0)
    with pytest.raises(LctInputError, match="selectors of paths"):
        simulate_paths(PathConfig(), "best")
    with pytest.raises(LctInputError, match="not among"):
        simulate_paths(PathConfig(), "fixed:3")
    with pytest.raises(LctInputError, match="selectors of paths"):
        simulate_paths(PathConfig(), "msl1")
    assert np.all(simulate_paths(PathConfig(), "fixed:2", trials=2, seed=0).choices == 1)
    assert np.all(simulate_paths(PathConfig(), "path1", trials=2, seed=0).choices == 0)


def test_cli_paths(tmp_path, capsys):
    out = tmp_path / "p.jsonl"
    assert main(["paths", "--trials", "5", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["equilibrium_splits"] == [[3, 1]]
    assert len(read_events(out)) == 5 * 21 * 4
    assert main(["equilibria", str(out)]) == 0
    with pytest.raises(SystemExit) as exc:  # refused at the option (the shared --agents type)
        main(["paths", "--agents", "1"])
    assert exc.value.code == 2
    assert main(["paths", "--selector", "fixed:3"]) == 2
    assert "path1, path2" in capsys.readouterr().err


def test_ranked_path_counts():
    r = simulate_paths(PathConfig(runs=7), trials=4, seed=2)
    rc = r.ranked_path_counts()
    assert rc.shape == (4, 4) and np.all(np.diff(rc, axis=1) <= 0)
    np.testing.assert_array_equal(np.sort(rc, axis=1), np.sort(r.path_counts()[..., 0], axis=1))


@given(st.lists(st.integers(0, 12), min_size=2, max_size=6))
def test_split_text_reads_back_as_the_split(split):
    parts = split_text(split).split(", ")
    assert len(parts) == len(split)
    for p, (part, n) in enumerate(zip(parts, split, strict=True)):
        m = re.fullmatch(r"(\d+|none|no)( agents?)? on path (\d+)", part)
        assert m is not None, part
        assert int(m.group(3)) == p + 1
        assert (0 if m.group(1) in ("none", "no") else int(m.group(1))) == n
        assert (m.group(2) is not None) == (p == 0)  # "agents" once, on the first path
        if p == 0:
            assert m.group(2) == (" agent" if n == 1 else " agents")


def test_cli_paths_prints_splits_in_words(capsys):
    assert main(["paths", "--trials", "2", "--seed", "1"]) == 0
    text = capsys.readouterr().out
    assert (
        "pure Nash equilibria: 4 of the 16 profiles, with 3 agents on path 1, 1 on path 2" in text
    )
    assert "least total travel time: 3 agents on path 1, 1 on path 2" in text
    common = text.split("most common splits in the second half of the runs:\n")[1].splitlines()
    shares = [float(line.split("%")[0]) for line in common]
    assert shares == sorted(shares, reverse=True) and 98 <= sum(shares) <= 102
    assert all(" on path 2" in line for line in common)
    assert "((" not in text and "(3,1)" not in text
