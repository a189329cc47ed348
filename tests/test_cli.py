"""The command line end to end, in a temporary directory; user mistakes print one line."""

import json

import numpy as np
import pandas as pd
import pytest

from pcslab.cli.main import main
from pcslab.io.vtu import read_vtu


def test_lattice_command_writes_summary_vtu_png(tmp_path):
    out = tmp_path / "lat"
    rc = main(
        [
            "lattice",
            "--cell",
            "kelvin",
            "--pore-size-um",
            "150",
            "--cells",
            "2",
            "--strut-thickness-um",
            "3",
            "--divisions",
            "4",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in (
        "cell",
        "pore_size_um",
        "cells",
        "vertices",
        "struts",
        "nodes",
        "elements",
        "strut_length_um",
        "relative_density",
        "relative_density_eq13",
        "porosity_percent",
        "porosity_percent_eq13",
    ):
        assert key in s
    assert s["vertices"] == 144 and s["struts"] == 240  # 4 * 36 and 4 * 36 + 12 * 8
    assert s["nodes"] == 144 + 3 * 240 and s["elements"] == 4 * 240
    np.testing.assert_allclose(s["porosity_percent_eq13"], 100 * (1 - 8.19 * (3 / 150) ** 2), rtol=1e-14)
    mesh = read_vtu(out / "lattice.vtu")
    assert mesh.points.shape == (s["nodes"], 3) and mesh.cells_dict["line"].shape == (s["elements"], 2)
    assert (out / "lattice.png").stat().st_size > 10_000


def test_flags_override_toml(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('cell = "cubic"\npore_size_um = 96.0\ncells = [2, 3, 4]\nstrut_thickness_um = 2.55\n')
    out = tmp_path / "o"
    assert main(["lattice", str(cfg), "--pore-size-um", "100", "--out", str(out), "--no-plot"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["cell"] == "cubic" and s["pore_size_um"] == 100.0 and s["cells"] == [2, 3, 4]
    assert s["vertices"] == 3 * 4 * 5


def test_toml_scaffold_section_is_read(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[scaffold]\ncell = "cubic"\ncells = 2\n')
    out = tmp_path / "o"
    assert main(["lattice", str(cfg), "--out", str(out), "--no-plot"]) == 0
    assert json.loads((out / "summary.json").read_text())["vertices"] == 27


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--pore-size-um", "-3"], "pore_size_um: Input should be greater than 0 (got -3.0)"),
        (["--cells", "0"], "cells: cells must be at least 1 per axis, got 0"),
        (["--cells", "2", "3"], "one integer or three"),
        (["--strut-thickness-um", "80"], "strut thickness 80.0 um must be smaller than the strut length 53.03"),
        (["--aspect-ratio", "0.2"], "aspect_ratio 0.2 is outside the range"),
        (["--divisions", "0"], "divisions: Input should be greater than or equal to 1 (got 0)"),
        (["--fine-zone", "box"], "fine_zone 'box' needs fine_divisions"),
        (["missing.toml"], "config file 'missing.toml' does not exist"),
    ],
)
def test_bad_input_is_one_clear_line(tmp_path, capsys, argv, message):
    rc = main(["lattice", "--out", str(tmp_path / "x"), "--no-plot", *argv])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and "Traceback" not in err and err.count("\n") == 1


def test_unknown_toml_key_is_named(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("pore_sise_um = 3\n")
    assert main(["lattice", str(cfg), "--out", str(tmp_path / "x")]) == 2
    assert "pore_sise_um: Extra inputs are not permitted" in capsys.readouterr().err


def test_demo_runs_the_nominal_cell_matrix_case(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    # thesis Table 2.6
    c = s["config"]
    assert (
        c["strut_modulus_mpa"],
        c["cell_force_nn"],
        c["cell_count"],
        c["strut_thickness_um"],
        c["cell_space_radius_um"],
        c["pore_size_um"],
        c["cells"],
    ) == (5.0, 25.0, 1000, 3.0, 400.0, 150.0, [7, 7, 7])
    assert s["n_cells"] == 1000 == s["n_shortened"] + s["n_lengthened"]
    for name in ("cells.csv", "cells.parquet", "deformed.vtu", "cells.vtu", "deformed.png"):
        assert (out / name).exists()
    printed = capsys.readouterr().out
    assert "k_ce median (N/m)" in printed and "results in" in printed


def test_cells_command(tmp_path):
    out = tmp_path / "cells"
    rc = main(
        [
            "cells",
            "--cells",
            "3",
            "--cell-count",
            "40",
            "--cell-space-radius-um",
            "150",
            "--fine-divisions",
            "4",
            "--supports",
            "free-floating",
            "--seed",
            "3",
            "--out",
            str(out),
            "--no-plot",
        ]
    )
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in (
        "k_ce_mean_N_per_m",
        "k_ce_median_N_per_m",
        "k_ce_geomean_N_per_m",
        "percent_area_contraction",
        "n_cells",
        "n_shortened",
        "n_lengthened",
        "seed",
        "porosity_percent",
        "porosity_percent_eq13",
    ):
        assert key in s
    assert s["seed"] == 3 and s["n_cells"] == 40 and s["max_reaction_uN"] < 1e-12
    table = pd.read_csv(out / "cells.csv")
    assert list(table.columns[:10]) == [
        "ax_um",
        "ay_um",
        "az_um",
        "bx_um",
        "by_um",
        "bz_um",
        "L0_um",
        "L1_um",
        "force_nN",
        "k_ce_N_per_m",
    ]
    # the written cells replay exactly through pairs_csv
    again = tmp_path / "again"
    assert (
        main(
            [
                "cells",
                "--cells",
                "3",
                "--fine-divisions",
                "4",
                "--cell-space-radius-um",
                "150",
                "--supports",
                "free-floating",
                "--pairs-csv",
                str(out / "cells.csv"),
                "--out",
                str(again),
                "--no-plot",
            ]
        )
        == 0
    )
    np.testing.assert_allclose(pd.read_csv(again / "cells.csv").k_ce_N_per_m, table.k_ce_N_per_m, rtol=1e-12)


def test_cells_command_bad_input(tmp_path, capsys):
    rc = main(["cells", "--cells", "3", "--cell-space-center-um", "9000", "9000", "9000", "--out", str(tmp_path)])
    assert rc == 2 and "lies outside the scaffold" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:  # argparse rejects the flag's value itself
        main(["cells", "--cell-spaces", "[{bad json", "--out", str(tmp_path)])
    assert exit_info.value.code == 2 and "not valid JSON" in capsys.readouterr().err


def test_unwritable_output_is_one_clear_line(tmp_path, capsys):
    blocker = tmp_path / "afile"
    blocker.write_text("not a directory")
    rc = main(["lattice", "--cells", "1", "--out", str(blocker / "sub"), "--no-plot"])
    err = capsys.readouterr().err
    assert rc == 2 and "error" in err and "Traceback" not in err


@pytest.mark.parametrize("plot", [True, False])
def test_cells_command_lists_exactly_the_files_it_wrote(tmp_path, capsys, monkeypatch, plot):
    from tests.output_helpers import files_in, printed_files

    monkeypatch.setenv("COLUMNS", "1000")
    out = tmp_path / "cells"
    argv = [
        "cells",
        "--cells",
        "3",
        "--cell-count",
        "20",
        "--cell-space-radius-um",
        "150",
        "--fine-divisions",
        "4",
        "--out",
        str(out),
    ]
    assert main(argv + ([] if plot else ["--no-plot"])) == 0
    folder, names = printed_files(capsys.readouterr().out)
    assert folder == str(out) and sorted(names) == files_in(out)
    assert "cells.parquet" in names and ("deformed.png" in names) is plot


@pytest.mark.parametrize("plot", [True, False])
def test_lattice_command_lists_exactly_the_files_it_wrote(tmp_path, capsys, monkeypatch, plot):
    from tests.output_helpers import files_in, printed_files

    monkeypatch.setenv("COLUMNS", "1000")
    out = tmp_path / "lat"
    assert main(["lattice", "--cells", "1", "--out", str(out)] + ([] if plot else ["--no-plot"])) == 0
    _, names = printed_files(capsys.readouterr().out)
    assert sorted(names) == files_in(out) and ("lattice.png" in names) is plot


def test_numbered_files_are_listed_as_a_range(tmp_path):
    from pcslab.cli.written import written_names

    files = [tmp_path / "curve.csv", *(tmp_path / f"compressed_{i:04d}.vtu" for i in range(12)), tmp_path / "a.pvd"]
    assert written_names(tmp_path, files) == ["curve.csv", "compressed_0000..0011.vtu (12 files)", "a.pvd"]
