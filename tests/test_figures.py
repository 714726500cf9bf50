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
from matplotlib.collections import PolyCollection
from matplotlib.container import ErrorbarContainer

import lctgames.figures.plotting as plotting
from lctgames.figures import FAMILIES, figure_captions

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
        "overlaps": plotting.legend_overlaps(fig),
        "titles": [ax.get_title() for ax in main],
        "unlegended": [
            ax.get_title() for ax in labelled if ax.get_legend() is None and not fig.legends
        ],
    }


@pytest.fixture
def captured(monkeypatch):
    """{file stem: inspection} for every figure written through lctgames.figures.plotting."""
    seen = {}
    original = plotting.write_figure

    def spy(fig, path, *a, **kw):
        stem = Path(path).stem
        if stem not in seen:
            seen[stem] = _inspect(fig)
        return original(fig, path, *a, **kw)

    monkeypatch.setattr(plotting, "write_figure", spy)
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
        assert len(set(info["titles"])) == len(info["titles"]), f"{stem}: {info['titles']}"
        assert not info["unlegended"], f"{stem}: panels without a legend {info['unlegended']}"
    # a population mix is drawn with its equilibria as labelled reference lines
    text = " | ".join(captured["population"]["texts"])
    assert "ESS: hawk 0.67, dove 0.33" in text
    assert "NE (not ESS): rock 0.33, paper 0.33, scissors 0.33" in text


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
    assert any("near the top" in p for p in plotting.legend_overlaps(fig))
    ax.get_legend().remove()
    plotting.legend_outside(ax, "right")
    assert plotting.legend_overlaps(fig) == []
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
