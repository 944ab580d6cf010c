"""``rangemi bench speed|accuracy``: defined in :mod:`rangemi.cli_bench`."""

from __future__ import annotations

from ..cli_bench import command

__all__ = ["command"]
