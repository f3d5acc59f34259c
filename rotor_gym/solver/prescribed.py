"""The vortex-lattice blades with a prescribed hover wake (Landgrebe 1972, in the form Young
1974 gives it; physics.md sec. 8, thesis eqs. 2.35-2.45), converged on thrust by iteration.

Wake geometry, wake age psi (rad) behind the blade, psi_b = 2 pi / N_b, z down negative,
lengths over R, theta_1 the linear twist in degrees, sigma the solidity:

- tip vortex:  z = k1 psi (psi <= psi_b),  k1 psi_b + k2 (psi - psi_b) after;
               r = A + (1 - A) exp(-lambda psi),  A = 0.78,  lambda = 0.145 + 27 C_T;
               k1 = -0.25 (C_T/sigma + 0.001 theta_1),  k2 = -(1.41 + 0.0141 theta_1) sqrt(C_T/2);
- inboard sheet: z varies linearly in the release radius between its inner edge,
               z_0 = 0 (psi <= pi/2), k20 (psi - pi/2) after, k20 = (theta_1/128)(0.45 theta_1 + 18) sqrt(C_T/2),
               and its outer edge, z_1 = k11 psi (psi <= psi_b), k11 psi_b + k21 (psi - psi_b) after,
               k11 = -2.2 sqrt(C_T/2), k21 = -2.7 sqrt(C_T/2); radius r = r_release r_tip(psi).

(With the usual negative twist of a rotor blade, k20 < 0 and the sheet's inner edge descends;
for an untwisted blade, such as Caradonna-Tung's, k20 = 0 and it stays in the rotor plane.)

The blades are the solver's vortex-ring lattice. The trailing edge's outermost node trails
the tip vortex; every other trailing-edge node trails a filament of the sheet. The wake is
steady: every wake ring of a strip carries the circulation of the strip's trailing-edge ring,
so only the trailing filaments remain, closed at the end of the wake. The circulations solve
the flow-tangency condition with the wake's influence in the matrix; the thrust (Kutta-
Joukowski on the bound segments, the solver's loads) sets the geometry of the next iteration,
starting from the thrust without a wake, until C_T changes by less than `tolerance`
(relative). Like any prescribed wake it holds only where its empirical descent rates hold:
hover, out of ground effect.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import _checks
from ..errors import SolverDivergenceError
from ..theory.bemt import bemt
from ..theory.momentum import figure_of_merit
from ..wake.rings import grid_segments
from .loads import blade_loads
from .settings import SolverSettings
from .uvlm import Simulation

TIP_CONTRACTION = 0.78
# How the trailers inboard of the tip follow the wake: Landgrebe's inboard sheet, or the tip
# vortex's own descent and contraction scaled by each one's release radius (a rigid sheet:
# the wake's geometry then does not depend on where the trailers leave the blade, so refining
# the blade's strips refines only the lattice and the quadrature of one fixed wake)
SHEETS = ("landgrebe", "tip")


@dataclass(frozen=True)
class LandgrebeWake:
    """The constants of Landgrebe's hover wake for a thrust coefficient."""

    CT: float
    solidity: float
    twist_deg: float
    n_blades: int

    @property
    def k1(self) -> float:
        return -0.25 * (self.CT / self.solidity + 0.001 * self.twist_deg)

    @property
    def k2(self) -> float:
        return -(1.41 + 0.0141 * self.twist_deg) * math.sqrt(self.CT / 2.0)

    @property
    def decay(self) -> float:
        return 0.145 + 27.0 * self.CT

    @property
    def k20(self) -> float:
        return (self.twist_deg / 128.0) * (0.45 * self.twist_deg + 18.0) * math.sqrt(self.CT / 2.0)

    @property
    def k11(self) -> float:
        return -2.2 * math.sqrt(self.CT / 2.0)

    @property
    def k21(self) -> float:
        return -2.7 * math.sqrt(self.CT / 2.0)

    def tip(self, psi: np.ndarray):
        """(r/R, z/R) of the tip vortex at wake ages psi (rad)."""
        psi_b = 2.0 * math.pi / self.n_blades
        z = np.where(psi <= psi_b, self.k1 * psi, self.k1 * psi_b + self.k2 * (psi - psi_b))
        r = TIP_CONTRACTION + (1.0 - TIP_CONTRACTION) * np.exp(-self.decay * psi)
        return r, z

    def sheet(self, psi: np.ndarray, r_release: float):
        """(r/R, z/R) of the sheet filament released at r_release (over R)."""
        psi_b = 2.0 * math.pi / self.n_blades
        z_in = np.where(psi <= 0.5 * math.pi, 0.0, self.k20 * (psi - 0.5 * math.pi))
        z_out = np.where(psi <= psi_b, self.k11 * psi, self.k11 * psi_b + self.k21 * (psi - psi_b))
        r_tip, _ = self.tip(psi)
        return r_release * r_tip, z_in + (z_out - z_in) * r_release

    def as_dict(self) -> dict:
        return {**asdict(self), "k1": self.k1, "k2": self.k2, "lambda": self.decay, "k20": self.k20,
                "k11": self.k11, "k21": self.k21}


@dataclass
class PrescribedWakeResult:
    """Outcome of prescribed_wake_hover: the converged loads and the iteration history."""

    rotor: str
    collective_deg: float
    CT: float
    CQ: float
    CP: float
    FM: float
    converged: bool
    iterations: int
    CT_iterations: list
    wake_revolutions: float
    wake: dict
    spanwise: dict = field(default_factory=dict)
    sheet: str = "landgrebe"

    def to_dict(self) -> dict:
        return asdict(self)


def _wake_nodes(sim: Simulation, geo, wake: LandgrebeWake, psi: np.ndarray, sheet: str = "landgrebe") -> np.ndarray:
    """(nb, n_age, nsw + 1, 3) nodes of every blade's wake grid: row 0 the trailing edge;
    the inboard trailers on Landgrebe's sheet or, with sheet="tip", on the tip vortex's law."""
    te = geo["ring_nodes"][:, -1]  # (nb, nsw+1, 3)
    hub = sim.hub
    rel = te - hub
    r0 = np.hypot(rel[..., 0], rel[..., 1]) / sim.R
    az0 = np.arctan2(rel[..., 1], rel[..., 0])
    nodes = np.empty((sim.nb, psi.size) + te.shape[1:])
    n_nodes = te.shape[1]
    for j in range(n_nodes):
        if j == n_nodes - 1 or sheet == "tip":
            r, z = wake.tip(psi)
            r = r * r0[0, j]  # starts at its trailing-edge node exactly
        else:
            r, z = wake.sheet(psi, r0[0, j])
        for b in range(sim.nb):
            # the wake of a blade turning about +z trails behind it: azimuth minus wake age
            az = az0[b, j] - psi
            nodes[b, :, j, 0] = hub[0] + sim.R * r * np.cos(az)
            nodes[b, :, j, 1] = hub[1] + sim.R * r * np.sin(az)
            nodes[b, :, j, 2] = te[b, j, 2] + sim.R * z
    return nodes


def _wake_segments(sim: Simulation, nodes: np.ndarray, gamma_te: np.ndarray):
    """Segments of the steady wake grids: gamma_te (nb, nsw) on every row of strip k (the
    interior cross segments carry zero net circulation; Simulation._segment_velocity skips
    them)."""
    rows = nodes.shape[1] - 1
    parts = [grid_segments(nodes[b], np.repeat(gamma_te[b][None], rows, axis=0)) for b in range(sim.nb)]
    return tuple(np.concatenate([p[c] for p in parts]) for c in range(3))


def _velocity(sim: Simulation, points: np.ndarray, segs) -> np.ndarray:
    """Velocity of segments at points (M, 3), through the solver's own filament sum."""
    u = np.zeros_like(points)
    sim._segment_velocity(points, segs, u)
    return u


def prescribed_wake_hover(rotor, collective_deg: float = 8.0, settings: SolverSettings | None = None, *,
                          wake_revolutions: float = 20.0, max_iterations: int = 10,
                          tolerance: float = 1e-3, ct_start: float | None = None,
                          sheet: str = "landgrebe") -> PrescribedWakeResult:
    """Hover loads of `rotor` at `collective_deg` with Landgrebe's prescribed wake, converged
    on C_T by the thesis's loop: the first geometry from the BEMT thrust (or ct_start), every
    next one from the last C_T, until C_T changes by less than `tolerance` (relative).

    settings: the blade lattice and filament core (the solver's SolverSettings; its wake
    settings do not apply); wake_revolutions: the length of the prescribed wake, sampled
    every settings.dpsi_deg of wake age; ct_start: the C_T of the first geometry (default:
    blade-element momentum theory's); sheet: "landgrebe" (the inboard sheet of the module's
    docstring) or "tip" (every trailer on the tip vortex's descent and contraction, scaled by
    its release radius: a rigid wake whose shape does not depend on the blade's strips).
    With max_iterations=1 the geometry is that of ct_start: one fixed wake."""
    if not collective_deg > 0.0:
        raise ValueError(f"collective_deg={collective_deg!r} must be > 0: the prescribed hover wake needs a "
                         "thrusting rotor")
    settings = settings or SolverSettings()
    _checks.in_range("wake_revolutions", wake_revolutions, 1.0, 200.0)
    _checks.integer("max_iterations", max_iterations, 1, 100)
    _checks.in_range("tolerance", tolerance, 1e-12, 0.5)
    _checks.choice("sheet", sheet, SHEETS)
    sim = Simulation(rotor, collective_deg, settings.with_(blade_symmetry=False, free_wake=False))
    geo = sim.blade_geometry(azimuth_rad=0.0)
    nb, nc, ns = sim.nb, sim.nc, sim.ns
    col = geo["collocation"].reshape(-1, 3)
    nrm = geo["normals"].reshape(-1, 3)
    a_bound = sim._influence_matrix(sim.state)
    rhs = -np.einsum("ij,ij->i", -sim.blade_velocity(sim.state, col), nrm)
    x1b, x2b = sim._bound_geometry(geo)
    mid = 0.5 * (x1b + x2b)
    n_age = int(round(wake_revolutions * 360.0 / settings.dpsi_deg))
    psi = np.arange(n_age + 1) * math.radians(settings.dpsi_deg)

    def solve(wake):
        nodes = _wake_nodes(sim, geo, wake, psi, sheet)
        a = a_bound.copy()
        # a unit circulation in a trailing-edge ring also runs along its strip's wake
        for b in range(nb):
            for k in range(ns):
                unit = np.zeros((nb, ns))
                unit[b, k] = 1.0
                segs = _wake_segments(sim, nodes, sim._gamma_ext(unit))
                a[:, (b * nc + nc - 1) * ns + k] += np.einsum("ij,ij->i", _velocity(sim, col, segs), nrm)
        gamma = np.linalg.solve(a, rhs).reshape(nb, nc, ns)
        gamma_te = sim._gamma_ext(gamma[:, -1])
        bound = (x1b, x2b, sim._bound_circulation(gamma))
        u_mid = _velocity(sim, mid, bound) + _velocity(sim, mid, _wake_segments(sim, nodes, gamma_te))
        # steady: no unsteady term (gamma_prev = gamma); blade_loads adds the newest wake
        # ring's circulation to the trailing-edge segment
        st = sim.state.replace(gamma=gamma, gamma_prev=gamma, wake_gamma=gamma_te[:, None, :])
        return blade_loads(sim, st, geo, bound, u_mid)

    # the first geometry from blade-element momentum theory (a lattice without a wake has
    # closed rings on the blade and carries no lift, so it cannot start the loop)
    ct = bemt(rotor, collective_deg).CT if ct_start is None else _checks.in_range("ct_start", ct_start, 1e-6, 0.1)
    history = [ct]
    converged = False
    for _ in range(max_iterations):
        wake = LandgrebeWake(history[-1], rotor.solidity, rotor.twist_deg, nb)
        loads = solve(wake)
        if not loads.CT > 0.0:
            raise SolverDivergenceError(len(history), f"prescribed-wake iteration gave C_T = {loads.CT:.3g}")
        history.append(loads.CT)
        if abs(history[-1] - history[-2]) <= tolerance * abs(history[-1]):
            converged = True
            break
    return PrescribedWakeResult(
        rotor=rotor.name, collective_deg=float(collective_deg), CT=loads.CT, CQ=loads.CQ, CP=loads.CP,
        FM=figure_of_merit(loads.CT, loads.CP), converged=converged, iterations=len(history) - 1,
        CT_iterations=history, wake_revolutions=float(wake_revolutions), wake=wake.as_dict(),
        spanwise={"r_over_R": (loads.strip_r_m / sim.R).tolist(), "cl": loads.strip_cl.tolist(),
                  "gamma": loads.strip_gamma.tolist()},
        sheet=sheet)
