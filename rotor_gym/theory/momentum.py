"""Momentum theory for hover and axial climb (Leishman ch. 2; physics.md sec. 1)."""

from __future__ import annotations

import math


def hover_inflow_ratio(ct: float) -> float:
    """lambda_h = v_h / (Omega R) = sqrt(C_T / 2)."""
    return math.sqrt(max(ct, 0.0) / 2.0)


def ideal_power_coefficient(ct: float) -> float:
    """C_P,ideal = C_T^(3/2) / sqrt(2) in hover."""
    return max(ct, 0.0) ** 1.5 / math.sqrt(2.0)


def figure_of_merit(ct: float, cp: float) -> float:
    """FM = C_P,ideal / C_P (NaN when C_P <= 0)."""
    if cp <= 0.0:
        return float("nan")
    return ideal_power_coefficient(ct) / cp


def climb_induced_ratio(vc_over_vh: float) -> float:
    """v / v_h = -Vc/(2 v_h) + sqrt((Vc/(2 v_h))^2 + 1) in axial climb (Vc >= 0)."""
    x = 0.5 * vc_over_vh
    return -x + math.sqrt(x * x + 1.0)


def profile_power_coefficient(solidity: float, cd0: float) -> float:
    """C_P0 = sigma c_d0 / 8 for a uniform profile-drag coefficient."""
    return solidity * cd0 / 8.0
