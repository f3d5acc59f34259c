"""Free-wake convection on plain arrays: the wake's velocity, its speed check, the move.

The solver's step (solver/uvlm.py) computes the velocity induced at every wake node and
particle; these functions add the onset flow, hold the hub vortex on the shaft axis where
symmetry puts it, refuse a diverging wake and move the nodes and particles by explicit
Euler. They take arrays and return new ones.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SolverDivergenceError


def wake_velocity(u_nodes, u_particles, freestream, *, free_wake: bool, hold_axis: bool, node_rows_shape,
                  particle_span):
    """(velocity of the nodes (M, 3), velocity of the particles (3, N)).

    u_nodes (M, 3), u_particles (N, 3): the induced velocity; freestream (3,). Without a
    free wake everything moves with the onset flow. hold_axis: the first node of every node
    row (node_rows_shape = (blades, rows, strips + 1)) and the hub-strip particles
    (particle_span < 0) keep no lateral velocity. In axial flow of two or more blades the
    velocity on the shaft axis has no lateral part (N-fold symmetry), so the hub vortex stays
    on the axis; left to round-off, the blades' coincident hub elements orbit one another
    inside their cores at a rate ~ G / sigma^2 far above 1/dt, which explicit Euler amplifies
    by sqrt(1 + (rate dt)^2) per step (x35 at the defaults)."""
    n_part = particle_span.shape[0]
    if not free_wake:
        return (np.broadcast_to(freestream, u_nodes.shape),
                np.broadcast_to(freestream[:, None], (3, n_part)))
    vn = u_nodes + freestream
    vp = u_particles.T + freestream[:, None]
    if hold_axis:
        vn = vn.reshape(*node_rows_shape, 3)
        vn[:, :, 0, :2] = 0.0
        vn = vn.reshape(-1, 3)
        vp[:2, particle_span < 0] = 0.0
    return vn, vp


def checked_speed(vn, vp, v_ref: float, limit: float, step_index: int) -> float:
    """The wake's largest speed over v_ref; raises SolverDivergenceError above `limit`
    (or when it is not finite)."""
    vmax = 0.0
    if vn.shape[0]:
        vmax = float(np.max(np.linalg.norm(vn, axis=1)))
    if vp.shape[1]:
        vmax = max(vmax, float(np.max(np.linalg.norm(vp, axis=0))))
    if not math.isfinite(vmax) or vmax > limit * v_ref:
        raise SolverDivergenceError(step_index, "wake velocity",
                                    f"max |u| = {vmax:.4g} m/s, limit {limit} x {v_ref:.4g} m/s")
    return vmax / v_ref


def euler_move(nodes, vn, pos, vp, dt: float, step_index: int):
    """(nodes + dt vn, pos + dt vp); raises SolverDivergenceError if a particle leaves
    the finite numbers."""
    new_nodes = nodes + dt * vn
    new_pos = pos
    if pos.shape[1]:
        new_pos = np.ascontiguousarray(pos + dt * vp)
        if not np.all(np.isfinite(new_pos)):
            raise SolverDivergenceError(step_index, "particle state is not finite")
    return new_nodes, new_pos
