"""Issue 16: what a new user's bad input and faults do on the command line.

Every failure is one ``Error: ...`` line and a non-zero status, found before
anything is computed where it can be; nothing non-finite is written; the file
checked for ``--force`` is the file written and the file reported; Ctrl-C is
``interrupted``, status 130.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from rangemi import load_map, mutual_information
from rangemi.defaults import MAX_BEAMS, MAX_MAP_CELLS
from tests.cli.helpers import assert_one_line_error, load_map_raises, run

# ---------------------------------------------------------------- §3 output names


@pytest.mark.parametrize("name", ["out.NPY", "out.Npy"])
def test_upper_case_suffix_writes_checks_and_reports_one_file(capsys, small_map, tmp_path, name):
    out = tmp_path / name
    status, stdout, err = run(capsys, "mi", small_map, "-o", out, "--beams", "8")
    assert status == 0, err
    assert stdout.strip() == f"wrote {out}"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("out")) == [name]
    np.testing.assert_array_equal(np.load(out), mutual_information(load_map(small_map), 8))
    # the file written is the file checked: no silent overwrite without --force
    status, _, err = run(capsys, "mi", small_map, "-o", out, "--beams", "8")
    assert_one_line_error(status, err, 1, "pass --force")
    status, _, _ = run(capsys, "mi", small_map, "-o", out, "--beams", "8", "--force")
    assert status == 0


def test_upper_case_picture_suffix(capsys, small_map, tmp_path):
    out = tmp_path / "mi.PNG"
    status, stdout, _ = run(capsys, "mi", small_map, "-o", out, "--beams", "4")
    assert status == 0 and stdout.strip() == f"wrote {out}"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("mi")] == ["mi.PNG"]


# ---------------------------------------------------------------- §6 sizes


def test_absurd_beams_are_a_usage_error(capsys, small_map, tmp_path):
    status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "x.npy", "--beams", 10**9)
    assert_one_line_error(status, err, 2, f"1<=x<={MAX_BEAMS}")
    assert not (tmp_path / "x.npy").exists()


def test_absurd_orientations_are_refused_before_computing(capsys, tmp_path):
    np.save(tmp_path / "m.npy", np.zeros((100, 100)))  # 10^4 cells x 10^4 yaws: 0.8 GB
    args = ["-o", tmp_path / "x.npy", "--fov", "90", "--orientations", 10**4]
    status, _, err = run(capsys, "mi", tmp_path / "m.npy", *args)
    assert_one_line_error(status, err, 1, f"limit of {MAX_MAP_CELLS}")
    assert "10000 x 100 x 100" in err and "mutual information" not in err


def test_bench_sides_beyond_the_map_limit(capsys, tmp_path):
    status, _, err = run(capsys, "bench", "speed", "--sides", "1000000", "-o", tmp_path / "b")
    assert_one_line_error(status, err, 2, "at most 8192 cells")


def test_image_header_claiming_a_huge_map(capsys, tmp_path):
    (tmp_path / "huge.pgm").write_bytes(b"P5\n100000 100000\n255\n" + bytes(64))
    status, _, err = run(capsys, "info", tmp_path / "huge.pgm")
    assert_one_line_error(status, err, 1, "10000000000 pixels")
    assert f"limit of {MAX_MAP_CELLS}" in err and "internal error" not in err


def test_npy_header_claiming_a_huge_map(capsys, tmp_path):
    header = np.lib.format.header_data_from_array_1_0(np.zeros((2, 2)))
    header["shape"] = (100000, 100000)
    with (tmp_path / "huge.npy").open("wb") as f:
        np.lib.format.write_array_header_1_0(f, header)
        f.write(bytes(64))
    status, _, err = run(capsys, "info", tmp_path / "huge.npy")
    assert_one_line_error(status, err, 1, "100000 x 100000 = 10000000000 cells")


def test_running_out_of_memory_is_not_an_internal_error(capsys, small_map, monkeypatch):
    load_map_raises(monkeypatch, MemoryError("Unable to allocate 74.5 GiB"))
    monkeypatch.delenv("RANGEMI_DEBUG", raising=False)
    status, _, err = run(capsys, "info", small_map)
    assert_one_line_error(status, err, 1, "not enough memory (Unable to allocate 74.5 GiB)")
    assert "internal error" not in err


# ---------------------------------------------------------------- §7 nothing non-finite


def test_absurd_resolution_is_refused_and_nothing_written(capsys, tmp_path):
    Image.fromarray(np.full((3, 4), 254, np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\nresolution: 1.0e+300\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    out = tmp_path / "mi.npy"
    status, _, err = run(capsys, "mi", tmp_path / "m.yaml", "-o", out, "--beams", "8")
    assert_one_line_error(status, err, 1, "resolution must be from 1e-09 to 1e+09 metres")
    assert not out.exists()


def test_a_non_finite_result_is_not_written(capsys, small_map, tmp_path, monkeypatch):
    import rangemi.mi.information

    def broken(grid, *args, **kwargs):
        values = np.zeros(grid.shape)
        values[0, 0] = np.nan
        values[1, 1] = np.inf
        return values

    monkeypatch.setattr(rangemi.mi.information, "mutual_information", broken)
    for name in ("mi.npy", "mi.png"):
        out = tmp_path / name
        status, _, err = run(capsys, "mi", small_map, "-o", out, "--beams", "8")
        assert_one_line_error(status, err, 1, "2 non-finite value(s)")
        assert f"{out} was not written" in err
        assert not out.exists()


# ---------------------------------------------------------------- §10 interrupts


def test_ctrl_c_is_interrupted_with_status_130(capsys, small_map, monkeypatch):
    load_map_raises(monkeypatch, KeyboardInterrupt())
    status, _, err = run(capsys, "info", small_map)
    assert_one_line_error(status, err, 130, "Error: interrupted")
    assert "aborted" not in err


# ---------------------------------------------------------------- §11 wording


@pytest.mark.parametrize(("fov", "beams"), [("1", "8"), ("10", "8"), ("0.5", "200")])
def test_fov_narrower_than_a_beam_is_said_in_degrees(capsys, small_map, tmp_path, fov, beams):
    status, _, err = run(
        capsys, "mi", small_map, "-o", tmp_path / "v.npy", "--beams", beams, "--fov", fov
    )
    assert_one_line_error(status, err, 1, f"--fov {fov}° is narrower than one beam")
    assert "rad" not in err and f"{360 / int(beams):g}° apart" in err


def test_given_scan_inside_an_occupied_cell_is_refused(capsys, small_map, tmp_path):
    # small_map: origin (-1, 2), 0.5 m cells; the top-left pixel (row 2, column 0) is a wall
    status, _, err = run(
        capsys, "mi", small_map, "-o", tmp_path / "b.npy", "--beams", "8", "--given", "-0.75,3.25"
    )
    assert_one_line_error(status, err, 1, "lies in the occupied cell [2, 0]")
    assert not (tmp_path / "b.npy").exists()


def test_unwritable_output_is_found_before_computing(capsys, small_map, tmp_path, monkeypatch):
    import rangemi.explore.run
    import rangemi.mi.information

    def never(*args, **kwargs):
        raise AssertionError("computed before the output was checked")

    monkeypatch.setattr(rangemi.mi.information, "mutual_information", never)
    monkeypatch.setattr(rangemi.explore.run, "explore", never)
    (tmp_path / "a_file").write_text("not a folder")
    status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "a_file" / "mi.npy")
    assert_one_line_error(status, err, 1, "does not exist")
    for command in (["explore", "rooms:20x20:0.25"], ["compare", "rooms:20x20:0.25"]):
        status, _, err = run(capsys, *command, "-o", tmp_path / "a_file" / "run", "--no-progress")
        assert_one_line_error(status, err, 1, "is a file, not a folder")
    assert not (tmp_path / "a_file").is_dir()
