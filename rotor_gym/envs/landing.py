"""RotorGroundEffect-v0: land a rotorcraft in ground effect by setting the collective.

The environment owns no aerodynamics: every step hands the collective and the vertical
speed to the free-wake solver (rotor_gym.solver), advances it one time step, and
integrates the vertical motion m h'' = T - m g with the thrust it returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _checks
from ..errors import SolverDivergenceError
from ..geometry.presets import get_rotor
from ..fidelity import ENV_FIDELITIES, FIDELITIES, TWIN, developed_revolutions, env_step_s
from ..solver.uvlm import Simulation
from ..theory.twin import TWIN_DPSI_DEG, BEMTTwin

G = 9.80665

@dataclass(frozen=True)
class LandingConfig:
    """Vehicle, task and reward parameters (all validated)."""

    rotor: str = "caradonna-tung"
    # collective at which the vehicle hovers at the top of the start band, the ground
    # present (hover_wake): sets the mass
    hover_collective_deg: float = 8.0
    collective_range_deg: tuple = (2.0, 14.0)  # action -1 .. +1
    collective_rate_deg_s: float = 60.0  # actuator rate limit
    touchdown_height_over_R: float = 0.6  # hub height when the gear touches the ground
    start_height_over_R: tuple = (1.8, 2.6)
    start_sink_rate_m_s: tuple = (0.0, 0.6)
    mass_variation: float = 0.03  # +- fraction, drawn at reset
    # optional vertical gust (0: none): a 1 - cos pulse of uniform vertical wind, amplitude
    # drawn in +-gust_max_m_s (positive up), onset in gust_onset_s, length in gust_length_s
    gust_max_m_s: float = 0.0
    gust_onset_s: tuple = (0.2, 2.0)
    gust_length_s: tuple = (0.2, 0.8)
    safe_touchdown_m_s: float = 0.5
    ceiling_over_R: float = 4.0
    max_climb_m_s: float = 4.0
    max_sink_m_s: float = 6.0
    sparse_reward: bool = False
    # 10 per R of descent: with 1, the shaping gained by a whole descent (1.2-2 R) was small
    # beside the smoothness cost of exploration noise, and 2 of 3 PPO seeds settled into
    # hovering until the time limit
    shaping_height: float = 10.0
    # 5 per v_safe of vertical speed, weighted from 0 at shaping_speed_height_over_R above
    # touchdown to 1 at touchdown: with a weight of 1 everywhere, a policy that reached the
    # ground fast got little for slowing down before the impact (whose penalty is capped)
    # and PPO kept crashing at 1-2 m/s; with 5 everywhere, speeding up to descend cost more
    # at once than the height term paid back within the discount horizon, and PPO hovered
    shaping_speed: float = 5.0
    shaping_speed_height_over_R: float = 1.0
    # effort_weight, smoothness_weight and step_cost are per 4 ms of flight (a step of the
    # default preset): the environment scales them by dt / 4 ms at another preset's step
    effort_weight: float = 0.002
    # per step of collective at the actuator's rate limit; exploration noise keeps the
    # actuator at its limit, so this acts as a cost per step while a policy explores:
    # at 0.05 it outweighed the softness of the landing and PPO learned to land fast
    smoothness_weight: float = 0.02
    step_cost: float = 0.002
    touchdown_bonus: float = 100.0
    # fraction of the bonus lost between a touchdown at rest and one at v_safe: at 0.5 a
    # touchdown just under v_safe kept half the bonus and PPO settled for 0.38 m/s
    touchdown_grading: float = 0.9
    crash_penalty: float = 100.0
    # potential-based shaping in the form of Ng, Harada & Russell (1999): gamma Phi(s') -
    # Phi(s) with Phi = 0 at terminal states, which leaves the optimal policy unchanged for
    # an agent that discounts by shaping_gamma per solver step; None keeps Phi(s') - Phi(s)
    # with Phi of the terminal state (not policy-invariant; what the shipped v0 agents had)
    shaping_gamma: float | None = None
    # the decision interval: each action is held for this many solver steps, whose rewards
    # are summed (discounted by shaping_gamma per step, so that an agent with gamma =
    # shaping_gamma ** control_interval_steps sees exactly shaped returns); observation and
    # info of the last step. 1: one solver step per env step.
    control_interval_steps: int = 1
    # flight time after which the episode is truncated (None: only the registered step limit)
    max_flight_time_s: float | None = None

    def __post_init__(self):
        get_rotor(self.rotor)
        for name in ("collective_range_deg", "start_height_over_R", "start_sink_rate_m_s", "gust_onset_s",
                     "gust_length_s"):
            _pair(name, getattr(self, name))
        if not isinstance(self.sparse_reward, bool):
            raise ValueError(f"sparse_reward must be True or False, got {self.sparse_reward!r}")
        _checks.in_range("hover_collective_deg", self.hover_collective_deg, 0.5, 20.0)
        lo, hi = self.collective_range_deg
        _checks.in_range("collective_range_deg[0]", lo, -30.0, 30.0)
        _checks.in_range("collective_range_deg[1]", hi, lo, 30.0, lo_open=True)
        if not lo < self.hover_collective_deg < hi:
            raise ValueError(f"hover_collective_deg={self.hover_collective_deg} must lie inside collective_range_deg={self.collective_range_deg}")
        _checks.positive("collective_rate_deg_s", self.collective_rate_deg_s)
        _checks.in_range("touchdown_height_over_R", self.touchdown_height_over_R, 0.1, 2.0)
        _checks.in_range("ceiling_over_R", self.ceiling_over_R, self.touchdown_height_over_R, 10.0, lo_open=True)
        a, b = self.start_height_over_R
        _checks.in_range("start_height_over_R[0]", a, self.touchdown_height_over_R, self.ceiling_over_R, lo_open=True)
        _checks.in_range("start_height_over_R[1]", b, a, self.ceiling_over_R)
        _checks.in_range("max_climb_m_s", self.max_climb_m_s, 0.0, 20.0, lo_open=True)
        _checks.in_range("max_sink_m_s", self.max_sink_m_s, 0.0, 20.0, lo_open=True)
        a, b = self.start_sink_rate_m_s
        _checks.in_range("start_sink_rate_m_s[0]", a, 0.0, self.max_sink_m_s)
        _checks.in_range("start_sink_rate_m_s[1]", b, a, self.max_sink_m_s)
        for name in ("shaping_height", "shaping_speed", "effort_weight", "smoothness_weight", "step_cost",
                     "touchdown_bonus", "crash_penalty"):
            _checks.in_range(name, getattr(self, name), 0.0, 1e6)
        if self.shaping_gamma is not None:
            _checks.in_range("shaping_gamma", self.shaping_gamma, 0.0, 1.0, lo_open=True)
        _checks.integer("control_interval_steps", self.control_interval_steps, 1, 1000)
        if self.max_flight_time_s is not None:
            _checks.in_range("max_flight_time_s", self.max_flight_time_s, 0.0, 3600.0, lo_open=True)
        _checks.in_range("mass_variation", self.mass_variation, 0.0, 0.5)
        _checks.positive("safe_touchdown_m_s", self.safe_touchdown_m_s)
        _checks.in_range("touchdown_grading", self.touchdown_grading, 0.0, 1.0)
        _checks.in_range("shaping_speed_height_over_R", self.shaping_speed_height_over_R, 0.0, 10.0, lo_open=True)
        _checks.in_range("gust_max_m_s", self.gust_max_m_s, 0.0, 5.0)
        for name in ("gust_onset_s", "gust_length_s"):
            a, b = getattr(self, name)
            _checks.in_range(f"{name}[0]", a, 0.0, 60.0, lo_open=name == "gust_length_s")
            _checks.in_range(f"{name}[1]", b, a, 60.0)


def _pair(name, value):
    """A (low, high) field: two finite numbers."""
    try:
        ok = len(value) == 2 and all(math.isfinite(float(v)) for v in value)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{name} must be two finite numbers (low, high), got {value!r}")


CONFIG_FIELDS = tuple(f.name for f in fields(LandingConfig))

_HOVER_CACHE: dict = {}


def hover_wake(fidelity: str, config: LandingConfig):
    """A developed hover wake at the top of the start band, computed once per process.

    Returns (snapshot, weight_n, hover_torque_nm, hover_power_w, reference_height_over_R).
    The run is the fidelity measurement's (rotor_gym.fidelity.developed_revolutions: 20
    revolutions for an 8-revolution wake, whose start-up transient takes about ten), and
    the weight is the mean thrust of its last ten revolutions, so that the vehicle hovers
    on average at `hover_collective_deg` at this height (2.6 R by default, with the ground
    present; the ground effect there is about 1 % at the solver's defaults).
    """
    key = (fidelity, config.rotor, config.hover_collective_deg, config.start_height_over_R[1])
    if key not in _HOVER_CACHE:
        rotor = get_rotor(config.rotor)
        h_ref = config.start_height_over_R[1]
        sim = _new_model(fidelity, rotor, config.hover_collective_deg, h_ref)
        # the twin's inflow lag settles within a revolution; 20 revolutions as for the wakes
        revolutions, average = (20.0, 10.0) if fidelity == TWIN else developed_revolutions(FIDELITIES[fidelity])
        thrust, torque, power = [], [], []

        def record(_sim, loads):
            thrust.append(loads.thrust_n)
            torque.append(loads.torque_nm)
            power.append(loads.power_w)

        sim.run(revolutions, callback=record)
        k = int(round(average)) * sim.steps_per_revolution
        _HOVER_CACHE[key] = (sim.snapshot(), float(np.mean(thrust[-k:])), float(np.mean(torque[-k:])),
                             float(np.mean(power[-k:])), h_ref)
    return _HOVER_CACHE[key]


def _new_model(fidelity: str, rotor, collective_deg: float, height_over_R: float):
    """The aerodynamic model of a fidelity: the free-wake solver at a preset, or the twin."""
    if fidelity == TWIN:
        return BEMTTwin(rotor, collective_deg, height_over_R=height_over_R)
    return Simulation(rotor, collective_deg, FIDELITIES[fidelity], height_over_R=height_over_R)


def step_s(fidelity: str, rotor: str = LandingConfig.rotor) -> float:
    """Flight seconds in one solver step at a fidelity (the twin takes the 30 deg step of the
    presets it stands in for)."""
    _checks.choice("fidelity", fidelity, ENV_FIDELITIES)
    if fidelity == TWIN:
        return math.radians(TWIN_DPSI_DEG) / get_rotor(rotor).omega_rad_s
    return env_step_s(FIDELITIES[fidelity], rotor)


# the registered episodes' flight time: 2000 steps of the default preset's 4 ms
FLIGHT_TIME_S = 8.0


def episode_steps(fidelity: str = "default", control_interval_steps: int = 1, rotor: str = LandingConfig.rotor,
                  flight_time_s: float = FLIGHT_TIME_S) -> int:
    """The time limit in actions (gym.make's `max_episode_steps`) that gives `flight_time_s`
    of flight at a fidelity's step and a decision interval. The registered limits count
    actions at the default preset's 4 ms, so another step needs its own:
    `gym.make("RotorGroundEffect-v0", fidelity="half-step", max_episode_steps=episode_steps("half-step"))`
    flies 8 s, where the registered 2000 steps would be 4 s."""
    _checks.integer("control_interval_steps", control_interval_steps, 1, 1000)
    _checks.in_range("flight_time_s", flight_time_s, 0.0, 3600.0, lo_open=True)
    action_s = step_s(fidelity, rotor) * control_interval_steps
    return max(1, round(flight_time_s / action_s))


class RotorGroundEffectEnv(gym.Env):
    """
    ## Description

    A rotorcraft with one rotor (the Caradonna-Tung rotor by default) descends vertically
    towards the ground and must touch down slowly and stay steady, using the collective
    alone. Every step advances a free-wake vortex-lattice solver with a vortex-particle
    wake and ground images by one time step (30 deg of rotor azimuth at the default
    fidelity), so the thrust carries the ground effect, the wake's lag and its unsteadiness.

    The vehicle's mass is set so that it hovers at `hover_collective_deg` (8 deg) at the
    top of the start band (2.6 R, the ground present: about 1 % of ground effect there);
    the rotor turns at constant speed (a governor), so the torque is what the engine supplies; the gear touches the ground when the hub is
    `touchdown_height_over_R` (0.6 R) above it.

    ## Action Space

    `Box(-1, 1, (1,), float32)`: the commanded collective, mapped linearly onto
    `collective_range_deg` (2 to 14 deg by default) and followed by an actuator limited to
    `collective_rate_deg_s` (60 deg/s). Out-of-range actions are clipped; an action that
    is not one finite number of shape (1,) (None, a wrong shape, NaN or infinity) raises
    ValueError.

    ## Observation Space

    `Box(low, high, (5,), float32)`:

    | index | observation | unit | low | high |
    |---|---|---|---|---|
    | 0 | hub height over rotor radius, h/R | - | 0 | 10 |
    | 1 | vertical speed (up positive) | m/s | -20 | 20 |
    | 2 | thrust over weight, T/W | - | -5 | 10 |
    | 3 | torque over hover torque, Q/Q_hover | - | -5 | 10 |
    | 4 | current collective, mapped to -1..1 | - | -1.5 | 1.5 |

    ## Rewards

    Per step: potential-based shaping Phi(s') - Phi(s), Phi = -(shaping_height (h - h_td)/R
    + shaping_speed w(h) |h'|/v_safe), where w falls linearly from 1 at touchdown to 0 at
    `shaping_speed_height_over_R` (1 R) above it, so that speed costs only near the ground;
    an effort term -effort_weight P/P_hover; a smoothness term
    -smoothness_weight (d collective / max step)^2; a cost -step_cost. These three are per
    4 ms of flight (a step of "default" and "fast"): at another preset's step they are
    scaled by dt / 4 ms (`env.unwrapped.cost_per_step`: 0.5 at "half-step"), so that a
    second of flight costs the same at every fidelity. On touchdown:
    a bonus when |h'| <= v_safe (0.5 m/s), graded so that softer is better,
    touchdown_bonus (1 - touchdown_grading |h'|/v_safe) (100 at rest, 10 at v_safe); else a penalty
    growing with the impact speed, -touchdown_bonus/2 (1 + (|h'| - v_safe)/v_safe) capped
    at -crash_penalty. Leaving the envelope or a solver failure: -crash_penalty.
    `sparse_reward=True` keeps only the terminal terms. Every term is in `info`. With
    `shaping_gamma` set, the shaping is gamma Phi(s') - Phi(s) with Phi = 0 at terminal
    states (Ng, Harada & Russell 1999): policy-invariant for an agent that discounts by
    shaping_gamma per solver step.

    ## Decision interval

    `control_interval_steps = k` holds each action for k solver steps: one env step is k
    solver steps (fewer if the episode ends inside), its reward the sum of theirs discounted
    by shaping_gamma per step (an agent's gamma is then shaping_gamma ** k), its observation
    and info those of the last step (the reward terms in info summed the same way). The
    default, 1, is one solver step per env step.

    ## Starting State

    A developed hover wake (computed once per process at the top of the start band) is
    placed at a height drawn from `start_height_over_R`, with a sink rate drawn from
    `start_sink_rate_m_s`, a mass within +-`mass_variation` of the hover mass and the
    collective at the hover value. With `gust_max_m_s > 0` a vertical gust is drawn too:
    a 1 - cos pulse of uniform vertical wind (amplitude within +-gust_max_m_s, onset in
    `gust_onset_s`, length in `gust_length_s`) that the blades and the wake both see.

    ## Episode End

    terminated: touchdown (h <= touchdown_height_over_R), leaving the envelope (h above
    `ceiling_over_R`, climbing faster than `max_climb_m_s`, sinking faster than
    `max_sink_m_s`) or a solver failure (`info["failure"]`). truncated: the time limit of
    the registered spec (2000 env steps: 8 s of flight at the 4 ms step of "default" and
    "fast", 4 s at "half-step"'s 2 ms, so give another preset its 8 s with
    `gym.make(..., max_episode_steps=episode_steps("half-step"))`) or, when set,
    `max_flight_time_s` of flight.
    `info["is_success"]` is True only on the step of a
    soft touchdown (it is in every step's info, False elsewhere, so that a truncated episode
    counts as a failure).

    ## Arguments

    `gym.make("RotorGroundEffect-v0", fidelity="default", render_mode=None, **LandingConfig fields)`;
    fidelity is a preset of rotor_gym.fidelity: "fast", "default", "resolved-tip" (default
    with its tip vortex resolved: within the accuracy targets at every height, at about 0.9
    of real time), "half-step" (default at a 15 deg step, 2 ms of flight: within the targets
    too, at 0.4 of real time), "fine", "short-wake" (a 2-revolution wake; `rotor-gym fidelity` compares
    them), or "bemt", the low-fidelity twin
    (blade elements, lagged momentum inflow, Cheeseman-Bennett ground effect:
    rotor_gym.theory.twin), with the same observations, actions, rewards and dynamics.

    ## Examples

    >>> import gymnasium as gym, rotor_gym
    >>> env = gym.make("RotorGroundEffect-v0", fidelity="fast")
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    """

    # one frame per control step: 250 Hz at the default fidelity's 4 ms step (each instance
    # sets its own fidelity's rate)
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 250}

    OBS_LOW = np.array([0.0, -20.0, -5.0, -5.0, -1.5], dtype=np.float32)
    OBS_HIGH = np.array([10.0, 20.0, 10.0, 10.0, 1.5], dtype=np.float32)

    def __init__(self, fidelity: str = "default", render_mode: str | None = None, **config):
        _checks.choice("fidelity", fidelity, ENV_FIDELITIES)
        if render_mode is not None:
            _checks.choice("render_mode", render_mode, self.metadata["render_modes"])
        unknown = sorted(set(config) - set(CONFIG_FIELDS))
        if unknown:
            raise ValueError(f"unknown argument(s) {unknown}; allowed: fidelity, render_mode and the LandingConfig "
                             f"fields {list(CONFIG_FIELDS)}")
        self.fidelity = fidelity
        self.render_mode = render_mode
        self.config = replace(LandingConfig(), **config)
        self.rotor = get_rotor(self.config.rotor)
        self.R = self.rotor.radius_m
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(self.OBS_LOW, self.OBS_HIGH, dtype=np.float32)
        self.sim: Simulation | None = None
        self.sim_dt = step_s(fidelity, self.config.rotor)
        # the per-step costs (effort, smoothness, step cost) are per default-preset step of
        # flight: at another preset's step they are scaled by its share of one, so that a
        # second of flight costs the same at every fidelity and returns compare across them
        self.cost_per_step = self.sim_dt / step_s("default", self.config.rotor)
        # one frame per step, in flight time (a recorded video plays in real time)
        self.metadata = {**type(self).metadata, "render_fps": round(1.0 / self.sim_dt)}
        self._fig = None
        self._trace = []

    # -------------------------------------------------------------- helpers
    def _collective_from_action(self, a: float) -> float:
        lo, hi = self.config.collective_range_deg
        return lo + 0.5 * (min(max(a, -1.0), 1.0) + 1.0) * (hi - lo)

    def _collective_to_unit(self, c: float) -> float:
        lo, hi = self.config.collective_range_deg
        return 2.0 * (c - lo) / (hi - lo) - 1.0

    def _potential(self, h_over_R: float, vz: float) -> float:
        c = self.config
        above = h_over_R - c.touchdown_height_over_R
        near = min(max(1.0 - above / c.shaping_speed_height_over_R, 0.0), 1.0)
        return -(c.shaping_height * above + c.shaping_speed * near * abs(vz) / c.safe_touchdown_m_s)

    def touchdown_reward(self, speed_m_s: float) -> float:
        """The terminal reward of a touchdown at this vertical speed (m/s, >= 0)."""
        c = self.config
        v, v_safe = abs(float(speed_m_s)), c.safe_touchdown_m_s
        if v <= v_safe:  # graded inside the safe band too, so that softer is always better
            return c.touchdown_bonus * (1.0 - c.touchdown_grading * v / v_safe)
        return -min(c.crash_penalty, 0.5 * c.touchdown_bonus * (1.0 + (v - v_safe) / v_safe))

    @staticmethod
    def _action_value(action) -> float:
        arr = None
        if action is not None:  # asarray(None, float) would be NaN
            try:
                arr = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError):
                pass
        if arr is None or arr.shape not in ((1,), ()):
            raise ValueError(f"action must be one number of shape (1,) (the action space), got {action!r}")
        a = float(arr.reshape(-1)[0])
        if not math.isfinite(a):
            raise ValueError(f"action must be finite, got {action!r}")
        return a

    def gust_velocity(self, t: float) -> float:
        """Vertical gust speed (m/s, up positive) at episode time t: a 1 - cos pulse."""
        amp, onset, length = self.gust
        if amp == 0.0 or not onset <= t <= onset + length:
            return 0.0
        return 0.5 * amp * (1.0 - math.cos(2.0 * math.pi * (t - onset) / length))

    def _raw_values(self) -> tuple:
        return (self.h_over_R, self.vz, self.thrust / self.weight, self.torque / self.hover_torque,
                self._collective_to_unit(self.collective))

    def raw_observation(self) -> np.ndarray:
        """The observation before the clip to the observation space (float64)."""
        return np.array(self._raw_values(), dtype=np.float64)

    _OBS_BOUNDS = tuple(zip(OBS_LOW.tolist(), OBS_HIGH.tolist()))

    def _observation(self) -> np.ndarray:
        """raw_observation with a non-finite value set to 0 and each clipped to the
        observation space, as float32 (element by element: five numbers cost less in Python
        than in numpy's calls)."""
        return np.array([min(max(x, lo), hi) if math.isfinite(x) else 0.0
                         for x, (lo, hi) in zip(self._raw_values(), self._OBS_BOUNDS)], dtype=np.float32)

    # -------------------------------------------------------------- API
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        c = self.config
        snap, weight, q_hover, p_hover, h_ref = hover_wake(self.fidelity, c)
        rng = self.np_random
        h0 = float(rng.uniform(*c.start_height_over_R))
        self.vz = -float(rng.uniform(*c.start_sink_rate_m_s))
        self.mass = weight / G * (1.0 + float(rng.uniform(-c.mass_variation, c.mass_variation)))
        self.weight = self.mass * G
        self.gust = (0.0, 0.0, 1.0)  # amplitude (m/s), onset (s), length (s)
        if c.gust_max_m_s > 0.0:
            self.gust = (float(rng.uniform(-c.gust_max_m_s, c.gust_max_m_s)), float(rng.uniform(*c.gust_onset_s)),
                         float(rng.uniform(*c.gust_length_s)))
        self.t = 0.0
        self.hover_torque = q_hover
        self.hover_power = p_hover
        if self.sim is None:
            self.sim = _new_model(self.fidelity, self.rotor, c.hover_collective_deg, h_ref)
        self.sim.restore(snap)
        # move the developed wake with the rotor to the drawn height
        self.sim.translate((h0 - h_ref) * self.R, with_wake=True)
        self.collective = c.hover_collective_deg
        self.h_over_R = h0
        self.thrust = weight
        self.torque = q_hover
        self.steps = 0
        self._trace = [(0.0, h0, 1.0)]
        obs = self._observation()
        return obs, {"h_over_R": h0, "mass_kg": self.mass, "n_particles": self.sim.n_particles}

    def step(self, action):
        c = self.config
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        a = self._action_value(action)
        obs, total, terminated, truncated, info = self._solver_step(a)
        # the further steps of a decision: rewards and reward terms summed, discounted by
        # shaping_gamma per step, observation and the rest of info those of the last step
        discount = 1.0 if c.shaping_gamma is None else c.shaping_gamma
        weight, sums = 1.0, None
        for _ in range(c.control_interval_steps - 1):
            if terminated or truncated:
                break
            if sums is None:
                sums = {k: v for k, v in info.items() if k.startswith("reward_")}
            weight *= discount
            obs, reward, terminated, truncated, info = self._solver_step(a)
            total += weight * reward
            for k in sums:
                sums[k] += weight * info[k]
        if sums is not None:
            info.update(sums)
        if self.render_mode == "human":
            self.render()
        return obs, float(total), terminated, truncated, info

    def _solver_step(self, a: float):
        """One solver step with the (validated) action a: the environment's step when
        control_interval_steps is 1."""
        c = self.config
        sim = self.sim
        dt = sim.dt
        command = self._collective_from_action(a)
        max_step = c.collective_rate_deg_s * dt
        new_collective = self.collective + min(max(command - self.collective, -max_step), max_step)
        d_coll = new_collective - self.collective
        self.collective = new_collective
        h_before, vz_before = self.h_over_R, self.vz

        failure = None
        try:
            w = self.gust_velocity(self.t)
            sim.set_controls(collective_deg=self.collective, climb_velocity_m_s=self.vz, freestream_m_s=(0.0, 0.0, w))
            loads = sim.step()
            thrust, torque, power = loads.thrust_n, loads.torque_nm, loads.power_w
            if not all(math.isfinite(v) for v in (thrust, torque, power)):
                raise SolverDivergenceError(sim.step_index, "loads are not finite")
        except SolverDivergenceError:
            failure = "solver_diverged"
            thrust, torque, power = self.thrust, self.torque, self.torque * sim.omega
        # semi-implicit Euler on m h'' = T - m g; the solver moved the hub with the old speed
        if failure is None:
            self.vz += (thrust / self.mass - G) * dt
            sim.translate((self.vz - vz_before) * dt, with_wake=False)  # the hub moves with the updated speed
            self.h_over_R = sim.hub_z / self.R
        self.thrust, self.torque = thrust, torque
        self.steps += 1
        self.t += dt

        touchdown = failure is None and self.h_over_R <= c.touchdown_height_over_R
        out = failure is None and not touchdown and (
            self.h_over_R > c.ceiling_over_R or self.vz > c.max_climb_m_s or self.vz < -c.max_sink_m_s)
        terminated = bool(failure is not None or touchdown or out)

        terms = {"shaping": 0.0, "effort": 0.0, "smoothness": 0.0, "step_cost": 0.0, "terminal": 0.0}
        if not c.sparse_reward:
            if c.shaping_gamma is None:
                terms["shaping"] = self._potential(self.h_over_R, self.vz) - self._potential(h_before, vz_before)
            else:
                phi_next = 0.0 if terminated else self._potential(self.h_over_R, self.vz)
                terms["shaping"] = c.shaping_gamma * phi_next - self._potential(h_before, vz_before)
            terms["effort"] = -c.effort_weight * self.cost_per_step * max(power, 0.0) / self.hover_power
            terms["smoothness"] = -c.smoothness_weight * self.cost_per_step * (d_coll / max_step) ** 2
            terms["step_cost"] = -c.step_cost * self.cost_per_step
        speed = abs(self.vz)
        success = bool(touchdown and speed <= c.safe_touchdown_m_s)
        if touchdown:
            terms["terminal"] = self.touchdown_reward(speed)
        elif out or failure is not None:
            terms["terminal"] = -c.crash_penalty
        reward = float(sum(terms.values()))
        if not math.isfinite(reward):
            reward, failure, terminated = -c.crash_penalty, failure or "non_finite_reward", True

        obs = self._observation()
        info = {f"reward_{k}": float(v) for k, v in terms.items()}
        info.update(h_over_R=float(self.h_over_R), vertical_speed_m_s=float(self.vz), thrust_n=float(thrust),
                    torque_nm=float(torque), collective_deg=float(self.collective), n_particles=int(sim.n_particles),
                    gust_m_s=float(sim.freestream[2]),
                    # on every step, so that an episode the time limit truncates counts as a
                    # failure in success rates (the TimeLimit wrapper adds no is_success)
                    is_success=success)
        if terminated:
            info["touchdown_speed_m_s"] = float(speed) if touchdown else float("nan")
            if failure is not None:
                info["failure"] = failure
            elif out:
                info["failure"] = "left_envelope"
        self._trace.append((self.t, float(self.h_over_R), float(thrust / self.weight)))
        truncated = bool(not terminated and c.max_flight_time_s is not None and self.t >= c.max_flight_time_s - 1e-9)
        if truncated:
            info["failure"] = "time_limit"
        return obs, reward, terminated, truncated, info

    def __getstate__(self):
        # the whole episode state pickles (solver arrays, generator); a figure does not
        d = self.__dict__.copy()
        d["_fig"] = None
        d.pop("_axes", None)
        return d

    # -------------------------------------------------------------- rendering
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._fig is None:
            if self.render_mode == "human":
                import matplotlib.pyplot as plt

                self._fig = plt.figure(figsize=(8, 4))
            else:
                # an off-screen figure of its own: the user's pyplot backend is left alone
                from matplotlib.backends.backend_agg import FigureCanvasAgg
                from matplotlib.figure import Figure

                self._fig = Figure(figsize=(8, 4))
                FigureCanvasAgg(self._fig)
            self._axes = self._fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
        ax, tr = self._axes
        ax.clear()
        tr.clear()
        R = self.R
        sim = self.sim
        if sim is not None:
            wake = sim.particles()
            p = wake["pos"] / R
            mag = np.linalg.norm(wake["alpha"], axis=0)
            ax.scatter(p[0], p[2], c=mag, s=2, cmap="viridis")
            h = sim.hub_z / R
            ax.plot([-1, 1], [h, h], "k-", lw=3)
        ax.axhspan(-0.3, 0.0, color="0.6")
        ax.set_xlim(-3, 3)
        ax.set_ylim(-0.3, self.config.ceiling_over_R)
        ax.set_xlabel("x/R")
        ax.set_ylabel("z/R")
        t = np.array([v[0] for v in self._trace])
        tr.plot(t, [v[1] for v in self._trace], label="h/R")
        tr.plot(t, [v[2] for v in self._trace], label="T/W")
        tr.set_xlabel("t (s)")
        tr.legend(loc="upper right")
        self._fig.tight_layout()
        if self.render_mode == "human":
            import matplotlib.pyplot as plt

            plt.pause(0.001)
            return None
        self._fig.canvas.draw()
        img = np.asarray(self._fig.canvas.buffer_rgba())[..., :3]
        return np.ascontiguousarray(img, dtype=np.uint8)

    def close(self):
        if self._fig is not None:
            if self.render_mode == "human":
                import matplotlib.pyplot as plt

                plt.close(self._fig)
            self._fig = None
