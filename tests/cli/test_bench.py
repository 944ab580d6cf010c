"""``rangemi bench speed|accuracy`` on tiny settings."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from rangemi.cli import main
from rangemi.cli.bench import command
from tests.cli.test_commands import assert_one_line_error, run


def test_bench_speed_writes_results_and_refuses_to_overwrite(tmp_path, capsys):
    runner = CliRunner()
    args = [
        "speed",
        "--clock",
        "cpu",
        "-o",
        str(tmp_path),
        "--beams",
        "8",
        "--sides",
        "8,16",
        "--baseline-sides",
        "8",
        "--ranges",
        "3",
    ]
    result = runner.invoke(command, args)
    assert result.exit_code == 0, result.output
    for name in ("speed.csv", "speed.json", "speed.png", "speed_ranges.csv", "speed_ranges.json"):
        assert (tmp_path / name).stat().st_size > 0
    assert "(extrapolated)" in result.output
    assert main(["bench", *args]) != 0  # through the command line's error handling
    assert "--force" in capsys.readouterr().err
    assert runner.invoke(command, [*args, "--force"]).exit_code == 0


def test_bench_speed_rejects_bad_sides(tmp_path):
    result = CliRunner().invoke(command, ["speed", "-o", str(tmp_path), "--sides", "8,x"])
    assert result.exit_code == 2 and "comma-separated integers" in result.output


def test_bench_accuracy_tiny(tmp_path):
    result = CliRunner().invoke(
        command,
        ["accuracy", "-o", str(tmp_path), "--samples", "2", "--beams", "12", "--side", "10"],
    )
    assert result.exit_code == 0, result.output
    assert "Monte Carlo vs algorithm1" in result.output
    assert (tmp_path / "volume_element.png").stat().st_size > 0
    assert (tmp_path / "accuracy_quadrature.csv").read_text().count("\n") == 7


def test_bench_killian_on_the_slice(capsys, tmp_path):
    from tests.io.test_g2o import SLICE

    args = ("bench", "killian", SLICE, "-o", tmp_path, "--scans", 50, "--every", 20)
    small = ("--resolution", 0.25, "--beams", 36, "--orientations", 4, "--window", 30)
    status, out, err = run(capsys, *args, *small, "--draw", "21")
    assert status == 0, err
    assert "MI surfaces of 14400 cells" in out and "median percentile" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "killian.json",
        "killian_map.png",
        "killian_step21.png",
    ]
    status, _, err = run(capsys, *args, *small, "--draw", "21")
    assert_one_line_error(status, err, contains="--force")
    status, _, err = run(capsys, *args, *small, "--draw", "20", "--force")
    assert_one_line_error(status, err, 2, "follow scans 1, 21, 41")
    status, _, err = run(capsys, *args, *small, "--draw", "61", "--force")
    assert_one_line_error(status, err, 2, "no MI surface after scan(s) [61]")


@pytest.mark.parametrize("flag", ["--max-range", "--mi-range", "--window", "--resolution"])
@pytest.mark.parametrize("value", ["inf", "nan", "0", "-1", "far"])
def test_bench_killian_refuses_lengths_that_are_not_finite_metres(capsys, tmp_path, flag, value):
    # refused by the option itself, before the (missing) log is looked for
    status, _, err = run(capsys, "bench", "killian", tmp_path / "none.g2o", flag, value)
    assert_one_line_error(status, err, 2, flag)
