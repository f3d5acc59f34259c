"""Camber lines of the lifting surfaces (the vortex lattice lies on the camber line)."""

from __future__ import annotations

import re

import numpy as np

_NACA4 = re.compile(r"^(?:NACA)?\s*(\d)(\d)(\d\d)$", re.IGNORECASE)


def parse_airfoil(name: str) -> tuple[float, float]:
    """Return (max camber m, its chordwise position p) for 'flat' or a NACA 4-digit name.

    Thickness is irrelevant to a vortex-lattice (thin-surface) model, so NACA 0012 is a
    flat plate.
    """
    if not isinstance(name, str):
        raise ValueError(f"airfoil must be a string such as 'flat' or 'NACA0012', got {name!r}")
    if name.strip().lower() in ("flat", "flat-plate", "flat_plate"):
        return 0.0, 0.0
    match = _NACA4.match(name.strip())
    if not match:
        raise ValueError(
            f"airfoil must be 'flat' or a NACA 4-digit designation like 'NACA2412', got {name!r}"
        )
    m = int(match.group(1)) / 100.0
    p = int(match.group(2)) / 10.0
    if m > 0.0 and not 0.0 < p < 1.0:
        raise ValueError(
            f"airfoil {name!r}: cambered NACA 4-digit sections need the camber position digit in [1, 9]"
        )
    return m, p


def camber_line(xi: np.ndarray, m: float, p: float) -> np.ndarray:
    """NACA 4-digit mean line z_c/c at chord fraction xi (0 = leading edge, 1 = trailing edge).

    Beyond the trailing edge (the last ring row of a Katz-Plotkin lattice reaches a quarter
    panel behind it) the line continues along its trailing-edge tangent.
    """
    xi = np.asarray(xi, dtype=float)
    if m == 0.0:
        return np.zeros_like(xi)
    x = np.clip(xi, 0.0, 1.0)
    front = m / p**2 * (2.0 * p * x - x**2)
    back = m / (1.0 - p) ** 2 * ((1.0 - 2.0 * p) + 2.0 * p * x - x**2)
    z = np.where(x < p, front, back)
    slope_te = m / (1.0 - p) ** 2 * (2.0 * p - 2.0)
    return np.where(xi > 1.0, z + slope_te * (xi - 1.0), z)
