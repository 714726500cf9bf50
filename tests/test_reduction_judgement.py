"""How ``lctgames tree`` judges the reduction: equilibrium shifts against a tolerance or the
data's uncertainty, the largest tree that fits, and the log's game against its cycle model."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.equilibria.nash import nash_equilibria
from lctgames.events import EventLog, cell_stats
from lctgames.events.synth import synthesize
from lctgames.extensive import CycleModel, build_tree, reduction_check
from lctgames.extensive.lct_tree import full_tree_nodes, largest_horizon
from lctgames.extensive.measured import equilibrium_uncertainty, reconciliation_gap
from lctgames.extensive.reduction import equilibrium_shift
from lctgames.games import MatrixGame
from lctgames.games.examples import coordination, hawk_dove

#: A stationary 2x2 model whose mixed equilibrium the truncation moves a little: by
#: 0.0083 (TV) at T = 31, 0.021 at T = 30 (same supports both times).
SHIFTY = {
    "methods": ["a", "b"],
    "active": [[1.0, 0.5], [1.5, 1.0]],
    "passive": [[3.0, 4.0], [3.0, 2.0]],
    "cost": [[2.5, 0.0], [0.0, 0.5]],
}


def shifty():
    return CycleModel.symmetric(**SHIFTY)


# ----------------------------------------------------------------------- equilibrium_shift


def test_equilibrium_shift_pairs_within_supports():
    hd = nash_equilibria(hawk_dove(2, 3))  # mixed at 2/3 hawk and two pure ones
    moved = nash_equilibria(hawk_dove(2, 3.2))  # mixed at 2/3.2 = 0.625
    same, shift = equilibrium_shift(hd, moved)
    assert same
    assert shift == pytest.approx(2 / 3 - 2 / 3.2, rel=1e-9)  # the mixed one moved
    assert equilibrium_shift(hd, hd) == (True, 0.0)


def test_equilibrium_shift_sees_another_structure():
    hd = nash_equilibria(hawk_dove(2, 3))
    coord = nash_equilibria(coordination(2, [2.0, 1.0]))  # pure symmetric ones instead
    same, shift = equilibrium_shift(hd, coord)
    assert not same and shift > 0.3


# -------------------------------------------------------------- judging the reduction


def test_a_small_shift_within_the_tolerance_is_no_change():
    m = shifty()
    rep = reduction_check(m, 31.0, tree=build_tree(m, 31.0))
    # the library's default judges by the matching tolerance (1e-6): a change
    assert not rep.structure_changed and rep.equilibria_changed
    assert 0.005 < rep.equilibria_shift < 0.01
    ok = rep.with_shift_tolerance(0.01, "a test tolerance")
    assert not ok.equilibria_changed
    assert "equilibria preserved: the same supports, moved by at most 0.0083" in ok.summary()
    assert "within 0.01 (TV), a test tolerance" in ok.summary()
    far = reduction_check(m, 30.0, shift_tolerance=0.01, shift_basis="a test tolerance")
    assert far.equilibria_changed and not far.structure_changed
    assert "EQUILIBRIA CHANGE: the same supports, but the equilibria move by 0.021" in (
        far.summary()
    )


def test_cli_judges_a_model_file_by_its_documented_tolerance(cli, tmp_path):
    path = tmp_path / "shifty.json"
    path.write_text(json.dumps({**SHIFTY, "horizon": 31}))
    code, text, err = cli("tree", path, "--json")
    assert code == 0, err
    red = json.loads(text)["reduction"]
    assert not red["equilibria_changed"] and red["shift_tolerance"] == 0.01
    assert 0.005 < red["equilibria_shift"] < 0.01
    code, text, err = cli("tree", path, "--tv-tol", "0.001")
    assert code == 0, err
    assert "EQUILIBRIA CHANGE: the same supports" in text and "--tv-tol" in text
    code, text, err = cli("tree", path, "--horizon", "30")
    assert "EQUILIBRIA CHANGE: the same supports" in text


def _two_robot_log(noise: float, seed: int) -> EventLog:
    """Two robots that always meet each other, each cell's intervals varying by ``noise``."""
    rng = np.random.default_rng(seed)
    rows = {k: [] for k in ("trial", "robot", "start", "resolved", "method", "cost")}
    rows.update(opponent=[], opponent_method=[], horizon=[])
    # SHIFTY's cells: a hawk-dove game with a mixed equilibrium
    act = {("a", "a"): 1.0, ("a", "b"): 0.5, ("b", "a"): 1.5, ("b", "b"): 1.0}
    cost = {("a", "a"): 2.5, ("a", "b"): 0.0, ("b", "a"): 0.0, ("b", "b"): 0.5}
    for trial in range(4):
        t = 0.0
        for _ in range(60):
            m = rng.choice(["a", "b"], size=2)
            dur = {r: act[(m[r], m[1 - r])] * (1 + noise * rng.uniform(-1, 1)) for r in (0, 1)}
            for r in (0, 1):
                rows["trial"].append(trial)
                rows["robot"].append(f"r{r}")
                rows["start"].append(t)
                rows["resolved"].append(t + dur[r])
                rows["method"].append(m[r])
                rows["cost"].append(cost[(m[r], m[1 - r])])
                rows["opponent"].append(f"r{1 - r}")
                rows["opponent_method"].append(m[1 - r])
            t += max(dur.values()) + 3.0
        rows["horizon"] += [t + 5.0] * 120
    h = {}
    for trial, value in zip(rows["trial"], rows["horizon"], strict=True):
        h.setdefault(trial, value)
    rows["horizon"] = [max(h.values())] * len(rows["trial"])
    return EventLog(**rows)


def _uncertainty(log, **kw):
    from lctgames.extensive.cycle_model import model_from_cells
    from lctgames.extensive.reduction import assumption1_game

    cells = cell_stats(log)
    eqs = nash_equilibria(assumption1_game(model_from_cells(cells), cells.horizon))
    return equilibrium_uncertainty(log, eqs, horizon=cells.horizon, **kw)


def test_equilibrium_uncertainty_grows_with_the_spread_of_the_events():
    small = _uncertainty(_two_robot_log(0.2, 1), resamples=60, seed=3)
    assert small == _uncertainty(_two_robot_log(0.2, 1), resamples=60, seed=3)  # the seed decides
    large = _uncertainty(_two_robot_log(0.9, 1), resamples=60, seed=3)
    assert 0 < small.shift < large.shift
    assert 0.0 <= large.other_structure <= 1.0 and large.resamples == 60


def test_equilibrium_uncertainty_leaves_out_resamples_with_other_supports(monkeypatch):
    """The tolerance is a quantile over the resamples with the same supports only: those
    with other supports would put it near 1 (the whole simplex), where it cannot fail."""
    import lctgames.extensive.measured as measured

    calls = iter(range(1000))

    def half_other(first, second):  # every other resample: other supports, distance 1
        b = next(calls)
        return (True, 0.01) if b % 2 else (False, 1.0)

    monkeypatch.setattr(measured, "equilibrium_shift", half_other)
    unc = _uncertainty(_two_robot_log(0.2, 1), resamples=40, seed=3)
    assert unc.shift == pytest.approx(0.01) and unc.other_structure == 0.5
    assert "20 of 40 resamples" in unc.basis() and "do not pin the supports down" in unc.basis()
    monkeypatch.setattr(measured, "equilibrium_shift", lambda a, b: (False, 1.0))
    assert math.isnan(_uncertainty(_two_robot_log(0.2, 1), resamples=5, seed=3).shift)


def test_equilibrium_uncertainty_of_identical_events_is_zero():
    # two robots meeting every 5 s in the four joint choices in turn, each cell's
    # conflicts all alike: every resample is the log itself
    n = 40
    pairs = [("x", "x"), ("x", "y"), ("y", "x"), ("y", "y")] * (n // 4)
    active = {("x", "x"): 1.0, ("x", "y"): 0.5, ("y", "x"): 1.5, ("y", "y"): 1.0}
    log = EventLog(
        trial=[0] * (2 * n),
        robot=["a", "b"] * n,
        start=np.repeat(np.arange(n) * 5.0, 2),
        resolved=[5.0 * i + active[p if r == 0 else p[::-1]] for i, p in enumerate(pairs)
                  for r in (0, 1)],
        method=[p[r] for p in pairs for r in (0, 1)],
        cost=[0.5] * (2 * n),
        opponent=["b", "a"] * n,
        opponent_method=[p[1 - r] for p in pairs for r in (0, 1)],
        horizon=[5.0 * n] * (2 * n),
    )  # fmt: skip
    u = _uncertainty(log, resamples=30, seed=0)
    assert u.shift == 0.0 and u.other_structure == 0.0


# ---------------------------------------------------------------------- largest_horizon


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(2, 3),
    cycles=st.lists(st.floats(0.5, 4.0), min_size=9, max_size=9),
    max_nodes=st.integers(50, 60_000),
)
def test_the_largest_horizon_fits_and_one_more_conflict_may_not(n, cycles, max_nodes):
    L = np.array(cycles[: n * n]).reshape(n, n)
    L = (L + L.T) / 2
    m = CycleModel.symmetric([f"m{i}" for i in range(n)], 0.25 * L, 0.75 * L, np.zeros((n, n)))
    k, T = largest_horizon(m, max_nodes)
    assert full_tree_nodes(n, k) <= max_nodes < full_tree_nodes(n, k + 1)
    if k:
        tree = build_tree(m, T, max_nodes=max_nodes)  # never raises
        assert tree.summary().n_conflicts[1] <= k
        assert T <= k * L.min() * (1 + 1e-9) and k * L.min() <= T * (1 + 1e-3)


def test_full_tree_nodes_counts_the_complete_tree():
    m = CycleModel.symmetric(["a", "b"], np.ones((2, 2)), np.ones((2, 2)), np.zeros((2, 2)))
    for k in (1, 2, 3):
        assert build_tree(m, 2.0 * k).n_nodes == full_tree_nodes(2, k)


# ------------------------------------------------------ the log's game and its cycle model


def test_reconciliation_gap_is_the_shared_cycle_and_nothing_else():
    log = synthesize(robots=6, trials=2, horizon=300, seed=1)
    cells = cell_stats(log)
    gap = reconciliation_gap(cells, 300.0)
    # independent computation: the measured game with each robot's own cycle ...
    act, pas, cst = cells.mean_active, cells.mean_passive, cells.mean_cost
    cyc = act + pas
    np.testing.assert_allclose(gap.measured.A, 300.0 / cyc * (pas - cst), rtol=1e-12)
    # ... and the model's, with the two robots' mean cycle and passive = cycle - active
    shared = np.maximum((cyc + cyc.T) / 2, np.maximum(act, act.T))
    np.testing.assert_allclose(gap.model_game.A, 300.0 / shared * (shared - act - cst), rtol=1e-12)
    assert gap.cycle_adjustment == pytest.approx(np.abs(shared - act - pas).max())
    diff = np.abs(gap.model_game.A - gap.measured.A).max()
    assert gap.max_abs_difference == pytest.approx(diff)
    assert gap.differs


def test_reconciliation_gap_vanishes_when_both_robots_share_their_cycles():
    # two robots who always meet each other and stop at the same time: one cycle each
    n = 30
    rng = np.random.default_rng(0)
    methods = rng.choice(["x", "y"], size=(n, 2))
    starts = np.arange(n) * 5.0
    log = EventLog(
        trial=[0] * (2 * n),
        robot=["a", "b"] * n,
        start=np.repeat(starts, 2),
        resolved=np.repeat(starts + 1.0, 2),
        method=methods.ravel(),
        cost=[0.2] * (2 * n),
        opponent=["b", "a"] * n,
        opponent_method=methods[:, ::-1].ravel(),
        horizon=[5.0 * n] * (2 * n),
    )
    gap = reconciliation_gap(cell_stats(log), 5.0 * n)
    assert gap.cycle_adjustment < 1e-9 and not gap.differs
    assert isinstance(gap.measured, MatrixGame)
