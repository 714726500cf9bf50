"""docs/tree-horizon.md: its recipe runs as written on `lctgames demo --out demo.csv`, and
every number it quotes is what the commands print."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOC = Path(__file__).parent.parent / "docs" / "tree-horizon.md"

#: (command after `lctgames`, [(what the doc says, what the command prints)])
RECIPE = [
    (
        ["tree", "demo.csv"],
        [
            (
                '"--horizon 25.89 or less fits (6 conflicts of the shortest cycle, 4.316)"',
                "--horizon 25.89 or less fits (6 conflicts of the shortest cycle, 4.316)",
            ),
            ("relative difference of 0.015", "(relative 0.015)"),
            ("largest passive-time change is 1.159", "largest passive-time change 1.159"),
            ("payoffs differ by up to 55.83 (relative 0.39)", "by up to 55.83 (relative 0.39)"),
            (
                "noise 0.672, repel 0.328 in the log's game",
                "the log's game noise 0.672, repel 0.328",
            ),
            ("noise 0.858, repel 0.142 in the tree's K·u", "K*u noise 0.858, repel 0.142"),
            ("noise 0.8583 (K·u)", "only in K*u: p = [0.0, 0.8583, 0.1417]"),
            ("to 0.8613 (tree)", "only in tree: p = [0.0, 0.8613, 0.1387]"),
            ("by 0.00295 (TV)", "moved by at most 0.00295 (TV)"),
            ("36% of the resamples have other supports", "36% have other supports"),
            ("within the tolerance 0.351", "within 0.351 (TV)"),
            ("from the 129 of 200 resamples", "over the 129 of 200 resamples"),
            ('The report says "equilibria preserved"', "equilibria preserved"),
            ("the same pure equilibria", "tree (noise, repel), (repel, noise); K*u (noise, repel)"),
        ],
    ),
    (
        ["tree", "demo.csv", "--horizon", "18"],
        [
            ("--horizon 18` then builds 12853 nodes", "nodes 12853,"),
            ("(3..5 conflicts per play)", "conflicts per play: 3..5"),
            ("0.222 at T = 18", "(relative 0.222)"),
        ],
    ),
    (
        ["tree", "demo.csv", "--horizon", "25.89"],
        [("`--horizon 25.89` 556273", "nodes 556273,")],
    ),
    (
        ["tree", "demo.csv", "--horizon", "40"],
        [("`--horizon 40` is not built", "tree not built")],
    ),
    (
        ["tree", "demo.csv", "--horizon", "12"],
        [("0.305 at T = 12 (2–3 conflicts)", "(relative 0.305)"), ("", "conflicts per play: 2..3")],
    ),
    (
        ["tree", "demo.csv", "--schedule", "4"],
        [
            ("", "schedule of 4 conflict indices"),
            ("", "(demo; 1 of 36 schedule cells had no events, overall cell means used)"),
        ],
    ),
    (["tree", "demo.csv", "--horizon", "18", "--observed"], [("", "stationary play")]),
    (
        ["equilibria", "demo.csv", "--game", "payoff"],
        [
            ("", "noise:0.672 repel:0.328"),
            ("payoffs differ by up to 55.83", "differ from this payoff game's by up to 55.83"),
        ],
    ),
    (["tree", "demo.csv", "--model-out", "model.json"], [("", "wrote model.json")]),
    (["tree", "model.json"], [("", "only in tree: p = [0.0, 0.8613, 0.1387]")]),
]


def _flat(text: str) -> str:
    return re.sub(r"\s+", " ", text)


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    from lctgames.cli import main

    folder = tmp_path_factory.mktemp("tree-doc")
    assert main(["demo", "--out", str(folder / "demo.csv")]) == 0
    return folder


@pytest.mark.parametrize("argv,claims", RECIPE, ids=[" ".join(a) for a, _ in RECIPE])
def test_the_recipe_runs_and_prints_what_the_doc_says(cli, demo_dir, monkeypatch, argv, claims):
    monkeypatch.chdir(demo_dir)
    doc = _flat(DOC.read_text())
    code, out, err = cli(*argv)
    assert code == 0, err
    for said, printed in claims:
        assert _flat(said) in doc, said
        assert printed in out, (printed, out)
