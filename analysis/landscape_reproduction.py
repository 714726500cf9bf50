"""The world's own game, at full size: the landscapes behind docs/population-game.md.

Usage::

    python analysis/landscape_reproduction.py [--workers 2] [--only forage|maze] [--render]

Runs two landscapes through ``lctgames.experiments.landscape`` (resumable: the mixes' records
are kept in ``analysis/out/``), analyses them with the single-state EI learner (thesis
Algorithm 1), runs those learners in the same world, and writes each analysis as JSON to
``docs/results/`` (the ``lctgames landscape --json`` format):

- ``landscape_forage25.json``: the default foraging world at 25 robots (the group size of
  notebook 1's mismatch), 20-minute trials, lattice step 0.25, 5 trials per mix, 10 trials
  of the learners, the prediction on 8 bootstrap refits of the payoffs;
- ``landscape_maze_two.json``: the maze's map ``two`` with 10 agents and the grid methods
  wait:5, aside:2, back:3, 1000 steps, the same lattice and trials.

It then renders the generated part of ``docs/population-game.md`` from those files
(``--render`` renders from the files already there, without running anything);
``tests/test_landscape_docs.py`` checks that the page says what the files say.
About an hour on two shared cores, most of it the foraging mixes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lctgames.core.generated import write_generated_section
from lctgames.experiments.landscape import learned_landing, run_landscape
from lctgames.sim.foraging import ForagingConfig
from lctgames.sim.maze import MazeConfig
from lctgames.sim.selectors import parse_selector

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
PAGE = ROOT / "docs" / "population-game.md"
SECTION = "landscape results"

RUNS = {
    "forage": {
        "file": "landscape_forage25.json",
        "config": ForagingConfig(n_agents=25, minutes=20.0),
        "title": "Foraging, default world, 25 robots, 20-minute trials",
    },
    "maze": {
        "file": "landscape_maze_two.json",
        "config": MazeConfig(maze="two", n_agents=10, steps=1000, methods="wait:5,aside:2,back:3"),
        "title": "Maze, map two, 10 agents, 1000 steps, methods wait:5, aside:2, back:3",
    },
}


def run(name: str, workers: int) -> dict:
    spec = RUNS[name]
    config = spec["config"]
    out = ROOT / "analysis" / "out" / f"landscape_{name}.jsonl"
    out.parent.mkdir(parents=True, exist_ok=True)
    land = run_landscape(name, config, step=0.25, trials=5, seed=0, workers=workers, out=out,
                         log=print)  # fmt: skip
    labels = land.methods
    learner = parse_selector("ei", name, methods=labels)
    an = land.analyse(weight=learner.weight, learner=learner, seed=0, prediction_refits=8)
    an = an.with_learned(learned_landing(name, config, "ei", trials=10, seed=0))
    d = an.to_dict()
    d["title"] = spec["title"]
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / spec["file"]).write_text(json.dumps(d, indent=1) + "\n", encoding="utf-8")
    return d


def _mix(methods, x) -> str:
    return ", ".join(f"{m} {v:.2f}" for m, v in zip(methods, x, strict=True))


def render_section(results: list[dict]) -> str:
    """The generated part of docs/population-game.md, from the analyses' JSON."""
    lines = []
    for d in results:
        m = d["methods"]
        lines.append(f"### {d['title']}\n")
        lines.append(
            f"{len(d['points'])} mixes (step {d['step']:g}) x {d['trials']} trials, EI cost "
            f"weight {d['weight']:g}; learners: {d['learner']} (thesis Algorithm 1), "
            f"{d['learned']['trials']} trials.\n"
        )
        lines.append("| quantity | mix | note |\n|---|---|---|")
        for e in d["equilibria"]:
            row = (
                "population-game equilibrium",
                _mix(m, e["mix"]),
                f"{e['stability']}, {e['note']}",
            )
            lines.append("| " + " | ".join(row) + " |")
        for e in d["self_consistent"]:
            row = ("self-consistent mix (its own pairwise game)", _mix(m, e["mix"]), e["note"])
            lines.append("| " + " | ".join(row) + " |")
        p = d["predicted"]
        if p and p["mix"]:
            fit = d.get("prediction_fit_ci")
            note = "Monte Carlo interval ±" + f"{max(b - a for a, b in p['ci']) / 2:.3f}"
            if fit:
                note += "; over refits of the payoffs: " + ", ".join(
                    f"[{a:.2f}, {b:.2f}]" for a, b in fit
                )
            lines.append(f"| predicted landing of {d['learner']} | {_mix(m, p['mix'])} | {note} |")
        L = d["learned"]
        lines.append(
            f"| learned landing | {_mix(m, L['mix'])} | 95% t-interval over trials: "
            + ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in L["ci"])
            + " |"
        )
        tv = d["tv_learned_predicted"]
        lines.append("")
        lines.append(
            f"TV distance between the learned and the predicted landing: {tv:.3f}; between "
            "the learned landing and each population-game equilibrium: "
            + ", ".join(f"{t:.3f}" for t in L["tv_to_equilibria"])
            + ".\n"
        )
        outs = [(pt["mix"], pt["output"]["mean"]) for pt in d["points"] if pt["output"]]
        if outs:
            best = max(outs, key=lambda t: t[1])
            worst = min(outs, key=lambda t: t[1])
            name = d.get("output_name") or "output"
            lines.append(
                f"The world's output ({name} per trial) is highest at the mix {_mix(m, best[0])} "
                f"({best[1]:.1f}) and lowest at {_mix(m, worst[0])} ({worst[1]:.1f}).\n"
            )
    return "\n".join(lines).rstrip() + "\n"


def render_page(results: list[dict]) -> None:
    write_generated_section(PAGE, SECTION, render_section(results))


def load_results() -> list[dict]:
    return [
        json.loads((RESULTS / spec["file"]).read_text(encoding="utf-8")) for spec in RUNS.values()
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", choices=sorted(RUNS))
    ap.add_argument("--render", action="store_true", help="only render the page from docs/results/")
    args = ap.parse_args(argv)
    if not args.render:
        for name in RUNS:
            if args.only in (None, name):
                run(name, args.workers)
    render_page(load_results())
    return 0


if __name__ == "__main__":
    sys.exit(main())
