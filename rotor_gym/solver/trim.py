"""Trim to a thrust coefficient: adjust the collective during a run.

Every revolution the mean C_T of the last revolution is compared with the target and the collective is moved by a Newton step on the
hover blade-element/momentum slope (uniform inflow, lift slope 2 pi):

    dC_T/dtheta = (sigma a / 6) / (1 + sigma a / (16 lambda)),  lambda = sqrt(C_T / 2)

The step is under-relaxed and spread linearly over the next revolution, because a sudden
collective change sheds a strong vortex, and the first update waits one revolution after
the start-up ramp so that the young wake's thrust overshoot is not chased. The trim has
converged when the mean C_T over the run's averaging window (`window_steps`, the steps its
result is the mean of; one revolution unless the run asks for more) is within `tolerance`
(1 %) of the target. One revolution's mean scatters by up to 3 % about the converged value
in the free wake (revolutions 11-20 of benchmarks/results/hover20_8deg.json: -1.7 to +3.1 %
about their mean), so a window of one revolution judges the scatter as much as the trim.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _checks
from .settings import COLLECTIVE_LIMIT_DEG


def thrust_slope_per_deg(ct: float, solidity: float) -> float:
    sa = solidity * 2.0 * math.pi
    lam = math.sqrt(max(ct, 1e-6) / 2.0)
    return math.radians(1.0) * (sa / 6.0) / (1.0 + sa / (16.0 * lam))


class ThrustTrim:
    """Collective schedule that drives the mean C_T to a target."""

    def __init__(self, ct_target: float, solidity: float, blades: int, steps_per_rev: int, *,
                 tolerance: float = 0.01, relaxation: float = 0.5, period_revs: float = 1.0,
                 window_steps: int | None = None):
        self.ct_target = _checks.in_range("thrust_coefficient", ct_target, 0.0, 0.05, lo_open=True)
        self.solidity = solidity
        self.period = max(1, int(round(period_revs * steps_per_rev)))
        self.steps_per_rev = steps_per_rev
        self.window = steps_per_rev if window_steps is None else _checks.integer("window_steps", window_steps, 1,
                                                                                   10**9)
        self.tolerance = tolerance
        self.relaxation = relaxation
        self.slope = thrust_slope_per_deg(ct_target, solidity)
        self.saturated = False
        self._from = None
        self._to = None
        self._start = 0

    def collective(self, i: int, ct_history: list, current_deg: float) -> float:
        """Collective for step i (called after the start-up ramp)."""
        if self._to is None:
            self._from = self._to = current_deg
            self._start = i + self.period  # the first update waits an extra revolution
        if i - self._start >= self.period and len(ct_history) >= self.period:
            mean = float(np.mean(ct_history[-self.period:]))
            step = self.relaxation * (self.ct_target - mean) / self.slope
            step = max(-2.0, min(2.0, step))  # a few degrees at most per blade passage
            lim = COLLECTIVE_LIMIT_DEG
            target = min(lim, max(-lim, self._to + step))
            self.saturated = target in (lim, -lim) and abs(self.ct_target - mean) > self.tolerance * self.ct_target
            self._from, self._to, self._start = current_deg, target, i
        frac = min(1.0, max(0.0, (i - self._start + 1) / self.period))
        return self._from + frac * (self._to - self._from)

    def converged(self, ct_history: list) -> bool:
        """Whether the mean C_T over the last window_steps is within tolerance of the target
        (and the collective not held at its limit)."""
        if len(ct_history) < self.window or self.saturated:
            return False
        mean = float(np.mean(ct_history[-self.window:]))
        return abs(mean - self.ct_target) <= self.tolerance * self.ct_target
