"""The keys of a simulated culture: the scaffold's and the cells' (as ``pcslab cells``), the
culture's clock, the cells' cycle, migration and growth, and the matrix remodelling law.

Defaults and their sources (docs/validation.md, "Culture over days"):

- ``days = 14``: the free-floating contraction experiments (Lee, Grodzinsky & Spector 2001).
- ``cycle_h = 1``, ``hold_h = 0.5``: a cell pulls for half of each hour, then lets go, moves and
  re-attaches; chosen, not measured (the issue's cycles of about 1 h).
- ``doubling_time_h = 41``: fibroblasts in collagen-GAG sponges; growth slows after about 10
  days, so the logistic capacity puts the inflection at day 10 unless ``cell_capacity`` is given.
- ``migration_speed_um_per_h = 12``: fibroblasts in collagen-GAG scaffolds move at about
  10-15 um/h (Harley et al. 2008).
- ``remodelling = "deadband"``, ``deadband_strain = 0.005``: the rest geometry changes only
  outside a band of +-0.5 % elastic strain (Sohutskay, Voytik-Harbin & Buganza Tepole 2021).
- ``tau_h = 24``: a day, the time scale of cell-mediated matrix remodelling; a choice, varied in
  the study, not fitted.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pcslab.studies.cells.config import CellsConfig

REMODELLING = ("none", "maxwell", "deadband")


class CultureConfig(CellsConfig):
    """Cells keys plus the culture's. ``supports`` defaults to free floating (the experiment)."""

    supports: str = Field("free-floating", description="free-floating, fixed-z-faces, or faces to fix: x_min,y_max")
    days: float = Field(14.0, gt=0, le=365, description="length of the culture, days")
    cycle_h: float = Field(1.0, gt=0, description="a cell's cycle: attach, pull, hold, release, migrate, h")
    hold_h: float = Field(0.5, gt=0, description="how long a cell pulls in each cycle, h (at most cycle_h)")
    steps_per_cycle: int = Field(4, ge=1, le=1000, description="time steps per cycle (the time step is cycle_h / this)")
    remodelling: Literal["none", "maxwell", "deadband"] = Field(
        "deadband",
        description="none (elastic), maxwell (rest geometry relaxes), deadband (only beyond deadband_strain)",
    )
    tau_h: float = Field(24.0, gt=0, description="remodelling time constant tau, h")
    deadband_strain: float = Field(
        0.005, ge=0, lt=1, description="elastic fibre strain below which the rest geometry stays (deadband), -"
    )
    doubling_time_h: float | None = Field(41.0, gt=0, description="cell doubling time T_d, h (none: no proliferation)")
    cell_capacity: int | None = Field(
        None,
        ge=1,
        le=10_000_000,
        description="logistic cap on the cell count (default: growth slowing at day 10, N0 (1 + 2^(240 h / T_d)))",
    )
    migration_speed_um_per_h: float = Field(
        12.0, ge=0, description="speed of a released cell's run through the pore space, um/h"
    )
    seeding: Literal["cell-spaces", "uniform"] = Field(
        "cell-spaces", description="cell-spaces (as pcslab cells) or uniform through the scaffold"
    )
    snapshot_every_h: float = Field(24.0, gt=0, description="time between VTU snapshots, h")
    disc_diameter_mm: float | None = Field(
        None,
        gt=0,
        le=100,
        description="culture a disc of this diameter cut from the lattice (flat faces normal to z), mm",
    )
    disc_thickness_mm: float | None = Field(None, gt=0, le=100, description="the disc's thickness, mm")

    @model_validator(mode="after")
    def _culture_keys(self):
        if self.hold_h > self.cycle_h:
            raise ValueError(
                f"hold_h {self.hold_h} h is longer than cycle_h {self.cycle_h} h: a cell holds within its cycle"
            )
        dt = self.cycle_h / self.steps_per_cycle
        if self.remodelling != "none" and self.tau_h < dt:
            raise ValueError(
                f"tau_h {self.tau_h} h is shorter than the time step cycle_h / steps_per_cycle = {dt:.4g} h; "
                "raise steps_per_cycle or tau_h"
            )
        # a key set that the culture would not read is refused, named
        if self.remodelling == "none" and self.changed("tau_h"):
            raise ValueError(f"tau_h {self.tau_h} h is the remodelling's time constant; remodelling 'none' has none")
        if self.remodelling != "deadband" and self.changed("deadband_strain"):
            raise ValueError(
                f"deadband_strain {self.deadband_strain} is the deadband law's; remodelling {self.remodelling!r} "
                "has none (add remodelling 'deadband' or leave it out)"
            )
        if self.seeding == "uniform" and self.fine_zone != "auto" and self.changed("cell_space_radius_um"):
            raise ValueError(  # with fine_zone 'auto' it still sizes the refined mesh
                f"cell_space_radius_um {self.cell_space_radius_um} sizes the cell spaces, and seeding 'uniform' "
                f"with fine_zone {self.fine_zone!r} has none (add seeding 'cell-spaces' or leave it out)"
            )
        if self.cell_capacity is not None and self.cell_capacity < self.cell_count:
            raise ValueError(f"cell_capacity {self.cell_capacity} is below the seeded cell_count {self.cell_count}")
        if (self.disc_diameter_mm is None) != (self.disc_thickness_mm is None):
            raise ValueError("give disc_diameter_mm and disc_thickness_mm together (a disc), or neither (a box)")
        return self

    @property
    def time_step_h(self) -> float:
        return self.cycle_h / self.steps_per_cycle

    @property
    def n_steps(self) -> int:
        """Time steps in the culture: whole cycles covering ``days``."""
        import math

        return math.ceil(self.days * 24.0 / self.cycle_h - 1e-9) * self.steps_per_cycle

    def capacity(self) -> float:
        """The logistic cap: ``cell_capacity``, or ``N0 (1 + 2^(240 h / T_d))`` (inflection at day 10)."""
        if self.cell_capacity is not None:
            return float(self.cell_capacity)
        if self.doubling_time_h is None:
            return float("inf")
        return self.cell_count * (1.0 + 2.0 ** (240.0 / self.doubling_time_h))
