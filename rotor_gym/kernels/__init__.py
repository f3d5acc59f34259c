"""numba kernels: vortex segments with cores, vortex particles, ground images."""

from .particles import particles_on_points, plain_soa_velocity_gradient, stretching_rate
from .segments import (
    CORE_LAMB_OSEEN,
    CORE_SINGULAR,
    CORE_VATISTAS,
    core_code,
    ring_normal_influence,
    segments_on_points,
)

__all__ = [
    "particles_on_points",
    "plain_soa_velocity_gradient",
    "stretching_rate",
    "segments_on_points",
    "ring_normal_influence",
    "core_code",
    "CORE_SINGULAR",
    "CORE_LAMB_OSEEN",
    "CORE_VATISTAS",
]
