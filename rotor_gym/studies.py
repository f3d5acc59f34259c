"""Parameter studies built on the solver: the in-ground-effect sweep."""

from __future__ import annotations

import numpy as np

from .io.files import save_figure
from .solver.uvlm import Simulation
from .theory.ground_effect import cheeseman_bennett_power_ratio, cheeseman_bennett_thrust_ratio, hayden_power_ratio


def _run(rotor, settings, revolutions, collective_deg, thrust_coefficient, height, progress):
    sim = Simulation(rotor, collective_deg, settings, height_over_R=height)
    return sim.run(revolutions, progress=progress, thrust_coefficient=thrust_coefficient)


def ground_effect_sweep(rotor, heights_over_R, *, collective_deg: float | None = 8.0,
                        thrust_coefficient: float | None = None, settings=None, revolutions: float = 10.0,
                        progress: bool = False) -> dict:
    """Run the rotor out of ground effect and at each height, in one call.

    At fixed collective the result is T_IGE/T_OGE. At fixed thrust (collective trimmed to
    `thrust_coefficient`, starting from `collective_deg`) it is P_IGE/P_OGE; because the trim
    leaves up to 1 % of thrust error, each power is first brought to the exact target
    thrust with the momentum-theory scaling C_P ~ C_T^(3/2).
    """
    heights = [float(h) for h in heights_over_R]
    if not heights:
        raise ValueError("heights must name at least one height over R")
    start = 8.0 if collective_deg is None else collective_deg
    oge = _run(rotor, settings, revolutions, start, thrust_coefficient, None, progress)

    def power_at_target(res):
        if thrust_coefficient is None:
            return res.CP
        return res.CP * (thrust_coefficient / res.CT) ** 1.5

    rows = []
    for h in heights:
        res = _run(rotor, settings, revolutions, start, thrust_coefficient, h, progress)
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
        "oge": {"CT": oge.CT, "CP": oge.CP, "collective_deg": oge.collective_deg, "trim_converged": oge.trim_converged},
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
