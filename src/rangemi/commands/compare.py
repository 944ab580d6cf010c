"""``rangemi compare WORLD...``: defined in :mod:`rangemi.cli_explore`."""

from __future__ import annotations

from ..cli_explore import compare_command as command

__all__ = ["command"]
