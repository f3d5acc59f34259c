"""The wake's azimuthal circulation (studies.wake_circulation), against vortex rings of known
circulation."""

import numpy as np
import pytest

from rotor_gym.studies import wake_circulation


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
