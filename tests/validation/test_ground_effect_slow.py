"""Caradonna-Tung rotor in ground effect at the default settings (slow: each sweep about 50
minutes on two cores). Each run is 20 revolutions, its figures the means of the last 5 (the 8 deg C_T at
fixed collective drifts until about the 15th revolution, and the trim follows it), as
`rotor-gym ground-effect` runs them by default.

Set ROTOR_GYM_RESULTS_DIR to keep the sweeps as JSON and PNG.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from rotor_gym import get_rotor
from rotor_gym.studies import ground_effect_sweep, plot_ground_effect

pytestmark = pytest.mark.slow

HEIGHTS = [3.0, 2.0, 1.5, 1.0, 0.75, 0.5]
RUN = dict(revolutions=20.0, average_revolutions=5.0, jobs=2)
MEASURED_CT_8DEG = 0.00459  # Caradonna & Tung (1981), the fixed-thrust sweep's target


def _keep(sweep, name):
    out = os.environ.get("ROTOR_GYM_RESULTS_DIR")
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / f"{name}.json").write_text(json.dumps(sweep, indent=1))
        plot_ground_effect(sweep, Path(out) / f"{name}.png")


@pytest.fixture(scope="module")
def fixed_collective():
    sweep = ground_effect_sweep(get_rotor("caradonna-tung"), HEIGHTS, collective_deg=8.0, **RUN)
    _keep(sweep, "ground_effect_fixed_collective_8deg")
    return sweep


def test_thrust_rises_monotonically_towards_the_ground(fixed_collective):
    ratios = [r["T_IGE_over_T_OGE"] for r in fixed_collective["heights"]]
    assert all(b > a for a, b in zip(ratios, ratios[1:])), ratios


def test_thrust_at_three_radii_within_2_percent_of_out_of_ground_effect(fixed_collective):
    assert abs(fixed_collective["heights"][0]["T_IGE_over_T_OGE"] - 1.0) < 0.02


def test_stable_twenty_revolutions_at_half_a_radius(fixed_collective):
    low = fixed_collective["heights"][-1]
    assert low["height_over_R"] == 0.5
    assert np.isfinite(low["CT"]) and low["max_particle_speed_over_tip"] < 2.0


@pytest.fixture(scope="module")
def fixed_thrust():
    sweep = ground_effect_sweep(get_rotor("caradonna-tung"), HEIGHTS, thrust_coefficient=MEASURED_CT_8DEG, **RUN)
    _keep(sweep, "ground_effect_fixed_thrust")
    return sweep


def test_power_falls_towards_the_ground_at_fixed_thrust(fixed_thrust):
    p = [r["P_IGE_over_P_OGE"] for r in fixed_thrust["heights"]]
    assert all(b < a for a, b in zip(p, p[1:])), p


def test_the_power_ratios_are_at_constant_thrust(fixed_thrust):
    """A power ratio at fixed thrust means something only where the trim reached it."""
    misses = {r["height_over_R"]: r["trim_converged"] for r in fixed_thrust["heights"]}
    assert fixed_thrust["oge"]["trim_converged"] and all(misses.values()), misses
