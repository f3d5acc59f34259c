"""The wake's azimuthal circulation (studies.wake_circulation), against vortex rings of known
circulation."""

import numpy as np
import pytest

from rotor_gym.studies import wake_circulation, wake_circulation_by_age


def _ring(radius, gamma, n, z=0.0, phase=0.0):
    th = phase + 2 * np.pi * np.arange(n) / n
    dl = 2 * np.pi * radius / n
    pos = np.stack([radius * np.cos(th), radius * np.sin(th), np.full(n, z)])
    alpha = gamma * dl * np.stack([-np.sin(th), np.cos(th), np.zeros(n)])
    return pos, alpha


@pytest.mark.parametrize("n", [7, 40])
def test_a_ring_gives_its_circulation_in_its_band_however_many_particles_carry_it(n):
    R = 2.0
    p1, a1 = _ring(0.9 * R, -1.5, n, z=-1.0, phase=0.3)
    p2, a2 = _ring(0.3 * R, 0.4, 2 * n, z=-3.0)
    axis = np.array([[0.0], [0.0], [-2.0]]), np.array([[0.0], [0.0], [5.0]])  # on the shaft: no azimuthal part
    pos = np.concatenate([p1, p2, axis[0]], axis=1)
    alpha = np.concatenate([a1, a2, axis[1]], axis=1)
    c = wake_circulation(pos, alpha, R)
    assert c["total"] == pytest.approx(-1.1, rel=1e-12)
    by = dict(zip(c["bands_over_R"][:-1], c["by_band"]))
    assert by[0.8] == pytest.approx(-1.5, rel=1e-12) and by[0.2] == pytest.approx(0.4, rel=1e-12)
    assert sum(abs(v) for k, v in by.items() if k not in (0.2, 0.8)) == 0.0


def test_a_strength_along_the_shaft_or_outwards_adds_nothing():
    pos = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, -1.0]])
    alpha = np.array([[3.0, 0.0], [0.0, 1.0], [2.0, 0.0]])  # radial and axial strengths
    assert wake_circulation(pos, alpha, 1.0)["total"] == 0.0


def test_each_revolution_of_wake_age_gives_the_rings_of_that_age_and_where_they_lie():
    R = 1.5
    young = _ring(0.95 * R, -2.0, 12, z=-0.1 * R)
    old = _ring(0.7 * R, -0.5, 30, z=-1.2 * R)
    older = _ring(0.3 * R, 0.8, 9, z=-2.0 * R)
    pos = np.concatenate([young[0], old[0], older[0]], axis=1)
    alpha = np.concatenate([young[1], old[1], older[1]], axis=1)
    age = np.concatenate([np.full(12, 0.4), np.full(30, 2.99), np.full(9, 3.0)])
    rows = wake_circulation_by_age(pos, alpha, age, R, hub_z_m=0.0)
    assert [r["age_revs"] for r in rows] == [[0, 1], [1, 2], [2, 3], [3, 4]]
    assert [r["n_particles"] for r in rows] == [12, 0, 30, 9]
    for row, gamma, r_over_R, depth in ((rows[0], -2.0, 0.95, 0.1), (rows[2], -0.5, 0.7, 1.2), (rows[3], 0.8, 0.3, 2.0)):
        assert row["total"] == pytest.approx(gamma, rel=1e-12)
        assert row["mean_r_over_R"] == pytest.approx(r_over_R, rel=1e-12)
        assert row["mean_depth_over_R"] == pytest.approx(depth, rel=1e-12)
    assert rows[1]["total"] == 0.0 and rows[1]["mean_r_over_R"] is None
    with pytest.raises(ValueError, match="age_revs"):
        wake_circulation_by_age(pos, alpha, age[:-1], R)
