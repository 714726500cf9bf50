"""A small LCT extensive-form game (thesis Figure 5.1 style), both information structures."""

from __future__ import annotations

from pathlib import Path

from lctgames.extensive import build_tree, model_from_dict
from lctgames.figures.plotting import PAGE_WIDTH, save_figure, tree_figure

#: Two methods, two conflicts fit in the horizon: 16 leaves.
MODEL = {
    "methods": ["repel", "aggr"],
    "active": [[2.0, 3.0], [1.0, 4.0]],
    "passive": [[8.0, 7.0], [9.0, 6.0]],
    "cost": [[0.5, 0.8], [0.2, 1.5]],
}

FIGURES = {
    "game_tree": "a two-method LCT game with two conflicts in the horizon (16 leaves) as an "
    "extensive-form tree: (a) choices never observed, (b) observed after each cycle; "
    "information sets dashed, leaves with the two robots' exact payoffs (thesis Figure 5.1 "
    "style)",
}


def make(out_dir: Path, quick: bool = False) -> list[Path]:
    import matplotlib.pyplot as plt

    model = model_from_dict(MODEL, "figure model")
    fig, axes = plt.subplots(2, 1, figsize=(PAGE_WIDTH, 4.8))
    for k, (ax, observed) in enumerate(zip(axes, (False, True), strict=True)):
        tree = build_tree(model, horizon=20.0, observed=observed)
        s = tree.summary()
        what = "choices observed after each cycle" if observed else "choices never observed"
        tree_figure(
            tree,
            ax=ax,
            title=(
                f"({'ab'[k]}) {what}: {s.n_nodes} nodes, {s.n_leaves} leaves, "
                f"{tree.n_infosets} information sets"
            ),
        )
    fig.tight_layout()
    return save_figure(fig, out_dir, "game_tree")
