"""Catalogue of rotor presets.

Every value is documented with its source. Presets whose geometry is not fully known from
a primary source say so in their description.
"""

from __future__ import annotations

from .rotor import Rotor

# Caradonna & Tung (1981), NASA TM-81232: two rectangular, untwisted NACA 0012 blades,
# R = 1.143 m (45 in), c = 0.1905 m (7.5 in), precone 0.5 deg, tested at 1250 rpm.
# Root cutout: not stated in the report; public models use r/R = 0.09-0.2. We take 0.2:
# under uniform inflow the inner 20 % of the disk carries 0.2^3 = 0.8 % of the thrust, so
# the choice moves C_T by well under 1 % (see README, "Root cutout"), and the inboard panels
# then stay clear of the hub region where the experiment had a blade grip, not an airfoil.
CARADONNA_TUNG = Rotor(
    name="caradonna-tung",
    radius_m=1.143,
    chord_m=0.1905,
    n_blades=2,
    root_cutout_r_over_R=0.2,
    twist_deg=0.0,
    airfoil="NACA0012",
    precone_deg=0.5,
    rpm=1250.0,
    air_density_kg_m3=1.225,
    description=(
        "Caradonna & Tung (1981) NASA TM-81232 hover rotor; measured C_T = 0.00459 at 8 deg "
        "collective, 1250 rpm. Root cutout 0.2 R is our choice (not in the report)."
    ),
)

# A four-bladed, untwisted NACA 0012 tail rotor of Westland Lynx scale, for the thesis's
# ground-effect case (Light 1993). The measured rotor's geometry is not in our references,
# so this is NOT that rotor:
# - radius 1.105 m: the Lynx tail-rotor diameter of 2.21 m (published aircraft data);
# - 4 blades, untwisted NACA 0012: validation.md;
# - chord 0.18 m: assumed, solidity 0.207, inside the 0.15-0.25 typical of tail rotors;
# - 1900 rpm: assumed, tip speed 220 m/s, typical of tail rotors (200-230 m/s);
# - root cutout 0.2 R and no precone: assumed, as for the Caradonna-Tung preset.
GENERIC_TAIL_ROTOR = Rotor(
    name="generic-tail-rotor-4b",
    radius_m=1.105,
    chord_m=0.18,
    n_blades=4,
    root_cutout_r_over_R=0.2,
    twist_deg=0.0,
    airfoil="NACA0012",
    precone_deg=0.0,
    rpm=1900.0,
    air_density_kg_m3=1.225,
    description=(
        "Generic 4-blade untwisted NACA 0012 tail rotor at Lynx scale (R = 1.105 m); chord, rpm "
        "and root cutout are assumptions, not the geometry of any measured rotor."
    ),
)

PRESETS: dict[str, Rotor] = {r.name: r for r in (CARADONNA_TUNG, GENERIC_TAIL_ROTOR)}


def get_rotor(name: str) -> Rotor:
    """Return the preset called `name`."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"rotor must be one of {sorted(PRESETS)}, got {name!r}") from None
