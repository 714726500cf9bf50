"""``lctgames check``: verdicts for scripts, trajectory and plot files, user errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from lctgames.cli import COMMANDS
from lctgames.events import write_events
from lctgames.events.synth import synthesize
from lctgames.games import MatrixGame, save_game


@pytest.fixture
def hd(tmp_path):
    path = tmp_path / "hd.json"
    save_game(MatrixGame.symmetric([[-0.5, 2.0], [0.0, 1.0]], ["hawk", "dove"]), path)
    return path


@pytest.fixture
def rps(tmp_path):
    path = tmp_path / "rps.json"
    save_game(MatrixGame.symmetric([[0, -2, 1], [1, 0, -2], [-2, 1, 0]], ["R", "P", "S"]), path)
    return path


@pytest.fixture
def events(tmp_path):
    path = tmp_path / "events.csv"
    write_events(synthesize(robots=8, trials=4, horizon=1500, seed=2), path)
    return path


def test_registered():
    assert "check" in COMMANDS


def test_json_verdict_hawk_dove_fp(cli, hd):
    code, out, err = cli(
        "check",
        hd,
        "--learner",
        "fp",
        "--agents",
        600,
        "--rounds",
        600,
        "--replicates",
        2,
        "--seed",
        1,
        "--json",
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["verdict"] == "converged" and d["equilibrium"] == 0
    assert d["methods"] == ["hawk", "dove"]
    assert d["final_mix"][0] == pytest.approx(2 / 3, abs=d["tolerance"])
    assert d["equilibria"][0]["stability"] == "stable"
    assert d["learner"] == "fp" and d["seed"] == 1 and d["replicates"] == 2


def test_json_reports_the_predicted_landing_point(cli, hd):
    code, out, err = cli(
        "check", hd, "--rho", 0.8, "--beta", 0.2, "--agents", 800, "--rounds", 600,
        "--replicates", 2, "--seed", 2, "--json",
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out)
    pred = d["predicted"]
    assert pred["method"] == "frozen-mix-fixed-point"
    assert len(pred["mix"]) == 2 and len(pred["ci"]) == 2
    lo, hi = pred["ci"][0]
    assert lo <= pred["mix"][0] <= hi and hi - lo < 0.02
    tv = 0.5 * sum(abs(a - b) for a, b in zip(d["final_mix"], pred["mix"], strict=True))
    assert d["tv_to_predicted"] == pytest.approx(tv)
    assert d["tv_to_predicted"] <= d["tolerance"]  # lands where predicted, off the ESS
    assert d["verdict"] == "converged-elsewhere" and abs(pred["mix"][0] - 2 / 3) > 0.3
    code, out, err = cli(
        "check", hd, "--agents", 100, "--rounds", 50, "--no-predict", "--json"
    )  # fmt: skip
    d = json.loads(out)
    assert code == 0 and d["predicted"] is None and d["tv_to_predicted"] is None


def test_text_explains_the_gap_between_prediction_and_equilibrium(cli, hd):
    code, out, err = cli(
        "check", hd, "--learner", "sfp", "--temperature", 0.5, "--agents", 1000,
        "--rounds", 600, "--replicates", 2,
    )  # fmt: skip
    assert code == 0, err
    line = next(ln for ln in out.splitlines() if "predicted" in ln)
    assert "stochastic fictitious play (τ = 0.5)" in line and "logit QRE" in line
    assert "equilibrium 0.667 hawk" in line and "choice noise" in line


def test_demo_states_where_its_default_learner_lands(cli, tmp_path):
    # the demo's closing line names the default learner's predicted landing point; a
    # population of that learner on the demo's own data lands there
    events = tmp_path / "demo.csv"
    code, out, err = cli("demo", "--seed", 0, "--out", events)
    assert code == 0, err
    last = next(ln for ln in out.splitlines() if ln.startswith("=>"))
    assert "default learner" in last and "predicted to settle" in last
    stated = {}
    for part in last.split("settle at ")[-1].split(":")[0].replace(" instead", "").split(", "):
        name, pct = part.rsplit(" ", 1)
        stated[name] = float(pct.rstrip("%")) / 100
    code, out, err = cli(
        "check", events, "--agents", 1000, "--rounds", 1000, "--replicates", 2,
        "--no-predict", "--json",
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out)
    landed = dict(zip(d["methods"], d["final_mix"], strict=True))
    assert set(stated) == set(landed)
    # percentages are rounded to 1%: half a point, plus the verdict's TV band
    tv = 0.5 * sum(abs(stated[m] - landed[m]) for m in landed)
    assert tv <= d["tolerance"] + 0.005 * len(landed)


def test_rps_not_converged_text(cli, rps):
    code, out, err = cli(
        "check", rps, "--learner", "fp", "--agents", 500, "--rounds", 1500, "--replicates", 2
    )
    assert code == 0, err
    assert "Nash equilibri" in out  # equilibria are printed
    assert "verdict: not-converged" in out
    assert "verdict: converged" not in out


def test_same_seed_same_json(cli, hd):
    args = (
        "check",
        hd,
        "--learner",
        "q",
        "--rho",
        0.2,
        "--agents",
        200,
        "--rounds",
        200,
        "--seed",
        5,
        "--json",
    )
    a, b = cli(*args)[1], cli(*args)[1]
    assert json.loads(a)["final_mix"] == json.loads(b)["final_mix"]
    assert json.loads(a)["predicted"] == json.loads(b)["predicted"]  # seeded estimate


def test_events_with_ei_resampling_and_outputs(cli, events, tmp_path):
    out_csv, out_json, png = tmp_path / "t.csv", tmp_path / "t.json", tmp_path / "mix.png"
    code, out, err = cli(
        "check", events, "--learner", "erev-roth", "--agents", 300, "--rounds", 120,
        "--replicates", 2, "--resample-ei", "--out", out_csv, "--plot", png, "--json",
        "--every", 10,
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out)
    assert d["rewards"] == "EmpiricalEIRewards"
    assert "mean_field_gap" not in d  # no round-time mean field for resampled EI
    assert len(d["methods"]) == len(d["final_mix"]) == 3
    assert d["verdict"] in ("converged", "converged-elsewhere", "not-converged")
    rows = list(csv.DictReader(out_csv.open()))
    assert len(rows) == (120 // 10) * 2
    assert {"round", "replicate", "mean_payoff"} | {f"mix_{m}" for m in d["methods"]} <= set(
        rows[0]
    )
    shares = np.array([[float(r[f"mix_{m}"]) for m in d["methods"]] for r in rows])
    np.testing.assert_allclose(shares.sum(axis=1), 1.0)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, err = cli("check", events, "--agents", 100, "--rounds", 20, "--out", out_json)
    assert code == 0, err
    j = json.loads(out_json.read_text())
    assert j["result"]["rounds"] == 20 and len(j["trajectory"]) == 20 * 4
    assert j["result"]["predicted"]["method"] == "frozen-mix-fixed-point"  # default q


def test_erev_roth_reports_mean_field_gap(cli, hd):
    code, out, err = cli(
        "check",
        hd,
        "--learner",
        "erev-roth",
        "--s0",
        20,
        "--agents",
        1000,
        "--rounds",
        300,
        "--json",
    )
    assert code == 0, err
    assert 0 <= json.loads(out)["mean_field_gap"] < 0.06


def test_progress_bar_on_stderr(cli, hd):
    code, out, err = cli("check", hd, "--agents", 50, "--rounds", 30, "--progress")
    assert code == 0
    assert "30/30" in err and "30/30" not in out


@pytest.mark.parametrize(
    "extra,message",
    [
        (("--learner", "fp", "--rho", "0.1"), "takes no parameter rho"),
        (("--rho", "0"), "--rho: expected a number in (0, 1]"),
        (("--init-mix", "1,2,3"), "--init-mix"),
        (("--agents", "1"), "--agents"),
        (("--resample-ei",), "--resample-ei needs an event log"),
        (("--out", "traj.txt"), "expected a .csv or .json"),
        (("--conflict-fraction", "0"), "--conflict-fraction: expected a number in (0, 1]"),
        (("--window", "0"), "--window"),
        (("--tv-tol", "-1"), "--tv-tol"),
    ],
)
def test_user_errors_exit_2(cli, hd, extra, message):
    code, out, err = cli("check", hd, "--rounds", 5, "--agents", 10, *extra)
    assert code == 2
    assert message in err and "Traceback" not in err


def test_non_symmetric_game_and_missing_file(cli, tmp_path):
    path = tmp_path / "bimatrix.json"
    save_game(MatrixGame([[1, 0], [0, 1]], [[0, 1], [1, 0]]), path)
    code, _, err = cli("check", path, "--rounds", 5)
    assert code == 2 and "symmetric" in err
    code, _, err = cli("check", tmp_path / "nope.json")
    assert code == 2 and "no such file" in err


def test_no_partial_output_on_error(cli, hd, tmp_path):
    out = tmp_path / "t.csv"
    code, _, _ = cli("check", hd, "--rounds", 5, "--agents", 10, "--out", out, "--init-mix", "x")
    assert code == 2 and not out.exists()


def _q_hd(cli, hd, *extra):
    code, out, err = cli(
        "check", hd, "--learner", "q", "--rho", "0.8", "--beta", "0.2", "--rounds", "1500",
        "--replicates", "2", "--seed", "1", *extra,
    )  # fmt: skip
    assert code == 0, err
    return out


def test_a_verdict_says_when_its_tolerance_cannot_tell_its_points_apart(cli, hd):
    """Issue 24: at 4 agents the band (1/sqrt(4) = 0.5 TV) holds both the ESS (2/3 hawk)
    and the learner's predicted landing point (0.278 hawk): the verdict must say so."""
    small = json.loads(_q_hd(cli, hd, "--agents", "4", "--json"))
    power = small["power"]
    assert small["tolerance"] == 0.5 and not small["discriminates"] and not power["discriminates"]
    assert power["between"] == ["equilibrium 0", "the predicted landing point"]
    d = power["min_separation"]
    pred = small["predicted"]["mix"]
    assert d == pytest.approx(abs(pred[0] - 2 / 3), abs=1e-9) and 0.3 < d < 0.5
    # the agents it names resolve the pair: 1/sqrt(n) < d with n agents in conflict
    need = power["agents_needed"]
    assert 1 / np.sqrt(need) < d <= 1 / np.sqrt(need - 2)
    text = _q_hd(cli, hd, "--agents", "4")
    warning = "WARNING: this verdict cannot tell equilibrium 0 from the predicted landing point"
    assert warning in text
    assert f"about {need} agents" in text
    enough = json.loads(_q_hd(cli, hd, "--agents", str(need), "--json"))
    assert enough["discriminates"] and enough["power"]["agents_needed"] is None
    assert "WARNING: this verdict" not in _q_hd(cli, hd, "--agents", str(need))
    # --tv-tol: its own resolution, no agent count
    tight = json.loads(_q_hd(cli, hd, "--agents", "4", "--tv-tol", "0.6", "--json"))
    assert not tight["discriminates"] and tight["power"]["agents_needed"] is None


def test_team_reached_is_judged_with_the_verdicts_tolerance_and_its_power(cli, hd):
    data = json.loads(_q_hd(cli, hd, "--agents", "4", "--json"))
    team = data["team_optimum"]
    assert team["tolerance"] == data["tolerance"]  # one tolerance for both
    # Hawk-Dove's team optimum is all doves; the predicted landing point 0.278 hawk is
    # within 0.5 of it, so "reached" cannot tell them apart
    assert team["optimum_mix"] == [0.0, 1.0]
    assert not team["discriminates"]
    assert team["power"]["between"] == ["the team optimum", "the predicted landing point"]
    assert team["power"]["min_separation"] == pytest.approx(data["predicted"]["mix"][0])
    text = _q_hd(cli, hd, "--agents", "4")
    assert "WARNING: 'reached' cannot tell the team optimum from the predicted landing point" in (
        text
    )
    many = json.loads(_q_hd(cli, hd, "--agents", "200", "--json"))
    assert many["team_optimum"]["discriminates"] and many["discriminates"]


def test_verdicts_doc_power_example_is_what_check_prints(cli, tmp_path, monkeypatch):
    """docs/verdicts.md quotes the warning of `check demo.csv --agents 4`."""
    from pathlib import Path

    doc = (Path(__file__).parent.parent / "docs" / "verdicts.md").read_text()
    quoted = [line.strip() for line in doc.splitlines() if line.strip().startswith("WARNING:")]
    verdict = [ln.strip() for ln in doc.splitlines() if "verdict: converged (equilibrium 0" in ln]
    assert len(quoted) == 1 and "`lctgames check demo.csv --agents 4`" in doc
    monkeypatch.chdir(tmp_path)
    assert cli("demo", "--out", "demo.csv")[0] == 0
    code, out, err = cli("check", "demo.csv", "--agents", "4")
    assert code == 0, err
    lines = [line.strip() for line in out.splitlines()]
    i = lines.index(quoted[0])  # the warning, word for word, right under the verdict
    assert lines[i - 1] in verdict


def test_init_mix_that_does_not_sum_to_one_is_normalised_with_a_note(cli, hd):
    """Like the mix: selector, --init-mix takes weights normalised to sum 1; it says so
    (--help, and a one-line note when the given shares did not sum to 1)."""
    base = [hd, "--learner", "fp", "--agents", "20", "--rounds", "30", "--replicates", "1"]
    base += ["--no-predict", "--json"]
    code, out, err = cli("check", *base, "--init-mix", "0.5,0.6")
    assert code == 0
    assert err == (
        "lctgames check: warning: --init-mix shares sum to 1.1, not 1: normalised to "
        "0.4545,0.5455\n"
    )
    code, out, err = cli("check", *base, "--init-mix", "0.4,0.6")
    assert code == 0 and err == ""
    code, out, err = cli("check", "--help")
    assert "normalised to sum 1" in " ".join(out.split())
