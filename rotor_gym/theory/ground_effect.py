"""Empirical ground-effect models (physics.md sec. 9); z = rotor height above the ground."""

from __future__ import annotations

import numpy as np


def cheeseman_bennett_thrust_ratio(z_over_R):
    """T_IGE / T_OGE at constant power: 1 / (1 - (R / 4z)^2) (Cheeseman & Bennett 1955).

    Singular at z/R = 0.25; meant for z/R >~ 0.5.
    """
    z = np.asarray(z_over_R, dtype=float)
    return 1.0 / (1.0 - (1.0 / (4.0 * z)) ** 2)


def cheeseman_bennett_power_ratio(z_over_R):
    """Induced P_IGE / P_OGE at constant thrust: 1 - (R / 4z)^2."""
    z = np.asarray(z_over_R, dtype=float)
    return 1.0 - (1.0 / (4.0 * z)) ** 2


def hayden_power_ratio(z_over_R):
    """Induced P_IGE / P_OGE at constant thrust, Hayden (1976) flight-test fit:
    1 / (0.9926 + 0.0379 (2R / z)^2)."""
    z = np.asarray(z_over_R, dtype=float)
    return 1.0 / (0.9926 + 0.0379 * (2.0 / z) ** 2)
