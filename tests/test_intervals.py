"""Printed intervals: one helper, clipped to a quantity's known bounds, shown as [lo, hi]."""

import numpy as np
import pytest

from lctgames.core.numeric import t_half_width, t_interval
from lctgames.events.ei import summarize
from lctgames.experiments.multiforage import cell_stats
from lctgames.sweep.summary import summarize_sweep


def test_t_interval_clips_to_the_known_bounds_and_leaves_unbounded_ones_alone():
    half = float(t_half_width(0.5, 3))
    low, high = t_interval(0.2, 0.5, 3)
    assert (float(low), float(high)) == pytest.approx((0.2 - half, 0.2 + half))
    half = float(t_half_width(0.1, 3))  # 0.248
    low, high = t_interval([0.2, 0.9], [0.1, 0.1], 3, bounds=(0, 1))
    assert low.tolist() == pytest.approx([0.0, 0.9 - half])
    assert high.tolist() == pytest.approx([0.2 + half, 1.0])
    low, high = t_interval(1.0, 1.0, 1, bounds=(0, None))  # no interval from one value
    assert np.isnan(low) and np.isnan(high)


def test_summarize_of_a_count_stays_non_negative():
    s = summarize([0.0, 0.0, 9.0], bounds=(0, None))
    assert s.ci_low == 0.0 and s.ci_high > 9.0
    assert summarize([0.0, 0.0, 9.0]).ci_low < 0  # no bounds given: the plain interval


def test_multiforage_cells_have_no_negative_counts():
    pooled = {("local", 2): {"delivered": np.array([0.0, 9.6]), "entropy": np.array([0.0, 0.1]),
                             "hierarchic_entropy": np.array([0.0, 0.2])}}  # fmt: skip
    (row,) = cell_stats(pooled)
    for name in ("delivered", "entropy", "hierarchic_entropy"):
        assert row[name]["ci95"][0] == 0.0


def test_sweep_summary_clips_boolean_fields_to_zero_one_only():
    recs = [
        {"task": "t", "params": {}, "seed": s, "result": {"flag": s == 0, "v": float(s == 0)}}
        for s in range(3)
    ]
    f = summarize_sweep(recs).cells[0].fields
    assert (f["flag"].ci_low, f["flag"].ci_high) == (0.0, pytest.approx(1.0))
    assert f["v"].ci_low < 0 and f["v"].ci_high > 1  # a float field: bounds not known


def test_landscape_prints_intervals_as_brackets():
    from lctgames.cli.landscape import _ci

    assert _ci(((0.0, 0.5), (0.25, 1.0))) == " [0.000, 0.500], [0.250, 1.000]"


def test_multiforage_command_prints_no_negative_count(cli):
    args = ["--agents", "4", "--reward", "local", "--trials", "3", "--train", "3"]
    args += ["--evaluate", "1", "--minutes", "3", "--seed", "2"]
    code, out, err = cli("multiforage", *args, "--json")
    assert code == 0, err
    import json

    (c,) = json.loads(out)["cells"]
    assert c["delivered"]["ci95"][0] == 0.0  # the plain t-interval starts at -0.1 here
    code, out, err = cli("multiforage", *args)
    assert " 1.3 [0.0, 2.8]" in out
