"""A sweep's plan: the cases (one variable at a time, or a grid), their replicates and seeds.

A sweep config (TOML)::

    [base]                      # any cell-matrix keys; defaults are the nominal case
    cell_count = 1000
    [sweep]
    replicates = 20
    seed = 1
    [sweep.variables]           # one at a time, the others at their base values
    strut_modulus_mpa = [0.1, 0.5, 1, 5, 10]
    [sweep.grid]                # or a full factorial over these
    strut_thickness_um = [2, 3]

Every case is identified by a stable ``case_id`` (``base``, ``strut_modulus_mpa=0.5``,
``grid:strut_thickness_um=2,cell_count=500``) so that a restarted sweep finds what is done.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import Field, field_validator, model_validator

from pcslab.configmodel import ConfigModel
from pcslab.errors import InputError
from pcslab.io.config import build_config
from pcslab.studies.cells import CellsConfig


class SweepSettings(ConfigModel):
    replicates: int = Field(20, ge=1, le=100_000, description="simulations per value")
    seed: int = Field(1, ge=0, description="seed of the whole sweep; each simulation's seed derives from it")
    common_random_numbers: bool = Field(
        False, description="the same cell placements (seeds) for every value of a variable"
    )
    variables: dict[str, list[Any]] = Field(default_factory=dict)
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    include_base: bool = Field(True, description="also run the base case")

    @field_validator("variables", "grid")
    @classmethod
    def _known(cls, v):
        for key, values in v.items():
            if key not in CellsConfig.model_fields or key in ("seed", "pairs_csv", "snap_tolerance_um"):
                raise ValueError(f"{key!r} is not a cell-matrix key that can be swept")
            if not isinstance(values, list) or not values:
                raise ValueError(f"{key!r} needs a non-empty list of values, got {values!r}")
            seen = []
            for value in values:
                if value in seen:
                    raise ValueError(f"{key!r} lists the value {value!r} twice")
                seen.append(value)
        return v


@dataclass(frozen=True)
class Case:
    index: int
    case_id: str
    variable: str
    value: Any
    config: CellsConfig


def _label(value) -> str:
    return json.dumps(value) if not isinstance(value, str) else value


#: keys a case's value makes unread, set back to their defaults in that case: cell spaces of their
#: own replace the base's one cell space
REPLACES = {"cell_spaces": ("cell_space_center_um", "cell_space_radius_um")}


def _replaced(base_values: dict, over: dict) -> dict:
    """The base's keys that ``over`` makes unread, at their defaults."""
    fields = CellsConfig.model_fields
    return {
        k: fields[k].get_default(call_default_factory=True)
        for key in over
        if over[key]
        for k in REPLACES.get(key, ())
        if k not in over
    }


def build_cases(base: CellsConfig, settings: SweepSettings) -> list[Case]:
    """The base case, then each variable's values in order, then the grid's combinations."""
    base_values = base.model_dump()
    raw = []
    if settings.include_base:
        raw.append(("base", "base", None, {}))
    for name, values in settings.variables.items():
        for v in values:
            raw.append((f"{name}={_label(v)}", name, v, {name: v}))
    if settings.grid:
        names = list(settings.grid)
        for combo in itertools.product(*(settings.grid[n] for n in names)):
            over = dict(zip(names, combo))
            label = ",".join(f"{n}={_label(v)}" for n, v in over.items())
            raw.append((f"grid:{label}", "grid", label, over))
    cases, seen = [], set()
    for i, (case_id, variable, value, over) in enumerate(raw):
        if case_id in seen:
            raise InputError(f"case {case_id!r} appears twice in the sweep")
        seen.add(case_id)
        try:
            cfg = build_config(CellsConfig, {**base_values, **_replaced(base_values, over), **over})
        except InputError as e:
            raise InputError(f"sweep case {case_id!r}: {e}") from None
        same = [c for c in cases if c.variable == variable and c.config == cfg]
        if same and variable != "base":
            raise InputError(f"sweep cases {same[0].case_id!r} and {case_id!r} are the same simulation")
        cases.append(Case(i, case_id, variable, value, cfg))
    if not cases:
        raise InputError("the sweep has no cases: give [sweep.variables], [sweep.grid] or include_base = true")
    total = len(cases) * settings.replicates
    if total > MAX_SIMULATIONS:
        raise InputError(
            f"the sweep has {len(cases)} cases x {settings.replicates} replicates = {total:,} "
            f"simulations, more than {MAX_SIMULATIONS:,}; give fewer values or replicates"
        )
    return cases


#: the most simulations one sweep may plan (each becomes a row file)
MAX_SIMULATIONS = 1_000_000


def simulation_seed(sweep_seed: int, case: Case, replicate: int, common: bool) -> int:
    """An independent, recorded seed per simulation (or per replicate with common random numbers)."""
    key = [sweep_seed, replicate] if common else [sweep_seed, replicate, _stable_int(case.case_id)]
    return int(np.random.SeedSequence(key).generate_state(1, dtype=np.uint32)[0])


def _stable_int(text: str) -> int:
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


#: keys that change only the cells, not the scaffold, its mesh or its factorisation
CELL_ONLY_KEYS = ("cell_count", "cell_force_nn", "seed", "pairs_csv", "snap_tolerance_um", "max_separation_um")


def scaffold_key(cfg: CellsConfig) -> str:
    """Configs with equal keys share one scaffold and one factorisation."""
    values = {k: v for k, v in cfg.model_dump().items() if k not in CELL_ONLY_KEYS}
    return hashlib.sha256(json.dumps(values, sort_keys=True, default=str).encode()).hexdigest()[:16]


class SweepConfig(ConfigModel):
    """The whole sweep file: ``[base]`` and ``[sweep]``."""

    base: CellsConfig = Field(default_factory=CellsConfig)
    sweep: SweepSettings = Field(default_factory=SweepSettings)
    label: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _analysis_keys_in_base(cls, data):
        from pcslab.studies.legacy_keys import move_analysis_keys

        return move_analysis_keys(data, "sweep")

    def fingerprint(self) -> str:
        """What must not change between a sweep and its resumption (replicates may grow)."""
        d = self.model_dump()
        d["sweep"].pop("replicates")
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]
