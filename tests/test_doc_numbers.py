"""Numbers in README.md and docs/ come from code: each generated section says what its
results file in docs/results/ says (rendered by the analysis script that wrote the file),
and the files agree with a rerun where one takes seconds."""

import json
import re
from pathlib import Path

import analysis_scripts
import numpy as np
import pytest

from lctgames.core.generated import (
    END,
    begin_marker,
    fill_paragraphs,
    generated_section,
    replace_generated_section,
)
from lctgames.errors import LctInputError
from lctgames.experiments.density import fit_sweep_cells
from lctgames.extensive.cycle_model import CycleModel
from lctgames.extensive.lct_tree import build_tree
from lctgames.sim.maze import MazeConfig
from lctgames.sim.selectors import parse_selector

ROOT = Path(__file__).parent.parent


def _script(name: str):
    return analysis_scripts.load(name)


def _page(rel: str) -> str:
    return (ROOT / rel).read_text(encoding="utf-8")


def _record(name: str) -> dict:
    return analysis_scripts.recorded(name)


# --- the shared mechanism


def test_a_generated_section_is_replaced_and_read_back():
    page = f"head\n{begin_marker('a')}\nold\n{END}\nmiddle\n{begin_marker('b')}\nb\n{END}\ntail\n"
    new = replace_generated_section(page, "a", "new\ntext\n")
    assert generated_section(new, "a") == "new\ntext"
    assert generated_section(new, "b") == "b"
    assert new.startswith("head\n") and new.endswith("\nmiddle\n" + page.split("middle\n")[1])


@pytest.mark.parametrize(
    "page",
    ["no markers", f"{begin_marker('a')}\nnot closed", f"{begin_marker('a')}\n{END}\n" * 2],
)
def test_a_missing_open_or_repeated_section_is_named(page):
    with pytest.raises(LctInputError, match="README.md: .*begin generated: a"):
        generated_section(page, "a", "README.md")


def test_paragraphs_are_wrapped_and_tables_kept():
    text = "word " * 40 + "\n\n| a | b |\n|---|---|"
    out = fill_paragraphs(text, width=30)
    first, table = out.split("\n\n")
    assert max(len(line) for line in first.splitlines()) <= 30
    assert " ".join(first.split()) == " ".join(("word " * 40).split())
    assert table == "| a | b |\n|---|---|"


# --- README: equilibrium benchmark against QuantEcon


def test_the_readme_benchmark_table_is_the_recorded_run():
    bench = _script("bench_equilibria")
    record = _record("bench_equilibria.json")
    analysis_scripts.assert_section_is_rendered("README.md", bench, record)
    # the sentence on who is faster follows the recorded ratios
    for row in record["rows"]:
        q = row["peers"]["quantecon"]
        assert q["ms"] > 0 and row["lctgames_ms"] > 0 and q["ratio"] > 0


# --- README: density fits of Figure 4.1


def test_the_readme_density_sentences_are_the_recorded_fits():
    rep = _script("foraging_reproduction")
    record = _record("density_fig41.json")
    analysis_scripts.assert_section_is_rendered("README.md", rep, record)


def test_the_recorded_best_group_sizes_are_fits_of_the_recorded_trials():
    record = _record("density_fig41.json")
    cells = {
        (int(n), sel): {"delivered": values}
        for sel, by_size in record["delivered"].items()
        for n, values in by_size.items()
    }
    fits = fit_sweep_cells(cells, "delivered", bootstrap=0, seed=record["seed"])
    assert set(fits) == set(record["fits"])
    for sel, ft in fits.items():
        rec = record["fits"][sel]
        assert ft.n_star == pytest.approx(rec["n_star"], rel=1e-9)
        assert ft.r2_means == pytest.approx(rec["r2"], rel=1e-9)
        lo, hi = rec["n_star_ci"]
        assert lo <= rec["n_star"] <= hi
        assert all(len(v) == record["trials"] for v in record["delivered"][sel].values())


# --- docs/tree-horizon.md


def test_the_tree_horizon_pages_demo_numbers_are_a_rerun():
    """The demo log's model, tree sizes and truncation differences the page quotes."""
    from lctgames.experiments.foraging import default_demo_events
    from lctgames.extensive.cycle_model import model_from_events
    from lctgames.extensive.lct_tree import largest_horizon
    from lctgames.extensive.reduction import reduction_check

    text = " ".join(_page("docs/tree-horizon.md").split())
    model = model_from_events(default_demo_events(seed=0), weight=1.0)
    change = re.search(r"largest passive-time change is ([\d.]+)", text).group(1)
    assert f"{model.cycle_adjustment:.4g}" == change
    fits, k, short = re.search(
        r'"--horizon ([\d.]+) or less fits \((\d+) conflicts of the shortest cycle, ([\d.]+)\)"',
        text,
    ).groups()
    assert largest_horizon(model) == (int(k), float(fits))
    assert f"{model.cycle_length.min():.4g}" == short
    n18, lo, hi, n_fit = re.search(
        r"`lctgames tree demo.csv --horizon 18` then builds (\d+) nodes \((\d+)\.\.(\d+) "
        rf"conflicts per play\) and `--horizon {re.escape(fits)}` (\d+)",
        text,
    ).groups()
    tree18 = build_tree(model, 18.0)
    assert tree18.summary().n_nodes == int(n18)
    assert tuple(tree18.summary().n_conflicts) == (int(lo), int(hi))
    assert build_tree(model, float(fits)).summary().n_nodes == int(n_fit)
    r12, r18, r300 = re.search(
        r"relative difference is ([\d.]+) at T = 12 .*? and ([\d.]+) at T = 18, against "
        r"([\d.]+) at the task's real horizon of 300 s",
        text,
    ).groups()
    for T, shown in ((12.0, r12), (18.0, r18)):
        got = reduction_check(model, T, tree=build_tree(model, T)).relative_difference
        assert f"{got:.3f}" == shown, T
    assert f"{reduction_check(model, 300.0).relative_difference:.2g}" == r300


def test_the_node_count_table_is_that_of_built_trees():
    from lctgames.extensive.lct_tree import full_tree_nodes

    rows = re.findall(r"^\| (\d) \| (.+?) \| (\d+) \|$", _page("docs/tree-horizon.md"), re.M)
    assert len(rows) == 3
    for n, counts, k_max in rows:
        n = int(n)
        k = 0
        while full_tree_nodes(n, k + 1) <= 2_000_000:
            k += 1
        assert k == int(k_max)
        for nodes, j in re.findall(r"([\d,]+) \((?:k = )?(\d+)\)", counts):
            assert full_tree_nodes(n, int(j)) == int(nodes.replace(",", ""))
        # and the formula is the size of a built tree: k conflicts of cycle 1 within T = k
        ones = np.ones((n, n))
        model = CycleModel.symmetric([f"m{i}" for i in range(n)], ones / 2, ones / 2, 0 * ones)
        for j in (1, 2):
            assert build_tree(model, float(j)).summary().n_nodes == full_tree_nodes(n, j)


# --- the maze figures: one condition, one run


def test_fig_6_5s_default_discount_curves_are_fig_6_4s_cells(monkeypatch):
    from lctgames.figures import maze as fig

    calls = []

    def fake_sweep(maze, sizes, selectors, **kw):
        calls.append((maze, tuple(selectors), kw))
        return {(n, s): {"goals_mean": float(len(calls)), "goals_sem": 0.0}
                for n in sizes for s in selectors}  # fmt: skip

    monkeypatch.setattr(fig, "goals_sweep", fake_sweep)
    res = fig.figure_results([2, 4], trials=2, steps=10)
    assert res["two, gamma 1"] is res["two"]
    assert res["two, gamma 0.2"] is not res["two"]
    # one run per condition: map two at the default discount is swept once
    assert sum(m == "two" and "gamma" not in kw for m, _, kw in calls) == 1
    # and the learners' default discount is the 1.0 the figure labels it
    cfg = MazeConfig("two", 4, 100)
    for name in fig.LEARNERS:
        assert parse_selector(name, "maze", methods=cfg.labels).gamma == 1.0


# --- README: the demo's numbers and the check examples, rerun


def _readme_paragraph(start: str) -> str:
    text = " ".join(_page("README.md").split())
    i = text.index(start)
    return text[i : text.index(". ", text.index("confirms it", i)) + 1]


def test_the_readme_demo_numbers_are_the_demos(cli, tmp_path):
    para = _readme_paragraph("The demo's last line names the ESS")
    m = re.search(
        r"(\d+) robots in the default foraging world, (\d+) conflicts\): ESS (.+?), the "
        r"learner at (.+?)\. .*`(converged[-a-z]*)` at (.+?)\.$",
        para,
    )
    assert m, para
    robots, conflicts, ess, landing, verdict, final = m.groups()
    code, out, err = cli("demo", "--out", tmp_path / "demo.csv")
    assert code == 0, err
    assert f"mix: {ess}." in " ".join(out.split())
    assert f"settle at {landing} instead" in " ".join(out.split())
    from lctgames.events import read_events

    log = read_events(tmp_path / "demo.csv")
    assert len(log) == int(conflicts) and len(set(log.robot)) == int(robots)
    code, out, err = cli("check", tmp_path / "demo.csv", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["verdict"] == verdict
    got = ", ".join(f"{k} {v:.3f}" for k, v in zip(d["methods"], d["final_mix"], strict=True))
    assert got == final


def test_the_readme_check_examples_print_their_numbers(cli, tmp_path, monkeypatch):
    from lctgames.equilibria import nash_equilibria
    from lctgames.games import load_game

    text = _page("README.md")
    block = re.search(r"```bash\n(echo '\{\"methods\": \[\"hawk\".*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    for line in block.splitlines():
        if line.startswith("echo "):
            body, name = re.match(r"echo '(.*)' > (\S+)$", line).groups()
            (tmp_path / name).write_text(body + "\n", encoding="utf-8")
    fp = re.search(
        r"check hd\.json --learner fp +# converged: ([\d.]+) hawks; the ESS is ([\d.]+)", block
    )
    q = re.search(
        r"check hd\.json +# converged-elsewhere: Q at ([\d.]+) hawks, "
        r"predicted ([\d.]+) ± ([\d.]+)",
        block,
    )
    assert fp and q, block
    code, out, err = cli("check", "hd.json", "--learner", "fp", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["verdict"] == "converged" and f"{d['final_mix'][0]:.3f}" == fp.group(1)
    ess = nash_equilibria(load_game(tmp_path / "hd.json")).ess()[0].p[0]
    assert f"{ess:.3f}" == fp.group(2)
    code, out, err = cli("check", "hd.json", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["verdict"] == "converged-elsewhere" and f"{d['final_mix'][0]:.3f}" == q.group(1)
    lo, hi = d["predicted"]["ci"][0]
    assert f"{d['predicted']['mix'][0]:.3f}" == q.group(2)
    assert f"{(hi - lo) / 2:.3f}" == q.group(3)


def test_the_readme_sizes_of_the_built_in_patrol_maps():
    from lctgames.sim.patrol.world import MAPS, load_patrol_map

    text = " ".join(_page("README.md").split())
    found = dict(
        (name, (int(h), int(w), int(f)))
        for name, h, w, f in re.findall(r"`([AB])` \((\d+) x (\d+), (\d+) cells\)", text)
    )
    assert set(found) == set(MAPS)
    for name, (h, w, f) in found.items():
        m = load_patrol_map(name)
        assert m.grid.shape == (h, w) and len(m.cells) == f, name


def test_the_ei_estimator_pages_cycle_and_interval_numbers_are_the_demos():
    from lctgames.events import intervals
    from lctgames.events.ei import event_ei
    from lctgames.experiments.foraging import default_demo_events

    text = " ".join(_page("docs/ei-estimators.md").split())
    short, lo, long_, hi = re.search(
        r"shortest quarter of the cycles \(under ([\d.]+) s\) has a mean EI of ([\d.]+) and "
        r"the longest quarter \(over ([\d.]+) s\) ([\d.]+)",
        text,
    ).groups()
    passive, active = re.search(
        r"median passive interval is ([\d.]+) s while the median active interval and cost "
        r"are (\d+\.\d+)",
        text,
    ).groups()
    share = re.search(r"and (\d+)% at the thesis's fuel weight `w = 0.3`", text).group(1)
    log = default_demo_events(seed=0)
    iv = intervals(log)
    ei = event_ei(log, 1.0)
    ok = ~np.isnan(ei)
    cycle = (iv.active + iv.passive)[ok]
    q1, q3 = np.quantile(cycle, [0.25, 0.75])
    assert f"{q1:g}" == short and f"{q3:g}" == long_
    assert f"{ei[ok][cycle < q1].mean():.2f}" == lo
    assert f"{ei[ok][cycle > q3].mean():.2f}" == hi
    assert f"{np.median(iv.passive[ok]):.1f}" == passive
    assert f"{np.median(iv.active[ok]):.1f}" == active == f"{np.median(log.cost[ok]):.1f}"
    ei3 = event_ei(log, 0.3)
    assert f"{np.mean(ei3[~np.isnan(ei3)] > 1):.0%}" == f"{share}%"


def test_where_q_learners_rest_on_hawk_dove_as_the_pipeline_page_says():
    from lctgames.games.examples import hawk_dove
    from lctgames.learning.learners import QLearner
    from lctgames.learning.restpoints import predict

    pipeline = " ".join(_page("docs/pipeline.md").split())
    big, small = re.search(
        r"near ([\d.]+) hawks with ρ = 0.8, ([\d.]+) with ρ = 0.02", pipeline
    ).groups()
    # the learners of notebook 3: the thesis's (0.8, 0.2) and the small step (0.02, 0.05)
    for (rho, beta), shown in (((0.8, 0.2), big), ((0.02, 0.05), small)):
        rest = predict(hawk_dove(), QLearner(rho=rho, beta=beta), seed=0)
        assert f"{rest.mix[0]:.2f}" == shown, (rho, rest.mix)


def test_the_readme_aligned_ei_paragraph_is_the_recorded_analysis():
    """README's summary of analysis/aligned_ei_experiments.py against its recorded full run
    (docs/results/aligned_ei.json), which notebook 04 prints."""
    d = _record("aligned_ei.json")
    assert not d["quick"]
    text = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    para = text[text.index("`analysis/aligned_ei_experiments.py` measures") :]
    para = para[: para.index("## Data formats")]

    def prices(prefix):
        return [
            g["price_of_anarchy"]["symmetric"]["ratio"]
            for w, g in d["games"].items()
            if w.startswith(prefix)
        ]

    assert f"price of anarchy {round(d['dilemma']['price_of_anarchy'] * 3):d}/3" in para
    maze = prices("maze")
    assert f"maze {min(maze):.2f}–{max(maze):.3f}" in para
    forage = dict(zip(("10", "30"), prices("forage"), strict=True))
    assert f"foraging {forage['10']:.2f} with 10 robots, {forage['30']:.2f} with 30" in para

    def means(world):
        return {o["selector"]: np.mean(o["output"]) for o in d["selectors"][world]}

    mazes = [w for w in d["selectors"] if w.startswith("maze")]
    share = [means(w)["ssl"] / means(w)["back:3"] for w in mazes]
    assert 1 / 3 - 0.01 <= min(share) and max(share) <= 2 / 5 + 0.02, share
    gains = [means(w)[s] - means(w)["ssl"] for w in mazes for s in ("ei-team", "aei", "aei:est")]
    assert f"SSL +{min(gains):.0f} to +{max(gains):.0f} goals over three worlds" in para
    for robots in ("10", "30"):
        (world,) = [w for w in d["selectors"] if w.startswith(f"forage default world, {robots}")]
        m = means(world)
        loss = [m[s] - m["ei"] for s in ("ei-team", "aei", "ei-team:est", "aei:est")]
        assert f"−{-max(loss):.0f} to −{-min(loss):.0f} of {m['ei']:.0f} with {robots}" in para
