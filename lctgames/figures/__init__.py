"""Paper figures: one module per figure family, each with ``make(out_dir, quick)``.

``make(out_dir, quick)`` computes its data (small sizes when ``quick``), draws in the
paper style and returns the paths it wrote (PDF and PNG per figure).  Each module's
``FIGURES`` maps the file stem of every figure it writes to its caption (what the figure
shows and what its bands or error bars are); :func:`figure_captions` collects them, and
``docs/figures.md`` lists the same figures.  ``lctgames figures`` (and
``paper_figures/make_figures.py``, which runs it) call :func:`make_all`.
"""

from __future__ import annotations

import contextlib
import importlib
import time
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from pathlib import Path

from lctgames.core.progress import ProgressCallback

__all__ = ["FAMILIES", "figure_captions", "family_files", "make_family", "make_all"]

#: Figure family -> one-line description (the module is ``lctgames.figures.<family>``).
FAMILIES = {
    "game_heatmap": "the -EI matrix measured from data as a heatmap, equilibria marked",
    "game_tree": "a small LCT game tree with information sets (thesis Figure 5.1 style)",
    "population": "population-mix trajectories with 95% bands against the mean dynamics",
    "convergence_map": "Hawk-Dove landing point vs rho (Q) and tau (SFP), prediction band, ESS",
    "foraging": "pucks vs group size per selector (Fig. 4.1), fuel-limited runs (4.2-4.4)",
    "maze": "goals reached vs agents for MSL1/MSL2/SSL/RND/fixed (Fig. 6.4) and gamma (6.5)",
    "paths": "runs on the shorter path per agent, 4 agents and 2 paths (thesis Fig. 6.7)",
    "conflict_radius": "conflict distance as part of the method: 2 vs 8 radii (Fig. 6.1), "
    "EI/RND over M x R (6.2)",
    "aibo": "three-robot AIBO setting: pucks/min (Fig. 4.14), conflicts (4.15), learned -EI "
    "per method per robot (4.16)",
    "patrol": "grid patrol (Hernández et al. 2012): Q at a T-junction under 4 multipliers "
    "(their Fig. 2), r, gamma max Q and Q (their Figs 3-4), the team's division of labour",
    "multiforage": "learning multi-foraging teams (Balch 1999): performance, policy changes "
    "and social entropy vs team size per reward (his Figs 2-4), diversity vs performance",
    "team": "selfish vs team vs aligned EI: a social dilemma's learning curves, team output "
    "per selector in the maze and foraging, overhead against output",
}


def figure_captions() -> dict[str, str]:
    """Every figure the families write: ``{file stem: caption}``, in family order."""
    out = {}
    for name in FAMILIES:
        out.update(importlib.import_module(f"lctgames.figures.{name}").FIGURES)
    return out


def family_files(name: str, out_dir: str | Path) -> list[Path]:
    """The files family ``name`` writes in ``out_dir``: a PDF and a PNG per figure of its
    ``FIGURES``."""
    stems = importlib.import_module(f"lctgames.figures.{name}").FIGURES
    return [Path(out_dir) / f"{stem}.{ext}" for stem in stems for ext in ("pdf", "png")]


def make_family(name: str, out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Make one figure family; returns the files written."""
    if name not in FAMILIES:
        raise ValueError(f"unknown figure family {name!r}; choose from {', '.join(FAMILIES)}")
    from lctgames.figures.plotting import paper_style

    module = importlib.import_module(f"lctgames.figures.{name}")
    with paper_style():
        return module.make(Path(out_dir), quick=quick)


def make_all(
    out_dir: str | Path,
    quick: bool = False,
    only: Sequence[str] | None = None,
    log: Callable[[str], object] = print,
    progress: ProgressCallback | None = None,
    each: Callable[[str], AbstractContextManager] | None = None,
    resume: bool = False,
) -> dict[str, tuple[list[Path], float]]:
    """Make every family (or those in ``only``); returns ``{family: (paths, seconds)}``.

    Parameters
    ----------
    out_dir : str or Path
        Folder for the PDF and PNG files.
    quick : bool
        Small sizes (seconds per family).
    only : list of str, optional
        Families to make, in this order; default all of :data:`FAMILIES`.
    log : callable
        Called with one line when a family starts and when it is done.
    progress : ProgressCallback, optional
        ``progress(done, total)`` in figures: ``total`` is the number of figures the
        families document (their ``FIGURES``), and ``done`` advances each time a figure is
        written, so a long family shows progress inside it too.
    each : callable, optional
        ``each(family)`` is a context manager each family is made in: the CLI's output
        plan, so that a family's files are committed as soon as it is done and a run
        stopped later keeps them.
    resume : bool
        Keep a family whose files (:func:`family_files`) are all in ``out_dir`` already,
        as an earlier, interrupted run left them, instead of making it again; a kept
        family is not in the returned dict.
    """
    from lctgames.figures.plotting import observe_saved_figures

    names = list(only or FAMILIES)
    counts = [len(importlib.import_module(f"lctgames.figures.{n}").FIGURES) for n in names]
    total, before = sum(counts), 0
    out: dict[str, tuple[list[Path], float]] = {}
    if progress is not None:
        progress(0, total)
    for name, count in zip(names, counts, strict=True):
        files = family_files(name, out_dir)
        if resume and all(f.is_file() and f.stat().st_size > 0 for f in files):
            before += count
            if progress is not None:
                progress(before, total)
            log(f"{name}: kept, its {len(files)} files are there (--resume)")
            continue
        saved = 0

        def one_saved(_stem: str, base: int = before, count: int = count) -> None:
            nonlocal saved
            saved += 1
            if progress is not None:
                progress(base + min(saved, count), total)

        t0 = time.perf_counter()
        # the family's output plan first: a bad --out is refused before anything is said
        with each(name) if each is not None else contextlib.nullcontext():
            log(f"{name}: making {count} figure{'s' * (count != 1)} ...")
            with observe_saved_figures(one_saved):
                paths = make_family(name, out_dir, quick)
        out[name] = (paths, time.perf_counter() - t0)
        before += count
        if progress is not None:
            progress(before, total)
        log(f"{name}: {len(paths)} files in {out[name][1]:.1f} s")
    return out
