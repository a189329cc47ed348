"""Derived design variables: keys that follow another variable by a relation (TOML
``[optimize.derived.KEY]``), so the optimiser searches the independent variable only.

The thesis' optimiser moved strut modulus and thickness independently, though raising the collagen
content raises both (Herrera et al. 2019; thesis section 4). A derived key follows one design
variable (``of``), which is either a cell-matrix key itself or a latent variable of the user's
(e.g. ``collagen_wt_percent``) that only derived keys read. Relations:

* ``power``: ``y = coefficient * x ** exponent``;
* ``table``: linear interpolation in a CSV whose columns are named after the two keys; the ``of``
  column must be strictly monotone (interpolation inverts the table where it was measured the
  other way round), and the variable's bounds must lie within it;
* ``eq11-eq13`` (``strut_thickness_um`` of ``strut_modulus_mpa``): the thickness that gives the
  target macroscopic ``target_E_star_Pa`` by Eq. 1.1, ``E* = Es C1 rho^n`` (constants of thesis
  Table 1.2, Harley 2007a by default), with Eq. 1.3, ``rho = 8.19 (t / Ps)^2``:
  ``t = Ps sqrt((E* / (Es C1))^(1/n) / 8.19)``.

Every relation is checked over its variable's whole range when the config is read: it must stay
finite and positive, within the key's own ``range`` if given, and give valid designs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from pcslab.configmodel import ConfigModel

#: points of a variable's range at which a relation is checked
CHECK_POINTS = 201


class DerivedVariable(ConfigModel):
    of: str = Field(description="the design variable this key follows")
    relation: Literal["power", "table", "eq11-eq13"]
    coefficient: float | None = Field(None, description="power: y = coefficient * x ** exponent")
    exponent: float | None = None
    table_csv: str | None = Field(None, description="table: CSV with a column per key")
    target_E_star_Pa: float | None = Field(None, gt=0, description="eq11-eq13: the macroscopic E* kept")
    constants: str = Field("Harley 2007a", description="eq11-eq13: Table 1.2's row for C1 and n")
    range: tuple[float, float] | None = Field(None, description="the values the key may take")

    @model_validator(mode="after")
    def _complete(self):
        from pcslab.reference import FOAM_CONSTANTS

        needs = {"power": ("coefficient", "exponent"), "table": ("table_csv",), "eq11-eq13": ("target_E_star_Pa",)}[
            self.relation
        ]
        missing = [k for k in needs if getattr(self, k) is None]
        if missing:
            raise ValueError(f"the {self.relation} relation needs {', '.join(missing)}")
        if self.relation == "eq11-eq13" and self.constants not in FOAM_CONSTANTS:
            raise ValueError(f"unknown constants {self.constants!r}; choose one of {sorted(FOAM_CONSTANTS)}")
        if self.range is not None and not self.range[0] < self.range[1]:
            raise ValueError(f"range must be [low, high] with low < high, got {list(self.range)}")
        return self


def _table(relation: DerivedVariable, key: str) -> tuple[np.ndarray, np.ndarray]:
    """The table's ``of`` column (increasing) and the key's column."""
    import pandas as pd

    path = Path(relation.table_csv)
    try:
        frame = pd.read_csv(path)
    except (OSError, ValueError) as e:
        raise ValueError(f"cannot read the table {str(path)!r} of {key!r}: {e}") from None
    for column in (relation.of, key):
        if column not in frame:
            raise ValueError(f"the table {str(path)!r} has no column {column!r} (it has {list(frame.columns)})")
    x, y = frame[relation.of].to_numpy(float), frame[key].to_numpy(float)
    step = np.diff(x)
    if len(x) < 2 or not (np.all(step > 0) or np.all(step < 0)):
        raise ValueError(
            f"the table {str(path)!r} is not strictly monotone in {relation.of!r}, so {key!r} "
            "cannot be read from it as a function of it"
        )
    order = np.argsort(x)
    return x[order], y[order]


def evaluate(key: str, relation: DerivedVariable, x, base: dict) -> np.ndarray:
    """The derived key's values at the variable's values ``x`` (``base``: the other keys)."""
    x = np.asarray(x, dtype=float)
    if relation.relation == "power":
        return relation.coefficient * x**relation.exponent
    if relation.relation == "table":
        xs, ys = _table(relation, key)
        if x.min() < xs[0] or x.max() > xs[-1]:
            raise ValueError(
                f"{relation.of} = {x.min():g}..{x.max():g} leaves the table of {key!r} ({xs[0]:g}..{xs[-1]:g})"
            )
        return np.interp(x, xs, ys)
    from pcslab.geometry.density import EQ13_COEFFICIENT
    from pcslab.reference import FOAM_CONSTANTS

    c = FOAM_CONSTANTS[relation.constants]
    rho = (relation.target_E_star_Pa / (x * 1e6 * c["C1"])) ** (1.0 / c["n"])  # Eq. 1.1 inverted
    return base["pore_size_um"] * np.sqrt(rho / EQ13_COEFFICIENT)  # Eq. 1.3 inverted


def derive(derived: dict, params: dict, base: dict) -> dict:
    """The derived keys' values of one design."""
    return {key: float(evaluate(key, r, params[r.of], {**base, **params})) for key, r in derived.items()}


def check(derived: dict, variables: dict, base: dict, valid) -> None:
    """Each relation over its variable's range: finite, positive, in ``range``; ``valid(key,
    value)`` raises ValueError for a value that is not a valid design."""
    for key, relation in derived.items():
        lo, hi = variables[relation.of]
        x = np.linspace(lo, hi, CHECK_POINTS)
        y = evaluate(key, relation, x, base)
        if not np.all(np.isfinite(y)) or np.any(y <= 0):
            bad = x[~(np.isfinite(y) & (y > 0))][0]
            raise ValueError(
                f"the {relation.relation} relation of {key!r} gives {evaluate(key, relation, [bad], base)[0]:g} "
                f"at {relation.of} = {bad:g}: it must stay finite and positive over [{lo:g}, {hi:g}]"
            )
        if relation.range is not None:
            outside = (y < relation.range[0]) | (y > relation.range[1])
            if outside.any():
                i = int(np.flatnonzero(outside)[0])
                raise ValueError(
                    f"the {relation.relation} relation of {key!r} gives {y[i]:.4g} at {relation.of} = "
                    f"{x[i]:g}, outside its range {list(relation.range)}"
                )
        for value in (float(y.min()), float(y.max())):
            valid(key, value)


def is_latent(key: str) -> bool:
    """A variable that is not a cell-matrix key (read only by derived keys)."""
    from pcslab.studies.cells import CellsConfig

    return key not in CellsConfig.model_fields
