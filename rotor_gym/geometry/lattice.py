"""Katz-Plotkin vortex-ring lattice on the camber surface of each blade.

For panel (i, j) (i chordwise from the leading edge, j spanwise from the root) of a blade
cut into N_c x N_s panels:
- the ring's leading segment lies at the panel's quarter chord, so ring nodes sit a quarter
  panel chord behind the panel nodes and the last ring row ends a quarter panel behind the
  trailing edge (Katz & Plotkin sec. 12.3);
- the collocation point is at the panel's three-quarter chord, mid-span;
- the normal comes from the panel diagonals and points to the lifting side;
- the ring orientation is (i,j) -> (i,j+1) -> (i+1,j+1) -> (i+1,j): a positive
  circulation lifts.
Pitch rotates each section about its quarter-chord (feathering) axis; precone then tilts
the blade about e_psi; the azimuth rotation is applied by the solver.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import math

import numpy as np
from numba import njit

from .. import _checks
from .rotor import SPACINGS


@dataclass(frozen=True)
class LocalLattice:
    """One blade at azimuth 0, hub at the origin (all arrays float64)."""

    ring_nodes: np.ndarray  # (N_c+1, N_s+1, 3)
    panel_nodes: np.ndarray  # (N_c+1, N_s+1, 3) geometric panel corners
    collocation: np.ndarray  # (N_c, N_s, 3)
    normals: np.ndarray  # (N_c, N_s, 3) unit, lifting side
    areas: np.ndarray  # (N_c, N_s)
    span_nodes_m: np.ndarray  # (N_s+1,)
    strip_r_m: np.ndarray  # (N_s,) strip mid radius
    strip_width_m: np.ndarray  # (N_s,)
    strip_chord_m: np.ndarray  # (N_s,)


class LatticeStations(NamedTuple):
    """What a blade's lattice takes from its geometry that does not depend on the pitch:
    radii, chord fractions, chords and camber at them (one set per collective-independent
    input of build_local_lattice; Simulation keeps one and builds lattices from it)."""

    r_nodes: np.ndarray
    r_mid: np.ndarray
    xi_panel: np.ndarray
    xi_ring: np.ndarray
    xi_col: np.ndarray
    chord_nodes: np.ndarray
    chord_mid: np.ndarray
    camber_panel: np.ndarray
    camber_ring: np.ndarray
    camber_col: np.ndarray


def lattice_stations(surface, n_chordwise: int, n_spanwise: int, spacing: str) -> LatticeStations:
    _checks.integer("n_chordwise", n_chordwise, 1, 64)
    _checks.integer("n_spanwise", n_spanwise, 1, 512)
    _checks.choice("spanwise_spacing", spacing, SPACINGS)
    r_nodes = np.asarray(surface.span_stations_m(n_spanwise, spacing), dtype=float)
    xi_panel = np.linspace(0.0, 1.0, n_chordwise + 1)
    xi_ring = xi_panel + 0.25 / n_chordwise
    xi_col = (np.arange(n_chordwise) + 0.75) / n_chordwise
    r_mid = 0.5 * (r_nodes[1:] + r_nodes[:-1])

    def f8(a):
        return np.asarray(a, dtype=float)

    return LatticeStations(r_nodes, r_mid, xi_panel, xi_ring, xi_col, f8(surface.chord_at_m(r_nodes)),
                           f8(surface.chord_at_m(r_mid)), f8(surface.camber_z_over_c(xi_panel)),
                           f8(surface.camber_z_over_c(xi_ring)), f8(surface.camber_z_over_c(xi_col)))


def _section_points(surface, r, xi, chord, camber, collective_deg, trig=None):
    """Points of the camber surface at radii r (n_r,) and chord fractions xi (n_xi,), whose
    chords and camber are given (trig: _pitch_trig of the same radii, if computed)."""
    cos_t, sin_t = _pitch_trig(surface, r, collective_deg) if trig is None else trig
    beta = np.radians(surface.precone_deg)
    out = np.empty((xi.shape[0], r.shape[0], 3))
    _rotated_sections(r, xi, chord, camber, cos_t, sin_t, float(np.cos(beta)), float(np.sin(beta)), out)
    return out


def _pitch_trig(surface, r, collective_deg):
    """cos and sin of the sections' pitch at radii r."""
    theta = np.radians(surface.pitch_at_deg(r, collective_deg))
    return np.cos(theta), np.sin(theta)


@njit(cache=True, nogil=True)
def _rotated_sections(r, xi, chord, camber, cos_t, sin_t, cos_b, sin_b, out):
    # each point of a section: a quarter chord behind the leading edge (along -e_psi) and
    # on the camber line, pitched by theta about the quarter-chord axis, then tilted by the
    # precone; compiled without fast-math, so rounded as the numpy expressions were
    for i in range(xi.shape[0]):
        for j in range(r.shape[0]):
            d = (xi[i] - 0.25) * chord[j]  # along the chord, towards the trailing edge
            y0 = -d  # the chord runs towards -e_psi
            z0 = camber[i] * chord[j]
            y = y0 * cos_t[j] - z0 * sin_t[j]
            z = y0 * sin_t[j] + z0 * cos_t[j]
            x = r[j]
            out[i, j, 0] = x * cos_b - z * sin_b
            out[i, j, 1] = y
            out[i, j, 2] = x * sin_b + z * cos_b


@njit(cache=True, nogil=True)
def _panel_normals(nodes):
    """Unit normals (n_c, n_s, 3) and areas (n_c, n_s) of the panels of a node grid, from
    the diagonals d1 = (i+1, j+1) - (i, j) and d2 = (i, j+1) - (i+1, j): n = d1 x d2 / |d1 x d2|,
    area |d1 x d2| / 2; compiled without fast-math, rounded as the numpy expressions were."""
    nc, ns = nodes.shape[0] - 1, nodes.shape[1] - 1
    normals = np.empty((nc, ns, 3))
    areas = np.empty((nc, ns))
    for i in range(nc):
        for j in range(ns):
            a0 = nodes[i + 1, j + 1, 0] - nodes[i, j, 0]
            a1 = nodes[i + 1, j + 1, 1] - nodes[i, j, 1]
            a2 = nodes[i + 1, j + 1, 2] - nodes[i, j, 2]
            b0 = nodes[i, j + 1, 0] - nodes[i + 1, j, 0]
            b1 = nodes[i, j + 1, 1] - nodes[i + 1, j, 1]
            b2 = nodes[i, j + 1, 2] - nodes[i + 1, j, 2]
            c0 = a1 * b2 - a2 * b1
            c1 = a2 * b0 - a0 * b2
            c2 = a0 * b1 - a1 * b0
            norm = math.sqrt((c0 * c0 + c1 * c1) + c2 * c2)
            normals[i, j, 0] = c0 / norm
            normals[i, j, 1] = c1 / norm
            normals[i, j, 2] = c2 / norm
            areas[i, j] = 0.5 * norm
    return normals, areas


def build_local_lattice(surface, n_chordwise: int, n_spanwise: int, spacing: str, collective_deg: float,
                        stations: LatticeStations | None = None) -> LocalLattice:
    """The lattice of one blade at this collective (stations: lattice_stations of the same
    surface and numbers, if already computed)."""
    st = lattice_stations(surface, n_chordwise, n_spanwise, spacing) if stations is None else stations
    r_nodes, r_mid = st.r_nodes, st.r_mid
    at_nodes = _pitch_trig(surface, r_nodes, collective_deg)
    panel_nodes = _section_points(surface, r_nodes, st.xi_panel, st.chord_nodes, st.camber_panel, collective_deg,
                                  at_nodes)
    ring_nodes = _section_points(surface, r_nodes, st.xi_ring, st.chord_nodes, st.camber_ring, collective_deg, at_nodes)
    collocation = _section_points(surface, r_mid, st.xi_col, st.chord_mid, st.camber_col, collective_deg)
    # With the span along +e_r and the chord along -e_psi, the diagonals' d1 x d2 points to
    # the lifting side, the side a positive ring circulation pushes the blade towards.
    normals, areas = _panel_normals(panel_nodes)
    return LocalLattice(
        ring_nodes=ring_nodes,
        panel_nodes=panel_nodes,
        collocation=collocation,
        normals=normals,
        areas=areas,
        span_nodes_m=r_nodes.copy(),
        strip_r_m=r_mid.copy(),
        strip_width_m=np.diff(r_nodes),
        strip_chord_m=st.chord_mid.copy(),
    )


def rotation_z(psi: float) -> np.ndarray:
    """Rotation matrix by psi (rad) about the z axis (the shaft)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
