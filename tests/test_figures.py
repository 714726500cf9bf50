"""Paper figures: every documented figure is written, says what its bands and error bars
are, keeps its legends off the data, has distinct panel titles, and is byte-reproducible.

The properties are read from the matplotlib objects at the moment each figure is saved
(legend texts and titles, axis labels, error-bar containers, fill-between bands), not
from the image files.
"""

import re
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from matplotlib.collections import PolyCollection
from matplotlib.container import ErrorbarContainer

import lctgames.figures.plotting as plotting
from lctgames.figures import FAMILIES, figure_captions
from lctgames.figures.overlaps import legend_overlaps

matplotlib.use("Agg")

DOCS = Path(__file__).parent.parent / "docs" / "figures.md"

#: What a band or an error bar can be: a standard error, a confidence interval, a
#: percentile band, a min-max range over replicates.
STATISTICAL = re.compile(r"s\.e\.|\b95% CI\b|percentile|min[–-]max|median", re.I)
#: A figure of exact quantities says so instead.
EXACT = re.compile(r"exact|no sampling|point estimates", re.I)


def _texts(fig) -> list[str]:
    """Legend texts and titles, axis labels and titles of every axes and figure legend."""
    out = []
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    for leg in legends + list(fig.legends):
        out += [t.get_text() for t in leg.get_texts()] + [leg.get_title().get_text()]
    for ax in fig.axes:
        out += [ax.get_xlabel(), ax.get_ylabel(), ax.get_title()]
    return [t for t in out if t]


def _has_uncertainty_artists(fig) -> bool:
    for ax in fig.axes:
        if any(isinstance(c, ErrorbarContainer) for c in ax.containers):
            return True
        if any(getattr(c, "errorbar", None) is not None for c in ax.containers):
            return True  # bar(..., yerr=...)
        if any(
            type(c) is PolyCollection or c.__class__.__name__ == "FillBetweenPolyCollection"
            for c in ax.collections
        ):
            return True
    return False


def _title_overlaps(fig) -> list[str]:
    """Pairs of panel titles (and the figure's suptitle) whose boxes overlap."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    titles = [ax.title for ax in fig.axes if ax.get_title()]
    if fig._suptitle is not None:
        titles.append(fig._suptitle)
    boxes = [(t.get_text(), t.get_window_extent(r)) for t in titles]
    return [
        f"{a!r} / {b!r}"
        for k, (a, box) in enumerate(boxes)
        for b, other in boxes[:k]
        if box.overlaps(other)
    ]


def _inspect(fig) -> dict:
    main = [ax for ax in fig.axes if ax.get_title() and ax.get_label() != "<colorbar>"]
    labelled = [
        ax
        for ax in fig.axes
        if any(not lab.startswith("_") for lab in ax.get_legend_handles_labels()[1])
    ]
    return {
        "texts": _texts(fig),
        "uncertainty": _has_uncertainty_artists(fig),
        "overlaps": legend_overlaps(fig),
        "title_overlaps": _title_overlaps(fig),
        "yscales": [ax.get_yscale() for ax in fig.axes],
        "cells": [t.get_text() for ax in fig.axes for t in ax.texts],
        "circles": sum(type(p).__name__ == "Circle" for ax in fig.axes for p in ax.patches),
        "labels": [
            [lab for lab in ax.get_legend_handles_labels()[1] if not lab.startswith("_")]
            for ax in fig.axes
        ],
        "titles": [ax.get_title() for ax in main],
        "unlegended": [
            ax.get_title() for ax in labelled if ax.get_legend() is None and not fig.legends
        ],
    }


@pytest.fixture
def captured(monkeypatch):
    """{file stem: inspection} for every figure written through lctgames.figures.plotting
    (and ``equilibria --plot``'s, which writes one file with it)."""
    import lctgames.figures.game_heatmap as game_heatmap

    seen = {}
    original = plotting.write_figure

    def spy(fig, path, *a, **kw):
        stem = Path(path).stem
        if stem not in seen:
            seen[stem] = _inspect(fig)
        return original(fig, path, *a, **kw)

    monkeypatch.setattr(plotting, "write_figure", spy)
    monkeypatch.setattr(game_heatmap, "write_figure", spy)
    return seen


def test_quick_figures_write_every_documented_figure_and_state_their_error_bars(
    tmp_path, cli, captured
):
    code, out, err = cli("figures", "--out", tmp_path, "--quick", "--progress")
    assert code == 0, err
    for family in FAMILIES:
        assert f"{family}:" in err
    documented = set(figure_captions())
    # one bar over all documented figures, advanced as each is written (inside families)
    n = len(documented)
    assert "figures: 100%" in err and f" {n}/{n} " in err, err[-300:]
    assert re.search(rf" [1-9][0-9]*/{n} ", err.replace(f" {n}/{n} ", "")), "no partial count"
    listed = set(re.findall(r"^\| `([a-z0-9_]+)` \|", DOCS.read_text(), flags=re.M))
    assert listed == documented, "docs/figures.md and the FIGURES registries disagree"
    files = sorted(p.name for p in tmp_path.iterdir())
    assert not [p for p in files if p.endswith(".tmp")]
    assert {p.rsplit(".", 1)[0] for p in files} == documented
    for stem in documented:
        for ext in ("pdf", "png"):
            path = tmp_path / f"{stem}.{ext}"
            assert path.exists() and path.stat().st_size > 1000, path
    assert set(captured) == documented
    for stem, info in captured.items():
        text = " | ".join(info["texts"])
        if info["uncertainty"]:
            assert STATISTICAL.search(text), f"{stem}: bands/error bars not explained: {text}"
        else:
            assert STATISTICAL.search(text) or EXACT.search(text), f"{stem}: {text}"
        assert not info["overlaps"], f"{stem}: {info['overlaps']}"
        assert not info["title_overlaps"], f"{stem}: titles overlap {info['title_overlaps']}"
        assert len(set(info["titles"])) == len(info["titles"]), f"{stem}: {info['titles']}"
        assert not info["unlegended"], f"{stem}: panels without a legend {info['unlegended']}"
    # a population mix is drawn with its equilibria as labelled reference lines
    text = " | ".join(captured["population"]["texts"])
    assert "ESS: hawk 0.67, dove 0.33" in text
    assert "NE (not ESS): rock 0.33, paper 0.33, scissors 0.33" in text
    # (c): out-of-phase cycles as distances to the equilibrium, with a t-band (not min-max)
    assert "TV distance to the equilibrium" in text
    assert "mean, 95% CI band (Student t) over 3 replicates" in text
    assert "(band clipped to [0, 0.67], the range of a distance)" in text
    # (b): the coordination game's strategies by name, never c0/c1
    assert "NE (not ESS): high 0.33, low 0.67" in text
    assert not re.search(r"\bc[01]\b", text), text
    # the maze figures name their selectors too (docs/figures.md: "Names, not codes")
    for stem in ("maze__fig6_4", "maze__fig6_5"):
        labels = [lab for a in captured[stem]["labels"] for lab in a]
        assert labels and not [s for s in labels if re.match(r"(msl|ssl|rnd|back:|wait:)", s)]
        assert "fixed: back off 3 steps" in labels or stem == "maze__fig6_5", labels
    # the fuel figure names its selectors in words, never by their code names
    from lctgames.figures.foraging import FUEL, LABELS

    text = " | ".join(captured["foraging__fig4_2_4"]["texts"])
    assert not re.search(r"\b(acim|ei):[0-9]", text), text
    assert all(LABELS[s] in text for s in FUEL)
    # reward and discounted max Q: separate panels, every axis linear
    for stem in ("patrol__fig3", "patrol__fig4"):
        info = captured[stem]
        assert set(info["yscales"]) == {"linear"}, info["yscales"]
        labels = [" ".join(a) for a in info["labels"]]
        assert not [a for a in labels if "reward r" in a and "γ·max Q" in a], labels
    # small samples: Student t, never ± 1.96 s.e.
    for stem in figure_captions():
        assert "1.96" not in " | ".join(captured[stem]["texts"]), stem
    assert "Student t" in " | ".join(captured["conflict_radius__fig6_1"]["texts"])


def test_check_plot_draws_the_ess_as_a_labelled_reference_line(tmp_path, captured):
    from lctgames.games.examples import hawk_dove
    from lctgames.learning.convergence import check
    from lctgames.learning.learners import FictitiousPlay

    res, traj, _ = check(
        hawk_dove(2, 3), FictitiousPlay(), agents=200, rounds=300, replicates=2, seed=1
    )
    out = tmp_path / "traj.png"
    plotting.plot_trajectory(traj, res, str(out))
    assert out.stat().st_size > 1000
    info = captured["traj"]
    assert any(t.startswith("ESS: hawk 0.67") for t in info["texts"]), info["texts"]
    assert any("min–max over 2 replicates" in t for t in info["texts"])
    if res.predicted and res.predicted.get("mix"):  # the learner's own landing point
        assert any(t.startswith("predicted: hawk 0.67") for t in info["texts"]), info["texts"]
    assert not info["overlaps"]


def test_check_plot_names_game_and_learner_and_draws_the_greedy_mix_visibly(tmp_path, monkeypatch):
    from lctgames.games.examples import hawk_dove
    from lctgames.learning.convergence import check
    from lctgames.learning.learners import QLearner

    res, traj, _ = check(hawk_dove(2, 3), QLearner(), agents=200, rounds=300, replicates=2, seed=1)
    figs = []
    monkeypatch.setattr(plotting, "write_figure", lambda fig, path, **kw: figs.append(fig))
    plotting.plot_trajectory(traj, res, str(tmp_path / "traj.png"))
    (ax,) = figs[0].axes
    title = ax.get_title()
    assert title.startswith(f"{hawk_dove(2, 3).name}, stateless Q-learning"), title
    assert not re.search(r"\bq\b", title)
    # the greedy mix lies on the realised one under Q's small exploration: it is drawn
    # above the mix lines in a colour of its own, and the legend entry looks the same
    (entry,) = [h for h in ax.get_legend().legend_handles if h.get_label() == "greedy intentions"]
    mix_lines = [ln for ln in ax.lines if ln.get_label() in traj.methods]
    drawn = [
        ln
        for ln in ax.lines
        if len(ln.get_xdata()) == len(traj.rounds) and ln.get_color() == entry.get_color()
    ]
    assert len(drawn) == len(traj.methods)
    assert all(ln.get_color() != entry.get_color() for ln in mix_lines)
    assert min(ln.get_zorder() for ln in drawn) > max(ln.get_zorder() for ln in mix_lines)
    greedy = traj.greedy.mean(axis=1)
    for j, ln in enumerate(drawn):
        assert np.allclose(ln.get_ydata(), greedy[:, j])


def test_selector_labels_are_names_not_codes():
    assert plotting.selector_label("back:3") == "fixed: back off 3 steps"
    assert plotting.selector_label("wait:1") == "fixed: wait 1 step"
    assert plotting.selector_label("msl2") == "multi-state EI (MSL2)"
    assert plotting.selector_label("repel") == "fixed: repel"
    assert plotting.selector_label("mix:0.5,0.5") == "mix:0.5,0.5"  # unknown: as is
    assert plotting.learner_label("q") == "stateless Q-learning"
    assert plotting.game_label("", ["rock", "paper"]) == "rock–paper game"
    assert plotting.game_label("RPS", ["rock", "paper"]) == "RPS"


def _run_twice(cli, tmp_path, *families):
    outs = []
    only = [a for f in families for a in ("--only", f)]
    for k in range(2):
        d = tmp_path / f"run{k}"
        code, _, err = cli("figures", "--out", d, "--quick", *only)
        assert code == 0, err
        outs.append({p.name: p.read_bytes() for p in sorted(d.iterdir())})
    return outs


def test_pdfs_and_pngs_are_byte_reproducible(tmp_path, cli, monkeypatch):
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    a, b = _run_twice(cli, tmp_path, "game_tree", "paths")
    assert set(a) == set(b) and len(a) == 4
    for name in a:
        assert a[name] == b[name], name
        if name.endswith(".pdf"):
            assert b"/CreationDate" not in a[name]


def test_source_date_epoch_sets_a_fixed_creation_date(tmp_path, cli, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1262304000")  # 2010-01-01 UTC
    a, b = _run_twice(cli, tmp_path, "game_tree")
    for name in a:
        assert a[name] == b[name], name
    assert b"D:20100101000000" in a["game_tree.pdf"]


def test_legend_overlap_check_finds_a_legend_on_the_data():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2))
    x = np.linspace(0, 1, 50)
    ax.plot(x, np.full_like(x, 0.95), label="near the top")
    ax.plot(x, x, label="diagonal")
    ax.legend(loc="upper left")  # sits on the top line
    assert any("near the top" in p for p in legend_overlaps(fig))
    ax.get_legend().remove()
    plotting.legend_outside(ax, "right")
    assert legend_overlaps(fig) == []
    fig.legend(["diagonal"], loc="center left", bbox_to_anchor=(0.95, 0.5))  # on the first
    assert any("cover each other" in p for p in legend_overlaps(fig))
    plt.close(fig)


def test_paper_style_never_selects_a_backend(monkeypatch):
    def forbidden(*a, **kw):
        raise AssertionError("paper_style must not call matplotlib.use")

    monkeypatch.setattr(matplotlib, "use", forbidden)
    before = matplotlib.get_backend()
    with plotting.paper_style():
        assert matplotlib.rcParams["font.size"] == 8
    assert matplotlib.get_backend() == before


def test_errors_note_rejects_an_unknown_kind():
    assert plotting.errors_note("se", 30) == "mean ± 1 s.e. over 30 trials"
    with pytest.raises(ValueError, match="unknown error-bar kind"):
        plotting.errors_note("sd")


def test_unknown_family_is_a_usage_error(tmp_path, cli):
    code, _, err = cli("figures", "--out", tmp_path, "--only", "nope")
    assert code == 2 and "invalid choice" in err


# --------------------------------------------------------------- population panel (c)


def test_distance_band_stays_in_the_range_of_a_distance():
    """Three replicates near the equilibrium: mean - t * s.e. is below 0 and the band
    is clipped there (a TV distance is in [0, 1 - min p])."""
    import types

    import matplotlib.pyplot as plt

    from lctgames.figures.population import distance_panel
    from lctgames.games.examples import rock_paper_scissors

    rng = np.random.default_rng(2)
    p = np.full(3, 1 / 3)
    x = np.clip(p + rng.normal(0, 0.05, size=(200, 3, 3)), 0, None)
    x /= x.sum(axis=2, keepdims=True)
    x[:, 0] = [1.0, 0.0, 0.0]  # one replicate at a pure strategy: the top of the range
    traj = types.SimpleNamespace(rounds=np.arange(200), actions=x, methods=("r", "p", "s"))
    fig, ax = plt.subplots()
    note = distance_panel(ax, traj, rock_paper_scissors(1, 2).A, p)
    band = next(c for c in ax.collections if c.__class__.__name__.endswith("Collection"))
    y = band.get_paths()[0].vertices[:, 1]
    assert y.min() >= 0.0 and y.max() <= 2 / 3 + 1e-12
    assert np.isclose(y.min(), 0.0) and np.isclose(y.max(), 2 / 3)  # it did reach both
    assert "clipped to [0, 0.67]" in note
    plt.close(fig)


def test_distance_panel_shows_out_of_phase_cycles_a_share_band_cannot(captured, tmp_path):
    """Replicates cycling around the equilibrium out of phase: their shares' min-max band
    fills most of [0, 1] and says nothing, their distances to the equilibrium agree."""
    import types

    import matplotlib.pyplot as plt

    from lctgames.figures.population import distance_panel
    from lctgames.games.examples import rock_paper_scissors

    t = np.arange(1, 401)
    K, p = 6, np.full(3, 1 / 3)
    radius = 0.3 * t / t[-1]  # growing cycles, the same amplitude in every replicate
    phase = 2 * np.pi * (t[:, None] / 80 + np.arange(K)[None] / K)
    basis = np.array([[1, -0.5, -0.5], [0, np.sqrt(3) / 2, -np.sqrt(3) / 2]])  # in the plane
    x = p + radius[:, None, None] * (
        np.cos(phase)[..., None] * basis[0] + np.sin(phase)[..., None] * basis[1]
    )
    traj = types.SimpleNamespace(rounds=t, actions=x, methods=("rock", "paper", "scissors"))
    fig, (left, right) = plt.subplots(1, 2)
    share_note = plotting.population_mix(left, traj, equilibria=[p])
    note = distance_panel(right, traj, rock_paper_scissors(1, 2).A, p)
    assert "min–max" in share_note and "Student t" in note

    def band_width(ax):
        band = next(c for c in ax.collections if c.__class__.__name__.endswith("Collection"))
        y = band.get_paths()[0].vertices[:, 1]
        return np.ptp(y)

    assert band_width(left) > 0.5  # the share band: most of [0, 1]
    assert band_width(right) < 0.35  # the distance band: where the distances are
    d = right.get_lines()[K].get_ydata()  # the mean distance
    assert np.allclose(d, 0.5 * np.abs(x - p).sum(axis=2).mean(axis=1))
    assert np.all(d <= radius + 1e-12) and np.all(d >= radius * np.sqrt(3) / 2 - 1e-12)
    plt.close(fig)


# ---------------------------------------------------------------- information sets


def _lane_spans(lanes):
    return [(lane.y, *lane.span, lane.infoset) for lane in lanes]


@given(
    st.lists(st.integers(-1, 3), min_size=2, max_size=14),
    st.lists(st.integers(0, 2), min_size=2, max_size=14),
)
def test_information_set_lanes_never_overlap_nor_cross_other_nodes(sets, levels):
    from lctgames.figures.information_sets import information_set_lanes

    n = min(len(sets), len(levels))
    infoset = np.array(
        [s + 4 * d if s >= 0 else -1 for s, d in zip(sets, levels, strict=False)][:n]
    )
    depth = np.array(levels[:n])
    x = np.zeros(n)
    for d in set(depth):  # nodes of a level in a row
        x[depth == d] = np.arange((depth == d).sum())
    lanes = information_set_lanes(x, depth, infoset)
    # one lane per set of two or more nodes, with exactly its nodes
    want = {i: sorted(x[infoset == i]) for i in set(infoset) if i >= 0 and (infoset == i).sum() > 1}
    assert {lane.infoset: list(lane.members) for lane in lanes} == want
    for a in lanes:
        lo, hi = a.span
        if a.y == a.level:  # at its level: no node of another set between its ends
            level = np.flatnonzero(depth == -a.level)
            inside = level[(x[level] > lo) & (x[level] < hi)]
            assert all(infoset[inside] == a.infoset), (a, infoset[inside])
        else:
            assert 0 < abs(a.y - a.level) < 0.5  # nearer its level than any other level
        for b in lanes:
            if b is not a and b.y == a.y:
                assert hi < b.span[0] or lo > b.span[1], (a, b)


def test_game_tree_draws_interleaved_information_sets_apart():
    import matplotlib.pyplot as plt

    from lctgames.extensive import build_tree, model_from_dict
    from lctgames.figures.game_tree import MODEL

    tree = build_tree(model_from_dict(MODEL, "figure model"), horizon=20.0, observed=False)
    fig = plotting.tree_figure(tree)
    ax = fig.axes[0]
    segments = {}  # y -> [(x0, x1, gid)] of the horizontal information-set lines
    for line in ax.get_lines():
        gid = line.get_gid() or ""
        (x0, x1), (y0, y1) = line.get_xdata(), line.get_ydata()
        if gid.startswith("infoset:") and y0 == y1:
            segments.setdefault(round(y0, 9), []).append((min(x0, x1), max(x0, x1), gid))
    # the two sets of robot 2's second choice interleave (it knows its own first choice
    # only): drawn on two lanes, none over the other
    assert len({gid for v in segments.values() for *_, gid in v}) == tree.n_infosets - 1
    assert any(y not in (0.0, -1.0, -2.0, -3.0) for y in segments)  # a lane off its level
    for spans in segments.values():
        for k, (a0, a1, ga) in enumerate(spans):
            for b0, b1, gb in spans[:k]:
                assert a1 < b0 or a0 > b1, (ga, gb)
    assert legend_overlaps(fig) == []
    plt.close(fig)


# ------------------------------------------------------------------- conflict radius


def test_conflict_radius_bands_are_student_t_intervals(tmp_path, monkeypatch):
    import lctgames.figures.conflict_radius as cr
    from lctgames.core.numeric import t_half_width

    def fake_sweep(cfg, selectors, sizes, **kw):
        # two trials per cell: 10 and 12 pucks (mean 11, s.e. 1)
        return {(n, s): {"delivered": np.array([10.0, 12.0])} for n in sizes for s in selectors}

    figs = []
    original = plotting.write_figure

    def keep(fig, path, *a, **kw):
        figs.append(fig)
        return original(fig, path, *a, **kw)

    monkeypatch.setattr(cr, "group_sweep", fake_sweep)
    monkeypatch.setattr(plotting, "write_figure", keep)
    with plotting.paper_style():
        cr.make(tmp_path, quick=True)
    half = float(t_half_width(np.sqrt(2.0), 2))  # t_1(0.975) = 12.71, not 1.96
    assert half == pytest.approx(12.706, abs=1e-3)
    bands = [c for f in figs for ax in f.axes for c in ax.collections]
    assert bands
    for band in bands:
        y = band.get_paths()[0].vertices[:, 1]
        assert y.min() == pytest.approx(11 - half) and y.max() == pytest.approx(11 + half)


def test_mean_ci_is_the_student_t_interval():
    from scipy import stats

    rng = np.random.default_rng(3)
    samples = [rng.normal(size=n) for n in (2, 3, 7, 40)] + [np.array([5.0])]
    mean, half = plotting.mean_ci(samples)
    for s, m, h in zip(samples[:-1], mean, half, strict=False):
        lo, hi = stats.t.interval(0.95, s.size - 1, loc=s.mean(), scale=stats.sem(s))
        assert m == pytest.approx(s.mean()) and h == pytest.approx((hi - lo) / 2)
    assert mean[-1] == 5.0 and half[-1] == 0.0


# ------------------------------------------------------------- interrupted runs


def _valid_figure_file(path: Path) -> bool:
    data = path.read_bytes()
    if path.suffix == ".png":
        import matplotlib.image

        return data.startswith(b"\x89PNG\r\n\x1a\n") and matplotlib.image.imread(path).size > 0
    return data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")


def test_an_interrupted_run_keeps_the_finished_families_and_resume_skips_them(
    tmp_path, cli, monkeypatch
):
    import lctgames.figures.paths as paths_family
    from lctgames.figures import family_files

    real = paths_family.make

    def interrupted(out_dir, quick=False):
        made = real(out_dir, quick)  # its files are staged, not yet committed
        assert made and not any(p.exists() for p in made)
        raise KeyboardInterrupt

    monkeypatch.setattr(paths_family, "make", interrupted)
    out = tmp_path / "figs"
    code, _, err = cli("figures", "--out", out, "--quick", "--only", "game_tree", "--only", "paths")
    assert code == 130 and "interrupted" in err
    kept = family_files("game_tree", out)
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in kept)  # no .tmp
    assert all(_valid_figure_file(p) for p in kept)
    before = {p.name: p.stat().st_mtime_ns for p in kept}

    monkeypatch.setattr(paths_family, "make", real)
    code, stdout, err = cli(
        "figures", "--out", out, "--quick", "--resume", "--only", "game_tree", "--only", "paths"
    )
    assert code == 0, err
    assert "game_tree: kept" in err and "kept 1 (--resume)" in stdout
    assert {p.name: p.stat().st_mtime_ns for p in kept} == before  # not made again
    assert all(_valid_figure_file(p) for p in family_files("paths", out))


def test_sigterm_after_one_family_keeps_it_whole_and_leaves_no_partial_file(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    from lctgames.figures import family_files

    out = tmp_path / "figs"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parent.parent)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "lctgames", "figures", "--out", str(out), "--quick"]
        + ["--only", "game_tree", "--only", "foraging"],  # foraging: a minute or more
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    first = family_files("game_tree", out)
    deadline = time.monotonic() + 300
    while not all(p.exists() for p in first):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err  # the shell's convention: 143
    assert b"terminated (SIGTERM)" in err and b"Traceback" not in err
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in first)
    assert all(_valid_figure_file(p) for p in first)


# ------------------------------------------------------------------ equilibria --plot


def test_equilibria_plot_draws_the_game_its_equilibria_and_the_cell_intervals(
    tmp_path, cli, files, captured
):
    import json

    from lctgames.events import read_events
    from lctgames.events.ei import cell_stats

    out = tmp_path / "game.png"
    code, stdout, err = cli("equilibria", files["log"], "--plot", out, "--json")
    assert code == 0, err
    data = json.loads(stdout)  # --json stays JSON: the "written" line is not printed
    assert _valid_figure_file(out)
    info = captured["game"]
    text = " | ".join(info["texts"])
    n_pure = sum(e["pure"] for e in data["equilibria"])
    assert f"{len(data['equilibria'])} NE ({n_pure} pure, circled)" in text
    assert "95% CI half-width" in text
    # each cell's value and its half-width, as the cell statistics have them
    cells = cell_stats(read_events(files["log"]))
    half = (cells.ei_ratio_ci_high - cells.ei_ratio_ci_low) / 2
    want = {f"{-v:.3g}\n±{h:.2g}" for v, h in zip(cells.ei_ratio.flat, half.flat, strict=True)}
    assert want <= set(info["cells"])
    assert info["circles"] == n_pure


def test_equilibria_plot_of_a_game_file_says_point_estimates(tmp_path, cli, files, captured):
    out = tmp_path / "hd.svg"
    code, stdout, err = cli("equilibria", files["game"], "--plot", out)
    assert code == 0, err
    assert f"plot written to {out}" in stdout
    assert out.read_bytes().startswith(b"<?xml")
    text = " | ".join(captured["hd"]["texts"])
    assert "point estimates" in text and "1 ESS" in text


@pytest.mark.parametrize("bad", ["game.txt", "missing/game.png", "INPUT"])
def test_equilibria_plot_refuses_a_bad_output_before_computing(tmp_path, cli, files, bad):
    target = files["game"] if bad == "INPUT" else tmp_path / bad
    before = Path(files["game"]).read_bytes()
    code, stdout, err = cli("equilibria", files["game"], "--plot", target)
    assert code == 2 and stdout == "" and len(err.strip().splitlines()) == 1, err
    assert "--plot" in err
    assert Path(files["game"]).read_bytes() == before


# ---------------------------------------------------------------- team overhead figure


def test_overhead_figure_names_every_selector_apart_and_states_the_rank_correlation():
    import types

    import matplotlib.pyplot as plt

    from lctgames.figures.team import SELECTORS, overhead_figure

    rng = np.random.default_rng(5)
    results = []
    for sim in ("maze", "forage"):
        res = [
            types.SimpleNamespace(
                selector=sel,
                output=rng.normal(50 + 10 * k, 3, size=12),
                overhead=rng.normal(0.3 + 0.02 * ((k * 3) % 7), 0.01, size=12),
            )
            for k, sel in enumerate(SELECTORS[sim])
        ]
        results.append((sim, f"{sim} world", res))
    with plotting.paper_style():
        fig = overhead_figure(results)
    assert legend_overlaps(fig) == [] and not _title_overlaps(fig)
    labels = fig.legends[0].get_texts()
    names = [t.get_text() for t in labels]
    assert not [n for n in names if re.search(r"[a-z0-9]:[a-z0-9]", n)], names  # no codes
    for ax, (_, _, res) in zip(fig.axes, results, strict=True):
        assert not ax.texts  # no labels on the data: the legend names the markers
        marks = [c.lines[0] for c in ax.containers]
        looks = {(m.get_color(), m.get_marker(), m.get_markerfacecolor()) for m in marks}
        assert len(looks) == len(res)  # every selector of a world looks different
        x = np.array([m.get_xdata()[0] for m in marks])
        y = np.array([m.get_ydata()[0] for m in marks])
        assert np.allclose(x, [100 * o.overhead.mean() for o in res])  # in % of robot time
        rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))  # no ties here
        r = np.corrcoef(rx, ry)[0, 1]
        assert f"over {len(res)} selectors: {r:+.2f}" in ax.get_title()
    plt.close(fig)


def test_quick_multiforage_study_runs_with_every_parameter_the_task_declares(tmp_path):
    """The figure's QUICK dict names only what it changes; the rest comes from the
    sweep task's defaults (a parameter the task gains cannot break the figure)."""
    from lctgames.figures import family_files, make_family
    from lctgames.figures.multiforage import QUICK, quick_params
    from lctgames.sweep import get_task

    task = get_task("multiforage")
    params = quick_params()
    assert set(params) == set(task.defaults) and set(QUICK) <= set(task.defaults)
    assert {k: params[k] for k in QUICK} == QUICK
    task.check(params)
    written = make_family("multiforage", tmp_path, quick=True)
    assert sorted(written) == sorted(family_files("multiforage", tmp_path))


@pytest.mark.parametrize("estimated", [False, True])
def test_team_intervals_stay_in_range_and_hollow_markers_are_named_only_when_drawn(estimated):
    import types

    import matplotlib.pyplot as plt

    from lctgames.figures.team import output_figure, overhead_figure

    sels = ["rnd", "ssl", "aei:est" if estimated else "aei"]
    res = [
        types.SimpleNamespace(
            selector=sel,
            output=np.array([0.0, 0.0, 9.0 + k]),  # mean 3+, a t-interval reaching below 0
            overhead=np.array([0.0, 0.0, 0.9 - 0.1 * k]),  # 30 % of robot time or less, too
        )
        for k, sel in enumerate(sels)
    ]
    results = [("maze", "maze world", res)]
    with plotting.paper_style():
        figs = [overhead_figure(results), output_figure(results)]
    for fig in figs:
        ax = fig.axes[0]
        for c in ax.containers:
            for seg in c.lines[2]:  # the bars' segments: every end in the possible range
                assert seg.get_segments()[0].min() >= 0.0
        legend = fig.legends[0]
        texts = [legend.get_title().get_text()] + [t.get_text() for t in legend.get_texts()]
        hollow = [
            m for c in ax.containers for m in [c.lines[0]] if m.get_markerfacecolor() == "white"
        ]
        assert bool(hollow) == estimated
        said = any("hollow" in t or "estimated" in t for t in texts)
        assert said == estimated, texts
        plt.close(fig)


def test_multiforage_error_bars_stay_at_or_above_zero():
    import matplotlib.pyplot as plt

    from lctgames.figures.multiforage import _vs_size

    pooled = {("local", n): {"delivered": np.array([0.0, 0.0, 6.0 + n])} for n in (1, 2)}
    fig, ax = plt.subplots()
    _vs_size(ax, pooled, "delivered", ["local"], {"local": "C0"})
    (bars,) = ax.containers
    lows = [seg[:, 1].min() for seg in bars.lines[2][0].get_segments()]
    assert min(lows) == 0.0  # the t-interval reached below 0: clipped, not dropped
    plt.close(fig)
