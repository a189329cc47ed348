"""A compression curve (:class:`CompressionResult`) and its landmarks (thesis Fig. 1.2B): E* (the initial slope), the
collapse-plateau modulus (least squares over ``PLATEAU_RANGE``, with R^2) and the elastic buckling
point where the two lines meet."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PLATEAU_RANGE = (0.2, 0.5)


@dataclass
class CurveLandmarks:
    E_star_Pa: float
    plateau_modulus_Pa: float = float("nan")
    plateau_intercept_Pa: float = float("nan")
    plateau_r2: float = float("nan")
    buckling_strain: float = float("nan")
    buckling_stress_Pa: float = float("nan")
    plateau_range: tuple = PLATEAU_RANGE

    def summary(self) -> dict:
        return {
            "E_star_Pa": self.E_star_Pa,
            "plateau_modulus_Pa": self.plateau_modulus_Pa,
            "plateau_intercept_Pa": self.plateau_intercept_Pa,
            "plateau_r2": self.plateau_r2,
            "buckling_strain": self.buckling_strain,
            "buckling_stress_Pa": self.buckling_stress_Pa,
            "plateau_range": list(self.plateau_range),
        }


def curve_landmarks(
    strain: np.ndarray, stress: np.ndarray, initial_upto: float = 0.02, plateau: tuple = PLATEAU_RANGE
) -> CurveLandmarks:
    """E* from the initial points, the plateau line over ``plateau`` (or what was reached of it,
    if at least 4 points), and where the two lines meet."""
    s, t = np.asarray(strain, float), np.asarray(stress, float)
    E = initial_modulus(s, t, initial_upto)
    out = CurveLandmarks(E_star_Pa=E)
    pick = (s >= plateau[0]) & (s <= plateau[1])
    if pick.sum() >= 4:
        m, b = np.polyfit(s[pick], t[pick], 1)
        fit = m * s[pick] + b
        ss = np.sum((t[pick] - t[pick].mean()) ** 2)
        out.plateau_modulus_Pa, out.plateau_intercept_Pa = float(m), float(b)
        out.plateau_r2 = float(1 - np.sum((t[pick] - fit) ** 2) / ss) if ss > 0 else 1.0
        out.plateau_range = (float(s[pick].min()), float(s[pick].max()))
        if E > m:
            out.buckling_strain = float(b / (E - m))
            out.buckling_stress_Pa = float(E * out.buckling_strain)
    return out


def initial_modulus(strain: np.ndarray, stress: np.ndarray, upto: float = 0.02) -> float:
    """Slope of a least-squares line through the origin over the points with strain <= ``upto``
    (at least the first nonzero point)."""
    s, t = np.asarray(strain), np.asarray(stress)
    pick = (s > 0) & (s <= max(upto, s[s > 0].min()))
    return float(np.sum(s[pick] * t[pick]) / np.sum(s[pick] ** 2))


@dataclass(frozen=True, eq=False)
class CompressionResult:
    """A compression curve, linear or large-strain, and what it gives (the one result type of
    :func:`~pcslab.studies.compression.compression` and :func:`~pcslab.studies.crush.crush`).
    Stress and force are positive in compression."""

    specimen: str
    plate: str | None  # None for the periodic specimen, which has no plates
    axis: str
    strain: np.ndarray
    stress_Pa: np.ndarray
    plate_force_uN: np.ndarray
    E_star_Pa: float
    poisson_ratio: float
    height_um: float
    area_um2: float
    model: object | None = None
    solution: object | None = None
    landmarks: dict | None = None  # large strain: plateau modulus, buckling point, R^2
    success: bool = True
    message: str = ""
    steps: int = 0
    newton_iterations: int = 0
    snapshots: list | None = None
    stabilisation_energy_ratio: float | None = None  # large strain: viscous work / plate work
    stabilised_steps: int = 0
    raised_stabilisation_steps: int = 0  # large strain: of those, taken with a raised stabilisation
    end_out_of_balance: float = 0.0  # large strain: the viscous forces the last point holds (History)
    stabilisation_warning: str | None = None  # large strain: where they are many times beta (paths.end_warning)
    bifurcation_strain: float | None = None  # large strain: first bifurcation, linear buckling
    plate_contact_nodes: int | None = None  # large strain: nodes beyond a plate's plane at the end
    max_plate_penetration_um: float | None = None  # large strain: the deepest of them over the run
    first_contact_strain: float | None = None  # large strain: first strain with a node beyond a plate's plane
    contact_nodes: np.ndarray | None = None  # large strain: nodes beyond a plate's plane at each point
    final_displacements_um: np.ndarray | None = None  # large strain: translations (n, 3) at the last point
    plates: tuple = ()  # large strain: the plates' contact terms, top first
    elapsed_s: float = 0.0
    solver_report: dict | None = None  # linear: the solver used (and an iterative one's iterations)
    specimen_facts: dict | None = None  # a disc's dimensions and what its cut removed
    strut_contact: dict | None = None  # large strain with strut contact: its report (pcslab.studies.crush)

    def curve_table(self):
        import pandas as pd

        table = {"strain": self.strain, "stress_Pa": self.stress_Pa, "plate_force_uN": self.plate_force_uN}
        if self.strut_contact and "curve" in self.strut_contact:
            table.update(self.strut_contact["curve"])
        return pd.DataFrame(table)

    def summary(self) -> dict:
        out = {
            "specimen": self.specimen,
            "plate": self.plate,
            "axis": self.axis,
            "E_star_Pa": self.E_star_Pa,
            "poisson_ratio": self.poisson_ratio,
            "max_strain_reached": float(self.strain[-1]),
            "height_um": self.height_um,
            "area_um2": self.area_um2,
            "success": self.success,
        }
        out.update(self.solver_report or {})
        out.update(self.specimen_facts or {})
        if self.landmarks:
            out.update(
                self.landmarks,
                message=self.message,
                steps=self.steps,
                newton_iterations=self.newton_iterations,
                stabilisation_energy_ratio=self.stabilisation_energy_ratio,
                stabilised_steps=self.stabilised_steps,
                raised_stabilisation_steps=self.raised_stabilisation_steps,
                end_out_of_balance=self.end_out_of_balance,
                **({"stabilisation_warning": self.stabilisation_warning} if self.stabilisation_warning else {}),
                bifurcation_strain=self.bifurcation_strain,
                plate_contact_nodes=self.plate_contact_nodes,
                max_plate_penetration_um=self.max_plate_penetration_um,
                first_contact_strain=self.first_contact_strain,
            )
        if self.strut_contact:
            out.update({k: v for k, v in self.strut_contact.items() if k != "curve"})
        return out
