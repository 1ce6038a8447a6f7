"""Geometry: the Lie group SE(2) (:mod:`swimkit.geometry.se2`) and the planar link chain
(:class:`Body`, :class:`BodyGeometry`)."""

from . import se2
from .body import Body, BodyGeometry

__all__ = ["se2", "Body", "BodyGeometry"]
