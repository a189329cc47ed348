"""The keys of a calibration (TOML keys and, in kebab-case, ``pcslab calibrate`` flags)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from pcslab.configmodel import ConfigModel

#: parameter -> (its default start, or the value held when it is not fitted; its default bounds)
PARAMETERS = {
    "strut_modulus_mpa": (5.28, (0.01, 1000.0)),
    "node_area_ratio": (1.0, (0.5, 12.0)),
    "regularity": (1.0, (0.2, 1.0)),  # fitted over regularity_grid (its bounds are the grid's ends)
}
#: what the fast model of the loop computes, so what can be fitted
FITTABLE = ("E_star", "buckling_stress", "buckling_strain")
#: graded struts need this many elements per strut to be graded at all: with 2 each element takes
#: a half strut's mean area, which is the uniform strut's (pcslab.model.model.graded_area_scale)
GRADED_DIVISIONS_MIN = 4


def _unique_known(values: list, known, what: str) -> list:
    if not values:
        raise ValueError(f"{what} is empty; choose from {list(known)}")
    unknown = [v for v in values if v not in known]
    if unknown:
        raise ValueError(f"unknown {what} {unknown[0]!r}; choose from {list(known)}")
    twice = sorted({v for v in values if values.count(v) > 1})
    if twice:
        raise ValueError(f"{what} lists {twice[0]!r} more than once")
    return values


class CalibrationConfig(ConfigModel):
    """What is fitted to what, and the model it is fitted with."""

    measurements: str | None = Field(
        None,
        description="CSV of the measured set (columns pore_size_um, "
        "relative_density, relative_density_sd, E_star_Pa, E_star_sd_Pa, "
        "buckling_stress_Pa, ..._sd_Pa, buckling_strain, buckling_strain_sd, "
        "plateau_modulus_Pa, ..._sd_Pa; empty cells: not measured) [default: "
        "Harley 2007a, thesis Table 1.1]",
    )
    parameters: list[str] = Field(
        ["strut_modulus_mpa", "node_area_ratio"], description=f"parameters fitted, of {list(PARAMETERS)}"
    )
    fit: list[str] = Field(
        ["E_star", "buckling_strain"],
        description=f"observables fitted, of {list(FITTABLE)} "
        "(the others measured are reported; the plateau only from the crush)",
    )
    strut_modulus_mpa: float = Field(
        PARAMETERS["strut_modulus_mpa"][0],
        gt=0,
        le=1e7,
        description="strut modulus Es, MPa: the start, or the value held if not fitted",
    )
    node_area_ratio: float = Field(
        PARAMETERS["node_area_ratio"][0],
        gt=0,
        le=100,
        description="strut area at the nodes over mid-span: the start, or the value "
        "held if not fitted (1: uniform struts)",
    )
    strut_modulus_bounds_mpa: tuple[float, float] = Field(
        PARAMETERS["strut_modulus_mpa"][1], description="bounds of Es, MPa"
    )
    node_area_ratio_bounds: tuple[float, float] = Field(
        PARAMETERS["node_area_ratio"][1], description="bounds of the node-area ratio"
    )
    regularity: float = Field(
        PARAMETERS["regularity"][0],
        gt=0,
        le=1,
        description="foam regularity A (Zhu, Hobdell & Windle 2000; 1: the Kelvin lattice): the value held if "
        "not fitted; below 1, the scaffolds are periodic Voronoi foams (pcslab.studies.calibrate.regularity)",
    )
    regularity_grid: list[float] = Field(
        [1.0, 0.8, 0.6, 0.4, 0.2],
        description="regularity fitted: the A of the likelihood profile (at least 3, each in (0, 1])",
    )
    foams: int = Field(3, ge=1, le=100, description="foams: Voronoi foams per A (seeds seed to seed + foams - 1)")
    foam_cells: int = Field(
        6, ge=2, le=16, description="foams: Kelvin-sized cells per side of the periodic foam homogenised for E*"
    )
    regularity_crush_strain: float = Field(
        0.3,
        gt=0.2,
        lt=1,
        description="foams: nominal strain of each foam's crush (crush_cells^3 full specimen; the plateau "
        "line is fitted from 0.2 on, the buckling point where it meets the initial line)",
    )
    cell: Literal["kelvin", "cubic"] = Field("kelvin", description="unit cell of the lattice")
    divisions: int = Field(
        12,
        ge=1,
        le=64,
        description="elements per strut (graded struts: each element takes "
        "its stretch's mean area, which converges as 1 / divisions^2; docs/validation.md)",
    )
    beam: Literal["timoshenko", "euler-bernoulli"] = Field("timoshenko", description="beam theory")
    poisson_ratio: float = Field(0.3, gt=-1.0, lt=0.5, description="strut Poisson's ratio")
    axis: Literal["x", "y", "z"] = Field("y", description="loading direction")
    specimen: Literal["periodic", "full", "eighth"] = Field(
        "periodic",
        description="the model of the loop: periodic (the infinite lattice: homogenised E*, Bloch-wave "
        "buckling) or a small cube of specimen_cells per side between plates (full, or its 1/8 corner)",
    )
    specimen_cells: int = Field(4, ge=2, le=20, description="specimen full/eighth: cells per side")
    plate: Literal["rough", "frictionless"] = Field("rough", description="specimen full/eighth: the plates")
    propagate_density_sd: bool = Field(
        True, description="add the model's response to the measured relative density's SD to each residual's SD"
    )
    determined_rsd: float = Field(
        0.25, gt=0, le=10, description="a parameter is determined when its SD is below this fraction of its value"
    )
    max_evaluations: int = Field(60, ge=1, le=10_000, description="least-squares evaluations at most")
    crush: bool = Field(
        True,
        description="crush each scaffold once at the fit (corotational, 1/8 corner) to "
        "report the plateau and the nonlinear buckling point",
    )
    crush_cells: int = Field(
        4,
        ge=2,
        le=20,
        description="crush: cells per side (Kelvin: even, its 1/8 corner is solved; foams: the whole cube)",
    )
    crush_strain: float = Field(0.6, gt=0, lt=1, description="crush: final nominal strain")
    crush_steps: int = Field(60, ge=1, le=100_000, description="crush: sets the adaptive steps")
    crush_imperfection_um: float = Field(0.5, ge=0, description="crush: random vertex perturbation, um (seeded)")
    seed: int = Field(0, ge=0, description="seed of the crush's imperfection (the fit itself draws nothing)")

    @field_validator("parameters")
    @classmethod
    def _known_parameters(cls, v):
        return _unique_known(v, PARAMETERS, "parameters")

    @field_validator("fit")
    @classmethod
    def _known_observables(cls, v):
        if "plateau_modulus" in v:
            raise ValueError(
                "plateau_modulus cannot be fitted: the fast model of the loop has no plateau (it takes "
                "a corotational crush, half a minute or more per scaffold); it is reported from the "
                "crush at the fit (crush = true)"
            )
        return _unique_known(v, FITTABLE, "fit")

    @model_validator(mode="after")
    def _consistent(self):
        for name in ("strut_modulus_mpa", "node_area_ratio"):
            lo, hi = self.bounds(name)
            start = getattr(self, name)
            if not 0 < lo < hi:
                raise ValueError(f"bounds of {name} must satisfy 0 < lower < upper, got [{lo}, {hi}]")
            if name in self.parameters and not lo <= start <= hi:
                raise ValueError(f"the start {name} = {start} lies outside its bounds [{lo}, {hi}]")
        graded = "node_area_ratio" in self.parameters or self.node_area_ratio != 1.0
        if graded and self.divisions < GRADED_DIVISIONS_MIN:
            raise ValueError(
                f"graded struts need divisions >= {GRADED_DIVISIONS_MIN}, got {self.divisions}: with 2 "
                "elements per strut each takes a half strut's mean area, which is the uniform strut's "
                "(node thickening would have no effect), and 3 grade it coarsely"
            )
        if self.specimen == "periodic" and self.plate != "rough":
            raise ValueError(
                f"plate {self.plate!r} has no meaning for the periodic specimen (an infinite lattice "
                "has no plates); give specimen 'full' or 'eighth'"
            )
        if self.specimen == "eighth" and self.specimen_cells % 2:
            raise ValueError(f"specimen 'eighth' needs an even specimen_cells, got {self.specimen_cells}")
        if self.crush and self.crush_cells % 2 and not self.foams_modelled:
            raise ValueError(f"crush_cells must be even (its 1/8 corner is crushed), got {self.crush_cells}")
        # keys set that this calibration would not read are refused
        if self.changed("regularity_grid") and "regularity" not in self.parameters:
            raise ValueError(
                f"regularity_grid {self.regularity_grid} is the grid regularity is fitted over; add regularity "
                "to parameters, or leave regularity_grid out"
            )
        if self.changed("specimen_cells") and self.specimen == "periodic":
            raise ValueError(
                f"specimen_cells {self.specimen_cells} sizes the 'full' or 'eighth' specimen; the periodic "
                "specimen is one unit cell (give specimen 'full' or 'eighth', or leave specimen_cells out)"
            )
        if self.changed("crush_cells") and not self.crush and not self.foams_modelled:
            raise ValueError(f"crush_cells {self.crush_cells} sizes the crush; there is none (crush is off)")
        self._foam_route_consistent()
        return self

    @property
    def foams_modelled(self) -> bool:
        """Whether the scaffolds are Voronoi foams (regularity fitted or held below 1)."""
        return "regularity" in self.parameters or self.regularity < 1.0

    def _foam_route_consistent(self) -> None:
        grid = self.regularity_grid
        bad = [a for a in grid if not 0 < a <= 1]
        if bad:
            raise ValueError(f"regularity_grid values must lie in (0, 1], got {bad[0]}")
        if len(set(grid)) != len(grid):
            raise ValueError(f"regularity_grid lists a value more than once: {grid}")
        if "regularity" in self.parameters and len(grid) < 3:
            raise ValueError(
                f"fitting regularity needs a regularity_grid of at least 3 values (a parabola through the lowest "
                f"chi2 and its neighbours), got {grid}"
            )
        if not self.foams_modelled:
            return
        if self.cell != "kelvin":
            raise ValueError(
                f"regularity applies to Voronoi foams of Kelvin-sized cells (A = 1 is the Kelvin lattice), "
                f"not to cell {self.cell!r}"
            )
        if "node_area_ratio" in self.parameters and "regularity" not in self.parameters:
            raise ValueError(
                f"regularity {self.regularity:g} (held below 1) makes the scaffolds Voronoi foams, whose "
                "node_area_ratio cannot be fitted (a foam's buckling point needs a crush per evaluation); give "
                "parameters strut_modulus_mpa (and node_area_ratio a value to hold)"
            )
        if "node_area_ratio" in self.parameters:
            raise ValueError(
                "regularity and node_area_ratio cannot both be fitted: a foam's buckling point needs a "
                "corotational crush per evaluation, too slow for a gradient fit of the node-area ratio; "
                "hold node_area_ratio (give its value) and fit regularity, or fit node_area_ratio on Kelvin cells"
            )
        if self.specimen != "periodic":
            raise ValueError(
                f"foams are fitted with specimen 'periodic' (E* from periodic homogenisation, the buckling "
                f"point from a crush of a crush_cells^3 foam), got specimen {self.specimen!r}"
            )
        if self.node_area_ratio != 1.0 and self.divisions < GRADED_DIVISIONS_MIN:
            raise ValueError(f"graded struts need divisions >= {GRADED_DIVISIONS_MIN}, got {self.divisions}")

    def bounds(self, name: str) -> tuple[float, float]:
        if name == "regularity":
            return (min(self.regularity_grid), max(self.regularity_grid))
        return self.strut_modulus_bounds_mpa if name == "strut_modulus_mpa" else self.node_area_ratio_bounds
