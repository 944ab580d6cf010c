"""Fuzzing the command line's options: every run succeeds or ends with one
``Error: ...`` line and a non-zero status — never a traceback, "internal error"
or a non-finite result (issue 16).

``--noise`` is not fuzzed here: tiny noise widths are the engine's to refuse
(issue 16 §1, another change).
"""

from __future__ import annotations

import contextlib
import io

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from rangemi.cli import main
from rangemi.defaults import MAX_BEAMS

FUZZ = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

#: Option values a user might type: numbers in every spelling and size, words, junk.
NUMBERS = st.one_of(
    st.integers(-3, 120).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(
        ["0", "-1", "1e-320", "1e-9", "1e308", "inf", "-inf", "nan", "1e9", str(MAX_BEAMS + 1)]
    ),
)
WORDS = st.one_of(
    st.sampled_from(["", "abc", "half", "1,2", "0.5,0.5", "1;2", "--"]), st.text(max_size=6)
)
VALUES = st.one_of(NUMBERS, WORDS)
POSITIONS = st.tuples(st.floats(-3, 3), st.floats(0, 6)).map(lambda p: f"{p[0]!r},{p[1]!r}")


def _cli(*args):
    """``(status, stdout, stderr)`` of an in-process run."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


def _succeeds_or_says_why(status, err):
    """A success, or a clean refusal: the last line of stderr is the only error."""
    event("ran" if status == 0 else f"refused, status {status}")
    if status == 0:
        return True
    lines = err.strip().splitlines()
    assert status in (1, 2), (status, err)
    assert lines and lines[-1].startswith("Error: "), err
    assert sum(line.startswith("Error: ") for line in lines) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return False


def _plausible_or_not(plausible):
    """Mostly a plausible value, sometimes an edge case or junk."""
    return st.one_of(plausible, plausible, plausible, NUMBERS, WORDS)


def _floats(lo, hi):
    return st.floats(lo, hi).map(repr)


def _options(choices):
    """Up to four ``--option value`` pairs, each value from the option's strategy."""
    pair = st.sampled_from(sorted(choices)).flatmap(
        lambda name: _plausible_or_not(choices[name]).map(lambda value: [name, value])
    )
    return st.lists(pair, max_size=4).map(lambda pairs: [item for p in pairs for item in p])


MI_OPTIONS = {
    "--beams": st.integers(1, 64).map(str),
    "--unknown": st.one_of(_floats(1e-3, 1e3), st.just("half")),
    "--noise-rate": _floats(1e-3, 1e6),
    "--fov": _floats(1.0, 360.0),
    "--orientations": st.integers(1, 16).map(str),
    "--values": st.sampled_from(["cell", "metre"]),
}


@FUZZ
@given(
    options=_options(MI_OPTIONS),
    given_scans=st.lists(st.one_of(POSITIONS, VALUES), max_size=2),
    bound=st.sampled_from([[], ["--bound", "upper"], ["--bound", "lower"], ["--bound", "x"]]),
    suffix=st.sampled_from([".npy", ".NPY", ".png", ".txt"]),
)
def test_mi_options(small_map, tmp_path, options, given_scans, bound, suffix):
    out = tmp_path / f"mi{suffix}"
    args = ["mi", small_map, "-o", out, "--force", *options, *bound]
    for position in given_scans:
        args += ["--given", position]
    status, _, err = _cli(*args)
    if _succeeds_or_says_why(status, err) and suffix.lower() == ".npy":
        assert np.isfinite(np.load(out)).all()


@FUZZ
@given(options=_options({k: MI_OPTIONS[k] for k in ("--unknown", "--values")}))
def test_info_options(small_map, options):
    status, out, err = _cli("info", small_map, *options)
    if _succeeds_or_says_why(status, err):
        assert "entropy" in out


#: Small sensors and short trips: each successful run is a fraction of a second.
EXPLORE_OPTIONS = {
    "--planner": st.sampled_from(["rate", "frontier", "gbl", "nbv", "random", "conditional"]),
    "--eta": _floats(0.0, 5.0),
    "--horizon": st.one_of(_floats(0.1, 10.0), st.just("inf"), st.just("0")),
    "--beams": st.integers(1, 40).map(str),
    "--fov": _floats(10.0, 360.0),
    "--max-range": _floats(0.5, 20.0),
    "--radius": _floats(0.0, 0.3),
    "--spacing": _floats(1e-12, 1.0),
    "--coverage": _floats(0.05, 1.0),
    "--orientations": st.one_of(st.integers(1, 8), st.integers(9, 10**6)).map(str),
    "--unknown": _floats(0.1, 10.0),
    "--coarsen": st.one_of(st.integers(1, 2), st.integers(3, 10**7)).map(str),
    "--seed": st.integers(0, 5).map(str),
    "--start": st.tuples(st.floats(0.3, 4.7), st.floats(0.3, 4.7)).map(lambda p: f"{p[0]},{p[1]}"),
}


@settings(FUZZ, max_examples=20)
@given(options=_options(EXPLORE_OPTIONS))
def test_explore_options(tmp_path_factory, options):
    out = tmp_path_factory.mktemp("run") / "run"
    args = ["explore", "rooms:20x20:0.25", "-o", out, *options, "--budget", "1", "--no-progress"]
    status, _, err = _cli(*args)
    if not _succeeds_or_says_why(status, err):
        assert not out.exists()  # refused before the folder was made
