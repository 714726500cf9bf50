"""``lctgames fit-density``: fit Hamann's Π(N) = a·N^b·e^(cN) to sweep results per series."""

from __future__ import annotations

import argparse
import io
import math
import os
import textwrap
from pathlib import Path

from lctgames.cli import COMMANDS, types
from lctgames.cli.common import input_file, print_json
from lctgames.cli.outputs import plan_outputs
from lctgames.core import budget
from lctgames.core.io import atomic_write_bytes
from lctgames.core.progress import ProgressBar
from lctgames.errors import LctInputError
from lctgames.experiments.density import (
    LEVEL,
    MODEL,
    fit_density_series,
    min_replicates,
    read_density,
)

HELP = COMMANDS["fit-density"]

DESCRIPTION = (
    HELP + " (Hamann's swarm calculus, ANTS 2012; Swarm Intelligence 7, 2013), by bounded "
    "nonlinear least squares (a > 0, b > 0, c < 0) over all trials. Prints per series the "
    "parameters and the best group size N* = -b/c with percentile bootstrap intervals "
    "(trials resampled within each group size), R^2 over the group means and over the "
    "trials, the RMSE and a lack-of-fit F test. RESULTS is a sweep output (.jsonl: records "
    "of a forage or maze sweep; a record's list of per-trial values gives one observation "
    "per trial) or a CSV file with a header and columns series,size,value (one row per "
    "trial)."
)

EPILOG = """\
defaults of the fields:
  forage sweep   --size params.agents  --value result.delivered  --series params.selector
  maze sweep     --size params.agents  --value result.goals      --series params.selector
  CSV file       --size size    --value value      --series series (if present)
A field NAME of a sweep record is looked up as params.NAME or result.NAME (or give the
dotted name). Sweep axes other than the size and the series (e.g. minutes) split the series.
"""

PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fit-density",
        help=HELP,
        description=textwrap.fill(DESCRIPTION, 88),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("results", metavar="RESULTS", help="sweep records (.jsonl) or a CSV file")
    p.add_argument("--size", metavar="FIELD", help="group-size field (see below)")
    p.add_argument("--value", metavar="FIELD", help="performance field (see below)")
    p.add_argument(
        "--series",
        metavar="FIELD",
        help="field naming the series (comma-separated for several; '' for one series)",
    )
    p.add_argument("--offset", action="store_true", help="fit an additive offset d as well")
    p.add_argument(
        "--bootstrap",
        type=types.non_negative_int,
        default=1000,
        metavar="B",
        help="bootstrap replicates for the intervals (default 1000; 0: point fit only)",
    )
    p.add_argument(
        "--level",
        type=types.option(LEVEL),
        default=0.95,
        help="confidence level in (0, 1) (default 0.95)",
    )
    p.add_argument("--seed", type=types.seed, default=0, help="bootstrap seed >= 0 (default 0)")
    p.add_argument("--json", action="store_true", help="print the fits as JSON")
    p.add_argument(
        "--plot",
        metavar="OUT.png",
        help="write the fits over the data and their residuals (.png, .pdf or .svg)",
    )
    p.add_argument("--progress", action="store_true", help="progress bar even if not a TTY")
    p.set_defaults(func=run)


def _check_plot(path: str | None) -> None:
    if path is None:
        return
    p = Path(path)
    if p.suffix.lower() not in PLOT_SUFFIXES:
        raise LctInputError(f"--plot {path}: expected a {', '.join(PLOT_SUFFIXES)} file")
    if not os.path.isdir(p.parent or "."):
        raise LctInputError(f"--plot {path}: folder {p.parent} does not exist")


def _g(x: float | None) -> str:
    if x is None or math.isnan(x):
        return "-"
    return f"{x:.3g}"


def _r2(x) -> str:
    return "-" if x is None else f"{x:.3f}"


def _with_ci(x, ci) -> str:
    return _g(x) if ci is None else f"{_g(x)} [{_g(ci[0])}, {_g(ci[1])}]"


def _table(rows: list[list[str]]) -> str:
    widths = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _plot(fits, data, path: str) -> None:
    # matplotlib: imported only when --plot asks for a figure
    from lctgames.figures.plotting import density_fit_figure, paper_style

    with paper_style():
        import matplotlib.pyplot as plt

        fig = density_fit_figure(
            fits,
            xlabel=data.size_field.removeprefix("params."),
            ylabel=data.value_field.removeprefix("result."),
        )
        buf = io.BytesIO()
        fig.savefig(buf, format=Path(path).suffix.lstrip(".").lower())
        plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def run(args: argparse.Namespace) -> int:
    _check_plot(args.plot)
    plan_outputs(
        "fit-density",
        inputs={"RESULTS": args.results},
        files={"--plot": (args.plot, PLOT_SUFFIXES)},
    )
    series = args.series
    if series is not None and "," in series:
        series = [s.strip() for s in series.split(",") if s.strip()]
    results = input_file(args.results, "sweep output or CSV file")
    data = read_density(results, size=args.size, value=args.value, series=series)
    opts = budget.options("bootstrap")
    budget.bootstrap(args.bootstrap, len(data), len(data.series_names), opts).require()
    with ProgressBar("bootstrap", True if args.progress else None, unit="fit") as bar:
        fits = fit_density_series(
            data,
            offset=args.offset,
            bootstrap=args.bootstrap,
            level=args.level,
            seed=args.seed,
            progress=bar,
        )
    if args.plot:
        _plot(fits, data, args.plot)
    model = MODEL + (" + d" if args.offset else "")
    if args.json:
        print_json(
            {
                "source": data.source,
                "size_field": data.size_field,
                "value_field": data.value_field,
                "series_field": data.series_field,
                "notes": list(data.notes),
                "model": model,
                "offset": args.offset,
                "bootstrap": args.bootstrap,
                "level": args.level,
                "seed": args.seed,
                "plot": args.plot,
                "fits": [f.to_dict() for f in fits.values()],
            }
        )
        return 0
    by = f" by {data.series_field}" if data.series_field else ""
    print(
        f"lctgames fit-density: {data.source}: {data.value_field} against "
        f"{data.size_field}{by}; {len(data)} trials"
    )
    for note in data.notes:
        print(f"note: {note}")
    need = min_replicates(args.level)
    if not args.bootstrap:
        boot = "no bootstrap (--bootstrap 0): point estimates only"
    elif args.bootstrap < need:
        boot = (
            f"B = {args.bootstrap} bootstrap replicate(s) are too few for {args.level:.0%} "
            f"intervals (at least {need}: each tail needs one): point estimates only"
        )
    else:
        boot = (
            f"{args.level:.0%} percentile bootstrap intervals over trials within sizes, "
            f"B = {args.bootstrap}, seed {args.seed}"
        )
    print(f"model Pi(N) = {model}; {boot}\n")
    names = ["a", "b", "c"] + (["d"] if args.offset else [])
    head = ["series", "sizes", "trials", *names, "N*", "R2 means", "R2 trials"]
    rows = [head]
    for f in fits.values():
        ci = f.ci or {}
        star = _with_ci(f.n_star, f.n_star_ci)
        if f.flat:
            star = "no peak (equal means)"
        elif f.at_bounds == ("b", "c"):
            star = "no peak (b, c at 0)"
        elif "c" in f.at_bounds:
            star = "not identified (c at 0)"
        elif not f.n_star_in_range:
            star += " (outside sizes)"
        rows.append(
            [
                f.series,
                f"{len(f.group_sizes)} ({_g(f.group_sizes[0])}-{_g(f.group_sizes[-1])})",
                str(len(f.values)),
                *(_with_ci(f.params[k], ci.get(k)) for k in names),
                star,
                _r2(f.r2_means),
                _r2(f.r2),
            ]
        )
    print(_table(rows))
    rows = [["series", "peak Pi(N*)", "RMSE", "lack of fit", "max |z|", "at bound", "failed"]]
    for f in fits.values():
        lof = f.lack_of_fit
        lof_text = (
            "-"
            if lof is None
            else f"F({lof.df_lof},{lof.df_pe}) = {_g(lof.f)}, p = {_g(lof.p_value)}"
        )
        rows.append(
            [
                f.series,
                _with_ci(f.peak, f.peak_ci),
                _g(f.rmse),
                lof_text,
                _g(f.max_abs_z),
                ",".join(f.at_bounds) or "-",
                f"{f.boot_failed}/{f.bootstrap}" if f.bootstrap else "-",
            ]
        )
    print("\n" + _table(rows))
    flat = [f.series for f in fits.values() if f.flat]
    if flat:
        print(
            f"\nno peak for {', '.join(flat)}: the group means are all equal, performance does "
            "not vary with the group size in these data (N* and the peak are undefined)"
        )
    few = [
        f"{f.series} ({f.bootstrap - f.boot_failed} of {f.bootstrap})"
        for f in fits.values()
        if f.ci is None and f.bootstrap >= need
    ]
    if few:
        print(
            f"\ntoo few bootstrap refits converged for {args.level:.0%} intervals (at least "
            f"{need}) for {', '.join(few)}: no intervals"
        )
    bounded = [f.series for f in fits.values() if "c" in f.at_bounds and not f.flat]
    if bounded:
        print(
            f"\nc reached its bound 0 for {', '.join(bounded)}: no interference detected in "
            "the measured sizes, N* is not identified"
        )
    misfit = [
        f.series
        for f in fits.values()
        if f.lack_of_fit is not None and f.lack_of_fit.p_value < 0.01
    ]
    if misfit:
        print(
            f"\nlack of fit p < 0.01 for {', '.join(misfit)}: the curve misses the group means "
            "by more than the trial noise explains (see the residuals)"
        )
    if args.plot:
        print(f"\nplot written to {args.plot}")
    return 0
