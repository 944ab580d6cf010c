"""``rangemi bench speed|accuracy`` on tiny settings."""

from __future__ import annotations

from click.testing import CliRunner

from rangemi.cli import main
from rangemi.cli.bench import command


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
