"""``rangemi bag INPUT -o OUT``: MI from a ROS recording, written as a rosbag2 in MCAP storage.

Two modes:

* ``--topic /map`` (the default): the MI of every (Nth) ``nav_msgs/OccupancyGrid``;
* ``--scan /scan [--odom /odom]``: build the map from the LaserScans with
  rangemi's mapper (poses from /tf or the odometry), writing ``/map`` and its
  MI after every Nth scan.

Both write ``/mi``, ``/mi_raw``, ``/next_best_view`` and, with ``--fov``,
``/mi_yaw`` (see :mod:`rangemi.ros`).
Needs ``pip install "rangemi[ros]"``.
"""

from __future__ import annotations

from pathlib import Path

import click

from ..defaults import BAG, DEFAULT_BEAMS
from .options import force_option, fov_option, max_range_option, unknown_option

__all__ = ["command"]

_POSITIVE = click.FloatRange(0, min_open=True)


def _replay_only(**given) -> None:
    """The options of the replay mode, refused without ``--scan``."""
    for flag, value in given.items():
        if value is not None:
            raise click.UsageError(f"--{flag} goes with --scan (replaying LaserScans into a map)")


@click.command("bag")
@click.argument("input_path", metavar="INPUT", type=click.Path(path_type=Path))
@click.option(
    "-o",
    "--output",
    required=True,
    type=click.Path(path_type=Path),
    help="The rosbag2 folder to write (OUT/metadata.yaml + OUT/OUT.mcap, MCAP storage).",
)
@click.option(
    "--topic",
    default=None,
    help=f"The nav_msgs/OccupancyGrid topic [default: {BAG['map_topic']}].",
)
@click.option(
    "--scan",
    default=None,
    help="Build the map from this sensor_msgs/LaserScan topic instead (replay).",
)
@click.option(
    "--odom",
    default=None,
    help="With --scan: a nav_msgs/Odometry topic for the poses [default: /tf].",
)
@click.option(
    "--every",
    type=click.IntRange(min=1),
    default=BAG["every"],
    show_default=True,
    help="Every Nth map message; with --scan, a map after every Nth scan.",
)
@click.option(
    "--beams",
    type=click.IntRange(min=1),
    default=DEFAULT_BEAMS,
    show_default=True,
    help="Beams of the MI's scan over the full circle.",
)
@max_range_option(
    "The sensor's range for the MI; with --scan also how far readings are trusted "
    "(and at most each scan's range_max) [default: unlimited]."
)
@fov_option
@click.option(
    "--orientations",
    type=click.IntRange(min=1),
    default=None,
    help=f"With --fov: yaws evaluated per cell [default: {BAG['orientations']}].",
)
@click.option(
    "--all-yaws",
    is_flag=True,
    help="With --fov: /mi_raw holds the MI of every yaw ([yaw, y, x], K times the size) "
    "instead of the best yaw's MI and /mi_yaw.",
)
@unknown_option
@click.option(
    "--resolution",
    type=_POSITIVE,
    default=None,
    help=f"With --scan: cell side of the map in metres [default: {BAG['resolution']:g}].",
)
@click.option(
    "--mapper",
    type=click.Choice(["log-odds", "exact"]),
    default=None,
    help="With --scan: 'log-odds' (real sensors; from the unknown prior's occupancy) or "
    f"'exact' (simulated ranges) [default: {BAG['mapper']}].",
)
@click.option(
    "--frame",
    default=None,
    help="With --scan: the map's frame [default: the root of the scans' tf tree].",
)
@force_option
@click.option("--progress/--no-progress", default=True, show_default=True)
def command(
    input_path,
    output,
    topic,
    scan,
    odom,
    every,
    beams,
    max_range,
    fov,
    orientations,
    all_yaws,
    unknown,
    resolution,
    mapper,
    frame,
    force,
    progress,
):
    """MI of the maps in a ROS bag (ROS 1 .bag, rosbag2 sqlite3 or MCAP), or of the map
    built from its LaserScans (--scan); writes a rosbag2 in MCAP storage (docs/ros.md)."""
    import math

    from .._validation import check_max_range
    from ..defaults import DEFAULT_MEAN_FREE_PATH
    from .progress import progress_bar

    check_max_range(max_range, "--max-range", "omit --max-range")
    if orientations is not None and fov is None:
        raise click.UsageError(
            "--orientations needs --fov: a full-circle sensor sees alike at every yaw"
        )
    if all_yaws and fov is None:
        raise click.UsageError("--all-yaws goes with --fov (a sensor with yaws)")
    if scan is not None and topic is not None:
        raise click.UsageError("give --topic (maps) or --scan (LaserScans to map), not both")
    options = {
        "every": every,
        "beams": beams,
        "max_range": max_range,
        "fov": None if fov is None else math.radians(fov),
        "orientations": orientations,
        "unknown": DEFAULT_MEAN_FREE_PATH if unknown is None else unknown,
        "all_yaws": all_yaws,
        "force": force,
    }
    from .. import ros

    if scan is None:
        _replay_only(odom=odom, resolution=resolution, mapper=mapper, frame=frame)
        topic = BAG["map_topic"] if topic is None else topic
        label, run = f"MI of the maps on {topic}", ros.bag_mi
        options["topic"] = topic
    else:
        label, run = f"mapping {scan} and its MI", ros.replay
        options.update(scan=scan, odom=odom, fixed_frame=frame)
        options["resolution"] = BAG["resolution"] if resolution is None else resolution
        options["mapper"] = BAG["mapper"] if mapper is None else mapper
    unit = "map" if scan is None else "scan"
    with progress_bar(label, unit=unit, enabled=None if progress else False) as bar:
        out = run(input_path, output, progress=bar, **options)
    maps = out.counts.get(BAG["mi_topic"], 0)
    topics = ", ".join(f"{t} ({n})" for t, n in out.counts.items())
    if out.dropped:
        click.echo(f"left out {out.dropped} scan(s) outside the transforms' time span", err=True)
    timing = ""
    if out.seconds:
        timing = f", {sorted(out.seconds)[len(out.seconds) // 2]:.3g} s each (median)"
    click.echo(f"wrote {out.path} ({maps} MI surfaces{timing}; {topics}; MCAP file {out.mcap})")
