"""Shared test fixtures: offscreen rendering, the reference-data folder, fresh processes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import pyvista as pv

pv.OFF_SCREEN = True

REFDATA = Path(__file__).resolve().parents[2] / "shared" / "refdata"


@pytest.fixture
def refdata():
    """The third-party reference data next to the checkout; skips when absent."""
    if not REFDATA.is_dir():
        pytest.skip(f"reference data not found at {REFDATA}")
    return REFDATA


@pytest.fixture
def run_python(tmp_path_factory):
    """Run Python code (``-c code`` or ``-m module ...``) in a fresh process; its stdout.

    The process starts in an empty folder, so it imports the installed pvtexmap
    (editable or wheel), never a source tree that happens to be the current
    folder. Keyword arguments are extra environment variables.
    """
    folder = tmp_path_factory.mktemp("fresh-process")

    def run(*args, **env):
        argv = ["-c", *args] if not args[0].startswith("-") else list(args)
        result = subprocess.run([sys.executable, *argv], capture_output=True, text=True,
                                cwd=folder, env={**os.environ, **env})
        assert result.returncode == 0, result.stderr[-3000:]
        return result.stdout.strip()

    return run
