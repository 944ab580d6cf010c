"""Laser logs in g2o files: the slice of the Killian Court log, formats, errors."""

from __future__ import annotations

import gzip
import zipfile
from pathlib import Path

import numpy as np
import pytest

from rangemi.io.g2o import read_laser_log

SLICE = Path(__file__).parents[1] / "data" / "killian" / "killian_scans_0-299.g2o.gz"


def test_the_killian_slice_reads_as_its_readme_says():
    log = read_laser_log(SLICE)
    assert len(log) == 300 and log.ranges.shape == (300, 180)
    assert log.ids.tolist() == list(range(300))
    assert log.max_range == 50.0
    assert log.angles[0] == pytest.approx(-np.pi / 2, abs=1e-6)
    assert np.diff(log.angles) == pytest.approx(np.radians(1.0), abs=1e-6)
    # the first vertex and its scan, as in the file
    assert log.poses[0] == pytest.approx([1.96, 37.867, -2.01239])
    assert log.ranges[0, :3] == pytest.approx([1.27, 1.32, 1.32])
    assert log.stamps[0] == pytest.approx(1031745824.658)
    assert (np.diff(log.stamps) > 0).all()
    part = log.slice(10, 20)
    assert len(part) == 10 and part.ids[0] == 10 and part.max_range == 50.0


def test_plain_gzipped_and_zipped_files_agree(tmp_path):
    text = gzip.decompress(SLICE.read_bytes()).decode("ascii")
    lines = text.splitlines(keepends=True)[:20]  # 10 scans
    plain = tmp_path / "part.g2o"
    plain.write_text("".join(lines))
    archive = tmp_path / "part.g2o.zip"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("part.g2o", "".join(lines))
        z.writestr("__MACOSX/._part.g2o", "resource fork")
    a, b = read_laser_log(plain), read_laser_log(archive)
    assert len(a) == 10 and np.array_equal(a.ranges, b.ranges)
    assert np.array_equal(a.poses, read_laser_log(SLICE).poses[:10])


def test_a_scan_without_a_vertex_takes_its_laser_pose(tmp_path):
    text = gzip.decompress(SLICE.read_bytes()).decode("ascii").splitlines()
    path = tmp_path / "scans.g2o"
    path.write_text(text[1] + "\n")  # the first ROBOTLASER1 line alone
    log = read_laser_log(path)
    assert log.ids.tolist() == [-1]
    assert log.poses[0] == pytest.approx([1.96, 37.867, -2.012385])


def test_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="laser log not found"):
        read_laser_log(tmp_path / "none.g2o")
    empty = tmp_path / "edges.g2o"
    empty.write_text("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n")
    with pytest.raises(ValueError, match="no ROBOTLASER1 scans"):
        read_laser_log(empty)
    bad = tmp_path / "bad.g2o"
    bad.write_text("ROBOTLASER1 0 -1.57 3.14 0.0174 50 0.1 0 3 1.0 2.0\n")
    with pytest.raises(ValueError, match=r"bad\.g2o:1: a malformed ROBOTLASER1"):
        read_laser_log(bad)
    two = tmp_path / "two.zip"
    with zipfile.ZipFile(two, "w") as z:
        z.writestr("a.g2o", "")
        z.writestr("b.g2o", "")
    with pytest.raises(ValueError, match=r"should hold one \.g2o"):
        read_laser_log(two)
