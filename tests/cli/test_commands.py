"""The command line: output of info, wiring of mi and demo, one-line errors, lazy imports."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from rangemi import OccupancyGrid, load_map, mutual_information, save_map
from rangemi.cli import COMMANDS, main
from tests.cli.helpers import assert_one_line_error, load_map_raises, run

# ---------------------------------------------------------------- info


def test_info_reports_the_map(capsys, small_map):
    status, out, err = run(capsys, "info", small_map, "--unknown", "2")
    assert status == 0 and err == ""
    fields = {line.split()[0]: line for line in out.splitlines()}
    assert "3 x 4 cells (rows x columns)" in fields["shape"]
    assert "0.5 m" in fields["resolution"]
    assert "(-1, 2) m" in fields["origin"]
    assert "83.33%" in fields["known"] and "(10 cells)" in fields["known"]
    assert "16.67%" in fields["unknown"] and "mean free path 2 m" in fields["unknown"]
    assert "(2 cells)" in fields["occupied"] and "(8 cells)" in fields["free"]
    grid = load_map(small_map, unknown=2.0)
    assert f"{grid.entropy():.6g} nats" in fields["entropy"]


def test_info_half_prior_changes_the_entropy(capsys, small_map):
    _, out, _ = run(capsys, "info", small_map, "--unknown", "half")
    entropy = next(line for line in out.splitlines() if line.startswith("entropy"))
    assert f"{2 * np.log(2):.6g} nats" in entropy


def test_info_building_31_metre(capsys, shared_maps):
    status, out, _ = run(
        capsys, "info", shared_maps / "building_31_incomplete.yaml", "--values", "metre"
    )
    assert status == 0
    assert "648 x 693 cells (rows x columns)" in out
    assert "resolution  0.05 m" in out


def test_info_on_npy_and_3d(capsys, tmp_path):
    np.save(tmp_path / "cube.npy", np.zeros((2, 3, 4)))
    status, out, _ = run(capsys, "info", tmp_path / "cube.npy")
    assert status == 0 and "2 x 3 x 4 cells (layers x rows x columns)" in out


# ---------------------------------------------------------------- errors


def test_missing_map(capsys, tmp_path):
    status, _, err = run(capsys, "info", tmp_path / "none.yaml")
    assert_one_line_error(status, err, 1, "map file not found")


def test_missing_image(capsys, tmp_path):
    (tmp_path / "m.yaml").write_text(
        "image: gone.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    status, _, err = run(capsys, "info", tmp_path / "m.yaml")
    assert_one_line_error(status, err, 1, "relative to the YAML")


def test_bad_yaml_is_one_line(capsys, tmp_path):
    (tmp_path / "m.yaml").write_text("image: [\n  unclosed\n")
    status, _, err = run(capsys, "info", tmp_path / "m.yaml")
    assert_one_line_error(status, err, 1, "not valid YAML")


def test_missing_field_is_named(capsys, tmp_path):
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1\n")
    status, _, err = run(capsys, "info", tmp_path / "m.yaml")
    assert_one_line_error(status, err, 1, "'origin'")


@pytest.mark.parametrize(
    ("args", "contains"),
    [
        (["info"], "Missing argument 'MAP'"),
        (["info", "x.yaml", "--values", "feet"], "'feet' is not one of"),
        (["info", "x.yaml", "--unknown", "-1"], "must be > 0"),
        (["info", "x.yaml", "--unknown", "lots"], "neither a mean free path"),
        (["info", "x.yaml", "--bogus"], "No such option"),
        (["explode"], "No such command 'explode'"),
        (["mi", "x.yaml"], "Missing option '-o'"),
        (["mi", "x.yaml", "-o", "out.txt"], "no supported suffix"),
        (["mi", "x.yaml", "-o", "out.npy", "--beams", "0"], "--beams"),
    ],
)
def test_usage_errors_exit_2(capsys, args, contains):
    status, _, err = run(capsys, *args)
    assert_one_line_error(status, err, 2, contains)


def test_mi_refuses_to_overwrite(capsys, small_map, tmp_path):
    out = tmp_path / "mi.npy"
    out.write_bytes(b"keep me")
    status, _, err = run(capsys, "mi", small_map, "-o", out, "--beams", "4")
    assert_one_line_error(status, err, 1, "pass --force")
    assert out.read_bytes() == b"keep me"


def test_mi_output_folder_must_exist(capsys, small_map, tmp_path):
    status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "no" / "mi.npy")
    assert_one_line_error(status, err, 1, "does not exist")


def test_internal_errors_are_one_line_too(capsys, small_map, monkeypatch):
    load_map_raises(monkeypatch, TypeError("something broke\nacross lines"))
    monkeypatch.delenv("RANGEMI_DEBUG", raising=False)
    status, _, err = run(capsys, "info", small_map)
    assert_one_line_error(status, err, 1, "internal error (TypeError: something broke across")
    monkeypatch.setenv("RANGEMI_DEBUG", "1")
    with pytest.raises(TypeError):
        main(["info", str(small_map)])


def test_console_script_exit_code_and_stderr(tmp_path, run_python):
    result = run_python("-m", "rangemi", "info", str(tmp_path / "none.yaml"))
    assert result.returncode == 1
    assert result.stdout == ""
    assert result.stderr.strip().splitlines() == [
        f"Error: map file not found: {tmp_path / 'none.yaml'}"
    ]


# ---------------------------------------------------------------- help and lazy imports


def test_help_lists_every_command(capsys):
    status, out, _ = run(capsys, "--help")
    assert status == 0
    for name in COMMANDS:
        assert f"  {name} " in out
    status, bare, _ = run(capsys)
    assert status == 0 and bare == out


def test_help_imports_neither_numpy_nor_numba(run_python):
    code = (
        "import sys\n"
        "from rangemi.cli import main\n"
        "for args in (['--help'], ['info', '--help'], ['mi', '--help'], ['demo', '--help']):\n"
        "    assert main(args) == 0\n"
        "heavy = sorted(m for m in ('numpy', 'numba', 'matplotlib', 'PIL', 'yaml', 'scipy')\n"
        "               if m in sys.modules)\n"
        "print('HEAVY', heavy)\n"
    )
    result = run_python("-c", code)
    assert result.returncode == 0, result.stderr
    assert "HEAVY []" in result.stdout


# ---------------------------------------------------------------- mi and demo


def test_mi_writes_the_api_result(capsys, small_map, tmp_path):
    out = tmp_path / "mi.npy"
    status, stdout, _ = run(capsys, "mi", small_map, "-o", out, "--beams", "8", "--unknown", "2")
    assert status == 0 and str(out) in stdout
    expected = mutual_information(load_map(small_map, unknown=2.0), beams=8)
    np.testing.assert_array_equal(np.load(out), expected)
    # --force replaces, --noise-rate reaches the API
    status, _, _ = run(
        capsys, "mi", small_map, "-o", out, "--beams", "8", "--noise-rate", "50", "--force"
    )
    assert status == 0
    expected = mutual_information(load_map(small_map), beams=8, noise_rate=50.0)
    np.testing.assert_array_equal(np.load(out), expected)


def test_mi_metre_values(capsys, tmp_path):
    grid = OccupancyGrid.from_occupancy(np.array([[0.0, 0.4], [1.0, 0.0]]), 0.25)
    save_map(grid, tmp_path / "m.yaml")
    out = tmp_path / "mi.npy"
    status, _, _ = run(
        capsys, "mi", tmp_path / "m.yaml", "--values", "metre", "-o", out, "--beams", "4"
    )
    assert status == 0
    expected = mutual_information(load_map(tmp_path / "m.yaml", values="metre"), beams=4)
    np.testing.assert_array_equal(np.load(out), expected)


def test_mi_picture(capsys, small_map, tmp_path):
    out = tmp_path / "mi.png"
    status, _, err = run(capsys, "mi", small_map, "-o", out, "--beams", "4")
    assert status == 0 and "done in" in err
    with Image.open(out) as image:
        assert image.format == "PNG" and image.size[0] > 100


def test_mi_one_dimensional_map_uses_two_beams(capsys, tmp_path):
    np.save(tmp_path / "line.npy", np.array([0.0, 0.2, 0.0, 1.0]))
    out = tmp_path / "mi.npy"
    status, _, err = run(capsys, "mi", tmp_path / "line.npy", "-o", out)
    assert status == 0, err
    assert np.load(out).shape == (4,)


def test_demo_command(capsys, tmp_path):
    folder = tmp_path / "demo"
    status, out, _ = run(capsys, "demo", "-o", folder, "--beams", "8")
    assert status == 0
    assert f"picture: {folder / 'rangemi_demo.png'}" in out
    status, _, err = run(capsys, "demo", "-o", folder, "--beams", "8")
    assert_one_line_error(status, err, 1, "--force")
    status, _, _ = run(capsys, "demo", "-o", folder, "--beams", "8", "--force")
    assert status == 0


def test_mi_picture_of_a_1d_map_is_refused_before_computing(capsys, tmp_path):
    np.save(tmp_path / "line.npy", np.zeros(6))
    status, _, err = run(capsys, "mi", tmp_path / "line.npy", "-o", tmp_path / "mi.png")
    assert_one_line_error(status, err, 1, "needs a 2-D or 3-D map")
    assert "mutual information" not in err


def test_mi_field_of_view_and_orientations(capsys, small_map, tmp_path):
    out = tmp_path / "views.npy"
    status, _, _ = run(
        capsys, "mi", small_map, "-o", out, "--beams", "8", "--fov", "90", "--orientations", "4"
    )
    assert status == 0
    expected = mutual_information(load_map(small_map), beams=8, fov=np.pi / 2, orientations=4)
    np.testing.assert_array_equal(np.load(out), expected)
    status, _, _ = run(
        capsys,
        "mi",
        small_map,
        "-o",
        tmp_path / "best.png",
        "--beams",
        "8",
        "--fov",
        "90",
        "--orientations",
        "4",
    )
    assert status == 0 and (tmp_path / "best.png").exists()


def test_mi_given_scans_write_both_bounds(capsys, small_map, tmp_path):
    from rangemi import conditional_mutual_information

    out = tmp_path / "bounds.npy"
    status, _, _ = run(capsys, "mi", small_map, "-o", out, "--beams", "8", "--given", "0.0,3.0")
    assert status == 0
    lower, upper, _ = conditional_mutual_information(load_map(small_map), [(0.0, 3.0)], 8)
    np.testing.assert_array_equal(np.load(out), np.stack([lower, upper]))
    status, _, _ = run(
        capsys,
        "mi",
        small_map,
        "-o",
        tmp_path / "b.png",
        "--beams",
        "8",
        "--given",
        "0.0,3.0",
        "--given",
        "0.4,2.4",
    )
    assert status == 0
    with Image.open(tmp_path / "b.png") as image:
        assert image.size[0] > image.size[1]  # side by side


def test_mi_one_bound(capsys, small_map, tmp_path):
    from rangemi import conditional_mutual_information

    out = tmp_path / "upper.npy"
    status, _, _ = run(
        capsys, "mi", small_map, "-o", out, "--beams", "8", "--given", "0.0,3.0", "--bound", "upper"
    )
    assert status == 0
    both = conditional_mutual_information(load_map(small_map), [(0.0, 3.0)], 8)
    np.testing.assert_allclose(np.load(out), both.upper, rtol=1e-12, atol=0)


def test_mi_bound_needs_given(capsys, small_map, tmp_path):
    status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "x.npy", "--bound", "lower")
    assert_one_line_error(status, err, contains="--given")


@pytest.mark.parametrize(
    ("given", "contains"), [("1.0", "X,Y"), ("a,b", "X,Y"), ("50,50", "outside")]
)
def test_mi_bad_given_is_one_line(capsys, small_map, tmp_path, given, contains):
    status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "x.npy", "--given", given)
    assert_one_line_error(status, err, contains=contains)


def test_mi_noise_option_reaches_algorithm_2(capsys, small_map, tmp_path):
    from rangemi import GaussianNoise

    out = tmp_path / "noisy.npy"
    status, _, _ = run(
        capsys, "mi", small_map, "-o", out, "--beams", "8", "--noise", "gaussian:0.2"
    )
    assert status == 0
    expected = mutual_information(load_map(small_map), beams=8, noise=GaussianNoise(0.2))
    np.testing.assert_allclose(np.load(out), expected, rtol=1e-12)
    status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "x.npy", "--noise", "cauchy:1")
    assert_one_line_error(status, err)


def test_mi_max_range(capsys, tmp_path, small_map):
    out = tmp_path / "ranged.npy"
    status, _, _ = run(capsys, "mi", small_map, "-o", out, "--beams", "8", "--max-range", "0.5")
    assert status == 0
    expected = mutual_information(load_map(small_map), beams=8, max_range=0.5)
    np.testing.assert_array_equal(np.load(out), expected)
    for bad in ("0", "-1", "nan", "inf"):
        status, _, err = run(capsys, "mi", small_map, "-o", tmp_path / "x.npy", "--max-range", bad)
        assert_one_line_error(status, err, 1, "--max-range")
        assert "omit --max-range" in err and "None" not in err  # the CLI's words, not Python's
        assert not (tmp_path / "x.npy").exists()
