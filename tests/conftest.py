"""Shared test fixtures: offscreen rendering and the reference-data folder."""

from __future__ import annotations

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
