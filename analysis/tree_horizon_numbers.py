"""The demo-data numbers of docs/tree-horizon.md, measured.

Usage::

    python analysis/tree_horizon_numbers.py            # measure, write the JSON, render the page
    python analysis/tree_horizon_numbers.py --render   # render from docs/results/ only

Builds the stationary cycle model of ``lctgames demo``'s event log (seed 0) as ``lctgames
tree`` does (:func:`lctgames.extensive.cycle_model.model_from_events`, weight 1, identity
gain), reads its shortest and longest mean cycle, the largest number of conflicts k_max
whose tree stays under the default node limit, builds the tree at T = k_max × shortest
cycle, and runs the Assumption-1 reduction check at a few horizons and at the log's own
horizon (path simulation).  Writes ``docs/results/tree_horizon.json`` and renders the
generated sections of ``docs/tree-horizon.md``; ``tests/test_doc_numbers.py`` checks that
the page says what the file says.  Takes seconds.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from lctgames.core.generated import fill_paragraphs, write_generated_section
from lctgames.core.io import atomic_write_text
from lctgames.errors import TreeTooLargeError
from lctgames.events import cell_stats
from lctgames.experiments.foraging import default_demo_events
from lctgames.extensive.cycle_model import model_from_events
from lctgames.extensive.lct_tree import build_tree
from lctgames.extensive.reduction import reduction_check

ROOT = Path(__file__).resolve().parents[1]
RESULT = ROOT / "docs" / "results" / "tree_horizon.json"
PAGE = ROOT / "docs" / "tree-horizon.md"
MAX_NODES = 2_000_000  # lctgames tree's default --max-nodes
SHORT_HORIZONS = (12.0,)


def tree_nodes(n_methods: int, conflicts: int) -> int:
    """Nodes of a full LCT tree of ``conflicts`` conflicts: 2k levels of |M|-way choices."""
    return sum(n_methods**d for d in range(2 * conflicts + 1))


def largest_conflicts(n_methods: int, max_nodes: int = MAX_NODES) -> int:
    """The largest k whose full tree has at most ``max_nodes`` nodes."""
    k = 0
    while tree_nodes(n_methods, k + 1) <= max_nodes:
        k += 1
    return k


def measure(seed: int = 0) -> dict:
    """The demo log's numbers for docs/tree-horizon.md (see the module docstring)."""
    log = default_demo_events(seed=seed)
    model = model_from_events(log, weight=1.0)
    cycles = model.cycle_length[0]
    shortest, longest = float(cycles.min()), float(cycles.max())
    n = len(model.methods)
    k_max = largest_conflicts(n)
    t_tree = math.floor(k_max * shortest)
    t_over = math.ceil((k_max + 1) * shortest)
    tree = build_tree(model, t_tree, max_nodes=MAX_NODES)
    try:
        build_tree(model, t_over, max_nodes=MAX_NODES)
        over_refused = False
    except TreeTooLargeError:
        over_refused = True
    relative = {}
    for T in (*SHORT_HORIZONS, float(t_tree)):
        built = tree if T == t_tree else build_tree(model, T)
        relative[f"{T:g}"] = reduction_check(model, T, tree=built).relative_difference
    horizon = float(cell_stats(log).horizon)
    rep = reduction_check(model, horizon)
    repel = model.methods.index("repel")

    def repel_shares(eqs) -> list[float]:
        return sorted(float(e.p[repel]) for e in eqs if 0 < e.p[repel] < 1)

    return {
        "seed": seed,
        "methods": list(model.methods),
        "events": len(log),
        "shortest_cycle": shortest,
        "longest_cycle": longest,
        "k_max": k_max,
        "max_nodes": MAX_NODES,
        "t_tree": t_tree,
        "tree_nodes": int(tree.summary().n_nodes),
        "t_over": t_over,
        "t_over_refused": over_refused,
        "relative_difference": relative,
        "log_horizon": horizon,
        "log_horizon_relative_difference": rep.relative_difference,
        "log_horizon_same_pure": sorted(rep.pure_tree) == sorted(rep.pure_reduced),
        "log_horizon_equilibria_changed": bool(rep.equilibria_changed),
        "log_horizon_repel_reduced": repel_shares(rep.unmatched_reduced),
        "log_horizon_repel_tree": repel_shares(rep.unmatched_tree),
    }


def render_sections(d: dict) -> dict[str, str]:
    """The generated sections of docs/tree-horizon.md, by name, from :func:`measure`'s dict."""
    rel = d["relative_difference"]
    short = ", ".join(f"{v:.2g} at T = {t}" for t, v in rel.items())
    over = (
        f"while `--horizon {d['t_over']}` would exceed the limit"
        if d["t_over_refused"]
        else f"and `--horizon {d['t_over']}` would still fit"
    )
    shift = ""
    if d["log_horizon_repel_reduced"] and d["log_horizon_repel_tree"]:
        shift = (
            ", and a mixed equilibrium that moves from repel "
            + "/".join(f"{x:.3f}" for x in d["log_horizon_repel_reduced"])
            + " (K·u) to "
            + "/".join(f"{x:.3f}" for x in d["log_horizon_repel_tree"])
            + " (tree)"
        )
    pure = "the same" if d["log_horizon_same_pure"] else "different"
    T = f"{d['log_horizon']:g}"
    sections = {
        "tree demo horizon": (
            f"For `lctgames demo --out demo.csv` ({len(d['methods'])} methods; mean cycles "
            f"{d['shortest_cycle']:.1f}–{d['longest_cycle']:.1f} s), k_max = {d['k_max']} gives "
            f"T ≤ {d['t_tree']} s: the tree of horizon {d['t_tree']} has {d['tree_nodes']:,} "
            f"nodes, {over}."
        ),
        "tree demo truncation": (
            f"On the demo data the relative difference is {short}, against "
            f"{d['log_horizon_relative_difference']:.2g} at the task's real horizon of {T} s."
        ),
        "tree demo task horizon": (
            f"At T = {T} the demo data give a relative difference of "
            f"{d['log_horizon_relative_difference']:.2g}, {pure} pure equilibria{shift}; the "
            "report says "
            + (
                '"EQUILIBRIA CHANGE".'
                if d["log_horizon_equilibria_changed"]
                else '"equilibria unchanged by the reduction".'
            )  # fmt: skip
        ),
    }
    return {name: fill_paragraphs(body) for name, body in sections.items()}


def render_page(d: dict) -> None:
    for name, body in render_sections(d).items():
        write_generated_section(PAGE, name, body)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--render", action="store_true", help="only render from docs/results/")
    args = ap.parse_args(argv)
    if args.render:
        d = json.loads(RESULT.read_text(encoding="utf-8"))
    else:
        d = measure()
        RESULT.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(RESULT, json.dumps(d, indent=1) + "\n")
    render_page(d)
    return 0


if __name__ == "__main__":
    sys.exit(main())
