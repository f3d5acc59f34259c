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


def uniform_inflow_thrust_coefficient(solidity: float, theta_75_rad: float, lift_slope: float = 2.0 * math.pi, *,
                                      climb_inflow: float = 0.0) -> float:
    """Blade-element theory with the uniform inflow of momentum theory (Leishman eq. 3.58):
    C_T = (sigma a / 2)(theta_0.75 / 3 - lambda / 2), exact for a linearly twisted,
    constant-chord blade from the axis to the tip without tip loss, with lambda =
    lambda_c + lambda_i and the momentum balance C_T = 2 lambda_i lambda (hover:
    lambda = sqrt(C_T / 2)). Eliminating C_T: 2 lambda^2 + (k/2 - 2 lambda_c) lambda -
    k theta_0.75 / 3 = 0 with k = sigma a / 2. In hover a negative pitch gives the mirror
    image, a negative thrust; in climb (climb_inflow = V_c / (Omega R) > 0) the pitch must
    keep the rotor in its normal working state, C_T > 0, i.e. lambda_c < 2 theta_0.75 / 3."""
    lam_c = float(climb_inflow)
    if not (math.isfinite(lam_c) and lam_c >= 0.0):
        raise ValueError(f"climb_inflow must be >= 0 (hover or axial climb), got {climb_inflow!r}")
    k = 0.5 * solidity * lift_slope
    theta = abs(theta_75_rad) if lam_c == 0.0 else theta_75_rad  # hover: the mirror image below
    limit = 2.0 * theta / 3.0
    if lam_c > 0.0 and not lam_c < limit:
        raise ValueError(f"climb_inflow={lam_c!r} leaves no thrust at theta_0.75 = {theta_75_rad!r} rad; allowed: "
                         f"[0, {limit:.4g}) (the normal working state)")
    bq = 0.5 * k - 2.0 * lam_c
    lam = (-bq + math.sqrt(bq * bq + 8.0 * k * theta / 3.0)) / 4.0
    return math.copysign(k * (theta / 3.0 - 0.5 * lam), theta_75_rad)
