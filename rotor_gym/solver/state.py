"""The solver's state as one value: every array and number a Simulation evolves.

The step is a function of it: `Simulation.advance(state)` returns a new SolverState (and
the loads) and leaves its argument untouched, so a state can be kept, stepped twice or
sent to another process. `Simulation.state` is the current one; `snapshot()` is a copy of
it and `restore()` takes one back, after which the trajectory repeats exactly. Everything
else in a Simulation is configuration (rotor, settings) or a cache that depends on the
configuration and the state alone (the lattice, the factored influence matrix).

The dataclass is frozen: a state is changed only by building a new one (`replace`), and
the arrays of a state that the step returns are never written by a later step.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields

import numpy as np

from ..wake.particles import ParticleArrays


_PARTICLE_FIELDS = {f"p_{name}": name for name in ParticleArrays._fields}


@dataclass(frozen=True)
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
    p_u_history: np.ndarray  # (h, 3, N) velocities of the h previous steps (multistep integrators)
    p_history_steps: np.ndarray  # (N,) how many of them each particle has
    wake_node_history: np.ndarray  # (h, n_blades, rows, strips + 1, 3) the same for the buffer nodes
    n_pruned: int
    n_ground_removed: int
    n_merged: int
    max_speed_over_tip: float

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def copy(self) -> "SolverState":
        return copy.deepcopy(self)

    def replace(self, **changes) -> "SolverState":
        """A new state with the given fields changed (the others shared with this one).

        A shallow copy with the fields set: dataclasses.replace runs __init__ over every
        field, which cost the environment's step 0.4 ms (four calls a step)."""
        unknown = set(changes) - _FIELD_NAMES
        if unknown:
            raise TypeError(f"SolverState has no field(s) {sorted(unknown)}")
        new = copy.copy(self)
        for k, v in changes.items():
            object.__setattr__(new, k, v)
        return new

    @property
    def particles(self) -> ParticleArrays:
        return ParticleArrays(*(getattr(self, f) for f in _PARTICLE_FIELDS))

    def with_particles(self, p: ParticleArrays, **changes) -> "SolverState":
        return self.replace(**{f: getattr(p, name) for f, name in _PARTICLE_FIELDS.items()}, **changes)

    @property
    def n_particles(self) -> int:
        """Stored particles (with blade symmetry, those of blade 0 alone)."""
        return int(self.p_sigma.shape[0])


_FIELD_NAMES = frozenset(SolverState.names())
