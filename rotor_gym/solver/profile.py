"""Where a solver step spends its time: wall time per phase, and the part of it spent
inside the compiled kernels on the calling thread or waiting for a worker thread's share
of one (the rest is Python and small numpy operations). The particle sum runs partly on a
worker while the step goes on (kernels/_jit.start_blocks): its phase holds the calling
thread's share and its wait, and the worker's time overlaps other phases.

Off by default, and then a few attribute look-ups a step; `rotor-gym bench` turns it on.
"""

from __future__ import annotations

import time

from ..kernels import _jit

PHASES = (
    "geometry and targets",
    "wake filaments on targets",
    "particles on targets (velocity, gradient)",
    "influence matrix and solve",
    "bound filaments on targets",
    "loads",
    "filaments in the stretching gradient",
    "convection, stretching, relaxation",
    "corrector (the flow at the predicted wake)",
    "shedding and conversion to particles",
    "pruning",
)


class PhaseClock:
    """Accumulates wall time per phase of Simulation.step while enabled."""

    def __init__(self):
        self.enabled = False
        self.reset()

    def reset(self):
        self.seconds = dict.fromkeys(PHASES, 0.0)
        self.steps = 0
        self._t = 0.0

    def start(self):
        if self.enabled:
            self._t = time.perf_counter()

    def mark(self, phase: str):
        if self.enabled:
            t = time.perf_counter()
            self.seconds[phase] += t - self._t
            self._t = t

    def enable(self):
        self.reset()
        self.enabled = True
        _jit.kernel_clock.reset()
        _jit.kernel_clock.enabled = True

    def disable(self):
        self.enabled = False
        _jit.kernel_clock.enabled = False

    def report(self) -> dict:
        """Per-phase share of the step time, mean ms per step, and the share inside kernels."""
        total = sum(self.seconds.values())
        steps = max(self.steps, 1)
        return {
            "steps": self.steps,
            "ms_per_step": 1e3 * total / steps,
            "share": {k: (v / total if total > 0 else 0.0) for k, v in self.seconds.items()},
            "share_in_compiled_kernels": (_jit.kernel_clock.seconds / total) if total > 0 else 0.0,
        }
