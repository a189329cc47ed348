"""An optimisation: design variables with bounds, objectives, constraints (TOML ``[optimize]``).

    [base]                          # any cell-matrix keys; defaults are the nominal case
    [optimize]
    trials = 100
    replicates = 3
    minimize = ["percent_area_contraction"]
    [optimize.variables]            # bounds
    strut_modulus_mpa = [1.0, 10.0]
    strut_thickness_um = [1.0, 8.0]
    [optimize.constraints]          # any summary key, with a bound
    porosity_percent_eq13 = { min = 98.0 }
    [optimize.derived.strut_thickness_um]   # a key that follows a variable (derived.py)
    of = "strut_modulus_mpa"
    relation = "eq11-eq13"
    target_E_star_Pa = 206.0

:class:`OptimizeSettings` holds the ``[optimize]`` keys, :class:`OptimizeConfig` the whole file.
"""

from __future__ import annotations

import hashlib
import json
import math

from pydantic import Field, field_validator, model_validator

from pcslab.configmodel import ConfigModel
from pcslab.studies.cells import CellsConfig
from pcslab.studies.optimize.derived import DerivedVariable

#: summary keys that can be constrained or optimised without simulating anything
GEOMETRIC_KEYS = ("porosity_percent", "porosity_percent_eq13", "relative_density", "relative_density_eq13")


def numeric_type(key: str):
    """``int`` or ``float`` for a numeric cell-matrix key (optional ones too, e.g. a foam's
    ``regularity``), else None."""
    import typing

    field = CellsConfig.model_fields.get(key)
    if field is None:
        return None
    annotation = field.annotation
    options = [a for a in typing.get_args(annotation) if a is not type(None)]
    if annotation not in (int, float) and len(options) == 1:
        annotation = options[0]
    return annotation if annotation in (int, float) else None


class Bound(ConfigModel):
    min: float | None = None
    max: float | None = None

    @model_validator(mode="after")
    def _some(self):
        if self.min is None and self.max is None:
            raise ValueError("a constraint needs min, max or both")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min {self.min} exceeds max {self.max}")
        return self


class OptimizeSettings(ConfigModel):
    trials: int = Field(100, ge=1, le=100_000, description="designs to evaluate")
    replicates: int = Field(3, ge=1, le=10_000, description="cell placements per design (the same for every design)")
    seed: int = Field(1, ge=0)
    sampler: str = Field("auto", description="tpe, nsga2, random, or auto (tpe; nsga2 for several objectives)")
    minimize: list[str] = Field(default_factory=lambda: ["percent_area_contraction"])
    maximize: list[str] = Field(default_factory=list)
    targets: dict[str, float] = Field(default_factory=dict, description="key -> target: minimise |log10(value/target)|")
    variables: dict[str, tuple[float, float]] = Field(default_factory=dict, validate_default=True)
    constraints: dict[str, Bound] = Field(default_factory=dict)
    scaffold_size_um: float | None = Field(None, gt=0, description="scale cells per axis to this size")
    candidates: int = Field(10, ge=1, description="best feasible designs listed in candidates.csv")

    derived: dict[str, DerivedVariable] = Field(
        default_factory=dict, description="keys that follow a variable by a relation"
    )

    @field_validator("variables")
    @classmethod
    def _variables(cls, v):
        if not v:
            raise ValueError(
                "give at least one design variable with bounds, e.g. [optimize.variables] "
                "strut_modulus_mpa = [1.0, 10.0]"
            )
        for key, (lo, hi) in v.items():
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"bounds of {key!r} must be two finite numbers, low < high, got [{lo}, {hi}]")
        return v

    @model_validator(mode="after")
    def _keys(self):
        """Variables are numeric cell-matrix keys, or latent ones that derived keys read; derived
        keys are numeric cell-matrix keys that are not variables themselves."""

        def numeric(key):
            return numeric_type(key) is not None and key != "seed"

        sources = {r.of for r in self.derived.values()}
        for key in self.variables:
            if not numeric(key) and not (key not in CellsConfig.model_fields and key in sources):
                raise ValueError(
                    f"{key!r} is not a numeric cell-matrix key that can be a design variable "
                    "(or a latent variable that a derived key follows)"
                )
        for key, relation in self.derived.items():
            if not numeric(key):
                raise ValueError(f"the derived key {key!r} is not a numeric cell-matrix key")
            if numeric_type(key) is int:
                raise ValueError(
                    f"the derived key {key!r} takes whole numbers, which a relation does not give: "
                    "make it a design variable"
                )
            if key in self.variables:
                raise ValueError(f"{key!r} is both a design variable and derived: give it once")
            if relation.of not in self.variables:
                raise ValueError(f"the derived key {key!r} follows {relation.of!r}, which is not a design variable")
            if relation.relation == "eq11-eq13" and (key, relation.of) != ("strut_thickness_um", "strut_modulus_mpa"):
                raise ValueError("the eq11-eq13 relation gives strut_thickness_um of strut_modulus_mpa")
        return self

    @field_validator("sampler")
    @classmethod
    def _sampler(cls, v):
        if v not in ("auto", "tpe", "nsga2", "random"):
            raise ValueError(f"unknown sampler {v!r}; choose auto, tpe, nsga2 or random")
        return v

    @model_validator(mode="after")
    def _objectives(self):
        from pcslab.studies.cells.results import unknown_output_message

        if not (self.minimize or self.maximize or self.targets):
            raise ValueError("give at least one objective (minimize, maximize or targets)")
        keys = [*self.minimize, *self.maximize, *self.targets]
        twice = sorted({k for k in keys if keys.count(k) > 1})
        if twice:
            raise ValueError(
                f"{', '.join(map(repr, twice))} appear among the objectives more than once "
                "(minimize, maximize, targets): give each once"
            )
        bad = {k: v for k, v in self.targets.items() if not v > 0}
        if bad:
            raise ValueError(f"targets must be positive (the objective is |log10(value / target)|), got {bad}")
        named = [(k, "objective") for k in (*self.minimize, *self.maximize, *self.targets)] + [
            (k, "constraint") for k in self.constraints
        ]
        for key, what in named:
            message = unknown_output_message(key, what)
            if message:
                raise ValueError(message)
        return self

    @property
    def objectives(self) -> list[tuple[str, str]]:
        """(key, kind) with kind 'min', 'max' or 'target'."""
        return (
            [(k, "min") for k in self.minimize]
            + [(k, "max") for k in self.maximize]
            + [(k, "target") for k in self.targets]
        )


class OptimizeConfig(ConfigModel):
    base: CellsConfig = Field(default_factory=CellsConfig)
    optimize: OptimizeSettings

    @model_validator(mode="before")
    @classmethod
    def _analysis_keys_in_base(cls, data):
        from pcslab.studies.legacy_keys import move_analysis_keys

        return move_analysis_keys(data, "optimize")

    @model_validator(mode="after")
    def _bounds_are_valid_designs(self):
        from pcslab.errors import InputError
        from pcslab.io.config import build_config
        from pcslab.studies.optimize.derived import check, is_latent

        base = self.base.model_dump()

        def valid(key, value, what="the bound", geometry=False):
            try:
                design = build_config(CellsConfig, {**base, key: value})
                if geometry:  # the struts it gives exist (t below the strut length)
                    from pcslab.geometry.density import check_strut_thickness
                    from pcslab.scaffold import build_lattice
                    from pcslab.thickness import strut_thickness

                    lat = build_lattice(design.model_copy(update={"cells": 1}))
                    check_strut_thickness(lat, strut_thickness(design, lat))
            except InputError as e:
                shown = value if what == "the bound" else f"{value:.6g}"
                raise ValueError(
                    f"{what} {shown} of {key!r} is not a valid design: {str(e).removeprefix('invalid config: ')}"
                ) from None

        for key, bounds in self.optimize.variables.items():
            if not is_latent(key):
                for value in bounds:
                    valid(key, value)
        check(
            self.optimize.derived,
            self.optimize.variables,
            base,
            lambda key, value: valid(key, value, "the derived value", geometry=True),
        )
        return self

    def fingerprint(self) -> str:
        d = self.model_dump()
        d["optimize"].pop("trials")
        d["optimize"].pop("candidates")
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]
