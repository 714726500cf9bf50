"""README's grid patrol results are analysis/patrol_reproduction.py's recorded full run
(docs/results/patrol_reproduction.json): the generated section is the render of that file,
the file was a run with the script's full settings, and its verdicts follow its numbers."""

import analysis_scripts
import pytest


@pytest.fixture(scope="module")
def rep():
    return analysis_scripts.load("patrol_reproduction")


@pytest.fixture(scope="module")
def record():
    return analysis_scripts.recorded("patrol_reproduction.json")


def test_the_readme_patrol_results_are_the_render_of_the_recorded_run(rep, record):
    analysis_scripts.assert_section_is_rendered("README.md", rep, record)


def test_the_recorded_run_is_a_full_run_with_the_stated_settings(rep, record):
    st = record["settings"]
    # the README's settings (20 trials, 8 episodes, 4000-step cap) are the script's defaults
    assert st == {"trials": 20, "episodes": 8, "cap": 4000, "seed": 2026, "reseed": 2027}
    d = rep.parser().parse_args([])
    assert st == {k: getattr(d, k) for k in ("trials", "episodes", "cap", "seed", "reseed")}
    assert record["multipliers"]["reseeded"]["seed"] == st["reseed"]

    assert set(rep.SECTIONS) <= set(record)
    assert record["cpu_s"] > 0 and record["wall_s"] > 0
    for mp in ("A", "B"):
        rows = record["multipliers"][mp]["multipliers"]
        assert set(rows) == {"1", "10", "100", "1000"}
    assert set(record["gamma"]["gammas"]) == {"0.1", "0.3", "0.5", "0.7", "0.9"}


@pytest.mark.parametrize("seeded", ["seed", "reseed"])
def test_the_recorded_verdicts_follow_the_recorded_numbers(record, seeded):
    study = record["multipliers"]
    study = study if seeded == "seed" else study["reseeded"]
    for mp in ("A", "B"):
        m = study[mp]
        later = {float(k): v["later"][0] for k, v in m["multipliers"].items()}
        share = {float(k): v["west_east"] for k, v in m["multipliers"].items()}
        assert m["best"] == min(later, key=later.get)
        assert m["order_performance"] == sorted(later, key=later.get)
        assert m["order_west_east"] == sorted(share, key=lambda k: -share[k])
        for v in m["multipliers"].values():
            for mean, lo, hi in (v["first"], v["later"]):
                assert lo <= mean <= hi
            assert 0 <= v["complete"] <= 1 and 0 <= v["west_east"] <= 1
    g = record["gamma"]
    later = {float(k): v["later"][0] for k, v in g["gammas"].items()}
    first = {float(k): v["first"][0] for k, v in g["gammas"].items()}
    assert g["later_shortest"] == min(later, key=later.get)
    assert g["first_shortest"] == min(first, key=first.get)
    assert first[g["first_longest"]] == max(first.values())
    t = record["team"]
    assert t["speedup"] > 0
    for part in ("overlap_first", "overlap_later"):
        assert all(0 <= t[part][k] <= 1 for k in ("shared", "private"))
