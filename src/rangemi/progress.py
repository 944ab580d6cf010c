"""The one progress protocol of rangemi's long calls.

Every function that can run for long (:func:`rangemi.mutual_information`,
:class:`rangemi.SurfacePlan`, :func:`rangemi.conditional_mutual_information`,
:func:`rangemi.explore.explore`, :func:`rangemi.explore.run_grid`, the demo
and the experiments) takes ``progress=``: a callable

    ``progress(done, total, label)``

called after each piece of work: ``done`` of ``total`` units (numbers, not
necessarily integers: an exploration reports its coverage against the
coverage target), and a short ``label`` saying what the units are or what
was just finished (``"directions"``, ``"12.5 m"``, ``"rooms/gbl/seed0"``).
It is called from the calling thread, between kernel batches, so raising
``KeyboardInterrupt`` (or any exception) in it stops the computation.

A tqdm bar fits it directly::

    bar = tqdm()
    def progress(done, total, label):
        bar.total = total
        bar.n = done
        bar.set_postfix_str(label)

Callbacks written for the earlier two-argument form ``progress(done,
total)`` are still accepted: :func:`as_progress` adapts them.
"""

from __future__ import annotations

import inspect
from typing import Protocol

__all__ = ["Progress", "as_progress"]


class Progress(Protocol):
    """``progress(done, total, label)``: see the module documentation."""

    def __call__(self, done: float, total: float, label: str) -> None: ...


def _positional_slots(func) -> int | None:
    """How many positional arguments ``func`` takes (None: any number, or unknown)."""
    try:
        params = inspect.signature(func).parameters.values()
    except (TypeError, ValueError):
        return None
    count = 0
    for p in params:
        if p.kind is p.VAR_POSITIONAL:
            return None
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD):
            count += 1
    return count


def as_progress(callback) -> Progress | None:
    """``callback`` as a three-argument :class:`Progress` (``None`` stays ``None``).

    Raises
    ------
    ValueError
        If ``callback`` is not callable.
    """
    if callback is None:
        return None
    if not callable(callback):
        raise ValueError(
            f"progress must be a callable progress(done, total, label), got {callback!r}"
        )
    if _positional_slots(callback) == 2:
        return lambda done, total, label: callback(done, total)
    return callback
