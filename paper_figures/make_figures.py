"""Regenerate the paper's figures: ``python paper_figures/make_figures.py [--out DIR] [...]``.

The one entry point of this folder: it runs ``lctgames figures`` (default output folder
``figures/``), so the options are that command's (``--quick``, ``--only FAMILY``,
``--progress``; ``--help`` lists the families).  The figure code lives in
:mod:`lctgames.figures`, so the installed ``lctgames figures`` works outside a checkout too.
"""

import sys

from lctgames.cli import main

if __name__ == "__main__":
    args = sys.argv[1:]
    if not any(a in ("--out", "-o", "-h", "--help") or a.startswith("--out=") for a in args):
        args = ["--out", "figures", *args]
    sys.exit(main(["figures", *args]))
