"""A measured set: scaffolds (pore size, relative density) and what was measured on each, mean and SD.

The built-in set is Harley et al. 2007a (thesis Table 1.1, :data:`pcslab.reference.HARLEY_2007A`);
another comes from a CSV with one row per scaffold and the units in the column names::

    pore_size_um,relative_density,relative_density_sd,E_star_Pa,E_star_sd_Pa,buckling_strain,buckling_strain_sd
    96,0.0058,0.0003,206,36,0.079,0.017

Columns of an observable come in pairs (value, SD); an empty cell is "not measured here".
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field
from pathlib import Path

from pcslab.errors import InputError

#: observable -> (value column, SD column, unit); the keys of pcslab.reference.HARLEY_2007A
OBSERVABLES = {
    "E_star": ("E_star_Pa", "E_star_sd_Pa", "Pa"),
    "buckling_stress": ("buckling_stress_Pa", "buckling_stress_sd_Pa", "Pa"),
    "buckling_strain": ("buckling_strain", "buckling_strain_sd", "-"),
    "plateau_modulus": ("plateau_modulus_Pa", "plateau_modulus_sd_Pa", "Pa"),
}
SCAFFOLD_COLUMNS = ("pore_size_um", "relative_density", "relative_density_sd")


@dataclass(frozen=True)
class MeasuredScaffold:
    """One scaffold: its pore size (um), relative density (mean, SD) and ``values``:
    observable -> (mean, SD) in the units of :data:`OBSERVABLES`."""

    pore_size_um: float
    relative_density: float
    relative_density_sd: float
    values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class MeasuredSet:
    source: str
    scaffolds: tuple

    def measured(self, observable: str) -> list:
        """The scaffolds on which ``observable`` was measured."""
        return [s for s in self.scaffolds if observable in s.values]

    def table(self) -> list[dict]:
        """One row per scaffold, in the CSV's columns."""
        rows = []
        for s in self.scaffolds:
            row = {
                "pore_size_um": s.pore_size_um,
                "relative_density": s.relative_density,
                "relative_density_sd": s.relative_density_sd,
            }
            for name, (value, sd) in s.values.items():
                row[OBSERVABLES[name][0]], row[OBSERVABLES[name][1]] = value, sd
            rows.append(row)
        return rows


def harley_2007a() -> MeasuredSet:
    """Harley et al. 2007a's four pore sizes (thesis Table 1.1), mean +- SD."""
    from pcslab.reference import HARLEY_2007A

    scaffolds = []
    for ps, data in HARLEY_2007A.items():
        rho, rho_sd = data["relative_density"]
        values = {name: tuple(map(float, data[columns[0]])) for name, columns in OBSERVABLES.items()}
        scaffolds.append(MeasuredScaffold(float(ps), float(rho), float(rho_sd), values))
    return MeasuredSet("Harley et al. 2007a (thesis Table 1.1), mean +- SD", tuple(scaffolds))


def _number(text: str, where: str) -> float | None:
    text = text.strip()
    if not text:
        return None
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where} is {text!r}, not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where} is {text}; give a finite number")
    return value


def read_measurements(path: str | Path) -> MeasuredSet:
    """The measured set in the CSV ``path`` (columns: :data:`SCAFFOLD_COLUMNS` and pairs of
    :data:`OBSERVABLES`); every mistake refused in one line naming the row and column."""
    import csv

    from pcslab.io.config import read_user_file

    name = f"measurements {str(path)!r}"
    data = read_user_file(Path(path), "measurements file")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(
            f"{name} is not a text (UTF-8) CSV file: byte {e.start} is {data[e.start : e.start + 1]!r}"
        ) from None
    try:
        reader = iter(list(csv.reader(io.StringIO(text))))
    except csv.Error as e:
        raise InputError(f"{name} is not a CSV table pcslab can read: {e}") from None
    header = [h.strip() for h in next(reader, [])]
    known = set(SCAFFOLD_COLUMNS) | {c for v, s, _ in OBSERVABLES.values() for c in (v, s)}
    unknown = [h for h in header if h not in known]
    if unknown:
        raise InputError(
            f"{name}: unknown column {unknown[0]!r}; columns are {', '.join(SCAFFOLD_COLUMNS)} and "
            f"pairs of {', '.join(f'{v}/{s}' for v, s, _ in OBSERVABLES.values())}"
        )
    for column in ("pore_size_um", "relative_density"):
        if column not in header:
            raise InputError(f"{name} has no column {column!r} (the model is built from it)")
    for value, sd, _ in OBSERVABLES.values():
        if (value in header) != (sd in header):
            have, missing = (value, sd) if value in header else (sd, value)
            raise InputError(f"{name} has column {have!r} without {missing!r}: every measured value needs its SD")
    scaffolds = []
    for i, row in enumerate(reader, start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise InputError(f"{name} row {i} has {len(row)} cells; the header has {len(header)}")
        cells = {h: _number(c, f"{name} row {i}, {h}") for h, c in zip(header, row)}
        ps, rho = cells["pore_size_um"], cells["relative_density"]
        if ps is None or not ps > 0:
            raise InputError(f"{name} row {i}: pore_size_um must be positive, got {ps}")
        if rho is None or not 0 < rho < 1:
            raise InputError(f"{name} row {i}: relative_density must lie in (0, 1), got {rho}")
        rho_sd = cells.get("relative_density_sd") or 0.0
        if rho_sd < 0:
            raise InputError(f"{name} row {i}: relative_density_sd must not be negative, got {rho_sd}")
        values = {}
        for obs, (value, sd, _) in OBSERVABLES.items():
            v, s = cells.get(value), cells.get(sd)
            if v is None and s is None:
                continue
            if v is None or s is None:
                raise InputError(f"{name} row {i}: {value} and {sd} come together (one of them is empty)")
            if not s > 0:
                raise InputError(f"{name} row {i}: {sd} must be positive (it weighs the residual), got {s}")
            if not v > 0:
                raise InputError(f"{name} row {i}: {value} must be positive (compression counts positive), got {v}")
            values[obs] = (v, s)
        scaffolds.append(MeasuredScaffold(ps, rho, rho_sd, values))
    if not scaffolds:
        raise InputError(f"{name} has no rows of data")
    return MeasuredSet(f"{path}", tuple(scaffolds))


def comparison_row(
    s: MeasuredScaffold, observable: str, model: float, effective_sd: float, fitted: bool, source: str
) -> dict:
    """One row of a calibration's table: scaffold ``s``'s measured ``observable`` against ``model``,
    the residual in ``effective_sd``."""
    mean, sd = s.values[observable]
    return {
        "pore_size_um": s.pore_size_um,
        "observable": observable,
        "unit": OBSERVABLES[observable][2],
        "measured": mean,
        "measured_sd": sd,
        "effective_sd": effective_sd,
        "model": model,
        "residual_sd": (model - mean) / effective_sd,
        "model_over_measured": model / mean,
        "fitted": fitted,
        "model_source": source,
    }
