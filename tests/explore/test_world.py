"""Ground-truth worlds: loaders, generators, reachability."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

from rangemi import load_map
from rangemi.explore.generate import KINDS, generate_world
from rangemi.explore.world import (
    World,
    load_world,
    reachable_free,
    traversable_mask,
    world_from_image,
)


def _write_map(tmp_path, pixels, **meta):
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(tmp_path / "m.pgm")
    fields = {
        "image": "m.pgm",
        "resolution": 0.5,
        "origin": [1.0, -2.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        **meta,
    }
    text = "\n".join(f"{k}: {v}" for k, v in fields.items())
    (tmp_path / "m.yaml").write_text(text)
    return tmp_path / "m.yaml"


def test_ros_trinary_rows_flip_and_unknown_is_occupied(tmp_path):
    # top picture row is the far side from the origin (ROS)
    pixels = [[254, 0, 205], [254, 254, 254]]
    w = load_world(_write_map(tmp_path, pixels, occupied_thresh=0.65, free_thresh=0.25))
    # row 0 of the world = bottom row of the picture
    assert w.occupied.tolist() == [[False, False, False], [False, True, True]]
    assert w.resolution == 0.5
    assert w.origin.tolist() == [1.0, -2.0]
    assert w.cell_of((1.1, -1.9)) == (0, 0)
    assert w.cell_of((2.4, -1.4)) == (1, 2)


def test_ros_thresholds_and_negate(tmp_path):
    pixels = [[100, 200, 30]]  # p = 0.61, 0.22, 0.88
    w = load_world(_write_map(tmp_path, pixels, mode="scale", free_thresh=0.3))
    assert w.occupied.tolist() == [[True, False, True]]
    w = load_world(_write_map(tmp_path, pixels, mode="scale", negate=1, free_thresh=0.3))
    assert w.occupied.tolist() == [[True, True, False]]  # p = v / 255


def test_ros_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_world(tmp_path / "nope.yaml")
    path = _write_map(tmp_path, [[254]], origin=[0.0, 0.0, 0.3])
    with pytest.raises(ValueError, match="rotated"):
        load_world(path)
    path = _write_map(tmp_path, [[254]], mode="weird")
    with pytest.raises(ValueError, match="mode"):
        load_world(path)
    (tmp_path / "bad.yaml").write_text("image: x.pgm\n")
    with pytest.raises(ValueError, match="resolution"):
        load_world(tmp_path / "bad.yaml")
    (tmp_path / "noimg.yaml").write_text(
        "image: x.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    with pytest.raises(FileNotFoundError, match=r"x\.pgm"):
        load_world(tmp_path / "noimg.yaml")


def test_world_from_image_reads_by_the_rules_of_load_map(tmp_path):
    """Issue 16 §4: a bare image is read as map_server reads it, unknown counts as wall
    (it was thresholded at grey 0.5, so map_saver's unknown 205 became floor)."""
    levels = np.array([[0, 205, 254, 128], [180, 230, 100, 254]], dtype=np.uint8)
    Image.fromarray(levels).save(tmp_path / "w.pgm")
    w = world_from_image(tmp_path / "w.pgm", resolution=0.1)
    # p = (255 - v) / 255: > 0.65 occupied, < 0.196 free, between unknown (a wall);
    # row 0 is the bottom row of the picture
    assert w.occupied.tolist() == [[True, False, True, False], [True, True, False, True]]
    grid = load_map(tmp_path / "w.pgm")
    assert w.occupied.tolist() == (~(grid.known & (grid.occupancy == 0.0))).tolist()
    assert w.resolution == 0.1 and w.origin.tolist() == [0.0, 0.0]


def test_world_from_image_alpha_as_map_server_averages_it(tmp_path):
    rgba = np.zeros((2, 2, 4), dtype=np.uint8)
    rgba[..., :3] = [[[255] * 3, [10] * 3], [[200] * 3, [255] * 3]]
    rgba[..., 3] = [[255, 255], [255, 0]]
    Image.fromarray(rgba, "RGBA").save(tmp_path / "w.png")
    w = world_from_image(tmp_path / "w.png", resolution=0.1, origin=(1.0, 2.0))
    # trinary averages alpha in: (3 * 200 + 255) / 4 is free, transparent white unknown
    assert w.occupied.tolist() == [[False, True], [False, True]]
    assert w.origin.tolist() == [1.0, 2.0]
    grid = load_map(tmp_path / "w.png")
    assert w.occupied.tolist() == (~(grid.known & (grid.occupancy == 0.0))).tolist()


def test_unknown_205_of_a_bare_image_is_a_wall_in_explore(tmp_path):
    """The CLI path (a bare PGM given to ``rangemi explore``) reads the same world."""
    from rangemi.cli.options import load_world as cli_world

    pixels = np.full((12, 12), 254, dtype=np.uint8)
    pixels[:, 6:] = 205  # the unexplored half of a map_saver map
    Image.fromarray(pixels).save(tmp_path / "saved.pgm")
    w = cli_world(str(tmp_path / "saved.pgm"), 1)
    assert w.occupied[:, 6:].all() and not w.occupied[:, :6].any()


def test_shared_worlds_load(worlds_dir):
    for path in sorted(worlds_dir.glob("*.yaml")):
        w = load_world(path)
        assert w.free.mean() > 0.01, path.name
        assert w.occupied.any(), path.name


def test_world_validation():
    with pytest.raises(ValueError, match="boolean"):
        World(np.zeros((3, 3)), 1.0, (0, 0))
    with pytest.raises(ValueError, match="origin"):
        World(np.zeros((3, 3), bool), 1.0, (0, 0, 0))
    with pytest.raises(ValueError, match="outside"):
        World(np.zeros((3, 3), bool), 1.0, (0, 0)).cell_of((5.0, 0.5))


def test_coarsened_keeps_every_wall():
    occ = np.zeros((5, 7), bool)
    occ[2, 3] = True
    c = World(occ, 0.1, (0, 0)).coarsened(2)
    assert c.shape == (3, 4)
    assert c.resolution == pytest.approx(0.2)
    expected = np.zeros((3, 4), bool)
    expected[1, 1] = True
    expected[2, :] = True  # coarse cells reaching past the picture hold wall
    expected[:, 3] = True
    assert c.occupied.tolist() == expected.tolist()


def _slow_traversable(blocked, h, radius):
    ny, nx = blocked.shape
    out = np.zeros_like(blocked)
    cells = np.argwhere(np.pad(blocked, 1, constant_values=True)) - 1
    for y in range(ny):
        for x in range(nx):
            if blocked[y, x]:
                continue
            d = np.min(np.hypot(cells[:, 0] - y, cells[:, 1] - x)) * h
            out[y, x] = d >= radius + h / 2 - 1e-12
    return out


@pytest.mark.parametrize("radius", [0.0, 0.1, 0.25, 0.4])
def test_traversable_mask_matches_brute_force(radius):
    rng = np.random.default_rng(3)
    blocked = rng.random((14, 11)) < 0.15
    got = traversable_mask(blocked, 0.1, radius)
    assert got.tolist() == _slow_traversable(blocked, 0.1, radius).tolist()


@pytest.mark.parametrize("kind", KINDS)
def test_generator_is_seeded(kind):
    a = generate_world(kind, (40, 48), 0.25, seed=5)
    b = generate_world(kind, (40, 48), 0.25, seed=5)
    c = generate_world(kind, (40, 48), 0.25, seed=6)
    assert np.array_equal(a.occupied, b.occupied)
    assert not np.array_equal(a.occupied, c.occupied)
    assert a.shape == (40, 48)


@pytest.mark.parametrize("kind", KINDS)
def test_seeds_give_different_worlds(kind):
    """A benchmark over seeds 0-11 is twelve worlds, not a few repeated (the offices
    generator once drew only two sizes: 8 distinct worlds in 40 seeds)."""
    worlds = {generate_world(kind, (40, 48), 0.25, seed=s).occupied.tobytes() for s in range(12)}
    assert len(worlds) == 12


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 5])
def test_generated_free_space_is_connected_and_coverable(kind, seed):
    w = generate_world(kind, (40, 40), 0.25, seed=seed)
    assert w.occupied[0].all() and w.occupied[-1].all()
    assert w.occupied[:, 0].all() and w.occupied[:, -1].all()
    _, n = ndimage.label(w.free)
    assert n == 1
    assert w.free.mean() > 0.2
    # a robot of the design radius reaches and covers every free cell
    radius = 0.5 * (0.8 - 0.25) - 1e-9
    centres = traversable_mask(w.occupied, w.resolution, radius)
    start = w.cell_centre(*np.argwhere(centres)[0])
    assert np.array_equal(reachable_free(w, start, radius), w.free)


def test_generator_errors():
    with pytest.raises(ValueError, match="kind"):
        generate_world("castle")
    with pytest.raises(ValueError, match="12 x 12"):
        generate_world("rooms", (8, 40))
    with pytest.raises(ValueError, match="unknown option"):
        generate_world("caves", (40, 40), colour="red")


def test_reachable_free_stops_at_narrow_gaps():
    occ = np.zeros((9, 15), bool)
    occ[0] = occ[-1] = occ[:, 0] = occ[:, -1] = True
    occ[:, 7] = True
    occ[4, 7] = False  # a one-cell gap between two rooms
    w = World(occ, 0.1, (0, 0))
    start = w.cell_centre(4, 3)
    assert reachable_free(w, start, 0.0).sum() == w.free.sum()  # a point passes
    left = reachable_free(w, start, 0.1)  # a 0.2 m robot does not
    assert left[:, :7].sum() == w.free[:, :7].sum() and not left[:, 8:].any()
    with pytest.raises(ValueError, match="does not fit"):
        reachable_free(w, w.cell_centre(1, 1), 0.15)
    assert math.isclose(w.extent[0], 1.5)
