"""Telling the user that a long computation is under way (stderr only)."""

from __future__ import annotations

import inspect
import sys
import threading
import time

import click

__all__ = ["run_with_progress"]

_FRAMES = "|/-\\"


def _accepts_progress(func) -> bool:
    try:
        return "progress" in inspect.signature(func).parameters
    except (TypeError, ValueError):
        return False


def run_with_progress(func, *args, label: str, unit: str = "direction", **kwargs):
    """Call ``func(*args, **kwargs)`` while showing progress on stderr.

    On a terminal: if ``func`` takes a ``progress`` keyword, it is passed a
    callback ``progress(done, total)`` that drives a tqdm bar (in ``unit``
    steps); otherwise a spinner runs while the call lasts (the kernels
    release the GIL). Elsewhere (logs, pipes) a start and an end line are
    printed.
    """
    start = time.perf_counter()
    interactive = sys.stderr.isatty()
    if interactive and _accepts_progress(func):
        from tqdm import tqdm

        bar = tqdm(desc=label, unit=unit, file=sys.stderr, leave=False)

        def progress(done, total):
            if bar.total != total:
                bar.total = total
            bar.n = done
            bar.refresh()

        try:
            result = func(*args, progress=progress, **kwargs)
        finally:
            bar.close()
    elif interactive:
        stop = threading.Event()

        def spin():
            frame = 0
            while not stop.wait(0.2):
                elapsed = time.perf_counter() - start
                click.echo(f"\r{label} {_FRAMES[frame % 4]} {elapsed:5.1f} s", nl=False, err=True)
                frame += 1

        thread = threading.Thread(target=spin, daemon=True)
        thread.start()
        try:
            result = func(*args, **kwargs)
        finally:
            stop.set()
            thread.join()
            click.echo("\r" + " " * (len(label) + 12) + "\r", nl=False, err=True)
    else:
        click.echo(f"{label} ...", err=True)
        result = func(*args, **kwargs)
    click.echo(f"{label}: done in {time.perf_counter() - start:.2f} s", err=True)
    return result
