"""Budgets that are promises (issue 28): work the limits can foresee is refused before it
is done, and a large input is not expanded before the budget is asked."""

import json
import math
import subprocess
import sys
import time
import tracemalloc
from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.core import budget
from lctgames.core.budget import BudgetError
from lctgames.errors import LctInputError
from lctgames.sim.patrol import PatrolConfig, parse_patrol_map, simulate_patrol


def open_map(n: int) -> str:
    """An n x n map of dots with two home docks: n² free cells."""
    rows = [["."] * n for _ in range(n)]
    rows[0][0] = rows[n - 1][n - 1] = "H"
    return "\n".join("".join(r) for r in rows)


def bfs_distances(pm) -> np.ndarray:
    """A slow reference: one breadth-first search per free cell over ``moves``."""
    F = pm.n_free
    out = np.full((F, F), -1)
    for s in range(F):
        out[s, s] = 0
        todo = deque([s])
        while todo:
            c = todo.popleft()
            for t in pm.moves[c]:
                if t >= 0 and out[s, t] < 0:
                    out[s, t] = out[s, c] + 1
                    todo.append(t)
    return out


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 9), st.integers(2, 9), st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_blockwise_distances_agree_with_a_breadth_first_reference(h, w, seed, block):
    rng = np.random.default_rng(seed)
    grid = np.where(rng.random((h, w)) < 0.25, "#", ".")
    grid[0, 0] = "H"
    try:
        pm = parse_patrol_map("\n".join("".join(r) for r in grid))
    except LctInputError:  # an unconnected random map: refused, as it should be
        return
    with pytest.MonkeyPatch.context() as mp:  # blocks of a few entries: many, a partial last
        mp.setattr("lctgames.sim.patrol.world._BLOCK_ENTRIES", block)
        assert np.array_equal(pm.dist, bfs_distances(pm))


def test_a_large_map_is_checked_without_its_distances(monkeypatch):
    # 150 x 150: 22 500 free cells, a 4 GB distance table (main built it while parsing:
    # 8.5 GB at the peak)
    monkeypatch.setenv("LCTGAMES_MAX_MEMORY", "1G")
    tracemalloc.start()
    try:
        pm = parse_patrol_map(open_map(150), "big")
        cfg = PatrolConfig(pm, n_agents=2, episodes=1, max_episode_steps=50)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert pm.n_free == 22_500 and peak < 200e6  # linear in the cells
    with pytest.raises(BudgetError, match="map 'big': distances between its 22500 free cells"):
        _ = pm.dist
    with pytest.raises(BudgetError, match=r"22500 free cells \(their distance table included\)"):
        simulate_patrol(cfg, "ei", trials=1, seed=0)


def test_a_sweep_dry_run_of_a_large_inline_map_is_quick(tmp_path):
    # main: 76 s and 4.9 GB to list one run of a 120 x 120 inline map
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"task": "patrol", "fixed": {"map": open_map(120), "agents": 2,
                                                           "episodes": 1}}))  # fmt: skip
    start = time.perf_counter()
    got = subprocess.run(
        [sys.executable, "-m", "lctgames", "sweep", str(cfg), "--out", str(tmp_path / "o.jsonl"),
         "--dry-run"], capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert got.returncode == 0, got.stderr
    assert "1 run" in got.stdout and time.perf_counter() - start < 60


@given(st.integers(1, 10**400), st.integers(1, 10**400), st.booleans())
def test_the_equilibria_estimate_of_any_size_is_a_number(m, n, capped):
    # main: a sweep with n = 10^400 ended on "a number too large for double precision",
    # naming no file or key (2.16 ** 4000 in the vertex estimate)
    est = budget.equilibria(m, n, max_seconds=5.0 if capped else None)
    assert est.bytes > 0 and est.seconds > 0 and not math.isnan(est.bytes)
    small = budget.equilibria(min(m, 3), min(n, 3))
    assert est.bytes >= small.bytes * (1 - 1e-12)


def test_a_sweep_of_a_huge_game_is_refused_naming_the_config(tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text('{"task": "equilibria-random", "fixed": {"n": 1' + "0" * 400 + "}}")
    got = subprocess.run(
        [sys.executable, "-m", "lctgames", "sweep", str(cfg), "--out", str(tmp_path / "o.jsonl"),
         "--workers", "0"], capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert got.returncode == 2 and got.stderr.count("\n") == 1, got.stderr
    assert f"{cfg}: 1 run(s) of task 'equilibria-random'" in got.stderr
    assert not (tmp_path / "o.jsonl").exists()
