"""Gambit interoperability: .nfg and .efg files, and cross-checks with pygambit's solvers.

The package has one module per concern, in import order; this face re-exports their
public names, so ``from lctgames.gambit import read_nfg, write_efg`` works:

- :mod:`~lctgames.gambit.text`: the text layer both formats share (tokens with line
  numbers for errors, numbers, quoting, the common header);
- :mod:`~lctgames.gambit.nfg`: .nfg files, strategic games (:func:`nfg_text`,
  :func:`write_nfg`, :func:`parse_nfg`, :func:`read_nfg`, :func:`unique_labels`);
- :mod:`~lctgames.gambit.efg`: .efg files, extensive games as
  :class:`~lctgames.extensive.GameTree` (:func:`efg_text`, :func:`write_efg`,
  :func:`parse_efg`, :func:`read_efg`);
- :mod:`~lctgames.gambit.bridge`: pygambit (optional, the ``gambit`` extra):
  :func:`to_pygambit`, :func:`gambit_equilibria`, :func:`compare_with_gambit`
  (:class:`GambitComparison`).

The readers and writers implement Gambit's documented text formats directly (no pygambit
needed).  Malformed files raise :class:`~lctgames.errors.GameFileError` naming the file,
the line and what is wrong.

References
----------
Gambit documentation, "The extensive game (.efg) file format" and "The strategic game
(.nfg) file format"; McKelvey, McLennan & Turocy, Gambit.
"""

from __future__ import annotations

from lctgames.gambit.bridge import (
    GambitComparison,
    compare_with_gambit,
    gambit_equilibria,
    to_pygambit,
)
from lctgames.gambit.efg import efg_text, parse_efg, read_efg, write_efg
from lctgames.gambit.nfg import nfg_text, parse_nfg, read_nfg, unique_labels, write_nfg

__all__ = [
    "nfg_text",
    "write_nfg",
    "read_nfg",
    "parse_nfg",
    "unique_labels",
    "efg_text",
    "write_efg",
    "read_efg",
    "parse_efg",
    "to_pygambit",
    "gambit_equilibria",
    "compare_with_gambit",
    "GambitComparison",
]
