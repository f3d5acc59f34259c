"""Reference kernels that `rotor-gym bench` measures the production particle kernel against.

The plainest correct direct sum of the Winckelmans-Leonard velocity and gradient
(physics.md sec. 3): a loop over targets, an inner loop over sources, twelve scalar
accumulators, one square root per interaction, 1/(4 pi) applied once per target,
error_model="numpy" (no zero-division checks in the loop), structure-of-arrays inputs.
It is compiled twice:

- `reference_same_flags`: the production kernel's fast-math flags (no reassociation),
  so the inner reduction cannot be vectorised over sources;
- `reference_fastmath`: numba's full fastmath=True, which lets LLVM reorder the sum and
  vectorise it over sources. Its summation order is the compiler's choice and is not
  reproducible between a compiled and a cached kernel; it is the speed a float64 direct
  sum reaches on this machine, and the one the production kernel is judged against.
"""

from __future__ import annotations

import math
import types

from numba import njit, prange

from rotor_gym.kernels._jit import FASTMATH

INV_FOUR_PI = 1.0 / (4.0 * math.pi)


def _reference(tx, ty, tz, tsig2, sx, sy, sz, ax, ay, az, ssig2, u, grad):
    m = tx.shape[0]
    n = sx.shape[0]
    for i in prange(m):
        px = tx[i]
        py = ty[i]
        pz = tz[i]
        ts2 = tsig2[i]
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
        for j in range(n):
            dx = px - sx[j]
            dy = py - sy[j]
            dz = pz - sz[j]
            r2 = dx * dx + dy * dy + dz * dz
            s2 = 0.5 * (ts2 + ssig2[j])
            inv_sqrt = 1.0 / math.sqrt(r2 + s2)
            inv = inv_sqrt * inv_sqrt
            inv5 = inv * inv * inv_sqrt
            q = (r2 + 2.5 * s2) * inv5
            f = 3.0 * (r2 + 3.5 * s2) * inv5 * inv
            cx = dy * az[j] - dz * ay[j]
            cy = dz * ax[j] - dx * az[j]
            cz = dx * ay[j] - dy * ax[j]
            ux -= q * cx
            uy -= q * cy
            uz -= q * cz
            g00 += f * cx * dx
            g01 += f * cx * dy - q * az[j]
            g02 += f * cx * dz + q * ay[j]
            g10 += f * cy * dx + q * az[j]
            g11 += f * cy * dy
            g12 += f * cy * dz - q * ax[j]
            g20 += f * cz * dx - q * ay[j]
            g21 += f * cz * dy + q * ax[j]
            g22 += f * cz * dz
        u[0, i] = INV_FOUR_PI * ux
        u[1, i] = INV_FOUR_PI * uy
        u[2, i] = INV_FOUR_PI * uz
        grad[0, i] = INV_FOUR_PI * g00
        grad[1, i] = INV_FOUR_PI * g01
        grad[2, i] = INV_FOUR_PI * g02
        grad[3, i] = INV_FOUR_PI * g10
        grad[4, i] = INV_FOUR_PI * g11
        grad[5, i] = INV_FOUR_PI * g12
        grad[6, i] = INV_FOUR_PI * g20
        grad[7, i] = INV_FOUR_PI * g21
        grad[8, i] = INV_FOUR_PI * g22


def _named(fn, suffix):
    clone = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    clone.__qualname__ = fn.__qualname__ + suffix
    return clone


reference_same_flags = njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")(
    _named(_reference, "_same_flags"))
reference_fastmath = njit(cache=True, parallel=True, fastmath=True, error_model="numpy")(
    _named(_reference, "_fastmath"))
