"""Vortex-ring grids (bound lattice and wake buffer) and their conversion into particles.

A grid of nodes (n_rows+1, n_cols+1, 3) with ring circulations (n_rows, n_cols) is turned
into its unique straight segments, each with the net circulation of the rings that share
it (Katz & Plotkin sec. 12.3). Ring (m, k) runs (m,k) -> (m,k+1) -> (m+1,k+1) -> (m+1,k).

Ring -> particle conversion (physics.md sec. 4), one particle per ring at its centroid.
The particle carries the ring's share of the net vector strength of its four edges,
    a = sum_edges w_e (G - G_neighbour(e)) dl_e,
with w_e = 1 on a free edge (span ends, the very first shed row's downstream edge) and
w_e = 1/2 on an edge shared with another ring that is, or will become, a particle, so that
the two sides of every shared edge add up to its full net strength. The upstream edge of
the converted row is shared with the oldest ring that stays in the buffer (a filament of
circulation G_up on that edge); the half of the edge strength that the particles do not
yet carry, (G + G_up)/2 along the converted ring's own orientation, is kept as a closing
filament on that edge until the next row converts. Vorticity is therefore conserved at
every step, and a closed row converted alone sums to zero: tests/wake/test_conversion.py.

Particle cores overlap: sigma = overlap * max(streamwise length, spanwise width) of the
ring, the two spacings between neighbouring particles (physics.md sec. 3).
"""

from __future__ import annotations

import numpy as np


def grid_segments(nodes: np.ndarray, gamma: np.ndarray):
    """Unique segments of a ring grid: (x1 (S,3), x2 (S,3), net circulation (S,))."""
    nr, nc = gamma.shape
    g = np.zeros((nr + 2, nc + 2))
    g[1:-1, 1:-1] = gamma
    # spanwise segments on node row m, from (m,k) to (m,k+1): G[m,k] - G[m-1,k]
    span_net = g[1:, 1:-1] - g[:-1, 1:-1]  # (nr+1, nc)
    sx1 = nodes[:, :-1].reshape(-1, 3)
    sx2 = nodes[:, 1:].reshape(-1, 3)
    # streamwise segments on node column k, from (m,k) to (m+1,k): G[m,k-1] - G[m,k]
    stream_net = g[1:-1, :-1] - g[1:-1, 1:]  # (nr, nc+1)
    tx1 = nodes[:-1, :].reshape(-1, 3)
    tx2 = nodes[1:, :].reshape(-1, 3)
    x1 = np.concatenate([sx1, tx1])
    x2 = np.concatenate([sx2, tx2])
    net = np.concatenate([span_net.ravel(), stream_net.ravel()])
    return x1, x2, net


def ring_corners(nodes: np.ndarray) -> np.ndarray:
    """(n_rows*n_cols, 4, 3) corners of every ring in circulation order."""
    a = nodes[:-1, :-1]
    b = nodes[:-1, 1:]
    c = nodes[1:, 1:]
    d = nodes[1:, :-1]
    return np.stack([a, b, c, d], axis=2).reshape(-1, 4, 3)


def convert_row(up: np.ndarray, down: np.ndarray, gamma: np.ndarray, gamma_down, gamma_up, overlap: float):
    """Turn one row of rings into particles.

    up, down: (n+1, 3) node rows (upstream = closer to the blade); gamma: (n,) ring
    circulations; gamma_down: (n,) circulations of the previously converted row behind it,
    or None if none (free edge); gamma_up: (n,) of the buffer ring that stays in front, or
    None if nothing stays (free edge).

    Returns positions (n, 3), strengths (n, 3), cores (n,), and the closing-filament
    circulation (n,) on the upstream edge (oriented up[k] -> up[k+1]).
    """
    n = gamma.shape[0]
    dl_up = up[1:] - up[:-1]  # ring orientation on the upstream edge: up[k] -> up[k+1]
    dl_down = down[:-1] - down[1:]  # down[k+1] -> down[k]
    dl_right = down[1:] - up[1:]  # side k+1: up[k+1] -> down[k+1]
    dl_left = up[:-1] - down[:-1]  # side k: down[k] -> up[k]

    g_left = np.concatenate([[0.0], gamma[:-1]])
    g_right = np.concatenate([gamma[1:], [0.0]])
    w_left = np.full(n, 0.5)
    w_right = np.full(n, 0.5)
    w_left[0] = 1.0
    w_right[-1] = 1.0
    alpha = (w_left * (gamma - g_left))[:, None] * dl_left + (w_right * (gamma - g_right))[:, None] * dl_right
    if gamma_down is None:
        alpha += gamma[:, None] * dl_down
    else:
        alpha += (0.5 * (gamma - gamma_down))[:, None] * dl_down
    if gamma_up is None:
        alpha += gamma[:, None] * dl_up
        closing = np.zeros(n)
    else:
        alpha += (0.5 * (gamma - gamma_up))[:, None] * dl_up
        closing = 0.5 * (gamma + gamma_up)

    centroid = 0.25 * (up[:-1] + up[1:] + down[:-1] + down[1:])
    stream = 0.5 * (np.linalg.norm(dl_left, axis=1) + np.linalg.norm(dl_right, axis=1))
    span = 0.5 * (np.linalg.norm(dl_up, axis=1) + np.linalg.norm(dl_down, axis=1))
    sigma = overlap * np.maximum(stream, span)
    return centroid, alpha, sigma, closing
