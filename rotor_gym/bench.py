"""What `rotor-gym bench` measures (see README, "Performance").

- kernel: vortex-particle velocity+gradient interactions per second of the production
  kernel beside the plain reference loops of benchmarks/reference_kernels.py (the same
  arithmetic with scalar accumulators, compiled with the production flags and with full
  fast-math), same inputs, same process, median of repeats;
- step_profile: share of a solver step in each phase (solver/profile.py) per preset and
  at the solver defaults, and the share inside compiled kernels;
- compile: JIT compile time of every kernel in a fresh process with an empty cache, and
  the first-call time here (cache load), both apart from the step timings;
- tree: the fast multipole method against the direct sum on vortex-ring clouds of 2000 to
  50 000 particles (time, speed-up, relative RMS error of velocity and gradient);
- hover: steps per second and wall time of the Caradonna-Tung hover at the defaults, and
  the same run with every particle sum direct;
- ground_effect_cost: one step with ground images over one without, same state;
- env: RotorGroundEffect-v0 steps/s per fidelity, reset time, 2 SubprocVecEnv workers;
- memory: peak resident set size of this process.
"""

from __future__ import annotations

import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np


def machine() -> dict:
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import numba

    return {"cpu": cpu, "cores": os.cpu_count(), "numba_threads": numba.get_num_threads(),
            "python": platform.python_version(), "numba": numba.__version__, "numpy": np.__version__}


def source_revision() -> dict:
    """The git commit of the source tree rotor_gym runs from, and whether its tracked files
    had changes (both None outside a checkout, or where git does not answer): recorded with
    every result."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    commit = dirty = None
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                                check=True, timeout=10).stdout.strip() or None
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                                    capture_output=True, text=True, check=True, timeout=10).stdout.strip())
    except (OSError, subprocess.SubprocessError):
        pass
    return {"git_commit": commit, "git_dirty": dirty}


def warm_up(ground: bool = True) -> float:
    """Compile (or load from cache) every kernel with a tiny run; returns seconds."""
    from .geometry.presets import get_rotor
    from .solver.settings import SolverSettings
    from .solver.uvlm import Simulation

    t0 = time.perf_counter()
    settings = SolverSettings(n_spanwise=3, n_chordwise=1, dpsi_deg=30.0, buffer_rows=1)
    for height in ((None, 2.0) if ground else (None,)):
        sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings, height_over_R=height)
        for _ in range(4):
            sim.step()
    return time.perf_counter() - t0


def _time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _reference_module():
    """benchmarks/reference_kernels.py of the source checkout, or None when rotor_gym is
    installed without it (imported by name, so that numba can cache its kernels)."""
    import importlib
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "benchmarks"
    if not (folder / "reference_kernels.py").is_file():
        return None
    sys.path.insert(0, str(folder))
    try:
        return importlib.import_module("reference_kernels")
    finally:
        sys.path.remove(str(folder))


def _interleaved(fns: dict, repeats: int) -> dict:
    """Wall time of each function, timed in turns (one call of each per round, the order
    rotating), so that all of them see the machine in the same state: {name: [seconds, ...]}."""
    names = list(fns)
    times = {k: [] for k in names}
    for r in range(repeats):
        for k in names[r % len(names):] + names[:r % len(names)]:
            t0 = time.perf_counter()
            fns[k]()
            times[k].append(time.perf_counter() - t0)
    return times


def kernel_throughput(n: int, repeats: int = 5) -> dict:
    """Velocity+gradient interactions/s of the production particle kernel and of the plain
    reference loops in benchmarks/reference_kernels.py, same inputs, same process, on all
    threads. The three are timed in turns (repeats rounds); rates are medians, and each ratio
    is the median of the rounds' ratios. Both references use numba's parallel prange."""
    from .kernels._jit import n_threads
    from .kernels.particles import particles_on_targets

    rng = np.random.default_rng(0)
    pos = np.ascontiguousarray(rng.normal(size=(3, n)))
    alpha = np.ascontiguousarray(rng.normal(size=(3, n)))
    s2 = rng.uniform(0.01, 0.1, n)
    u = np.zeros((3, n))
    g = np.zeros((9, n))

    def prod():
        particles_on_targets(pos, s2, pos, alpha, s2, n, 0, u, g)

    prod()
    out = {"n_particles": n, "threads": n_threads()}
    ref = _reference_module()
    if ref is None:
        out["production_interactions_per_s"] = n * n / _time(prod, repeats)
        out["reference"] = "skipped: benchmarks/reference_kernels.py not found (run from a source checkout)"
        return out
    comp = [np.ascontiguousarray(c) for c in (*pos, *alpha)]
    ur = np.zeros((3, n))
    gr = np.zeros((9, n))
    fns = {"production": prod}
    for name in ("reference_fastmath", "reference_same_flags"):
        fns[name] = (lambda fn: lambda: fn(*comp[:3], s2, *comp, s2, ur, gr))(getattr(ref, name))
        fns[name]()
    times = _interleaved(fns, repeats)
    for name, t in times.items():
        out[f"{name}_interactions_per_s"] = n * n / statistics.median(t)
    for name in ("reference_fastmath", "reference_same_flags"):
        out[f"production_over_{name}"] = statistics.median(
            [tr / tp for tr, tp in zip(times[name], times["production"])])
    fns["reference_fastmath"]()  # the reference the difference is reported against (it overwrites its outputs)
    u[:] = 0.0  # the production kernel adds to its output; the timed calls summed repeats
    g[:] = 0.0
    prod()
    out["max_relative_difference_vs_reference"] = float(max(np.max(np.abs(u - ur)) / np.max(np.abs(ur)),
                                                            np.max(np.abs(g - gr)) / np.max(np.abs(gr))))
    return out


def step_profile(fidelity: str | None, steps: int = 60) -> dict:
    """Share of a solver step spent in each phase (solver/profile.py), at a preset's
    settings in its developed hover wake (None: the solver defaults after 4 revolutions,
    out of ground effect), and the share inside the compiled kernels."""
    from .geometry.presets import get_rotor
    from .solver.settings import SolverSettings
    from .solver.uvlm import Simulation

    if fidelity is None:
        sim = Simulation(get_rotor("caradonna-tung"), 8.0, SolverSettings())
        sim.run(4.0)
    else:
        from .envs.landing import LandingConfig, hover_wake
        from .fidelity import preset

        config = LandingConfig()
        snap = hover_wake(fidelity, config)[0]
        sim = Simulation(get_rotor(config.rotor), config.hover_collective_deg, preset(fidelity),
                         height_over_R=config.start_height_over_R[1])
        sim.restore(snap)
    sim.clock.enable()
    for _ in range(steps):
        sim.step()
    sim.clock.disable()
    report = sim.clock.report()
    report["n_particles"] = sim.n_particles
    return report


def compile_time_fresh() -> float:
    """Seconds to JIT-compile every kernel in a new process with an empty numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        code = "import rotor_gym.bench as b; print(b.warm_up())"
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        return float(out.stdout.strip().splitlines()[-1])


def hover_timing(revolutions: float, quick: bool) -> dict:
    """The Caradonna-Tung hover at the defaults (the particle sums by the tree above its
    crossover), and the same run with every sum direct, side by side."""
    from .geometry.presets import get_rotor
    from .solver.settings import SolverSettings
    from .solver.uvlm import Simulation

    base = SolverSettings(n_spanwise=6, dpsi_deg=30.0) if quick else SolverSettings()
    out = {"case": "caradonna-tung, 8 deg, defaults" if not quick else "caradonna-tung, 8 deg, quick settings",
           "revolutions": revolutions}
    for summation in ("auto", "direct"):
        sim = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(particle_summation=summation))
        result = sim.run(revolutions)
        steps = len(result.CT_history)
        key = "" if summation == "auto" else "direct_"
        out.update({key + "wall_time_s": result.wall_time_s, key + "steps_per_s": steps / result.wall_time_s,
                    key + "CT": result.CT})
        out.setdefault("steps", steps)
        out.setdefault("final_particles", result.n_particles)
    out["speedup_over_direct"] = out["direct_wall_time_s"] / out["wall_time_s"]
    out["CT_change_vs_direct"] = out["CT"] / out["direct_CT"] - 1.0
    return out


def ring_cloud(n_particles: int, per_ring: int = 40, seed: int = 0):
    """Vortex rings of random centre (in the cube [-1, 1]^3), radius (0.1-0.3), axis and
    circulation (0.5-1.5), per_ring particles each with cores 1.5 spacings of a 0.2 ring:
    closed loops, whose total strength vanishes, as in a wake. Returns pos, alpha, sigma^2."""
    rng = np.random.default_rng(seed)
    pos, alpha = [], []
    for _ in range(max(1, n_particles // per_ring)):
        c = rng.uniform(-1, 1, 3)
        radius = rng.uniform(0.1, 0.3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        e1 = np.cross(axis, [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)
        th = np.linspace(0.0, 2 * np.pi, per_ring, endpoint=False)
        pos.append(c[:, None] + radius * (np.cos(th) * e1[:, None] + np.sin(th) * e2[:, None]))
        gamma = rng.uniform(0.5, 1.5)
        alpha.append(gamma * radius * 2 * np.pi / per_ring * (-np.sin(th) * e1[:, None] + np.cos(th) * e2[:, None]))
    pos = np.ascontiguousarray(np.concatenate(pos, axis=1))
    alpha = np.ascontiguousarray(np.concatenate(alpha, axis=1))
    h = 0.2 * 2 * np.pi / per_ring
    return pos, alpha, np.full(pos.shape[1], (1.5 * h) ** 2)


def tree_timing(sizes=(2000, 5000, 10000, 20000, 50000), repeats: int = 3) -> dict:
    """The fast multipole method against the direct sum on the same vortex-ring clouds
    (velocity and gradient at every particle, mixed cores, all threads): medians of
    interleaved repeats, the tree's time including its build, and its relative RMS errors."""
    from .kernels.particles import particles_on_targets
    from .kernels.tree import DEFAULT_LEAF_SIZE, DEFAULT_ORDER, DEFAULT_THETA, tree_on_targets

    rows = []
    for n in sizes:
        pos, alpha, sig2 = ring_cloud(n)
        m = pos.shape[1]
        u, g = np.zeros((3, m)), np.zeros((9, m))
        ut, gt = np.zeros_like(u), np.zeros_like(g)

        def direct():
            u[:] = 0.0
            g[:] = 0.0
            particles_on_targets(pos, sig2, pos, alpha, sig2, m, 0, u, g)

        def tree():
            ut[:] = 0.0
            gt[:] = 0.0
            tree_on_targets(pos, sig2, pos, alpha, sig2, 0, ut, gt)

        direct()
        tree()  # compiled, and the fields for the errors
        # interleaved, so that a slow spell of a shared machine hits both alike; the speed-up is
        # the median of the pairs' ratios
        pairs = [(_time(direct, 1), _time(tree, 1)) for _ in range(repeats)]
        rows.append({"n_particles": m, "direct_s": statistics.median(p[0] for p in pairs),
                     "tree_s": statistics.median(p[1] for p in pairs),
                     "speedup": statistics.median(p[0] / p[1] for p in pairs),
                     "velocity_rms_error": float(np.sqrt(np.sum((ut - u) ** 2) / np.sum(u**2))),
                     "gradient_rms_error": float(np.sqrt(np.sum((gt - g) ** 2) / np.sum(g**2)))})
    return {"order": DEFAULT_ORDER, "theta": DEFAULT_THETA, "leaf_size": DEFAULT_LEAF_SIZE, "rows": rows}


def ground_cost_ratio(quick: bool) -> dict:
    """Cost of one step with ground images over one without, at the same particle count:
    the same state is stepped with and without the image system (median of repeats)."""
    from .geometry.presets import get_rotor
    from .solver.settings import SolverSettings
    from .solver.uvlm import Simulation

    settings = SolverSettings(n_spanwise=6, dpsi_deg=30.0) if quick else SolverSettings()
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings, height_over_R=3.0)
    sim.run(1.0 if quick else 3.0)
    state = sim.snapshot()
    times = {}
    for ground in (True, False):
        def one_step():
            sim.restore(state)
            sim.ground = ground
            sim.step()

        one_step()
        times[ground] = _time(one_step, 3 if quick else 7)
    sim.ground = True
    return {"n_particles": state.n_particles, "step_s_with_ground": times[True],
            "step_s_without_ground": times[False], "ratio_with_over_without": times[True] / times[False]}


def env_step_rate(env, steps: int, next_action, reset_seed: int = 0) -> float:
    """Steps/s of an environment after reset(): 10 steps of warm-up, then the median of five
    blocks of steps // 5 (the machine is shared and noisy); an episode that ends inside a
    block is reset with seed reset_seed + block. The actions are drawn before the clock
    starts: a policy's cost (gymnasium's Box.sample takes about 40 us on the 2-core EPYC,
    longer than a step of the bemt twin) is not the environment's."""
    for _ in range(10):
        env.step(next_action())
    rates = []
    for block in range(5):
        actions = [next_action() for _ in range(steps // 5)]
        t0 = time.perf_counter()
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset(seed=reset_seed + block)
        rates.append((steps // 5) / (time.perf_counter() - t0))
    return statistics.median(rates)


def env_timing(quick: bool) -> dict:
    """RotorGroundEffect-v0: steps/s per fidelity after the JIT warm-up (compile time is in
    "compile"), reset time after the first reset, and steps/s with 2 SubprocVecEnv workers
    (one numba thread each)."""
    from .envs.landing import _HOVER_CACHE, RotorGroundEffectEnv, hover_wake
    from .fidelity import ENV_FIDELITIES, TWIN

    n = 50 if quick else 400
    out = {}
    for fidelity in (("fast", TWIN) if quick else ENV_FIDELITIES):
        env = RotorGroundEffectEnv(fidelity=fidelity)
        _HOVER_CACHE.clear()  # the first reset computes the developed hover wake
        t0 = time.perf_counter()
        env.reset(seed=0)
        first_reset = time.perf_counter() - t0
        action = np.zeros(1, dtype=np.float32)
        rate = env_step_rate(env, 100 * n if fidelity == TWIN else n, lambda: action, reset_seed=0)
        resets = [_time(lambda: env.reset(seed=1), 1) for _ in range(5)]
        out[fidelity] = {"steps_per_s": rate, "first_reset_s": first_reset, "reset_s": statistics.median(resets),
                         "particles": int(env.sim.n_particles),
                         # the developed hover wake's thrust at the hover collective sets the weight
                         "hover_thrust_n": float(hover_wake(fidelity, env.config)[1])}
    if "fine" in out:
        for fidelity in out:
            out[fidelity]["hover_thrust_vs_fine"] = out[fidelity]["hover_thrust_n"] / out["fine"]["hover_thrust_n"] - 1.0
    if not quick:
        out["subproc_2_workers_default"] = _subproc_rate(n)
    return out


def _subproc_rate(n: int) -> dict:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from .parallel import worker_environment

    with worker_environment(1):  # read by the forkserver workers at import
        venv = make_vec_env("rotor_gym:RotorGroundEffect-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv,
                            vec_env_kwargs={"start_method": "forkserver"})
    try:
        venv.reset()
        actions = np.zeros((2, 1), dtype=np.float32)
        for _ in range(10):
            venv.step(actions)
        t0 = time.perf_counter()
        for _ in range(n):
            venv.step(actions)
        wall = time.perf_counter() - t0
    finally:
        venv.close()
    return {"env_steps_per_s_total": 2 * n / wall, "numba_threads_per_worker": 1}


def run_benchmarks(quick: bool = False, revolutions: float = 10.0) -> dict:
    report = {"machine": machine(), **source_revision()}
    t_first = warm_up()
    report["compile"] = {"first_call_this_process_s": t_first,
                         "fresh_compile_s": compile_time_fresh() if not quick else None}
    report["kernel"] = kernel_throughput(1000 if quick else 8000, repeats=3 if quick else 7)
    report["tree"] = tree_timing((1000, 4000) if quick else (2000, 5000, 10000, 20000, 50000),
                                 repeats=1 if quick else 5)
    report["hover"] = hover_timing(1.0 if quick else revolutions, quick)
    report["step_profile"] = {name: step_profile(name, steps=20 if quick else 60)
                              for name in (("fast",) if quick else ("fast", "default", "resolved-tip", "half-step", "fine"))}
    if not quick:
        report["step_profile"]["solver defaults"] = step_profile(None)
    report["ground_effect_cost"] = ground_cost_ratio(quick)
    report["env"] = env_timing(quick)
    report["memory"] = {"peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
    return report
