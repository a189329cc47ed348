"""The thesis' linear compression cases (Tables 2.4, 3.1, 3.4) recomputed with pcslab.

Kelvin Ps = 96 um / t = 2.55 um and Ps = 110 um / t = 2.95 um, Es = 5.28 MPa, nu = 0.3; the 1/8
corner of 10 x 10 x 10 cells; rough plate. Solid (Beam188-like) and pipe (Pipe288-like, 0.1 nm
bore) sections, Timoshenko and Euler-Bernoulli beams, struts in 1 or 10 elements (10 puts nodes
along the struts lying in the plate and symmetry planes, which those supports then hold).
The cubic lattices of Table 3.4 against the spring model (Eq. 2.6-2.9).

pcslab's strain is the plate displacement over the height of the model compressed (Eq. 2.5).
The column `x2 (thesis strain)` divides by the whole specimen's height instead, which is what
reproduces the thesis' numbers: see docs/validation.md.

    python examples/thesis_compression.py
"""

import json

import pandas as pd

import pcslab as pl
from pcslab.reference import THESIS_TABLE_3_1, THESIS_TABLE_3_4, cubic_spring_modulus_Pa
from pcslab.studies.compression import compression

ES, NU = 5.28, 0.3


def kelvin_rows():
    rows = []
    for ps, t in ((96, 2.55), (110, 2.95)):
        for section, inner in (("beam", 0.0), ("pipe", 1e-4)):
            for beam in ("timoshenko", "euler-bernoulli"):
                for m in (1, 10):
                    model = pl.Model(
                        pl.mesh_lattice(pl.kelvin_lattice(ps, 10), m),
                        pl.CircularSection(t, inner),
                        pl.LinearElastic(ES, NU),
                        beam=beam,
                    )
                    E = compression(model, "eighth", "rough").E_star_Pa
                    thesis = THESIS_TABLE_3_1[ps][section]
                    rows.append(
                        {
                            "Ps_um": ps,
                            "section": section,
                            "beam": beam,
                            "divisions": m,
                            "E_star_Pa": E,
                            "E_star_thesis_strain_Pa": 2 * E,
                            "thesis_Pa": thesis,
                            "ratio_thesis_strain": 2 * E / thesis,
                        }
                    )
    return pd.DataFrame(rows)


def cubic_rows():
    rows = []
    for ps, t in ((96, 2.55), (110, 2.95)):
        model = pl.Model(pl.mesh_lattice(pl.cubic_lattice(ps, 10), 1), pl.CircularSection(t), pl.LinearElastic(ES, NU))
        E = compression(model, "eighth", "rough").E_star_Pa
        whole = cubic_spring_modulus_Pa(ES, t, ps, (10, 10, 10))  # Eq. 2.6-2.9 for the whole specimen
        corner = cubic_spring_modulus_Pa(ES, t, ps, (5, 5, 5))  # a 5^3 lattice with full-section struts
        rows.append(
            {
                "Ps_um": ps,
                "E_star_Pa": E,
                "spring_whole_10_Pa": whole,
                "spring_5_cubed_full_struts_Pa": corner,
                "x2_spring_5_cubed_Pa": 2 * corner,
                "E_star_thesis_strain_Pa": 2 * E,
                "thesis_pipe_Pa": THESIS_TABLE_3_4[ps]["pipe"],
                "thesis_analytic_Pa": THESIS_TABLE_3_4[ps]["analytic"],
                "ratio_x2_spring_5_cubed_to_thesis": 2 * corner / THESIS_TABLE_3_4[ps]["pipe"],
            }
        )
    return pd.DataFrame(rows)


if __name__ == "__main__":
    pd.set_option("display.width", 160)
    k, c = kelvin_rows(), cubic_rows()
    print(k.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print()
    print(c.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    best = k[(k.beam == "timoshenko") & (k.divisions == 10)]
    print(
        json.dumps(
            {
                "kelvin_max_abs_dev_thesis_strain": float((best.ratio_thesis_strain - 1).abs().max()),
                "cubic_max_abs_dev_x2_spring_5_cubed": float((c.ratio_x2_spring_5_cubed_to_thesis - 1).abs().max()),
            }
        )
    )
