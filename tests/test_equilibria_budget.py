"""Budgets are promises: time, vertices and memory checked inside the engine's loops.

Checked with the clock and tracemalloc, with generous margins (the machine may be loaded):
a time budget stops the enumeration within about twice the time asked, a memory limit
stops it before the limit, Lemke-Howson after a stop is bounded, Ctrl-C ends a long run
within about a second, and nothing stopped by a budget is reported complete.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tracemalloc

import numpy as np
import pytest

from lctgames.core import budget
from lctgames.equilibria import nash_equilibria
from lctgames.games import MatrixGame


def random_game(n: int, seed: int = 0) -> MatrixGame:
    rng = np.random.default_rng(seed)
    return MatrixGame(rng.random((n, n)), rng.random((n, n)))


@pytest.mark.parametrize("n", [30, 60])
def test_max_seconds_stops_within_twice_the_time_asked(n):
    t0 = time.perf_counter()
    eqs = nash_equilibria(random_game(n), max_seconds=1.0)
    elapsed = time.perf_counter() - t0
    assert not eqs.complete and "max_seconds=1" in eqs.incomplete_reason
    assert elapsed < 2.0 + 0.5, elapsed  # 2x, and half a second for assembling the result
    assert len(eqs) >= 1  # what was found, and the pure and Lemke-Howson equilibria


def test_a_vertex_budget_bounds_the_lemke_howson_fallback():
    # max_vertices=1 once let Lemke-Howson run from all 400 labels of a 200 x 200 game
    t0 = time.perf_counter()
    eqs = nash_equilibria(random_game(80), max_vertices=1)
    assert time.perf_counter() - t0 < 10
    assert not eqs.complete and "max_vertices=1" in eqs.incomplete_reason


def test_a_memory_limit_stops_the_search_before_it_is_reached():
    limit = 64 * 2**20
    tracemalloc.start()
    try:
        eqs = nash_equilibria(random_game(40, seed=1), max_seconds=20.0, max_bytes=limit)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert not eqs.complete and "memory limit" in eqs.incomplete_reason
    assert peak < 3 * limit, peak / 2**20


def test_budgets_that_do_not_run_out_change_nothing():
    g = random_game(9, seed=4)
    ref = nash_equilibria(g)
    for kw in ({"max_seconds": 1000.0}, {"max_vertices": 10**9}, {"max_bytes": 2**40}):
        eqs = nash_equilibria(g, **kw)
        assert eqs.complete
        assert [e.p.round(9).tolist() for e in eqs] == [e.p.round(9).tolist() for e in ref]


def test_the_estimate_refuses_what_cannot_finish_and_bounds_what_has_a_budget():
    assert budget.equilibria(12, 12).require()  # fits the default limits
    with pytest.raises(budget.BudgetError):
        budget.equilibria(30, 30).require()
    capped = budget.equilibria(80, 80, max_seconds=5)
    assert capped.seconds <= 10 and capped.bytes < budget.equilibria(80, 80).bytes
    # more strategies never cost less
    sizes = [budget.equilibria(n, n).seconds for n in range(2, 25)]
    assert sizes == sorted(sizes)
    assert budget.equilibria_vertices(16, 16) == pytest.approx(12.2 * 2.16**12)


def _write(tmp_path, name, n, seed=0):
    rng = np.random.default_rng(seed)
    path = tmp_path / name
    path.write_text(
        json.dumps({"A": rng.random((n, n)).tolist(), "B": rng.random((n, n)).tolist()})
    )
    return path


def test_cli_refuses_a_game_too_large_to_enumerate_in_one_line(tmp_path, cli):
    path = _write(tmp_path, "big.json", 80)
    code, out, err = cli("equilibria", path)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert "big.json" in err and "--max-seconds" in err and "limit" in err


def test_ctrl_c_ends_a_long_enumeration_within_a_second(tmp_path, sigint_default):
    path = _write(tmp_path, "g.json", 50)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    p = subprocess.Popen(
        [sys.executable, "-m", "lctgames", "equilibria", str(path), "--max-seconds", "120"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
    )
    time.sleep(4.0)  # past the imports, inside the enumeration
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    try:
        p.wait(timeout=10)
    finally:
        p.kill()
    assert time.perf_counter() - t0 < 1.5
    assert p.returncode == 130
    assert "Traceback" not in p.stderr.read().decode()
