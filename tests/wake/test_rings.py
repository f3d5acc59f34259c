"""Ring corners of a node grid (wake/rings.py): the rings of the influence matrix."""

import numpy as np
import pytest

from rotor_gym.wake.rings import ring_corners


def test_ring_corners_go_round_each_cell_and_stack_grid_after_grid():
    rng = np.random.default_rng(4)
    grids = rng.normal(size=(3, 4, 6, 3))
    corners = ring_corners(grids)
    assert corners.shape == (3 * 3 * 5, 4, 3)
    # each ring is its cell's four nodes in circulation order: (i, j), (i, j+1), (i+1, j+1), (i+1, j)
    g, i, j = 2, 1, 3
    k = (g * 3 + i) * 5 + j
    expected = [grids[g, i, j], grids[g, i, j + 1], grids[g, i + 1, j + 1], grids[g, i + 1, j]]
    assert np.array_equal(corners[k], np.array(expected))
    # a grid alone gives its own rings, and the stack gives them one grid after another
    assert np.array_equal(np.concatenate([ring_corners(grid) for grid in grids]), corners)
    # the loop closes, and on a flat unit grid (i along x, j along y) every ring has the
    # area of its cell, turning clockwise seen from +z
    edges = np.roll(corners, -1, axis=1) - corners
    assert np.allclose(edges.sum(axis=1), 0.0)
    x, y = np.meshgrid(np.arange(3.0), np.arange(4.0), indexing="ij")
    flat = np.stack([x, y, np.zeros_like(x)], axis=-1)
    c = ring_corners(flat)
    area = 0.5 * np.cross(c[:, 2] - c[:, 0], c[:, 3] - c[:, 1])
    assert np.allclose(area, [0.0, 0.0, -1.0])
    with pytest.raises(ValueError, match="node grid"):
        ring_corners(np.zeros((4, 3)))
