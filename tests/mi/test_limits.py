"""Work that cannot finish is refused before it starts; long work stops on Ctrl-C (issue 16)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import rangemi
from rangemi.baselines import fsmi
from rangemi.mi.engine import BATCHES, batch_stops
from rangemi.mi.noise import parse_noise
from tests.subprocesses import sigint_default


def _grid():
    rng = np.random.default_rng(0)
    return rangemi.OccupancyGrid.from_occupancy(rng.uniform(0, 1, (30, 40)), 0.1)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        # 1e-9 m noise on 0.1 m cells: 4e8 integration steps per cell (hung before)
        (
            lambda g: rangemi.mutual_information(g, 8, noise=parse_noise("gaussian:1e-9")),
            "narrower",
        ),
        (lambda g: rangemi.mutual_information(g, 8, noise=parse_noise("gaussian:1e-5")), "step >="),
        # a 1e-9 m step: 3e8 table steps, gigabytes (killed the process before)
        (
            lambda g: rangemi.mutual_information(
                g, 8, noise=rangemi.GaussianNoise(0.05), step=1e-9
            ),
            "step",
        ),
        (
            lambda g: rangemi.beam_mutual_information(
                [0.5] * 3, [0.1] * 3, noise=rangemi.GaussianNoise(0.05), step=1e-9
            ),
            "step",
        ),
        (lambda g: rangemi.mutual_information(g, 10**9), "beams"),
        (lambda g: fsmi(g, 10**9), "beams"),
        (lambda g: rangemi.GaussianNoise(0.05, truncate=1e9), "truncate"),
        (lambda g: rangemi.GaussianNoise(1e300), "metres"),
        (lambda g: rangemi.UniformNoise(1e300), "metres"),
    ],
)
def test_impossible_work_is_refused_at_once(call, match):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        call(_grid())
    assert time.perf_counter() - t0 < 5.0


def test_batches_bound_the_work_between_interrupts():
    ends = list(range(2, 201, 2))  # pairs of opposite directions
    stops = batch_stops(ends, 200)
    assert len(stops) >= BATCHES and all(s % 2 == 0 for s in stops)
    small = batch_stops(ends, 200, per_direction=0.1)  # 0.1 s a direction: pairs
    assert len(small) == 100


def test_ctrl_c_stops_a_long_surface_within_a_second():
    code = (
        "import numpy as np, rangemi\n"
        "g = rangemi.OccupancyGrid.from_occupancy(np.random.default_rng(0).uniform(0, 1, "
        "(1200, 1200)), 0.05)\n"
        "rangemi.mutual_information(g, 2)\n"
        "print('start', flush=True)\n"
        "rangemi.mutual_information(g, 4000)\n"
        "print('finished', flush=True)\n"
    )
    p = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=sigint_default,
    )
    try:
        assert p.stdout.readline().strip() == "start"
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        t0 = time.perf_counter()
        _, err = p.communicate(timeout=60)
        elapsed = time.perf_counter() - t0
    finally:  # never leave the process (and its pipes) behind
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert elapsed < 5.0  # about a second; slack for a loaded CI machine
    assert p.returncode != 0 and "KeyboardInterrupt" in err


def test_a_stack_of_orientations_too_large_is_refused_before_allocating():
    grid = rangemi.OccupancyGrid.from_occupancy(np.zeros((3000, 3000)), 0.1)
    with pytest.raises(ValueError, match="orientation"):
        rangemi.mutual_information(grid, 64, fov=1.0, orientations=64)
