"""Compare a computed E* with experiment (Harley 2007a) and the foam laws of Table 1.2."""

from __future__ import annotations

from pcslab.reference import FOAM_CONSTANTS, HARLEY_2007A, foam_modulus_Pa

#: Harley's pore sizes are matched when within this many um of the model's.
PORE_SIZE_MATCH_UM = 5.0


def harley_match(pore_size_um: float) -> int | None:
    """The pore size of Harley 2007a's Table 1.1 nearest ``pore_size_um``, if within
    ``PORE_SIZE_MATCH_UM``; else None."""
    match = [ps for ps in HARLEY_2007A if abs(ps - pore_size_um) <= PORE_SIZE_MATCH_UM]
    return min(match, key=lambda p: abs(p - pore_size_um)) if match else None


def modulus_comparison(
    E_star_Pa: float,
    pore_size_um: float,
    strut_modulus_mpa: float,
    relative_density_eq13: float,
    relative_density_exact: float,
) -> list[dict]:
    """Rows ``source, E_star_Pa, ratio`` (pcslab / reference).

    The foam laws are evaluated at the Eq. 1.3 relative density, as the thesis' Table 3.3 does,
    and at the exact density of the simulated geometry.
    """
    rows = [{"source": "pcslab", "relative_density": relative_density_exact, "E_star_Pa": E_star_Pa, "ratio": 1.0}]
    ps = harley_match(pore_size_um)
    if ps is not None:
        mean, sd = HARLEY_2007A[ps]["E_star_Pa"]
        rows.append(
            {
                "source": f"Harley 2007a experiment (Ps = {ps} um, sd {sd} Pa)",
                "relative_density": HARLEY_2007A[ps]["relative_density"][0],
                "E_star_Pa": float(mean),
                "ratio": E_star_Pa / mean,
            }
        )
    for source in FOAM_CONSTANTS:
        for label, rho in (("Eq. 1.3", relative_density_eq13), ("exact", relative_density_exact)):
            e = foam_modulus_Pa(rho, strut_modulus_mpa, source)
            rows.append(
                {
                    "source": f"{source}, Eq. 1.1 at rho {label}",
                    "relative_density": rho,
                    "E_star_Pa": e,
                    "ratio": E_star_Pa / e,
                }
            )
    return rows
