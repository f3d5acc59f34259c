"""Momentum theory and blade-element theory with uniform momentum inflow, hover and climb
(rotor_gym/theory/momentum.py) against their closed forms."""

import math

import pytest

from rotor_gym.theory.momentum import climb_induced_ratio, uniform_inflow_thrust_coefficient

SIGMA, A = 0.0424, 2.0 * math.pi


@pytest.mark.parametrize("climb", [0.0, 0.01, 0.05, 0.1])
def test_climb_thrust_satisfies_both_blade_element_and_momentum_balances(climb):
    theta = math.radians(12.0)
    ct = uniform_inflow_thrust_coefficient(SIGMA, theta, A, climb_inflow=climb)
    lam = 2.0 * (theta / 3.0 - ct / (0.5 * SIGMA * A))  # blade-element: C_T = (sigma a/2)(theta/3 - lambda/2)
    lam_i = lam - climb
    assert lam_i > 0.0
    assert 2.0 * lam_i * lam == pytest.approx(ct, rel=1e-12)  # momentum: C_T = 2 lambda_i (lambda_c + lambda_i)
    # the induced inflow follows the climb relation of momentum theory, v/v_h against V_c/v_h
    lam_h = math.sqrt(ct / 2.0)
    assert lam_i / lam_h == pytest.approx(climb_induced_ratio(climb / lam_h), rel=1e-12)


def test_climb_thrust_falls_with_climb_and_joins_hover_continuously():
    theta = math.radians(8.0)
    cts = [uniform_inflow_thrust_coefficient(SIGMA, theta, A, climb_inflow=c) for c in (0.0, 1e-10, 0.02, 0.04, 0.08)]
    assert cts[1] == pytest.approx(cts[0], rel=1e-8)
    assert all(a > b for a, b in zip(cts[1:], cts[2:]))


def test_a_climb_beyond_the_working_state_is_refused_naming_it():
    with pytest.raises(ValueError, match="climb_inflow"):
        uniform_inflow_thrust_coefficient(SIGMA, math.radians(8.0), A, climb_inflow=0.1)
    with pytest.raises(ValueError, match="climb_inflow"):
        uniform_inflow_thrust_coefficient(SIGMA, math.radians(8.0), A, climb_inflow=-0.01)
