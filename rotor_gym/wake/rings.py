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

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .particles import ParticleArrays


def grid_geometry(nodes: np.ndarray):
    """End points of the unique segments of a ring grid of nodes (n_rows+1, n_cols+1, 3):
    (x1 (S,3), x2 (S,3)), spanwise segments first, in the order of grid_circulation. Of a
    stack of grids (..., n_rows+1, n_cols+1, 3), every grid's segments one grid after
    another."""
    return _grid_geometry(_node_grids(nodes, "grid_geometry"))


def _node_grids(nodes, who: str) -> np.ndarray:
    """A node grid (rows, columns, 3) or a stack of them as one contiguous (grids, rows, columns, 3) array."""
    nodes = np.asarray(nodes, dtype=np.float64)
    if nodes.ndim < 3 or nodes.shape[-1] != 3:
        raise ValueError(f"{who} needs a node grid (..., rows, columns, 3), got shape {nodes.shape}")
    return np.ascontiguousarray(nodes).reshape((-1,) + nodes.shape[-3:])


@njit(cache=True, nogil=True)
def _grid_geometry(grids):
    ng, nr, nc = grids.shape[0], grids.shape[1], grids.shape[2]
    per = nr * (nc - 1) + (nr - 1) * nc
    x1 = np.empty((ng * per, 3))
    x2 = np.empty((ng * per, 3))
    k = 0
    for g in range(ng):
        for m in range(nr):  # spanwise segments, node row by node row
            for j in range(nc - 1):
                for c in range(3):
                    x1[k, c] = grids[g, m, j, c]
                    x2[k, c] = grids[g, m, j + 1, c]
                k += 1
        for m in range(nr - 1):  # streamwise segments
            for j in range(nc):
                for c in range(3):
                    x1[k, c] = grids[g, m, j, c]
                    x2[k, c] = grids[g, m + 1, j, c]
                k += 1
    return x1, x2


def grid_circulation(gamma: np.ndarray) -> np.ndarray:
    """Net circulation (S,) of the unique segments of a grid of ring circulations (n_rows,
    n_cols); of a stack of grids (..., n_rows, n_cols), every grid's one after another."""
    gamma = np.asarray(gamma, dtype=np.float64)
    if gamma.ndim < 2:
        raise ValueError(f"grid_circulation needs ring circulations (..., rows, columns), got shape {gamma.shape}")
    return _grid_circulation(np.ascontiguousarray(gamma).reshape((-1,) + gamma.shape[-2:]))


@njit(cache=True, nogil=True)
def _grid_circulation(gammas):
    ng, nr, nc = gammas.shape
    per = (nr + 1) * nc + nr * (nc + 1)
    out = np.empty(ng * per)
    k = 0
    for g in range(ng):
        # spanwise segments on node row m, from (m,k) to (m,k+1): G[m,k] - G[m-1,k]
        for m in range(nr + 1):
            for j in range(nc):
                here = gammas[g, m, j] if m < nr else 0.0
                behind = gammas[g, m - 1, j] if m > 0 else 0.0
                out[k] = here - behind
                k += 1
        # streamwise segments on node column j, from (m,j) to (m+1,j): G[m,j-1] - G[m,j]
        for m in range(nr):
            for j in range(nc + 1):
                left = gammas[g, m, j - 1] if j > 0 else 0.0
                right = gammas[g, m, j] if j < nc else 0.0
                out[k] = left - right
                k += 1
    return out


def grid_segments(nodes: np.ndarray, gamma: np.ndarray):
    """Unique segments of a ring grid: (x1 (S,3), x2 (S,3), net circulation (S,))."""
    x1, x2 = grid_geometry(nodes)
    return x1, x2, grid_circulation(gamma)


def ring_corners(nodes: np.ndarray) -> np.ndarray:
    """(n_rows*n_cols, 4, 3) corners of every ring of a node grid (n_rows+1, n_cols+1, 3) in
    circulation order; of a stack of grids (..., n_rows+1, n_cols+1, 3), every grid's rings
    one grid after another."""
    return _ring_corners(_node_grids(nodes, "ring_corners"))


@njit(cache=True, nogil=True)
def _ring_corners(grids):
    ng, nr, nc = grids.shape[0], grids.shape[1] - 1, grids.shape[2] - 1
    out = np.empty((ng * max(nr, 0) * max(nc, 0), 4, 3))
    k = 0
    for g in range(ng):
        for i in range(nr):
            for j in range(nc):
                for c in range(3):
                    out[k, 0, c] = grids[g, i, j, c]
                    out[k, 1, c] = grids[g, i, j + 1, c]
                    out[k, 2, c] = grids[g, i + 1, j + 1, c]
                    out[k, 3, c] = grids[g, i + 1, j, c]
                k += 1
    return out


def convert_row(up: np.ndarray, down: np.ndarray, gamma: np.ndarray, gamma_down, gamma_up, overlap: float,
                max_sub: int = 1):
    """Turn one row of rings into particles.

    up, down: (n+1, 3) node rows (upstream = closer to the blade); gamma: (n,) ring
    circulations; gamma_down: (n,) circulations of the previously converted row behind it,
    or None if none (free edge); gamma_up: (n,) of the buffer ring that stays in front, or
    None if nothing stays (free edge).

    A ring much longer along the stream than it is wide is cut into up to `max_sub`
    sub-rings of equal circulation along the stream (their shared edges carry nothing), so
    that neighbouring particles are about as far apart along the stream as across it and
    their cores can stay small: this keeps the tip vortex, whose rings are long and narrow,
    from being smeared over a core of the size of a whole azimuth step.

    Returns positions (P, 3), strengths (P, 3), cores (P,), strip index (P,), fractional
    position of each particle from the upstream edge (P,), and the closing-filament
    circulation (n,) on the upstream edge (oriented up[k] -> up[k+1]).
    """
    n = gamma.shape[0]
    up = np.ascontiguousarray(up, dtype=np.float64)
    down = np.ascontiguousarray(down, dtype=np.float64)
    gamma = np.ascontiguousarray(gamma, dtype=np.float64)
    none = np.zeros(n)
    return _convert_row(up, down, gamma, none if gamma_down is None else np.ascontiguousarray(gamma_down, float),
                        gamma_down is not None, none if gamma_up is None else np.ascontiguousarray(gamma_up, float),
                        gamma_up is not None, float(overlap), int(max_sub))


@njit(cache=True, nogil=True)
def _norm3(x, y, z):
    # np.linalg.norm of a row: the squares summed in order, one square root
    return math.sqrt(x * x + y * y + z * z)


@njit(cache=True, nogil=True)
def _convert_row(up, down, gamma, gamma_down, has_down, gamma_up, has_up, overlap, max_sub):
    """convert_row, compiled without fast-math (each operation rounded as numpy rounds it)."""
    n = gamma.shape[0]
    side = np.empty((n, 3))
    a_up = np.empty((n, 3))
    a_down = np.empty((n, 3))
    closing = np.zeros(n)
    n_sub = np.empty(n, dtype=np.int64)
    sigma_ring = np.empty(n)
    s_left = np.empty(n)
    s_right = np.empty(n)
    for k in range(n):
        g = gamma[k]
        g_left = gamma[k - 1] if k > 0 else 0.0
        g_right = gamma[k + 1] if k < n - 1 else 0.0
        w_left = 1.0 if k == 0 else 0.5
        w_right = 1.0 if k == n - 1 else 0.5
        t_left = w_left * (g - g_left)
        t_right = w_right * (g - g_right)
        c_down = g if not has_down else 0.5 * (g - gamma_down[k])
        c_up = g if not has_up else 0.5 * (g - gamma_up[k])
        if has_up:
            closing[k] = 0.5 * (g + gamma_up[k])
        for c in range(3):
            dl_up = up[k + 1, c] - up[k, c]  # ring orientation on the upstream edge: up[k] -> up[k+1]
            dl_down = down[k, c] - down[k + 1, c]  # down[k+1] -> down[k]
            dl_right = down[k + 1, c] - up[k + 1, c]  # side k+1: up[k+1] -> down[k+1]
            dl_left = up[k, c] - down[k, c]  # side k: down[k] -> up[k]
            side[k, c] = t_left * dl_left + t_right * dl_right
            a_down[k, c] = c_down * dl_down
            a_up[k, c] = c_up * dl_up
        n_left = _norm3(up[k, 0] - down[k, 0], up[k, 1] - down[k, 1], up[k, 2] - down[k, 2])
        n_right = _norm3(down[k + 1, 0] - up[k + 1, 0], down[k + 1, 1] - up[k + 1, 1], down[k + 1, 2] - up[k + 1, 2])
        n_up = _norm3(up[k + 1, 0] - up[k, 0], up[k + 1, 1] - up[k, 1], up[k + 1, 2] - up[k, 2])
        n_down = _norm3(down[k, 0] - down[k + 1, 0], down[k, 1] - down[k + 1, 1], down[k, 2] - down[k + 1, 2])
        stream = 0.5 * (n_left + n_right)
        span = 0.5 * (n_up + n_down)
        m = math.ceil(stream / max(span, 1e-300) - 1e-9)
        m = min(max(m, 1.0), float(max_sub))
        n_sub[k] = int(m)
        sigma_ring[k] = overlap * max(stream / n_sub[k], span)
        s_left[k] = abs(t_left) * n_left
        s_right[k] = abs(t_right) * n_right

    # Across the span a particle sits at the ring's centre, except in the two end strips,
    # whose free side edge carries the whole trailing (tip, root) vortex: there it sits
    # where the two side edges' trailing strengths balance, so the tip vortex is not moved
    # inboard by half a strip.
    across = np.full(n, 0.5)
    for k in (0, n - 1):
        total = s_left[k] + s_right[k]
        if total > 0.0:
            across[k] = s_right[k] / total

    # sub-particle j of strip k sits at fraction f = (j + 1/2)/m_k from the upstream edge;
    # the first takes the upstream edge's share, the last the downstream edge's
    n_p = 0
    for k in range(n):
        n_p += n_sub[k]
    pos = np.empty((n_p, 3))
    alpha = np.empty((n_p, 3))
    sigma = np.empty(n_p)
    strip = np.empty(n_p, dtype=np.int64)
    frac = np.empty(n_p)
    i = 0
    for k in range(n):
        m = n_sub[k]
        c = across[k]
        for j in range(m):
            f = (j + 0.5) / m
            for d in range(3):
                mid_up = (1.0 - c) * up[k, d] + c * up[k + 1, d]
                mid_down = (1.0 - c) * down[k, d] + c * down[k + 1, d]
                pos[i, d] = mid_up + f * (mid_down - mid_up)
                a = side[k, d] / m
                if j == 0:
                    a = a + a_up[k, d]
                if j == m - 1:
                    a = a + a_down[k, d]
                alpha[i, d] = a
            sigma[i] = sigma_ring[k]
            strip[i] = k
            frac[i] = f
            i += 1
    return pos, alpha, sigma, strip, frac, closing


class BufferRows(NamedTuple):
    """The ring buffer of the stored blades: nodes, ring circulations, the step each row
    was shed, and the closing filaments left on the oldest row's upstream edge by the last
    conversion.

    nodes: (nw, rows, strips + 1, 3), row 0 the newest (its upstream edge is the trailing
    edge, which is not stored); gamma: (nw, rows, strips); birth: (rows,); closing_gamma,
    last_converted_gamma: (nw, strips); has_converted: whether a row has been converted
    (the closing filaments exist)."""

    nodes: np.ndarray
    gamma: np.ndarray
    birth: np.ndarray
    closing_gamma: np.ndarray
    last_converted_gamma: np.ndarray
    has_converted: bool


def shed_and_convert(rows: BufferRows, te_nodes: np.ndarray, te_gamma: np.ndarray, step: int, buffer_rows: int,
                     overlap: float, max_particles_per_ring: int, n_hub: int, history_length: int = 0, *,
                     convert: bool = True):
    """Shed a row and convert the rows older than the buffer into particles (with
    convert=False, the panel wake, drop them: a ring row is a set of closed loops).

    te_nodes: (nw, strips + 1, 3) the trailing-edge nodes after convection (the new row's
    downstream edge); te_gamma: (nw, strips) the trailing-edge rings' circulations, which
    the new row carries; step: the step at which it is shed. Returns the new BufferRows and
    a list of ParticleArrays (solver/state.py; with `history_length` past velocities, none
    known yet), one per converted row and blade, in that order. Nothing is written in
    place."""
    nodes = np.concatenate([te_nodes[:, None], rows.nodes], axis=1)
    gamma = np.concatenate([te_gamma[:, None], rows.gamma], axis=1)
    birth = np.concatenate([[step], rows.birth])
    closing = rows.closing_gamma.copy()
    last = rows.last_converted_gamma.copy()
    has_converted = rows.has_converted
    new = []
    if not convert:
        return BufferRows(nodes[:, :buffer_rows], gamma[:, :buffer_rows], birth[:buffer_rows], closing, last,
                          has_converted), new
    while gamma.shape[1] > buffer_rows:
        k = gamma.shape[1] - 1
        born_step = int(birth[k])
        for b in range(nodes.shape[0]):
            p, a, sg, strip, frac, closing[b] = convert_row(
                nodes[b, k - 1], nodes[b, k], gamma[b, k], last[b] if has_converted else None, gamma[b, k - 1],
                overlap, max_particles_per_ring)
            last[b] = gamma[b, k]
            # span tags: 0 .. n_spanwise-1 from root to tip; the hub strip is -1; the ring's
            # upstream edge left the trailing edge one step after its downstream edge
            new.append(ParticleArrays.born(p.T, a.T, sg, np.full(sg.shape[0], b, dtype=np.int32),
                                           (strip - n_hub).astype(np.int32), born_step + 1.0 - frac, history_length))
        has_converted = True
        nodes, gamma, birth = nodes[:, :k], gamma[:, :k], birth[:k]
    return BufferRows(nodes, gamma, birth, closing, last, has_converted), new
