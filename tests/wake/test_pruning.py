"""Pruning rules (wake/dynamics.prune_mask) and the particle arrays' selection."""

import numpy as np
import pytest

from rotor_gym.wake.dynamics import prune, prune_mask
from rotor_gym.wake.particles import ParticleArrays


def _particles():
    # one particle for each rule, and one that every rule keeps
    pos = np.array([[0.5, 0.0, 1.0],    # kept
                    [0.5, 0.0, 1.0],    # too old
                    [3.0, 2.5, 1.0],    # beyond the radius (hypot 3.9)
                    [0.5, 0.0, -9.5],   # too far below the rotor plane (hub at 1)
                    [0.5, 0.0, 0.04],   # at the ground: z below half its core
                    [0.5, 0.0, 0.06]]).T  # above that
    sigma = np.full(6, 0.1)
    age = np.array([10.0, 101.0, 10.0, 10.0, 10.0, 10.0])
    return pos, sigma, age


def test_each_rule_removes_its_particle_and_the_ground_counts_apart():
    pos, sigma, age = _particles()
    rules = dict(max_age_steps=100, max_radius=3.0, hub_z=1.0, max_distance=10.0, ground=True, ground_fraction=0.5)
    keep, below = prune_mask(pos, sigma, age, **rules)
    assert keep.tolist() == [True, False, False, False, False, True]
    assert below.tolist() == [False, False, False, False, True, False]
    keep, below = prune_mask(pos, sigma, age, **{**rules, "ground": False})
    assert keep.tolist() == [True, False, False, False, True, True] and not below.any()
    keep, _ = prune_mask(pos, sigma, age)  # no rules: everything stays
    assert keep.all()
    # a particle at the ground that is also too old is counted as too old, not at the ground
    keep, below = prune_mask(pos[:, [4]], sigma[:1], np.array([200.0]), **rules)
    assert not keep[0] and not below[0]


def test_prune_keeps_the_order_and_every_array_of_the_survivors():
    pos, sigma, age = _particles()
    rng = np.random.default_rng(0)
    p = ParticleArrays(pos, rng.normal(size=(3, 6)), sigma, np.arange(6, dtype=np.int32),
                       np.arange(6, dtype=np.int32) - 1, rng.uniform(size=6), np.array([0, 1, 0, 1, 0, 1], bool),
                       rng.normal(size=(2, 3, 6)), np.array([0, 1, 2, 0, 1, 2], np.int32))
    kept, dropped, below = prune(p, age, max_age_steps=100, max_radius=3.0, hub_z=1.0, max_distance=10.0,
                                 ground=True)
    assert (dropped, below) == (4, 1)
    for a, b in zip(kept, p):
        assert a.dtype == b.dtype
        assert np.array_equal(a, b[..., [0, 5]])
    with pytest.raises(ValueError, match="mask of 6 particles"):
        p.select(np.ones(5, bool))
