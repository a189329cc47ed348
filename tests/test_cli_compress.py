"""``pcslab compress`` and ``pcslab size-effect`` end to end."""

import json

import numpy as np
import pandas as pd

from pcslab.cli.main import main
from pcslab.reference import THESIS_TABLE_3_4, cubic_spring_modulus_Pa


def test_compress_writes_curve_summary_comparison(tmp_path):
    out = tmp_path / "c"
    rc = main(
        [
            "compress",
            "--cell",
            "cubic",
            "--pore-size-um",
            "96",
            "--strut-thickness-um",
            "2.55",
            "--strut-modulus-mpa",
            "5.28",
            "--cells",
            "4",
            "--specimen",
            "eighth",
            "--plate",
            "rough",
            "--strain",
            "0.1",
            "--steps",
            "5",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("E_star_Pa", "poisson_ratio", "relative_density", "cells", "specimen", "plate"):
        assert key in s
    # spring model of the whole 4^3 specimen (Eq. 2.6-2.9), which the corner reproduces
    np.testing.assert_allclose(s["E_star_Pa"], cubic_spring_modulus_Pa(5.28, 2.55, 96, (4, 4, 4)), rtol=1e-9)
    curve = pd.read_csv(out / "curve.csv")
    assert list(curve.columns) == ["strain", "stress_Pa", "plate_force_uN"] and len(curve) == 6
    np.testing.assert_allclose(curve.strain.iloc[-1], 0.1, rtol=1e-15)
    assert (out / "curve.parquet").exists() and (out / "stress_strain.png").exists() and (out / "deformed.vtu").exists()
    comparison = pd.read_csv(out / "comparison.csv")
    assert comparison.source.str.contains("Harley 2007a experiment").any()  # Ps 96 is in Table 1.1


def test_compress_periodic_and_toml(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(
        '[compression]\ncell = "kelvin"\npore_size_um = 110.0\nstrut_thickness_um = 2.95\n'
        'strut_modulus_mpa = 5.28\nspecimen = "periodic"\nbeam = "euler-bernoulli"\n'
    )
    out = tmp_path / "p"
    assert main(["compress", str(cfg), "--out", str(out), "--no-plot"]) == 0
    s = json.loads((out / "summary.json").read_text())
    np.testing.assert_allclose(s["E_star_Pa"], 72.4932036118744, rtol=1e-9)  # Zhu, Knott & Mills 1997


def test_compress_bad_input(tmp_path, capsys):
    rc = main(["compress", "--cells", "3", "--specimen", "eighth", "--out", str(tmp_path / "x")])
    assert rc == 2 and "even number of cells per axis, got [3, 3, 3]" in capsys.readouterr().err
    rc = main(["compress", "--strain", "1.2", "--out", str(tmp_path / "x")])
    assert rc == 2 and "strain: Input should be less than 1 (got 1.2)" in capsys.readouterr().err


def test_size_effect_command(tmp_path):
    out = tmp_path / "s"
    assert (
        main(
            [
                "size-effect",
                "--pore-size-um",
                "110",
                "--strut-thickness-um",
                "2.95",
                "--sizes",
                "2",
                "3",
                "4",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    frame = pd.read_csv(out / "size_effect.csv")
    assert len(frame) == 6 and set(frame.plate) == {"rough", "frictionless"}
    fr = frame[frame.plate == "frictionless"].sort_values("cells")
    assert np.all(np.diff(fr.E_star_Pa) > 0) and np.all(fr.E_over_periodic < 1)
    assert (out / "size_effect.png").exists()


def test_thesis_cubic_analytic_value_is_the_corner_with_whole_specimen_strain():
    # docs/validation.md: Table 3.4's analytic E* = 2 x the spring model of a 5^3 lattice (the
    # corner with full-section struts), i.e. the strain taken over the whole 10-cell height
    for ps, t in ((96, 2.55), (110, 2.95)):
        np.testing.assert_allclose(
            2 * cubic_spring_modulus_Pa(5.28, t, ps, (5, 5, 5)), THESIS_TABLE_3_4[ps]["analytic"], rtol=3e-4
        )


def test_periodic_summary_and_comparison_use_one_density_and_no_plate(tmp_path, capsys, monkeypatch):
    from pcslab.geometry.density import porosity_percent
    from tests.output_helpers import files_in, printed_files

    monkeypatch.setenv("COLUMNS", "1000")
    out = tmp_path / "p"
    assert (
        main(
            [
                "compress",
                "--cell",
                "kelvin",
                "--pore-size-um",
                "110",
                "--strut-thickness-um",
                "2.95",
                "--specimen",
                "periodic",
                "--out",
                str(out),
                "--no-plot",
            ]
        )
        == 0
    )
    s = json.loads((out / "summary.json").read_text())
    comparison = pd.read_csv(out / "comparison.csv")
    # the infinite Kelvin lattice: rho = (3 pi / sqrt 2) (t / Ps)^2 (pcslab.geometry.density)
    rho = 3 * np.pi / np.sqrt(2) * (2.95 / 110) ** 2
    np.testing.assert_allclose(s["relative_density"], rho, rtol=1e-12)
    np.testing.assert_allclose(comparison.relative_density[comparison.source == "pcslab"], rho, rtol=1e-12)
    np.testing.assert_allclose(s["porosity_percent"], porosity_percent(rho), rtol=1e-12)
    assert s["plate"] is None
    printed = capsys.readouterr().out
    assert "plate" not in printed
    _, names = printed_files(printed)
    assert sorted(names) == files_in(out) and "stress_strain.png" not in names
