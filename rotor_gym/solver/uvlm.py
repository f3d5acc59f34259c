"""The unsteady vortex-lattice step with a vortex-particle wake (physics.md sec. 4-7).

Per time step n (Katz & Plotkin ch. 13, with the thesis's vorton wake):
1. place the blades at t_n (azimuth, collective, hub height);
2. solve the no-penetration condition for the bound ring circulations, the wake's
   influence (buffer rings, closing filaments, particles, ground images) on the right;
3. loads: Kutta-Joukowski on every bound segment with the local relative velocity, plus
   the unsteady rho dG/dt A n term per panel;
4. convect every free wake node and particle with the local velocity (explicit Euler),
   stretch the particles (transposed scheme by default);
5. shed the trailing-edge row (its circulation is the trailing-edge ring's at t_n),
   convert rings older than the buffer into particles, prune.

The step is a function of one SolverState (solver/state.py), Simulation.advance: state ->
(state, loads). The state is plain numpy arrays and numbers; nothing is hidden in numba
objects, so a simulation pickles. The wake's dynamics (convection, stretching and
relaxation, shedding and conversion, merging, fading, pruning) are functions on arrays in
rotor_gym/wake; the loads are solver/loads.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from .. import _checks
from ..errors import SolverDivergenceError
from ..geometry.lattice import build_local_lattice, lattice_stations, rotation_z
from ..kernels.linalg import lu_factor, lu_solve
from ..kernels.particles import filaments_as_particles, particles_on_targets, with_images
from ..kernels._jit import BlockBalance
from ..kernels.summation import particle_sum, start_particle_sum
from ..kernels.vectors import rigid_velocity
from ..kernels.segments import core_code, ring_normal_influence, segments_on_points
from ..wake.convection import (INTEGRATORS, PREDICTOR_CORRECTOR, adams_bashforth_velocity, adams_moulton_velocity,
                               checked_speed, displaced, pushed_history, wake_velocity)
from ..wake.cores import grown_core, grown_particle_core_squared
from ..wake.dynamics import fade_weights, prune, relaxation_per_step, self_gradient, stretch_and_relax
from ..wake.merge import merge_particles
from ..wake.particles import ParticleArrays
from ..wake.rings import BufferRows, grid_circulation, grid_geometry, grid_segments, ring_corners, shed_and_convert
from .loads import Loads, blade_loads
from .profile import PhaseClock
from .result import run_simulation
from .settings import COLLECTIVE_LIMIT_DEG, SolverSettings
from .state import SolverState


class Sources(NamedTuple):
    """Everything that induces velocity at one state, assembled once: the wake's filaments
    (buffer rings and closing filaments, all blades), the bound segments' end points (their
    circulation is known only after the solve) and the particles as kernel sources (all
    blades, faded strengths, cores squared, ground images)."""

    wake_segments: tuple | None
    bound_x1: np.ndarray
    bound_x2: np.ndarray
    particle_pos: np.ndarray
    particle_alpha: np.ndarray
    particle_sigma2: np.ndarray


@njit(cache=True, nogil=True)
def _folded_influence(a, nb, nc, nsw, n_hub, symmetric):
    """The influence matrix (rows: collocation points; columns: every blade's rings, nc x nsw
    a blade) with the hub strip's column added to the root ring's (a[:, root] + a[:, hub])
    and, with blade symmetry, the columns of blade 0's rings summed over the blades in blade
    order; rounded as the numpy expressions were."""
    ns = nsw - n_hub
    n_rows = a.shape[0]
    n_cols = nc * ns if symmetric else nb * nc * ns
    out = np.zeros((n_rows, n_cols))
    for r in range(n_rows):
        for b in range(nb):
            for i in range(nc):
                for j in range(ns):
                    col = (b * nc + i) * nsw + j + n_hub
                    v = a[r, col]
                    if n_hub and j == 0:
                        v = v + a[r, col - 1]
                    c = i * ns + j if symmetric else (b * nc + i) * ns + j
                    if symmetric and b > 0:
                        out[r, c] = out[r, c] + v
                    else:
                        out[r, c] = v
    return out


@dataclass
class _LatticeEntry:
    """The blade-0 lattice at one collective and what is built from it (Simulation._local_stacked)."""

    lattice: object
    stacked: np.ndarray  # ring nodes (hub strip included), panel nodes, collocation points, normals as rows (K, 3)
    sizes: list  # the four row counts
    at_zero: np.ndarray  # the stacked rows of every blade at azimuth 0, hub at z = 0 (nb, K, 3)
    # what the influence matrix is built from, at azimuth 0 with the hub at z = 0: every
    # blade's collocation points (M, 3), normals (M, 3) and bound-ring corners (K, 4, 3)
    collocation0: np.ndarray
    normals0: np.ndarray
    rings0: np.ndarray


class Simulation:
    """Free-wake UVLM of a rotor (or a fixed wing) with a vortex-particle wake.

    The configuration (rotor, settings, the constants derived from them) is fixed at
    construction; everything that evolves is one SolverState, `sim.state`. `advance(state)`
    is the step as a function, state -> (state, loads); `step()` advances `sim.state`. The
    state's fields read as attributes (`sim.p_pos`, `sim.hub_z`, ...).

    Parameters
    ----------
    rotor : Rotor or FixedWing
    collective_deg : float
        Pitch at r/R = 0.75, in [-30, 30] deg.
    settings : SolverSettings
    height_over_R : float or None
        Hub height over the ground plane z = 0, in rotor radii; None: no ground.
    climb_velocity_m_s : float
        Axial velocity of the hub (positive up).
    freestream_m_s : (3,) sequence
        Uniform wind (used for fixed wings; zero for a hovering rotor).
    dt_s : float or None
        Time step; by default dpsi / Omega. Required when Omega = 0 (fixed wing).

    Examples
    --------
    >>> from rotor_gym import Simulation, get_rotor
    >>> sim = Simulation(get_rotor("caradonna-tung"), collective_deg=8.0)
    >>> result = sim.run(revolutions=10)         # doctest: +SKIP
    >>> round(result.CT, 5)                       # doctest: +SKIP
    """

    def __init__(self, rotor, collective_deg: float = 8.0, settings: SolverSettings | None = None, *,
                 height_over_R: float | None = None, climb_velocity_m_s: float = 0.0,
                 freestream_m_s=(0.0, 0.0, 0.0), dt_s: float | None = None):
        self.rotor = rotor
        self.settings = settings if settings is not None else SolverSettings()
        if not isinstance(self.settings, SolverSettings):
            raise ValueError(f"settings must be a SolverSettings, got {type(self.settings).__name__}")
        s = self.settings
        self._check_collective(collective_deg)
        climb = _checks.finite("climb_velocity_m_s", climb_velocity_m_s)
        v = np.asarray(freestream_m_s, dtype=float)
        self.omega = float(rotor.omega_rad_s)
        if dt_s is None:
            if self.omega <= 0.0:
                raise ValueError("dt_s must be given (> 0) when the surface does not rotate")
            self.dt = math.radians(s.dpsi_deg) / self.omega
        else:
            self.dt = _checks.positive("dt_s", dt_s)
        self.R = float(rotor.radius_m)
        self.rho = float(rotor.air_density_kg_m3)
        self.nb = int(rotor.n_blades)
        # blade symmetry (settings): only blade 0's wake is stored (nw = 1), else every blade's
        self.symmetric = s.blade_symmetry and self.nb > 1 and self.omega > 0.0
        self.nw = 1 if self.symmetric else self.nb
        self._copies = self.nb // self.nw  # copies of each stored wake element in the flow
        self._blade_rotations = np.array([rotation_z(2.0 * math.pi * b / self.nb) for b in range(1, self.nb)])
        freestream = self._checked_freestream(v, freestream_m_s)
        self.nc = s.n_chordwise
        self.ns = s.n_spanwise
        # With the hub-vortex root model the vortex grids carry one more strip, from the
        # shaft to the root cutout, whose circulation is tied to the root strip's.
        self.n_hub = 1 if s.root_vortex == "hub" else 0
        self.nsw = self.ns + self.n_hub
        self.panel = s.wake_model == "panel"  # the ring wake over the whole wake age, no particles
        self.buffer_rows = s.resolved_buffer_rows()
        self.core = core_code(s.ring_core_model)
        self.n_vat = 1.0 if s.ring_core_model == "scully" else 2.0  # Scully is Vatistas n = 1
        self.order = INTEGRATORS[s.integrator]  # of the wake's time integrator
        self.n_history = self.order - 1  # past velocities each wake node and particle keeps
        self.corrector = s.integrator in PREDICTOR_CORRECTOR  # evaluate the flow again at the predicted wake
        self._lattice_cache: dict = {}  # per collective: the lattice and its stacked rows (_local_stacked)
        # the lattice's pitch-independent inputs (radii, chords, camber)
        self._stations = lattice_stations(rotor, s.n_chordwise, s.n_spanwise, s.spanwise_spacing)

        lat0 = self._local(collective_deg)
        smallest = min(float(np.min(np.abs(lat0.strip_width_m))), float(np.min(lat0.strip_chord_m)) / self.nc)
        self.ring_core_m = s.ring_core_fraction * smallest
        # the wake filaments' initial core (over the tip chord, or the bound filaments') and its growth
        wake_core = s.wake_core_over_chord
        self.wake_core_m = self.ring_core_m if wake_core is None else wake_core * float(lat0.strip_chord_m[-1])
        self.core_growth_a1 = s.core_growth_a1 if s.resolved_core_growth() else None

        self.ground = height_over_R is not None
        if self.ground:
            _checks.in_range("height_over_R", height_over_R, 0.0, 1000.0, lo_open=True)
            h = height_over_R * self.R
        else:
            h = 0.0
        p0 = ParticleArrays.empty(self.n_history)
        gamma = np.zeros((self.nb, self.nc, self.ns))
        self.state = SolverState(
            step_index=0, time_s=0.0, azimuth_rad=0.0, collective_deg=float(collective_deg),
            prev_collective_deg=float(collective_deg), hub_z=float(h), climb_velocity_m_s=climb,
            freestream=freestream, gamma=gamma, gamma_prev=np.zeros_like(gamma),
            wake_nodes=np.zeros((self.nw, 0, self.nsw + 1, 3)), wake_gamma=np.zeros((self.nw, 0, self.nsw)),
            wake_birth=np.zeros(0, dtype=np.int64), closing_gamma=np.zeros((self.nw, self.nsw)),
            last_converted_gamma=np.zeros((self.nw, self.nsw)), has_converted=False,
            p_pos=p0.pos, p_alpha=p0.alpha, p_sigma=p0.sigma, p_blade=p0.blade, p_span=p0.span,
            p_birth=p0.birth, p_merged=p0.merged, p_u_history=p0.u_history, p_history_steps=p0.history_steps,
            wake_node_history=np.zeros((self.n_history, self.nw, 0, self.nsw + 1, 3)), n_pruned=0, n_ground_removed=0, n_merged=0,
            max_speed_over_tip=0.0)
        self._influence_key = None
        self._influence_lu = None
        self.clock = PhaseClock()  # wall time per phase of step(), off unless enabled
        # the share of the particle sum the other threads take while this one goes on (timing
        # only: no result depends on it)
        self._particle_balance = BlockBalance()
        self._check_clearance(self.state)

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _check_collective(collective_deg):
        _checks.in_range("collective_deg", collective_deg, -COLLECTIVE_LIMIT_DEG, COLLECTIVE_LIMIT_DEG)

    def _checked_freestream(self, v, given):
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"freestream_m_s must be 3 finite numbers, got {given!r}")
        if self.symmetric and (v[0] != 0.0 or v[1] != 0.0):
            raise ValueError(f"freestream_m_s={given!r} has a component in the rotor plane; allowed with "
                             "blade_symmetry=True: (0, 0, w) only (set SolverSettings(blade_symmetry=False))")
        return v

    def _replicate(self, x: np.ndarray, axis: int) -> np.ndarray:
        """Blade 0's vectors x (3 along `axis`: 0 for (3, N), -1 for (..., 3)) followed by
        their rotations to blades 1 .. N-1; x itself when the wake is not symmetric."""
        if not self.symmetric:
            return x
        if axis == 0:
            return np.ascontiguousarray(np.concatenate([x] + [r @ x for r in self._blade_rotations], axis=1))
        return np.concatenate([x] + [x @ r.T for r in self._blade_rotations], axis=0)

    def particles(self) -> dict:
        """Every blade's particles (positions (3, N), strengths, cores, blade and span tags,
        birth steps): the stored ones, with blade symmetry also their rotated copies."""
        k = self._copies
        st = self.state
        blade = st.p_blade
        if self.symmetric:
            blade = np.concatenate([np.full(st.n_particles, b, dtype=np.int32) for b in range(self.nb)])
        return {"pos": self._replicate(st.p_pos, 0), "alpha": self._replicate(st.p_alpha, 0),
                "sigma": np.tile(st.p_sigma, k), "blade": blade, "span": np.tile(st.p_span, k),
                "birth": np.tile(st.p_birth, k)}

    def particle_cores(self) -> np.ndarray:
        """The cores the flow sees now, every blade's particles in the order of particles():
        their spacing cores, grown with age when the wake's cores grow (core_growth)."""
        st = self.state
        return np.tile(np.sqrt(self._particle_core2(st.particles, st.step_index)), self._copies)

    def _local(self, collective_deg: float):
        """The blade-0 lattice at this collective (cached)."""
        return self._local_stacked(collective_deg).lattice

    @property
    def steps_per_revolution(self) -> int:
        return max(1, int(round(2.0 * math.pi / (self.omega * self.dt)))) if self.omega > 0 else 1

    @property
    def hub(self) -> np.ndarray:
        return np.array([0.0, 0.0, self.state.hub_z])

    @property
    def n_particles(self) -> int:
        """Particles in the wake of all blades (with blade symmetry, N x the stored ones)."""
        return self.state.n_particles * self._copies

    def _check_clearance(self, st: SolverState):
        if not self.ground:
            return
        geo = self._geometry(st)
        zmin = float(np.min(geo["ring_nodes"][..., 2]))
        if zmin <= 0.0:
            raise ValueError(
                f"height_over_R={st.hub_z / self.R:.4g} puts the blades at or below the ground "
                f"(lowest lattice point z/R = {zmin / self.R:.4g}); allowed: blades entirely above z = 0"
            )

    def _extended_ring_nodes(self, lat):
        if not self.n_hub:
            return lat.ring_nodes
        axis = np.zeros((lat.ring_nodes.shape[0], 1, 3))
        return np.concatenate([axis, lat.ring_nodes], axis=1)

    def _gamma_ext(self, gamma):
        """Circulations of the vortex grids: the hub strip repeats the root strip."""
        if not self.n_hub:
            return gamma
        return np.concatenate([gamma[..., :1], gamma], axis=-1)

    def blade_geometry(self, azimuth_rad: float | None = None):
        """Bound lattice of all blades at the current time, in the inertial frame.

        ring_nodes includes the hub strip (shaft to root cutout) when root_vortex='hub'.
        """
        return self._geometry(self.state, azimuth_rad)

    def _geometry(self, st: SolverState, azimuth_rad: float | None = None):
        """blade_geometry of state st (at its azimuth, or at azimuth_rad)."""
        entry = self._local_stacked(st.collective_deg)
        lat, stacked, sizes, at_zero = entry.lattice, entry.stacked, entry.sizes, entry.at_zero
        nb = self.nb
        psi = st.azimuth_rad if azimuth_rad is None else azimuth_rad
        if psi == 0.0:
            out = at_zero.copy()
        else:
            out = np.empty((nb,) + stacked.shape)
            for b in range(nb):
                # one product for the blade's points and normals: row for row the bits of
                # one product per array
                out[b] = stacked @ rotation_z(psi + 2.0 * math.pi * b / nb).T
        n_ring, n_panel, n_col, _ = sizes
        n_pts = n_ring + n_panel + n_col
        out[:, :n_pts, 2] += st.hub_z
        ring_shape = (nb, lat.ring_nodes.shape[0], lat.ring_nodes.shape[1] + self.n_hub, 3)
        return {"lattice": lat, "ring_nodes": out[:, :n_ring].reshape(ring_shape),
                "panel_nodes": out[:, n_ring:n_ring + n_panel].reshape((nb,) + lat.panel_nodes.shape),
                "collocation": out[:, n_ring + n_panel:n_pts].reshape((nb,) + lat.collocation.shape),
                "normals": out[:, n_pts:].reshape((nb,) + lat.normals.shape)}

    def _local_stacked(self, collective_deg: float):
        """The _LatticeEntry of this collective: the blade-0 lattice; its ring nodes (hub
        strip included), panel nodes, collocation points and normals stacked as rows (K, 3);
        the four row counts; the stacked rows of every blade at azimuth 0, hub at z = 0
        (nb, K, 3), and from them the influence matrix's inputs. Built once per collective
        and cached."""
        key = round(float(collective_deg), 12)
        cached = self._lattice_cache.get(key)
        if cached is None:
            st = self.settings
            lat = build_local_lattice(self.rotor, st.n_chordwise, st.n_spanwise, st.spanwise_spacing, collective_deg,
                                      self._stations)
            rows = [p.reshape(-1, 3) for p in (self._extended_ring_nodes(lat), lat.panel_nodes, lat.collocation,
                                                lat.normals)]
            stacked = np.concatenate(rows)
            # at azimuth 0 (the influence matrix's, built whenever the hub moves)
            at_zero = np.empty((self.nb,) + stacked.shape)
            for b in range(self.nb):
                at_zero[b] = stacked @ rotation_z(0.0 + 2.0 * math.pi * b / self.nb).T
            sizes = [r.shape[0] for r in rows]
            n_ring, n_panel, n_col, _ = sizes
            n_pts = n_ring + n_panel + n_col
            ring_shape = (self.nb, lat.ring_nodes.shape[0], lat.ring_nodes.shape[1] + self.n_hub, 3)
            cached = _LatticeEntry(lat, stacked, sizes, at_zero,
                                   np.ascontiguousarray(at_zero[:, n_ring + n_panel:n_pts].reshape(-1, 3)),
                                   np.ascontiguousarray(at_zero[:, n_pts:].reshape(-1, 3)),
                                   ring_corners(at_zero[:, :n_ring].reshape(ring_shape)))
            if len(self._lattice_cache) > 64:
                self._lattice_cache.clear()
            self._lattice_cache[key] = cached
        return cached

    def blade_velocity(self, st: SolverState, x: np.ndarray) -> np.ndarray:
        """Velocity of blade material points x (..., 3) in state st: rotation, hub motion,
        pitch rate (about each point's feathering axis: the radial direction tilted by the
        precone)."""
        return rigid_velocity(x, *self.blade_kinematics(st))

    def blade_kinematics(self, st: SolverState) -> tuple:
        """rigid_velocity's arguments after the points in state st: (hub height, rotor speed,
        climb velocity, pitch rate, precone in rad)."""
        theta_dot = math.radians(st.collective_deg - st.prev_collective_deg) / self.dt
        return st.hub_z, self.omega, st.climb_velocity_m_s, theta_dot, math.radians(self.rotor.precone_deg)

    # ------------------------------------------------------------------ sources
    def sources(self, st: SolverState, geo=None) -> Sources:
        """Every source of induced velocity in state st (geo: its blade geometry, if built)."""
        geo = self._geometry(st) if geo is None else geo
        x1b, x2b = self._bound_geometry(geo)
        pos, alpha, s2 = self._particle_sources(st)
        return Sources(self._wake_segments(st, geo["ring_nodes"][:self.nw, -1]), x1b, x2b, pos, alpha, s2)

    def _wake_segments(self, st: SolverState, te_nodes):
        """Segments of the buffer rings (with the row touching the trailing edge) and closing
        filaments: (x1, x2, circulation, core radius)."""
        xs1, xs2, gs = [], [], []
        nrows = st.wake_gamma.shape[1]
        if nrows == 0:
            return None
        wake_gamma = st.wake_gamma
        if self.panel:
            # the panel wake's oldest rows fade before they are dropped, as old particles do
            w = self._fade(st.step_index - st.wake_birth)
            if w is not None:
                wake_gamma = wake_gamma * w[None, :, None]
        if self.core_growth_a1 is not None:
            # the age of every node row (the trailing edge: 0), of each ring's streamwise
            # segments the mean of its two rows' (in steps)
            node_age = np.concatenate([[0.0], (st.step_index - st.wake_birth).astype(float)])
            seg_age = np.concatenate([np.repeat(node_age, self.nsw),
                                      np.repeat(0.5 * (node_age[:-1] + node_age[1:]), self.nsw + 1)])
            ages = []
        for b in range(self.nw):
            nodes = np.concatenate([te_nodes[b][None], st.wake_nodes[b]], axis=0)
            x1, x2, g = grid_segments(nodes, wake_gamma[b])
            if self.core_growth_a1 is not None:
                ages.append(seg_age)
                if st.has_converted:
                    ages.append(np.full(self.nsw, node_age[-1]))
            xs1.append(x1)
            xs2.append(x2)
            gs.append(g)
            if st.has_converted:
                last = st.wake_nodes[b, -1]
                xs1.append(last[:-1])
                xs2.append(last[1:])
                gs.append(st.closing_gamma[b])
        g = np.concatenate(gs * self._copies)
        if self.core_growth_a1 is None:
            rc = np.full(g.shape[0], self.wake_core_m)
        else:
            rc = grown_core(self.wake_core_m, np.tile(np.concatenate(ages), self._copies) * self.dt, g,
                            self.core_growth_a1)
        # the trailing-edge row's spanwise segments lie on the bound trailing-edge segments,
        # whose circulation they cancel where it does not change (a steady wing): they keep
        # the bound filaments' core, so that the two cancel at the collocation points as well
        # (with a wake core of 0.05 c a steady wing's lift slope fell by 2-24 % otherwise);
        # without a wake core of its own (the fidelity presets) they have it already
        if self.wake_core_m != self.ring_core_m:
            per = len(gs) // self.nw  # each blade's parts: its grid (spanwise segments, the trailing
            # edge's row first), then its closing filaments
            at_te = [np.arange(part.shape[0]) < (self.nsw if k % per == 0 else 0) for k, part in enumerate(gs)]
            rc[np.concatenate(at_te * self._copies)] = self.ring_core_m
        return (self._replicate(np.concatenate(xs1), -1), self._replicate(np.concatenate(xs2), -1), g, rc)

    def _bound_geometry(self, geo):
        """End points (x1, x2) of the bound segments of every blade, blade by blade."""
        return grid_geometry(geo["ring_nodes"])

    def _bound_circulation(self, gamma):
        """Net circulation of the bound segments, in the order of _bound_geometry."""
        gamma = self._gamma_ext(gamma)
        return grid_circulation(gamma)

    def _segment_velocity(self, targets, segs, out, target_core2=None):
        """Add the velocity of segments (x1, x2, circulation[, core radius; default the bound
        filaments' core]) at targets (M, 3) to out."""
        if segs is None:
            return
        x1, x2, g = segs[:3]
        rc = segs[3] if len(segs) > 3 else np.full(g.shape[0], self.ring_core_m)
        segments_on_points(targets, x1, x2, g, rc, self.core, self.n_vat, self.ground, out, target_core2)

    def _fade(self, age_steps):
        """Weights of wake elements of these ages as sources (fade_weights), or None if all are 1."""
        s = self.settings
        if s.max_wake_age_revs is None or self.omega <= 0:
            return None
        n_rev = self.steps_per_revolution
        return fade_weights(age_steps, s.max_wake_age_revs * n_rev, s.wake_fade_revs * n_rev)

    def _source_alpha(self, st: SolverState) -> np.ndarray:
        """Particle strengths as sources, faded over the last `wake_fade_revs` of wake age."""
        w = self._fade(st.step_index - st.p_birth)
        return st.p_alpha if w is None else np.ascontiguousarray(st.p_alpha * w)

    def _particle_sources(self, st: SolverState):
        """Particle positions, (faded) strengths and cores squared as kernel sources, with
        their images when there is a ground."""
        pos, alpha = self._replicate(st.p_pos, 0), self._replicate(self._source_alpha(st), 0)
        s2 = self._particle_core2(st.particles, st.step_index)
        if self._copies > 1:
            s2 = np.concatenate((s2,) * self._copies)
        if self.ground:
            return with_images(pos, alpha, s2)
        return pos, np.ascontiguousarray(alpha), s2

    def _summation_options(self) -> dict:
        """The settings' choice of how the particle sums are done (kernels/summation.py)."""
        s = self.settings
        return dict(precision=s.particle_precision, summation=s.particle_summation, order=s.tree_order,
                    theta=s.tree_theta, near_precision=s.tree_near_precision)

    def _sum_particles(self, tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out):
        """particles_on_targets, direct or by the tree as the settings choose (kernels/summation.py)."""
        particle_sum(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, **self._summation_options())

    def _start_particle_sum(self, tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out, first_targets):
        """_sum_particles begun (summation.start_particle_sum): targets 0..first_targets-1
        done on return, the others once the returned job's finish() returns."""
        return start_particle_sum(tpos, tsig2, spos, salpha, ssig2, n_vel, grad_from, u_out, g_out,
                                  first_targets=first_targets, balance=self._particle_balance,
                                  **self._summation_options())

    def _particle_velocity(self, src: Sources, targets, out):
        """Add the particles' velocity at targets (M, 3) to out."""
        if src.particle_sigma2.shape[0] == 0 or targets.shape[0] == 0:
            return
        t = np.ascontiguousarray(targets.T)
        u = np.zeros_like(t)
        self._sum_particles(t, np.full(t.shape[1], -1.0), src.particle_pos, src.particle_alpha,
                            src.particle_sigma2, src.particle_pos.shape[1], t.shape[1], u, np.zeros((9, 0)))
        out += u.T

    def induced_velocity(self, points: np.ndarray, *, include_bound: bool = True) -> np.ndarray:
        """Velocity induced at points (M, 3) by the whole vortex system (and images)."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
        out = np.zeros_like(points)
        src = self.sources(self.state)
        self._segment_velocity(points, src.wake_segments, out)
        if include_bound:
            self._segment_velocity(points, (src.bound_x1, src.bound_x2, self._bound_circulation(self.state.gamma)),
                                   out)
        self._particle_velocity(src, points, out)
        return out

    # ------------------------------------------------------------------ controls
    def set_controls(self, collective_deg: float | None = None, climb_velocity_m_s: float | None = None,
                     freestream_m_s=None):
        """Change the collective, the hub's axial velocity and/or the uniform onset flow
        (ground frame; a vertical gust is (0, 0, w)) for the next step."""
        changes = {}
        if collective_deg is not None:
            self._check_collective(collective_deg)
            changes["collective_deg"] = float(collective_deg)
        if climb_velocity_m_s is not None:
            changes["climb_velocity_m_s"] = _checks.finite("climb_velocity_m_s", climb_velocity_m_s)
        if freestream_m_s is not None:
            changes["freestream"] = self._checked_freestream(np.asarray(freestream_m_s, dtype=float), freestream_m_s)
        if changes:
            self.state = self.state.replace(**changes)

    def hold_collective(self):
        """Make the current collective the previous step's too, so the next step sees no
        pitch rate (a run that starts at a new collective)."""
        self.state = self.state.replace(prev_collective_deg=self.state.collective_deg)

    def set_height(self, height_over_R: float):
        """Move the hub to a new height above the ground (ground runs only)."""
        if not self.ground:
            raise ValueError("set_height needs a simulation created with height_over_R")
        _checks.in_range("height_over_R", height_over_R, 0.0, 1000.0, lo_open=True)
        self.state = self.state.replace(hub_z=float(height_over_R) * self.R)

    def translate(self, dz_m: float, *, with_wake: bool = True):
        """Move the hub up by dz_m (metres, may be negative).

        with_wake=True moves the whole free wake with it (a rigid shift of the vortex
        system, e.g. to place a developed hover wake at another height) and, in ground
        runs, refuses a move that puts the blades at or below the ground. with_wake=False
        moves the hub alone, as step() does with the climb velocity (the environment's
        correction of the hub's motion within a step); it is not checked against the ground.
        """
        dz = _checks.finite("dz_m", dz_m)
        st = self.state.replace(hub_z=self.state.hub_z + dz)
        if with_wake:
            self._check_clearance(st)
            st = st.replace(p_pos=np.ascontiguousarray(st.p_pos + np.array([[0.0], [0.0], [dz]])),
                            wake_nodes=st.wake_nodes + np.array([0.0, 0.0, dz]))
        self.state = st

    # ------------------------------------------------------------------ step
    def _influence(self, st: SolverState):
        key = (round(st.collective_deg, 12), round(st.hub_z, 12) if self.ground else None)
        if key != self._influence_key:
            a = self._influence_matrix(st)
            try:
                factors = lu_factor(np.ascontiguousarray(a))
            except ZeroDivisionError:
                factors = None
            if factors is None or not np.all(np.isfinite(factors[0])):
                raise SolverDivergenceError(st.step_index, "influence matrix is singular")
            self._influence_key = key
            self._influence_lu = factors
        return self._influence_lu

    def _influence_matrix(self, st: SolverState) -> np.ndarray:
        """Normal velocity at every collocation point (rows) of unit circulation in every
        bound ring (columns), with the ground images; the hub ring folded into the root ring,
        and with blade symmetry blade 0's rows with the columns summed over the blades."""
        # The ground plane is normal to the shaft, so the matrix does not depend on the
        # azimuth; build it at azimuth 0 so that it is the same bits whenever it is built.
        # The points and ring corners at azimuth 0 with the hub at z = 0 are the lattice
        # cache's; moved up by the hub height here as _geometry moves them (x + hub_z).
        nb, nc, ns, nsw = self.nb, self.nc, self.ns, self.nsw
        entry = self._local_stacked(st.collective_deg)
        pts0, nrm, rings0 = entry.collocation0, entry.normals0, entry.rings0
        # with blade symmetry only blade 0's rows are kept, so only its points are needed
        n_rows = nc * ns if self.symmetric else nb * nc * ns
        pts = pts0[:n_rows].copy()
        pts[:, 2] += st.hub_z
        rings = rings0.copy()
        rings[..., 2] += st.hub_z
        a = ring_normal_influence(pts, np.ascontiguousarray(nrm[:n_rows]), rings, self.ring_core_m, self.core,
                                  self.n_vat, self.ground)
        # the hub ring's circulation is the root ring's: its column folds into the root
        # ring's; with blade symmetry every blade carries blade 0's circulations: the
        # columns summed over the blades
        return _folded_influence(a, nb, nc, nsw, self.n_hub, self.symmetric)

    def step(self) -> Loads:
        """Advance `state` one time step; returns the loads at the time it had."""
        self.state, loads = self.advance(self.state)
        return loads

    def advance(self, st: SolverState) -> tuple[SolverState, Loads]:
        """One time step as a function: (the state a step later, the loads at st's time).
        st is not changed; the configuration's caches (lattice, factored influence matrix)
        may be filled."""
        s = self.settings
        n = st.step_index
        clock = self.clock
        clock.start()
        geo = self._geometry(st)
        nw = self.nw  # blades whose velocities are computed: all, or blade 0 with symmetry
        te = geo["ring_nodes"][:nw, -1]  # (nw, ns+1, 3)
        col = geo["collocation"][:nw].reshape(-1, 3)
        nrm = geo["normals"][:nw].reshape(-1, 3)
        src = self.sources(st, geo)

        # Everything but the bound rings is known before the solve, and the particles do not
        # move until the convection: their and the wake filaments' velocity at every target
        # (collocation points, bound-segment midpoints, wake nodes, particles) comes from one
        # kernel call each; the bound rings' follows the solve.
        x1b, x2b = src.bound_x1, src.bound_x2
        n_mid = x1b.shape[0] * nw // self.nb
        mid = 0.5 * (x1b[:n_mid] + x2b[:n_mid])
        nodes = np.concatenate([te.reshape(-1, 3), st.wake_nodes.reshape(-1, 3)])
        parts = [col, mid, nodes]
        n_part = st.n_particles
        with_particles = s.free_wake and n_part > 0
        if with_particles:
            parts.append(st.p_pos.T)
        targets = np.ascontiguousarray(np.concatenate(parts))
        n_col, n_nodes = col.shape[0], nodes.shape[0]
        n_plain = n_col + n_mid + n_nodes
        # particles see the filaments through half their core squared (the mixing rule)
        tcore2 = np.zeros(targets.shape[0])
        core2 = src.particle_sigma2[:n_part]  # the stored particles' cores as sources: blade 0's, first
        if with_particles:
            tcore2[n_plain:] = 0.5 * core2
        u = np.zeros_like(targets)
        clock.mark("geometry and targets")
        # The particle sum is begun first: the collocation points' and segment midpoints'
        # share now (the solve and the loads need it), the rest on the other threads while
        # this one sums the filaments, solves and computes the loads (kernels/_jit.py,
        # start_blocks; on one thread the rest is done after the solve). Every velocity is
        # added in the same order as in a step done in sequence (wake filaments, particles,
        # bound filaments), so the bits do not depend on the threads.
        n_front = n_col + n_mid
        grad = pending = None
        try:
            if with_particles:
                # one pass of the particles over every target: velocity everywhere, and at the
                # particles the velocity gradient of particles and wake filaments (stretching)
                spos, salpha, ssig2 = src.particle_pos, src.particle_alpha, src.particle_sigma2
                n_vel = spos.shape[1]
                if s.stretching != "none" and src.wake_segments is not None:
                    fpos, falpha, fs2 = self._filament_particles(src.wake_segments)
                    spos = np.ascontiguousarray(np.concatenate([spos, fpos], axis=1))
                    salpha = np.ascontiguousarray(np.concatenate([salpha, falpha], axis=1))
                    ssig2 = np.concatenate([ssig2, fs2])
                tsig2 = np.concatenate([np.full(n_plain, -1.0), core2])
                up = np.zeros((3, targets.shape[0]))
                grad = np.zeros((9, n_part))
                pending = self._start_particle_sum(np.ascontiguousarray(targets.T), tsig2, spos, salpha, ssig2, n_vel,
                                                   n_plain, up, grad, n_front)
                clock.mark("particles on targets (velocity, gradient)")
            self._segment_velocity(targets, src.wake_segments, u, tcore2)
            clock.mark("wake filaments on targets")
            if with_particles:
                u[:n_front] += up[:, :n_front].T
            else:
                self._particle_velocity(src, targets[:n_plain], u[:n_plain])
            clock.mark("particles on targets (velocity, gradient)")

            # --- 2. solve
            rel = u[:n_col] + st.freestream - self.blade_velocity(st, col)
            rhs = -np.einsum("ij,ij->i", rel, nrm)
            lu, piv = self._influence(st)
            gamma = lu_solve(lu, piv, np.ascontiguousarray(rhs)).reshape(nw, self.nc, self.ns)
            if not np.all(np.isfinite(gamma)):
                raise SolverDivergenceError(n, "bound circulation is not finite")
            if self.symmetric:
                gamma = np.concatenate((gamma,) * self.nb)
            solved = st.replace(gamma=gamma, gamma_prev=st.gamma if n > 0 else np.zeros_like(gamma))
            clock.mark("influence matrix and solve")
            bound = (x1b, x2b, self._bound_circulation(gamma))
            # The bound filaments' velocity at the midpoints now (the loads need it), at the
            # other targets once the particle sum is done; with no worker beside this thread the
            # sum is finished first and every target takes them in one call.
            overlapped = pending is not None and pending.overlapped

            def add_rest_of_particle_sum():
                pending.finish()
                u[n_front:] += up[:, n_front:].T
                clock.mark("particles on targets (velocity, gradient)")

            if pending is not None and not overlapped:
                add_rest_of_particle_sum()
            late = n_front if overlapped else targets.shape[0]
            self._segment_velocity(targets[n_col:late], bound, u[n_col:late], tcore2[n_col:late])
            clock.mark("bound filaments on targets")

            # --- 3. loads
            loads = blade_loads(self, solved, geo, bound, u[n_col:n_front])
            clock.mark("loads")
            bound_as_particles = None
            if grad is not None and s.stretching != "none":
                bound_as_particles = self._filament_particles(bound)
                clock.mark("filaments in the stretching gradient")
            if overlapped:
                add_rest_of_particle_sum()
        finally:
            if pending is not None:
                pending.finish()  # after an error too: no worker outlives the step
        if late < targets.shape[0]:
            self._segment_velocity(targets[late:], bound, u[late:], tcore2[late:])
            clock.mark("bound filaments on targets")

        # --- 4. convection and stretching
        if bound_as_particles is not None:
            # the bound filaments' share of the stretching gradient, now that they are known
            fpos, falpha, fs2 = bound_as_particles
            particles_on_targets(st.p_pos, core2, fpos, falpha, fs2, 0, 0, np.zeros((3, n_part)), grad,
                                 s.particle_precision)
        clock.mark("filaments in the stretching gradient")
        vn, vp = wake_velocity(u[n_col + n_mid:n_plain], u[n_plain:], st.freestream, free_wake=s.free_wake,
                               hold_axis=self._hub_on_axis(st), node_rows_shape=(nw, -1, self.nsw + 1),
                               particle_span=st.p_span)
        v_ref = self._reference_speed(st.freestream)
        speed = checked_speed(vn, vp, v_ref, s.max_speed_over_tip, n)
        n_te = nw * (self.nsw + 1)
        new_nodes, p_pos, node_hist, p_hist, p_steps = self._move(st, nodes, vn, vp, n_te)
        p_alpha = st.p_alpha
        if grad is not None:
            # The gradient holds each particle's own term, a rotation about its strength
            # that adds nothing to the rate but damps the Cayley increment across it.
            # stretching_own_term=False (the default) leaves it out of the stretching, as the
            # particle sum has it: with the particle's faded strength as a source. With the
            # bound core and no core growth (the presets' wake) the 8 deg run without it
            # diverged at step 712 (docs/wake.md); the presets keep it.
            own = None if s.stretching_own_term else self_gradient(
                np.ascontiguousarray(src.particle_alpha[:, :n_part]), core2)
            p_alpha = stretch_and_relax(st.p_alpha, grad, self.dt, s.stretching,
                                        relaxation_per_step(s.relaxation, self.dt, self.omega), n, s.relaxation_scheme,
                                        own_gradient=own)
        clock.mark("convection, stretching, relaxation")
        if self.corrector:
            pred = self.predicted_state(st, solved, new_nodes, p_pos, p_alpha)
            new_nodes, p_pos, speed_pred = self._corrected(st, pred, nodes, new_nodes, vn, vp, n_te, v_ref)
            speed = max(speed, speed_pred)
            clock.mark("corrector (the flow at the predicted wake)")

        # --- 5. shed, convert, merge, prune, advance
        rows, born = shed_and_convert(
            BufferRows(new_nodes[n_te:].reshape(nw, -1, self.nsw + 1, 3), st.wake_gamma, st.wake_birth,
                       st.closing_gamma, st.last_converted_gamma, st.has_converted),
            new_nodes[:n_te].reshape(nw, self.nsw + 1, 3), self._gamma_ext(gamma)[:nw, -1], n, self.buffer_rows,
            s.particle_overlap, s.max_particles_per_ring, self.n_hub, self.n_history, convert=not self.panel)
        # the nodes' velocity histories follow them: the trailing edge's becomes row 0's
        h = self.n_history
        node_hist = np.concatenate([node_hist[:, :n_te].reshape(h, nw, 1, self.nsw + 1, 3),
                                    node_hist[:, n_te:].reshape(h, nw, st.wake_nodes.shape[1], self.nsw + 1, 3)],
                                   axis=2)[:, :, :rows.nodes.shape[1]]
        p = st.particles._replace(pos=p_pos, alpha=p_alpha, u_history=p_hist, history_steps=p_steps)
        if born:
            p = p.append(born)
        n_merged = st.n_merged
        merging = s.merge_age_revs is not None or s.inboard_merge_age_revs is not None
        if merging and self.omega > 0 and p.sigma.shape[0]:
            p, removed = merge_particles(n + 1, self.steps_per_revolution, s.merge_age_revs, s.merge_steps, p,
                                         s.inboard_merge_age_revs, s.n_spanwise - 1)
            n_merged += removed * self._copies
        clock.mark("shedding and conversion to particles")
        n_pruned, n_ground = st.n_pruned, st.n_ground_removed
        if p.sigma.shape[0]:
            grown = None if self.core_growth_a1 is None else np.sqrt(self._particle_core2(p, n + 1))
            p, dropped, below = self._prune(p, n, st.hub_z, grown)
            n_pruned += dropped * self._copies
            n_ground += below * self._copies
        clock.mark("pruning")
        clock.steps += 1
        new = solved.with_particles(
            p, step_index=n + 1, time_s=st.time_s + self.dt, azimuth_rad=st.azimuth_rad + self.omega * self.dt,
            hub_z=st.hub_z + st.climb_velocity_m_s * self.dt, prev_collective_deg=st.collective_deg,
            wake_nodes=rows.nodes, wake_gamma=rows.gamma, wake_birth=rows.birth, closing_gamma=rows.closing_gamma,
            last_converted_gamma=rows.last_converted_gamma, has_converted=rows.has_converted,
            wake_node_history=node_hist, n_pruned=n_pruned,
            n_ground_removed=n_ground, n_merged=n_merged, max_speed_over_tip=max(st.max_speed_over_tip, speed))
        return new, loads

    def _node_history(self, st: SolverState, n_te: int):
        """The velocity histories of the nodes that move this step (the n_te trailing-edge
        nodes, new, then the buffer's): ((h, M, 3), how many steps of it each node has (M,))."""
        h = self.n_history
        node_hist = np.concatenate([np.zeros((h, n_te, 3)), st.wake_node_history.reshape(h, -1, 3)], axis=1)
        # a buffer row shed at step b has n - b velocities
        row_steps = np.minimum(st.step_index - st.wake_birth, h)
        node_steps = np.concatenate([np.zeros(n_te, dtype=np.int64),
                                     np.broadcast_to(row_steps[None, :, None], st.wake_nodes.shape[:3]).ravel()])
        return node_hist, node_steps

    def _move(self, st: SolverState, nodes, vn, vp, n_te: int):
        """Move the wake's nodes (M, 3; the first n_te at the trailing edge) and particles with
        their velocities vn, vp by the settings' integrator (its predictor, for 'abm'):
        (nodes, particle positions, and the velocity histories after the step: the nodes'
        (h, M, 3), the particles' (h, 3, N) and how many steps of it each particle has)."""
        h = self.n_history
        if not h:
            new_nodes, p_pos = displaced(nodes, vn, st.p_pos, vp, self.dt, st.step_index)
            return new_nodes, p_pos, np.zeros((0,) + nodes.shape), st.p_u_history, st.p_history_steps
        node_hist, node_steps = self._node_history(st, n_te)
        vn_move = adams_bashforth_velocity(vn.T, node_hist.transpose(0, 2, 1), node_steps, self.order).T
        vp_move = adams_bashforth_velocity(vp, st.p_u_history, st.p_history_steps, self.order)
        new_nodes, p_pos = displaced(nodes, vn_move, st.p_pos, vp_move, self.dt, st.step_index)
        return (new_nodes, p_pos, pushed_history(vn, node_hist, h), pushed_history(vp, st.p_u_history, h),
                np.minimum(st.p_history_steps + 1, h).astype(np.int32))

    def predicted_state(self, st: SolverState, solved: SolverState, new_nodes, p_pos, p_alpha) -> SolverState:
        """The state the predictor reaches from st: the blades a step on with the circulation
        solved at st's time (solved.gamma), the buffer's nodes and the trailing edge's row
        shed at new_nodes (trailing edge first, as _move returns them), every row kept (none
        converted or dropped), the particles at p_pos with strengths p_alpha."""
        nw, nsw = self.nw, self.nsw
        n_te = nw * (nsw + 1)
        rows, _ = shed_and_convert(
            BufferRows(new_nodes[n_te:].reshape(nw, -1, nsw + 1, 3), st.wake_gamma, st.wake_birth,
                       st.closing_gamma, st.last_converted_gamma, st.has_converted),
            new_nodes[:n_te].reshape(nw, nsw + 1, 3), self._gamma_ext(solved.gamma)[:nw, -1], st.step_index,
            st.wake_gamma.shape[1] + 1, self.settings.particle_overlap, self.settings.max_particles_per_ring,
            self.n_hub, convert=False)
        return solved.with_particles(
            st.particles._replace(pos=p_pos, alpha=p_alpha), step_index=st.step_index + 1,
            time_s=st.time_s + self.dt, azimuth_rad=st.azimuth_rad + self.omega * self.dt,
            hub_z=st.hub_z + st.climb_velocity_m_s * self.dt, wake_nodes=rows.nodes, wake_gamma=rows.gamma,
            wake_birth=rows.birth)

    def _corrected(self, st: SolverState, pred: SolverState, nodes, pred_nodes, vn, vp, n_te: int, v_ref: float):
        """The Adams-Moulton corrector: the wake's nodes (nodes: where they were, pred_nodes:
        where the predictor put them, trailing edge first) and particles moved from st with
        the velocity vn, vp at st's time and the velocity the whole flow of the predicted
        state pred induces at their predicted positions. Returns (nodes, particle positions,
        largest speed at the prediction over v_ref)."""
        s = self.settings
        n_nodes, n_part = pred_nodes.shape[0], pred.n_particles
        targets = np.ascontiguousarray(np.concatenate([pred_nodes, pred.p_pos.T]))
        tcore2 = np.zeros(targets.shape[0])
        src = self.sources(pred)
        core2 = src.particle_sigma2[:n_part]  # the stored particles' cores as sources: blade 0's, first
        tcore2[n_nodes:] = 0.5 * core2
        u = np.zeros_like(targets)
        self._segment_velocity(targets, src.wake_segments, u, tcore2)
        self._segment_velocity(targets, (src.bound_x1, src.bound_x2, self._bound_circulation(pred.gamma)), u, tcore2)
        if s.free_wake and n_part:
            t = np.ascontiguousarray(targets.T)
            up = np.zeros_like(t)
            self._sum_particles(t, np.concatenate([np.full(n_nodes, -1.0), core2]), src.particle_pos,
                                src.particle_alpha, src.particle_sigma2, src.particle_pos.shape[1], t.shape[1], up,
                                np.zeros((9, 0)))
            u += up.T
        else:
            self._particle_velocity(src, targets[:n_nodes], u[:n_nodes])
        vn_pred, vp_pred = wake_velocity(u[:n_nodes], u[n_nodes:], pred.freestream, free_wake=s.free_wake,
                                         hold_axis=self._hub_on_axis(pred), node_rows_shape=(self.nw, -1, self.nsw + 1),
                                         particle_span=pred.p_span)
        speed = checked_speed(vn_pred, vp_pred, v_ref, s.max_speed_over_tip, st.step_index)
        node_hist, node_steps = self._node_history(st, n_te)
        vn_move = adams_moulton_velocity(vn_pred.T, vn.T, node_hist.transpose(0, 2, 1), node_steps, self.order).T
        vp_move = adams_moulton_velocity(np.asarray(vp_pred), vp, st.p_u_history, st.p_history_steps, self.order)
        new_nodes, p_pos = displaced(nodes, vn_move, st.p_pos, vp_move, self.dt, st.step_index)
        return new_nodes, p_pos, speed

    def _filament_particles(self, segs):
        """Filament segments as particles (one per segment, at its midpoint, strength G l,
        core overlap x max(|l|, filament core)), with images: how filaments enter the
        particles' stretching gradient."""
        x1, x2, g = segs[:3]
        core = segs[3] if len(segs) > 3 else np.full(g.shape[0], self.ring_core_m)
        return filaments_as_particles(x1, x2, g, core, self.settings.particle_overlap, self.ground)

    def _reference_speed(self, freestream) -> float:
        """The speed the wake's is measured against: the tip speed, or the onset flow's if
        larger (its norm is needed only when its components' sum of magnitudes could exceed
        the tip speed)."""
        tip = self.omega * self.R
        if abs(freestream[0]) + abs(freestream[1]) + abs(freestream[2]) < 0.5 * tip:
            return max(tip, 1e-12)
        return max(tip, float(np.linalg.norm(freestream)), 1e-12)

    def _hub_on_axis(self, st: SolverState) -> bool:
        """Whether the hub strip's inner edge (the shaft axis) is held on the axis: a hub
        root-vortex model, two or more blades, and no onset flow across the shaft."""
        return bool(self.n_hub and self.nb > 1 and self.omega > 0.0 and st.freestream[0] == 0.0
                    and st.freestream[1] == 0.0)

    def _particle_core2(self, p: ParticleArrays, step_index: int) -> np.ndarray:
        """The particles' cores squared as the flow sees them at step step_index: their
        spacing cores, grown with age by Squire / Bhagwat-Leishman when the wake's cores
        grow (core_growth)."""
        if self.core_growth_a1 is None or p.sigma.shape[0] == 0:
            return p.sigma**2
        return grown_particle_core_squared(p.sigma, p.alpha, (step_index - p.birth) * self.dt,
                                           self.settings.particle_overlap, self.core_growth_a1)

    def _prune(self, p: ParticleArrays, step_index: int, hub_z: float, sigma=None):
        """prune() with the settings' rules, at step step_index with the hub at hub_z (sigma:
        the cores the flow sees, if not the particles' own)."""
        s = self.settings
        rotor = self.omega > 0  # a rotor's bounding box is about the shaft; a wing's wake leaves along the stream
        return prune(p, step_index - p.birth, sigma=sigma,
                     max_age_steps=(s.max_wake_age_revs * self.steps_per_revolution
                                    if s.max_wake_age_revs is not None and rotor else None),
                     max_radius=s.prune_radius_over_R * self.R if rotor else None, hub_z=hub_z,
                     max_distance=s.prune_distance_over_R * self.R if rotor else None, ground=self.ground,
                     ground_fraction=s.ground_removal_core_fraction)

    # ------------------------------------------------------------------ state
    def snapshot(self) -> SolverState:
        """A deep copy of the whole solver state (solver/state.py: plain numpy arrays and numbers)."""
        return self.state.copy()

    def restore(self, state: SolverState):
        """Return to a state taken by snapshot(); the trajectory then repeats exactly."""
        if not isinstance(state, SolverState):
            raise ValueError(f"state must be a SolverState from snapshot(), got {type(state).__name__}")
        self.state = state.copy()
        self._influence_key = None

    def __getstate__(self):
        d = self.__dict__.copy()
        d["_lattice_cache"] = {}
        d["_influence_key"] = None
        d["_influence_lu"] = None
        return d

    # ------------------------------------------------------------------ runs
    def run(self, revolutions: float = 10.0, *, ramp_revolutions: float = 1.0, progress: bool = False,
            callback=None, thrust_coefficient: float | None = None, average_revolutions: float | None = None):
        """Run whole revolutions and return a SimulationResult.

        From a fresh start the collective rises from 0 over `ramp_revolutions` (see
        `result.startup_collective`); loads are averaged over the last `average_revolutions`
        revolutions (None: the last one, or the whole of a shorter run). With `thrust_coefficient`, the collective is then trimmed to that C_T
        (solver/trim.py); the result's collective_deg is the trimmed one and trim_converged
        says whether the mean C_T over the same last revolutions is within 1 % of the target.
        """
        return run_simulation(self, revolutions, ramp_revolutions=ramp_revolutions, progress=progress,
                              callback=callback, thrust_coefficient=thrust_coefficient,
                              average_revolutions=average_revolutions)


def _state_field(name: str) -> property:
    return property(lambda self: getattr(self.state, name),
                    doc=f"sim.state.{name} (read only: the state changes by step(), restore() and the set_ methods)")


for _name in SolverState.names():
    setattr(Simulation, _name, _state_field(_name))
del _name
