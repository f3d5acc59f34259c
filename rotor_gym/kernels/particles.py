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

Images in z = 0: u_img(x) = R u(R x) and grad_img(x) = R grad(R x) R, R = diag(1, 1, -1).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._jit import parallel_and_serial

INV_FOUR_PI = 1.0 / (4.0 * math.pi)


@njit(cache=True, inline="always", fastmath=True)
def _sum_on_point(px, py, pz, ts2, sx, sy, sz, ax, ay, az, ss2, with_grad):
    """Velocity and gradient at one point from all sources (times 4 pi, sign folded)."""
    ux = 0.0
    uy = 0.0
    uz = 0.0
    g00 = 0.0
    g01 = 0.0
    g02 = 0.0
    g10 = 0.0
    g11 = 0.0
    g12 = 0.0
    g20 = 0.0
    g21 = 0.0
    g22 = 0.0
    n = sx.shape[0]
    mix = ts2 >= 0.0
    for j in range(n):
        dx = px - sx[j]
        dy = py - sy[j]
        dz = pz - sz[j]
        r2 = dx * dx + dy * dy + dz * dz
        if mix:
            s2 = 0.5 * (ts2 + ss2[j])
        else:
            s2 = ss2[j]
        dd = r2 + s2
        inv_sqrt = 1.0 / math.sqrt(dd)
        inv = inv_sqrt * inv_sqrt
        inv5 = inv * inv * inv_sqrt
        q = (r2 + 2.5 * s2) * inv5
        cx = dy * az[j] - dz * ay[j]
        cy = dz * ax[j] - dx * az[j]
        cz = dx * ay[j] - dy * ax[j]
        ux -= q * cx
        uy -= q * cy
        uz -= q * cz
        if with_grad:
            f = 3.0 * (r2 + 3.5 * s2) * inv5 * inv
            fcx = f * cx
            fcy = f * cy
            fcz = f * cz
            qax = q * ax[j]
            qay = q * ay[j]
            qaz = q * az[j]
            # - q eps_ijm a_m: (0,1)->-a_z, (0,2)->+a_y, (1,0)->+a_z, (1,2)->-a_x, (2,0)->-a_y, (2,1)->+a_x
            g00 += fcx * dx
            g01 += fcx * dy - qaz
            g02 += fcx * dz + qay
            g10 += fcy * dx + qaz
            g11 += fcy * dy
            g12 += fcy * dz - qax
            g20 += fcz * dx - qay
            g21 += fcz * dy + qax
            g22 += fcz * dz
    return ux, uy, uz, g00, g01, g02, g10, g11, g12, g20, g21, g22


def _particles_on_points(tpos, tsig2, spos, salpha, ssig2, ground, with_grad, u_out, g_out):
    """Add the particles' velocity (3, M) and, if with_grad, gradient (9, M) at the targets.

    tsig2: (M,) target core squared for particle targets, or -1 for plain points.
    """
    m = tpos.shape[1]
    sx = spos[0]
    sy = spos[1]
    sz = spos[2]
    ax = salpha[0]
    ay = salpha[1]
    az = salpha[2]
    for i in prange(m):
        px = tpos[0, i]
        py = tpos[1, i]
        pz = tpos[2, i]
        ts2 = tsig2[i]
        ux, uy, uz, g00, g01, g02, g10, g11, g12, g20, g21, g22 = _sum_on_point(
            px, py, pz, ts2, sx, sy, sz, ax, ay, az, ssig2, with_grad
        )
        if ground:
            vx, vy, vz, h00, h01, h02, h10, h11, h12, h20, h21, h22 = _sum_on_point(
                px, py, -pz, ts2, sx, sy, sz, ax, ay, az, ssig2, with_grad
            )
            ux += vx
            uy += vy
            uz -= vz
            g00 += h00
            g01 += h01
            g02 -= h02
            g10 += h10
            g11 += h11
            g12 -= h12
            g20 -= h20
            g21 -= h21
            g22 += h22
        u_out[0, i] += INV_FOUR_PI * ux
        u_out[1, i] += INV_FOUR_PI * uy
        u_out[2, i] += INV_FOUR_PI * uz
        if with_grad:
            g_out[0, i] += INV_FOUR_PI * g00
            g_out[1, i] += INV_FOUR_PI * g01
            g_out[2, i] += INV_FOUR_PI * g02
            g_out[3, i] += INV_FOUR_PI * g10
            g_out[4, i] += INV_FOUR_PI * g11
            g_out[5, i] += INV_FOUR_PI * g12
            g_out[6, i] += INV_FOUR_PI * g20
            g_out[7, i] += INV_FOUR_PI * g21
            g_out[8, i] += INV_FOUR_PI * g22


SERIAL_WORK = 50_000
_particles_par, _particles_ser = parallel_and_serial(_particles_on_points, fastmath=True, error_model="numpy")


def particles_on_points(tpos, tsig2, spos, salpha, ssig2, ground, with_grad, u_out, g_out):
    """Add the particles' velocity (3, M) and, if with_grad, gradient (9, M) at the targets.

    Runs in parallel over targets, or serially when the work is too small to pay for
    starting the threads. tsig2: (M,) target core squared for particle targets, or -1.
    """
    work = tpos.shape[1] * spos.shape[1] * (2 if ground else 1)
    fn = _particles_ser if work < SERIAL_WORK else _particles_par
    fn(tpos, tsig2, spos, salpha, ssig2, ground, with_grad, u_out, g_out)


@njit(cache=True, parallel=True, fastmath=True)
def plain_soa_velocity_gradient(tx, ty, tz, tsig2, sx, sy, sz, ax, ay, az, ssig2, ux, uy, uz, grad):
    """Reference for the benchmark: the same arithmetic as particles_on_points (no images)
    written as the plainest structure-of-arrays loop, one accumulator array per output."""
    m = tx.shape[0]
    n = sx.shape[0]
    for i in prange(m):
        for j in range(n):
            dx = tx[i] - sx[j]
            dy = ty[i] - sy[j]
            dz = tz[i] - sz[j]
            r2 = dx * dx + dy * dy + dz * dz
            s2 = 0.5 * (tsig2[i] + ssig2[j])
            dd = r2 + s2
            q = (r2 + 2.5 * s2) / dd**2.5
            f = 3.0 * (r2 + 3.5 * s2) / dd**3.5
            cx = dy * az[j] - dz * ay[j]
            cy = dz * ax[j] - dx * az[j]
            cz = dx * ay[j] - dy * ax[j]
            ux[i] -= INV_FOUR_PI * q * cx
            uy[i] -= INV_FOUR_PI * q * cy
            uz[i] -= INV_FOUR_PI * q * cz
            grad[0, i] += INV_FOUR_PI * (f * cx * dx)
            grad[1, i] += INV_FOUR_PI * (f * cx * dy - q * az[j])
            grad[2, i] += INV_FOUR_PI * (f * cx * dz + q * ay[j])
            grad[3, i] += INV_FOUR_PI * (f * cy * dx + q * az[j])
            grad[4, i] += INV_FOUR_PI * (f * cy * dy)
            grad[5, i] += INV_FOUR_PI * (f * cy * dz - q * ax[j])
            grad[6, i] += INV_FOUR_PI * (f * cz * dx - q * ay[j])
            grad[7, i] += INV_FOUR_PI * (f * cz * dy + q * ax[j])
            grad[8, i] += INV_FOUR_PI * (f * cz * dz)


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
    rate = stretching_rate(grad, alpha, scheme)  # validates the scheme name too
    if scheme == "none":
        return alpha
    g = grad.reshape(3, 3, -1)
    # (N, i, j): the matrix M of each particle, du_j/dx_i (transposed) or du_i/dx_j (classic)
    m = np.transpose(g, (2, 1, 0)) if scheme == "transposed" else np.transpose(g, (2, 0, 1))
    rhs = (alpha + 0.5 * dt * rate).T
    return np.ascontiguousarray(np.linalg.solve(np.eye(3)[None] - 0.5 * dt * m, rhs[..., None])[..., 0].T)


def relax_to_vorticity(alpha: np.ndarray, grad: np.ndarray, factor: float) -> np.ndarray:
    """Pedrizzetti relaxation: turn each strength towards the local smoothed vorticity.

    a <- (1 - f) a + f |a| w/|w|, w = curl u at the particle from the velocity gradient.
    The particle field is not exactly divergence-free; left alone, strengths that drift out
    of line with the vorticity they induce are stretched without bound. Relaxation keeps
    them aligned and leaves the magnitudes as they are.
    """
    w = np.stack([grad[7] - grad[5], grad[2] - grad[6], grad[3] - grad[1]])
    wn = np.linalg.norm(w, axis=0)
    an = np.linalg.norm(alpha, axis=0)
    ok = wn > 1e-12 * np.max(wn, initial=0.0)
    out = alpha.copy()
    out[:, ok] = (1.0 - factor) * alpha[:, ok] + factor * an[ok] * w[:, ok] / wn[ok]
    return out
