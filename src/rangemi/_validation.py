"""Input checks shared by the public API: clear errors, never silent fixes."""

from __future__ import annotations

import numbers

import numpy as np

__all__ = [
    "as_float_array",
    "check_beam_cells",
    "check_dimensions",
    "check_positive",
    "check_unit_interval",
]


def as_float_array(values, name: str, *, allow_nan: bool = False) -> np.ndarray:
    """Return ``values`` as a C-contiguous float64 array, rejecting junk.

    Raises
    ------
    ValueError
        If the values are not numeric, or hold NaN where ``allow_nan`` is
        False, or hold infinities.
    """
    try:
        array = np.array(values, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(values).__name__}") from exc
    nan = np.isnan(array)
    if not allow_nan and nan.any():
        raise ValueError(
            f"{name} holds {int(nan.sum())} NaN value(s); replace them, or mark unknown "
            "cells with a mask / NaN where the constructor accepts it"
        )
    if np.isinf(array).any():
        raise ValueError(f"{name} holds infinite values; give finite numbers")
    return array


def check_dimensions(array: np.ndarray, name: str) -> None:
    """Accept 1-, 2- and 3-D arrays with at least one cell."""
    if array.ndim not in (1, 2, 3):
        raise ValueError(
            f"{name} must be a 1-, 2- or 3-D array ([x], [y, x] or [z, y, x]), "
            f"got {array.ndim}-D with shape {array.shape}"
        )
    if array.size == 0:
        raise ValueError(f"{name} is empty (shape {array.shape}); a map needs at least one cell")


def check_unit_interval(array: np.ndarray, name: str) -> None:
    """Values must lie in [0, 1] (NaN is left to the caller)."""
    finite = array[~np.isnan(array)]
    if finite.size and (finite.min() < 0.0 or finite.max() > 1.0):
        raise ValueError(
            f"{name} must lie in [0, 1], got values from {finite.min():g} to {finite.max():g}; "
            "rescale the input (nothing is clipped for you)"
        )


def check_positive(value, name: str) -> float:
    """A finite, strictly positive real number (a length in metres, a rate)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def check_beam_cells(vacancy, widths) -> tuple[np.ndarray, np.ndarray]:
    """The cells of one traced beam: vacancy per metre in [0, 1] and widths >= 0 (metres).

    Returns both as C-contiguous float64 1-D arrays of one length.
    """
    v = as_float_array(vacancy, "vacancy")
    w = as_float_array(widths, "widths")
    if v.ndim != 1 or w.shape != v.shape:
        raise ValueError(
            f"vacancy and widths must be 1-D arrays of one length, got {v.shape} and {w.shape}"
        )
    check_unit_interval(v, "vacancy")
    if (w < 0).any():
        raise ValueError("widths must be >= 0 (metres)")
    return v, w
