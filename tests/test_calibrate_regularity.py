"""``pcslab calibrate`` with the foam regularity A as a parameter: the profile over A, the closed-form Es,
the profile-likelihood SD, recovering known parameters, and a real (tiny) run of the foam route.

The fits' arithmetic is checked on synthetic profiles whose observables are linear in A (the
foams themselves are replaced), where the answers are closed forms; the tiny run then drives the
real foams and crushes and compares its A = 1 point with the Kelvin lattice.
"""

import json

import numpy as np
import pytest

from pcslab.cli.main import main
from pcslab.studies.calibrate import CalibrationConfig, MeasuredScaffold, MeasuredSet, calibrate
from pcslab.studies.calibrate import regularity as reg

SCAFFOLDS = ((110.0, 0.0058), (96.0, 0.0062))
GRID = [1.0, 0.8, 0.6, 0.4, 0.2]


def linear_point(a: float, n: int = 2) -> reg.ProfilePoint:
    """A model linear in A (at Es = 1 MPa): E* rises and the buckling strain falls as A falls, as
    the irregularity study measured (docs/validation.md), with no foam-to-foam scatter."""
    E = np.array([30.0 + 20.0 * (1 - a) + 2.0 * i for i in range(n)])
    return reg.ProfilePoint(
        regularity=a,
        E_star_Pa=E,
        E_star_se_Pa=np.zeros(n),
        E_star_density_slope=np.full(n, 2.0),
        buckling_strain=0.05 + 0.045 * a,
        buckling_strain_se=0.0,
        plateau_modulus_Pa=1.0,
        plateau_modulus_se_Pa=0.0,
        crushes=[{"elapsed_s": 0.0}],
    )


def measured_from(point: reg.ProfilePoint, es: float, relative_sd: float, observables) -> MeasuredSet:
    keys = {"E_star": "E_star_Pa", "buckling_strain": "buckling_strain", "buckling_stress": "buckling_stress_Pa"}
    scaffolds = []
    for i, (ps, rho) in enumerate(SCAFFOLDS):
        o = point.observables(i, es)
        scaffolds.append(
            MeasuredScaffold(
                ps, rho, 0.0003, {name: (o[keys[name]], relative_sd * o[keys[name]]) for name in observables}
            )
        )
    return MeasuredSet("synthetic", tuple(scaffolds))


@pytest.fixture
def linear_foams(monkeypatch):
    monkeypatch.setattr(reg, "profile_point", lambda cfg, measured, a, progress=None: linear_point(a))


def config(**keys) -> CalibrationConfig:
    base = {"parameters": ["strut_modulus_mpa", "regularity"], "propagate_density_sd": False, "crush": False}
    return CalibrationConfig(**{**base, **keys})


def test_parabola_minimum_and_its_unit_rise():
    # chi2 = 4 (A - 0.55)^2 + 3: minimum 0.55, chi2 rises by 1 at |A - 0.55| = 1/2
    a = np.array(GRID)
    best, half_width, at_end = reg.parabola_minimum(a, 4 * (a - 0.55) ** 2 + 3)
    np.testing.assert_allclose([best, half_width], [0.55, 0.5], rtol=1e-12)
    assert not at_end
    _best, _hw, at_end = reg.parabola_minimum(a, a)  # lowest at A = 0.2, the grid's end
    assert at_end


def test_best_modulus_is_the_least_squares_minimum_without_model_scatter():
    from scipy.optimize import minimize_scalar

    cfg = config(fit=["E_star", "buckling_stress", "buckling_strain"])
    point = linear_point(0.6)
    measured = measured_from(linear_point(0.5), 4.0, 0.1, ("E_star", "buckling_stress", "buckling_strain"))
    entries = [(i, o) for i in range(2) for o in cfg.fit]
    es, es_sd, _deviance, chi2, _r, _sd = reg.best_modulus(cfg, measured, point, entries)

    def chi2_of(e):
        model = [point.observables(i, e)[reg.OBSERVABLES[o][0]] for i, o in entries]
        means = [measured.scaffolds[i].values[o][0] for i, o in entries]
        sds = [measured.scaffolds[i].values[o][1] for i, o in entries]
        return float(np.sum(((np.array(model) - means) / sds) ** 2))

    numeric = minimize_scalar(chi2_of, bounds=(0.1, 50), method="bounded", options={"xatol": 1e-10})
    np.testing.assert_allclose(es, numeric.x, rtol=1e-7)  # independent: scipy's bounded search
    np.testing.assert_allclose(chi2, numeric.fun, rtol=1e-9)
    # chi2 is quadratic in Es, so it rises by 1 at one SD: the SD is that curvature's
    np.testing.assert_allclose(chi2_of(es + es_sd) - chi2, 1.0, rtol=1e-5)


def test_with_model_scatter_the_fit_is_the_gaussian_likelihoods():
    """The foams' standard error in the SDs: Es is the minimum of chi2 + sum ln sd^2 (the Gaussian
    -2 ln L, computed here independently), not of chi2 alone, and the profile ranks A by it."""
    from scipy.optimize import minimize_scalar

    cfg = config(fit=["E_star", "buckling_strain"])
    point = linear_point(0.6)
    point.E_star_se_Pa = 0.2 * point.E_star_Pa  # 20 % scatter of the model's E*, scaling with Es
    measured = measured_from(linear_point(0.5), 4.0, 0.1, ("E_star", "buckling_strain"))
    entries = [(i, o) for i in range(2) for o in cfg.fit]
    es, _es_sd, dev, _chi2, _r, _sd = reg.best_modulus(cfg, measured, point, entries)

    def minus_two_log_l(e):
        total = 0.0
        for i, o in entries:
            y, sd_y = measured.scaffolds[i].values[o]
            key = reg.OBSERVABLES[o][0]
            model = point.observables(i, e)[key]
            var = sd_y**2 + point.standard_errors(i, e)[key] ** 2
            total += (model - y) ** 2 / var + np.log(var)
        return total

    numeric = minimize_scalar(minus_two_log_l, bounds=(0.1, 50), method="bounded", options={"xatol": 1e-10})
    np.testing.assert_allclose(es, numeric.x, rtol=1e-6)
    np.testing.assert_allclose(dev, numeric.fun, rtol=1e-9)


def test_recovers_known_regularity_and_modulus(linear_foams):
    # exact data from the linear model at A 0.55, Es 4 MPa. The profile (Es at its best for each A)
    # is nearly but not exactly quadratic in A, as the best Es moves with A: a parabola through
    # three grid points 0.2 apart finds the minimum to about 1e-5
    truth = measured_from(linear_point(0.55), 4.0, 0.05, ("E_star", "buckling_strain"))
    cal = calibrate(config(regularity_grid=GRID), truth)
    np.testing.assert_allclose(cal.result.values["regularity"], 0.55, rtol=1e-4)
    np.testing.assert_allclose(cal.result.values["strut_modulus_mpa"], 4.0, rtol=1e-4)
    np.testing.assert_allclose(cal.result.chi2, 0.0, atol=1e-6)
    assert all(cal.result.determined.values())
    assert cal.profile is not None and len(cal.profile.points) == len(GRID)


def test_regularity_sd_is_the_closed_form_of_a_one_parameter_fit(linear_foams):
    # Es held, A fitted to the buckling strain alone: chi2(A) = sum(((0.05 + 0.045 A - y) / s)^2), so the
    # SD where chi2 rises by 1 is 1 / sqrt(sum(0.045^2 / s^2)); scattered data (chi2 > 0) inflate nothing
    # as long as chi2 / dof <= 1
    measured = measured_from(linear_point(0.5), 4.0, 0.2, ("buckling_strain",))
    scattered = MeasuredSet(
        "scattered",
        tuple(
            MeasuredScaffold(s.pore_size_um, s.relative_density, 0.0, {"buckling_strain": (y, sd)})
            for s, (y, sd) in zip(
                measured.scaffolds,
                [
                    (m * f, m * 0.2)
                    for m, f in zip([v.values["buckling_strain"][0] for v in measured.scaffolds], [1.1, 0.95])
                ],
            )
        ),
    )
    cal = calibrate(config(parameters=["regularity"], fit=["buckling_strain"], regularity_grid=GRID), scattered)
    sds = np.array([s.values["buckling_strain"][1] for s in scattered.scaffolds])
    expected = 1.0 / np.sqrt(np.sum(0.045**2 / sds**2))
    assert cal.result.chi2 / cal.result.dof <= 1
    np.testing.assert_allclose(cal.result.sd["regularity"], expected, rtol=1e-6)
    ys = np.array([s.values["buckling_strain"][0] for s in scattered.scaffolds])
    w = 1 / sds**2
    np.testing.assert_allclose(  # weighted mean of (y - 0.05) / 0.045
        cal.result.values["regularity"], np.sum(w * (ys - 0.05) / 0.045) / np.sum(w), rtol=1e-6
    )


def test_minimum_at_the_grid_end_is_not_determined(linear_foams):
    truth = measured_from(linear_point(1.0), 4.0, 0.05, ("E_star", "buckling_strain"))
    cal = calibrate(config(regularity_grid=[0.8, 0.6, 0.4]), truth)  # the truth lies beyond the grid
    assert cal.result.at_bound["regularity"] and not cal.result.determined["regularity"]
    assert "at its bound 0.8" in cal.result.statements["regularity"]
    assert "at A = 0.8" in cal.result.statements["strut_modulus_mpa"]


def test_tiny_foam_run_end_to_end(tmp_path):
    """The real route on 2^3 foams: files, and A = 1 gives the Kelvin lattice's E* (periodic route)."""
    from pcslab.studies.calibrate.observables import model_observables

    csv = tmp_path / "m.csv"
    csv.write_text(
        "pore_size_um,relative_density,relative_density_sd,E_star_Pa,E_star_sd_Pa,buckling_strain,buckling_strain_sd,"
        "plateau_modulus_Pa,plateau_modulus_sd_Pa\n96,0.0058,0.0003,206,36,0.079,0.017,98,15\n"
        "151,0.0062,0.0005,229,22,0.107,0.022,94,18\n"
    )
    out = tmp_path / "o"
    argv = ["calibrate", "--measurements", str(csv), "--parameters", "strut_modulus_mpa", "regularity"]
    argv += ["--regularity-grid", "1", "0.8", "0.6", "--foams", "2", "--foam-cells", "2", "--crush-cells", "2"]
    assert main([*argv, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    profile = {row["regularity"]: row for row in summary["regularity_profile"]}
    assert sorted(profile) == [0.6, 0.8, 1.0] and profile[1.0]["foams"] == 1 and profile[0.8]["foams"] == 2
    kelvin = model_observables(
        CalibrationConfig(divisions=1, parameters=["strut_modulus_mpa"]), 96.0, 0.0058, 1.0, 1.0
    )["E_star_Pa"]
    np.testing.assert_allclose(profile[1.0]["E_star_per_MPa_Pa_96um"], kelvin, rtol=1e-6)  # Voronoi A=1 is Kelvin
    assert profile[0.6]["E_star_per_MPa_Pa_96um"] > kelvin  # irregular foams are stiffer (Zhu et al. 2000)
    for name in ("calibration.csv", "regularity_profile.csv", "regularity_profile.png", "calibration.png"):
        assert (out / name).exists(), name
    plateau = [row for row in summary["crush"]["rows"] if row["observable"] == "plateau_modulus"]
    assert len(plateau) == 2 and not any(row["fitted"] for row in plateau)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--parameters", "regularity", "--regularity-grid", "1", "0.5"], "needs a regularity_grid of at least 3"),
        (["--parameters", "regularity", "node_area_ratio"], "regularity and node_area_ratio cannot both be fitted"),
        (["--parameters", "regularity", "--cell", "cubic"], "not to cell 'cubic'"),
        (
            ["--regularity", "0.5", "--parameters", "strut_modulus_mpa", "--specimen", "full"],
            "foams are fitted with specimen 'periodic'",
        ),
        (["--regularity", "1.5"], "regularity"),
        (["--parameters", "regularity", "--regularity-grid", "1", "0.5", "1.2"], "must lie in (0, 1], got 1.2"),
    ],
)
def test_bad_foam_input_is_one_line(tmp_path, capsys, argv, message):
    rc = main(["calibrate", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2 and "Traceback" not in err and len(lines) == 1, err
    assert message in lines[0]
