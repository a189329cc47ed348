"""Unconfined compression between rigid plates (thesis section 2.5): the study and its curve.

The specimens and plates are :mod:`pcslab.studies.specimens` (``full``, ``eighth``) or the
infinite lattice (``periodic``, :mod:`pcslab.studies.periodic`); a linear curve is one
factorisation and every strain level in one solve, a large-strain one is
:func:`pcslab.studies.crush.crush`; the curve's landmarks are :mod:`pcslab.studies.curves`.
Eq. 2.4-2.5: ``stress = plate force / A`` with A the plate area of the model compressed,
``strain = plate displacement / height`` of that model; the plate force counts the contact forces.
"""

from __future__ import annotations

import logging
import numbers
from dataclasses import replace
from typing import Literal

import numpy as np
from pydantic import Field, PrivateAttr, model_validator

from pcslab.configmodel import ConfigModel
from pcslab.errors import InputError
from pcslab.fem.linear import linear_system
from pcslab.geometry.select import AXES
from pcslab.model.model import Model
from pcslab.scaffold import AnalysisConfig, AnalysisKeys
from pcslab.studies.curves import CompressionResult, initial_modulus
from pcslab.studies.discs import DISC_SPECIMENS, disc_specimen
from pcslab.studies.specimens import (  # noqa: F401
    PLATES,
    SPECIMENS,
    Specimen,
    eighth_specimen,
    full_specimen,
    lateral_strain,
    plate_contacts,
    plate_supports,
)

log = logging.getLogger(__name__)


#: beta of the viscous stabilisation through snap-throughs (``CorotationalProblem.newton``): the
#: smooth response is changed by about 0.3 beta relative where it acts (tests), and the 10^3
#: corner dissipates about 2 % of the plate's work through it (docs/validation.md)
DEFAULT_STABILISATION = 1e-3


#: a corotational compression beyond this strain takes strut-strut contact unless told otherwise:
#: struts of the thesis' Kelvin corner first touch at about 0.6 (docs/validation.md)
CONTACT_FROM_STRAIN = 0.5


class StrainPathKeys(ConfigModel):
    """How the plate is driven and the struts followed (large-strain keys act only there)."""

    steps: int = Field(
        10,
        ge=1,
        le=100_000,
        description="linear: strain steps; corotational: sets the adaptive steps (each at "
        "most 4/steps of the strain, cut where Newton fails), so the count taken differs",
    )
    axis: Literal["x", "y", "z"] = Field("y", description="loading direction")
    imperfection_um: float = Field(0.0, ge=0, description="random vertex perturbation (corotational), um")
    snapshot_every: int = Field(0, ge=0, description="write a VTU of the deformed lattice every N steps (0: none)")
    stabilisation: float = Field(
        DEFAULT_STABILISATION,
        ge=0,
        lt=0.1,
        description="viscous stabilisation beta where a static step fails (corotational; 0: none)",
    )
    arc_length: bool = Field(
        False, description="drive the plate by the arc-length method, following snap-backs (corotational)"
    )
    plate_contact: bool = Field(
        True, description="keep the nodes from passing the plates' planes (corotational; penalty contact)"
    )
    contact: bool | None = Field(
        None,
        description="strut-strut contact (corotational): struts touch instead of passing through each "
        f"other; default: on past {CONTACT_FROM_STRAIN:g} strain",
    )
    contact_penalty_factor: float | None = Field(
        None,
        gt=0,
        le=1e8,
        description="strut contact penalty over the stiffest element's E A / L (default 1e3, as the plates')",
    )
    strut_friction: float = Field(
        0.0,
        ge=0,
        le=10,
        description="Coulomb's friction coefficient between touching struts (with contact; 0: frictionless)",
    )


#: the large-strain keys, each with the value that means "not used"
LARGE_STRAIN_ONLY = (
    ("imperfection_um", 0.0),
    ("snapshot_every", 0),
    ("stabilisation", DEFAULT_STABILISATION),
    ("arc_length", False),
    ("plate_contact", True),
    ("contact", None),
    ("contact_penalty_factor", None),
    ("strut_friction", 0.0),
)


def _refuse_ignored_keys(keys) -> None:
    """A linear run would ignore the large-strain keys: refuse them, named."""
    if keys.formulation == "linear":
        # unset (None) or off (False: --no-contact) is what a linear run does anyway
        ignored = [
            k for k, off in LARGE_STRAIN_ONLY if getattr(keys, k) not in (off, *((False,) if off is None else ()))
        ]
        if ignored:
            given = ", ".join(f"{k} {getattr(keys, k)!r}" for k in ignored)
            raise ValueError(
                f"{given} {'acts' if len(ignored) == 1 else 'act'} in large displacements only (formulation "
                f"'linear'); add formulation 'corotational' or leave {'it' if len(ignored) == 1 else 'them'} out"
            )


class SpecimenKeys(ConfigModel):
    """A disc specimen's size and a friction plate's coefficient (used by those only)."""

    diameter_mm: float | None = Field(None, gt=0, le=1000, description="disc diameter (specimen disc, disc-full), mm")
    thickness_mm: float | None = Field(
        None, gt=0, le=1000, description="disc thickness (specimen disc, disc-full), mm; rounded to whole cells"
    )
    friction_coefficient: float | None = Field(
        None, ge=0, le=1e6, description="Coulomb coefficient of the plates (plate friction)"
    )


def _refuse_misplaced_specimen_keys(keys, specimen: str, plate: str) -> None:
    disc = specimen in DISC_SPECIMENS
    missing = [k for k in ("diameter_mm", "thickness_mm") if disc and getattr(keys, k) is None]
    if missing:
        raise InputError(
            f"specimen {specimen!r} needs {' and '.join(missing)} (Harley's discs: diameter_mm 20, thickness_mm 3.4)"
        )
    stray = [k for k in ("diameter_mm", "thickness_mm") if not disc and getattr(keys, k) is not None]
    if stray:
        verb = "size" if len(stray) > 1 else "sizes"
        raise InputError(
            f"{' and '.join(f'{k} {getattr(keys, k):g}' for k in stray)} {verb} a disc; add specimen 'disc' or "
            f"'disc-full' or leave {'them' if len(stray) > 1 else 'it'} out"
        )
    if plate == "friction" and keys.friction_coefficient is None:
        raise InputError("plate 'friction' needs friction_coefficient (Coulomb's mu >= 0)")
    if plate != "friction" and keys.friction_coefficient is not None:
        raise InputError(f"friction_coefficient acts on plate 'friction' only, not {plate!r}")
    if plate == "friction" and keys.formulation != "linear":
        raise InputError(
            "plate 'friction' (Coulomb) is solved in linear analyses; in large displacements use "
            "plate 'rough' or 'frictionless'"
        )


class CompressionOptions(SpecimenKeys, StrainPathKeys, AnalysisKeys):
    """The options of :func:`compression` beyond the specimen, the plate and the strain."""

    seed: int = Field(0, ge=0, description="seed of the imperfection")

    @model_validator(mode="after")
    def _no_ignored_options(self):
        _refuse_ignored_keys(self)
        return self


#: large strain without these stops early: the thesis' geometry with 1 element per strut and a
#: perfect lattice stops at 0.60 strain of 0.8 (10^3 corner, neo-Hookean; issue 16), since a one-element
#: strut cannot bow and a perfect lattice meets its bifurcations head on (docs/benchmarks.md)
LARGE_STRAIN_DIVISIONS = 2
#: the default imperfection over the pore size: 0.5 um at the thesis' Ps = 110 um (docs/benchmarks.md's crush)
LARGE_STRAIN_IMPERFECTION_PER_PORE = 0.5 / 110.0
#: initial steps of a corotational run (docs/benchmarks.md's crush)
LARGE_STRAIN_STEPS = 80


class CompressionConfig(SpecimenKeys, StrainPathKeys, AnalysisConfig):
    """Scaffold keys plus the compression test's own."""

    _large_strain_defaults: dict = PrivateAttr(default_factory=dict)

    @model_validator(mode="after")
    def _choose_large_strain_defaults(self):
        """Corotational runs take, where the user gave none, 2 elements per strut, a seeded imperfection of
        Ps / 220 (tiled cells only: foams have their own irregularity; not on discs, which take none yet)
        and 80 initial steps; what was chosen is in :attr:`large_strain_defaults` and the summary. The
        defaults are chosen when the config is validated: ``model_copy(update=...)`` keeps them as
        they were (as pydantic keeps every value there)."""
        if self.formulation != "corotational":
            return self
        given, chosen = self.model_fields_set, {}
        from pcslab.model.model import GRADED_DIVISIONS

        # graded struts need more elements than bowing does
        wanted = (
            LARGE_STRAIN_DIVISIONS if self.node_area_ratio == 1.0 else max(LARGE_STRAIN_DIVISIONS, GRADED_DIVISIONS)
        )
        if "divisions" not in given and self.divisions < wanted:
            chosen["divisions"] = wanted
        tiled = self.cell in ("kelvin", "cubic") and getattr(self, "lattice_file", None) is None
        disc = self.specimen in DISC_SPECIMENS  # a disc takes no imperfection yet (make_specimen)
        if "imperfection_um" not in given and self.imperfection_um == 0.0 and tiled and not disc:
            chosen["imperfection_um"] = round(LARGE_STRAIN_IMPERFECTION_PER_PORE * self.pore_size_um, 4)
        if "steps" not in given:
            chosen["steps"] = LARGE_STRAIN_STEPS
        if self.contact is None:
            chosen["contact"] = self.strain > CONTACT_FROM_STRAIN
        if self.strut_friction > 0 and not chosen.get("contact", self.contact):
            raise ValueError(
                f"strut_friction {self.strut_friction} acts between touching struts: add contact (on by default "
                f"only past {CONTACT_FROM_STRAIN:g} strain), or leave strut_friction out"
            )
        for key, value in chosen.items():
            object.__setattr__(self, key, value)
        self._large_strain_defaults = chosen
        return self

    @property
    def large_strain_defaults(self) -> dict:
        """The large-strain defaults this config took (key -> value), empty if none."""
        return dict(self._large_strain_defaults)

    specimen: Literal["full", "eighth", "periodic", "disc", "disc-full"] = Field(
        "full", description="specimen modelled (disc: the 1/8 model of a disc)"
    )
    plate: Literal["rough", "frictionless", "friction"] = Field("rough", description="plate contact")
    strain: float = Field(0.05, gt=0, lt=1, description="final nominal strain")

    @model_validator(mode="after")
    def _no_ignored_compression_keys(self):
        if self.specimen == "periodic" and self.plate != "rough":
            raise ValueError(
                f"plate {self.plate!r} has no meaning for the periodic specimen (an infinite lattice has no plates)"
            )
        _refuse_ignored_keys(self)
        _refuse_misplaced_specimen_keys(self, self.specimen, self.plate)
        from pcslab.geometry.lattice import LATTICE_GENERATORS

        if self.specimen == "disc" and self.cell in LATTICE_GENERATORS:
            raise ValueError(
                f"specimen 'disc' is the 1/8 model of a disc, on its three mirror planes; cell "
                f"{self.cell!r} is a foam, which has none: use specimen 'disc-full' (the whole disc)"
            )
        if self.specimen in DISC_SPECIMENS and self.relative_density_definition == "exact":
            raise ValueError(
                "relative_density_definition 'exact' is the density of a lattice's own box, which a disc "
                "is not: use 'periodic' (the density of the lattice the disc is cut from)"
            )
        return self

    def options(self) -> dict:
        """The keys :func:`compression` takes as ``**options``."""
        return {k: getattr(self, k) for k in CompressionOptions.model_fields if k in type(self).model_fields}


def compression(
    model: Model,
    specimen: str = "full",
    plate: str = "rough",
    strain: float = 0.05,
    snapshot_dir=None,
    progress=None,
    **options,
) -> CompressionResult:
    """Unconfined compression of ``model`` (the whole specimen) to nominal ``strain``.

    For ``specimen="eighth"`` the 1/8 corner of ``model``'s lattice is what is solved; the
    curve is that of the whole specimen (the symmetry makes them equal). ``formulation =
    "corotational"`` follows large displacements and rotations in adaptive steps (``steps`` is the
    initial number), with a seeded random vertex imperfection of ``imperfection_um``; where a
    static step fails (a local snap-through), viscous ``stabilisation`` carries it on and the
    summary reports the work it took (``stabilisation_energy_ratio``) and its steps. With
    ``plate_contact`` (corotational) no node passes a plate's plane (:func:`plate_contacts`); the
    summary reports the nodes in contact at the end and the deepest penetration. With
    ``contact`` (corotational; by default past ``CONTACT_FROM_STRAIN``) the struts touch instead of
    passing through one another (:mod:`pcslab.fem.strut_contact`). ``options``:
    the keys of :class:`CompressionOptions` (``steps``, ``axis``, ``formulation``, ``material``,
    ``imperfection_um``, ``seed``, ``stabilisation``, ``arc_length``, ``plate_contact``, ...).
    """
    from pcslab.io.config import build_config

    if not isinstance(model, Model):
        raise InputError(
            f"compression takes a Model (pcslab.Model(mesh, section, material)), got {type(model).__name__}"
        )
    if isinstance(strain, bool) or not isinstance(strain, numbers.Real):
        raise InputError(f"strain must be a number in (0, 1), got {strain!r}")
    o = build_config(CompressionOptions, options)  # unknown or contradictory options refused, named
    if o.formulation == "corotational":
        return _large_strain(model, specimen, plate, strain, o, snapshot_dir, progress)
    steps, axis = o.steps, o.axis
    if specimen not in SPECIMENS:
        raise InputError(f"unknown specimen {specimen!r}; choose one of {SPECIMENS}")
    if not 0 < strain < 1:
        raise InputError(f"strain must lie in (0, 1), got {strain}")
    if plate not in PLATES:
        raise InputError(f"unknown plate {plate!r}; choose one of {PLATES}")
    levels = np.linspace(0.0, strain, int(steps) + 1)
    if specimen == "periodic":
        from pcslab.studies.periodic import periodic_properties

        stray = [k for k in ("diameter_mm", "thickness_mm", "friction_coefficient") if getattr(o, k) is not None]
        if plate != "rough" or stray:  # as CompressionConfig refuses them
            what = f"plate {plate!r}" if plate != "rough" else " and ".join(f"{k} {getattr(o, k):g}" for k in stray)
            raise InputError(f"{what} has no meaning for the periodic specimen (an infinite lattice has no plates)")

        p = periodic_properties(model, axis)
        stress = p.E_star_Pa * levels
        area = float(np.prod(np.delete(model.mesh.lattice.size_um, AXES[axis])))
        # no plates: the infinite lattice is strained uniformly
        return CompressionResult(
            "periodic",
            None,
            axis,
            levels,
            stress,
            stress * 1e-6 * area,
            p.E_star_Pa,
            p.poisson_ratio,
            float(model.mesh.lattice.size_um[AXES[axis]]),
            area,
            model,
        )
    _refuse_misplaced_specimen_keys(o, specimen, plate)
    spec = make_specimen(model, specimen, o)
    delta = strain * spec.height_um
    supports = plate_supports(spec, "frictionless" if plate == "friction" else plate, delta)
    if plate == "friction" and o.solver == "petsc":
        raise InputError(
            "plate 'friction' is solved in one process (solver auto, direct, pardiso, cholmod, splu or "
            "amg), not with 'petsc'"
        )
    system = linear_system(spec.model, supports, backend=o.solver)
    scales = levels[1:] / strain
    report = {}
    if plate == "friction":  # homogeneous of degree 1 in the plate displacement: solved once, scaled
        from pcslab.fem.friction import coulomb_plates

        nodes, sign = spec.plate_nodes()
        fr = coulomb_plates(system, nodes, spec.axis, sign, o.friction_coefficient, delta)
        U, R = fr.U[:, None] * scales, fr.R[:, None] * scales
        report = fr.summary()
    else:
        U, R = system.solve_many(np.zeros((spec.model.n_dofs, len(scales))), prescribed_scale=scales)
    force = -R.reshape(spec.model.n_nodes, 6, -1)[spec.top, spec.axis].sum(axis=0)  # uN, compression > 0
    force = np.concatenate([[0.0], force])
    stress = force / spec.area_um2 * 1e6  # MPa -> Pa
    E = initial_modulus(levels, stress)
    nu = lateral_strain(spec, U[:, -1]) / strain  # axial strain is -strain
    from pcslab.fem.solution import Solution

    last = Solution(model=spec.model, u=U[:, -1], f=np.zeros(spec.model.n_dofs), r=R[:, -1])
    return CompressionResult(
        specimen,
        plate,
        axis,
        levels,
        stress,
        force,
        E,
        nu,
        spec.height_um,
        spec.area_um2,
        spec.model,
        last,
        solver_report={**system.solver_summary(), **report},
        specimen_facts=spec.facts,
    )


def make_specimen(model: Model, specimen: str, o: CompressionOptions, **perturbation) -> Specimen:
    """The specimen ``specimen`` of ``model`` (``perturbation``: ``imperfection_um``, ``seed``)."""
    if specimen in DISC_SPECIMENS:
        if perturbation.get("imperfection_um"):
            raise InputError("a disc specimen has no imperfection yet; use specimen 'full' or 'eighth'")
        return disc_specimen(model, 1000 * o.diameter_mm, 1000 * o.thickness_mm, o.axis, whole=specimen == "disc-full")
    make = full_specimen if specimen == "full" else eighth_specimen
    return make(model, o.axis, **perturbation)


def _large_strain(model, specimen, plate, strain, o: CompressionOptions, snapshot_dir, progress=None):
    from pcslab.model.hyperelastic import NeoHookean
    from pcslab.studies.crush import crush

    if specimen == "periodic":
        raise InputError("specimen 'periodic' is a linear homogenisation; use full or eighth for large strain")
    if specimen not in SPECIMENS:
        raise InputError(f"unknown specimen {specimen!r}; choose one of {SPECIMENS}")
    if not 0 < strain < 1:
        raise InputError(f"strain must lie in (0, 1), got {strain}")
    _refuse_misplaced_specimen_keys(o, specimen, plate)
    spec = make_specimen(model, specimen, o, imperfection_um=o.imperfection_um, seed=o.seed)
    if o.material == "neo-hookean" and not isinstance(spec.model.material, NeoHookean):
        spec = replace(spec, model=spec.model.with_(material=NeoHookean(model.material.E_MPa, model.material.nu)))
    r = crush(
        spec,
        plate,
        strain,
        steps=o.steps,
        snapshot_every=o.snapshot_every,
        snapshot_dir=snapshot_dir,
        stabilisation=o.stabilisation,
        arc_length=o.arc_length,
        plate_contact=o.plate_contact,
        strut_contact=strain > CONTACT_FROM_STRAIN if o.contact is None else o.contact,
        contact_penalty_factor=o.contact_penalty_factor,
        strut_friction=o.strut_friction,
        progress=progress,
    )
    if not r.success:
        advice = what_to_change(o, int(model.mesh.strut_divisions.min()), model.mesh.lattice, specimen)
        r = replace(r, message=f"{r.message}. {advice}" if advice else r.message)
        log.warning("compression stopped at strain %.4g of %.4g: %s", r.strain[-1], strain, r.message)
    return r


def what_to_change(o: CompressionOptions, divisions: int, lattice, specimen: str) -> str:
    """The flags, with values, that let a large-strain run that stopped go further, most effective
    first (docs/benchmarks.md, "Large strain"): viscous steps through snap-throughs, struts that can
    bow, an imperfection that leaves the perfect path, then arc length for snap-backs."""
    advice = []
    if o.stabilisation == 0:
        advice.append(f"--stabilisation {DEFAULT_STABILISATION:g} (viscous steps through local snap-throughs)")
    elif o.stabilisation < 1e-2:
        advice.append(f"--stabilisation {10 * o.stabilisation:g} (now {o.stabilisation:g})")
    if divisions < LARGE_STRAIN_DIVISIONS:
        advice.append(f"--divisions {LARGE_STRAIN_DIVISIONS} (a strut of one element cannot bow)")
    if o.imperfection_um == 0 and not lattice.facts.get("seeds") and specimen not in DISC_SPECIMENS:
        amplitude = LARGE_STRAIN_IMPERFECTION_PER_PORE * lattice.pore_size_um
        advice.append(f"--imperfection-um {amplitude:.2g} (a perfect lattice meets its bifurcations head on)")
    if not o.arc_length:
        advice.append("--arc-length (follows snap-backs)")
    return ("To go further, try " + ", or ".join(advice) + "; the curve up to here is kept") if advice else ""
