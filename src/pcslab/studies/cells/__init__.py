"""Cell-matrix interactions: contractile cells as pairs of forces on strut nodes."""

from pcslab.studies.cells.config import CellsConfig, CellSpaceConfig
from pcslab.studies.cells.placement import (
    CellPairs,
    CellSpace,
    PartnerSearch,
    pair_loads,
    pairs_from_csv,
    pairs_to_csv,
    random_pairs,
)
from pcslab.studies.cells.results import buckled_struts, physical_validity
from pcslab.studies.cells.study import CellResult, CellStudy

__all__ = [
    "CellPairs",
    "CellResult",
    "CellSpace",
    "CellSpaceConfig",
    "CellStudy",
    "CellsConfig",
    "PartnerSearch",
    "buckled_struts",
    "pair_loads",
    "pairs_from_csv",
    "pairs_to_csv",
    "physical_validity",
    "random_pairs",
]
