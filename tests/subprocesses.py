"""Helpers for tests that run rangemi in a child process and signal it."""

from __future__ import annotations

import signal


def sigint_default() -> None:
    """``preexec_fn`` for a child that must see Ctrl-C: SIGINT back to its default.

    A test runner started in the background (``cmd &`` in a non-interactive shell,
    ``nohup``) ignores SIGINT, and children inherit the ignoring; Python only turns
    SIGINT into ``KeyboardInterrupt`` when it starts with the default disposition.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
