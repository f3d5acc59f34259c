"""Fidelity presets: solver settings that trade accuracy for speed, and how far each is
from the solver at its defaults (`rotor-gym fidelity`).

The environment takes its solver settings from here (`fidelity=` in gym.make); the
presets are solver settings, not environment options.
"""

from __future__ import annotations

from . import _checks
from .solver.settings import SolverSettings

# Chosen by `rotor-gym fidelity` against the solver at its defaults (README, "Fidelity
# presets"; docs/fidelity.md has the measurements behind each choice):
# - an 8-revolution wake, as at the defaults: a 2-revolution wake (short-wake) gives 40 %
#   too much thrust and a third of the ground-effect increment, because its wake never
#   reaches the ground nor carries the far-wake inflow; the thrust of the coarse
#   discretisations then matches the defaults within 1-2 %;
# - 4 strips at 30 deg: against the reference with the projection relaxation (the defaults
#   since dd54b62; benchmarks/results/preset_candidates*.json, docs/fidelity.md) 1 x 4 is
#   within 4 % on C_T and 15 % on the increments at z/R 1.0 and 0.75, over the protocol's
#   10-revolution means and over 30-revolution ones; 1 x 3 is 13 % high, and 1 x 5, 6 and 8
#   are 6-9 % high (the 30 deg step's bias, which 4 strips partly cancel);
# - a multi-resolution wake (wake/merge.py): the tip strip's particles merged after 5
#   revolutions of age, the inboard strips' after half a revolution. Merging every
#   strip after 3 revolutions (coarse-tip, the default before) or 2 (the fast of before) moved
#   C_T by less than 2 % but, with 2 particles a ring, lost a third of the increment at
#   z/R 1.5; with the tip strip cut by its width and kept 5 revolutions, merging the inboard
#   sheet after 0.5-3 revolutions keeps every figure within the targets
#   (docs/fidelity.md, "The inboard sheet merged early");
# - float32 particle arithmetic (loads within 1e-6 of float64);
# - 30 deg azimuth steps for fast and default: the environment's step is one solver step,
#   4 ms of flight; with the tip strip capped at 2 particles a ring they lose a third of the
#   increment at z/R 1.5 (coarse-tip), which a 15 deg step keeps at half the speed
#   (half-step, below; docs/fidelity.md, "The step"), and so does the 30 deg step with its
#   tip vortex cut finer and merged later (resolved-tip, default, fast; docs/fidelity.md,
#   "The tip vortex's resolution").
# - a relaxation of 0.3 of a step at the preset's own dpsi, i.e. 1 - 0.7^(10/dpsi) per
#   10 deg (SolverSettings.relaxation is per 10 deg of rotation; half-step keeps coarse-tip's
#   rate per unit time, which gave steadier 10-revolution blocks at 15 deg): at the defaults' rate,
#   0.3 per 10 deg (0.66 a step at 30 deg), C_T fell 7.4 % (coarse-tip), 4.6 % (the fast of before) and
#   12.5 % (fine) below the reference, against +0.9 %, +1.0 % and -7.2 % (docs/fidelity.md),
#   with the magnitude relaxation; with projection the defaults' rate takes 10-35 % more off
#   the increments of 1 x 4 and 1 x 5 (preset_candidates.json).


def _relaxation_of_one_step(fraction: float, dpsi_deg: float) -> float:
    """`relaxation` (per 10 deg) that relaxes `fraction` in one step of dpsi_deg."""
    return 1.0 - (1.0 - fraction) ** (10.0 / dpsi_deg)


# The presets' wake cores and stretching are their own, fixed here rather than taken from
# the solver's defaults: the bound filaments' core without growth, and the stretching with
# each particle's own term, the settings they were chosen and measured with. The solver's
# defaults are a core of 0.05 c grown with age, without the own term (solver/settings.py);
# the presets are measured against them (docs/fidelity.md).
_PRESET_WAKE = dict(wake_core_over_chord=None, core_growth=False, stretching_own_term=True)

# 1 x 4 at 30 deg, 2 particles a ring at most, every strip merged after 3 revolutions: the
# `default` preset until the inboard merge (0521382 and before; the shipped agents were
# trained on it), kept as `coarse-tip`. At 30 deg its cap of 2 a ring binds in the tip strip.
_COARSE_TIP = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, max_particles_per_ring=2,
                             max_wake_age_revs=8.0, wake_fade_revs=0.5, merge_age_revs=3.0,
                             particle_precision="float32", relaxation=_relaxation_of_one_step(0.3, 30.0),
                             **_PRESET_WAKE)

FIDELITIES = {
    # default's lattice and step with its tip strip cut into at most 3 particles a ring, the
    # inboard strips merged after half a revolution and merge groups of 3 steps: over 70
    # revolutions C_T +1.5 %, increments +1 / -5 / -2 / +4 % at 1.5 / 1.0 / 0.75 / 0.6 R, slope
    # -4.4 % (fast's targets are 10 % and 30 %); 2 a ring loses the 1.5 R increment
    # (docs/fidelity.md, "The inboard sheet merged early")
    "fast": _COARSE_TIP.with_(max_particles_per_ring=3, merge_age_revs=5.0, inboard_merge_age_revs=0.5,
                              merge_steps=3),
    # 1 x 4 at 30 deg (the environment's step, 4 ms of flight) with the tip vortex resolved
    # (up to 4 particles a ring, so that the tip strip's rings are cut by their length and
    # width, not by the cap, and merged only after 5 revolutions) and the inboard sheet merged
    # after half a revolution, one blade passage. Over 70 revolutions C_T +1.7 %, increments
    # -3 / -7 / -3 / +1 % at 1.5 / 1.0 / 0.75 / 0.6 R, slope -4.7 %; merging the inboard sheet
    # at any age from 0 to 3 revolutions keeps every figure within the targets (C_T +1.3 to
    # +2.2 %, 1.5 R -11 to +7 %), and at half a revolution it takes a third of the particles
    # off resolved-tip's (934 against 1368 out of ground effect; docs/fidelity.md, "The
    # inboard sheet merged early").
    "default": _COARSE_TIP.with_(max_particles_per_ring=4, merge_age_revs=5.0, inboard_merge_age_revs=0.5),
    # coarse-tip at half its step (15 deg, 2 ms of flight), its relaxation per unit time kept:
    # within the accuracy targets at z/R 1.5, where coarse-tip's wake loses a third of the
    # reference's increment (-4 / +1 / +5 % at 1.5 / 1.0 / 0.75 R over
    # 70 revolutions, against coarse-tip's -37 / -12 / +4 %), at about 0.4 of real time
    # (docs/fidelity.md, "The step")
    "half-step": _COARSE_TIP.with_(dpsi_deg=15.0),
    # coarse-tip with its tip vortex resolved as half-step's is, at the 30 deg step: up to
    # 4 particles a ring (the tip strip's long, narrow rings get 0.18 R cores, against 0.37 R
    # with 2: its cores follow the ring's length, that is the step) and merging after 5
    # revolutions of age instead of 3 (a merge group spans merge_steps = 2 steps, 60 deg of
    # tip vortex at 30 deg, 30 at 15 deg). Over 70 revolutions it is within every accuracy
    # target (+14 / -1 / -1 / +2 % at 1.5 / 1.0 / 0.75 / 0.6 R, C_T +1.5 %, slope -4.1 %);
    # 4 a ring merged after 3 revolutions, or 2-3 a ring merged after 3-4 revolutions or
    # never, lose the 1.5 R increment, while 5 a ring or merging after 6 or never keep it
    # (docs/fidelity.md, "The tip vortex's resolution"). 1368 particles: 0.9-1.0 of real
    # time; default is this with the inboard strips merged after half a revolution.
    "resolved-tip": _COARSE_TIP.with_(max_particles_per_ring=4, merge_age_revs=5.0),
    # the default preset before the inboard merge, on which the shipped agents were trained:
    # -37 / -12 / +4 / +7 % at 1.5 / 1.0 / 0.75 / 0.6 R, C_T +2.4 %, slope -2.9 %
    "coarse-tip": _COARSE_TIP,
    # 2 x 8 at 20 deg; up to 12 particles a ring, so that its tip strip, 0.03 R wide, is cut
    # about as long as wide as resolved-tip's is: with the solver's default of 4 its tip
    # particles were twice that and it lost a third of the 1.5 R increment (-35 %; with 12
    # +9 / +5 / +5 / +4 %, C_T -0.9 %, for 8 % more particles; docs/fidelity.md)
    "fine": SolverSettings(n_chordwise=2, n_spanwise=8, dpsi_deg=20.0, max_particles_per_ring=12,
                           max_wake_age_revs=8.0, merge_age_revs=5.0, particle_precision="float32",
                           relaxation=_relaxation_of_one_step(0.3, 20.0), **_PRESET_WAKE),
    # the "fast" preset before the presets were measured (a 2-revolution wake), kept as the
    # example of what a short wake loses (the PPO policies of before were trained on it)
    "short-wake": SolverSettings(n_chordwise=1, n_spanwise=5, dpsi_deg=30.0, max_particles_per_ring=2,
                                 max_wake_age_revs=2.0, wake_fade_revs=0.5,
                                 relaxation=_relaxation_of_one_step(0.3, 30.0), **_PRESET_WAKE),
}


# What the environment accepts as `fidelity`: the vortex presets and the low-fidelity twin
# (blade elements, lagged momentum inflow, Cheeseman-Bennett ground effect:
# rotor_gym/theory/twin.py), which has no solver settings.
TWIN = "bemt"
ENV_FIDELITIES = (*FIDELITIES, TWIN)


def preset(name: str) -> SolverSettings:
    """The solver settings of a fidelity preset."""
    _checks.choice("fidelity", name, FIDELITIES)
    return FIDELITIES[name]


# --------------------------------------------------------------------------- measurement
# What `rotor-gym fidelity` reports for a set of solver settings, each figure the mean
# over the last `average_revs` revolutions of a run long enough for the wake to develop.
HEIGHTS_OVER_R = (1.5, 1.0, 0.75, 0.6)
COLLECTIVE_DEG = 8.0
SLOPE_COLLECTIVE_DEG = 9.0
SINK_RATE_M_S = 1.0


def _mean_ct(settings, revolutions, average_revs, *, collective_deg=COLLECTIVE_DEG, height_over_R=None,
             climb_velocity_m_s=0.0, rotor="caradonna-tung"):
    import numpy as np

    from .geometry.presets import get_rotor
    from .solver.uvlm import Simulation

    sim = Simulation(get_rotor(rotor), collective_deg, settings, height_over_R=height_over_R,
                     climb_velocity_m_s=climb_velocity_m_s)
    result = sim.run(revolutions)
    n_rev = sim.steps_per_revolution
    ct = np.asarray(result.CT_history)
    every = ct[len(ct) % n_rev:].reshape(-1, n_rev).mean(axis=1)  # each whole revolution's mean
    revs = every[-int(round(average_revs)):]
    return {"CT": float(revs.mean()), "revolution_scatter": float((revs.max() - revs.min()) / revs.mean()),
            "revolution_means": [float(v) for v in every], "wall_time_s": result.wall_time_s,
            "n_particles": result.n_particles}


def developed_revolutions(settings) -> tuple[float, float]:
    """(run length, revolutions averaged): the reference's protocol, 20 revolutions and the
    mean of revolutions 11-20, or longer for a wake older than 9 revolutions. The start-up
    ramp's starting vortex takes about ten revolutions to leave (C_T overshoots by half in
    revolution 2 and then climbs back for several revolutions), so a shorter run measures
    the transient."""
    age = settings.max_wake_age_revs if settings.max_wake_age_revs is not None else 8.0
    return max(20.0, 1.0 + age + 10.0), 10.0


PRESET_AVERAGE_REVS = 60.0


def measured_revolutions(settings) -> tuple[float, float]:
    """(run length, revolutions averaged) of a preset's measurement: the start-up of the
    developed wake (developed_revolutions: ten revolutions for an 8-revolution wake), then
    PRESET_AVERAGE_REVS revolutions averaged. A preset's revolution means scatter by 7-10 %
    in ground effect and its first ten revolutions after the start-up are still settling:
    over ten of them its increment at z/R 1.5 came out 0.047, over each later ten
    0.022-0.035 (docs/fidelity.md, "Longer means"). Its runs are cheap; the reference's,
    steadier, keep developed_revolutions (benchmarks/fidelity_reference.py)."""
    run, average = developed_revolutions(settings)
    return run - average + PRESET_AVERAGE_REVS, PRESET_AVERAGE_REVS


def measure(settings, *, revolutions: float | None = None, average_revs: float | None = None,
            heights=HEIGHTS_OVER_R, rotor: str = "caradonna-tung") -> dict:
    """C_T out of ground effect, T/T_OGE at each height, the collective slope
    C_T(9 deg)/C_T(8 deg) - 1 and the sink-rate response C_T(descending 1 m/s)/C_T - 1,
    all at fixed collective (8 deg) and each a mean over the last average_revs revolutions
    (by default a preset's protocol, measured_revolutions)."""
    if revolutions is None or average_revs is None:
        r, a = measured_revolutions(settings)
        revolutions = r if revolutions is None else revolutions
        average_revs = a if average_revs is None else average_revs
    oge = _mean_ct(settings, revolutions, average_revs, rotor=rotor)
    out = {"revolutions": revolutions, "average_revs": average_revs, "CT_oge": oge["CT"],
           "CT_oge_revolution_scatter": oge["revolution_scatter"], "n_particles_oge": oge["n_particles"],
           "T_over_T_oge": {}, "revolution_scatter": {}, "wall_time_s": oge["wall_time_s"],
           "revolution_means": {"oge": oge["revolution_means"]}}
    for h in heights:
        r = _mean_ct(settings, revolutions, average_revs, height_over_R=float(h), rotor=rotor)
        out["T_over_T_oge"][f"{float(h):g}"] = r["CT"] / oge["CT"]
        out["revolution_scatter"][f"{float(h):g}"] = r["revolution_scatter"]
        out["revolution_means"][f"{float(h):g}"] = r["revolution_means"]
        out["wall_time_s"] += r["wall_time_s"]
    slope = _mean_ct(settings, revolutions, average_revs, collective_deg=SLOPE_COLLECTIVE_DEG, rotor=rotor)
    sink = _mean_ct(settings, revolutions, average_revs, climb_velocity_m_s=-SINK_RATE_M_S, rotor=rotor)
    out["collective_slope"] = slope["CT"] / oge["CT"] - 1.0
    out["sink_rate_response"] = sink["CT"] / oge["CT"] - 1.0
    out["revolution_means"].update(slope=slope["revolution_means"], sink=sink["revolution_means"])
    out["wall_time_s"] += slope["wall_time_s"] + sink["wall_time_s"]
    return out


def measure_against(settings, reference: dict, **kwargs) -> dict:
    """`measure` (same keywords), with its relative errors against `reference` as "error"."""
    m = measure(settings, **kwargs)
    m["error"] = compare(m, reference)
    return m


def env_steps_per_s(fidelity: str, steps: int = 400, seed: int = 0) -> float:
    """RotorGroundEffect-v0 steps/s at a preset, random actions, median of five blocks."""
    from .bench import env_step_rate
    from .envs.landing import RotorGroundEffectEnv

    env = RotorGroundEffectEnv(fidelity=fidelity)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    try:
        return env_step_rate(env, steps, env.action_space.sample, reset_seed=seed + 1)
    finally:
        env.close()


def env_step_s(settings, rotor: str = "caradonna-tung") -> float:
    """Flight seconds in one RotorGroundEffect-v0 step (one solver step) at these settings:
    a preset's steps/s times this is its real-time factor."""
    import math

    from .geometry.presets import get_rotor

    return math.radians(settings.dpsi_deg) / get_rotor(rotor).omega_rad_s


def compare(measured: dict, reference: dict) -> dict:
    """Relative errors of a preset's figures against the reference's."""
    err = {"CT_oge": measured["CT_oge"] / reference["CT_oge"] - 1.0, "increment": {}}
    for h, ratio in measured["T_over_T_oge"].items():
        ref = reference["T_over_T_oge"].get(h)
        if ref is not None and ref != 1.0:
            err["increment"][h] = (ratio - 1.0) / (ref - 1.0) - 1.0
    err["collective_slope"] = measured["collective_slope"] / reference["collective_slope"] - 1.0
    err["sink_rate_response"] = measured["sink_rate_response"] / reference["sink_rate_response"] - 1.0
    return err


def fidelity_table(names=None, *, reference: dict | None = None, reference_revolutions: float = 20.0,
                   reference_average_revs: float = 10.0, env_steps: int = 400, progress=None) -> dict:
    """Every preset's figures against the solver at its defaults (computed here unless
    `reference` is given, e.g. from an earlier --json), with env steps/s, the flight time
    of a step and the real-time factor (flight seconds per wall second: the presets' steps
    differ)."""
    import datetime

    from .bench import machine, source_revision

    names = list(FIDELITIES) if names is None else list(names)
    for n in names:
        _checks.choice("fidelity", n, FIDELITIES)
    say = progress or (lambda msg: None)
    if reference is None:
        say(f"reference: solver defaults, {reference_revolutions:g} revolutions per run")
        reference = measure(SolverSettings(), revolutions=reference_revolutions, average_revs=reference_average_revs)
    rows = {}
    for n in names:
        say(f"preset {n}")
        m = measure_against(FIDELITIES[n], reference)
        m["env_steps_per_s"] = env_steps_per_s(n, env_steps)
        m["env_step_s"] = env_step_s(FIDELITIES[n])
        m["real_time_factor"] = m["env_steps_per_s"] * m["env_step_s"]
        m["settings"] = {k: v for k, v in vars(FIDELITIES[n]).items()}
        rows[n] = m
    return {"machine": machine(), **source_revision(), "date": datetime.date.today().isoformat(), "reference": reference,
            "presets": rows}


def plot_fidelity(table: dict, path) -> None:
    """Error against the real-time factor (flight seconds per wall second; the presets'
    steps differ, so steps/s would not compare them), one point per preset (PNG, written
    atomically)."""
    import matplotlib

    matplotlib.use("Agg")  # only in this plotting helper, which always writes a file
    import matplotlib.pyplot as plt

    from .io.files import save_figure

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    names = list(table["presets"])
    rate = [table["presets"][n]["real_time_factor"] for n in names]
    series = [("C_T out of ground effect", lambda e: e["CT_oge"])]
    for h in table["reference"]["T_over_T_oge"]:
        series.append((f"increment at z/R {h}", lambda e, h=h: e["increment"].get(h, float("nan"))))
    series.append(("collective slope", lambda e: e["collective_slope"]))
    for label, get in series:
        ax.plot(rate, [100 * abs(get(table["presets"][n]["error"])) for n in names], "o", label=label)
    for n, x in zip(names, rate):
        # each preset named above its largest error (presets close in speed differ there)
        errors = [100 * abs(get(table["presets"][n]["error"])) for _, get in series]
        ax.vlines(x, min(errors), max(errors), color="0.75", lw=0.8, zorder=0)
        ax.annotate(n, (x, max(errors)), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=8)
    ax.axvline(1.0, color="0.6", lw=0.8, ls="--")
    ax.text(1.0, ax.get_ylim()[1] * 0.6, " real time", color="0.4", va="top")
    ax.set_xscale("log")
    ax.set_xlabel("RotorGroundEffect-v0 flight seconds per wall second (random actions)")
    ax.set_ylabel("|error| against the solver defaults (%)")
    ax.set_title("fidelity presets: error against speed")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)
