"""Parameter studies built on the solver: the in-ground-effect sweep, the climb sweep, the wake
models under each core model (the thesis's study)."""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import _checks
from .io.files import save_figure
from .solver.uvlm import Simulation
from .theory.bemt import bemt
from .theory.ground_effect import cheeseman_bennett_power_ratio, cheeseman_bennett_thrust_ratio, hayden_power_ratio
from .theory.momentum import climb_induced_ratio, uniform_inflow_thrust_coefficient


def _run(rotor, settings, revolutions, collective_deg, thrust_coefficient, height, progress=False,
         average_revolutions=None):
    sim = Simulation(rotor, collective_deg, settings, height_over_R=height)
    return sim.run(revolutions, progress=progress, thrust_coefficient=thrust_coefficient,
                   average_revolutions=average_revolutions)


def _run_all(tasks: list[dict], jobs: int, progress: bool):
    """_run(**task) for each task, in this process or in `jobs` worker processes of one
    numba thread each (without progress bars); the results in the order of tasks. Each run
    is deterministic and independent, so the results do not depend on jobs."""
    if jobs == 1 or len(tasks) <= 1:
        return [_run(**t, progress=progress) for t in tasks]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from .parallel import worker_environment

    with worker_environment(1), ProcessPoolExecutor(max_workers=min(jobs, len(tasks)),
                                                    mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(_run, **t) for t in tasks]
        return [f.result() for f in futures]


def ground_effect_sweep(rotor, heights_over_R, *, collective_deg: float | None = 8.0,
                        thrust_coefficient: float | None = None, settings=None, revolutions: float = 10.0,
                        average_revolutions: float | None = None, jobs: int = 1, progress: bool = False) -> dict:
    """Run the rotor out of ground effect and at each height, in one call.

    At fixed collective the result is T_IGE/T_OGE. At fixed thrust (collective trimmed to
    `thrust_coefficient`, starting from `collective_deg`) it is P_IGE/P_OGE; because the trim
    leaves up to 1 % of thrust error, each power is first brought to the exact target
    thrust with the momentum-theory scaling C_P ~ C_T^(3/2). Every figure is the mean over
    the last `average_revolutions` of each run (None: the last one; the trim's convergence
    is judged on the same window). jobs > 1 runs the heights in that many processes of one thread each.
    """
    heights = [float(h) for h in heights_over_R]
    if not heights:
        raise ValueError("heights must name at least one height over R")
    jobs = _checks.integer("jobs", jobs, 1, 256)
    start = 8.0 if collective_deg is None else collective_deg
    results = _run_all([dict(rotor=rotor, settings=settings, revolutions=revolutions, collective_deg=start,
                             thrust_coefficient=thrust_coefficient, height=h, average_revolutions=average_revolutions)
                        for h in [None] + heights], jobs, progress)
    oge = results[0]

    def power_at_target(res):
        if thrust_coefficient is None:
            return res.CP
        return res.CP * (thrust_coefficient / res.CT) ** 1.5

    rows = []
    for h, res in zip(heights, results[1:]):
        row = {
            "height_over_R": h,
            "CT": res.CT,
            "CP": res.CP,
            "collective_deg": res.collective_deg,
            "trim_converged": res.trim_converged,
            "max_particle_speed_over_tip": res.max_particle_speed_over_tip,
            "n_particles": res.n_particles,
            "n_ground_removed": res.n_ground_removed,
            "wall_time_s": res.wall_time_s,
        }
        if thrust_coefficient is None:
            row["T_IGE_over_T_OGE"] = res.CT / oge.CT
            row["cheeseman_bennett_T_ratio"] = float(cheeseman_bennett_thrust_ratio(h))
        else:
            row["P_IGE_over_P_OGE"] = power_at_target(res) / power_at_target(oge)
            row["cheeseman_bennett_P_ratio"] = float(cheeseman_bennett_power_ratio(h))
            row["hayden_P_ratio"] = float(hayden_power_ratio(h))
        rows.append(row)
    return {
        "rotor": rotor.name,
        "mode": "fixed_collective" if thrust_coefficient is None else "fixed_thrust",
        "collective_deg": None if thrust_coefficient is not None else start,
        "thrust_coefficient": thrust_coefficient,
        "revolutions": revolutions,
        "average_revolutions": oge.average_revolutions,
        "oge": {"CT": oge.CT, "CP": oge.CP, "collective_deg": oge.collective_deg, "trim_converged": oge.trim_converged,
                "wall_time_s": oge.wall_time_s},
        "heights": rows,
    }


def plot_ground_effect(sweep: dict, path) -> None:
    """PNG of the sweep beside Cheeseman-Bennett and Hayden (written atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = np.array([r["height_over_R"] for r in sweep["heights"]])
    zz = np.linspace(0.4, max(3.2, h.max() * 1.05), 200)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    if sweep["mode"] == "fixed_collective":
        ax.plot(h, [r["T_IGE_over_T_OGE"] for r in sweep["heights"]], "o-", label="rotor_gym UVLM (fixed collective)")
        ax.plot(zz, cheeseman_bennett_thrust_ratio(zz), "--", label="Cheeseman & Bennett (constant power)")
        ax.set_ylabel("T_IGE / T_OGE")
    else:
        ax.plot(h, [r["P_IGE_over_P_OGE"] for r in sweep["heights"]], "o-", label="rotor_gym UVLM (trimmed thrust)")
        ax.plot(zz, cheeseman_bennett_power_ratio(zz), "--", label="Cheeseman & Bennett")
        ax.plot(zz, hayden_power_ratio(zz), ":", label="Hayden (1976)")
        ax.set_ylabel("P_IGE / P_OGE (induced, constant thrust)")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("hub height over rotor radius z/R")
    ax.set_title(f"{sweep['rotor']}: ground effect")
    ax.grid(alpha=0.3)
    ax.legend()
    save_figure(fig, path)


def climb_sweep(rotor, climb_ratios, *, collective_deg: float = 12.0, settings=None, revolutions: float = 10.0,
                average_revolutions: float | None = None, progress: bool = False) -> dict:
    """The rotor at fixed collective in axial climb, at each climb ratio lambda_c =
    V_c / (Omega R) (0 is hover), with the free vortex wake, blade-element momentum theory
    (tip loss) and blade-element theory with uniform momentum inflow, in one call.

    Per climb ratio: C_T, C_P and the thrust lost to climb, C_T(hover) - C_T(lambda_c), of
    each model (the vortex runs' figures are means over their last `average_revolutions`
    revolutions, the last one by default, flagged `transient` when the last had not
    settled); the ideal power of momentum theory at the vortex run's thrust,
    C_T (lambda_c + lambda_i), and the ratio of it to the run's C_P (in hover the figure of
    merit). A climb ratio must leave the rotor in its normal working state:
    momentum theory then has thrust, lambda_c < 2 theta_0.75 / 3."""
    ratios = [float(v) for v in climb_ratios]
    if not ratios:
        raise ValueError("climb_ratios must name at least one climb ratio V_c/(Omega R)")
    for v in ratios:
        _checks.in_range("climb_ratio", v, 0.0, 0.5)
    if 0.0 not in ratios:
        ratios = [0.0] + ratios  # the hover reference of the thrust lost to climb
    ratios = sorted(set(ratios))
    theta = math.radians(collective_deg)
    for v in ratios:  # refuse a climb ratio momentum theory cannot carry before any run
        uniform_inflow_thrust_coefficient(rotor.solidity, theta, climb_inflow=v)
    vt = rotor.tip_speed_m_s
    rows = []
    for v in ratios:
        res = Simulation(rotor, collective_deg, settings, climb_velocity_m_s=v * vt).run(
            revolutions, average_revolutions=average_revolutions, progress=progress)
        averaged = res.average_revolutions
        b = bemt(rotor, collective_deg, climb_velocity_m_s=v * vt)
        ct_m = uniform_inflow_thrust_coefficient(rotor.solidity, theta, climb_inflow=v)
        # momentum theory's induced inflow at the run's thrust: lambda_i (lambda_c + lambda_i) = C_T / 2
        lam_h = math.sqrt(0.5 * max(res.CT, 0.0))
        lam_i = lam_h * climb_induced_ratio(v / lam_h) if lam_h > 0.0 else 0.0
        cp_ideal = res.CT * (v + lam_i)
        rows.append({"climb_ratio": v, "climb_velocity_m_s": v * vt, "CT": res.CT, "CP": res.CP,
                     "CP_ideal": cp_ideal, "ideal_over_actual_power": cp_ideal / res.CP if res.CP > 0 else None,
                     "transient": res.transient, "max_particle_speed_over_tip": res.max_particle_speed_over_tip,
                     "n_particles": res.n_particles, "wall_time_s": res.wall_time_s,
                     "bemt_CT": b.CT, "bemt_CP": b.CP, "momentum_CT": ct_m})
    hover = rows[0]
    for row in rows:
        row["CT_lost"] = hover["CT"] - row["CT"]
        row["bemt_CT_lost"] = hover["bemt_CT"] - row["bemt_CT"]
        row["momentum_CT_lost"] = hover["momentum_CT"] - row["momentum_CT"]
        row["CT_lost_over_bemt"] = row["CT_lost"] / row["bemt_CT_lost"] if row["climb_ratio"] > 0 else None
    return {"rotor": rotor.name, "collective_deg": float(collective_deg), "revolutions": float(revolutions),
            "average_revolutions": averaged, "climb": rows}


def plot_climb(sweep: dict, path) -> None:
    """PNG of C_T and C_P against climb ratio, every model (written atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sweep["climb"]
    lam = [r["climb_ratio"] for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    a1.plot(lam, [r["CT"] for r in rows], "o-", label="rotor_gym UVLM (vorton wake)")
    a1.plot(lam, [r["bemt_CT"] for r in rows], "s--", label="BEMT (tip loss)")
    a1.plot(lam, [r["momentum_CT"] for r in rows], "^:", label="blade-element + uniform momentum inflow")
    a1.set_ylabel("C_T")
    a2.plot(lam, [r["CP"] for r in rows], "o-", label="rotor_gym UVLM")
    a2.plot(lam, [r["bemt_CP"] for r in rows], "s--", label="BEMT")
    a2.plot(lam, [r["CP_ideal"] for r in rows], ":", label="momentum ideal at the UVLM thrust")
    a2.set_ylabel("C_P")
    for ax in (a1, a2):
        ax.set_xlabel("climb ratio V_c / (Omega R)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{sweep['rotor']}: axial climb at {sweep['collective_deg']:g} deg collective")
    save_figure(fig, path)


CORE_MODELS = ("lamb-oseen", "scully", "vatistas")


def revolution_means(ct_history, steps_per_rev: int) -> list[float]:
    """The mean C_T of every whole revolution of a history (a last partial one left out)."""
    ct = np.asarray(ct_history)
    n = ct.shape[0] // steps_per_rev
    return [float(v) for v in ct[: n * steps_per_rev].reshape(n, steps_per_rev).mean(axis=1)]


RADIAL_BANDS_OVER_R = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, math.inf)


def wake_circulation(pos, alpha, radius_m: float, bands_over_R=RADIAL_BANDS_OVER_R) -> dict:
    """The azimuthal circulation of a particle wake about the shaft (the z axis through the
    origin): the sum over particles of alpha_theta / (2 pi r), in all and in each radial band
    [bands[i], bands[i+1]) of r/R (an infinite last edge is reported as None). A vortex ring
    of circulation G about the shaft gives G however many particles carry it; in an
    axisymmetric inviscid wake Kelvin's theorem keeps every ring's, so a steady wake's total
    changes only by what is shed and removed. pos, alpha: (3, N) (Simulation.particles());
    particles on the axis carry none."""
    pos = np.asarray(pos, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    bands = np.asarray(bands_over_R, dtype=float)
    r = np.hypot(pos[0], pos[1])
    on = r > 1e-12 * max(radius_m, 1.0)
    a_theta = (pos[0, on] * alpha[1, on] - pos[1, on] * alpha[0, on]) / r[on]
    circ = a_theta / (2.0 * np.pi * r[on])
    band_sums, _ = np.histogram(r[on] / radius_m, bins=bands, weights=circ)
    return {"total": float(circ.sum()), "bands_over_R": [float(b) if math.isfinite(b) else None for b in bands],
            "by_band": [float(v) for v in band_sums]}


def wake_circulation_by_age(pos, alpha, age_revs, radius_m: float, hub_z_m: float = 0.0,
                            bands_over_R=RADIAL_BANDS_OVER_R) -> list[dict]:
    """wake_circulation of the particles of each whole revolution of wake age (age_revs (N,):
    each particle's age in revolutions; bin k holds ages [k, k+1)), with where that part of
    the wake lies: the |alpha|-weighted mean radius over R and depth below the hub over R
    (None for an empty bin). Where a drifting wake's circulation appears, in age and radius."""
    pos = np.asarray(pos, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    age = np.asarray(age_revs, dtype=float)
    if age.shape != (pos.shape[1],):
        raise ValueError(f"age_revs must have one age per particle ({pos.shape[1]}), got shape {age.shape}")
    weight = np.linalg.norm(alpha, axis=0)
    out = []
    for k in range(int(np.floor(age.max())) + 1 if age.size else 0):
        sel = (age >= k) & (age < k + 1)
        row = {"age_revs": [float(k), float(k + 1)], "n_particles": int(sel.sum()),
               **wake_circulation(pos[:, sel], alpha[:, sel], radius_m, bands_over_R)}
        w = weight[sel]
        if w.sum() > 0.0:
            row["mean_r_over_R"] = float(np.average(np.hypot(pos[0, sel], pos[1, sel]), weights=w) / radius_m)
            row["mean_depth_over_R"] = float(np.average(hub_z_m - pos[2, sel], weights=w) / radius_m)
        else:
            row["mean_r_over_R"] = row["mean_depth_over_R"] = None
        out.append(row)
    return out


def core_model_study(rotor, *, collectives=(5.0, 8.0, 12.0), cores=CORE_MODELS, core_sizes=(None,),
                     revolutions: float = 10.0, settings=None, out_dir=None, progress: bool = False,
                     provenance: dict | None = None) -> dict:
    """The thesis's study of the wake models (its Tables 4.2-4.7): the panel wake under each
    core model and initial core size, and the vorton wake, at each collective.

    Per run: C_T of every revolution (the convergence history), C_T, C_Q and FM of the
    last revolution (flagged `transient` when it had not settled), the tip-vortex path and
    the wall time. core_sizes: the panel wake's initial cores over the tip chord (None: the
    bound filaments' core; it grows with age); the vorton wake keeps the settings' own.
    With out_dir, the study is written there after every run (core_models.json, so an
    interrupted study keeps what it computed) and at the end as core_models.md and
    core_models.png. provenance (the command, commit, machine) is
    stored with the study."""
    from .solver.settings import SolverSettings

    base = settings if settings is not None else SolverSettings()
    collectives = [float(c) for c in collectives]
    cores = list(cores)
    for c in cores:
        _checks.choice("core", c, CORE_MODELS)
    sizes = [None if s is None else _checks.in_range("core_size", s, 1e-4, 1.0) for s in core_sizes]
    if not collectives or not cores or not sizes:
        raise ValueError("the study needs at least one collective, one core model and one core size")
    for c in collectives:
        Simulation._check_collective(c)
    # the vorton wake as the settings have it (its near wake's core included: 0.05 c by default)
    cases = [("panel", core, size) for core in cores for size in sizes] + [
        ("vorton", base.ring_core_model, base.wake_core_over_chord)]
    study = {"rotor": rotor.name, "revolutions": float(revolutions), "collectives_deg": collectives,
             "settings": asdict(base), **(provenance or {}), "runs": []}
    for theta in collectives:
        for model, core, size in cases:
            st = base.with_(wake_model=model, ring_core_model=core, wake_core_over_chord=size)
            sim = Simulation(rotor, theta, st)
            res = sim.run(revolutions, progress=progress)
            study["runs"].append({
                "model": model, "core": core, "core_over_chord": size, "collective_deg": theta,
                "CT_revolutions": revolution_means(res.CT_history, sim.steps_per_revolution),
                "CT": res.CT, "CQ": res.CQ, "FM": res.FM, "transient": res.transient,
                "tip_vortex": res.tip_vortex, "tip_vortex_centroid": res.tip_vortex_centroid,
                "n_particles": res.n_particles, "wall_time_s": res.wall_time_s})
            if out_dir is not None:
                from .io.files import write_json

                write_json(Path(out_dir) / "core_models.json", study)
    if out_dir is not None:
        write_study_markdown(study, Path(out_dir) / "core_models.md")
        plot_core_models(study, Path(out_dir) / "core_models.png")
    return study


def _case_name(run) -> str:
    if run["model"] == "vorton":
        return "vorton"
    size = "bound core" if run["core_over_chord"] is None else f"r_c0 = {run['core_over_chord']:g} c"
    return f"panel, {run['core']}, {size}"


def path_at(path: dict, ages_deg, key: str = "z_over_R") -> np.ndarray:
    """A tip-vortex path's `key` (depth z/R, or radius r/R) interpolated linearly at wake ages
    (deg), its points taken in order of age."""
    age = np.asarray(path["wake_age_deg"], dtype=float)
    order = np.argsort(age, kind="stable")
    return np.interp(ages_deg, age[order], np.asarray(path[key], dtype=float)[order])


def path_gap(path: dict, reference: dict, up_to_deg: float = 360.0) -> float:
    """Largest |z/R difference| between two tip-vortex paths over wake ages 0..up_to_deg,
    each interpolated at the reference's ages in that range."""
    ages = np.asarray(reference["wake_age_deg"], dtype=float)
    ages = ages[ages <= up_to_deg]
    if ages.size == 0 or not path["wake_age_deg"]:
        return float("nan")
    return float(np.max(np.abs(path_at(path, ages) - path_at(reference, ages))))


def write_study_markdown(study: dict, path) -> None:
    """The study's tables: per collective, C_T of every revolution per case (the thesis's
    Tables 4.2-4.4), then C_T, C_Q, FM and wall time (Tables 4.5-4.7); atomically."""
    from .io.files import atomic_path

    lines = [f"# Wake models: {study['rotor']}, {study['revolutions']:g} revolutions per run", ""]
    for theta in study["collectives_deg"]:
        runs = [r for r in study["runs"] if r["collective_deg"] == theta]
        if not runs:
            continue
        n = max(len(r["CT_revolutions"]) for r in runs)
        lines += [f"## Collective {theta:g} deg", "", "C_T per revolution:", "",
                  "| case | " + " | ".join(str(i + 1) for i in range(n)) + " |",
                  "|---|" + "---|" * n]
        for r in runs:
            lines.append(f"| {_case_name(r)} | " + " | ".join(f"{v:.5f}" for v in r["CT_revolutions"]) + " |")
        lines += ["", "| case | C_T | C_Q | FM | wall time (s) | note |", "|---|---|---|---|---|---|"]
        for r in runs:
            lines.append(f"| {_case_name(r)} | {r['CT']:.5f} | {r['CQ']:.6f} | {r['FM']:.3f} | "
                         f"{r['wall_time_s']:.0f} | {'transient' if r['transient'] else ''} |")
        vorton = next((r for r in runs if r["model"] == "vorton"), None)
        if vorton is not None and all("tip_vortex_centroid" in r for r in runs):
            lines += ["", "Tip vortex, depth z/R below the rotor at 180 / 360 deg of wake age and the largest "
                      "difference from the vorton wake's up to 360 deg: the outermost strip's trailer, and the "
                      "rolled-up vortex (the centroid of the vorticity trailed outboard of the loading's peak):", "",
                      "| case | trailer at 180 / 360 | largest difference | rolled-up at 180 / 360 | largest difference |",
                      "|---|---|---|---|---|"]
            for r in runs:
                tv, tc = r["tip_vortex"], r["tip_vortex_centroid"]
                z_t, z_c = path_at(tv, [180.0, 360.0]), path_at(tc, [180.0, 360.0])
                lines.append(f"| {_case_name(r)} | {z_t[0]:.3f} / {z_t[1]:.3f} | "
                             f"{path_gap(tv, vorton['tip_vortex']):.3f} | {z_c[0]:.3f} / {z_c[1]:.3f} | "
                             f"{path_gap(tc, vorton['tip_vortex_centroid']):.3f} |")
        lines.append("")
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write("\n".join(lines))


def plot_core_models(study: dict, path) -> None:
    """PNG: C_T per revolution and the tip-vortex descent per case, one row per collective."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    thetas = study["collectives_deg"]
    fig, axes = plt.subplots(len(thetas), 2, figsize=(11, 3.6 * len(thetas)), squeeze=False)
    for (a1, a2), theta in zip(axes, thetas):
        for r in (r for r in study["runs"] if r["collective_deg"] == theta):
            ct = r["CT_revolutions"]
            a1.plot(range(1, len(ct) + 1), ct, "o-", ms=3, label=_case_name(r))
            tv = r["tip_vortex"]
            a2.plot(tv["wake_age_deg"], tv["z_over_R"], "-", label=_case_name(r))
        a1.set_title(f"{theta:g} deg: C_T per revolution")
        a1.set_xlabel("revolution")
        a2.set_title(f"{theta:g} deg: tip-vortex descent")
        a2.set_xlabel("wake age (deg)")
        a2.set_ylabel("z/R below the rotor")
        a2.set_xlim(0, 720)
        for ax in (a1, a2):
            ax.grid(alpha=0.3)
        a1.legend(fontsize=7)
    save_figure(fig, path)
