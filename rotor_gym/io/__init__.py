"""Output: VTK files for ParaView."""

from .vtk import write_vtk

__all__ = ["write_vtk"]
