"""Shared command line of the figure scripts in this folder."""

from __future__ import annotations

import argparse


def main(family: str | None = None) -> None:
    """Parse ``--out`` and ``--quick`` and make one family (or all when ``family`` is None)."""
    import matplotlib

    matplotlib.use("Agg")  # files only
    from lctgames.core.progress import ProgressBar
    from lctgames.figures import FAMILIES, make_all

    desc = FAMILIES[family] if family else "all paper figures"
    ap = argparse.ArgumentParser(description=f"Make {desc}.")
    ap.add_argument("--out", "-o", default="figures", help="output folder (default figures/)")
    ap.add_argument("--quick", action="store_true", help="small sizes, for checks")
    args = ap.parse_args()
    with ProgressBar("figures", unit="figure") as bar:  # drawn on a terminal only
        make_all(
            args.out,
            quick=args.quick,
            only=[family] if family else None,
            log=bar.write,
            progress=bar,
        )
