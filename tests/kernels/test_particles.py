"""Vortex-particle kernel: closed forms, finite differences, conservation (physics.md sec. 3)."""

import math

import numpy as np
import pytest

from rotor_gym.kernels.particles import particles_on_points, particles_on_targets, stretching_rate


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


def test_particle_velocity_is_divergence_free_inside_the_cores_too():
    """u = grad(G_sigma) x alpha is a curl, so div u = 0 exactly, near the particles as
    far away (their vorticity is not solenoidal; their velocity is)."""
    pos, alpha, sigma = _random_particles(20, seed=3)
    rng = np.random.default_rng(4)
    near = pos.T[:8] + 0.3 * rng.normal(size=(8, 3)) * sigma[:8, None]
    pts = np.vstack([near, [[30.0, 0, 0], [0, 40.0, 5.0]]])
    for ground in (False, True):
        _, g = _field(pts, pos, alpha, sigma, ground)
        trace = g[0] + g[4] + g[8]
        assert np.all(np.abs(trace) < 1e-13 * np.max(np.abs(g), axis=0))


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


def _numpy_field(targets, tsig2, pos, alpha, sig2):
    """The formulas of physics.md sec. 3 evaluated with numpy broadcasting (M x N)."""
    d = targets[:, :, None] - pos[:, None, :]                          # (3, M, N)
    r2 = np.sum(d * d, axis=0)
    s2 = np.where(tsig2[:, None] >= 0, 0.5 * (tsig2[:, None] + sig2[None, :]), sig2[None, :])
    dd = r2 + s2
    q = (r2 + 2.5 * s2) / dd**2.5
    f = 3.0 * (r2 + 3.5 * s2) / dd**3.5
    c = np.cross(d, alpha[:, None, :], axis=0)                         # d x a
    u = -np.sum(q * c, axis=2) / (4 * math.pi)
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    g = (np.einsum("imn,jmn->ijm", f * c, d) - np.einsum("ijk,mn,kn->ijm", eps, q, alpha)) / (4 * math.pi)
    return u, g.reshape(9, -1)


def test_kernel_matches_the_closed_form_evaluated_with_numpy():
    pos, alpha, sigma = _random_particles(64, seed=9)
    rng = np.random.default_rng(3)
    plain = rng.normal(size=(3, 20)) + np.array([[0.0], [0.0], [2.0]])
    targets = np.concatenate([plain, pos], axis=1)
    tsig2 = np.concatenate([np.full(20, -1.0), sigma**2])
    u = np.zeros((3, 84))
    g = np.zeros((9, 84))
    particles_on_points(np.ascontiguousarray(targets), tsig2, np.ascontiguousarray(pos), np.ascontiguousarray(alpha),
                        sigma**2, False, True, u, g)
    u_ref, g_ref = _numpy_field(targets, tsig2, pos, alpha, sigma**2)
    np.testing.assert_allclose(u, u_ref, rtol=1e-12, atol=1e-14 * np.max(np.abs(u_ref)))
    np.testing.assert_allclose(g, g_ref, rtol=1e-12, atol=1e-14 * np.max(np.abs(g_ref)))


def test_images_are_the_mirrored_sources():
    """With ground the field is that of the particles plus the mirrored ones, (x, y, -z) with
    strength (-a_x, -a_y, a_z): evaluated here with the closed form on both sets."""
    pos, alpha, sigma = _random_particles(40, seed=4)
    pts = np.random.default_rng(5).normal(size=(3, 17)) + np.array([[0.0], [0.0], [1.0]])
    u = np.zeros((3, 17))
    g = np.zeros((9, 17))
    particles_on_points(np.ascontiguousarray(pts), np.full(17, -1.0), np.ascontiguousarray(pos),
                        np.ascontiguousarray(alpha), sigma**2, True, True, u, g)
    mpos = pos * np.array([[1.0], [1.0], [-1.0]])
    malpha = alpha * np.array([[-1.0], [-1.0], [1.0]])
    u_ref, g_ref = _numpy_field(pts, np.full(17, -1.0), np.concatenate([pos, mpos], axis=1),
                                np.concatenate([alpha, malpha], axis=1), np.concatenate([sigma, sigma]) ** 2)
    np.testing.assert_allclose(u, u_ref, rtol=1e-12, atol=1e-14 * np.max(np.abs(u_ref)))
    np.testing.assert_allclose(g, g_ref, rtol=1e-12, atol=1e-14 * np.max(np.abs(g_ref)))


def test_gradient_only_sources_add_no_velocity():
    pos, alpha, sigma = _random_particles(30, seed=6)
    u_all = np.zeros((3, 30))
    g_all = np.zeros((9, 30))
    particles_on_targets(np.ascontiguousarray(pos), sigma**2, np.ascontiguousarray(pos), np.ascontiguousarray(alpha),
                         sigma**2, 12, 0, u_all, g_all)
    u_vel = np.zeros((3, 30))
    g_vel = np.zeros((9, 30))
    particles_on_targets(np.ascontiguousarray(pos), sigma**2, np.ascontiguousarray(pos[:, :12]),
                         np.ascontiguousarray(alpha[:, :12]), sigma[:12] ** 2, 12, 0, u_vel, g_vel)
    np.testing.assert_array_equal(u_all, u_vel)
    _, g_ref = _numpy_field(pos, sigma**2, pos, alpha, sigma**2)
    np.testing.assert_allclose(g_all, g_ref, rtol=1e-12, atol=1e-14 * np.max(np.abs(g_ref)))


def test_each_target_gets_the_same_bits_whatever_its_block_thread_or_lane(monkeypatch):
    from rotor_gym.kernels import _jit

    """A target's sum runs over the sources in order, so computing it alone, in another
    position, on one thread or on several gives the same bits."""
    n = 251  # not a multiple of the block or of any vector width
    pos, alpha, sigma = _random_particles(n, seed=12)
    pos, alpha = np.ascontiguousarray(pos), np.ascontiguousarray(alpha)
    s2 = sigma**2

    monkeypatch.setattr(_jit, "_threads", None)  # restored afterwards

    def field(tpos, ts2, threads):
        _jit.set_threads(threads)
        u = np.zeros((3, tpos.shape[1]))
        g = np.zeros((9, tpos.shape[1]))
        particles_on_targets(np.ascontiguousarray(tpos), ts2, pos, alpha, s2, n, 0, u, g)
        return u, g

    u, g = field(pos, s2, 1)
    assert n * n > 50_000  # large enough to be split among threads
    for threads in (2, 3):
        ut, gt = field(pos, s2, threads)
        np.testing.assert_array_equal(ut, u)
        np.testing.assert_array_equal(gt, g)
    perm = np.random.default_rng(0).permutation(n)
    up, gp = field(pos[:, perm], s2[perm], 2)
    np.testing.assert_array_equal(up, u[:, perm])
    np.testing.assert_array_equal(gp, g[:, perm])
    for i in (0, 7, 8, 250):
        u1, g1 = field(pos[:, i:i + 1], s2[i:i + 1], 1)
        np.testing.assert_array_equal(u1[:, 0], u[:, i])
        np.testing.assert_array_equal(g1[:, 0], g[:, i])


@pytest.mark.parametrize("first_targets", [0, 1, 64, 130, 251])
def test_a_sum_begun_on_a_second_thread_gives_the_bits_of_one_done_at_once(monkeypatch, first_targets):
    """start_particles_on_targets: the first targets' share is done on return, the rest
    when finish() returns, on this thread or a worker, with any share to the worker; the
    outputs are particles_on_targets' to the bit, and no job is left in flight."""
    from rotor_gym.kernels import _jit
    from rotor_gym.kernels.particles import _BLOCKS, start_particles_on_targets

    monkeypatch.setattr(_jit, "_threads", None)
    n = 251
    pos, alpha, sigma = _random_particles(n, seed=5)
    pos, alpha = np.ascontiguousarray(pos), np.ascontiguousarray(alpha)
    ts2 = np.where(np.arange(n) < 40, -1.0, sigma**2)  # 40 plain points, then particles
    u = np.zeros((3, n))
    g = np.zeros((9, n - 40))
    particles_on_targets(pos, ts2, pos, alpha, sigma**2, n - 10, 40, u, g, "float32")
    n_blocks = -(-n // _BLOCKS["float32"])
    for threads in (1, 2, 3):  # no worker, one, two
        for fraction in (0.0, 0.5, 1.0):
            _jit.set_threads(threads)
            balance = _jit.BlockBalance()
            balance.fraction = fraction
            ub = np.zeros((3, n))
            gb = np.zeros((9, n - 40))
            job = start_particles_on_targets(pos, ts2, pos, alpha, sigma**2, n - 10, 40, ub, gb, "float32",
                                             first_targets=first_targets, balance=balance)
            first = min(n_blocks, -(-first_targets // _BLOCKS["float32"])) * _BLOCKS["float32"]
            np.testing.assert_array_equal(ub[:, :first_targets], u[:, :first_targets])
            job.finish()
            assert _jit._in_flight == 0
            np.testing.assert_array_equal(ub, u)
            np.testing.assert_array_equal(gb, g)
            if threads > 1 and first < n:
                assert 0.0 < balance.fraction <= 1.0  # learned from the times


def test_a_begun_sum_waits_for_its_worker_after_an_error(monkeypatch):
    """An error on the calling thread between start and finish (a diverging solve) still
    waits for the worker in finish(), so the next call may use the threads again."""
    from rotor_gym.kernels import _jit
    from rotor_gym.kernels.particles import start_particles_on_targets

    monkeypatch.setattr(_jit, "_threads", 2)
    n = 400
    pos, alpha, sigma = _random_particles(n, seed=6)
    u = np.zeros((3, n))
    g = np.zeros((9, n))
    with pytest.raises(ZeroDivisionError):
        job = start_particles_on_targets(np.ascontiguousarray(pos), sigma**2, np.ascontiguousarray(pos),
                                         np.ascontiguousarray(alpha), sigma**2, n, 0, u, g,
                                         balance=_jit.BlockBalance())
        try:
            assert _jit._in_flight == 1
            1 / 0
        finally:
            job.finish()
    assert _jit._in_flight == 0
    assert np.all(np.isfinite(u)) and np.any(u != 0.0)
