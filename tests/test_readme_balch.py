"""README.md's Balch (1999) multi-foraging section is the recorded study: the generated
section is what ``analysis/multiforage_reproduction.py --render`` makes of
``docs/results/multiforage_study.json``, that file's numbers are those the script computes
from the teams it records, and its runs are the runs of ``analysis/multiforage_study.toml``
(every run of it, or the section says how many)."""

import json
import math
from pathlib import Path

import analysis_scripts
import pytest

from lctgames.sweep import load_config, run_seed

ROOT = Path(__file__).parent.parent


@pytest.fixture(scope="module")
def rep():
    return analysis_scripts.load("multiforage_reproduction")


@pytest.fixture(scope="module")
def record():
    return analysis_scripts.recorded("multiforage_study.json")


def test_the_readme_section_is_the_render_of_the_recorded_study(rep, record):
    analysis_scripts.assert_section_is_rendered("README.md", rep, record)


def test_the_recorded_runs_are_the_study_of_the_config(record):
    config = load_config(ROOT / "analysis" / "multiforage_study.toml")
    assert not record["quick"]
    assert record["settings"] == dict(config.fixed)
    assert (record["seed"], record["replicates"]) == (config.base_seed, config.replicates)
    # the runs are the config's own replicates (their seeds are the sweep's), each once
    reps = record["run_replicates"]
    assert len(reps) == record["runs"] == len(set(reps)) >= 1
    assert all(0 <= r < config.replicates for r in reps)
    for r, seed in zip(reps, record["run_seeds"], strict=True):
        assert seed == run_seed(config.base_seed, record["settings"], r)
    # every cell of the study, with every team of every run
    st = record["settings"]
    teams = record["runs"] * st["trials"]
    cells = {(c["reward"], c["n_agents"]) for c in record["cells"]}
    rewards = list(st["rewards"]) + (["hand-coded"] if st["hand_coded"] else [])
    assert cells == {(r, n) for r in rewards for n in st["agents"]}
    assert {c["teams"] for c in record["cells"]} == {teams}
    for reward, by_size in record["teams"].items():
        for cell in by_size.values():
            assert {len(v) for v in cell.values()} == {teams}, reward


def test_a_partial_study_says_so(rep, record):
    text = " ".join(rep.render_section(record).split())
    if record["runs"] < record["replicates"]:
        assert f"has {record['replicates']} runs; {record['runs']} of them" in text
    teams = record["runs"] * record["settings"]["trials"]
    assert text.startswith(f"Results of the study ({teams} teams per cell")


def _close(a, b, path="record"):
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-9), path
    else:
        assert a == b, path


def test_the_recorded_numbers_are_the_measures_of_the_recorded_teams(rep, record):
    """Rerun the script's measures (cell_stats, findings, Spearman) on the recorded teams."""
    again = json.loads(json.dumps(rep.measures(rep.pooled_of(record["teams"]))))
    _close(again, {k: record[k] for k in again})


def test_the_teams_round_trip_through_pool_and_back(rep, record):
    assert rep.teams_of(rep.pooled_of(record["teams"])) == record["teams"]
