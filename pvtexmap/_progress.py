"""A progress bar for the front ends, fed by ``progress(fraction, stage)`` callbacks."""

from __future__ import annotations

import sys


class ProgressBar:
    """A tqdm bar on stderr that the ``pvtexmap.ops`` functions report to.

    Use it as a context manager and pass it as the ``progress`` argument: the
    bar shows the current stage after the title; when the work succeeds it
    ends at 100% and stays on screen, when it fails it is cleared.
    """

    def __init__(self, title):
        from tqdm.auto import tqdm

        self._title = title
        self._bar = tqdm(total=100, desc=title, file=sys.stderr, leave=True,
                         bar_format="{desc} {percentage:3.0f}%|{bar}|")

    def __call__(self, fraction, stage):
        self._bar.set_description_str(f"{self._title}: {stage}", refresh=False)
        self._bar.update(round(fraction * 100) - self._bar.n)

    def __enter__(self):
        return self

    def __exit__(self, error_type, *exc):
        if error_type is None:
            self(1.0, "done")
        else:  # the error message follows: clear the bar rather than leave it half-way
            self._bar.leave = False
        self._bar.close()
