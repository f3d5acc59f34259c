"""Rotor and fixed-wing geometry as frozen, validated dataclasses.

Coordinates: the shaft is +z (up), the rotor turns counter-clockwise seen from above
(Omega > 0 about +z). A blade at azimuth psi spans along e_r = (cos psi, sin psi, 0) and
moves towards e_psi = (-sin psi, cos psi, 0), so its leading edge faces +e_psi.
Collective is the pitch at r/R = 0.75; linear twist adds twist_deg * (r/R - 0.75).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence, Union

import numpy as np

from .. import _checks
from .airfoil import camber_line, parse_airfoil

ChordSpec = Union[float, Sequence[Sequence[float]], Callable[[float], float]]

SPACINGS = ("uniform", "cosine", "sine")


def span_fractions(n: int, spacing: str) -> np.ndarray:
    """n+1 node fractions in [0, 1] along the span, 1 being the tip.

    'cosine' clusters nodes at both ends (root and tip vortices), 'sine' only at the tip,
    'uniform' nowhere.
    """
    _checks.integer("n_spanwise", n, 1)
    _checks.choice("spanwise_spacing", spacing, SPACINGS)
    s = np.linspace(0.0, 1.0, n + 1)
    if spacing == "cosine":
        s = 0.5 * (1.0 - np.cos(np.pi * s))
    elif spacing == "sine":
        s = np.sin(0.5 * np.pi * s)
    s[0], s[-1] = 0.0, 1.0
    return s


def _normalise_chord(chord_m: ChordSpec):
    if callable(chord_m):
        return chord_m
    if isinstance(chord_m, (int, float)) and not isinstance(chord_m, bool):
        return float(chord_m)
    try:
        table = tuple((float(r), float(c)) for r, c in chord_m)
    except (TypeError, ValueError):
        raise ValueError(
            "chord_m must be a number (m), a table of (r_over_R, chord_m) pairs, or a "
            f"callable of r_over_R, got {chord_m!r}"
        ) from None
    if len(table) < 2:
        raise ValueError(f"chord_m table needs at least 2 (r_over_R, chord_m) pairs, got {table!r}")
    rs = [r for r, _ in table]
    if any(b <= a for a, b in zip(rs, rs[1:])):
        raise ValueError(f"chord_m table: r_over_R must increase strictly, got {rs!r}")
    return table


def _chord_value(spec, r_over_R: np.ndarray) -> np.ndarray:
    if isinstance(spec, float):
        return np.full_like(r_over_R, spec, dtype=float)
    if isinstance(spec, tuple):
        rs = np.array([r for r, _ in spec])
        cs = np.array([c for _, c in spec])
        return np.interp(r_over_R, rs, cs)
    return np.array([float(spec(float(r))) for r in np.atleast_1d(r_over_R)]).reshape(np.shape(r_over_R))


@dataclass(frozen=True)
class Rotor:
    """A rotor of identical, evenly spaced, rigid blades.

    Parameters
    ----------
    name : str
    radius_m : float
        Tip radius R.
    chord_m : float, table of (r_over_R, chord_m) pairs, or callable of r_over_R
    n_blades : int
    root_cutout_r_over_R : float
        Where the lifting surface starts, as a fraction of R, in [0, 0.9].
    twist_deg : float
        Linear twist per unit r/R (tip pitch minus root pitch for a blade from 0 to R).
    airfoil : str
        'flat' or NACA 4-digit; only its camber line matters to a lifting surface.
    precone_deg : float
    rpm : float
    air_density_kg_m3 : float
    description : str
    """

    name: str
    radius_m: float
    chord_m: ChordSpec
    n_blades: int
    root_cutout_r_over_R: float = 0.2
    twist_deg: float = 0.0
    airfoil: str = "flat"
    precone_deg: float = 0.0
    rpm: float = 1000.0
    air_density_kg_m3: float = 1.225
    description: str = ""
    _chord: object = field(init=False, repr=False, compare=False)
    _camber: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        _checks.positive("radius_m", self.radius_m)
        _checks.integer("n_blades", self.n_blades, 1, 32)
        _checks.in_range("root_cutout_r_over_R", self.root_cutout_r_over_R, 0.0, 0.9)
        _checks.in_range("twist_deg", self.twist_deg, -60.0, 60.0)
        _checks.in_range("precone_deg", self.precone_deg, -15.0, 15.0)
        _checks.positive("rpm", self.rpm)
        _checks.positive("air_density_kg_m3", self.air_density_kg_m3)
        chord = _normalise_chord(self.chord_m)
        object.__setattr__(self, "_chord", chord)
        object.__setattr__(self, "_camber", parse_airfoil(self.airfoil))
        samples = _chord_value(chord, np.linspace(self.root_cutout_r_over_R, 1.0, 33))
        if not np.all(np.isfinite(samples)) or np.any(samples <= 0.0):
            raise ValueError(
                f"chord_m must be finite and > 0 over r/R in [{self.root_cutout_r_over_R}, 1], "
                f"got values from {np.nanmin(samples)!r} to {np.nanmax(samples)!r}"
            )
        if np.max(samples) > self.radius_m:
            raise ValueError(
                f"chord_m must not exceed radius_m={self.radius_m}, got up to {np.max(samples)!r}"
            )

    # --- derived quantities -------------------------------------------------------
    @property
    def omega_rad_s(self) -> float:
        return self.rpm * 2.0 * math.pi / 60.0

    @property
    def tip_speed_m_s(self) -> float:
        return self.omega_rad_s * self.radius_m

    @property
    def disk_area_m2(self) -> float:
        return math.pi * self.radius_m**2

    @property
    def mean_chord_m(self) -> float:
        r = np.linspace(self.root_cutout_r_over_R, 1.0, 201)
        return float(np.mean(_chord_value(self._chord, r)))

    @property
    def solidity(self) -> float:
        return self.n_blades * self.mean_chord_m / (math.pi * self.radius_m)

    @property
    def reference_chord_m(self) -> float:
        return self.mean_chord_m

    @property
    def camber(self) -> tuple[float, float]:
        return self._camber

    # --- what the lattice needs ---------------------------------------------------
    def span_stations_m(self, n_spanwise: int, spacing: str = "cosine") -> np.ndarray:
        s = span_fractions(n_spanwise, spacing)
        r0 = self.root_cutout_r_over_R
        return self.radius_m * (r0 + (1.0 - r0) * s)

    def chord_at_m(self, r_m: np.ndarray) -> np.ndarray:
        return _chord_value(self._chord, np.asarray(r_m, dtype=float) / self.radius_m)

    def pitch_at_deg(self, r_m: np.ndarray, collective_deg: float) -> np.ndarray:
        r = np.asarray(r_m, dtype=float) / self.radius_m
        return collective_deg + self.twist_deg * (r - 0.75)

    def camber_z_over_c(self, xi: np.ndarray) -> np.ndarray:
        return camber_line(xi, *self._camber)

    def summary(self) -> dict:
        """Plain-type description (for `rotor-gym rotors` and JSON output)."""
        chord = self._chord if isinstance(self._chord, (float, tuple)) else "callable"
        return {
            "name": self.name,
            "radius_m": self.radius_m,
            "chord_m": chord,
            "n_blades": self.n_blades,
            "root_cutout_r_over_R": self.root_cutout_r_over_R,
            "twist_deg": self.twist_deg,
            "airfoil": self.airfoil,
            "precone_deg": self.precone_deg,
            "rpm": self.rpm,
            "air_density_kg_m3": self.air_density_kg_m3,
            "solidity": round(self.solidity, 6),
            "tip_speed_m_s": round(self.tip_speed_m_s, 4),
            "description": self.description,
        }


@dataclass(frozen=True)
class FixedWing:
    """A flat rectangular wing, for verifying the lattice against steady vortex-lattice theory.

    It is run by the same solver as a rotor with Omega = 0 and a free stream: the single
    'blade' spans y... along e_r from -span/2 to +span/2 with its leading edge facing +e_psi.
    """

    span_m: float
    chord_m: float
    airfoil: str = "flat"
    air_density_kg_m3: float = 1.225
    name: str = "fixed-wing"
    _camber: tuple = field(init=False, repr=False, compare=False)

    n_blades = 1
    precone_deg = 0.0
    omega_rad_s = 0.0

    def __post_init__(self):
        _checks.positive("span_m", self.span_m)
        _checks.positive("chord_m", self.chord_m)
        _checks.positive("air_density_kg_m3", self.air_density_kg_m3)
        object.__setattr__(self, "_camber", parse_airfoil(self.airfoil))

    @property
    def radius_m(self) -> float:  # reference length used for non-dimensional output
        return 0.5 * self.span_m

    @property
    def reference_chord_m(self) -> float:
        return self.chord_m

    @property
    def aspect_ratio(self) -> float:
        return self.span_m / self.chord_m

    @property
    def area_m2(self) -> float:
        return self.span_m * self.chord_m

    def span_stations_m(self, n_spanwise: int, spacing: str = "cosine") -> np.ndarray:
        return self.span_m * (span_fractions(n_spanwise, spacing) - 0.5)

    def chord_at_m(self, r_m):
        return np.full_like(np.asarray(r_m, dtype=float), self.chord_m)

    def pitch_at_deg(self, r_m, collective_deg):
        return np.full_like(np.asarray(r_m, dtype=float), collective_deg)

    def camber_z_over_c(self, xi):
        return camber_line(xi, *self._camber)
