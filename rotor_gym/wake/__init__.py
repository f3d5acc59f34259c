"""Wake representations: vortex-ring buffer rows and vortex particles."""

from .rings import convert_row, grid_segments, ring_corners

__all__ = ["convert_row", "grid_segments", "ring_corners"]
