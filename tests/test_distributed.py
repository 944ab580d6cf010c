"""rangemi.distributed on a LocalCluster: the serial results, a killed worker, a bad address."""

from __future__ import annotations

import os
import signal
from dataclasses import replace

import numpy as np
import pytest

import rangemi

pytest.importorskip("distributed", reason='dask is the optional extra "rangemi[dask]"')

from rangemi import distributed as rd
from rangemi.explore import ExplorationConfig, generate_world, run_grid

_ENVIRON_BEFORE = os.environ.get("NUMBA_NUM_THREADS")


@pytest.fixture(scope="module")
def client():
    client = rd.local_cluster(2)
    yield client
    client.shutdown()


def _numba_threads():
    import numba

    return numba.config.NUMBA_NUM_THREADS, os.environ.get("NUMBA_NUM_THREADS")


def test_workers_run_one_numba_thread_and_the_client_keeps_its_environment(client):
    # dask's pre-spawn environment would also land in this process's os.environ,
    # and numba here would then refuse to compile (threads already launched).
    assert os.environ.get("NUMBA_NUM_THREADS") == _ENVIRON_BEFORE
    for threads, variable in client.run(_numba_threads).values():
        assert (threads, variable) == (1, "1")


_SCRIPT_IMPORTING_NUMBA = """
import json
import numba  # at the top: the workers import this module before they set their env

from rangemi import distributed as rd


def threads(helper):
    import numba

    if helper:
        rd.one_numba_thread()
    return numba.get_num_threads()


if __name__ == "__main__":
    client = rd.local_cluster(1)
    try:
        got = [client.submit(threads, h, pure=False).result() for h in (False, True)]
    finally:
        client.shutdown()
    print(json.dumps(got))
"""


def test_tasks_get_one_numba_thread_even_when_the_main_module_imported_numba(tmp_path):
    import json
    import subprocess
    import sys

    script = tmp_path / "script.py"
    script.write_text(_SCRIPT_IMPORTING_NUMBA)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_NUM_THREADS"}
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=120, env=env
    )
    assert done.returncode == 0, done.stderr[-2000:]
    # [without the helper, with it]: the environment variable alone does not
    # reach numba in such a worker (it had as many threads as cores here)
    _, with_helper = json.loads(done.stdout.strip().splitlines()[-1])
    assert with_helper == 1


def test_every_task_function_starts_with_one_numba_thread(monkeypatch):
    calls = []
    monkeypatch.setattr(rd, "one_numba_thread", lambda: calls.append(1))
    world = generate_world("rooms", (16, 16), 0.25, seed=0)
    rd._explore_task(world, replace(ExplorationConfig(), beams=8, max_decisions=2))
    assert calls == [1]
    grid = _grid()
    plan = rd.DistributedPlan(grid.shape, 8, client=None)
    rd._partial(grid, plan._setup, (0, 2), grid.resolution)
    assert calls == [1, 1]


def _grid(seed=0, shape=(34, 41)):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.0, 0.0, 0.2, 1.0, np.nan], size=shape)
    return rangemi.OccupancyGrid.from_occupancy(p, 0.1, unknown=1.5)


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"max_range": 0.8},
        {"fov": np.pi / 2, "orientations": 6},
        {"fov": np.pi / 3},
        {"noise": rangemi.GaussianNoise(0.1)},
    ],
)
def test_surfaces_equal_the_local_ones(client, options):
    grid = _grid()
    got = rd.mutual_information(grid, 48, client=client, **options)
    want = rangemi.mutual_information(grid, 48, **options)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * want.max())


def test_plan_reuses_its_setup_for_several_maps(client):
    plan = rd.DistributedPlan((34, 41), 32, client=client, max_range=1.0)
    for seed in (1, 2):
        grid = _grid(seed)
        want = rangemi.mutual_information(grid, 32, max_range=1.0)
        np.testing.assert_allclose(plan(grid), want, rtol=1e-12, atol=1e-12 * want.max())


def _worlds():
    return [generate_world("rooms", (24, 24), 0.25, seed=3)]


def test_grid_equals_the_serial_grid_and_survives_a_killed_worker(client):
    worlds = _worlds()
    base = replace(ExplorationConfig(), beams=24, max_decisions=40)
    serial = run_grid(worlds, ["frontier", "gbl"], 3, base)
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(result):
        if not killed:  # after the first result: one worker dies mid-grid
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    rows = rd.run_grid(worlds, ["frontier", "gbl"], 3, base, client=client, on_result=kill_one)
    assert killed and len(rows) == len(serial)
    for a, b in zip(rows, serial, strict=True):
        assert (a["world"], a["planner"], a["seed"]) == (b["world"], b["planner"], b["seed"])
        assert a["summary"]["distance"] == b["summary"]["distance"]
        np.testing.assert_array_equal(a["log"]["coverage"], b["log"]["coverage"])


def test_a_scheduler_that_does_not_answer_is_one_clear_error():
    with pytest.raises(ValueError, match="no dask scheduler answered"):
        rd.connect("tcp://127.0.0.1:9", timeout=1.0)
    with pytest.raises(ValueError, match="local:N"):
        rd.connect("somewhere")


def test_without_dask_the_error_names_the_extra(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=r"rangemi\[dask\]"):
        rd.connect("local:1")
    with pytest.raises(ImportError, match=r"rangemi\[dask\]"):
        rd.mutual_information(_grid(), 8, client=None)
