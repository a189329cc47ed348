"""pcslab: in silico mechanobiology of porous collagen scaffolds.

Scaffold lattices of cubic or Kelvin cells, 3D shear-deformable beam finite elements, and the
studies built on them. Units inside are um, uN and MPa (so a stiffness in uN/um is N/m).

    import pcslab as pl
    lattice = pl.kelvin_lattice(pore_size_um=150, cells=7)
    mesh = pl.mesh_lattice(lattice, divisions=10)
    model = pl.Model(mesh, pl.CircularSection(3.0), pl.LinearElastic(E_MPa=5.0, nu=0.3))

Names are imported lazily, so ``import pcslab`` (and the CLI) start fast.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "pcslab.geometry.unitcells": [
        "UnitCell",
        "cubic_cell",
        "kelvin_cell",
        "kelvin_cell_from_strut_length",
        "unit_cell",
    ],
    "pcslab.geometry.lattice": [
        "Lattice",
        "crop",
        "cubic_lattice",
        "custom_lattice",
        "kelvin_lattice",
        "kelvin_lattice_from_strut_length",
        "lattice",
        "tile",
    ],
    "pcslab.geometry.voronoi": ["voronoi_lattice"],
    "pcslab.geometry.importers": ["read_lattice", "voxelise", "write_lattice"],
    "pcslab.geometry.laguerre": ["laguerre_foam", "laguerre_lattice"],
    "pcslab.geometry.density": [
        "density_summary",
        "periodic_relative_density",
        "porosity_percent",
        "relative_density",
        "relative_density_eq13",
        "thickness_for_porosity",
        "thickness_for_relative_density",
    ],
    "pcslab.geometry.select": ["face", "in_box", "in_sphere", "on_plane", "where"],
    "pcslab.mesh": ["BeamMesh", "BoxZone", "SphereZone", "mesh_lattice"],
    "pcslab.model.sections": ["CircularSection", "pipe_section", "solid_section"],
    "pcslab.model.materials": ["LinearElastic"],
    "pcslab.model.model": ["Model"],
    "pcslab.fem.constraints": ["Constraints", "Loads"],
    "pcslab.fem.linear": ["LinearSystem", "solve_linear"],
    "pcslab.fem.solution": ["Solution"],
    "pcslab.fem.assembly": ["stiffness_matrix"],
    "pcslab.fem.symmetry": ["plane_nodes", "symmetry_section_factor"],
    "pcslab.fem.buckling": ["linear_buckling"],
    "pcslab.fem.nonlinear": ["CorotationalProblem"],
    "pcslab.model.hyperelastic": ["NeoHookean"],
    "pcslab.errors": ["InputError", "ModelError"],
    "pcslab.scaffold": ["ScaffoldConfig", "build_lattice", "build_mesh", "build_model"],
    "pcslab.studies.compression": ["CompressionConfig", "CompressionResult", "compression"],
    "pcslab.studies.periodic": ["PeriodicCell", "periodic_properties"],
    "pcslab.studies.size_effect": ["size_effect"],
    "pcslab.studies.periodic_buckling": ["periodic_buckling"],
    "pcslab.studies.calibrate": ["CalibrationConfig", "calibrate"],
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_WHERE) + ["io", "reference"]  # noqa: PLE0605 - the lazy exports, listed once in _EXPORTS


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
        globals()[name] = value
        return value
    if name in ("io", "reference"):
        return importlib.import_module(f"pcslab.{name}")
    raise AttributeError(f"module 'pcslab' has no attribute {name!r}")


def __dir__():
    return __all__
