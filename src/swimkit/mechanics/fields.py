"""Connection and height-function fields on a square shape grid, with netCDF save and load.

The grid is ``n x n`` points over ``[-half_range, half_range]^2`` rad (``alpha_1`` along the
first axis). Curl derivatives are second-order central differences on the grid
(``numpy.gradient`` with second-order one-sided edges). Height functions are stored in SI
(m/rad^2; rad/rad^2 for theta) and, for the translational rows, also in BL/rad^2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..geometry.body import Body
from ..media.base import Medium
from ..provenance import provenance
from ..validation import check_int, check_positive
from .connection import Connection, local_connection
from .height import lie_bracket

ROWS = ("x", "y", "theta")


@dataclass(frozen=True)
class ShapeGrid:
    """A square grid of ``n`` x ``n`` shapes over ``[-half_range, half_range]^2`` rad."""

    n: int = 101
    half_range: float = np.pi / 2

    def __post_init__(self) -> None:
        check_int("grid", self.n, 3, 2001)
        check_positive("range", self.half_range, "rad")

    @property
    def axis(self) -> np.ndarray:
        """Grid coordinates along each joint, rad."""
        return np.linspace(-self.half_range, self.half_range, self.n)

    def points(self) -> np.ndarray:
        """All grid shapes, (n, n, 2), ``[i, j] = (axis[i], axis[j])``."""
        a1, a2 = np.meshgrid(self.axis, self.axis, indexing="ij")
        return np.stack([a1, a2], axis=-1)


@dataclass(frozen=True)
class ConnectionField:
    """Local connection and height functions on a :class:`ShapeGrid`.

    Attributes
    ----------
    axis : array (n,)
        Grid coordinates, rad.
    connection : array (n, n, 3, 2)
        ``A``; rows x, y (m/rad), theta (rad/rad).
    curl : array (n, n, 3)
        Height functions ``dA`` (m/rad^2, rad/rad^2).
    bracket : array (n, n, 3)
        Local Lie bracket ``[A_1, A_2]``.
    nonlinearity : array (n, n)
        Relative distance of the true map from linear (0 for viscous media).
    body_length : float
        m.
    provenance : dict
        Parameters (body, medium, grid, frame), swimkit version (no time stamp).
    """

    axis: np.ndarray
    connection: np.ndarray
    curl: np.ndarray
    bracket: np.ndarray
    nonlinearity: np.ndarray
    body_length: float
    provenance: dict = field(default_factory=dict)

    @property
    def total_curvature(self) -> np.ndarray:
        """``curl + bracket`` (n, n, 3)."""
        return self.curl + self.bracket

    def to_dataset(self):
        """An :class:`xarray.Dataset` with dimensions, units and provenance attributes."""
        import json

        import xarray as xr

        deg = np.degrees(self.axis)
        coords = {"alpha1": ("alpha1", self.axis, {"units": "rad", "long_name": "joint 1 angle"}),
                  "alpha2": ("alpha2", self.axis, {"units": "rad", "long_name": "joint 2 angle"}),
                  "row": ("row", list(ROWS), {"long_name": "body-velocity component"}),
                  "joint": ("joint", [1, 2], {"long_name": "shape-velocity component"}),
                  "alpha1_deg": ("alpha1", deg, {"units": "degree"}),
                  "alpha2_deg": ("alpha2", deg, {"units": "degree"})}
        bl = self.body_length
        data = {
            "connection": (("alpha1", "alpha2", "row", "joint"), self.connection,
                           {"units": "m/rad (x, y); rad/rad (theta)",
                            "long_name": "local connection A, xi = A alpha_dot"}),
            "curl": (("alpha1", "alpha2", "row"), self.curl,
                     {"units": "m/rad^2 (x, y); rad/rad^2 (theta)", "long_name": "height function dA (curl)"}),
            "bracket": (("alpha1", "alpha2", "row"), self.bracket,
                        {"units": "m/rad^2 (x, y); 0 (theta)", "long_name": "local Lie bracket [A1, A2]"}),
            "height_x_bl": (("alpha1", "alpha2"), self.curl[..., 0] / bl,
                            {"units": "BL/rad^2", "long_name": "forward height function"}),
            "total_curvature_x_bl": (("alpha1", "alpha2"), self.total_curvature[..., 0] / bl,
                                     {"units": "BL/rad^2", "long_name": "forward total curvature"}),
            "nonlinearity": (("alpha1", "alpha2"), self.nonlinearity,
                             {"units": "1", "long_name": "relative distance of xi(alpha_dot) from linear"}),
        }
        attrs = {"body_length_m": bl, "frame": str(self.provenance.get("parameters", {}).get("frame", "unknown")),
                 "conventions": "xi = A(alpha) alpha_dot; curl = dA2/dalpha1 - dA1/dalpha2",
                 "provenance_json": json.dumps(self.provenance)}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_netcdf(self, path: str) -> None:
        """Write the field as netCDF-4 (h5netcdf engine)."""
        self.to_dataset().to_netcdf(path, engine="h5netcdf")

    @classmethod
    def from_netcdf(cls, path: str) -> "ConnectionField":
        """Read a field written by :meth:`to_netcdf`."""
        import xarray as xr

        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return cls.from_dataset(ds.load())

    @classmethod
    def from_dataset(cls, ds) -> "ConnectionField":
        """The field of a :meth:`to_dataset` dataset."""
        import json

        return cls(axis=ds["alpha1"].values, connection=ds["connection"].values, curl=ds["curl"].values,
                   bracket=ds["bracket"].values, nonlinearity=ds["nonlinearity"].values,
                   body_length=float(ds.attrs["body_length_m"]),
                   provenance=json.loads(ds.attrs.get("provenance_json", "{}")))

    def plot(self, kind: str = "height", ax=None, **kwargs):
        """Draw the field: ``kind="height"`` (the forward height function, BL/rad^2 x100;
        :func:`swimkit.plotting.fields.plot_height`), ``"total_curvature"``, or one row of the
        connection, ``"x"``, ``"y"``, ``"theta"`` (:func:`~swimkit.plotting.fields.plot_connection`).
        A new pyplot-free figure when ``ax`` is None; returns the artists (a list)."""
        from ..plotting.fields import plot_connection, plot_height

        if kind in ("height", "total_curvature"):
            return plot_height(self, ax=ax, quantity="curl" if kind == "height" else kind, **kwargs)
        if kind in ROWS:
            return [plot_connection(self, kind, ax=ax, **kwargs)]
        raise InputError(f"kind must be one of {['height', 'total_curvature', *ROWS]}, got {kind!r}")

    def interpolator(self, quantity: str = "curl"):
        """``alpha (..., 2) -> values (..., 3)`` by bicubic splines of ``curl``, ``total_curvature``
        or ``bracket`` on the grid (for area integrals of gaits inside the grid): the interpolating
        tensor-product cubic spline with not-a-knot ends (the spline of
        ``scipy.interpolate.RectBivariateSpline`` with ``s = 0``, here in numpy: no scipy import)."""
        data = {"curl": self.curl, "total_curvature": self.total_curvature, "bracket": self.bracket}
        if quantity not in data:
            raise InputError(f"quantity must be one of {sorted(data)}, got {quantity!r}")
        spline = _BicubicSpline(self.axis, data[quantity])
        lo, hi = self.axis[0], self.axis[-1]

        def evaluate(alpha: np.ndarray) -> np.ndarray:
            alpha = np.asarray(alpha, float)
            if np.any(alpha < lo - 1e-12) or np.any(alpha > hi + 1e-12):
                raise InputError(f"gait leaves the grid of the field (peak |alpha| {np.max(np.abs(alpha)):.4g} rad, "
                                 f"grid +-{hi:.4g} rad); compute the field on a larger ShapeGrid (half_range)")
            return spline(alpha[..., 0], alpha[..., 1])

        return evaluate


def _not_a_knot_second_derivatives(x: np.ndarray) -> np.ndarray:
    """``S`` (n, n) with ``y'' = S y`` at the nodes ``x`` (n >= 4) of the interpolating cubic spline
    of values ``y`` with not-a-knot ends (third derivative continuous at ``x[1]`` and ``x[-2]``)."""
    n = x.size
    h = np.diff(x)
    A = np.zeros((n, n))
    B = np.zeros((n, n))
    A[0, :3] = -h[1], h[0] + h[1], -h[0]
    A[-1, -3:] = -h[-1], h[-2] + h[-1], -h[-2]
    for i in range(1, n - 1):
        A[i, i - 1:i + 2] = h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]
        B[i, i - 1:i + 2] = 6.0 / h[i - 1], -6.0 / h[i - 1] - 6.0 / h[i], 6.0 / h[i]
    return np.linalg.solve(A, B)


class _BicubicSpline:
    """The interpolating tensor-product cubic spline with not-a-knot ends of ``values`` (n, n, ...)
    on the square grid ``axis`` (n,): on a cell, ``f = sum_(p, q) [a_p a_q V + c_p a_q V_xx +
    a_p c_q V_yy + c_p c_q V_xxyy]`` over its corners, with the cubic spline weights ``a = (1 - t,
    t)``, ``c = ((a^3 - a) h^2 / 6)`` and the nodal second derivatives ``V_xx = S V``, ``V_yy = V
    S^T``, ``V_xxyy = S V S^T`` of :func:`_not_a_knot_second_derivatives`. On grids of 3 points
    (where it is not defined) scipy's ``RectBivariateSpline`` raises as before."""

    def __init__(self, axis: np.ndarray, values: np.ndarray) -> None:
        self.axis = np.asarray(axis, float)
        if self.axis.size < 4:
            from scipy.interpolate import RectBivariateSpline

            RectBivariateSpline(self.axis, self.axis, values[..., 0])  # raises: too few points
        S = _not_a_knot_second_derivatives(self.axis)
        V = np.asarray(values, float)
        Vxx = np.einsum("ik,kj...->ij...", S, V)
        self.tables = (V, Vxx, np.einsum("jl,il...->ij...", S, V), np.einsum("jl,il...->ij...", S, Vxx))

    def _weights(self, x: np.ndarray):
        ax = self.axis
        i = np.clip(np.searchsorted(ax, x, side="right") - 1, 0, ax.size - 2)
        h = ax[i + 1] - ax[i]
        b = (x - ax[i]) / h
        a = 1.0 - b
        return i, (a, b), ((a ** 3 - a) * h * h / 6.0, (b ** 3 - b) * h * h / 6.0)

    def __call__(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        i, ax_, cx = self._weights(x)
        j, ay, cy = self._weights(y)
        V, Vxx, Vyy, Vxxyy = self.tables
        out = 0.0
        for p in (0, 1):
            for q in (0, 1):
                ii, jj = i + p, j + q
                out = out + ((ax_[p] * ay[q])[..., None] * V[ii, jj] + (cx[p] * ay[q])[..., None] * Vxx[ii, jj]
                             + (ax_[p] * cy[q])[..., None] * Vyy[ii, jj] + (cx[p] * cy[q])[..., None] * Vxxyy[ii, jj])
        return out


#: Grid rows per block when :func:`compute_field` reports progress.
PROGRESS_ROWS = 64


def compute_field(body: Body, medium: Medium, grid: ShapeGrid, progress=None, **connection_kwargs) -> ConnectionField:
    """Connection, curl, bracket and nonlinearity of ``body`` in ``medium`` on ``grid``.

    ``progress(rows_done, rows)``, if given, is called as blocks of grid rows are done (the grid
    is then computed in blocks of :data:`PROGRESS_ROWS` rows; results agree with one call to the
    solver tolerance, the warm starts of the blocks' first rows being different).
    """
    if body.n_joints != 2:
        raise InputError(f"shape-space fields need a body with 2 joints, got {body.n_joints}")
    points = grid.points()
    if progress is None:
        conn = local_connection(body, medium, points, **connection_kwargs)
    else:
        n = points.shape[0]
        A = np.empty(points.shape[:2] + (3, 2))
        nonlin = np.empty(points.shape[:2])
        progress(0, n)
        for start in range(0, n, PROGRESS_ROWS):
            rows = slice(start, min(start + PROGRESS_ROWS, n))
            part = local_connection(body, medium, points[rows], **connection_kwargs)
            A[rows], nonlin[rows] = part.matrix, part.nonlinearity
            progress(rows.stop, n)
        conn = Connection(A, nonlin)
    A = conn.matrix
    h = grid.axis[1] - grid.axis[0]
    dA2_d1 = np.gradient(A[..., :, 1], h, axis=0, edge_order=2)
    dA1_d2 = np.gradient(A[..., :, 0], h, axis=1, edge_order=2)
    record = provenance(body=body, medium=medium, grid=grid, frame=body.frame, **connection_kwargs)
    return ConnectionField(axis=grid.axis, connection=A, curl=dA2_d1 - dA1_d2, bracket=lie_bracket(A),
                           nonlinearity=conn.nonlinearity, body_length=body.body_length, provenance=record)
