"""Planes of shape space: 2-D slices of the N_j-joint shape space for fields and height functions.

A :class:`ShapePlane` is a base shape ``origin`` (N_j,) rad and two orthonormal directions ``u``,
``v`` in R^N_j; the shape at plane coordinates ``(a, b)`` (rad) is ``origin + a u + b v``. On the
plane the connection restricts to ``A_P(a, b) = A(shape) [u v]`` (3 x 2), a connection of two
"joints" ``a`` and ``b``, so every two-joint tool (fields, curl and Lie bracket, area integrals)
applies in plane coordinates. The plane's total curvature is the body's curvature form contracted
with the plane: ``dA_P + [A_Pu, A_Pv] = sum_ij u_i v_j F_ij`` with

    F_ij = dA_j/dalpha_i - dA_i/dalpha_j + [A_i, A_j]     (3 x N_j x N_j, antisymmetric in i, j)

(:func:`curvature_form`). A height function on a plane predicts the net motion of loops that lie
in the plane only (docs/geometric_mechanics.md, "Planes of shape space").

Constructors:

* :func:`coordinate_plane`: joints ``i`` and ``j`` (1-based) move, the others are held;
* :func:`serpenoid_plane`: the span of the serpenoid family's two modes,
  ``c_i = cos(2 pi K (i - 1) / N_j)`` and ``s_i = sin(2 pi K (i - 1) / N_j)``. With
  ``u = c/|c|`` and ``v`` the unit part of ``s`` orthogonal to ``u``, the serpenoid gait
  ``alpha_i = A sin(w t - 2 pi K (i - 1)/N_j) = A (sin(w t) c_i - cos(w t) s_i)`` lies in the plane
  (through 0) at ``(a, b) = (A |c| sin w t - A (s.u) cos w t, -A |s_perp| cos w t)``, counter-clockwise
  (``-K`` flips ``s``, so ``v``: the same plane, oriented the other way). When ``2K`` is an integer that is not a multiple of ``N_j``, ``sum_i exp(4 pi i K (i-1)/N_j)
  = 0``, so ``c . s = 0`` and ``|c|^2 = |s|^2 = N_j / 2``: the gait is the circle of radius
  ``A sqrt(N_j / 2)`` (:func:`serpenoid_radius`); otherwise an ellipse in the plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..errors import InputError
from ..gaits.base import Gait
from ..geometry import se2

#: A plane's directions are rejected as degenerate when the part of ``v`` orthogonal to ``u`` is
#: shorter than this fraction of ``|v|`` (the two modes are parallel or one vanishes).
DEGENERATE = 1e-8


@dataclass(frozen=True)
class ShapePlane:
    """A plane ``origin + a u + b v`` of shape space (rad).

    Parameters
    ----------
    origin : tuple of float
        Base shape, rad (N_j values).
    u, v : tuple of float
        Orthonormal directions (N_j values each, dimensionless).
    kind : {"coordinate", "serpenoid", "custom"}
        How the plane was made.
    label : str
        Short description for titles (e.g. ``"joints 2, 4 through 0"``).
    axis_labels : tuple of str
        Names of the coordinates ``a`` and ``b`` for axes.
    parameters : tuple of (str, value)
        The constructor's arguments (joints, wave number, ...), for provenance.
    """

    origin: tuple
    u: tuple
    v: tuple
    kind: str = "custom"
    label: str = "custom plane"
    axis_labels: tuple = ("a", "b")
    parameters: tuple = ()

    def __post_init__(self) -> None:
        o, u, v = (np.asarray(x, float) for x in (self.origin, self.u, self.v))
        if o.ndim != 1 or o.shape != u.shape or o.shape != v.shape or o.size < 2:
            raise InputError(f"a shape plane needs origin, u and v of one length N_j >= 2, got "
                             f"{o.shape}, {u.shape}, {v.shape}", "plane")
        if not (np.all(np.isfinite(o)) and np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
            raise InputError("a shape plane's origin and directions must be finite", "plane")
        gram = np.array([[u @ u, u @ v], [u @ v, v @ v]])
        if np.max(np.abs(gram - np.eye(2))) > 1e-9:
            raise InputError(f"a shape plane's directions u, v must be orthonormal (u.u, u.v, v.v = {gram[0, 0]:.3g}, "
                             f"{gram[0, 1]:.3g}, {gram[1, 1]:.3g})", "plane")
        for name in ("origin", "u", "v"):
            object.__setattr__(self, name, tuple(float(x) for x in getattr(self, name)))
        object.__setattr__(self, "axis_labels", tuple(str(x) for x in self.axis_labels))
        object.__setattr__(self, "parameters", tuple(self.parameters))

    @property
    def n_joints(self) -> int:
        """``N_j``, the dimension of the shape space."""
        return len(self.origin)

    @property
    def basis(self) -> np.ndarray:
        """``[u v]`` (N_j, 2)."""
        return np.stack([np.asarray(self.u), np.asarray(self.v)], axis=1)

    def shape(self, ab: np.ndarray) -> np.ndarray:
        """Shapes (..., N_j) rad at plane coordinates ``ab`` (..., 2) rad."""
        ab = np.asarray(ab, float)
        return np.asarray(self.origin) + ab[..., 0:1] * np.asarray(self.u) + ab[..., 1:2] * np.asarray(self.v)

    def coordinates(self, alpha: np.ndarray) -> np.ndarray:
        """Plane coordinates (..., 2) of the orthogonal projection of shapes ``alpha`` (..., N_j)."""
        return (np.asarray(alpha, float) - np.asarray(self.origin)) @ self.basis

    def distance(self, alpha: np.ndarray) -> np.ndarray:
        """Distance (...) rad of shapes ``alpha`` from the plane."""
        alpha = np.asarray(alpha, float)
        return np.linalg.norm(alpha - self.shape(self.coordinates(alpha)), axis=-1)

    def restrict(self, A: np.ndarray) -> np.ndarray:
        """The restricted connection ``A [u v]`` (..., 3, 2) of a connection ``A`` (..., 3, N_j)."""
        A = np.asarray(A, float)
        if A.shape[-1] != self.n_joints:
            raise InputError(f"a connection of {A.shape[-1]} joints does not live on a plane of {self.n_joints}-joint "
                             "shape space", "plane")
        return A @ self.basis

    def contract(self, form: np.ndarray) -> np.ndarray:
        """``sum_ij u_i v_j F_ij`` (..., 3) of a form ``F`` (..., 3, N_j, N_j)."""
        return np.einsum("...kij,i,j->...k", form, np.asarray(self.u), np.asarray(self.v))

    def swapped(self) -> "ShapePlane":
        """The same plane with ``u`` and ``v`` exchanged (opposite orientation)."""
        return ShapePlane(self.origin, self.v, self.u, self.kind, f"{self.label} (u, v swapped)",
                          self.axis_labels[::-1], self.parameters + (("swapped", True),))

    def is_joint_plane(self) -> bool:
        """Whether this is the shape space of a 2-joint body itself: ``(alpha_1, alpha_2)`` through 0."""
        return self.n_joints == 2 and self.origin == (0.0, 0.0) and self.u == (1.0, 0.0) and self.v == (0.0, 1.0)

    def describe(self) -> dict:
        """Parameters for provenance and JSON output (angles also in degrees)."""
        return {"kind": self.kind, "label": self.label, "n_joints": self.n_joints,
                "origin_rad": list(self.origin), "origin_deg": [math.degrees(x) for x in self.origin],
                "u": list(self.u), "v": list(self.v), "axis_labels": list(self.axis_labels),
                **{str(k): v for k, v in self.parameters}}

    @classmethod
    def from_description(cls, d: dict) -> "ShapePlane":
        """The plane of :meth:`describe`."""
        skip = {"kind", "label", "n_joints", "origin_rad", "origin_deg", "u", "v", "axis_labels"}
        params = tuple((k, v) for k, v in d.items() if k not in skip)
        return cls(tuple(d["origin_rad"]), tuple(d["u"]), tuple(d["v"]), d.get("kind", "custom"),
                   d.get("label", "custom plane"), tuple(d.get("axis_labels", ("a", "b"))), params)


def _check_joints(n_joints) -> int:
    if isinstance(n_joints, bool) or not isinstance(n_joints, (int, np.integer)) or n_joints < 2:
        raise InputError(f"a plane of shape space needs a body of at least 2 joints (3 links), got n_joints = "
                         f"{n_joints!r}", "n_joints")
    return int(n_joints)


def coordinate_plane(n_joints: int, i: int, j: int, through: Sequence[float] | None = None) -> ShapePlane:
    """The plane in which joints ``i`` and ``j`` (1-based, as the user types them) move.

    Parameters
    ----------
    n_joints : int
        ``N_j`` >= 2.
    i, j : int
        The plane's joints, ``1 <= i, j <= N_j``, ``i != j``; ``a`` is joint ``i``'s angle, ``b`` joint
        ``j``'s (``i > j`` gives the opposite orientation).
    through : sequence of float, optional
        Angles (rad) at which the other ``N_j - 2`` joints are held, in joint order (default 0).
    """
    n = _check_joints(n_joints)
    for k in (i, j):
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= n:
            raise InputError(f"plane_joints must be two joint numbers 1 to {n} (N_j = {n}), got ({i!r}, {j!r})",
                             "plane_joints")
    if i == j:
        raise InputError(f"plane_joints ({i}, {j}): the two joints must differ", "plane_joints")
    others = [k for k in range(1, n + 1) if k not in (i, j)]
    held = np.zeros(len(others)) if through is None else np.asarray(through, float).ravel()
    if held.size != len(others):
        raise InputError(f"through needs {len(others)} angle(s), for the held joints {others} of a {n}-joint body, "
                         f"got {held.size}", "through")
    if not np.all(np.isfinite(held)) or np.any(np.abs(held) > np.pi):
        raise InputError(f"through angles must be finite and within +-180 deg, got {np.degrees(held).tolist()} deg",
                         "through")
    origin = np.zeros(n)
    origin[[k - 1 for k in others]] = held
    eye = np.eye(n)
    where = ("through 0" if not np.any(held) else
             "through " + ", ".join(f"alpha_{k} = {math.degrees(x):g}" for k, x in zip(others, held)) + " deg")
    label = f"joints {i}, {j}" + (f" {where}" if others else "")
    return ShapePlane(tuple(origin), tuple(eye[i - 1]), tuple(eye[j - 1]), "coordinate", label,
                      (f"alpha_{i}", f"alpha_{j}"), (("joints", [int(i), int(j)]),
                                                     ("through_deg", [math.degrees(x) for x in held])))


def serpenoid_modes(n_joints: int, wave_number: float) -> tuple[np.ndarray, np.ndarray]:
    """The serpenoid family's modes ``c_i = cos(2 pi K (i-1)/N_j)``, ``s_i = sin(...)``, i = 1..N_j."""
    phase = 2 * np.pi * wave_number * np.arange(n_joints) / n_joints
    c, s = np.cos(phase), np.sin(phase)
    # exact zeros where the phase is a multiple of pi/2 (cos(pi/2) = 6e-17 in floating point)
    return np.where(np.abs(c) < 1e-14, 0.0, c), np.where(np.abs(s) < 1e-14, 0.0, s)


def serpenoid_plane(n_joints: int, wave_number: float) -> ShapePlane:
    """The plane through 0 spanned by the serpenoid modes of wave number ``K`` (module docstring):
    ``u = c/|c|``, ``v`` the unit part of ``s`` orthogonal to ``u``. An :class:`InputError` naming
    ``wave_number`` when ``s`` vanishes or is parallel to ``c`` (``K`` a multiple of ``N_j / 2``,
    a standing wave, whose loop encloses no area)."""
    n = _check_joints(n_joints)
    K = float(wave_number)
    if not math.isfinite(K):
        raise InputError(f"wave_number must be finite, got {wave_number!r}", "wave_number")
    c, s = serpenoid_modes(n, K)
    u = c / np.linalg.norm(c)  # c_1 = 1: never zero
    s_perp = s - (s @ u) * u
    if np.linalg.norm(s_perp) <= DEGENERATE * max(np.linalg.norm(s), 1.0):
        raise InputError(f"wave_number {K:g}: the serpenoid modes of a {n}-joint body are parallel (K is a "
                         f"multiple of N_j/2 = {n / 2:g}: a standing wave, no plane); choose another K", "wave_number")
    v = s_perp / np.linalg.norm(s_perp)
    return ShapePlane(tuple(np.zeros(n)), tuple(u), tuple(v), "serpenoid", f"serpenoid modes, K = {K:g}",
                      ("serpenoid cos mode", "serpenoid sin mode"), (("wave_number", K),))


def serpenoid_radius(n_joints: int, wave_number: float, amplitude: float) -> float:
    """Radius (rad) of the serpenoid gait of amplitude ``A`` (rad) in :func:`serpenoid_plane`:
    ``A sqrt(N_j / 2)``, when the gait is a circle there (``2K`` an integer, not a multiple of
    ``N_j``); an :class:`InputError` otherwise (an ellipse)."""
    n = _check_joints(n_joints)
    twice = 2.0 * float(wave_number)
    if abs(twice - round(twice)) > 1e-12 or round(twice) % n == 0:
        raise InputError(f"wave_number {wave_number:g}: the serpenoid gait of {n} joints is a circle in its plane only "
                         f"for 2K an integer that is not a multiple of N_j = {n}", "wave_number")
    return float(amplitude) * math.sqrt(n / 2.0)


@dataclass(frozen=True)
class PlaneGait(Gait):
    """A gait drawn in a plane: ``alpha(t) = plane.shape(loop.shape(t))``, a gait of the plane's
    ``N_j`` joints made of a two-coordinate ``loop`` (e.g. a :class:`~swimkit.gaits.CircleGait`
    in plane coordinates)."""

    plane: ShapePlane
    loop: Gait

    def __post_init__(self) -> None:
        if self.loop.n_joints != 2:
            raise InputError(f"a plane gait needs a loop of 2 plane coordinates, got {self.loop.n_joints}", "gait")

    @property
    def period(self) -> float:  # type: ignore[override]
        return self.loop.period

    @property
    def n_joints(self) -> int:
        return self.plane.n_joints

    def shape(self, t: np.ndarray) -> np.ndarray:
        return self.plane.shape(self.loop.shape(t))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.loop.velocity(t) @ self.plane.basis.T

    def describe(self) -> dict:
        return {"type": "PlaneGait", "plane": self.plane.describe(), "loop": self.loop.describe()}


@dataclass(frozen=True)
class ProjectedGait(Gait):
    """The plane coordinates ``(a, b)`` of a gait of ``N_j`` joints that lies in ``plane`` (for area
    integrals of a plane's height function); an :class:`InputError` if the gait leaves the plane
    by more than ``tolerance`` rad."""

    gait: Gait
    plane: ShapePlane
    tolerance: float = 1e-9

    def __post_init__(self) -> None:
        if self.gait.n_joints != self.plane.n_joints:
            raise InputError(f"a gait of {self.gait.n_joints} joints is not in a plane of {self.plane.n_joints}-joint "
                             "shape space", "gait")
        off = float(np.max(self.plane.distance(self.gait.sample(256)[1])))
        if off > self.tolerance:
            raise InputError(f"the gait leaves the plane ({self.plane.label}) by up to {math.degrees(off):.3g} deg: a "
                             "plane's height function predicts loops inside the plane only", "plane")

    @property
    def period(self) -> float:  # type: ignore[override]
        return self.gait.period

    @property
    def n_joints(self) -> int:
        return 2

    def shape(self, t: np.ndarray) -> np.ndarray:
        return self.plane.coordinates(self.gait.shape(t))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.gait.velocity(t) @ self.plane.basis

    def describe(self) -> dict:
        return {"type": "ProjectedGait", "plane": self.plane.describe(), "gait": self.gait.describe()}


def plane_connection(connection: Callable[[np.ndarray], np.ndarray], plane: ShapePlane) -> Callable:
    """``ab (..., 2) -> A_P (..., 3, 2)``: the restricted connection of ``connection(alpha) -> A
    (..., 3, N_j)`` on ``plane``."""
    return lambda ab: plane.restrict(connection(plane.shape(ab)))


def exterior_derivative(connection: Callable[[np.ndarray], np.ndarray], alpha: np.ndarray,
                        step: float = 1e-4) -> np.ndarray:
    """``dA_ij = dA_j/dalpha_i - dA_i/dalpha_j`` (..., 3, N_j, N_j) at shapes ``alpha`` (..., N_j),
    by central differences of ``connection`` (step ``step`` rad, error O(step^2))."""
    alpha = np.asarray(alpha, float)
    n = alpha.shape[-1]
    shifts = step * np.eye(n)
    shifts = shifts.reshape((n,) + (1,) * (alpha.ndim - 1) + (n,))
    pts = np.concatenate([alpha[None] + shifts, alpha[None] - shifts], axis=0)
    A = connection(pts)                        # (2n, ..., 3, n)
    D = (A[:n] - A[n:]) / (2 * step)           # D[i] = dA/dalpha_i, (n, ..., 3, n): [i, ..., k, j] = d A_kj / d alpha_i
    D = np.moveaxis(D, 0, -2)                  # (..., 3, i, j)
    return D - np.swapaxes(D, -1, -2)


def bracket_form(A: np.ndarray) -> np.ndarray:
    """``[A_i, A_j]`` (..., 3, N_j, N_j) of the columns of a connection ``A`` (..., 3, N_j)."""
    A = np.asarray(A, float)
    cols = np.moveaxis(A, -1, -2)              # (..., n, 3)
    return np.moveaxis(se2.bracket(cols[..., :, None, :], cols[..., None, :, :]), -1, -3)


def curvature_form(connection: Callable[[np.ndarray], np.ndarray], alpha: np.ndarray,
                   step: float = 1e-4) -> np.ndarray:
    """The curvature ``F_ij = dA_j/dalpha_i - dA_i/dalpha_j + [A_i, A_j]`` (..., 3, N_j, N_j) at
    shapes ``alpha`` (..., N_j) (m/rad^2 for x, y; rad/rad^2 for theta), antisymmetric in ``i, j``.
    On a plane, :meth:`ShapePlane.contract` of it is the plane's total curvature (curl + bracket);
    of :func:`exterior_derivative` alone, the plane's height function (curl)."""
    alpha = np.asarray(alpha, float)
    return exterior_derivative(connection, alpha, step) + bracket_form(connection(alpha))


__all__ = ["ShapePlane", "coordinate_plane", "serpenoid_plane", "serpenoid_modes", "serpenoid_radius", "PlaneGait",
           "ProjectedGait", "plane_connection", "exterior_derivative", "bracket_form", "curvature_form"]
