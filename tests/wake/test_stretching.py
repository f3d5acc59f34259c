"""The stretching and relaxation step the solver runs (wake/dynamics.stretch_and_relax with
the kernel's gradient, as Simulation.advance calls it)."""

import numpy as np
import pytest

from rotor_gym.kernels.particles import particles_on_targets, relax_to_vorticity, stretch_step
from rotor_gym.studies import wake_circulation
from rotor_gym.wake.dynamics import relaxation_per_step, self_gradient, stretch_and_relax


def _gradient(pos, alpha, sigma2, sources=None):
    """Velocity gradient at the particles from the sources (all particles by default,
    each particle's own term included, as in the step)."""
    spos, salpha, ss2 = (pos, alpha, sigma2) if sources is None else sources
    g = np.zeros((9, pos.shape[1]))
    particles_on_targets(np.ascontiguousarray(pos), sigma2, np.ascontiguousarray(spos), np.ascontiguousarray(salpha),
                         ss2, spos.shape[1], 0, np.zeros((3, pos.shape[1])), g, "float64")
    return g


def _cloud(n, seed):
    rng = np.random.default_rng(seed)
    pos = rng.normal(size=(3, n)) * 0.3
    alpha = rng.normal(size=(3, n)) * 0.05
    sigma2 = rng.uniform(0.15, 0.3, size=n) ** 2
    return pos, alpha, sigma2


def test_self_gradient_is_the_kernels_own_term():
    pos, alpha, sigma2 = _cloud(5, 0)
    for p in range(5):
        one = (pos[:, p:p + 1], alpha[:, p:p + 1], sigma2[p:p + 1])
        g = _gradient(*one)
        np.testing.assert_allclose(g, self_gradient(alpha[:, p:p + 1], sigma2[p:p + 1]), rtol=1e-14, atol=1e-14)


def test_the_own_term_changes_the_cayley_step_and_leaving_it_out_is_the_others_map():
    """A pair at strong strain and rotation (max |grad u| dt ~ 1): with the own term left
    out, the step is the Cayley map of the other particle's gradient; the solver's step
    (own term in) differs from it by tens of percent of the increment."""
    pos = np.array([[0.0, 0.12], [0.0, 0.05], [0.0, 0.0]])
    alpha = np.array([[0.02, -0.01], [0.0, 0.03], [0.03, 0.02]])
    sigma2 = np.array([0.1, 0.1]) ** 2
    g = _gradient(pos, alpha, sigma2)
    dt = 1.0 / np.max(np.abs(g - self_gradient(alpha, sigma2)))
    step = stretch_step(alpha, g - self_gradient(alpha, sigma2), dt, "transposed")
    for p, q in ((0, 1), (1, 0)):
        g_other = _gradient(pos[:, p:p + 1], alpha[:, p:p + 1], sigma2[p:p + 1],
                            (pos[:, q:q + 1], alpha[:, q:q + 1], sigma2[q:q + 1]))
        expect = stretch_step(alpha[:, p:p + 1], g_other, dt, "transposed")
        np.testing.assert_allclose(step[:, p:p + 1], expect, rtol=1e-12, atol=1e-15)
    with_self = stretch_and_relax(alpha, g, dt, "transposed", 0.0, 0)  # the solver's step
    assert np.max(np.abs(with_self - step)) > 0.04 * np.max(np.abs(step - alpha))


@pytest.mark.parametrize("fade", [False, True])
@pytest.mark.parametrize("own_term", [True, False])
def test_total_strength_change_of_the_solver_step_and_its_order(fade, own_term):
    """Sum(alpha) over a free particle set, through the step the solver runs (own term in)
    and without the own term: the explicit rate conserves it; the Cayley step changes it
    at second order in dt, at first order when the sources are faded."""
    pos, alpha, sigma2 = _cloud(60, 3)
    w = np.linspace(0.2, 1.0, 60) if fade else np.ones(60)
    src = alpha * w
    g = _gradient(pos, alpha, sigma2, (pos, src, sigma2))
    own = self_gradient(src, sigma2)
    scale = np.sum(np.abs(alpha))
    rate_max = np.max(np.abs(g - own))
    changes = []
    for dt in (0.2 / rate_max, 0.1 / rate_max, 0.05 / rate_max):
        new = (stretch_and_relax(alpha, g, dt, "transposed", 0.0, 0) if own_term
               else stretch_step(alpha, g - own, dt, "transposed"))
        changes.append(np.linalg.norm(new.sum(axis=1) - alpha.sum(axis=1)) / scale)
    order = np.log2(changes[1] / changes[2])
    if fade:
        assert 0.8 < order < 1.2
    else:
        assert 1.8 < order < 2.2
        assert changes[0] < 1e-2


def test_relaxation_is_a_rate_per_unit_time():
    omega = 100.0
    dt10 = np.radians(10.0) / omega
    assert relaxation_per_step(0.3, dt10, omega) == pytest.approx(0.3, rel=1e-14)
    # two steps of 5 deg leave the same fraction unrelaxed as one of 10 deg
    f5 = relaxation_per_step(0.3, dt10 / 2, omega)
    assert (1.0 - f5) ** 2 == pytest.approx(0.7, rel=1e-14)
    assert relaxation_per_step(0.3, 3 * dt10, omega) == pytest.approx(1.0 - 0.7**3, rel=1e-14)
    assert relaxation_per_step(0.3, dt10, 0.0) == 0.3  # a fixed wing: per step
    assert relaxation_per_step(0.0, dt10, omega) == 0.0 and relaxation_per_step(1.0, dt10, omega) == 1.0


def _unit(v):
    return v / np.linalg.norm(v, axis=0)


@pytest.mark.parametrize("scheme", ["magnitude", "projection"])
def test_relaxation_leaves_a_strength_along_the_vorticity_alone_and_takes_out_the_part_across(scheme):
    # one particle in the uniform vorticity w = curl u of u = (0, 0, x): w = (0, -1, 0)
    g = np.zeros((9, 1))
    g[6] = 1.0  # du_z/dx
    w_hat = np.array([0.0, -1.0, 0.0])
    along = np.array([[0.0], [-2.0], [0.0]])
    assert np.array_equal(relax_to_vorticity(along, g, 0.3, scheme), along)
    tilted = np.array([[1.0], [-2.0], [0.0]])  # 1 across the line, 2 along it
    out = relax_to_vorticity(tilted, g, 0.3, scheme)[:, 0]
    if scheme == "projection":  # the part across decays by 1 - f, the part along stays
        assert out == pytest.approx([0.7, -2.0, 0.0], abs=1e-15)
    else:  # (1 - f) a + f |a| w^
        assert out == pytest.approx(0.7 * tilted[:, 0] + 0.3 * np.sqrt(5.0) * w_hat, abs=1e-15)


def test_projection_never_turns_a_strength_round_nor_lengthens_it():
    pos, alpha, sigma2 = _cloud(200, 3)
    g = _gradient(pos, alpha, sigma2)
    w = np.stack([g[7] - g[5], g[2] - g[6], g[3] - g[1]])
    for f in (0.1, 0.5, 1.0):
        new = relax_to_vorticity(alpha, g, f, "projection")
        assert np.all(np.linalg.norm(new, axis=0) <= np.linalg.norm(alpha, axis=0) * (1 + 1e-12))
        before, after = np.einsum("in,in->n", alpha, w), np.einsum("in,in->n", new, w)
        assert np.all(before * after >= 0.0)  # the sense along the local vorticity is kept
    with pytest.raises(ValueError, match="relaxation_scheme"):
        relax_to_vorticity(alpha, g, 0.3, "direction")


def _coaxial_rings(n_per_ring=40, sigma=0.3):
    """A strong vortex ring (circulation 1, radius 1) and, inside it in the same plane, a weak
    ring of the opposite sense (-0.1, radius 0.75) whose particles lie in the strong ring's
    smoothed vorticity: the inner part of a rotor wake, a root vortex beside the tip vortex."""
    rings = [(1.0, 1.0), (0.75, -0.1)]
    pos, alpha = [], []
    for radius, gamma in rings:
        th = 2 * np.pi * (np.arange(n_per_ring) + 0.5) / n_per_ring
        dl = 2 * np.pi * radius / n_per_ring
        pos.append(np.stack([radius * np.cos(th), radius * np.sin(th), np.zeros_like(th)]))
        alpha.append(gamma * dl * np.stack([-np.sin(th), np.cos(th), np.zeros_like(th)]))
    return np.concatenate(pos, axis=1), np.concatenate(alpha, axis=1), np.full(2 * n_per_ring, sigma**2)


def _ring_circulations(pos, alpha, n_per_ring):
    return tuple(wake_circulation(pos[:, sl], alpha[:, sl], 1.0)["total"]
                 for sl in (slice(0, n_per_ring), slice(n_per_ring, None)))


@pytest.mark.parametrize("scheme", ["magnitude", "projection"])
def test_relaxation_keeps_each_rings_circulation_in_an_axisymmetric_wake(scheme):
    # Kelvin: with the vorticity azimuthal everywhere (axisymmetry), each ring keeps its
    # circulation; the solver's step (stretch_and_relax, positions held) relaxing 20 times
    n = 40
    pos, alpha, sigma2 = _coaxial_rings(n)
    c0 = _ring_circulations(pos, alpha, n)
    for _ in range(20):
        alpha = stretch_and_relax(alpha, _gradient(pos, alpha, sigma2), 1e-3, "none", 0.3, 0, scheme)
    c = _ring_circulations(pos, alpha, n)
    if scheme == "projection":
        assert c == pytest.approx(c0, rel=1e-12)
    else:
        # the old default wipes the weak ring out (exactly against the local vorticity, each
        # step leaves (2f - 1) of it; slightly off the line it is turned round), so the
        # pair's total circulation rises from 0.9 to 1 (the 5 deg drift, docs/wake.md)
        assert abs(c[1]) < 1e-6 * abs(c0[1])
        assert c[0] == pytest.approx(c0[0], rel=1e-12)


def test_the_cayley_step_solves_its_systems_and_turns_a_rotation_into_a_rotation():
    """stretch_step solves (I - dt/2 M) a' = (I + dt/2 M) a particle by particle (compiled
    elimination with partial pivoting): the residual is round-off, the answer agrees with
    LAPACK's (np.linalg.solve) to round-off, a pure rotation gradient keeps |a| and a
    singular system is an error naming the particle."""
    rng = np.random.default_rng(11)
    n = 500
    alpha = rng.normal(size=(3, n))
    grad = rng.normal(size=(9, n)) * 10.0 ** rng.uniform(-1, 2, size=n)
    dt = 0.05
    for scheme in ("transposed", "classic"):
        m = grad.reshape(3, 3, n)
        m = m.transpose(1, 0, 2) if scheme == "transposed" else m  # M_ij
        lhs = np.eye(3)[..., None] - 0.5 * dt * m
        rhs = alpha + 0.5 * dt * np.einsum("ijn,jn->in", m, alpha)
        new = stretch_step(alpha, grad, dt, scheme)
        residual = np.einsum("ijn,jn->in", lhs, new) - rhs
        assert np.max(np.abs(residual) / (np.abs(rhs) + np.einsum("ijn,jn->in", np.abs(lhs), np.abs(new)))) < 1e-15
        lapack = np.linalg.solve(lhs.transpose(2, 0, 1), rhs.T[..., None])[..., 0].T
        np.testing.assert_allclose(new, lapack, rtol=1e-12, atol=1e-14 * np.max(np.abs(lapack)))
    w = rng.normal(size=(3, n))  # an antisymmetric M (a rotation): its Cayley map is orthogonal
    rot = np.zeros((3, 3, n))
    rot[0, 1], rot[0, 2], rot[1, 2] = -w[2], w[1], -w[0]
    rot[1, 0], rot[2, 0], rot[2, 1] = w[2], -w[1], w[0]
    turned = stretch_step(alpha, rot.reshape(9, n), 0.7, "classic")
    np.testing.assert_allclose(np.linalg.norm(turned, axis=0), np.linalg.norm(alpha, axis=0), rtol=1e-13)
    singular = np.zeros((9, 2))
    singular[[0, 4, 8], 1] = 2.0 / dt  # I - dt/2 M = 0 for particle 1
    with pytest.raises(np.linalg.LinAlgError, match="particle 1"):
        stretch_step(np.ones((3, 2)), singular, dt, "classic")
    # in the solver's step it is a divergence at that step (the environment ends the episode)
    from rotor_gym.errors import SolverDivergenceError

    with pytest.raises(SolverDivergenceError, match="step 42"):
        stretch_and_relax(np.ones((3, 2)), singular, dt, "classic", 0.1, 42)


def test_fade_weights_fall_linearly_over_the_last_stretch_of_wake_age():
    from rotor_gym.wake.dynamics import fade_weights

    age = np.array([0.0, 50.0, 88.0, 90.0, 93.5, 96.0, 100.0, 130.0])
    w = fade_weights(age, 96.0, 6.0)
    np.testing.assert_allclose(w, [1.0, 1.0, 1.0, 1.0, 2.5 / 6.0, 0.0, 0.0, 0.0], rtol=0, atol=1e-15)
    assert fade_weights(age[:4], 96.0, 6.0) is None  # every weight 1: nothing to fade
    assert fade_weights(age, 96.0, 0.0) is None  # no fading


def test_leaving_the_own_term_out_changes_the_stretching_only_and_the_relaxation_keeps_it():
    pos, alpha, sigma2 = _cloud(30, 5)
    g = _gradient(pos, alpha, sigma2)
    own = self_gradient(alpha, sigma2)
    dt = 0.5 / np.max(np.abs(g - own))
    for relax in (0.0, 0.3):
        got = stretch_and_relax(alpha, g, dt, "transposed", relax, 0, "projection", own_gradient=own)
        expect = stretch_step(alpha, g - own, dt, "transposed")
        if relax:
            expect = relax_to_vorticity(expect, g, relax, "projection")
        np.testing.assert_allclose(got, expect, rtol=1e-13, atol=1e-16)
    kept = stretch_and_relax(alpha, g, dt, "transposed", 0.3, 0, "projection")
    assert np.max(np.abs(got - kept)) > 1e-3 * np.max(np.abs(alpha))


def test_the_solver_leaves_its_particles_own_terms_out_of_the_stretching_when_told(monkeypatch):
    """On the solver's own step: with stretching_own_term=False, Simulation.advance hands the
    stretching the kernel's own term of every particle (self_gradient of its strength and
    core: a young wake, nothing faded, cores not grown) to leave out, and the flow changes."""
    import rotor_gym.solver.uvlm as uvlm
    from rotor_gym.geometry.presets import get_rotor
    from rotor_gym.solver.settings import SolverSettings

    seen = []
    real = uvlm.stretch_and_relax

    def spy(alpha, grad, *args, own_gradient=None, **kw):
        seen.append((alpha.copy(), own_gradient))
        return real(alpha, grad, *args, own_gradient=own_gradient, **kw)

    monkeypatch.setattr(uvlm, "stretch_and_relax", spy)
    settings = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, max_wake_age_revs=8.0, core_growth=False)
    runs = {}
    for own_term in (True, False):
        seen.clear()
        sim = uvlm.Simulation(get_rotor("caradonna-tung"), 8.0, settings.with_(stretching_own_term=own_term))
        sim.run(1.5, ramp_revolutions=0.5)
        sigma2 = sim.state.p_sigma[: seen[-1][0].shape[1]] ** 2  # no particle pruned or merged yet
        alpha, own = seen[-1]
        if own_term:
            assert own is None
        else:
            np.testing.assert_allclose(own, self_gradient(alpha, sigma2), rtol=1e-14, atol=0.0)
        runs[own_term] = sim.state.p_alpha
    assert runs[True].shape == runs[False].shape and not np.array_equal(runs[True], runs[False])
