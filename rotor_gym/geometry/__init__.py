"""Rotor and wing geometry, presets and the vortex-ring lattice."""

from .lattice import LocalLattice, build_local_lattice
from .presets import PRESETS, get_rotor
from .rotor import FixedWing, Rotor, span_fractions

__all__ = ["Rotor", "FixedWing", "PRESETS", "get_rotor", "LocalLattice", "build_local_lattice", "span_fractions"]
