"""Planners on hand-made MI arrays and distances (no MI kernel involved)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rangemi.explore.paths import geodesic
from rangemi.explore.planners import (
    ConditionalPlanner,
    GonzalezBanosLatombe,
    InformationRate,
    NearestFrontier,
    NextBestView,
    PlanningContext,
    RandomGoal,
    ViewInformation,
    frontier_cells,
    make_planner,
)
from rangemi.explore.world import World


def _context(info, passable=None, source=(0, 0), excluded=None, **kw):
    info = np.asarray(info, dtype=float)
    if info.ndim == 2:
        info = info[None]
    k, ny, nx = info.shape
    world = World(np.zeros((ny, nx), bool), 1.0, (0.0, 0.0))
    grid = world.to_grid()
    passable = np.ones((ny, nx), bool) if passable is None else passable
    return PlanningContext(
        grid=grid,
        distances=geodesic(passable, source, 1.0),
        information=info,
        yaws=2 * math.pi * np.arange(k) / k,
        pose=(0.5, 0.5, 0.0),
        rng=np.random.default_rng(0),
        excluded=np.zeros((ny, nx), bool) if excluded is None else excluded,
        **kw,
    )


def _brute_gbl(ctx, eta):
    best, arg = -np.inf, None
    k, ny, nx = ctx.information.shape
    for kk in range(k):
        for y in range(ny):
            for x in range(nx):
                d = ctx.distances.distance[y, x]
                i = ctx.information[kk, y, x]
                if not np.isfinite(d) or ctx.excluded[y, x] or i <= 0:
                    continue
                if i < ctx.min_information:
                    continue
                s = math.exp(-eta * d) * i
                if s > best:
                    best, arg = s, (kk, y, x)
    return arg


@pytest.mark.parametrize("eta", [0.0, 0.1, 0.5, 2.0, 20.0])
def test_gbl_is_the_argmax_of_discounted_information(eta):
    rng = np.random.default_rng(7)
    info = rng.random((4, 9, 11)) * 10
    passable = rng.random((9, 11)) > 0.2
    passable[0, 0] = True
    excluded = rng.random((9, 11)) < 0.1
    ctx = _context(info, passable, excluded=excluded, min_information=3.0)
    goal = GonzalezBanosLatombe(eta).choose(ctx)
    k, y, x = _brute_gbl(ctx, eta)
    assert goal.cell == (y, x)
    assert goal.yaw == pytest.approx(2 * math.pi * k / 4)
    assert goal.information == info[k, y, x]


def test_nbv_ignores_distance_and_large_eta_goes_near():
    info = np.zeros((1, 1, 10))
    info[0, 0, 9] = 100.0
    info[0, 0, 3] = 1.0
    ctx = _context(info)
    assert NextBestView().choose(ctx).cell == (0, 9)
    assert GonzalezBanosLatombe(eta=10.0).choose(ctx).cell == (0, 3)


def test_nothing_informative_gives_none():
    ctx = _context(np.zeros((3, 3)))
    for name in ("nbv", "gbl", "random"):
        assert make_planner(name).choose(ctx) is None
    # informative only where the robot cannot go
    info = np.zeros((3, 3))
    info[2, 2] = 5.0
    passable = np.ones((3, 3), bool)
    passable[:, 1] = False
    ctx = _context(info, passable)
    assert GonzalezBanosLatombe().choose(ctx) is None
    ctx = _context(info, min_information=6.0)
    assert GonzalezBanosLatombe().choose(ctx) is None


def _brute_rate(ctx, cost, horizon=math.inf):
    best, arg = -np.inf, None
    _, ny, nx = ctx.information.shape
    for y in range(ny):
        for x in range(nx):
            d = ctx.distances.distance[y, x]
            if not np.isfinite(d) or ctx.excluded[y, x]:
                continue
            kk = int(np.argmax(ctx.information[:, y, x]))
            i = ctx.information[kk, y, x]
            if i <= 0 or i < ctx.min_information:
                continue
            value = i * math.exp(-d / horizon) / (d + cost)
            if value > best:
                best, arg = value, (kk, y, x)
    return arg


@pytest.mark.parametrize("cost", [0.1, 1.0, 10.0])
@pytest.mark.parametrize("horizon", [math.inf, 0.5, 3.0])
def test_rate_is_the_argmax_of_information_per_metre(cost, horizon):
    rng = np.random.default_rng(11)
    info = rng.random((1, 9, 11)) * 10
    passable = rng.random((9, 11)) > 0.2
    passable[0, 0] = True
    excluded = rng.random((9, 11)) < 0.1
    ctx = _context(info, passable, excluded=excluded, min_information=3.0)
    goal = InformationRate(cost, horizon=horizon).choose(ctx)
    k, y, x = _brute_rate(ctx, cost, horizon)
    assert goal.cell == (y, x)
    assert goal.information == info[k, y, x]
    d = ctx.distances.distance[y, x]
    assert goal.score == pytest.approx(info[k, y, x] * math.exp(-d / horizon) / (d + cost))


def test_the_horizon_discounts_long_trips():
    # 4 nats at 1 m, 30 nats at 6 m, c = 1 m: rates 2.0 and 4.29, the far view wins;
    # with ℓ = 2 m they count 2.0 e^-0.5 = 1.21 and 4.29 e^-3 = 0.21: the near one
    info = np.zeros((1, 1, 10))
    info[0, 0, 1] = 4.0
    info[0, 0, 6] = 30.0
    assert InformationRate(1.0).choose(_context(info)).cell == (0, 6)
    assert InformationRate(1.0, horizon=2.0).choose(_context(info)).cell == (0, 1)
    # ℓ = 20 m: 2.0 e^-0.05 = 1.90 against 4.29 e^-0.3 = 3.18, the far one again
    assert InformationRate(1.0, horizon=20.0).choose(_context(info)).cell == (0, 6)
    for bad in (0.0, -1.0, math.nan, "far"):
        with pytest.raises(ValueError, match="horizon"):
            InformationRate(horizon=bad)


def test_rate_trades_information_against_distance():
    # 4 nats at 1 m, 10 nats at 6 m: with c = 1 m the rates are 2.0 and 10/7 = 1.43
    info = np.zeros((1, 1, 10))
    info[0, 0, 1] = 4.0
    info[0, 0, 6] = 10.0
    assert InformationRate(1.0).choose(_context(info)).cell == (0, 1)
    # a large fixed cost per goal makes it go for the larger view: 4/21 < 10/26
    assert InformationRate(20.0).choose(_context(info)).cell == (0, 6)
    # the next best view ignores the distance
    assert NextBestView().choose(_context(info)).cell == (0, 6)
    assert InformationRate().choose(_context(np.zeros((1, 3, 3)))) is None


def test_rate_looks_around_before_it_moves():
    # 4 orientations; the robot's cell (0, 0) still has an informative view
    info = np.zeros((4, 1, 8))
    info[2, 0, 0] = 1.0  # a turn to yaw π: little, but free
    info[0, 0, 1] = 50.0  # one metre away: much more
    goal = InformationRate().choose(_context(info))
    assert goal.cell == (0, 0) and goal.yaw == pytest.approx(math.pi)
    # below the informative threshold the turn is not worth a decision
    assert InformationRate().choose(_context(info, min_information=2.0)).cell == (0, 1)
    # without look_first (or with a full-circle sensor) the rate decides
    assert InformationRate(look_first=False).choose(_context(info)).cell == (0, 1)
    assert InformationRate().choose(_context(info[:1] + info[2:3])).cell == (0, 1)
    # a dropped own cell is not looked from again
    excluded = np.zeros((1, 8), bool)
    excluded[0, 0] = True
    assert InformationRate().choose(_context(info, excluded=excluded)).cell == (0, 1)
    with pytest.raises(ValueError, match="cost"):
        InformationRate(0.0)


def _half_known_rooms():
    from rangemi.explore.generate import generate_world

    world = generate_world("rooms", (40, 40), 0.25, seed=1)
    right = np.zeros(world.shape, bool)
    right[:, 20:] = True
    return world, world.to_grid().with_unknown(right)


def test_view_information_is_the_range_limited_mi_of_its_beams():
    import rangemi
    from rangemi.geometry.directions import circle_directions
    from rangemi.kernels.raycast import trace2d

    world, grid = _half_known_rooms()
    cell, h = (10, 18), grid.resolution
    x, y = grid.cell_to_world([cell])[0]
    idx, w = np.empty(200, np.int64), np.empty(200)
    want = 0.0
    for dx, dy in circle_directions(64):  # each beam traced from the cell's centre
        n = trace2d(40, 40, x / h, y / h, dx, dy, np.inf, idx, w)
        vacancy = np.exp(-grid.rate.ravel()[idx[:n]])
        want += rangemi.beam_mutual_information(
            vacancy, w[:n] * h, dtheta=2 * math.pi / 64, max_range=2.0
        )[0]
    got = ViewInformation(64, 2.0)(grid, cell)
    assert got == pytest.approx(want, rel=1e-12)
    unlimited = ViewInformation(64)(grid, cell)
    assert unlimited > 2 * got  # most of the unknown half lies beyond 2 m
    # a 90° camera: facing the unknown half it sees some of it, facing away nothing
    cam = ViewInformation(64, 2.0, math.pi / 2)
    assert 0.2 * got < cam(grid, cell, 0.0) < got
    assert cam(grid, cell, math.pi) < 1e-9 * got
    assert ViewInformation(64, 2.0)(world.to_grid(), cell) < 1e-9 * got  # all known


def test_rate_replans_once_the_goal_view_was_seen():
    world, grid = _half_known_rooms()
    info = np.zeros((1, 40, 40))
    info[0, 10, 18] = 100.0
    passable = ~world.occupied
    ctx = PlanningContext(
        grid=grid,
        distances=geodesic(passable, (10, 5), 0.25),
        information=info,
        yaws=np.array([0.0]),
        pose=(1.375, 2.625, 0.0),
        rng=np.random.default_rng(0),
        excluded=np.zeros((40, 40), bool),
    )
    assert InformationRate().choose(ctx).stop is None  # no view: no replanning
    goal = InformationRate(view=ViewInformation(64, 2.0), replan=0.5).choose(ctx)
    assert goal.cell == (10, 18)
    assert not goal.stop(grid)  # nothing new seen
    truth = world.to_grid()

    def seen(columns):  # the first columns of the unknown half became known
        mask = np.zeros((40, 40), bool)
        mask[:, 20 : 20 + columns] = True
        return grid.with_rate(np.where(mask, truth.rate, grid.rate), grid.known | mask)

    # the goal's view keeps 83 % / 67 % / 50 % / 31 % of its MI (2 m range)
    assert [goal.stop(seen(k)) for k in (1, 2, 4)] == [False, False, True]
    assert goal.stop(truth)  # everything known: go elsewhere
    eager = InformationRate(view=ViewInformation(64, 2.0), replan=0.9).choose(ctx)
    assert eager.stop(seen(1))
    with pytest.raises(ValueError, match="replan"):
        InformationRate(replan=1.0)


def _fake_conditional(info, reach):
    """MI given scans at ``given``: zero within ``reach`` cells of any given state."""

    def conditional(given):
        out = info.copy()
        yy, xx = np.mgrid[: info.shape[1], : info.shape[2]]
        for gx, gy, _ in given:
            near = np.hypot(xx + 0.5 - gx, yy + 0.5 - gy) <= reach
            out[:, near] = 0.0
        return out, out, np.ones(info.shape)

    return conditional


def test_conditional_key_states_greedy_then_nearest():
    # MI peaks along a corridor; a scan hides its neighbours within 2 cells
    info = np.zeros((1, 1, 20))
    peaks = {3: 5.0, 4: 9.0, 10: 8.0, 16: 6.0, 18: 3.0}
    for x, v in peaks.items():
        info[0, 0, x] = v
    ctx = _context(info, source=(0, 0), conditional=_fake_conditional(info, 2.0))
    planner = ConditionalPlanner(eta=0.5)  # threshold e^-0.5 * 9 = 5.46
    keys = planner.key_states(ctx)
    # rows (iy, ix, k), the order of Goal.cell: 3 is hidden by 4, 18 by 16
    assert keys == [(0, 4, 0), (0, 10, 0), (0, 16, 0)]
    assert [(s.iy, s.ix, s.k) for s in keys] == keys
    goal = planner.choose(ctx)
    assert goal.cell == (0, 4)  # the nearest key state
    assert goal.key_states == tuple(keys)
    # a smaller eta keeps fewer key states; hidden states never come back
    assert ConditionalPlanner(eta=0.05).key_states(ctx) == [(0, 4, 0)]
    assert ConditionalPlanner(eta=5.0).key_states(ctx) == keys
    # scans that hide nothing else: every peak is a key state, by decreasing MI
    alone = _context(info, conditional=_fake_conditional(info, 0.5))
    assert [s.ix for s in ConditionalPlanner(eta=5.0).key_states(alone)] == [4, 10, 16, 3, 18]
    assert len(ConditionalPlanner(eta=5.0, max_key_states=2).key_states(alone)) == 2
    # from the far end the nearest key state is another one
    ctx = _context(info, source=(0, 19), conditional=_fake_conditional(info, 2.0))
    assert planner.choose(ctx).cell == (0, 16)


def test_conditional_bound_choice():
    info = np.zeros((1, 1, 6))
    info[0, 0, [1, 4]] = [10.0, 8.0]

    def cond(given):
        lower = info * 0.5
        upper = info.copy()
        return lower, upper, np.ones(info.shape)

    ctx = _context(info, conditional=cond)
    # threshold e^-0.5 * 10 = 6.07: upper keeps 4 (8), lower drops it (4), mean (6) too
    assert len(ConditionalPlanner(0.5, bound="upper").key_states(ctx)) == 2
    assert len(ConditionalPlanner(0.5, bound="lower").key_states(ctx)) == 1
    assert len(ConditionalPlanner(0.5, bound="mean").key_states(ctx)) == 1
    with pytest.raises(ValueError, match="conditional"):
        ConditionalPlanner().key_states(_context(info))


def test_frontier_goes_to_the_nearest_frontier():
    world = World(np.zeros((5, 12), bool), 1.0, (0.0, 0.0))
    grid = world.unknown_grid()
    known = np.zeros((5, 12), bool)
    known[:, :9] = True
    known[0, 0] = False  # a pocket of unknown next to the start
    rate = np.where(known, 0.0, grid.rate)
    grid = grid.with_rate(rate, known=known)
    front = frontier_cells(grid)
    assert front[:, 8].all() and front[0, 1] and front[1, 0] and front.sum() == 7
    ctx = PlanningContext(
        grid=grid,
        distances=geodesic(known, (2, 4), 1.0),
        information=None,
        yaws=np.array([0.0]),
        pose=(4.5, 2.5, 0.0),
        rng=np.random.default_rng(0),
        excluded=np.zeros((5, 12), bool),
    )
    goal = NearestFrontier().choose(ctx)
    d = ctx.distances.distance
    cells = np.argwhere(front)
    near = [
        d[y, x]
        for y in range(5)
        for x in range(12)
        if np.isfinite(d[y, x]) and np.hypot(cells[:, 0] - y, cells[:, 1] - x).min() <= 1.5
    ]
    assert d[goal.cell] == pytest.approx(min(near))
    assert goal.cell[1] <= 2  # the pocket is nearer than the east frontier
    # ignore the 2-cell pocket: go east
    goal = NearestFrontier(min_size=3).choose(ctx)
    assert goal.cell[1] >= 7
    assert goal.yaw == pytest.approx(math.atan2(0, 8 - goal.cell[1])) or goal.cell[1] == 8


def test_random_is_seeded_and_informative():
    rng = np.random.default_rng(1)
    info = rng.random((2, 6, 6))
    info[info < 0.7] = 0.0
    picks = set()
    for seed in range(30):
        ctx = _context(info)
        ctx.rng = np.random.default_rng(seed)
        goal = RandomGoal().choose(ctx)
        k = round(goal.yaw / math.pi)
        assert info[k, goal.cell[0], goal.cell[1]] > 0
        picks.add(goal.cell)
        ctx.rng = np.random.default_rng(seed)
        assert RandomGoal().choose(ctx) == goal
    assert len(picks) > 3


def test_context_and_factory_validation():
    with pytest.raises(ValueError, match="shape"):
        _context(np.zeros((3, 3))).__class__(
            grid=World(np.zeros((3, 3), bool), 1.0, (0, 0)).to_grid(),
            distances=geodesic(np.ones((3, 3), bool), (0, 0), 1.0),
            information=np.zeros((2, 4, 3)),
            yaws=np.array([0.0, 1.0]),
            pose=(0, 0, 0),
            rng=np.random.default_rng(0),
            excluded=np.zeros((3, 3), bool),
        )
    with pytest.raises(ValueError, match="unknown planner"):
        make_planner("astar")
    with pytest.raises(ValueError, match="eta"):
        GonzalezBanosLatombe(-1.0)
    with pytest.raises(ValueError, match="bound"):
        ConditionalPlanner(bound="median")


def test_best_view_matches_numpy():
    from rangemi.explore.planners import best_view_per_cell

    rng = np.random.default_rng(5)
    info = rng.random((7, 5, 6))
    info[3, 2, 2] = info[5, 2, 2] = 2.0  # a tie: the first orientation wins
    best, k = best_view_per_cell(info)
    assert np.array_equal(best, info.max(axis=0))
    assert np.array_equal(k, info.argmax(axis=0))
    assert k[2, 2] == 3
