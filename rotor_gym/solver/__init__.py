"""The unsteady vortex-lattice solver."""

from .result import SimulationResult
from .settings import SolverSettings
from .uvlm import Loads, Simulation

__all__ = ["Simulation", "SolverSettings", "SimulationResult", "Loads"]
