"""``pcslab calibrate``: the periodic buckling it rests on, the Es scaling, recovering known parameters, the
uncertainties it reports, and the command.

Fits run on the periodic cubic lattice (one vertex per period: a solve takes a fraction of a second);
the physics checks also on the Kelvin lattice.
"""

import json

import numpy as np
import pytest

from pcslab.cli.main import main
from pcslab.studies.calibrate import CalibrationConfig, MeasuredScaffold, MeasuredSet, calibrate
from pcslab.studies.calibrate.observables import model_observables, scaffold_model
from pcslab.studies.periodic_buckling import periodic_buckling

#: two scaffolds of Harley-like densities (Table 1.1 spans 0.0058-0.0062)
SCAFFOLDS = ((110.0, 0.0058), (96.0, 0.0062))
TINY = {"cell": "cubic", "divisions": 4, "crush": False, "propagate_density_sd": False}


def synthetic(
    cfg: CalibrationConfig,
    strut_modulus_mpa: float,
    node_area_ratio: float,
    relative_sd=0.1,
    observables=("E_star", "buckling_strain"),
) -> MeasuredSet:
    """ "Measurements" made by the model itself at known parameters, each with an SD of ``relative_sd``."""
    keys = {"E_star": "E_star_Pa", "buckling_strain": "buckling_strain", "buckling_stress": "buckling_stress_Pa"}
    scaffolds = []
    for ps, rho in SCAFFOLDS:
        o = model_observables(cfg, ps, rho, strut_modulus_mpa, node_area_ratio)
        values = {name: (o[keys[name]], relative_sd * o[keys[name]]) for name in observables}
        scaffolds.append(MeasuredScaffold(ps, rho, 0.0003, values))
    return MeasuredSet("synthetic", tuple(scaffolds))


# --- the model: what makes (Es, r) separable -------------------------------------------------------


@pytest.mark.parametrize("cell", ["kelvin", "cubic"])
def test_modulus_scales_E_and_buckling_stress_but_not_buckling_strain(cell):
    # linear elasticity: K and K_sigma (from forces ~ Es) both scale with Es, so the critical strain
    # does not; E* and sigma_el = E* eps_el are proportional to Es
    cfg = CalibrationConfig(cell=cell, divisions=4, crush=False)
    a = model_observables(cfg, 110.0, 0.0059, 2.0, 3.0)
    b = model_observables(cfg, 110.0, 0.0059, 6.0, 3.0)
    np.testing.assert_allclose(b["E_star_Pa"] / a["E_star_Pa"], 3.0, rtol=1e-9)
    np.testing.assert_allclose(b["buckling_stress_Pa"] / a["buckling_stress_Pa"], 3.0, rtol=1e-7)
    np.testing.assert_allclose(b["buckling_strain"], a["buckling_strain"], rtol=1e-7)
    # ... while node thickening moves the buckling strain (Kelvin: 0.235 -> 0.165 from r = 1 to 3, 4
    # elements per strut, docs/validation.md), so E* and eps_el together separate Es from r
    uniform = model_observables(cfg, 110.0, 0.0059, 2.0, 1.0)
    assert abs(a["buckling_strain"] / uniform["buckling_strain"] - 1.0) > 0.1


def test_bloch_waves_of_half_periods_are_the_supercells_modes():
    # a volume of 2 x 2 x 2 periods holds exactly the waves f in {0, 1/2}^3 of one period (plus its
    # macroscopic strains, the zero wave of both): its first bifurcation is theirs
    cfg = CalibrationConfig(cell="kelvin", divisions=2, parameters=["strut_modulus_mpa"], crush=False)
    model = scaffold_model(cfg, 110.0, 0.0059, 5.28, 1.0)
    halves = np.array([f for f in np.ndindex(2, 2, 2) if any(f)], float) / 2
    one = periodic_buckling(model, scan=halves)
    two = periodic_buckling(model, scan=np.empty((0, 3)), cells=2)
    np.testing.assert_allclose(one.strain, two.strain, rtol=1e-6)
    np.testing.assert_allclose(one.E_star_Pa, two.E_star_Pa, rtol=1e-9)


def test_long_wave_limit_of_the_cubic_lattice_is_loss_of_ellipticity():
    # only the columns carry the load; with one element per strut the geometric stiffness is the
    # string term P / L alone, so a long transverse wave along the load axis is neutral when the
    # acoustic tensor C_xyxy + sigma_yy vanishes: sigma_cr = -G_xy, eps_cr = G_xy / E_y
    from pcslab.studies.periodic import PeriodicCell

    cfg = CalibrationConfig(
        cell="cubic", divisions=1, beam="euler-bernoulli", parameters=["strut_modulus_mpa"], crush=False
    )
    model = scaffold_model(cfg, 100.0, 0.006, 5.0, 1.0)
    c = PeriodicCell(model).elastic_constants()
    b = periodic_buckling(model, scan=np.array([[0.0, 1e-3, 0.0]]))
    np.testing.assert_allclose(b.strain, c["G_xy_Pa"] / c["E_y_Pa"], rtol=1e-4)  # O(f^2) off the limit


def test_small_specimen_route_gives_the_spring_model_modulus():
    # a cubic cube between rough plates is its vertical struts as springs (thesis Eq. 2.6-2.9, exact
    # for uniform struts: docs/validation.md); the 1/8 corner of 2^3 cells is that cube
    from pcslab.reference import cubic_spring_modulus_Pa

    cfg = CalibrationConfig(
        cell="cubic", divisions=4, parameters=["strut_modulus_mpa"], specimen="eighth", specimen_cells=2, crush=False
    )
    o = model_observables(cfg, 100.0, 0.006, 5.0, 1.0)
    E = cubic_spring_modulus_Pa(5.0, o["strut_thickness_um"], 100.0, (2, 2, 2))
    np.testing.assert_allclose(o["E_star_Pa"], E, rtol=1e-6)
    assert 0 < o["buckling_strain"] < 0.1
    np.testing.assert_allclose(o["buckling_stress_Pa"], o["E_star_Pa"] * o["buckling_strain"], rtol=1e-12)


# --- the fit ---------------------------------------------------------------------------------------


def test_recovers_known_parameters_from_a_different_start():
    cfg = CalibrationConfig(**TINY, strut_modulus_mpa=3.0, node_area_ratio=1.5)
    # 2 % SDs: the cubic lattice's buckling strain moves little with r (0.00092 -> 0.00125 from r = 1
    # to 3), so 10 % SDs would leave r undetermined (relative SD 0.49), as the verdict then says
    measured = synthetic(cfg, 6.0, 3.0, relative_sd=0.02)
    cal = calibrate(cfg, measured)
    r = cal.result
    # noise-free data: the optimum is the truth, to the least-squares tolerances (xtol 1e-6)
    np.testing.assert_allclose(r.values["strut_modulus_mpa"], 6.0, rtol=1e-4)
    np.testing.assert_allclose(r.values["node_area_ratio"], 3.0, rtol=1e-4)
    assert r.chi2 < 1e-6
    assert r.determined == {"strut_modulus_mpa": True, "node_area_ratio": True}, r.statements
    # chi2 = 0 < dof: no Birge inflation, the SDs are the measured SDs' alone
    assert r.sd_inflation == 1.0 and all(0 < r.relative_sd[n] < cfg.determined_rsd for n in r.names)


def test_modulus_data_alone_do_not_separate_Es_from_node_thickening():
    # E* (and sigma_el) are Es f(r): without the buckling strain only the product is fixed
    cfg = CalibrationConfig(**TINY, fit=["E_star"], strut_modulus_mpa=3.0, node_area_ratio=1.5)
    cal = calibrate(cfg, synthetic(cfg, 6.0, 3.0, observables=("E_star",)))
    r = cal.result
    assert r.determined == {"strut_modulus_mpa": False, "node_area_ratio": False}, r.statements
    assert all("product" in r.statements[n] for n in r.names)
    assert r.condition_number > 1e3


@pytest.mark.parametrize("scatter", [0.0, 0.2])
def test_reported_sd_is_the_closed_form_of_a_one_parameter_fit(scatter):
    # Es alone from E* alone, r held: E*_i = Es a_i, data m_i = Es0 a_i / w_i with SD p m_i. Least
    # squares in z = Es / Es0 minimises sum (z w_i - 1)^2 / p^2: z = sum w / sum w^2,
    # SD = p Es0 / sqrt(sum w^2), times the Birge ratio sqrt(chi2 / dof) when that exceeds 1
    p, es0 = 0.1, 6.0
    cfg = CalibrationConfig(
        **TINY, parameters=["strut_modulus_mpa"], fit=["E_star"], node_area_ratio=2.0, strut_modulus_mpa=3.0
    )
    clean = synthetic(cfg, es0, 2.0, relative_sd=p, observables=("E_star",))
    w = np.array([1.0 / (1.0 + scatter), 1.0 / (1.0 - scatter)])
    scaffolds = tuple(
        MeasuredScaffold(
            s.pore_size_um,
            s.relative_density,
            0.0,
            {"E_star": (s.values["E_star"][0] / wi, p * s.values["E_star"][0] / wi)},
        )
        for s, wi in zip(clean.scaffolds, w)
    )
    r = calibrate(cfg, MeasuredSet("synthetic", scaffolds)).result
    z = w.sum() / (w**2).sum()
    chi2 = ((z * w - 1.0) ** 2).sum() / p**2
    np.testing.assert_allclose(r.values["strut_modulus_mpa"], z * es0, rtol=1e-6)
    np.testing.assert_allclose(r.chi2, chi2, rtol=1e-5, atol=1e-10)
    np.testing.assert_allclose(
        r.sd["strut_modulus_mpa"], p * es0 / np.sqrt((w**2).sum()) * max(1.0, np.sqrt(chi2)), rtol=1e-5
    )


def test_harley_table_is_the_default_measured_set():
    from pcslab.reference import HARLEY_2007A
    from pcslab.studies.calibrate.study import measured_set

    m = measured_set(CalibrationConfig())
    assert [s.pore_size_um for s in m.scaffolds] == [96.0, 110.0, 121.0, 151.0]
    s = m.scaffolds[2]  # thesis Table 1.1, 121 um: E* 221 +- 47 Pa, eps_el 0.151 +- 0.055, rho 0.0061 +- 0.0003
    assert s.values["E_star"] == (221.0, 47.0) and s.values["buckling_strain"] == (0.151, 0.055)
    assert (s.relative_density, s.relative_density_sd) == HARLEY_2007A[121]["relative_density"]


# --- the command -----------------------------------------------------------------------------------


def one_line_error(capsys, argv):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err and len(lines) == 1, err
    return lines[0]


def test_help(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["calibrate", "--help"])
    assert stop.value.code == 0 and "--measurements" in capsys.readouterr().out


def write_csv(path, rows):
    path.write_text("\n".join(",".join(map(str, row)) for row in rows) + "\n")
    return str(path)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--fit", "plateau_modulus"], "plateau_modulus cannot be fitted"),
        (["--fit", "E_star", "E_star"], "fit lists 'E_star' more than once"),
        (["--parameters", "banana"], "unknown parameters 'banana'"),
        (["--divisions", "2"], "graded struts need divisions >= 4, got 2"),
        (["--node-area-ratio-bounds", "3", "2"], "bounds of node_area_ratio must satisfy 0 < lower < upper"),
        (["--plate", "frictionless"], "plate 'frictionless' has no meaning for the periodic specimen"),
        (["--crush-cells", "3"], "crush_cells must be even"),
        (["--measurements", "no-such.csv"], "measurements file 'no-such.csv' does not exist"),
    ],
)
def test_bad_input_is_one_line(tmp_path, capsys, argv, message):
    assert message in one_line_error(capsys, ["calibrate", *argv, "--out", str(tmp_path / "o")])


@pytest.mark.parametrize(
    "rows, message",
    [
        (
            [("pore_size_um", "relative_density", "E_star_Pa", "E_star_sd_Pa"), (110, 0.006, 200, -5)],
            "row 2: E_star_sd_Pa must be positive",
        ),
        (
            [("pore_size_um", "relative_density", "E_star_Pa"), (110, 0.006, 200)],
            "has column 'E_star_Pa' without 'E_star_sd_Pa'",
        ),
        ([("pore_size_um", "E_star_Pa", "E_star_sd_Pa"), (110, 200, 20)], "has no column 'relative_density'"),
        ([("pore_size_um", "relative_density", "E_star_kPa"), (110, 0.006, 0.2)], "unknown column 'E_star_kPa'"),
        (
            [("pore_size_um", "relative_density", "E_star_Pa", "E_star_sd_Pa"), (110, "lots", 200, 20)],
            "row 2, relative_density is 'lots', not a number",
        ),
    ],
)
def test_bad_measurement_files_are_one_line(tmp_path, capsys, rows, message):
    csv = write_csv(tmp_path / "m.csv", rows)
    assert message in one_line_error(capsys, ["calibrate", "--measurements", csv, "--out", str(tmp_path / "o")])


def test_tiny_run_writes_its_results(tmp_path):
    cfg = CalibrationConfig(**TINY)
    truth = synthetic(cfg, 6.0, 3.0)
    header = (
        "pore_size_um",
        "relative_density",
        "relative_density_sd",
        "E_star_Pa",
        "E_star_sd_Pa",
        "buckling_strain",
        "buckling_strain_sd",
    )
    rows = [header] + [tuple(row[h] for h in header) for row in truth.table()]
    csv = write_csv(tmp_path / "m.csv", rows)
    out = tmp_path / "o"
    assert (
        main(
            [
                "calibrate",
                "--measurements",
                csv,
                "--cell",
                "cubic",
                "--divisions",
                "4",
                "--crush-cells",
                "2",
                "--crush-strain",
                "0.05",
                "--crush-steps",
                "5",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    es = summary["parameters"]["strut_modulus_mpa"]
    np.testing.assert_allclose(es["value"], 6.0, rtol=1e-3)  # the synthetic truth (density SD propagated)
    assert es["sd"] > 0 and es["determined"] is True
    assert summary["fitted_observables"] == ["E_star", "buckling_strain"]
    assert "C Es rho^2" in summary["prefactor"]["statement"] and summary["seed"] == 0
    assert summary["software"]["pcslab"] and summary["residuals"]["dof"] == 2
    assert len(summary["crush"]["runs"]) == 2  # one crush per scaffold at the fit, reported beside
    import pandas as pd

    table = pd.read_csv(out / "calibration.csv")
    fitted = table[table.fitted]
    assert len(fitted) == 4 and np.all(np.abs(fitted.residual_sd) < 1e-2)
    assert (out / "calibration.png").exists() and (out / "calibration.parquet").exists()
