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

__all__ = ["progress_bar", "run_with_progress", "two_bars"]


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


@contextmanager
def two_bars(label: str, *, unit: str, enabled=None, every: float = 60.0):
    """Two ``progress(done, total, label)`` callbacks: over the parts of a long job
    (``unit``) and within the part running, shown as a percentage.

    On a terminal, two tqdm bars (the inner one restarts with each part);
    elsewhere (logs, pipes) a line per part and, within one, a line at most
    every ``every`` seconds. ``enabled`` forces the bars on or off (off: silent).
    """
    start = time.perf_counter()
    interactive = sys.stderr.isatty() if enabled is None else bool(enabled)
    lines = enabled is None and not interactive
    outer = inner = None
    if interactive:
        from tqdm import tqdm

        outer = tqdm(desc=label, unit=unit, file=sys.stderr, position=0, leave=False)
        inner = tqdm(
            desc="  steps",
            total=100,
            file=sys.stderr,
            position=1,
            leave=False,
            bar_format="{l_bar}{bar}| {n:.0f}% [{elapsed}{postfix}]",
        )
    said = {"part": None, "at": 0.0}

    def over(done, total, text):
        if lines and text != said["part"]:
            click.echo(f"[{done:g}/{total:g} {unit}s] {text}", err=True)
        said["part"], said["at"] = text, time.perf_counter()
        if outer is not None:
            outer.total = total
            outer.n = done
            outer.set_postfix_str(text, refresh=False)
            outer.refresh()
            inner.reset(total=100)

    def within(done, total, text):
        if lines and time.perf_counter() - said["at"] >= every:
            said["at"] = time.perf_counter()
            click.echo(f"    {100.0 * done / total:5.1f} % {text}", err=True)
        if inner is not None:
            inner.n = min(100.0, 100.0 * done / total) if total else 0.0
            inner.set_postfix_str(text, refresh=False)
            inner.refresh()

    try:
        yield over, within
    finally:
        for bar in (inner, outer):
            if bar is not None:
                bar.close()
    if lines:
        click.echo(f"{label}: done in {time.perf_counter() - start:.0f} s", err=True)
