"""Numerical settings of the unsteady vortex-lattice solver, with their physical reasons."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .. import _checks
from ..geometry.rotor import SPACINGS
from ..kernels.particles import PRECISIONS, RELAXATION_SCHEMES
from ..kernels.segments import CORE_MODELS
from ..kernels.summation import SUMMATIONS
from ..kernels.tree import DEFAULT_NEAR_PRECISION, DEFAULT_ORDER, DEFAULT_THETA, MAX_ORDER, NEAR_PRECISIONS
from ..wake.convection import INTEGRATORS

COLLECTIVE_LIMIT_DEG = 30.0  # |collective| allowed anywhere in the solver
STRETCHING = ("transposed", "classic", "none")
WAKE_MODELS = ("vorton", "panel")
UNLIMITED_ROWS = 10**9  # the panel wake without an age limit keeps every row
ROOT_VORTEX = ("hub", "free")


@dataclass(frozen=True)
class SolverSettings:
    """Discretisation and wake-model parameters.

    Defaults and why (README, "Numerical parameters", shows the convergence study):

    n_chordwise = 4, n_spanwise = 12, cosine spacing
        A flat or mildly cambered blade needs few chordwise rings (the quarter/three-
        quarter chord rule is exact for a flat plate in 2-D); cosine spacing clusters rings
        at the tip and root where the trailing vorticity is strongest.
    dpsi_deg = 10
        Azimuth step; the convergence study halves it.
    wake_model = 'vorton'
        'vorton': the near wake is a buffer of vortex rings that turn into particles after
        buffer_wake_age_deg. 'panel': the classic free vortex-ring wake of Katz & Plotkin
        over the whole wake age (max_wake_age_revs; the oldest rows fade over
        wake_fade_revs and are dropped), convected at its nodes, with images in ground
        effect; no particles.
    wake_core_over_chord = 0.05, core_growth = True, core_growth_a1 = 1e-4
        Initial core radius of the wake's filaments (buffer rings; with the panel wake the
        whole wake) over the blade's tip chord, and its growth with wake age zeta (Squire;
        Bhagwat & Leishman; physics.md sec. 2): r_c = sqrt(r_c0^2 + 4 alpha delta nu zeta/Omega),
        alpha = 1.25643, delta = 1 + a1 |Gamma|/nu with each filament's circulation, nu of
        sea-level air. 0.05 c is the lower end of the 3-10 % of the chord quoted for
        measured tip-vortex cores, and a length of the flow, not of the lattice: with the
        bound filaments' regularisation core instead (None: ring_core_fraction of the
        narrowest panel, which halves when the strips are doubled) doubling the strips
        moved the 20-revolution C_T by +2.5 / +3.2 / +1.9 % at 5 / 8 / 12 deg, with 0.05 c
        and growth by -1.2 / +0.4 / -1.4 % (docs/wake.md, "What moves with the strips").
        Whatever the wake's core, the wake's spanwise filament at the trailing edge keeps
        the bound core: it lies on the bound trailing-edge filament and cancels it where
        the circulation does not change, at the last panel's collocation points too (with
        its own core of 0.05-0.1 c, a steady wing's lift slope fell by 2-57 %;
        tests/solver/test_fixed_wing.py). core_growth True grows the buffer's filaments and
        the particles' cores: a particle's core is its spacing core sigma grown by the same
        law, sigma^2 + 4 alpha delta nu t, t its age, with the circulation of the filament
        piece it stands for, overlap |alpha| / sigma (tests/wake/test_cores.py); without it
        Delta psi = 5 deg diverged late at every collective, with it halving Delta psi
        moves C_T by +0.7 / +0.85 % at 8 / 12 deg and -3.9 % at 5 deg, where the tip
        strip's particle cores follow the step (docs/wake.md, "The 5 deg time-step gap").
        None: on in the panel wake, off in the vorton wake. a1 = 1e-4 is the order the
        thesis (after Leishman et al. 2002) and physics.md give; for the Caradonna-Tung
        rotor at 8 deg it grows the tip vortex's core to 4.5 % of the chord in one
        revolution (measured on the panel wake), within the 3-10 % quoted for measured tip
        vortices.
    buffer_wake_age_deg = 20
        The newest wake rows stay vortex rings (filaments) for this wake age before turning
        into particles: the near wake that sets the tip loss stays a sharp sheet, and at
        least one row always separates the trailing edge from the particles.
    particle_overlap = 1.5
        Particle core over the larger spacing between neighbouring particles; the high-
        order algebraic kernel converges only for overlapping cores (sigma/h > 1).
    ring_core_fraction = 0.1, ring_core_model = 'vatistas' (n = 2)
        Core of bound and buffer filaments, as a fraction of the smallest panel dimension:
        a regularisation that keeps wake points that drift close to a filament finite. A
        collocation point is at least half a panel from any filament, i.e. at least 5
        cores, where Vatistas n = 2 scales the singular velocity by
        (r/rc)^2 / sqrt(1 + (r/rc)^4) = 0.99920: the core moves the influence of the
        nearest filaments by 8e-4 (tests/kernels: closed form). Vatistas n = 2 is the
        profile that fits measured rotor tip vortices (Bhagwat & Leishman 2002) and is
        algebraic, so the filament loops vectorise; 'lamb-oseen' (an exponential, about
        3x slower per interaction here) and 'scully' (n = 1) are the alternatives.
    integrator = 'euler'
        Time integrator of the wake's positions (buffer nodes and particles): explicit Euler,
        Adams-Bashforth of order 2 ('ab2') or 3 ('ab3'), each node and particle keeping
        the velocities of its last steps; a new one starts with Euler and climbs to the
        order its history allows (tests/wake/test_integrators.py shows the orders); or
        'abm', the Adams-Bashforth-Moulton predictor-corrector of order 3 (AB3 predicts,
        the whole flow is evaluated again at the predicted wake, with the blades a step on
        and the circulation just solved, and Adams-Moulton 3 corrects; a new element's
        first step is Heun's), which costs a second evaluation of the wake's velocity per
        step. The strengths keep the stretching step below.
    stretching = 'transposed'
        The explicit rate conserves total particle strength exactly (physics.md sec. 3);
        the step is the Cayley map of the frozen gradient, which keeps a rotation a
        rotation. Its change of the total strength of a free particle set is of second
        order in dt (test), and first order where the particles fade with age (faded
        sources break the pairwise antisymmetry). The gradient includes each particle's
        own term only with stretching_own_term (below).
    stretching_own_term = False
        Whether the Cayley map's matrix keeps each particle's own term, -q(0)/(4 pi)
        eps.alpha, a rotation about its strength that adds nothing to the explicit rate;
        False, the default, is the consistent discretisation (the other particles' and the
        filaments' gradient only). With the bound core and no growth (the defaults before)
        the 8 deg run without it diverged at step 712, which the own term's damping hid;
        with the wake's core of 0.05 c grown with age it runs, and the 20-revolution C_T
        at 5 / 8 / 12 deg is within 0.15 % of the runs with it (docs/wake.md). The
        relaxation's local vorticity keeps the own term either way.
    relaxation = 0.3
        Pedrizzetti relaxation of each strength towards the local vorticity, as the
        fraction per 10 deg of rotation: 1 - 0.7^(dpsi/10 deg) per step (0.3 at 10 deg,
        0.16 at 5 deg, 0.66 at 30 deg), a rate per unit time, so that a time-step study
        does not change it.
    relaxation_scheme = 'projection'
        How a strength turns (kernels/particles.relax_to_vorticity): 'projection' keeps
        only its component along the local vorticity's line, so no strength changes sense
        or grows; 'magnitude' (Pedrizzetti's form, the default before) keeps its length and
        turns it to the local vorticity's direction, also when it points against it: a
        root-vortex or inboard-sheet particle in the tip vortices' smoothed field is wiped
        out or turned round. The wake's circulation about the shaft, which Kelvin's theorem
        holds once the wake has reached its age limit, went from -25 to -67 m^2/s between
        revolutions 10 and 20 at 5 deg with 'magnitude' (-14 to -16 with 'projection'; at
        8 deg -44 to -115 against -28 to -49), and C_T kept falling (-8.1 % from revolutions
        11-15 to 16-20 at 5 deg, against -1.9 %; docs/wake.md, "The 5 deg drift is the
        relaxation ...").
    max_wake_age_revs = 8
        Particles older than this are removed. In hover the far wake moves down about
        0.6 R per revolution, so 8 revolutions lie ~5 R below the disk, where a semi-infinite
        vortex cylinder's induced velocity at the disk is within 2 % of the infinite one.
    prune_radius_over_R = 3, prune_distance_over_R = 12
        Particles farther than this from the shaft, or from the rotor plane, are removed. In
        ground effect the wake turns into a wall jet; beyond 3 R its particles, each a dipole
        with its image, induce a velocity at the rotor that falls as the inverse cube of the
        distance, and at z/R = 0.5 they were where strengths blew up.
    ground_removal_core_fraction = 0.5
        In ground runs a particle closer to the ground than this fraction of its core is
        removed (with its image it is a dipole the overlapping cores cannot resolve).
    merge_age_revs = None, merge_steps = 2
        With a wake age in revolutions, particles older than it are merged in groups (one
        blade, one span strip, merge_steps time steps of shedding) into one particle that
        keeps their total strength and centre of vorticity (rotor_gym/wake/merge.py): a
        multi-resolution wake whose far part, which sets the inflow and the wall jet, costs
        a fraction of the near wake. Off at the defaults; the fidelity presets use it.
    inboard_merge_age_revs = None
        With a wake age in revolutions, the particles of every strip but the outermost (the
        inboard sheet, the hub strip included) merge at this age, and the outermost strip's,
        which roll up into the tip vortex, at merge_age_revs (None there: never). The
        inboard sheet's vorticity is spread over the span and carried down fast through the
        disk; the tip vortex is a concentrated line, and the ground-effect increment at
        z/R 1.5 needs it resolved for several revolutions (docs/fidelity.md). None: every
        strip merges at merge_age_revs.
    particle_precision = 'float64'
        Arithmetic of the particle kernel, the dominant cost: 'float32' runs about twice
        the interactions per second; from the same developed wake the loads stay within
        1e-6 of float64 over four revolutions (tests/solver/test_precision.py holds one
        revolution to 1e-5). State and everything else stay float64.
    particle_summation = 'auto', tree_order = 7, tree_theta = 0.5
        How the particle sums are done: 'direct' (M N interactions), 'tree' (the fast
        multipole method of kernels/tree.py: Cartesian expansions of the smoothed kernel to
        total order tree_order, cells interacting when their radii add up to at most
        tree_theta times their distance), or 'auto': the tree above a measured crossover
        (kernels/summation.py), for float64 particles. At order 7 and theta 0.5 the velocity
        and its gradient are within about 1e-4 relative RMS of the direct sum (tests/kernels/
        test_tree.py); the error falls about as theta^order.
    tree_near_precision = 'float32'
        Arithmetic of the tree's near field (the leaves it sums directly, about 70 % of its
        time in float64; the expansions stay float64): float32, with positions taken
        relative to the target leaf's centre first, adds about 1e-6 relative RMS to the
        tree's 1e-4 error at 2.4x the interactions per second (docs/tree.md).
    blade_symmetry = True
        In axial flight (hover, climb, descent, a ground plane normal to the shaft, a
        vertical gust) the flow of an N-bladed rotor repeats every 1/N turn, so only blade
        0's wake is stored and advanced; the other blades' bound rings and wakes enter as
        sources rotated by 2 pi b/N. Velocities are computed at 1/N of the targets, the
        same equations at 1/N of the cost (tests/solver/test_symmetry.py: the loads
        match the full N-blade step to round-off). Flow with a component in the rotor
        plane needs blade_symmetry=False; it is ignored for one blade or a fixed wing.
    max_speed_over_tip = 20
        A particle or wake node faster than this many tip speeds is taken as divergence.
    profile_drag_cd0 = 0
        Uniform section profile-drag coefficient added to the torque (inviscid by default).
    """

    n_chordwise: int = 4
    n_spanwise: int = 12
    spanwise_spacing: str = "cosine"
    dpsi_deg: float = 10.0
    wake_model: str = "vorton"
    wake_core_over_chord: float | None = 0.05
    core_growth: bool | None = True
    core_growth_a1: float = 1e-4
    buffer_wake_age_deg: float = 20.0
    buffer_rows: int | None = None
    particle_overlap: float = 1.5
    max_particles_per_ring: int = 4
    ring_core_fraction: float = 0.1
    ring_core_model: str = "vatistas"
    integrator: str = "euler"
    stretching: str = "transposed"
    stretching_own_term: bool = False
    relaxation: float = 0.3
    relaxation_scheme: str = "projection"
    free_wake: bool = True
    max_wake_age_revs: float | None = 8.0
    wake_fade_revs: float = 1.0
    prune_radius_over_R: float = 3.0
    prune_distance_over_R: float = 12.0
    root_vortex: str = "hub"
    ground_removal_core_fraction: float = 0.5
    merge_age_revs: float | None = None
    inboard_merge_age_revs: float | None = None
    merge_steps: int = 2
    particle_precision: str = "float64"
    particle_summation: str = "auto"
    tree_order: int = DEFAULT_ORDER
    tree_theta: float = DEFAULT_THETA
    tree_near_precision: str = DEFAULT_NEAR_PRECISION
    blade_symmetry: bool = True
    max_speed_over_tip: float = 20.0
    profile_drag_cd0: float = 0.0

    def __post_init__(self):
        _checks.integer("n_chordwise", self.n_chordwise, 1, 64)
        _checks.integer("n_spanwise", self.n_spanwise, 2, 512)
        _checks.choice("spanwise_spacing", self.spanwise_spacing, SPACINGS)
        _checks.in_range("dpsi_deg", self.dpsi_deg, 0.5, 45.0)
        _checks.choice("wake_model", self.wake_model, WAKE_MODELS)
        if self.wake_core_over_chord is not None:
            _checks.in_range("wake_core_over_chord", self.wake_core_over_chord, 1e-4, 1.0)
        if self.core_growth is not None and not isinstance(self.core_growth, bool):
            raise ValueError(f"core_growth must be True, False or None, got {self.core_growth!r}")
        _checks.in_range("core_growth_a1", self.core_growth_a1, 0.0, 1.0)
        _checks.in_range("buffer_wake_age_deg", self.buffer_wake_age_deg, 0.0, 3600.0)
        if self.buffer_rows is not None:
            _checks.integer("buffer_rows", self.buffer_rows, 1, 100000)
        _checks.in_range("particle_overlap", self.particle_overlap, 0.5, 5.0)
        _checks.integer("max_particles_per_ring", self.max_particles_per_ring, 1, 64)
        _checks.in_range("ring_core_fraction", self.ring_core_fraction, 1e-6, 1.0)
        _checks.choice("ring_core_model", self.ring_core_model, CORE_MODELS)
        _checks.choice("integrator", self.integrator, INTEGRATORS)
        _checks.choice("stretching", self.stretching, STRETCHING)
        _checks.in_range("relaxation", self.relaxation, 0.0, 1.0)
        _checks.choice("relaxation_scheme", self.relaxation_scheme, RELAXATION_SCHEMES)
        _checks.choice("root_vortex", self.root_vortex, ROOT_VORTEX)
        for name in ("free_wake", "blade_symmetry", "stretching_own_term"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if self.max_wake_age_revs is not None:
            _checks.in_range("max_wake_age_revs", self.max_wake_age_revs, 0.1, 1000.0)
        _checks.in_range("wake_fade_revs", self.wake_fade_revs, 0.0, 100.0)
        _checks.in_range("prune_radius_over_R", self.prune_radius_over_R, 1.0, 1000.0)
        _checks.in_range("prune_distance_over_R", self.prune_distance_over_R, 1.0, 1000.0)
        _checks.in_range("ground_removal_core_fraction", self.ground_removal_core_fraction, 0.0, 10.0)
        if self.merge_age_revs is not None:
            _checks.in_range("merge_age_revs", self.merge_age_revs, 0.0, 1000.0)
        if self.inboard_merge_age_revs is not None:
            _checks.in_range("inboard_merge_age_revs", self.inboard_merge_age_revs, 0.0, 1000.0)
        _checks.integer("merge_steps", self.merge_steps, 2, 1000)
        _checks.choice("particle_precision", self.particle_precision, PRECISIONS)
        _checks.choice("particle_summation", self.particle_summation, SUMMATIONS)
        _checks.integer("tree_order", self.tree_order, 2, MAX_ORDER)
        _checks.in_range("tree_theta", self.tree_theta, 0.05, 0.95)
        _checks.choice("tree_near_precision", self.tree_near_precision, NEAR_PRECISIONS)
        _checks.in_range("max_speed_over_tip", self.max_speed_over_tip, 1.0, 1e6)
        _checks.in_range("profile_drag_cd0", self.profile_drag_cd0, 0.0, 0.5)

    def resolved_buffer_rows(self) -> int:
        """Rows of vortex rings kept behind the blade: with the panel wake, every row up to
        the maximum wake age (or buffer_rows); else buffer_rows or buffer_wake_age_deg."""
        if self.buffer_rows is not None:
            return self.buffer_rows
        if self.wake_model == "panel":
            if self.max_wake_age_revs is None:
                return UNLIMITED_ROWS
            return max(1, int(math.ceil(self.max_wake_age_revs * 360.0 / self.dpsi_deg - 1e-9)))
        return max(1, int(math.ceil(self.buffer_wake_age_deg / self.dpsi_deg - 1e-9)))

    def resolved_core_growth(self) -> bool:
        """Whether the wake filaments' cores grow with age (core_growth; None: with the panel wake)."""
        return self.wake_model == "panel" if self.core_growth is None else self.core_growth

    def with_(self, **changes) -> "SolverSettings":
        return replace(self, **changes)
