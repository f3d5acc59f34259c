"""Free-wake convection on plain arrays: the wake's velocity, its speed check, the move.

The solver's step (solver/uvlm.py) computes the velocity induced at every wake node and
particle; these functions add the onset flow, hold the hub vortex on the shaft axis where
symmetry puts it, refuse a diverging wake and move the nodes and particles by explicit
Euler, Adams-Bashforth, or an Adams-Bashforth-Moulton predictor-corrector. They take
arrays and return new ones.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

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
    vmax = _largest_norm(np.ascontiguousarray(vn, dtype=np.float64).reshape(-1, 3),
                         np.ascontiguousarray(vp, dtype=np.float64).reshape(3, -1))
    if not math.isfinite(vmax) or vmax > limit * v_ref:
        raise SolverDivergenceError(step_index, "wake velocity",
                                    f"max |u| = {vmax:.4g} m/s, limit {limit} x {v_ref:.4g} m/s")
    return vmax / v_ref


@njit(cache=True, nogil=True)
def _largest_norm(rows, columns):
    """The largest Euclidean norm of the rows (M, 3) and columns (3, N), each norm rounded as
    np.linalg.norm rounds it ((x^2 + y^2) + z^2); NaN if any is NaN."""
    vmax = 0.0
    for i in range(rows.shape[0]):
        v = math.sqrt((rows[i, 0] * rows[i, 0] + rows[i, 1] * rows[i, 1]) + rows[i, 2] * rows[i, 2])
        if v != v:
            return v
        vmax = max(vmax, v)
    for i in range(columns.shape[1]):
        v = math.sqrt((columns[0, i] * columns[0, i] + columns[1, i] * columns[1, i]) + columns[2, i] * columns[2, i])
        if v != v:
            return v
        vmax = max(vmax, v)
    return vmax


def displaced(nodes, vn, pos, vp, dt: float, step_index: int):
    """(nodes + dt vn, pos + dt vp): with the velocities now, an explicit Euler step, with
    adams_bashforth_velocity's, a multistep one. Raises SolverDivergenceError if a particle
    leaves the finite numbers."""
    new_nodes = nodes + dt * vn
    new_pos = pos
    if pos.shape[1]:
        new_pos = np.ascontiguousarray(pos + dt * vp)
        if not np.all(np.isfinite(new_pos)):
            raise SolverDivergenceError(step_index, "particle state is not finite")
    return new_nodes, new_pos


# Multistep integrators of the wake's positions, dx/dt = u(x, t) (Hairer, Norsett & Wanner,
# Solving ODEs I, sec. III.1). Adams-Bashforth of order p: the weights of u_n, u_{n-1}, ... in
# x_{n+1} = x_n + dt sum_j c_j u_{n-j} (order 1 is explicit Euler). Adams-Moulton of order p:
# the weights of u_{n+1}, u_n, u_{n-1}, ... in the same sum, u_{n+1} the velocity at the
# predicted position. 'abm' is the predictor-corrector in PECE form: Adams-Bashforth 3
# predicts, the flow is evaluated once more at the predicted wake, Adams-Moulton 3 corrects;
# the velocity kept in the history is the one evaluated at the start of each step.
INTEGRATORS = {"euler": 1, "ab2": 2, "ab3": 3, "abm": 3}
PREDICTOR_CORRECTOR = frozenset({"abm"})
ADAMS_BASHFORTH = {1: (1.0,), 2: (1.5, -0.5), 3: (23.0 / 12.0, -16.0 / 12.0, 5.0 / 12.0)}
ADAMS_MOULTON = {2: (0.5, 0.5), 3: (5.0 / 12.0, 8.0 / 12.0, -1.0 / 12.0)}


def adams_bashforth_velocity(u, history, steps, order: int):
    """The velocity that moves each element this step: sum_j c_j u_{n-j}.

    u: the velocity now, elements along its last axis (nodes as (3, M), particles (3, N));
    history: (h, *u.shape) the velocities of the h previous steps, newest first; steps:
    (N,) how many of them each element has (an element born k steps ago has k). Each
    element takes the highest order up to `order` that its history allows, so a new
    element starts with an Euler step, then Adams-Bashforth 2, ... . With order 1, or no
    history at all, u itself is returned."""
    if order <= 1 or history.shape[0] == 0:
        return u
    k = np.minimum(steps, min(order - 1, history.shape[0]))
    out = u.copy()
    for m in range(1, int(k.max(initial=0)) + 1):
        c = ADAMS_BASHFORTH[m + 1]
        v = c[0] * u
        for j in range(1, m + 1):
            v = v + c[j] * history[j - 1]
        sel = k == m
        out[..., sel] = v[..., sel]
    return out


def adams_moulton_velocity(u_pred, u, history, steps, order: int):
    """The corrector's velocity, c_0 u_pred + c_1 u + sum_{j>=2} c_j u_{n-j+1}.

    u_pred: the velocity at the predicted positions; u: the velocity now; history and steps
    as in adams_bashforth_velocity. Each element takes the highest order up to `order` that
    its history allows: a new element corrects with the trapezoidal rule (order 2), one
    with one past velocity with Adams-Moulton 3."""
    if order < 2:
        raise ValueError(f"order must be at least 2 for a corrector, got {order}")
    kmax = min(order - 2, history.shape[0])
    k = np.minimum(steps, kmax)
    out = np.empty_like(u)
    for m in range(0, int(k.max(initial=0)) + 1):
        c = ADAMS_MOULTON[m + 2]
        v = c[0] * u_pred + c[1] * u
        for j in range(2, m + 2):
            v = v + c[j] * history[j - 2]
        sel = k == m
        out[..., sel] = v[..., sel]
    return out


def pushed_history(u, history, keep: int):
    """The history after this step: u first, then the newest keep - 1 of the old one."""
    if keep == 0:
        return history[:0]
    return np.concatenate([np.asarray(u)[None], history[:keep - 1]], axis=0)
