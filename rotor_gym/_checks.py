"""Input validation shared by every public constructor.

Every check raises ``ValueError`` with the field name, the offending value and the
allowed range, so that bad input never travels further into the solver.
"""

from __future__ import annotations

import math
from numbers import Real


def _as_float(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


def finite(name: str, value) -> float:
    return _as_float(name, value)


def positive(name: str, value) -> float:
    value = _as_float(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r} (allowed range: (0, inf))")
    return value


def in_range(name: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    value = _as_float(name, value)
    lo_ok = value > lo if lo_open else value >= lo
    hi_ok = value < hi if hi_open else value <= hi
    if not (lo_ok and hi_ok):
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ValueError(
            f"{name} must be in {left}{lo}, {hi}{right}, got {value!r}"
        )
    return value


def integer(name: str, value, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int,)) and not (
        hasattr(value, "__index__")
    ):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if value < lo or (hi is not None and value > hi):
        upper = "inf" if hi is None else str(hi)
        raise ValueError(f"{name} must be an integer in [{lo}, {upper}], got {value!r}")
    return value


def choice(name: str, value, allowed) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {sorted(allowed)}, got {value!r}")
    return value
