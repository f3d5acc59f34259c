"""A heuristic baseline: PD control of the sink rate towards a height-scheduled target."""

from __future__ import annotations

import numpy as np


class SinkRatePD:
    """Collective from the sink-rate error (P), its integral (I, which takes up the thrust
    that ground effect adds as the rotor nears the ground) and the vertical acceleration,
    measured as thrust over weight minus one (D).

    The target sink rate falls linearly with height above touchdown, from `v_max_m_s`
    far up to `v_touch_m_s` at the gear: v_ref = -clip(k (h - h_td)/R, v_touch, v_max).
    Gains are in degrees of collective per m/s and per unit of T/W.
    """

    def __init__(self, env, kp_deg_per_m_s: float = 2.0, ki_deg_per_m: float = 3.0, kd_deg: float = 4.0,
                 slope_m_s: float = 1.0, v_touch_m_s: float = 0.25, v_max_m_s: float = 1.0):
        base = env.unwrapped
        self.config = base.config
        self.dt = base.sim_dt
        self.ki = ki_deg_per_m
        self.integral = 0.0
        self.kp = kp_deg_per_m_s
        self.kd = kd_deg
        self.slope = slope_m_s
        self.v_touch = v_touch_m_s
        self.v_max = v_max_m_s

    def target_sink_rate(self, h_over_R: float) -> float:
        c = self.config
        return -float(np.clip(self.slope * (h_over_R - c.touchdown_height_over_R), self.v_touch, self.v_max))

    def reset(self):
        self.integral = 0.0

    def __call__(self, obs) -> np.ndarray:
        c = self.config
        h, vz, t_over_w = float(obs[0]), float(obs[1]), float(obs[2])
        error = self.target_sink_rate(h) - vz
        self.integral = float(np.clip(self.integral + self.ki * error * self.dt, -4.0, 4.0))
        collective = c.hover_collective_deg + self.kp * error + self.integral - self.kd * (t_over_w - 1.0)
        lo, hi = c.collective_range_deg
        action = 2.0 * (collective - lo) / (hi - lo) - 1.0
        return np.array([np.clip(action, -1.0, 1.0)], dtype=np.float32)


class FixedCollective:
    """The simplest descent: hold one collective all the way down.

    Set a little below the out-of-ground-effect hover collective, the rotor sinks; ground
    effect then raises the thrust near the ground and slows the sink, which is what a
    pilot relies on in a run-on landing. `offset_deg` is added to the hover collective.
    """

    def __init__(self, env, offset_deg: float = -0.5):
        c = env.unwrapped.config
        lo, hi = c.collective_range_deg
        collective = c.hover_collective_deg + offset_deg
        if not lo <= collective <= hi:
            raise ValueError(f"offset_deg={offset_deg} puts the collective at {collective} deg, outside "
                             f"collective_range_deg={c.collective_range_deg}")
        self.offset_deg = offset_deg
        self.action = np.array([2.0 * (collective - lo) / (hi - lo) - 1.0], dtype=np.float32)

    def __call__(self, obs) -> np.ndarray:
        return self.action.copy()
