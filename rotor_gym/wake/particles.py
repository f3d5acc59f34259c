"""The wake's particles as one value of parallel arrays (solver/state.py stores them as
the SolverState's p_* fields)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class ParticleArrays(NamedTuple):
    """The wake's particles, stored blade(s) only: positions and strengths (3, N), cores,
    blade and span-strip tags (-1: hub strip), the fractional step at which the vorticity
    left the blade, whether each is the result of merging old particles, and for the
    multistep integrators the velocities of the h previous steps (h, 3, N), newest first,
    and how many of them each particle has (N,)."""

    pos: np.ndarray
    alpha: np.ndarray
    sigma: np.ndarray
    blade: np.ndarray
    span: np.ndarray
    birth: np.ndarray
    merged: np.ndarray
    u_history: np.ndarray
    history_steps: np.ndarray

    @classmethod
    def born(cls, pos, alpha, sigma, blade, span, birth, history_length: int) -> "ParticleArrays":
        """New particles: not merged, no velocity history yet."""
        n = sigma.shape[0]
        return cls(pos, alpha, sigma, blade, span, birth, np.zeros(n, dtype=bool),
                   np.zeros((history_length, 3, n)), np.zeros(n, dtype=np.int32))

    @classmethod
    def empty(cls, history_length: int = 0) -> "ParticleArrays":
        return cls.born(np.zeros((3, 0)), np.zeros((3, 0)), np.zeros(0), np.zeros(0, dtype=np.int32),
                        np.zeros(0, dtype=np.int32), np.zeros(0), history_length)

    def select(self, keep: np.ndarray) -> "ParticleArrays":
        """The particles where keep (a boolean mask) is True, in their order."""
        return ParticleArrays(*(np.compress(keep, a, axis=-1) for a in self))

    def append(self, others) -> "ParticleArrays":
        """These particles followed by those of each ParticleArrays in `others`."""
        parts = [self, *others]
        return ParticleArrays(*(np.ascontiguousarray(np.concatenate([p[i] for p in parts], axis=-1))
                                for i in range(len(self))))
