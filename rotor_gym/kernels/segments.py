"""Straight vortex segments with viscous cores (physics.md sec. 2), on many points.

Segment from x1 to x2 with circulation G, point p; r0 = x2 - x1, r1 = p - x1, r2 = p - x2:

    u = G/(4 pi) * K * (r1 x r2) * [r0 . (r1/|r1| - r2/|r2|)]

with K = 1/|r1 x r2|^2 for the singular (Katz-Plotkin) segment, and for the cores
- Lamb-Oseen:  K = alpha/(|r0|^2 rc^2) * S(x), x = alpha h^2/rc^2, S(x) = -expm1(-x)/x,
  h = |r1 x r2|/|r0| (the product 'factor times singular' written without 0 * inf);
- Vatistas n:  K = 1/(|r1 x r2|^(2n) + (rc |r0|)^(2n))^(1/n)  (n = 1 Scully).
A point within eps*|r0| of an end point gets nothing from that segment; the singular
segment also gives nothing within eps*|r0| of its line.

Images in the ground plane z = 0, u_img(x) = R u(R x), R = diag(1, 1, -1): the velocity
kernels take them as segments of their own (_kernel_segments: R x1 to R x2 with -G); the
influence matrix, built once per collective and height, reflects the point instead.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._jit import FASTMATH, kernel, run_blocks

# Targets per block of the segment kernel. At the default preset's sizes (454 targets, 64
# and 84 segments with their images, Vatistas n = 2, one thread, 2-core AMD EPYC) 8 / 16 /
# 32 / 64 took 232 / 210 / 191 / 193 us for the wake's segments (186 / 168 / 150 / 154 for
# the bound ones); a target's sum runs over the segments in their order whatever the block,
# so the bits do not depend on it.
BLOCK = 32

FOUR_PI = 4.0 * math.pi
LAMB_OSEEN_ALPHA = 1.25643

CORE_SINGULAR = 0
CORE_LAMB_OSEEN = 1
CORE_VATISTAS = 2

CORE_MODELS = {"singular": CORE_SINGULAR, "lamb-oseen": CORE_LAMB_OSEEN, "vatistas": CORE_VATISTAS, "scully": CORE_VATISTAS}

END_EPS = 1e-8


@njit(cache=True, inline="always", fastmath=FASTMATH)
def segment_kernel(px, py, pz, x1, y1, z1, x2, y2, z2, gamma, rc2, core, n_vat):
    """Velocity (u, v, w) at p of one segment (physics.md sec. 2); rc2 is the core radius squared."""
    r0x = x2 - x1
    r0y = y2 - y1
    r0z = z2 - z1
    r1x = px - x1
    r1y = py - y1
    r1z = pz - z1
    r2x = px - x2
    r2y = py - y2
    r2z = pz - z2
    l02 = r0x * r0x + r0y * r0y + r0z * r0z
    s1 = r1x * r1x + r1y * r1y + r1z * r1z
    s2 = r2x * r2x + r2y * r2y + r2z * r2z
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    # Written without early returns so that the loops over segments vectorise: a point
    # on an end of the segment (or a zero-length segment) gets zero through `valid`,
    # and the quantities that would divide by zero there are replaced by 1 first.
    eps2 = (END_EPS * END_EPS) * l02
    valid = (l02 > 0.0) & (s1 > eps2) & (s2 > eps2)
    l02 = l02 if l02 > 0.0 else 1.0
    s1 = s1 if s1 > eps2 else 1.0
    s2 = s2 if s2 > eps2 else 1.0
    if core == CORE_LAMB_OSEEN:
        b = LAMB_OSEEN_ALPHA / (l02 * rc2)
        x = max(b * c2, 1e-30)
        # (1 - exp(-x))/x, by its series where 1 - exp(-x) would lose digits (x < 1e-3:
        # truncation error x^3/24 < 5e-11); exp vectorises where expm1 does not
        series = 1.0 - x * (0.5 - x * (1.0 / 6.0))
        k = b * (series if x < 1e-3 else (1.0 - math.exp(-x)) / x)
    elif core == CORE_VATISTAS:
        a = rc2 * l02
        if n_vat == 1.0:
            k = 1.0 / (c2 + a)
        elif n_vat == 2.0:
            k = 1.0 / math.sqrt(c2 * c2 + a * a)
        else:
            k = 1.0 / (c2**n_vat + a**n_vat) ** (1.0 / n_vat)
    else:
        on_line = c2 <= eps2 * l02
        valid = valid & ~on_line
        k = 1.0 / (1.0 if on_line else c2)
    i1 = 1.0 / math.sqrt(s1)
    i2 = 1.0 / math.sqrt(s2)
    dot = r0x * (r1x * i1 - r2x * i2) + r0y * (r1y * i1 - r2y * i2) + r0z * (r1z * i1 - r2z * i2)
    f = gamma / FOUR_PI * k * dot if valid else 0.0
    return f * cx, f * cy, f * cz


@njit(cache=True, inline="always", fastmath=FASTMATH)
def _block_sum(px, py, pz, t2, nb, acc, xa, ya, za, xb, yb, zb, gamma, rc2, core, n_vat):
    """acc[:, k] += velocity at target k < nb of every segment, one segment at a time
    (vectorised over the block's targets; each target's sum in segment order)."""
    for j in range(xa.shape[0]):
        x1 = xa[j]
        y1 = ya[j]
        z1 = za[j]
        x2 = xb[j]
        y2 = yb[j]
        z2 = zb[j]
        g = gamma[j]
        r2 = rc2[j]
        for k in range(nb):
            du, dv, dw = segment_kernel(px[k], py[k], pz[k], x1, y1, z1, x2, y2, z2, g, r2 + t2[k], core, n_vat)
            acc[0, k] += du
            acc[1, k] += dv
            acc[2, k] += dw


@kernel
def _segments_on_targets(tpos, tcore2, x1, x2, gamma, rc2, core, n_vat, out, blk_lo, blk_hi):
    """Add to out (3, M) the velocity at tpos (3, M) of S segments (x1, x2: (3, S)); a
    target sees segment j through the core rc2[j] + tcore2[i] (squared). Blocks blk_lo..blk_hi."""
    m = tpos.shape[1]
    xa = x1[0]
    ya = x1[1]
    za = x1[2]
    xb = x2[0]
    yb = x2[1]
    zb = x2[2]
    for blk in range(blk_lo, blk_hi):
        i0 = blk * BLOCK
        nb = min(BLOCK, m - i0)
        acc = np.zeros((3, BLOCK))
        px = np.zeros(BLOCK)
        py = np.zeros(BLOCK)
        pz = np.zeros(BLOCK)
        t2 = np.zeros(BLOCK)
        for k in range(nb):
            px[k] = tpos[0, i0 + k]
            py[k] = tpos[1, i0 + k]
            pz[k] = tpos[2, i0 + k]
            t2[k] = tcore2[i0 + k]
        # the core model is dispatched once per block, so that each summation loop sees
        # it as a constant and compiles without branches
        if core == CORE_LAMB_OSEEN:
            _block_sum(px, py, pz, t2, nb, acc, xa, ya, za, xb, yb, zb, gamma, rc2, CORE_LAMB_OSEEN, n_vat)
        elif core == CORE_VATISTAS and n_vat == 2.0:
            _block_sum(px, py, pz, t2, nb, acc, xa, ya, za, xb, yb, zb, gamma, rc2, CORE_VATISTAS, 2.0)
        elif core == CORE_VATISTAS and n_vat == 1.0:
            _block_sum(px, py, pz, t2, nb, acc, xa, ya, za, xb, yb, zb, gamma, rc2, CORE_VATISTAS, 1.0)
        elif core == CORE_VATISTAS:
            _block_sum(px, py, pz, t2, nb, acc, xa, ya, za, xb, yb, zb, gamma, rc2, CORE_VATISTAS, n_vat)
        else:
            _block_sum(px, py, pz, t2, nb, acc, xa, ya, za, xb, yb, zb, gamma, rc2, CORE_SINGULAR, n_vat)
        for k in range(nb):
            out[0, i0 + k] += acc[0, k]
            out[1, i0 + k] += acc[1, k]
            out[2, i0 + k] += acc[2, k]


@kernel
def _ring_normal_influence(points, normals, rings, rc, core, n_vat, ground, a, lo, hi):
    """a[i, k] = normal velocity at points[i] of ring k of unit circulation (and its image),
    for points lo..hi. rings: (K, 4, 3) corner nodes in circulation order.
    """
    nr = rings.shape[0]
    rc2 = rc * rc
    for i in range(lo, hi):
        px = points[i, 0]
        py = points[i, 1]
        pz = points[i, 2]
        nx = normals[i, 0]
        ny = normals[i, 1]
        nz = normals[i, 2]
        for k in range(nr):
            ux = 0.0
            uy = 0.0
            uz = 0.0
            for e in range(4):
                f = (e + 1) % 4
                du, dv, dw = segment_kernel(px, py, pz, rings[k, e, 0], rings[k, e, 1], rings[k, e, 2], rings[k, f, 0], rings[k, f, 1], rings[k, f, 2], 1.0, rc2, core, n_vat)
                ux += du
                uy += dv
                uz += dw
                if ground:
                    du, dv, dw = segment_kernel(px, py, -pz, rings[k, e, 0], rings[k, e, 1], rings[k, e, 2], rings[k, f, 0], rings[k, f, 1], rings[k, f, 2], 1.0, rc2, core, n_vat)
                    ux += du
                    uy += dv
                    uz -= dw
            a[i, k] = ux * nx + uy * ny + uz * nz


def segments_on_targets(tpos, tcore2, x1, x2, gamma, rc2, core, n_vat, out):
    """Add to out (3, M) the velocity at tpos (3, M) of segments x1, x2 (3, S) with
    circulation gamma and core squared rc2 (S,), seen through rc2 + tcore2 (M,). No
    images: pass them as segments (R x1 to R x2 with -G, as segments_on_points does). The
    bits do not depend on the number of threads."""
    m = tpos.shape[1]
    run_blocks(_segments_on_targets, m, m * x1.shape[1], tpos, tcore2, x1, x2, gamma, rc2, core, float(n_vat), out,
               block=BLOCK)


def segments_on_points(targets, x1, x2, gamma, rc, core, n_vat, ground, out, target_core2=None):
    """Add to out (M, 3) the velocity of S segments (x1, x2: (S, 3), gamma, rc: (S,)).

    Segments of zero circulation are skipped. target_core2 (M,), optional: a target of
    finite size (a vortex particle) sees each segment through the combined core
    sqrt(rc^2 + target_core2), as particles see each other through their mixed cores. With
    ground=True the image system in z = 0 is added (as segments of their own, after the
    segments themselves).
    """
    f8 = np.float64
    x1t, x2t, g, rc2 = _kernel_segments(np.ascontiguousarray(x1, dtype=f8), np.ascontiguousarray(x2, dtype=f8),
                                        np.ascontiguousarray(gamma, dtype=f8), np.ascontiguousarray(rc, dtype=f8),
                                        bool(ground))
    if g.shape[0] == 0:
        return
    m = targets.shape[0]
    tpos = np.ascontiguousarray(targets.T, dtype=f8)
    tcore2 = np.zeros(m) if target_core2 is None else np.ascontiguousarray(target_core2, dtype=f8)
    u = np.zeros((3, m))
    segments_on_targets(tpos, tcore2, x1t, x2t, g, rc2, core, n_vat, u)
    out += u.T


@njit(cache=True, nogil=True)
def _kernel_segments(x1, x2, gamma, rc, ground):
    """The segments of non-zero circulation as the kernel takes them: end points (3, S'),
    circulations and cores squared (S',), their images appended when ground."""
    n = np.count_nonzero(gamma)
    total = 2 * n if ground else n
    x1t = np.empty((3, total))
    x2t = np.empty((3, total))
    g = np.empty(total)
    rc2 = np.empty(total)
    k = 0
    for s in range(gamma.shape[0]):
        if gamma[s] != 0.0:
            for c in range(3):
                x1t[c, k] = x1[s, c]
                x2t[c, k] = x2[s, c]
            g[k] = gamma[s]
            rc2[k] = rc[s] * rc[s]
            if ground:
                x1t[0, n + k], x1t[1, n + k], x1t[2, n + k] = x1[s, 0], x1[s, 1], -x1[s, 2]
                x2t[0, n + k], x2t[1, n + k], x2t[2, n + k] = x2[s, 0], x2[s, 1], -x2[s, 2]
                g[n + k] = -gamma[s]
                rc2[n + k] = rc2[k]
            k += 1
    return x1t, x2t, g, rc2


def ring_normal_influence(points, normals, rings, rc, core, n_vat, ground):
    """A[i, k] = normal velocity at points[i] of ring k of unit circulation (and its image)."""
    m = points.shape[0]
    a = np.zeros((m, rings.shape[0]))
    work = m * rings.shape[0] * 4 * (2 if ground else 1)
    run_blocks(_ring_normal_influence, m, work, points, normals, rings, float(rc), core, float(n_vat), bool(ground), a,
               block=1)
    return a


def core_code(name: str) -> int:
    try:
        return CORE_MODELS[name]
    except KeyError:
        raise ValueError(f"core model must be one of {sorted(CORE_MODELS)}, got {name!r}") from None
