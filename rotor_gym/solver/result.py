"""Running a simulation for whole revolutions and collecting its result."""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import _checks
from ..errors import SolverDivergenceError
from ..theory.momentum import figure_of_merit
from .trim import ThrustTrim


@dataclass
class SimulationResult:
    """Outcome of `Simulation.run`; CT, CQ, CP, FM, thrust, torque and power are means over
    the last `average_revolutions` revolutions (the last one unless asked otherwise)."""

    rotor: str
    collective_deg: float
    revolutions: float
    dpsi_deg: float
    CT: float
    CQ: float
    CP: float
    FM: float
    CT_history: list
    CQ_history: list
    CT_last_rev_variation: float
    thrust_n: float
    torque_nm: float
    power_w: float
    spanwise: dict
    tip_vortex: dict
    n_particles: int
    n_pruned: int
    n_ground_removed: int
    max_particle_speed_over_tip: float
    height_over_R: float | None
    climb_velocity_m_s: float
    thrust_coefficient_target: float | None
    trim_converged: bool | None
    wall_time_s: float
    settings: dict = field(default_factory=dict)
    average_revolutions: float = 1.0
    # why the figures are a point in the start-up transient, not results (None: settled)
    transient: str | None = None
    # the rolled-up tip vortex's path (tip_vortex_centroid_path) beside tip_vortex, the
    # outermost strip's
    tip_vortex_centroid: dict = field(default_factory=dict)

    @property
    def settled(self) -> bool:
        return self.transient is None

    def to_dict(self) -> dict:
        """Plain types only; a non-finite number (an undefined FM, say) becomes None so that
        the JSON output stays standard JSON."""
        return _finite_or_none(asdict(self))


def _finite_or_none(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def tip_vortex_path(sim, blade: int = 0) -> dict:
    """Tip-vortex path of one blade: buffer tip nodes, then particles tagged at the tip.

    Wake age in degrees; r/R from the shaft; z/R positive below the rotor plane (under
    blade symmetry every blade's path is blade 0's rotated, the same r and z).
    """
    _checks.integer("blade", blade, 0, sim.nb - 1)
    blade = blade % sim.nw
    R = sim.R
    dpsi = math.degrees(sim.omega * sim.dt)
    geo = sim.blade_geometry()
    pts = [geo["ring_nodes"][blade, -1, -1]]
    ages = [0.0]
    for m in range(sim.wake_nodes.shape[1]):
        pts.append(sim.wake_nodes[blade, m, -1])
        ages.append((m + 1) * dpsi)
    sel = (sim.p_blade == blade) & (sim.p_span == sim.ns - 1)
    if np.any(sel):
        page = (sim.step_index - sim.p_birth[sel]) * dpsi
        order = np.argsort(page)
        pts.extend(sim.p_pos[:, sel].T[order])
        ages.extend(page[order])
    pts = np.asarray(pts)
    return {
        "wake_age_deg": [float(a) for a in ages],
        "r_over_R": [float(v) for v in np.hypot(pts[:, 0], pts[:, 1]) / R],
        "z_over_R": [float(v) for v in (sim.hub_z - pts[:, 2]) / R],
    }


def _outboard_trailers(gamma_row: np.ndarray, first_node: int):
    """Trailed circulation of the nodes of one row of rings (gamma_row (n,), zero outside),
    node j carrying gamma[j-1] - gamma[j]; of the nodes from first_node outward."""
    g = np.concatenate([[0.0], gamma_row, [0.0]])
    return (g[:-1] - g[1:])[first_node:]


def tip_vortex_centroid_path(sim, blade: int = 0) -> dict:
    """Path of the rolled-up tip vortex of one blade: at each wake age the centroid of the
    vorticity trailed outboard of the peak of the bound circulation, the part of the wake that
    rolls up into the tip vortex (Betz), rather than the path of the outermost strip's
    trailer, which at fine strips winds round that centroid as the sheet's edge rolls up.

    The trailing edge and every buffer row: their trailing nodes outboard of the peak strip,
    weighted by the magnitude of each node's trailed circulation; then the particles of the
    strips outboard of the peak (the tip strip where the peak is there) shed from each row
    (the same birth step), weighted by the magnitude of their strengths. Wake age in degrees; r/R from the shaft; z/R positive below
    the rotor plane; `circulation`, the trailed circulation outboard of the peak at the
    trailing edge and in each buffer row (m^2/s: it is the peak circulation of that row where
    the loading falls monotonically to the tip) and None where the row is particles."""
    _checks.integer("blade", blade, 0, sim.nb - 1)
    blade = blade % sim.nw
    R = sim.R
    dpsi = math.degrees(sim.omega * sim.dt)
    n_hub = sim.n_hub
    te_gamma = sim.gamma[blade, -1]
    k_peak = int(np.argmax(np.abs(te_gamma)))
    first = n_hub + k_peak + 1  # the node at the peak strip's outboard edge
    rows = [(sim.blade_geometry()["ring_nodes"][blade, -1], np.concatenate([np.zeros(n_hub), te_gamma]))]
    rows += [(sim.wake_nodes[blade, m], sim.wake_gamma[blade, m]) for m in range(sim.wake_nodes.shape[1])]
    ages, pts, circ = [], [], []
    for m, (nodes, gamma_row) in enumerate(rows):
        trailed = _outboard_trailers(gamma_row, first)
        w = np.abs(trailed)
        if not w.sum() > 0.0:
            continue
        ages.append(m * dpsi)
        pts.append(w @ nodes[first:] / w.sum())
        circ.append(float(np.sum(trailed)))
    # particles of the strips outboard of the peak; where the peak is the tip strip (a coarse
    # blade), the tip strip's, whose outer edge trails the tip vortex
    outboard = sim.p_span > k_peak if k_peak < sim.ns - 1 else sim.p_span == sim.ns - 1
    sel = (sim.p_blade == blade) & outboard
    if np.any(sel):
        birth = sim.p_birth[sel]
        w = np.linalg.norm(sim.p_alpha[:, sel], axis=0)
        pos = sim.p_pos[:, sel].T
        row = np.floor(birth - 1e-9)  # a row's particles: birth = its shedding step + 1 - fraction
        for key in np.unique(row)[::-1]:  # youngest row first
            g = row == key
            if not w[g].sum() > 0.0:
                continue
            ages.append(float((sim.step_index - np.average(birth[g], weights=w[g])) * dpsi))
            pts.append(w[g] @ pos[g] / w[g].sum())
            circ.append(None)
    pts = np.asarray(pts).reshape(-1, 3)
    return {
        "wake_age_deg": [float(a) for a in ages],
        "r_over_R": [float(v) for v in np.hypot(pts[:, 0], pts[:, 1]) / R],
        "z_over_R": [float(v) for v in (sim.hub_z - pts[:, 2]) / R],
        "circulation": circ,
        "peak_strip": k_peak,
    }


def startup_collective(target_deg: float, step: int, ramp_steps: int) -> float:
    """Collective during the start-up ramp: a cosine rise from 0 to the target.

    An impulsive start sheds the whole bound circulation in one row; that starting vortex
    rolls up into a ring of tightly packed, strongly stretched particles under the rotor,
    which an explicit step at dpsi = 10 deg does not resolve. Spreading the start over a
    revolution sheds the same total circulation over many rows.
    """
    if step >= ramp_steps:
        return target_deg
    return target_deg * 0.5 * (1.0 - math.cos(math.pi * (step + 1) / (ramp_steps + 1)))


SETTLED_TOLERANCE = 0.02  # largest change of the revolution-mean C_T over the last revolution


def transient_reason(ct, n_rev: int, ramp_steps: int) -> str | None:
    """Why a C_T history (one value per step) still is in its start-up transient, or None:
    less than two whole revolutions after the collective ramp, or a mean C_T of the last
    revolution more than SETTLED_TOLERANCE from the one before."""
    after = len(ct) - ramp_steps
    if after < 2 * n_rev:
        return (f"the run ends {after / n_rev:.2g} revolutions after the start-up ramp; "
                "at least 2 are needed to see whether C_T has settled")
    last, before = np.mean(ct[-n_rev:]), np.mean(ct[-2 * n_rev:-n_rev])
    change = abs(last / before - 1.0) if before != 0 else float("inf")
    if not change <= SETTLED_TOLERANCE:
        return (f"the revolution-mean C_T changed by {100 * change:.2g} % over the last revolution "
                f"(settled: at most {100 * SETTLED_TOLERANCE:g} %)")
    return None


def run_simulation(sim, revolutions: float, *, ramp_revolutions: float = 1.0, progress: bool = False,
                   callback=None, thrust_coefficient: float | None = None,
                   average_revolutions: float | None = None) -> SimulationResult:
    if not (isinstance(revolutions, (int, float)) and math.isfinite(revolutions) and 0 < revolutions <= 1000):
        raise ValueError(f"revolutions must be in (0, 1000], got {revolutions!r}")
    if not (isinstance(ramp_revolutions, (int, float)) and 0 <= ramp_revolutions <= revolutions):
        raise ValueError(f"ramp_revolutions must be in [0, revolutions={revolutions}], got {ramp_revolutions!r}")
    if average_revolutions is None:
        average_revolutions = min(1.0, revolutions)  # the last revolution, or the whole of a shorter run
    elif not (isinstance(average_revolutions, (int, float)) and 0 < average_revolutions <= revolutions):
        raise ValueError(f"average_revolutions must be in (0, revolutions={revolutions}], got {average_revolutions!r}")
    n_rev = sim.steps_per_revolution
    n_steps = max(1, int(round(revolutions * n_rev)))
    n_avg = min(n_steps, max(1, int(round(average_revolutions * n_rev))))
    target = sim.collective_deg
    ramp_steps = int(round(ramp_revolutions * n_rev)) if sim.step_index == 0 else 0
    trim = None
    if thrust_coefficient is not None:
        trim = ThrustTrim(thrust_coefficient, getattr(sim.rotor, "solidity", 0.1), sim.nb, n_rev,
                          window_steps=n_avg)
    t0 = time.perf_counter()
    ct, cq, thrust, torque, power = [], [], [], [], []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, desc=f"{getattr(sim.rotor, 'name', 'rotor')}", unit="step", leave=False,
                   disable=None, mininterval=1.0)
    loads = None
    try:
        for i in range(n_steps):
            if i < ramp_steps:
                sim.set_controls(collective_deg=startup_collective(target, i, ramp_steps))
                if i == 0:
                    sim.hold_collective()
            elif trim is not None:
                sim.set_controls(collective_deg=trim.collective(i, ct, target if i == ramp_steps else sim.collective_deg))
            elif i == ramp_steps:
                sim.set_controls(collective_deg=target)
            loads = sim.step()
            ct.append(loads.CT)
            cq.append(loads.CQ)
            thrust.append(loads.thrust_n)
            torque.append(loads.torque_nm)
            power.append(loads.power_w)
            if bar is not None:
                bar.update(1)
                bar.set_postfix(CT=f"{loads.CT:.5f}", particles=sim.n_particles, refresh=False)
            if callback is not None:
                callback(sim, loads)
    except SolverDivergenceError as exc:
        # keep what was computed: the caller can report the history up to the failure
        exc.history = {"CT_history": [float(v) for v in ct], "CQ_history": [float(v) for v in cq],
                       "failed_step": int(exc.step), "steps_completed": len(ct),
                       "revolutions_completed": len(ct) / n_rev, "wall_time_s": time.perf_counter() - t0}
        raise
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    last = slice(n_steps - n_avg, n_steps)  # the averaging window
    CT = float(np.mean(ct[last]))
    CQ = float(np.mean(cq[last]))
    ct_l = np.asarray(ct[max(0, n_steps - n_rev):])
    last_mean = float(np.mean(ct_l))
    variation = float((ct_l.max() - ct_l.min()) / abs(last_mean)) if last_mean != 0 else float("nan")
    return SimulationResult(
        rotor=getattr(sim.rotor, "name", "rotor"),
        collective_deg=float(sim.collective_deg),
        revolutions=float(revolutions),
        dpsi_deg=float(math.degrees(sim.omega * sim.dt)),
        CT=CT,
        CQ=CQ,
        CP=CQ,
        FM=float(figure_of_merit(CT, CQ)),
        CT_history=[float(v) for v in ct],
        CQ_history=[float(v) for v in cq],
        CT_last_rev_variation=variation,
        thrust_n=float(np.mean(thrust[last])),
        torque_nm=float(np.mean(torque[last])),
        power_w=float(np.mean(power[last])),
        spanwise={
            "r_over_R": [float(v) for v in loads.strip_r_m / sim.R],
            "cl": [float(v) for v in loads.strip_cl],
            "gamma": [float(v) for v in loads.strip_gamma],
        },
        tip_vortex=tip_vortex_path(sim),
        n_particles=int(sim.n_particles),
        n_pruned=int(sim.n_pruned),
        n_ground_removed=int(sim.n_ground_removed),
        max_particle_speed_over_tip=float(sim.max_speed_over_tip),
        height_over_R=(sim.hub_z / sim.R) if sim.ground else None,
        climb_velocity_m_s=float(sim.climb_velocity_m_s),
        thrust_coefficient_target=thrust_coefficient,
        trim_converged=None if trim is None else bool(trim.converged(ct)),
        wall_time_s=float(wall),
        settings=asdict(sim.settings),
        average_revolutions=n_avg / n_rev,
        transient=transient_reason(ct, n_rev, ramp_steps),
        tip_vortex_centroid=tip_vortex_centroid_path(sim),
    )
