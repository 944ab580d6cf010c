"""Input checks shared by the public API: clear errors, never silent fixes.

Every public function validates its arguments once, at the API edge, with
these helpers; kernels below it trust their inputs. Each check returns the
value converted to the plain Python/numpy type the code uses, or raises a
``ValueError`` that names the argument, what was given and what is accepted.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .defaults import MAX_MAP_CELLS, MAX_RESOLUTION, MIN_RESOLUTION

__all__ = [
    "as_float_array",
    "check_angle",
    "check_beam_cells",
    "check_bool",
    "check_cells",
    "check_choice",
    "check_dimensions",
    "check_instance",
    "check_int",
    "check_max_range",
    "check_nonnegative",
    "check_positive",
    "check_real",
    "check_resolution",
    "check_scale",
    "check_unit_interval",
    "whole_steps",
]

#: Slack of :func:`whole_steps`: a ratio within this of a whole number is that number.
STEP_SLACK = 1e-9


def as_float_array(values, name: str, *, allow_nan: bool = False) -> np.ndarray:
    """Return ``values`` as a C-contiguous float64 array, rejecting junk.

    Raises
    ------
    ValueError
        If the values are missing or not numeric, or hold NaN where
        ``allow_nan`` is False, or hold infinities.
    """
    if values is None:
        raise ValueError(f"{name} is None; give an array of numbers")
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


def _is_real(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (numbers.Real, np.floating))


def check_real(value, name: str, what: str = "a number") -> float:
    """A finite real number (not a bool)."""
    if not _is_real(value) or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be {what} (finite), got {value!r}")
    return float(value)


def check_positive(value, name: str) -> float:
    """A finite, strictly positive real number (a length in metres, a rate)."""
    if not _is_real(value):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def check_scale(value, name: str) -> float:
    """A length or time scale: a real number ``> 0``, ``inf`` allowed (no scale)."""
    if not _is_real(value):
        raise ValueError(f"{name} must be a positive number or inf, got {value!r}")
    value = float(value)
    if not value > 0.0:  # NaN fails too
        raise ValueError(f"{name} must be > 0 (inf: none), got {value!r}")
    return value


def check_max_range(value, name: str = "max_range", unlimited: str = "pass None") -> float | None:
    """A sensor's maximum range in metres: a finite number > 0, or ``None`` (unlimited).

    ``unlimited`` says, in the error, how the caller asks for no range (the CLI:
    ``"omit --max-range"``).
    """
    if value is None:
        return None
    hint = f"metres ({unlimited} for an unlimited range)"
    if not _is_real(value):
        raise ValueError(f"{name} must be a number of {hint}; got {value!r}")
    value = float(value)
    if math.isinf(value) and value > 0:
        raise ValueError(f"{name} = inf: {unlimited} for an unlimited range")
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be > 0 {hint}; got {value!r}")
    return value


def check_resolution(value, name: str = "resolution") -> float:
    """A cell side in metres: finite and within
    [:data:`~rangemi.defaults.MIN_RESOLUTION`, :data:`~rangemi.defaults.MAX_RESOLUTION`].

    Outside that range the extents, rates and MI of a map (volume element
    ``r^(n-1)``) leave float64's range, so such a map is refused rather than
    computed into NaN.
    """
    value = check_positive(value, name)
    if not MIN_RESOLUTION <= value <= MAX_RESOLUTION:
        raise ValueError(
            f"{name} must be from {MIN_RESOLUTION:g} to {MAX_RESOLUTION:g} metres per cell, "
            f"got {value:g}; give the cell side in metres"
        )
    return value


def check_cells(shape, what: str = "the map") -> int:
    """The number of cells of ``shape``, refused above
    :data:`~rangemi.defaults.MAX_MAP_CELLS` before anything is allocated.

    Raises
    ------
    ValueError
        Naming ``what``, its shape and cells, and the limit.
    """
    cells = math.prod(int(n) for n in shape)
    if cells > MAX_MAP_CELLS:
        size = " x ".join(str(int(n)) for n in shape)
        raise ValueError(
            f"{what} has {size} = {cells} cells, more than rangemi's limit of "
            f"{MAX_MAP_CELLS} (rangemi.defaults.MAX_MAP_CELLS); use a smaller or coarser map"
        )
    return cells


def check_nonnegative(value, name: str) -> float:
    """A finite real number ``>= 0``."""
    if not _is_real(value):
        raise ValueError(f"{name} must be a number >= 0, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


def check_int(value, name: str, *, minimum=None, maximum=None) -> int:
    """A whole number (Python or numpy integer, not a bool) within the bounds given."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} must be a whole number, got {value!r}")
    value = int(value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        if maximum is None:
            need = f">= {minimum}"
        elif minimum is None:
            need = f"<= {maximum}"
        elif minimum == maximum - 2:
            need = f"{minimum}, {minimum + 1} or {maximum}"
        else:
            need = f"from {minimum} to {maximum}"
        raise ValueError(f"{name} must be {need}, got {value}")
    return value


def check_bool(value, name: str) -> bool:
    """``True`` or ``False`` (numpy bools too; not 0/1 or strings)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_choice(value, name: str, choices) -> str:
    """One of ``choices`` (compared exactly)."""
    if not isinstance(value, str) or value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def check_angle(value, name: str, maximum: float) -> float:
    """An angle in ``(0, maximum]`` radians (a field of view)."""
    if not _is_real(value):
        raise ValueError(f"{name} must be an angle in radians, got {value!r}")
    value = float(value)
    if not (0.0 < value <= maximum + 1e-12):
        raise ValueError(f"{name} must be in (0, {maximum:g}] radians, got {value:g}")
    return min(value, maximum)


def check_instance(value, cls, name: str, hint: str):
    """``value`` itself if it is a ``cls``; else a ValueError ending with ``hint``."""
    if not isinstance(value, cls):
        raise ValueError(f"{name} must be a {cls.__name__}, got {type(value).__name__}; {hint}")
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


def whole_steps(length: float, step: float) -> int:
    """Whole steps of ``step`` needed to cover ``length``: ``ceil(length / step)``,
    with ratios within :data:`STEP_SLACK` of a whole number taken as that number."""
    return math.ceil(length / step - STEP_SLACK)
