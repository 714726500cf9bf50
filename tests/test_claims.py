"""Claims as code: the claim format and its one-line errors, checks and regions on a task
with known answers, the recorded verdicts against ``check --quick``, and docs/findings.md
against the report of the recorded results."""

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest

from lctgames.core.validation import COUNT, FINITE, POSITIVE
from lctgames.errors import LctInputError
from lctgames.experiments.claims import (
    ClaimFile,
    RunOptions,
    check_claim,
    claim_by_id,
    deciding_parameter,
    load_claim_file,
    load_claims,
    load_results,
    record_results,
    region_claim,
)
from lctgames.experiments.claims_report import anchor, findings_markdown
from lctgames.sweep import Param, register_task, text

ROOT = Path(__file__).parent.parent


@register_task(
    "claims-test-normal",
    params={
        "mu": Param(0.0, FINITE),
        "shift": Param(0.0, FINITE),
        "sd": Param(1.0, POSITIVE),
        "trials": Param(10, COUNT),
        "group": Param("a", text()),
        "mode": Param(None, text(), nullable=True),
    },
)
def normal_task(params, seed):
    """Samples of N(mu + shift, sd) per trial, one group label."""
    rng = np.random.default_rng(seed)
    mu = params["mu"] + params["shift"]
    return {"x": rng.normal(mu, params["sd"], params["trials"]).tolist()}


CLAIM = """
title = "Test claims"
[[claim]]
id = "a-above-b"
source = "a test"
sentence = "Group a is above group b."
prose = "a is at {a_mean}."
[claim.experiment]
task = "claims-test-normal"
seed = 3
fixed = {trials = 40}
grid = {group = ["a", "b"], mu = [0.0, 1.0]}
[claim.quick]
fixed = {trials = 10}
[claim.predicate]
op = "compare"
value = "x"
a = {mu = 1.0}
b = {mu = 0.0}
[[claim.unstated]]
param = "sd"
values = [0.1, 1.0, 30.0]
default = 1.0
why = "a large spread hides the difference"
[[claim.unstated]]
param = "trials"
values = [5, 40]
default = 40
why = "more trials, narrower intervals"
[[claim.unstated]]
param = "speed"
values = [1, 2]
default = 1
why = "not a parameter of the task yet"
pending = "task 'claims-test-normal' has no parameter 'speed'"
[claim.numbers]
a_mean = {where = {mu = 1.0}, value = "x", stat = "mean", fmt = ".2f"}
"""


def _write(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_built_in_claims_load_with_unique_ids_and_cover_the_sources():
    files = load_claims()
    ids = [c.id for f in files for c in f.claims]
    assert len(ids) == len(set(ids)) >= 30
    sources = " ".join(c.source for f in files for c in f.claims)
    for fig in ("4.1", "4.2", "4.3", "4.4", "4.8", "4.11", "4.12", "4.14", "4.15", "4.16",
                "6.1", "6.2", "6.4", "6.5", "6.7"):  # fmt: skip
        assert f"Figure {fig}" in sources or f"Figures {fig}" in sources, fig
    for word in ("§5.2", "§5.3", "Balch (1999)", "Hernández et al. (2012)"):
        assert word in sources
    for f in files:
        for c in f.claims:
            assert c.sentence and c.source and (c.pending or c.prose), c.id
            for a in c.unstated:
                assert a.why and (a.pending is None or a.pending.strip()), (c.id, a.param)


def test_a_claim_checks_holds_on_a_task_with_a_known_answer(tmp_path):
    (claim,) = load_claim_file(_write(tmp_path, CLAIM)).claims
    res = check_claim(claim, options=RunOptions(records=tmp_path))
    assert res.outcome.verdict == "holds" and res.runs == 4
    assert res.outcome.statistic == pytest.approx(1.0, abs=0.5)
    assert res.numbers["a_mean"]["text"] == f"{res.numbers['a_mean']['value']:.2f}"
    # the records are kept: a second check runs nothing and gives the same outcome
    files = sorted(tmp_path.glob("*.jsonl"))
    before = [f.read_bytes() for f in files]
    again = check_claim(claim, options=RunOptions(records=tmp_path))
    assert [f.read_bytes() for f in files] == before
    assert again.outcome == res.outcome
    assert check_claim(claim, "quick").runs == 4  # a temporary file when no folder


def test_the_region_finds_where_a_claim_holds_and_what_decides_it(tmp_path):
    from lctgames.figures.claims import region_figure

    (claim,) = load_claim_file(_write(tmp_path, CLAIM)).claims
    reg = region_claim(claim, options=RunOptions(records=tmp_path))
    assert reg.axes == {"sd": [0.1, 1.0, 30.0], "trials": [5, 40]}
    assert reg.pending == {"speed": "task 'claims-test-normal' has no parameter 'speed'"}
    by = {(p["values"]["sd"], p["values"]["trials"]): p["verdict"] for p in reg.points}
    assert by[0.1, 5] == by[0.1, 40] == by[1.0, 40] == "holds"
    assert by[30.0, 5] == by[30.0, 40] == "inconclusive"
    assert reg.deciding == "sd" and reg.default_verdict == "holds"
    assert reg.shares["holds"] == pytest.approx(sum(v == "holds" for v in by.values()) / 6)
    out = region_figure(reg, tmp_path / "map.png")
    assert out.stat().st_size > 5000
    one = load_claim_file(_write(tmp_path, CLAIM.replace('param = "trials"', 'param = "mu"')
                                 .replace("values = [5, 40]", "values = [1.0, 2.0]")
                                 .replace("default = 40", "default = 1.0"), "d.toml"))  # fmt: skip
    assert one.claims[0].unstated[1].param == "mu"


def test_deciding_parameter_is_the_largest_main_effect():
    pts = [{"values": {"a": a, "b": b, "c": c},
            "verdict": "holds" if a > 0 and (b > 0 or c == 1) else "fails"}
           for a in (0, 1) for b in (0, 1) for c in (0, 1)]  # fmt: skip
    best, effects, by = deciding_parameter(pts, {"a": [0, 1], "b": [0, 1], "c": [0, 1]})
    assert best == "a" and effects["a"] > effects["b"] == effects["c"] > 0
    assert by["a"] == {"0": {"holds": 0.0, "fails": 1.0}, "1": {"holds": 0.75, "fails": 0.25}}
    same = [{"values": {"a": a}, "verdict": "fails"} for a in (0, 1)]
    assert deciding_parameter(same, {"a": [0, 1]})[0] is None


def test_pending_parameters_make_a_claim_pending_until_the_task_has_them(tmp_path):
    pend = CLAIM.replace(
        "fixed = {trials = 40}",
        'fixed = {trials = 40, speed = 2}\npending_params = {speed = "not wired"}',
    )
    (claim,) = load_claim_file(_write(tmp_path, pend)).claims
    assert claim.pending == "task 'claims-test-normal' lacks parameter 'speed' (not wired)"
    res = check_claim(claim)
    assert res.outcome.verdict == "pending" and res.runs == 0
    with pytest.raises(LctInputError, match="pending, so no region"):
        region_claim(claim)
    wired = pend.replace("speed = 2}", "mode = 'x'}").replace("speed = ", "mode = ")
    (claim,) = load_claim_file(_write(tmp_path, wired, "w.toml")).claims
    assert claim.pending is None  # the task has 'mode': no longer pending
    assert load_claim_file(_write(tmp_path, CLAIM.replace('"speed"', '"mode"').replace(
        "values = [1, 2]", 'values = ["p", "q"]').replace("default = 1\n", 'default = "p"\n'),
        "m.toml")).claims[0].unstated[2].pending is None  # fmt: skip


def test_a_region_recorded_before_an_axis_was_wired_says_it_does_not_sweep_it(tmp_path):
    (claim,) = load_claim_file(_write(tmp_path, CLAIM)).claims
    reg = region_claim(claim, options=RunOptions(records=tmp_path)).to_dict()
    # the same claim once the task can vary 'mode': the recorded region lacks that axis
    wired = CLAIM.replace('"speed"', '"mode"').replace("values = [1, 2]", 'values = ["p", "q"]')
    wired = wired.replace("default = 1\n", 'default = "p"\n')
    (later,) = load_claim_file(_write(tmp_path, wired, "m.toml")).claims
    page = findings_markdown(
        [ClaimFile("m.toml", "T", "", (later,))], {"claims": {later.id: {"region": reg}}}
    )
    assert "Region (6 points)" in page
    assert "The recorded region sweeps `sd`, `trials` only: not swept there" in page
    assert "(at their defaults), `mode`." in page
    assert "Not swept (pending)" not in page


@pytest.mark.parametrize(
    "edit, where",
    [
        (
            ('task = "claims-test-normal"', 'task = "no-such-task"'),
            "claim 'a-above-b', key experiment.task: unknown task 'no-such-task'",
        ),
        (
            ("fixed = {trials = 40}", "fixed = {trials = 40, colour = 1}"),
            "key experiment.fixed.colour: unknown parameter 'colour'",
        ),
        (
            ("fixed = {trials = 40}", "fixed = {trials = 0}"),
            "key experiment.fixed.trials must be an integer >= 1, got 0",
        ),
        (
            ('grid = {group = ["a", "b"], mu = [0.0, 1.0]}', 'grid = {mu = [0.0, "one"]}'),
            r"key experiment.grid.mu\[1\] must be a finite number",
        ),
        (
            ("values = [0.1, 1.0, 30.0]", "values = [0.1, -1.0]"),
            r"key unstated\[0\].values\[1\] must be a number > 0, got -1",
        ),
        (
            ("values = [5, 40]", "range = [0, 40]\npoints = 3"),
            r"key unstated\[1\].values\[0\] must be an integer >= 1, got 0",
        ),
        (
            (
                "\npending = \"task 'claims-test-normal' has no parameter 'speed'\"",
                "",
            ),
            r"key unstated\[2\].param: unknown parameter 'speed'",
        ),
        (('op = "compare"', 'op = "compares"'), "key predicate.op: unknown operator"),
        (
            ('value = "x"\na = {mu', 'value = "x."\na = {mu'),
            "key predicate.value: not an expression",
        ),
        (("[claim.quick]", "[claim.quik]"), r"claim\[0\].quik: unknown key of a claim"),
        (
            ('default = 1.0\nwhy = "a large', 'why = "a large'),
            r"key unstated\[0\].default \(the model's current choice\) is missing",
        ),
        (
            ('prose = "a is at {a_mean}."', 'prose = "a is at {a_mean}."\nsentence = 3'),
            "not a TOML file",
        ),
        (('stat = "mean"', 'stat = "average"'), "key numbers.a_mean.stat must be one of"),
    ],
)
def test_a_claim_file_with_an_error_gets_one_line_naming_file_and_key(tmp_path, edit, where, cli):
    old, new = edit
    assert old in CLAIM
    path = _write(tmp_path, CLAIM.replace(old, new))
    with pytest.raises(LctInputError, match=where) as exc:
        load_claim_file(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)) and "\n" not in msg
    code, out, err = cli("claims", "list", "--claims", path)
    assert code == 2 and out == "" and err.count("\n") == 1 and str(path) in err


def test_duplicate_ids_are_refused(tmp_path):
    two = CLAIM + CLAIM.split('title = "Test claims"')[1]
    with pytest.raises(LctInputError, match="claim id 'a-above-b' appears twice"):
        load_claim_file(_write(tmp_path, two))
    a, b = _write(tmp_path, CLAIM, "a.toml"), _write(tmp_path, CLAIM, "b.toml")
    with pytest.raises(LctInputError, match="is also in"):
        load_claims([a, b])
    with pytest.raises(LctInputError, match="unknown claim 'zzz'"):
        claim_by_id(load_claims([a]), ["zzz"])


def test_results_are_merged_into_the_results_file(tmp_path):
    path = tmp_path / "r.json"
    record_results(path, {"x": {"quick": {"verdict": "holds"}}})
    record_results(path, {"x": {"default": {"verdict": "fails"}}, "a": {"quick": {"verdict": "x"}}})
    data = load_results(path)
    assert list(data["claims"]) == ["a", "x"]
    assert data["claims"]["x"]["quick"]["verdict"] == "holds"
    assert data["claims"]["x"]["default"]["verdict"] == "fails"
    (tmp_path / "bad.json").write_text("[1]")
    with pytest.raises(LctInputError, match="not a claims results file"):
        load_results(tmp_path / "bad.json")


def test_cli_check_list_and_report(tmp_path, cli):
    path = _write(tmp_path, CLAIM)
    res = tmp_path / "res.json"
    code, out, err = cli("claims", "check", "a-above-b", "--claims", path, "--workers", "0",
                         "--out", res, "--json")  # fmt: skip
    assert code == 0, err
    (entry,) = json.loads(out)
    assert entry["default"]["verdict"] == "holds"
    code, out, err = cli("claims", "check", "all", "--claims", path, "--workers", "0", "--region",
                         "--plot", tmp_path, "--out", res)  # fmt: skip
    assert code == 0, err
    assert "deciding parameter: sd" in out and (tmp_path / "a-above-b.png").is_file()
    code, out, _ = cli("claims", "list", "--claims", path, "--results", res, "--json")
    (row,) = json.loads(out)
    assert row["verdict"] == "holds" and row["deciding"] == "sd"
    md = tmp_path / "f.md"
    code, out, err = cli("claims", "report", "--claims", path, "--results", res, "--out", md)
    assert code == 0, err
    text = md.read_text()
    assert f"[a-above-b](#{anchor('a-above-b')})" in text and "| holds |" in text
    a_mean = load_results(res)["claims"]["a-above-b"]["default"]["numbers"]["a_mean"]["text"]
    assert f"a is at {a_mean}." in text and "Deciding parameter: `sd`" in text
    for args, msg in [
        (("check", "a-above-b", "--plot", tmp_path), "--plot draws a region"),
        (("check",), "name the claims"),
        (("list", "--quick"), "--quick does not apply"),
        (("report", "a-above-b"), "takes no claim ids"),
        (("check", "a-above-b", "--records", tmp_path / "nope"), "does not exist"),
    ]:
        code, out, err = cli("claims", *args, "--claims", path)
        assert code == 2 and msg in err and err.count("\n") == 1, (args, err)


def test_claim_tasks_on_known_answers():
    from lctgames.sweep import get_task

    def run(name, seed=0, **kw):
        task = get_task(f"lctgames.experiments.claim_tasks:{name}")
        return task.func({**task.defaults, **kw}, seed)

    for methods in (2, 3):  # stationary, whole cycles: the reduction is exact
        r = run("reduction_task", seed=methods, methods=methods, cycles=3.0)
        assert r["relative_difference"] < 1e-12 and not r["equilibria_changed"]
        assert r["exact_cycles"] and r["max_regret"] < 1e-12
    frac = run("reduction_task", cycles=3.5)  # a truncated last cycle: off, within the bound
    assert frac["relative_difference"] > 1e-3 and frac["within_truncation"]
    assert run("identity_task", symbolic=False)["max_error"] < 1e-12
    assert run("identity_task", gain="linear:2", symbolic=False)["max_error"] > 0.1
    paths = run("paths_task", trials=50)
    ranks = np.array([paths[f"rank{k}"] for k in (1, 2, 3, 4)])
    assert (np.diff(ranks, axis=0) <= 0).all() and ranks.max() <= 21
    assert paths["equilibrium_splits"] == [[3, 1]]
    big = get_task("lctgames.experiments.claim_tasks:reduction_task")
    est = big.estimate({**big.defaults, "kind": "unequal", "cycles": 8.0})
    assert est.bytes > 1e12  # refused by the budget before a tree that size is built


# ------------------------------------------------ the recorded verdicts and the findings page

_FILES = load_claims()
_RESULTS = load_results()
_CLAIMS = [c for f in _FILES for c in f.claims]


@pytest.fixture(scope="module")
def shared_records():
    with tempfile.TemporaryDirectory(prefix="lctgames-claims-test-") as tmp:
        yield tmp


@pytest.mark.parametrize("claim", _CLAIMS, ids=[c.id for c in _CLAIMS])
def test_recorded_quick_verdict_matches_check_quick(claim, shared_records):
    """Every claim's quick check gives the verdict recorded with it: a change to a simulator
    that turns a verdict shows here (record the new one with ``lctgames claims check ID
    --quick --out lctgames/data/claims/results.json`` and say why in the commit).  The
    suite reruns every claim's quick check (42 claims: 94 s measured on a loaded 2-core
    machine, where the tasks' own budget estimates add up to 728 s)."""
    recorded = _RESULTS["claims"].get(claim.id, {}).get("quick")
    assert recorded is not None, f"{claim.id}: no recorded quick verdict"
    res = check_claim(claim, "quick", RunOptions(records=shared_records))
    assert res.outcome.verdict == recorded["verdict"], res.outcome.lines()
    assert set(res.numbers) == set(claim.numbers)


#: Claims whose check at the defaults has not been run (recorded quick, and region where
#: they have unstated parameters). None now: Balch's full-size experiment took 1089 s of
#: CPU time (2 runs; estimated at about 5 CPU hours) and the leaky-methods
#: experiment of Figures 4.8-4.10 and 4.12 1467 s (108 runs; estimated 4.0 CPU hours).
NOT_RUN_AT_THE_DEFAULTS: tuple[str, ...] = ()


def test_every_claim_has_a_recorded_verdict_at_the_defaults():
    for c in _CLAIMS:
        rec = _RESULTS["claims"].get(c.id, {})
        if c.id in NOT_RUN_AT_THE_DEFAULTS:
            assert "default" not in rec, f"{c.id}: recorded now, drop it from the list"
            assert "quick" in rec, c.id
            assert "region" in rec or not any(a.pending is None for a in c.unstated), c.id
            continue
        assert "default" in rec, f"{c.id}: no recorded verdict at the defaults"
        if c.pending is None:
            assert rec["default"]["verdict"] in ("holds", "fails", "inconclusive"), c.id
            assert set(rec["default"]["numbers"]) == set(c.numbers), c.id
        else:
            assert rec["default"]["verdict"] == "pending", c.id


def test_findings_page_is_the_report_of_the_recorded_results():
    page = (ROOT / "docs" / "findings.md").read_text()
    assert page == findings_markdown(_FILES, _RESULTS), (
        "docs/findings.md is out of date: lctgames claims report --out docs/findings.md"
    )


def test_prose_placeholders_must_be_numbers_of_the_claim(tmp_path):
    bad = CLAIM.replace('prose = "a is at {a_mean}."', 'prose = "a is at {a_median}."')
    with pytest.raises(LctInputError, match=r"key prose: \{a_median\} is not one of"):
        load_claim_file(_write(tmp_path, bad))
    brace = CLAIM.replace('prose = "a is at {a_mean}."', 'prose = "a is at {a_mean."')
    with pytest.raises(LctInputError, match="key prose: .*literal brace"):
        load_claim_file(_write(tmp_path, brace))
