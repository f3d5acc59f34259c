"""Closed-form rotor theory used as cross-checks."""

from .momentum import (
    climb_induced_ratio,
    figure_of_merit,
    hover_inflow_ratio,
    ideal_power_coefficient,
    profile_power_coefficient,
)

__all__ = ["hover_inflow_ratio", "ideal_power_coefficient", "figure_of_merit", "climb_induced_ratio", "profile_power_coefficient"]
