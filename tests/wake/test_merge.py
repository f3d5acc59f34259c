"""Merging old particles (rotor_gym/wake/merge.py): what it conserves, and that the solver uses it."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.wake.particles import ParticleArrays
from rotor_gym.wake.merge import merge_particles


def _particles(n, seed=0):
    rng = np.random.default_rng(seed)
    pos = rng.normal(size=(3, n))
    alpha = rng.normal(size=(3, n))
    sigma = rng.uniform(0.05, 0.2, n)
    birth = rng.uniform(0.0, 40.0, n)
    blade = rng.integers(0, 2, n).astype(np.int32)
    span = rng.integers(0, 3, n).astype(np.int32)
    return ParticleArrays.born(pos, alpha, sigma, blade, span, birth, 1)._replace(history_steps=np.ones(n, dtype=np.int32))


def test_merging_conserves_total_strength_and_the_centre_of_vorticity():
    p = _particles(400)
    pos, alpha, sigma, birth, blade, span = p.pos, p.alpha, p.sigma, p.birth, p.blade, p.span
    out, removed = merge_particles(60, 12, 1.0, 4, p)
    p2, a2, s2, bl2, sp2, m2 = out.pos, out.alpha, out.sigma, out.blade, out.span, out.merged
    assert removed > 100 and p2.shape[1] == 400 - removed
    np.testing.assert_allclose(a2.sum(axis=1), alpha.sum(axis=1), rtol=0, atol=1e-12)
    # per group: the merged particle sits at the |alpha|-weighted centre of its members
    group = np.floor(birth / 4).astype(int)
    ready = 60 - (group + 1) * 4 >= 12
    for g, b, s in {(g, b, s) for g, b, s in zip(group[ready], blade[ready], span[ready])}:
        members = ready & (group == g) & (blade == b) & (span == s)
        w = np.linalg.norm(alpha[:, members], axis=0)
        centre = (pos[:, members] * w).sum(axis=1) / w.sum()
        hit = np.nonzero(m2 & (bl2 == b) & (sp2 == s) & np.all(np.isclose(p2, centre[:, None], atol=1e-12), axis=0))[0]
        assert hit.size == 1
        # the core is the group's second moment: sum w (sigma^2 + |x - centre|^2), w = |alpha|/sum|alpha|
        d2 = np.sum((pos[:, members] - centre[:, None]) ** 2, axis=0)
        assert s2[hit[0]] ** 2 == pytest.approx(np.sum(w * (sigma[members] ** 2 + d2)) / w.sum(), rel=1e-12)
    # particles not ready are untouched and in their order, with their velocity history;
    # a merged particle is a new element for the multistep integrators
    np.testing.assert_array_equal(p2[:, ~m2], pos[:, ~ready])
    assert np.all(out.history_steps[~m2] == 1) and np.all(out.history_steps[m2] == 0)


def test_nothing_merges_before_its_age_and_merged_particles_stay():
    p = _particles(50)
    out, removed = merge_particles(0, 12, 1.0, 4, p)
    assert removed == 0 and out is p
    out, removed = merge_particles(1000, 12, 1.0, 4, p._replace(merged=np.ones(50, dtype=bool)))
    assert removed == 0


def test_inboard_strips_merge_at_their_own_age_and_the_tip_strip_at_its():
    # strips 0, 1 inboard and 2 the tip strip; at step 60 with groups of 4 steps, 12 steps a
    # revolution: a group is ready at age a once 60 - 4 (g + 1) >= 12 a
    p = _particles(600, seed=1)
    birth, span = p.birth, p.span
    group = np.floor(birth / 4).astype(int)
    out, removed = merge_particles(60, 12, 3.0, 4, p, inboard_merge_age_revs=1.0, tip_span=2)
    inboard_ready = (span < 2) & (60 - (group + 1) * 4 >= 12)
    tip_ready = (span == 2) & (60 - (group + 1) * 4 >= 36)
    assert inboard_ready.sum() > 50 and tip_ready.sum() > 20 and ((span == 2) & ~tip_ready).sum() > 50
    groups = {(g, b, s) for g, b, s, r in zip(group, p.blade, span, inboard_ready | tip_ready) if r}
    assert removed == (inboard_ready | tip_ready).sum() - len(groups)
    # the tip strip's particles younger than 3 revolutions are kept as they were
    young_tip = (span == 2) & ~tip_ready
    kept = ~out.merged
    assert np.array_equal(np.sort(out.birth[kept & (out.span == 2)]), np.sort(birth[young_tip]))
    np.testing.assert_allclose(out.alpha.sum(axis=1), p.alpha.sum(axis=1), rtol=0, atol=1e-12)
    # without an inboard age every strip merges at merge_age_revs, as before
    a, _ = merge_particles(60, 12, 1.0, 4, p)
    b, _ = merge_particles(60, 12, 1.0, 4, p, inboard_merge_age_revs=1.0, tip_span=2)
    np.testing.assert_array_equal(a.pos, b.pos)
    with pytest.raises(ValueError, match="tip_span"):
        merge_particles(60, 12, 1.0, 4, p, inboard_merge_age_revs=1.0)


def test_the_solver_merges_old_particles():
    settings = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, max_wake_age_revs=4.0, merge_age_revs=1.0)
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings)
    plain = Simulation(get_rotor("caradonna-tung"), 8.0, settings.with_(merge_age_revs=None))
    sim.run(3.0)
    plain.run(3.0)
    assert sim.n_merged > 0 and sim.n_particles < plain.n_particles
    assert np.all(np.isfinite(sim.p_alpha)) and np.any(sim.p_merged)
    # an inboard merge age with the tip strip never merged: only inboard particles merge
    inboard = Simulation(get_rotor("caradonna-tung"), 8.0, settings.with_(merge_age_revs=None,
                                                                          inboard_merge_age_revs=1.0))
    inboard.run(3.0)
    merged_spans = inboard.state.particles.span[inboard.state.particles.merged]
    assert inboard.n_merged > 0 and merged_spans.size and merged_spans.max() < settings.n_spanwise - 1


def test_merge_settings_are_validated():
    with pytest.raises(ValueError, match="merge_steps"):
        SolverSettings(merge_steps=1)
    with pytest.raises(ValueError, match="merge_age_revs"):
        SolverSettings(merge_age_revs=-1.0)
    with pytest.raises(ValueError, match="inboard_merge_age_revs"):
        SolverSettings(inboard_merge_age_revs=-0.5)
