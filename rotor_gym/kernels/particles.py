"""Vortex particles with the Winckelmans-Leonard high-order algebraic kernel (physics.md sec. 3).

Particle p at x_p with vector strength a_p and core s; d = x - x_p, r = |d|, D = r^2 + s^2:

    u(x)        = -(1/4pi) sum_p q(r) (d x a_p),        q = (r^2 + 5 s^2/2) / D^(5/2)
    du_i/dx_j   =  (1/4pi) sum_p [ 3 (r^2 + 7 s^2/2)/D^(7/2) (d x a_p)_i d_j - q eps_ijm a_p,m ]

Particle-particle interactions use the symmetric core s_pq^2 = (s_p^2 + s_q^2)/2 so that
each pair's transposed-stretching contribution is antisymmetric and sum(a) is conserved
to round-off. A target that is not a particle (negative target core) sees each source
with its own core.

Arrays are structure-of-arrays: positions and strengths are (3, N) C-contiguous, so each
component is a contiguous float64 vector. Gradients come out as (9, M), row 3*i + j
holding du_i/dx_j.

Images in z = 0 are sources of their own (with_images): the image of a particle at
(x, y, z) with strength a is at (x, y, -z) with (-a_x, -a_y, a_z).
"""

from __future__ import annotations

import math

import numpy as np

from numba import njit

from ._jit import BLOCK, PendingBlocks, kernel, run_blocks, start_blocks, with_constants

INV_FOUR_PI = 1.0 / (4.0 * math.pi)


block = BLOCK  # targets per block; each compiled twin (_KERNELS) sees its own value
LANES = 8  # a block's targets are computed in whole groups of this many (float32 lanes of AVX2)
# Targets are taken in blocks; for each source the block's targets are updated
# together, so the compiler vectorises over targets, not over sources, and each target's
# sum runs over the sources in their order (rotor_gym/kernels/_jit.py).


def _particles_on_targets(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, consts, blk_lo, blk_hi):
    """Add the sources' velocity (3, M) at every target and their gradient (9, M - grad_from)
    at targets grad_from.. . Sources n_vel.. add to the gradient only.

    tsig2: (M,) target core squared for particle targets (mixed core (s_p^2 + s_q^2)/2),
    or a negative value for a plain point (each source's own core). Target blocks
    blk_lo..blk_hi. The arithmetic is in the dtype of the inputs (float64, or
    float32 for the single-precision path); consts holds the constants (0, 1/2, 1, 5/2, 7/2, 3)
    in that dtype, so that no literal promotes it. Outputs are float64. `block` is a
    compile-time constant of each compiled twin (_BLOCKS).
    """
    zero = consts[0]
    half = consts[1]
    one = consts[2]
    five_halves = consts[3]
    seven_halves = consts[4]
    three = consts[5]
    m = tpos.shape[1]
    n = spos.shape[1]
    for blk in range(blk_lo, blk_hi):
        i0 = blk * block
        nb = min(block, m - i0)
        # the lanes computed: nb rounded up to whole vectors, so that no target is left to a
        # scalar remainder loop (each costs as much as a vector of eight); the padding lanes
        # see a benign core and are not kept
        nv = min(block, (nb + LANES - 1) // LANES * LANES)
        acc = np.zeros((12, block), consts.dtype)
        ca = np.ones(block, consts.dtype)
        cb = np.zeros(block, consts.dtype)
        px = np.zeros(block, consts.dtype)
        py = np.zeros(block, consts.dtype)
        pz = np.zeros(block, consts.dtype)
        for k in range(nb):
            px[k] = tpos[0, i0 + k]
            py[k] = tpos[1, i0 + k]
            pz[k] = tpos[2, i0 + k]
            t = tsig2[i0 + k]
            # core squared seen by this target: ca * s_q^2 + cb
            ca[k] = half if t >= zero else one
            cb[k] = half * t if t >= zero else zero
        grad = i0 + nb > grad_from
        for j in range(n if grad else min(n_vel, n)):
            sx = spos[0, j]
            sy = spos[1, j]
            sz = spos[2, j]
            ax = salpha[0, j]
            ay = salpha[1, j]
            az = salpha[2, j]
            s2j = ssig2[j]
            wv = one if j < n_vel else zero
            if grad:
                for k in range(nv):
                    dx = px[k] - sx
                    dy = py[k] - sy
                    dz = pz[k] - sz
                    r2 = dx * dx + dy * dy + dz * dz
                    s2 = ca[k] * s2j + cb[k]
                    inv_sqrt = one / np.sqrt(r2 + s2)
                    inv = inv_sqrt * inv_sqrt
                    inv5 = inv * inv * inv_sqrt
                    q = (r2 + five_halves * s2) * inv5
                    cx = dy * az - dz * ay
                    cy = dz * ax - dx * az
                    cz = dx * ay - dy * ax
                    qw = q * wv
                    acc[0, k] -= qw * cx
                    acc[1, k] -= qw * cy
                    acc[2, k] -= qw * cz
                    f = three * (r2 + seven_halves * s2) * inv5 * inv
                    fcx = f * cx
                    fcy = f * cy
                    fcz = f * cz
                    qax = q * ax
                    qay = q * ay
                    qaz = q * az
                    # - q eps_ijm a_m: (0,1)->-a_z, (0,2)->+a_y, (1,0)->+a_z, (1,2)->-a_x, (2,0)->-a_y, (2,1)->+a_x
                    acc[3, k] += fcx * dx
                    acc[4, k] += fcx * dy - qaz
                    acc[5, k] += fcx * dz + qay
                    acc[6, k] += fcy * dx + qaz
                    acc[7, k] += fcy * dy
                    acc[8, k] += fcy * dz - qax
                    acc[9, k] += fcz * dx - qay
                    acc[10, k] += fcz * dy + qax
                    acc[11, k] += fcz * dz
            else:
                for k in range(nv):
                    dx = px[k] - sx
                    dy = py[k] - sy
                    dz = pz[k] - sz
                    r2 = dx * dx + dy * dy + dz * dz
                    s2 = ca[k] * s2j + cb[k]
                    inv_sqrt = one / np.sqrt(r2 + s2)
                    inv = inv_sqrt * inv_sqrt
                    q = (r2 + five_halves * s2) * inv * inv * inv_sqrt
                    acc[0, k] -= q * (dy * az - dz * ay)
                    acc[1, k] -= q * (dz * ax - dx * az)
                    acc[2, k] -= q * (dx * ay - dy * ax)
        for k in range(nb):
            i = i0 + k
            u_out[0, i] += INV_FOUR_PI * acc[0, k]
            u_out[1, i] += INV_FOUR_PI * acc[1, k]
            u_out[2, i] += INV_FOUR_PI * acc[2, k]
            if i >= grad_from:
                for c in range(9):
                    g_out[c, i - grad_from] += INV_FOUR_PI * acc[3 + c, k]


def with_images(pos, alpha, sig2):
    """The sources and their images in z = 0, concatenated: the image of a particle at
    (x, y, z) with strength (a_x, a_y, a_z) is at (x, y, -z) with (-a_x, -a_y, a_z), which
    is u_img(x) = R u(R x), R = diag(1, 1, -1), written as sources."""
    f8 = np.float64
    return _with_images(np.asarray(pos, dtype=f8), np.asarray(alpha, dtype=f8), np.asarray(sig2, dtype=f8))


@njit(cache=True, nogil=True)
def _with_images(pos, alpha, sig2):
    n = sig2.shape[0]
    ipos = np.empty((3, 2 * n))
    ialpha = np.empty((3, 2 * n))
    is2 = np.empty(2 * n)
    for i in range(n):
        for c in range(3):
            ipos[c, i] = pos[c, i]
            ialpha[c, i] = alpha[c, i]
        ipos[0, n + i] = pos[0, i]
        ipos[1, n + i] = pos[1, i]
        ipos[2, n + i] = -pos[2, i]
        ialpha[0, n + i] = -alpha[0, i]
        ialpha[1, n + i] = -alpha[1, i]
        ialpha[2, n + i] = alpha[2, i]
        is2[i] = sig2[i]
        is2[n + i] = sig2[i]
    return ipos, ialpha, is2


def filaments_as_particles(x1, x2, gamma, core, overlap, ground):
    """Filament segments x1 -> x2 (S, 3) of circulation gamma (S,) as particles: one per
    segment of non-zero circulation, at its midpoint, strength G l, core squared
    (overlap x max(|l|, core))^2 (core: (S,) filament cores); with their images in z = 0
    appended when ground (as with_images). Returns (pos (3, P), alpha (3, P), core^2 (P,))."""
    f8 = np.float64
    pos, alpha, s2 = _filaments_as_particles(np.ascontiguousarray(x1, dtype=f8), np.ascontiguousarray(x2, dtype=f8),
                                             np.ascontiguousarray(gamma, dtype=f8),
                                             np.ascontiguousarray(core, dtype=f8), float(overlap))
    return with_images(pos, alpha, s2) if ground else (pos, alpha, s2)


@njit(cache=True, nogil=True)
def _filaments_as_particles(x1, x2, gamma, core, overlap):
    # compiled without fast-math: each value rounded as the numpy expressions it replaced
    n = np.count_nonzero(gamma)
    pos = np.empty((3, n))
    alpha = np.empty((3, n))
    s2 = np.empty(n)
    k = 0
    for s in range(gamma.shape[0]):
        g = gamma[s]
        if g == 0.0:
            continue
        l0 = x2[s, 0] - x1[s, 0]
        l1 = x2[s, 1] - x1[s, 1]
        l2 = x2[s, 2] - x1[s, 2]
        for c in range(3):
            pos[c, k] = 0.5 * (x1[s, c] + x2[s, c])
        alpha[0, k], alpha[1, k], alpha[2, k] = g * l0, g * l1, g * l2
        r = overlap * max(math.sqrt(l0 * l0 + l1 * l1 + l2 * l2), core[s])
        s2[k] = r * r
        k += 1
    return pos, alpha, s2


PRECISIONS = ("float64", "float32")
_CONSTANTS = {p: np.array([0.0, 0.5, 1.0, 2.5, 3.5, 3.0], dtype=p) for p in PRECISIONS}
# one compiled twin per precision. Targets per block, interactions/s at N = 8000 (medians):
# on an AVX-512 Xeon float64 8: 0.85e9, 16: 0.87e9, float32 16: 1.69e9, 32: 1.91e9, 64: 1.95e9;
# on a 2-core AVX2 EPYC, float64 against the full-fastmath reference loop in the same process,
# two threads, 8 / 16 / 32 / 48 / 64: 0.69 / 0.81 / 0.88 / 0.92 / 0.92x (one thread 0.68 / 0.81 /
# 0.90 / 0.92 / 0.93x): more targets per block spread each source's loads over more of them.
# 64 is also the tree's leaf size. A target that needs no gradient but shares a block with
# one that does is summed by the gradient loop, so the bits depend on the block size (a
# compile-time constant), never on the threads.
_BLOCKS = {"float64": 8 * BLOCK, "float32": 8 * BLOCK}
_KERNELS = {p: kernel(with_constants(_particles_on_targets, "_" + p, block=_BLOCKS[p])) for p in PRECISIONS}


def particles_on_targets(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision="float64"):
    """Velocity of sources 0..n_vel-1 at every target (3, M), added to u_out, and gradient
    of all sources at targets grad_from.. (9, M - grad_from), added to g_out. No images:
    pass them as sources (with_images). precision "float32" does the arithmetic in single
    precision (about twice the interactions per second; outputs stay float64). The bits
    do not depend on the number of threads."""
    m = tpos.shape[1]
    compiled, args, block = _kernel_call(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision)
    run_blocks(compiled, m, m * spos.shape[1], *args, block=block)


def start_particles_on_targets(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision="float64",
                               *, first_targets=0, balance=None) -> PendingBlocks:
    """particles_on_targets begun: targets 0..first_targets-1 (and the rest of their block)
    are done on return; the others are begun on a worker thread when more than one thread is
    allowed and a BlockBalance is given, and are done once the returned job's finish()
    returns. The outputs hold the same bits as particles_on_targets gives."""
    compiled, args, block = _kernel_call(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision)
    return start_blocks(compiled, tpos.shape[1], *args, block=block, first_items=first_targets, balance=balance)


def _kernel_call(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, precision):
    """(compiled kernel, its arguments before the block range, targets per block)."""
    if precision not in _CONSTANTS:
        raise ValueError(f"precision must be one of {list(PRECISIONS)}, got {precision!r}")
    dt = np.dtype(precision)
    arrays = [np.ascontiguousarray(a, dtype=dt) for a in (tpos, tsig2, spos, salpha, ssig2)]
    args = (*arrays, int(n_vel), int(grad_from), u_out, g_out, _CONSTANTS[precision])
    return _KERNELS[precision], args, _BLOCKS[precision]


def particles_on_points(tpos, tsig2, spos, salpha, ssig2, ground, with_grad, u_out, g_out):
    """Add the particles' velocity (3, M) and, if with_grad, gradient (9, M) at the targets,
    with their images in z = 0 when ground. tsig2: (M,) target core squared for particle
    targets, or -1 for plain points."""
    if ground:
        spos, salpha, ssig2 = with_images(spos, salpha, ssig2)
    m = tpos.shape[1]
    particles_on_targets(tpos, tsig2, spos, salpha, ssig2, spos.shape[1], 0 if with_grad else m, u_out,
                         g_out if with_grad else np.zeros((9, 0)))


def stretching_rate(grad: np.ndarray, alpha: np.ndarray, scheme: str) -> np.ndarray:
    """d(alpha)/dt for (9, N) gradients and (3, N) strengths.

    classic:     (da/dt)_i = sum_j du_i/dx_j a_j
    transposed:  (da/dt)_i = sum_j du_j/dx_i a_j   (conserves sum(a); the default)
    """
    g = grad.reshape(3, 3, -1)
    if scheme == "transposed":
        return np.einsum("jin,jn->in", g, alpha)
    if scheme == "classic":
        return np.einsum("ijn,jn->in", g, alpha)
    if scheme == "none":
        return np.zeros_like(alpha)
    raise ValueError(f"stretching must be one of ['classic', 'none', 'transposed'], got {scheme!r}")


def stretch_step(alpha: np.ndarray, grad: np.ndarray, dt: float, scheme: str) -> np.ndarray:
    """Advance d(alpha)/dt = M alpha over dt with the gradient frozen, by the Cayley
    (implicit-midpoint) map alpha <- (I - dt/2 M)^-1 (I + dt/2 M) alpha.

    M is grad (classic) or its transpose. Inside a vortex core the gradient is mostly
    rotation, and explicit Euler multiplies |alpha| by sqrt(1 + (omega dt / 2)^2) every step:
    a spurious exponential growth once omega dt is of order one, which a 10 deg step reaches
    in the tip and starting vortices. The Cayley map turns a rotation into an exact rotation
    (no growth) and a strain into its second-order Pade approximation of exp(M dt).
    """
    if scheme not in ("classic", "transposed", "none"):
        stretching_rate(grad, alpha, scheme)  # raises, naming the allowed schemes
    if scheme == "none":
        return alpha
    out, singular = _cayley_solve(np.ascontiguousarray(alpha, dtype=np.float64),
                                  np.ascontiguousarray(grad, dtype=np.float64), float(dt), scheme == "transposed")
    if singular >= 0:
        raise np.linalg.LinAlgError(f"Singular matrix: the Cayley map's (I - dt/2 M) of particle {singular}")
    return out


@njit(cache=True, nogil=True)
def _cayley_system(alpha, grad, dt, transposed):
    """(I - dt/2 M) (N, 3, 3) and (I + dt/2 M) alpha (N, 3), M_ij = du_j/dx_i (transposed)
    or du_i/dx_j, each product and sum rounded as stretching_rate's einsum rounds it."""
    n = alpha.shape[1]
    h = 0.5 * dt
    matrix = np.empty((n, 3, 3))
    rhs = np.empty((n, 3))
    for p in range(n):
        for i in range(3):
            rate = 0.0
            for j in range(3):
                m = grad[3 * j + i, p] if transposed else grad[3 * i + j, p]
                rate += m * alpha[j, p]
                matrix[p, i, j] = (1.0 if i == j else 0.0) - h * m
            rhs[p, i] = alpha[i, p] + h * rate
    return matrix, rhs


@njit(cache=True, nogil=True)
def _cayley_solve(alpha, grad, dt, transposed):
    """The Cayley map's new strengths (3, N), and the first particle whose matrix is
    singular (-1: none). Each 3 x 3 system is solved by Gaussian elimination with partial
    pivoting in LAPACK's order of operations (getf2's left-looking columns: a column's
    update is one dot product subtracted, the multipliers scaled by the pivot's reciprocal;
    getrs's forward and back substitution, dividing by the pivots), compiled without
    fast-math: it gave the bits of numpy's np.linalg.solve on 418 290 random systems on the
    machine it was written on (a machine's LAPACK may order its sums otherwise, so
    tests/wake/test_stretching.py checks the residual and agreement to round-off), without
    a library call per particle."""
    matrix, rhs = _cayley_system(alpha, grad, dt, transposed)
    n = alpha.shape[1]
    out = np.empty((3, n))
    a = np.empty((3, 3))
    b = np.empty(3)
    piv = np.empty(3, np.int64)
    sfmin = 2.2250738585072014e-308  # LAPACK's dlamch('S'): below it the scaling divides
    for p in range(n):
        for i in range(3):
            for j in range(3):
                a[i, j] = matrix[p, i, j]
        singular = False
        for j in range(3):
            # the pivots found so far, applied to column j
            for i in range(j):
                k = piv[i]
                if k != i:
                    t = a[i, j]
                    a[i, j] = a[k, j]
                    a[k, j] = t
            # the unit lower triangle's solve of the column's upper part
            if j == 2:
                a[1, 2] = a[1, 2] - a[1, 0] * a[0, 2]
            # the rest of the column less the dot product of its row of L with the column's upper part
            for i in range(j, 3):
                d = 0.0
                for k in range(j):
                    d = d + a[i, k] * a[k, j]
                if j > 0:
                    a[i, j] = a[i, j] - d
            jp = j
            big = abs(a[j, j])
            for i in range(j + 1, 3):
                if abs(a[i, j]) > big:
                    big = abs(a[i, j])
                    jp = i
            piv[j] = jp
            if jp != j:
                for c in range(j + 1):
                    t = a[j, c]
                    a[j, c] = a[jp, c]
                    a[jp, c] = t
            pivot = a[j, j]
            if pivot == 0.0:
                singular = True
                break
            if abs(pivot) >= sfmin:
                r = 1.0 / pivot
                for i in range(j + 1, 3):
                    a[i, j] = a[i, j] * r
            else:
                for i in range(j + 1, 3):
                    a[i, j] = a[i, j] / pivot
        if singular:
            return out, p
        for i in range(3):
            b[i] = rhs[p, i]
        for i in range(3):
            k = piv[i]
            if k != i:
                t = b[i]
                b[i] = b[k]
                b[k] = t
        for i in range(3):
            for k in range(i + 1, 3):
                b[k] = b[k] - a[k, i] * b[i]
        for i in range(2, -1, -1):
            b[i] = b[i] / a[i, i]
            for k in range(i):
                b[k] = b[k] - a[k, i] * b[i]
        for i in range(3):
            out[i, p] = b[i]
    return out, -1


RELAXATION_SCHEMES = ("magnitude", "projection")


def relax_to_vorticity(alpha: np.ndarray, grad: np.ndarray, factor: float, scheme: str = "projection") -> np.ndarray:
    """Pedrizzetti relaxation: turn each strength towards the local smoothed vorticity
    w = curl u at the particle (from the velocity gradient), w^ = w/|w|.

    magnitude:   a <- (1 - f) a + f |a| w^
    projection:  a <- (1 - f) a + f (a . w^) w^

    The particle field is not exactly divergence-free; left alone, strengths that drift out
    of line with the vorticity they induce are stretched without bound. Both schemes bring
    them into line. 'magnitude' keeps |a| for a strength already near w^, but a strength
    that points against the local vorticity (a weaker structure of the opposite sense in a
    stronger one's smoothed field: a root vortex beside tip vortices) is wiped out (exactly
    against it, (2f - 1) of it is left each step) or, slightly off the line, shortened and
    turned round to w^: circulation is destroyed or created. 'projection' takes out only
    the part of a across the line of w: a strength keeps its sense and its component along
    w, and |a| never grows.
    """
    if scheme not in RELAXATION_SCHEMES:
        raise ValueError(f"relaxation_scheme must be one of {list(RELAXATION_SCHEMES)}, got {scheme!r}")
    return _relaxed(np.ascontiguousarray(alpha, dtype=np.float64), np.ascontiguousarray(grad, dtype=np.float64),
                    float(factor), scheme == "projection")


@njit(cache=True, nogil=True)
def _relaxed(alpha, grad, factor, projection):
    """relax_to_vorticity, compiled without fast-math (numpy's rounding, operation by
    operation): w = curl u from the gradient; strengths where |w| is below 1e-12 of the
    largest |w| are left as they are."""
    n = alpha.shape[1]
    w = np.empty((3, n))
    wn = np.empty(n)
    big = 0.0
    for p in range(n):
        w0 = grad[7, p] - grad[5, p]
        w1 = grad[2, p] - grad[6, p]
        w2 = grad[3, p] - grad[1, p]
        w[0, p], w[1, p], w[2, p] = w0, w1, w2
        wn[p] = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        big = max(big, wn[p])
    out = alpha.copy()
    keep = 1.0 - factor
    for p in range(n):
        if not wn[p] > 1e-12 * big:
            continue
        a0, a1, a2 = alpha[0, p], alpha[1, p], alpha[2, p]
        if projection:
            # a . w in the order numpy's einsum summed it on the masked copies this replaced
            # (x, z, then y), so that runs repeat those runs' bits
            scale = ((a0 * w[0, p] + a2 * w[2, p]) + a1 * w[1, p]) / wn[p]
        else:
            scale = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        fs = factor * scale
        for c in range(3):
            out[c, p] = keep * alpha[c, p] + fs * w[c, p] / wn[p]
    return out
