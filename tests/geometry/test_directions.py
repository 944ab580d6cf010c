import math

import numpy as np
import pytest

from rangemi.geometry import beam_directions


@pytest.mark.parametrize("beams", [4, 8, 12, 200, 7, 30])
def test_circle_directions_are_unit_and_evenly_spaced(beams):
    d, w = beam_directions(2, beams)
    assert np.allclose(np.hypot(d[:, 0], d[:, 1]), 1.0, atol=1e-15)
    angles = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    assert np.allclose(np.diff(angles), 2 * math.pi / beams, atol=1e-12)
    assert w.sum() == pytest.approx(2 * math.pi)


@pytest.mark.parametrize("beams", [4, 8, 200])
def test_circle_directions_exactly_symmetric(beams):
    d, _ = beam_directions(2, beams)
    q = beams // 4
    rotated = np.stack([-d[:, 1], d[:, 0]], axis=1)
    assert np.array_equal(np.roll(d, -q, axis=0), rotated)  # +90° is a relabelling
    mirrored = np.stack([-d[:, 0], d[:, 1]], axis=1)  # θ -> π - θ
    assert np.array_equal(d[(2 * q - np.arange(beams)) % beams], mirrored)


def test_sphere_directions_cover_the_sphere():
    d, w = beam_directions(3, 1000)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert w.sum() == pytest.approx(4 * math.pi)
    assert np.abs(d.mean(axis=0)).max() < 2e-3  # balanced
    # every point of the sphere has a direction within ~ the lattice spacing
    rng = np.random.default_rng(0)
    probe = rng.normal(size=(500, 3))
    probe /= np.linalg.norm(probe, axis=1, keepdims=True)
    nearest = np.arccos(np.clip((probe @ d.T).max(axis=1), -1, 1))
    assert nearest.max() < 2.0 * math.sqrt(4 * math.pi / 1000)


@pytest.mark.parametrize(("ndim", "beams"), [(1, 3), (2, 0), (2, 2.5), (4, 10), (3, True)])
def test_bad_requests(ndim, beams):
    with pytest.raises(ValueError):
        beam_directions(ndim, beams)
