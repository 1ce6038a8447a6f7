"""The swimmer and medium an experiment runs with: one frozen config shared by every experiment.

The CLI's body and medium options map one-to-one onto :class:`SwimmerConfig`; experiments call
:meth:`SwimmerConfig.build` to get the library objects. Units: SI (m, N s/m^2) as in the library.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import InputError
from ..geometry.body import Body
from ..io.objects import register
from ..media import ViscousMedium, preset
from ..media.base import Medium
from ..validation import check_int, check_positive

MEDIA = ("viscous", "granular")
#: Granular coefficients a config may override (SI; gamma0 in rad).
GRANULAR_OVERRIDES = ("C_S", "C_F", "gamma0", "C_L", "v0")
FRAMES = ("average", "middle", "optimal")
#: Link counts an experiment accepts (the paper's robot has 3).
MIN_LINKS, MAX_LINKS = 2, 12


@dataclass(frozen=True)
class SwimmerConfig:
    """Body and medium of an experiment.

    Parameters
    ----------
    medium : {"viscous", "granular"}
        ``viscous``: slender-body viscous RFT; ``granular``: the paper's 6 mm plastic spheres
        preset (:func:`swimkit.media.plastic_spheres_6mm`).
    drag_ratio : float or None
        Viscous only: ``c_perp / c_par`` (dimensionless); ``None`` keeps the preset's 2.
    drag_coefficient : float or None
        Viscous only: tangential drag coefficient ``c_par``, N s/m^2; ``None`` keeps 1.
    head : bool
        T head on link 1 (the paper's robot has it).
    frame : {"average", "middle", "optimal"}
        Body frame of body velocities and height functions. ``"optimal"``: the minimum-perturbation
        coordinates of :mod:`swimkit.mechanics.frames`, a shape-dependent offset from the average
        frame computed on each experiment's shape grid; the body itself (simulations, the
        trajectory files) then runs in the average frame (:attr:`body_frame`).
    link_length : float
        Length of each link, m (body length = ``n_links`` x this).
    diameter : float
        Body diameter (T-head length), m.
    elements_per_link : int
        RFT elements per link.
    granular : tuple of (str, float)
        Granular only: coefficients that replace the preset's, as ``(name, value)`` pairs with
        names ``C_S, C_F, gamma0, C_L, v0`` (SI, gamma0 in rad), e.g. from a calibrated preset
        file (``--preset``).
    n_links : int
        Number of links, 2 to 12 (default 3, the paper's robot: 2 joints). The optimiser needs
        exactly 3 links (2 joints); fields of more joints need a plane of shape space, and so does
        the optimal frame (a field's grid: the runs of :mod:`~swimkit.runs.prescribed` and
        :mod:`~swimkit.runs.compliance` refuse it for other than 3 links,
        :meth:`require_grid_frame`).
    """

    medium: str = "viscous"
    drag_ratio: float | None = None
    drag_coefficient: float | None = None
    head: bool = True
    frame: str = "average"
    link_length: float = 0.10
    diameter: float = 0.075
    elements_per_link: int = 12
    granular: tuple = ()
    n_links: int = 3

    def __post_init__(self) -> None:
        check_int("n_links", self.n_links, MIN_LINKS, MAX_LINKS)
        if self.granular:
            if self.medium != "granular":
                raise InputError("granular coefficients (of a preset file) apply only to medium 'granular'",
                                 "medium")
            bad = [n for n, _ in self.granular if n not in GRANULAR_OVERRIDES]
            if bad:
                raise InputError(f"granular overrides must be among {GRANULAR_OVERRIDES}, got {bad}")
        if self.medium not in MEDIA:
            raise InputError(f"medium must be one of {MEDIA}, got {self.medium!r}", "medium")
        if self.medium != "viscous" and (self.drag_ratio is not None or self.drag_coefficient is not None):
            raise InputError(f"drag_ratio and drag_coefficient apply only to medium 'viscous' (got medium "
                             f"{self.medium!r})", ("drag_ratio", "drag_coefficient", "medium"))
        if self.drag_ratio is not None:
            check_positive("drag_ratio", self.drag_ratio)
        if self.drag_coefficient is not None:
            check_positive("drag_coefficient", self.drag_coefficient, "N s/m^2")
        if self.frame not in FRAMES:
            raise InputError(f"frame must be one of {FRAMES}, got {self.frame!r}", "frame")
        check_positive("link_length", self.link_length, "m")
        check_positive("diameter", self.diameter, "m")
        check_int("elements_per_link", self.elements_per_link, 1, 10000)

    @property
    def n_joints(self) -> int:
        """Number of joints, ``n_links - 1``."""
        return self.n_links - 1

    def require_grid_frame(self, what: str) -> None:
        """An :class:`InputError` naming ``what`` for frame ``"optimal"`` with other than 3 links:
        the optimal frame lives on a 2-D shape grid, which only a field on a plane gives then."""
        if self.frame == "optimal" and self.n_links != 3:
            raise InputError(f"frame 'optimal' needs 3 links (2 joints, a 2-D shape grid) in {what}; got n_links = "
                             f"{self.n_links} (a field on a plane of shape space takes it)", ("frame", "n_links"))

    def require_two_joints(self, what: str) -> None:
        """An :class:`InputError` naming ``what`` unless the body has 3 links (2 joints)."""
        if self.n_links != 3:
            raise InputError(f"{what} needs 3 links (2 joints); got n_links = {self.n_links}", "n_links")

    @property
    def body_frame(self) -> str:
        """The frame the :class:`Body` is built with: ``frame``, or ``"average"`` (the base of the
        optimal frame) for ``"optimal"``."""
        return "average" if self.frame == "optimal" else self.frame

    def with_medium(self, medium: str) -> "SwimmerConfig":
        """The same body in another medium (viscous-only options dropped for granular)."""
        if medium == "viscous":
            return replace(self, medium=medium)
        return replace(self, medium=medium, drag_ratio=None, drag_coefficient=None)

    def build_body(self) -> Body:
        """The :class:`~swimkit.geometry.body.Body` (``n_links`` links)."""
        return Body(n_links=self.n_links, link_length=self.link_length, diameter=self.diameter, head=self.head,
                    elements_per_link=self.elements_per_link, frame=self.body_frame)

    def build_medium(self) -> Medium:
        """The :class:`~swimkit.media.base.Medium`."""
        m = preset(self.medium)
        if self.medium == "viscous" and (self.drag_ratio is not None or self.drag_coefficient is not None):
            ratio = m.drag_ratio if self.drag_ratio is None else self.drag_ratio
            coef = m.drag_coefficient if self.drag_coefficient is None else self.drag_coefficient
            m = ViscousMedium(drag_coefficient=coef, drag_ratio=ratio, name=f"viscous (r = {ratio:g})")
        if self.granular:
            m = replace(m, **{n: float(v) for n, v in self.granular},
                        name=f"{m.name} (coefficients from a preset)",
                        source="coefficients from a preset file: " + ", ".join(f"{n} = {v:g}" for n, v in self.granular))
        return m

    def build(self) -> tuple[Body, Medium]:
        """``(body, medium)``."""
        return self.build_body(), self.build_medium()

    def parameters(self) -> dict:
        """The body and medium parameters of a run, SI (for JSON output and provenance)."""
        body, medium = self.build()
        return {
            "medium": self.medium,
            "medium_parameters": medium.describe(),
            "drag_ratio": getattr(medium, "drag_ratio", None),
            "drag_coefficient_n_s_per_m2": getattr(medium, "drag_coefficient", None),
            "head": self.head,
            "frame": self.frame,
            "n_links": body.n_links,
            "link_length_m": self.link_length,
            "diameter_m": self.diameter,
            "elements_per_link": self.elements_per_link,
            "head_elements": body.head_elements,
        }

    def label(self) -> str:
        """Short human-readable description."""
        body = self.build_body()
        med = self.build_medium()
        name = str(getattr(med, "name", self.medium))
        if not name.startswith(self.medium):
            name = f"{self.medium} ({name})"  # e.g. "granular (plastic spheres, 6 mm)"
        return (f"{name}; {self.n_links} x {self.link_length:g} m links"
                f"{', T head' if self.head else ', no head'}; frame {self.frame}; BL = {body.body_length:g} m")


register(SwimmerConfig)  # stored as a JSON record in result files
