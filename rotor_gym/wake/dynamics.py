"""Wake dynamics on plain arrays: fading with age, pruning, stretching and relaxation.

The solver's step (solver/uvlm.py) calls these with its state; each takes arrays and
numbers and returns new arrays, so they can be tested and reused apart from the step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import SolverDivergenceError
from ..kernels.particles import relax_to_vorticity, stretch_step


def fade_weights(age_steps: np.ndarray, max_age_steps: float, fade_steps: float):
    """Weights in [0, 1] of each particle as a source: 1 until fade_steps before the
    maximum wake age, then falling linearly to 0 at it, so that pruning old wake never
    jolts the loads. None when every weight is 1."""
    if fade_steps <= 0:
        return None
    w, all_one = _fade_weights(np.asarray(age_steps, dtype=np.float64), float(max_age_steps), float(fade_steps))
    return None if all_one else w


@njit(cache=True, nogil=True)
def _fade_weights(age, max_age, fade):
    # clip((max_age - age) / fade, 0, 1), rounded as numpy rounds it
    w = np.empty(age.shape[0])
    all_one = True
    for i in range(age.shape[0]):
        x = (max_age - age[i]) / fade
        x = 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)
        w[i] = x
        all_one = all_one and x == 1.0
    return w, all_one


def prune_mask(pos, sigma, age_steps, *, max_age_steps=None, max_radius=None, hub_z=0.0, max_distance=None,
               ground=False, ground_fraction=0.5):
    """(keep, below_ground) masks: the particles that stay, and those removed at the ground
    that no other rule removed.

    A particle goes when it is older than max_age_steps, farther than max_radius from the
    shaft (the z axis) or than max_distance from the rotor plane z = hub_z, or, with a
    ground, closer to it than ground_fraction of its core: with its image such a particle is a dipole of
    moment 2 z alpha that the overlapping cores cannot resolve (its strength was seen to
    grow without bound at z/R = 0.5), and one pushed through the ground by time-stepping
    error would have its image above the plane with the opposite sign.
    """
    inf = math.inf
    return _prune_mask(np.ascontiguousarray(pos, dtype=np.float64), np.ascontiguousarray(sigma, dtype=np.float64),
                       np.ascontiguousarray(age_steps, dtype=np.float64),
                       inf if max_age_steps is None else float(max_age_steps),
                       inf if max_radius is None else float(max_radius), float(hub_z),
                       inf if max_distance is None else float(max_distance), bool(ground), float(ground_fraction))


@njit(cache=True, nogil=True)
def _prune_mask(pos, sigma, age, max_age, max_radius, hub_z, max_distance, ground, ground_fraction):
    n = sigma.shape[0]
    keep = np.empty(n, np.bool_)
    below = np.zeros(n, np.bool_)
    for i in range(n):
        k = (age[i] <= max_age and math.hypot(pos[0, i], pos[1, i]) <= max_radius
             and abs(pos[2, i] - hub_z) <= max_distance)
        if ground and k and pos[2, i] <= ground_fraction * sigma[i]:
            below[i] = True  # counted apart: those no other rule removed
            k = False
        keep[i] = k
    return keep, below


RELAXATION_REFERENCE_DEG = 10.0  # `relaxation` is the fraction relaxed per 10 deg of rotation


def relaxation_per_step(relaxation: float, dt: float, omega: float) -> float:
    """The fraction of one time step from `relaxation`, the fraction per 10 deg of rotation:
    1 - (1 - relaxation)^(Omega dt / 10 deg), a rate per unit time (relaxing twice at
    5 deg is relaxing once at 10 deg). Without rotation (a fixed wing) it is per step."""
    if omega <= 0.0 or relaxation <= 0.0:
        return relaxation
    if relaxation >= 1.0:
        return 1.0
    steps = omega * dt / np.radians(RELAXATION_REFERENCE_DEG)
    return float(-np.expm1(steps * np.log1p(-relaxation)))


def self_gradient(alpha, sigma2):
    """(9, N) velocity gradient of each particle at its own centre, -q(0)/(4 pi) eps . alpha
    with q(0) = 5/(2 sigma^3) (physics.md sec. 3): a pure rotation about alpha, which adds
    nothing to the stretching rate but enters the Cayley map's matrix, where it damps the
    increment across alpha. The solver keeps it: left out (the Cayley map of grad minus
    this), the 8 deg run at the defaults diverged at step 712 (docs/wake.md)."""
    c = -5.0 / (8.0 * np.pi * sigma2 * np.sqrt(sigma2))
    ax, ay, az = c * alpha
    g = np.zeros((9, alpha.shape[1]))
    g[1], g[2], g[3], g[5], g[6], g[7] = az, -ay, -az, ax, ay, -ax  # g[3 i + j] = c eps_ijm alpha_m
    return g


def stretch_and_relax(alpha, grad, dt, scheme: str, relaxation: float, step_index: int,
                      relaxation_scheme: str = "projection", own_gradient=None):
    """Strengths after one step of vortex stretching (Cayley map of the frozen gradient,
    kernels/particles.stretch_step) and Pedrizzetti relaxation towards the local vorticity.

    grad: (9, N) velocity gradient at the particles, each particle's own term included
    (see self_gradient); relaxation: the fraction of this step (relaxation_per_step);
    relaxation_scheme: kernels/particles.relax_to_vorticity; own_gradient: (9, N) the
    particles' own terms (self_gradient) to leave out of the stretching step, or None to
    keep them in it. The relaxation's local vorticity is grad's, own terms included."""
    if scheme != "none":
        stretch_grad = grad if own_gradient is None else np.ascontiguousarray(grad - own_gradient)
        try:
            alpha = stretch_step(alpha, stretch_grad, dt, scheme)
        except np.linalg.LinAlgError as exc:  # a gradient of 2/dt: the wake has blown up
            raise SolverDivergenceError(step_index, "particle stretching", str(exc)) from exc
    if relaxation > 0.0:
        alpha = np.ascontiguousarray(relax_to_vorticity(alpha, grad, relaxation, relaxation_scheme))
    if not np.all(np.isfinite(alpha)):
        raise SolverDivergenceError(step_index, "particle state is not finite")
    return alpha


def prune(particles, age_steps, sigma=None, **rules):
    """(the particles that stay, the number removed, the number of those removed at the
    ground): prune_mask(particles.pos, sigma, age_steps, **rules) applied to a
    ParticleArrays (sigma: the cores the flow sees, by default particles.sigma)."""
    keep, below = prune_mask(particles.pos, particles.sigma if sigma is None else sigma, age_steps, **rules)
    dropped = int(np.count_nonzero(~keep))
    return (particles.select(keep) if dropped else particles), dropped, int(np.count_nonzero(below))
