"""Body segment masses, centres of mass and radii of gyration.

Mass fractions, COM positions and radii of gyration are Zatsiorsky-Seluyanov
as adjusted by de Leva (1996), male and female tables (``shared/hanim.md``
section 2.3, from BMClab/BMC ``BSPmale_ZdeLeva.txt``/``BSPfemale_ZdeLeva.txt``).

de Leva's trunk is split into upper (suprasternale-xiphion), middle
(xiphion-navel) and lower (navel-mid-hip) parts; those are spread over the
H-Anim spine segments that lie in each part. Where H-Anim is finer than the
table (spine, neck, clavicles, fingers, toes) the split within a de Leva
segment is ours, and says so in :data:`_SPLITS`. Segments missing at a lower
level of articulation hand their mass to their nearest kept ancestor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .skeleton import Skeleton, default_skeleton

Sex = Literal["male", "female"]


@dataclass(frozen=True)
class LimbInertia:
    """de Leva COM and radii of gyration of a long segment, as fractions of its length.

    Attributes:
        com: COM distance from the proximal joint / segment length.
        rg_sagittal: radius of gyration about the flexion axis (H-Anim X) / length.
        rg_transverse: about the ab/adduction axis (H-Anim Z) / length.
        rg_longitudinal: about the long axis / length.
    """

    com: float
    rg_sagittal: float
    rg_transverse: float
    rg_longitudinal: float


# de Leva whole-segment mass fractions of body mass.
_DE_LEVA_MASS: dict[Sex, dict[str, float]] = {
    "male": {"head": 0.0694, "upper_trunk": 0.1596, "middle_trunk": 0.1633,
             "lower_trunk": 0.1117, "upperarm": 0.0271, "forearm": 0.0162, "hand": 0.0061,
             "thigh": 0.1416, "shank": 0.0433, "foot": 0.0137},
    "female": {"head": 0.0668, "upper_trunk": 0.1545, "middle_trunk": 0.1465,
               "lower_trunk": 0.1247, "upperarm": 0.0255, "forearm": 0.0138, "hand": 0.0056,
               "thigh": 0.1478, "shank": 0.0481, "foot": 0.0129},
}

#: de Leva COM / radii of gyration for the long segments (hand: wrist to 3rd fingertip).
LIMB_INERTIA: dict[Sex, dict[str, LimbInertia]] = {
    "male": {"upperarm": LimbInertia(0.5772, 0.285, 0.269, 0.158),
             "forearm": LimbInertia(0.4574, 0.276, 0.265, 0.121),
             "hand": LimbInertia(0.3624, 0.288, 0.235, 0.184),
             "thigh": LimbInertia(0.4095, 0.329, 0.329, 0.149),
             "shank": LimbInertia(0.4395, 0.251, 0.246, 0.102)},
    "female": {"upperarm": LimbInertia(0.5754, 0.278, 0.260, 0.148),
               "forearm": LimbInertia(0.4559, 0.261, 0.257, 0.094),
               "hand": LimbInertia(0.3427, 0.244, 0.208, 0.154),
               "thigh": LimbInertia(0.3612, 0.369, 0.364, 0.162),
               "shank": LimbInertia(0.4352, 0.267, 0.263, 0.092)},
}

# How each de Leva segment is split over H-Anim LOA-2 segments (our split, by
# volume share; each row sums to 1). "{s}" is the side, l or r.
_SPLITS: dict[str, dict[str, float]] = {
    "head": {"skull": 0.86, "c2": 0.07, "c4": 0.07},
    "upper_trunk": {"t1": 0.30, "t6": 0.50, "{s}_clavicle": 0.025, "{s}_scapula": 0.075},
    "middle_trunk": {"t10": 0.40, "l1": 0.35, "l3": 0.25},
    "lower_trunk": {"l5": 0.30, "pelvis": 0.50, "sacrum": 0.20},
    "upperarm": {"{s}_upperarm": 1.0},
    "forearm": {"{s}_forearm": 1.0},
    "thigh": {"{s}_thigh": 1.0},
    "shank": {"{s}_calf": 1.0},
    "foot": {"{s}_talus": 0.35, "{s}_metatarsal": 0.40, "{s}_tarsal_proximal_phalanx": 0.15,
             "{s}_tarsal_distal_phalanx": 0.10},
}
# The hand: the carpal segment keeps 55 %, each digit 9 % spread over its phalanges.
_HAND_PALM_SHARE = 0.55


def segment_mass_fractions(sex: Sex = "male", skeleton: Skeleton | None = None
                           ) -> dict[str, float]:
    """Mass of every segment of ``skeleton`` as a fraction of body mass (sums to 1).

    Args:
        sex: which de Leva table.
        skeleton: the skeleton whose segments get mass; at LOA 1 the masses of
            the LOA-2 segments it lacks go to their nearest kept ancestor.
    """
    if sex not in _DE_LEVA_MASS:
        raise ValueError(f"sex must be 'male' or 'female', got {sex!r}")
    table = _DE_LEVA_MASS[sex]
    full = default_skeleton(2)
    frac: dict[str, float] = {}
    for leva, parts in _SPLITS.items():
        for p, share in parts.items():
            names = [p.format(s=s) for s in ("l", "r")] if "{s}" in p else [p]
            for name in names:
                frac[name] = frac.get(name, 0.0) + table[leva] * share
    for s in ("l", "r"):
        hand = table["hand"]
        frac[f"{s}_hand"] = hand * _HAND_PALM_SHARE
        digit_share = hand * (1.0 - _HAND_PALM_SHARE) / 5.0
        for d in range(1, 6):
            chain = [j for j in full.joints if j.segment.endswith(f"_{d}")
                     and j.segment.startswith(f"{s}_") and "phalanx" in j.segment
                     or j.segment == f"{s}_metacarpal_{d}"]
            lengths = [max(full.segment_length(j.segment), 1e-3) for j in chain]
            total = sum(lengths)
            for j, length in zip(chain, lengths, strict=True):
                frac[j.segment] = digit_share * length / total
    # The published female table sums to 0.9999: rescale so the body weighs what it should.
    norm = sum(frac.values())
    frac = {k: v / norm for k, v in frac.items()}
    missing = set(full.segments) - set(frac)
    if missing:  # pragma: no cover - guards the table against edits
        raise AssertionError(f"segments without mass: {sorted(missing)}")
    sk = skeleton or full
    kept = set(sk.segments)
    out = {seg: 0.0 for seg in sk.segments}
    for j in full.joints:
        k = j
        while k.segment not in kept:
            k = full.parent(k.name)  # type: ignore[assignment]
        out[k.segment] += frac[j.segment]
    return out


def limb_inertia(segment: str, sex: Sex = "male") -> LimbInertia | None:
    """de Leva COM/gyration fractions for a long segment, or None for others."""
    base = segment[2:] if segment[:2] in ("l_", "r_") else segment
    base = {"calf": "shank"}.get(base, base)
    return LIMB_INERTIA[sex].get(base)
