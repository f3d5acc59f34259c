"""The reward's per-step costs in flight time: the same at every preset's step (the
environment's other conventions are tests/envs/test_landing.py's)."""

import numpy as np
import pytest

from rotor_gym.envs import RotorGroundEffectEnv


def test_the_per_step_costs_are_per_second_of_flight_at_every_step():
    """Effort, smoothness and the step cost are per 4 ms of flight: over the same 16 ms with
    the collective slewing at its rate limit, half-step's eight 2 ms steps cost what
    default's four 4 ms steps cost, and the effort is the hover-power fraction times dt / 4 ms."""
    sums = {}
    for preset in ("default", "half-step"):
        env = RotorGroundEffectEnv(fidelity=preset)
        env.reset(seed=2)
        assert env.cost_per_step == pytest.approx(env.sim_dt / 0.004, rel=1e-12)
        sums[preset] = {"smoothness": 0.0, "step_cost": 0.0}
        for _ in range(round(0.016 / env.sim_dt)):
            _, _, term, _, info = env.step(np.array([1.0], dtype=np.float32))
            assert not term
            for k in sums[preset]:
                sums[preset][k] += info[f"reward_{k}"]
            power = info["torque_nm"] * env.sim.omega
            assert info["reward_effort"] == pytest.approx(
                -env.config.effort_weight * env.sim_dt / 0.004 * power / env.hover_power, rel=1e-9)
    c = RotorGroundEffectEnv().config
    for preset, total in sums.items():
        assert total["step_cost"] == pytest.approx(-4 * c.step_cost, rel=1e-12), preset
        assert total["smoothness"] == pytest.approx(-4 * c.smoothness_weight, rel=1e-9), preset
