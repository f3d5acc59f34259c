"""rotor_gym: a free-wake vortex-lattice rotor solver and a Gymnasium landing environment."""

import os as _os

import numba as _numba

# Vector environments fork worker processes; GNU OpenMP, numba's first choice of threading
# layer on Linux, aborts in a forked child. Prefer the fork-safe layers unless the user chose.
if "NUMBA_THREADING_LAYER" not in _os.environ:
    _numba.config.THREADING_LAYER_PRIORITY = ["tbb", "workqueue", "omp"]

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
