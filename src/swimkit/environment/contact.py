"""Contact of the swimmer's links with rigid pillars, as a compiled force term.

Each link is a capsule (its axis segment, radius d/2, d the body diameter; the T head lies inside
link 1's end cap). Against a pillar of centre c and radius R the penetration is
``p = R + d/2 - dist(c, axis segment)``; the normal force has a smooth onset (its derivative is
continuous, so Newton's Jacobian is): ``f_n = 0`` for ``p <= 0``, ``k p^2 / (2 a)`` for
``0 < p <= a``, ``k (p - a/2)`` beyond. Friction is regularised Coulomb,
``f_t = -mu f_n v_s / sqrt(v_s^2 + v_eps^2)``, with ``v_s`` the sliding speed of the body's
surface point in contact. The medium is unchanged near the pillars (plain RFT).
:mod:`swimkit.kernels.terms` holds the law (TERM_PILLARS, one kernel row per pillar).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels.bundles import TERM_PILLARS
from ..validation import check_nonnegative, check_positive
from .pillars import PillarLayout
from .terms import CompiledTerm

#: Defaults (SI): contact stiffness, onset length, friction coefficient, creep speed of the
#: friction law (the granular preset's v0), step cap near a pillar.
DEFAULT_STIFFNESS = 1e4
DEFAULT_ONSET = 2e-4
DEFAULT_FRICTION = 0.3
DEFAULT_CREEP = 1e-4
DEFAULT_STEP_CAP = 1e-3


@dataclass(frozen=True, eq=False)
class PillarContact(CompiledTerm):
    """Penalty contact between the links (capsules) and the pillars of ``layout``.

    Parameters
    ----------
    layout : PillarLayout
        The pillars (world axes, m).
    stiffness : float
        ``k``, N/m (a convergence parameter: results converge as it grows; 1e4 gives about 1 mm
        penetration under the medium's force on one link).
    onset : float
        ``a``, m: the length of the quadratic onset.
    friction : float
        Coulomb coefficient ``mu`` (0: the body slides along the pillar).
    creep_speed : float
        ``v_eps``, m/s, of the regularised friction (:meth:`for_medium` takes the medium's v0).
    step_cap : float
        m: near a pillar the time loop splits a step into substeps so that no point of the body
        moves more than this per substep (0: no cap).
    """

    layout: PillarLayout
    stiffness: float = DEFAULT_STIFFNESS
    onset: float = DEFAULT_ONSET
    friction: float = DEFAULT_FRICTION
    creep_speed: float = DEFAULT_CREEP
    step_cap: float = DEFAULT_STEP_CAP

    def __post_init__(self) -> None:
        if not isinstance(self.layout, PillarLayout):
            from ..errors import InputError

            raise InputError(f"layout must be a PillarLayout, got {type(self.layout).__name__}", "layout")
        check_positive("stiffness", self.stiffness, "N/m")
        check_positive("onset", self.onset, "m")
        check_nonnegative("friction", self.friction)
        check_positive("creep_speed", self.creep_speed, "m/s")
        check_nonnegative("step_cap", self.step_cap, "m")

    @classmethod
    def for_medium(cls, layout: PillarLayout, medium, **kw) -> "PillarContact":
        """The contact with the friction's creep speed set to a granular medium's ``v0`` (the
        default 1e-4 m/s for a viscous medium)."""
        v0 = getattr(medium, "v0", None)
        if v0 is not None and "creep_speed" not in kw:
            kw["creep_speed"] = float(v0)
        return cls(layout, **kw)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        lay = self.layout
        n = lay.n
        rows = np.column_stack([lay.x, lay.y, lay.radius, np.full(n, self.stiffness), np.full(n, self.onset),
                                np.full(n, self.friction), np.full(n, self.creep_speed), np.full(n, self.step_cap)])
        return TERM_PILLARS, rows

    def describe(self) -> dict:
        return {"type": "PillarContact", "layout": self.layout.describe(), "stiffness_N_per_m": self.stiffness,
                "onset_m": self.onset, "friction": self.friction, "creep_speed_m_per_s": self.creep_speed,
                "step_cap_m": self.step_cap,
                "approximation": "capsule links against rigid cylinders; unchanged RFT medium near the pillars"}

    def contacts(self, body, pose: np.ndarray, alpha: np.ndarray) -> dict:
        """Contact geometry at states ``pose`` (M, 3), ``alpha`` (M, nj) (numpy, independent of the
        kernel): per state and (pillar, link) the penetration ``p`` (M, n_pillars, n_links) m,
        the normal force ``f_n`` N and the world contact points (M, n_pillars, n_links, 2) m."""
        pose = np.atleast_2d(np.asarray(pose, float))
        alpha = np.atleast_2d(np.asarray(alpha, float))
        geo = body.geometry(alpha)
        bb = geo.backbone  # (M, N + 1, 2) body frame, head tip first
        c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        wx = pose[:, None, 0] + c[:, None] * bb[..., 0] - s[:, None] * bb[..., 1]
        wy = pose[:, None, 1] + s[:, None] * bb[..., 0] + c[:, None] * bb[..., 1]
        a = np.stack([wx[:, :-1], wy[:, :-1]], -1)[:, None]  # (M, 1, N, 2) link ends
        b = np.stack([wx[:, 1:], wy[:, 1:]], -1)[:, None]
        cen = np.stack([self.layout.x, self.layout.y], -1)[None, :, None, :]  # (1, n, 1, 2)
        d = b - a
        u = np.clip(np.sum((cen - a) * d, -1) / np.sum(d * d, -1), 0.0, 1.0)
        closest = a + u[..., None] * d
        w = cen - closest
        dist = np.linalg.norm(w, axis=-1)
        rr = body.diameter / 2
        p = self.layout.radius[None, :, None] + rr - dist
        k, a_on = self.stiffness, self.onset
        fn = np.where(p <= 0, 0.0, np.where(p <= a_on, k * p ** 2 / (2 * a_on), k * (p - a_on / 2)))
        point = closest + rr * w / np.maximum(dist, 1e-300)[..., None]
        return {"penetration": p, "normal_force": fn, "points": point, "gap": -p}
