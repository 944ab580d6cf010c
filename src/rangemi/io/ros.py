"""ROS map_server maps: a YAML file and the image it names.

Reading follows the map_server of ROS 2 Navigation (``nav2_map_server``,
whose rules agree with ROS 1's ``map_server`` for grey images):

* The YAML must hold ``image`` (a path, resolved relative to the YAML's
  folder unless absolute), ``resolution`` (m per cell), ``origin``
  (``[x, y, yaw]`` of the lower-left pixel's outer corner), ``negate``,
  ``occupied_thresh`` and ``free_thresh``; ``mode`` is optional
  (``trinary``, ``scale`` or ``raw``; default ``trinary``). Other keys are
  ignored, as map_server ignores them.
* Numbers are read as map_server (yaml-cpp) reads them: exponent forms such
  as ``1e-3``, ``1.0e6`` or ``-2e1``, which PyYAML's YAML 1.1 rules leave as
  strings, are numbers in every field (:func:`yaml_loader`). Quoted
  scalars stay strings.
* A pixel's *shade* is the mean of its colour channels over full scale
  (``v / 255`` for 8-bit images, ``v / 65535`` for 16-bit ones); in
  ``trinary`` mode map_server averages the alpha channel in as well. The
  occupancy level is ``p = 1 - shade`` (``p = shade`` when ``negate``), i.e.
  ``p = (255 - v) / 255`` for an 8-bit grey image.
* ``trinary``: ``p > occupied_thresh`` is occupied (p = 1), ``p <
  free_thresh`` free (p = 0), anything else unknown.
* ``scale``: a pixel that is not fully opaque is unknown; otherwise as
  trinary, except that levels between the thresholds become the occupancy
  probability ``(p - free_thresh) / (occupied_thresh - free_thresh)``.
  map_server rounds that to whole percent; rangemi keeps full precision.
* ``raw``: ``round(255 * shade)`` is the occupancy in percent; values above
  100 (map_saver writes 255) are unknown.
* Image rows are flipped: the top row of the image is the *last* row of the
  grid, so that row 0 sits at the origin.

``values="metre"`` reads the maps of the thesis author instead (``mode:
scale``, thresholds 1 and 0): the shade (``1 - shade`` when ``negate``) is
the vacancy per metre, so a cell of side ``h`` is free with probability
``shade ** h``; every opaque pixel is known, pixels that are not fully
opaque are unknown. ``mode`` and the thresholds are checked but not used.
Mark a grey level as unknown afterwards with
:meth:`rangemi.OccupancyGrid.with_unknown`.
"""

from __future__ import annotations

import functools
import math
import numbers
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import check_file, check_folder
from .._validation import check_resolution
from ..grid import OccupancyGrid
from .images import Pixels, read_pixels

__all__ = [
    "MODES",
    "REQUIRED_FIELDS",
    "MapMetadata",
    "image_file",
    "load_image",
    "load_yaml",
    "occupancy_from_pixels",
    "read_map_yaml",
    "save_yaml",
    "vacancy_from_pixels",
    "yaml_loader",
]

MODES = ("trinary", "scale", "raw")
REQUIRED_FIELDS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
VALUES = ("cell", "metre")

#: map_saver's levels and thresholds for trinary maps.
OCCUPIED_LEVEL, UNKNOWN_LEVEL, FREE_LEVEL = 0, 205, 254
DEFAULT_OCCUPIED_THRESH, DEFAULT_FREE_THRESH = 0.65, 0.196


@dataclass(frozen=True)
class MapMetadata:
    """The fields of a map_server YAML, checked.

    ``image`` is the resolved path of the image; ``origin`` is ``(x, y, yaw)``.
    """

    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"

    @classmethod
    def for_image(cls, image) -> MapMetadata:
        """What map_server would assume for a bare image: 1 m cells at the origin, trinary."""
        return cls(
            Path(image), 1.0, (0.0, 0.0, 0.0), False, DEFAULT_OCCUPIED_THRESH, DEFAULT_FREE_THRESH
        )


def check_values(values) -> str:
    """``values`` must be ``"cell"`` or ``"metre"``."""
    if values not in VALUES:
        raise ValueError(
            f"values must be 'cell' (levels are per-cell occupancy, as in ROS) or 'metre' "
            f"(grey level = vacancy per metre), got {values!r}"
        )
    return values


# ---------------------------------------------------------------------- YAML

#: A plain scalar in exponent form (``1e-3``, ``1.0e6``, ``-2E+1``, ``.5e1``):
#: a number to yaml-cpp and YAML 1.2, a string to YAML 1.1's resolver.
EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")


@functools.cache
def yaml_loader():
    """PyYAML's safe loader, reading numbers in exponent form as floats.

    ROS map_server reads its YAML with yaml-cpp, whose numeric conversion
    accepts ``1e-3`` or ``1.0e6``; PyYAML's YAML 1.1 resolver needs a dot
    and a signed exponent (``1.0e+6``) and returns the others as strings.
    This subclass of ``yaml.SafeLoader`` adds an implicit resolver for the
    exponent forms (:data:`EXPONENT_FLOAT`) and leaves everything else,
    ``yaml.SafeLoader`` included, unchanged: a word such as ``fine`` is still
    a string, and a quoted number too.
    """
    import yaml

    class MapYamlLoader(yaml.SafeLoader):
        """yaml.SafeLoader + numbers in exponent form (see :func:`yaml_loader`)."""

    MapYamlLoader.add_implicit_resolver(
        "tag:yaml.org,2002:float", EXPONENT_FLOAT, list("-+0123456789.")
    )
    return MapYamlLoader


def _number(doc: dict, key: str, source: Path) -> float:
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{source}: {key} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{source}: {key} must be finite, got {value!r}")
    return value


def read_map_yaml(path) -> MapMetadata:
    """Read and check a map_server YAML file.

    Raises
    ------
    FileNotFoundError
        The YAML file does not exist.
    ValueError
        Not YAML, not a mapping, a required field missing, a field of the
        wrong type or out of range, or an unknown ``mode``.
    """
    import yaml

    path = check_file(path)
    try:
        doc = yaml.load(path.read_text(encoding="utf-8"), Loader=yaml_loader())
    except RecursionError:
        raise ValueError(f"{path}: not a map YAML (nested too deeply)") from None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"{path}: not valid YAML ({first})") from exc
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a text file (is it an image? load that directly)") from exc
    if not isinstance(doc, dict):
        raise ValueError(
            f"{path}: a map YAML must be a mapping with fields {', '.join(REQUIRED_FIELDS)}"
        )
    for key in REQUIRED_FIELDS:
        if key not in doc or doc[key] is None:
            raise ValueError(
                f"{path}: missing required field {key!r} (map_server needs "
                f"{', '.join(REQUIRED_FIELDS)}; mode is optional)"
            )

    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise ValueError(f"{path}: image must be a file name, got {image!r}")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = path.parent / image_path

    resolution = _number(doc, "resolution", path)
    if resolution <= 0:
        raise ValueError(f"{path}: resolution must be > 0 (metres per cell), got {resolution:g}")
    try:
        resolution = check_resolution(resolution)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None

    origin = doc["origin"]
    if not isinstance(origin, list | tuple) or len(origin) != 3:
        raise ValueError(f"{path}: origin must be a list [x, y, yaw], got {origin!r}")
    for value in origin:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"{path}: origin must hold three numbers [x, y, yaw], got {origin!r}")
    origin = tuple(float(v) for v in origin)
    if not all(math.isfinite(v) for v in origin):
        raise ValueError(f"{path}: origin must be finite, got {list(origin)!r}")

    negate = doc["negate"]
    if negate not in (0, 1) or (not isinstance(negate, bool | numbers.Integral)):
        raise ValueError(f"{path}: negate must be 0 or 1 (or false/true), got {negate!r}")

    thresholds = {}
    for key in ("occupied_thresh", "free_thresh"):
        value = _number(doc, key, path)
        if not 0.0 <= value <= 1.0:
            raise ValueError(f"{path}: {key} must lie in [0, 1], got {value:g}")
        thresholds[key] = value
    if thresholds["free_thresh"] > thresholds["occupied_thresh"]:
        raise ValueError(
            f"{path}: free_thresh ({thresholds['free_thresh']:g}) exceeds occupied_thresh "
            f"({thresholds['occupied_thresh']:g}); swap them"
        )

    mode = doc.get("mode", "trinary")
    if mode is None:
        mode = "trinary"
    if mode not in MODES:
        raise ValueError(f"{path}: unknown mode {mode!r}; map_server knows {', '.join(MODES)}")
    if mode == "scale" and thresholds["free_thresh"] == thresholds["occupied_thresh"]:
        raise ValueError(
            f"{path}: mode scale needs free_thresh < occupied_thresh (both are "
            f"{thresholds['free_thresh']:g})"
        )
    return MapMetadata(image_path, resolution, origin, bool(negate), **thresholds, mode=mode)


# ---------------------------------------------------------------------- pixel meaning


def occupancy_from_pixels(pixels: Pixels, meta: MapMetadata) -> np.ndarray:
    """Per-cell occupancy probabilities (NaN = unknown) as map_server reads them.

    Returns an array in *grid* order: row 0 is the bottom row of the image.
    """
    levels = float(pixels.levels)
    shade = (pixels.mean_with_alpha() if meta.mode == "trinary" else pixels.mean_colour()) / levels
    if meta.mode == "raw":
        percent = np.rint(shade * 255.0)
        p = np.where(percent <= 100.0, percent / 100.0, np.nan)
    else:
        occ = shade if meta.negate else 1.0 - shade
        p = np.full(occ.shape, np.nan)
        if meta.mode == "scale":
            p = (occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh)
            p[pixels.transparent()] = np.nan
        occupied = occ > meta.occupied_thresh
        free = occ < meta.free_thresh
        if meta.mode == "scale":
            opaque = ~pixels.transparent()
            occupied &= opaque
            free &= opaque
        p[occupied] = 1.0
        p[free] = 0.0
    return np.ascontiguousarray(p[::-1])


def vacancy_from_pixels(pixels: Pixels, negate: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Vacancy per metre (the shade) and the unknown mask, in grid order."""
    shade = pixels.mean_colour() / float(pixels.levels)
    if negate:
        shade = 1.0 - shade
    unknown = pixels.transparent()
    return np.ascontiguousarray(shade[::-1]), np.ascontiguousarray(unknown[::-1])


def _grid_from_pixels(pixels: Pixels, meta: MapMetadata, unknown, values) -> OccupancyGrid:
    if values == "metre":
        vacancy, mask = vacancy_from_pixels(pixels, meta.negate)
        grid = OccupancyGrid.from_vacancy(vacancy, meta.resolution, origin=meta.origin)
        return grid.with_unknown(mask, unknown)
    p = occupancy_from_pixels(pixels, meta)
    return OccupancyGrid.from_occupancy(p, meta.resolution, unknown=unknown, origin=meta.origin)


def image_file(meta: MapMetadata, source) -> Path:
    """The image a map YAML (``source``) names, checked to be an existing file.

    Raises
    ------
    FileNotFoundError
        Nothing is there (the message gives the resolved path and the rule).
    ValueError
        The name resolves to a folder (``image: .``, or a folder's name).
    """
    image = meta.image
    if image.is_dir():
        raise ValueError(
            f"{source}: image names a folder ({image}), not an image file; give the file "
            "name of the map's picture (e.g. map.pgm), relative to the YAML file's folder"
        )
    if not image.is_file():
        raise FileNotFoundError(
            f"image {image.name!r} named by {source} not found at {image} (the image "
            "path is resolved relative to the YAML file's folder)"
        )
    return image


def load_yaml(path, unknown, values="cell") -> OccupancyGrid:
    """A grid from a map_server YAML and its image (see the module doc)."""
    check_values(values)
    meta = read_map_yaml(path)
    return _grid_from_pixels(read_pixels(image_file(meta, path)), meta, unknown, values)


def load_image(path, unknown, values="cell") -> OccupancyGrid:
    """A grid from a bare image: 1 m cells at the origin, trinary thresholds 0.65 / 0.196."""
    check_values(values)
    meta = MapMetadata.for_image(path)
    return _grid_from_pixels(read_pixels(path), meta, unknown, values)


# ---------------------------------------------------------------------- writing


def _format(value: float) -> str:
    return repr(float(value))


def save_yaml(grid: OccupancyGrid, path) -> list[Path]:
    """Write a 2-D grid as a map_server YAML and an image beside it.

    * Every known cell certainly free or occupied: a trinary PGM exactly as
      map_saver writes it (0 occupied, 254 free, 205 unknown; thresholds
      0.65 / 0.196). Round-trips exactly.
    * Otherwise ``mode: scale`` with thresholds 1 and 0, the grey level
      ``round(255 (1 - p))`` of the per-cell occupancy ``p`` (8 bits: levels
      come back within 1/510); unknown cells, if any, are transparent pixels
      of a grey + alpha PNG (PGM has no alpha).

    The image takes the YAML's name with ``.pgm`` / ``.png``. Returns the
    paths written, YAML first.
    """
    from PIL import Image

    if grid.ndim != 2:
        raise ValueError(
            f"a map_server YAML holds a 2-D map, this grid is {grid.ndim}-D; save it as .npy "
            "or .npz instead"
        )
    path = check_folder(path)
    p = grid.occupancy
    known = grid.known
    trinary = bool(np.all((p[known] == 0.0) | (p[known] == 1.0)))
    unknown_any = bool((~known).any())
    if trinary:
        pixels = np.where(p == 1.0, OCCUPIED_LEVEL, FREE_LEVEL).astype(np.uint8)
        pixels[~known] = UNKNOWN_LEVEL
        image = Image.fromarray(pixels[::-1].copy())
        image_path = path.with_suffix(".pgm")
        mode, occ_th, free_th = "trinary", DEFAULT_OCCUPIED_THRESH, DEFAULT_FREE_THRESH
    else:
        grey = np.rint(255.0 * (1.0 - p)).astype(np.uint8)
        mode, occ_th, free_th = "scale", 1.0, 0.0
        if unknown_any:
            alpha = np.where(known, 255, 0).astype(np.uint8)
            grey[~known] = UNKNOWN_LEVEL
            la = np.stack([grey, alpha], axis=-1)[::-1].copy()
            image = Image.fromarray(la)
            image_path = path.with_suffix(".png")
        else:
            image = Image.fromarray(grey[::-1].copy())
            image_path = path.with_suffix(".pgm")
    x, y = grid.origin
    text = (
        f"image: {image_path.name}\n"
        f"mode: {mode}\n"
        f"resolution: {_format(grid.resolution)}\n"
        f"origin: [{_format(x)}, {_format(y)}, {_format(grid.yaw)}]\n"
        "negate: 0\n"
        f"occupied_thresh: {occ_th}\n"
        f"free_thresh: {free_th}\n"
    )
    image.save(image_path)
    path.write_text(text, encoding="utf-8")
    return [path, image_path]
