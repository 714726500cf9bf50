"""``lctgames figures``: regenerate every paper figure (PDF and PNG)."""

from __future__ import annotations

import argparse

from lctgames.cli import COMMANDS

HELP = COMMANDS["figures"]


def register(sub: argparse._SubParsersAction) -> None:
    from lctgames.figures import FAMILIES

    listing = "; ".join(f"{k}: {v}" for k, v in FAMILIES.items())
    p = sub.add_parser("figures", help=HELP, description=f"{HELP}. Families: {listing}.")
    p.add_argument("--out", "-o", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--quick", action="store_true", help="small sizes (seconds per family) for checks and CI"
    )
    p.add_argument(
        "--only",
        metavar="FAMILY",
        action="append",
        choices=list(FAMILIES),
        help="make only this family (repeatable)",
    )
    p.add_argument(
        "--progress",
        action="store_true",
        help="draw a progress bar in figures even when stderr is not a terminal",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import time

    import matplotlib

    matplotlib.use("Agg")  # files only: no window, and no display needed
    from lctgames.cli.outputs import plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.figures import make_all

    # every file of the run is staged in the folder and committed together at the end
    plan = plan_outputs("figures", folders={"--out": args.out})
    t0 = time.perf_counter()
    with ProgressBar("figures", True if args.progress else None, unit="figure") as bar:
        made = make_all(args.out, quick=args.quick, only=args.only, log=bar.write, progress=bar)
    plan.commit()
    n = sum(len(p) for p, _ in made.values())
    print(
        f"wrote {n} files for {len(made)} figure families to {args.out} "
        f"in {time.perf_counter() - t0:.1f} s"
    )
    return 0
