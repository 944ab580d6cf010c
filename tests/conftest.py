"""Shared fixtures: the project's example maps in ../shared/maps (skipped when absent).

The maps live beside the repository (``../shared/maps``); set
``RANGEMI_SHARED_MAPS`` to point elsewhere (e.g. from a git worktree).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "src"
SHARED_MAPS = Path(
    os.environ.get("RANGEMI_SHARED_MAPS", Path(__file__).parents[1] / ".." / "shared" / "maps")
)


@pytest.fixture(scope="session")
def shared_maps() -> Path:
    """The folder ../shared/maps beside the repository; skip the test if it is absent."""
    if not (SHARED_MAPS / "README.md").is_file():
        pytest.skip(
            f"the example maps are not at {SHARED_MAPS.resolve()} (../shared/maps beside the "
            "repository, or set RANGEMI_SHARED_MAPS)"
        )
    return SHARED_MAPS


@pytest.fixture(scope="session")
def run_python():
    """Run ``python ARGS...`` in a fresh interpreter that imports rangemi from src/.

    Returns the CompletedProcess (text mode, output captured, not checked).
    """

    def run(*args):
        env = {**os.environ, "PYTHONPATH": str(SRC)}
        return subprocess.run(
            [sys.executable, *args], capture_output=True, text=True, env=env, check=False
        )

    return run


@pytest.fixture(scope="session")
def worlds_dir(shared_maps) -> Path:
    """``../shared/maps/worlds`` (skips, like ``shared_maps``, when absent)."""
    worlds = shared_maps / "worlds"
    if not worlds.is_dir():
        pytest.skip(f"the example worlds are not at {worlds.resolve()}")
    return worlds
