"""Seeded procedural worlds: rooms with corridors and doors, caves, cubicle offices.

Every generator returns a :class:`~rangemi.explore.world.World` whose free
space is one 4-connected region, surrounded by a wall one cell thick, and in
which every door, corridor and aisle is at least ``passage`` metres wide, so
a robot of radius up to ``(passage - resolution) / 2`` reaches every free cell
(caves are pruned to guarantee it). The same ``(kind, shape, resolution,
seed, options)`` always gives the same world.
"""

from __future__ import annotations

import re

import numpy as np
from scipy import ndimage

from .._validation import check_cells, check_positive, check_resolution, whole_steps
from .world import World, footprint, traversable_mask

__all__ = ["KINDS", "generate_world", "world_from_spec"]

KINDS = ("rooms", "caves", "offices")


def _cells(metres: float, resolution: float, minimum: int = 1) -> int:
    return max(minimum, whole_steps(metres, resolution))


def _largest_component(free: np.ndarray) -> np.ndarray:
    labels, n = ndimage.label(free)
    if n <= 1:
        return free
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return labels == int(np.argmax(sizes))


# ---------------------------------------------------------------------- rooms
def _rooms(shape, resolution, rng, *, room, passage, corridor, corridor_probability):
    ny, nx = shape
    occ = np.zeros(shape, dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    min_room = _cells(room[0], resolution, 3)
    max_room = _cells(room[1], resolution, min_room)
    door = _cells(passage, resolution)
    band = _cells(corridor, resolution, door)
    walls = []  # (axis, position, lo, hi): a wall line to pierce with a door

    def split(y0, y1, x0, x1, depth):
        """Free interior [y0, y1) x [x0, x1), walls just outside it."""
        h, w = y1 - y0, x1 - x0
        if max(h, w) < 2 * min_room + 1:
            return
        if max(h, w) <= max_room and rng.random() < 0.5:
            return
        axis = 0 if (h > w or (h == w and rng.random() < 0.5)) else 1  # 0: wall is a row
        lo, hi = (y0, y1) if axis == 0 else (x0, x1)
        size = hi - lo
        if size < 2 * min_room + 1:
            axis = 1 - axis
            lo, hi = (y0, y1) if axis == 0 else (x0, x1)
            size = hi - lo
        use_corridor = (
            depth <= 1 and size >= 2 * min_room + band + 2 and rng.random() < corridor_probability
        )
        width = band + 2 if use_corridor else 1  # cells taken by the wall(s) and corridor
        s = int(rng.integers(lo + min_room, hi - min_room - width + 2))
        a_lo, a_hi = (x0, x1) if axis == 0 else (y0, y1)
        first, last = s, s + width - 1
        for pos in {first, last}:
            if axis == 0:
                occ[pos, a_lo:a_hi] = True
            else:
                occ[a_lo:a_hi, pos] = True
            walls.append((axis, pos, a_lo, a_hi))
        if axis == 0:
            split(y0, first, x0, x1, depth + 1)
            split(last + 1, y1, x0, x1, depth + 1)
        else:
            split(y0, y1, x0, first, depth + 1)
            split(y0, y1, last + 1, x1, depth + 1)

    split(1, ny - 1, 1, nx - 1, 0)
    for axis, pos, a_lo, a_hi in walls:
        line = occ[pos] if axis == 0 else occ[:, pos]
        before = occ[pos - 1] if axis == 0 else occ[:, pos - 1]
        after = occ[pos + 1] if axis == 0 else occ[:, pos + 1]
        ok = line & ~before & ~after  # wall cells with free space on both sides
        starts = [t for t in range(a_lo, a_hi - door + 1) if ok[t : t + door].all()]
        if starts:
            t = starts[int(rng.integers(len(starts)))]
            if axis == 0:
                occ[pos, t : t + door] = False
            else:
                occ[t : t + door, pos] = False
    return occ


# ---------------------------------------------------------------------- caves
def _caves(shape, resolution, rng, *, feature, fill, passage, iterations=5):
    ny, nx = shape
    f = max(1, round(feature / resolution))
    cy, cx = -(-ny // f), -(-nx // f)
    occ = rng.random((cy, cx)) < fill
    kernel = np.ones((3, 3), dtype=int)
    for _ in range(iterations):
        occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
        walls = ndimage.convolve(occ.astype(int), kernel, mode="constant", cval=1)
        occ = walls >= 5
    occ = np.kron(occ, np.ones((f, f), dtype=bool))[:ny, :nx]
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return _coverable(occ, resolution, passage)  # what a robot reaches and covers


# ---------------------------------------------------------------------- offices
#: chances that a cubicle is merged with the next (no partition between them), has no
#: front wall, or that a row pair has a cross aisle through it
_MERGED, _OPEN_FRONT, _CROSS_AISLE = 0.15, 0.15, 0.6


def _offices(shape, resolution, rng, *, cubicle, passage, opening):
    """Rows of cubicles back to back along aisles; each pair of rows draws its own
    depth and cubicle widths, some cubicles are merged or open, a pair may have a
    cross aisle, the openings sit anywhere along the fronts, and the rows run along
    x or y."""
    along_y = bool(rng.random() < 0.5)
    ny, nx = shape[::-1] if along_y else shape
    occ = np.zeros((ny, nx), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    aisle = _cells(passage, resolution, 1) + int(rng.integers(0, 2))
    gap = _cells(opening, resolution, 1)
    walk = _cells(passage, resolution, 1)

    def draw(metres):  # a cubicle side in cells, 0.8-1.2 x the nominal one
        return _cells(metres * (0.8 + 0.4 * rng.random()), resolution, 3)

    def slots():  # [(left partition, right partition)] of one row pair
        out = []
        x = 1 + aisle + int(rng.integers(0, 2))
        while True:
            width = draw(cubicle)
            while rng.random() < _MERGED and x + 2 * width + 1 <= nx - 1 - aisle:
                width += draw(cubicle)
            if x + width + 1 > nx - 1 - aisle:
                return out
            out.append((x, x + width))
            x += width

    def row(y_back, facing, depth, cells, cross):
        occ[y_back, 1 + aisle : nx - 1 - aisle] = True
        front = y_back + facing * depth
        lo, hi = sorted((y_back, front))
        for k, (x0, x1) in enumerate(cells):
            occ[lo : hi + 1, x0] = True  # partitions
            occ[lo : hi + 1, x1] = True
            if k == cross:
                continue
            stubs = x1 - x0 - 1 - gap  # front wall left beside the opening
            if stubs > 0 and rng.random() >= _OPEN_FRONT:
                left = int(rng.integers(0, stubs + 1))
                occ[front, x0 : x0 + left + 1] = True
                occ[front, x1 - (stubs - left) : x1 + 1] = True

    y = 1 + aisle
    while True:
        depth = draw(cubicle)
        if y + depth + aisle > ny - 1:
            break
        cells = slots()
        pair = y + 2 * depth + aisle + 1 <= ny - 1
        wide = [k for k, (x0, x1) in enumerate(cells) if x1 - x0 - 1 >= walk]
        cross = -1
        if pair and wide and rng.random() < _CROSS_AISLE:
            cross = wide[int(rng.integers(len(wide)))]
        if pair:
            back = y + depth
            row(back, -1, depth, cells, cross)
            row(back, +1, depth, cells, cross)
            if cross >= 0:  # the aisle through both rows, partition to partition
                x0, x1 = cells[cross]
                occ[back, x0 + 1 : x1] = False
            y = back + depth + 1 + aisle
        else:
            row(y, +1, depth, cells, -1)
            break
    occ = _coverable(occ, resolution, passage)
    return occ.T if along_y else occ


def _coverable(occ, resolution, passage):
    """``occ`` with every free cell a robot of the design radius cannot reach and
    cover (from the largest region it can move in) made occupied."""
    radius = max(0.0, 0.5 * (passage - resolution))
    centres = _largest_component(traversable_mask(occ, resolution, radius))
    if not centres.any():
        return np.ones(occ.shape, dtype=bool)
    return ~(footprint(centres, resolution, radius) & ~occ)


# ---------------------------------------------------------------------- public
def _check_room_for_a_passage(ny: int, nx: int, resolution: float, passage: float) -> None:
    """The free interior (inside the one-cell outer wall) must be one passage wide."""
    inner = (min(ny, nx) - 2) * resolution
    if inner < passage:
        need = passage / (min(ny, nx) - 2)
        raise ValueError(
            f"a {ny} x {nx} world of {resolution:g} m cells is {ny * resolution:g} x "
            f"{nx * resolution:g} m, too small for its passages of {passage:g} m (doors, "
            f"corridors, aisles); use cells of at least {need:.3g} m for this shape, or more cells"
        )


def generate_world(
    kind: str,
    shape=(80, 80),
    resolution: float = 0.1,
    seed: int = 0,
    *,
    passage: float | None = None,
    name: str | None = None,
    **options,
) -> World:
    """A seeded procedural world.

    Parameters
    ----------
    kind : {"rooms", "caves", "offices"}
        ``rooms``: rooms split recursively (binary space partition) with a
        door in every wall and, near the top of the partition, corridors;
        ``caves``: a cellular automaton (fill 45 %, 4-5 rule) at the scale
        ``feature`` metres, pruned to what a robot reaches; ``offices``: an
        open hall with pairs of cubicle rows back to back along aisles (rows
        along x or y; each pair its own depth and cubicle widths, some cubicles
        merged or without a front wall, openings anywhere along the fronts, and
        often a cross aisle through the pair), pruned like caves.
    shape : (int, int)
        Cells ``(ny, nx)``; at least 12 each.
    resolution : float
        Cell side in metres.
    seed : int
        Seed of the generator (``numpy.random.default_rng``).
    passage : float, optional
        Narrowest door, corridor or aisle in metres (default
        ``max(0.8, 3 * resolution)``).
    name : str, optional
        Label (default ``"{kind}-{seed}"``).
    **options
        ``rooms``: ``room=(min, max)`` room side in metres (default (2.5, 6)),
        ``corridor`` width in metres (default 1.5 × passage),
        ``corridor_probability`` (default 0.7). ``caves``: ``feature`` in
        metres (default 0.5), ``fill`` (default 0.45). ``offices``:
        ``cubicle`` side in metres (default 2), ``opening`` in metres
        (default = passage).

    Raises
    ------
    ValueError
        Unknown kind or option, a shape too small or larger than
        :data:`~rangemi.defaults.MAX_MAP_CELLS`, a world too small for one
        passage, bad sizes.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}; got {kind!r}")
    try:
        ny, nx = (int(v) for v in shape)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"shape must be two cell counts (ny, nx), got {shape!r}") from exc
    if ny < 12 or nx < 12:
        raise ValueError(f"shape must be at least 12 x 12 cells, got {ny} x {nx}")
    check_cells((ny, nx), "the world")
    resolution = check_resolution(resolution)
    passage = max(0.8, 3 * resolution) if passage is None else check_positive(passage, "passage")
    _check_room_for_a_passage(ny, nx, resolution, passage)
    rng = np.random.default_rng(seed)
    defaults = {
        "rooms": {"room": (2.5, 6.0), "corridor": 1.5 * passage, "corridor_probability": 0.7},
        "caves": {"feature": 0.5, "fill": 0.45},
        "offices": {"cubicle": 2.0, "opening": passage},
    }[kind]
    unknown = set(options) - set(defaults)
    if unknown:
        raise ValueError(
            f"unknown option(s) {sorted(unknown)} for kind {kind!r}; valid: {sorted(defaults)}"
        )
    opts = {**defaults, **options}
    build = {"rooms": _rooms, "caves": _caves, "offices": _offices}[kind]
    for _ in range(20):  # caves may come out empty: draw again (still deterministic)
        occ = build((ny, nx), resolution, rng, passage=passage, **opts)
        free = _largest_component(~occ)
        if free.sum() >= 0.2 * free.size:
            break
    else:
        raise ValueError(
            f"could not generate a {kind} world with enough free space at shape {shape}; "
            "use a larger shape or other options"
        )
    return World(~free, resolution, (0.0, 0.0), name=f"{kind}-{seed}" if name is None else name)


_SHAPE = re.compile(r"^(\d+)x(\d+)$")
_SPEC_FORM = "KIND[:NYxNX[:RES[:SEED]]]"


def _spec_error(spec: str, problem: str) -> ValueError:
    return ValueError(
        f"world spec {spec!r}: {problem} (the form is {_SPEC_FORM}, e.g. rooms:80x80:0.1:3)"
    )


def _spec_fields(spec: str, fields: list[str]) -> tuple[tuple[int, int], float, int]:
    """Shape, resolution and seed of a spec's fields after the kind (each optional, in order;
    the shape is the field with an ``x``)."""
    shape, resolution, seed = (80, 80), 0.1, 0
    if fields and _SHAPE.match(fields[0]):
        m = _SHAPE.match(fields.pop(0))
        shape = (int(m.group(1)), int(m.group(2)))
    elif fields and "x" in fields[0].lower():
        raise _spec_error(spec, f"the shape {fields[0]!r} must be NYxNX in cells (e.g. 80x80)")
    if fields:
        resolution = _spec_value(spec, fields.pop(0), float, "the resolution", "metres per cell")
    if fields:
        seed = _spec_value(spec, fields.pop(0), int, "the seed", "a whole number")
    if fields:
        raise _spec_error(spec, f"{len(fields)} field(s) too many")
    return shape, resolution, seed


def _spec_value(spec: str, text: str, convert, name: str, meaning: str):
    try:
        return convert(text)
    except ValueError:
        raise _spec_error(spec, f"{name} {text!r} must be {meaning}") from None


def world_from_spec(spec: str) -> World:
    """A generated world from ``KIND[:NYxNX[:RESOLUTION[:SEED]]]``.

    Examples: ``rooms`` (80 x 80 cells of 0.1 m, seed 0), ``caves:120x160:0.05:3``,
    ``offices:200x200:5e-2``. Numbers may be written in exponent form.

    Raises
    ------
    ValueError
        If ``spec`` does not have that form (the message names the field at
        fault), or :func:`generate_world` refuses its values (prefixed with the spec).
    """
    text = spec.strip()
    kind, *fields = text.split(":")
    if kind not in KINDS:
        raise ValueError(
            f"{spec!r} is neither a map file nor a generated world {_SPEC_FORM} "
            f"with KIND one of {', '.join(KINDS)} (e.g. rooms:80x80:0.1:3)"
        )
    shape, resolution, seed = _spec_fields(text, [f.strip() for f in fields])
    try:
        return generate_world(kind, shape, resolution, seed, name=text.replace(":", "_"))
    except ValueError as exc:
        raise ValueError(f"world spec {text!r}: {exc}") from None
