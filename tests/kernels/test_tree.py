"""The fast multipole method of kernels/tree.py against closed forms and the direct sum."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.bench import ring_cloud
from rotor_gym.kernels import set_threads
from rotor_gym.kernels.particles import particles_on_targets, with_images
from rotor_gym.kernels.summation import particle_sum, uses_tree
from rotor_gym.kernels.tree import ParticleTree, _tables, _taylor_coefficients, tree_on_targets


def _stream_function(d, s):
    """G of the high-order algebraic kernel, (r^2 + 3 s/2) / (r^2 + s)^(3/2), closed form."""
    r2 = np.sum(d**2)
    return (r2 + 1.5 * s) / (r2 + s) ** 1.5


def _coefficients(d, s, p):
    tb = _tables(p)
    cf = np.zeros(tb.n)
    _taylor_coefficients(d[0], d[1], d[2], s, tb.n, tb.order, tb.minus1, tb.minus2, np.zeros(tb.n), np.zeros(tb.n), cf)
    return tb, cf


@pytest.mark.parametrize("s", [0.0, 0.04])
def test_taylor_coefficients_sum_to_the_closed_form_stream_function(s):
    """sum_{|k|<=p} b_k(x) h^k = G(x + h) + O(|h|^(p+1)): halving h cuts the error 2^(p+1)."""
    p = 6
    x = np.array([0.7, -0.4, 0.5])
    tb, cf = _coefficients(x, s, p)
    direction = np.array([0.3, 0.5, -0.2])
    errors = []
    for h in (0.08, 0.04):
        e = h * direction
        series = sum(cf[i] * np.prod(e ** tb.exponents[i]) for i in range(tb.n))
        errors.append(abs(series - _stream_function(x + e, s)))
    assert errors[0] / errors[1] > 2 ** (p + 1) * 0.7


def test_first_and_second_coefficients_are_the_kernel_derivatives():
    """b_{e_i} = -q d_i and b_{e_i + e_j} = -q delta_ij + 3 (r^2 + 7 s/2) / D^(7/2) d_i d_j
    (the q and the gradient factor of kernels/particles.py), b_{2 e_i} half of the diagonal."""
    d = np.array([0.3, -0.8, 0.45])
    s = 0.05
    tb, cf = _coefficients(d, s, 4)
    r2 = d @ d
    big_d = r2 + s
    q = (r2 + 2.5 * s) / big_d**2.5
    f = 3 * (r2 + 3.5 * s) / big_d**3.5
    hess = -q * np.eye(3) + f * np.outer(d, d)
    index = {tuple(k): i for i, k in enumerate(tb.exponents)}
    for i in range(3):
        e = [0, 0, 0]
        e[i] = 1
        assert cf[index[tuple(e)]] == pytest.approx(-q * d[i], rel=1e-13)
        for j in range(3):
            k = [0, 0, 0]
            k[i] += 1
            k[j] += 1
            expected = hess[i, j] / (2.0 if i == j else 1.0)
            assert cf[index[tuple(k)]] == pytest.approx(expected, rel=1e-12)


def _rms(a, b):
    return float(np.sqrt(np.sum((a - b) ** 2) / np.sum(b**2)))


def _both(tpos, tsig2, pos, alpha, sig2, grad_from, **tree):
    m = tpos.shape[1]
    u, g = np.zeros((3, m)), np.zeros((9, m - grad_from))
    particles_on_targets(tpos, tsig2, pos, alpha, sig2, pos.shape[1], grad_from, u, g)
    ut, gt = np.zeros_like(u), np.zeros_like(g)
    tree_on_targets(tpos, tsig2, pos, alpha, sig2, grad_from, ut, gt, **tree)
    return (u, g), (ut, gt)


def test_tree_matches_the_direct_sum_within_1e4_and_converges_with_order():
    pos, alpha, sig2 = ring_cloud(6000)
    errors = []
    for order in (3, 5, 7):
        (u, g), (ut, gt) = _both(pos, sig2, pos, alpha, sig2, 0, order=order)
        errors.append((_rms(ut, u), _rms(gt, g)))
    assert errors[-1][0] < 1e-4 and errors[-1][1] < 1e-4  # the defaults
    for lower, higher in zip(errors, errors[1:]):
        assert higher[0] < 0.5 * lower[0] and higher[1] < 0.5 * lower[1]


@pytest.mark.parametrize("offset", [0.0, 40.0])
def test_single_precision_near_field_adds_round_off_only(offset):
    """The near field in float32 (the default) against the same tree in float64: the two
    differ by float32 round-off, well below the tree's truncation error (1e-4), also for a
    cloud far from the origin (the positions are taken relative to each target leaf's
    centre before they are rounded to float32)."""
    pos, alpha, sig2 = ring_cloud(6000, seed=11)
    pos = np.ascontiguousarray(pos + offset)
    m = pos.shape[1]
    u, g = np.zeros((3, m)), np.zeros((9, m))
    particles_on_targets(pos, sig2, pos, alpha, sig2, m, 0, u, g)
    out = {}
    for near in ("float32", "float64"):
        ut, gt = np.zeros_like(u), np.zeros_like(g)
        tree_on_targets(pos, sig2, pos, alpha, sig2, 0, ut, gt, near_precision=near)
        out[near] = (ut, gt)
    (u32, g32), (u64, g64) = out["float32"], out["float64"]
    assert _rms(u32, u) < 1e-4 and _rms(g32, g) < 1e-4
    assert _rms(u32, u64) < 3e-6 and _rms(g32, g64) < 3e-6  # 8e-7 measured
    assert not np.array_equal(u32, u64)  # the float32 path is the one that ran


def test_tree_with_images_plain_points_and_a_gradient_subset():
    """The solver's call: particles with their ground images as sources; targets that are
    plain points (each source's own core) followed by particles (mixed cores, gradient)."""
    pos, alpha, sig2 = ring_cloud(3200, seed=3)
    pos[2] += 1.2  # above the ground z = 0
    spos, salpha, ssig2 = with_images(pos, alpha, sig2)
    rng = np.random.default_rng(4)
    plain = np.ascontiguousarray(rng.uniform(-1, 1, (3, 500)) + [[0.0], [0.0], [1.2]])
    tpos = np.ascontiguousarray(np.concatenate([plain, pos], axis=1))
    tsig2 = np.concatenate([np.full(500, -1.0), sig2])
    (u, g), (ut, gt) = _both(tpos, tsig2, spos, salpha, ssig2, 500)
    assert _rms(ut, u) < 1e-4 and _rms(gt, g) < 1e-4
    assert _rms(ut[:, :500], u[:, :500]) < 1e-4


def test_tree_with_two_core_sizes():
    """Merged particles have larger cores: cells that mix them are opened (or their mean
    core is close enough), and the accuracy holds."""
    pos, alpha, sig2 = ring_cloud(4800, seed=5)
    sig2[::3] *= 4.0
    (u, g), (ut, gt) = _both(pos, sig2, pos, alpha, sig2, 0)
    assert _rms(ut, u) < 1e-4 and _rms(gt, g) < 1e-4


def test_tree_gives_the_same_bits_on_one_thread_or_two():
    pos, alpha, sig2 = ring_cloud(6000, seed=6)
    out = []
    for threads in (1, 2):
        set_threads(threads)
        try:
            u, g = np.zeros((3, pos.shape[1])), np.zeros((9, pos.shape[1]))
            ParticleTree(pos, alpha, sig2).evaluate(pos, sig2, 0, u, g)
        finally:
            set_threads(None)
        out.append((u, g))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


def test_tree_takes_coincident_points_and_a_single_particle():
    pos = np.zeros((3, 200))
    alpha = np.ones((3, 200))
    sig2 = np.full(200, 0.01)
    t = np.array([[2.0], [0.0], [0.0]])
    (u, g), (ut, gt) = _both(t, np.array([-1.0]), pos, alpha, sig2, 0, leaf_size=8)
    np.testing.assert_allclose(ut, u, rtol=1e-12)
    (u, g), (ut, gt) = _both(t, np.array([-1.0]), pos[:, :1], alpha[:, :1], sig2[:1], 0)
    np.testing.assert_allclose(ut, u, rtol=1e-12)
    np.testing.assert_allclose(gt, g, rtol=1e-12)


@pytest.mark.parametrize("kwargs,field", [({"order": 1}, "order"), ({"theta": 1.0}, "theta"),
                                          ({"leaf_size": 0}, "leaf_size")])
def test_tree_parameters_are_checked(kwargs, field):
    pos, alpha, sig2 = ring_cloud(80)
    with pytest.raises(ValueError, match=field):
        ParticleTree(pos, alpha, sig2, **kwargs)


def test_auto_summation_takes_the_tree_above_the_crossover_only():
    assert not uses_tree("auto", "float64", 1000, 1000)
    assert uses_tree("auto", "float64", 8000, 8000)
    assert not uses_tree("auto", "float32", 8000, 8000)  # the tree computes in float64
    assert uses_tree("tree", "float32", 10, 10)
    assert not uses_tree("direct", "float64", 10**6, 10**6)
    with pytest.raises(ValueError, match="particle_summation"):
        uses_tree("fmm", "float64", 1, 1)
    with pytest.raises(ValueError, match="particle_summation"):
        SolverSettings(particle_summation="fmm")
    with pytest.raises(ValueError, match="tree_theta"):
        SolverSettings(tree_theta=1.5)
    with pytest.raises(ValueError, match="tree_near_precision"):
        SolverSettings(tree_near_precision="float16")
    with pytest.raises(ValueError, match="near_precision"):
        ParticleTree(*ring_cloud(100), near_precision="half")


def test_particle_sum_adds_the_gradient_only_sources_directly():
    pos, alpha, sig2 = ring_cloud(2400, seed=8)
    extra = np.ascontiguousarray(pos[:, :50] + 0.01)
    spos = np.ascontiguousarray(np.concatenate([pos, extra], axis=1))
    salpha = np.ascontiguousarray(np.concatenate([alpha, alpha[:, :50]], axis=1))
    ssig2 = np.concatenate([sig2, sig2[:50]])
    m = pos.shape[1]
    u, g = np.zeros((3, m)), np.zeros((9, m))
    particles_on_targets(pos, sig2, spos, salpha, ssig2, m, 0, u, g)
    ut, gt = np.zeros_like(u), np.zeros_like(g)
    assert particle_sum(pos, sig2, spos, salpha, ssig2, m, 0, ut, gt, summation="tree")
    assert _rms(ut, u) < 1e-4 and _rms(gt, g) < 1e-4


def test_solver_loads_with_the_tree_match_the_direct_sum():
    """The code path the solver runs: a hover run in ground effect with the tree forced on
    every particle sum against the same run summed directly."""
    base = SolverSettings(n_chordwise=2, n_spanwise=8, dpsi_deg=20.0)
    loads = {}
    for summation in ("direct", "tree"):
        sim = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(particle_summation=summation),
                         height_over_R=1.0)
        res = sim.run(revolutions=2.0, ramp_revolutions=0.5)
        loads[summation] = np.array([res.CT_history, res.CQ_history])
        assert sim.n_particles > 0
    assert np.all(np.isfinite(loads["tree"]))
    np.testing.assert_allclose(loads["tree"], loads["direct"], rtol=1e-4)
