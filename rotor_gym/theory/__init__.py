"""Closed-form rotor theory used as cross-checks."""

from .bemt import BEMTResult, InflowLag, bemt, bemt_annuli
from .ground_effect import cheeseman_bennett_power_ratio, cheeseman_bennett_thrust_ratio, hayden_power_ratio
from .momentum import (
    climb_induced_ratio,
    figure_of_merit,
    hover_inflow_ratio,
    ideal_power_coefficient,
    profile_power_coefficient,
)

__all__ = [
    "bemt",
    "bemt_annuli",
    "BEMTResult",
    "InflowLag",
    "cheeseman_bennett_thrust_ratio",
    "cheeseman_bennett_power_ratio",
    "hayden_power_ratio",
    "hover_inflow_ratio",
    "ideal_power_coefficient",
    "figure_of_merit",
    "climb_induced_ratio",
    "profile_power_coefficient",
]
