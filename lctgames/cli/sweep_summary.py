"""``lctgames sweep summarize RESULTS``: means and 95% CIs per grid cell of a sweep's output.

Not a command of its own: :mod:`lctgames.cli.sweep` adds these options to the ``sweep``
parser (:func:`add_options`) and hands the run here when its first argument is the word
``summarize`` (:data:`WORD`), so that ``lctgames sweep CONFIG`` keeps working as before.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from lctgames.cli.common import input_file, print_json
from lctgames.cli.outputs import JSONL_SUFFIXES
from lctgames.cli.types import name_list
from lctgames.errors import LctInputError
from lctgames.sweep.summary import summarize_sweep

#: The first argument of ``lctgames sweep`` that asks for a summary instead of a run.
WORD = "summarize"
_OWN = {"results": "RESULTS", "fields": "--fields", "by": "--by", "json": "--json"}

USAGE = (
    "%(prog)s [-h] CONFIG [--out PATH] [--workers N] [--scheduler ADDRESS] [--dry-run] "
    "[--allow-code] [--progress]\n"
    f"       %(prog)s {WORD} RESULTS [--fields F,...] [--by P,...] [--json]"
)

DESCRIPTION = (
    f"'%(prog)s {WORD} RESULTS' prints the mean and Student-t 95%% confidence interval of "
    "every numeric result field per grid cell (records with the same parameters). The "
    "unit of replication is the run for a number and the trial for a per-trial list "
    "(the trials of a cell's runs pooled); the fields that echo the configuration "
    "(agents, trials, seed ...) are left out unless --fields names them."
)


def add_options(p: argparse.ArgumentParser) -> None:
    """Add RESULTS and the summary options to the ``sweep`` parser (call it last: the
    options already there are the run's, refused with ``summarize``)."""
    run_options = [
        (a.dest, a.option_strings[0], a.default)
        for a in p._actions
        if a.option_strings and a.dest != "help"
    ]
    p.add_argument(
        "results",
        nargs="?",
        metavar="RESULTS",
        help=f"after '{WORD}': a sweep's JSON Lines output (.jsonl)",
    )
    g = p.add_argument_group(f"summary options ({p.prog} {WORD} RESULTS)")
    g.add_argument(
        "--fields",
        type=name_list,
        metavar="F,...",
        help="result fields to summarise (a table's name selects its entries, e.g. "
        "method_share; wall_time is the run's time); default: every numeric field and "
        "per-trial list except configuration echoes",
    )
    g.add_argument(
        "--by",
        type=name_list,
        metavar="P,...",
        help="group by these parameters, pooling over the others (default: every parameter "
        "that varies, i.e. one cell per grid point)",
    )
    g.add_argument(
        "--json", action="store_true", default=None, help="print JSON instead of a table"
    )
    p.set_defaults(_run_options=run_options)


def refuse_summary_options(args: argparse.Namespace) -> None:
    """In a run (``sweep CONFIG``): refuse RESULTS and the summary options."""
    for dest, name in _OWN.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        if dest == "results":
            raise LctInputError(
                f"unexpected argument {value!r}: a sweep runs one CONFIG (to summarise a "
                f"sweep's output: lctgames sweep {WORD} RESULTS)"
            )
        raise LctInputError(f"{name} applies to 'lctgames sweep {WORD} RESULTS'")


def run(args: argparse.Namespace) -> int:
    """``lctgames sweep summarize RESULTS``: print the summary; exit status 0."""
    for dest, flag, default in getattr(args, "_run_options", []):
        if getattr(args, dest, default) != default:
            raise LctInputError(f"{flag} applies to running a sweep, not to '{WORD}'")
    if args.results is None:
        raise LctInputError(f"{WORD} needs RESULTS: a sweep's JSON Lines output (.jsonl)")
    path = input_file(args.results, "sweep output (JSON Lines)")
    if Path(path).suffix.lower() not in JSONL_SUFFIXES:
        raise LctInputError(
            f"{path}: expected a sweep's JSON Lines output ({', '.join(JSONL_SUFFIXES)}), "
            f"got {Path(path).suffix or 'no suffix'}"
        )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        summary = summarize_sweep(path, fields=args.fields, by=args.by)
    for w in caught:  # a truncated last line (a sweep still running or killed)
        print(f"lctgames sweep {WORD}: warning: {w.message}", file=sys.stderr)
    if args.json:
        print_json(summary.to_dict())
    else:
        print(summary.table())
    return 0
