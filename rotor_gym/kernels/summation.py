"""The particle sums, by direct summation or by the fast multipole method (kernels/tree.py),
chosen by size.

The direct sum costs M N interactions for M targets and N sources; the tree about
(M + N) times a constant that depends on the expansion order. Measured on this project's
2-core AMD EPYC (AVX2), idle, on 2026-12-17 (`rotor_gym.bench.tree_timing`: velocity and
gradient, order 7, theta 0.5, the near field in float32, particles on vortex rings, M = N,
medians of five to nine interleaved pairs): the tree takes 1.6x the direct time at N = 1000, 1.3x at
1240, 0.84x at 1480 and 2000, 0.63x at 3000, 0.43x at 5000, 0.28x at 10 000 and 0.10x at
50 000. "auto" uses it from TREE_MIN_WORK = 2e6 interactions (M = N = 1400, between the
measured 1240 and 1480) and TREE_MIN_SOURCES = 1000 sources on, for float64 particles (the
float32 presets' wakes are below the crossover).
"""

from __future__ import annotations

import numpy as np

from ._jit import PendingBlocks
from .particles import particles_on_targets, start_particles_on_targets
from .tree import DEFAULT_NEAR_PRECISION, DEFAULT_ORDER, DEFAULT_THETA, tree_on_targets

SUMMATIONS = ("auto", "direct", "tree")
TREE_MIN_WORK = 2_000_000
TREE_MIN_SOURCES = 1000


def uses_tree(summation: str, precision: str, n_targets: int, n_sources: int) -> bool:
    """Whether particle_sum takes the tree for this many targets and (velocity) sources."""
    if summation not in SUMMATIONS:
        raise ValueError(f"particle_summation must be one of {list(SUMMATIONS)}, got {summation!r}")
    if summation == "tree":
        return n_sources > 0 and n_targets > 0
    return (summation == "auto" and precision == "float64" and n_sources >= TREE_MIN_SOURCES
            and n_targets * n_sources >= TREE_MIN_WORK)


def particle_sum(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, *, precision: str = "float64",
                 summation: str = "auto", order: int = DEFAULT_ORDER, theta: float = DEFAULT_THETA,
                 near_precision: str = DEFAULT_NEAR_PRECISION) -> bool:
    """particles_on_targets (same arguments and meaning), by the tree when uses_tree() says
    so: sources 0..n_vel-1 through the tree (velocity at every target, gradient at targets
    grad_from..), sources n_vel.. (gradient only) directly. The tree's expansions compute in
    float64, its near field in near_precision. Returns whether the tree was used."""
    m = tpos.shape[1]
    if not uses_tree(summation, precision, m, int(n_vel)):
        particles_on_targets(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision)
        return False
    tree_on_targets(tpos, tsig2, spos[:, :n_vel], salpha[:, :n_vel], ssig2[:n_vel], grad_from, u_out, g_out,
                    order=order, theta=theta, near_precision=near_precision)
    if spos.shape[1] > n_vel and grad_from < m:
        particles_on_targets(np.ascontiguousarray(tpos[:, grad_from:]), np.ascontiguousarray(tsig2[grad_from:]),
                             np.ascontiguousarray(spos[:, n_vel:]), np.ascontiguousarray(salpha[:, n_vel:]),
                             np.ascontiguousarray(ssig2[n_vel:]), 0, 0, np.zeros((3, m - grad_from)), g_out,
                             precision)
    return True


def start_particle_sum(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, *, first_targets: int = 0,
                       balance=None, precision: str = "float64", summation: str = "auto", order: int = DEFAULT_ORDER,
                       theta: float = DEFAULT_THETA, near_precision: str = DEFAULT_NEAR_PRECISION) -> PendingBlocks:
    """particle_sum begun (start_particles_on_targets): targets 0..first_targets-1 are done on
    return, the rest once the returned job's finish() returns. By the tree the whole sum is
    done on return (finish() then has nothing left to do)."""
    m = tpos.shape[1]
    if not uses_tree(summation, precision, m, int(n_vel)):
        return start_particles_on_targets(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision,
                                          first_targets=first_targets, balance=balance)
    particle_sum(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision=precision,
                 summation=summation, order=order, theta=theta, near_precision=near_precision)
    return PendingBlocks(None, (), 0, 0, None)
