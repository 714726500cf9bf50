"""The three-robot AIBO setting (thesis §4.3): preset, early end, Q tables in and out."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.experiments.foraging import aibo_experiment, aibo_preliminary_q
from lctgames.sim.foraging import ForagingConfig, simulate
from lctgames.sim.selectors import EISelector


@pytest.fixture(scope="module")
def aibo_runs():
    cfg = ForagingConfig.aibo()
    q0 = np.array([[-0.3, -0.6], [-0.5, -0.2], [-0.4, -0.4]])
    return {
        "cfg": cfg,
        "q0": q0,
        "ei": simulate(cfg, "ei", trials=6, seed=4, q_init=q0),
        "repel": simulate(cfg, "repel", trials=6, seed=4),
        "noise": simulate(cfg, "noise", trials=6, seed=4),
    }


def test_preset_is_the_thesis_setting():
    cfg = ForagingConfig.aibo()
    assert cfg.n_agents == 3 and cfg.arena == (2.0, 2.0) and cfg.n_pucks == 4
    assert cfg.minutes == 10.0 and cfg.stop_when_done
    assert cfg.goal_xy == (0.0, 0.0)
    assert cfg.methods == ("noise", "repel")
    assert ForagingConfig.aibo(n_agents=2).n_agents == 2


def test_unreachable_goal_is_an_error():
    with pytest.raises(LctInputError, match="cannot be reached"):
        ForagingConfig.aibo(goal_radius=0.2)  # a corner is 0.21 m from any robot centre
    with pytest.raises(LctInputError, match="goal"):
        ForagingConfig.aibo(goal=(3.0, 0.0))


def test_delivered_pucks_are_removed_and_the_trial_ends_then(aibo_runs):
    for name in ("ei", "repel", "noise"):
        res = aibo_runs[name]
        assert np.all(res.delivered + res.in_play == 4)
        done = res.delivered == 4
        assert np.array_equal(done, ~np.isnan(res.finish_time))
        assert done.sum() >= 3, name  # most trials deliver all four within 10 minutes
        h = res.trial_time
        assert np.allclose(h[done], res.finish_time[done])
        assert np.all(h[~done] == res.config.horizon)
        c = res.columns
        # every conflict lies within its trial; the log's horizon is the trial's end
        assert np.all(c["resolved"] <= h[c["trial"]] + 1e-9)
        assert np.allclose(c["horizon"], h[c["trial"]])
        # the pucks-over-time curve stays at 4 after the end
        for t in np.nonzero(done)[0]:
            after = res.times >= res.finish_time[t]
            assert np.all(res.delivered_curve[t, after] == 4)
        res.event_log()  # validates


def test_goal_is_the_corner():
    cfg = ForagingConfig.aibo(minutes=3.0)
    res = simulate(cfg, "repel", trials=2, seed=2, trace_every=1)
    curve = np.diff(res.delivered_curve, axis=1, prepend=0)
    assert res.delivered.sum() > 0
    # drops happen only within goal_radius of (0, 0): check at every 10-s sample where the
    # count rose, some robot is inside the corner disc right then
    pos = res.trace
    for t in range(2):
        for j in np.nonzero(curve[t] > 0)[0]:
            tick = int(round(res.times[j] / cfg.dt)) - 1
            window = pos[t, max(0, tick - 50) : tick + 1]
            assert np.min(np.linalg.norm(window, axis=-1)) <= cfg.goal_radius + 1e-9


def _reference_q(res, q0, spec: EISelector):
    """Replay thesis Algorithm 1 over each robot's logged conflicts (slow reference)."""
    c = res.columns
    T, N, _ = res.q.shape
    Q = np.broadcast_to(q0, (T, N, q0.shape[-1])).copy()
    for t in range(T):
        for i in range(N):
            sel = np.nonzero((c["trial"] == t) & (c["robot"] == i))[0]
            for a, b in zip(sel[:-1], sel[1:], strict=True):
                ta = c["resolved"][a] - c["start"][a]
                tp = c["start"][b] - c["resolved"][a]
                ei = (ta + spec.weight * c["cost"][a]) / max(ta + tp, 1e-12)
                m = c["method_index"][a]
                Q[t, i, m] += spec.rho * (-ei - spec.gamma * Q[t, i, m])
    return Q


def test_final_q_is_the_ei_update_from_the_initial_q(aibo_runs):
    res = aibo_runs["ei"]
    assert res.q.shape == (6, 3, 2)
    ref = _reference_q(res, aibo_runs["q0"], EISelector())
    assert np.allclose(res.q, ref, atol=1e-9)
    assert not np.allclose(res.q, aibo_runs["q0"])  # it did learn


def test_q_init_without_conflicts_is_returned_unchanged():
    cfg = ForagingConfig.aibo(n_agents=1, minutes=0.5)
    q0 = np.array([[-0.25, -0.75]])
    res = simulate(cfg, "ei", trials=2, seed=0, q_init=q0)
    assert len(res.columns["trial"]) == 0
    assert np.array_equal(res.q, np.broadcast_to(q0, (2, 1, 2)))
    res3 = simulate(cfg, "ei", trials=2, seed=0, q_init=q0[None])  # (1, N, M) broadcasts
    assert np.array_equal(res3.q, res.q)


@pytest.mark.parametrize(
    "sel, q, match",
    [
        ("ei", np.zeros((3, 3)), "shape"),
        ("ei", np.full((3, 2), np.nan), "finite"),
        ("repel", np.zeros((3, 2)), "Q tables"),
    ],
)
def test_bad_q_init(sel, q, match):
    with pytest.raises(LctInputError, match=match):
        simulate(ForagingConfig.aibo(minutes=0.1), sel, trials=1, seed=0, q_init=q)


def test_preliminary_q_is_deterministic_and_learned():
    a = aibo_preliminary_q(minutes=3.0, seed=8)
    b = aibo_preliminary_q(minutes=3.0, seed=8)
    assert a.shape == (3, 2) and np.array_equal(a, b)
    assert np.all(a <= 0.0) and np.all(a >= -1.0)  # -EI values (EI in [0, 1] without cost)


def test_same_seed_same_result(aibo_runs):
    cfg, q0 = aibo_runs["cfg"], aibo_runs["q0"]
    again = simulate(cfg, "ei", trials=6, seed=4, q_init=q0)
    a = aibo_runs["ei"]
    for k in a.columns:
        assert np.array_equal(a.columns[k], again.columns[k]), k
    assert np.array_equal(a.q, again.q)
    assert np.array_equal(a.finish_time, again.finish_time, equal_nan=True)


def test_cli_preset_q_out_q_init_and_pretrain(tmp_path, capsys):
    q = tmp_path / "q.json"
    assert main(["forage", "--preset", "aibo", "--trials", "1", "--q-out", str(q)]) == 0
    doc = json.loads(q.read_text())
    assert doc["methods"] == ["noise", "repel"] and np.array(doc["q"]).shape == (1, 3, 2)
    capsys.readouterr()
    assert main(["forage", "--preset", "aibo", "--trials", "3", "--q-init", str(q), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["agents"] == 3 and data["preset"] == "aibo" and data["trials"] == 3
    assert all(0 < m <= 10 for m in data["trial_minutes"])
    assert main(["forage", "--preset", "aibo", "--trials", "2", "--pretrain", "2"]) == 0
    assert "pucks/min" in capsys.readouterr().out
    # explicit options override the preset
    assert main(["forage", "--preset", "aibo", "--agents", "2", "--trials", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["agents"] == 2


@pytest.mark.parametrize(
    "argv",
    [
        ["--selector", "repel", "--q-out", "x.json"],
        ["--q-init", "missing.json"],
        ["--pretrain", "1", "--selector", "rnd"],
        ["--preset", "nao"],
    ],
)
def test_cli_aibo_errors_exit_2(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) if argv[:2] == ["--preset", "nao"] else _nothing():
        assert main(["forage", "--preset", "aibo", "--trials", "1"] + argv) == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err
    assert not (tmp_path / "x.json").exists()


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_aibo_experiment_shapes_and_bookkeeping():
    r = aibo_experiment(trials=3, prelim_minutes=2.0, seed=5)
    assert r["q_init"].shape == (3, 2) and r["methods"] == ("noise", "repel")
    for s in ("ei", "noise", "repel"):
        d = {k: np.asarray(r[s][k]) for k in ("delivered", "trial_minutes", "conflicts")}
        assert d["delivered"].shape == d["trial_minutes"].shape == d["conflicts"].shape == (3,)
        assert np.all((d["trial_minutes"] > 0) & (d["trial_minutes"] <= 10.0 + 1e-9))
        assert np.allclose(r[s]["pucks_per_minute"], d["delivered"] / d["trial_minutes"])
        assert r[s]["selector"] == s and r[s]["trials"] == 3
    assert r["ei"]["q"].shape == (3, 3, 2) and r["noise"]["q"] is None
    with pytest.raises(LctInputError, match="repel"):
        aibo_experiment(ForagingConfig.aibo(methods=("noise", "aggression")), trials=1)
