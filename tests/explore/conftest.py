"""Fixtures for the exploration tests."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def worlds_dir(shared_maps) -> Path:
    """``../shared/maps/worlds`` (skips, like ``shared_maps``, when absent)."""
    worlds = shared_maps / "worlds"
    if not worlds.is_dir():
        pytest.skip(f"the example worlds are not at {worlds.resolve()}")
    return worlds
