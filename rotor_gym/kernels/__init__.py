"""numba kernels: vortex segments with cores, vortex particles, ground images."""

from ._jit import n_threads, set_threads

from .particles import particles_on_points, particles_on_targets, stretching_rate, with_images
from .segments import (
    CORE_LAMB_OSEEN,
    CORE_SINGULAR,
    CORE_VATISTAS,
    core_code,
    ring_normal_influence,
    segments_on_points,
    segments_on_targets,
)

__all__ = [
    "n_threads",
    "set_threads",
    "particles_on_points",
    "particles_on_targets",
    "with_images",
    "stretching_rate",
    "segments_on_points",
    "segments_on_targets",
    "ring_normal_influence",
    "core_code",
    "CORE_SINGULAR",
    "CORE_LAMB_OSEEN",
    "CORE_VATISTAS",
]
