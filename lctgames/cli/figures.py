"""``lctgames figures``: regenerate every paper figure (PDF and PNG).

Each family's files are committed (moved into the output folder, all of them or none) as
soon as the family is done, so a run stopped later (Ctrl-C, SIGTERM, a crash) keeps every
family it finished, and ``--resume`` makes only the families whose files are missing.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from lctgames.cli import COMMANDS
from lctgames.cli.common import GameInput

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
        "--resume",
        action="store_true",
        help="keep the families whose files are all in DIR already (each family's files "
        "are written together when it is done, so an interrupted run leaves only whole "
        "families) and make the others; without it every family is made again",
    )
    p.add_argument(
        "--progress",
        action="store_true",
        help="draw a progress bar in figures even when stderr is not a terminal",
    )
    p.set_defaults(func=run)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


@contextlib.contextmanager
def _terminate_interrupts() -> Iterator[None]:
    """SIGTERM (a kill, a job's time limit) stops the run like Ctrl-C: the family being
    made is dropped with its staged files, the finished ones stay."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def run(args: argparse.Namespace) -> int:
    import time

    import matplotlib

    matplotlib.use("Agg")  # files only: no window, and no display needed
    from lctgames.cli.outputs import plan_outputs
    from lctgames.core.progress import ProgressBar
    from lctgames.figures import FAMILIES, make_all

    def family_plan(_family: str):
        # one plan per family: its files are staged, then committed when it is done
        return plan_outputs("figures", folders={"--out": args.out})

    only = list(dict.fromkeys(args.only or FAMILIES))
    t0 = time.perf_counter()
    with (
        _terminate_interrupts(),
        ProgressBar("figures", args.progress or None, unit="figure") as bar,
    ):
        made = make_all(
            args.out, quick=args.quick, only=only, log=bar.write, progress=bar,
            each=family_plan, resume=args.resume,
        )  # fmt: skip
    n = sum(len(p) for p, _ in made.values())
    kept = len(only) - len(made)
    print(
        f"wrote {n} files for {len(made)} figure families to {args.out} "
        f"in {time.perf_counter() - t0:.1f} s" + (f"; kept {kept} (--resume)" if kept else "")
    )
    return 0


# ----------------------------------------------------------------- equilibria --plot


def add_plot_option(p: argparse.ArgumentParser) -> None:
    """``--plot OUT.png`` of ``lctgames equilibria``."""
    p.add_argument(
        "--plot",
        default=None,
        metavar="OUT.png",
        help="draw the game as a heatmap with its equilibria marked (pure ones circled, "
        "symmetric mixed ones as bars) and, for an event log's -EI game, each cell's 95%% "
        "CI half-width (PNG, PDF or SVG)",
    )


def plan_game_plot(args: argparse.Namespace) -> None:
    """Check ``--plot`` before anything is computed: a figure type, a writable folder, not
    the input (the plan stages the file until the command succeeds)."""
    from lctgames.cli.outputs import FIGURE_SUFFIXES, plan_outputs

    plan_outputs(
        args.command, inputs={"INPUT": args.input}, files={"--plot": (args.plot, FIGURE_SUFFIXES)}
    )


def write_game_plot(args: argparse.Namespace, gi: GameInput, data: dict) -> None:
    """Draw ``--plot`` (if asked for) from a loaded game and the equilibria of the
    command's report (``data["equilibria"]``, as :meth:`EquilibriumSet.to_dict` wrote
    them), with :func:`lctgames.figures.game_heatmap.save_game_plot`."""
    if not args.plot:
        return
    import matplotlib

    matplotlib.use("Agg")  # a file only: no window, and no display needed
    from lctgames.equilibria.nash import Equilibrium
    from lctgames.figures.game_heatmap import save_game_plot

    game = gi.game
    rows, cols = list(game.methods), list(game.col_methods)
    eqs = [
        Equilibrium(
            p=np.asarray(e["p"], dtype=float),
            q=np.asarray(e["q"], dtype=float),
            payoffs=(e["payoffs"][0], e["payoffs"][1]),
            support=(
                tuple(rows.index(m) for m in e["support"][0]),
                tuple(cols.index(m) for m in e["support"][1]),
            ),
            symmetric=e["symmetric"],
            pure=e["pure"],
            ess=e["ess"],
            stability=e["stability"],
            regret=e["regret"],
        )
        for e in data["equilibria"]
    ]
    title = f"{game.name} ({Path(gi.source).name})" if game.name else Path(gi.source).name
    save_game_plot(args.plot, game, eqs, gi.cells, gi.kind, title)
    if not args.json:
        print(f"plot written to {args.plot}")
