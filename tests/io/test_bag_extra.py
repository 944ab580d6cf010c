"""Without the optional rosbags: rangemi imports, and the bag functions name the extra.

These tests run whether or not rosbags is installed: they hide it.
"""

from __future__ import annotations

import sys

import pytest

from rangemi.cli import main
from rangemi.io.bags import INSTALL_HINT, BagWriter, require_rosbags

HINT = 'pip install "rangemi[ros]"'


@pytest.fixture
def no_rosbags(monkeypatch):
    """Make ``import rosbags`` fail, as on a machine without the extra."""
    for name in [m for m in sys.modules if m == "rosbags" or m.startswith("rosbags.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "rosbags", None)


def test_the_hint_names_the_extra():
    assert INSTALL_HINT == HINT


def test_bag_functions_raise_import_error_naming_the_extra(no_rosbags, tmp_path):
    from rangemi import ros

    with pytest.raises(ImportError, match=r'pip install "rangemi\[ros\]"'):
        require_rosbags()
    with pytest.raises(ImportError, match=r"rangemi\[ros\]"):
        ros.read_maps(tmp_path / "x.bag")
    with pytest.raises(ImportError, match=r"rangemi\[ros\]"):
        BagWriter(tmp_path / "out")


def test_the_command_line_says_what_to_install(no_rosbags, tmp_path, capsys):
    status = main(["bag", str(tmp_path / "x.bag"), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 1 and len(err) == 1
    assert err[0].startswith("Error: ROS bags need the optional package rosbags") and HINT in err[0]


def test_rangemi_imports_without_rosbags(run_python):
    code = (
        "import sys\n"
        "sys.modules['rosbags'] = None\n"
        "import rangemi, rangemi.ros, rangemi.io.bags\n"
        "from rangemi.cli import main\n"
        "assert main(['bag', '--help']) == 0\n"
        "print('OK')\n"
    )
    result = run_python("-c", code)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("OK")
