"""Body segment parameters of de Leva (1996): mass fractions, centres of mass and radii of gyration.

Reference: P. de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
Journal of Biomechanics 29(9):1223-1230, 1996, Table 4 (the trunk split into upper, middle and lower
parts from the same table). Fractions of body mass, and positions and radii of gyration as fractions
of the segment length, measured from the proximal end point named in ``proximal``.

The radii of gyration are about the segment's three principal axes: ``sagittal`` about the
antero-posterior (forward) axis, ``transverse`` about the medio-lateral axis and ``longitudinal`` about
the segment's own axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.errors import ParameterError

#: Body mass used when none is given [kg].
DEFAULT_BODY_MASS = 70.0
#: Standard gravity, MuJoCo's default [m/s^2]; body weight is body mass times this.
GRAVITY = 9.81
#: Mean density of the human body, used to size geoms of a given mass [kg/m^3].
BODY_DENSITY = 1000.0


@dataclass(frozen=True)
class SegmentParameters:
    """One row of de Leva's Table 4.

    Attributes:
        name: Segment name ("thigh", "upper_trunk", ...).
        proximal: End point the centre of mass is measured from (de Leva's landmark).
        distal: The other end point.
        mass_fraction: Segment mass as a fraction of body mass.
        com_fraction: Centre of mass, distance from ``proximal`` as a fraction of the segment length.
        gyration_fractions: Radii of gyration (sagittal, transverse, longitudinal) as fractions of the
            segment length.
    """

    name: str
    proximal: str
    distal: str
    mass_fraction: float
    com_fraction: float
    gyration_fractions: tuple[float, float, float]


def _row(
    name, proximal, distal, mass_pct, com_pct, sag_pct, trans_pct, long_pct
) -> SegmentParameters:
    return SegmentParameters(
        name,
        proximal,
        distal,
        mass_pct / 100,
        com_pct / 100,
        (sag_pct / 100, trans_pct / 100, long_pct / 100),
    )


#: de Leva (1996) Table 4 by sex. Head = vertex to mid-gonion (head with neck), trunk parts: upper =
#: suprasternale to xiphoid, middle = xiphoid to omphalion, lower = omphalion to mid-hip joint centre.
DE_LEVA_1996 = {
    "male": (
        _row("head", "vertex", "mid-gonion", 6.94, 59.76, 36.2, 37.6, 31.2),
        _row("upper_trunk", "suprasternale", "xiphoid", 15.96, 29.99, 71.6, 45.4, 65.9),
        _row("middle_trunk", "xiphoid", "omphalion", 16.33, 45.02, 48.2, 38.3, 46.8),
        _row("lower_trunk", "omphalion", "mid-hip", 11.17, 61.15, 61.5, 55.1, 58.7),
        _row("upper_arm", "shoulder", "elbow", 2.71, 57.72, 28.5, 26.9, 15.8),
        _row("forearm", "elbow", "wrist", 1.62, 45.74, 27.6, 26.5, 12.1),
        _row("hand", "wrist", "3rd metacarpale", 0.61, 79.00, 62.8, 51.3, 40.1),
        _row("thigh", "hip", "knee", 14.16, 40.95, 32.9, 32.9, 14.9),
        _row("shank", "knee", "lateral malleolus", 4.33, 44.59, 25.5, 24.9, 10.3),
        _row("foot", "heel", "toe tip", 1.37, 44.15, 25.7, 24.5, 12.4),
    ),
    "female": (
        _row("head", "vertex", "mid-gonion", 6.68, 58.94, 33.0, 35.9, 31.8),
        _row("upper_trunk", "suprasternale", "xiphoid", 15.45, 20.77, 74.6, 50.2, 71.8),
        _row("middle_trunk", "xiphoid", "omphalion", 14.65, 45.12, 43.3, 35.4, 41.5),
        _row("lower_trunk", "omphalion", "mid-hip", 12.47, 49.20, 43.3, 40.2, 44.4),
        _row("upper_arm", "shoulder", "elbow", 2.55, 57.54, 27.8, 26.0, 14.8),
        _row("forearm", "elbow", "wrist", 1.38, 45.59, 26.1, 25.7, 9.4),
        _row("hand", "wrist", "3rd metacarpale", 0.56, 74.74, 53.1, 45.4, 33.5),
        _row("thigh", "hip", "knee", 14.78, 36.12, 36.9, 36.4, 16.2),
        _row("shank", "knee", "lateral malleolus", 4.81, 44.16, 27.1, 26.7, 9.3),
        _row("foot", "heel", "toe tip", 1.29, 40.14, 29.9, 27.9, 13.9),
    ),
}
#: Segments that come in pairs (left and right); the table's mass fractions are per side.
PAIRED_SEGMENTS = frozenset({"upper_arm", "forearm", "hand", "thigh", "shank", "foot"})
#: Distal over proximal radius of the long limb bones, from adult limb circumferences (about: thigh
#: 59 cm at the top, 38 cm above the knee; calf 37 cm, ankle 23 cm; upper arm 32 cm, elbow 26 cm;
#: forearm 28 cm, wrist 17 cm; ANSUR II means). The geoms narrow accordingly; masses are unaffected.
LIMB_TAPER = {"thigh": 0.65, "shank": 0.6, "upper_arm": 0.8, "forearm": 0.6}
#: Trunk parts from bottom to top with their share of the trunk's length (de Leva's mean male
#: lengths: lower 145.7 mm, middle 215.5 mm, upper 170.7 mm).
TRUNK_PARTS = (("lower_trunk", 145.7), ("middle_trunk", 215.5), ("upper_trunk", 170.7))


def segment_table(sex: str = "male") -> dict[str, SegmentParameters]:
    """de Leva's rows for ``sex`` ("male" or "female"), keyed by segment name."""
    if sex not in DE_LEVA_1996:
        raise ParameterError(f"sex must be one of {', '.join(DE_LEVA_1996)}, got {sex!r}")
    return {row.name: row for row in DE_LEVA_1996[sex]}


def segment_masses(body_mass: float = DEFAULT_BODY_MASS, sex: str = "male") -> dict[str, float]:
    """Mass of one segment of each kind in [kg] (one side for paired segments), summing to ``body_mass``.

    The table's fractions add up to 100 % within rounding (99.99 % for women); they are rescaled so
    the whole body weighs exactly ``body_mass``.
    """
    if not np.isfinite(body_mass) or body_mass <= 0:
        raise ParameterError(f"body_mass must be a positive number of kg, got {body_mass}")
    table = segment_table(sex)
    total = sum(
        row.mass_fraction * (2 if name in PAIRED_SEGMENTS else 1) for name, row in table.items()
    )
    return {name: body_mass * row.mass_fraction / total for name, row in table.items()}


def inertia_about_com(
    mass: float, length: float, gyration_fractions: tuple[float, float, float]
) -> np.ndarray:
    """Principal moments of inertia (sagittal, transverse, longitudinal) in [kg m^2], shape (3,).

    I_k = mass * (r_k * length)^2 for each radius-of-gyration fraction r_k.
    """
    return mass * (np.asarray(gyration_fractions) * length) ** 2


def capsule_radius(mass: float, length: float, density: float = BODY_DENSITY) -> float:
    """Radius in [m] of a capsule spanning ``length`` [m] end to end that holds ``mass`` [kg].

    The capsule's volume is pi r^2 (L - 2 r) + 4/3 pi r^3 = pi r^2 L - 2/3 pi r^3. When even a sphere
    of diameter L is too small for the mass, the radius of the sphere of that volume is returned (it
    then reaches beyond the end points).
    """
    volume = mass / density
    if length <= 0 or volume >= np.pi * length**3 / 6:
        return float((3 * volume / (4 * np.pi)) ** (1 / 3))
    # pi r^2 L - 2/3 pi r^3 grows monotonically on [0, L/2]: bisection is exact enough and never fails.
    low, high = 0.0, length / 2
    for _ in range(60):
        mid = (low + high) / 2
        if np.pi * mid**2 * length - 2 / 3 * np.pi * mid**3 < volume:
            low = mid
        else:
            high = mid
    return float((low + high) / 2)
