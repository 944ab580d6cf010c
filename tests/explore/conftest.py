"""Fixtures for the exploration tests: the shared worlds folder, small worlds."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

_ROOT = Path(__file__).parents[2]
WORLDS = next(
    (
        p / "worlds"
        for p in (
            Path(os.environ.get("RANGEMI_SHARED_MAPS", _ROOT / ".." / "shared" / "maps")),
            _ROOT / ".." / ".." / "shared" / "maps",  # from a worktree in wt/NAME
        )
        if (p / "worlds").is_dir()
    ),
    _ROOT / ".." / "shared" / "maps" / "worlds",
)


@pytest.fixture(scope="session")
def worlds_dir() -> Path:
    """../shared/maps/worlds beside the repository; skip when absent."""
    if not WORLDS.is_dir():
        pytest.skip(f"the example worlds are not at {WORLDS.resolve()}")
    return WORLDS
