"""Conflict distance as part of the method (thesis §6.1): ``repel@8`` and the product M x R."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.events import read_events
from lctgames.experiments.foraging import group_sweep
from lctgames.sim.foraging import ForagingConfig, simulate
from lctgames.sim.foraging.methods import parse_method, parse_methods

PRODUCT = "repel@2,repel@8,aggression@2,aggression@8"


def _cfg(methods=PRODUCT, **kw):
    base = dict(n_agents=10, methods=methods, minutes=1.5, arena=(7.0, 7.0))
    base.update(kw)
    return ForagingConfig(**base)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for sel in ("repel@2", "repel@8", "rnd", "ei"):
        out[sel] = simulate(_cfg(), sel, trials=2, seed=11, trace_every=1)
    return out


def test_parse_radius_suffix():
    s = parse_method("Repel:5@8")
    assert (s.label, s.kind, s.param, s.radius) == ("repel:5@8", "repel", 5.0, 8.0)
    s = parse_method("aggression@2")
    assert (s.kind, s.param, s.radius) == ("aggression", 0.5, 2.0)
    assert parse_method("noise").radius is None
    assert parse_method("noise").conflict_distance(2.0) == 2.0
    assert parse_method("noise@4").conflict_distance(2.0) == 4.0
    # same family and parameter at different radii are different methods
    assert [m.label for m in parse_methods(PRODUCT)] == PRODUCT.split(",")
    assert len(parse_methods("repel,repel@2")) == 2


@pytest.mark.parametrize(
    "bad", ["repel@x", "repel@-1", "repel@200", "warp@2", "repel@2@3", "repel:0@2"]
)
def test_parse_radius_errors(bad):
    with pytest.raises(LctInputError):
        parse_method(bad)


def test_same_combination_twice_is_an_error():
    with pytest.raises(LctInputError, match="twice"):
        parse_methods("repel@8,repel:3@8")


def _trace_distance(res):
    """Edge distance (radii) to the opponent at each conflict's start, from the trace."""
    cfg, c = res.config, res.columns
    k = np.rint(c["start"] / cfg.dt).astype(int)
    ok = k >= 1
    pos = res.trace[c["trial"][ok], k[ok] - 1]
    me = pos[np.arange(ok.sum()), c["robot"][ok]]
    opp = pos[np.arange(ok.sum()), c["opponent"][ok]]
    r = cfg.robot_radius
    return ok, (np.linalg.norm(me - opp, axis=1) - 2 * r) / r


def test_fixed_repel8_declares_conflicts_farther_than_repel2(runs):
    near, far = runs["repel@2"], runs["repel@8"]
    for res, radius in ((near, 2.0), (far, 8.0)):
        ok, dist = _trace_distance(res)
        assert ok.sum() > 50
        # the recorded distance is the one measured from the positions
        assert np.allclose(dist, res.columns["distance"][ok], atol=1e-9)
        assert np.all(dist < radius + 1e-9)
    d2 = near.columns["distance"]
    d8 = far.columns["distance"]
    assert np.median(d8) > d2.max()  # most repel@8 conflicts start beyond 2 radii
    assert np.mean(d8 > 2.0) > 0.5


def test_robot_declares_at_the_distance_of_the_combination_it_holds(runs):
    """Rule: the k-th conflict is declared within the distance of the (k-1)-th choice."""
    for sel in ("rnd", "ei"):
        c = runs[sel].columns
        radius = np.array([parse_method(m).radius for m in c["method"]])
        same = (c["trial"][1:] == c["trial"][:-1]) & (c["robot"][1:] == c["robot"][:-1])
        held = radius[:-1][same]
        dist = c["distance"][1:][same]
        assert len(dist) > 100
        assert np.all(dist < held + 1e-9), sel
        # after an @8 choice, some conflicts really are declared beyond 2 radii
        assert np.any(dist[held == 8.0] > 2.0), sel


def test_rnd_and_ei_use_every_combination_and_logs_validate(runs):
    for sel in ("rnd", "ei"):
        res = runs[sel]
        log = res.event_log()  # validated on construction
        assert set(log.methods) == set(PRODUCT.split(","))
        counts = {m: int(np.sum(res.columns["method"] == m)) for m in PRODUCT.split(",")}
        assert min(counts.values()) >= 5, (sel, counts)
    assert runs["ei"].q.shape == (2, 10, 4)
    assert runs["rnd"].q is None


def test_equal_radii_change_nothing_but_the_labels():
    """All methods at the world's distance: the same run as the plain method set."""
    a = simulate(_cfg("repel,aggression"), "rnd", trials=2, seed=5)
    b = simulate(_cfg("repel@2,aggression@2"), "rnd", trials=2, seed=5)
    assert np.array_equal(a.delivered, b.delivered)
    for k in a.columns:
        if k not in ("method", "opponent_method"):
            assert np.array_equal(a.columns[k], b.columns[k]), k
    assert np.array_equal(
        np.char.add(a.columns["method"].astype(str), "@2"), b.columns["method"].astype(str)
    )


def test_same_seed_same_result_over_the_product():
    a = simulate(_cfg(), "ei", trials=2, seed=3)
    b = simulate(_cfg(), "ei", trials=2, seed=3)
    for k in a.columns:
        assert np.array_equal(a.columns[k], b.columns[k]), k
    assert np.array_equal(a.q, b.q)


def test_build_gives_the_product_game(tmp_path, capsys):
    ev = tmp_path / "ev.csv"
    game = tmp_path / "game.json"
    rc = main(
        ["forage", "--agents", "10", "--arena", "7,7", "--minutes", "1", "--trials", "2"]
        + ["--methods", PRODUCT, "--selector", "rnd", "--out", str(ev), "--json"]
    )
    assert rc == 0
    capsys.readouterr()
    assert set(read_events(ev).methods) == set(PRODUCT.split(","))
    assert main(["build", str(ev), "--out", str(game)]) == 0
    data = json.loads(game.read_text())
    assert sorted(data["methods"]) == sorted(PRODUCT.split(","))
    assert np.array(data["A"]).shape == (4, 4)


def test_forage_help_documents_the_syntax(capsys):
    with pytest.raises(SystemExit):
        main(["forage", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "repel@2,repel@8" in text and "@RADII" in text


def test_group_sweep_does_not_depend_on_workers():
    cfg = _cfg(minutes=0.5)
    calls = []
    a = group_sweep(cfg, ["rnd", "repel@8"], [3, 6], trials=2, seed=1, workers=1)
    b = group_sweep(
        cfg, ["rnd", "repel@8"], [3, 6], trials=2, seed=1, workers=2, progress=_record(calls)
    )
    assert calls == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]  # progress(done, total) in cells
    assert set(a) == {(3, "rnd"), (6, "rnd"), (3, "repel@8"), (6, "repel@8")}
    for k in a:
        for field in ("delivered", "conflicts", "trial_minutes", "method_share"):
            assert a[k][field] == b[k][field], (k, field)
    assert a[(6, "repel@8")]["method_share"]["repel@8"] == 1.0
    with pytest.raises(LctInputError):
        group_sweep(cfg, ["bogus@"], [3], trials=1)


def _record(calls):
    def progress(done, total):
        calls.append((done, total))

    return progress
