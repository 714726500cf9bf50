"""Reproduce the shapes of thesis Figures 4.1–4.4 with the built-in foraging simulator.

Figure 4.1 (no resource limits): pucks delivered in 20 minutes against group size
(3 ... 100: the thesis's 3, 5, 15, 25, 35, 45 and 10, 60, 80, 100) for the fixed methods
noise, aggression, repel, for random selection (RND), EI learning and the ACIM baseline
(t:1,f:0), in the simulator's default world (15 m x 15 m, 40 pucks that reappear when
delivered: no ceiling, interference at large groups; ``--preset classic`` or ``slow`` for
the earlier worlds).  Per selector, Hamann's density-performance law Π(N) = a·N^b·e^(cN) is
fitted to the trials (:mod:`lctgames.experiments.density`): the table gives the best group size
N* = −b/c with its 95% bootstrap interval, the peak Π(N*), R² and the lack-of-fit test.
``--record FILE.json`` writes Figure 4.1's trials, fits and CPU time (README.md's density
sentences are rendered from ``docs/results/density_fig41.json`` with ``--render``).

Figures 4.2–4.4 (fuel limited; by default to the thesis's 500 cycles = 50 s of billed
motion, ``--fuel-limits 50,150`` adds a looser limit), under each fuel model of
``--fuel-models`` (default all three: ``motion``, ``coordinating``, ``distance``):
EI without and with fuel in its reward (w = 0.3), RND, ACIM(t:1,f:0) (trained as if fuel
were free) and ACIM(t:.7,f:.3), and the fixed methods; pucks delivered and dead robots,
at the thesis's group sizes (``--fuel-sizes``).  ACIM's table is trained off-line (RND
runs, unlimited fuel) before the sweep, once per fuel model (the model decides the fuel
each conflict reports).

Cells run through :func:`lctgames.experiments.foraging.group_sweep` (the sweep path,
:func:`lctgames.sweep.run_grid`) in worker processes; each cell has its own seed derived
from ``--seed`` and the cell's content (size, selector, world), so the results depend
neither on the number of workers nor on the order.  Each figure's cells are sweep records
in ``<out>/foraging_<figure>.jsonl``, written as each cell finishes: an interrupted run
resumes where it stopped (a progress bar shows the cells on a terminal); the tables go to
stdout and ``<out>/foraging_tables.md``.

Usage::

    python analysis/foraging_reproduction.py [--trials 20] [--minutes 20] \
        [--sizes 3,5,10,15,25,35,45,60,80,100] [--fuel-sizes 3,5,15,25,35,45] \
        [--fuel-models motion,coordinating,distance] [--workers 2] [--seed 0] \
        [--preset classic] [--skip-fuel] [--out analysis/out]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from lctgames.core.generated import fill_paragraphs, write_generated_section
from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressBar
from lctgames.experiments.density import fit_sweep_cells
from lctgames.experiments.foraging import group_sweep
from lctgames.sim.foraging import THESIS_FUEL_LIMIT, ForagingConfig, train_acim
from lctgames.sim.foraging.config import FUEL_MODELS, PRESETS
from lctgames.sweep import read_records

README = Path(__file__).resolve().parents[1] / "README.md"
SECTION = "density fit"
FIG41 = ("noise", "aggression", "repel", "rnd", "ei", "acim:1,0")
FIG42 = (
    "ei",
    "ei:0.3",
    "rnd",
    "acim:1,0",
    "acim:0.7,0.3",
    "noise",
    "aggression",
    "repel",
)
LABELS = {
    "ei": "EI (no fuel)",
    "ei:0.3": "EI (with fuel, w=.3)",
    "acim:1,0": "ACIM(t:1,f:0)",
    "acim:0.7,0.3": "ACIM(t:.7,f:.3)",
}


def _fmt(values) -> str:
    a = np.asarray(values, dtype=float)
    sd = a.std(ddof=1) if len(a) > 1 else 0.0
    return f"{a.mean():5.1f} ± {sd:4.1f}"


def table(results, fig: str, selectors, sizes, key: str) -> str:
    cells = {(r["selector"], r["size"]): r[key] for r in results if r["fig"] == fig}
    head = "| selector | " + " | ".join(str(s) for s in sizes) + " |"
    sep = "|---|" + "---|" * len(sizes)
    rows = [head, sep]
    for sel in selectors:
        vals = [_fmt(cells[(sel, s)]) if (sel, s) in cells else "" for s in sizes]
        rows.append(f"| {LABELS.get(sel, sel)} | " + " | ".join(vals) + " |")
    return "\n".join(rows)


def mean_of(results, fig, sel, size, key="delivered") -> float:
    for r in results:
        if r["fig"] == fig and r["selector"] == sel and r["size"] == size:
            return float(np.mean(r[key]))
    return float("nan")


def fuel_fig(limit: float, model: str) -> str:
    return f"4.2@{limit:g}/{model}"


def shape_checks(results, sizes, fuel_sizes, fuel_limits, models) -> list[str]:
    """Plain-language verdicts on the thesis's qualitative claims."""
    out = []
    fixed = ("noise", "aggression", "repel")
    # Fig 4.1: saturation or decline with group size
    for sel in FIG41:
        m = [mean_of(results, "4.1", sel, s) for s in sizes]
        if len(m) < 3 or any(np.isnan(m)):
            continue
        k = int(np.argmax(m))
        falls = bool(m[-1] < max(m) - 1.0)
        out.append(
            f"4.1 {sel}: peak {m[k]:.1f} pucks at {sizes[k]} robots, {m[-1]:.1f} at {sizes[-1]} -> "
            + ("falls after its peak" if falls else "keeps rising or saturates")
        )
    ei_ge_rnd = [
        mean_of(results, "4.1", "ei", s) >= mean_of(results, "4.1", "rnd", s) - 0.5 for s in sizes
    ]
    out.append(f"4.1 EI >= RND (within 0.5 puck) at {sum(ei_ge_rnd)} of {len(sizes)} group sizes")
    gaps = [
        max(mean_of(results, "4.1", f, s) for f in fixed) - mean_of(results, "4.1", "ei", s)
        for s in sizes
    ]
    out.append("4.1 best fixed method minus EI, by size: " + ", ".join(f"{g:+.1f}" for g in gaps))
    # Figs 4.2-4.4
    for model in models:
        for f in fuel_limits:
            fig = fuel_fig(f, model)
            for a, b in (
                ("ei:0.3", "rnd"),
                ("ei", "rnd"),
                ("acim:1,0", "rnd"),
                ("acim:0.7,0.3", "rnd"),
                ("ei:0.3", "acim:1,0"),
                ("acim:0.7,0.3", "acim:1,0"),
            ):
                wins = [
                    mean_of(results, fig, a, s) > mean_of(results, fig, b, s) for s in fuel_sizes
                ]
                out.append(
                    f"{fig} {a} delivers more than {b} at {sum(wins)} of {len(fuel_sizes)} sizes"
                )
            for sel in ("ei", "ei:0.3", "rnd", "acim:1,0", "acim:0.7,0.3"):
                d = [mean_of(results, fig, sel, s, "dead") for s in fuel_sizes]
                out.append(f"{fig} {sel}: dead robots by size {', '.join(f'{v:.1f}' for v in d)}")
    return out


def fit_table(results, fig: str, selectors, *, bootstrap: int, seed: int) -> str:
    """Per-selector fit of Π(N) = a·N^b·e^(cN) to a figure's trials: N*, peak, fit quality."""
    cells = {(r["size"], r["selector"]): r for r in results if r["fig"] == fig}
    fits = fit_sweep_cells(cells, "delivered", bootstrap=bootstrap, seed=seed, skip_bad=True)
    rows = [
        "| selector | N* (95% CI) | peak Π(N*) (95% CI) | b | c | R² (means) | lack of fit p |",
        "|---|---|---|---|---|---|---|",
    ]

    def ci(v, lo_hi):
        return f"{v:.1f} ({lo_hi[0]:.1f}–{lo_hi[1]:.1f})" if lo_hi is not None else f"{v:.1f}"

    for sel in selectors:
        if sel not in fits:
            rows.append(f"| {LABELS.get(sel, sel)} | no fit | | | | | |")
            continue
        ft = fits[sel]
        lof = ft.lack_of_fit
        star = ci(ft.n_star, ft.n_star_ci) + ("" if ft.n_star_in_range else " (outside sizes)")
        rows.append(
            f"| {LABELS.get(sel, sel)} | {star} | {ci(ft.peak, ft.peak_ci)} | "
            f"{ft.params['b']:.2f} | {ft.params['c']:.4f} | "
            f"{ft.r2_means:.3f} | {'' if lof is None else f'{lof.p_value:.2g}'} |"
        )
    return "\n".join(rows)


def fit_record(results, args, sizes, walls) -> dict:
    """Figure 4.1's trials, its fits and the sweep's times as JSON data (``--record``)."""
    cells = {(r["size"], r["selector"]): r for r in results if r["fig"] == "4.1"}
    fits = fit_sweep_cells(cells, "delivered", bootstrap=args.bootstrap, seed=args.seed)
    cpu = walls["4.1"][1]  # the cells' own CPU time: the same when the sweep resumed
    return {
        "trials": args.trials,
        "minutes": args.minutes,
        "sizes": list(sizes),
        "seed": args.seed,
        "bootstrap": args.bootstrap,
        "cpu_s": cpu,
        "delivered": {
            sel: {str(n): list(cells[n, sel]["delivered"]) for n in sizes} for sel in FIG41
        },  # fmt: skip
        "fits": {
            sel: {
                "n_star": ft.n_star,
                "n_star_ci": list(ft.n_star_ci) if ft.n_star_ci is not None else None,
                "r2": ft.r2_means,
            }
            for sel, ft in sorted(fits.items(), key=lambda kv: FIG41.index(kv[0]))
        },
    }


def _and(names: list[str]) -> str:
    return " and ".join([", ".join(names[:-1]), names[-1]]) if len(names) > 1 else "".join(names)


def record_from_sweep(path: Path, args) -> dict:
    """:func:`fit_record` of a finished Figure 4.1 sweep's records (``--from-records``)."""
    sizes = tuple(int(x) for x in args.sizes.split(","))
    results = [
        {**r["result"], "fig": "4.1", "selector": r["params"]["selector"],
         "size": r["params"]["size"]}
        for r in read_records(path)
        if r["params"]["trials"] == args.trials
    ]  # fmt: skip
    have = {(r["selector"], r["size"]) for r in results}
    missing = [(sel, n) for sel in FIG41 for n in sizes if (sel, n) not in have]
    if missing:
        raise SystemExit(f"{path}: {len(missing)} cells not finished, e.g. {missing[0]}")
    return fit_record(results, args, sizes, {"4.1": (None, sum(r["cpu"] for r in results))})


def render_section(record: dict) -> str:
    """README's generated sentences on the Figure 4.1 density fits, from ``--record``'s JSON."""
    names = {"rnd": "RND", "ei": "EI", "acim:1,0": "ACIM(t:1,f:0)"}
    fits = record["fits"]

    def star(sel):
        f = fits[sel]
        lo, hi = f["n_star_ci"]
        return f"{names.get(sel, sel)} {f['n_star']:.1f} ({lo:.1f}–{hi:.1f})"

    good = [s for s in fits if fits[s]["r2"] >= 0.99]
    poor = [s for s in fits if fits[s]["r2"] < 0.99]
    sizes = record["sizes"]
    r2 = ", ".join(f"{names.get(s, s)} {fits[s]['r2']:.3f}" for s in fits)
    return fill_paragraphs(
        f"Best group sizes N* = −b/c of Π(N) = a·N^b·e^(cN) in the default world "
        f"({record['trials']} trials of {record['minutes']:g} minutes at {sizes[0]}–{sizes[-1]} "
        f"robots, 95% bootstrap CIs of {record['bootstrap']} resamples; `python "
        f"analysis/foraging_reproduction.py --skip-fuel`): "
        + ", ".join(star(s) for s in fits)
        + f". R² of the fit to the group means: {r2}; the law fits "
        + (_and([names.get(s, s) for s in good]) or "none of them")
        + " (R² ≥ 0.99)"
        + (f" but not {_and([names.get(s, s) for s in poor])}" if poor else "")
        + f". That sweep ({len(sizes)} sizes × {len(fits)} selectors × {record['trials']} "
        f"trials) took {record['cpu_s']:.0f} s of CPU time (the sum over its cells)."
    )


def _slug(fig: str) -> str:
    """A figure's name as part of a file name (``4.2-4.4 motion 50`` -> ``4_2_4_4_motion_50``)."""
    return re.sub(r"[^A-Za-z0-9]+", "_", fig).strip("_")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--sizes", default="3,5,10,15,25,35,45,60,80,100", help="Fig 4.1 sizes")
    ap.add_argument("--fuel-sizes", default="3,5,15,25,35,45", help="group sizes of Figs 4.2-4.4")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--acim-trials", type=int, default=4, help="training trials per size")
    ap.add_argument(
        "--fuel-limits",
        default=f"{THESIS_FUEL_LIMIT:g}",
        help="fuel limits (s of billed motion) for Figs 4.2-4.4, comma-separated; "
        f"the thesis's 500 cycles are {THESIS_FUEL_LIMIT:g}",
    )
    ap.add_argument(
        "--fuel-models",
        default=",".join(FUEL_MODELS),
        help="fuel models of Figs 4.2-4.4, comma-separated (" + ", ".join(FUEL_MODELS) + ")",
    )
    ap.add_argument("--skip-fuel", action="store_true", help="only Figure 4.1")
    ap.add_argument("--skip-41", action="store_true", help="only Figures 4.2-4.4")
    ap.add_argument("--bootstrap", type=int, default=1000, help="replicates of the fits")
    ap.add_argument("--preset", choices=tuple(PRESETS), default="default", help="the world")
    ap.add_argument("--out", default="analysis/out")
    ap.add_argument("--record", metavar="FILE.json", help="write Figure 4.1's trials and fits")
    ap.add_argument(
        "--from-records",
        action="store_true",
        help="with --record: fit the finished Figure 4.1 cells in --out without running",
    )
    ap.add_argument(
        "--render", metavar="FILE.json", help="only render README.md's density sentences from it"
    )
    args = ap.parse_args(argv)
    if args.render:
        record = json.loads(Path(args.render).read_text(encoding="utf-8"))
        write_generated_section(README, SECTION, render_section(record))
        return
    if args.record and args.from_records:
        record = record_from_sweep(Path(args.out) / "foraging_4_1.jsonl", args)
        atomic_write_text(args.record, json.dumps(record, indent=1) + "\n")
        return
    sizes = tuple(int(s) for s in args.sizes.split(","))
    fuel_sizes = tuple(int(s) for s in args.fuel_sizes.split(","))
    fuel_limits = () if args.skip_fuel else tuple(float(f) for f in args.fuel_limits.split(","))
    models = () if args.skip_fuel else tuple(m.strip() for m in args.fuel_models.split(","))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()

    base = ForagingConfig.preset(args.preset, minutes=args.minutes)
    figs = [] if args.skip_41 else [("4.1", FIG41, np.inf, "motion", sizes)]
    figs += [(fuel_fig(f, m), FIG42, f, m, fuel_sizes) for m in models for f in fuel_limits]
    tables = {}  # fuel model -> (ACIM table, training sizes)
    for _, _, _, model, cell_sizes in figs:
        key = (model, cell_sizes)
        if key in tables:
            continue
        t0 = time.perf_counter()
        tables[key] = train_acim(
            replace(base, fuel_model=model),
            group_sizes=cell_sizes,
            trials=args.acim_trials,
            seed=np.random.SeedSequence([args.seed, 10**6]),
        )
        print(
            f"ACIM table ({model} fuel model) trained in {time.perf_counter() - t0:.1f} s "
            f"({int(tables[key].count.sum())} conflicts)",
            file=sys.stderr,
        )

    total = sum(len(sels) * len(cs) for _, sels, _, _, cs in figs)
    results = []
    walls = {}
    with ProgressBar("foraging cells", unit="cell") as bar:
        for fig, sels, fuel, model, cell_sizes in figs:
            base_done = len(results)
            t0 = time.perf_counter()
            cells = group_sweep(
                replace(base, fuel_limit=fuel, fuel_model=model),
                sels,
                cell_sizes,
                trials=args.trials,
                seed=args.seed,
                workers=args.workers,
                table=tables[model, cell_sizes],
                progress=lambda d, t, b=base_done: bar(b + d, total),
                out=out / f"foraging_{_slug(fig)}.jsonl",
            )
            walls[fig] = (time.perf_counter() - t0, sum(v["cpu"] for v in cells.values()))
            for selector in sels:
                for size in cell_sizes:
                    # the summary's own "selector" is the selector's label (acim(t:1,f:0))
                    summary = dict(cells[size, selector])
                    summary["selector_label"] = summary.pop("selector")
                    r = {"fig": fig, "selector": selector, "size": size, **summary}
                    results.append(r)
                    bar.write(
                        f"fig {fig} {selector:>14} n={size:3d}: "
                        f"{np.mean(r['delivered']):6.1f} pucks, "
                        f"{np.mean(r['dead']):5.1f} dead ({r['wall']:.1f} s)"
                    )
    wall = time.perf_counter() - t_start

    lines = [
        f"# Foraging reproduction ({args.trials} trials, {args.minutes:g} min, world "
        f"{args.preset}: arena {base.arena[0]:g} x {base.arena[1]:g} m, {base.n_pucks} pucks"
        f"{' (respawning)' if base.respawn else ''}, speed {base.speed:g} m/s, goal radius "
        f"{base.goal_radius:g} m; seed {args.seed}, wall {wall:.0f} s)",
        "",
        f"Sweep times ({args.workers} workers; wall on this machine, and the CPU time of all "
        "cells, which is what one idle core would take): "
        + ", ".join(f"{f} {w:.0f} s wall, {c:.0f} s CPU" for f, (w, c) in walls.items()),
        "",
    ]
    for (model, trained_on), acim in tables.items():
        best_t = [acim.methods[i] for i in np.argmin(acim.ccc(1, 0), axis=0)]
        best_tf = [acim.methods[i] for i in np.argmin(acim.ccc(0.7, 0.3), axis=0)]
        ratio = ", ".join(
            f"{m} {np.sum(acim.fuel[j] * acim.count[j]) / np.sum(acim.time[j] * acim.count[j]):.2f}"
            for j, m in enumerate(acim.methods)
        )
        lines += [
            f"ACIM table, {model} fuel model, trained at sizes "
            f"{','.join(map(str, trained_on))}: fuel per second of active time {ratio}; "
            "lowest-CCC method by density bin (0..): t:1,f:0 -> " + ", ".join(best_t),
            "",
            "t:.7,f:.3 -> " + ", ".join(best_tf),
            "",
        ]
    if not args.skip_41:
        lines += [
            "## Figure 4.1: pucks delivered, unlimited fuel (mean ± sd over trials)",
            "",
            table(results, "4.1", FIG41, sizes, "delivered"),
            "",
            "## Figure 4.1: density-performance fit Π(N) = a·N^b·e^(cN) per selector",
            "",
            fit_table(results, "4.1", FIG41, bootstrap=args.bootstrap, seed=args.seed),
            "",
            f"## Figure 4.6 analogue: pucks delivered in the first {args.minutes / 2:g} min, "
            "unlimited fuel",
            "",
            table(results, "4.1", FIG41, sizes, "delivered_half"),
            "",
        ]
    for model in models:
        for f in fuel_limits:
            fig = fuel_fig(f, model)
            lines += [
                f"## Figures 4.2/4.3: pucks delivered, fuel limited to {f:g} s of billed "
                f"motion ({10 * f:g} TeamBots cycles), {model} fuel model",
                "",
                table(results, fig, FIG42, fuel_sizes, "delivered"),
                "",
                f"## Figure 4.7 analogue: pucks in the first {args.minutes / 2:g} min, "
                f"fuel limited to {f:g} s, {model} fuel model",
                "",
                table(results, fig, FIG42, fuel_sizes, "delivered_half"),
                "",
                f"## Figure 4.4: dead robots at the end, fuel limited to {f:g} s, {model} "
                "fuel model",
                "",
                table(results, fig, FIG42, fuel_sizes, "dead"),
                "",
            ]
    lines += ["## Shape checks", ""]
    lines += [f"- {s}" for s in shape_checks(results, sizes, fuel_sizes, fuel_limits, models)]
    text = "\n".join(lines) + "\n"
    atomic_write_text(out / "foraging_tables.md", text)
    if args.record and not args.skip_41:
        record = fit_record(results, args, sizes, walls)
        atomic_write_text(args.record, json.dumps(record, indent=1) + "\n")
    print(text)


if __name__ == "__main__":
    main()
