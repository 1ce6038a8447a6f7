"""Force terms beyond the medium (tows, tethers; obstacles next), as generalised forces."""

from .terms import CompiledTerm, ForceTerm, Tether, WorldForce, pack_terms

__all__ = ["ForceTerm", "CompiledTerm", "WorldForce", "Tether", "pack_terms"]
