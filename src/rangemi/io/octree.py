"""OctoMap files in and out (``.bt``, ``.ot``) through the ``octomap-python`` binding.

Reading
-------
An OctoMap octree has voxels of side ``res`` on the lattice of multiples of
``res`` in the tree's metres (keys ``k = floor(x / res) + 2^15``, 16 levels).
:func:`load_octree` paints its leaves into a 3-D :class:`~rangemi.OccupancyGrid`
indexed ``[z, y, x]``, row 0 at the origin, the origin the corner of voxel
``[0, 0, 0]`` in the tree's frame (no yaw):

* the grid covers the leaves' bounding box, or the voxels overlapping
  ``bbox``; voxels of a pruned (larger) leaf all get its value;
* ``depth`` reads the tree at a coarser level (``16``: the leaves; each level
  less doubles the voxel side). A coarse voxel takes OctoMap's inner-node
  value, the largest log-odds of its children (occupied wins), and is known
  when any child is;
* a node's occupancy is ``p = 1 / (1 + exp(-l))`` of its log-odds ``l``.
  OctoMap clamps log-odds to ``[logit(0.1192), logit(0.971)]`` so that maps
  stay updatable; with ``clamped="certain"`` (the default) a node at or beyond
  a clamping limit is certainly free (``p = 0``) or occupied (``p = 1``), which
  is what a ``.bt`` file (free/occupied only) means. ``clamped="logodds"``
  takes the limits literally (``p = 0.1192`` for free space: a mean free path
  of ~8 voxels, which hides most of a map from a sensor);
* voxels without a node are unknown and get the prior ``unknown``.

``.bt`` files hold the maximum-likelihood tree (every node free or occupied);
``.ot`` files hold every node's log-odds (``OcTree`` and ``ColorOcTree``).

Writing
-------
:func:`save_octree` writes a 3-D grid's known voxels (``.bt``: occupied where
``p >= 1/2``; ``.ot``: log-odds ``logit(p)``, certain voxels at the clamping
limits). :func:`save_octree_values` writes any per-voxel values (the MI) as the
node values of an ``.ot`` file; a ``.bt`` file cannot hold them (it keeps one
occupied/free bit per node). Values are stored as float32. Both need the
grid's origin on the lattice of multiples of its resolution, as for every map
read from OctoMap or :func:`rangemi.io.points_to_grid`.
"""

from __future__ import annotations

import os
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .._files import check_file, check_folder
from .._validation import check_choice, check_int
from ..grid import OccupancyGrid
from .lattice import box_range, check_bbox, check_voxel_count

__all__ = [
    "CLAMPED",
    "OCTREE_SUFFIXES",
    "load_octree",
    "octomap_binding",
    "save_octree",
    "save_octree_values",
]

OCTREE_SUFFIXES = (".bt", ".ot")
#: How nodes at OctoMap's clamping limits are read (see the module doc).
CLAMPED = ("certain", "logodds")

_FIRST_LINE = {".bt": b"# Octomap OcTree binary file", ".ot": b"# Octomap OcTree file"}
#: Bytes per node of an .ot file: the float32 log-odds, (3 colour bytes,) the child mask.
_NODE_BYTES = {"OcTree": 5, "ColorOcTree": 8}
#: Levels of every OctoMap octree (16-bit keys).
_TREE_DEPTH = 16
_KEY_OFFSET = 1 << (_TREE_DEPTH - 1)


def octomap_binding():
    """The ``octomap`` module of ``octomap-python``, or an ImportError naming the extra."""
    try:
        import octomap
    except ImportError as exc:
        raise ImportError(
            "OctoMap files (.bt, .ot) need the octomap-python binding: "
            'pip install "rangemi[octomap]"'
        ) from exc
    return octomap


class _NativeMessages:
    text = ""


@contextmanager
def _native_messages():
    """Collect what the C++ library prints on stderr, to put it into our error instead."""
    messages = _NativeMessages()
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all: nothing to collect
        yield messages
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield messages
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            messages.text = " ".join(sink.read().decode(errors="replace").split())


# ---------------------------------------------------------------------- reading
def _header(data: bytes, path: Path) -> tuple[str, dict, bytes]:
    """``(kind, fields, body)`` of an OctoMap file: kind ``.bt``/``.ot`` by its first line."""
    first, _, rest = data.partition(b"\n")
    kinds = [k for k, line in _FIRST_LINE.items() if first.rstrip() == line]
    if not kinds:
        raise ValueError(
            f"{path} is not an OctoMap file: its first line is not '# Octomap OcTree binary "
            "file' (.bt) or '# Octomap OcTree file' (.ot); save the map with OctoMap "
            "(octomap_saver, OcTree.writeBinary / write)"
        )
    fields = {}
    while True:
        line, newline, rest = rest.partition(b"\n")
        text = line.strip().decode(errors="replace")
        if not newline:
            raise ValueError(f"{path}: the OctoMap header has no 'data' line (truncated file)")
        if text == "data":
            return kinds[0], fields, rest
        if text and not text.startswith("#"):
            key, _, value = text.partition(" ")
            fields[key] = value.strip()


def _header_numbers(fields: dict, path: Path) -> tuple[str, int, float]:
    try:
        tree_type, size, resolution = fields["id"], int(fields["size"]), float(fields["res"])
    except KeyError as exc:
        raise ValueError(f"{path}: the OctoMap header lacks its {exc.args[0]!r} line") from None
    except ValueError:
        raise ValueError(f"{path}: the OctoMap header's size or res is not a number") from None
    if size < 0 or not resolution > 0:
        raise ValueError(f"{path}: the OctoMap header has size {size} and res {resolution}")
    return tree_type, size, resolution


def _check_kind(kind: str, path: Path) -> None:
    suffix = path.suffix.lower()
    if kind != suffix:
        what = "binary OctoMap (.bt)" if kind == ".bt" else "full OctoMap (.ot)"
        raise ValueError(f"{path} holds a {what} file: rename it to {path.stem}{kind}")


def read_tree(path):
    """The octree of an OctoMap file, checked: ``(tree, resolution)``.

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        Not an OctoMap file, a suffix that does not match its header, a tree
        type other than ``OcTree`` (``.ot``: also ``ColorOcTree``), or data
        that does not match the header (truncated or corrupt).
    ImportError
        ``octomap-python`` is not installed.
    """
    path = check_file(path)
    data = path.read_bytes()
    kind, fields, body = _header(data, path)
    _check_kind(kind, path)
    tree_type, size, resolution = _header_numbers(fields, path)
    types = ("OcTree",) if kind == ".bt" else tuple(_NODE_BYTES)
    if tree_type not in types:
        raise ValueError(
            f"{path} holds an octree of type {tree_type!r}; rangemi reads {' and '.join(types)} "
            f"{kind} files (convert it with OctoMap, e.g. to an OcTree .bt)"
        )
    octomap = octomap_binding()
    if kind == ".ot" and len(body) != size * _NODE_BYTES[tree_type]:
        raise ValueError(
            f"{path}: corrupt or truncated .ot file ({len(body)} bytes of data for {size} "
            f"nodes, expected {size * _NODE_BYTES[tree_type]})"
        )
    with _native_messages() as native:
        if kind == ".bt":
            tree = octomap.OcTree(resolution)
            ok = tree.readBinary(data)
        else:
            try:
                tree = getattr(octomap, tree_type).read(data)
                ok = True
            except ValueError:
                ok = False
    if not ok or tree.size() != size:
        detail = f" ({native.text})" if native.text else ""
        raise ValueError(f"{path}: corrupt or truncated {kind} file{detail}")
    return tree, resolution


def _leaves(tree, depth: int):
    """``(corner keys (n, 3) x y z, depths (n,), log-odds (n,))`` of the tree cut at ``depth``."""
    keys, depths, values = [], [], []
    for leaf in tree.begin_leafs(depth):
        key = leaf.getIndexKey()
        keys.append((key[0], key[1], key[2]))
        depths.append(leaf.getDepth())
        values.append(leaf.getValue())
    return (
        np.array(keys, dtype=np.int64).reshape(-1, 3),
        np.array(depths, dtype=np.int64),
        np.array(values, dtype=np.float64),
    )


def _occupancy(tree, logodds: np.ndarray, clamped: str) -> np.ndarray:
    p = 1.0 / (1.0 + np.exp(-logodds))
    if clamped == "certain":
        # the limits are float32 in OctoMap: compare in float32
        low = np.float32(tree.getClampingThresMinLog())
        high = np.float32(tree.getClampingThresMaxLog())
        values = logodds.astype(np.float32)
        p[values <= low] = 0.0
        p[values >= high] = 1.0
    return p


def _index_range(keys, sizes, shift, resolution, bbox, path):
    """Grid voxel index range ``[first, stop)`` (x, y, z, at the cut's level)."""
    if bbox is not None:
        lo, hi = check_bbox(bbox)
        first, stop = box_range(lo, hi, resolution * (1 << shift))
        offset = _KEY_OFFSET >> shift
        first, stop = first + offset, stop + offset
        limit = 1 << (_TREE_DEPTH - shift)
        if np.any(stop <= 0) or np.any(first >= limit):
            raise ValueError(f"bbox {np.array(bbox).tolist()} lies outside the octree's key range")
        return np.maximum(first, 0), np.minimum(stop, limit)
    if keys.shape[0] == 0:
        raise ValueError(
            f"{path} holds an empty octree; pass bbox= to read its volume as unknown space"
        )
    first = (keys >> shift).min(axis=0)
    stop = ((keys >> shift) + sizes[:, None]).max(axis=0)
    return first, stop


def _paint(out, corners, size, values) -> None:
    """``out[z, y, x] = value`` over the cube of ``size`` voxels at each corner (x, y, z)."""
    if size == 1:
        inside = np.all((corners >= 0) & (corners < np.array(out.shape[::-1])), axis=1)
        x, y, z = corners[inside].T
        out[z, y, x] = values[inside]
        return
    for corner, value in zip(corners.tolist(), values.tolist(), strict=True):
        x, y, z = (slice(max(c, 0), max(c + size, 0)) for c in corner)
        out[z, y, x] = value


def load_octree(path, unknown, *, depth=None, bbox=None, clamped=None) -> OccupancyGrid:
    """A 3-D grid from an OctoMap ``.bt`` or ``.ot`` file (see the module doc).

    Parameters
    ----------
    path : str or Path
        The OctoMap file.
    unknown : float or "half"
        Prior of the voxels without a node (a mean free path in metres).
    depth : int, optional
        Tree level to read, 1 to 16 (default 16, the leaves): voxels of side
        ``res * 2**(16 - depth)``.
    bbox : ((x0, y0, z0), (x1, y1, z1)), optional
        Read only the voxels overlapping this box (metres, the tree's frame);
        default: the bounding box of the tree's nodes.
    clamped : {"certain", "logodds"}, optional
        Nodes at OctoMap's clamping limits are certainly free/occupied
        (``"certain"``, the default) or have the limits' probabilities.

    Returns
    -------
    OccupancyGrid
        Indexed ``[z, y, x]``; ``origin`` the corner of voxel ``[0, 0, 0]`` in
        the tree's metres.

    Raises
    ------
    ValueError
        A bad file (see :func:`read_tree`), bad options, or a grid of more
        than :data:`rangemi.io.lattice.MAX_VOXELS` voxels.
    ImportError
        ``octomap-python`` is not installed (``pip install "rangemi[octomap]"``).
    """
    depth = _TREE_DEPTH if depth is None else check_int(depth, "depth", minimum=1, maximum=16)
    clamped = check_choice("certain" if clamped is None else clamped, "clamped", CLAMPED)
    tree, resolution = read_tree(path)
    keys, depths, logodds = _leaves(tree, depth)
    shift = _TREE_DEPTH - depth
    sizes = np.left_shift(1, depth - depths)
    first, stop = _index_range(keys, sizes, shift, resolution, bbox, path)
    shape = check_voxel_count(
        (stop - first)[::-1], "read a coarser depth= (each level less halves the side) or a bbox="
    )
    occupancy = np.full(shape, np.nan)
    corners = (keys >> shift) - first
    p = _occupancy(tree, logodds, clamped)
    for size in np.unique(sizes):
        chosen = sizes == size
        _paint(occupancy, corners[chosen], int(size), p[chosen])
    step = resolution * (1 << shift)
    origin = ((first << shift) - _KEY_OFFSET) * resolution
    return OccupancyGrid.from_occupancy(occupancy, step, unknown=unknown, origin=origin)


# ---------------------------------------------------------------------- writing
def _lattice_keys(grid: OccupancyGrid, cells: np.ndarray) -> np.ndarray:
    """OctoMap keys (n, 3: x y z) of the grid's voxels ``cells`` (n, 3: z y x)."""
    if grid.ndim != 3:
        raise ValueError(f"OctoMap files hold 3-D maps; this one is {grid.ndim}-D")
    if grid.yaw != 0.0:
        raise ValueError(f"OctoMap maps have no yaw; this grid has yaw {grid.yaw:g} rad")
    corner = grid.origin / grid.resolution
    if not np.allclose(corner, np.round(corner), rtol=0.0, atol=1e-6):
        raise ValueError(
            f"the grid's origin {grid.origin.tolist()} is not on OctoMap's voxel lattice "
            f"(multiples of the resolution {grid.resolution:g} m); give the grid an origin "
            f"such as {(np.floor(corner) * grid.resolution).tolist()}"
        )
    keys = cells[:, ::-1] + np.round(corner).astype(np.int64) + _KEY_OFFSET
    if keys.size and (keys.min() < 0 or keys.max() >= 2 * _KEY_OFFSET):
        raise ValueError(
            f"the grid reaches beyond OctoMap's key range (±{_KEY_OFFSET} voxels of "
            f"{grid.resolution:g} m around the origin of the world)"
        )
    return keys


def _tree(octomap, grid: OccupancyGrid, cells: np.ndarray, values: np.ndarray):
    """An OcTree at the grid's resolution with node ``cells`` set to ``values``."""
    keys = _lattice_keys(grid, cells)
    tree = octomap.OcTree(grid.resolution)
    key = octomap.OcTreeKey()
    for (kx, ky, kz), value in zip(keys.tolist(), values.tolist(), strict=True):
        key[0], key[1], key[2] = kx, ky, kz
        tree.updateNode(key, True, True).setLogOdds(value)
    tree.updateInnerOccupancy()  # inner nodes: the largest value of their children
    return tree


def _write(data: bytes, path: Path) -> list[Path]:
    if not data:
        raise ValueError(f"octomap-python could not serialise the tree for {path}")
    path.write_bytes(data)
    return [path]


def save_octree(grid: OccupancyGrid, path) -> list[Path]:
    """Write a 3-D grid's known voxels as an OctoMap ``.bt`` or ``.ot`` file.

    ``.ot``: node log-odds ``logit(p)``; certainly free / occupied voxels get
    OctoMap's clamping limits (read back as certain by :func:`load_octree`).
    ``.bt``: OctoMap's maximum-likelihood tree, occupied where ``p >= 1/2``.
    Unknown voxels get no node. The tree is not pruned (``.bt``: OctoMap prunes).

    Raises
    ------
    ValueError
        Not a 3-D grid, a yaw, an origin off the voxel lattice, a suffix other
        than ``.bt``/``.ot``.
    ImportError
        ``octomap-python`` is not installed.
    """
    path = check_folder(path)
    suffix = path.suffix.lower()
    if suffix not in OCTREE_SUFFIXES:
        raise ValueError(f"an OctoMap file ends in .bt or .ot, not {path.name!r}")
    octomap = octomap_binding()
    cells = np.argwhere(grid.known)
    p = grid.occupancy[grid.known]
    limits = octomap.OcTree(grid.resolution)
    with np.errstate(divide="ignore"):
        logodds = np.log(p) - np.log1p(-p)
    logodds[p == 0.0] = limits.getClampingThresMinLog()
    logodds[p == 1.0] = limits.getClampingThresMaxLog()
    tree = _tree(octomap, grid, cells, logodds)
    return _write(tree.writeBinary() if suffix == ".bt" else tree.write(), path)


def save_octree_values(values, grid: OccupancyGrid, path) -> list[Path]:
    """Write per-voxel ``values`` (e.g. the MI, nats·m²) as the node values of an ``.ot``.

    Every voxel of the grid gets a node (unknown ones too) whose value —
    OctoMap's log-odds field, ``OcTreeNode.getValue()`` — is the value, in
    float32; inner nodes hold the largest value of their children. Such a
    file is not an occupancy map: OctoMap tools that threshold log-odds will
    misread it. A ``.bt`` file cannot hold values (one free/occupied bit per
    node).

    Parameters
    ----------
    values : array_like, shape ``grid.shape``
        Finite values, indexed ``[z, y, x]`` like the grid.
    grid : OccupancyGrid
        The 3-D map the values belong to (its geometry places the nodes).
    path : str or Path
        An ``.ot`` file.

    Raises
    ------
    ValueError
        Values of another shape or not finite, a ``.bt`` or other suffix, a
        grid OctoMap cannot hold (see :func:`save_octree`).
    ImportError
        ``octomap-python`` is not installed.
    """
    path = check_folder(path)
    if path.suffix.lower() != ".ot":
        raise ValueError(
            f"values go into a full OctoMap file (.ot), not {path.name!r}: a .bt file keeps "
            "only one free/occupied bit per node"
        )
    values = np.asarray(values, dtype=np.float64)
    if values.shape != grid.shape:
        raise ValueError(f"values have shape {values.shape}, the grid {grid.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError("values must be finite to be stored in an octree")
    octomap = octomap_binding()
    cells = np.argwhere(np.ones(grid.shape, dtype=bool))
    return _write(_tree(octomap, grid, cells, values.ravel()).write(), path)
