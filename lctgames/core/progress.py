"""Progress reporting: one callback signature in the library, tqdm bars in the CLI.

Every long-running library function (simulators, sweeps, population matching) takes an
optional ``progress`` argument of type :data:`ProgressCallback`, called as
``progress(done, total)`` with integer counts of finished work units (ticks, steps, runs,
rounds or grid cells) out of ``total``.  It may be called with ``done = 0`` at the start and
is called with ``done == total`` at the end; ``total`` is the same in every call of one run.
A function that runs several phases (e.g. training a table, then simulating) reports them
as one count, so a caller never has to know the phases (:func:`part`).

The command line draws these counts as a `tqdm <https://tqdm.github.io>`_ bar on stderr
(:class:`ProgressBar`), only when stderr is a terminal or the user asked with
``--progress``, so logs and pipes stay clean.

Example::

    with ProgressBar("maze", enabled=args.progress) as bar:
        result = simulate_maze(config, trials=10, progress=bar)
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported lazily at run time (only a drawn bar needs tqdm)
    from tqdm import tqdm

__all__ = ["ProgressCallback", "ProgressBar", "progress_enabled", "part"]

#: ``progress(done, total)``: ``done`` of ``total`` work units are finished.
ProgressCallback = Callable[[int, int], None]


def progress_enabled(flag: bool | None = None) -> bool:
    """Whether to draw a bar: ``flag`` if given (``--progress``), else whether stderr is a
    terminal."""
    if flag:
        return True
    if flag is False:
        return False
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


def part(progress: ProgressCallback | None, index: int, parts: int) -> ProgressCallback | None:
    """The callback for phase ``index`` of ``parts`` equal phases of one count.

    Phase ``index`` reporting ``(done, total)`` becomes ``progress(index * total + done,
    parts * total)`` on the whole.  Returns None when ``progress`` is None.
    """
    if progress is None:
        return None

    def sub(done: int, total: int) -> None:
        progress(index * total + done, parts * total)

    return sub


class ProgressBar:
    """A tqdm progress bar on stderr that is a :data:`ProgressCallback`.

    Call it as ``bar(done, total)`` (or pass it as ``progress=bar``); the bar is created at
    the first call (starting at that call's ``done``, so the rate of a resumed run counts
    only new work) and ends its line when ``done`` reaches ``total`` or the ``with`` block
    exits.  Disabled, it does nothing.

    Parameters
    ----------
    label : str
        Shown before the bar.
    enabled : bool, optional
        Draw the bar (``--progress``); default: only when stderr is a terminal.
    unit : str
        Name of one work unit in the rate (``"tick"``, ``"run"``, ...).
    """

    def __init__(self, label: str = "", enabled: bool | None = None, unit: str = "it") -> None:
        self.label = str(label)
        self.unit = str(unit)
        self.enabled = progress_enabled(enabled)
        self._bar: tqdm | None = None
        self._complete = False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        done, total = int(done), int(total)
        if self._complete and done >= total:
            return  # a repeated final call draws nothing new
        if self._bar is None:
            self._complete = False
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                initial=min(done, total),
                desc=self.label or None,
                unit=self.unit,
                file=sys.stderr,
                dynamic_ncols=True,
                mininterval=0.1,
            )
            if done < total:
                return
        bar = self._bar
        if bar.total != total:
            bar.total = total
        bar.update(min(done, total) - bar.n)
        if done >= total:
            self.close()
            self._complete = True

    def write(self, message: str) -> None:
        """Print a line to stderr without garbling the bar."""
        if self._bar is not None:
            self._bar.write(str(message), file=sys.stderr)
        else:
            print(message, file=sys.stderr, flush=True)

    def close(self) -> None:
        """End the bar's line (done when the count is complete or the block exits)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
