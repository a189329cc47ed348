"""The scaffold vocabulary shared by every study: geometry, mesh, section, material keys.

Each key is a TOML key and, in kebab-case, a CLI flag (``pore_size_um`` <-> ``--pore-size-um``).
Defaults are the thesis' nominal case (Table 2.6): Kelvin cells, Ps = 150 um, t = 3 um,
7 cells per axis, Es = 5 MPa, nu = 0.3.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import Field, field_validator, model_validator

from pcslab.configmodel import ConfigModel
from pcslab.errors import InputError

Triple = tuple[float, float, float]
PORE_SIZE_DEFAULT_UM = 150.0
STRUT_THICKNESS_DEFAULT_UM = 3.0
SMALLEST_LENGTH_UM = 1e-3
INNER_DIAMETER_DEFAULT_UM = 1e-4  # thesis: 0.1 nm, a "pipe" that is a solid strut


class ScaffoldConfig(ConfigModel):
    """Geometry, mesh and material of a scaffold model."""

    #: keys of which a user gives one at most (:func:`pcslab.io.config.config_from_args`): the
    #: config itself tells only a value from its default, so an explicit 3 um with a density target
    #: had passed
    EXCLUSIVE_KEYS: ClassVar[tuple] = ((("strut_thickness_um", "relative_density_target"), "the strut thickness"),)

    cell: str = Field(
        "kelvin",
        description="unit cell: kelvin, cubic, or any registered with "
        "pcslab.geometry.unitcells.register_unit_cell; voronoi, a periodic Voronoi foam of "
        "Kelvin-sized cells (with regularity); laguerre, a periodic Laguerre foam of a pore-size "
        "distribution; imported (with lattice_file)",
    )
    pore_size_um: float = Field(PORE_SIZE_DEFAULT_UM, gt=0, le=1e6, description="pore size Ps (cell width), um")
    strut_length_um: float | None = Field(
        None, gt=0, le=1e6, description="Kelvin cell sized by strut length instead, um"
    )
    strut_thickness_um: float = Field(
        STRUT_THICKNESS_DEFAULT_UM,
        gt=0,
        le=1e6,
        description="strut diameter t, um (or relative_density_target instead)",
    )
    relative_density_target: float | None = Field(
        None,
        gt=0,
        lt=1,
        description="sets the strut diameter instead of strut_thickness_um: the one that gives "
        "this relative density rho*/rho_s on the lattice as built (a foam's own struts), by "
        "relative_density_definition; the summary reports it",
    )
    relative_density_definition: Literal["periodic", "exact", "eq13"] | None = Field(
        None,
        description="with relative_density_target: periodic (strut volume per period of the infinite "
        "lattice; the default, and exact's for an imported lattice), exact (strut volume over the lattice's own "
        "box) or eq13 (thesis Eq. 1.3, 8.19 (t/Ps)^2; Kelvin cells only)",
    )
    aspect_ratio: float = Field(1.0, gt=0, description="Kelvin width / height W/H")
    node_area_ratio: float = Field(
        1.0,
        gt=0,
        le=100,
        description="graded struts: section area at the nodes over "
        "mid-span, parabolic between, at the uniform strut's volume (1: uniform; needs "
        "divisions >= 3)",
    )
    cells: tuple[int, int, int] = Field((7, 7, 7), description="cells per axis: one integer or three")
    divisions: int = Field(1, ge=1, description="elements per strut")
    fine_divisions: int | None = Field(None, ge=1, description="elements per strut inside the fine zone")
    fine_zone: Literal["none", "box", "sphere"] = Field("none", description="refinement zone")
    fine_zone_center_um: Triple | None = Field(None, description="sphere centre, um (default: scaffold centre)")
    fine_zone_radius_um: float | None = Field(None, gt=0, description="sphere radius, um")
    fine_zone_lower_um: Triple | None = Field(None, description="box lower corner, um (default: 100 um in)")
    fine_zone_upper_um: Triple | None = Field(None, description="box upper corner, um (default: 100 um in)")
    strut_modulus_mpa: float = Field(5.0, gt=0, le=1e7, description="strut Young's modulus Es, MPa")
    poisson_ratio: float = Field(0.3, gt=-1.0, lt=0.5, description="strut Poisson's ratio")
    section: Literal["solid", "pipe"] = Field("solid", description="strut section")
    inner_diameter_um: float = Field(
        INNER_DIAMETER_DEFAULT_UM, ge=0, description="pipe inner diameter, um (thesis: 0.1 nm)"
    )
    beam: Literal["timoshenko", "euler-bernoulli"] = Field("timoshenko", description="beam theory")
    seed: int = Field(0, ge=0, description="random seed (and the voronoi foam's, from a stream of its own)")
    regularity: float | None = Field(
        None,
        gt=0,
        le=1,
        description="cell voronoi: regularity A of Zhu, Hobdell & "
        "Windle (2000), the minimum seed distance over the BCC one, in (0, 1]; near 0 "
        "Poisson seeds, 1 BCC seeds (the Kelvin lattice); random addition jams above "
        "about 0.83",
    )
    merge_fraction: float | None = Field(
        None,
        ge=0,
        lt=0.5,
        description="cell voronoi: struts shorter than this "
        "fraction of the mean are collapsed into one vertex [default: 0.01]",
    )
    pore_size_mean_um: float | None = Field(
        None,
        gt=0,
        le=1e6,
        description="cell laguerre: target mean equivalent "
        "pore diameter (of the sphere of a cell's volume), um; the box holds "
        "cells^3 Kelvin-sized cubes of this edge",
    )
    pore_size_sd_um: float | None = Field(
        None, gt=0, le=1e6, description="cell laguerre: target SD of the equivalent pore diameter, um"
    )
    pore_size_distribution: Literal["lognormal", "gamma"] | None = Field(
        None, description="cell laguerre: distribution of the equivalent pore diameters [default: lognormal]"
    )
    lattice_file: str | None = Field(
        None,
        description="cell imported: a strut graph written by pcslab import "
        "(its directory, or its nodes CSV with the struts CSV beside it) or a VTU/VTK "
        "of lines and polylines; makes the cell 'imported' when no cell is given",
    )

    @model_validator(mode="before")
    @classmethod
    def _imported_lattice_defaults(cls, data):
        # lattice_file without cell means cell "imported"; the file's mean strut diameter is the
        # default strut_thickness_um (filled in here, so a dumped config reads back the same), unless
        # relative_density_target sets it
        from pcslab.geometry.importers.config import config_defaults

        return config_defaults(data)

    @field_validator("pore_size_um", "strut_length_um", "strut_thickness_um", "pore_size_mean_um")
    @classmethod
    def _not_below_a_nanometre(cls, v):
        if v is not None and v < SMALLEST_LENGTH_UM:
            raise ValueError(f"{v} um is below 1 nm; lengths are in um")
        return v

    @field_validator("cell")
    @classmethod
    def _registered_cell(cls, v):
        from pcslab.geometry.lattice import cell_names

        if v not in cell_names():
            raise ValueError(f"unknown cell {v!r}; choose one of {cell_names()}")
        return v

    @field_validator("cells", mode="before")
    @classmethod
    def _cells(cls, v):
        from pcslab.geometry.lattice import as_cell_counts

        if isinstance(v, list) and len(v) == 1:
            v = v[0]
        try:
            return as_cell_counts(v)
        except InputError as e:
            raise ValueError(str(e)) from None

    @model_validator(mode="after")
    def _no_contradictions(self):
        # keys that would be silently ignored are refused (values, not "was it given", so that a
        # dumped and reloaded config validates the same)
        from pcslab.geometry.lattice import LATTICE_GENERATORS

        chosen = LATTICE_GENERATORS.get(self.cell)
        if chosen is not None:
            missing = [k for k in chosen.required if getattr(self, k) is None]
            if missing:
                raise ValueError(f"cell {self.cell!r} needs {', '.join(missing)}")
            if chosen.check is not None:
                chosen.check(self)
        own = set(chosen.keys) if chosen is not None else set()
        for name, generator in LATTICE_GENERATORS.items():
            stray = [
                f"{k} ({getattr(self, k)})" for k in generator.keys if k not in own and getattr(self, k) is not None
            ]
            if stray:
                raise ValueError(
                    f"{', '.join(stray)} {'is' if len(stray) == 1 else 'are'} for cell {name!r}, "
                    f"but the cell is {self.cell!r}"
                )
        if self.strut_length_um is not None and self.pore_size_um != PORE_SIZE_DEFAULT_UM:
            raise ValueError(
                f"give pore_size_um ({self.pore_size_um}) or strut_length_um ({self.strut_length_um}), "
                "not both: each sizes the cell"
            )
        zone_keys = {
            "sphere": ("fine_zone_center_um", "fine_zone_radius_um"),
            "box": ("fine_zone_lower_um", "fine_zone_upper_um"),
        }
        for kind, keys in zone_keys.items():
            given = [k for k in keys if getattr(self, k) is not None]
            if given and self.fine_zone != kind:
                raise ValueError(f"{', '.join(given)} describe a {kind} fine zone, but fine_zone is {self.fine_zone!r}")
        from pcslab.thickness import check_density_keys

        check_density_keys(self, STRUT_THICKNESS_DEFAULT_UM)
        # with relative_density_target the thickness is resolved on the lattice (build_section checks it)
        outer = self.strut_thickness_um if self.relative_density_target is None else float("inf")
        if self.section == "pipe" and not 0 < self.inner_diameter_um < outer:
            raise ValueError(
                f"a pipe section needs 0 < inner_diameter_um < strut_thickness_um, got "
                f"{self.inner_diameter_um} and {self.strut_thickness_um}"
            )
        if self.section == "solid" and self.inner_diameter_um != INNER_DIAMETER_DEFAULT_UM:
            raise ValueError(f"inner_diameter_um {self.inner_diameter_um} is for section 'pipe'; the section is solid")
        return self

    @model_validator(mode="after")
    def _fine_box_corners_ordered(self):
        lower, upper = self.fine_zone_lower_um, self.fine_zone_upper_um
        if lower is not None and upper is not None:
            bad = [a for a, lo, hi in zip("xyz", lower, upper) if not lo < hi]
            if bad:
                raise ValueError(
                    f"fine_zone_lower_um {list(lower)} must lie below fine_zone_upper_um {list(upper)} "
                    f"on every axis (not on {', '.join(bad)})"
                )
        return self


class SolverKey(ConfigModel):
    """The linear solver, by name (every command that solves has it)."""

    solver: str = Field(
        "auto",
        description="linear solver: auto (a factorisation, or the iterative solver where "
        "that is predicted faster or alone fits in memory), direct (the best factorisation here), "
        "pardiso, cholmod, splu, amg (iterative: CG with smoothed-aggregation multigrid) or petsc "
        "(CG with PETSc's GAMG, distributed over the ranks of mpiexec)",
    )

    @field_validator("solver")
    @classmethod
    def _registered_solver(cls, v):
        from pcslab.fem.linalg import BACKENDS

        if v not in ("auto", "direct", *BACKENDS):
            raise ValueError(f"unknown solver {v!r}; choose one of {['auto', 'direct', *BACKENDS]}")
        return v


class AnalysisKeys(SolverKey):
    """The analysis: the same keys, with one meaning, in every study."""

    formulation: Literal["linear", "corotational"] = Field(
        "linear", description="linear (small displacements, the thesis) or corotational (large displacements)"
    )
    material: Literal["linear-elastic", "neo-hookean"] = Field(
        "linear-elastic", description="strut material law (neo-hookean: thesis Eq. 2.1-2.3, needs corotational)"
    )

    @model_validator(mode="after")
    def _material_needs_large_displacements(self):
        if self.material == "neo-hookean" and self.formulation != "corotational":
            raise ValueError(
                "material 'neo-hookean' needs formulation 'corotational' (a linear analysis has no "
                "finite strain for the law to act on)"
            )
        if self.solver in ("amg", "petsc") and self.formulation != "linear":
            raise ValueError(
                f"solver {self.solver!r} solves the symmetric systems of a linear analysis; large "
                "displacements factorise their tangents directly (solver auto)"
            )
        return self


class AnalysisConfig(AnalysisKeys, ScaffoldConfig):
    """Scaffold keys plus the analysis keys."""


def build_lattice(cfg: ScaffoldConfig):
    """The lattice of ``cfg``; refused, before anything is allocated, if its mesh would not fit.
    A ``relative_density_target`` is resolved on it into a strut thickness, kept in its facts
    (:mod:`pcslab.thickness`)."""
    from pcslab.thickness import resolve

    return resolve(cfg, _generated_lattice(cfg))


def _generated_lattice(cfg: ScaffoldConfig):
    from pcslab.geometry.lattice import LATTICE_GENERATORS, kelvin_lattice_from_strut_length, lattice
    from pcslab.sizing import require_config_fits

    require_config_fits(cfg, what="the lattice", hint="fewer cells per axis or fewer divisions per strut")
    if cfg.cell in LATTICE_GENERATORS:
        return LATTICE_GENERATORS[cfg.cell].build(cfg)

    if cfg.strut_length_um is not None:
        if cfg.cell != "kelvin":
            raise InputError("strut_length_um sizes the kelvin cell only; give pore_size_um for cubic cells")
        return kelvin_lattice_from_strut_length(cfg.strut_length_um, cfg.cells, cfg.aspect_ratio)
    return lattice(cfg.cell, cfg.pore_size_um, cfg.cells, cfg.aspect_ratio)


def config_pitch(cfg: ScaffoldConfig):
    """The box ``(3,)`` um of one cell of ``cfg``'s lattice: a unit cell's pitch, a foam's nominal
    cell (sized by its generator's ``size_key``)."""
    import numpy as np

    from pcslab.geometry.lattice import LATTICE_GENERATORS, cell_pitch
    from pcslab.geometry.unitcells import kelvin_cell_from_strut_length

    if cfg.strut_length_um is not None:
        return np.asarray(kelvin_cell_from_strut_length(cfg.strut_length_um, cfg.aspect_ratio).pitch, float)
    generator = LATTICE_GENERATORS.get(cfg.cell)
    size = getattr(cfg, generator.size_key) if generator is not None else cfg.pore_size_um
    return cell_pitch(cfg.cell, size, cfg.aspect_ratio)


def fine_zone(cfg: ScaffoldConfig, lattice, auto_zone=None):
    """The refinement zone of ``cfg`` placed in ``lattice`` (None for ``fine_zone = "none"``);
    ``"auto"`` (cell studies) is ``auto_zone``, the zone the study derives (its cells' box)."""
    from pcslab.mesh import BoxZone, SphereZone

    if cfg.fine_zone == "auto":
        if auto_zone is None:
            raise InputError(
                "fine_zone 'auto' is the zone a cell study derives from its cell spaces; give "
                "'box', 'sphere' or 'none' here"
            )
        return auto_zone
    size = lattice.size_um
    if cfg.fine_zone == "sphere":
        center = cfg.fine_zone_center_um or tuple(size / 2)
        radius = cfg.fine_zone_radius_um or float(size.min() / 2)
        return SphereZone(tuple(center), radius)
    if cfg.fine_zone == "box":
        margin = min(100.0, float(size.min()) / 4)  # thesis Appendix A.5: 100 um in from each face
        lower = cfg.fine_zone_lower_um or tuple(lattice.bounds_um[0] + margin)
        upper = cfg.fine_zone_upper_um or tuple(lattice.bounds_um[1] - margin)
        if not all(a < b for a, b in zip(lower, upper, strict=True)):
            given = [k for k in ("fine_zone_lower_um", "fine_zone_upper_um") if getattr(cfg, k)]
            rest = (
                f" ({', '.join(given)} given; the other corner {margin:g} um in from the scaffold's faces)"
                if len(given) == 1
                else ""
            )
            raise InputError(
                f"fine_zone_lower_um {[round(float(x), 4) for x in lower]} must lie below fine_zone_upper_um "
                f"{[round(float(x), 4) for x in upper]} on every axis{rest}"
            )
        return BoxZone(tuple(lower), tuple(upper))
    return None


def build_mesh(cfg: ScaffoldConfig, lattice=None, auto_zone=None):
    """The beam mesh of ``cfg`` (on ``lattice`` if given), refined in its fine zone."""
    from pcslab.mesh import mesh_lattice

    lattice = build_lattice(cfg) if lattice is None else lattice
    zone = fine_zone(cfg, lattice, auto_zone)
    fine = cfg.fine_divisions if zone is not None else None
    if zone is not None and fine is None:
        raise InputError(f"fine_zone {cfg.fine_zone!r} needs fine_divisions")
    return mesh_lattice(lattice, cfg.divisions, fine, zone)


def build_section(cfg: ScaffoldConfig, lattice=None):
    """The strut section of ``cfg`` (on ``lattice``, which a ``relative_density_target`` needs)."""
    from pcslab.model.sections import CircularSection
    from pcslab.thickness import strut_thickness

    t = strut_thickness(cfg, lattice)
    inner = cfg.inner_diameter_um if cfg.section == "pipe" else 0.0
    if cfg.section == "pipe" and not inner > 0:
        raise InputError(f"a pipe section needs inner_diameter_um > 0, got {inner}")
    if inner >= t:
        target = cfg.relative_density_target
        given = "" if target is None else f" (from relative_density_target {target})"
        raise InputError(f"inner_diameter_um {inner} must be smaller than strut_thickness_um {t:.6g}{given}")
    return CircularSection(t, inner)


def build_material(cfg: ScaffoldConfig):
    """The strut material of ``cfg``: its ``material`` key (an analysis config), else linear elastic."""
    from pcslab.model.hyperelastic import NeoHookean
    from pcslab.model.materials import LinearElastic

    law = NeoHookean if getattr(cfg, "material", "linear-elastic") == "neo-hookean" else LinearElastic
    return law(cfg.strut_modulus_mpa, cfg.poisson_ratio)


def build_model(cfg: ScaffoldConfig, mesh=None):
    """The :class:`~pcslab.model.model.Model` that ``cfg`` describes: its section, material and beam
    theory on ``mesh`` (built from ``cfg`` where not given)."""
    from pcslab.model.model import Model

    mesh = build_mesh(cfg) if mesh is None else mesh
    return Model(
        mesh, build_section(cfg, mesh.lattice), build_material(cfg), beam=cfg.beam, node_area_ratio=cfg.node_area_ratio
    )
