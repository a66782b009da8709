"""A progress bar for the front ends, fed by ``progress(fraction, stage)`` callbacks."""

from __future__ import annotations

import sys


class ProgressBar:
    """A tqdm bar on stderr that the ``pvtexmap.ops`` functions report to.

    Use it as a context manager (the bar closes at the end) and pass it as the
    ``progress`` argument.
    """

    def __init__(self, title):
        from tqdm.auto import tqdm

        self._bar = tqdm(total=100, desc=title, file=sys.stderr, leave=False,
                         bar_format="{desc}: {percentage:3.0f}%|{bar}| {postfix}")

    def __call__(self, fraction, stage):
        self._bar.set_postfix_str(stage)
        self._bar.update(round(fraction * 100) - self._bar.n)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._bar.close()
