"""A fast multipole method for the vortex-particle sums: velocity and velocity gradient of N
particles at M targets in work that grows about as N + M instead of N M.

The particles' velocity is the curl of a vector potential, u = curl psi, with

    psi(x) = (1/4pi) sum_p a_p G(x - x_p),    G(d) = (r^2 + 3 s/2) / (r^2 + s)^(3/2),  r = |d|,

s the (mixed) core squared: G is the stream function of the Winckelmans-Leonard high-order
algebraic kernel (grad G = -q(r) d with the q of kernels/particles.py), so curl psi is the
direct sum exactly. G = phi_1/2 + (s/2) phi_3/2 with phi_nu(d) = (r^2 + s)^(-nu).

Expansions are Cartesian Taylor series (Dehnen 2002, J. Comput. Phys. 179; Lindsay &
Krasny 2001, J. Comput. Phys. 172, for the recurrence). A source cell with centre c has the
moments M_k = sum_p (c - x_p)^k a_p for multi-indices |k| <= p (p = 2 is the quadrupole;
the particles of closed vortex loops have zero total strength, so the monopole M_0 is not
enough); a target cell with centre z gathers a local expansion psi(z + e) = sum_n L_n e^n,

    L_n = (1/4pi) sum_{|n| + |k| <= p} C(n + k, n) b_{n+k}(z - c) M_k,   C = prod_i (n_i + k_i)! / (n_i! k_i!)

(truncated at total order p: the error is of order ((r_source + r_target)/distance)^(p+1)),
with b_k = D^k G / k! the Taylor coefficients of G. Those of phi_nu obey, with f = r^2 + s
and n = |k| >= 1,

    n f b_k + (2n - 2 + 2 nu) sum_j r_j b_{k - e_j} + (n - 2 + 2 nu) sum_j b_{k - 2 e_j} = 0

(from f d_i phi = -2 nu x_i phi by Leibniz's rule; terms with a negative index vanish), so
the smoothed kernel itself is expanded, not the singular one with a smoothing error. The
velocity and its gradient at a target are the first and second derivatives of the local
polynomial (curl psi and its gradient).

Cells interact through their expansions when they are well separated, r_source + r_target
<= theta * distance, and when one core squared (the cell's mean) can stand for all of its
particles' and targets': the far-field effect of the core on G is -(3/8) s^2 / r^4
relative, so the mean core changes the result by about (3/4) s_max (s_max - s_min) / r^4,
which must not exceed theta^(p+1) either. Otherwise the larger cell is split (a dual tree
traversal), and two leaves that are not separated are summed directly with the kernel of
kernels/particles.py: each target leaf once, over the particles of all its near source
leaves gathered in traversal order. Moments and local expansions are stored divided and
multiplied by k! (see _fmm_tasks), so that the translations carry no factors.

Each tree is a binary space partition: a cell splits its bounding box at the middle of the
longest side, down to leaf_size points. The target tree is cut into tasks (the cells of at
most TASK_TARGETS targets whose parents hold more); a task is traversed against the whole
source tree by one thread, in one order, so the result does not depend on the number of
threads, and tasks write disjoint targets.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel, run_blocks
from .particles import _BLOCKS, _CONSTANTS, _KERNELS

# two leaves that are not separated are summed by the production particle kernel itself,
# in float64 or (near_precision="float32", the default) in its single-precision twin
_direct = _KERNELS["float64"]
_direct32 = _KERNELS["float32"]
_DIRECT_BLOCK = _BLOCKS["float64"]
_CONSTANTS32 = _CONSTANTS["float32"]
assert _BLOCKS["float32"] == _DIRECT_BLOCK
NEAR_PRECISIONS = ("float32", "float64")
DEFAULT_NEAR_PRECISION = "float32"

INV_FOUR_PI = 1.0 / (4.0 * math.pi)

DEFAULT_THETA = 0.5
DEFAULT_ORDER = 7
DEFAULT_LEAF_SIZE = 64
MAX_ORDER = 12
TASK_TARGETS = 512  # targets per task at most (a fixed rule, so that results do not depend on threads)


def _multi_indices(order: int):
    """Multi-indices k of total order <= order, by order, and their index tables:
    exponents, k - e_j and k - 2 e_j (or -1)."""
    ks = [(a, n - a - b, b) for n in range(order + 1) for a in range(n, -1, -1) for b in range(n - a + 1)]
    index = {k: i for i, k in enumerate(ks)}
    exps = np.array(ks, dtype=np.int64)
    minus1 = np.full((len(ks), 3), -1, dtype=np.int64)
    minus2 = np.full((len(ks), 3), -1, dtype=np.int64)
    for i, k in enumerate(ks):
        for j in range(3):
            if k[j] >= 1:
                minus1[i, j] = index[tuple(k[c] - (c == j) for c in range(3))]
            if k[j] >= 2:
                minus2[i, j] = index[tuple(k[c] - 2 * (c == j) for c in range(3))]
    return ks, index, exps, minus1, minus2


class _Tables:
    """Index tables of expansion order p, for multi-indices to total order p (ordered by
    total order, so those of order <= q are a prefix of length count(q)):
    - fact[k] = k! = prod k_i!, inv_fact = 1/k!;
    - m2l_count[k] = count(p - |k|) and m2l_idx[k, n] = index of n + k for n < m2l_count[k];
    - the shift pairs (hi, lo) with lo <= hi componentwise and the index of hi - lo, grouped
      by hi for the moments' shift up (up_start[hi]..up_start[hi + 1] index up_src = lo and
      up_diff) and by lo for the local expansions' shift down (down_start, down_src = hi,
      down_diff), each group in the order of the other index;
    - plus1[j, l] = index of j + e_l (|j| <= p - 1), plus2[j, q] = index of j + e_a + e_b for
      the pairs q = (a, b) = 00 01 02 11 12 22 (|j| <= p - 2)."""

    PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))

    def __init__(self, p: int):
        ks, index, exps, minus1, minus2 = _multi_indices(p)
        n = self.n = len(ks)
        count = [(q + 1) * (q + 2) * (q + 3) // 6 for q in range(p + 1)]
        self.exponents = exps
        self.order = exps.sum(axis=1).astype(np.float64)
        self.minus1, self.minus2 = minus1, minus2
        self.fact = np.array([math.prod(math.factorial(c) for c in k) for k in ks], dtype=np.float64)
        self.inv_fact = 1.0 / self.fact
        self.m2l_count = np.array([count[p - sum(k)] for k in ks], dtype=np.int64)
        self.m2l_idx = np.zeros((n, n), dtype=np.int64)
        for i, k in enumerate(ks):
            for j in range(self.m2l_count[i]):
                self.m2l_idx[i, j] = index[tuple(ks[j][c] + k[c] for c in range(3))]
        shift = [(i, j, index[tuple(k[c] - q[c] for c in range(3))])
                 for i, k in enumerate(ks) for j, q in enumerate(ks) if all(q[c] <= k[c] for c in range(3))]
        hi, lo, diff = (np.array([q[c] for q in shift], dtype=np.int64) for c in range(3))
        # shift holds the pairs by hi, and for each lo in increasing hi: a stable sort by lo
        # groups them for the shift down
        down = np.argsort(lo, kind="stable")
        self.up_src, self.up_diff = lo, diff
        self.up_start = np.searchsorted(hi, np.arange(n + 1)).astype(np.int64)
        self.down_src, self.down_diff = hi[down], diff[down]
        self.down_start = np.searchsorted(lo[down], np.arange(n + 1)).astype(np.int64)
        self.n_vel = count[p - 1]
        self.n_grad = count[p - 2]
        self.plus1 = np.array([[index[tuple(k[c] + (c == l) for c in range(3))] for l in range(3)]
                               for k in ks[:self.n_vel]], dtype=np.int64)
        self.plus2 = np.array([[index[tuple(k[c] + (c == a) + (c == b) for c in range(3))] for a, b in self.PAIRS]
                               for k in ks[:self.n_grad]], dtype=np.int64)


_TABLES: dict[int, _Tables] = {}


def _tables(p: int) -> _Tables:
    if p not in _TABLES:
        _TABLES[p] = _Tables(p)
    return _TABLES[p]


@kernel
def _build(pos, leaf_size):
    """Binary space partition of the points (3, N): the permutation that makes every node's
    points contiguous, and per node its range [lo, hi) and children (-1 for a leaf)."""
    n = pos.shape[1]
    perm = np.arange(n)
    cap = 2 * n + 1  # a binary tree with non-empty leaves has at most 2N - 1 nodes
    lo = np.zeros(cap, np.int64)
    hi = np.zeros(cap, np.int64)
    left = np.full(cap, -1, np.int64)
    right = np.full(cap, -1, np.int64)
    lo[0] = 0
    hi[0] = n
    n_nodes = 1
    stack = np.zeros(cap, np.int64)
    top = 1
    stack[0] = 0
    while top > 0:
        top -= 1
        node = stack[top]
        a = lo[node]
        b = hi[node]
        if b - a <= leaf_size:
            continue
        mn = np.full(3, np.inf)
        mx = np.full(3, -np.inf)
        for i in range(a, b):
            for c in range(3):
                v = pos[c, perm[i]]
                if v < mn[c]:
                    mn[c] = v
                if v > mx[c]:
                    mx[c] = v
        axis = 0
        for c in range(1, 3):
            if mx[c] - mn[c] > mx[axis] - mn[axis]:
                axis = c
        mid = 0.5 * (mn[axis] + mx[axis])
        i = a
        j = b - 1
        while i <= j:  # partition: points below the middle first
            if pos[axis, perm[i]] < mid:
                i += 1
            else:
                t = perm[i]
                perm[i] = perm[j]
                perm[j] = t
                j -= 1
        split = i
        if split == a or split == b:  # all points on one side (coincident): split the range
            split = (a + b) // 2
        left[node] = n_nodes
        right[node] = n_nodes + 1
        lo[n_nodes] = a
        hi[n_nodes] = split
        lo[n_nodes + 1] = split
        hi[n_nodes + 1] = b
        stack[top] = n_nodes
        stack[top + 1] = n_nodes + 1
        top += 2
        n_nodes += 2
    return perm, lo[:n_nodes].copy(), hi[:n_nodes].copy(), left[:n_nodes].copy(), right[:n_nodes].copy()


@kernel
def _taylor_coefficients(rx, ry, rz, s, n_coef, order, minus1, minus2, b_half, b_3half, cf):
    """cf[k] = D^k G(r) / k! for the smoothed stream function G = phi_1/2 + (s/2) phi_3/2,
    k up to n_coef, by the recurrence of the module docstring (one for each phi_nu)."""
    f = rx * rx + ry * ry + rz * rz + s
    inv_f = 1.0 / f
    b_half[0] = math.sqrt(inv_f)
    b_3half[0] = b_half[0] * inv_f
    for k in range(1, n_coef):
        nk = order[k]
        s1h = 0.0
        s2h = 0.0
        s13 = 0.0
        s23 = 0.0
        j0 = minus1[k, 0]
        j1 = minus1[k, 1]
        j2 = minus1[k, 2]
        if j0 >= 0:
            s1h += rx * b_half[j0]
            s13 += rx * b_3half[j0]
        if j1 >= 0:
            s1h += ry * b_half[j1]
            s13 += ry * b_3half[j1]
        if j2 >= 0:
            s1h += rz * b_half[j2]
            s13 += rz * b_3half[j2]
        for j in range(3):
            jj = minus2[k, j]
            if jj >= 0:
                s2h += b_half[jj]
                s23 += b_3half[jj]
        w = inv_f / nk
        b_half[k] = -((2.0 * nk - 1.0) * s1h + (nk - 1.0) * s2h) * w
        b_3half[k] = -((2.0 * nk + 1.0) * s13 + (nk + 1.0) * s23) * w
    half_s = 0.5 * s
    for k in range(n_coef):
        cf[k] = b_half[k] + half_s * b_3half[k]


@kernel
def _monomials(ex, ey, ez, n, minus1, mono):
    """mono[k] = e^k for the first n multi-indices."""
    mono[0] = 1.0
    for k in range(1, n):
        for j in range(3):
            jj = minus1[k, j]
            if jj >= 0:
                mono[k] = mono[jj] * (ex if j == 0 else (ey if j == 1 else ez))
                break


@kernel
def _cells(pos, lo, hi, values):
    """Centre (of the bounding box) and radius (farthest point from it) of every cell, and
    the minimum, maximum and mean of `values` over its points; points in tree order."""
    n_nodes = lo.shape[0]
    centre = np.zeros((n_nodes, 3))
    radius = np.zeros(n_nodes)
    vmin = np.zeros(n_nodes)
    vmax = np.zeros(n_nodes)
    vmean = np.zeros(n_nodes)
    for node in range(n_nodes):
        a = lo[node]
        b = hi[node]
        for c in range(3):
            mn = np.inf
            mx = -np.inf
            for i in range(a, b):
                mn = min(mn, pos[c, i])
                mx = max(mx, pos[c, i])
            centre[node, c] = 0.5 * (mn + mx)
        r2 = 0.0
        mn = np.inf
        mx = -np.inf
        total = 0.0
        for i in range(a, b):
            dx = pos[0, i] - centre[node, 0]
            dy = pos[1, i] - centre[node, 1]
            dz = pos[2, i] - centre[node, 2]
            r2 = max(r2, dx * dx + dy * dy + dz * dz)
            mn = min(mn, values[i])
            mx = max(mx, values[i])
            total += values[i]
        radius[node] = math.sqrt(r2)
        vmin[node] = mn
        vmax[node] = mx
        vmean[node] = total / max(b - a, 1)
    return centre, radius, vmin, vmax, vmean


@kernel
def _shift(x, dst, src, ex, ey, ez, minus1, inv_fact, other, diff, start, mono):
    """Shift the normalised expansion of cell src to cell dst, by e, over the pairs j <= k:
    moments up, x[dst, :, k] += e^(k-j)/(k-j)! x[src, :, j] with e the parent's centre minus
    the child's (other, diff, start: the tables' up_*); local expansions down,
    x[dst, :, j] += e^(k-j)/(k-j)! x[src, :, k] with e the child's centre minus the parent's
    (the down_* tables). Each coefficient of dst is summed in three scalars over its group."""
    n = x.shape[2]
    _monomials(ex, ey, ez, n, minus1, mono)
    for d in range(n):
        mono[d] *= inv_fact[d]
    for r in range(n):
        s0 = x[dst, 0, r]
        s1 = x[dst, 1, r]
        s2 = x[dst, 2, r]
        for q in range(start[r], start[r + 1]):
            c = mono[diff[q]]
            o = other[q]
            s0 += c * x[src, 0, o]
            s1 += c * x[src, 1, o]
            s2 += c * x[src, 2, o]
        x[dst, 0, r] = s0
        x[dst, 1, r] = s1
        x[dst, 2, r] = s2


@kernel
def _leaf_moments(pos, alpha, lo, hi, leaves, centre, minus1, inv_fact, mom, blk_lo, blk_hi):
    """The moments over k! of leaves[blk_lo:blk_hi] from their particles, into mom:
    M[leaf, m, k] = sum (centre - x)^k / k! a_m. The monomials of all of a leaf's particles
    come first (_monomials, a row per particle), then each moment is summed over the
    particles in their order."""
    n_mom = mom.shape[2]
    for li in range(blk_lo, blk_hi):
        node = leaves[li]
        a = lo[node]
        count = hi[node] - a
        mono = np.empty((count, n_mom))
        for i in range(count):
            _monomials(centre[node, 0] - pos[0, a + i], centre[node, 1] - pos[1, a + i],
                       centre[node, 2] - pos[2, a + i], n_mom, minus1, mono[i])
        for k in range(n_mom):
            w = inv_fact[k]
            m0 = 0.0
            m1 = 0.0
            m2 = 0.0
            for i in range(count):
                wi = mono[i, k] * w
                m0 += wi * alpha[0, a + i]
                m1 += wi * alpha[1, a + i]
                m2 += wi * alpha[2, a + i]
            mom[node, 0, k] = m0
            mom[node, 1, k] = m1
            mom[node, 2, k] = m2


@kernel
def _upward(mom, left, right, centre, minus1, inv_fact, up_src, up_diff, up_start):
    """Every cell's moments from its children's (the leaves' are in mom), shifted to its
    centre: (c_P - x)^k / k! = sum_{j <= k} (c_P - c_C)^(k - j) / (k - j)! (c_C - x)^j / j!.
    Children have higher indices than their parent, so a backward sweep sees them first."""
    mono = np.zeros(mom.shape[2])
    for node in range(left.shape[0] - 1, -1, -1):
        if left[node] >= 0:
            for child in (left[node], right[node]):
                _shift(mom, node, child, centre[node, 0] - centre[child, 0], centre[node, 1] - centre[child, 1],
                       centre[node, 2] - centre[child, 2], minus1, inv_fact, up_src, up_diff, up_start, mono)


def _moments(pos, alpha, lo, hi, left, right, centre, tables):
    """Moments over k! of every cell (n_cells, 3, n_mom): the leaves' from their particles
    (split among the threads: each leaf is its own sum), the others' by the upward sweep."""
    mom = np.zeros((lo.shape[0], 3, tables.n))
    leaves = np.flatnonzero(left < 0)
    run_blocks(_leaf_moments, leaves.size, pos.shape[1] * tables.n, pos, alpha, lo, hi, leaves, centre,
               tables.minus1, tables.inv_fact, mom, block=1, chunks_per_thread=4)
    _upward(mom, left, right, centre, tables.minus1, tables.inv_fact, tables.up_src, tables.up_diff, tables.up_start)
    return mom


@kernel
def _grown(a):
    out = np.zeros(2 * a.shape[0], a.dtype)
    out[:a.shape[0]] = a
    return out


@kernel
def _gather(pair_b, order, i, j, spos, salpha, ssig2, slo, shi, c0, c1, c2, bpos, balpha, bsig2):
    """The particles of the source leaves pair_b[order[i:j]], in that order, into bpos (their
    positions less (c0, c1, c2), rounded to bpos's dtype), balpha and bsig2."""
    w = 0
    for q in range(i, j):
        b = pair_b[order[q]]
        for src in range(slo[b], shi[b]):
            bpos[0, w] = spos[0, src] - c0
            bpos[1, w] = spos[1, src] - c1
            bpos[2, w] = spos[2, src] - c2
            for c in range(3):
                balpha[c, w] = salpha[c, src]
            bsig2[w] = ssig2[src]
            w += 1


@kernel
def _leaf_pairs(pair_a, pair_b, tpos, tsig2, tlo, thi, tcentre, spos, salpha, ssig2, slo, shi, want_grad, single,
                consts, acc):
    """Direct sums of the leaf pairs (target leaf pair_a[i], source leaf pair_b[i]), grouped
    by target leaf (stable: the sources of one target leaf keep their order). single: in
    float32, with the positions taken relative to the target leaf's centre (in float64)
    first, so that single precision resolves the distances of the near field."""
    n_pairs = pair_a.shape[0]
    if n_pairs == 0:
        return
    order = np.argsort(pair_a, kind="mergesort")
    i = 0
    while i < n_pairs:
        a = pair_a[order[i]]
        j = i
        total = 0
        while j < n_pairs and pair_a[order[j]] == a:
            b = pair_b[order[j]]
            total += shi[b] - slo[b]
            j += 1
        t0 = tlo[a]
        t1 = thi[a]
        nt = t1 - t0
        grad_from = 0 if want_grad else nt
        blocks = (nt + _DIRECT_BLOCK - 1) // _DIRECT_BLOCK
        if single:
            c0 = tcentre[a, 0]
            c1 = tcentre[a, 1]
            c2 = tcentre[a, 2]
            bpos = np.empty((3, total), np.float32)
            balpha = np.empty((3, total), np.float32)
            bsig2 = np.empty(total, np.float32)
            _gather(pair_b, order, i, j, spos, salpha, ssig2, slo, shi, c0, c1, c2, bpos, balpha, bsig2)
            tp = np.empty((3, nt), np.float32)
            ts = np.empty(nt, np.float32)
            for k in range(nt):
                tp[0, k] = tpos[0, t0 + k] - c0
                tp[1, k] = tpos[1, t0 + k] - c1
                tp[2, k] = tpos[2, t0 + k] - c2
                ts[k] = tsig2[t0 + k]
            _direct32(tp, ts, bpos, balpha, bsig2, total, grad_from, acc[0:3, t0:t1], acc[3:12, t0:t1],
                      _CONSTANTS32, 0, blocks)
        else:
            bpos = np.empty((3, total))
            balpha = np.empty((3, total))
            bsig2 = np.empty(total)
            _gather(pair_b, order, i, j, spos, salpha, ssig2, slo, shi, 0.0, 0.0, 0.0, bpos, balpha, bsig2)
            _direct(tpos[:, t0:t1], tsig2[t0:t1], bpos, balpha, bsig2, total, grad_from, acc[0:3, t0:t1],
                    acc[3:12, t0:t1], consts, 0, blocks)
        i = j


@kernel
def _fmm_tasks(tasks, tpos, tsig2, tca, tlo, thi, tleft, tright, tcentre, tradius, tcb_min, tcb_max, tcb_mean,
               spos, salpha, ssig2, slo, shi, sleft, sright, scentre, sradius, s_min, s_max, s_mean, mom,
               order, minus1, minus2, fact, inv_fact, m2l_count, m2l_idx, down_src, down_diff, down_start, plus1,
               plus2, theta, trunc, want_grad, single, consts, loc, acc, blk_lo, blk_hi):
    """Tasks tasks[blk_lo:blk_hi]: each a target cell, traversed against the source tree
    (multipole-to-local translations into loc, direct sums into acc), then its local
    expansions passed down to its leaves and evaluated at their targets (into acc).
    Targets in tree order with their tsig2 (as particles_on_targets); tca is the core mixing
    factor of all of them (1: plain points, 1/2: particles).

    Normalised expansions: the moments are over k! (mom, see _moments) and a cell's local
    expansion is stored as L~_n = n! L_n, so that the translation is free of factors,
    L~_n = sum_k D_{n+k} M~_k with D_j = D^j G = j! b_j, the shift to a child is
    L~_C,n = sum_{k >= n} e^(k-n)/(k-n)! L~_P,k, and the derivatives of psi at a target are
    d_l psi = sum_j e^j/j! L~_{j + e_l}, d_a d_b psi = sum_j e^j/j! L~_{j + e_a + e_b}."""
    n = mom.shape[2]
    n_vel = plus1.shape[0]
    n_grad = plus2.shape[0]
    stack_a = np.zeros(tlo.shape[0] + slo.shape[0] + 4, np.int64)
    stack_b = np.zeros(tlo.shape[0] + slo.shape[0] + 4, np.int64)
    b_half = np.zeros(n)
    b_3half = np.zeros(n)
    cf = np.zeros(n)
    dd = np.zeros(n)
    lt = np.zeros((3, n))
    mono = np.zeros(n)
    theta2 = theta * theta
    pair_a = np.zeros(1024, np.int64)
    pair_b = np.zeros(1024, np.int64)
    for ti in range(blk_lo, blk_hi):
        root = tasks[ti]
        n_pairs = 0
        top = 1
        stack_a[0] = root
        stack_b[0] = 0
        while top > 0:
            top -= 1
            a = stack_a[top]
            b = stack_b[top]
            rx = tcentre[a, 0] - scentre[b, 0]
            ry = tcentre[a, 1] - scentre[b, 1]
            rz = tcentre[a, 2] - scentre[b, 2]
            dist2 = rx * rx + ry * ry + rz * rz
            sep = tradius[a] + sradius[b]
            far = sep * sep < theta2 * dist2
            if far:
                spread = tca * (s_max[b] - s_min[b]) + (tcb_max[a] - tcb_min[a])
                if spread > 0.0:
                    far = 0.75 * (tca * s_max[b] + tcb_max[a]) * spread < trunc * dist2 * dist2
            if far:
                _taylor_coefficients(rx, ry, rz, tca * s_mean[b] + tcb_mean[a], n, order, minus1, minus2,
                                     b_half, b_3half, cf)
                for j in range(n):
                    dd[j] = cf[j] * fact[j]
                # L~_n += sum_k D_{n+k} M~_k over |k| <= p - |n| (m2l_idx[n, k] = index of
                # n + k: the table is symmetric in its roles), in three scalar sums per n
                for ln in range(n):
                    l0 = 0.0
                    l1 = 0.0
                    l2 = 0.0
                    for k in range(m2l_count[ln]):
                        dv = dd[m2l_idx[ln, k]]
                        l0 += dv * mom[b, 0, k]
                        l1 += dv * mom[b, 1, k]
                        l2 += dv * mom[b, 2, k]
                    loc[a, 0, ln] += l0
                    loc[a, 1, ln] += l1
                    loc[a, 2, ln] += l2
            elif tleft[a] < 0 and sleft[b] < 0:
                if n_pairs == pair_a.shape[0]:
                    pair_a = _grown(pair_a)
                    pair_b = _grown(pair_b)
                pair_a[n_pairs] = a
                pair_b[n_pairs] = b
                n_pairs += 1
            elif sleft[b] < 0 or (tleft[a] >= 0 and tradius[a] > sradius[b]):
                stack_a[top] = tleft[a]
                stack_b[top] = b
                stack_a[top + 1] = tright[a]
                stack_b[top + 1] = b
                top += 2
            else:
                stack_a[top] = a
                stack_b[top] = sleft[b]
                stack_a[top + 1] = a
                stack_b[top + 1] = sright[b]
                top += 2
        # the pairs of leaves that are not separated, summed directly by the production
        # kernel: each target leaf once, over its source leaves' particles gathered in
        # traversal order (the direct sum's arithmetic, in near_precision)
        _leaf_pairs(pair_a[:n_pairs], pair_b[:n_pairs], tpos, tsig2, tlo, thi, tcentre, spos, salpha, ssig2, slo,
                    shi, want_grad, single, consts, acc)
        # down the task's cells: shift each local expansion to the children, evaluate at leaves
        top = 1
        stack_a[0] = root
        while top > 0:
            top -= 1
            a = stack_a[top]
            if tleft[a] >= 0:
                for child in (tleft[a], tright[a]):
                    _shift(loc, child, a, tcentre[child, 0] - tcentre[a, 0], tcentre[child, 1] - tcentre[a, 1],
                           tcentre[child, 2] - tcentre[a, 2], minus1, inv_fact, down_src, down_diff, down_start, mono)
                    stack_a[top] = child
                    top += 1
                continue
            for i in range(tlo[a], thi[a]):
                _monomials(tpos[0, i] - tcentre[a, 0], tpos[1, i] - tcentre[a, 1], tpos[2, i] - tcentre[a, 2], n,
                           minus1, mono)
                for j in range(n):
                    mono[j] *= inv_fact[j]
                # d[l][m] = d_l psi_m
                d00 = 0.0
                d01 = 0.0
                d02 = 0.0
                d10 = 0.0
                d11 = 0.0
                d12 = 0.0
                d20 = 0.0
                d21 = 0.0
                d22 = 0.0
                for j in range(n_vel):
                    w = mono[j]
                    i0 = plus1[j, 0]
                    i1 = plus1[j, 1]
                    i2 = plus1[j, 2]
                    d00 += w * loc[a, 0, i0]
                    d01 += w * loc[a, 1, i0]
                    d02 += w * loc[a, 2, i0]
                    d10 += w * loc[a, 0, i1]
                    d11 += w * loc[a, 1, i1]
                    d12 += w * loc[a, 2, i1]
                    d20 += w * loc[a, 0, i2]
                    d21 += w * loc[a, 1, i2]
                    d22 += w * loc[a, 2, i2]
                # u = curl psi
                acc[0, i] += INV_FOUR_PI * (d12 - d21)
                acc[1, i] += INV_FOUR_PI * (d20 - d02)
                acc[2, i] += INV_FOUR_PI * (d01 - d10)
                if want_grad:
                    # h[q][m] = d_a d_b psi_m for the pairs q = (a, b) = 00 01 02 11 12 22
                    lt[:, :] = 0.0
                    for j in range(n_grad):
                        w = mono[j]
                        for q in range(6):
                            iq = plus2[j, q]
                            lt[0, q] += w * loc[a, 0, iq]
                            lt[1, q] += w * loc[a, 1, iq]
                            lt[2, q] += w * loc[a, 2, iq]
                    # du_i/dx_j = eps_ilm d_j d_l psi_m; pair index of (j, l): pq[j][l]
                    for j in range(3):
                        qx = j  # (j, 0)
                        qy = 1 if j == 0 else (3 if j == 1 else 4)  # (j, 1)
                        qz = 2 if j == 0 else (4 if j == 1 else 5)  # (j, 2)
                        acc[3 + j, i] += INV_FOUR_PI * (lt[2, qy] - lt[1, qz])
                        acc[6 + j, i] += INV_FOUR_PI * (lt[0, qz] - lt[2, qx])
                        acc[9 + j, i] += INV_FOUR_PI * (lt[1, qx] - lt[0, qy])


def _tasks(lo, hi, left, right) -> np.ndarray:
    """The cells of at most TASK_TARGETS points whose parents hold more (or the root)."""
    out, todo = [], [0]
    while todo:
        node = todo.pop()
        if hi[node] - lo[node] <= TASK_TARGETS or left[node] < 0:
            out.append(node)
        else:
            todo += [right[node], left[node]]
    return np.array(sorted(out), dtype=np.int64)


def check_parameters(order, theta, leaf_size, near_precision=DEFAULT_NEAR_PRECISION):
    """Clear errors for the accuracy parameters."""
    if near_precision not in NEAR_PRECISIONS:
        raise ValueError(f"tree near_precision must be one of {list(NEAR_PRECISIONS)}, got {near_precision!r}")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 2 <= order <= MAX_ORDER:
        raise ValueError(f"tree order must be a whole number in [2, {MAX_ORDER}] (2 = quadrupole: "
                         f"closed vortex loops have no monopole), got {order!r}")
    if isinstance(theta, bool) or not isinstance(theta, (int, float, np.floating)) or not 0.0 < theta < 1.0:
        raise ValueError(f"tree theta (cell radii over distance) must be in (0, 1), got {theta!r}")
    if isinstance(leaf_size, bool) or not isinstance(leaf_size, (int, np.integer)) or not 1 <= leaf_size <= 4096:
        raise ValueError(f"tree leaf_size must be a whole number in [1, 4096], got {leaf_size!r}")


class ParticleTree:
    """The source tree of a set of particles, (3, N) positions and strengths and (N,) cores
    squared, with every cell's moments; evaluate() sums it at any targets. near_precision:
    the arithmetic of the leaves summed directly (the expansions are always float64)."""

    def __init__(self, pos, alpha, sig2, *, order: int = DEFAULT_ORDER, theta: float = DEFAULT_THETA,
                 leaf_size: int = DEFAULT_LEAF_SIZE, near_precision: str = DEFAULT_NEAR_PRECISION):
        check_parameters(order, theta, leaf_size, near_precision)
        self.single = near_precision == "float32"
        pos = np.ascontiguousarray(pos, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[0] != 3 or pos.shape[1] == 0:
            raise ValueError(f"particle positions must have shape (3, N) with N >= 1, got {pos.shape}")
        self.order, self.theta, self.leaf_size = int(order), float(theta), int(leaf_size)
        perm, self.lo, self.hi, self.left, self.right = _build(pos, self.leaf_size)
        self.pos = np.ascontiguousarray(pos[:, perm])
        self.alpha = np.ascontiguousarray(np.asarray(alpha, dtype=np.float64)[:, perm])
        self.sig2 = np.ascontiguousarray(np.asarray(sig2, dtype=np.float64)[perm])
        tb = self.tables = _tables(self.order)
        self.centre, self.radius, self.s_min, self.s_max, self.s_mean = _cells(
            self.pos, self.lo, self.hi, self.sig2)
        self.moments = _moments(self.pos, self.alpha, self.lo, self.hi, self.left, self.right, self.centre, tb)

    def evaluate(self, tpos, tsig2, grad_from, u_out, g_out):
        """Add the velocity at every target (3, M) to u_out and the gradient at targets
        grad_from.. to g_out (9, M - grad_from). tsig2: the target's core squared for
        particle targets (mixed core (s_p^2 + s_q^2)/2), negative for plain points (each
        source's own core), as in particles_on_targets."""
        tpos = np.ascontiguousarray(tpos, dtype=np.float64)
        tsig2 = np.ascontiguousarray(tsig2, dtype=np.float64)
        m = tpos.shape[1]
        index = np.arange(m)
        # a target tree per kind of target (plain points or particles, with or without the
        # gradient), so that one core mixing rule and one task hold in every cell
        for want_grad in (False, True):
            for particle in (False, True):
                sel = index[((index >= grad_from) == want_grad) & ((tsig2 >= 0.0) == particle)]
                if sel.size:
                    self._evaluate_kind(tpos, tsig2, sel, want_grad, particle, u_out, g_out, grad_from)

    def _evaluate_kind(self, tpos, tsig2, sel, want_grad, particle, u_out, g_out, grad_from):
        tb = self.tables
        perm, lo, hi, left, right = _build(np.ascontiguousarray(tpos[:, sel]), self.leaf_size)
        idx = sel[perm]
        pos = np.ascontiguousarray(tpos[:, idx])
        tca = 0.5 if particle else 1.0
        ts2 = np.ascontiguousarray(tsig2[idx])
        centre, radius, cb_min, cb_max, cb_mean = _cells(pos, lo, hi, 0.5 * ts2 if particle else np.zeros(idx.size))
        tasks = _tasks(lo, hi, left, right)
        loc = np.zeros((lo.shape[0], 3, tb.n))
        acc = np.zeros((12, idx.size))
        work = idx.size * self.pos.shape[1]
        run_blocks(_fmm_tasks, tasks.size, work, tasks, pos, ts2, tca, lo, hi, left, right, centre, radius,
                   cb_min, cb_max, cb_mean, self.pos, self.alpha, self.sig2, self.lo, self.hi, self.left,
                   self.right, self.centre, self.radius, self.s_min, self.s_max, self.s_mean, self.moments,
                   tb.order, tb.minus1, tb.minus2, tb.fact, tb.inv_fact, tb.m2l_count, tb.m2l_idx, tb.down_src,
                   tb.down_diff, tb.down_start, tb.plus1, tb.plus2, self.theta, self.theta ** (self.order + 1),
                   bool(want_grad), self.single, _CONSTANTS["float64"], loc, acc, block=1, chunks_per_thread=8)
        u_out[:, idx] += acc[:3]
        if want_grad:
            g_out[:, idx - grad_from] += acc[3:]


def tree_on_targets(tpos, tsig2, spos, salpha, ssig2, grad_from, u_out, g_out, *, order: int = DEFAULT_ORDER,
                    theta: float = DEFAULT_THETA, leaf_size: int = DEFAULT_LEAF_SIZE,
                    near_precision: str = DEFAULT_NEAR_PRECISION):
    """particles_on_targets(..., n_vel=N, ...) by the fast multipole method: velocity of the
    sources at every target added to u_out (3, M), gradient at targets grad_from.. added to
    g_out (9, M - grad_from)."""
    ParticleTree(spos, salpha, ssig2, order=order, theta=theta, leaf_size=leaf_size,
                 near_precision=near_precision).evaluate(
        tpos, tsig2, grad_from, u_out, g_out)
