"""The solver's state as one value: every array and number a Simulation evolves.

`Simulation.snapshot()` returns a SolverState (a deep copy) and `Simulation.restore()`
takes one back, after which the trajectory repeats exactly. Everything else in a
Simulation is configuration (rotor, settings) or a cache that restore() invalidates.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields

import numpy as np


@dataclass
class SolverState:
    step_index: int
    time_s: float
    azimuth_rad: float
    collective_deg: float
    prev_collective_deg: float
    hub_z: float
    climb_velocity_m_s: float
    freestream: np.ndarray  # (3,) uniform onset flow, ground frame
    gamma: np.ndarray  # (n_blades, N_c, N_s) bound ring circulations
    gamma_prev: np.ndarray
    wake_nodes: np.ndarray  # (n_blades, rows, strips + 1, 3) buffer-ring nodes
    wake_gamma: np.ndarray  # (n_blades, rows, strips)
    wake_birth: np.ndarray  # (rows,) step at which each buffer row was shed
    closing_gamma: np.ndarray  # (n_blades, strips) closing filaments' circulation
    last_converted_gamma: np.ndarray
    has_converted: bool
    p_pos: np.ndarray  # (3, N) particle positions
    p_alpha: np.ndarray  # (3, N) vector strengths
    p_sigma: np.ndarray  # (N,) cores
    p_blade: np.ndarray  # (N,) blade tags
    p_span: np.ndarray  # (N,) span-strip tags (-1: hub strip)
    p_birth: np.ndarray  # (N,) fractional step at which the vorticity left the blade
    p_merged: np.ndarray  # (N,) the result of merging old particles
    n_pruned: int
    n_ground_removed: int
    n_merged: int
    max_speed_over_tip: float

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    @classmethod
    def of(cls, obj) -> "SolverState":
        """A deep copy of the state held in the attributes of obj (a Simulation)."""
        return cls(**{k: copy.deepcopy(getattr(obj, k)) for k in cls.names()})

    def copy(self) -> "SolverState":
        return copy.deepcopy(self)

    def apply_to(self, obj) -> None:
        """Write a deep copy of this state into the attributes of obj."""
        for k in self.names():
            setattr(obj, k, copy.deepcopy(getattr(self, k)))

    @property
    def n_particles(self) -> int:
        return int(self.p_sigma.shape[0])
