"""Telling the user that a long computation is under way (stderr only).

Every long call of the API takes a :class:`rangemi.progress.Progress`
callback; :func:`progress_bar` makes one that drives a tqdm bar on a
terminal, and prints a start and an end line elsewhere (logs, pipes).
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager

import click

__all__ = ["progress_bar", "run_with_progress"]


@contextmanager
def progress_bar(label: str, *, unit: str = "direction", percent: bool = False, enabled=None):
    """A ``progress(done, total, label)`` callback showing a bar while the block runs.

    Parameters
    ----------
    label : str
        What is being computed (the bar's title and the end line).
    unit : str
        The unit of ``done`` and ``total``.
    percent : bool
        Show ``done / total`` as a percentage (for fractions such as coverage).
    enabled : bool, optional
        Force the bar on or off; default: on when stderr is a terminal, and
        elsewhere a start line (at the first report) and an end line.
    """
    start = time.perf_counter()
    interactive = sys.stderr.isatty() if enabled is None else bool(enabled)
    lines = enabled is None and not interactive  # a start and an end line instead of a bar
    started = False
    bar = None
    if interactive:
        from tqdm import tqdm

        bar = tqdm(
            desc=label,
            unit="%" if percent else unit,
            total=100 if percent else None,
            file=sys.stderr,
            leave=False,
            bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f}% [{elapsed}{postfix}]"
            if percent
            else None,
        )

    def progress(done, total, text):
        nonlocal started
        if lines and not started:  # said once the work has begun (checks passed)
            click.echo(f"{label} ...", err=True)
        started = True
        if bar is None:
            return
        if percent:
            done, total = min(100.0, 100.0 * done / total), 100
        if bar.total != total:
            bar.total = total
        bar.n = done
        bar.set_postfix_str(text, refresh=False)
        bar.refresh()

    try:
        yield progress
    finally:
        if bar is not None:
            bar.close()
    if lines and started:
        click.echo(f"{label}: done in {time.perf_counter() - start:.2f} s", err=True)


def run_with_progress(func, *args, label: str, unit: str = "direction", **kwargs):
    """``func(*args, progress=..., **kwargs)`` with a :func:`progress_bar` shown."""
    with progress_bar(label, unit=unit) as progress:
        return func(*args, progress=progress, **kwargs)
