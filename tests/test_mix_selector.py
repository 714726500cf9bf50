"""The fixed-mix selector: every conflict an independent draw from the given shares."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chisquare

from lctgames.errors import LctInputError
from lctgames.sim.contract import ChoiceSpace, get_simulator
from lctgames.sim.selectors import MixSelector, RandomSelector, parse_selector

#: A world per simulator with enough conflicts for a multinomial test (well under a second
#: of simulation each), and the shares to draw.
WORLDS = {
    "forage": (dict(n_agents=12, minutes=2.0, arena=(6.0, 6.0)), {}, (0.6, 0.3, 0.1)),
    "maze": (dict(maze="two", n_agents=10, steps=300), dict(record_events=True), None),
    "paths": (dict(n_agents=6, runs=40), {}, (0.7, 0.3)),
    "patrol": (dict(map="B", n_agents=4, episodes=2), dict(record_events=True), None),
}


def _shares(m: int) -> tuple[float, ...]:
    w = np.arange(m, 0, -1, dtype=float)
    return tuple(w / w.sum())


def _draws(shares, n, seed=0):
    space = ChoiceSpace(tuple(f"m{i}" for i in range(len(shares))))
    state = MixSelector(tuple(shares)).make_state(space, n, np.random.default_rng(seed))
    return state.conflict(np.arange(n), np.zeros(n, dtype=int), 0.0, np.random.default_rng(seed))


@pytest.mark.parametrize("shares", [(0.5, 0.5), (0.6, 0.3, 0.1), (0.2, 0.0, 0.3, 0.5)])
def test_draws_are_multinomial_with_the_shares(shares):
    n = 200_000
    counts = np.bincount(_draws(shares, n), minlength=len(shares))
    p = np.asarray(shares)
    assert np.all(counts[p == 0] == 0)  # a method of share 0 is never drawn
    keep = p > 0
    assert chisquare(counts[keep], n * p[keep]).pvalue > 1e-4


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_realised_shares_in_every_simulator_pass_a_multinomial_test(name):
    cfg_kw, sim_kw, shares = WORLDS[name]
    info = get_simulator(name)
    cfg = info.config(**cfg_kw)
    labels = info.choice_space(cfg).labels
    shares = shares or _shares(len(labels))
    text = "mix:" + ",".join(f"{v:g}" for v in shares)
    sel = parse_selector(text, name, methods=labels)
    res = info.simulate(cfg, sel, trials=3, seed=4, **sim_kw)
    log = res.event_log()
    counts = np.array([np.count_nonzero(log.method == m) for m in labels])
    assert counts.sum() >= 100, "the world must make enough conflicts to test"
    expected = counts.sum() * np.asarray(shares)
    assert chisquare(counts, expected).pvalue > 1e-4
    realised = res.summary()["method_share"]
    assert list(realised.values()) == pytest.approx((counts / counts.sum()).tolist())


def test_equal_shares_draw_like_rnd():
    n = 100_000
    counts = np.bincount(_draws((1, 1, 1), n), minlength=3)
    assert chisquare(counts).pvalue > 1e-4
    assert MixSelector((1, 1, 1)).shares == pytest.approx((1 / 3,) * 3)
    assert RandomSelector().label == "rnd"


def test_same_seed_same_draws_and_shares_are_normalised():
    assert np.array_equal(_draws((1, 2, 3), 1000, seed=7), _draws((1, 2, 3), 1000, seed=7))
    sel = parse_selector("mix:1,1,2", "forage", methods=("noise", "aggression", "repel"))
    assert sel.shares == (0.25, 0.25, 0.5) and sel.label == "mix:0.25,0.25,0.5"


@pytest.mark.parametrize(
    "text, message",
    [
        ("mix:1,-1,2", "finite shares >= 0 with a positive sum"),
        ("mix:0,0,0", "finite shares >= 0 with a positive sum"),
        ("mix:1,2", "needs 3 shares"),
        ("mix:a,b,c", "comma-separated numbers"),
        ("mix:nan,1,1", "finite number"),
        ("mix:1e300,1,1", "at most 1e\\+100"),
        ("mix:", "expected 'mix:P1,P2,...'"),
    ],
)
def test_bad_shares_get_one_clear_line(text, message):
    with pytest.raises(LctInputError, match=message) as exc:
        parse_selector(text, "forage", methods=("noise", "aggression", "repel"))
    assert "\n" not in str(exc.value)


def test_a_mix_of_the_wrong_length_is_refused_when_the_run_starts():
    info = get_simulator("paths")
    cfg = info.config(n_agents=4, runs=3)
    with pytest.raises(LctInputError, match="3 shares but the run has 2 methods"):
        info.simulate(cfg, MixSelector((1, 1, 1)), trials=1, seed=0)


def test_the_cli_refuses_a_bad_mix_in_one_line(capsys):
    from lctgames.cli import main

    assert main(["forage", "--selector", "mix:1,2", "--minutes", "0.1", "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "needs 3 shares" in err
