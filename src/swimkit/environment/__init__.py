"""Force terms beyond the medium (tows, tethers, pillar contact), as generalised forces, and the
pillar layouts."""

from .contact import PillarContact
from .pillars import PillarLayout, hex_lattice, paper_row, random_field, read_csv, square_lattice
from .terms import CompiledTerm, ForceTerm, Tether, WorldForce, pack_terms

__all__ = ["ForceTerm", "CompiledTerm", "WorldForce", "Tether", "pack_terms", "PillarContact", "PillarLayout",
           "paper_row", "square_lattice", "hex_lattice", "random_field", "read_csv"]
