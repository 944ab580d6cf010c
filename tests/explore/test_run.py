"""The exploration loop on small generated worlds: coverage, safety, termination."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import rangemi
from rangemi.explore.generate import generate_world
from rangemi.explore.run import LOG_COLUMNS, ExplorationConfig, explore, information_sources
from rangemi.explore.world import World

PLANNERS = ["rate", "nbv", "gbl", "conditional", "frontier", "random"]


def _segment_is_free(world, a, b):
    """Sample the straight segment a-b densely (a tenth of a cell) against the world."""
    n = max(2, (math.ceil(np.hypot(*(b - a)) / (0.1 * world.resolution))) + 1)
    return all(world.is_free_at(a + t * (b - a)) for t in np.linspace(0, 1, n))


def _check_safe(result):
    world = result.world
    traj = result.trajectory
    for a, b in itertools.pairwise(traj):
        assert _segment_is_free(world, a, b), (a, b)
    for x, y in zip(result.log["x"], result.log["y"], strict=True):
        assert world.is_free_at((x, y))


@pytest.mark.parametrize("kind", ["rooms", "caves", "offices"])
@pytest.mark.parametrize("planner", PLANNERS)
def test_every_planner_covers_small_worlds(kind, planner):
    world = generate_world(kind, (40, 40), 0.25, seed=3)
    cfg = ExplorationConfig(planner=planner, beams=60, max_range=6.0, seed=2)
    result = explore(world, cfg)
    assert result.summary["coverage"] >= 0.95, result.summary
    assert result.summary["stop_reason"] == "coverage target reached"
    _check_safe(result)
    log = result.log
    assert set(log) == set(LOG_COLUMNS)
    assert np.all(np.diff(log["distance"]) >= 0)
    assert np.all(np.diff(log["coverage"]) >= 0)  # exact sensing: knowledge only grows
    assert np.all(np.diff(log["entropy"]) <= 1e-9 * log["entropy"][0])
    assert result.summary["distance_to_95"] == pytest.approx(log["distance"][-1])
    # the distance is the length of the path followed
    traj = result.trajectory
    assert np.hypot(*np.diff(traj, axis=0).T).sum() == pytest.approx(log["distance"][-1])


def test_full_coverage_target_ends_cleanly():
    """Asking for 100 % ends when nothing informative is reachable, not by the cap."""
    world = generate_world("rooms", (30, 30), 0.25, seed=1)
    cfg = ExplorationConfig(planner="frontier", coverage_target=1.0, beams=60, seed=0)
    result = explore(world, cfg)
    assert result.summary["stop_reason"] in (
        "nothing informative reachable",
        "coverage target reached",
    )
    assert result.summary["coverage"] > 0.97
    cfg = ExplorationConfig(planner="gbl", coverage_target=1.0, beams=60, seed=0)
    result = explore(world, cfg)
    assert result.summary["stop_reason"] != "decision limit"


def test_unreachable_space_is_not_chased():
    """A closed room beside the start room: the robot explores its own room and stops."""
    occ = np.zeros((20, 36), bool)
    occ[0] = occ[-1] = occ[:, 0] = occ[:, -1] = True
    occ[:, 18] = True  # no door
    world = World(occ, 0.25, (0.0, 0.0))
    for planner in ("frontier", "gbl", "random", "rate"):
        cfg = ExplorationConfig(
            planner=planner, coverage_target=1.0, beams=60, seed=0, start=(1.5, 2.5)
        )
        result = explore(world, cfg)
        assert result.summary["stop_reason"] in (
            "nothing informative reachable",
            "coverage target reached",
        ), planner
        assert result.summary["decisions"] < 200
        assert (result.trajectory[:, 0] < 18 * 0.25).all()
        assert not result.grid.known[:, 19:].any()  # the other room stays unknown


def test_distance_budget_is_respected():
    world = generate_world("offices", (40, 40), 0.25, seed=0)
    cfg = ExplorationConfig(planner="gbl", distance_budget=6.0, beams=60, seed=1)
    result = explore(world, cfg)
    assert result.summary["stop_reason"] == "distance budget spent"
    assert 6.0 <= result.summary["distance"] <= 6.0 + cfg.scan_spacing + 1e-9


def test_noisy_sensing_stays_safe_and_terminates():
    world = generate_world("rooms", (40, 40), 0.25, seed=2)
    cfg = ExplorationConfig(planner="frontier", noise=0.05, beams=60, seed=4, max_decisions=300)
    result = explore(world, cfg)
    _check_safe(result)
    assert result.summary["coverage"] > 0.8
    assert np.isfinite(result.log["entropy"]).all()


def test_runs_are_reproducible():
    world = generate_world("caves", (40, 40), 0.25, seed=0)
    cfg = ExplorationConfig(planner="random", beams=60, seed=9)
    a, b = explore(world, cfg), explore(world, cfg)
    for c in ("x", "y", "yaw", "distance", "coverage"):
        assert np.array_equal(a.log[c], b.log[c])


@pytest.mark.parametrize("planner", ["frontier", "gbl", "conditional", "rate"])
def test_limited_fov_chooses_a_yaw_too(planner):
    world = generate_world("rooms", (30, 30), 0.25, seed=0)
    cfg = ExplorationConfig(
        planner=planner, fov=math.radians(120), beams=30, orientations=12, seed=0
    )
    result = explore(world, cfg)
    assert result.summary["coverage"] >= 0.95
    _check_safe(result)
    # the initial spin covers the circle: three scans before moving
    assert np.count_nonzero(result.log["distance"] == 0.0) >= 3
    yaws = {round(g["yaw"], 9) for g in result.goals}
    if planner != "frontier":  # MI planners pick one of the 12 orientations
        allowed = {round(v, 9) for v in rangemi.orientation_yaws(96, 12)}
        assert yaws <= allowed
    assert len(yaws) > 1


def test_config_validation():
    for bad in (0.0, -2.0, math.nan):
        with pytest.raises(ValueError, match="rate_horizon"):
            ExplorationConfig(rate_horizon=bad)
    with pytest.raises(ValueError, match="planner"):
        ExplorationConfig(planner="astar")
    with pytest.raises(ValueError, match="coverage_target"):
        ExplorationConfig(coverage_target=1.5)
    with pytest.raises(ValueError, match="scan_spacing"):
        ExplorationConfig(scan_spacing=0.0)


def _conditional_run():
    """A conditional exploration with cheap stand-in bounds: MI given scans is the
    MI with a 1.5 m disc around each given position removed."""
    world = generate_world("rooms", (40, 40), 0.25, seed=3)

    def information(grid):
        return np.asarray(rangemi.mutual_information(grid, 60))[None]

    def conditional_for(grid):
        base = information(grid)
        centres = grid.cell_to_world(np.stack(np.indices(grid.shape), axis=-1))

        def conditional(given):
            out = base.copy()
            for x, y, _ in given:
                out[:, np.hypot(centres[..., 0] - x, centres[..., 1] - y) < 1.5] = 0.0
            return out, out, np.ones_like(out)

        return conditional

    cfg = ExplorationConfig(planner="conditional", beams=60, seed=2)
    return explore(world, cfg, information=(information, np.array([0.0]), conditional_for))


def test_conditional_loop_with_stand_in_bounds():
    """The loop's wiring of the conditional planner."""
    result = _conditional_run()
    assert result.summary["coverage"] >= 0.95
    _check_safe(result)
    assert max(len(g["key_states"]) for g in result.goals) > 1


def test_run_json_records_key_states_by_name(tmp_path):
    """run.json names the key states' fields (iy, ix, k: row, column, orientation), and the
    goal's cell is one of them, in that order."""
    import json

    from rangemi.explore.output import write_run_json

    result = _conditional_run()
    doc = json.loads(write_run_json(result, tmp_path / "run.json").read_text())
    for goal in doc["goals"]:
        keys = goal["key_states"]
        assert keys and all(set(k) == {"iy", "ix", "k"} for k in keys)
        assert goal["cell"] in [[k["iy"], k["ix"]] for k in keys]


@pytest.mark.parametrize("bound", ["upper", "lower", "mean"])
def test_built_in_bounds_compute_what_the_planner_ranks_by(bound):
    world = generate_world("rooms", (20, 20), 0.25, seed=1)
    cfg = ExplorationConfig(planner="conditional", beams=24, conditional_bound=bound, seed=0)
    _, _, conditional_for = information_sources(cfg)
    grid = rangemi.OccupancyGrid.from_occupancy(
        np.where(world.occupied, 1.0, 0.0), world.resolution, origin=world.origin
    )
    lower, upper, q = conditional_for(grid)(np.array([[1.2, 1.2, 0.0]]))
    both = rangemi.conditional_mutual_information(grid, [(1.2, 1.2)], 24, max_range=cfg.max_range)
    np.testing.assert_array_equal(q, both.q)
    for got, want, needed in (
        (lower, both.lower, bound != "upper"),
        (upper, both.upper, bound != "lower"),
    ):
        if needed:
            np.testing.assert_allclose(got[0], want, rtol=1e-12, atol=0)
        else:
            assert got is None


@pytest.mark.parametrize("fov", [2 * math.pi, math.radians(90)])
def test_every_mi_of_the_loop_has_the_sensor_range(fov):
    """Surfaces, views and conditional bounds are those of the MI with max_range."""
    world = generate_world("rooms", (24, 32), 0.25, seed=1)
    right = np.zeros(world.shape, bool)
    right[:, 16:] = True
    grid = world.to_grid().with_unknown(right)  # the left half known
    cfg = ExplorationConfig(beams=24, fov=fov, orientations=4, max_range=1.0)
    information, yaws, conditional_for = information_sources(cfg)
    beams = 24 if fov > 6 else 96
    view = {} if fov > 6 else {"fov": fov, "orientations": 4}
    got = information(grid)
    want = np.asarray(rangemi.mutual_information(grid, beams, max_range=1.0, **view))
    np.testing.assert_allclose(got, want.reshape(got.shape), rtol=1e-12, atol=0)
    far = np.asarray(rangemi.mutual_information(grid, beams, **view)).reshape(got.shape)
    assert (got <= far + 1e-12 * far.max()).all() and (got < 0.9 * far).any()
    given = np.array([[2.1, 2.1, float(yaws[-1])]])
    _, upper, _ = conditional_for(grid)(given)
    ref = rangemi.conditional_mutual_information(
        grid,
        given[:, :2],
        beams,
        max_range=1.0,
        given_yaws=None if fov > 6 else given[:, 2],
        **view,
    )
    np.testing.assert_allclose(upper, np.asarray(ref.upper).reshape(got.shape), rtol=1e-12, atol=0)


def test_a_goal_stop_rule_ends_the_trip_and_the_loop_replans(monkeypatch):
    """The loop asks goal.stop after every scan on the way (not at the goal) and plans
    again at once; a stopped trip does not drop its goal."""
    from rangemi.explore import run as run_module
    from rangemi.explore.planners import Goal, NearestFrontier

    class StopAfterTwoScans(NearestFrontier):
        def choose(self, ctx):
            goal = super().choose(ctx)
            if goal is None:
                return None
            calls = []

            def stop(grid):
                calls.append(grid)
                return len(calls) >= 2

            return Goal(goal.cell, goal.yaw, stop=stop)

    monkeypatch.setattr(run_module, "planner_from_config", lambda cfg, res: StopAfterTwoScans())
    world = generate_world("rooms", (40, 40), 0.25, seed=3)
    cfg = ExplorationConfig(planner="frontier", beams=60, max_range=6.0, seed=2)
    result = explore(world, cfg)
    _check_safe(result)
    assert result.summary["coverage"] >= 0.95
    stopped = [g for g in result.goals if g["stopped"]]
    assert stopped and all(not g["reached"] for g in stopped)
    # a stopped trip is two scans long: the next decision is taken where the second was
    steps = result.log["decision"]
    for g in stopped:
        assert np.count_nonzero(steps == g["decision"]) == 2
        assert g["path_length"] > 2 * cfg.scan_spacing


@pytest.mark.parametrize("after", [1, 7])
def test_ctrl_c_hands_back_the_run_so_far(after):
    """Issue 16 §10: an interrupted run keeps its complete scans (stop reason
    "interrupted") and still stops its caller as a KeyboardInterrupt."""
    from rangemi.explore.run import ExplorationInterrupted

    world = generate_world("rooms", (30, 30), 0.25, seed=1)
    cfg = ExplorationConfig(planner="frontier", beams=40, seed=0)
    calls = []

    def progress(done, total, label):
        calls.append(done)
        if len(calls) == after:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as caught:
        explore(world, cfg, progress=progress)
    assert isinstance(caught.value, ExplorationInterrupted)
    result = caught.value.result
    assert result.summary["stop_reason"] == "interrupted"
    assert {len(v) for v in result.log.values()} == {after} == {result.summary["steps"]}
    assert result.summary["coverage"] == result.log["coverage"][-1] == calls[-1]
    assert result.summary["distance"] == pytest.approx(result.log["distance"][-1])
    traj = result.trajectory
    assert np.hypot(*np.diff(traj, axis=0).T).sum() == pytest.approx(result.log["distance"][-1])
    _check_safe(result)
    # the same run uninterrupted starts with the same scans
    full = explore(world, cfg)
    np.testing.assert_array_equal(full.log["coverage"][:after], result.log["coverage"])


def test_ctrl_c_before_the_first_scan_has_no_run(monkeypatch):
    import rangemi.explore.run as run_module
    from rangemi.explore.run import ExplorationInterrupted

    def interrupted(grid, target):
        raise KeyboardInterrupt

    monkeypatch.setattr(run_module, "coverage", interrupted)
    world = generate_world("rooms", (30, 30), 0.25, seed=1)
    with pytest.raises(ExplorationInterrupted) as caught:
        explore(world, ExplorationConfig(planner="frontier", beams=40, seed=0))
    assert caught.value.result is None


def test_a_field_of_view_needing_too_many_mi_beams_is_refused():
    with pytest.raises(ValueError, match=r"0\.001°\) with 100 beams means 36000000 beams"):
        ExplorationConfig(fov=math.radians(0.001), beams=100)
    with pytest.raises(ValueError, match="eta must be a finite number"):
        ExplorationConfig(eta=math.nan)


def test_the_rate_planners_view_counts_the_beams_of_the_surfaces():
    from rangemi.explore.planners import planner_from_config

    # 100 beams over 90° are 400 over the circle, rounded up to a multiple of 36 yaws
    camera = ExplorationConfig(planner="rate", beams=100, fov=math.pi / 2, orientations=36)
    assert camera.mi_orientations == 36 and camera.mi_beam_count == 432
    view = planner_from_config(camera, 0.2).view
    assert (view.beams, view.width) == (432, 108)
    _, yaws, _ = information_sources(camera)
    steps = yaws * 432 / (2 * math.pi)
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    lidar = ExplorationConfig(planner="rate", beams=100)
    assert (lidar.mi_orientations, lidar.mi_beam_count) == (1, 100)
    assert planner_from_config(lidar, 0.2).view.beams == 100
    chosen = ExplorationConfig(planner="rate", fov=math.pi, orientations=8, mi_beams=50)
    assert chosen.mi_beam_count == 56 and planner_from_config(chosen, 0.2).view.beams == 56


def test_the_rate_planners_horizon_is_in_sensor_ranges():
    from rangemi.explore.planners import planner_from_config

    cfg = ExplorationConfig(planner="rate", max_range=3.5, rate_horizon=2.0)
    assert planner_from_config(cfg, 0.2).horizon == pytest.approx(7.0)
    plain = ExplorationConfig(planner="rate", rate_horizon=math.inf)
    assert planner_from_config(plain, 0.2).horizon == math.inf
    assert plain.to_dict()["rate_horizon"] is None  # JSON has no inf
