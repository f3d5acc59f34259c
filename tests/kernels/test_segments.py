"""Straight-segment Biot-Savart with cores against closed forms (physics.md sec. 2)."""

import math

import numpy as np
import pytest

from rotor_gym.kernels.segments import (
    CORE_LAMB_OSEEN,
    CORE_SINGULAR,
    CORE_VATISTAS,
    LAMB_OSEEN_ALPHA,
    segments_on_points,
)


def _velocity(points, x1, x2, gamma, rc=1e-3, core=CORE_SINGULAR, n=2.0, ground=False):
    points = np.atleast_2d(np.asarray(points, float))
    out = np.zeros_like(points)
    segments_on_points(points, np.atleast_2d(x1).astype(float), np.atleast_2d(x2).astype(float),
                       np.atleast_1d(float(gamma)), np.atleast_1d(float(rc)), core, n, ground, out)
    return out


def test_finite_segment_matches_closed_form():
    """u = G/(4 pi h) (cos t1 - cos t2) normal to the plane of segment and point."""
    rng = np.random.default_rng(1)
    x1 = np.array([0.2, -0.3, 0.1])
    x2 = np.array([1.1, 0.4, -0.2])
    gamma = 2.7
    pts = rng.normal(size=(50, 3)) * 2.0
    u = _velocity(pts, x1, x2, gamma)
    r0 = x2 - x1
    for p, ui in zip(pts, u):
        r1, r2 = p - x1, p - x2
        h = np.linalg.norm(np.cross(r0, r1)) / np.linalg.norm(r0)
        cos1 = np.dot(r0, r1) / (np.linalg.norm(r0) * np.linalg.norm(r1))
        cos2 = np.dot(r0, r2) / (np.linalg.norm(r0) * np.linalg.norm(r2))
        e = np.cross(r0, r1)
        e /= np.linalg.norm(e)
        expected = gamma / (4 * math.pi * h) * (cos1 - cos2) * e
        np.testing.assert_allclose(ui, expected, rtol=1e-10, atol=1e-13)


def test_points_at_end_points_and_on_the_line_get_nothing():
    u = _velocity([[0.0, 0, 0], [1.0, 0, 0], [0.5, 0, 0], [2.0, 0, 0]], [0, 0, 0], [1, 0, 0], 1.0)
    assert np.all(u == 0.0)


@pytest.mark.parametrize("core,n,profile", [
    (CORE_LAMB_OSEEN, 2.0, lambda x: 1.0 - np.exp(-LAMB_OSEEN_ALPHA * x**2)),
    (CORE_VATISTAS, 1.0, lambda x: x**2 / (1.0 + x**2)),
    (CORE_VATISTAS, 2.0, lambda x: x**2 / np.sqrt(1.0 + x**4)),
])
def test_core_profiles_of_a_long_segment_match_the_2d_profiles(core, n, profile):
    """u_theta 2 pi r / G against r/rc, mid-way along a segment 2e5 cores long."""
    rc = 0.01
    x = np.linspace(0.05, 5.0, 60)
    pts = np.stack([x * rc, np.zeros_like(x), np.zeros_like(x)], axis=1)
    u = _velocity(pts, [0, 0, -1000.0], [0, 0, 1000.0], 1.0, rc=rc, core=core, n=n)
    ratio = u[:, 1] * 2 * math.pi * (x * rc)
    # the segment's finite length costs (r/L)^2/2 ~ 1e-9 here
    np.testing.assert_allclose(ratio, profile(x), rtol=1e-6, atol=1e-9)


def test_lamb_oseen_peak_swirl_is_at_the_core_radius():
    rc = 0.02
    r = np.linspace(0.2, 3.0, 2801) * rc
    pts = np.stack([r, 0 * r, 0 * r], axis=1)
    u = _velocity(pts, [0, 0, -5.0], [0, 0, 5.0], 1.0, rc=rc, core=CORE_LAMB_OSEEN)
    assert abs(r[np.argmax(u[:, 1])] / rc - 1.0) < 2e-3


def test_ground_image_cancels_normal_velocity_on_the_plane():
    rng = np.random.default_rng(4)
    x1 = rng.uniform(-1, 1, size=(20, 3)) + [0, 0, 1.5]
    x2 = x1 + rng.normal(size=(20, 3)) * 0.3
    gamma = rng.normal(size=20)
    pts = np.column_stack([rng.uniform(-3, 3, size=(200, 2)), np.zeros(200)])
    for core in (CORE_SINGULAR, CORE_LAMB_OSEEN, CORE_VATISTAS):
        out = np.zeros_like(pts)
        segments_on_points(pts, x1, x2, gamma, np.full(20, 0.05), core, 2.0, True, out)
        scale = np.max(np.linalg.norm(out, axis=1))
        assert scale > 0
        assert np.max(np.abs(out[:, 2])) < 1e-10 * scale


def test_each_target_gets_the_same_bits_whatever_its_block_thread_or_lane(monkeypatch):
    """A target's sum runs over the segments in order, so computing it alone, in another
    position, on one thread or on several gives the same bits."""
    from rotor_gym.kernels import _jit

    rng = np.random.default_rng(21)
    n, s = 251, 240  # n: not a multiple of the block or of any vector width
    points = rng.normal(size=(n, 3)) + [0.0, 0.0, 2.0]
    x1 = rng.normal(size=(s, 3)) + [0.0, 0.0, 2.0]
    x2 = x1 + 0.2 * rng.normal(size=(s, 3))
    gamma = rng.normal(size=s)
    rc = rng.uniform(0.01, 0.05, size=s)
    tcore2 = rng.uniform(0.0, 0.01, size=n)
    monkeypatch.setattr(_jit, "_threads", None)  # restored afterwards

    def field(p, t2, threads):
        _jit.set_threads(threads)
        out = np.zeros_like(p)
        segments_on_points(np.ascontiguousarray(p), x1, x2, gamma, rc, CORE_VATISTAS, 2.0, True, out, t2)
        return out

    u = field(points, tcore2, 1)
    assert n * 2 * s > 50_000  # large enough to be split among threads
    for threads in (2, 3):
        np.testing.assert_array_equal(field(points, tcore2, threads), u)
    perm = rng.permutation(n)
    np.testing.assert_array_equal(field(points[perm], tcore2[perm], 2), u[perm])
    for i in (0, 31, 32, 250):
        np.testing.assert_array_equal(field(points[i:i + 1], tcore2[i:i + 1], 1)[0], u[i])
