"""Helpers of the command-line tests: run the CLI in-process, check one-line errors."""

from __future__ import annotations

from rangemi.cli import main


def run(capsys, *args):
    """Run the CLI in-process; return (status, stdout, stderr)."""
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def assert_one_line_error(status, err, expected_status=1, contains=""):
    assert status == expected_status
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("Error: ")
    assert contains in lines[0]
    assert "Traceback" not in err


def load_map_raises(monkeypatch, exc: BaseException) -> None:
    """Make every map load of the CLI raise ``exc`` (a fault injected under a command)."""
    import rangemi.io

    def broken(*args, **kwargs):
        raise exc

    monkeypatch.setattr(rangemi.io, "load_map", broken)
