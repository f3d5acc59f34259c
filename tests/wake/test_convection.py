"""The wake's speed check (wake/convection.checked_speed)."""

import numpy as np
import pytest

from rotor_gym.errors import SolverDivergenceError
from rotor_gym.wake.convection import checked_speed


def test_speed_is_the_largest_velocity_over_the_reference_and_a_nan_anywhere_is_divergence():
    rng = np.random.default_rng(2)
    vn = rng.normal(size=(17, 3))
    vp = rng.normal(size=(3, 40))
    largest = max(np.linalg.norm(vn, axis=1).max(), np.linalg.norm(vp, axis=0).max())
    assert checked_speed(vn, vp, 2.0, 20.0, 5) == largest / 2.0
    assert checked_speed(np.zeros((0, 3)), vp, 1.0, 20.0, 5) == np.linalg.norm(vp, axis=0).max()
    assert checked_speed(vn, np.zeros((3, 0)), 1.0, 20.0, 5) == np.linalg.norm(vn, axis=1).max()
    with pytest.raises(SolverDivergenceError, match="step 7"):
        checked_speed(vn, vp, 1.0, 0.5 * largest, 7)
    for where in ("nodes", "particles"):
        bad_n, bad_p = vn.copy(), vp.copy()
        if where == "nodes":
            bad_n[3, 1] = np.nan
        else:
            bad_p[2, 30] = np.nan
        with pytest.raises(SolverDivergenceError):
            checked_speed(bad_n, bad_p, 1.0, 20.0, 7)
