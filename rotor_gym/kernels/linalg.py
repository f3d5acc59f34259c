"""Dense LU factorisation with partial pivoting, in numba.

The influence matrix is small (blades x rings) but refactored whenever the collective or
the height changes. LAPACK through numpy picks code paths by memory alignment, so the
same matrix can give answers that differ in the last bit from one call to the next; a
plain LU gives bit-identical results, which seeded rollouts and snapshot/restore rely on.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def lu_factor(a):
    """Return (lu, piv) of a square matrix (a is not modified)."""
    n = a.shape[0]
    lu = a.copy()
    piv = np.arange(n)
    for k in range(n):
        p = k
        big = abs(lu[k, k])
        for i in range(k + 1, n):
            v = abs(lu[i, k])
            if v > big:
                big = v
                p = i
        if big == 0.0:
            raise ZeroDivisionError("singular matrix")
        if p != k:
            for j in range(n):
                t = lu[k, j]
                lu[k, j] = lu[p, j]
                lu[p, j] = t
            t2 = piv[k]
            piv[k] = piv[p]
            piv[p] = t2
        inv = 1.0 / lu[k, k]
        for i in range(k + 1, n):
            f = lu[i, k] * inv
            lu[i, k] = f
            if f != 0.0:
                for j in range(k + 1, n):
                    lu[i, j] -= f * lu[k, j]
    return lu, piv


@njit(cache=True)
def lu_solve(lu, piv, b):
    n = lu.shape[0]
    x = np.empty(n)
    for i in range(n):
        x[i] = b[piv[i]]
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= lu[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * x[j]
        x[i] = s / lu[i, i]
    return x
