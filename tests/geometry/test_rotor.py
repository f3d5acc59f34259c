"""Geometry: validation of inputs, lattice construction rules (Katz & Plotkin sec. 12.3)."""

import dataclasses
import math

import numpy as np
import pytest

from rotor_gym import FixedWing, Rotor, get_rotor
from rotor_gym.geometry import build_local_lattice, span_fractions
from rotor_gym.geometry.airfoil import camber_line, parse_airfoil

BASE = dict(name="r", radius_m=1.0, chord_m=0.1, n_blades=2)


@pytest.mark.parametrize("field,value,fragment", [
    ("radius_m", 0.0, "radius_m must be > 0"),
    ("radius_m", -1.0, "radius_m must be > 0"),
    ("radius_m", float("nan"), "radius_m must be finite"),
    ("chord_m", 0.0, "chord_m must be finite and > 0"),
    ("chord_m", -0.1, "chord_m must be finite and > 0"),
    ("n_blades", 0, "n_blades must be an integer in [1, 32]"),
    ("root_cutout_r_over_R", 0.95, "root_cutout_r_over_R must be in [0.0, 0.9]"),
    ("rpm", float("inf"), "rpm must be finite"),
    ("air_density_kg_m3", 0.0, "air_density_kg_m3 must be > 0"),
    ("airfoil", "NACA12", "airfoil must be 'flat' or a NACA 4-digit"),
])
def test_bad_rotor_input_names_field_and_range(field, value, fragment):
    with pytest.raises(ValueError, match=fragment.replace("[", r"\[").replace("(", r"\(")):
        Rotor(**{**BASE, field: value})


def test_caradonna_tung_preset_matches_the_report():
    r = get_rotor("caradonna-tung")
    assert r.radius_m == 1.143 and r.chord_m == 0.1905 and r.n_blades == 2
    assert abs(r.solidity - 0.1061) < 5e-4
    assert abs(r.tip_speed_m_s / 340.3 - 0.439) < 0.002  # tip Mach 0.439 at 1250 rpm
    with pytest.raises(ValueError, match="rotor must be one of"):
        get_rotor("nope")


def test_chord_table_and_callable():
    r = Rotor(**{**BASE, "chord_m": ((0.2, 0.2), (1.0, 0.1))})
    np.testing.assert_allclose(r.chord_at_m(np.array([0.2, 0.6, 1.0])), [0.2, 0.15, 0.1])
    r2 = Rotor(**{**BASE, "chord_m": lambda x: 0.1 + 0.0 * x})
    assert abs(r2.mean_chord_m - 0.1) < 1e-12


def test_naca_camber_line():
    m, p = parse_airfoil("NACA2412")
    assert (m, p) == (0.02, 0.4)
    assert parse_airfoil("NACA0012") == (0.0, 0.0)
    z = camber_line(np.array([0.0, 0.4, 1.0]), m, p)
    np.testing.assert_allclose(z, [0.0, 0.02, 0.0], atol=1e-15)


@pytest.mark.parametrize("spacing", ["uniform", "cosine", "sine"])
def test_span_fractions_are_monotone_and_cluster_as_named(spacing):
    s = span_fractions(12, spacing)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    d = np.diff(s)
    if spacing == "cosine":
        assert d[-1] < d[6] and d[0] < d[6]
    if spacing == "sine":
        assert d[-1] < d[0]


def test_lattice_quarter_and_three_quarter_chord_rule():
    wing = FixedWing(span_m=4.0, chord_m=1.0)
    lat = build_local_lattice(wing, 4, 8, "uniform", 0.0)
    dc = 0.25
    # ring leading segments a quarter panel behind each panel's leading edge
    np.testing.assert_allclose(lat.ring_nodes[:, 0, 1] - lat.panel_nodes[:, 0, 1], -0.25 * dc, atol=1e-12)
    # collocation at three quarters of each panel's chord
    np.testing.assert_allclose(lat.collocation[:, 0, 1], 0.25 - (np.arange(4) + 0.75) * dc, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(lat.normals, axis=-1), 1.0)
    assert np.all(lat.normals[..., 2] > 0.999)  # flat plate at zero pitch: normals up
    np.testing.assert_allclose(lat.areas.sum(), 4.0)


def test_pitch_turns_the_leading_edge_up_and_precone_lifts_the_tip():
    flat = dataclasses.replace(get_rotor("caradonna-tung"), precone_deg=0.0)
    lat = build_local_lattice(flat, 4, 8, "cosine", 10.0)
    le, te = lat.panel_nodes[0, -1], lat.panel_nodes[-1, -1]
    assert le[1] > te[1] and le[2] > te[2]  # LE ahead (+e_psi) and up
    slope = math.degrees(math.atan2(le[2] - te[2], le[1] - te[1]))
    assert abs(slope - 10.0) < 1e-9
    coned = dataclasses.replace(flat, precone_deg=5.0)
    lat = build_local_lattice(coned, 4, 8, "cosine", 0.0)
    qc = lat.ring_nodes[0, :, :]  # first ring row, parallel to the feathering axis
    r = qc[:, 0]  # the feathering axis is e_r = x at azimuth 0
    cone = np.degrees(np.arctan2(qc[-1, 2] - qc[0, 2], r[-1] - r[0]))
    assert abs(cone - 5.0) < 1e-9  # precone raises the tip
