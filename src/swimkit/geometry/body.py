"""The planar link chain: geometry of the swimmer's body and its element discretisation.

Conventions (``docs/model.md`` section 1)
-----------------------------------------
* ``n_links`` rigid links of equal length; link 1 is the head. Joint i sits between link i and
  link i + 1 and its angle ``alpha_i`` is the rotation of link i + 1 relative to link i
  (counter-clockwise positive, rad).
* Each link's unit vector points from its tail end to its head end; the body's x axis is the head
  direction.
* Optional "T" head: one straight segment of length ``diameter`` centred on the free end of link 1
  and perpendicular to it.
* Body frame ``"average"`` (default, the paper's): origin at the mean of the link centres and
  orientation the mean of the link angles (equal links, so the length weights are equal).
  ``"middle"``: the centre and orientation of link ``n_links // 2 + 1`` (the middle link of an odd
  chain).
* Every link is cut into ``elements_per_link`` equal elements evaluated at their midpoints (the
  midpoint rule); the head into ``head_elements``.

The chain geometry itself (element positions, tangents, velocity maps, the body frame) is
computed by the compiled kernel :func:`swimkit.kernels.geometry.chain_geometry`, the one place the
body frame is defined; :meth:`Body.geometry` calls it for a batch of shapes.

Velocities of material points are linear in the generalised velocity ``q = (xi_x, xi_y,
xi_theta, alpha_dot_1, ..., alpha_dot_{n-1})``: ``v_e = G_e q`` with ``G_e = [I, r_e^perp,
d r_e / d alpha]`` in body-frame coordinates. :class:`BodyGeometry` carries ``G`` for a batch of
shapes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..kernels.batch import geometry_batch
from ..kernels.bundles import FRAME_AVERAGE, FRAME_MIDDLE, BodySpec, kernel_array
from ..validation import check_int, check_positive

FRAMES = ("average", "middle")


@dataclass(frozen=True)
class Body:
    """A planar chain of rigid links.

    Parameters
    ----------
    n_links : int
        Number of links (>= 2). The paper's swimmer has 3.
    link_length : float
        Length of every link in m (paper: 0.10).
    diameter : float
        Body diameter in m (paper: 0.075); the length of the T head.
    head : bool
        Whether the T-shaped head element is present (the paper's robot has it).
    elements_per_link : int
        Number of RFT elements per link (midpoint rule).
    head_elements : int
        Number of RFT elements in the T head.
    frame : {"average", "middle"}
        Body frame in which body velocities and the local connection are expressed.
    """

    n_links: int = 3
    link_length: float = 0.10
    diameter: float = 0.075
    head: bool = False
    elements_per_link: int = 12
    head_elements: int = 6
    frame: str = "average"

    def __post_init__(self) -> None:
        check_int("n_links", self.n_links, 2, 50)
        check_positive("link_length", self.link_length, "m")
        check_positive("diameter", self.diameter, "m")
        check_int("elements_per_link", self.elements_per_link, 1, 10000)
        check_int("head_elements", self.head_elements, 1, 10000)
        if self.frame not in FRAMES:
            raise InputError(f"frame must be one of {FRAMES}, got {self.frame!r}")

    @classmethod
    def paper_robot(cls, **changes) -> "Body":
        """The paper's robot: 3 links of 10 cm, diameter 7.5 cm, T head, average frame."""
        base = dict(n_links=3, link_length=0.10, diameter=0.075, head=True, frame="average")
        base.update(changes)
        return cls(**base)

    @property
    def n_joints(self) -> int:
        """Number of joints (shape-space dimension)."""
        return self.n_links - 1

    @property
    def body_length(self) -> float:
        """Body length BL = n_links * link_length in m (the head's width is not counted)."""
        return self.n_links * self.link_length

    @property
    def n_elements(self) -> int:
        """Total number of RFT elements."""
        return self.n_links * self.elements_per_link + (self.head_elements if self.head else 0)

    def element_lengths(self) -> np.ndarray:
        """Length of every element in m, shape (n_elements,)."""
        link = np.full(self.n_links * self.elements_per_link, self.link_length / self.elements_per_link)
        if self.head:
            link = np.concatenate([link, np.full(self.head_elements, self.diameter / self.head_elements)])
        return link

    def element_links(self) -> np.ndarray:
        """Index (0-based) of the link each element belongs to; the head belongs to link 0."""
        idx = np.repeat(np.arange(self.n_links), self.elements_per_link)
        if self.head:
            idx = np.concatenate([idx, np.zeros(self.head_elements, int)])
        return idx

    def kernel_spec(self) -> BodySpec:
        """The bundle the compiled kernels read."""
        return BodySpec(int(self.n_links), int(self.elements_per_link), int(self.head_elements), int(self.head),
                        FRAME_MIDDLE if self.frame == "middle" else FRAME_AVERAGE, float(self.link_length),
                        float(self.diameter))

    def describe(self) -> dict:
        """Parameters for provenance."""
        return {"type": "Body", "n_links": self.n_links, "link_length_m": self.link_length,
                "diameter_m": self.diameter, "head": self.head, "elements_per_link": self.elements_per_link,
                "head_elements": self.head_elements, "frame": self.frame}

    def geometry(self, alpha: np.ndarray) -> "BodyGeometry":
        """Element positions, tangents and velocity Jacobians for a batch of shapes.

        Parameters
        ----------
        alpha : array (..., n_joints)
            Joint angles in rad.
        """
        return body_geometry(self, alpha)


@dataclass(frozen=True)
class BodyGeometry:
    """Positions, tangents and velocity maps of all elements for a batch of shapes.

    Attributes
    ----------
    positions : array (B, E, 2)
        Element midpoints in body-frame coordinates, m.
    tangents : array (B, E, 2)
        Unit tangents of the elements in body-frame coordinates.
    lengths : array (E,)
        Element lengths, m.
    jacobian : array (B, E, 2, 3 + n_joints)
        ``G`` with element velocity ``v = G q``, ``q = (xi, alpha_dot)``.
    backbone : array (B, n_links + 1, 2)
        Joint points from head tip to tail tip in body-frame coordinates, m.
    frame_pose : array (B, 3)
        Pose (x, y, theta) of the body frame in the chain frame attached to link 1.
    """

    positions: np.ndarray
    tangents: np.ndarray
    lengths: np.ndarray
    jacobian: np.ndarray
    backbone: np.ndarray
    frame_pose: np.ndarray = field(repr=False)

    def take(self, rows: np.ndarray) -> "BodyGeometry":
        """The geometry of a subset of a flat batch (rows index the first axis)."""
        return BodyGeometry(self.positions[rows], self.tangents[rows], self.lengths,
                            self.jacobian[rows], self.backbone[rows], self.frame_pose[rows])

    def flat(self) -> "BodyGeometry":
        """The same geometry with all leading batch axes flattened into one."""
        ne = self.lengths.shape[0]
        npar = self.jacobian.shape[-1]
        nb = self.backbone.shape[-2]
        return BodyGeometry(self.positions.reshape(-1, ne, 2), self.tangents.reshape(-1, ne, 2), self.lengths,
                            self.jacobian.reshape(-1, ne, 2, npar), self.backbone.reshape(-1, nb, 2),
                            self.frame_pose.reshape(-1, 3))


def body_geometry(body: Body, alpha: np.ndarray) -> BodyGeometry:
    """:class:`BodyGeometry` for shapes ``alpha`` (..., n_joints) rad, from the compiled kernel."""
    alpha = np.asarray(alpha, float)
    if alpha.shape[-1] != body.n_joints:
        raise InputError(f"alpha must have {body.n_joints} joint angles in its last axis, got shape {alpha.shape}")
    flat = kernel_array(alpha.reshape(-1, body.n_joints))
    m, ne, npar = flat.shape[0], body.n_elements, 3 + body.n_joints
    pos, tan = np.empty((m, ne, 2)), np.empty((m, ne, 2))
    jac = np.empty((m, ne, 2, npar))
    backbone, frame_pose = np.empty((m, body.n_links + 1, 2)), np.empty((m, 3))
    geometry_batch(flat, body.kernel_spec(), pos, tan, jac, backbone, frame_pose)
    lead = alpha.shape[:-1]
    return BodyGeometry(positions=pos.reshape(lead + (ne, 2)), tangents=tan.reshape(lead + (ne, 2)),
                        lengths=body.element_lengths(), jacobian=jac.reshape(lead + (ne, 2, npar)),
                        backbone=backbone.reshape(lead + (body.n_links + 1, 2)), frame_pose=frame_pose.reshape(lead + (3,)))
