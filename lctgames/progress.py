"""A tiny text progress bar on stderr for long runs.

Usage::

    with Progress(len(items), "sweep") as bar:
        for item in items:
            work(item)
            bar.update()

The bar is drawn only when enabled: by default when stderr is a terminal (so logs and
pipes stay clean); pass ``enabled=True`` for a ``--progress`` option.  It redraws at most
ten times a second on one line (carriage return) and ends the line when the block exits.
"""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]

_WIDTH = 28
_MIN_INTERVAL = 0.1  # seconds between redraws


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """A progress bar counting finished items out of ``total``.

    Parameters
    ----------
    total : int
        Number of items (>= 0).
    label : str
        Shown before the bar.
    enabled : bool, optional
        Draw the bar; default: only when stderr is a terminal.
    initial : int
        Items already done before this session (e.g. a resumed run); they count towards
        the bar but not towards the rate used for the remaining-time estimate.

    Methods
    -------
    update(n=1)
        Count ``n`` more finished items.
    write(message)
        Print a line to stderr without garbling the bar.
    close()
        End the bar's line (done on leaving the ``with`` block).
    """

    def __init__(self, total: int, label: str = "", enabled: bool | None = None, *, initial=0):
        if int(total) != total or total < 0:
            raise ValueError(f"total must be an integer >= 0, got {total!r}")
        if int(initial) != initial or not 0 <= initial <= total:
            raise ValueError(f"initial must be an integer in [0, {total}], got {initial!r}")
        self.total = int(total)
        self.label = str(label)
        self.done = int(initial)
        self._initial = int(initial)
        if enabled is None:
            isatty = getattr(sys.stderr, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = bool(enabled)
        self._start = time.monotonic()
        self._last_draw = -float("inf")
        self._last_len = 0
        self._last_text = None

    def __enter__(self) -> Progress:
        self._start = time.monotonic()
        self._draw(force=True)
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished items (the count never exceeds ``total``)."""
        self.done = min(self.total, self.done + int(n))
        self._draw(force=self.done == self.total)

    def write(self, message: str) -> None:
        """Print a line of text to stderr above the bar (the bar is redrawn under it)."""
        if self.enabled and self._last_len:
            sys.stderr.write("\r" + " " * self._last_len + "\r")
            self._last_len = 0
        sys.stderr.write(str(message) + "\n")
        sys.stderr.flush()
        self._draw(force=True)

    def close(self) -> None:
        """Draw the final state and end the line."""
        if self.enabled and self._last_draw > -float("inf"):
            self._draw(force=True)
            sys.stderr.write("\n")
            sys.stderr.flush()
            self._last_draw = -float("inf")
            self._last_len = 0

    def render(self) -> str:
        """The bar's current text (without the carriage return)."""
        frac = self.done / self.total if self.total else 1.0
        filled = int(round(frac * _WIDTH))
        elapsed = time.monotonic() - self._start
        text = f"{self.label} [{'#' * filled}{'.' * (_WIDTH - filled)}] "
        text += f"{self.done}/{self.total} {100 * frac:3.0f}% {_clock(elapsed)}"
        ran = self.done - self._initial
        if 0 < ran and self.done < self.total:
            text += f" eta {_clock(elapsed / ran * (self.total - self.done))}"
        return text.lstrip()

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last_draw < _MIN_INTERVAL:
            return
        text = self.render()
        if text == self._last_text and now - self._last_draw < 1.0:
            return
        self._last_draw = now
        self._last_text = text
        # Pad over a longer previous line (no terminal escape codes: logs stay readable).
        sys.stderr.write("\r" + text.ljust(self._last_len))
        self._last_len = len(text)
        sys.stderr.flush()


def fraction_bar(label: str, enabled: bool | None = None, steps: int = 1000):
    """A progress callback taking the fraction done (0..1), drawn as a :class:`Progress`.

    For simulators that report progress as a fraction (``progress=fraction_bar("maze")``).
    The bar's line ends when the fraction reaches 1.
    """
    bar = Progress(steps, label, enabled)

    def update(frac: float) -> None:
        bar.update(int(round(min(max(frac, 0.0), 1.0) * steps)) - bar.done)
        if frac >= 1.0:
            bar.close()

    return update
