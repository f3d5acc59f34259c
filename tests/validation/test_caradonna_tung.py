"""Caradonna & Tung (1981) hover rotor at the default settings (slow: minutes each).

Measured: C_T = 0.00459 at 8 deg collective, 1250 rpm (validation.md). Run with
`pytest -m slow tests/validation`.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.theory import ideal_power_coefficient

pytestmark = pytest.mark.slow

MEASURED_CT_8DEG = 0.00459


def _keep(result, name):
    """With ROTOR_GYM_RESULTS_DIR set, keep the run's JSON there."""
    out = os.environ.get("ROTOR_GYM_RESULTS_DIR")
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / f"{name}.json").write_text(json.dumps(result.to_dict()))


@pytest.fixture(scope="module")
def hover8():
    result = Simulation(get_rotor("caradonna-tung"), 8.0).run(10.0)
    _keep(result, "caradonna_tung_8deg")
    return result


@pytest.mark.xfail(strict=True, reason="known gap (issue 12): at the defaults (projection relaxation, the 0.05 c core "
                   "grown with age) the 8 deg C_T is 12.1 % above the measurement after 10 revolutions (0.005145) and "
                   "9.7 % as the mean of revolutions 11-20; the loads are inviscid. strict: passing again is reported")
def test_thrust_at_8_deg_within_10_percent_of_measurement(hover8):
    assert abs(hover8.CT / MEASURED_CT_8DEG - 1.0) < 0.10


def test_thrust_steady_over_the_last_revolution(hover8):
    assert hover8.CT_last_rev_variation < 0.02


def test_power_above_momentum_ideal(hover8):
    assert hover8.FM < 1.0 and hover8.CP > ideal_power_coefficient(hover8.CT)


def test_tip_vortex_contracts_to_between_0_8_and_0_9(hover8):
    """validation.md: tip-vortex contraction settles near r/R = 0.8-0.9 (ideal 0.707)."""
    tv = hover8.tip_vortex
    age = np.asarray(tv["wake_age_deg"])
    r = np.asarray(tv["r_over_R"])
    z = np.asarray(tv["z_over_R"])
    settled = (age > 360) & (age < 720)
    assert 0.78 < np.median(r[settled]) < 0.92
    # slow descent until the next blade passes (180 deg), faster after
    early = np.polyfit(age[(age > 30) & (age < 170)], z[(age > 30) & (age < 170)], 1)[0]
    late = np.polyfit(age[(age > 200) & (age < 500)], z[(age > 200) & (age < 500)], 1)[0]
    assert 0 < early < late


@pytest.mark.parametrize("collective", [5.0, 12.0])
def test_other_collectives_run_and_order(collective, hover8):
    res = Simulation(get_rotor("caradonna-tung"), collective).run(10.0)
    _keep(res, f"caradonna_tung_{collective:g}deg")
    assert res.FM < 1.0
    assert (res.CT < hover8.CT) if collective < 8 else (res.CT > hover8.CT)


def test_convergence_doubling_spanwise_rings_and_halving_the_step():
    """The consistent refinement (both wake spacings at once, so the particle cores shrink in
    step). About 30 minutes alone on two cores (the fine run took 1718 s, 60 029 particles)."""
    base = Simulation(get_rotor("caradonna-tung"), 8.0).run(10.0)
    fine = Simulation(get_rotor("caradonna-tung"), 8.0, SolverSettings(n_spanwise=24, dpsi_deg=5.0)).run(10.0)
    assert abs(fine.CT / base.CT - 1.0) < 0.03


def _revolution_means_11_to_20(collective, settings):
    from rotor_gym.studies import revolution_means

    sim = Simulation(get_rotor("caradonna-tung"), collective, settings)
    return np.asarray(revolution_means(sim.run(20.0).CT_history, sim.steps_per_revolution)[10:20])


def test_twenty_revolutions_settle_at_5_deg_and_scale_with_collective_as_bemt():
    """20 revolutions at 5 and 8 deg at the defaults (relaxation_scheme="projection"; about
    4.5 minutes for both on a 2-core AMD EPYC). The 5 deg run settles (revolutions 16-20 within
    2 % of 11-15; the earlier "magnitude" scheme fell 8 %, docs/wake.md), and C_T(5)/C_T(8) is
    within 10 % of blade-element momentum theory's (with tip loss), a ratio that hardly
    depends on the lift slope the inviscid lattice lacks."""
    from rotor_gym.theory.bemt import bemt

    settings = SolverSettings()
    five = _revolution_means_11_to_20(5.0, settings)
    eight = _revolution_means_11_to_20(8.0, settings)
    assert abs(five[5:].mean() / five[:5].mean() - 1.0) < 0.02
    rotor = get_rotor("caradonna-tung")
    theory = bemt(rotor, 5.0).CT / bemt(rotor, 8.0).CT
    assert abs((five.mean() / eight.mean()) / theory - 1.0) < 0.10
