"""Vortex-particle kernel: closed forms, finite differences, conservation (physics.md sec. 3)."""

import math

import numpy as np
import pytest

from rotor_gym.kernels.particles import particles_on_points, plain_soa_velocity_gradient, stretching_rate


def _field(targets, pos, alpha, sigma, ground=False, tsig=None):
    t = np.ascontiguousarray(np.atleast_2d(targets).T, dtype=float)
    u = np.zeros_like(t)
    g = np.zeros((9, t.shape[1]))
    ts2 = np.full(t.shape[1], -1.0) if tsig is None else tsig**2
    particles_on_points(t, ts2, np.ascontiguousarray(pos), np.ascontiguousarray(alpha), sigma**2, ground, True, u, g)
    return u, g


def _random_particles(n, seed=0):
    rng = np.random.default_rng(seed)
    pos = rng.normal(size=(3, n))
    pos[2] += 2.0
    alpha = rng.normal(size=(3, n)) * 0.1
    sigma = rng.uniform(0.2, 0.5, size=n)
    return pos, alpha, sigma


def test_particle_ring_reproduces_thin_vortex_ring_on_axis():
    """u_z(z) = G a^2 / (2 (a^2 + z^2)^1.5) for a thin-cored ring, within 1 % beyond 2a."""
    a, gamma, n = 1.0, 1.3, 72
    phi = (np.arange(n) + 0.5) * 2 * math.pi / n
    pos = np.stack([a * np.cos(phi), a * np.sin(phi), np.zeros(n)])
    dl = 2 * math.pi * a / n
    alpha = gamma * dl * np.stack([-np.sin(phi), np.cos(phi), np.zeros(n)])
    sigma = np.full(n, 1.5 * dl)
    z = np.linspace(2.0, 8.0, 25) * a
    u, _ = _field(np.stack([0 * z, 0 * z, z], axis=1), pos, alpha, sigma)
    exact = gamma * a**2 / (2 * (a**2 + z**2) ** 1.5)
    np.testing.assert_allclose(u[2], exact, rtol=1e-2)
    assert np.max(np.abs(u[:2])) < 1e-12 * np.max(np.abs(exact))


def test_far_field_approaches_singular_kernel():
    """q(r) r^3 = 1 - (15/8)(s/r)^4 + ...: within 2e-4 beyond 10 s."""
    alpha = np.array([[0.0], [0.0], [1.0]])
    sigma = np.array([0.1])
    r = np.array([1.0, 1.5, 3.0])
    u, _ = _field(np.stack([r, 0 * r, 0 * r], axis=1), np.zeros((3, 1)), alpha, sigma)
    singular = 1.0 / (4 * math.pi * r**2)  # |d x a| q / 4pi with q = 1/r^3
    np.testing.assert_allclose(np.abs(u[1]), singular, rtol=2e-4)


@pytest.mark.parametrize("ground", [False, True])
def test_gradient_matches_finite_differences(ground):
    pos, alpha, sigma = _random_particles(30)
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(10, 3)) + [0, 0, 1.5]
    _, g = _field(pts, pos, alpha, sigma, ground)
    h = 1e-5
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        up, _ = _field(pts + e, pos, alpha, sigma, ground)
        um, _ = _field(pts - e, pos, alpha, sigma, ground)
        fd = (up - um) / (2 * h)
        for i in range(3):
            np.testing.assert_allclose(g[3 * i + j], fd[i], rtol=1e-6, atol=1e-8)


def test_particle_field_is_divergence_free_only_approximately_but_gradient_trace_small_far_away():
    pos, alpha, sigma = _random_particles(20, seed=3)
    far = np.array([[30.0, 0, 0], [0, 40.0, 5.0]])
    _, g = _field(far, pos, alpha, sigma)
    trace = g[0] + g[4] + g[8]
    scale = np.max(np.abs(g))
    assert np.all(np.abs(trace) < 1e-3 * scale)


def test_transposed_stretching_conserves_total_strength():
    pos, alpha, sigma = _random_particles(200, seed=5)
    u, g = _field(pos.T, pos, alpha, sigma, tsig=sigma)
    rate = stretching_rate(g, alpha, "transposed")
    scale = np.sum(np.abs(rate))
    assert np.linalg.norm(rate.sum(axis=1)) < 1e-12 * scale
    # the classic scheme does not conserve it (so the check above can fail)
    classic = stretching_rate(g, alpha, "classic")
    assert np.linalg.norm(classic.sum(axis=1)) > 1e-6 * np.sum(np.abs(classic))
    # and Euler steps keep sum(alpha) to round-off
    a = alpha.copy()
    total0 = a.sum(axis=1)
    for _ in range(5):
        _, g = _field(pos.T, pos, a, sigma, tsig=sigma)
        a = a + 1e-2 * stretching_rate(g, a, "transposed")
    assert np.linalg.norm(a.sum(axis=1) - total0) < 1e-12 * np.sum(np.abs(a))


def test_image_particles_cancel_normal_velocity_on_the_ground():
    pos, alpha, sigma = _random_particles(100, seed=11)  # oblique strengths
    rng = np.random.default_rng(2)
    pts = np.column_stack([rng.uniform(-4, 4, size=(300, 2)), np.zeros(300)])
    u, _ = _field(pts, pos, alpha, sigma, ground=True)
    scale = np.max(np.linalg.norm(u, axis=0))
    assert np.max(np.abs(u[2])) < 1e-10 * scale


def test_production_kernel_matches_plain_loop():
    pos, alpha, sigma = _random_particles(64, seed=9)
    u, g = _field(pos.T, pos, alpha, sigma, tsig=sigma)
    ux, uy, uz = (np.zeros(64) for _ in range(3))
    grad = np.zeros((9, 64))
    s2 = sigma**2
    plain_soa_velocity_gradient(pos[0].copy(), pos[1].copy(), pos[2].copy(), s2, pos[0].copy(), pos[1].copy(),
                                pos[2].copy(), alpha[0].copy(), alpha[1].copy(), alpha[2].copy(), s2, ux, uy, uz, grad)
    np.testing.assert_allclose(u, np.stack([ux, uy, uz]), rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(g, grad, rtol=1e-10, atol=1e-13)
