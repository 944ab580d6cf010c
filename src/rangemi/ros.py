"""Mutual information from ROS recordings, without a ROS install.

Needs the optional extra ``pip install "rangemi[ros]"`` (the pure-Python
``rosbags``); without it the functions that open a bag raise an
``ImportError`` saying so. Inputs are ROS 1 ``.bag`` files, rosbag2 folders
(sqlite3 or MCAP storage) or single ``.mcap`` / ``.db3`` files; outputs are
rosbag2 folders in MCAP storage (``OUT/metadata.yaml`` + ``OUT/OUT.mcap``),
which rviz2, Foxglove Studio and ``ros2 bag play`` open.

* :func:`read_maps` — the ``nav_msgs/OccupancyGrid`` messages of a topic as
  :class:`~rangemi.io.bags.GridMessage` (grid, stamp, frame), read with the
  semantics of :meth:`rangemi.OccupancyGrid.from_ros` (origin = outer corner
  of cell ``[0, 0]``, its yaw honoured).
* :func:`read_scans` — the ``sensor_msgs/LaserScan`` messages of a topic as
  :class:`~rangemi.explore.sensor.Scan` in a fixed frame, each at the pose
  of its frame at its stamp, interpolated from ``/tf`` (+ ``/tf_static``) or
  a ``nav_msgs/Odometry`` topic.
* :func:`bag_mi` — the MI of every (Nth) map of a topic, written with
  :func:`write_mi`: at each map's record time, with its header stamp and
  frame,

  ====================  ==================================================
  ``/mi``               ``nav_msgs/OccupancyGrid``: the MI (of the best yaw
                        with ``orientations``) scaled to 0..100 by the
                        message's maximum, on the map's geometry
  ``/mi_raw``           ``std_msgs/Float32MultiArray``: that MI in nats·m,
                        row-major ``[y, x]``, dims labelled ``height``,
                        ``width`` (``all_yaws``: every yaw, ``[yaw, y, x]``)
  ``/mi_yaw``           with ``orientations``: the best yaw of every cell
                        (radians in the map's frame), like ``/mi_raw``
  ``/next_best_view``   ``geometry_msgs/PoseStamped``: the centre of the
                        known free cell of largest MI, facing its best yaw
                        (identity orientation for a full-circle sensor)
  ====================  ==================================================

* :func:`replay` — builds a map from LaserScans with rangemi's mapper
  (:class:`~rangemi.explore.mapping.MapBuilder`) and writes ``/map`` and
  the topics above after every Nth scan.

Units are metres, radians and nats; arrays are ``[y, x]`` with row 0 at the
map's origin; stamps are integer nanoseconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._validation import check_int, check_positive
from .defaults import BAG, DEFAULT_BEAMS, DEFAULT_MEAN_FREE_PATH
from .explore.mapping import InverseSensorModel, MapBuilder
from .explore.paths import free_space
from .explore.sensor import Scan
from .grid import OccupancyGrid
from .io.bags import (
    LASER_SCAN,
    OCCUPANCY_GRID,
    ODOMETRY,
    TF,
    BagReader,
    BagWriter,
    GridMessage,
    check_bag_output,
    grid_from_message,
    laser_scan,
    occupancy_percent,
    transforms_of,
)
from .io.transforms import frame_name
from .mi.plan import SurfacePlan
from .mi.views import best_view, orientation_yaws
from .progress import as_progress

__all__ = [
    "MAPPERS",
    "BagOutput",
    "MiResult",
    "NextBestView",
    "ScanLog",
    "StampedScan",
    "Surfaces",
    "bag_mi",
    "mi_result",
    "next_best_view",
    "read_maps",
    "read_scans",
    "replay",
    "write_mi",
]

#: The mappers :func:`replay` offers.
MAPPERS = ("log-odds", "exact")


# ---------------------------------------------------------------------- maps in


def _every(every) -> int:
    return check_int(every, "every", minimum=1)


def _iter_maps(bag: BagReader, topic: str, unknown, every: int, option: str):
    for i, (time, message) in enumerate(bag.messages(topic, OCCUPANCY_GRID, option)):
        if i % every:
            continue
        try:
            yield grid_from_message(message, time, unknown)
        except ValueError as exc:
            raise ValueError(f"{bag.path}: map message {i} of {topic}: {exc}") from None


def read_maps(
    path, topic: str = BAG["map_topic"], *, unknown=DEFAULT_MEAN_FREE_PATH, every: int = 1
) -> list[GridMessage]:
    """The occupancy grids of a topic of a bag.

    Parameters
    ----------
    path : str or Path
        A ROS 1 ``.bag``, a rosbag2 folder, or a ``.mcap`` / ``.db3`` file.
    topic : str
        A ``nav_msgs/OccupancyGrid`` topic.
    unknown : float or "half"
        Prior of the cells marked -1 (a mean free path in metres).
    every : int
        Keep every Nth message (the first, the (N+1)th, ...).

    Returns
    -------
    list of GridMessage
        ``grid``, ``stamp`` (ns), ``frame``, ``time`` (record time, ns), ``z``.

    Raises
    ------
    ImportError
        rosbags is missing (``pip install "rangemi[ros]"``).
    FileNotFoundError
        No bag at ``path``.
    ValueError
        Not a bag, a corrupt or empty one, no such topic (the message lists
        the bag's topics), a topic of another type, a malformed grid.
    """
    every = _every(every)
    with BagReader(path) as bag:
        return list(_iter_maps(bag, topic, unknown, every, "the topic"))


# ---------------------------------------------------------------------- scans in


@dataclass(frozen=True)
class StampedScan:
    """A LaserScan placed in the fixed frame.

    Attributes
    ----------
    scan : Scan
        Pose and beams in ``frame`` (the valid beams only, REP 117).
    stamp, time : int
        Header stamp and record time, ns.
    """

    scan: Scan
    stamp: int
    time: int


@dataclass(frozen=True)
class ScanLog:
    """The scans of a topic with poses.

    Attributes
    ----------
    scans : list of StampedScan
    frame : str
        The fixed frame the poses are in.
    dropped : int
        Scans without a pose at their stamp (before the first or after the
        last transform), left out.
    """

    scans: list
    frame: str
    dropped: int = 0


def _sensor_range(data, max_range) -> float:
    reach = data.range_max if math.isfinite(data.range_max) and data.range_max > 0 else math.inf
    if max_range is not None:
        reach = min(reach, max_range)
    if not math.isfinite(reach):
        raise ValueError(
            f"a LaserScan at {data.stamp} ns has range_max {data.range_max!r}; pass "
            "max_range (--max-range) to say how far its beams may be trusted"
        )
    return reach


def _sensor_frame(tree, frame: str, odometry, odom_child) -> str:
    if frame in tree:
        return frame
    if odometry is not None and odom_child is not None:
        return odom_child  # no transform for the scan's frame: the scanner sits on the robot
    known = ", ".join(tree.frames) or "none"
    raise ValueError(
        f"no transform reaches the scans' frame {frame!r} (frames in /tf: {known}); record "
        "/tf with it, or pass an odometry topic (--odom) to place the scanner at the robot"
    )


def read_scans(
    path,
    topic: str = BAG["scan_topic"],
    *,
    odom: str | None = None,
    max_range: float | None = None,
    fixed_frame: str | None = None,
) -> ScanLog:
    """The LaserScans of a topic, each at the pose of its frame at its stamp.

    Parameters
    ----------
    path : str or Path
        The bag.
    topic : str
        A ``sensor_msgs/LaserScan`` topic.
    odom : str, optional
        A ``nav_msgs/Odometry`` topic giving the robot's pose (its link
        replaces what ``/tf`` says about it). Scans whose frame no transform
        reaches are then placed at the odometry's ``child_frame_id``.
    max_range : float, optional
        Trust readings up to this many metres (default: each scan's
        ``range_max``); readings at or beyond it are "no return" (free up
        to it).
    fixed_frame : str, optional
        The frame of the poses (default: the root of the scans' tf tree,
        e.g. ``map`` or ``odom``).

    Returns
    -------
    ScanLog

    Raises
    ------
    ValueError
        As :func:`read_maps`; no pose source (no ``/tf`` and no ``odom``), no
        scan with a pose, a frame no transform reaches.
    """
    if max_range is not None:
        max_range = check_positive(max_range, "max_range")
    with BagReader(path) as bag:
        bag.check(topic, LASER_SCAN, "--scan")
        if odom is None and not bag.has("/tf", TF):
            raise ValueError(
                f"{bag.path} has no /tf ({TF}) to place the scans; pass an odometry topic "
                f"(--odom). Its topics: {bag.describe()}"
            )
        tree = transforms_of(bag, odometry=odom)
        odom_child = _odometry_child(bag, odom)
        data = [laser_scan(m, t) for t, m in bag.messages(topic, LASER_SCAN, "--scan")]
    frame = _sensor_frame(tree, data[0].frame, odom, odom_child)
    fixed = tree.root(frame) if fixed_frame is None else fixed_frame
    scans = [_placed(d, tree, fixed, odom, odom_child, max_range) for d in data]
    kept = [s for s in scans if s is not None]
    if not kept:
        raise ValueError(
            f"none of the {len(data)} scans of {topic} has a pose: the transforms to "
            f"{fixed!r} do not cover their stamps"
        )
    return ScanLog(kept, fixed, len(scans) - len(kept))


def _placed(data, tree, fixed, odom, odom_child, max_range) -> StampedScan | None:
    """One scan at the pose of its frame in ``fixed`` at its stamp (None: no pose)."""
    pose = tree.pose(_sensor_frame(tree, data.frame, odom, odom_child), data.stamp, fixed)
    if pose is None:
        return None
    reach = _sensor_range(data, max_range)
    floor = data.range_min if math.isfinite(data.range_min) and data.range_min > 0 else 0.0
    if floor >= reach:
        raise ValueError(
            f"a LaserScan at {data.stamp} ns has range_min {floor:g} m, not below the "
            f"range {reach:g} m it is trusted to; pass a larger max_range (--max-range)"
        )
    scan = Scan.from_ranges(pose, data.angles, data.ranges, reach, floor)
    return StampedScan(scan, data.stamp, data.time)


def _odometry_child(bag, odom):
    if odom is None:
        return None
    for _, message in bag.messages(odom, ODOMETRY, "--odom"):
        return frame_name(message.child_frame_id)
    return None


# ---------------------------------------------------------------------- MI


@dataclass(frozen=True)
class NextBestView:
    """Where a scan would teach most.

    Attributes
    ----------
    x, y, yaw : float
        Centre of the cell (map frame, metres) and sensor yaw (radians).
    information : float
        Its MI, nats·m.
    cell : (int, int)
        ``[row, col]`` of the cell.
    """

    x: float
    y: float
    yaw: float
    information: float
    cell: tuple


def next_best_view(
    grid: OccupancyGrid, information, yaws=None, free_below: float = BAG["free_below"]
) -> NextBestView:
    """The known free cell (occupancy below ``free_below``) of largest MI, and its yaw.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (2-D).
    information : ndarray, shape (H, W) or (K, H, W)
        The MI (per orientation).
    yaws : array_like, shape (K,), optional
        The yaw of each orientation in the grid's frame (radians,
        :func:`rangemi.orientation_yaws`); the result's yaw adds the grid's
        own yaw. ``None``: a full-circle sensor, yaw 0.
    free_below : float
        Only known cells with occupancy below it are candidates; when there
        is none, every cell is.
    """
    info = np.asarray(information, dtype=np.float64)
    if yaws is None:
        best, yaw = info, np.zeros(info.shape)
    else:
        best, yaw = best_view(info, yaws)
        yaw = yaw + grid.yaw
    if best.shape != grid.shape:
        raise ValueError(f"information has shape {info.shape}, the map {grid.shape}")
    candidates = free_space(grid, free_below)
    if not candidates.any():
        candidates = np.ones(grid.shape, dtype=bool)
    flat = np.where(candidates, best, -np.inf).argmax()
    row, col = np.unravel_index(flat, grid.shape)
    x, y = grid.cell_to_world([row, col])
    return NextBestView(
        float(x),
        float(y),
        math.remainder(float(yaw[row, col]), 2 * math.pi),
        float(best[row, col]),
        (int(row), int(col)),
    )


class Surfaces:
    """MI surfaces for maps of changing shapes, a :class:`~rangemi.SurfacePlan` per shape.

    Parameters
    ----------
    beams : int, optional
        Beams of a full circle (default 200).
    max_range : float, optional
        The sensor's range in metres (default: unlimited).
    fov : float, optional
        Field of view in radians (default: the full circle).
    orientations : int, optional
        Yaws evaluated (with ``fov``; default ``BAG["orientations"]``, 36).
    """

    def __init__(self, beams=None, *, max_range=None, fov=None, orientations=None):
        self.beams = DEFAULT_BEAMS if beams is None else check_int(beams, "beams", minimum=1)
        if fov is not None and orientations is None:
            orientations = BAG["orientations"]
        self.options = {"max_range": max_range, "fov": fov, "orientations": orientations}
        self.yaws = None if orientations is None else orientation_yaws(self.beams, orientations)
        self._plan = None
        SurfacePlan((2, 2), self.beams, **self.options)  # checks the options now

    def __call__(self, grid: OccupancyGrid) -> np.ndarray:
        """The MI of ``grid`` (``(H, W)``, or ``(K, H, W)`` with orientations)."""
        if self._plan is None or self._plan.shape != grid.shape:
            self._plan = SurfacePlan(grid.shape, self.beams, **self.options)
        return self._plan(grid)


@dataclass(frozen=True)
class MiResult:
    """The MI of one map, ready to be written (see :func:`write_mi`).

    Attributes
    ----------
    map : GridMessage
        The map, with its stamp, frame and record time.
    information : ndarray
        ``(H, W)`` or ``(K, H, W)``, nats·m.
    view : NextBestView
    yaws : ndarray or None
        Yaw of each orientation (grid frame), or None.
    """

    map: GridMessage
    information: np.ndarray
    view: NextBestView
    yaws: np.ndarray | None = None

    @property
    def best(self) -> np.ndarray:
        """The MI of the best yaw at every cell, ``(H, W)``."""
        return self.information if self.yaws is None else self.information.max(axis=0)


def mi_result(message: GridMessage, surfaces: Surfaces) -> MiResult:
    """The MI of one map and its next best view."""
    information = surfaces(message.grid)
    view = next_best_view(message.grid, information, surfaces.yaws)
    return MiResult(message, information, view, surfaces.yaws)


def mi_percent(best: np.ndarray) -> np.ndarray:
    """int8 ``0..100``: the MI over its maximum (all 0 when the maximum is 0)."""
    top = float(best.max()) if best.size else 0.0
    if not top > 0.0:
        return np.zeros(best.shape, dtype=np.int8)
    return np.rint(100.0 * np.clip(best, 0.0, None) / top).astype(np.int8)


# ---------------------------------------------------------------------- bags out


@dataclass(frozen=True)
class BagOutput:
    """What was written.

    Attributes
    ----------
    path : Path
        The rosbag2 folder.
    mcap : Path
        Its MCAP file.
    counts : dict
        Messages per topic.
    seconds : list of float
        Time of each MI surface, seconds.
    dropped : int
        Scans left out for want of a pose (replay).
    """

    path: Path
    mcap: Path
    counts: dict
    seconds: list = field(default_factory=list)
    dropped: int = 0


def _write_one(writer: BagWriter, result: MiResult, with_map: bool, all_yaws: bool) -> None:
    m = result.map
    if with_map:
        writer.write_grid(
            BAG["map_topic"], m.time, m.stamp, m.frame, m.grid, occupancy_percent(m.grid), m.z
        )
    percent = mi_percent(result.best)
    writer.write_grid(BAG["mi_topic"], m.time, m.stamp, m.frame, m.grid, percent, m.z)
    if result.yaws is None:
        writer.write_array(BAG["raw_topic"], m.time, result.information, ("height", "width"))
    elif all_yaws:
        labels = ("yaw", "height", "width")
        writer.write_array(BAG["raw_topic"], m.time, result.information, labels)
    else:
        best, yaw = best_view(result.information, result.yaws)
        writer.write_array(BAG["raw_topic"], m.time, best, ("height", "width"))
        yaw = np.remainder(yaw + m.grid.yaw + math.pi, 2 * math.pi) - math.pi
        writer.write_array(BAG["yaw_topic"], m.time, yaw, ("height", "width"))
    v = result.view
    yaw = 0.0 if result.yaws is None else v.yaw
    writer.write_pose(BAG["view_topic"], m.time, m.stamp, m.frame, v.x, v.y, yaw, m.z)


def write_mi(
    path, results, *, force: bool = False, maps: bool = False, all_yaws: bool = False
) -> BagOutput:
    """Write MI results as a rosbag2 in MCAP storage (topics: see the module doc).

    Parameters
    ----------
    path : str or Path
        The bag folder to create (its parent must exist).
    results : iterable of MiResult
        Written as they come (a generator is consumed lazily).
    force : bool
        Replace a rosbag2 folder already there.
    maps : bool
        Also write each result's map on ``/map`` (occupancy in percent, -1
        unknown).
    all_yaws : bool
        With orientations, ``/mi_raw`` holds the MI of every yaw
        (``[yaw, y, x]``, K times the size) instead of the best yaw's MI and
        ``/mi_yaw``.

    Raises
    ------
    FileExistsError
        A bag is there and ``force`` is False (checked before anything else).
    """
    path = check_bag_output(path, force)
    return _write(path, results, maps, all_yaws, [])


def _write(path: Path, results, maps: bool, all_yaws: bool, seconds: list) -> BagOutput:
    with BagWriter(path) as writer:
        for result in results:
            _write_one(writer, result, maps, all_yaws)
    return BagOutput(path, writer.mcap, dict(writer.counts), seconds)


def _timed(message: GridMessage, surfaces: Surfaces, seconds: list) -> MiResult:
    import time

    start = time.perf_counter()
    result = mi_result(message, surfaces)
    seconds.append(time.perf_counter() - start)
    return result


def bag_mi(
    path,
    output,
    *,
    topic: str = BAG["map_topic"],
    every: int = BAG["every"],
    beams=None,
    max_range=None,
    fov=None,
    orientations=None,
    unknown=DEFAULT_MEAN_FREE_PATH,
    all_yaws: bool = False,
    force: bool = False,
    progress=None,
) -> BagOutput:
    """The MI of every (Nth) map of a topic, written as a rosbag2 in MCAP storage.

    Parameters
    ----------
    path : str or Path
        The input bag (see :func:`read_maps`).
    output : str or Path
        The output bag folder (``output/output.mcap`` inside).
    topic : str
        The ``nav_msgs/OccupancyGrid`` topic.
    every : int
        Every Nth map message.
    beams, max_range, fov, orientations
        As in :func:`rangemi.mutual_information` (``fov`` in radians).
    unknown : float or "half"
        Prior of unknown cells.
    all_yaws : bool
        See :func:`write_mi`.
    force : bool
        Replace an existing output bag.
    progress : callable, optional
        ``progress(done, total, label)`` after each map.

    Returns
    -------
    BagOutput

    Raises
    ------
    FileExistsError
        The output exists and ``force`` is False (checked before reading).
    ValueError
        As :func:`read_maps`; bad MI options.
    """
    every = _every(every)
    surfaces = Surfaces(beams, max_range=max_range, fov=fov, orientations=orientations)
    output = check_bag_output(output, force)
    progress = as_progress(progress)
    seconds: list = []
    with BagReader(path) as bag:
        total = -(-bag.check(topic, OCCUPANCY_GRID, "--topic") // every)

        def results():
            for i, message in enumerate(_iter_maps(bag, topic, unknown, every, "--topic")):
                yield _timed(message, surfaces, seconds)
                if progress is not None:
                    progress(i + 1, total, "maps")

        return _write(output, results(), False, all_yaws, seconds)


# ---------------------------------------------------------------------- replay


def _mapper(mapper: str):
    if mapper not in MAPPERS:
        raise ValueError(f"mapper must be one of {', '.join(MAPPERS)}, got {mapper!r}")
    if mapper == "exact":
        return None
    return InverseSensorModel(
        BAG["p_free"], BAG["p_occupied"], BAG["clamp"], initial_log_odds=BAG["initial_log_odds"]
    )


def empty_map(scans, resolution: float, unknown=DEFAULT_MEAN_FREE_PATH) -> OccupancyGrid:
    """An all-unknown map (yaw 0) just covering every pose and beam end of ``scans``.

    Raises
    ------
    ValueError
        The map would exceed ``BAG["max_cells"]`` cells (the message says how
        to shrink it).
    """
    resolution = check_positive(resolution, "resolution")
    points = [np.asarray([s.pose[:2]]) for s in scans] + [s.endpoints for s in scans]
    points = np.concatenate(points)
    lo = np.floor(points.min(axis=0) / resolution) - 1
    hi = np.floor(points.max(axis=0) / resolution) + 2
    cols, rows = (int(v) for v in hi - lo)
    if rows * cols > BAG["max_cells"]:
        raise ValueError(
            f"the scans span {cols * resolution:g} x {rows * resolution:g} m: {rows} x {cols} "
            f"cells of {resolution:g} m, more than {BAG['max_cells']:,}; pass a coarser "
            "resolution (--resolution) or a shorter range (--max-range)"
        )
    return OccupancyGrid.from_occupancy(
        np.full((rows, cols), np.nan), resolution, unknown=unknown, origin=lo * resolution
    )


def replay(
    path,
    output,
    *,
    scan: str = BAG["scan_topic"],
    odom: str | None = None,
    every: int = BAG["every"],
    resolution: float = BAG["resolution"],
    mapper: str = BAG["mapper"],
    beams=None,
    max_range=None,
    fov=None,
    orientations=None,
    unknown=DEFAULT_MEAN_FREE_PATH,
    fixed_frame: str | None = None,
    all_yaws: bool = False,
    force: bool = False,
    progress=None,
) -> BagOutput:
    """Build the map from a bag's LaserScans and write ``/map`` and its MI as it grows.

    After the first scan and every ``every`` scans after it, the map so far
    goes on ``/map`` (occupancy in percent, -1 unknown, in the fixed frame,
    at the scan's stamp) with ``/mi``, ``/mi_raw`` and ``/next_best_view``
    (see the module doc).

    Parameters
    ----------
    path, output : str or Path
        Input bag and output bag folder.
    scan : str
        The ``sensor_msgs/LaserScan`` topic.
    odom : str, optional
        A ``nav_msgs/Odometry`` topic for the poses (default: ``/tf``).
    every : int
        A map after every Nth scan.
    resolution : float
        Cell side of the map, metres. The map just covers every pose and
        beam end.
    mapper : {"log-odds", "exact"}
        ``"log-odds"`` (real sensors): the log-odds update of
        :class:`~rangemi.explore.mapping.InverseSensorModel`, each cell
        starting from the occupancy of the unknown prior (``1 - exp(-h/ℓ)``
        for cells of side h and a mean free path ℓ); ``"exact"``: crossed
        cells free, hit cells occupied (simulations).
    beams, fov, orientations
        The MI's sensor, as in :func:`rangemi.mutual_information`.
    max_range : float, optional
        Readings are trusted up to it (and up to each scan's ``range_max``),
        and it is the MI's sensor range (default: unlimited).
    unknown : float or "half"
        Prior of unknown cells.
    fixed_frame : str, optional
        The map's frame (default: the root of the scans' tf tree).
    all_yaws : bool
        See :func:`write_mi`.
    force : bool
        Replace an existing output bag.
    progress : callable, optional
        ``progress(done, total, label)`` after each scan.

    Returns
    -------
    BagOutput
    """
    every = _every(every)
    model = _mapper(mapper)
    surfaces = Surfaces(beams, max_range=max_range, fov=fov, orientations=orientations)
    output = check_bag_output(output, force)
    progress = as_progress(progress)
    log = read_scans(path, scan, odom=odom, max_range=max_range, fixed_frame=fixed_frame)
    builder = MapBuilder(empty_map([s.scan for s in log.scans], resolution, unknown), model)
    seconds: list = []

    def results():
        for i, stamped in enumerate(log.scans):
            builder.add(stamped.scan)
            if i % every == 0:
                message = GridMessage(builder.grid, stamped.stamp, log.frame, stamped.time)
                yield _timed(message, surfaces, seconds)
            if progress is not None:
                progress(i + 1, len(log.scans), "scans")

    out = _write(output, results(), True, all_yaws, seconds)
    return BagOutput(out.path, out.mcap, out.counts, seconds, log.dropped)
