"""Scaffold geometry: unit cells, lattices, densities and node selections."""

from pcslab.geometry.density import (
    density_summary,
    periodic_relative_density,
    porosity_percent,
    relative_density,
    relative_density_eq13,
    thickness_for_porosity,
    thickness_for_relative_density,
)
from pcslab.geometry.importers import read_lattice, write_lattice  # registers cell "imported"
from pcslab.geometry.laguerre import laguerre_lattice  # registers cell "laguerre"
from pcslab.geometry.lattice import (
    Lattice,
    cubic_lattice,
    kelvin_lattice,
    kelvin_lattice_from_strut_length,
    lattice,
    tile,
)
from pcslab.geometry.select import face, in_box, in_sphere, on_plane, where
from pcslab.geometry.unitcells import UnitCell, cubic_cell, kelvin_cell, kelvin_cell_from_strut_length, unit_cell
from pcslab.geometry.voronoi import voronoi_lattice  # registers cell "voronoi"

__all__ = [
    "Lattice",
    "UnitCell",
    "cubic_cell",
    "cubic_lattice",
    "density_summary",
    "face",
    "in_box",
    "in_sphere",
    "kelvin_cell",
    "kelvin_cell_from_strut_length",
    "kelvin_lattice",
    "kelvin_lattice_from_strut_length",
    "laguerre_lattice",
    "lattice",
    "on_plane",
    "periodic_relative_density",
    "porosity_percent",
    "read_lattice",
    "relative_density",
    "relative_density_eq13",
    "thickness_for_porosity",
    "thickness_for_relative_density",
    "tile",
    "unit_cell",
    "voronoi_lattice",
    "where",
    "write_lattice",
]
