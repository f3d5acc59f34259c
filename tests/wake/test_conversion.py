"""Ring -> particle conversion (physics.md sec. 4): closure and continuity of the field."""

import numpy as np
import pytest

from rotor_gym.kernels.particles import particles_on_points
from rotor_gym.kernels.segments import CORE_LAMB_OSEEN, segments_on_points
from rotor_gym.wake.rings import convert_row, grid_segments


def _sheet(n_rows=6, n_strips=10, span=2.0, length=0.4, seed=0):
    """A flat wake sheet: node rows along -y (downstream), strips along x.

    Its circulation rises smoothly from the oldest row (as after the solver's start-up
    ramp), with a 5 % row-to-row ripple, so that it also sheds spanwise vorticity.
    """
    x = np.linspace(0.0, span, n_strips + 1)
    y = -np.arange(n_rows + 1) * length
    nodes = np.zeros((n_rows + 1, n_strips + 1, 3))
    nodes[..., 0] = x[None, :]
    nodes[..., 1] = y[:, None]
    xm = 0.5 * (x[1:] + x[:-1])
    gamma = np.sqrt(np.maximum(1.0 - ((xm - span / 2) / (span / 2)) ** 2, 0.0))
    rng = np.random.default_rng(seed)
    age = np.arange(n_rows)[:, None]
    ramp = 0.5 * (1.0 - np.cos(np.pi * (n_rows - age) / n_rows))
    g = gamma[None] * ramp * (1 + 0.05 * rng.normal(size=(n_rows, 1)))
    return nodes, g


@pytest.mark.parametrize("max_sub", [1, 3])
def test_isolated_closed_row_sums_to_zero(max_sub):
    nodes, g = _sheet()
    nodes[..., 2] = 0.05 * np.sin(nodes[..., 0]) * np.cos(nodes[..., 1])  # not planar
    pos, alpha, sigma, strip, frac, closing = convert_row(nodes[0], nodes[1], g[0], None, None, 1.5, max_sub)
    scale = np.sum(np.abs(alpha))
    assert np.linalg.norm(alpha.sum(axis=0)) < 1e-14 * scale
    assert np.all(closing == 0.0)
    assert np.all(sigma > 0)


def _field(points, segs, particles):
    out = np.zeros_like(points)
    if segs is not None:
        x1, x2, g = segs
        segments_on_points(points, x1, x2, g, np.full(g.shape[0], 1e-3), CORE_LAMB_OSEEN, 2.0, False, out)
    if particles is not None:
        pos, alpha, sigma = particles
        t = np.ascontiguousarray(points.T)
        u = np.zeros_like(t)
        particles_on_points(t, np.full(t.shape[1], -1.0), np.ascontiguousarray(pos.T), np.ascontiguousarray(alpha.T),
                            sigma**2, False, False, u, np.zeros((9, 0)))
        out += u.T
    return out


@pytest.mark.parametrize("height_over_sigma,tolerance", [(2.0, 0.02), (4.0, 0.01)])
def test_field_is_continuous_across_the_conversion_line(height_over_sigma, tolerance):
    """Converting the oldest ring rows leaves the velocity off the sheet unchanged (within
    2 % at two particle cores from the sheet, 1 % at four),
    also just downstream of the line where particles meet the rings that stay.

    (One particle per ring keeps each row's total strength but not the doublet moment of
    an isolated ring, so the check is made on a sheet, as the solver converts them.)"""
    nodes, g = _sheet(n_rows=8)
    all_rings = grid_segments(nodes, g)
    # keep rows 0..3 as rings, convert rows 7, 6, 5, 4 in turn as the solver does
    keep = 4
    parts = []
    g_down = None
    closing = None
    for k in range(7, keep - 1, -1):
        pos, alpha, sigma, _, _, closing = convert_row(nodes[k], nodes[k + 1], g[k], g_down, g[k - 1], 1.5, 3)
        parts.append((pos, alpha, sigma))
        g_down = g[k]
    pos = np.concatenate([p for p, _, _ in parts])
    alpha = np.concatenate([a for _, a, _ in parts])
    sigma = np.concatenate([s for _, _, s in parts])
    x1, x2, gg = grid_segments(nodes[: keep + 1], g[:keep])
    cx1, cx2 = nodes[keep][:-1], nodes[keep][1:]
    mixed = (np.concatenate([x1, cx1]), np.concatenate([x2, cx2]), np.concatenate([gg, closing]))
    height = height_over_sigma * sigma.max()
    ys = np.linspace(nodes[keep, 0, 1] + 0.6, nodes[keep, 0, 1] - 0.6, 7)  # across the line
    xs = np.linspace(0.3, 1.7, 5)
    pts = np.array([[x, y, height] for x in xs for y in ys])
    u_ref = _field(pts, all_rings, None)
    u_mix = _field(pts, mixed, (pos, alpha, sigma))
    err = np.linalg.norm(u_mix - u_ref, axis=1) / np.max(np.linalg.norm(u_ref, axis=1))
    assert err.max() < tolerance
    # total vector strength of the converted rows plus the closing filament equals the rings'
    # total vector strength sum(G dl): each closed ring's is zero, so the converted rows'
    # particles plus their closing filament must sum to what the converted rings carried
    conv_total = alpha.sum(axis=0) + np.sum((cx2 - cx1) * closing[:, None], axis=0)
    seg_total = np.sum((all_rings[1] - all_rings[0]) * all_rings[2][:, None], axis=0)
    kept_total = np.sum((x2 - x1) * gg[:, None], axis=0)
    scale = np.sum(np.abs(alpha))
    assert scale > 1e-3  # the rows carried strength
    np.testing.assert_allclose(conv_total, seg_total - kept_total, atol=1e-12 * scale)
