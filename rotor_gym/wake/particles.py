"""The wake's particles as one value of parallel arrays (solver/state.py stores them as
the SolverState's p_* fields)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit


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
        keep = np.asarray(keep, dtype=np.bool_)
        if keep.shape != self.sigma.shape:
            raise ValueError(f"keep must be a mask of {self.sigma.shape[0]} particles, got shape {keep.shape}")
        return ParticleArrays(*_select(keep, *(np.ascontiguousarray(a) for a in self)))

    def append(self, others) -> "ParticleArrays":
        """These particles followed by those of each ParticleArrays in `others`."""
        parts = [self, *others]
        return ParticleArrays(*(np.ascontiguousarray(np.concatenate([p[i] for p in parts], axis=-1))
                                for i in range(len(self))))


@njit(cache=True, nogil=True)
def _select(keep, pos, alpha, sigma, blade, span, birth, merged, u_history, history_steps):
    """Every array's entries (along its last axis) where keep is True, in their order."""
    n = np.count_nonzero(keep)
    h = u_history.shape[0]
    out = (np.empty((3, n), pos.dtype), np.empty((3, n), alpha.dtype), np.empty(n, sigma.dtype),
           np.empty(n, blade.dtype), np.empty(n, span.dtype), np.empty(n, birth.dtype), np.empty(n, merged.dtype),
           np.empty((h, 3, n), u_history.dtype), np.empty(n, history_steps.dtype))
    k = 0
    for i in range(keep.shape[0]):
        if not keep[i]:
            continue
        for c in range(3):
            out[0][c, k] = pos[c, i]
            out[1][c, k] = alpha[c, i]
            for j in range(h):
                out[7][j, c, k] = u_history[j, c, i]
        out[2][k] = sigma[i]
        out[3][k] = blade[i]
        out[4][k] = span[i]
        out[5][k] = birth[i]
        out[6][k] = merged[i]
        out[8][k] = history_steps[i]
        k += 1
    return out
