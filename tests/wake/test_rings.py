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


def test_grid_segments_conserve_circulation_at_every_node_and_stack_grid_after_grid():
    """The net circulation of a ring grid's unique segments: at every node what flows in
    flows out (vortex lines do not end, Helmholtz), and a stack of grids gives each grid's
    segments one grid after another."""
    from rotor_gym.wake.rings import grid_circulation, grid_geometry

    rng = np.random.default_rng(6)
    nodes = rng.normal(size=(2, 5, 4, 3))
    gamma = rng.normal(size=(2, 4, 3))
    x1, x2 = grid_geometry(nodes)
    g = grid_circulation(gamma)
    assert x1.shape == x2.shape == (g.shape[0], 3)
    singles = [grid_geometry(n) for n in nodes]
    assert np.array_equal(x1, np.concatenate([s[0] for s in singles]))
    assert np.array_equal(x2, np.concatenate([s[1] for s in singles]))
    assert np.array_equal(g, np.concatenate([grid_circulation(gb) for gb in gamma]))
    for b in range(2):
        per = g.shape[0] // 2
        seg1, seg2, gs = x1[b * per:(b + 1) * per], x2[b * per:(b + 1) * per], g[b * per:(b + 1) * per]
        for node in nodes[b].reshape(-1, 3):
            out = np.sum(gs[np.all(seg1 == node, axis=1)])
            into = np.sum(gs[np.all(seg2 == node, axis=1)])
            assert abs(out - into) < 1e-12
        # the same segments as the rings' own edges, each ring's circulation on its loop
        loops = ring_corners(nodes[b])
        total = np.zeros(3)
        for ring, gr in zip(loops, gamma[b].ravel()):
            total += gr * np.cross(ring[0], ring[1]) + gr * np.cross(ring[1], ring[2])
            total += gr * np.cross(ring[2], ring[3]) + gr * np.cross(ring[3], ring[0])
        np.testing.assert_allclose(np.sum(gs[:, None] * np.cross(seg1, seg2), axis=0), total, atol=1e-12)
