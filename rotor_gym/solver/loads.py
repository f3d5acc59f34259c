"""Blade loads (physics.md sec. 7): Kutta-Joukowski on every bound segment with the local
relative velocity, plus the unsteady rho dG/dt A n per panel; optional uniform profile
drag; rotorcraft coefficients and sectional lift of blade 0 (worked out when read)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from ..errors import SolverDivergenceError
from ..geometry.lattice import rotation_z
from ..kernels.vectors import _rigid_velocity, cross, rigid_velocity


@dataclass
class Loads:
    """Loads at one time step (SI units, rotorcraft convention).

    The sectional loads of blade 0 (`strip_lift_n_m`, `strip_cl`) are worked out when first
    read, from the segment forces and velocities the step kept: the environment reads only
    the totals, and the strips cost it as much as the totals did. Empty from a model
    without blades (the BEMT twin)."""

    thrust_n: float
    torque_nm: float
    power_w: float
    CT: float
    CQ: float
    CP: float
    strip_r_m: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    strip_gamma: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    # what the strips are worked out from (_StripInputs), dropped once they are
    strip_inputs: object = field(default=None, repr=False, compare=False)
    _strips: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def _strip_values(self) -> tuple:
        if self._strips is None:
            if self.strip_inputs is None:
                self._strips = (np.zeros(0), np.zeros(0))
            else:
                self._strips = _strip_loads(self.strip_inputs)
                self.strip_inputs = None
        return self._strips

    @property
    def strip_lift_n_m(self) -> np.ndarray:
        """Lift per unit span of each strip of blade 0 (N/m)."""
        return self._strip_values()[0]

    @property
    def strip_cl(self) -> np.ndarray:
        """Section lift coefficient of each strip of blade 0, on the kinematic dynamic pressure."""
        return self._strip_values()[1]


class _StripInputs(NamedTuple):
    """Blade 0's segment forces and relative velocities, its panels' unsteady forces and the
    kinematics of one step: all that the sectional loads need."""

    force: np.ndarray  # (segments of blade 0, 3)
    f_unst: np.ndarray  # (nc, ns, 3)
    urel: np.ndarray  # (segments of blade 0, 3)
    lattice: object
    nc: int
    nsw: int
    n_hub: int
    rho: float
    azimuth_rad: float
    hub: np.ndarray
    freestream: np.ndarray
    velocity_args: tuple  # rigid_velocity's (hub_z, omega, climb, theta_dot, precone_rad)


def _strip_loads(si: _StripInputs) -> tuple:
    """(lift per unit span, section lift coefficient) of blade 0's strips."""
    nc, nsw, nh = si.nc, si.nsw, si.n_hub
    n_span_seg = (nc + 1) * nsw
    f0 = si.force
    # spanwise segments go to their strip, streamwise ones half/half
    fs = f0[:n_span_seg].reshape(nc + 1, nsw, 3)[:, nh:].sum(axis=0)
    ft = f0[n_span_seg:].reshape(nc, nsw + 1, 3)[:, nh:].sum(axis=0)
    strip_force = fs + 0.5 * (ft[:-1] + ft[1:]) + si.f_unst.sum(axis=0)
    lat = si.lattice
    r_strip = lat.strip_r_m
    width = lat.strip_width_m
    chord = lat.strip_chord_m
    rot = rotation_z(si.azimuth_rad)
    e_r = rot @ np.array([1.0, 0.0, 0.0])
    # section relative velocity at the bound segments of each strip
    ur = si.urel[:n_span_seg].reshape(nc + 1, nsw, 3)[:-1, nh:].mean(axis=0)
    ur = ur - np.outer(ur @ e_r, e_r)
    e_l = cross(ur, e_r)
    e_l /= np.maximum(np.linalg.norm(e_l, axis=1, keepdims=True), 1e-300)
    lift = np.einsum("ij,ij->i", strip_force, e_l) / np.abs(width)
    v_kin = si.freestream - rigid_velocity(si.hub + np.outer(r_strip, e_r), *si.velocity_args)
    v_kin = v_kin - np.outer(v_kin @ e_r, e_r)
    q_ref = 0.5 * si.rho * np.sum(v_kin**2, axis=1) * chord
    return lift, lift / np.maximum(q_ref, 1e-300)


@njit(cache=True, nogil=True)
def _segment_forces(x1, x2, gb, te_gamma, te_offset, per_blade, lifting, u_mid, freestream, hub_z, omega, climb,
                    theta_dot, cos_beta, sin_beta, rho, gamma, gamma_prev, dt, areas, panel_nodes, normals):
    """Kutta-Joukowski force on every bound segment (S, 3), the relative velocity there
    (S, 3), the unsteady force of every panel (nb, nc, ns, 3), and the z components of
    their moments about the hub, compiled without fast-math: each value rounded as the
    numpy expressions of the loads were (rho G (u_rel x l); rho (dG/dt A) n; the moment
    arm from the segment's midpoint or the panel's centre)."""
    s = x1.shape[0]
    mid = np.empty((s, 3))
    for i in range(s):
        for c in range(3):
            mid[i, c] = 0.5 * (x1[i, c] + x2[i, c])
    v_blade = np.empty((s, 3))
    _rigid_velocity(mid, hub_z, omega, climb, theta_dot, cos_beta, sin_beta, v_blade)
    force = np.empty((s, 3))
    urel = np.empty((s, 3))
    mom_z = np.empty(s)
    nsw = te_gamma.shape[1]
    for i in range(s):
        g = gb[i]
        b, j = i // per_blade, i % per_blade
        if te_offset <= j < te_offset + nsw:
            g = g + te_gamma[b, j - te_offset]
        for c in range(3):
            urel[i, c] = (u_mid[i, c] + freestream[c]) - v_blade[i, c]
        l0 = x2[i, 0] - x1[i, 0]
        l1 = x2[i, 1] - x1[i, 1]
        l2 = x2[i, 2] - x1[i, 2]
        rg = rho * g
        if lifting[j]:
            f0 = rg * (urel[i, 1] * l2 - urel[i, 2] * l1)
            f1 = rg * (urel[i, 2] * l0 - urel[i, 0] * l2)
            f2 = rg * (urel[i, 0] * l1 - urel[i, 1] * l0)
        else:
            f0 = f1 = f2 = 0.0
        force[i, 0], force[i, 1], force[i, 2] = f0, f1, f2
        mom_z[i] = (mid[i, 0] - 0.0) * f1 - (mid[i, 1] - 0.0) * f0
    nb, nc, ns = gamma.shape
    f_unst = np.empty((nb, nc, ns, 3))
    mom_u_z = np.empty(nb * nc * ns)
    k = 0
    for b in range(nb):
        for i in range(nc):
            for j in range(ns):
                w = rho * (((gamma[b, i, j] - gamma_prev[b, i, j]) / dt) * areas[i, j])
                for c in range(3):
                    f_unst[b, i, j, c] = w * normals[b, i, j, c]
                cx = 0.25 * (((panel_nodes[b, i, j, 0] + panel_nodes[b, i, j + 1, 0]) + panel_nodes[b, i + 1, j, 0])
                             + panel_nodes[b, i + 1, j + 1, 0])
                cy = 0.25 * (((panel_nodes[b, i, j, 1] + panel_nodes[b, i, j + 1, 1]) + panel_nodes[b, i + 1, j, 1])
                             + panel_nodes[b, i + 1, j + 1, 1])
                mom_u_z[k] = (cx - 0.0) * f_unst[b, i, j, 1] - (cy - 0.0) * f_unst[b, i, j, 0]
                k += 1
    return force, urel, f_unst, mom_z, mom_u_z


def blade_loads(sim, st, geo, bound, u_mid) -> Loads:
    """Loads of simulation `sim` (its configuration) in state st, the bound circulation
    solved, from the induced velocity u_mid at the bound-segment midpoints (geo: the blade
    geometry of st, bound: its bound segments).

    u_mid covers the first sim.nw blades' segments: every blade, or with blade symmetry
    blade 0 alone, whose forces then stand for each of the sim.nb identical blades."""
    lat = geo["lattice"]
    nb, nc, nsw, nh = sim.nw, sim.nc, sim.nsw, sim.n_hub
    hub = np.array([0.0, 0.0, st.hub_z])
    per_blade = bound[0].shape[0] // sim.nb
    n = nb * per_blade
    x1b, x2b, gb = (np.ascontiguousarray(a[:n]) for a in bound)
    # the trailing-edge segment also carries the newest wake ring (same nodes)
    te_gamma = st.wake_gamma[:, 0] if st.wake_gamma.shape[1] > 0 else np.zeros((nb, 0))
    # the hub strip is a model of the root vortex's path, not a lifting surface
    lifting = np.ones((nc + 1, nsw), dtype=bool)
    lifting[:, :nh] = False
    lifting = np.concatenate([lifting.ravel(), np.ones(nc * (nsw + 1), dtype=bool)])
    velocity_args = sim.blade_kinematics(st)
    hub_z, omega, climb, theta_dot, precone = velocity_args
    force, urel, f_unst, mom_z, mom_u_z = _segment_forces(
        x1b, x2b, gb, np.ascontiguousarray(te_gamma, dtype=np.float64), nc * nsw, per_blade, lifting,
        np.ascontiguousarray(u_mid, dtype=np.float64), st.freestream, hub_z, omega, climb,
        theta_dot, math.cos(precone), math.sin(precone), sim.rho, np.ascontiguousarray(st.gamma[:nb]),
        np.ascontiguousarray(st.gamma_prev[:nb]), sim.dt, lat.areas, np.ascontiguousarray(geo["panel_nodes"][:nb]),
        np.ascontiguousarray(geo["normals"][:nb]))
    # math.fsum: exactly rounded, so the totals do not depend on memory alignment
    # (numpy's SIMD sums do), and seeded runs repeat to the last bit
    thrust = math.fsum(force[:, 2]) + math.fsum(f_unst[..., 2].ravel())
    torque = -(math.fsum(mom_z) + math.fsum(mom_u_z))
    thrust *= sim.nb // nb
    torque *= sim.nb // nb

    cd0 = sim.settings.profile_drag_cd0
    if cd0 > 0.0 and sim.omega > 0.0:
        # uniform profile drag on every blade strip, opposing rotation: the strip's
        # torque is 1/2 rho Omega^2 c cd0 times the integral of r^3 over the strip
        rn = lat.span_nodes_m
        r4 = np.abs(rn[1:] ** 4 - rn[:-1] ** 4) / 4.0
        torque += sim.nb * math.fsum(0.5 * sim.rho * sim.omega**2 * lat.strip_chord_m * cd0 * r4)
    gamma_strip = st.gamma[0, -1].copy()
    power = torque * sim.omega
    A = math.pi * sim.R**2
    vt = sim.omega * sim.R
    if vt > 0:
        ct = thrust / (sim.rho * A * vt**2)
        cq = torque / (sim.rho * A * sim.R * vt**2)
    else:
        ct = cq = float("nan")
    if not (math.isfinite(thrust) and math.isfinite(torque)):
        raise SolverDivergenceError(st.step_index, "loads are not finite")
    strips = _StripInputs(force[:per_blade], f_unst[0], urel[:per_blade], lat, nc, nsw, nh, sim.rho, st.azimuth_rad,
                          hub, st.freestream.copy(), velocity_args)
    return Loads(thrust, torque, power, ct, cq, cq, strip_r_m=lat.strip_r_m.copy(), strip_gamma=gamma_strip,
                 strip_inputs=strips)
