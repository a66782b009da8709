"""A progress bar for the front ends, fed by ``progress(fraction, stage)`` callbacks."""

from __future__ import annotations

import sys
import threading
import time
from typing import ClassVar


class ProgressBar:
    """A tqdm bar on stderr that the ``pvtexmap.ops`` functions report to.

    Use it as a context manager and pass it as the ``progress`` argument: the
    bar shows the current stage after the title and the seconds since it
    started, redrawn every ``interval`` seconds by a timer thread, so a stage
    that takes long still shows the time moving. When the work succeeds the
    bar ends at 100% and stays on screen; when it fails it is cleared, so the
    error that follows has a line of its own (as has every line :func:`say`
    prints while it runs).

    Parameters
    ----------
    title : str
        What runs (the operation's name).
    interval : float, optional
        Seconds between redraws.
    clock : callable, optional
        The time in seconds (``time.monotonic``; a test can give another).

    Examples
    --------
    >>> from pvtexmap._progress import ProgressBar
    >>> with ProgressBar("spherical", interval=0.1) as bar:  # doctest: +SKIP
    ...     bar(0.5, "mapping")
    """

    _open: ClassVar[list] = []  # the bars on screen, for say()

    def __init__(self, title, *, interval=0.5, clock=time.monotonic):
        from tqdm.auto import tqdm

        self._title, self._stage, self._clock = title, "", clock
        self._start = clock()
        self._bar = tqdm(total=100, desc=title, file=sys.stderr, leave=True,
                         bar_format="{desc} {percentage:3.0f}%|{bar}| {unit}", unit="0 s")
        self._stop = threading.Event()
        self._timer = threading.Thread(target=self._tick, args=(interval,), daemon=True)

    def _tick(self, interval):
        while not self._stop.wait(interval):
            self._draw()

    def _draw(self):
        with self._bar.get_lock():
            self._bar.unit = f"{self._clock() - self._start:.0f} s"  # shown after the bar
            self._bar.refresh()

    def __call__(self, fraction, stage):
        with self._bar.get_lock():
            self._bar.set_description_str(f"{self._title}: {stage}", refresh=False)
            self._bar.update(round(fraction * 100) - self._bar.n)
        self._draw()

    def __enter__(self):
        ProgressBar._open.append(self)
        self._timer.start()
        return self

    def __exit__(self, error_type, *exc):
        self._stop.set()
        self._timer.join()
        ProgressBar._open.remove(self)
        if error_type is None:
            self(1.0, "done")
        else:  # the error message follows: clear the bar rather than leave it half-way
            self._bar.leave = False
        self._bar.close()


def say(line):
    """Print ``line`` on stderr on a line of its own, above a progress bar on screen."""
    if ProgressBar._open:  # tqdm clears the bars, prints the line and draws them again
        ProgressBar._open[-1]._bar.write(line, file=sys.stderr)
    else:
        print(line, file=sys.stderr)
