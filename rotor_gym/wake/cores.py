"""Growth of a vortex filament's core with wake age (physics.md sec. 2).

Squire's turbulent form of the Lamb-Oseen core, with Bhagwat & Leishman's eddy-viscosity
factor: r_c(zeta) = sqrt(r_c0^2 + 4 alpha delta nu t), t the time since the filament left
the blade, alpha = 1.25643 (r_c the radius of peak swirl), delta = 1 + a1 Gamma / nu.
"""

from __future__ import annotations

import numpy as np

from ..kernels.segments import LAMB_OSEEN_ALPHA

NU_AIR_M2_S = 1.461e-5  # kinematic viscosity of the ISA sea-level atmosphere (mu 1.789e-5 Pa s / rho 1.225 kg/m^3)


def grown_core_squared(r_c0, age_s, circulation, a1: float, nu: float = NU_AIR_M2_S):
    """The square of grown_core."""
    delta = 1.0 + a1 * np.abs(circulation) / nu
    return np.square(r_c0) + 4.0 * LAMB_OSEEN_ALPHA * delta * nu * np.maximum(age_s, 0.0)


def grown_core(r_c0, age_s, circulation, a1: float, nu: float = NU_AIR_M2_S):
    """Core radius after age_s seconds of a filament of circulation `circulation` (m^2/s)
    that started with core r_c0 (m); arrays broadcast."""
    return np.sqrt(grown_core_squared(r_c0, age_s, circulation, a1, nu))


def grown_particle_core_squared(sigma, alpha, age_s, overlap: float, a1: float, nu: float = NU_AIR_M2_S):
    """Particle cores squared grown with age by the same law: sigma (N,) the particle's core
    from its spacing (overlap x the element's length, wake/rings.py), alpha (3, N) its
    strength, age_s (N,) its age. The particle stands for a piece of vortex filament of
    length sigma / overlap, so its circulation is overlap |alpha| / sigma."""
    circulation = overlap * np.linalg.norm(alpha, axis=0) / np.maximum(sigma, 1e-300)
    return grown_core_squared(sigma, age_s, circulation, a1, nu)
