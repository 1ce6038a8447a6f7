"""Named media with their coefficients, the depth they hold for, and where each value comes from.

Only the coefficient *ratios* and ``gamma0`` set the kinematics (the local connection does not
change when all coefficients are scaled together); the magnitude sets the torque scale that the
joint stiffnesses are compared with. Every preset is a function returning a new frozen medium, so
nothing here is mutable; change a value with :func:`dataclasses.replace`. :data:`PRESET_SOURCES`
says where each preset's values come from; ``docs/media.md`` compares them with published media.
"""

from __future__ import annotations

import math
from typing import Callable

from ..errors import InputError
from .base import Medium
from .granular import GranularMedium
from .viscous import ViscousMedium


def viscous_slender() -> ViscousMedium:
    """Viscous fluid in the slender-body limit: drag ratio 2, unit tangential coefficient.

    Source: Lighthill / Gray & Hancock slender-body RFT gives ``c_perp / c_par -> 2`` as the
    aspect ratio grows. The magnitude (1 N s/m^2) is arbitrary: kinematics do not depend on it.
    """
    return ViscousMedium(drag_coefficient=1.0, drag_ratio=2.0, name="viscous (slender body, r = 2)")


#: Depth of the robot's centre line in the paper's experiments: top edge 1 cm below the surface,
#: diameter 7.5 cm, so 1 + 3.75 cm.
PAPER_BODY_DEPTH = 0.0475


def plastic_spheres_6mm() -> GranularMedium:
    """The paper's medium: 6 mm plastic spheres, robot's top edge 1 cm below the surface.

    No RFT coefficients are published for it, so they are chosen as follows.

    * ``C_F / C_S = 0.3`` and ``gamma0 = 20 deg``: the shape of the Maladen et al. (2009) law with
      the ratio and angle of the design prototype (``docs/model.md`` section 2); they give a drag
      anisotropy ``F_perp(90 deg) / F_par(0 deg) = (cos(20 deg) + 0.3) / 0.3 = 4.13`` (at
      ``chi = 90 deg``, ``tan(beta0) = cot(gamma0)`` so ``sin(beta0) = cos(gamma0)``). Evidence
      (``docs/media.md``): the only measured anisotropy of plastic grains found, Pal & Kudrolli
      (2021), is 2.6 to 4.5 for polystyrene grains (water-saturated, cylinder ``L/D = 40``, slow to
      faster drag), which brackets 4.13 (presets ``polystyrene-saturated-pal2021-slow``/``-fast``).
      The Maladen et al. (2009) fitted values of ``C_S, C_F, gamma0`` for glass beads were not
      found in the sources searched, so they are not used here. In this law the lift-like force
      (normal to the velocity) is ``C_S sin(beta0) cos(chi)``, largest at ``chi = 30.3 deg`` for
      ``gamma0 = 20 deg``; Zuniga et al. (2024, arXiv:2402.04271) report a maximum near 35 deg
      for a cylinder dragged in a granular medium, which in this law would mean
      ``gamma0 ~ 29 deg``. Not adopted: one angle from another medium, and other modules rely
      on the present values (with them the 60 degree circle gait gives 0.134 BL/cycle).
    * ``C_L = 0``: no lift-like parallel term (not needed for planar motion at fixed depth).
    * ``C_S = 100 N/m``: a magnitude estimate. Granular drag stress grows with depth as
      ``sigma ~ alpha rho_b g z`` with ``alpha ~ 5`` for a cylinder moved sideways; with
      bulk density ``rho_b ~ 600 kg/m^3`` (plastic of ~1000 kg/m^3 at packing 0.6) and centre-line
      depth ``z = 0.0475 m`` this is ~1.4 kPa, times the 0.075 m body diameter, ~100 N/m. It
      makes ``C_S L^2 = 1 N m`` for 10 cm links (the torque scale used, ``(C_S + C_F) L^2``, is 1.3 N m),
      comparable to the robot's
      servo (DYNAMIXEL 2XL430, ~1.4 N m stall torque), as it must be for a robot that swims.
    * ``v0 = 1e-4 m/s``: creep speed, 1/600 of a joint-tip speed of the paper's circle gait
      (A = 60 deg, T = 10 s: 0.066 m/s); results converge as it shrinks (tested).
    """
    return GranularMedium(
        C_S=100.0, C_F=30.0, gamma0=math.radians(20.0), C_L=0.0, v0=1e-4, depth=PAPER_BODY_DEPTH,
        name="plastic spheres, 6 mm",
        source="chosen (no published coefficients): ratio C_F/C_S = 0.3, gamma0 = 20 deg, "
               "C_S from the depth-scaling estimate; see swimkit.media.presets.plastic_spheres_6mm",
    )


#: Citation of Pal & Kudrolli (2021), the only measured drag anisotropy of plastic grains found.
PAL_KUDROLLI_2021 = ("A. Pal and A. Kudrolli, 'Drag anisotropy of cylindrical solids in fluid-saturated "
                     "granular beds', arXiv:2111.04664 (2021)")


def _friction_ratio_for_anisotropy(anisotropy: float, gamma0: float) -> float:
    """``C_F / C_S`` that gives ``F_perp(90 deg) / F_par(0 deg) = anisotropy`` (with ``C_L = 0``).

    At ``chi = 90 deg`` the law gives ``tan(beta0) = cot(gamma0)``, so ``sin(beta0) = cos(gamma0)``
    and ``F_perp(90) / F_par(0) = (cos(gamma0) C_S + C_F) / C_F = 1 + cos(gamma0) / (C_F / C_S)``.
    """
    if anisotropy <= 1.0:
        raise InputError(f"a granular drag anisotropy must exceed 1, got {anisotropy!r}")
    return math.cos(gamma0) / (anisotropy - 1.0)


def _polystyrene_pal2021(anisotropy: float, froude: str) -> GranularMedium:
    gamma0 = math.radians(20.0)
    c_s = 100.0
    return GranularMedium(
        C_S=c_s, C_F=c_s * _friction_ratio_for_anisotropy(anisotropy, gamma0), gamma0=gamma0, C_L=0.0,
        v0=1e-4, depth=PAPER_BODY_DEPTH,
        name=f"polystyrene grains, water-saturated, Fr = {froude} (Pal & Kudrolli 2021)",
        source=(f"{PAL_KUDROLLI_2021}: measured F_perp/F_par = {anisotropy} for a cylinder of L/D = 40 in "
                f"water-saturated polystyrene grains at Froude number {froude}; only this ratio is taken "
                "from the source. gamma0 = 20 deg and C_S = 100 N/m are NOT from it (kept from the "
                "plastic-spheres-6mm preset); C_F/C_S = cos(gamma0)/(ratio - 1). "
                "See docs/media.md."),
    )


def polystyrene_saturated_pal2021_slow() -> GranularMedium:
    """Plastic (polystyrene) grains, quasi-static end: drag anisotropy 2.6 (Pal & Kudrolli 2021).

    Pal & Kudrolli (2021) measured the drag on a cylinder (length/diameter ``L/D = 40``) moved
    perpendicular and parallel to its axis in *water-saturated* beds of polystyrene grains (their
    high-friction medium): ``F_perp / F_par`` rises from 2.6 to 4.5 as the Froude number
    ``U / sqrt(g (D + d))`` goes from ``1e-4`` to ``2e-2``. This preset matches the low end, 2.6.

    Only that ratio comes from the source. The law's shape angle ``gamma0 = 20 deg`` and the
    magnitude ``C_S = 100 N/m`` are those of :func:`plastic_spheres_6mm` (the source does not give
    them in this form); ``C_F / C_S = cos(gamma0) / (2.6 - 1) = 0.587`` then fixes the anisotropy.
    A bracket for the paper's medium, not a fit to it: the paper's grains are dry, and its links
    are stubby (``L/D = 10 / 7.5``), while the source finds the anisotropy growing with ``L/D``.
    """
    return _polystyrene_pal2021(2.6, "1e-4")


def polystyrene_saturated_pal2021_fast() -> GranularMedium:
    """Plastic (polystyrene) grains, faster end: drag anisotropy 4.5 (Pal & Kudrolli 2021).

    As :func:`polystyrene_saturated_pal2021_slow` but matching the ratio 4.5 measured at Froude
    number ``2e-2``: ``C_F / C_S = cos(20 deg) / 3.5 = 0.268``. The default
    :func:`plastic_spheres_6mm` (anisotropy 4.13) lies between the two.
    """
    return _polystyrene_pal2021(4.5, "2e-2")


PRESETS: dict[str, Callable[[], Medium]] = {
    "viscous": viscous_slender,
    "granular": plastic_spheres_6mm,
    "plastic-spheres-6mm": plastic_spheres_6mm,
    "polystyrene-saturated-pal2021-slow": polystyrene_saturated_pal2021_slow,
    "polystyrene-saturated-pal2021-fast": polystyrene_saturated_pal2021_fast,
}

#: Where each preset's values come from (the granular media also carry this in ``source``).
PRESET_SOURCES: dict[str, str] = {
    "viscous": "Gray & Hancock (1955) / Lighthill (1976) slender-body RFT: c_perp/c_par -> 2 as the "
               "aspect ratio grows (the slender-body limit); the magnitude 1 N s/m^2 is arbitrary",
    "granular": plastic_spheres_6mm().source,
    "plastic-spheres-6mm": plastic_spheres_6mm().source,
    "polystyrene-saturated-pal2021-slow": polystyrene_saturated_pal2021_slow().source,
    "polystyrene-saturated-pal2021-fast": polystyrene_saturated_pal2021_fast().source,
}


def preset(name: str) -> Medium:
    """Return a new medium from its preset name (see :data:`PRESETS`)."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise InputError(f"medium must be one of {sorted(PRESETS)}, got {name!r}") from None


def preset_source(name: str) -> str:
    """Where the values of preset ``name`` come from (see :data:`PRESET_SOURCES`)."""
    try:
        return PRESET_SOURCES[name]
    except KeyError:
        raise InputError(f"medium must be one of {sorted(PRESETS)}, got {name!r}") from None
