"""Reading the pixels of a map image, as ROS map_server sees them.

Only the reading lives here: which modes and bit depths load, how colour
channels and alpha are separated. What the pixels *mean* (trinary, scale,
raw, vacancy per metre) is decided in :mod:`rangemi.io.ros`.
"""

from __future__ import annotations

import re
import warnings
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from .._files import check_file
from ..defaults import MAX_MAP_CELLS

__all__ = ["Pixels", "read_pixels"]

# Pillow modes we read as they are: mode -> (colour channels, has alpha)
_DIRECT = {
    "L": (1, False),
    "LA": (1, True),
    "RGB": (3, False),
    "RGBA": (3, True),
}
_SIXTEEN_BIT = {"I;16", "I;16L", "I;16B", "I;16N"}


@dataclass(frozen=True)
class Pixels:
    """The pixels of a map image in *image* order (row 0 = top of the image).

    Attributes
    ----------
    colour : numpy.ndarray of float64, shape (rows, columns, channels)
        Colour channel values as stored (0 .. ``levels``), without alpha.
    alpha : numpy.ndarray of float64 or None
        Alpha channel (0 = transparent .. ``levels`` = opaque), None if the
        image has none.
    levels : int
        The full-scale value: 255 for 8-bit images, 65535 for 16-bit ones.
    """

    colour: np.ndarray
    alpha: np.ndarray | None
    levels: int

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of the image."""
        return self.colour.shape[:2]

    def mean_colour(self) -> np.ndarray:
        """Mean of the colour channels, 0 .. ``levels``."""
        return self.colour.mean(axis=2)

    def mean_with_alpha(self) -> np.ndarray:
        """Mean over colour channels *and* alpha, as map_server's trinary mode computes it."""
        if self.alpha is None:
            return self.mean_colour()
        total = self.colour.sum(axis=2) + self.alpha
        return total / (self.colour.shape[2] + 1)

    def transparent(self) -> np.ndarray:
        """Boolean mask of pixels that are not fully opaque (all False without alpha).

        map_server (ROS 2) reads any pixel that is not fully opaque as unknown
        in ``scale`` mode.
        """
        if self.alpha is None:
            return np.zeros(self.shape, dtype=bool)
        return self.alpha < self.levels


@contextmanager
def _pixel_limit(image_module, limit: int):
    """Pillow's decompression-bomb limit set to ``limit`` pixels while the block runs
    (restored after), its warning above the limit raised as an error."""
    saved = image_module.MAX_IMAGE_PIXELS
    image_module.MAX_IMAGE_PIXELS = limit
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", image_module.DecompressionBombWarning)
            yield
    finally:
        image_module.MAX_IMAGE_PIXELS = saved


def _open_image(path):
    """``PIL.Image.open(path)``, refusing images of more than
    :data:`~rangemi.defaults.MAX_MAP_CELLS` pixels from their header (before
    any pixel is decoded)."""
    from PIL import Image

    try:
        with _pixel_limit(Image, MAX_MAP_CELLS):
            return Image.open(path)
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        size = re.search(r"\((\d+) pixels\)", str(exc))
        raise ValueError(
            f"{path}: the image has {size.group(1) if size else 'too many'} pixels, more than "
            f"rangemi's limit of {MAX_MAP_CELLS} (rangemi.defaults.MAX_MAP_CELLS); use a "
            "smaller or coarser map"
        ) from None


def _decode(image) -> tuple[str, np.ndarray]:
    """The pixels of an opened image as an array, and the mode they are in:
    1-bit images as 0/255 grey, palette images expanded to RGB(A)."""
    image.load()
    mode = image.mode
    if mode == "1":
        image = image.convert("L")
    elif mode == "P":
        image = image.convert("RGBA" if "transparency" in image.info else "RGB")
    elif mode == "PA":
        image = image.convert("RGBA")
    return image.mode, np.asarray(image)


def read_pixels(path) -> Pixels:
    """Read an image file (PNG, PGM, BMP, ...) into :class:`Pixels`.

    8-bit grey, grey + alpha, RGB and RGBA images load as they are; 16-bit
    grey images (Pillow modes ``I;16*``, or ``I`` holding 0..65535) keep their
    16 bits; 1-bit images read as 0/255; palette images are expanded to their
    colours (RGB, or RGBA when the palette has transparency).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        Pillow cannot read the file, the image mode (e.g. floating point,
        CMYK) has no map meaning, or its header claims more than
        :data:`~rangemi.defaults.MAX_MAP_CELLS` pixels.
    """
    from PIL import UnidentifiedImageError

    path = check_file(path, "image")
    try:
        image = _open_image(path)
    except UnidentifiedImageError as exc:
        raise ValueError(f"{path}: not an image that Pillow can read") from exc
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the image ({exc})") from exc
    try:
        with image:
            mode, data = _decode(image)
    except (OSError, ValueError, EOFError, SyntaxError) as exc:  # a damaged file
        raise ValueError(f"{path}: cannot read the image ({exc})") from exc

    if mode in _DIRECT:
        channels, has_alpha = _DIRECT[mode]
        values = data.astype(np.float64).reshape(data.shape[0], data.shape[1], -1)
        alpha = values[:, :, channels].copy() if has_alpha else None
        return Pixels(np.ascontiguousarray(values[:, :, :channels]), alpha, 255)
    if mode in _SIXTEEN_BIT or mode == "I":
        values = data.astype(np.float64)
        if mode == "I" and values.size and (values.min() < 0 or values.max() > 65535):
            raise ValueError(
                f"{path}: 32-bit integer image with values outside 0..65535; map images "
                "must be 8- or 16-bit"
            )
        return Pixels(values[:, :, None], None, 65535)
    raise ValueError(
        f"{path}: image mode {mode!r} is not a map image; use 8- or 16-bit grey, grey + "
        "alpha, RGB or RGBA (or a .npy array of occupancy probabilities)"
    )
