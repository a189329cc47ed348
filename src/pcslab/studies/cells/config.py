"""The keys of a cell-matrix simulation: the scaffold's, the analysis', and the cells' own.

Defaults are the thesis' nominal case (Table 2.6).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pcslab.configmodel import ConfigModel
from pcslab.scaffold import AnalysisConfig, Triple


class CellSpaceConfig(ConfigModel):
    center_um: Triple
    radius_um: float = Field(gt=0)


class CellsConfig(AnalysisConfig):
    """Scaffold keys plus the cells'. Defaults: the thesis' nominal case (Table 2.6)."""

    cell_count: int = Field(
        1000,
        ge=1,
        le=10_000_000,
        description="number of cells C_n (with pairs_csv, the file's rows; n_cells reports it)",
    )
    cell_force_nn: float = Field(25.0, gt=0, le=1e9, description="contractile force per cell F_c, nN")
    cell_space_radius_um: float = Field(400.0, gt=0, description="cell space radius r, um")
    cell_space_center_um: Triple | None = Field(None, description="cell space centre, um (default: scaffold centre)")
    cell_spaces: list[CellSpaceConfig] | None = Field(
        None, description='several cell spaces (clusters), JSON: [{"center_um": [x, y, z], "radius_um": r}, ...]'
    )
    max_separation_um: float = Field(100.0, gt=0, description="largest distance between a cell's two attachments, um")
    supports: str = Field("fixed-z-faces", description="fixed-z-faces, free-floating, or faces to fix: x_min,y_max")
    pairs_csv: str | None = Field(None, description="CSV of cell attachment coordinates instead of random ones")
    snap_tolerance_um: float | None = Field(
        None,
        gt=0,
        description="farthest a pairs_csv point may lie from a mesh node, um (default: half the "
        "longest element plus the strut radius)",
    )
    fine_zone: Literal["none", "box", "sphere", "auto"] = Field(
        "auto", description="refinement zone; auto: the box holding the cell spaces"
    )
    fine_divisions: int | None = Field(10, ge=1, description="elements per strut inside the fine zone")
    stabilisation: float | None = Field(
        None,
        ge=0,
        lt=0.1,
        description="viscous stabilisation beta of the load steps that fail statically (corotational; default "
        "1e-3; 0: none). Larger is faster where the cell space collapses, and moves the answers more",
    )
    contact: bool = Field(
        False, description="strut-strut contact (corotational): folded struts touch instead of passing through"
    )
    contact_penalty_factor: float | None = Field(
        None,
        gt=0,
        le=1e8,
        description="strut contact penalty over the stiffest element's E A / L (with contact; default 1: "
        "a 100 nN contact force overlaps 0.5 % of a 3 um strut)",
    )
    strut_friction: float = Field(
        0.0,
        ge=0,
        le=10,
        description="Coulomb's friction coefficient between touching struts (with contact; 0: frictionless)",
    )

    @model_validator(mode="after")
    def _no_ignored_cell_keys(self):
        if self.cell_spaces and self.cell_space_center_um is not None:
            raise ValueError("give cell_spaces or cell_space_center_um, not both")
        if self.cell_spaces and self.changed("cell_space_radius_um"):
            raise ValueError(
                f"cell_space_radius_um {self.cell_space_radius_um} sizes the one cell space; cell_spaces gives "
                "each its own radius_um (leave cell_space_radius_um out)"
            )
        if self.contact and self.formulation != "corotational":
            raise ValueError(
                f"contact acts in large displacements only (formulation {self.formulation!r}); add "
                "formulation 'corotational' or leave contact out"
            )
        if self.stabilisation is not None and self.formulation != "corotational":
            raise ValueError(
                f"stabilisation {self.stabilisation} carries load steps in large displacements (formulation "
                f"{self.formulation!r}); add formulation 'corotational' or leave stabilisation out"
            )
        if self.contact_penalty_factor is not None and not self.contact:
            raise ValueError(
                f"contact_penalty_factor {self.contact_penalty_factor} sets the strut contact's penalty: add "
                "contact, or leave contact_penalty_factor out"
            )
        if self.strut_friction > 0 and not self.contact:
            raise ValueError(
                f"strut_friction {self.strut_friction} acts between touching struts: add contact, or leave "
                "strut_friction out"
            )
        if self.pairs_csv is None and self.snap_tolerance_um is not None:
            raise ValueError("snap_tolerance_um applies to pairs_csv points; there is no pairs_csv")
        if self.fine_zone == "auto":
            given = [
                k
                for k in ("fine_zone_center_um", "fine_zone_radius_um", "fine_zone_lower_um", "fine_zone_upper_um")
                if getattr(self, k) is not None
            ]
            if given:
                raise ValueError(
                    f"{', '.join(given)} describe a fine zone, but fine_zone is 'auto' (the box holding "
                    "the cell spaces); set fine_zone to 'box' or 'sphere'"
                )
        return self
