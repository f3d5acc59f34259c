"""rotor_gym: a free-wake vortex-lattice rotor solver and a Gymnasium landing environment."""

from .errors import SolverDivergenceError
from .geometry import PRESETS, FixedWing, Rotor, get_rotor
from .solver import Simulation, SimulationResult, SolverSettings

__version__ = "0.1.0"

__all__ = [
    "Rotor",
    "FixedWing",
    "PRESETS",
    "get_rotor",
    "Simulation",
    "SimulationResult",
    "SolverSettings",
    "SolverDivergenceError",
    "__version__",
]

from . import envs  # noqa: E402  (registers RotorGroundEffect-v0)
